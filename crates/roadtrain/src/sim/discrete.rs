//! A run's discrete changes for a solver outside (FMI Model Exchange, `docs/cosimulation.md`):
//! the stepping core's events as event indicators that a host's root finder locates, its input
//! breakpoints and ABS samples as time events, and the event update that does at an event
//! what [`Core::step`] and [`Core::finish`] do between their own steps.
//!
//! The indicators, positive while nothing is due: per hinge the articulation limit less |φ_j|;
//! the forward speed along the direction of travel less the stop speed; per axle side the
//! lagged load (wheel lift, with lagged loads); the powertrain's three switches
//! ([`crate::powertrain::Powertrain::events`]); while the speed controller asks for the
//! other direction, the speed along the direction of travel less the direction-change speed;
//! and per hub, its spin along the direction of travel while it turns, or while it is held at
//! rest (a locked or standing wheel) the margin by which its net torque exceeds its
//! resisting torque ([`crate::drive::spin_acceleration`]'s switch, latched here as a discrete
//! state so that the right-hand side is smooth between events); per self-steering axle, the
//! lock speed less the forward speed, the forward speed, and the steering lock less |δ|,
//! where its law switches.

use super::settings::DIRECTION_CHANGE_SPEED;
use super::stepping::Core;
use crate::abs::Abs;
use crate::trajectory::{Event, StopReason};

/// The largest magnitude of an indicator \[-\]: a switch that cannot happen in the current
/// mode (an infinite threshold) is reported as this, since host solvers want finite values.
pub const INDICATOR_BOUND: f64 = 1e10;

impl Core {
    /// Number of event indicators (see the module's documentation).
    pub(crate) fn indicator_count(&self) -> usize {
        let powertrain = if self.model.powertrain.is_some() {
            3
        } else {
            0
        };
        self.events.count()
            + powertrain
            + 1
            + self.model.driveline.len()
            + 3 * self.model.castors.len()
    }

    /// Latches the hubs' spin law for a solver outside: a hub at rest (or turned against the
    /// direction of travel) whose net torque does not overcome its resisting torque is held.
    pub(crate) fn latch_hubs(&mut self, t: f64, y: &mut [f64]) {
        let nh = self.model.driveline.len();
        self.model.held = Some(vec![false; nh]);
        self.update_hubs(t, y);
    }

    /// Holds each hub that has come to rest without the torque to turn on, releases each
    /// held one whose torque now overcomes its resistance; whether a spin in `y` was set (to
    /// rest).
    fn update_hubs(&mut self, t: f64, y: &mut [f64]) -> bool {
        let mut rates = std::mem::take(&mut self.rates);
        self.model.evaluate(t, y, &mut rates);
        self.rates = rates;
        let spin = self.model.layout.spin;
        let direction = self.model.direction;
        let mut changed = false;
        for h in 0..self.model.driveline.len() {
            let may = self.model.may_be_held(h);
            let margin = self.model.hub_torque_margin(h);
            let Some(held) = self.model.held.as_mut() else {
                return false;
            };
            if !may {
                held[h] = false;
            } else if held[h] {
                held[h] = margin <= 0.0;
            } else if y[spin + h] * direction <= 0.0 && margin <= 0.0 {
                held[h] = true;
                changed |= y[spin + h] != 0.0;
                y[spin + h] = 0.0;
            }
        }
        changed
    }

    /// The event indicators at time `t` \[s\] and state `y`, into `z`
    /// ([`Core::indicator_count`] entries); the model is evaluated there for the held hubs'
    /// torque margins.
    pub(crate) fn indicators(&mut self, t: f64, y: &[f64], z: &mut [f64]) {
        let held = self
            .model
            .held
            .as_ref()
            .is_some_and(|h| h.iter().any(|&b| b));
        if held {
            let mut rates = std::mem::take(&mut self.rates);
            self.model.evaluate(t, y, &mut rates);
            self.rates = rates;
        }
        let events = &self.events;
        let n = events.n;
        let u = y[n + 2];
        let direction = self.model.direction;
        for (which, g) in z.iter_mut().enumerate().take(events.count()) {
            *g = if which == n - 1 {
                direction * u - events.stop_speed
            } else {
                events.value(y, which)
            };
        }
        let mut k = events.count();
        if let Some(p) = &self.model.powertrain {
            let model = &self.model;
            let e = model.layout.engine;
            let g = p.events(
                model.mode,
                t,
                y[e],
                model.driven_hub_speed(y),
                model.gear_held,
            );
            for v in g {
                z[k] = v.clamp(-INDICATOR_BOUND, INDICATOR_BOUND);
                k += 1;
            }
        }
        z[k] = if self.model.asks_other_direction(t) {
            u * direction - DIRECTION_CHANGE_SPEED
        } else {
            1.0
        };
        let spin = self.model.layout.spin;
        for h in 0..self.model.driveline.len() {
            k += 1;
            z[k] = match &self.model.held {
                Some(held) if held[h] => self.model.hub_torque_margin(h),
                _ if self.model.may_be_held(h) => y[spin + h] * direction,
                _ => 1.0,
            }
            .clamp(-INDICATOR_BOUND, INDICATOR_BOUND);
        }
        // Self-steering axles switch their law on the forward speed (locked above the lock
        // speed and backwards) and at the steering lock: the solver stops there.
        for (c, (law, _)) in self.model.castors.iter().enumerate() {
            let delta = y[self.model.layout.castor + c];
            for g in [law.lock_speed - u, u, law.lock - delta.abs()] {
                k += 1;
                z[k] = g;
            }
        }
    }

    /// The next time event after the last event update: the next input breakpoint or ABS
    /// sample \[s\].
    pub(crate) fn next_time_event(&self) -> Option<f64> {
        let b = self.breaks.get(self.next_break).copied();
        let s = self.model.abs.as_ref().map(Abs::next_sample);
        match (b, s) {
            (Some(b), Some(s)) => Some(b.min(s)),
            (b, s) => b.or(s),
        }
    }

    /// The event update at time `t` on the state `y`, the indicators having been `before` at
    /// the end of the last one: past breakpoints switch the inputs, a due ABS sample sets the
    /// caps, an articulation limit, the stop speed (armed) or a wheel lift with
    /// `stop_on_wheel_lift` ends the run (its reason), wheel lifts are logged, the direction of
    /// travel turns round at rest, and a powertrain switch crossed from above changes the
    /// mode (and may set the engine speed in `y`: the result says whether `y` changed).
    pub(crate) fn event_update(
        &mut self,
        t: f64,
        y: &mut [f64],
        before: &[f64],
    ) -> Result<bool, StopReason> {
        let resolution = 1e-12 * t.abs().max(1.0);
        while let Some(&b) = self.breaks.get(self.next_break) {
            if b - t > resolution {
                break;
            }
            self.next_break += 1;
        }
        self.model.input_time_limit = self.next_break_time();
        if self.abs_due(t) {
            self.abs_sample_at(t, y);
        }
        let mut now = vec![0.0; self.indicator_count()];
        self.indicators(t, y, &mut now);
        let n = self.events.n;
        let turning_back = self.model.asks_other_direction(t);
        for (which, &g) in now.iter().enumerate().take(self.events.count()) {
            let lift = self.events.is_wheel_lift(which);
            if lift && !self.stop_on_wheel_lift {
                if g <= 0.0 && !self.lifted[which] {
                    self.lifted[which] = true;
                    let (k, side) = self.events.lift(which);
                    self.log.push(Event {
                        time: t,
                        what: format!("wheel lift: axle {}, {side} side", self.labels[k]),
                    });
                } else if g > 0.0 {
                    self.lifted[which] = false;
                }
                continue;
            }
            let stop_speed = which == n - 1;
            let armed = self.events.armed && !self.events.through_zero && !turning_back;
            if g <= 0.0 && (!stop_speed || armed) {
                return Err(self.stop_reason(which, y));
            }
        }
        let u = y[n + 2];
        let mut changed = false;
        if self.direction_change_due(t, u) {
            self.change_direction(t, u);
        } else if self.model.powertrain.is_some() {
            let first = self.events.count();
            let crossed = (0..3).find(|&k| before[first + k] > 0.0 && now[first + k] <= 0.0);
            if let Some(which) = crossed {
                let engine = self.model.layout.engine;
                let old = y[engine];
                self.switch_powertrain(t, which, y);
                changed = y[engine] != old;
            }
        }
        Ok(self.update_hubs(t, y) || changed)
    }

    /// After a host's accepted integrator step to `t` on `y`: a state that is not finite or
    /// unbounded ends the run as diverged; the stop event is armed once the speed along the
    /// direction of travel has exceeded the stop speed. Whether an event update is due
    /// (the direction of travel turns round).
    pub(crate) fn completed_step(&mut self, t: f64, y: &[f64]) -> Result<bool, StopReason> {
        if let Some(bad) = y.iter().position(|v| !v.is_finite() || v.abs() > 1e12) {
            let kind = self.model.state_kinds().get(bad).copied();
            return Err(StopReason::Diverged {
                reason: format!(
                    "state {bad} ({}) became non-finite or unbounded at t = {t:.6} s",
                    kind.map_or("?".to_string(), |k| format!("{k:?}"))
                ),
            });
        }
        let u = y[self.model.n + 2];
        if !self.events.armed {
            self.events.armed = self.model.direction * u > self.events.stop_speed;
        }
        Ok(self.direction_change_due(t, u))
    }
}
