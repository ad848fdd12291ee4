//! `assess` and `stability`: the CLI's assessment and linear stability study, with the same
//! files written by the same code (`roadtrain_report`).

use std::path::PathBuf;

use pyo3::prelude::*;

use roadtrain::measure::assessment::{AssessSettings, Direction};
use roadtrain::measure::rules::{RuleSet, Rules};
use roadtrain_report::{assess as report_assess, output, stability as report_stability};

use crate::{err, err_chain, Run, Vehicle};

/// The assessment's settings from the keywords, checked as the CLI checks `--rules`,
/// `--level`, `--mu` and `--direction`.
fn settings(
    rules: Option<&str>,
    level: Option<i64>,
    mu: Option<f64>,
    direction: Option<&str>,
) -> PyResult<AssessSettings> {
    let set = match rules {
        None => RuleSet::default(),
        Some(r) => RuleSet::parse(r).ok_or_else(|| {
            let names: Vec<&str> = RuleSet::ALL.iter().map(|s| s.name()).collect();
            err(format!(
                "rules = {r:?}: the rule sets are {}",
                names.join(", ")
            ))
        })?,
    };
    let level = level
        .map(|l| {
            u8::try_from(l).map_err(|_| err(format!("level = {l}: PBS levels are 1, 2, 3 and 4")))
        })
        .transpose()?;
    let rules = Rules::new(set, level).map_err(err)?;
    let mu = mu.unwrap_or(roadtrain::DRY_ROAD_FRICTION);
    let (lo, hi) = roadtrain::ROAD_FRICTION_RANGE;
    if !(mu.is_finite() && (lo..=hi).contains(&mu)) {
        return Err(err(format!(
            "mu = {mu}: the road's friction must lie within {lo} … {hi}"
        )));
    }
    let direction = match direction {
        None => Direction::default(),
        Some(d) => Direction::parse(d)
            .ok_or_else(|| err(format!("direction = {d:?}: left, right or both")))?,
    };
    Ok(AssessSettings {
        rules,
        mu,
        direction,
        ..AssessSettings::default()
    })
}

/// A finished assessment (`roadtrain.assess`).
#[pyclass(module = "roadtrain._native", frozen)]
struct Assessment(report_assess::Assessed);

#[pymethods]
impl Assessment {
    /// summary.json's text.
    fn summary_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.0.summary()).map_err(err)
    }

    /// The measure IDs in the report's order.
    fn measure_ids(&self) -> Vec<String> {
        self.0
            .assessment
            .measures
            .iter()
            .map(|m| m.id.to_string())
            .collect()
    }

    /// The runs' names (summary.json's manoeuvre keys: `pbs-lane-change-left`, …), in order.
    fn run_names(&self) -> Vec<String> {
        let s = &self.0.record.settings;
        self.0.done.iter().map(|d| d.stem(s)).collect()
    }

    /// One run by name.
    fn run(&self, name: &str) -> PyResult<Run> {
        let s = &self.0.record.settings;
        let d = self
            .0
            .done
            .iter()
            .find(|d| d.stem(s) == name)
            .ok_or_else(|| err(format!("no run `{name}` (Assessment.runs lists them)")))?;
        let completed =
            roadtrain::manoeuvre::find(d.name).is_none_or(|m| m.completed(&d.trajectory));
        Ok(Run::recorded(&d.trajectory, completed))
    }

    /// The measures table as `roadtrain assess` prints it.
    fn table(&self) -> String {
        report_assess::table(&self.0.assessment)
    }

    /// Whether every manoeuvre completed.
    #[getter]
    fn complete(&self) -> bool {
        self.0.assessment.complete()
    }

    /// Writes every file of `roadtrain assess` into `dir`, which is swapped in whole (a
    /// directory roadtrain did not write is never replaced).
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        py.allow_threads(|| {
            let out = output::OutDir::create(&dir)?;
            self.0.write(out.path())?;
            out.commit()
        })
        .map_err(err_chain)
    }
}

/// Runs the assessment of `vehicle` as `roadtrain assess` does; the GIL is released.
#[pyfunction]
#[pyo3(signature = (vehicle, *, rules = None, level = None, mu = None, direction = None))]
fn assess(
    py: Python<'_>,
    vehicle: &Vehicle,
    rules: Option<&str>,
    level: Option<i64>,
    mu: Option<f64>,
    direction: Option<&str>,
) -> PyResult<Assessment> {
    let settings = settings(rules, level, mu, direction)?;
    let record = report_assess::Record::new(&vehicle.source.file, &vehicle.source.text, settings);
    let c = &vehicle.combination;
    py.allow_threads(|| report_assess::run(c, record, &|| {}))
        .map(Assessment)
        .map_err(err_chain)
}

/// A finished linear stability study (`roadtrain.stability`).
#[pyclass(module = "roadtrain._native", frozen)]
struct Stability {
    vehicle: roadtrain::vehicle::Combination,
    study: report_stability::Study,
}

#[pymethods]
impl Stability {
    /// stability.json's text.
    fn summary_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&report_stability::json(&self.vehicle, &self.study))
            .map_err(err)
    }

    /// eigenvalues.csv's text.
    fn eigenvalues_csv(&self) -> String {
        report_stability::eigenvalues_csv(&self.vehicle, &self.study)
    }

    /// The table `roadtrain stability` prints.
    fn table(&self) -> String {
        report_stability::table(&self.vehicle, &self.study)
    }

    /// Writes every file of `roadtrain stability` into `dir` (swapped in whole).
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        py.allow_threads(|| {
            let out = output::OutDir::create(&dir)?;
            report_stability::write(&self.vehicle, &self.study, out.path())?;
            out.commit()
        })
        .map_err(err_chain)
    }
}

/// The linear stability study of `vehicle` at `speeds_kmh`, with the frequency response at
/// `response_speed_kmh`, about steady turns at `ay_m_s2` (0: straight running).
#[pyfunction]
#[pyo3(signature = (vehicle, speeds_kmh, *, response_speed_kmh = 80.0, ay_m_s2 = 0.0))]
fn stability(
    py: Python<'_>,
    vehicle: &Vehicle,
    speeds_kmh: Vec<f64>,
    response_speed_kmh: f64,
    ay_m_s2: f64,
) -> PyResult<Stability> {
    if speeds_kmh.is_empty() {
        return Err(err("speeds_kmh: give at least one speed"));
    }
    let (lo, hi) = report_stability::SPEEDS_KMH;
    if let Some(v) = speeds_kmh
        .iter()
        .find(|v| !(v.is_finite() && (lo..=hi).contains(*v)))
    {
        return Err(err(format!(
            "speeds_kmh: {} must lie within {lo} … {hi} km/h",
            roadtrain::number::short(*v)
        )));
    }
    report_stability::check_point(
        response_speed_kmh,
        ay_m_s2,
        ("response_speed_kmh", "ay_m_s2"),
    )
    .map_err(err_chain)?;
    let c = &vehicle.combination;
    let study = py
        .allow_threads(|| report_stability::study(c, &speeds_kmh, response_speed_kmh, ay_m_s2))
        .map_err(|e| err_chain(e.context(format!("the stability study of `{}` failed", c.name))))?;
    Ok(Stability {
        vehicle: c.clone(),
        study,
    })
}

/// Adds this module's classes and functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Assessment>()?;
    m.add_class::<Stability>()?;
    m.add_function(wrap_pyfunction!(assess, m)?)?;
    m.add_function(wrap_pyfunction!(stability, m)?)?;
    Ok(())
}
