//! Stability of the nonlinear model linearised about an operating point — straight running
//! or a steady turn at a held speed (`docs/stability.md`):
//!
//! 1. [`equilibrium`]: the steady state, by Newton's method on the non-ignorable states
//!    (continuation in the steer angle for a turn);
//! 2. [`linearise`]: ẋ = A x + B δ, y = C x + D δ about it, with x every state the motion
//!    changes except the ignorable position and heading, δ the driver's road-wheel angle and
//!    y the [`Model::responses`] (yaw rates, CoG lateral accelerations, articulation angles);
//! 3. [`Linearisation::modes`]: eigenvalues with participation factors, so each mode is named
//!    by the states it lives in (which hinge dominates);
//! 4. [`Linearisation::frequency_response`], [`Linearisation::rwa_peak`] (CoG to CoG),
//!    [`Linearisation::rwa_peak_steer_axle`] (the PBS steer-axle reference) and
//!    [`steady_state`]: steer → yaw rate and lateral acceleration of every unit, rearward
//!    amplification RWA(f), yaw-rate gain, understeer and articulation gradients;
//! 5. [`critical_speed`]: the speed where the least stable chain mode crosses Re λ = 0.
//!
//! The Jacobian is exact: the same right-hand side that the simulations integrate is
//! evaluated in forward-mode dual numbers ([`crate::scalar::Dual`]), one evaluation per state
//! (and one for δ) giving one column to rounding. [`linearise_by_differences`] takes it by
//! central differences with one Richardson extrapolation instead, as a cross-check.
//!
//! The parts: `jacobian` (the model held at a point, the states kept, the exact and the
//! finite-difference Jacobians), `equilibrium` (Newton), `linearise` (A, B, C, D), `modes`
//! (eigen-analysis in one Hessenberg basis), `response` (frequency responses, RWA, steady
//! gains, the critical speed and the steady state).

mod equilibrium;
mod jacobian;
mod linearise;
mod modes;
mod response;

pub use equilibrium::equilibrium;
pub use jacobian::model;
pub use linearise::{linearise, linearise_by_differences};
pub use modes::{largest_growth_rate, least_damped, least_damped_roll};
pub use response::{critical_speed, steady_state, Peak, SteadyState};

/// Complex numbers of the frequency responses and eigenvalues (nalgebra's, re-exported).
pub use nalgebra::Complex;
use nalgebra::{DMatrix, DVector};

use crate::linear::{LinearError, Mode};

use crate::sim::{Model, StateKind};
use crate::vehicle::Combination;

/// Where to linearise: the towing unit's forward speed and the road-wheel angle of the
/// driver-steered wheels (0 for straight running).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Forward speed of the towing unit \[m/s\].
    pub speed: f64,
    /// Road-wheel angle \[rad\] (positive: a left turn).
    pub steer: f64,
}

impl OperatingPoint {
    /// Straight running at `speed` \[m/s\].
    pub fn straight(speed: f64) -> Self {
        OperatingPoint { speed, steer: 0.0 }
    }

    /// The steady turn at `speed` \[m/s\] in which the towing unit's lateral acceleration is
    /// `ay` \[m/s²\] (positive: a left turn): the steer angle by the secant method on the
    /// steady states, from the linear steady-state gain, to 10⁻⁶ relative (or 10⁻⁹ m/s²).
    pub fn turn(c: &Combination, speed: f64, ay: f64) -> Result<Self, StabilityError> {
        if ay == 0.0 {
            return Ok(Self::straight(speed));
        }
        let fail = |reason: String| StabilityError::NoEquilibrium {
            speed_kmh: speed * 3.6,
            steer_deg: f64::NAN,
            reason,
        };
        let straight = linearise(c, Self::straight(speed))?;
        let k = straight
            .output("unit0_ay_m_s2")
            .expect("a lateral-acceleration response");
        let gain = straight.steady_gains()?[k];
        let ay_at = |steer: f64| -> Result<f64, StabilityError> {
            let y = equilibrium(c, OperatingPoint { speed, steer })?;
            let mut m: Model = model(c, OperatingPoint { speed, steer });
            let mut rates = vec![0.0; y.len()];
            let mut out = vec![0.0; m.response_names().len()];
            m.responses(0.0, &y, &mut rates, &mut out);
            Ok(out[k] - ay)
        };
        let (mut x0, mut x1) = (0.0, ay / gain);
        let (mut f0, mut f1) = (-ay, ay_at(x1)?);
        for _ in 0..30 {
            // 10⁻⁶ relative, and no finer than 10⁻⁹ m/s² (a tiny a_y is straight running to
            // within round-off).
            if f1.abs() <= 1e-6 * ay.abs() + 1e-9 {
                return Ok(OperatingPoint { speed, steer: x1 });
            }
            let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
            if !x2.is_finite() || x2.abs() > 1.0 {
                break;
            }
            (x0, f0) = (x1, f1);
            x1 = x2;
            f1 = ay_at(x1)?;
        }
        Err(fail(format!(
            "no steady turn with a lateral acceleration of {} m/s² (the tyres may not hold it)",
            crate::number::short(ay)
        )))
    }
}

/// Why an analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StabilityError {
    /// Newton's method found no steady state.
    #[error(
        "no steady state at {} km/h with {}° steer: {reason}",
        crate::number::short(*speed_kmh),
        crate::number::short(*steer_deg)
    )]
    NoEquilibrium {
        /// Speed \[km/h\].
        speed_kmh: f64,
        /// Road-wheel angle \[deg\].
        steer_deg: f64,
        /// What went wrong.
        reason: String,
    },
    /// The linear algebra failed.
    #[error(transparent)]
    Linear(#[from] LinearError),
}

/// A group of states that a mode can live in (participation factors are summed per group).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Group {
    /// Lateral speed and yaw rate of the towing unit.
    TowingUnit,
    /// Articulation angle and rate of hinge j (1 = between units 0 and 1).
    Hinge(usize),
    /// Forward speed and the speed controller's integral.
    Speed,
    /// Wheel spin.
    WheelSpin,
    /// Tyre relaxation deflections.
    TyreLag,
    /// Lagged axle loads and load transfers.
    LoadLag,
    /// Self-steering axles' angles.
    SelfSteer,
    /// Dynamic roll: the bodies' and axles' roll.
    Roll,
}

impl Group {
    fn of(kind: StateKind) -> Group {
        match kind {
            StateKind::LateralSpeed | StateKind::YawRate => Group::TowingUnit,
            StateKind::Articulation(j) | StateKind::ArticulationRate(j) => Group::Hinge(j),
            StateKind::ForwardSpeed | StateKind::SpeedIntegral => Group::Speed,
            StateKind::WheelSpin(_) | StateKind::EngineSpeed => Group::WheelSpin,
            StateKind::TyreDeflection(_) => Group::TyreLag,
            StateKind::AxleLoad(_) | StateKind::LoadTransfer(_) => Group::LoadLag,
            StateKind::AxleSteer(_) => Group::SelfSteer,
            StateKind::TyreRoll(_)
            | StateKind::BodyRoll(_)
            | StateKind::BodyRollRate(_)
            | StateKind::AxleRollRate(_) => Group::Roll,
            StateKind::Position | StateKind::Heading | StateKind::Driver => {
                unreachable!("ignorable or frozen states are not kept")
            }
        }
    }

    /// Whether the group belongs to the articulated chain's lateral motion (v, ω, φ, φ̇).
    pub fn is_chain(self) -> bool {
        matches!(self, Group::TowingUnit | Group::Hinge(_))
    }

    /// A readable name, using the units' names (e.g. "hinge 1 (truck–dolly)").
    pub fn label(self, c: &Combination) -> String {
        match self {
            Group::TowingUnit => format!("yaw/sideslip ({})", c.units[0].name),
            Group::Hinge(j) => format!("hinge {j} ({}–{})", c.units[j - 1].name, c.units[j].name),
            Group::Speed => "forward speed".into(),
            Group::WheelSpin => "wheel spin".into(),
            Group::TyreLag => "tyre lag".into(),
            Group::LoadLag => "load lag".into(),
            Group::Roll => "roll".into(),
            Group::SelfSteer => "self-steering axle".into(),
        }
    }
}

/// One eigen-mode with its participation factors.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShape {
    /// Eigenvalue, frequency and damping.
    pub mode: Mode,
    /// Participation p_g = Σ_{i∈g} |w_i v_i| / Σ_i |w_i v_i| of each group of states, v and w
    /// the right and left eigenvectors (Pérez-Arriaga et al. 1982); invariant under a change
    /// of units of the states. Sorted by group.
    pub participation: Vec<(Group, f64)>,
    /// The group with the largest participation.
    pub dominant: Group,
    /// The chain group (towing unit or a hinge) with the largest participation: the joint
    /// that dominates the mode's motion of the chain.
    pub dominant_joint: Group,
    /// Participation of the chain's lateral states (v, ω, φ, φ̇) \[-\].
    pub chain_share: f64,
}

impl ModeShape {
    /// Whether the chain's lateral states carry at least half the mode.
    pub fn is_chain(&self) -> bool {
        self.chain_share >= 0.5
    }
}

/// The linear model ẋ = A x + B δ, y = C x + D δ about an operating point.
#[derive(Debug, Clone)]
pub struct Linearisation {
    /// Where it was taken.
    pub point: OperatingPoint,
    /// The steady state, full state vector ([`Model::state_kinds`] layout).
    pub equilibrium: Vec<f64>,
    /// The steady responses ([`Linearisation::outputs`]) at the equilibrium.
    pub equilibrium_responses: Vec<f64>,
    /// Index in the full state vector of each state of x.
    pub states: Vec<usize>,
    /// What each state of x is.
    pub kinds: Vec<StateKind>,
    /// ∂ẋ/∂x (SI units of the states, per second).
    pub a: DMatrix<f64>,
    /// ∂ẋ/∂δ (per radian of road-wheel angle).
    pub b: DVector<f64>,
    /// ∂y/∂x.
    pub c: DMatrix<f64>,
    /// ∂y/∂δ.
    pub d: DVector<f64>,
    /// Names of the outputs y, with units ([`Model::response_names`]).
    pub outputs: Vec<String>,
    /// Number of units.
    pub n_units: usize,
}

#[cfg(test)]
mod tests {
    use super::modes::Hessenberg;
    use super::*;
    use crate::integrate::OdeSystem;
    use crate::linear;
    use crate::vehicle::presets;

    fn ems() -> Combination {
        presets::load(presets::DEFAULT).unwrap().unwrap()
    }

    #[test]
    fn straight_running_is_an_equilibrium_of_the_ems() {
        let c = ems();
        let y = equilibrium(&c, OperatingPoint::straight(80.0 / 3.6)).unwrap();
        let mut m: Model = model(&c, OperatingPoint::straight(80.0 / 3.6));
        let mut rates = vec![0.0; y.len()];
        m.rhs(0.0, &y, &mut rates);
        let n = c.n_units();
        assert!((y[n + 2] - 80.0 / 3.6).abs() < 1e-9);
        // Every rate but the ignorable x is zero (to rounding of the largest terms).
        for (i, r) in rates.iter().enumerate().skip(1) {
            assert!(r.abs() < 1e-6, "state {i}: rate {r}");
        }
    }

    #[test]
    fn inverse_iteration_gives_right_and_left_eigenvectors_of_the_ems() {
        let lin = linearise(&ems(), OperatingPoint::straight(80.0 / 3.6)).unwrap();
        let (balanced, _) = linear::balance(&lin.a);
        let hessenberg = Hessenberg::of(&balanced);
        let a = balanced.map(|v| Complex::new(v, 0.0));
        let scale = a.norm();
        for l in linear::eigenvalues(&lin.a).unwrap() {
            let (v, w) = hessenberg.eigenvectors(l).unwrap();
            let right = (&a * &v - &v * l).norm();
            let left = (a.transpose() * &w - &w * l).norm();
            assert!(right < 1e-8 * scale, "λ = {l}: ‖Av − λv‖ = {right}");
            assert!(left < 1e-8 * scale, "λ = {l}: ‖Aᵀw − λw‖ = {left}");
        }
        for shape in lin.modes().unwrap() {
            let total: f64 = shape.participation.iter().map(|p| p.1).sum();
            assert!(
                (total - 1.0).abs() < 1e-12,
                "{:?}: shares sum to {total}",
                shape.mode
            );
        }
    }
}
