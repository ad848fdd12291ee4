//! Sweeps and sampled designs for Python. A [`SweepPlan`] fixes the cases and the measure
//! columns; its rows come from [`run_cases`] — here, in parallel, or on Dask workers from the
//! plan's plain-data `spec` — and [`SweepPlan::table`] assembles them in case order with the
//! CLI's code (`roadtrain_report::sweep::table`), so the table is the same bit for bit
//! wherever the rows were computed.

use pyo3::prelude::*;

use roadtrain::sample::{self, Design, Distribution, Draw};
use roadtrain::sweep::{Case, Job, Row, Vary};
use roadtrain_report::sweep::{self as report_sweep, Cases, Format, Plan};
use roadtrain_report::table::Values;
use roadtrain_report::VehicleSource;

use crate::{err, err_chain, Vehicle};

/// The plain data a worker needs to run cases: the vehicle's text, name and tyre directory,
/// the keys, and the job (manoeuvre name and settings, or `None` for the assessment).
type Spec = (
    String,
    String,
    Option<std::path::PathBuf>,
    Vec<String>,
    Option<(String, Vec<(String, f64)>)>,
);

/// One case's row as plain data: `(index, values, measures, stops, incomplete, events)`, or
/// `(index, error)`.
#[derive(IntoPyObject, FromPyObject)]
enum RowData {
    Ok(usize, Vec<f64>, Vec<(String, f64)>, String, String, usize),
    Err(usize, String),
}

impl RowData {
    fn of(index: usize, r: Result<Row, String>) -> RowData {
        match r {
            Ok(r) => RowData::Ok(
                r.index,
                r.values,
                r.measures,
                r.stops,
                r.incomplete,
                r.events,
            ),
            Err(e) => RowData::Err(index, e),
        }
    }

    fn index(&self) -> usize {
        match self {
            RowData::Ok(i, ..) | RowData::Err(i, _) => *i,
        }
    }

    fn into_row(self) -> Result<Row, String> {
        match self {
            RowData::Ok(index, values, measures, stops, incomplete, events) => Ok(Row {
                index,
                values,
                measures,
                stops,
                incomplete,
                events,
            }),
            RowData::Err(_, e) => Err(e),
        }
    }
}

fn job_of(job: &Option<(String, Vec<(String, f64)>)>) -> Job {
    match job {
        Some((name, sets)) => Job::Manoeuvre {
            name: name.clone(),
            sets: sets.clone(),
        },
        None => Job::Assess {
            wheels: roadtrain::vehicle::spec::WheelModel::Dynamic,
        },
    }
}

/// The cases and measure columns of a sweep (`roadtrain.sweep` builds one).
#[pyclass(module = "roadtrain._native", frozen)]
struct SweepPlan {
    source: VehicleSource,
    vary: Vec<Vary>,
    job: Job,
    job_spec: Option<(String, Vec<(String, f64)>)>,
    cases: Vec<Case>,
    columns: Vec<String>,
}

impl SweepPlan {
    fn plan(&self) -> Plan<'_> {
        Plan {
            source: &self.source,
            vary: self.vary.clone(),
            job: self.job.clone(),
            design: Cases::Listed(self.cases.clone()),
            shard: None,
            format: Format::Csv,
        }
    }
}

#[pymethods]
impl SweepPlan {
    /// A sweep of `vehicle`: `grid` (key → values, every combination a case), `sensitivity`
    /// (keys ±10 % one at a time) or `listed` (keys and one row of values per case); each case
    /// runs `manoeuvre` with `settings`, or the assessment. The keys are checked and the
    /// vehicle as given is run once for the measure columns; the GIL is released.
    #[new]
    #[pyo3(signature = (vehicle, keys, *, grid = None, listed = None, sensitivity = false, manoeuvre = None, settings = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        vehicle: &Vehicle,
        keys: Vec<String>,
        grid: Option<Vec<Vec<f64>>>,
        listed: Option<Vec<Vec<f64>>>,
        sensitivity: bool,
        manoeuvre: Option<String>,
        settings: Option<Vec<(String, f64)>>,
    ) -> PyResult<SweepPlan> {
        if keys.is_empty() {
            return Err(err("give at least one key to vary"));
        }
        let job_spec = match manoeuvre {
            Some(name) => {
                if roadtrain::manoeuvre::find(&name).is_none() {
                    return Err(err(format!(
                        "no manoeuvre `{name}` (roadtrain manoeuvres lists them)"
                    )));
                }
                Some((name, settings.unwrap_or_default()))
            }
            None if settings.as_ref().is_some_and(|s| !s.is_empty()) => {
                return Err(err("settings apply to a manoeuvre: give manoeuvre= too"))
            }
            None => None,
        };
        let (vary, design) = match (grid, listed, sensitivity) {
            (Some(values), None, false) => {
                if values.len() != keys.len() {
                    return Err(err("grid: one list of values per key"));
                }
                let vary: Vec<Vary> = keys
                    .iter()
                    .zip(values)
                    .map(|(key, values)| Vary {
                        key: key.clone(),
                        values,
                    })
                    .collect();
                (vary, Cases::Grid)
            }
            (None, None, true) => {
                let vary = keys
                    .iter()
                    .map(|key| Vary {
                        key: key.clone(),
                        values: Vec::new(),
                    })
                    .collect();
                (vary, Cases::Sensitivity)
            }
            (None, Some(rows), false) => {
                if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != keys.len()) {
                    return Err(err(format!(
                        "cases: row {i} has {} values for {} keys",
                        r.len(),
                        keys.len()
                    )));
                }
                if rows.is_empty() {
                    return Err(err("cases: the table has no rows"));
                }
                if rows.len() > roadtrain::sweep::MAX_CASES {
                    return Err(err(format!(
                        "cases: {} rows; a sweep runs at most {}",
                        rows.len(),
                        roadtrain::sweep::MAX_CASES
                    )));
                }
                let cases: Vec<Case> = rows
                    .into_iter()
                    .enumerate()
                    .map(|(index, values)| Case { index, values })
                    .collect();
                let vary = keys
                    .iter()
                    .enumerate()
                    .map(|(k, key)| Vary {
                        key: key.clone(),
                        values: cases.iter().map(|c| c.values[k]).collect(),
                    })
                    .collect();
                (vary, Cases::Listed(cases))
            }
            _ => {
                return Err(err(
                    "give one of vary (a grid), cases (a table) or sensitivity",
                ))
            }
        };
        let source = vehicle.source.clone();
        let job = job_of(&job_spec);
        py.allow_threads(|| {
            let plan = Plan {
                source: &source,
                vary: vary.clone(),
                job: job.clone(),
                design,
                shard: None,
                format: Format::Csv,
            };
            let report_sweep::Prepared { columns, cases } = plan.prepare()?;
            Ok(SweepPlan {
                source: source.clone(),
                vary,
                job,
                job_spec,
                cases,
                columns,
            })
        })
        .map_err(err_chain)
    }

    /// Number of cases.
    #[getter]
    fn n_cases(&self) -> usize {
        self.cases.len()
    }

    /// The keys, in column order.
    #[getter]
    fn keys(&self) -> Vec<String> {
        self.vary.iter().map(|v| v.key.clone()).collect()
    }

    /// The measure columns.
    #[getter]
    fn measure_columns(&self) -> Vec<String> {
        self.columns.clone()
    }

    /// What a worker needs to run cases (plain data, picklable).
    fn spec(&self) -> Spec {
        (
            self.source.text.clone(),
            self.source.file.clone(),
            self.source.dir.clone(),
            self.keys(),
            self.job_spec.clone(),
        )
    }

    /// Cases `start` … `end − 1` as `(index, values)` pairs, for a worker's batch.
    fn batch(&self, start: usize, end: usize) -> Vec<(usize, Vec<f64>)> {
        let end = end.min(self.cases.len());
        self.cases[start.min(end)..end]
            .iter()
            .map(|c| (c.index, c.values.clone()))
            .collect()
    }

    /// Every case run here, in parallel; the GIL is released.
    fn run_all(&self, py: Python<'_>) -> Vec<RowData> {
        let plan = self.plan();
        py.allow_threads(|| {
            report_sweep::run(&plan, &self.cases, &|| {})
                .into_iter()
                .zip(&self.cases)
                .map(|(r, c)| RowData::of(c.index, r))
                .collect()
        })
    }

    /// The sweep's table from rows computed anywhere (in any order): `(name, kind, values)`
    /// per column, kind `int`, `float` (None where empty) or `text` — the CLI's sweep.csv.
    fn table(&self, rows: Vec<RowData>) -> PyResult<Vec<(String, String, Py<PyAny>)>> {
        let mut slots: Vec<Option<Result<Row, String>>> = vec![None; self.cases.len()];
        for r in rows {
            let i = r.index();
            let slot = slots.get_mut(i).ok_or_else(|| {
                err(format!(
                    "row for case {i}: there are {} cases",
                    self.cases.len()
                ))
            })?;
            *slot = Some(r.into_row());
        }
        let rows: Vec<Result<Row, String>> = slots
            .into_iter()
            .enumerate()
            .map(|(i, r)| r.ok_or_else(|| err(format!("no row for case {i}"))))
            .collect::<PyResult<_>>()?;
        let table = report_sweep::table(&self.vary, &self.cases, &rows, &self.columns);
        Python::with_gil(|py| {
            table
                .columns
                .into_iter()
                .map(|(name, values)| {
                    Ok(match values {
                        Values::Int(v) => (
                            name,
                            "int".to_string(),
                            v.into_pyobject(py)?.into_any().unbind(),
                        ),
                        Values::Float(v) => (
                            name,
                            "float".to_string(),
                            v.into_pyobject(py)?.into_any().unbind(),
                        ),
                        Values::Text(v) => (
                            name,
                            "text".to_string(),
                            v.into_pyobject(py)?.into_any().unbind(),
                        ),
                    })
                })
                .collect()
        })
    }
}

/// Runs the cases of `batch` for the sweep described by `spec` (a `SweepPlan.spec()`), one
/// after another, or in parallel with `parallel`; the GIL is released. What a Dask task calls.
#[pyfunction]
#[pyo3(signature = (spec, batch, parallel = false))]
fn run_cases(
    py: Python<'_>,
    spec: Spec,
    batch: Vec<(usize, Vec<f64>)>,
    parallel: bool,
) -> PyResult<Vec<RowData>> {
    let (text, file, dir, keys, job_spec) = spec;
    if let Some((i, v)) = batch.iter().find(|(_, v)| v.len() != keys.len()) {
        return Err(err(format!(
            "case {i}: {} values for {} keys",
            v.len(),
            keys.len()
        )));
    }
    let source = VehicleSource { text, file, dir };
    let cases: Vec<Case> = batch
        .into_iter()
        .map(|(index, values)| Case { index, values })
        .collect();
    let plan = Plan {
        source: &source,
        vary: keys
            .into_iter()
            .map(|key| Vary {
                key,
                values: Vec::new(),
            })
            .collect(),
        job: job_of(&job_spec),
        design: Cases::Listed(Vec::new()),
        shard: None,
        format: Format::Csv,
    };
    Ok(py.allow_threads(|| {
        let rows = if parallel {
            report_sweep::run(&plan, &cases, &|| {})
        } else {
            cases
                .iter()
                .map(|c| report_sweep::run_one(&plan, c))
                .collect()
        };
        rows.into_iter()
            .zip(&cases)
            .map(|(r, c)| RowData::of(c.index, r))
            .collect()
    }))
}

/// A sampled design: `n` cases of the keys drawn as `draws` says (key → `("uniform", low,
/// high)` or `("normal", mean, sd)`), by `design` (`lhs` or `random`) from `seed`. Returns the
/// keys and one row of values per case.
#[pyfunction]
#[pyo3(signature = (draws, n, *, seed = 1, design = "lhs"))]
fn sample_design(
    draws: Vec<(String, String, f64, f64)>,
    n: usize,
    seed: u64,
    design: &str,
) -> PyResult<(Vec<String>, Vec<Vec<f64>>)> {
    let how =
        Design::parse(design).ok_or_else(|| err(format!("design = {design:?}: lhs or random")))?;
    let draws: Vec<Draw> = draws
        .into_iter()
        .map(|(key, kind, a, b)| {
            let distribution = match kind.as_str() {
                "uniform" => Distribution::Uniform { low: a, high: b },
                "normal" => Distribution::Normal { mean: a, sd: b },
                k => {
                    return Err(err(format!(
                        "key `{key}`: distribution {k:?}: uniform or normal"
                    )))
                }
            };
            let d = Draw { key, distribution };
            d.check()
                .map_err(|m| err(format!("key `{}`: {m}", d.key)))?;
            Ok(d)
        })
        .collect::<PyResult<_>>()?;
    let cases = sample::sample(&draws, n, seed, how).map_err(|e| err(crate::sweep_words(&e)))?;
    Ok((
        draws.into_iter().map(|d| d.key).collect(),
        cases.into_iter().map(|c| c.values).collect(),
    ))
}

/// Adds this module's classes and functions.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SweepPlan>()?;
    m.add_function(wrap_pyfunction!(run_cases, m)?)?;
    m.add_function(wrap_pyfunction!(sample_design, m)?)?;
    Ok(())
}
