//! `roadtrain._native`: the library's vehicles, runs and stepping simulator for Python
//! (`docs/python.md`). The Python package `roadtrain` wraps it with numpy and pandas. Errors
//! raise `RoadtrainError` (a `ValueError`) with the library's and the CLI's wording; long calls
//! release the GIL.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::manoeuvre;
use roadtrain::roll::roll_model;
use roadtrain::sim::{simulate_streaming, Inputs, Settings};
use roadtrain::simulator::{self as stepping, SimulatorSettings, SimulatorState};
use roadtrain::sweep::SweepError;
use roadtrain::vehicle::spec::WheelModel;

/// The most samples a run records, as `roadtrain simulate` allows.
const MAX_SAMPLES: f64 = 1e6;
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{edit, presets, Combination};
use roadtrain_cli::spec;
use roadtrain_report::VehicleSource;

mod study;
mod sweep;

create_exception!(
    _native,
    RoadtrainError,
    PyValueError,
    "A bad vehicle, input or call; the message names the file, field and rule, as the CLI's does."
);

pub(crate) fn err(e: impl std::fmt::Display) -> PyErr {
    RoadtrainError::new_err(e.to_string())
}

/// An error with its whole chain of causes, as the CLI prints it; a sweep's in this API's
/// words ([`sweep_words`]).
pub(crate) fn err_chain(e: anyhow::Error) -> PyErr {
    match e.downcast_ref::<SweepError>() {
        Some(s) => RoadtrainError::new_err(sweep_words(s)),
        None => RoadtrainError::new_err(format!("{e:#}")),
    }
}

/// A sweep's error as this API names things: a key of the dict (not `--vary key`), the
/// design's size `n` (not `--sample`).
pub(crate) fn sweep_words(e: &SweepError) -> String {
    match e {
        SweepError::Spec { spec, message } => format!("`{spec}`: {message}"),
        SweepError::Key(k) => format!("key `{}`: {k}", k.key),
        SweepError::Repeated(k) => {
            format!("key `{k}` is given twice: give each key once, with all its values")
        }
        SweepError::Count { n, message } => format!("n = {n}: {message}"),
        other => other.to_string(),
    }
}

/// What a vehicle is rebuilt from: its text, its name and its tyre directory.
type SourceParts = (String, String, Option<PathBuf>);

/// A vehicle: its source (the TOML text, kept so `with_values` edits it as `roadtrain sweep`
/// does, the name it is reported under, where its tyre files are) and the validated
/// combination.
#[pyclass(module = "roadtrain._native", frozen)]
pub(crate) struct Vehicle {
    pub(crate) source: VehicleSource,
    pub(crate) combination: Combination,
}

impl Vehicle {
    fn build(text: String, file: String, dir: Option<PathBuf>) -> PyResult<Vehicle> {
        let source = VehicleSource { text, file, dir };
        let combination = source.build(&source.text).map_err(err_chain)?;
        Ok(Vehicle {
            source,
            combination,
        })
    }
}

#[pymethods]
impl Vehicle {
    /// A shipped preset by name (`roadtrain.presets()` lists them).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Vehicle> {
        let p = presets::find(name).ok_or_else(|| {
            let names: Vec<&str> = presets::PRESETS.iter().map(|p| p.name).collect();
            err(format!(
                "no preset `{name}`; the presets are {}",
                names.join(", ")
            ))
        })?;
        Vehicle::build(p.toml.to_string(), format!("presets/{}.toml", p.name), None)
    }

    /// A vehicle file; tyre files it names are read beside it (or are shipped ones).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Vehicle> {
        let text = roadtrain_report::text::read(&path).map_err(err_chain)?;
        let dir = Some(path.parent().unwrap_or(Path::new(".")).to_path_buf());
        Vehicle::build(text, path.display().to_string(), dir)
    }

    /// A vehicle from TOML text; `file` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, file = "vehicle.toml"))]
    fn from_toml(text: &str, file: &str) -> PyResult<Vehicle> {
        Vehicle::build(text.to_string(), file.to_string(), None)
    }

    /// The vehicle file's text.
    fn to_toml(&self) -> String {
        self.source.text.clone()
    }

    /// Pickling (Dask sends vehicles to its workers): rebuilt from the text, the name and
    /// the tyre directory.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, SourceParts)> {
        let v = slf.get();
        Ok((
            slf.get_type().getattr("_restore")?,
            (
                v.source.text.clone(),
                v.source.file.clone(),
                v.source.dir.clone(),
            ),
        ))
    }

    /// The inverse of `__reduce__`.
    #[staticmethod]
    #[pyo3(signature = (text, file, dir = None))]
    fn _restore(text: String, file: String, dir: Option<PathBuf>) -> PyResult<Vehicle> {
        Vehicle::build(text, file, dir)
    }

    /// A copy with numeric fields set, keyed as `roadtrain sweep` keys them
    /// (`units.semitrailer.cog_x_m`, `units.dolly.axles[0].x_m`; docs/sweeps.md).
    fn with_values(&self, values: BTreeMap<String, f64>) -> PyResult<Vehicle> {
        let mut text = self.source.text.clone();
        for (key, value) in &values {
            let (edited, _) = edit::set_number(&text, key, *value).map_err(|e| {
                let near = edit::nearest(&self.source.text, key);
                err(format!(
                    "{}: {e}{}",
                    self.source.file,
                    if near.is_empty() {
                        String::new()
                    } else {
                        format!("; near it: {}", near.join(", "))
                    }
                ))
            })?;
            text = edited;
        }
        Vehicle::build(text, self.source.file.clone(), self.source.dir.clone())
    }

    /// The combination's name.
    #[getter]
    fn name(&self) -> String {
        self.combination.name.clone()
    }

    /// Its description.
    #[getter]
    fn description(&self) -> String {
        self.combination.description.clone()
    }

    /// Names of its units, towing unit first.
    #[getter]
    fn units(&self) -> Vec<String> {
        self.combination
            .units
            .iter()
            .map(|u| u.name.clone())
            .collect()
    }

    /// The loader's warnings (unusual values).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.combination
            .warnings
            .iter()
            .map(|w| w.to_string())
            .collect()
    }

    /// Each hinge's jackknife limit \[rad\] backing at the steering lock `lock_deg` \[°\]
    /// (the kinematic bicycle's road-wheel angle): the critical angle beyond which full lock
    /// cannot straighten it (`roadtrain jackknife`, docs/driver.md). Hinge 1 first.
    #[pyo3(signature = (lock_deg = 45.0))]
    fn jackknife_limits(&self, lock_deg: f64) -> PyResult<Vec<f64>> {
        if !(lock_deg > 0.0 && lock_deg < 90.0) {
            return Err(err(format!(
                "lock_deg = {lock_deg}: the steering lock must lie between 0 and 90°"
            )));
        }
        let chain = roadtrain::kinematics::KinematicChain::new(&self.combination).map_err(err)?;
        let limits = chain.jackknife_limits(lock_deg.to_radians());
        Ok(limits[..chain.n_units() - 1].to_vec())
    }

    /// The tyre inspector (`roadtrain tyre`, docs/vehicle-format.md "Road friction") as a
    /// pandas DataFrame: one row per axle and load case (static, and FNOMIN for a Magic
    /// Formula tyre; `scaled` at each of `load_factors` × the static load) with what the
    /// tyre realises on a road of friction `mu` (default 0.8): peak_mu_x, slip_at_peak_x,
    /// peak_mu_y, slip_angle_at_peak_y_rad, sliding_mu_x, mu_y_10deg, mu_y_30deg,
    /// cornering_stiffness_n_rad, longitudinal_stiffness_n, load_factor, ….
    #[pyo3(signature = (mu = None, load_factors = Vec::new()))]
    fn tyres<'py>(
        &self,
        py: Python<'py>,
        mu: Option<f64>,
        load_factors: Vec<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mu = mu.unwrap_or(roadtrain::DRY_ROAD_FRICTION);
        let (lo, hi) = roadtrain::ROAD_FRICTION_RANGE;
        if !(mu.is_finite() && (lo..=hi).contains(&mu)) {
            return Err(err(format!(
                "mu = {mu}: the road's friction must lie within {lo} … {hi}"
            )));
        }
        if let Some(k) = load_factors
            .iter()
            .find(|k| !(k.is_finite() && (0.05..=5.0).contains(*k)))
        {
            return Err(err(format!(
                "load_factors: {k} must lie within 0.05 … 5 (multiples of the static load)"
            )));
        }
        let reports = roadtrain::tyre::inspect::inspect_at(&self.combination, mu, &load_factors);
        let text = serde_json::to_string(&reports).map_err(err)?;
        let records = py.import("json")?.call_method1("loads", (text,))?;
        py.import("pandas")?.getattr("DataFrame")?.call1((records,))
    }

    fn __repr__(&self) -> String {
        format!(
            "Vehicle({:?} from {})",
            self.combination.name, self.source.file
        )
    }
}

/// A finished run: columns (names with units in them), values, how it ended, its events.
#[pyclass(module = "roadtrain._native", frozen)]
pub(crate) struct Run {
    names: Vec<String>,
    units: Vec<String>,
    values: Vec<Vec<f64>>,
    stop_reason: String,
    stop_time: f64,
    completed: bool,
    events: Vec<(f64, String)>,
}

impl Run {
    /// A run of `trajectory` whose columns are `values` (one vector per column).
    pub(crate) fn new(trajectory: &Trajectory, values: Vec<Vec<f64>>, completed: bool) -> Run {
        Run {
            names: trajectory.columns.iter().map(|c| c.name.clone()).collect(),
            units: trajectory
                .columns
                .iter()
                .map(|c| c.unit.to_string())
                .collect(),
            values,
            stop_reason: trajectory.stop.to_string(),
            stop_time: trajectory.stop_time,
            completed,
            events: trajectory
                .events
                .iter()
                .map(|e| (e.time, e.what.clone()))
                .collect(),
        }
    }

    /// A recorded trajectory (its columns hold their samples) as a run.
    pub(crate) fn recorded(trajectory: &Trajectory, completed: bool) -> Run {
        let values = trajectory
            .columns
            .iter()
            .map(|c| c.values.clone())
            .collect();
        Run::new(trajectory, values, completed)
    }
}

#[pymethods]
impl Run {
    /// Column names, in the CSV's order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.names.clone()
    }

    /// Column name → SI unit.
    #[getter]
    fn units(&self) -> BTreeMap<String, String> {
        self.names
            .iter()
            .cloned()
            .zip(self.units.iter().cloned())
            .collect()
    }

    /// A column's values.
    fn column(&self, name: &str) -> PyResult<Vec<f64>> {
        let k = self
            .names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| err(format!("no column `{name}` (Run.columns lists them)")))?;
        Ok(self.values[k].clone())
    }

    /// Why the run ended, in words ("reached the end time", "jackknife: …").
    #[getter]
    fn stop_reason(&self) -> String {
        self.stop_reason.clone()
    }

    /// When it ended \[s\].
    #[getter]
    fn stop_time(&self) -> f64 {
        self.stop_time
    }

    /// Whether it reached its end time (or the standstill of a braking test).
    #[getter]
    fn completed(&self) -> bool {
        self.completed
    }

    /// Events, each `{"time_s": …, "what": …}`.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.events
            .iter()
            .map(|(t, what)| {
                let d = PyDict::new(py);
                d.set_item("time_s", t)?;
                d.set_item("what", what)?;
                Ok(d)
            })
            .collect()
    }

    fn __len__(&self) -> usize {
        self.values.first().map_or(0, Vec::len)
    }
}

/// The steer input of a `simulate` call: a spec string or (times, angles).
fn steer_of(steer: &Bound<'_, PyAny>) -> PyResult<SteerInput> {
    if let Ok(s) = steer.extract::<String>() {
        return spec::steer(&s).map_err(|e| err(format!("steer: {e:#}")));
    }
    let (time, angle): (Vec<f64>, Vec<f64>) = steer.extract().map_err(|_| {
        err("steer: a spec string (\"sine:amp=2deg,freq=0.4Hz\") or a pair (times [s], road-wheel angles [rad])")
    })?;
    if time.len() != angle.len() || time.len() < 2 {
        return Err(err(format!(
            "steer: {} times and {} angles; a table needs two rows or more, as many angles as times",
            time.len(),
            angle.len()
        )));
    }
    for k in 0..time.len() {
        if !time[k].is_finite() || !angle[k].is_finite() {
            return Err(err(format!("steer: row {k} is not finite")));
        }
        if k > 0 && time[k] < time[k - 1] + spec::MIN_TABLE_STEP * (1.0 - 1e-6) {
            return Err(err(format!(
                "steer: row {k}: t = {} s: the times must increase by at least {} s (previous {})",
                time[k],
                spec::MIN_TABLE_STEP,
                time[k - 1]
            )));
        }
    }
    Ok(SteerInput::Table { time, angle })
}

/// Runs `vehicle`, as `roadtrain simulate` does (the same checks and messages).
#[pyfunction]
#[pyo3(signature = (vehicle, *, steer=None, speed_kmh=None, duration_s=None, manoeuvre=None,
    settings=None, brake=None, mu=None, inputs=None, dt=0.01, grade=None, cross_slope=None,
    powertrain=false, abs=false, roll=None, wheels=None))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    vehicle: &Vehicle,
    steer: Option<&Bound<'_, PyAny>>,
    speed_kmh: Option<f64>,
    duration_s: Option<f64>,
    manoeuvre: Option<&str>,
    settings: Option<BTreeMap<String, f64>>,
    brake: Option<Vec<String>>,
    mu: Option<f64>,
    inputs: Option<BTreeMap<String, f64>>,
    dt: f64,
    grade: Option<&str>,
    cross_slope: Option<&str>,
    powertrain: bool,
    abs: bool,
    roll: Option<&str>,
    wheels: Option<&str>,
) -> PyResult<Run> {
    let c = &vehicle.combination;
    let (mut run_inputs, mut run_settings) =
        prepared(py, c, manoeuvre, steer, speed_kmh, duration_s, settings)?;
    limits(&mut run_settings, duration_s, dt, mu)?;
    road_and_brakes(c, &mut run_inputs, brake, grade, cross_slope)?;
    fidelity(c, &mut run_settings, powertrain, abs)?;
    if let Some(r) = roll {
        run_settings.roll = Some(roll_model(r, c).map_err(|e| err(format!("roll {e}")))?);
    }
    if let Some(w) = wheels {
        run_settings.wheels = Some(WheelModel::parse(w).map_err(|e| err(format!("wheels {e}")))?);
    }
    if let Some(why) = roadtrain::wheel_slip::refusal(c, &run_inputs, &run_settings) {
        return Err(err(why));
    }
    let channels: Vec<(String, f64)> = inputs.unwrap_or_default().into_iter().collect();
    let (trajectory, values) = recorded(py, c, &run_inputs, &run_settings, &channels)?;
    let completed = match manoeuvre.and_then(manoeuvre::find) {
        Some(m) => m.completed(&trajectory),
        None => matches!(trajectory.stop, StopReason::EndTime),
    };
    Ok(Run::new(&trajectory, values, completed))
}

/// The inputs and settings of `manoeuvre` with its `settings`, or of the open-loop run that
/// `steer`, `speed_kmh` and `duration_s` give.
fn prepared(
    py: Python<'_>,
    c: &Combination,
    manoeuvre: Option<&str>,
    steer: Option<&Bound<'_, PyAny>>,
    speed_kmh: Option<f64>,
    duration_s: Option<f64>,
    settings: Option<BTreeMap<String, f64>>,
) -> PyResult<(Inputs, Settings)> {
    Ok(match manoeuvre {
        Some(name) => {
            if steer.is_some() || speed_kmh.is_some() {
                return Err(err("manoeuvre sets steer and speed itself: use settings={\"speed_kmh\": …} instead of steer or speed_kmh"));
            }
            let m = manoeuvre::find(name).ok_or_else(|| {
                let names: Vec<&str> = manoeuvre::CATALOGUE.iter().map(|m| m.name).collect();
                err(format!(
                    "no manoeuvre `{name}`; the catalogue has {}",
                    names.join(", ")
                ))
            })?;
            let sets: Vec<(String, f64)> = settings.unwrap_or_default().into_iter().collect();
            let values = m.values(&sets).map_err(err)?;
            let run = py.allow_threads(|| m.prepare(c, &values)).map_err(err)?;
            (run.inputs, run.settings)
        }
        None => {
            if settings.is_some() {
                return Err(err(
                    "settings are a manoeuvre's parameters: give manoeuvre= too",
                ));
            }
            let speed = speed_kmh.ok_or_else(|| err("speed_kmh is needed without a manoeuvre"))?;
            if !(speed.is_finite() && (0.1..=250.0).contains(&speed)) {
                return Err(err(format!(
                    "speed_kmh = {speed}: must lie within 0.1 … 250 km/h"
                )));
            }
            let duration =
                duration_s.ok_or_else(|| err("duration_s is needed without a manoeuvre"))?;
            let steer = match steer {
                Some(s) => steer_of(s)?,
                None => SteerInput::Constant { angle: 0.0 },
            };
            let u = speed / 3.6;
            (
                Inputs::new(steer, SpeedControl::Hold { target: u }, u),
                Settings::new(duration),
            )
        }
    })
}

/// The run's duration, sample interval and road friction, within the command line's bounds
/// (at most its samples).
fn limits(
    run_settings: &mut Settings,
    duration_s: Option<f64>,
    dt: f64,
    mu: Option<f64>,
) -> PyResult<()> {
    if let Some(d) = duration_s {
        if !(d.is_finite() && (1e-3..=1e4).contains(&d)) {
            return Err(err(format!(
                "duration_s = {d}: must lie within 0.001 … 10000 s"
            )));
        }
        run_settings.duration = d;
    }
    if !(dt.is_finite() && (1e-4..=10.0).contains(&dt)) {
        return Err(err(format!("dt = {dt}: must lie within 0.0001 … 10 s")));
    }
    run_settings.output_interval = dt;
    // The samples a run keeps in memory, bounded as the command line bounds them.
    let samples = run_settings.duration / dt;
    if samples > MAX_SAMPLES {
        return Err(err(format!(
            "duration_s = {} s at dt = {dt} s would record {} samples; at most {} (raise dt)",
            roadtrain::number::short(run_settings.duration),
            roadtrain::number::short(samples.ceil()),
            roadtrain::number::short(MAX_SAMPLES)
        )));
    }
    if let Some(m) = mu {
        let (lo, hi) = roadtrain::ROAD_FRICTION_RANGE;
        if !(m.is_finite() && (lo..=hi).contains(&m)) {
            return Err(err(format!(
                "mu = {m}: the road's friction must lie within {lo} … {hi}"
            )));
        }
        run_settings.road_friction = m;
    }
    Ok(())
}

/// The brake applications, grade and cross-slope, as `roadtrain simulate --brake/--grade/
/// --cross-slope` read them.
fn road_and_brakes(
    c: &Combination,
    run_inputs: &mut Inputs,
    brake: Option<Vec<String>>,
    grade: Option<&str>,
    cross_slope: Option<&str>,
) -> PyResult<()> {
    for b in brake.unwrap_or_default() {
        run_inputs
            .brakes
            .push(spec::brake(&b, c, "brake").map_err(|e| err(format!("{e:#}")))?);
    }
    if let Some(g) = grade {
        run_inputs.road.grade = spec::slope(g, "grade").map_err(|e| err(format!("{e:#}")))?;
    }
    if let Some(q) = cross_slope {
        run_inputs.road.cross_slope =
            spec::slope(q, "cross_slope").map_err(|e| err(format!("{e:#}")))?;
    }
    Ok(())
}

/// `powertrain` and `abs`, refused for a vehicle without them.
fn fidelity(
    c: &Combination,
    run_settings: &mut Settings,
    powertrain: bool,
    abs: bool,
) -> PyResult<()> {
    if powertrain {
        if c.powertrain.is_none() {
            return Err(err(format!(
                "powertrain: `{}` has no `powertrain` table in its vehicle file",
                c.name
            )));
        }
        run_settings.powertrain = true;
    }
    if abs {
        if !c.has_abs() {
            return Err(err(format!(
                "abs: `{}` has no axle with anti-lock braking",
                c.name
            )));
        }
        run_settings.abs = true;
    }
    Ok(())
}

/// The run, every sample kept (the stepping simulator with `channels` held), as columns.
fn recorded(
    py: Python<'_>,
    c: &Combination,
    run_inputs: &Inputs,
    run_settings: &Settings,
    channels: &[(String, f64)],
) -> PyResult<(roadtrain::trajectory::Trajectory, Vec<Vec<f64>>)> {
    let (trajectory, rows) = py
        .allow_threads(|| -> Result<_, String> {
            let mut rows: Vec<Vec<f64>> = Vec::new();
            let mut sink = |row: &[f64]| -> Result<(), String> {
                rows.push(row.to_vec());
                Ok(())
            };
            let t = if channels.is_empty() {
                simulate_streaming(c, run_inputs, run_settings, &mut sink)
            } else {
                stepping::simulate_with_channels(c, run_inputs, run_settings, channels, &mut sink)
                    .map_err(|e| e.to_string())?
            };
            Ok((t, rows))
        })
        .map_err(err)?;
    let n = trajectory.columns.len();
    let mut values = vec![Vec::with_capacity(rows.len()); n];
    for r in &rows {
        for (k, v) in r.iter().enumerate() {
            values[k].push(*v);
        }
    }
    Ok((trajectory, values))
}

/// A saved simulator state (`Simulator.get_state()`), to restore with `set_state`.
#[pyclass(module = "roadtrain._native", frozen)]
struct State(SimulatorState);

#[pymethods]
impl State {
    /// Its time \[s\].
    #[getter]
    fn time(&self) -> f64 {
        self.0.time()
    }
}

/// The stepping simulator (docs/cosimulation.md): set inputs, advance, read outputs.
#[pyclass(module = "roadtrain._native", unsendable)]
struct Simulator(stepping::Simulator);

#[pymethods]
impl Simulator {
    /// A simulator of `vehicle` in straight running at `initial_speed_m_s`.
    #[new]
    #[pyo3(signature = (vehicle, initial_speed_m_s = 80.0 / 3.6, mu_scale = 1.0, roll = None, wheels = None))]
    fn new(
        vehicle: &Vehicle,
        initial_speed_m_s: f64,
        mu_scale: f64,
        roll: Option<&str>,
        wheels: Option<&str>,
    ) -> PyResult<Simulator> {
        let mut s = SimulatorSettings::new(initial_speed_m_s);
        s.mu_scale = mu_scale;
        if let Some(r) = roll {
            let c = &vehicle.combination;
            s.run.roll = Some(roll_model(r, c).map_err(|e| err(format!("roll {e}")))?);
        }
        if let Some(w) = wheels {
            s.run.wheels = Some(WheelModel::parse(w).map_err(|e| err(format!("wheels {e}")))?);
        }
        Ok(Simulator(
            stepping::Simulator::new(&vehicle.combination, &s).map_err(err)?,
        ))
    }

    /// The input channels: name → (unit, description).
    fn inputs(&self) -> BTreeMap<String, (String, String)> {
        self.0
            .inputs()
            .iter()
            .map(|c| (c.name.clone(), (c.unit.to_string(), c.description.clone())))
            .collect()
    }

    /// Sets input channels by name (SI units); a bad one raises and none is set.
    #[pyo3(signature = (**channels))]
    fn set_inputs(&mut self, channels: Option<BTreeMap<String, f64>>) -> PyResult<()> {
        let channels = channels.unwrap_or_default();
        let pairs: Vec<(&str, f64)> = channels.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        self.0.set_inputs(&pairs).map_err(err)
    }

    /// Unsets an input channel: the built-in behaviour holds again.
    fn clear_input(&mut self, name: &str) -> PyResult<()> {
        self.0.clear_input(name).map_err(err)
    }

    /// Advances to time `t` \[s\] with the inputs held; returns
    /// `{"time": …, "events": [{"time_s", "what"}], "stop": reason or None}`.
    fn advance_to<'py>(&mut self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyDict>> {
        let a = self.0.advance_to(t).map_err(err)?;
        let d = PyDict::new(py);
        d.set_item("time", a.time)?;
        let events = a
            .events
            .iter()
            .map(|e| {
                let ev = PyDict::new(py);
                ev.set_item("time_s", e.time)?;
                ev.set_item("what", &e.what)?;
                Ok(ev)
            })
            .collect::<PyResult<Vec<_>>>()?;
        d.set_item("events", events)?;
        d.set_item("stop", a.stop.map(|s| s.to_string()))?;
        Ok(d)
    }

    /// Advances by `h` \[s\]; as `advance_to`.
    fn step<'py>(&mut self, py: Python<'py>, h: f64) -> PyResult<Bound<'py, PyDict>> {
        let t = self.0.time() + h;
        if !(h.is_finite() && h > 0.0) {
            return Err(err(format!(
                "step({h}): the step must be a positive number of seconds"
            )));
        }
        self.advance_to(py, t)
    }

    /// The outputs at the current time: column name → value (SI).
    fn outputs(&mut self) -> BTreeMap<String, f64> {
        let names: Vec<String> = self
            .0
            .output_columns()
            .iter()
            .map(|c| c.name.clone())
            .collect();
        names
            .into_iter()
            .zip(self.0.outputs().iter().copied())
            .collect()
    }

    /// The current time \[s\].
    #[getter]
    fn time(&self) -> f64 {
        self.0.time()
    }

    /// Saves everything the future depends on.
    fn get_state(&self) -> State {
        State(self.0.state())
    }

    /// Restores a saved state; the run continues from it bit for bit.
    fn set_state(&mut self, state: &State) -> PyResult<()> {
        self.0.set_state(&state.0).map_err(err)
    }
}

/// The shipped presets' names.
#[pyfunction]
fn presets_list() -> Vec<String> {
    presets::PRESETS
        .iter()
        .map(|p| p.name.to_string())
        .collect()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RoadtrainError", m.py().get_type::<RoadtrainError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Vehicle>()?;
    m.add_class::<Run>()?;
    m.add_class::<State>()?;
    m.add_class::<Simulator>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(presets_list, m)?)?;
    study::register(m)?;
    sweep::register(m)?;
    Ok(())
}
