//! Linear tyre: F_x = K_x·κ, F_y = C_α·tan α, the resultant bounded by the friction circle
//! μF_z (scaled down along its own direction when it would exceed it) — or, stated in the
//! vehicle file, not bounded at all (`friction = "none"`), or with the side force scaled by
//! the friction the longitudinal force leaves (`friction = "longitudinal_first"`, the
//! combined-slip law of Ghandriz et al. 2020: F_y·√(1 − (F_x/μF_z)²)).

use super::{SlipState, TyreForces, TyreModel};
use crate::scalar::Scalar;

/// How friction bounds a linear tyre's force.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearFriction {
    /// The resultant is bounded by the friction circle μF_z, direction kept.
    Circle,
    /// No bound: linear at any slip.
    Unlimited,
    /// F_x as the slip gives it; F_y times √(1 − (F_x/μF_z)²), 0 where |F_x| ≥ μF_z.
    LongitudinalFirst,
}

/// Linear slip stiffnesses with a friction limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTyre {
    /// Cornering stiffness \[N/rad\].
    pub cornering_stiffness: f64,
    /// Longitudinal slip stiffness \[N\] (force per unit slip ratio).
    pub longitudinal_stiffness: f64,
    /// Peak friction coefficient on the reference road \[-\].
    pub friction_coefficient: f64,
    /// How μF_z bounds the force.
    pub friction: LinearFriction,
}

impl TyreModel for LinearTyre {
    #[inline]
    fn forces<T: Scalar>(&self, slip: &SlipState<T>, fz: T, friction_scale: f64) -> TyreForces<T> {
        let limit = (fz * (self.friction_coefficient * friction_scale)).max(T::of(0.0));
        let fx = slip.slip_ratio * self.longitudinal_stiffness;
        let fy = slip.tan_slip_angle * self.cornering_stiffness;
        let (fx, fy) = match self.friction {
            // The resultant only where it limits (its derivative is undefined at zero slip).
            LinearFriction::Circle if libm::hypot(fx.re(), fy.re()) > limit.re() => {
                let scale = limit / fx.hypot(fy);
                (fx * scale, fy * scale)
            }
            LinearFriction::Circle | LinearFriction::Unlimited => (fx, fy),
            LinearFriction::LongitudinalFirst => {
                let used = if limit.re() > 0.0 {
                    fx / limit
                } else {
                    T::of(1.0)
                };
                let reserve = T::of(1.0) - used * used;
                if reserve.re() > 0.0 {
                    (fx, fy * reserve.sqrt())
                } else {
                    (fx, T::of(0.0))
                }
            }
        };
        TyreForces {
            longitudinal: fx,
            lateral: fy,
            aligning_moment: T::of(0.0),
        }
    }

    fn longitudinal_stiffness(&self, _fz: f64) -> f64 {
        self.longitudinal_stiffness
    }

    fn cornering_stiffness(&self, _fz: f64) -> f64 {
        self.cornering_stiffness
    }

    /// Unbounded friction reads as infinite: its friction use is 0.
    fn peak_friction(&self, _fz: f64) -> (f64, f64) {
        match self.friction {
            LinearFriction::Unlimited => (f64::INFINITY, f64::INFINITY),
            _ => (self.friction_coefficient, self.friction_coefficient),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TYRE: LinearTyre = LinearTyre {
        cornering_stiffness: 200_000.0,
        longitudinal_stiffness: 180_000.0,
        friction_coefficient: 0.8,
        friction: LinearFriction::Circle,
    };

    #[test]
    fn small_slip_is_linear_and_restoring() {
        // Contact sliding to the right (vy < 0) gives a force to the left.
        let s = SlipState::steady(20.0, -0.02, 20.0, 0.1);
        let f = TYRE.forces(&s, 30_000.0, 1.0);
        assert!((f.lateral - 200_000.0 * 0.02 / 20.0).abs() < 1e-9);
        assert!(f.lateral > 0.0);
        // Wheel turning faster than it travels: traction.
        let s = SlipState::steady(20.0, 0.0, 20.02, 0.1);
        let f = TYRE.forces(&s, 30_000.0, 1.0);
        assert!((f.longitudinal - 180_000.0 * 0.001).abs() < 1e-6);
    }

    #[test]
    fn friction_circle_bounds_the_resultant() {
        let s = SlipState::steady(5.0, -3.0, 6.0, 0.1);
        let f = TYRE.forces(&s, 30_000.0, 1.0);
        let resultant = libm::hypot(f.longitudinal, f.lateral);
        assert!((resultant - 0.8 * 30_000.0).abs() < 1e-6);
        // Direction kept: the ratio of the components is the ratio of the linear forces.
        let ratio = (180_000.0 * 0.2) / (200_000.0 * 0.6);
        assert!((f.longitudinal / f.lateral - ratio).abs() < 1e-12);
        let f = TYRE.forces(&s, 30_000.0, 0.5);
        assert!((libm::hypot(f.longitudinal, f.lateral) - 0.4 * 30_000.0).abs() < 1e-6);
    }

    #[test]
    fn without_a_friction_limit_the_force_stays_linear() {
        // The slip of the friction-circle test, three times the friction force: unbounded,
        // each component is its stiffness times its slip, and the friction use reads 0.
        let free = LinearTyre {
            friction: LinearFriction::Unlimited,
            ..TYRE
        };
        let s = SlipState::steady(5.0, -3.0, 6.0, 0.1);
        let f = free.forces(&s, 30_000.0, 1.0);
        assert!((f.longitudinal - 180_000.0 * 0.2).abs() < 1e-6);
        assert!((f.lateral - 200_000.0 * 0.6).abs() < 1e-6);
        assert!(libm::hypot(f.longitudinal, f.lateral) > 5.0 * 0.8 * 30_000.0);
        assert_eq!(free.peak_friction(30_000.0), (f64::INFINITY, f64::INFINITY));
    }

    #[test]
    fn longitudinal_first_scales_the_side_force_by_the_friction_left() {
        // F_x = 0.6 μF_z leaves √(1 − 0.36) = 0.8 of the linear side force, F_x untouched;
        // at |F_x| ≥ μF_z no side force is left.
        let first = LinearTyre {
            friction: LinearFriction::LongitudinalFirst,
            ..TYRE
        };
        let fz = 30_000.0;
        let kappa = 0.6 * 0.8 * fz / TYRE.longitudinal_stiffness;
        let s = SlipState::steady(20.0, -0.02, 20.0 * (1.0 + kappa), 0.1);
        let f = first.forces(&s, fz, 1.0);
        assert!((f.longitudinal - 0.6 * 0.8 * fz).abs() < 1e-6);
        let linear = 200_000.0 * 0.02 / 20.0;
        assert!((f.lateral - 0.8 * linear).abs() < 1e-9);
        let s = SlipState::steady(20.0, -0.02, 25.0, 0.1);
        let f = first.forces(&s, fz, 1.0);
        assert!(f.longitudinal > 0.8 * fz);
        assert_eq!(f.lateral, 0.0);
    }

    #[test]
    fn reversing_contact_still_restores() {
        // Slip angle uses |vx|, so the force opposes the lateral sliding either way.
        let f = TYRE.forces(&SlipState::steady(-1.0, 0.01, -1.0, 0.1), 30_000.0, 1.0);
        assert!(f.lateral < 0.0);
    }
}
