//! Linear tyre: lateral force C·α, longitudinal force as demanded, both bounded by the
//! friction circle: |F_long| ≤ μF_z first, then |F_lat| ≤ sqrt((μF_z)² − F_long²).

use super::{SlipState, TyreForces, TyreModel};

/// Linear cornering stiffness with a friction limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTyre {
    /// Cornering stiffness \[N/rad\].
    pub cornering_stiffness: f64,
    /// Peak friction coefficient on the reference road \[-\].
    pub friction_coefficient: f64,
}

impl TyreModel for LinearTyre {
    #[inline]
    fn forces(&self, slip: &SlipState, fz: f64, friction_scale: f64) -> TyreForces {
        let limit = (self.friction_coefficient * friction_scale * fz).max(0.0);
        let longitudinal = slip.longitudinal_demand.clamp(-limit, limit);
        let lateral_limit = (limit * limit - longitudinal * longitudinal)
            .max(0.0)
            .sqrt();
        let lateral =
            (self.cornering_stiffness * slip.slip_angle).clamp(-lateral_limit, lateral_limit);
        TyreForces {
            longitudinal,
            lateral,
            aligning_moment: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TYRE: LinearTyre = LinearTyre {
        cornering_stiffness: 200_000.0,
        friction_coefficient: 0.8,
    };

    #[test]
    fn small_slip_is_linear_and_restoring() {
        // Contact sliding to the right (vy < 0) gives a force to the left.
        let s = SlipState::from_velocity(20.0, -0.02, 0.0);
        let f = TYRE.forces(&s, 30_000.0, 1.0);
        let alpha = (0.02f64).atan2(20.0);
        assert!((f.lateral - 200_000.0 * alpha).abs() < 1e-9);
        assert!(f.lateral > 0.0);
    }

    #[test]
    fn friction_circle_bounds_the_resultant() {
        let s = SlipState::from_velocity(5.0, -3.0, 20_000.0);
        let f = TYRE.forces(&s, 30_000.0, 1.0);
        let resultant = f.longitudinal.hypot(f.lateral);
        assert!((resultant - 0.8 * 30_000.0).abs() < 1e-6);
        assert_eq!(f.longitudinal, 20_000.0);
        // A lower friction scale lowers the bound in proportion.
        let f = TYRE.forces(&s, 30_000.0, 0.5);
        assert!((f.longitudinal.hypot(f.lateral) - 0.4 * 30_000.0).abs() < 1e-6);
    }

    #[test]
    fn reversing_contact_still_restores() {
        // Slip angle uses |vx|, so the force opposes the lateral sliding either way.
        let f = TYRE.forces(&SlipState::from_velocity(-1.0, 0.01, 0.0), 30_000.0, 1.0);
        assert!(f.lateral < 0.0);
    }
}
