//! The stepping core shared by a run and the stepping simulator: one integrator step that
//! never crosses an input breakpoint, the events located in it, and what happens between steps
//! (direction changes, the powertrain's switches, ABS samples, tyre flags).

use super::events::{Events, Rollover, RolloverKind};
use super::inputs::Inputs;
use super::model::Model;
use super::recorder::axle_labels;
use super::settings::{Method, Settings, DIRECTION_CHANGE_SPEED};
use crate::abs::{Abs, Reading, SLIP_FLOOR};
use crate::integrate::{locate_root, Auto, DormandPrince, Rk4, Rosenbrock, StepError, Stepper};
use crate::loads::LoadSolve;
use crate::powertrain::Phase;
use crate::scalar::Scalar;
use crate::trajectory::{Event, StopReason};
use crate::vehicle::Combination;

/// The integrator a run's settings ask for, for a state of `len` entries of which those
/// flagged in `frozen` never change (ROS34PW2 leaves them out of its linear algebra).
pub(super) fn stepper_for(
    settings: &Settings,
    len: usize,
    frozen: &[bool],
) -> Box<dyn Stepper + Send> {
    match settings.method {
        Method::Rk4 { h } => Box::new(Rk4::new(len, h)),
        Method::DormandPrince { rtol, atol, h_max } => {
            let mut dp = DormandPrince::new(len, rtol, atol);
            dp.h_max = h_max;
            Box::new(dp)
        }
        Method::Auto { rtol, atol, h_max } => {
            let mut auto = Auto::new(len, rtol, atol, h_max);
            auto.ros.freeze(frozen);
            if settings.powertrain {
                auto.ros.jacobian_every = POWERTRAIN_JACOBIAN_EVERY;
            }
            Box::new(auto)
        }
        Method::Rosenbrock { rtol, atol, h_max } => {
            let mut ros = Rosenbrock::new(len, rtol, atol);
            ros.h_max = h_max;
            ros.freeze(frozen);
            if settings.powertrain {
                ros.jacobian_every = POWERTRAIN_JACOBIAN_EVERY;
            }
            Box::new(ros)
        }
    }
}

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
    pub(super) limit: f64,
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
    pub(super) events: Events,
    pub(super) labels: Vec<String>,
    pub(super) lifted: Vec<bool>,
    /// Saturation, lock and spin flags of every wheel (each event once per episode).
    pub saturated: Vec<[bool; 3]>,
    pub(super) breaks: Vec<f64>,
    pub(super) next_break: usize,
    /// Events so far.
    pub log: Vec<Event>,
    /// Steps taken.
    pub n_steps: usize,
    /// Scratch state for the dense output.
    pub buf: Vec<f64>,
    pub(super) stop_speed: f64,
    pub(super) stop_on_wheel_lift: bool,
    pub(super) step_budget: usize,
    /// Rates of the evaluation at an ABS sample (scratch).
    pub(super) rates: Vec<f64>,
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
        // The speed integral stays live: the stepping simulator may change the speed
        // controller's mode during the run.
        let mut frozen = model.frozen_states();
        frozen[model.layout.integral] = false;
        let mut stepper = stepper_for(settings, len, &frozen);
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
            rollover: rollover_events(&model, settings.rollover_angle),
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
        if let Some(reason) = &self.model.wheel_refusal {
            let reason = reason.clone();
            return Err((StopReason::WheelModel { reason }, self.stepper.t()));
        }
        if self.n_steps >= self.step_budget {
            let t = self.stepper.t();
            return Err((
                StopReason::Budget {
                    what: format!(
                        "{} integration steps (the run's step budget) reached at t = {t:.6} s",
                        self.n_steps,
                    ),
                },
                t,
            ));
        }
        self.abs_sample();
        self.events.turning_back = self.model.asks_other_direction(self.stepper.t());
        if !self.events.armed {
            let u = self.stepper.y()[self.model.n + 2];
            self.events.armed = self.model.direction * u > self.events.stop_speed;
        }
        let limit = self.step_limit(limit);
        self.integrate(limit)?;
        let (t0, t1) = (self.stepper.t_prev(), self.stepper.t());
        let (mut first, mut lifts) = self.locate_events(t0, t1);
        let switch = self.powertrain_switch(t0, t1);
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
            let (k, side) = self.events.lift(which);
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

    /// The limit of the next step: the caller's `limit`, the next input breakpoint or the next
    /// ABS sample, whichever comes first; breakpoints closer than the time's resolution (a
    /// caller's point summed from steps just before it) are passed without a step, the input
    /// switching there.
    fn step_limit(&mut self, limit: f64) -> f64 {
        let model = &mut self.model;
        let stepper = &mut self.stepper;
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
        limit
    }

    /// One integrator step towards `limit`; a failed step or a state that is not finite or
    /// unbounded ends the run as diverged, with its time.
    fn integrate(&mut self, limit: f64) -> Result<(), (StopReason, f64)> {
        let model = &mut self.model;
        let stepper = &mut self.stepper;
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
        Ok(())
    }

    /// The earliest event in the step from `t0` to `t1` that ends the run (its time and event
    /// function), and every wheel lift that starts in it, located on the dense output.
    #[allow(clippy::type_complexity)]
    fn locate_events(&mut self, t0: f64, t1: f64) -> (Option<(f64, usize)>, Vec<(f64, usize)>) {
        let stepper = &mut self.stepper;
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
        (first, lifts)
    }

    /// The earliest powertrain switch in the step from `t0` to `t1` (a crossing from above;
    /// an event already beyond its threshold at the step's start waits for the next
    /// crossing): the step's solution ends there, and so does every later event.
    fn powertrain_switch(&mut self, t0: f64, t1: f64) -> Option<(f64, usize)> {
        let model = &self.model;
        let stepper = &mut self.stepper;
        let buf = &mut self.buf;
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
        switch
    }

    /// The ABS sample due at the integrator's time, if any (`abs.rs`), and the integrator
    /// restarted on the new caps.
    fn abs_sample(&mut self) {
        let t = self.stepper.t();
        if !self.abs_due(t) {
            return;
        }
        let mut y = std::mem::take(&mut self.buf);
        y.copy_from_slice(self.stepper.y());
        self.abs_sample_at(t, &y);
        self.buf = y;
        self.stepper.restart(&mut self.model);
    }

    /// Whether an ABS sample is due at `t` \[s\].
    pub(super) fn abs_due(&self, t: f64) -> bool {
        self.model
            .abs
            .as_ref()
            .is_some_and(|abs| abs.next_sample() - t <= 1e-12 * t.abs().max(1.0))
    }

    /// The ABS sample at `t` on the state `y`: every channel reads its slip and demand from
    /// the model there and sets its cap for the next cycle. A channel's first regulation is
    /// logged.
    pub(super) fn abs_sample_at(&mut self, t: f64, y: &[f64]) {
        if self.model.abs.is_none() {
            return;
        }
        self.model.evaluate(t, y, &mut self.rates);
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
    }

    /// After a step without a stop: past an input breakpoint, restarts the integrator (the
    /// input jumps there).
    pub fn finish(&mut self, step: &Step) {
        let u = self.stepper.y()[self.model.n + 2];
        if step.switch.is_none() && self.direction_change_due(step.t1, u) {
            self.change_direction(step.t1, u);
            self.stepper.restart(&mut self.model);
            return;
        }
        if let Some((te, which)) = step.switch {
            let mut y = std::mem::take(&mut self.buf);
            self.stepper.dense(te, &mut y);
            self.switch_powertrain(te, which, &mut y);
            self.stepper.init(&mut self.model, te, &y);
            self.buf = y;
            return;
        }
        let at_break = self.breaks.get(self.next_break) == Some(&step.limit);
        if step.t1 >= step.limit && at_break {
            self.next_break += 1;
            self.model.input_time_limit = self.next_break_time();
            self.stepper.restart(&mut self.model);
        }
    }

    /// Whether the direction of travel turns round at `t` with forward speed `u` \[m/s\]:
    /// the combination has come to rest (or nearly) while the speed controller asks for the
    /// other direction.
    pub(super) fn direction_change_due(&self, t: f64, u: f64) -> bool {
        self.model.asks_other_direction(t) && u * self.model.direction <= DIRECTION_CHANGE_SPEED
    }

    /// Turns the direction of travel round at `t` (traction, braking and the hubs' resistance
    /// turn with it; the stop event is disarmed), logged with the speed `u` \[m/s\].
    pub(super) fn change_direction(&mut self, t: f64, u: f64) {
        let dir = self.model.direction;
        self.set_direction(-dir);
        self.events.armed = false;
        self.log.push(Event {
            time: t,
            what: format!(
                "direction of travel changed: now {} at {:.3} m/s",
                if dir > 0.0 { "backwards" } else { "forwards" },
                u
            ),
        });
    }

    /// The powertrain's switch `which` ([`Powertrain::events`]) at `te` on the state `y`: a
    /// gear change, lock-up or slip, a new mode from the state there (the engine speed in `y`
    /// set to the gearbox's when the clutch closes), logged. The model is evaluated at the
    /// switch for the clutch's torque there.
    pub(super) fn switch_powertrain(&mut self, te: f64, which: usize, y: &mut [f64]) {
        if self.model.powertrain.is_none() {
            return;
        }
        // The clutch's torque at the switch: the hubs' share of the driveline torque there
        // back through the gears (where a shift's torque ramp starts).
        let mut rates = std::mem::take(&mut self.rates);
        self.model.evaluate(te, y, &mut rates);
        self.rates = rates;
        let Some(p) = &self.model.powertrain else {
            return;
        };
        let before = self.model.mode;
        let hub = self.model.driven_hub_speed(y);
        let g = before.gear;
        let clutch = self.model.driveline_torque.re() / (p.ratio(g) * p.efficiency(g));
        let after = p.switch(before, which, te, hub, clutch);
        if after.phase.clutch_closed() && !before.phase.clutch_closed() {
            y[self.model.layout.engine] = p.ratio(after.gear) * hub;
        }
        let rpm = y[self.model.layout.engine] / crate::powertrain::RPM;
        let what = match (before.phase, after.phase) {
            (Phase::Launch { .. }, _) => format!("clutch locked in gear {}", after.gear + 1),
            (_, Phase::Unload { up, .. }) => format!(
                "torque ramping down for a shift {} from gear {} at {rpm:.0} rpm",
                if up { "up" } else { "down" },
                before.gear + 1,
            ),
            (Phase::Engage { .. }, Phase::Locked) => {
                format!("torque back up in gear {}", after.gear + 1)
            }
            (Phase::Shift { .. }, Phase::Launch { .. }) => {
                format!("gear {} engaged, clutch slipping", after.gear + 1)
            }
            (Phase::Shift { .. }, _) => format!("gear {} engaged", after.gear + 1),
            (_, Phase::Shift { .. }) => format!(
                "shift {} from gear {} to {} at {rpm:.0} rpm",
                if after.gear > before.gear {
                    "up"
                } else {
                    "down"
                },
                before.gear + 1,
                after.gear + 1,
            ),
            _ => format!("clutch slips: engine below idle in gear {}", after.gear + 1),
        };
        self.log.push(Event { time: te, what });
        self.model.mode = after;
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
        } else if let Some(kind) = self.events.rollover(which) {
            let names = |g: usize| {
                let c = &self.model.combination;
                let r = self.model.roll_dynamics.as_ref().expect("dynamic roll");
                let units: Vec<&str> = (0..c.n_units())
                    .filter(|&i| r.group_of(r.body_of(i)) == g)
                    .map(|i| c.units[i].name.as_str())
                    .collect();
                units.join(" + ")
            };
            let r = self.model.roll_dynamics.as_ref().expect("dynamic roll");
            StopReason::Rollover {
                detail: match kind {
                    RolloverKind::Lift { group, side } => format!(
                        "every axle of {} but the steer axles lifted its {side} wheels",
                        names(group)
                    ),
                    RolloverKind::Angle { body, limit } => format!(
                        "the roll angle of {} passed ±{:.1}°",
                        names(r.group_of(body)),
                        limit.to_degrees()
                    ),
                },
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

    /// The next input breakpoint \[s\] (∞ past the last).
    pub(super) fn next_break_time(&self) -> f64 {
        self.breaks
            .get(self.next_break)
            .copied()
            .unwrap_or(f64::INFINITY)
    }

    /// The next input breakpoint and the time the inputs are read up to, for save and restore.
    pub(crate) fn breaks(&self) -> (usize, f64) {
        (self.next_break, self.model.input_time_limit)
    }

    /// Restores what [`Core::breaks`] saved.
    pub(crate) fn set_breaks(&mut self, (next, limit): (usize, f64)) {
        self.next_break = next;
        self.model.input_time_limit = limit;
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

/// The rollover events of a run with dynamic roll (`events.rs`): per roll-coupled group its
/// axles but those the driver steers; `None` with quasi-static roll.
fn rollover_events(model: &Model, limit: f64) -> Option<Rollover> {
    let r = model.roll_dynamics.as_ref()?;
    let c = &model.combination;
    let mut groups = vec![Vec::new(); model.transfer.n_groups()];
    let mut k = 0;
    for u in &c.units {
        for a in &u.axles {
            if !matches!(a.steering, crate::vehicle::Steering::Driver { .. }) {
                groups[model.transfer.axle_group(k)].push(k);
            }
            k += 1;
        }
    }
    Some(Rollover {
        groups,
        roll: model.layout.roll,
        bodies: r.n_bodies(),
        limit,
    })
}
