//! Brush (Fiala) tyre with combined slip (Pacejka 2012 §3.2, the parabolic-pressure brush
//! model in its Fiala form, with theoretical slips for the combination).
//!
//! Theoretical slips σ_x = κ/(1+κ), σ_y = tan α/(1+κ); linear forces f_x = K_x σ_x,
//! f_y = C_α σ_y, λ = |f|. The resultant is F = λ − λ²/(3μF_z) + λ³/(27μ²F_z²) for
//! λ < 3μF_z and μF_z beyond (full sliding); it acts along f. So the slope at zero slip is the
//! stiffness, the saturation is μF_z, and the resultant never exceeds μF_z. A locked wheel
//! (1 + κ → 0) slides: F = μF_z along the sliding direction (κ, tan α).
//!
//! Stiffnesses depend on load as K(F_z) = K_nom·(F_z/F_nom)^p, the brush result K ∝ a² with a
//! contact half-length a growing with load (p ≈ 0.7–1 for truck tyres).

use super::{SlipState, TyreForces, TyreModel};
use crate::scalar::Scalar;

/// Brush model parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrushTyre {
    /// Cornering stiffness at the nominal load \[N/rad\].
    pub cornering_stiffness: f64,
    /// Longitudinal slip stiffness at the nominal load \[N\].
    pub longitudinal_stiffness: f64,
    /// Nominal load \[N\].
    pub nominal_load: f64,
    /// Exponent p of the load law \[-\].
    pub load_exponent: f64,
    /// Friction coefficient on the reference road \[-\].
    pub friction_coefficient: f64,
}

impl BrushTyre {
    fn load_factor<T: Scalar>(&self, fz: T) -> T {
        (fz / self.nominal_load).powf(self.load_exponent)
    }
}

impl TyreModel for BrushTyre {
    fn forces<T: Scalar>(&self, slip: &SlipState<T>, fz: T, friction_scale: f64) -> TyreForces<T> {
        let mu_fz = fz * (self.friction_coefficient * friction_scale);
        if mu_fz <= 0.0 {
            return TyreForces::default();
        }
        let k = self.load_factor(fz);
        let one_plus = slip.slip_ratio + 1.0;
        let (fx, fy) = if one_plus > 1e-9 {
            (
                k * self.longitudinal_stiffness * slip.slip_ratio / one_plus,
                k * self.cornering_stiffness * slip.tan_slip_angle / one_plus,
            )
        } else {
            // Locked or spinning backwards: full sliding along the slip direction.
            let r = slip.slip_ratio.hypot(slip.tan_slip_angle);
            let s = mu_fz * 4.0 / r.max(T::of(1e-300));
            (slip.slip_ratio * s, slip.tan_slip_angle * s)
        };
        if fx.re() == 0.0 && fy.re() == 0.0 {
            // Zero slip: the forces are linear in the slips here (their derivatives are the
            // stiffnesses), and |f| has no derivative.
            return TyreForces {
                longitudinal: fx,
                lateral: fy,
                aligning_moment: T::of(0.0),
            };
        }
        let lambda = fx.hypot(fy);
        let f = if lambda < mu_fz * 3.0 {
            let q = lambda / (mu_fz * 3.0);
            // λ(1 − q + q²/3) is the Fiala cubic written to round no higher than μF_z.
            lambda * (q * q / 3.0 - q + 1.0)
        } else {
            mu_fz
        };
        let s = f / lambda;
        TyreForces {
            longitudinal: fx * s,
            lateral: fy * s,
            aligning_moment: T::of(0.0),
        }
    }

    fn longitudinal_stiffness(&self, fz: f64) -> f64 {
        self.load_factor(fz) * self.longitudinal_stiffness
    }

    fn cornering_stiffness(&self, fz: f64) -> f64 {
        self.load_factor(fz) * self.cornering_stiffness
    }

    fn peak_friction(&self, _fz: f64) -> (f64, f64) {
        (self.friction_coefficient, self.friction_coefficient)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const TYRE: BrushTyre = BrushTyre {
        cornering_stiffness: 200_000.0,
        longitudinal_stiffness: 190_000.0,
        nominal_load: 30_000.0,
        load_exponent: 0.8,
        friction_coefficient: 0.8,
    };

    fn slip(kappa: f64, tan_alpha: f64) -> SlipState {
        SlipState {
            vx: 20.0,
            slip_ratio: kappa,
            tan_slip_angle: tan_alpha,
        }
    }

    #[test]
    fn small_slip_slope_is_the_stiffness() {
        for fz in [10e3, 30e3, 45e3] {
            let h = 1e-7;
            let fy = TYRE.forces(&slip(0.0, h), fz, 1.0).lateral;
            let fx = TYRE.forces(&slip(h, 0.0), fz, 1.0).longitudinal;
            let k = libm::pow(fz / 30e3, 0.8);
            assert!((fy / h / (k * 200e3) - 1.0).abs() < 1e-5, "{fz}");
            // σ_x = κ/(1+κ): slope K_x at κ = 0.
            assert!((fx / h / (k * 190e3) - 1.0).abs() < 1e-5, "{fz}");
        }
    }

    #[test]
    fn saturation_is_mu_fz() {
        let f = TYRE.forces(&slip(0.0, 1.0), 30e3, 1.0);
        assert_eq!(f.lateral, 0.8 * 30e3);
        let f = TYRE.forces(&slip(-1.0, 0.05), 30e3, 0.5);
        assert!((libm::hypot(f.longitudinal, f.lateral) - 0.4 * 30e3).abs() < 1e-9);
        // A locked wheel slides along its slip direction.
        assert!((f.lateral / f.longitudinal + 0.05).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn combined_resultant_never_exceeds_mu_fz(
            kappa in -1.5f64..1.5, tan_alpha in -2.0f64..2.0,
            fz in 1.0f64..80e3, mu in 0.05f64..1.5,
        ) {
            let f = TYRE.forces(&slip(kappa, tan_alpha), fz, mu / 0.8);
            let limit = mu * fz;
            prop_assert!(libm::hypot(f.longitudinal, f.lateral) <= limit * (1.0 + 1e-12));
            // And the force opposes the sliding: the same signs as the slips.
            prop_assert!(f.lateral * tan_alpha >= 0.0);
            prop_assert!(f.longitudinal * kappa >= 0.0);
        }
    }
}
