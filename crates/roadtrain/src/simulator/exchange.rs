//! The simulator as a Model Exchange unit (FMI 2.0 and 3.0 ME, `docs/cosimulation.md`): a
//! solver outside holds the continuous state and integrates it, the simulator gives the
//! derivatives of the same right-hand side as [`crate::sim::simulate`], event indicators for
//! its state events, its time events, the event update, and directional derivatives exact in
//! dual numbers (J·v in one forward pass).

use super::{Simulator, SimulatorError};
use crate::scalar::{parts, variable, Dual};
use crate::sim::Model;
use crate::trajectory::{Event, StopReason};

/// What the simulator keeps while a solver outside holds the state.
pub(super) struct Exchange {
    /// Time \[s\].
    pub(super) t: f64,
    /// The continuous state.
    pub(super) x: Vec<f64>,
    /// The event indicators at the end of the last event update.
    before: Vec<f64>,
    /// The model in dual numbers, for the directional derivatives.
    dual: Box<Model<Dual>>,
    dual_x: Vec<Dual>,
    dual_dx: Vec<Dual>,
    /// The states' nominal sizes.
    nominals: Vec<f64>,
    /// Scratch for the driver's rows: a displaced state and the rates either side.
    displaced: Vec<f64>,
    plus: Vec<f64>,
    minus: Vec<f64>,
}

impl Exchange {
    /// The event indicators after the last event update (for a saved state).
    pub(super) fn indicators(&self) -> Vec<f64> {
        self.before.clone()
    }

    /// Restores a saved time, state and indicators.
    pub(super) fn restore(&mut self, t: f64, x: &[f64], before: &[f64]) {
        self.t = t;
        self.x.copy_from_slice(x);
        self.before.copy_from_slice(before);
    }
}

/// What an event update or an accepted integrator step did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Update {
    /// The events logged in it, in time order (the stop last).
    pub events: Vec<Event>,
    /// Why the run ended there, if it did: the host ends the simulation.
    pub stop: Option<StopReason>,
    /// The continuous state was changed (the engine speed when a clutch closes).
    pub states_changed: bool,
    /// An event update is due now (after an accepted step).
    pub event_due: bool,
    /// The next time event \[s\].
    pub next_time: Option<f64>,
}

impl Simulator {
    /// From now on a solver outside holds the continuous state, starting from the current
    /// time and state ([`Simulator::continuous_states`]); [`Simulator::advance_to`] is refused.
    /// The first call that sets the time or the state, updates events or asks for a
    /// directional derivative enters it too.
    pub fn enter_exchange(&mut self) {
        if self.exchange.is_some() {
            return;
        }
        let (inputs, settings) = &*self.setup;
        let dual = Box::new(Model::<Dual>::new(
            self.core.model.combination(),
            inputs,
            settings,
        ));
        let len = self.core.model.state_len();
        let mut e = Exchange {
            t: self.core.t(),
            x: self.core.stepper.y().to_vec(),
            before: vec![0.0; self.core.indicator_count()],
            dual,
            dual_x: vec![Dual::from(0.0); len],
            dual_dx: vec![Dual::from(0.0); len],
            nominals: self
                .core
                .model
                .state_names()
                .into_iter()
                .map(|(_, nominal)| nominal)
                .collect(),
            displaced: vec![0.0; len],
            plus: vec![0.0; len],
            minus: vec![0.0; len],
        };
        self.core.latch_hubs(e.t, &mut e.x);
        self.core.indicators(e.t, &e.x, &mut e.before);
        self.exchange = Some(e);
        self.fresh = false;
    }

    /// The state a solver outside holds, handed to it first if it is not yet (the first
    /// Model Exchange call enters the exchange).
    fn exchange_mut(&mut self) -> &mut Exchange {
        if self.exchange.is_none() {
            self.enter_exchange();
        }
        self.exchange.as_mut().expect("just entered")
    }

    /// Whether a solver outside holds the state ([`Simulator::enter_exchange`]).
    pub fn in_exchange(&self) -> bool {
        self.exchange.is_some()
    }

    /// Name (with its unit) and nominal magnitude of every continuous state.
    pub fn continuous_state_names(&self) -> Vec<(String, f64)> {
        self.core.model.state_names()
    }

    /// The continuous state: the host's in Model Exchange, else the integrator's.
    pub fn continuous_states(&self) -> &[f64] {
        self.exchange
            .as_ref()
            .map_or(self.core.stepper.y(), |e| &e.x)
    }

    /// Sets the continuous state (as many entries as [`Simulator::continuous_states`]).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), SimulatorError> {
        let e = self.exchange_mut();
        if x.len() != e.x.len() {
            return Err(SimulatorError(format!(
                "set_continuous_states: {} values for {} states",
                x.len(),
                e.x.len()
            )));
        }
        e.x.copy_from_slice(x);
        self.fresh = false;
        Ok(())
    }

    /// Sets the time \[s\] (finite).
    pub fn set_time(&mut self, t: f64) -> Result<(), SimulatorError> {
        if !t.is_finite() {
            return Err(SimulatorError(format!(
                "set_time({}): the time must be finite",
                crate::number::short(t)
            )));
        }
        self.exchange_mut().t = t;
        self.fresh = false;
        Ok(())
    }

    /// The state's derivatives at the current time and state, into `dx`.
    pub fn derivatives(&mut self, dx: &mut [f64]) {
        let t = self.time();
        match &self.exchange {
            Some(e) => self.core.model.evaluate(t, &e.x, dx),
            None => {
                self.y.copy_from_slice(self.core.stepper.y());
                self.core.model.evaluate(t, &self.y, dx);
                self.fresh = false;
            }
        }
    }

    /// Number of event indicators.
    pub fn event_indicator_count(&self) -> usize {
        self.core.indicator_count()
    }

    /// The event indicators at the current time and state, into `z`: a host's root finder
    /// locates their sign changes, and an event update follows.
    pub fn event_indicators(&mut self, z: &mut [f64]) {
        let t = self.time();
        match &self.exchange {
            Some(e) => self.core.indicators(t, &e.x, z),
            None => {
                self.y.copy_from_slice(self.core.stepper.y());
                self.core.indicators(t, &self.y, z);
            }
        }
    }

    /// The next time event (an input breakpoint or an ABS sample) \[s\].
    pub fn next_time_event(&self) -> Option<f64> {
        self.core.next_time_event()
    }

    /// The event update at the current time and state: inputs switch at breakpoints, ABS
    /// samples, the run ends at a stop event, wheel lifts are logged, the direction of
    /// travel and the powertrain's mode switch.
    pub fn event_update(&mut self) -> Update {
        self.exchange_mut();
        let mut e = self.exchange.take().expect("just entered");
        let result = self.core.event_update(e.t, &mut e.x, &e.before);
        self.core.indicators(e.t, &e.x, &mut e.before);
        let t = e.t;
        self.exchange = Some(e);
        self.fresh = false;
        let mut update = match result {
            Ok(states_changed) => Update {
                states_changed,
                ..Update::default()
            },
            Err(reason) => Update {
                stop: Some(reason),
                ..Update::default()
            },
        };
        self.report(t, &mut update);
        update
    }

    /// After the host's solver has accepted a step to the current time and state: a state
    /// that is not finite or unbounded ends the run as diverged; tyre saturation, wheel lock
    /// and spin are logged; whether an event update is due.
    pub fn completed_integrator_step(&mut self) -> Update {
        self.exchange_mut();
        let e = self.exchange.as_ref().expect("just entered");
        let t = e.t;
        let mut update = match self.core.completed_step(t, &e.x) {
            Ok(event_due) => Update {
                event_due,
                ..Update::default()
            },
            Err(reason) => Update {
                stop: Some(reason),
                ..Update::default()
            },
        };
        if update.stop.is_none() {
            match self.refresh() {
                Ok(()) => self.core.check_wheels(t, &self.recorder.friction_use),
                Err(reason) => update.stop = Some(reason),
            }
        }
        self.report(t, &mut update);
        update
    }

    /// The events logged since the last report and the stop into `update`, and the run's
    /// end recorded.
    fn report(&mut self, t: f64, update: &mut Update) {
        update.events = self.core.log[self.reported..].to_vec();
        self.reported = self.core.log.len();
        self.events_with_stop.extend(update.events.iter().cloned());
        if let Some(reason) = &update.stop {
            let e = Event {
                time: t,
                what: reason.to_string(),
            };
            update.events.push(e.clone());
            self.events_with_stop.push(e);
            self.stop = Some((reason.clone(), t));
        }
        update.next_time = self.core.next_time_event();
    }

    /// The directional derivative of the state's derivatives along the state direction
    /// `seed`, J·seed with J = ∂ẋ/∂x at the current time and state, into `out`: exact, the
    /// right-hand side in dual numbers seeded along `seed`, but for the rows of a
    /// path-following or reversing driver's states, whose law works on values: those by a
    /// central difference along `seed` of 10⁻⁷ of the states' nominal sizes.
    pub fn directional_derivative(
        &mut self,
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), SimulatorError> {
        self.exchange_mut();
        let e = self.exchange.as_mut().expect("just entered");
        let len = e.x.len();
        if seed.len() != len || out.len() != len {
            return Err(SimulatorError(format!(
                "directional_derivative: the seed and the result have {} and {} entries, the state {len}",
                seed.len(),
                out.len()
            )));
        }
        self.core.model.copy_discrete_to(&mut e.dual);
        for ((d, &x), &s) in e.dual_x.iter_mut().zip(&e.x).zip(seed) {
            *d = variable(x, s);
        }
        e.dual.evaluate(e.t, &e.dual_x, &mut e.dual_dx);
        for (o, &d) in out.iter_mut().zip(&e.dual_dx) {
            *o = parts(d).1;
        }
        if let Some(rows) = self.core.model.driver_states() {
            let reach = seed
                .iter()
                .zip(&e.nominals)
                .map(|(s, nominal)| s.abs() / nominal)
                .fold(0.0, f64::max);
            if reach > 0.0 {
                let h = 1e-7 / reach;
                for (sign, rates) in [(1.0, &mut e.plus), (-1.0, &mut e.minus)] {
                    for ((d, &x), &s) in e.displaced.iter_mut().zip(&e.x).zip(seed) {
                        *d = x + sign * h * s;
                    }
                    self.core.model.evaluate(e.t, &e.displaced, rates);
                }
                for i in rows {
                    out[i] = (e.plus[i] - e.minus[i]) / (2.0 * h);
                }
            }
        }
        Ok(())
    }
}
