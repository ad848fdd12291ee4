//! The assessment (`roadtrain assess`, `roadtrain.assess`): runs the manoeuvres the measures
//! need in parallel with the linear stability study at 20–140 km/h in 10 km/h steps
//! ([`run`]), and writes the assessment directory — summary.json, time histories, swept paths,
//! the stability files and report.html ([`Assessed::write`]); the measures table for the
//! terminal ([`table`]).

use anyhow::Result;
use rayon::prelude::*;
use roadtrain::measure::assessment::{
    plan, AssessSettings, Assessment, ManoeuvreRun, MeasureValue, Outcome,
};
use roadtrain::measure::levels::LimitSource;
use roadtrain::measure::longitudinal::{self, Searches};
use roadtrain::trajectory::Trajectory;
use roadtrain::vehicle::Combination;
use serde_json::{json, Map, Value};

use crate::output::Sink;
pub use crate::record::{sha256_hex, Record};
use crate::stability::Study;
use crate::{report, stability, svg, Tick};

/// One manoeuvre's run and result.
pub type Done = ManoeuvreRun;

/// One task of an assessment's work queue.
#[derive(Debug, Clone, Copy)]
enum Task {
    /// The manoeuvre run of this index in the plan.
    Manoeuvre(usize),
    /// The linear stability study.
    Study,
    /// A longitudinal grade or speed search: 0 startability, 1 gradeability A, 2 B.
    Search(usize),
    /// The 100 m acceleration run.
    Acceleration,
}

/// An assessment as run: the combination, its manoeuvres' runs, the linear stability study
/// (or why there is none) and the judged measures, with the record of what was run.
pub struct Assessed {
    /// The combination assessed.
    pub combination: Combination,
    /// The manoeuvres' runs, in plan order.
    pub done: Vec<Done>,
    /// The linear stability study at 20–140 km/h, or why it failed.
    pub study: std::result::Result<Study, String>,
    /// The longitudinal searches (startability, gradeability A and B, acceleration).
    pub longitudinal: Searches,
    /// Runs of the searches kept for the report: the acceleration from rest, the start on
    /// the startability grade found (name, grade \[-\], trajectory).
    pub longitudinal_runs: Vec<(&'static str, f64, Trajectory)>,
    /// The measures, judged.
    pub assessment: Assessment,
    /// What was run and how.
    pub record: Record,
}

/// The road startability runs on: the rules' own where they name one (the Swedish draft's
/// μ = 0.35 at the drive tyres), else the assessment's.
fn startability_friction(c: &Combination, settings: &AssessSettings) -> f64 {
    settings
        .rules
        .startability_friction()
        .and_then(|peak| longitudinal::friction_for_peak(c, peak))
        .unwrap_or(settings.mu)
}

/// The four longitudinal searches of an assessment, two at a time (`compare` runs them beside
/// each vehicle's manoeuvres; `run` interleaves them with its own).
pub fn searches(c: &Combination, settings: &AssessSettings) -> Searches {
    let mu = settings.mu;
    let start_mu = startability_friction(c, settings);
    let ((start, grade_a), (grade_b, accel)) = rayon::join(
        || {
            rayon::join(
                || longitudinal::startability(c, start_mu),
                || longitudinal::gradeability_a(c, mu),
            )
        },
        || {
            rayon::join(
                || longitudinal::gradeability_b(c, mu),
                || longitudinal::acceleration_time(c, mu),
            )
        },
    );
    Searches {
        startability: (start, start_mu),
        gradeability_a: grade_a,
        gradeability_b: grade_b,
        acceleration: accel,
        mu,
    }
}

/// Runs the assessment of `c` as `record` says, calling `tick` after each manoeuvre. A
/// vehicle the linearisation cannot handle still gets its assessment; its study holds why.
pub fn run(c: &Combination, record: Record, tick: Tick) -> Result<Assessed> {
    let settings = &record.settings;
    // The manoeuvres, the linear stability study (20–140 km/h) and the four longitudinal
    // searches run side by side.
    let speeds: Vec<f64> = (2..=14).map(|k| 10.0 * k as f64).collect();
    let runs = plan(settings);
    let mu = settings.mu;
    let start_mu = startability_friction(c, settings);
    let mut done: Vec<Option<Result<Done>>> = (0..runs.len()).map(|_| None).collect();
    let mut study = None;
    let mut start = None;
    let mut grade_a = None;
    let mut grade_b = None;
    let mut accel = None;
    let mut start_run = None;
    {
        // One queue, longest task first, for every worker: the searches and the walking-speed
        // manoeuvres, then the study, then the rest (a static split leaves a core idle at the
        // end).
        let slots: Vec<std::sync::Mutex<&mut Option<Result<Done>>>> =
            done.iter_mut().map(std::sync::Mutex::new).collect();
        let study_slot = std::sync::Mutex::new(&mut study);
        let found = [
            std::sync::Mutex::new(&mut start),
            std::sync::Mutex::new(&mut grade_a),
            std::sync::Mutex::new(&mut grade_b),
        ];
        let accel_slot = std::sync::Mutex::new(&mut accel);
        let start_run_slot = std::sync::Mutex::new(&mut start_run);
        let mut queue: Vec<Task> = (0..runs.len()).map(Task::Manoeuvre).collect();
        queue.sort_by(|a, b| {
            let cost = |t: &Task| match t {
                Task::Manoeuvre(k) => walking_time(runs[*k].0),
                _ => f64::INFINITY,
            };
            cost(b).total_cmp(&cost(a))
        });
        let slow = queue
            .iter()
            .take_while(|t| matches!(t, Task::Manoeuvre(k) if walking_time(runs[*k].0) > 0.1))
            .count();
        queue.insert(slow, Task::Study);
        // The searches first: each is a sequence of runs, the longest tasks of all.
        for (k, task) in [
            Task::Search(0),
            Task::Search(1),
            Task::Search(2),
            Task::Acceleration,
        ]
        .into_iter()
        .enumerate()
        {
            queue.insert(k, task);
        }
        let next = std::sync::atomic::AtomicUsize::new(0);
        rayon::scope(|scope| {
            for _ in 0..rayon::current_num_threads().min(queue.len()) {
                scope.spawn(|_| loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(task) = queue.get(i) else { break };
                    match *task {
                        Task::Manoeuvre(k) => {
                            let (name, sign) = runs[k];
                            let d = ManoeuvreRun::with(c, name, settings, sign).map_err(Into::into);
                            tick();
                            **slots[k].lock().expect("no worker panics") = Some(d);
                        }
                        Task::Study => {
                            let s = stability::study(c, &speeds, 80.0, 0.0);
                            **study_slot.lock().expect("no worker panics") = Some(s);
                        }
                        Task::Search(which) => {
                            let f = match which {
                                0 => longitudinal::startability(c, start_mu),
                                1 => longitudinal::gradeability_a(c, mu),
                                _ => longitudinal::gradeability_b(c, mu),
                            };
                            if let (0, Ok(found)) = (which, &f) {
                                // The start on the grade found, for the report.
                                let run = (found.value > 0.0)
                                    .then(|| {
                                        longitudinal::startability_run(c, found.value, start_mu)
                                            .ok()
                                            .map(|t| (found.value, t))
                                    })
                                    .flatten();
                                **start_run_slot.lock().expect("no worker panics") = run;
                            }
                            **found[which].lock().expect("no worker panics") = Some(f);
                        }
                        Task::Acceleration => {
                            let r = longitudinal::acceleration_run(c, mu);
                            **accel_slot.lock().expect("no worker panics") = Some(r);
                        }
                    }
                });
            }
        });
    }
    let done = done
        .into_iter()
        .map(|d| d.expect("every task ran"))
        .collect::<Result<Vec<_>>>()?;
    let study = study.expect("the study ran").map_err(|e| format!("{e:#}"));
    let accel = accel.expect("the search ran");
    let mut longitudinal_runs = Vec::new();
    if let Ok((_, t)) = &accel {
        longitudinal_runs.push(("acceleration", 0.0, t.clone()));
    }
    if let Some((grade, t)) = start_run {
        longitudinal_runs.push(("startability", grade, t));
    }
    let longitudinal = Searches {
        startability: (start.expect("the search ran"), start_mu),
        gradeability_a: grade_a.expect("the search ran"),
        gradeability_b: grade_b.expect("the search ran"),
        acceleration: accel.map(|(time, _)| time),
        mu,
    };
    let assessment = Assessment::judged_with(c, &done, Some(&longitudinal), settings);
    Ok(Assessed {
        combination: c.clone(),
        done,
        study,
        longitudinal,
        longitudinal_runs,
        assessment,
        record,
    })
}

impl Assessed {
    /// The runs the pictures show: the first direction's (left turns unless only right ones
    /// ran).
    pub fn pictured(&self) -> Vec<&Done> {
        pictured(&self.done, &self.record.settings)
    }

    /// The summary document (`docs/summary.schema.json`).
    pub fn summary(&self) -> Value {
        summary(
            &self.combination,
            &self.assessment,
            &self.done,
            self.study.is_ok(),
            &self.record,
        )
    }

    /// Writes every file of the assessment directory into `dir` (created if missing): the
    /// runs' time histories and events, the swept paths (SVG, GeoJSON), the stability files,
    /// summary.json and report.html. Each file is written whole or not at all.
    #[cfg(unix)]
    pub fn write(&self, dir: &std::path::Path) -> Result<()> {
        crate::output::create_dir(dir)?;
        self.write_to(&crate::output::Dir(dir))
    }

    /// Writes every file of the assessment (as [`Assessed::write`] lists them) into `out`.
    pub fn write_to(&self, out: &dyn Sink) -> Result<()> {
        let c = &self.combination;
        let (assessment, settings) = (&self.assessment, &self.record.settings);
        write_histories(&self.done, settings, out)?;
        for (name, _, t) in &self.longitudinal_runs {
            out.csv(&format!("longitudinal-{name}.csv"), t)?;
            out.events(&format!("longitudinal-{name}.events.csv"), t)?;
        }
        write_swept(c, assessment, &self.done, settings, out)?;
        let pictured = self.pictured();
        let section = match &self.study {
            Ok(s) => {
                stability::write_to(c, s, out)?;
                stability::html_section(c, s)?
            }
            Err(e) => format!(
                "<h2 id=\"stability\">Stability (linearised)</h2><p class=\"tbc\">The linear stability study failed: {}</p>",
                svg::esc(e)
            ),
        };
        out.text(
            "summary.json",
            &serde_json::to_string_pretty(&self.summary())?,
        )?;
        out.text(
            "report.html",
            &report::html(
                c,
                assessment,
                &pictured,
                &section,
                &report::longitudinal_section(c, &self.longitudinal_runs),
                &self.record,
            ),
        )?;
        Ok(())
    }
}

/// The runs the pictures show: the first direction's of `settings`.
fn pictured<'a>(done: &'a [Done], settings: &AssessSettings) -> Vec<&'a Done> {
    let first = settings.direction.signs()[0];
    done.iter().filter(|d| d.direction == first).collect()
}

/// Writes each run's time history (`<stem>.csv`) and events (`<stem>.events.csv`) into
/// `out`: the bulk of the bytes, one file per worker at a time.
pub fn write_histories(done: &[Done], settings: &AssessSettings, out: &dyn Sink) -> Result<()> {
    done.par_iter().try_for_each(|d| -> Result<()> {
        let stem = d.stem(settings);
        out.csv(&format!("{stem}.csv"), &d.trajectory)?;
        out.events(&format!("{stem}.events.csv"), &d.trajectory)
    })
}

/// Writes each swept path of `assessment` into `out` as SVG (drawn over the first direction's
/// run, with its figure's marks) and GeoJSON.
pub fn write_swept(
    c: &Combination,
    assessment: &Assessment,
    done: &[Done],
    settings: &AssessSettings,
    out: &dyn Sink,
) -> Result<()> {
    let pictured = pictured(done, settings);
    for (name, swept) in &assessment.swept {
        out.text(
            &format!("swept-path-{name}.svg"),
            &report::swept_svg(
                c,
                swept,
                assessment.figures.iter().find(|f| f.manoeuvre == *name),
                pictured.iter().find(|d| d.name == *name).copied(),
            ),
        )?;
        out.text(
            &format!("swept-path-{name}.geojson"),
            &report::swept_geojson(swept),
        )?;
    }
    Ok(())
}

/// The time a manoeuvre's default speed takes per metre \[s/m\]: its rank in the work
/// queue (the walking-speed manoeuvres are the long ones).
fn walking_time(name: &str) -> f64 {
    roadtrain::manoeuvre::find(name)
        .and_then(|m| m.params.iter().find(|p| p.key == "speed_kmh"))
        .map_or(0.0, |p| 3.6 / p.default.max(1.0))
}

/// Runs the assessment's manoeuvres in parallel, calling `tick` after each.
pub fn run_manoeuvres(c: &Combination, settings: &AssessSettings, tick: Tick) -> Result<Vec<Done>> {
    let done: Vec<Result<Done>> = plan(settings)
        .par_iter()
        .map(|&(name, sign)| {
            let d = ManoeuvreRun::with(c, name, settings, sign);
            tick();
            Ok(d?)
        })
        .collect();
    done.into_iter().collect()
}

/// One measure as the summary's object.
fn measure_json(m: &MeasureValue) -> Value {
    let v = m.verdict();
    let (status, why, bound) = match &m.outcome {
        Outcome::Measured { .. } => ("measured", Value::Null, Value::Null),
        Outcome::AtLeast { lower, why, .. } => ("at_least", json!(why), json!(lower)),
        Outcome::DidNotComplete(e) => ("did_not_complete", json!(e.to_string()), Value::Null),
        Outcome::NotMeasured { why } => ("not_measured", json!(why), Value::Null),
        Outcome::Failed { why } => ("failed", json!(why), Value::Null),
        Outcome::Implausible { value, why } => ("implausible", json!(why), json!(value)),
    };
    json!({
        "status": status,
        "why": why,
        "value": m.value(),
        "bound": bound,
        "unit": m.unit,
        "limit": v.limit,
        "level": v.level,
        "pass": v.pass,
        "limit_confirmed": m.limit_source != LimitSource::ToBeConfirmed,
        "limit_source": m.limit_source.words(),
        "name": m.name,
        "manoeuvre": m.manoeuvre,
        "how": m.how,
    })
}

/// A steer input as run: its kind and its values in SI units (the calibrated amplitude of an
/// open-loop test).
fn steer_json(s: &roadtrain::driver::SteerInput) -> Value {
    use roadtrain::driver::SteerInput as S;
    match s {
        S::Constant { angle } => json!({"kind": "constant", "angle_rad": angle}),
        S::Step { angle, start } => json!({"kind": "step", "angle_rad": angle, "start_s": start}),
        S::Ramp { angle, rate, start } => {
            json!({"kind": "ramp", "angle_rad": angle, "rate_rad_s": rate, "start_s": start})
        }
        S::Sine {
            amplitude,
            frequency,
            start,
        } => {
            json!({"kind": "sine", "amplitude_rad": amplitude, "frequency_hz": frequency, "start_s": start})
        }
        S::SingleSine {
            amplitude,
            frequency,
            start,
        } => {
            json!({"kind": "single_sine", "amplitude_rad": amplitude, "frequency_hz": frequency, "start_s": start})
        }
        S::Pulse {
            shape,
            amplitude,
            duration,
            start,
        } => {
            json!({"kind": "pulse", "shape": format!("{shape:?}").to_lowercase(), "amplitude_rad": amplitude, "duration_s": duration, "start_s": start})
        }
        other => {
            json!({"kind": format!("{other:?}").split([' ', '{', '(']).next().unwrap_or("other").to_lowercase()})
        }
    }
}

/// The summary document (`docs/summary.schema.json`).
pub fn summary(
    c: &Combination,
    a: &Assessment,
    done: &[Done],
    stability: bool,
    record: &Record,
) -> Value {
    let mut measures = Map::new();
    for m in &a.measures {
        measures.insert(m.id.to_string(), measure_json(m));
    }
    let mut manoeuvres = Map::new();
    for d in done {
        let t = &d.trajectory;
        let stem = d.stem(&record.settings);
        // The parameters as run: every one of the catalogue's, at the assessment's settings.
        let parameters: Map<String, Value> = roadtrain::manoeuvre::find(d.name)
            .and_then(|m| {
                m.values(&record.settings.manoeuvre_settings(d.name, d.direction))
                    .ok()
            })
            .map(|v| v.iter().map(|(k, x)| (k.to_string(), json!(x))).collect())
            .unwrap_or_default();
        let brakes: Vec<Value> = d
            .run
            .inputs
            .brakes
            .iter()
            .map(|b| json!({"start_s": b.start, "ramp_s": b.ramp, "level": format!("{:?}", b.level)}))
            .collect();
        let as_run = json!({
            "initial_speed_m_s": d.run.inputs.initial_speed,
            "road_friction": d.run.settings.road_friction,
            "end_time_s": d.run.settings.duration,
            "steer": steer_json(&d.run.inputs.steer),
            "driver_path_m": d.run.inputs.driver.as_ref().map(|f| f.path.length()),
            "brakes": brakes,
            "powertrain": d.run.settings.powertrain,
            "abs": d.run.settings.abs,
            "wheels": match d.run.settings.wheels.unwrap_or(c.spec.wheels) {
                roadtrain::vehicle::spec::WheelModel::Dynamic => "dynamic",
                roadtrain::vehicle::spec::WheelModel::QuasiStatic => "quasi-static",
            },
        });
        manoeuvres.insert(
            stem.clone(),
            json!({
                "csv": format!("{stem}.csv"),
                "events_csv": format!("{stem}.events.csv"),
                "direction": if d.direction > 0.0 { "left" } else { "right" },
                "duration_s": t.stop_time,
                "parameters": parameters,
                "as_run": as_run,
                "stop": t.stop.to_string(),
                "events": t.events.iter().map(|e| json!({"t_s": e.time, "event": e.what})).collect::<Vec<_>>(),
            }),
        );
    }
    let rules = record.settings.rules;
    json!({
        "vehicle": c.name,
        "complete": a.complete(),
        "plausible": !a.implausible(),
        "rules": {
            "name": rules.set.name(),
            "title": rules.set.title(),
            "level": rules.level,
        },
        "settings": record.settings_json(),
        "vehicle_file": {
            "file": record.file,
            "sha256": record.sha256,
            "text": record.text,
        },
        "program": {"name": "roadtrain", "version": env!("CARGO_PKG_VERSION")},
        "date": record.date,
        "description": c.description,
        "measures": measures,
        "manoeuvres": manoeuvres,
        "stability": if stability { json!("stability.json") } else { Value::Null },
    })
}

/// The measures table for the terminal.
pub fn table(a: &Assessment) -> String {
    let mut s = format!(
        "{:<44} {:>10} {:<11} {:>8} {:>5}  {}\n",
        "measure", "value", "unit", "limit", "level", "verdict"
    );
    for m in &a.measures {
        let v = m.verdict();
        let limit = v.limit.map_or("–".to_string(), |l| {
            format!("{}", (l * 1000.0).round() / 1000.0)
        });
        let level = v.level.map_or("–".to_string(), |l| format!("L{l}"));
        let value = m.value_text(3);
        let note = match &m.outcome {
            Outcome::Measured { .. }
                if v.limit.is_some() && m.limit_source != LimitSource::Primary =>
            {
                format!(" (limit: {})", m.limit_source.words())
            }
            Outcome::Measured { .. } => String::new(),
            Outcome::DidNotComplete(e) => {
                format!(" ({}: {} at t = {:.3} s)", m.manoeuvre, e.reason, e.time)
            }
            Outcome::AtLeast { why, .. }
            | Outcome::NotMeasured { why }
            | Outcome::Failed { why } => format!(" ({why})"),
            Outcome::Implausible { why, .. } => format!(" ({why})"),
        };
        s.push_str(&format!(
            "{:<44} {value:>10} {:<11} {:>8} {:>5}  {}{note}\n",
            m.name,
            m.unit,
            limit,
            level,
            m.verdict_word()
        ));
    }
    s
}
