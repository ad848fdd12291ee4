//! The right-hand side's model: the vehicle, its inputs and all working memory, built once per
//! run; its accessors, the state's layout and initial value, and the linearisation's
//! responses. The evaluation itself is in `rhs.rs`.

use super::follower::Follower;
use super::inputs::{External, Inputs};
use super::settings::Settings;
use super::state::{Layout, StateKind};
use crate::abs::{set_points, Abs};
use crate::chain::{zero, Motion, Pose, Vec2, MAX_DOF, MAX_UNITS, V2};
use crate::drive::{BrakeApplication, Driveline};
use crate::driver::reverse::ReverseLaw;
use crate::driver::{DriverOutput, SpeedControl, SpeedController, SteerInput};
use crate::dynamics::{Dynamics, UnitLoad};
use crate::forces::WheelForces;
use crate::kinematics::KinematicChain;
use crate::loads::{LoadCorrection, LoadSolve, LoadTransfer, UnitForces};
use crate::powertrain::{Flow, Mode, Phase, Powertrain};
use crate::road::Road;
use crate::roll::DynamicRoll;
use crate::scalar::Scalar;
use crate::vehicle::spec::{LongitudinalForces, WheelModel};
use crate::vehicle::{Combination, SelfSteering, Steering};
use crate::wheel_slip::QuasiStatic;

/// The right-hand side: the vehicle, its inputs and all working memory. `T` is the number
/// type of the state ([`Scalar`]): `f64` to simulate, [`crate::scalar::Dual`] for the exact
/// Jacobian of the linearisation.
#[derive(Debug, Clone)]
pub struct Model<T = f64> {
    pub(super) n: usize,
    pub(super) layout: Layout,
    pub(super) dynamics: Dynamics,
    pub(super) wheels: WheelForces<T>,
    pub(super) transfer: LoadTransfer,
    /// Dynamic roll (`roll.rs`), or `None`: the quasi-static transfer of `transfer`.
    pub(super) roll_dynamics: Option<DynamicRoll>,
    pub(super) driveline: Driveline,
    pub(super) combination: Combination,
    pub(super) steer_input: SteerInput,
    pub(super) speed: SpeedController,
    pub(super) load_solve: LoadSolve,
    pub(super) total_mass: f64,
    /// Per brake application, the full torque on every hub \[N·m\].
    pub(super) brakes: Vec<(BrakeApplication, Vec<f64>)>,
    /// A deceleration demand follows the axle loads of the moment (`brake_distribution =
    /// "load_sensing"`), not the static ones.
    pub(super) load_sensing: bool,
    /// Inputs are evaluated no later than this (the left limit at the next breakpoint).
    pub(super) input_time_limit: f64,
    /// The speed controller is released from this time on (first brake application) \[s\].
    pub(super) release_time: f64,
    pub(super) follower: Option<Follower>,
    /// The reversing driver, its reference point's station on the last unit (relative to
    /// that unit's centre of gravity) and the point at t = 0 (the path's origin) \[m\].
    pub(super) reverser: Option<(ReverseLaw, f64, Vec2)>,
    /// Articulation angles at t = 0 \[rad\].
    pub(super) initial_articulation: Vec<f64>,
    /// Direction of travel: +1 forwards, −1 backwards (a run that starts reversing, or starts
    /// at rest with a negative target). Traction is torque that way, braking against it, and
    /// the hubs' resistance opposes rolling that way.
    pub(super) direction: f64,
    /// Station of the driver-steered axle of the towing unit, if any \[m\].
    pub(super) steer_axle_x: Option<f64>,
    /// Self-steering axles: their law and their wheels.
    pub(super) castors: Vec<(SelfSteering, Vec<usize>)>,
    /// Road-wheel angle of each self-steering axle in this evaluation (0 while locked).
    pub(super) castor_angle: Vec<T>,
    pub(super) driver_out: DriverOutput,
    /// Reference point of the last evaluation, world frame \[m\].
    pub(super) driver_point: Vec2,
    /// Added to the steer input's angle (the linearisation's derivative along δ) \[rad\].
    pub(super) steer_offset: T,
    pub(super) road: Road,
    /// The road is level everywhere (no gravity in the plane, no normal share to apply).
    pub(super) flat: bool,
    /// Per unit: how far its centre of gravity starts behind the path follower's reference
    /// point \[m\] (its station on the road is the follower's less this).
    pub(super) road_offset: [f64; MAX_UNITS],
    /// Per unit: in-plane gravity per unit mass, tractor frame \[m/s²\] (zero on a level road).
    pub(super) gravity: [V2<T>; MAX_UNITS],
    /// Per unit: the share of its weight normal to the road \[-\].
    pub(super) normal: [f64; MAX_UNITS],
    /// Per unit: the road's left, tractor frame (on a rough road).
    pub(super) road_left: [V2<T>; MAX_UNITS],
    /// Per axle: the road's roll angle under it φ_r \[rad\] and its rate \[rad/s\]
    /// (`roughness.rs`; zero on a smooth road).
    pub(super) road_roll: Vec<f64>,
    pub(super) road_roll_rate: Vec<f64>,
    /// Per axle: that push's lateral part in the unit's frame \[N\].
    pub(super) road_push: Vec<T>,
    /// Engine, clutch and gearbox, if the vehicle has them.
    pub(super) powertrain: Option<Powertrain>,
    /// The powertrain's gear and phase: held through a step, switched between steps by
    /// [`Core`] at located events.
    pub(crate) mode: Mode,
    /// The powertrain's torques in the last evaluation.
    pub(super) flow: Flow,
    /// The gearbox stays in its start gear ([`Settings::hold_start_gear`]).
    pub(super) gear_held: bool,
    /// Anti-lock braking, with [`Settings::abs`] on a vehicle that has it.
    pub(crate) abs: Option<Abs>,
    /// Per hub: the brake torque asked for before ABS in the last evaluation \[N·m\].
    pub(super) hub_brake_demand: Vec<f64>,
    /// Engine torque with the clutch locked, with its derivatives \[N·m\].
    pub(super) engine_torque: T,
    /// Torque the powertrain delivers to all driven hubs together in the last evaluation
    /// \[N·m\].
    pub(super) driveline_torque: T,
    /// Mean rolling radius of the driven hubs \[m\].
    pub(super) drive_radius: f64,
    /// The speed controller's integral at t = 0 \[m\].
    pub(super) initial_integral: f64,
    // Results of the last evaluation.
    pub(super) pose: Pose<T>,
    pub(super) motion: Motion<T>,
    pub(super) loads: [UnitLoad<T>; MAX_UNITS],
    pub(super) steer: Vec<T>,
    pub(super) fz: Vec<T>,
    pub(super) friction: Vec<f64>,
    pub(super) rolling_speed: Vec<T>,
    /// Longitudinal force at each contact with `longitudinal_forces = "applied"` \[N\]
    /// (`None`: forces from wheel spin).
    pub(super) applied: Option<Vec<T>>,
    pub(super) deflection_rate: Vec<T>,
    pub(super) hub_drive: Vec<T>,
    pub(super) hub_brake: Vec<T>,
    pub(super) axle_fy: Vec<T>,
    pub(super) axle_load: Vec<T>,
    pub(super) axle_transfer: Vec<T>,
    pub(super) qs_load: Vec<T>,
    pub(super) qs_transfer: Vec<T>,
    pub(super) roll: [T; MAX_UNITS],
    pub(super) unit_forces: [UnitForces<T>; MAX_UNITS],
    pub(super) acc: [V2<T>; MAX_UNITS],
    pub(super) coupling: [V2<T>; MAX_UNITS],
    pub(super) q: [T; MAX_DOF],
    pub(super) sdot: [T; MAX_DOF],
    /// The factorised mass matrix of this evaluation's state, which its load passes share.
    pub(super) mass: crate::dynamics::FactoredMass<T>,
    pub(super) delta: T,
    pub(super) drive_force: T,
    pub(super) singular: bool,
    /// Model Exchange: per hub, whether it is held at rest by its resisting torque — a
    /// discrete state switched at events (`discrete.rs`); `None`: the integrators' own
    /// runs, where [`crate::drive::spin_acceleration`] switches on the spin itself.
    pub(crate) held: Option<Vec<bool>>,
    /// Quasi-static wheels' working memory (`wheel_slip.rs`); `None`: the hubs spin.
    pub(super) quasi_static: Option<QuasiStatic<T>>,
    /// Why this run cannot be done with its wheel model (`wheel_slip::refusal`).
    pub(crate) wheel_refusal: Option<String>,
    /// Inputs set from outside ([`External`]).
    pub(super) external: External,
    /// Whether any wheel's steer angle is set from outside.
    pub(super) external_wheel_steer: bool,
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
        let castors = self_steering_axles(combination);
        let roll_dynamics = (settings.roll.unwrap_or(combination.spec.roll)
            == crate::vehicle::spec::RollModel::Dynamic)
            .then(|| DynamicRoll::new(combination));
        let zero = T::of(0.0);
        let follower = inputs
            .driver
            .as_ref()
            .map(|f| Follower::new(combination, f));
        let dynamics = Dynamics::of(combination);
        let reverser = inputs
            .reverse
            .as_ref()
            .map(|law| reverser(&dynamics, law, &inputs.initial_articulation));
        let road_offset = road_offsets(&dynamics, follower.as_ref());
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
        let wheels = wheel_forces(combination, settings);
        let abs = if settings.abs {
            anti_lock(combination, &driveline, &wheels, settings.friction_scale())
        } else {
            None
        };
        Model {
            n,
            layout: Layout::new(
                n,
                nh,
                nw,
                na,
                castors.len(),
                powertrain.is_some(),
                roll_dynamics.as_ref().map_or(0, DynamicRoll::n_states),
            ),
            roll_dynamics,
            dynamics,
            wheels,
            steer_input: inputs.steer.clone(),
            speed: match combination.speed_law {
                Some(law) => inputs.speed.with_law(law),
                None => inputs.speed,
            },
            load_solve: load_solve_of(combination, settings),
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
            road_left: [[zero; 2]; MAX_UNITS],
            road_roll: vec![0.0; na],
            road_roll_rate: vec![0.0; na],
            road_push: vec![zero; na],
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
            fz: static_wheel_loads(combination),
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
            mass: crate::dynamics::FactoredMass::default(),
            delta: zero,
            drive_force: zero,
            singular: false,
            held: None,
            quasi_static: QuasiStatic::of(combination, settings, nh),
            wheel_refusal: crate::wheel_slip::refusal(combination, inputs, settings),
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
        if self.roll_dynamics.is_some() {
            k.extend((0..self.transfer.n_axles()).map(StateKind::TyreRoll));
        } else {
            k.extend((0..self.transfer.n_axles()).map(StateKind::LoadTransfer));
        }
        k.extend((0..self.castors.len()).map(StateKind::AxleSteer));
        k.extend([StateKind::Driver; 3]);
        if self.powertrain.is_some() {
            k.push(StateKind::EngineSpeed);
        }
        if let Some(r) = &self.roll_dynamics {
            for b in 0..r.n_bodies() {
                k.extend([StateKind::BodyRoll(b), StateKind::BodyRollRate(b)]);
            }
            k.extend((0..self.transfer.n_axles()).map(StateKind::AxleRollRate));
        }
        debug_assert_eq!(k.len(), l.len);
        k
    }

    /// Name (with its unit) and nominal magnitude of every entry of the state vector, for a
    /// solver outside that holds the state (`docs/cosimulation.md`, Model Exchange): the
    /// nominal is the size at which the entry's absolute tolerance is the relative one.
    pub fn state_names(&self) -> Vec<(String, f64)> {
        let labels = super::recorder::axle_labels(&self.combination);
        let hub = |h: usize| {
            let hub = &self.driveline.hubs[h];
            let side = match hub.side {
                Some(crate::vehicle::Side::Left) => "_l",
                Some(crate::vehicle::Side::Right) => "_r",
                None => "",
            };
            format!(
                "{}_a{}{side}",
                self.combination.units[hub.unit].name,
                hub.axle + 1
            )
        };
        let mut out = Vec::with_capacity(self.layout.len);
        let mut driver = 0;
        for (i, kind) in self.state_kinds().into_iter().enumerate() {
            let entry = match kind {
                StateKind::Position => (format!("{}_m", ["x", "y"][i]), 100.0),
                StateKind::Heading => ("psi_rad".into(), 1.0),
                StateKind::Articulation(j) => (format!("phi{j}_rad"), 0.1),
                StateKind::ForwardSpeed => ("u_m_s".into(), 10.0),
                StateKind::LateralSpeed => ("v_m_s".into(), 1.0),
                StateKind::YawRate => ("r_rad_s".into(), 0.1),
                StateKind::ArticulationRate(j) => (format!("phi{j}_rate_rad_s"), 0.1),
                StateKind::SpeedIntegral => ("speed_error_integral_m".into(), 1.0),
                StateKind::WheelSpin(h) => (format!("hub_{}_omega_rad_s", hub(h)), 10.0),
                StateKind::TyreDeflection(w) => {
                    let along = if i == self.layout.deflection + 2 * w {
                        "x"
                    } else {
                        "y"
                    };
                    let name = &self.combination.wheels[w].name;
                    (format!("wheel_{name}_deflection_{along}_m"), 1e-3)
                }
                StateKind::AxleLoad(k) => (format!("axle_{}_load_n", labels[k]), 1e4),
                StateKind::LoadTransfer(k) | StateKind::TyreRoll(k) => {
                    (format!("axle_{}_transfer_n", labels[k]), 1e4)
                }
                StateKind::AxleSteer(k) => {
                    let wheel = &self.combination.wheels[self.castors[k].1[0]];
                    let unit = &self.combination.units[wheel.unit].name;
                    (format!("axle_{unit}_a{}_castor_rad", wheel.axle + 1), 0.01)
                }
                StateKind::Driver => {
                    driver += 1;
                    match driver {
                        1 => ("driver_station_m".into(), 100.0),
                        2 => ("driver_error_integral_m_s".into(), 1.0),
                        _ => ("driver_steer_rad".into(), 0.01),
                    }
                }
                StateKind::EngineSpeed => ("engine_speed_rad_s".into(), 100.0),
                StateKind::BodyRoll(b) => (format!("roll_body{b}_rad"), 0.01),
                StateKind::BodyRollRate(b) => (format!("roll_body{b}_rate_rad_s"), 0.1),
                StateKind::AxleRollRate(k) => (format!("axle_{}_roll_rate_rad_s", labels[k]), 0.1),
            };
            out.push(entry);
        }
        out
    }

    /// The driver's states (path station, ∫e, road-wheel angle) when a path-following or
    /// reversing driver steers: its law works on the values only, so their rates carry no
    /// derivatives in dual numbers.
    pub fn driver_states(&self) -> Option<std::ops::Range<usize>> {
        let l = self.layout;
        (self.follower.is_some() || self.reverser.is_some()).then_some(l.driver..l.engine)
    }

    /// Copies the discrete state and the inputs set from outside into `other`, a model of the
    /// same vehicle, inputs and settings in another number type: the powertrain's mode, the
    /// ABS caps, the direction of travel, the input breakpoint, the external inputs, the
    /// speed controller's mode and the friction under every wheel.
    pub fn copy_discrete_to<U: Scalar>(&self, other: &mut Model<U>) {
        other.mode = self.mode;
        other.abs.clone_from(&self.abs);
        other.direction = self.direction;
        other.input_time_limit = self.input_time_limit;
        other.set_external_from(&self.external);
        other.speed.control = self.speed.control;
        other.friction.copy_from_slice(&self.friction);
        other.held.clone_from(&self.held);
    }

    /// Which states these inputs and settings never change (their rate is identically zero):
    /// deflections of tyres without relaxation, the load states unless the loads lag, the
    /// driver's states without a path follower, the speed integral when rolling freely or
    /// under a P law, the wheel spins (and longitudinal deflections) when the longitudinal
    /// forces are applied or the wheels are quasi-static.
    pub fn frozen_states(&self) -> Vec<bool> {
        let l = self.layout;
        let mut frozen = vec![false; l.len];
        // The speed integral moves nothing when rolling freely or under a P law (k_i = 0).
        frozen[l.integral] =
            matches!(self.speed.control, SpeedControl::FreeRolling) || self.speed.ki == 0.0;
        let no_spin = self.applied.is_some() || self.quasi_static.is_some();
        frozen[l.spin..l.deflection].fill(no_spin);
        for w in 0..self.wheels.len() {
            let (long, lat) = self.wheels.relaxes(w);
            frozen[l.deflection + 2 * w] = !long || self.quasi_static.is_some();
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
}

/// The load model of a run: its setting, else the vehicle file's, else the default.
fn load_solve_of(combination: &Combination, settings: &Settings) -> LoadSolve {
    settings
        .loads
        .or(combination.load_model)
        .unwrap_or_default()
}

/// The wheels' workspace, its load correction linearised where the run's load model asks for
/// it and the wheels spin (a quasi-static wheel solves its slip again at the corrected loads).
fn wheel_forces<T: Scalar>(combination: &Combination, settings: &Settings) -> WheelForces<T> {
    let mut wheels = WheelForces::new(combination);
    let linearised = matches!(
        load_solve_of(combination, settings),
        LoadSolve::Lagged {
            correction: LoadCorrection::Linearised,
            ..
        }
    );
    let spinning = settings.wheels.unwrap_or(combination.spec.wheels) == WheelModel::Dynamic;
    wheels.linearise_load_correction(linearised && spinning);
    wheels
}

/// The direction of travel of a run (+1 forwards, −1 backwards): backwards when it starts
/// reversing, or starts at rest under a negative target speed.
pub(super) fn travel_direction(inputs: &Inputs) -> f64 {
    let target = inputs.speed.control.target(0.0).unwrap_or(0.0);
    if inputs.initial_speed < 0.0 || (inputs.initial_speed == 0.0 && target < 0.0) {
        -1.0
    } else {
        1.0
    }
}

/// Every self-steering axle of `c`: its law and its wheels.
fn self_steering_axles(c: &Combination) -> Vec<(SelfSteering, Vec<usize>)> {
    let mut castors = Vec::new();
    for (i, u) in c.units.iter().enumerate() {
        for (k, a) in u.axles.iter().enumerate() {
            if let Steering::SelfSteering(law) = a.steering {
                let wheels = (0..c.wheels.len())
                    .filter(|&w| c.wheels[w].unit == i && c.wheels[w].axle == k)
                    .collect();
                castors.push((law, wheels));
            }
        }
    }
    castors
}

/// The reversing driver with its reference point's station on the last unit and the point
/// at t = 0 (the path's origin, from the initial articulation) \[m\].
fn reverser(
    dynamics: &Dynamics,
    law: &ReverseLaw,
    articulation: &[f64],
) -> (ReverseLaw, f64, Vec2) {
    let n = dynamics.chain().n_units();
    let last = n - 1;
    let x = law.chain.axle[last];
    let mut start = Pose::<f64>::default();
    let mut phi = vec![0.0; n - 1];
    for (p, a) in phi.iter_mut().zip(articulation) {
        *p = *a;
    }
    dynamics.chain().pose(&phi, &mut start);
    (law.clone(), x, start.point(last, [x, 0.0]))
}

/// Per unit: how far its centre of gravity starts behind the path follower's reference point
/// \[m\] (zero without a follower).
fn road_offsets(dynamics: &Dynamics, follower: Option<&Follower>) -> [f64; MAX_UNITS] {
    let mut road_offset = [0.0; MAX_UNITS];
    if let Some(f) = follower {
        let n = dynamics.chain().n_units();
        let mut straight = Pose::<f64>::default();
        dynamics.chain().pose(&vec![0.0; n - 1], &mut straight);
        for (i, o) in road_offset.iter_mut().enumerate().take(n) {
            *o = f.origin[0] - straight.com[i][0];
        }
    }
    road_offset
}

/// Anti-lock braking on the hubs of `c` fitted with it (`abs.rs`), its set points from each
/// hub's tyres on a road of friction scale `friction_scale`; `None` if no hub has it.
fn anti_lock<T: Scalar>(
    c: &Combination,
    driveline: &Driveline,
    wheels: &WheelForces<T>,
    friction_scale: f64,
) -> Option<Abs> {
    let fitted: Vec<bool> = driveline
        .hubs
        .iter()
        .map(|h| c.units[h.unit].axles[h.axle].abs)
        .collect();
    let peaks: Vec<(f64, f64)> = driveline
        .hubs
        .iter()
        .map(|h| set_points(wheels, c, h, friction_scale))
        .collect();
    Abs::new(driveline, &fitted, &peaks)
}

/// Every wheel's static load \[N\]: the loads before the first evaluation.
fn static_wheel_loads<T: Scalar>(combination: &Combination) -> Vec<T> {
    combination
        .wheels
        .iter()
        .map(|w| T::of(w.static_load))
        .collect()
}
