//! Aerodynamic drag: on each unit whose vehicle file gives it, F = −½ ρ C_d A · u|u| along
//! the unit's axis, at a station on its centreline, u the forward speed of that point through
//! still air (`docs/model.md`, "Aerodynamic drag"). The force and its yaw moment join the
//! unit's tyre forces; for the load transfer it acts as any force on the unit does, through
//! the unit's acceleration at its centre of gravity.

use crate::chain::{cross, Motion, Pose, MAX_UNITS};
use crate::dynamics::UnitLoad;
use crate::forces::{rotate_into, rotate_out};
use crate::scalar::Scalar;
use crate::vehicle::Combination;

/// Adds every unit's drag to its load (tractor frame, moment about C0).
pub fn add_drag<T: Scalar>(
    c: &Combination,
    pose: &Pose<T>,
    motion: &Motion<T>,
    loads: &mut [UnitLoad<T>; MAX_UNITS],
) {
    for (i, unit) in c.units.iter().enumerate() {
        let Some(a) = unit.aero else { continue };
        let rho = pose.point(i, [T::of(a.x), T::of(0.0)]);
        let heading = [pose.cos[i], pose.sin[i]];
        let [u, _] = rotate_into(heading, motion.point_velocity(pose, i, rho));
        let f = rotate_out(heading, [-(u * u.abs()) * a.coefficient, T::of(0.0)]);
        let l = &mut loads[i];
        l.force[0] += f[0];
        l.force[1] += f[1];
        l.moment += cross(rho, f);
    }
}
