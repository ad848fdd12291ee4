//! Run settings: the end time, the sample interval, the time stepper, the limits that end a
//! run, the road's friction and the fidelity switches (loads, powertrain, ABS).

use crate::chain::MAX_UNITS;
use crate::loads::LoadSolve;

/// Time-stepping method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Fixed-step RK4 with step `h` \[s\].
    Rk4 {
        /// Step \[s\].
        h: f64,
    },
    /// Adaptive Dormand–Prince 5(4).
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step \[s\].
        h_max: f64,
    },
    /// DP5 until the run proves stiff, then ROS34PW2 ([`crate::integrate::auto`]).
    Auto {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step \[s\].
        h_max: f64,
    },
    /// Adaptive linearly implicit Rosenbrock–W ROS34PW2 (order 3(2), L-stable), for stiff
    /// runs ([`crate::integrate::rosenbrock`]).
    Rosenbrock {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step \[s\].
        h_max: f64,
    },
}

impl Default for Method {
    /// DP5(4), rtol 1e-6, atol 1e-8, steps ≤ 50 ms: on the 80 km/h lane change with the full
    /// force model the articulation angles stay within 1e-4 rad of a converged solution
    /// (tests/simulation.rs and tests/force_model.rs check it).
    fn default() -> Self {
        Method::DormandPrince {
            rtol: 1e-6,
            atol: 1e-8,
            h_max: 0.05,
        }
    }
}

/// Run settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// End time \[s\].
    pub duration: f64,
    /// Output sample interval \[s\].
    pub output_interval: f64,
    /// Time stepper.
    pub method: Method,
    /// Articulation-angle magnitude that ends the run as a jackknife or trailer swing \[rad\].
    pub jackknife_limit: f64,
    /// Per hinge (index 0 = hinge 1): a tighter limit of its own \[rad\] (∞: none); each hinge
    /// ends the run at the lesser of this and `jackknife_limit` (a reversing run: each hinge's
    /// critical angle, `kinematics.rs`).
    pub hinge_limits: [f64; MAX_UNITS],
    /// Forward speed at which the run ends as stopped \[m/s\].
    pub stop_speed: f64,
    /// The road's peak friction μ \[-\] (default [`crate::DRY_ROAD_FRICTION`], 0.8: the dry
    /// road): every tyre realises its `friction_coefficient` × μ / 0.8 at its static load.
    pub road_friction: f64,
    /// Normal-load model; `None`: the vehicle file's `loads`, else [`LoadSolve::default`].
    pub loads: Option<LoadSolve>,
    /// Roll model; `None`: the vehicle file's `roll` (default quasi-static).
    pub roll: Option<crate::vehicle::spec::RollModel>,
    /// Wheel model; `None`: the vehicle file's `wheels` (default dynamic).
    pub wheels: Option<crate::vehicle::spec::WheelModel>,
    /// Dynamic roll: a body's roll angle that ends the run as a rollover \[rad\] (default
    /// 20°: past it the small-angle roll model no longer holds).
    pub rollover_angle: f64,
    /// End the run at the first wheel lift (otherwise it is recorded as an event).
    pub stop_on_wheel_lift: bool,
    /// Integration steps after which the run ends as [`StopReason::Budget`]: a stiff or
    /// absurd input ends in seconds with a reason instead of crawling for hours.
    pub step_budget: usize,
    /// Drive through the vehicle's powertrain (engine, clutch, gearbox; `powertrain.rs`)
    /// instead of putting the speed controller's force on the driven hubs directly. Off by
    /// default: the standard yaw-plane tests hold an idealised speed; the longitudinal tests
    /// turn it on.
    pub powertrain: bool,
    /// With the powertrain, stay in the start gear (no upshift: a climb in first gear).
    pub hold_start_gear: bool,
    /// Anti-lock braking on the axles fitted with it (`abs.rs`); off: braked wheels may lock
    /// (the worst case).
    pub abs: bool,
}

/// Forward speed along the direction of travel below which a combination whose speed
/// controller asks for the other direction changes direction \[m/s\].
pub const DIRECTION_CHANGE_SPEED: f64 = 0.02;

/// Time over which the speed controller's integral unwinds what the powertrain cannot give
/// \[s\] (back-calculation anti-windup).
pub const ANTI_WINDUP_TIME: f64 = 0.5;

/// Recorded values a run keeps in memory before it ends as [`StopReason::Budget`] (400 MB of
/// samples); [`simulate_streaming`] keeps none.
pub const MAX_VALUES_IN_MEMORY: usize = 50_000_000;

impl Settings {
    /// The scale of every tyre's grip on this run's road: μ / [`crate::DRY_ROAD_FRICTION`].
    pub fn friction_scale(&self) -> f64 {
        self.road_friction / crate::DRY_ROAD_FRICTION
    }

    /// Defaults for a run of `duration` s: samples every 10 ms, default method, jackknife at
    /// 90°, stop below 0.1 m/s, dry road (μ 0.8), lagged load transfer, wheel lift recorded,
    /// a budget of 500 000 steps (the standard manoeuvres take a few thousand; at the
    /// default step limit of 50 ms it covers 25 000 s).
    pub fn new(duration: f64) -> Self {
        Settings {
            duration,
            output_interval: 0.01,
            method: Method::default(),
            jackknife_limit: std::f64::consts::FRAC_PI_2,
            hinge_limits: [f64::INFINITY; MAX_UNITS],
            stop_speed: 0.1,
            road_friction: crate::DRY_ROAD_FRICTION,
            loads: None,
            roll: None,
            wheels: None,
            rollover_angle: 20f64.to_radians(),
            stop_on_wheel_lift: false,
            step_budget: 500_000,
            powertrain: false,
            hold_start_gear: false,
            abs: false,
        }
    }
}
