//! Frontal swing, tail swing and steer-tyre friction demand of the PBS low-speed turn
//! (docs/measures.md; NTC PBS 2008).

use super::{Geometry, PlacedPath};
use crate::chain::Vec2;
use crate::trajectory::Trajectory;
use crate::vehicle::{CouplingKind, Side};

/// Frontal swing of the prime mover and, for semitrailers, the maximum of difference and the
/// difference of maxima.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontalSwing {
    /// Prime mover: largest outswing of its outer front corner beyond the outer steer-tyre
    /// path \[m\] (§2.3.2).
    pub prime_mover: f64,
    /// Where it occurs: the corner's foot on the steer-tyre path, and the corner (world) \[m\].
    pub prime_mover_at: [Vec2; 2],
    /// Semitrailers: max_t (d_s − d_p) \[m\] (MoD), worst semitrailer; `None` without one.
    pub mod_: Option<f64>,
    /// Semitrailers: max_t d_s − max_t d_p \[m\] (DoM), worst semitrailer.
    pub dom: Option<f64>,
}

/// Outswing of a unit's outer front corner beyond the path, at every sample (positive out),
/// with the station of the corner's foot on the path.
fn front_outswing(g: &Geometry, path: &PlacedPath, direction: f64, unit: usize) -> Vec<(f64, f64)> {
    let side = if direction > 0.0 {
        Side::Right
    } else {
        Side::Left
    };
    let corner = g.corner(unit, true, side);
    let mut hint = 0.0;
    (0..g.len())
        .map(|k| {
            let (s, e) = path.project(g.point(k, unit, corner), hint);
            hint = s;
            (-direction * e, s)
        })
        .collect()
}

/// Frontal swing (§2.3.2): d_p(t) of the prime mover's outer front corner beyond the outer
/// steer-tyre path; for every semitrailer (a unit on a kingpin) d_s(t) of its front outer
/// corner; MoD = max_t (d_s − d_p), DoM = max_t d_s − max_t d_p.
pub fn frontal_swing(g: &Geometry, path: &PlacedPath, direction: f64) -> FrontalSwing {
    let swing = front_outswing(g, path, direction, 0);
    let dp: Vec<f64> = swing.iter().map(|d| d.0).collect();
    let (k_max, max_p) =
        dp.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |(km, m), (k, &v)| {
                if v > m {
                    (k, v)
                } else {
                    (km, m)
                }
            },
        );
    let side = if direction > 0.0 {
        Side::Right
    } else {
        Side::Left
    };
    let prime_mover_at = [
        path.at(swing.get(k_max).map_or(0.0, |d| d.1)),
        g.point(k_max, 0, g.corner(0, true, side)),
    ];
    let (mut mod_, mut dom): (Option<f64>, Option<f64>) = (None, None);
    for (i, u) in g.combination.units.iter().enumerate().skip(1) {
        if !u
            .front_coupling
            .is_some_and(|f| f.kind == CouplingKind::Kingpin)
        {
            continue;
        }
        let ds: Vec<f64> = front_outswing(g, path, direction, i)
            .into_iter()
            .map(|d| d.0)
            .collect();
        let m = ds
            .iter()
            .zip(&dp)
            .fold(f64::NEG_INFINITY, |m, (s, p)| m.max(s - p));
        let d = ds.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v)) - max_p;
        mod_ = Some(mod_.map_or(m, |x| x.max(m)));
        dom = Some(dom.map_or(d, |x| x.max(d)));
    }
    FrontalSwing {
        prime_mover: max_p.max(0.0),
        prime_mover_at,
        mod_,
        dom,
    }
}

/// Tail swing of every unit (§2.3.3): the largest outward excursion of its outer rear corner
/// beyond the unit's own outer side line at the start (the combination starts straight along
/// +X), as the turn to the left (`direction` +1) or right begins \[m\], ≥ 0.
pub fn tail_swing(g: &Geometry, direction: f64) -> Vec<f64> {
    tail_swing_at(g, direction)
        .into_iter()
        .map(|e| e.value)
        .collect()
}

/// An outward excursion and where it occurs: the foot on the reference line and the point
/// (world) \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excursion {
    /// Its size, ≥ 0 \[m\].
    pub value: f64,
    /// Foot on the reference line, and the point that went beyond it \[m\].
    pub at: [Vec2; 2],
}

/// [`tail_swing`] of every unit with where it occurs.
pub fn tail_swing_at(g: &Geometry, direction: f64) -> Vec<Excursion> {
    let side = if direction > 0.0 {
        Side::Right
    } else {
        Side::Left
    };
    (0..g.combination.n_units())
        .map(|i| {
            let corner = g.corner(i, false, side);
            let line = g.point(0, i, corner)[1];
            let mut worst = Excursion {
                value: 0.0,
                at: [g.point(0, i, corner); 2],
            };
            for k in 0..g.len() {
                let p = g.point(k, i, corner);
                let e = -direction * (p[1] - line);
                if e > worst.value {
                    worst = Excursion {
                        value: e,
                        at: [[p[0], line], p],
                    };
                }
            }
            worst
        })
        .collect()
}

/// Steer-tyre friction demand (§2.3.4): the largest friction use of any tyre of the towing
/// unit's driver-steered axle, max_t √((F_x/μ_x F_z)² + (F_y/μ_y F_z)²).
pub fn steer_tyre_friction_demand(g: &Geometry, t: &Trajectory) -> Option<f64> {
    let c = g.combination;
    let (axle, _) = c.driver_axle()?;
    Some(
        c.wheels
            .iter()
            .filter(|w| w.unit == 0 && w.axle == axle)
            .map(|w| super::peak(t, &format!("wheel_{}_friction_use", w.name)))
            .fold(0.0f64, f64::max),
    )
}
