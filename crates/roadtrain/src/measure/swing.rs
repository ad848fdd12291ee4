//! Frontal swing, tail swing and steer-tyre friction demand of the PBS low-speed turn
//! (docs/measures.md; NTC PBS 2008).

use super::{Geometry, PlacedPath};
use crate::trajectory::Trajectory;
use crate::vehicle::{CouplingKind, Side};

/// Frontal swing of the prime mover and, for semitrailers, the maximum of difference and the
/// difference of maxima.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontalSwing {
    /// Prime mover: largest outswing of its outer front corner beyond the outer steer-tyre
    /// path \[m\] (§2.3.2).
    pub prime_mover: f64,
    /// Semitrailers: max_t (d_s − d_p) \[m\] (MoD), worst semitrailer; `None` without one.
    pub mod_: Option<f64>,
    /// Semitrailers: max_t d_s − max_t d_p \[m\] (DoM), worst semitrailer.
    pub dom: Option<f64>,
}

/// Outswing of a unit's outer front corner beyond the path, at every sample (positive out).
fn front_outswing(g: &Geometry, path: &PlacedPath, direction: f64, unit: usize) -> Vec<f64> {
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
            -direction * e
        })
        .collect()
}

/// Frontal swing (§2.3.2): d_p(t) of the prime mover's outer front corner beyond the outer
/// steer-tyre path; for every semitrailer (a unit on a kingpin) d_s(t) of its front outer
/// corner; MoD = max_t (d_s − d_p), DoM = max_t d_s − max_t d_p.
pub fn frontal_swing(g: &Geometry, path: &PlacedPath, direction: f64) -> FrontalSwing {
    let dp = front_outswing(g, path, direction, 0);
    let max_p = dp.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v));
    let (mut mod_, mut dom): (Option<f64>, Option<f64>) = (None, None);
    for (i, u) in g.combination.units.iter().enumerate().skip(1) {
        if !u
            .front_coupling
            .is_some_and(|f| f.kind == CouplingKind::Kingpin)
        {
            continue;
        }
        let ds = front_outswing(g, path, direction, i);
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
        mod_,
        dom,
    }
}

/// Tail swing of every unit (§2.3.3): the largest outward excursion of its outer rear corner
/// beyond the unit's own outer side line at the start (the combination starts straight along
/// +X), as the turn to the left (`direction` +1) or right begins \[m\], ≥ 0.
pub fn tail_swing(g: &Geometry, direction: f64) -> Vec<f64> {
    let side = if direction > 0.0 {
        Side::Right
    } else {
        Side::Left
    };
    (0..g.combination.n_units())
        .map(|i| {
            let corner = g.corner(i, false, side);
            let line = g.point(0, i, corner)[1];
            (0..g.len())
                .map(|k| -direction * (g.point(k, i, corner)[1] - line))
                .fold(0.0f64, f64::max)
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
