//! The simulation: a combination, its inputs and an end time in; a [`Trajectory`] out.
//!
//! State y (`docs/model.md`, "State and integration"): the world position and heading of the towing unit's centre
//! of gravity (Eq. 3), the articulation angles, the generalised speeds, the speed
//! controller's integral; then the spin speed Ω of every hub (`drive.rs`), the tyre
//! deflections (u, v) of every wheel (relaxation), and the lagged load of every axle and its
//! side transfer (`loads.rs`). The right-hand side is [`Model::rhs`]; it allocates nothing.

use crate::abs::{set_points, Abs, Reading, SLIP_FLOOR};
use crate::aero::add_drag;
use crate::chain::{cross, lift, zero, Motion, Pose, Vec2, MAX_DOF, MAX_UNITS, V2};
use crate::drive::{rolling_speed, spin_acceleration, BrakeApplication, BrakeLevel, Driveline};
use crate::driver::reverse::ReverseLaw;
use crate::driver::{
    DriverOutput, PathFollower, ReferencePoint, SpeedControl, SpeedController, SteerInput,
};
use crate::dynamics::{Dynamics, UnitLoad};
use crate::forces::{WheelForces, WheelInputs, LOW_SPEED};
use crate::integrate::{
    locate_root, Auto, DormandPrince, OdeSystem, Rk4, Rosenbrock, StepError, Stepper,
};
use crate::kinematics::KinematicChain;
pub use crate::loads::LoadSolve;
use crate::loads::{LoadTransfer, UnitForces};
use crate::powertrain::{engine_torque_for_output, locked_output, Flow, Mode, Phase, Powertrain};
use crate::road::Road;
use crate::scalar::Scalar;
use crate::trajectory::{Column, Event, StopReason, Trajectory};
use crate::vehicle::spec::LongitudinalForces;
use crate::vehicle::{Combination, SelfSteering, Steering};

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

/// What drives the vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    /// Driver's road-wheel angle, open loop (ignored when `driver` is given).
    pub steer: SteerInput,
    /// Closed-loop path-following driver, instead of `steer`.
    pub driver: Option<PathFollower>,
    /// Longitudinal control.
    pub speed: SpeedController,
    /// Brake applications. From the first one's start the speed controller is released (the
    /// driver leaves the throttle): no traction, no controller braking.
    pub brakes: Vec<BrakeApplication>,
    /// Forward speed of every unit at t = 0 \[m/s\] (the combination starts straight).
    pub initial_speed: f64,
    /// Grade and cross-slope of the road (`road.rs`); level by default.
    pub road: Road,
    /// The speed controller's integral at t = 0 \[m\] (0 by default; a run that starts in a
    /// steady state sets F_steady/(m k_i)).
    pub speed_integral: f64,
    /// The reversing driver, designed against the combination (`driver/reverse.rs`), instead
    /// of `driver`; it steers while the combination backs. Forwards (a run that changes
    /// direction) `steer` steers through the same actuator and the driver's station waits.
    pub reverse: Option<ReverseLaw>,
    /// Articulation angles at t = 0 (φ_1 … φ_{N−1}) \[rad\]; empty: straight. The towing unit
    /// starts straight at `initial_speed` and the towed units roll without side slip
    /// (their articulation rates from the kinematic chain, `kinematics.rs`).
    pub initial_articulation: Vec<f64>,
}

impl Inputs {
    /// Open-loop `steer` under speed `control`, starting at `initial_speed` \[m/s\], no
    /// brake applications, no path-following driver.
    pub fn new(steer: SteerInput, control: SpeedControl, initial_speed: f64) -> Self {
        Inputs {
            steer,
            driver: None,
            speed: SpeedController::new(control),
            brakes: Vec::new(),
            initial_speed,
            road: Road::flat(),
            speed_integral: 0.0,
            reverse: None,
            initial_articulation: Vec::new(),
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
            stop_on_wheel_lift: false,
            step_budget: 500_000,
            powertrain: false,
            hold_start_gear: false,
            abs: false,
        }
    }
}

/// The path follower resolved against a combination.
#[derive(Debug, Clone)]
struct Follower {
    law: PathFollower,
    /// Steering wheelbase L \[m\].
    wheelbase: f64,
    /// Nominal reference point relative to the steer-axle centre (unit frame) \[m\].
    relative: Vec2,
    /// Reference point at t = 0 (world): the origin of the path's frame \[m\].
    origin: Vec2,
    /// Steer-axle station (unit frame, relative to the CoG) \[m\].
    axle_x: f64,
    /// Outer steer tyre: wheel index, pivot, offset to its outer edge (signed) \[m\].
    edge: Option<(usize, Vec2, f64)>,
    /// Body corner (unit frame) \[m\].
    corner: Option<Vec2>,
}

impl Follower {
    /// # Panics
    /// If the towing unit has no driver-steered axle (the manoeuvres check this first).
    fn new(c: &Combination, law: &PathFollower) -> Self {
        let (k, wheelbase) = c
            .driver_axle()
            .expect("a path follower needs a driver-steered axle on the towing unit");
        let u = &c.units[0];
        let a = &u.axles[k];
        let (edge, corner) = match law.reference {
            ReferencePoint::SteerAxleCentre => (None, None),
            ReferencePoint::OuterSteerTyreEdge { side } => {
                let w = c
                    .wheels
                    .iter()
                    .position(|w| w.unit == 0 && w.axle == k && w.side == side)
                    .expect("the steer axle has a wheel on each side");
                let sg = side.sign();
                (
                    Some((
                        w,
                        [a.x, sg * a.half_track],
                        sg * (a.scrub_radius + a.dual_spacing / 2.0 + a.wheel.width / 2.0),
                    )),
                    None,
                )
            }
            ReferencePoint::OuterFrontCorner { side } => {
                (None, Some([u.body.front, side.sign() * u.body.half_width]))
            }
        };
        let mut f = Follower {
            law: law.clone(),
            wheelbase,
            relative: [0.0; 2],
            origin: [0.0; 2],
            axle_x: a.x,
            edge,
            corner,
        };
        let p0 = f.point(&vec![0.0f64; c.wheels.len()]);
        f.relative = [p0[0] - a.x, p0[1]];
        f.origin = p0;
        f
    }

    /// The reference point in the unit frame for road-wheel angles `steer` (per wheel).
    fn point<T: Scalar>(&self, steer: &[T]) -> Vec2 {
        if let Some((w, pivot, offset)) = self.edge {
            let (sd, cd) = steer[w].re().sin_cos();
            crate::forces::contact_point(pivot, offset, sd, cd)
        } else if let Some(c) = self.corner {
            c
        } else {
            [self.axle_x, 0.0]
        }
    }
}

/// What one entry of the state vector is (`docs/model.md`, the state vector).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateKind {
    /// World position x or y of the towing unit's origin \[m\] (ignorable).
    Position,
    /// Heading ψ of the towing unit \[rad\] (ignorable).
    Heading,
    /// Articulation angle φ_j of hinge j (1 = between units 0 and 1) \[rad\].
    Articulation(usize),
    /// Forward speed of the towing unit \[m/s\].
    ForwardSpeed,
    /// Lateral speed of the towing unit's origin \[m/s\].
    LateralSpeed,
    /// Yaw rate of the towing unit \[rad/s\].
    YawRate,
    /// Articulation rate φ̇_j \[rad/s\].
    ArticulationRate(usize),
    /// Integral of the speed controller's error \[m\].
    SpeedIntegral,
    /// Spin speed of hub h \[rad/s\].
    WheelSpin(usize),
    /// Relaxation deflection (longitudinal, lateral) of wheel w \[m\].
    TyreDeflection(usize),
    /// Lagged load of axle k \[N\].
    AxleLoad(usize),
    /// Lagged lateral load transfer of axle k \[N\].
    LoadTransfer(usize),
    /// Road-wheel angle of self-steering axle k \[rad\].
    AxleSteer(usize),
    /// Path-follower states (station, ∫e, road-wheel angle).
    Driver,
    /// Engine speed \[rad/s\] (with a powertrain).
    EngineSpeed,
}

/// Where each part of the state vector starts.
#[derive(Debug, Clone, Copy)]
struct Layout {
    integral: usize,
    spin: usize,
    deflection: usize,
    load: usize,
    transfer: usize,
    /// Road-wheel angle of each self-steering axle.
    castor: usize,
    /// Driver states: path station s, ∫e, actual road-wheel angle.
    driver: usize,
    /// Engine speed (with a powertrain).
    engine: usize,
    len: usize,
}

impl Layout {
    fn new(
        n: usize,
        hubs: usize,
        wheels: usize,
        axles: usize,
        castors: usize,
        engine: bool,
    ) -> Self {
        let integral = 2 * n + 4;
        let spin = integral + 1;
        let deflection = spin + hubs;
        let load = deflection + 2 * wheels;
        let transfer = load + axles;
        let castor = transfer + axles;
        Layout {
            integral,
            spin,
            deflection,
            load,
            transfer,
            castor,
            driver: castor + castors,
            engine: castor + castors + 3,
            len: castor + castors + 3 + usize::from(engine),
        }
    }
}

/// Inputs set from outside a run, between communication points ([`crate::simulator`]): each
/// `Some` acts while it is set and holds until changed — a steer angle instead of the built-in
/// one, torques added to the built-in ones.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct External {
    /// Driver's road-wheel angle \[rad\], instead of the steer input or the path follower.
    pub steer: Option<f64>,
    /// Per hub: drive torque \[N·m\], added to the speed controller's share (switch the
    /// controller off for the torque alone).
    pub drive_torque: Vec<Option<f64>>,
    /// Per hub: brake torque \[N·m\], added to the speed controller's and the brake
    /// applications'; the sum is limited by the hub's brake torque limit.
    pub brake_torque: Vec<Option<f64>>,
    /// Per wheel: road-wheel angle \[rad\], instead of its axle's steering law.
    pub wheel_steer: Vec<Option<f64>>,
}

impl External {
    /// Nothing overridden, for `hubs` hubs and `wheels` wheels.
    pub fn none(hubs: usize, wheels: usize) -> Self {
        External {
            steer: None,
            drive_torque: vec![None; hubs],
            brake_torque: vec![None; hubs],
            wheel_steer: vec![None; wheels],
        }
    }
}

/// The right-hand side: the vehicle, its inputs and all working memory. `T` is the number
/// type of the state ([`Scalar`]): `f64` to simulate, [`crate::scalar::Dual`] for the exact
/// Jacobian of the linearisation.
#[derive(Debug, Clone)]
pub struct Model<T = f64> {
    n: usize,
    layout: Layout,
    dynamics: Dynamics,
    wheels: WheelForces<T>,
    transfer: LoadTransfer,
    driveline: Driveline,
    combination: Combination,
    steer_input: SteerInput,
    speed: SpeedController,
    load_solve: LoadSolve,
    total_mass: f64,
    /// Per brake application, the full torque on every hub \[N·m\].
    brakes: Vec<(BrakeApplication, Vec<f64>)>,
    /// A deceleration demand follows the axle loads of the moment (`brake_distribution =
    /// "load_sensing"`), not the static ones.
    load_sensing: bool,
    /// Inputs are evaluated no later than this (the left limit at the next breakpoint).
    input_time_limit: f64,
    /// The speed controller is released from this time on (first brake application) \[s\].
    release_time: f64,
    follower: Option<Follower>,
    /// The reversing driver, its reference point's station on the last unit (relative to
    /// that unit's centre of gravity) and the point at t = 0 (the path's origin) \[m\].
    reverser: Option<(ReverseLaw, f64, Vec2)>,
    /// Articulation angles at t = 0 \[rad\].
    initial_articulation: Vec<f64>,
    /// Direction of travel: +1 forwards, −1 backwards (a run that starts reversing, or starts
    /// at rest with a negative target). Traction is torque that way, braking against it, and
    /// the hubs' resistance opposes rolling that way.
    direction: f64,
    /// Station of the driver-steered axle of the towing unit, if any \[m\].
    steer_axle_x: Option<f64>,
    /// Self-steering axles: their law and their wheels.
    castors: Vec<(SelfSteering, Vec<usize>)>,
    /// Road-wheel angle of each self-steering axle in this evaluation (0 while locked).
    castor_angle: Vec<T>,
    driver_out: DriverOutput,
    /// Reference point of the last evaluation, world frame \[m\].
    driver_point: Vec2,
    /// Added to the steer input's angle (the linearisation's derivative along δ) \[rad\].
    steer_offset: T,
    road: Road,
    /// The road is level everywhere (no gravity in the plane, no normal share to apply).
    flat: bool,
    /// Per unit: how far its centre of gravity starts behind the path follower's reference
    /// point \[m\] (its station on the road is the follower's less this).
    road_offset: [f64; MAX_UNITS],
    /// Per unit: in-plane gravity per unit mass, tractor frame \[m/s²\] (zero on a level road).
    gravity: [V2<T>; MAX_UNITS],
    /// Per unit: the share of its weight normal to the road \[-\].
    normal: [f64; MAX_UNITS],
    /// Engine, clutch and gearbox, if the vehicle has them.
    powertrain: Option<Powertrain>,
    /// The powertrain's gear and phase: held through a step, switched between steps by
    /// [`Core`] at located events.
    pub(crate) mode: Mode,
    /// The powertrain's torques in the last evaluation.
    flow: Flow,
    /// The gearbox stays in its start gear ([`Settings::hold_start_gear`]).
    gear_held: bool,
    /// Anti-lock braking, with [`Settings::abs`] on a vehicle that has it.
    pub(crate) abs: Option<Abs>,
    /// Per hub: the brake torque asked for before ABS in the last evaluation \[N·m\].
    hub_brake_demand: Vec<f64>,
    /// Engine torque with the clutch locked, with its derivatives \[N·m\].
    engine_torque: T,
    /// Torque the powertrain delivers to all driven hubs together in the last evaluation
    /// \[N·m\].
    driveline_torque: T,
    /// Mean rolling radius of the driven hubs \[m\].
    drive_radius: f64,
    /// The speed controller's integral at t = 0 \[m\].
    initial_integral: f64,
    // Results of the last evaluation.
    pose: Pose<T>,
    motion: Motion<T>,
    loads: [UnitLoad<T>; MAX_UNITS],
    steer: Vec<T>,
    fz: Vec<T>,
    friction: Vec<f64>,
    rolling_speed: Vec<T>,
    /// Longitudinal force at each contact with `longitudinal_forces = "applied"` \[N\]
    /// (`None`: forces from wheel spin).
    applied: Option<Vec<T>>,
    deflection_rate: Vec<T>,
    hub_drive: Vec<T>,
    hub_brake: Vec<T>,
    axle_fy: Vec<T>,
    axle_load: Vec<T>,
    axle_transfer: Vec<T>,
    qs_load: Vec<T>,
    qs_transfer: Vec<T>,
    roll: [T; MAX_UNITS],
    unit_forces: [UnitForces<T>; MAX_UNITS],
    acc: [V2<T>; MAX_UNITS],
    coupling: [V2<T>; MAX_UNITS],
    q: [T; MAX_DOF],
    sdot: [T; MAX_DOF],
    delta: T,
    drive_force: T,
    singular: bool,
    /// Inputs set from outside ([`External`]).
    external: External,
    /// Whether any wheel's steer angle is set from outside.
    external_wheel_steer: bool,
}

impl<T: Scalar> Model<T> {
    /// Right-hand side for a combination driven by `inputs`.
    ///
    /// # Panics
    /// If the combination's roll model is unstable, which validation rules out for
    /// combinations read from vehicle files.
    pub fn new(combination: &Combination, inputs: &Inputs, settings: &Settings) -> Self {
        let n = combination.n_units();
        let nw = combination.wheels.len();
        let transfer = LoadTransfer::new(combination).expect("validated combination");
        let driveline = Driveline::new(combination);
        let na = transfer.n_axles();
        let nh = driveline.len();
        let brakes = inputs
            .brakes
            .iter()
            .map(|b| (*b, driveline.hubs.iter().map(|h| b.torque(h)).collect()))
            .collect();
        let static_loads: Vec<T> = (0..na).map(|k| T::of(transfer.static_load(k))).collect();
        let mut castors: Vec<(SelfSteering, Vec<usize>)> = Vec::new();
        for (i, u) in combination.units.iter().enumerate() {
            for (k, a) in u.axles.iter().enumerate() {
                if let Steering::SelfSteering(law) = a.steering {
                    let wheels = (0..nw)
                        .filter(|&w| {
                            combination.wheels[w].unit == i && combination.wheels[w].axle == k
                        })
                        .collect();
                    castors.push((law, wheels));
                }
            }
        }
        let zero = T::of(0.0);
        let follower = inputs
            .driver
            .as_ref()
            .map(|f| Follower::new(combination, f));
        let dynamics = Dynamics::of(combination);
        let reverser = inputs.reverse.as_ref().map(|law| {
            let last = n - 1;
            let x = law.chain.axle[last];
            let mut start = Pose::<f64>::default();
            let mut phi = vec![0.0; n - 1];
            for (p, a) in phi.iter_mut().zip(&inputs.initial_articulation) {
                *p = *a;
            }
            dynamics.chain().pose(&phi, &mut start);
            (law.clone(), x, start.point(last, [x, 0.0]))
        });
        let mut road_offset = [0.0; MAX_UNITS];
        if let Some(f) = &follower {
            let mut straight = Pose::<f64>::default();
            dynamics.chain().pose(&vec![0.0; n - 1], &mut straight);
            for (i, o) in road_offset.iter_mut().enumerate().take(n) {
                *o = f.origin[0] - straight.com[i][0];
            }
        }
        let drive_radius = combination.drive_radius();
        let powertrain = combination
            .powertrain
            .clone()
            .filter(|_| settings.powertrain);
        let mode = powertrain.as_ref().map_or(
            Mode {
                gear: 0,
                phase: Phase::Locked,
            },
            |p| p.initial(inputs.initial_speed / drive_radius).0,
        );
        let wheels = WheelForces::new(combination);
        let abs = if settings.abs {
            let fitted: Vec<bool> = driveline
                .hubs
                .iter()
                .map(|h| combination.units[h.unit].axles[h.axle].abs)
                .collect();
            let peaks: Vec<(f64, f64)> = driveline
                .hubs
                .iter()
                .map(|h| set_points(&wheels, combination, h, settings.friction_scale()))
                .collect();
            Abs::new(&driveline, &fitted, &peaks)
        } else {
            None
        };
        Model {
            n,
            layout: Layout::new(n, nh, nw, na, castors.len(), powertrain.is_some()),
            dynamics,
            wheels,
            steer_input: inputs.steer.clone(),
            speed: match combination.speed_law {
                Some(law) => inputs.speed.with_law(law),
                None => inputs.speed,
            },
            load_solve: settings
                .loads
                .or(combination.load_model)
                .unwrap_or_default(),
            total_mass: combination.total_mass(),
            brakes,
            load_sensing: combination.spec.brake_distribution
                == crate::vehicle::spec::BrakeDistribution::LoadSensing,
            input_time_limit: f64::INFINITY,
            release_time: inputs
                .brakes
                .iter()
                .map(|b| b.start)
                .fold(f64::INFINITY, f64::min),
            follower,
            reverser,
            initial_articulation: inputs.initial_articulation.clone(),
            direction: travel_direction(inputs),
            steer_axle_x: combination
                .driver_axle()
                .map(|(k, _)| combination.units[0].axles[k].x),
            castor_angle: vec![zero; castors.len()],
            castors,
            driver_out: DriverOutput::default(),
            driver_point: [0.0; 2],
            steer_offset: zero,
            road: inputs.road.clone(),
            flat: inputs.road.is_flat(),
            road_offset,
            gravity: [[zero; 2]; MAX_UNITS],
            normal: [1.0; MAX_UNITS],
            powertrain,
            mode,
            abs,
            hub_brake_demand: vec![0.0; nh],
            flow: Flow::default(),
            gear_held: settings.hold_start_gear,
            engine_torque: zero,
            driveline_torque: zero,
            drive_radius,
            initial_integral: inputs.speed_integral,
            pose: Pose::default(),
            motion: Motion::default(),
            loads: [UnitLoad::default(); MAX_UNITS],
            steer: vec![zero; nw],
            fz: combination
                .wheels
                .iter()
                .map(|w| T::of(w.static_load))
                .collect(),
            friction: vec![settings.friction_scale(); nw],
            rolling_speed: vec![zero; nw],
            applied: (combination.spec.longitudinal_forces == LongitudinalForces::Applied)
                .then(|| vec![zero; nw]),
            deflection_rate: vec![zero; 2 * nw],
            hub_drive: vec![zero; nh],
            hub_brake: vec![zero; nh],
            axle_fy: vec![zero; na],
            axle_load: static_loads.clone(),
            axle_transfer: vec![zero; na],
            qs_load: static_loads,
            qs_transfer: vec![zero; na],
            roll: [zero; MAX_UNITS],
            unit_forces: [UnitForces::default(); MAX_UNITS],
            acc: [[zero; 2]; MAX_UNITS],
            coupling: [[zero; 2]; MAX_UNITS],
            q: [zero; MAX_DOF],
            sdot: [zero; MAX_DOF],
            delta: zero,
            drive_force: zero,
            singular: false,
            external: External::none(nh, nw),
            external_wheel_steer: false,
            transfer,
            driveline,
            combination: combination.clone(),
        }
    }

    /// Length of the state vector.
    pub fn state_len(&self) -> usize {
        self.layout.len
    }

    /// Initial state: at the origin, heading along +x, straight, every unit at `speed`,
    /// wheels rolling freely, tyres undeflected, static loads.
    pub fn initial_state(&self, speed: f64) -> Vec<f64> {
        let l = self.layout;
        let mut y = vec![0.0; l.len];
        y[self.n + 2] = speed;
        for (h, hub) in self.driveline.hubs.iter().enumerate() {
            y[l.spin + h] = speed / hub.radius;
        }
        for k in 0..self.transfer.n_axles() {
            y[l.load + k] = self.transfer.static_load(k);
        }
        if let Some(p) = &self.powertrain {
            y[l.engine] = p.initial(speed / self.drive_radius).1;
        }
        y[l.integral] = self.initial_integral;
        let n = self.n;
        if self.initial_articulation.iter().any(|&a| a != 0.0) {
            for (j, &a) in self.initial_articulation.iter().take(n - 1).enumerate() {
                y[3 + j] = a;
            }
            // The towed units roll without side slip behind the straight towing unit.
            if let Ok(chain) = KinematicChain::new(&self.combination) {
                let (mut yaw, mut v) = ([0.0; MAX_UNITS], [0.0; MAX_UNITS]);
                chain.rates(speed, 0.0, &y[3..n + 2], &mut yaw, &mut v);
                for j in 1..n {
                    y[n + 4 + j] = yaw[j - 1] - yaw[j];
                }
            }
        }
        y
    }

    /// Whether the speed controller, at time `t` \[s\], asks for motion against the direction
    /// of travel (a target of the other sign; never once released by the brakes).
    /// A powertrain has no reverse gear here: with one, never.
    pub fn asks_other_direction(&self, t: f64) -> bool {
        t < self.release_time
            && self.powertrain.is_none()
            && self
                .speed
                .control
                .target(t)
                .is_some_and(|v| v * self.direction < 0.0)
    }

    /// The direction of travel (+1 forwards, −1 backwards).
    pub fn direction(&self) -> f64 {
        self.direction
    }

    /// The dynamics (masses, chain).
    pub fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// Wheel results of the last evaluation.
    pub fn wheels(&self) -> &WheelForces<T> {
        &self.wheels
    }

    /// Unit resultants of the last evaluation.
    pub fn loads(&self) -> &[UnitLoad<T>; MAX_UNITS] {
        &self.loads
    }

    /// Number of units.
    pub fn n_units(&self) -> usize {
        self.n
    }

    /// Replaces the steer input (the linearisation perturbs a constant steer angle).
    pub fn set_steer_input(&mut self, steer: SteerInput) {
        self.steer_input = steer;
    }

    /// Adds `offset` to the steer input's road-wheel angle (with a dual number: the direction
    /// of the derivative along δ) \[rad\].
    pub fn set_steer_offset(&mut self, offset: T) {
        self.steer_offset = offset;
    }

    /// Sets the inputs given from outside ([`External`]; its vectors as long as the hubs and
    /// the wheels).
    ///
    /// # Panics
    /// If a vector has the wrong length.
    pub fn set_external(&mut self, external: External) {
        assert_eq!(external.drive_torque.len(), self.driveline.len());
        assert_eq!(external.brake_torque.len(), self.driveline.len());
        assert_eq!(external.wheel_steer.len(), self.combination.wheels.len());
        self.external_wheel_steer = external.wheel_steer.iter().any(Option::is_some);
        self.external = external;
    }

    /// Copies the inputs given from outside from `external` (vectors as [`Model::set_external`]
    /// wants them), allocating nothing.
    ///
    /// # Panics
    /// If a vector has the wrong length.
    pub fn set_external_from(&mut self, external: &External) {
        self.external.steer = external.steer;
        self.external
            .drive_torque
            .copy_from_slice(&external.drive_torque);
        self.external
            .brake_torque
            .copy_from_slice(&external.brake_torque);
        self.external
            .wheel_steer
            .copy_from_slice(&external.wheel_steer);
        self.external_wheel_steer = external.wheel_steer.iter().any(Option::is_some);
    }

    /// The inputs given from outside.
    pub fn external(&self) -> &External {
        &self.external
    }

    /// The speed controller's mode (a new target speed, or free rolling).
    pub fn set_speed_control(&mut self, control: SpeedControl) {
        self.speed.control = control;
    }

    /// The speed controller.
    pub fn speed_controller(&self) -> &SpeedController {
        &self.speed
    }

    /// Sets the road friction scale under wheel `w` \[-\].
    pub fn set_friction_scale(&mut self, w: usize, scale: f64) {
        self.friction[w] = scale;
    }

    /// The road friction scale under every wheel \[-\].
    pub fn friction_scales(&self) -> &[f64] {
        &self.friction
    }

    /// The combination.
    pub fn combination(&self) -> &Combination {
        &self.combination
    }

    /// The hubs.
    pub fn driveline(&self) -> &Driveline {
        &self.driveline
    }

    /// What each entry of the state vector is.
    pub fn state_kinds(&self) -> Vec<StateKind> {
        let n = self.n;
        let l = self.layout;
        let mut k = vec![StateKind::Position, StateKind::Position, StateKind::Heading];
        k.extend((1..n).map(StateKind::Articulation));
        k.extend([
            StateKind::ForwardSpeed,
            StateKind::LateralSpeed,
            StateKind::YawRate,
        ]);
        k.extend((1..n).map(StateKind::ArticulationRate));
        k.push(StateKind::SpeedIntegral);
        k.extend((0..self.driveline.len()).map(StateKind::WheelSpin));
        k.extend((0..2 * self.wheels.len()).map(|i| StateKind::TyreDeflection(i / 2)));
        k.extend((0..self.transfer.n_axles()).map(StateKind::AxleLoad));
        k.extend((0..self.transfer.n_axles()).map(StateKind::LoadTransfer));
        k.extend((0..self.castors.len()).map(StateKind::AxleSteer));
        k.extend([StateKind::Driver; 3]);
        if self.powertrain.is_some() {
            k.push(StateKind::EngineSpeed);
        }
        debug_assert_eq!(k.len(), l.len);
        k
    }

    /// Which states these inputs and settings never change (their rate is identically zero):
    /// deflections of tyres without relaxation, the load states unless the loads lag, the
    /// driver's states without a path follower, the speed integral when rolling freely or
    /// under a P law, the wheel spins when the longitudinal forces are applied.
    pub fn frozen_states(&self) -> Vec<bool> {
        let l = self.layout;
        let mut frozen = vec![false; l.len];
        // The speed integral moves nothing when rolling freely or under a P law (k_i = 0).
        frozen[l.integral] =
            matches!(self.speed.control, SpeedControl::FreeRolling) || self.speed.ki == 0.0;
        frozen[l.spin..l.deflection].fill(self.applied.is_some());
        for w in 0..self.wheels.len() {
            let (long, lat) = self.wheels.relaxes(w);
            frozen[l.deflection + 2 * w] = !long;
            frozen[l.deflection + 2 * w + 1] = !lat;
        }
        let lagged = matches!(self.load_solve, LoadSolve::Lagged { .. });
        frozen[l.load..l.castor].fill(!lagged);
        frozen[l.driver..l.engine].fill(self.follower.is_none() && self.reverser.is_none());
        frozen
    }

    /// Names of the [`Model::responses`], with units.
    pub fn response_names(&self) -> Vec<String> {
        let n = self.n;
        let mut names: Vec<String> = (0..n).map(|i| format!("unit{i}_yaw_rate_rad_s")).collect();
        names.extend((0..n).map(|i| format!("unit{i}_ay_m_s2")));
        names.extend((1..n).map(|j| format!("articulation{j}_rad")));
        names.push("steer_axle_ay_m_s2".into());
        names
    }

    /// Evaluates the model at (t, y): writes ẏ into `rates` and the responses into `out`
    /// ([`Model::response_names`]' length): the yaw rate of every unit, the lateral
    /// acceleration of every unit's CoG in its own frame, every articulation angle, and the
    /// lateral acceleration of the towing unit's driver-steered axle centre (its origin if it
    /// has none).
    pub fn responses(&mut self, t: f64, y: &[T], rates: &mut [T], out: &mut [T]) {
        self.evaluate(t, y, rates);
        let n = self.n;
        let s = &y[n + 2..2 * n + 4];
        let mut acc: [V2<T>; MAX_UNITS] = [zero(); MAX_UNITS];
        self.dynamics
            .com_accelerations(&self.pose, s, &self.sdot, &self.motion, &mut acc);
        for i in 0..n {
            out[i] = self.motion.yaw_rate[i];
            out[n + i] = self.pose.to_unit(i, acc[i])[1];
        }
        for j in 1..n {
            out[2 * n + j - 1] = y[2 + j];
        }
        let x = self.steer_axle_x.unwrap_or(0.0);
        out[3 * n - 1] = acc[0][1] + self.sdot[2] * x;
    }

    /// Gravity on every unit where it stands on the road (`road.rs`): its in-plane part per
    /// unit mass in the tractor frame, and its normal share.
    fn road_gravity(&mut self, y: &[T]) {
        let (sin0, cos0) = y[2].sin_cos();
        let station = self.follower.as_ref().map(|_| y[self.layout.driver].re());
        for i in 0..self.n {
            let com = self.pose.com[i];
            let (s, heading) = match (station, &self.follower) {
                (Some(s), Some(f)) => {
                    let s = s - self.road_offset[i];
                    (s, f.law.path.at(s).heading)
                }
                _ => ((y[0] + cos0 * com[0] - sin0 * com[1]).re(), 0.0),
            };
            let g = self.road.gravity(s);
            let (sr, cr) = heading.sin_cos();
            let world = [g.along * cr - g.left * sr, g.along * sr + g.left * cr];
            self.gravity[i] = [
                cos0 * world[0] + sin0 * world[1],
                -sin0 * world[0] + cos0 * world[1],
            ];
            self.normal[i] = g.normal;
        }
    }

    /// The most torque the driven hubs together can pass to the road \[N·m\]: through open
    /// differentials every driven hub gets the same torque, so the least-loaded one sets it,
    /// r·Σ μ_x,peak(F_z)·F_z over its tyres, at the loads of the load states (static loads
    /// times the road's normal share without them).
    fn traction_limit(&self, y: &[T]) -> f64 {
        let l = self.layout;
        let lagged = matches!(self.load_solve, LoadSolve::Lagged { .. });
        let mut least = f64::INFINITY;
        for hub in self.driveline.hubs.iter().filter(|h| h.driven) {
            let mut peak = 0.0;
            for &w in &hub.wheels[..hub.n_wheels] {
                let k = self.transfer.wheel_axle(w);
                let stat = self.transfer.static_load(k);
                let scale = if lagged {
                    y[l.load + k].re() / stat
                } else {
                    self.normal[hub.unit]
                };
                let fz = self.combination.wheels[w].static_load * scale;
                peak += self.wheels.peak_longitudinal(w, fz, self.friction[w]);
            }
            least = least.min(peak * hub.radius);
        }
        least * self.driveline.n_driven as f64
    }

    /// The load of `hub`'s axle over its static load \[-\], from the load states (the
    /// quasi-static normal share of its unit without them), as [`Self::traction_limit`] reads it.
    fn axle_load_ratio(&self, y: &[T], hub: &crate::drive::Hub) -> f64 {
        let k = self.transfer.wheel_axle(hub.wheels[0]);
        if matches!(self.load_solve, LoadSolve::Lagged { .. }) {
            y[self.layout.load + k].re() / self.transfer.static_load(k)
        } else {
            self.normal[hub.unit]
        }
    }

    /// Mean spin speed of the driven hubs \[rad/s\] (the differentials' carrier).
    fn driven_hub_speed(&self, y: &[T]) -> f64 {
        let l = self.layout;
        let (mut sum, mut n) = (0.0, 0.0);
        for (h, hub) in self.driveline.hubs.iter().enumerate() {
            if hub.driven {
                sum += y[l.spin + h].re();
                n += 1.0;
            }
        }
        sum / n
    }

    fn speeds<'a>(&self, y: &'a [T]) -> &'a [T] {
        &y[self.n + 2..2 * self.n + 4]
    }

    /// Tyre forces for the current loads, then the accelerations and the quasi-static loads
    /// they imply (into `qs_load`, `qs_transfer`).
    fn forces_and_accelerations(&mut self, y: &[T]) {
        let n = self.n;
        let l = self.layout;
        let s = &y[n + 2..2 * n + 4];
        self.transfer
            .wheel_loads(&self.axle_load, &self.axle_transfer, &mut self.fz);
        let inputs = WheelInputs {
            steer: &self.steer,
            fz: &self.fz,
            rolling_speed: &self.rolling_speed,
            applied: self.applied.as_deref(),
            deflection: &y[l.deflection..l.load],
            friction: &self.friction,
        };
        self.wheels.evaluate(
            &self.pose,
            &self.motion,
            &inputs,
            &mut self.loads,
            &mut self.deflection_rate,
        );
        add_drag(&self.combination, &self.pose, &self.motion, &mut self.loads);
        let flat = self.flat;
        if !flat {
            for (i, unit) in self.combination.units.iter().enumerate() {
                let f = [
                    self.gravity[i][0] * unit.mass,
                    self.gravity[i][1] * unit.mass,
                ];
                let l = &mut self.loads[i];
                l.force[0] += f[0];
                l.force[1] += f[1];
                l.moment += cross(self.pose.com[i], f);
            }
        }
        self.dynamics
            .generalised_forces(&self.pose, &self.loads, &mut self.q);
        let q = self.q;
        self.singular = self
            .dynamics
            .accelerations(&self.pose, s, &self.motion, &q, &mut self.sdot)
            .is_err();
        if matches!(self.load_solve, LoadSolve::Static) {
            return;
        }
        self.dynamics
            .com_accelerations(&self.pose, s, &self.sdot, &self.motion, &mut self.acc);
        self.dynamics
            .coupling_forces(&self.acc, &self.loads, &mut self.coupling);
        for i in 0..n {
            let front = if i > 0 { self.coupling[i] } else { zero() };
            let rear = if i + 1 < n {
                [-self.coupling[i + 1][0], -self.coupling[i + 1][1]]
            } else {
                zero()
            };
            // In-plane gravity acts at the centre of gravity as the d'Alembert force does: the
            // loads see the acceleration less it.
            let acc = if flat {
                self.acc[i]
            } else {
                [
                    self.acc[i][0] - self.gravity[i][0],
                    self.acc[i][1] - self.gravity[i][1],
                ]
            };
            self.unit_forces[i] = UnitForces {
                acceleration: self.pose.to_unit(i, acc),
                front_coupling: self.pose.to_unit(i, front),
                rear_coupling: self.pose.to_unit(i, rear),
            };
        }
        // Mirror pairs are added first, so a mirrored manoeuvre gives the mirrored sums exactly.
        self.axle_fy.fill(T::of(0.0));
        for (w, pair) in self.wheels.state.chunks(2).enumerate() {
            let sum = pair
                .iter()
                .fold(T::of(0.0), |sum, st| sum + st.unit_lateral);
            self.axle_fy[self.transfer.wheel_axle(2 * w)] += sum;
        }
        self.transfer.quasi_static(
            &self.unit_forces[..n],
            &self.normal[..n],
            &self.axle_fy,
            &mut self.qs_load,
            &mut self.qs_transfer,
            &mut self.roll,
        );
    }
}

impl OdeSystem for Model {
    /// A state that is not finite gives a non-finite rate without being evaluated: the
    /// integrator then ends the run as diverged before any driver or path code sees it.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        if y.iter().any(|v| !v.is_finite()) {
            dydt.fill(f64::NAN);
            return;
        }
        self.evaluate(t, y, dydt);
    }
}

impl<T: Scalar> Model<T> {
    /// ẏ (docs/model.md: state, forces, loads, drive; the paper's Eq. 3): pose →
    /// velocities → steer angles → torques → loads → tyre forces → generalised forces →
    /// Cholesky solve → spin, deflection and load rates. The path follower works on the
    /// values only (a linearisation is of the vehicle under open-loop steer).
    pub fn evaluate(&mut self, t: f64, y: &[T], dydt: &mut [T]) {
        let n = self.n;
        let l = self.layout;
        let phi = &y[3..n + 2];
        let s = &y[n + 2..2 * n + 4];
        let chain = self.dynamics.chain();
        chain.pose(phi, &mut self.pose);
        chain.motion(&self.pose, s, &mut self.motion);
        if !self.flat {
            self.road_gravity(y);
        }

        // Left limit at a breakpoint: a step input switches only in the next segment.
        let t_in = if t >= self.input_time_limit {
            self.input_time_limit - 1e-9
        } else {
            t
        };
        self.delta = match (self.external.steer, &self.follower) {
            (Some(d), _) => T::of(d) + self.steer_offset,
            (None, Some(_)) => y[l.driver + 2],
            (None, None) if self.reverser.is_some() => y[l.driver + 2],
            (None, None) => self.steer_offset + self.steer_input.angle(t_in),
        };
        // Self-steering axles lock above their lock speed and whenever the combination backs.
        let locked = |law: &SelfSteering| s[0].re().abs() > law.lock_speed || s[0].re() < 0.0;
        for (k, (law, _)) in self.castors.iter().enumerate() {
            self.castor_angle[k] = if locked(law) {
                T::of(0.0)
            } else {
                y[l.castor + k]
            };
        }
        self.combination
            .steer_angles(self.delta, phi, &self.castor_angle, &mut self.steer);
        if self.external_wheel_steer {
            for (angle, set) in self.steer.iter_mut().zip(&self.external.wheel_steer) {
                if let Some(v) = set {
                    *angle = T::of(*v);
                }
            }
        }
        if let Some(f) = &self.follower {
            let rho = lift::<T>(f.point(&self.steer));
            let rho = self.pose.point(0, rho);
            let v = self.motion.point_velocity(&self.pose, 0, rho);
            let (rho, v) = ([rho[0].re(), rho[1].re()], [v[0].re(), v[1].re()]);
            let (sin, cos) = y[2].re().sin_cos();
            let (x0, y0) = (y[0].re(), y[1].re());
            let world = [
                x0 + cos * rho[0] - sin * rho[1],
                y0 + sin * rho[0] + cos * rho[1],
            ];
            self.driver_point = world;
            let vw = [cos * v[0] - sin * v[1], sin * v[0] + cos * v[1]];
            let p = [world[0] - f.origin[0], world[1] - f.origin[1]];
            self.driver_out = f.law.command(
                p,
                vw,
                y[2].re(),
                y[l.driver].re(),
                y[l.driver + 1].re(),
                f.wheelbase,
                f.relative[0],
                f.relative[1],
            );
        }
        if let Some((law, x, origin)) = &self.reverser {
            // The reversing driver on the last unit's effective axle.
            let last = self.n - 1;
            let rho = self.pose.point(last, [T::of(*x), T::of(0.0)]);
            let v = self.motion.point_velocity(&self.pose, last, rho);
            let (rho, v) = ([rho[0].re(), rho[1].re()], [v[0].re(), v[1].re()]);
            let (sin, cos) = y[2].re().sin_cos();
            let world = [
                y[0].re() + cos * rho[0] - sin * rho[1],
                y[1].re() + sin * rho[0] + cos * rho[1],
            ];
            self.driver_point = world;
            let vw = [cos * v[0] - sin * v[1], sin * v[0] + cos * v[1]];
            let p = [world[0] - origin[0], world[1] - origin[1]];
            let mut phi = [0.0; MAX_UNITS];
            for (j, a) in phi.iter_mut().enumerate().take(last) {
                *a = y[3 + j].re();
            }
            let heading = y[2].re() + self.pose.psi[last].re();
            let mut out = law.command(p, vw, heading, &phi[..last], y[l.driver].re());
            if self.direction > 0.0 {
                // Forwards the steer input steers (through the actuator) and the station
                // waits: the reversing driver takes over at the next direction change.
                out.command = self.steer_input.angle(t_in);
                out.station_rate = 0.0;
            }
            self.driver_out = out;
        }

        // Torques on the hubs: the speed controller's traction or service braking, then the
        // brake applications.
        let (force, mut integral_rate) = if t_in >= self.release_time {
            (T::of(0.0), T::of(0.0))
        } else {
            let profiled = self
                .follower
                .as_ref()
                .and_then(|f| f.law.speed_profile.as_ref())
                .map(|p| {
                    let station = y[l.driver].re();
                    (p.at(station), p.acceleration(station))
                });
            self.speed
                .demand_towards(t_in, profiled, s[0], y[l.integral], self.total_mass)
        };
        self.drive_force = force;
        let dl = &self.driveline;
        // With a powertrain, the clutch's torque through the gears, shared by the driven hubs
        // (slipping or open clutch); `None` while locked (solved with the spin equations).
        let clutch_share = match &self.powertrain {
            None => None,
            Some(p) => {
                let gear = self.mode.gear;
                let (ratio, efficiency) = (p.ratio(gear), p.efficiency(gear));
                let hub = self.driven_hub_speed(y);
                let mut demand = force * (self.drive_radius / (efficiency * ratio));
                // Traction control on what reaches the hubs: a slipping clutch passes its
                // torque straight through; a closed one is capped below, after the engine's
                // inertia has taken its share.
                if let (Some(share), false) = (p.traction_share, self.mode.phase.clutch_closed()) {
                    let limit = share * self.traction_limit(y) / (efficiency * ratio);
                    demand = demand.min(T::of(limit));
                }
                self.flow = p.flow(self.mode, t_in, y[l.engine].re(), hub, demand.re());
                self.engine_torque = p.locked_torque(y[l.engine].re(), demand);
                // Anti-windup on the actuator, by back-calculation: what the powertrain cannot
                // give (full load, the traction limit, a clutch short of the demand, a shift)
                // unwinds the integral over ANTI_WINDUP_TIME — continuous in the state, where
                // freezing the integral would switch on and off at the limit.
                let asked = (force * (self.drive_radius / (efficiency * ratio))).re();
                let given = match self.mode.phase {
                    Phase::Locked => self.engine_torque.re(),
                    Phase::Unload { .. } | Phase::Engage { .. } => self.flow.clutch.unwrap_or(0.0),
                    Phase::Launch { .. } => self.flow.clutch.unwrap_or(0.0),
                    Phase::Shift { .. } => 0.0,
                };
                let short = asked.max(0.0) - given.max(0.0);
                if short > 0.0 && self.speed.ki > 0.0 {
                    let force_short = short * efficiency * ratio / self.drive_radius;
                    integral_rate -=
                        T::of(force_short / (self.total_mass * self.speed.ki * ANTI_WINDUP_TIME));
                }
                Some(
                    self.flow
                        .clutch
                        .map(|c| c * efficiency * ratio / dl.n_driven as f64),
                )
            }
        };
        for (h, hub) in dl.hubs.iter().enumerate() {
            // At F = 0 exactly both branches give 0; the traction side carries the derivative.
            // With negative drive allowed, a braking demand is drive torque of the other sign.
            let negative_drive = self.speed.negative_drive && self.powertrain.is_none();
            // A demand along the direction of travel is traction; against it, braking.
            let dir = self.direction;
            let traction = force * dir >= 0.0;
            self.hub_drive[h] = match clutch_share {
                Some(share) if hub.driven => T::of(share.unwrap_or(0.0)),
                Some(_) => T::of(0.0),
                None if (traction || negative_drive) && hub.driven => {
                    force * hub.radius / dl.n_driven as f64
                }
                None => T::of(0.0),
            };
            let mut brake = if !traction && !negative_drive && hub.braked && dl.braked_load > 0.0 {
                -force * dir * hub.radius * hub.static_load / dl.braked_load
            } else {
                T::of(0.0)
            };
            for (b, torque) in &self.brakes {
                let share = match (self.load_sensing, b.level) {
                    // The demand follows the hub's axle load of the moment (an EBS).
                    (true, BrakeLevel::Deceleration(_)) => self.axle_load_ratio(y, hub),
                    _ => 1.0,
                };
                brake += b.fraction(t_in) * torque[h] * share;
            }
            if let Some(tq) = self.external.drive_torque[h] {
                self.hub_drive[h] += T::of(tq);
            }
            if let Some(tq) = self.external.brake_torque[h] {
                brake += T::of(tq);
            }
            let brake = brake.min(T::of(hub.max_brake_torque));
            self.hub_brake_demand[h] = brake.re();
            self.hub_brake[h] = match &self.abs {
                Some(abs) => brake.min(T::of(abs.cap(h, t))),
                None => brake,
            };
            let rolling = rolling_speed(y[l.spin + h], hub.radius, self.direction);
            for &w in &hub.wheels[..hub.n_wheels] {
                self.rolling_speed[w] = rolling;
            }
            // Applied forces: the hub's net torque over its radius, shared by its tyres; the
            // resisting part (brake, rolling resistance on the static load) opposes the
            // towing unit's motion and fades out below LOW_SPEED (no stiction in this mode).
            if let Some(applied) = &mut self.applied {
                let fade = (s[0] / LOW_SPEED).max(T::of(-1.0)).min(T::of(1.0));
                let resist = self.hub_brake[h]
                    + T::of(hub.static_load * hub.rolling_resistance * hub.radius);
                let force = (self.hub_drive[h] - resist * fade) / hub.radius;
                let share = force / hub.n_wheels as f64;
                for &w in &hub.wheels[..hub.n_wheels] {
                    applied[w] = share;
                }
            }
        }

        // Loads: the lag states, or iterate to the quasi-static solution.
        match self.load_solve {
            LoadSolve::Static | LoadSolve::Iterated { .. } => {}
            LoadSolve::Lagged { .. } => {
                self.axle_load.copy_from_slice(&y[l.load..l.transfer]);
                self.axle_transfer.copy_from_slice(&y[l.transfer..l.castor]);
            }
        }
        self.forces_and_accelerations(y);
        if let LoadSolve::Lagged { corrections, .. } = self.load_solve {
            for _ in 0..corrections {
                self.axle_load.copy_from_slice(&self.qs_load);
                self.axle_transfer.copy_from_slice(&self.qs_transfer);
                self.forces_and_accelerations(y);
            }
        }
        if let LoadSolve::Iterated { tolerance } = self.load_solve {
            for _ in 0..100 {
                let change = self
                    .qs_load
                    .iter()
                    .zip(&self.axle_load)
                    .chain(self.qs_transfer.iter().zip(&self.axle_transfer))
                    .fold(0.0f64, |m, (&a, &b)| m.max((a - b).re().abs()));
                if change <= tolerance {
                    break;
                }
                self.axle_load.copy_from_slice(&self.qs_load);
                self.axle_transfer.copy_from_slice(&self.qs_transfer);
                self.forces_and_accelerations(y);
            }
        }

        let (sin, cos) = y[2].sin_cos();
        dydt[0] = s[0] * cos - s[1] * sin;
        dydt[1] = s[0] * sin + s[1] * cos;
        dydt[2] = s[2];
        dydt[3..n + 2].copy_from_slice(&s[3..]);
        if self.singular {
            dydt[n + 2..2 * n + 4].fill(T::of(f64::NAN));
        } else {
            dydt[n + 2..2 * n + 4].copy_from_slice(&self.sdot[..n + 2]);
        }
        dydt[l.integral] = integral_rate;
        // Each hub's load b = r ΣF_x + T_resist (brake and rolling resistance) \[N·m\].
        let hub_load = |h: usize| {
            let hub = &self.driveline.hubs[h];
            let mut fx = T::of(0.0);
            let mut fz = T::of(0.0);
            for &w in &hub.wheels[..hub.n_wheels] {
                fx += self.wheels.state[w].forces.longitudinal;
                fz += self.fz[w];
            }
            let resist = self.hub_brake[h] + fz * hub.rolling_resistance * hub.radius;
            (fx, resist)
        };
        let locked = self.mode.phase.clutch_closed();
        if let (Some(p), true) = (&self.powertrain, locked) {
            // The engine's inertia joins the driven hubs (powertrain.rs, locked_output).
            let gear = self.mode.gear;
            let hubs = &self.driveline.hubs;
            let (ratio, efficiency) = (p.ratio(gear), p.efficiency(gear));
            // The driven hubs as the closed-form solution takes them: (1/I_h, b_h).
            let driven = || {
                hubs.iter()
                    .enumerate()
                    .filter(|(_, h)| h.driven)
                    .map(|(h, hub)| {
                        let (fx, resist) = hub_load(h);
                        (1.0 / hub.inertia, fx * hub.radius + resist * self.direction)
                    })
            };
            if let Some(share) = p.traction_share {
                // Traction control: no more on the hubs than the tyres can pass; the engine
                // may give that plus what its inertia takes.
                let limit = T::of(share * self.traction_limit(y));
                let cap = engine_torque_for_output(limit, ratio, efficiency, p.inertia, driven());
                if self.engine_torque > cap.re() && self.engine_torque.re() > 0.0 {
                    // What traction control keeps back unwinds the speed controller's
                    // integral, as the other limits do.
                    let short = (self.engine_torque - cap).re();
                    if self.speed.ki > 0.0 {
                        let force_short = short * efficiency * ratio / self.drive_radius;
                        dydt[l.integral] -= T::of(
                            force_short / (self.total_mass * self.speed.ki * ANTI_WINDUP_TIME),
                        );
                    }
                    self.engine_torque = cap;
                }
            }
            self.flow.engine = self.engine_torque.re();
            let (out, mean) =
                locked_output(self.engine_torque, ratio, efficiency, p.inertia, driven());
            self.driveline_torque = out;
            dydt[l.engine] = mean * p.ratio(gear);
            let share = out / self.driveline.n_driven as f64;
            for (h, _) in hubs.iter().enumerate().filter(|(_, h)| h.driven) {
                self.hub_drive[h] = share;
            }
        } else if let Some(p) = &self.powertrain {
            let clutch = self.flow.clutch.unwrap_or(0.0);
            let gear = self.mode.gear;
            self.driveline_torque = T::of(clutch * p.ratio(gear) * p.efficiency(gear));
            dydt[l.engine] = T::of((self.flow.engine - clutch) / p.inertia);
        }
        for (h, hub) in self.driveline.hubs.iter().enumerate() {
            let (fx, resist) = hub_load(h);
            dydt[l.spin + h] = if self.applied.is_some() {
                T::of(0.0)
            } else if locked && hub.driven && self.powertrain.is_some() {
                (self.hub_drive[h] - fx * hub.radius - resist * self.direction) / hub.inertia
            } else {
                spin_acceleration(
                    hub,
                    y[l.spin + h],
                    self.hub_drive[h],
                    resist,
                    fx,
                    self.direction,
                )
            };
        }
        dydt[l.deflection..l.load].copy_from_slice(&self.deflection_rate);
        match self.load_solve {
            LoadSolve::Lagged { time_constant, .. } => {
                let na = self.transfer.n_axles();
                for k in 0..na {
                    dydt[l.load + k] = (self.qs_load[k] - y[l.load + k]) / time_constant;
                    dydt[l.transfer + k] =
                        (self.qs_transfer[k] - y[l.transfer + k]) / time_constant;
                }
            }
            _ => dydt[l.load..l.castor].fill(T::of(0.0)),
        }
        // Self-steering axles: d·δ̇ = Σ_w (M_z − t F_y − o F_x) − K δ, held at the lock.
        for (k, (law, wheels)) in self.castors.iter().enumerate() {
            let delta = y[l.castor + k];
            let kingpin = |w: usize| {
                let f = &self.wheels.state[w].forces;
                f.aligning_moment
                    - f.lateral * law.trail
                    - f.longitudinal * self.wheels.lateral_offset(w)
            };
            // Mirror pairs first, then the spring: a mirrored run gives the negated sum exactly.
            let mut moment = T::of(0.0);
            for pair in wheels.chunks(2) {
                moment += pair.iter().fold(T::of(0.0), |m, &w| m + kingpin(w));
            }
            let rate = (moment - delta * law.stiffness) / law.damping;
            let at_lock = (delta >= law.lock && rate > 0.0) || (delta <= -law.lock && rate < 0.0);
            dydt[l.castor + k] = if s[0].re().abs() > law.lock_speed || s[0].re() < 0.0 {
                -delta / 0.1
            } else if at_lock {
                T::of(0.0)
            } else {
                rate
            };
        }
        match (&self.follower, &self.reverser) {
            (Some(f), _) => {
                dydt[l.driver] = T::of(self.driver_out.station_rate);
                dydt[l.driver + 1] = T::of(self.driver_out.lateral_error);
                dydt[l.driver + 2] = T::of(
                    f.law
                        .actuator_rate(y[l.driver + 2].re(), self.driver_out.command),
                );
            }
            (None, Some((law, _, _))) => {
                dydt[l.driver] = T::of(self.driver_out.station_rate);
                dydt[l.driver + 1] = T::of(self.driver_out.lateral_error);
                dydt[l.driver + 2] =
                    T::of(law.actuator_rate(y[l.driver + 2].re(), self.driver_out.command));
            }
            (None, None) => dydt[l.driver..l.engine].fill(T::of(0.0)),
        }
    }
}

/// Where a streamed run's samples go, one row at a time (the columns of
/// [`Trajectory::columns`], in order); an error ends the run as [`StopReason::Interrupted`].
pub type Sink<'s> = &'s mut dyn FnMut(&[f64]) -> Result<(), String>;

/// Records the output columns (see `docs/output-columns.md`): kept in memory, passed to a
/// sink, or only the last row kept ([`Recorder::last_only`]).
pub(crate) struct Recorder<'s> {
    pub(crate) columns: Vec<Column>,
    scratch: Vec<f64>,
    effective: Vec<f64>,
    /// Friction use of every wheel at the last sample.
    pub(crate) friction_use: Vec<f64>,
    /// The last row.
    pub(crate) row: Vec<f64>,
    sink: Option<Sink<'s>>,
    /// Keep the rows (a run) or only the last (the stepping simulator).
    keep: bool,
    /// Samples recorded so far, and the time of the last.
    samples: usize,
    last_t: f64,
}

/// `unit_a{k}` label of every axle, global order.
/// The direction of travel of a run (+1 forwards, −1 backwards): backwards when it starts
/// reversing, or starts at rest under a negative target speed.
fn travel_direction(inputs: &Inputs) -> f64 {
    let target = inputs.speed.control.target(0.0).unwrap_or(0.0);
    if inputs.initial_speed < 0.0 || (inputs.initial_speed == 0.0 && target < 0.0) {
        -1.0
    } else {
        1.0
    }
}

fn axle_labels(c: &Combination) -> Vec<String> {
    c.units
        .iter()
        .flat_map(|u| (1..=u.axles.len()).map(move |k| format!("{}_a{k}", u.name)))
        .collect()
}

impl<'s> Recorder<'s> {
    pub(crate) fn new(model: &Model, sink: Option<Sink<'s>>) -> Self {
        let c = &model.combination;
        let mut cols: Vec<(String, &'static str)> =
            vec![("t_s".into(), "s"), ("steer_rad".into(), "rad")];
        for i in 0..c.n_units() {
            for (q, u) in [
                ("x_m", "m"),
                ("y_m", "m"),
                ("heading_rad", "rad"),
                ("yaw_rate_rad_s", "rad/s"),
                ("vx_m_s", "m/s"),
                ("vy_m_s", "m/s"),
                ("ax_m_s2", "m/s²"),
                ("ay_m_s2", "m/s²"),
            ] {
                cols.push((format!("unit{i}_{q}"), u));
            }
        }
        for j in 1..c.n_units() {
            cols.push((format!("phi{j}_rad"), "rad"));
            cols.push((format!("phi{j}_rate_rad_s"), "rad/s"));
            cols.push((format!("coupling{j}_fx_n"), "N"));
            cols.push((format!("coupling{j}_fy_n"), "N"));
        }
        for w in &c.wheels {
            for (q, u) in [
                ("steer_rad", "rad"),
                ("fx_n", "N"),
                ("fy_n", "N"),
                ("fz_n", "N"),
                ("slip_rad", "rad"),
                ("slip_ratio", "-"),
                ("friction_use", "-"),
            ] {
                cols.push((format!("wheel_{}_{q}", w.name), u));
            }
        }
        let labels = axle_labels(c);
        for h in &model.driveline.hubs {
            let side = match h.side {
                Some(crate::vehicle::Side::Left) => "_l",
                Some(crate::vehicle::Side::Right) => "_r",
                None => "",
            };
            cols.push((
                format!(
                    "hub_{}_a{}{side}_omega_rad_s",
                    c.units[h.unit].name,
                    h.axle + 1
                ),
                "rad/s",
            ));
            cols.push((
                format!(
                    "hub_{}_a{}{side}_brake_n_m",
                    c.units[h.unit].name,
                    h.axle + 1
                ),
                "N·m",
            ));
        }
        for a in &labels {
            cols.push((format!("axle_{a}_fz_n"), "N"));
            cols.push((format!("axle_{a}_ltr"), "-"));
        }
        for g in 0..model.transfer.n_groups() {
            cols.push((format!("roll_group{g}_ltr"), "-"));
            cols.push((format!("roll_group{g}_roll_rad"), "rad"));
        }
        if model.steer_axle_x.is_some() {
            cols.push(("steer_axle_x_m".into(), "m"));
            cols.push(("steer_axle_y_m".into(), "m"));
            cols.push(("steer_axle_ay_m_s2".into(), "m/s²"));
        }
        if model.follower.is_some() || model.reverser.is_some() {
            cols.push(("driver_ref_x_m".into(), "m"));
            cols.push(("driver_ref_y_m".into(), "m"));
            cols.push(("driver_lateral_error_m".into(), "m"));
            cols.push(("driver_station_m".into(), "m"));
            cols.push(("steer_command_rad".into(), "rad"));
        }
        if model.powertrain.is_some() {
            cols.push(("engine_speed_rpm".into(), "rpm"));
            cols.push(("engine_torque_n_m".into(), "N·m"));
            cols.push(("gear".into(), "-"));
            cols.push(("clutch_slip_rpm".into(), "rpm"));
            cols.push(("driveline_torque_n_m".into(), "N·m"));
        }
        cols.push(("drive_force_n".into(), "N"));
        cols.push(("speed_error_integral_m".into(), "m"));
        cols.push(("kinetic_energy_j".into(), "J"));
        Recorder {
            columns: cols
                .into_iter()
                .map(|(name, unit)| Column {
                    name,
                    unit,
                    values: Vec::new(),
                })
                .collect(),
            scratch: vec![0.0; model.state_len()],
            effective: vec![0.0; model.transfer.n_axles()],
            friction_use: vec![0.0; c.wheels.len()],
            row: Vec::new(),
            sink,
            keep: true,
            samples: 0,
            last_t: f64::NEG_INFINITY,
        }
    }

    /// A recorder that keeps only the last row (the stepping simulator's outputs).
    pub(crate) fn last_only(model: &Model) -> Recorder<'static> {
        let mut r = Recorder::new(model, None);
        r.keep = false;
        r
    }

    /// Evaluates the model at (t, y) and appends one row (or passes it to the sink). A row
    /// with a value that is not finite is not recorded: the run ends as diverged, naming its
    /// first such column; so does a failed sink (interrupted) or a full memory budget.
    pub(crate) fn record(
        &mut self,
        model: &mut Model,
        t: f64,
        y: &[f64],
    ) -> Result<(), StopReason> {
        model.rhs(t, y, &mut self.scratch);
        let n = model.n;
        let s = model.speeds(y);
        let d = &model.dynamics;
        let mut acc: [Vec2; MAX_UNITS] = [[0.0; 2]; MAX_UNITS];
        d.com_accelerations(&model.pose, s, &model.sdot, &model.motion, &mut acc);
        let mut coupling = [[0.0; 2]; MAX_UNITS];
        d.coupling_forces(&acc, &model.loads, &mut coupling);
        let (sin0, cos0) = y[2].sin_cos();
        let row = &mut self.row;
        row.clear();
        row.push(t);
        row.push(model.delta);
        let pose = &model.pose;
        for i in 0..n {
            let r = pose.com[i];
            row.push(y[0] + cos0 * r[0] - sin0 * r[1]);
            row.push(y[1] + sin0 * r[0] + cos0 * r[1]);
            row.push(y[2] + pose.psi[i]);
            row.push(model.motion.yaw_rate[i]);
            let v = pose.to_unit(i, model.motion.com_velocity[i]);
            row.push(v[0]);
            row.push(v[1]);
            let a = pose.to_unit(i, acc[i]);
            row.push(a[0]);
            row.push(a[1]);
        }
        for j in 1..n {
            row.push(y[2 + j]);
            row.push(s[2 + j]);
            let f = pose.to_unit(j - 1, coupling[j]);
            row.push(f[0]);
            row.push(f[1]);
        }
        for (k, w) in model.wheels.state.iter().enumerate() {
            row.push(w.steer);
            row.push(w.forces.longitudinal);
            row.push(w.forces.lateral);
            row.push(w.fz);
            row.push(w.slip.slip_angle());
            row.push(w.slip.slip_ratio);
            let use_ = model.wheels.friction_use(k, model.friction[k]);
            self.friction_use[k] = use_;
            row.push(use_);
        }
        let l = model.layout;
        for h in 0..model.driveline.len() {
            row.push(y[l.spin + h]);
            row.push(model.hub_brake[h]);
        }
        model
            .transfer
            .effective_loads(&model.axle_load, &mut self.effective);
        let (load, transfer) = (&self.effective, &model.axle_transfer);
        let ng = model.transfer.n_groups();
        let mut group = [(0.0, 0.0); MAX_UNITS];
        for k in 0..load.len() {
            let (right, left) = axle_sides(load[k], transfer[k]);
            row.push(left + right);
            row.push(ltr(left, right));
            let g = &mut group[model.transfer.axle_group(k)];
            g.0 += left;
            g.1 += right;
        }
        for (g, &(left, right)) in group.iter().enumerate().take(ng) {
            row.push(ltr(left, right));
            row.push(model.roll[g]);
        }
        if let Some(x) = model.steer_axle_x {
            // The steer-axle centre: position, and lateral acceleration in the unit frame,
            // a_P = a_C0 + ω̇ z×r − ω² r.
            let r = [x, 0.0];
            row.push(y[0] + cos0 * r[0] - sin0 * r[1]);
            row.push(y[1] + sin0 * r[0] + cos0 * r[1]);
            let w = model.motion.yaw_rate[0];
            let wdot = model.sdot[2];
            row.push(acc[0][1] + wdot * r[0] - w * w * r[1]);
        }
        if model.follower.is_some() || model.reverser.is_some() {
            row.push(model.driver_point[0]);
            row.push(model.driver_point[1]);
            row.push(model.driver_out.lateral_error);
            row.push(y[l.driver]);
            row.push(model.driver_out.command);
        }
        if let Some(p) = &model.powertrain {
            let n = y[l.engine];
            let slip = match model.mode.phase {
                Phase::Locked => 0.0,
                _ => n - p.ratio(model.mode.gear) * model.driven_hub_speed(y),
            };
            row.push(n / crate::powertrain::RPM);
            row.push(model.flow.engine);
            row.push((model.mode.gear + 1) as f64);
            row.push(slip / crate::powertrain::RPM);
            row.push(model.driveline_torque);
        }
        row.push(model.drive_force);
        row.push(y[l.integral]);
        row.push(d.kinetic_energy(&model.motion));
        if let Some(bad) = row.iter().position(|v| !v.is_finite()) {
            return Err(StopReason::Diverged {
                reason: format!(
                    "the output `{}` is not finite at t = {t:.6} s",
                    self.columns[bad].name
                ),
            });
        }
        match &mut self.sink {
            Some(sink) => sink(row).map_err(|reason| StopReason::Interrupted { reason })?,
            None if !self.keep => {}
            None => {
                if (self.samples + 1) * row.len() > MAX_VALUES_IN_MEMORY {
                    return Err(StopReason::Budget {
                        what: format!(
                            "{} samples of {} columns fill the in-memory output ({MAX_VALUES_IN_MEMORY} values); record less often or stream the output",
                            self.samples,
                            row.len()
                        ),
                    });
                }
                for (c, &v) in self.columns.iter_mut().zip(row.iter()) {
                    c.values.push(v);
                }
            }
        }
        self.samples += 1;
        self.last_t = t;
        Ok(())
    }
}

/// (right, left) side loads of an axle with load `n` and transfer `d` to the right \[N\].
fn axle_sides(n: f64, d: f64) -> (f64, f64) {
    let n = n.max(0.0);
    let d = d.clamp(-0.5 * n, 0.5 * n);
    (0.5 * n + d, 0.5 * n - d)
}

/// Load transfer ratio (F_z,right − F_z,left)/(F_z,right + F_z,left): ±1 when a side lifts.
fn ltr(left: f64, right: f64) -> f64 {
    if left + right > 0.0 {
        (right - left) / (left + right)
    } else {
        0.0
    }
}

/// Simulates `combination` driven by `inputs` for `settings.duration` seconds, from
/// straight running at `inputs.initial_speed` ([`Model::initial_state`]).
pub fn simulate(combination: &Combination, inputs: &Inputs, settings: &Settings) -> Trajectory {
    let model: Model = Model::new(combination, inputs, settings);
    let y0 = model.initial_state(inputs.initial_speed);
    simulate_from(combination, inputs, settings, &y0)
}

/// Simulates from the state `y0` (laid out as [`Model::state_kinds`] says; e.g. an
/// equilibrium found by `stability::equilibrium`).
///
/// # Panics
/// If `y0` does not have [`Model::state_len`] entries.
pub fn simulate_from(
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
    y0: &[f64],
) -> Trajectory {
    simulate_into(combination, inputs, settings, y0, None)
}

/// The output columns (names with units) a run of `combination` under `inputs` and
/// `settings` records, in order (`docs/output-columns.md`).
pub fn output_columns(
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
) -> Vec<Column> {
    let model: Model = Model::new(combination, inputs, settings);
    Recorder::new(&model, None).columns
}

/// Simulates like [`simulate`], passing every sample to `sink` as it is recorded instead of
/// keeping it: memory does not grow with the duration. The trajectory returned has the column
/// names and units, no values.
pub fn simulate_streaming(
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
    sink: Sink<'_>,
) -> Trajectory {
    let model: Model = Model::new(combination, inputs, settings);
    let y0 = model.initial_state(inputs.initial_speed);
    simulate_into(combination, inputs, settings, &y0, Some(sink))
}

fn simulate_into(
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
    y0: &[f64],
    sink: Option<Sink<'_>>,
) -> Trajectory {
    let mut core = Core::new(combination, inputs, settings, y0);
    run(&mut core, settings, sink)
}

/// The integrator a run's settings ask for, for a state of `len` entries.
fn stepper_for(settings: &Settings, len: usize) -> Box<dyn Stepper + Send> {
    match settings.method {
        Method::Rk4 { h } => Box::new(Rk4::new(len, h)),
        Method::DormandPrince { rtol, atol, h_max } => {
            let mut dp = DormandPrince::new(len, rtol, atol);
            dp.h_max = h_max;
            Box::new(dp)
        }
        Method::Auto { rtol, atol, h_max } => {
            let mut auto = Auto::new(len, rtol, atol, h_max);
            if settings.powertrain {
                auto.ros.jacobian_every = POWERTRAIN_JACOBIAN_EVERY;
            }
            Box::new(auto)
        }
        Method::Rosenbrock { rtol, atol, h_max } => {
            let mut ros = Rosenbrock::new(len, rtol, atol);
            ros.h_max = h_max;
            if settings.powertrain {
                ros.jacobian_every = POWERTRAIN_JACOBIAN_EVERY;
            }
            Box::new(ros)
        }
    }
}

/// The stop of a run whose fixed RK4 step `h` \[s\] is beyond the stability region of one of
/// its damped modes at its state `y` now ([`crate::integrate::rk4_limit`]), if it is.
fn rk4_unstable(core: &mut Core, y: &[f64], h: f64) -> Option<StopReason> {
    let t = core.t();
    let (l, h_ok) = crate::integrate::rk4_limit::unstable_mode(&mut core.model, t, y, h)?;
    Some(StopReason::Diverged {
        reason: format!(
            "numerically unstable at t = {}: the fixed RK4 step {} s amplifies the mode λ = {:.4} {} {:.4}i 1/s (RK4 holds it up to {:.3e} s; an adaptive method chooses its own)",
            crate::number::short(t),
            crate::number::short(h),
            l.re,
            if l.im < 0.0 { '−' } else { '+' },
            l.im.abs(),
            h_ok
        ),
    })
}

/// Below this speed a fixed-step RK4 run is not checked again for its stability \[m/s\]: the
/// run ends at the stop speed soon after.
const RK4_CHECK_MIN_SPEED: f64 = 0.5;

/// Accepted ROS34PW2 steps between Jacobians when the run drives through the powertrain.
/// Within one clutch phase the stiff part of the Jacobian changes — the launch clutch's
/// capacity ramp meets its torque cap, the engine governor reaches full load — and a W-method
/// on a stale Jacobian, whose embedded estimate shares it, misses that: with one every 50
/// steps the EMS's launch at rtol 1e-6 ran 0.08 m/s slow after 1 s and covered 100 m 0.1 s
/// late; with one every 5 it is a converged run's to 2.3e-5 m/s, its lock-up to 0.01 ms
/// (`tests/powertrain.rs`).
pub const POWERTRAIN_JACOBIAN_EVERY: usize = 5;

/// Friction use at which a tyre counts as saturated.
const SATURATION: f64 = 0.99;

/// The event functions of a run, positive while nothing has happened: one per hinge
/// (articulation limit), the stop speed, and two per axle (wheel lift on the left / right)
/// with lagged loads.
struct Events {
    n: usize,
    n_axles: usize,
    load: usize,
    transfer: usize,
    /// Per hinge: the articulation limit (the run's, or the hinge's own if tighter) \[rad\].
    limits: [f64; MAX_UNITS],
    stop_speed: f64,
    /// Direction of travel (±1): the run stops when the speed that way falls below the stop
    /// speed.
    direction: f64,
    /// The speed controller asks for the other direction: no stop while it does (the run
    /// goes through zero instead).
    turning_back: bool,
    /// The speed program changes direction during the run: it never stops at the stop speed.
    through_zero: bool,
    /// The stop event is armed once the speed along the direction of travel has exceeded the
    /// stop speed (at the start, or since the last direction change): a combination that
    /// starts at rest, or has just turned round, is not stopped.
    armed: bool,
}

impl Events {
    fn count(&self) -> usize {
        self.n + 2 * self.n_axles
    }

    fn value(&self, y: &[f64], which: usize) -> f64 {
        let n = self.n;
        if which < n - 1 {
            self.limits[which] - y[3 + which].abs()
        } else if which == n - 1 {
            if self.turning_back || self.through_zero || !self.armed {
                1.0
            } else {
                self.direction * y[n + 2] - self.stop_speed
            }
        } else {
            let (k, side) = self.lift(which);
            let left = side == "left";
            let (half, d) = (0.5 * y[self.load + k], y[self.transfer + k]);
            if left {
                half - d
            } else {
                half + d
            }
        }
    }

    fn is_wheel_lift(&self, which: usize) -> bool {
        which >= self.n
    }

    /// Axle and side of a wheel-lift event function.
    fn lift(&self, which: usize) -> (usize, &'static str) {
        let k = which - self.n;
        (k / 2, if k.is_multiple_of(2) { "left" } else { "right" })
    }
}

/// One integrator step of [`Core::step`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step {
    /// End of the step \[s\].
    pub t1: f64,
    /// The earliest event in it that ends the run: its time and event function.
    pub stop: Option<(f64, usize)>,
    /// A powertrain switch that ends the step early: its time and event
    /// ([`Powertrain::events`]); the solution holds up to it, [`Core::finish`] applies it.
    pub switch: Option<(f64, usize)>,
    /// The limit the step was taken towards (a breakpoint or the caller's) \[s\].
    limit: f64,
}

impl Step {
    /// Up to when the step's solution holds: its end, the stop event or the switch.
    pub fn upto(&self) -> f64 {
        let t = self.stop.map_or(self.t1, |(te, _)| te);
        self.switch.map_or(t, |(ts, _)| ts.min(t))
    }
}

/// The stepping core shared by [`simulate`] and [`crate::simulator::Simulator`]: the model,
/// its integrator and the run's events. Each [`Core::step`] is one integrator step that never
/// crosses an input breakpoint or the caller's limit, checks the state for divergence and
/// locates on the dense output the articulation limit, the stop speed and every wheel lift.
pub(crate) struct Core {
    /// The right-hand side.
    pub model: Model,
    /// The integrator.
    pub stepper: Box<dyn Stepper + Send>,
    events: Events,
    labels: Vec<String>,
    lifted: Vec<bool>,
    /// Saturation, lock and spin flags of every wheel (each event once per episode).
    pub saturated: Vec<[bool; 3]>,
    breaks: Vec<f64>,
    next_break: usize,
    /// Events so far.
    pub log: Vec<Event>,
    /// Steps taken.
    pub n_steps: usize,
    /// Scratch state for the dense output.
    pub buf: Vec<f64>,
    stop_speed: f64,
    stop_on_wheel_lift: bool,
    step_budget: usize,
    /// Rates of the evaluation at an ABS sample (scratch).
    rates: Vec<f64>,
}

impl Core {
    /// The core of a run from `y0` at t = 0.
    ///
    /// # Panics
    /// If `y0` does not have [`Model::state_len`] entries.
    pub fn new(
        combination: &Combination,
        inputs: &Inputs,
        settings: &Settings,
        y0: &[f64],
    ) -> Core {
        let mut model: Model = Model::new(combination, inputs, settings);
        let len = model.state_len();
        assert_eq!(y0.len(), len, "the initial state has the wrong length");
        let mut stepper = stepper_for(settings, len);
        let n = model.n;
        let end = settings.duration;
        let mut breaks: Vec<f64> = inputs.steer.breakpoints();
        for b in &inputs.brakes {
            breaks.extend(b.breakpoints());
        }
        breaks.retain(|&b| b > 0.0 && b < end);
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        let labels = axle_labels(&model.combination);
        let l = model.layout;
        let events = Events {
            n,
            n_axles: if matches!(model.load_solve, LoadSolve::Lagged { .. }) {
                labels.len()
            } else {
                0
            },
            load: l.load,
            transfer: l.transfer,
            limits: std::array::from_fn(|j| settings.jackknife_limit.min(settings.hinge_limits[j])),
            stop_speed: settings.stop_speed,
            direction: model.direction,
            turning_back: false,
            through_zero: inputs.speed.control.changes_direction(),
            armed: model.direction * y0[n + 2] > settings.stop_speed,
        };
        model.input_time_limit = breaks.first().copied().unwrap_or(f64::INFINITY);
        // Whether braked wheels may lock, said once at the start of a run that brakes.
        let mut log = Vec::new();
        if let Some(abs) = &model.abs {
            log.push(Event {
                time: 0.0,
                what: format!(
                    "brakes with ABS on {} of {} hubs",
                    abs.channels.len(),
                    model.driveline.len()
                ),
            });
        } else if !inputs.brakes.is_empty() {
            log.push(Event {
                time: 0.0,
                what: "brakes without ABS: braked wheels may lock".into(),
            });
        }
        stepper.init(&mut model, 0.0, y0);
        Core {
            lifted: vec![false; events.count()],
            saturated: vec![[false; 3]; model.combination.wheels.len()],
            events,
            labels,
            breaks,
            next_break: 0,
            log,
            n_steps: 0,
            buf: vec![0.0; len],
            stop_speed: settings.stop_speed,
            stop_on_wheel_lift: settings.stop_on_wheel_lift,
            step_budget: settings.step_budget,
            rates: vec![0.0; len],
            stepper,
            model,
        }
    }

    /// The integrator's time \[s\].
    pub fn t(&self) -> f64 {
        self.stepper.t()
    }

    /// One step towards `limit` (never beyond it nor the next input breakpoint), with the
    /// wheel lifts that start in it logged; an error ends the run (the step budget, a failed
    /// step, a state that is not finite or unbounded) with its time.
    pub fn step(&mut self, limit: f64) -> Result<Step, (StopReason, f64)> {
        let stepper = &mut self.stepper;
        if self.n_steps >= self.step_budget {
            return Err((
                StopReason::Budget {
                    what: format!(
                        "{} integration steps (the run's step budget) reached at t = {:.6} s",
                        self.n_steps,
                        stepper.t()
                    ),
                },
                stepper.t(),
            ));
        }
        self.abs_sample();
        self.events.turning_back = self.model.asks_other_direction(self.stepper.t());
        if !self.events.armed {
            let u = self.stepper.y()[self.model.n + 2];
            self.events.armed = self.model.direction * u > self.events.stop_speed;
        }
        let model = &mut self.model;
        let stepper = &mut self.stepper;
        // A breakpoint closer than the time's resolution (a caller's point summed from steps
        // just before it) is passed without a step: the input switches there.
        while let Some(&b) = self.breaks.get(self.next_break) {
            if b - stepper.t() > 1e-12 * b.abs().max(1.0) {
                break;
            }
            self.next_break += 1;
            model.input_time_limit = f64::INFINITY;
            stepper.restart(model);
        }
        let limit = self
            .breaks
            .get(self.next_break)
            .copied()
            .unwrap_or(limit)
            .min(limit)
            .min(model.abs.as_ref().map_or(f64::INFINITY, Abs::next_sample));
        model.input_time_limit = self
            .breaks
            .get(self.next_break)
            .copied()
            .filter(|&b| b <= limit)
            .unwrap_or(f64::INFINITY);
        if let Err(e) = stepper.step(model, limit) {
            let t = match e {
                StepError::StepTooSmall { t, .. } | StepError::NonFinite { t } => t,
            };
            return Err((
                StopReason::Diverged {
                    reason: e.to_string(),
                },
                t,
            ));
        }
        self.n_steps += 1;
        let (t0, t1) = (stepper.t_prev(), stepper.t());
        if let Some(bad) = stepper
            .y()
            .iter()
            .position(|v| !v.is_finite() || v.abs() > 1e12)
        {
            let kind = model.state_kinds().get(bad).copied();
            return Err((
                StopReason::Diverged {
                    reason: format!(
                        "state {bad} ({}) became non-finite or unbounded between t = {t0:.6} s and {t1:.6} s",
                        kind.map_or("?".to_string(), |k| format!("{k:?}"))
                    ),
                },
                t1,
            ));
        }
        // Earliest stop event in this step, and every wheel lift that starts in it.
        let events = &self.events;
        let buf = &mut self.buf;
        let mut first: Option<(f64, usize)> = None;
        let mut lifts: Vec<(f64, usize)> = Vec::new();
        for which in 0..events.count() {
            let g1 = events.value(stepper.y(), which);
            let flag = events.is_wheel_lift(which);
            if g1 > 0.0 || (flag && self.lifted[which]) {
                if flag && g1 > 0.0 {
                    self.lifted[which] = false;
                }
                continue;
            }
            stepper.dense(t0, buf);
            let g0 = events.value(buf, which);
            let te = if g0 <= 0.0 {
                t0
            } else {
                locate_root(t0, t1, g0, g1, 1e-9, |t| {
                    stepper.dense(t, buf);
                    events.value(buf, which)
                })
            };
            if flag && !self.stop_on_wheel_lift {
                self.lifted[which] = true;
                lifts.push((te, which));
            } else if first.is_none_or(|(t, _)| te < t) {
                first = Some((te, which));
            }
        }
        // The earliest powertrain switch in the step (a crossing from above; an event already
        // beyond its threshold at the step's start waits for the next crossing): the step's
        // solution ends there, and so does every later event.
        let mut switch: Option<(f64, usize)> = None;
        if let Some(p) = &model.powertrain {
            let (mode, engine) = (model.mode, model.layout.engine);
            let value = |y: &[f64], t: f64, which: usize| {
                p.events(
                    mode,
                    t,
                    y[engine],
                    model.driven_hub_speed(y),
                    model.gear_held,
                )[which]
            };
            for which in 0..3 {
                let g1 = value(stepper.y(), t1, which);
                if g1 > 0.0 {
                    continue;
                }
                stepper.dense(t0, buf);
                let g0 = value(buf, t0, which);
                if g0 <= 0.0 {
                    continue;
                }
                let te = locate_root(t0, t1, g0, g1, 1e-9, |t| {
                    stepper.dense(t, buf);
                    value(buf, t, which)
                });
                if switch.is_none_or(|(t, _)| te < t) {
                    switch = Some((te, which));
                }
            }
        }
        if let (Some((ts, _)), Some((te, _))) = (switch, first) {
            if ts < te {
                first = None;
            }
        }
        let t_upto = switch
            .map_or(t1, |(ts, _)| ts)
            .min(first.map_or(t1, |(te, _)| te));
        lifts.retain(|&(te, _)| te <= t_upto);
        lifts.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (te, which) in lifts {
            let (k, side) = events.lift(which);
            self.log.push(Event {
                time: te,
                what: format!("wheel lift: axle {}, {side} side", self.labels[k]),
            });
        }
        Ok(Step {
            t1,
            stop: first,
            switch,
            limit,
        })
    }

    /// The ABS sample due at the integrator's time, if any (`abs.rs`): every channel reads
    /// its slip and demand from the model at the state, sets its cap for the next cycle, and
    /// the integrator restarts on the new caps. A channel's first regulation is logged.
    fn abs_sample(&mut self) {
        let Some(abs) = &self.model.abs else {
            return;
        };
        let t = self.stepper.t();
        if abs.next_sample() - t > 1e-12 * t.abs().max(1.0) {
            return;
        }
        let mut y = std::mem::take(&mut self.buf);
        y.copy_from_slice(self.stepper.y());
        self.model.evaluate(t, &y, &mut self.rates);
        let model = &mut self.model;
        let mut abs = model.abs.take().expect("checked above");
        let spin = model.layout.spin;
        let first = abs.sample(|h| {
            let hub = &model.driveline.hubs[h];
            let wheels = &hub.wheels[..hub.n_wheels];
            let vx = wheels
                .iter()
                .map(|&w| model.wheels.state[w].slip.vx)
                .sum::<f64>()
                / wheels.len() as f64;
            Reading {
                slip: (vx - y[spin + h] * hub.radius) / vx.abs().max(SLIP_FLOOR),
                speed: vx,
                demand: model.hub_brake_demand[h],
            }
        });
        for h in first {
            let hub = &model.driveline.hubs[h];
            let k = model.combination.units[..hub.unit]
                .iter()
                .map(|u| u.axles.len())
                .sum::<usize>()
                + hub.axle;
            let side = match hub.side {
                Some(side) => format!("{side:?} side").to_lowercase(),
                None => "both sides".into(),
            };
            self.log.push(Event {
                time: t,
                what: format!("ABS regulating: axle {}, {side}", self.labels[k]),
            });
        }
        model.abs = Some(abs);
        self.buf = y;
        self.stepper.restart(&mut self.model);
    }

    /// After a step without a stop: past an input breakpoint, restarts the integrator (the
    /// input jumps there).
    pub fn finish(&mut self, step: &Step) {
        // A direction change: the combination has come to rest (or nearly) while the speed
        // controller asks for the other direction; traction, braking and the hubs' resistance
        // turn round with it.
        let u = self.stepper.y()[self.model.n + 2];
        let dir = self.model.direction;
        if step.switch.is_none()
            && self.model.asks_other_direction(step.t1)
            && u * dir <= DIRECTION_CHANGE_SPEED
        {
            self.set_direction(-dir);
            self.events.armed = false;
            self.log.push(Event {
                time: step.t1,
                what: format!(
                    "direction of travel changed: now {} at {:.3} m/s",
                    if dir > 0.0 { "backwards" } else { "forwards" },
                    u
                ),
            });
            self.stepper.restart(&mut self.model);
            return;
        }
        if let (Some((te, which)), Some(p)) = (step.switch, &self.model.powertrain) {
            // Gear change, lock-up or slip: a new mode from the state at the switch.
            let mut y = std::mem::take(&mut self.buf);
            self.stepper.dense(te, &mut y);
            let before = self.model.mode;
            let hub = self.model.driven_hub_speed(&y);
            // The clutch's torque now: the hubs' share of the driveline torque back through the
            // gears (where a shift's torque ramp starts).
            let g = before.gear;
            let clutch = self.model.driveline_torque.re() / (p.ratio(g) * p.efficiency(g));
            let after = p.switch(before, which, te, hub, clutch);
            if after.phase.clutch_closed() && !before.phase.clutch_closed() {
                y[self.model.layout.engine] = p.ratio(after.gear) * hub;
            }
            let what = match (before.phase, after.phase) {
                (Phase::Launch { .. }, _) => format!("clutch locked in gear {}", after.gear + 1),
                (_, Phase::Unload { up, .. }) => format!(
                    "torque ramping down for a shift {} from gear {} at {:.0} rpm",
                    if up { "up" } else { "down" },
                    before.gear + 1,
                    y[self.model.layout.engine] / crate::powertrain::RPM
                ),
                (Phase::Engage { .. }, Phase::Locked) => {
                    format!("torque back up in gear {}", after.gear + 1)
                }
                (Phase::Shift { .. }, Phase::Launch { .. }) => {
                    format!("gear {} engaged, clutch slipping", after.gear + 1)
                }
                (Phase::Shift { .. }, _) => format!("gear {} engaged", after.gear + 1),
                (_, Phase::Shift { .. }) => format!(
                    "shift {} from gear {} to {} at {:.0} rpm",
                    if after.gear > before.gear {
                        "up"
                    } else {
                        "down"
                    },
                    before.gear + 1,
                    after.gear + 1,
                    y[self.model.layout.engine] / crate::powertrain::RPM
                ),
                _ => format!("clutch slips: engine below idle in gear {}", after.gear + 1),
            };
            self.log.push(Event { time: te, what });
            self.model.mode = after;
            self.stepper.init(&mut self.model, te, &y);
            self.buf = y;
            return;
        }
        let at_break = self.breaks.get(self.next_break) == Some(&step.limit);
        if step.t1 >= step.limit && at_break {
            self.next_break += 1;
            self.model.input_time_limit = self
                .breaks
                .get(self.next_break)
                .copied()
                .unwrap_or(f64::INFINITY);
            self.stepper.restart(&mut self.model);
        }
    }

    /// Sets the direction of travel (±1) of the model and of the stop event.
    pub(crate) fn set_direction(&mut self, direction: f64) {
        self.model.direction = direction;
        self.events.direction = direction;
    }

    /// Whether the stop event is armed (`Events::armed`).
    pub(crate) fn stop_armed(&self) -> bool {
        self.events.armed
    }

    /// Arms or disarms the stop event (a restored state).
    pub(crate) fn set_stop_armed(&mut self, armed: bool) {
        self.events.armed = armed;
    }

    /// Why a run ends at the stop event `which`, with the state at the event in `y`.
    pub fn stop_reason(&self, which: usize, y: &[f64]) -> StopReason {
        let n = self.model.n;
        if which < n - 1 {
            // Who swung: compare the heading change of the units either side of the hinge.
            let heading = |i: usize| y[2] + self.model.pose.psi[i];
            let (front, rear) = (heading(which).abs(), heading(which + 1).abs());
            if front > rear {
                StopReason::Jackknife {
                    hinge: which + 1,
                    limit: self.events.limits[which],
                }
            } else {
                StopReason::TrailerSwing {
                    hinge: which + 1,
                    limit: self.events.limits[which],
                }
            }
        } else if which == n - 1 {
            StopReason::Stopped {
                speed: self.stop_speed,
            }
        } else {
            let (k, side) = self.events.lift(which);
            StopReason::WheelLift {
                detail: format!("axle {}, {side} side", self.labels[k]),
            }
        }
    }

    /// Tyre saturation, wheel lock and wheel spin at time `t`, from the friction use of the
    /// last evaluation (`friction_use`): each logged once per episode, until the tyre has
    /// recovered.
    pub fn check_wheels(&mut self, t: f64, friction_use: &[f64]) {
        let model = &self.model;
        for (w, flags) in self.saturated.iter_mut().enumerate() {
            let use_ = friction_use[w];
            let kappa = model.wheels.state[w].slip.slip_ratio;
            // Along the direction of travel: backwards a locked wheel has κ = +1.
            let along = kappa * model.direction;
            let name = &model.combination.wheels[w].name;
            // A tyre held at its peak by ABS is not reported as saturated: the regulation is.
            let regulated = model
                .abs
                .as_ref()
                .is_some_and(|a| a.regulating(model.driveline.hub_of_wheel[w]));
            let checks = [
                (use_ >= SATURATION && !regulated, use_ < 0.9),
                (along <= -0.9, along > -0.5),
                (along >= 0.5, along < 0.2),
            ];
            for (kind, (flag, (on, off))) in flags.iter_mut().zip(checks).enumerate() {
                if on && !*flag {
                    *flag = true;
                    let what = match kind {
                        0 => format!(
                            "tyre saturation: wheel {name} at {:.0} % of its friction",
                            100.0 * use_
                        ),
                        1 => format!("wheel lock: wheel {name} (slip {kappa:.2})"),
                        _ => format!("wheel spin: wheel {name} (slip {kappa:.2})"),
                    };
                    self.log.push(Event { time: t, what });
                } else if off {
                    *flag = false;
                }
            }
        }
    }

    /// The wheel-lift flags (which sides are up), for save and restore.
    pub fn lifted(&self) -> &[bool] {
        &self.lifted
    }

    /// Restores the wheel-lift flags saved by [`Core::lifted`].
    pub fn set_lifted(&mut self, lifted: &[bool]) {
        self.lifted.copy_from_slice(lifted);
    }
}

/// The stepping loop of [`simulate`]: steps onto input breakpoints, samples on a fixed grid
/// from the dense output, and locates events on the dense output: articulation limit and stop
/// speed end the run; wheel lift is recorded (or ends it with `stop_on_wheel_lift`).
fn run(core: &mut Core, settings: &Settings, sink: Option<Sink<'_>>) -> Trajectory {
    let end = settings.duration;
    let dt = settings.output_interval;
    let mut recorder = Recorder::new(&core.model, sink);
    let mut k_sample = 1usize;
    let mut stop = StopReason::EndTime;
    let mut stop_time = end;
    let y0 = core.stepper.y().to_vec();
    if let Err(s) = recorder.record(&mut core.model, 0.0, &y0) {
        stop = s;
        stop_time = 0.0;
    }
    // A fixed step beyond RK4's stability for the run's damped modes gives a run that stays
    // finite and means nothing: checked at the start, and again each time the speed has
    // halved since the last check (the wheels' modes stiffen as the speed falls).
    let vx = core.model.combination().n_units() + 2;
    let mut checked_speed = y0[vx].abs();
    if let (Method::Rk4 { h }, StopReason::EndTime) = (settings.method, &stop) {
        if let Some(s) = rk4_unstable(core, &y0, h) {
            stop = s;
            stop_time = core.t();
        }
    }
    let mut buf = vec![0.0; y0.len()];
    while matches!(stop, StopReason::EndTime) && core.t() < end {
        let step = match core.step(end) {
            Ok(s) => s,
            Err((s, t)) => {
                stop = s;
                stop_time = t;
                break;
            }
        };
        let t_upto = step.upto();
        while (k_sample as f64) * dt <= t_upto + 1e-12 * end.max(1.0) {
            let ts = (k_sample as f64 * dt).min(end);
            core.stepper.dense(ts, &mut buf);
            if let Err(s) = recorder.record(&mut core.model, ts, &buf) {
                stop = s;
                stop_time = ts;
                break;
            }
            k_sample += 1;
            core.check_wheels(ts, &recorder.friction_use);
        }
        if !matches!(stop, StopReason::EndTime) {
            break;
        }
        if let Method::Rk4 { h } = settings.method {
            let v = core.stepper.y()[vx].abs();
            if v < 0.5 * checked_speed && v > RK4_CHECK_MIN_SPEED {
                checked_speed = v;
                let y = core.stepper.y().to_vec();
                if let Some(s) = rk4_unstable(core, &y, h) {
                    stop = s;
                    stop_time = core.t();
                    break;
                }
            }
        }
        if let Some((te, which)) = step.stop {
            core.stepper.dense(te, &mut buf);
            if let Err(s) = recorder.record(&mut core.model, te, &buf) {
                stop = s;
                stop_time = te;
                break;
            }
            stop = core.stop_reason(which, &buf);
            stop_time = te;
            break;
        }
        core.finish(&step);
    }
    if matches!(stop, StopReason::EndTime) && recorder.last_t < end - 1e-12 {
        let y = core.stepper.y().to_vec();
        if let Err(s) = recorder.record(&mut core.model, end, &y) {
            stop = s;
            stop_time = end;
        }
    }
    let mut log = std::mem::take(&mut core.log);
    if !matches!(stop, StopReason::EndTime) {
        log.push(Event {
            time: stop_time,
            what: stop.to_string(),
        });
    }
    let stepper = &core.stepper;
    let n_steps = core.n_steps;
    Trajectory {
        samples: recorder.samples,
        columns: recorder.columns,
        stop,
        stop_time,
        events: log,
        n_rhs: stepper.n_rhs(),
        n_steps,
    }
}
