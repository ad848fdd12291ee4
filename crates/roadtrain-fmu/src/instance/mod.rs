//! One FMU instance, whichever FMI version and interface call it: the vehicle (and a packed
//! manoeuvre) from the FMU's resources, the variables, the parameter and input values, the
//! stepping simulator and the call sequence (instantiated → initialisation → stepping, or
//! event and continuous-time modes for Model Exchange → terminated). Every error is a
//! message for the host's logger, worded as the library and the CLI word it.

mod exchange;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use roadtrain::manoeuvre::{self, Manoeuvre, Values};
use roadtrain::sim::{Method, Settings};
use roadtrain::simulator::{Simulator, SimulatorSettings, SimulatorState};
use roadtrain::vehicle::{from_toml_with, presets, Combination};

use crate::variables::{
    variables, Acts, Causality, Kind, Part, Variable, DEFAULT_INITIAL_SPEED, VR_ABS,
    VR_CROSS_SLOPE, VR_EVENT_COUNT, VR_GRADE, VR_INITIAL_SPEED, VR_JACKKNIFE, VR_MU_SCALE,
    VR_RUN_ENDED, VR_TIME, VR_TOLERANCE, VR_WHEELS,
};

/// The vehicle file inside the FMU's `resources/`.
pub const VEHICLE_FILE: &str = "vehicle.toml";

/// The packed manoeuvre inside the FMU's `resources/`, if any: its catalogue id on the first
/// line, then one `key = value` per parameter set.
pub const MANOEUVRE_FILE: &str = "manoeuvre.txt";

/// The interface a host instantiates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// Co-Simulation: the FMU integrates between communication points.
    CoSimulation,
    /// Model Exchange: the host's solver integrates the continuous states.
    ModelExchange,
}

/// The text of a packed manoeuvre: `id`, then the parameters set.
pub fn manoeuvre_text(id: &str, sets: &[(String, f64)]) -> String {
    let mut s = format!("{id}\n");
    for (k, v) in sets {
        s.push_str(&format!("{k} = {v:?}\n"));
    }
    s
}

/// The manoeuvre and values of a packed manoeuvre's text.
pub fn read_manoeuvre(text: &str) -> Result<(&'static Manoeuvre, Values), String> {
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let id = lines.next().unwrap_or("");
    let m = manoeuvre::find(id)
        .ok_or_else(|| format!("{MANOEUVRE_FILE}: `{id}` is not a manoeuvre of the catalogue"))?;
    let mut sets = Vec::new();
    for line in lines {
        let (k, v) = line
            .split_once('=')
            .ok_or_else(|| format!("{MANOEUVRE_FILE}: `{line}` is not `key = value`"))?;
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| format!("{MANOEUVRE_FILE}: `{line}`: the value is not a number"))?;
        sets.push((k.trim().to_string(), v));
    }
    let values = m.values(&sets).map_err(|e| e.to_string())?;
    Ok((m, values))
}

/// An FMI status, common to both versions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// Done.
    Ok,
    /// Done, with something to say.
    Warning,
    /// The step could not be completed (the run ended inside it).
    Discard,
    /// The call failed; the instance can go on after a reset or a restored state.
    Error,
    /// The instance is unusable.
    Fatal,
}

/// Where an instance is in the call sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// After instantiate.
    Instantiated,
    /// In initialisation mode.
    Initialization,
    /// Stepping (Co-Simulation).
    Step,
    /// Event mode (Model Exchange).
    Event,
    /// Continuous-time mode (Model Exchange).
    Continuous,
    /// After terminate.
    Terminated,
}

/// The host's logger: status, category, message.
pub type Logger = Box<dyn Fn(Status, &str, &str)>;

/// The instantiation token (FMI 2 GUID) of a vehicle file: from the SHA-256 of its text and the
/// program version, so an FMU's binary refuses resources that are not its own.
pub fn token(vehicle_text: &str) -> String {
    token_with(vehicle_text, None)
}

/// The instantiation token of a vehicle file and a packed manoeuvre's text.
pub fn token_with(vehicle_text: &str, manoeuvre: Option<&str>) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    h.update(env!("CARGO_PKG_VERSION").as_bytes());
    h.update([0u8]);
    h.update(vehicle_text.as_bytes());
    if let Some(m) = manoeuvre {
        h.update([0u8]);
        h.update(m.as_bytes());
    }
    let hex: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// Builds the combination of a vehicle file, its tyre files read beside it in `dir` (or among
/// the shipped ones).
pub fn combination(text: &str, file: &str, dir: &Path) -> Result<Combination, String> {
    let tyres = |name: &str| -> Result<String, String> {
        match std::fs::read_to_string(dir.join(name)) {
            Ok(t) => Ok(t),
            Err(e) => presets::tyre_file(name)
                .map(str::to_string)
                .ok_or_else(|| format!("tyre file `{name}`: {e}")),
        }
    };
    from_toml_with(text, file, &tyres).map_err(|e| e.to_string())
}

/// A saved state: the simulator's and the values of the parameters and inputs.
#[derive(Debug, Clone)]
pub struct Saved {
    sim: Option<SimulatorState>,
    values: Vec<f64>,
    mode: Mode,
    start_time: f64,
    ended: Option<(String, f64)>,
}

/// One instance.
pub struct Instance {
    /// The host's name for it.
    pub name: String,
    /// The interface it was instantiated for.
    pub interface: Interface,
    combination: Combination,
    /// The packed manoeuvre, if any.
    manoeuvre: Option<(&'static Manoeuvre, Values)>,
    vars: Vec<Variable>,
    index: HashMap<u32, usize>,
    /// Value of every variable that has one kept here (parameters, inputs).
    values: Vec<f64>,
    sim: Option<Simulator>,
    /// The mode.
    pub mode: Mode,
    logger: Logger,
    /// Whether the host wants debug messages.
    pub logging_on: bool,
    start_time: f64,
    /// Why and when the run ended.
    pub ended: Option<(String, f64)>,
    /// The derivatives and event indicators at the current time, state and inputs, once a
    /// local variable has been read (a host that reads every variable at every step
    /// evaluates the model once); cleared by every call that changes any of them.
    locals: Option<(Vec<f64>, Vec<f64>)>,
}

impl Instance {
    /// An instance of the FMU whose resources are in `resources`, checked against the
    /// instantiation token the host read in the modelDescription.
    pub fn new(
        name: &str,
        interface: Interface,
        resources: &Path,
        expected_token: Option<&str>,
        logger: Logger,
    ) -> Result<Instance, String> {
        let file = resources.join(VEHICLE_FILE);
        let text = std::fs::read_to_string(&file).map_err(|e| {
            format!(
                "cannot read the FMU's vehicle file `{}`: {e}",
                file.display()
            )
        })?;
        let manoeuvre_file = resources.join(MANOEUVRE_FILE);
        let manoeuvre_text = if manoeuvre_file.exists() {
            Some(std::fs::read_to_string(&manoeuvre_file).map_err(|e| {
                format!(
                    "cannot read the FMU's manoeuvre `{}`: {e}",
                    manoeuvre_file.display()
                )
            })?)
        } else {
            None
        };
        if let Some(t) = expected_token {
            let own = token_with(&text, manoeuvre_text.as_deref());
            if t != own {
                return Err(format!(
                    "the instantiation token {t} is not this FMU's ({own}): its resources belong to another vehicle or version"
                ));
            }
        }
        let combination = combination(&text, VEHICLE_FILE, resources)?;
        let manoeuvre = manoeuvre_text.as_deref().map(read_manoeuvre).transpose()?;
        let (probe, settings) = probe(&combination, manoeuvre.as_ref())?;
        let vars = variables(&probe, settings.as_ref());
        let index = vars.iter().enumerate().map(|(k, v)| (v.vr, k)).collect();
        let values = vars.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        Ok(Instance {
            name: name.to_string(),
            interface,
            combination,
            manoeuvre,
            vars,
            index,
            values,
            sim: None,
            mode: Mode::Instantiated,
            logger,
            logging_on: false,
            start_time: 0.0,
            ended: None,
            locals: None,
        })
    }

    /// Passes a message to the host's logger.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        (self.logger)(status, category, message);
    }

    /// Logs an error and returns the status.
    pub fn fail(&self, message: &str) -> Status {
        self.log(Status::Error, "logStatusError", message);
        Status::Error
    }

    fn var(&self, vr: u32) -> Result<usize, String> {
        self.index
            .get(&vr)
            .copied()
            .ok_or_else(|| format!("value reference {vr} is not a variable of this FMU"))
    }

    /// The index of variable `vr`, which the host reads or writes as a `kind`.
    fn var_of_kind(&self, vr: u32, kind: Kind) -> Result<usize, String> {
        let k = self.var(vr)?;
        let v = &self.vars[k];
        if v.kind != kind {
            return Err(format!(
                "variable `{}` (value reference {vr}) is a {:?}, not a {kind:?}",
                v.name, v.kind
            ));
        }
        Ok(k)
    }

    fn value_of(&self, vr: u32) -> f64 {
        self.index.get(&vr).map_or(0.0, |&k| self.values[k])
    }

    /// The simulator, built from the parameters on first use (and handed to the host's
    /// solver for Model Exchange).
    fn simulator(&mut self) -> Result<&mut Simulator, String> {
        if self.sim.is_none() {
            let mut sim = self.build()?;
            for (k, v) in self.vars.iter().enumerate() {
                if v.causality == Causality::Input {
                    apply(&mut sim, &self.vars, &self.values, k)?;
                }
            }
            if self.interface == Interface::ModelExchange {
                sim.enter_exchange();
            }
            self.sim = Some(sim);
        }
        Ok(self.sim.as_mut().expect("just built"))
    }

    /// A new simulator from the parameters: the packed manoeuvre's run, or straight running.
    fn build(&self) -> Result<Simulator, String> {
        let limit = self.value_of(VR_JACKKNIFE);
        if !(limit.is_finite() && limit > 0.0 && limit <= std::f64::consts::PI) {
            return Err(format!(
                "jackknife_limit_rad = {limit}: must lie within 0 … π rad"
            ));
        }
        let rtol = self.value_of(VR_TOLERANCE);
        if !(rtol.is_finite() && (1e-12..=1e-2).contains(&rtol)) {
            return Err(format!(
                "relative_tolerance = {rtol}: must lie within 1e-12 … 0.01"
            ));
        }
        let abs = self.value_of(VR_ABS) != 0.0;
        let wheels = (self.value_of(VR_WHEELS) != 0.0)
            .then_some(roadtrain::vehicle::spec::WheelModel::QuasiStatic);
        if let Some((m, values)) = &self.manoeuvre {
            let run = m
                .prepare(&self.combination, values)
                .map_err(|e| e.to_string())?;
            let mut settings = run.settings;
            settings.jackknife_limit = limit;
            settings.abs = abs;
            settings.wheels = wheels.or(settings.wheels);
            settings.method = with_tolerance(settings.method, rtol);
            return Simulator::with_inputs(&self.combination, &run.inputs, &settings)
                .map_err(|e| e.to_string());
        }
        let mut s = SimulatorSettings::new(self.value_of(VR_INITIAL_SPEED));
        s.mu_scale = self.value_of(VR_MU_SCALE);
        s.run.jackknife_limit = limit;
        s.run.abs = abs;
        s.run.wheels = wheels;
        let (grade, cross) = (self.value_of(VR_GRADE), self.value_of(VR_CROSS_SLOPE));
        for (name, p) in [("grade_pct", grade), ("cross_slope_pct", cross)] {
            if !(p.is_finite() && p.abs() <= 100.0) {
                return Err(format!("{name} = {p}: must lie within −100 … 100 %"));
            }
        }
        s.road = roadtrain::road::Road::uniform(grade / 100.0, cross / 100.0);
        s.run.method = with_tolerance(s.run.method, rtol);
        Simulator::new(&self.combination, &s).map_err(|e| e.to_string())
    }

    /// The time \[s\].
    pub fn time(&self) -> f64 {
        self.start_time + self.sim.as_ref().map_or(0.0, Simulator::time)
    }

    /// Setup: the start time (the simulator's zero).
    pub fn setup(&mut self, start: f64) -> Result<(), String> {
        if self.mode != Mode::Instantiated {
            return Err("setting up the experiment is only allowed after instantiation".into());
        }
        if !start.is_finite() {
            return Err(format!("start time {start}: must be finite"));
        }
        self.start_time = start;
        Ok(())
    }

    /// Enters initialisation mode.
    pub fn enter_initialization(&mut self) -> Result<(), String> {
        if self.mode != Mode::Instantiated {
            return Err("initialisation mode can only be entered after instantiation".into());
        }
        self.mode = Mode::Initialization;
        Ok(())
    }

    /// Leaves initialisation mode: the simulator starts with the parameters set.
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        if self.mode != Mode::Initialization {
            return Err("exit initialisation mode called outside initialisation mode".into());
        }
        self.simulator()?;
        self.mode = match self.interface {
            Interface::CoSimulation => Mode::Step,
            Interface::ModelExchange => Mode::Event,
        };
        Ok(())
    }

    /// Terminates.
    pub fn terminate(&mut self) -> Result<(), String> {
        if !matches!(
            self.mode,
            Mode::Step | Mode::Initialization | Mode::Event | Mode::Continuous
        ) {
            return Err("terminate called before initialisation or twice".into());
        }
        self.mode = Mode::Terminated;
        Ok(())
    }

    /// Back to the state after instantiation.
    pub fn reset(&mut self) {
        self.locals = None;
        self.sim = None;
        self.values = self.vars.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        self.mode = Mode::Instantiated;
        self.start_time = 0.0;
        self.ended = None;
    }

    /// The kind of variable `vr`.
    pub fn kind(&self, vr: u32) -> Result<Kind, String> {
        Ok(self.vars[self.var(vr)?].kind)
    }

    /// The value of variable `vr` (a Boolean as 0/1, an integer as its value).
    pub fn get(&mut self, vr: u32, kind: Kind) -> Result<f64, String> {
        let k = self.var_of_kind(vr, kind)?;
        if vr == VR_TIME {
            return Ok(self.time());
        }
        if vr == VR_RUN_ENDED {
            return Ok(if self.ended.is_some() { 1.0 } else { 0.0 });
        }
        if vr == VR_EVENT_COUNT {
            return Ok(self.sim.as_ref().map_or(0, |s| s.events().len()) as f64);
        }
        let part = self.vars[k].part;
        if part != Part::None {
            return self.local(part);
        }
        match self.vars[k].column {
            Some(c) => {
                let sim = self.simulator()?;
                Ok(sim.outputs()[c])
            }
            None => Ok(self.values[k]),
        }
    }

    /// Sets variable `vr`: a parameter before stepping, an input any time before terminate.
    /// A bad value is refused with the channel and the rule, and nothing changes.
    pub fn set(&mut self, vr: u32, kind: Kind, value: f64) -> Result<(), String> {
        self.locals = None;
        let k = self.var_of_kind(vr, kind)?;
        let v = &self.vars[k];
        match v.causality {
            Causality::Parameter => {
                if !matches!(self.mode, Mode::Instantiated | Mode::Initialization) {
                    return Err(format!(
                        "parameter `{}` can only be set before the first step",
                        v.name
                    ));
                }
                if !value.is_finite() {
                    return Err(format!("parameter `{}` = {value}: must be finite", v.name));
                }
                let old = self.values[k];
                self.values[k] = value;
                self.sim = None;
                // Check it now, so the error comes from this call.
                if let Err(e) = self.simulator() {
                    self.values[k] = old;
                    self.sim = None;
                    return Err(e);
                }
                Ok(())
            }
            Causality::Input => {
                if self.mode == Mode::Terminated {
                    return Err(format!("input `{}` set after terminate", v.name));
                }
                let old = self.values[k];
                self.values[k] = value;
                let (vars, values) = (&self.vars, &self.values);
                let sim = match self.sim.as_mut() {
                    Some(s) => s,
                    None => {
                        // Built with every input applied, this one included.
                        if let Err(e) = self.simulator() {
                            self.values[k] = old;
                            self.sim = None;
                            return Err(e);
                        }
                        return Ok(());
                    }
                };
                if let Err(e) = apply(sim, vars, values, k) {
                    self.values[k] = old;
                    return Err(e);
                }
                Ok(())
            }
            Causality::Output | Causality::Independent | Causality::Local => Err(format!(
                "variable `{}` cannot be set: it is an {:?}",
                v.name, v.causality
            )
            .to_lowercase()),
        }
    }

    /// One communication step from `t` (which must be the instance's time) by `h` \[s\]. The
    /// run ending inside it gives `Discard`, with the reason logged and `ended` set.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, String> {
        self.locals = None;
        if self.interface == Interface::ModelExchange {
            return Err(
                "do step: this instance is for Model Exchange, where the host integrates".into(),
            );
        }
        if self.mode != Mode::Step {
            return Err("do step called outside step mode (after exit initialisation mode, before terminate)".into());
        }
        if let Some((why, at)) = &self.ended {
            return Err(format!(
                "the run ended at t = {at:.6} s ({why}): no further steps"
            ));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("communication step size {h}: must be positive"));
        }
        let now = self.time();
        if !t.is_finite() || (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(format!(
                "current communication point {t} is not the instance's time {now}"
            ));
        }
        let start = self.start_time;
        let sim = self.simulator()?;
        let target = (t + h - start).max(sim.time());
        let a = sim.advance_to(target).map_err(|e| e.to_string())?;
        for e in &a.events {
            self.log(
                Status::Ok,
                "events",
                &format!("t = {:.6} s: {}", e.time + start, e.what),
            );
        }
        if let Some(stop) = &a.stop {
            let why = stop.to_string();
            self.log(
                Status::Warning,
                "logStatusWarning",
                &format!("the run ended at t = {:.6} s: {why}", a.time + start),
            );
            self.ended = Some((why, a.time + start));
            return Ok(Status::Discard);
        }
        Ok(Status::Ok)
    }

    /// A local variable of Model Exchange: a state, a derivative, an event indicator (in
    /// co-simulation, those of the FMU's own integrator).
    fn local(&mut self, part: Part) -> Result<f64, String> {
        if self.locals.is_none() {
            let sim = self.simulator()?;
            let mut dx = vec![0.0; sim.continuous_states().len()];
            sim.derivatives(&mut dx);
            let mut z = vec![0.0; sim.event_indicator_count()];
            sim.event_indicators(&mut z);
            self.locals = Some((dx, z));
        }
        let (dx, z) = self.locals.as_ref().expect("just computed");
        Ok(match part {
            Part::State(i) => self.simulator()?.continuous_states()[i],
            Part::Derivative(i) => dx[i],
            Part::Indicator(k) => z[k],
            Part::None => unreachable!("only local variables"),
        })
    }

    /// Saves the state.
    pub fn save(&self) -> Saved {
        Saved {
            sim: self.sim.as_ref().map(Simulator::state),
            values: self.values.clone(),
            mode: self.mode,
            start_time: self.start_time,
            ended: self.ended.clone(),
        }
    }

    /// Restores a saved state.
    pub fn restore(&mut self, s: &Saved) -> Result<(), String> {
        self.locals = None;
        if s.values.len() != self.values.len() {
            return Err("the state is of another FMU".into());
        }
        self.values.clone_from(&s.values);
        self.start_time = s.start_time;
        self.sim = None;
        if let Some(state) = &s.sim {
            self.simulator()?
                .set_state(state)
                .map_err(|e| e.to_string())?;
        }
        self.mode = s.mode;
        self.ended.clone_from(&s.ended);
        Ok(())
    }

    /// The variables.
    pub fn variables(&self) -> &[Variable] {
        &self.vars
    }

    /// The FMU's resource directory from an FMI 2 `fmuResourceLocation` URI or an FMI 3
    /// resource path.
    /// On Windows a file URI's path starts with the drive (`file:///C:/fmu/resources`): its
    /// leading `/` is not part of the path.
    pub fn resource_dir(location: &str) -> PathBuf {
        let path = location
            .strip_prefix("file://localhost")
            .or_else(|| location.strip_prefix("file://"))
            .or_else(|| location.strip_prefix("file:"))
            .unwrap_or(location);
        let path = percent_decode(path);
        PathBuf::from(without_slash_before_drive(&path, cfg!(windows)))
    }
}

/// `/C:/fmu` as `C:/fmu` where `windows`; any other path as it is.
fn without_slash_before_drive(path: &str, windows: bool) -> &str {
    let b = path.as_bytes();
    if windows && b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        &path[1..]
    } else {
        path
    }
}

/// Decodes `%xx` escapes of a file URI.
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut k = 0;
    while k < b.len() {
        if b[k] == b'%' && k + 2 < b.len() {
            // Two hex digits, read as bytes (a `%` before a multi-byte character is kept).
            let hex = std::str::from_utf8(&b[k + 1..k + 3]).ok();
            if let Some(v) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(v);
                k += 3;
                continue;
            }
        }
        out.push(b[k]);
        k += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// `method` at relative tolerance `rtol` (and an absolute one of 1/100 of it), if adaptive.
fn with_tolerance(method: Method, rtol: f64) -> Method {
    let atol = rtol / 100.0;
    match method {
        Method::DormandPrince { h_max, .. } => Method::DormandPrince { rtol, atol, h_max },
        Method::Rosenbrock { h_max, .. } => Method::Rosenbrock { rtol, atol, h_max },
        Method::Auto { h_max, .. } => Method::Auto { rtol, atol, h_max },
        Method::Rk4 { h } => Method::Rk4 { h },
    }
}

/// The simulator whose inputs and outputs make the variables: of the packed manoeuvre, or of
/// straight running; with the manoeuvre's settings, which give the parameters' defaults.
pub fn probe(
    c: &Combination,
    manoeuvre: Option<&(&'static Manoeuvre, Values)>,
) -> Result<(Simulator, Option<Settings>), String> {
    let e = |e: roadtrain::simulator::SimulatorError| e.to_string();
    match manoeuvre {
        Some((m, values)) => {
            let run = m.prepare(c, values).map_err(|e| e.to_string())?;
            let sim = Simulator::with_inputs(c, &run.inputs, &run.settings).map_err(e)?;
            Ok((sim, Some(run.settings)))
        }
        None => Ok((
            Simulator::new(c, &SimulatorSettings::new(DEFAULT_INITIAL_SPEED)).map_err(e)?,
            None,
        )),
    }
}

/// Passes input `k`'s value to the simulator.
fn apply(sim: &mut Simulator, vars: &[Variable], values: &[f64], k: usize) -> Result<(), String> {
    let v = &vars[k];
    let value = values[k];
    let e = |e: roadtrain::simulator::SimulatorError| e.to_string();
    match &v.acts {
        Acts::Channel(name) => {
            // An angle with an override acts only while it is on.
            if has_override(vars, name) {
                let on = override_of(vars, values, name);
                if on {
                    sim.set_input(name, value).map_err(e)?;
                }
                // Check the value even while it does not act.
                else if !value.is_finite() || value.abs() > roadtrain::simulator::STEER_LOCK {
                    return Err(format!(
                        "input `{name}` = {value}: beyond the steering lock of ±{:.4} rad (45°) or not finite",
                        roadtrain::simulator::STEER_LOCK
                    ));
                }
                Ok(())
            } else {
                sim.set_input(name, value).map_err(e)
            }
        }
        Acts::TargetSpeed | Acts::ReverseSpeed => {
            if value.is_nan() {
                return Err(format!("input `{}` = NaN: must be a finite number", v.name));
            }
            let most = roadtrain::simulator::MAX_REVERSE_SPEED;
            if v.acts == Acts::ReverseSpeed && !(0.0..=most).contains(&value) {
                return Err(format!(
                    "input `{}` = {value}: a backing speed lies within 0 … {most:.2} m/s (0: forwards)",
                    v.name
                ));
            }
            let of = |acts: Acts| {
                vars.iter()
                    .position(|x| x.acts == acts)
                    .map_or(0.0, |j| values[j])
            };
            let (target, back) = (of(Acts::TargetSpeed), of(Acts::ReverseSpeed));
            if back > 0.0 {
                sim.set_input("target_speed_m_s", -back).map_err(e)
            } else if target < 0.0 {
                sim.clear_input("target_speed_m_s").map_err(e)
            } else {
                sim.set_input("target_speed_m_s", target).map_err(e)
            }
        }
        Acts::SpeedControllerOn => sim
            .set_input("speed_controller_on", if value != 0.0 { 1.0 } else { 0.0 })
            .map_err(e),
        Acts::Override(channel) => {
            if value != 0.0 {
                let angle = vars
                    .iter()
                    .position(|x| &x.name == channel)
                    .map_or(0.0, |j| values[j]);
                sim.set_input(channel, angle).map_err(e)
            } else {
                sim.clear_input(channel).map_err(e)
            }
        }
        Acts::None => Ok(()),
    }
}

/// Whether channel `name` has an override.
fn has_override(vars: &[Variable], name: &str) -> bool {
    vars.iter()
        .any(|x| x.acts == Acts::Override(name.to_string()))
}

/// Whether the override of channel `name` is on.
fn override_of(vars: &[Variable], values: &[f64], name: &str) -> bool {
    vars.iter()
        .position(|x| x.acts == Acts::Override(name.to_string()))
        .is_some_and(|j| values[j] != 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris_become_paths_on_both_systems() {
        assert_eq!(
            Instance::resource_dir("file:///tmp/a%20b/resources"),
            PathBuf::from("/tmp/a b/resources")
        );
        assert_eq!(
            Instance::resource_dir("file://localhost/tmp/x"),
            PathBuf::from("/tmp/x")
        );
        assert_eq!(
            without_slash_before_drive("/Z:/tmp/fmu", true),
            "Z:/tmp/fmu"
        );
        assert_eq!(
            without_slash_before_drive("/Z:/tmp/fmu", false),
            "/Z:/tmp/fmu"
        );
        assert_eq!(without_slash_before_drive("/tmp/fmu", true), "/tmp/fmu");
        // A `%` before a multi-byte character is kept (it split the character and panicked).
        assert_eq!(percent_decode("/a%é/%41"), "/a%é/A");
    }
}
