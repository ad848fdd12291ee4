//! Rearward amplification and high-speed transient off-tracking of a lane change
//! (docs/measures.md; SAE J2179, NTC PBS 2008, ISO 14791).

use super::{peak, Geometry};
use crate::trajectory::Trajectory;

/// PBS rearward amplification (§2.3.7): max_t |a_y of the rearmost roll-coupled unit's CoG|
/// over max_t |a_y of the hauling unit's steer axle|.
pub fn rearward_amplification(t: &Trajectory, n_units: usize) -> f64 {
    peak(t, &format!("unit{}_ay_m_s2", n_units - 1)) / peak(t, "steer_axle_ay_m_s2")
}

/// ISO 14791 yaw-rate variant: max_t |yaw rate of the last unit| over that of the first.
pub fn rearward_amplification_yaw(t: &Trajectory, n_units: usize) -> f64 {
    peak(t, &format!("unit{}_yaw_rate_rad_s", n_units - 1)) / peak(t, "unit0_yaw_rate_rad_s")
}

/// High-speed transient off-tracking (§2.3.8): how far the path of the last unit's rearmost
/// axle runs outside the path of the steer axle, max_x d·(y_last(x) − y_steer(x)), both paths
/// taken as functions of the road coordinate X (the steer axle's interpolated at the last
/// axle's X), d the sign of the lane change; ≥ 0 \[m\].
pub fn hsto(g: &Geometry, t: &Trajectory) -> f64 {
    let c = g.combination;
    let last = c.n_units() - 1;
    let axle = c.units[last]
        .axles
        .iter()
        .map(|a| a.x)
        .fold(f64::INFINITY, f64::min);
    let (sx, sy) = (t.get("steer_axle_x_m"), t.get("steer_axle_y_m"));
    let d = sy[sy.len() - 1].signum();
    let mut j = 0;
    let mut worst = 0.0f64;
    for k in 0..g.len() {
        let p = g.point(k, last, [axle, 0.0]);
        // The steer axle passed this X earlier: advance to the bracketing samples.
        while j + 1 < sx.len() && sx[j + 1] < p[0] {
            j += 1;
        }
        if j + 1 >= sx.len() || sx[j] > p[0] {
            continue;
        }
        let f = (p[0] - sx[j]) / (sx[j + 1] - sx[j]);
        let ys = sy[j] + f * (sy[j + 1] - sy[j]);
        worst = worst.max(d * (p[1] - ys));
    }
    worst
}
