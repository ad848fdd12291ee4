//! Reversing measures (docs/measures.md, Reversing): how closely a reversing run kept its
//! reference point (the last unit's effective axle) on the path, how near each hinge
//! came to its jackknife limit, and how much steering it took — over the samples in which the
//! towing unit backs; and the width of straight road a run with direction changes sweeps.

use super::Geometry;
use crate::trajectory::Trajectory;

/// The measures of one reversing run.
#[derive(Debug, Clone, PartialEq)]
pub struct Reversing {
    /// Largest lateral error of the reference point while backing \[m\].
    pub tracking_error: f64,
    /// Its lateral error at the last backing sample \[m\].
    pub final_error: f64,
    /// Per hinge (1, 2, …): the largest articulation while backing and the jackknife limit
    /// \[rad\].
    pub articulation: Vec<(f64, f64)>,
    /// Steering effort: the road-wheel angle's total travel while backing, ∫|δ̇| dt \[rad\].
    pub steer_travel: f64,
    /// The largest road-wheel angle while backing \[rad\].
    pub peak_steer: f64,
}

impl Reversing {
    /// The least margin of any hinge to its jackknife limit \[rad\] (negative: passed).
    pub fn least_margin(&self) -> f64 {
        self.articulation
            .iter()
            .map(|(peak, limit)| limit - peak)
            .fold(f64::INFINITY, f64::min)
    }
}

/// The measures of `t` with the hinges' jackknife `limits` \[rad\]; `None` when the run has no
/// driver's reference point or never backs.
pub fn reversing(t: &Trajectory, limits: &[f64]) -> Option<Reversing> {
    let e = t.column("driver_lateral_error_m")?;
    let u = t.column("unit0_vx_m_s")?;
    let steer = t.column("steer_rad")?;
    let backing: Vec<usize> = (0..t.len()).filter(|&k| u[k] < 0.0).collect();
    let last = *backing.last()?;
    let peak = |col: &[f64]| backing.iter().fold(0.0f64, |m, &k| m.max(col[k].abs()));
    let articulation = limits
        .iter()
        .enumerate()
        .map(|(j, &limit)| {
            let phi = t.get(&format!("phi{}_rad", j + 1));
            (peak(phi), limit)
        })
        .collect();
    let steer_travel = backing
        .windows(2)
        .filter(|w| w[1] == w[0] + 1)
        .map(|w| (steer[w[1]] - steer[w[0]]).abs())
        .sum();
    Some(Reversing {
        tracking_error: peak(e),
        final_error: e[last],
        articulation,
        steer_travel,
        peak_steer: peak(steer),
    })
}

/// The width of straight road a run sweeps \[m\]: the spread of every body corner across the
/// towing unit's initial heading, over every sample — the narrowest straight road along the
/// direction the combination started in that it stays within (a three-point turn's measure;
/// a body's extreme across any direction is one of its corners, so the spread is exact at
/// each sample). Its position across that road at the start is the lowest corner's: the
/// second value, \[m\] from the road's right edge to the towing unit's centre of gravity.
pub fn road_width(g: &Geometry) -> (f64, f64) {
    if g.is_empty() {
        return (0.0, 0.0);
    }
    let origin = g.point(0, 0, [0.0, 0.0]);
    let ahead = g.point(0, 0, [1.0, 0.0]);
    let (c, s) = (ahead[0] - origin[0], ahead[1] - origin[1]);
    let across = |p: [f64; 2]| -(p[0] - origin[0]) * s + (p[1] - origin[1]) * c;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..g.len() {
        for i in 0..g.combination.n_units() {
            for corner in g.corners(i) {
                let e = across(g.point(k, i, corner));
                lo = lo.min(e);
                hi = hi.max(e);
            }
        }
    }
    (hi - lo, -lo)
}
