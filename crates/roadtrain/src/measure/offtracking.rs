//! Steady off-tracking (docs/validation.md, closed forms C1 and C4; RTAC high-speed off-tracking): the
//! difference between the path radii of the steer-axle centre and the last unit's rearmost
//! axle centre, in a steady turn about a known centre.

use super::Geometry;
use crate::chain::Vec2;

/// Radius of the steer-axle centre minus that of the last axle at sample `k`, about `centre`
/// \[m\] (positive: the rear runs inside).
fn offtracking_at(g: &Geometry, k: usize, centre: Vec2) -> Option<f64> {
    let c = g.combination;
    let (axle, _) = c.driver_axle()?;
    let steer = g.point(k, 0, [c.units[0].axles[axle].x, 0.0]);
    let last = c.n_units() - 1;
    let x_last = c.units[last]
        .axles
        .iter()
        .map(|a| a.x)
        .fold(f64::INFINITY, f64::min);
    let rear = g.point(k, last, [x_last, 0.0]);
    let r = |p: Vec2| libm::hypot(p[0] - centre[0], p[1] - centre[1]);
    Some(r(steer) - r(rear))
}

/// Low-speed steady off-tracking at sample `k` (the end of a ring's circle) about `centre`
/// \[m\].
pub fn low_speed_offtracking(g: &Geometry, k: usize, centre: Vec2) -> Option<f64> {
    offtracking_at(g, k, centre)
}

/// High-speed steady off-tracking on a circle about `centre` at the first sample whose
/// steer-axle lateral acceleration `ay` reaches `level` \[m/s²\] (RTAC: 0.2 g) \[m\]; positive
/// when the rear runs inside (the low-speed sense), negative when it runs outside.
pub fn high_speed_offtracking(g: &Geometry, ay: &[f64], centre: Vec2, level: f64) -> Option<f64> {
    let k = ay.iter().position(|a| a.abs() >= level)?;
    offtracking_at(g, k, centre)
}
