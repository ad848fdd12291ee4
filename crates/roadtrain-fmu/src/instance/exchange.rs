//! The Model Exchange calls of an instance (FMI 2 and 3): event and continuous-time modes,
//! the event update, the host's steps, time and continuous states, derivatives, event
//! indicators, nominals and directional derivatives, over the simulator's exchange face
//! (`roadtrain::simulator`, `docs/cosimulation.md`, "Model Exchange").

use roadtrain::simulator::Simulator;

use super::{Instance, Interface, Mode, Status};
use crate::variables::Part;

impl Instance {
    /// The simulator of a Model Exchange instance past initialisation, for the call `what`.
    fn exchange(&mut self, what: &str) -> Result<&mut Simulator, String> {
        if self.interface != Interface::ModelExchange {
            return Err(format!(
                "{what}: a function of Model Exchange, and this instance is for co-simulation"
            ));
        }
        if let Some((why, at)) = &self.ended {
            return Err(format!("{what}: the run ended at t = {at:.6} s ({why})"));
        }
        if self.mode == Mode::Terminated {
            return Err(format!("{what}: called after terminate"));
        }
        self.simulator()
    }

    /// Enters event mode (Model Exchange).
    pub fn enter_event_mode(&mut self) -> Result<(), String> {
        self.exchange("enter event mode")?;
        if !matches!(self.mode, Mode::Continuous | Mode::Event) {
            return Err("enter event mode is allowed in continuous-time mode".into());
        }
        self.mode = Mode::Event;
        Ok(())
    }

    /// Enters continuous-time mode (Model Exchange).
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), String> {
        self.exchange("enter continuous-time mode")?;
        if self.mode != Mode::Event {
            return Err("enter continuous-time mode is allowed in event mode".into());
        }
        self.mode = Mode::Continuous;
        Ok(())
    }

    /// The event update (FMI 2 `fmi2NewDiscreteStates`, FMI 3 `fmi3UpdateDiscreteStates`):
    /// whether the simulation ends, whether the continuous states changed, and the next time
    /// event (host time) \[s\]. A run that ends logs why.
    pub fn update_discrete_states(&mut self) -> Result<(bool, bool, Option<f64>), String> {
        self.locals = None;
        if self.mode != Mode::Event {
            return Err("the discrete states are updated in event mode only".into());
        }
        let start = self.start_time;
        let u = self.exchange("update discrete states")?.event_update();
        Ok(self.after(u, start))
    }

    /// After an accepted integrator step of the host: whether to enter event mode, and
    /// whether the simulation ends.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), String> {
        self.locals = None;
        if self.mode != Mode::Continuous {
            return Err("completed integrator step is called in continuous-time mode".into());
        }
        let start = self.start_time;
        let u = self
            .exchange("completed integrator step")?
            .completed_integrator_step();
        let due = u.event_due;
        let (terminate, _, _) = self.after(u, start);
        Ok((due && !terminate, terminate))
    }

    /// An update's events logged, its stop recorded: (terminate, states changed, next time
    /// event in host time).
    fn after(&mut self, u: roadtrain::simulator::Update, start: f64) -> (bool, bool, Option<f64>) {
        for e in &u.events {
            self.log(
                Status::Ok,
                "events",
                &format!("t = {:.6} s: {}", e.time + start, e.what),
            );
        }
        if let Some(stop) = &u.stop {
            let why = stop.to_string();
            let at = self.time();
            self.log(
                Status::Warning,
                "logStatusWarning",
                &format!("the run ended at t = {at:.6} s: {why}"),
            );
            self.ended = Some((why, at));
        }
        (
            u.stop.is_some(),
            u.states_changed,
            u.next_time.map(|t| t + start),
        )
    }

    /// Sets the time (host time) \[s\].
    pub fn set_time(&mut self, t: f64) -> Result<(), String> {
        self.locals = None;
        let start = self.start_time;
        self.exchange("set time")?
            .set_time(t - start)
            .map_err(|e| e.to_string())
    }

    /// Number of continuous states.
    pub fn state_count(&mut self) -> Result<usize, String> {
        Ok(self
            .exchange("the number of states")?
            .continuous_states()
            .len())
    }

    /// Number of event indicators.
    pub fn indicator_count(&mut self) -> Result<usize, String> {
        Ok(self
            .exchange("the number of event indicators")?
            .event_indicator_count())
    }

    /// Copies the continuous states into `x`.
    pub fn get_states(&mut self, x: &mut [f64]) -> Result<(), String> {
        let sim = self.exchange("get continuous states")?;
        let states = sim.continuous_states();
        sized("get continuous states", x.len(), states.len(), "states")?;
        x.copy_from_slice(states);
        Ok(())
    }

    /// Sets the continuous states.
    pub fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.locals = None;
        if let Some(bad) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "set continuous states: state {bad} = {}: must be finite",
                x[bad]
            ));
        }
        self.exchange("set continuous states")?
            .set_continuous_states(x)
            .map_err(|e| e.to_string())
    }

    /// The derivatives into `dx`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        let sim = self.exchange("get derivatives")?;
        sized(
            "get derivatives",
            dx.len(),
            sim.continuous_states().len(),
            "states",
        )?;
        sim.derivatives(dx);
        Ok(())
    }

    /// The event indicators into `z`.
    pub fn get_indicators(&mut self, z: &mut [f64]) -> Result<(), String> {
        let sim = self.exchange("get event indicators")?;
        sized(
            "get event indicators",
            z.len(),
            sim.event_indicator_count(),
            "indicators",
        )?;
        sim.event_indicators(z);
        Ok(())
    }

    /// The states' nominal sizes into `x`.
    pub fn get_nominals(&mut self, x: &mut [f64]) -> Result<(), String> {
        let sim = self.exchange("get nominals of continuous states")?;
        let names = sim.continuous_state_names();
        sized("get nominals", x.len(), names.len(), "states")?;
        for (v, (_, nominal)) in x.iter_mut().zip(names) {
            *v = nominal;
        }
        Ok(())
    }

    /// The directional derivative of the derivatives `unknowns` along the states `knowns`
    /// with seed `seed`, into `out`: the only partial derivatives provided are those of the
    /// state derivatives with respect to the states (what implicit host solvers ask for).
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), String> {
        let part = |vr: u32| {
            self.index
                .get(&vr)
                .map(|&k| self.vars[k].part)
                .ok_or_else(|| format!("value reference {vr} is not a variable of this FMU"))
        };
        let mut rows = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            match part(vr)? {
                Part::Derivative(i) => rows.push(i),
                _ => return Err(format!("directional derivative: value reference {vr} is not a state derivative (the FMU gives ∂ẋ/∂x only)")),
            }
        }
        let mut cols = Vec::with_capacity(knowns.len());
        for &vr in knowns {
            match part(vr)? {
                Part::State(j) => cols.push(j),
                _ => return Err(format!("directional derivative: value reference {vr} is not a continuous state (the FMU gives ∂ẋ/∂x only)")),
            }
        }
        let sim = self.exchange("get directional derivative")?;
        let n = sim.continuous_states().len();
        let mut v = vec![0.0; n];
        for (&j, &s) in cols.iter().zip(seed) {
            v[j] += s;
        }
        let mut jv = vec![0.0; n];
        sim.directional_derivative(&v, &mut jv)
            .map_err(|e| e.to_string())?;
        for (o, &i) in out.iter_mut().zip(&rows) {
            *o = jv[i];
        }
        Ok(())
    }
}

/// An array of `got` values where the FMU has `n` `things`: refused by `what` unless equal.
fn sized(what: &str, got: usize, n: usize, things: &str) -> Result<(), String> {
    if got == n {
        Ok(())
    } else {
        Err(format!(
            "{what}: {got} values asked for, the FMU has {n} {things}"
        ))
    }
}
