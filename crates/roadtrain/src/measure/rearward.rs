//! Rearward amplification and high-speed transient off-tracking of a lane change
//! (standards.md §2.3.7–2.3.8; SAE J2179, NTC PBS 2008, ISO 14791).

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
/// axle overshoots the steer axle's final lateral offset, max_t(d·y_last) − d·y_steer(end), with
/// d the sign of the lane change; ≥ 0 \[m\].
pub fn hsto(g: &Geometry, t: &Trajectory) -> f64 {
    let c = g.combination;
    let last = c.n_units() - 1;
    let axle = c.units[last]
        .axles
        .iter()
        .map(|a| a.x)
        .fold(f64::INFINITY, f64::min);
    let y_end = t.last("steer_axle_y_m");
    let d = y_end.signum();
    let worst = (0..g.len())
        .map(|k| d * g.point(k, last, [axle, 0.0])[1])
        .fold(f64::NEG_INFINITY, f64::max);
    (worst - d * y_end).max(0.0)
}
