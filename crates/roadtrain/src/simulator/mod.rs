//! The stepping simulator: a combination driven from outside one communication step at a
//! time, for a controller in the loop, a co-simulation unit or a test bench
//! (`docs/cosimulation.md`).
//!
//! [`Simulator::set_input`] sets an input channel, [`Simulator::advance_to`] integrates to
//! the next communication point, [`Simulator::outputs`] gives the outputs there under the
//! names and units of the CSV columns, and [`Simulator::state`] / [`Simulator::set_state`]
//! save and restore everything the future depends on. Inputs are held constant between
//! communication points (zero-order hold); the integrator restarts at every point, so a
//! changed input acts from there on. It is the same stepping core as
//! [`crate::sim::simulate`] (`sim::Core`): the same steps, the same events (jackknife,
//! trailer swing, stop, wheel lift, tyre saturation, wheel lock and spin, divergence),
//! located inside the step where they happen.

mod exchange;

use std::fmt;

use crate::driver::{SpeedControl, SteerInput};
use crate::sim::{Core, External, Inputs, Model, Recorder, Settings, Sink};
use crate::trajectory::{Column, Event, StopReason, Trajectory};
use crate::vehicle::{Combination, Steering};

pub use self::exchange::Update;

/// Largest road-wheel angle an input may ask for, driver's or towed axle's \[rad\] (45°, the
/// path follower's lock).
pub const STEER_LOCK: f64 = std::f64::consts::FRAC_PI_4;

/// Largest drive or brake torque an input may ask for on one wheel \[N·m\].
pub const MAX_WHEEL_TORQUE: f64 = 1.0e6;

/// The most simulated time one [`Simulator::advance_to`] or [`Simulator::step`] call covers
/// \[s\]: a host's call always returns (`advance_to(1e308)` ran for ever).
pub const MAX_ADVANCE: f64 = 3600.0;

/// The range of a road-friction scale input \[-\].
pub const MU_SCALE_RANGE: (f64, f64) = (0.01, 3.0);

/// Largest target speed \[m/s\] (250 km/h).
pub const MAX_TARGET_SPEED: f64 = 250.0 / 3.6;

/// Largest reversing target speed \[m/s\] (25 km/h): a negative target backs the
/// combination (it changes direction at standstill, `docs/driver.md`).
pub const MAX_REVERSE_SPEED: f64 = 25.0 / 3.6;

/// What an input channel acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Target {
    /// The driver's road-wheel angle.
    Steer,
    /// The driver's steering-wheel angle, through the ratio.
    SteeringWheel,
    /// The speed controller's target.
    Speed,
    /// The speed controller on (1) or off (0).
    SpeedControllerOn,
    /// A wheel's drive torque.
    Drive(usize),
    /// A wheel's brake torque.
    Brake(usize),
    /// A wheel's road-friction scale.
    Mu(usize),
    /// The road-wheel angle of a towed axle (unit, axle).
    AxleSteer(usize, usize),
}

/// An input channel: its name (with the unit in it), unit and what it means.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Name, e.g. `wheel_semitrailer_a1_l_brake_torque_n_m`.
    pub name: String,
    /// SI unit.
    pub unit: &'static str,
    /// What it sets, and what holds while it is not set.
    pub description: String,
    target: Target,
}

/// A bad call: an unknown channel, a value out of range, a step backwards, a run that has
/// ended. The message names the channel or the call and the rule.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatorError(pub String);

impl fmt::Display for SimulatorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SimulatorError {}

/// How a simulator starts.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatorSettings {
    /// Forward speed at t = 0, straight running \[m/s\]; the speed controller holds it until
    /// told otherwise.
    pub initial_speed: f64,
    /// The road's friction as a multiple of the dry road's, μ / [`crate::DRY_ROAD_FRICTION`]
    /// \[-\] (1: μ = 0.8; each wheel's `mu_scale` input multiplies it).
    pub mu_scale: f64,
    /// Steering ratio (steering-wheel angle / road-wheel angle) \[-\]: with it, the channel
    /// `steering_wheel_rad` is offered.
    pub steering_ratio: Option<f64>,
    /// The driver's open-loop road-wheel angle while `steer_rad` is not set (a function of
    /// time, as `simulate` takes it; default straight ahead).
    pub steer: SteerInput,
    /// The run's settings: integrator, jackknife limit, stop speed, load model, wheel lift,
    /// ABS. Their `duration` is the latest time the simulator may reach \[s\].
    pub run: Settings,
    /// The road's grade and cross-slope (default level).
    pub road: crate::road::Road,
}

impl SimulatorSettings {
    /// At `initial_speed` \[m/s\], friction scale 1, no steering ratio, the run defaults of
    /// [`Settings::new`] with no end time and no step budget.
    pub fn new(initial_speed: f64) -> Self {
        let mut run = Settings::new(f64::INFINITY);
        run.step_budget = usize::MAX;
        SimulatorSettings {
            initial_speed,
            mu_scale: 1.0,
            steering_ratio: None,
            steer: SteerInput::Constant { angle: 0.0 },
            run,
            road: crate::road::Road::flat(),
        }
    }
}

/// Everything a simulator's future depends on: time, state, the integrator's next step, the
/// inputs and the event flags. Restoring it and stepping again gives the same outputs bit
/// for bit.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatorState {
    t: f64,
    y: Vec<f64>,
    step_size: f64,
    /// The switching stepper's method ([`crate::integrate::Stepper::regime`]).
    regime: u8,
    values: Vec<Option<f64>>,
    lifted: Vec<bool>,
    saturated: Vec<[bool; 3]>,
    n_events: usize,
    stop: Option<(StopReason, f64)>,
    /// The powertrain's gear and phase (a discrete state, switched between steps).
    mode: crate::powertrain::Mode,
    /// The ABS channels' phases and caps and the sample clock (discrete states).
    abs: Option<crate::abs::Abs>,
    /// The direction of travel, ±1 (a discrete state, switched between steps), and whether
    /// the stop event is armed.
    direction: f64,
    stop_armed: bool,
    /// The next input breakpoint and the time the inputs are read up to.
    breaks: (usize, f64),
    /// A solver outside holds the state: the event indicators after the last event update,
    /// and which hubs are held at rest.
    exchange: Option<(Vec<f64>, Option<Vec<bool>>)>,
}

impl SimulatorState {
    /// Its time \[s\].
    pub fn time(&self) -> f64 {
        self.t
    }
}

/// What one [`Simulator::advance_to`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Advance {
    /// The time reached \[s\]: the communication point, or the stop event's time.
    pub time: f64,
    /// The events in this step, in time order.
    pub events: Vec<Event>,
    /// Why the run ended in this step, if it did.
    pub stop: Option<StopReason>,
}

/// A combination driven one communication step at a time.
pub struct Simulator {
    core: Core,
    recorder: Recorder<'static>,
    channels: Vec<Channel>,
    /// The value of every channel, `None` while not set.
    values: Vec<Option<f64>>,
    base_mu: f64,
    /// The speed controller's mode while no channel changes it.
    base_control: SpeedControl,
    steering_ratio: Option<f64>,
    horizon: f64,
    stop: Option<(StopReason, f64)>,
    /// Events of `core.log` already returned by an advance.
    reported: usize,
    /// Outputs at the current time are up to date.
    fresh: bool,
    /// The integrator restarts before the next step (inputs changed, or a restore).
    dirty: bool,
    events_with_stop: Vec<Event>,
    /// Scratch copy of the state.
    y: Vec<f64>,
    /// The inputs as the model takes them, and the friction scale under every wheel.
    external: External,
    mu: Vec<f64>,
    /// The inputs and settings it was built with.
    setup: Box<(Inputs, Settings)>,
    /// The state while a solver outside holds it (Model Exchange).
    exchange: Option<exchange::Exchange>,
}

impl fmt::Debug for Simulator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Simulator")
            .field("combination", &self.core.model.combination().name)
            .field("t", &self.core.t())
            .field("stop", &self.stop)
            .finish()
    }
}

/// The input channels of a combination.
fn channels(c: &Combination, steering_ratio: Option<f64>) -> Vec<Channel> {
    let mut out = vec![Channel {
        name: "steer_rad".into(),
        unit: "rad",
        description: "driver's road-wheel angle, positive to the left; not set: the settings' open-loop steer (straight ahead by default)".into(),
        target: Target::Steer,
    }];
    if let Some(r) = steering_ratio {
        out.push(Channel {
            name: "steering_wheel_rad".into(),
            unit: "rad",
            description: format!(
                "driver's steering-wheel angle, the road-wheel angle × {r}; overrides steer_rad"
            ),
            target: Target::SteeringWheel,
        });
    }
    out.push(Channel {
        name: "target_speed_m_s".into(),
        unit: "m/s",
        description: "the speed controller's target forward speed of the towing unit, negative backwards (the combination changes direction at standstill); not set: the initial speed".into(),
        target: Target::Speed,
    });
    out.push(Channel {
        name: "speed_controller_on".into(),
        unit: "-",
        description: "1: the speed controller drives and brakes to hold the target speed (default); 0: it is off, and only the wheel torques given drive and brake".into(),
        target: Target::SpeedControllerOn,
    });
    for (w, wheel) in c.wheels.iter().enumerate() {
        let n = &wheel.name;
        out.push(Channel {
            name: format!("wheel_{n}_drive_torque_n_m"),
            unit: "N·m",
            description: format!("drive torque on wheel {n}, added to the speed controller's (summed over the wheels of its hub; switch the controller off for this torque alone); not set: 0"),
            target: Target::Drive(w),
        });
        out.push(Channel {
            name: format!("wheel_{n}_brake_torque_n_m"),
            unit: "N·m",
            description: format!("brake torque on wheel {n}, ≥ 0, added to the speed controller's braking (summed over the wheels of its hub; the hub's brake limit holds); not set: 0"),
            target: Target::Brake(w),
        });
        out.push(Channel {
            name: format!("wheel_{n}_mu_scale"),
            unit: "-",
            description: format!("road friction scale under wheel {n}, × the simulator's mu_scale (μ-split, ice patches); not set: 1"),
            target: Target::Mu(w),
        });
    }
    for (i, u) in c.units.iter().enumerate().skip(1) {
        for (k, a) in u.axles.iter().enumerate() {
            if a.steering != Steering::Fixed {
                out.push(Channel {
                    name: format!("axle_{}_a{}_steer_rad", u.name, k + 1),
                    unit: "rad",
                    description: format!("road-wheel angle of {}'s axle {} (active steering), positive to the left; overrides its steering law; not set: the law", u.name, k + 1),
                    target: Target::AxleSteer(i, k),
                });
            }
        }
    }
    out
}

impl Simulator {
    /// A simulator of `combination`, straight running at the settings' initial speed at t = 0,
    /// every input unset.
    pub fn new(
        combination: &Combination,
        settings: &SimulatorSettings,
    ) -> Result<Simulator, SimulatorError> {
        // The initial speed is checked by `with_inputs`.
        let v = settings.initial_speed;
        let (lo, hi) = MU_SCALE_RANGE;
        if !(settings.mu_scale.is_finite() && (lo..=hi).contains(&settings.mu_scale)) {
            return Err(SimulatorError(format!(
                "mu_scale = {}: must lie within {lo} … {hi}",
                settings.mu_scale
            )));
        }
        if let Some(r) = settings.steering_ratio {
            if !(r.is_finite() && (1.0..=100.0).contains(&r)) {
                return Err(SimulatorError(format!(
                    "steering_ratio = {r}: must lie within 1 … 100"
                )));
            }
        }
        let mut run = settings.run;
        run.road_friction = settings.mu_scale * crate::DRY_ROAD_FRICTION;
        let mut inputs = Inputs::new(settings.steer.clone(), SpeedControl::Hold { target: v }, v);
        inputs.road = settings.road.clone();
        let mut sim = Simulator::with_inputs(combination, &inputs, &run)?;
        sim.steering_ratio = settings.steering_ratio;
        sim.channels = channels(combination, settings.steering_ratio);
        sim.values = vec![None; sim.channels.len()];
        Ok(sim)
    }

    /// A simulator of `combination` under `inputs` — a manoeuvre's driver, speed control and
    /// brake applications ([`crate::manoeuvre::Manoeuvre::prepare`]) — with `settings`
    /// (friction, integrator, events; the duration is the latest time it may reach). The
    /// input channels act on top: a set steer angle replaces the driver's, torques add.
    pub fn with_inputs(
        combination: &Combination,
        inputs: &Inputs,
        settings: &Settings,
    ) -> Result<Simulator, SimulatorError> {
        let v = inputs.initial_speed;
        if !(v.is_finite() && (0.0..=MAX_TARGET_SPEED).contains(&v)) {
            return Err(SimulatorError(format!(
                "initial_speed_m_s = {}: must lie within 0 … {MAX_TARGET_SPEED:.2} m/s",
                crate::number::short(v)
            )));
        }
        if let Some(why) = crate::wheel_slip::refusal(combination, inputs, settings) {
            return Err(SimulatorError(why));
        }
        let model: Model = Model::new(combination, inputs, settings);
        let y0 = model.initial_state(v);
        let core = Core::new(combination, inputs, settings, &y0);
        let core_hubs = core.model.driveline().len();
        let recorder = Recorder::last_only(&core.model);
        let channels = channels(combination, None);
        Ok(Simulator {
            values: vec![None; channels.len()],
            channels,
            recorder,
            core,
            base_mu: settings.friction_scale(),
            base_control: inputs.speed.control,
            steering_ratio: None,
            horizon: settings.duration,
            stop: None,
            reported: 0,
            fresh: false,
            dirty: false,
            events_with_stop: Vec::new(),
            external: External::none(core_hubs, combination.wheels.len()),
            mu: vec![1.0; combination.wheels.len()],
            y: y0,
            setup: Box::new((inputs.clone(), *settings)),
            exchange: None,
        })
    }

    /// The input channels.
    pub fn inputs(&self) -> &[Channel] {
        &self.channels
    }

    /// The output columns (names with units, as the CSV's; no values).
    pub fn output_columns(&self) -> &[Column] {
        &self.recorder.columns
    }

    /// The current time \[s\].
    pub fn time(&self) -> f64 {
        self.exchange.as_ref().map_or(self.core.t(), |e| e.t)
    }

    /// Why the run ended, and when, once it has.
    pub fn stopped(&self) -> Option<&(StopReason, f64)> {
        self.stop.as_ref()
    }

    /// Every event so far, in time order.
    pub fn events(&self) -> &[Event] {
        &self.events_with_stop
    }

    fn channel(&self, name: &str) -> Result<usize, SimulatorError> {
        self.channels
            .iter()
            .position(|c| c.name == name)
            .ok_or_else(|| {
                let near: Vec<&str> = self
                    .channels
                    .iter()
                    .map(|c| c.name.as_str())
                    .filter(|c| {
                        // The same kind of channel of the same unit: e.g. every drive torque on
                        // the truck's wheels for a wheel that does not exist.
                        let words: Vec<&str> = name.split('_').collect();
                        let theirs: Vec<&str> = c.split('_').collect();
                        let head = words.len().min(2);
                        let tail = words.len().saturating_sub(4).max(head);
                        theirs.len() >= words.len().min(theirs.len())
                            && theirs.starts_with(&words[..head])
                            && theirs.ends_with(&words[tail..])
                    })
                    .take(6)
                    .collect();
                // A misspelling of a name: the nearest names by edit distance.
                let near = if near.is_empty() {
                    let mut by: Vec<(usize, &str)> = self
                        .channels
                        .iter()
                        .map(|c| (strsim::levenshtein(name, &c.name), c.name.as_str()))
                        .collect();
                    by.sort();
                    by.into_iter()
                        .take_while(|(d, _)| *d <= name.len().max(4) / 2)
                        .take(3)
                        .map(|(_, n)| n)
                        .collect()
                } else {
                    near
                };
                SimulatorError(format!(
                    "input `{name}`: no such channel for `{}`{}",
                    self.core.model.combination().name,
                    if near.is_empty() {
                        " (docs/cosimulation.md lists the channels)".to_string()
                    } else {
                        format!("; near it: {}", near.join(", "))
                    }
                ))
            })
    }

    /// Sets input `name` to `value` (SI, the channel's unit) from now on. An unknown channel
    /// or a value out of its range is an error naming the channel and the rule; nothing
    /// changes then.
    pub fn set_input(&mut self, name: &str, value: f64) -> Result<(), SimulatorError> {
        let k = self.channel(name)?;
        let c = &self.channels[k];
        let bad = |rule: String| {
            SimulatorError(format!(
                "input `{name}` = {}: {rule}",
                crate::number::short(value)
            ))
        };
        if !value.is_finite() {
            return Err(bad("must be a finite number".into()));
        }
        match c.target {
            Target::Steer | Target::AxleSteer(..) => {
                if value.abs() > STEER_LOCK {
                    return Err(bad(format!(
                        "beyond the steering lock of ±{STEER_LOCK:.4} rad (45°)"
                    )));
                }
            }
            Target::SteeringWheel => {
                let r = self.steering_ratio.unwrap_or(1.0);
                if value.abs() > STEER_LOCK * r {
                    return Err(bad(format!(
                        "beyond the steering lock of ±{:.4} rad (45° at the road wheels × {r})",
                        STEER_LOCK * r
                    )));
                }
            }
            Target::Speed => {
                if !(-MAX_REVERSE_SPEED..=MAX_TARGET_SPEED).contains(&value) {
                    return Err(bad(format!(
                        "must lie within −{MAX_REVERSE_SPEED:.2} … {MAX_TARGET_SPEED:.2} m/s (negative: backwards)"
                    )));
                }
            }
            Target::SpeedControllerOn => {
                if value != 0.0 && value != 1.0 {
                    return Err(bad("must be 0 (off) or 1 (on)".into()));
                }
            }
            Target::Drive(_) => {
                if value.abs() > MAX_WHEEL_TORQUE {
                    return Err(bad(format!("must lie within ±{MAX_WHEEL_TORQUE:.0} N·m")));
                }
            }
            Target::Brake(_) => {
                if !(0.0..=MAX_WHEEL_TORQUE).contains(&value) {
                    return Err(bad(format!(
                        "must lie within 0 … {MAX_WHEEL_TORQUE:.0} N·m (a brake only resists)"
                    )));
                }
            }
            Target::Mu(_) => {
                let (lo, hi) = MU_SCALE_RANGE;
                if !(lo..=hi).contains(&value) {
                    return Err(bad(format!("must lie within {lo} … {hi}")));
                }
            }
        }
        if self.values[k] != Some(value) {
            self.values[k] = Some(value);
            self.apply();
        }
        Ok(())
    }

    /// Sets several inputs; the first bad one is an error and none of them is set then.
    pub fn set_inputs(&mut self, values: &[(&str, f64)]) -> Result<(), SimulatorError> {
        let saved = self.values.clone();
        for &(name, v) in values {
            if let Err(e) = self.set_input(name, v) {
                self.values = saved;
                self.apply();
                return Err(e);
            }
        }
        Ok(())
    }

    /// Unsets input `name`: the built-in behaviour holds again.
    pub fn clear_input(&mut self, name: &str) -> Result<(), SimulatorError> {
        let k = self.channel(name)?;
        if self.values[k].is_some() {
            self.values[k] = None;
            self.apply();
        }
        Ok(())
    }

    /// The value of input `name`, `None` while it is not set.
    pub fn input(&self, name: &str) -> Result<Option<f64>, SimulatorError> {
        Ok(self.values[self.channel(name)?])
    }

    /// Passes the channel values to the model.
    fn apply(&mut self) {
        // Into the simulator's own buffers: setting an input allocates nothing.
        let ext = &mut self.external;
        ext.steer = None;
        for v in ext
            .drive_torque
            .iter_mut()
            .chain(ext.brake_torque.iter_mut())
            .chain(ext.wheel_steer.iter_mut())
        {
            *v = None;
        }
        self.mu.fill(1.0);
        let mut control = self.base_control;
        let mut on = true;
        let mut wheel_steer = None;
        {
            let model = &self.core.model;
            let (c, dl) = (model.combination(), model.driveline());
            for (ch, v) in self.channels.iter().zip(&self.values) {
                let Some(v) = *v else { continue };
                match ch.target {
                    Target::Steer => ext.steer = Some(v),
                    Target::SteeringWheel => {
                        wheel_steer = Some(v / self.steering_ratio.unwrap_or(1.0));
                    }
                    Target::Speed => control = SpeedControl::Hold { target: v },
                    Target::SpeedControllerOn => on = v == 1.0,
                    Target::Drive(w) => {
                        let h = dl.hub_of_wheel[w];
                        ext.drive_torque[h] = Some(ext.drive_torque[h].unwrap_or(0.0) + v);
                    }
                    Target::Brake(w) => {
                        let h = dl.hub_of_wheel[w];
                        ext.brake_torque[h] = Some(ext.brake_torque[h].unwrap_or(0.0) + v);
                    }
                    Target::Mu(w) => self.mu[w] = v,
                    Target::AxleSteer(i, k) => {
                        for (w, wheel) in c.wheels.iter().enumerate() {
                            if wheel.unit == i && wheel.axle == k {
                                ext.wheel_steer[w] = Some(v);
                            }
                        }
                    }
                }
            }
        }
        // The steering-wheel angle, when given, is the driver's.
        if wheel_steer.is_some() {
            ext.steer = wheel_steer;
        }
        if !on {
            control = SpeedControl::FreeRolling;
        }
        let model = &mut self.core.model;
        model.set_external_from(ext);
        model.set_speed_control(control);
        for (w, m) in self.mu.iter().enumerate() {
            model.set_friction_scale(w, self.base_mu * m);
        }
        self.fresh = false;
        self.dirty = true;
    }

    /// Integrates to time `t` \[s\] with the inputs held, or to the first event that ends the
    /// run (jackknife, trailer swing, stop, divergence; a wheel lift with
    /// `stop_on_wheel_lift`), which [`Advance::stop`] then names. Events that do not end the
    /// run are reported in [`Advance::events`]. `t` before the current time, or past the
    /// settings' duration, or a call after the run ended, is an error.
    pub fn advance_to(&mut self, t: f64) -> Result<Advance, SimulatorError> {
        if self.exchange.is_some() {
            return Err(SimulatorError(format!(
                "advance_to({}): a solver outside holds the state (Model Exchange)",
                crate::number::short(t)
            )));
        }
        let now = self.core.t();
        if let Some((reason, time)) = &self.stop {
            return Err(SimulatorError(format!(
                "advance_to({}): the run ended at t = {time:.6} s ({reason}); restore a saved state to go on",
                crate::number::short(t)
            )));
        }
        if !t.is_finite() || t < now {
            return Err(SimulatorError(format!(
                "advance_to({}): the time must be finite and not before the current t = {} s",
                crate::number::short(t),
                crate::number::short(now)
            )));
        }
        if t > self.horizon {
            return Err(SimulatorError(format!(
                "advance_to({}): beyond the simulator's duration of {} s",
                crate::number::short(t),
                crate::number::short(self.horizon)
            )));
        }
        if t - now > MAX_ADVANCE {
            return Err(SimulatorError(format!(
                "advance_to({}): {} s ahead of t = {} s; one call advances at most {MAX_ADVANCE} s of simulated time (call again to go on)",
                crate::number::short(t),
                crate::number::short(t - now),
                crate::number::short(now)
            )));
        }
        if self.dirty {
            self.core.stepper.restart(&mut self.core.model);
            self.dirty = false;
        }
        let mut stop = None;
        // A remainder below the time's own resolution (a point summed from steps) is reached.
        let reached = t - 1e-12 * t.abs().max(1.0);
        while self.core.t() < reached {
            match self.core.step(t) {
                Err((reason, time)) => {
                    stop = Some((reason, time));
                    break;
                }
                Ok(step) => {
                    if let Some((te, which)) = step.stop {
                        let mut y = std::mem::take(&mut self.core.buf);
                        self.core.stepper.dense(te, &mut y);
                        let reason = self.core.stop_reason(which, &y);
                        // The state at the event, so the outputs are those of the event.
                        self.core.stepper.init(&mut self.core.model, te, &y);
                        self.core.buf = y;
                        stop = Some((reason, te));
                        break;
                    }
                    self.core.finish(&step);
                }
            }
        }
        // Restart at the communication point: the next inputs act from here.
        self.dirty = true;
        self.fresh = false;
        let time = self.core.t();
        if stop.is_none() {
            // Saturation, lock and spin at the communication point; a non-finite output
            // ends the run as diverged.
            if let Err(reason) = self.refresh() {
                stop = Some((reason, time));
            } else {
                self.core.check_wheels(time, &self.recorder.friction_use);
            }
        }
        let mut events: Vec<Event> = self.core.log[self.reported..].to_vec();
        self.reported = self.core.log.len();
        self.events_with_stop.extend(events.iter().cloned());
        if let Some((reason, time)) = &stop {
            let e = Event {
                time: *time,
                what: reason.to_string(),
            };
            events.push(e.clone());
            self.events_with_stop.push(e);
        }
        self.stop = stop.clone();
        Ok(Advance {
            time,
            events,
            stop: stop.map(|s| s.0),
        })
    }

    /// Advances by `h` \[s\].
    pub fn step(&mut self, h: f64) -> Result<Advance, SimulatorError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(SimulatorError(format!(
                "step({}): the step must be a positive number of seconds",
                crate::number::short(h)
            )));
        }
        self.advance_to(self.core.t() + h)
    }

    fn refresh(&mut self) -> Result<(), StopReason> {
        if !self.fresh {
            let t = match &self.exchange {
                Some(e) => {
                    self.y.copy_from_slice(&e.x);
                    e.t
                }
                None => {
                    self.y.copy_from_slice(self.core.stepper.y());
                    self.core.t()
                }
            };
            self.recorder.record(&mut self.core.model, t, &self.y)?;
            self.fresh = true;
        }
        Ok(())
    }

    /// The outputs at the current time, in the order of [`Simulator::output_columns`]. After a
    /// stop they are those at the event.
    pub fn outputs(&mut self) -> &[f64] {
        // A row that is not finite has already ended the run as diverged; its values are
        // still given, so a host can see them.
        let _ = self.refresh();
        &self.recorder.row
    }

    /// Output `name` at the current time, `None` for an unknown name.
    pub fn output(&mut self, name: &str) -> Option<f64> {
        let k = self.recorder.columns.iter().position(|c| c.name == name)?;
        self.outputs().get(k).copied()
    }

    /// Everything the future depends on, to restore with [`Simulator::set_state`].
    pub fn state(&self) -> SimulatorState {
        SimulatorState {
            t: self.time(),
            y: self
                .exchange
                .as_ref()
                .map_or(self.core.stepper.y(), |e| &e.x)
                .to_vec(),
            step_size: self.core.stepper.step_size(),
            regime: self.core.stepper.regime(),
            values: self.values.clone(),
            lifted: self.core.lifted().to_vec(),
            saturated: self.core.saturated.clone(),
            n_events: self.events_with_stop.len(),
            stop: self.stop.clone(),
            mode: self.core.model.mode,
            abs: self.core.model.abs.clone(),
            direction: self.core.model.direction(),
            stop_armed: self.core.stop_armed(),
            breaks: self.core.breaks(),
            exchange: self
                .exchange
                .as_ref()
                .map(|e| (e.indicators(), self.core.model.held.clone())),
        }
    }

    /// Restores a state saved by [`Simulator::state`] of this simulator (or of one of the
    /// same vehicle and settings).
    pub fn set_state(&mut self, s: &SimulatorState) -> Result<(), SimulatorError> {
        if s.y.len() != self.core.stepper.y().len() || s.values.len() != self.values.len() {
            return Err(SimulatorError(
                "set_state: the state is of another vehicle".into(),
            ));
        }
        self.values.clone_from(&s.values);
        self.apply();
        self.core.model.mode = s.mode;
        self.core.model.abs.clone_from(&s.abs);
        self.core.set_direction(s.direction);
        self.core.set_stop_armed(s.stop_armed);
        self.core.set_breaks(s.breaks);
        self.core.stepper.set_regime(s.regime);
        self.core.stepper.init(&mut self.core.model, s.t, &s.y);
        self.core.stepper.set_step_size(s.step_size);
        self.core.set_lifted(&s.lifted);
        self.core.saturated.clone_from(&s.saturated);
        self.events_with_stop
            .truncate(s.n_events.min(self.events_with_stop.len()));
        self.core.log.clear();
        self.reported = 0;
        self.stop.clone_from(&s.stop);
        // `init` has evaluated the rates at the state: no restart is due.
        self.dirty = false;
        self.fresh = false;
        match (&s.exchange, self.exchange.is_some()) {
            (Some((before, held)), _) => {
                self.enter_exchange();
                self.exchange
                    .as_mut()
                    .expect("just entered")
                    .restore(s.t, &s.y, before);
                self.core.model.held.clone_from(held);
            }
            (None, true) => {
                return Err(SimulatorError(
                    "set_state: the state is of a stepping simulator, and a solver outside holds this one's".into(),
                ))
            }
            (None, false) => {}
        }
        Ok(())
    }
}

impl Simulator {
    /// Right-hand-side evaluations so far.
    pub fn n_rhs(&self) -> usize {
        self.core.stepper.n_rhs()
    }

    /// Integration steps so far.
    pub fn n_steps(&self) -> usize {
        self.core.n_steps
    }
}

/// Simulates as [`crate::sim::simulate_streaming`] does — `inputs` for `settings.duration`,
/// a sample every `settings.output_interval` passed to `sink` — with the input `channels`
/// ([`Simulator::set_input`]) held from t = 0: a μ-split, a brake torque on one wheel, an
/// axle held straight. A bad channel or value is an error naming it, before anything runs.
pub fn simulate_with_channels(
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
    channels: &[(String, f64)],
    sink: Sink<'_>,
) -> Result<Trajectory, SimulatorError> {
    let mut sim = Simulator::with_inputs(combination, inputs, settings)?;
    for (name, value) in channels {
        sim.set_input(name, *value)?;
    }
    let columns: Vec<Column> = sim.output_columns().to_vec();
    let (end, dt) = (settings.duration, settings.output_interval);
    let mut samples = 0usize;
    let mut stop = (StopReason::EndTime, end);
    let mut emit = |sim: &mut Simulator, samples: &mut usize| -> Result<(), StopReason> {
        sink(sim.outputs()).map_err(|reason| StopReason::Interrupted { reason })?;
        *samples += 1;
        Ok(())
    };
    if let Err(s) = emit(&mut sim, &mut samples) {
        stop = (s, 0.0);
    }
    let mut k = 1usize;
    while matches!(stop.0, StopReason::EndTime) && sim.time() < end - 1e-12 * end.max(1.0) {
        let t = (k as f64 * dt).min(end);
        k += 1;
        let a = sim.advance_to(t)?;
        if let Err(s) = emit(&mut sim, &mut samples) {
            stop = (s, a.time);
            break;
        }
        if let Some(reason) = a.stop {
            stop = (reason, a.time);
        }
    }
    let mut events = sim.events().to_vec();
    if let StopReason::Interrupted { .. } = &stop.0 {
        events.push(Event {
            time: stop.1,
            what: stop.0.to_string(),
        });
    }
    Ok(Trajectory {
        columns,
        samples,
        stop: stop.0,
        stop_time: stop.1,
        events,
        n_rhs: sim.n_rhs(),
        n_steps: sim.n_steps(),
    })
}
