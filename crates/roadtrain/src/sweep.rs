//! Parameter sweeps: vehicle-file fields varied over grids ([`Vary`]), every combination a
//! case ([`cases`]), each case run through one manoeuvre or the whole assessment
//! ([`run_case`]) into a row of measures. Cases are numbered, so any subset of them — a shard
//! ([`shard`]) — gives the same rows as the whole sweep; merging shards is concatenating
//! their rows and sorting by case number.
//!
//! One-at-a-time sensitivity ([`sensitivity_cases`]) evaluates the base vehicle and each key
//! at −10 % and +10 % of its base value, the form the PBS assessment rules ask for.

// Input-driven code: no indexing that can panic on any input (fuzzed: fuzz/).
#![deny(clippy::indexing_slicing)]

use crate::manoeuvre::{self, ManoeuvreError};
use crate::measure::assessment::{
    completion, run_with, AssessSettings, Assessment, Direction, ManoeuvreRun,
};
use crate::number::clip;
use crate::trajectory::Trajectory;
use crate::vehicle::edit::{self, KeyError};
use crate::vehicle::spec::WheelModel;
use crate::vehicle::{from_toml_with, Combination, VehicleErrors};

/// A varied key with this prefix is a parameter of the job's manoeuvre, not a vehicle-file
/// field: `manoeuvre.speed_kmh` runs each case at its own speed.
pub const SETTING_PREFIX: &str = "manoeuvre.";

/// The manoeuvre parameter a key addresses (`manoeuvre.speed_kmh` → `speed_kmh`), if it is one.
pub fn setting_of(key: &str) -> Option<&str> {
    key.strip_prefix(SETTING_PREFIX)
}

/// One varied key and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// Vehicle-file key ([`crate::vehicle::edit`]).
    pub key: String,
    /// Values, in order.
    pub values: Vec<f64>,
}

/// Why a sweep could not be set up or a case failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--vary` specification that does not parse.
    #[error("--vary `{spec}`: {message}")]
    Spec {
        /// The specification.
        spec: String,
        /// What is wrong.
        message: String,
    },
    /// A key that addresses no numeric field, or whose values the vehicle file refuses.
    #[error("--vary key `{key}`: {error}", key = .0.key, error = .0)]
    Key(KeyError),
    /// A key given twice.
    #[error("--vary key `{0}` is given twice: give each key once, with all its values")]
    Repeated(String),
    /// A sampled design's number of cases out of range.
    #[error("--sample {n}: {message}")]
    Count {
        /// The number asked for.
        n: usize,
        /// What is wrong.
        message: String,
    },
    /// A job's manoeuvre that the catalogue does not have.
    #[error("no manoeuvre `{0}` (see `roadtrain manoeuvres`)")]
    UnknownManoeuvre(String),
    /// The varied vehicle file is invalid.
    #[error("case {case} ({values}): {errors}")]
    Vehicle {
        /// Case number.
        case: usize,
        /// The case's values, `key = value`.
        values: String,
        /// The validation errors.
        errors: VehicleErrors,
    },
    /// The manoeuvre could not be set up.
    #[error("case {case}: {error}")]
    Manoeuvre {
        /// Case number.
        case: usize,
        /// The error.
        error: ManoeuvreError,
    },
    /// The grid has more cases than a sweep runs.
    #[error("the grid has {cases} cases; a sweep runs at most {MAX_CASES} (split it, or use fewer values)")]
    TooLarge {
        /// The number of cases, in short form (it may not fit a machine word).
        cases: String,
    },
}

/// The most cases a sweep runs (at ≈ 40 lane changes per second on 2 cores, 40 minutes).
pub const MAX_CASES: usize = 100_000;

impl From<KeyError> for SweepError {
    fn from(e: KeyError) -> Self {
        SweepError::Key(e)
    }
}

impl Vary {
    /// Parses `KEY=FROM:TO:STEP` (inclusive, in the key's unit) or `KEY=V1,V2,…`.
    pub fn parse(spec: &str) -> Result<Vary, SweepError> {
        let bad = |message: &str| SweepError::Spec {
            spec: clip(spec, 60),
            message: message.to_string(),
        };
        let (key, range) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=FROM:TO:STEP or KEY=V1,V2,…"))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(bad("the key is empty"));
        }
        let number = |s: &str| -> Result<f64, SweepError> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("`{}` is not a number", clip(s.trim(), 60))))
        };
        let values = if range.contains(':') {
            let p: Vec<&str> = range.split(':').collect();
            let &[from, to, step] = p.as_slice() else {
                return Err(bad("a range is FROM:TO:STEP"));
            };
            let (from, to, step) = (number(from)?, number(to)?, number(step)?);
            if step <= 0.0 || to < from {
                return Err(bad("a range needs FROM ≤ TO and STEP > 0"));
            }
            let n = ((to - from) / step + 1e-9).floor();
            if n.is_nan() || n >= MAX_CASES as f64 {
                return Err(bad(&format!("more than {MAX_CASES} values")));
            }
            let n = n as usize;
            (0..=n).map(|k| from + step * k as f64).collect()
        } else {
            let values = range
                .split(',')
                .map(number)
                .collect::<Result<Vec<_>, _>>()?;
            if values.len() > MAX_CASES {
                return Err(bad(&format!("more than {MAX_CASES} values")));
            }
            values
        };
        Ok(Vary {
            key: key.to_string(),
            values,
        })
    }
}

/// One case: its number and one value per varied key.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Case number, from 0 in [`cases`] order.
    pub index: usize,
    /// Value of each key, in the order of the keys.
    pub values: Vec<f64>,
}

/// Every combination of the keys' values (the last key varies fastest).
///
/// # Errors
/// [`SweepError::TooLarge`] beyond [`MAX_CASES`] (the product is checked, never wrapped).
pub fn cases(vary: &[Vary]) -> Result<Vec<Case>, SweepError> {
    refuse_repeated(vary.iter().map(|v| v.key.as_str()))?;
    let total = vary
        .iter()
        .try_fold(1usize, |n, v| n.checked_mul(v.values.len()))
        .filter(|&n| n <= MAX_CASES)
        .ok_or_else(|| SweepError::TooLarge {
            cases: crate::number::short(vary.iter().map(|v| v.values.len() as f64).product()),
        })?;
    Ok((0..total)
        .map(|index| {
            let mut rest = index;
            let mut values = vec![0.0; vary.len()];
            for (x, v) in values.iter_mut().zip(vary).rev() {
                // Every key has values: the product is not 0 here.
                *x = v
                    .values
                    .get(rest % v.values.len())
                    .copied()
                    .unwrap_or(f64::NAN);
                rest /= v.values.len();
            }
            Case { index, values }
        })
        .collect())
}

/// Refuses a key given twice: its second list would silently replace the first while the
/// table still showed both.
pub fn refuse_repeated<'a>(keys: impl IntoIterator<Item = &'a str>) -> Result<(), SweepError> {
    let mut seen: Vec<&str> = Vec::new();
    for k in keys {
        if seen.contains(&k) {
            return Err(SweepError::Repeated(k.to_string()));
        }
        seen.push(k);
    }
    Ok(())
}

/// Shard `k` of `n` (1-based): every n-th case, starting with case k − 1.
pub fn shard(cases: Vec<Case>, k: usize, n: usize) -> Vec<Case> {
    cases.into_iter().filter(|c| c.index % n == k - 1).collect()
}

/// The base case, then each key at 0.9× and 1.1× its base value (others at base), for
/// one-at-a-time sensitivity. The base is the file's value, or a manoeuvre parameter's setting
/// or default. Values per key in the order of `keys`.
pub fn sensitivity_cases(src: &str, keys: &[String], job: &Job) -> Result<Vec<Case>, SweepError> {
    let base: Vec<f64> = keys
        .iter()
        .map(|k| {
            base_value(src, k, job).ok_or_else(|| {
                SweepError::Key(KeyError {
                    key: k.clone(),
                    message: "sensitivity needs the key's value in the file".into(),
                    suggestions: edit::nearest(src, k),
                })
            })
        })
        .collect::<Result<_, _>>()?;
    let mut out = vec![Case {
        index: 0,
        values: base.clone(),
    }];
    for k in 0..keys.len() {
        for f in [0.9, 1.1] {
            let mut values = base.clone();
            if let Some(x) = values.get_mut(k) {
                *x *= f;
            }
            out.push(Case {
                index: out.len(),
                values,
            });
        }
    }
    Ok(out)
}

/// What each case runs.
#[derive(Debug, Clone, PartialEq)]
pub enum Job {
    /// One catalogue manoeuvre with parameter settings.
    Manoeuvre {
        /// Catalogue name.
        name: String,
        /// `key = value` settings.
        sets: Vec<(String, f64)>,
    },
    /// The assessment's manoeuvres and every measure.
    Assess {
        /// The wheel model of the manoeuvres that can take it (`AssessSettings::wheels`).
        wheels: WheelModel,
    },
}

/// The result of one case: named values (units in the names) and the runs' stop reasons and
/// event counts.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Case number.
    pub index: usize,
    /// Value of each key.
    pub values: Vec<f64>,
    /// Measure columns: (name with unit, value); NaN where a measure does not exist.
    pub measures: Vec<(String, f64)>,
    /// How each run ended (manoeuvre: reason), joined by `; `.
    pub stops: String,
    /// The runs that did not complete (manoeuvre: reason at time), joined by `; `; empty when
    /// all did. Their measures are NaN: no value, no verdict.
    pub incomplete: String,
    /// Number of events recorded over the case's runs.
    pub events: usize,
}

/// A measure's column name: its ID and its unit (`lssp_m`, `srt_g`,
/// `understeer_gradient_deg_per_m_s2`; dimensionless measures end in `_1`).
pub fn measure_column(id: &str, unit: &str) -> String {
    let u = match unit {
        "-" | "" => "1".to_string(),
        u => u
            .replace("/(", "_per_")
            .replace('/', "_")
            .replace(['(', ')'], "")
            .replace('²', "2")
            .replace('·', "_")
            .replace(' ', ""),
    };
    format!("{id}_{u}")
}

/// A column's title for people: the measure's name and unit for a measure's column (the
/// inverse of [`measure_column`]), the column name itself otherwise.
pub fn column_title(column: &str) -> String {
    crate::measure::assessment::MEASURES
        .iter()
        .find(|d| measure_column(d.id, d.unit) == column)
        .map_or(column.to_string(), |d| format!("{} [{}]", d.name, d.unit))
}

/// The vehicle file with the case's values set.
pub fn case_source(src: &str, vary: &[Vary], case: &Case) -> Result<String, SweepError> {
    let mut text = src.to_string();
    for (v, &x) in vary.iter().zip(&case.values) {
        if setting_of(&v.key).is_none() {
            text = edit::set_number(&text, &v.key, x)?.0;
        }
    }
    Ok(text)
}

/// The errors of a varied copy of the vehicle file without their lines and columns, which
/// would point into the copy, not the user's file.
fn without_positions(mut errors: VehicleErrors) -> VehicleErrors {
    for e in &mut errors.0 {
        e.line = None;
        e.column = None;
    }
    errors
}

/// Checks that every key addresses a field the vehicle file accepts: a key absent from the
/// file is set to its first value, and the file must not call it an unknown field; the error
/// names the nearest valid keys.
pub fn check_keys(
    src: &str,
    file: &str,
    tyres: &(dyn Fn(&str) -> Result<String, String> + Sync),
    vary: &[Vary],
) -> Result<(), SweepError> {
    for v in vary.iter().filter(|v| setting_of(&v.key).is_none()) {
        let Some(x) = edit::get_number(src, &v.key).or(v.values.first().copied()) else {
            return Err(SweepError::Key(KeyError {
                key: v.key.clone(),
                message: "no value of this key in the vehicle file".into(),
                suggestions: edit::nearest(src, &v.key),
            }));
        };
        let (text, added) = edit::set_number(src, &v.key, x)?;
        if added {
            // Only an unknown field is the key's fault; a bad value shows in its case's row.
            let unknown =
                |e: &VehicleErrors| e.0.iter().any(|x| x.message.contains("unknown field"));
            if let Err(e) = from_toml_with(&text, file, tyres).map_err(|e| (unknown(&e), e)) {
                let (true, e) = e else { continue };
                let e = without_positions(e);
                return Err(SweepError::Key(KeyError {
                    key: v.key.clone(),
                    message: format!("not a field of the vehicle file ({e})"),
                    suggestions: edit::nearest(src, &v.key),
                }));
            }
        }
    }
    Ok(())
}

/// Checks listed cases (a sampled design, a table of cases) before any of them runs: each
/// vehicle key's smallest and largest value, with every other key at the file's value, must
/// make a vehicle the file's rules accept. So a distribution whose draws leave a key's physical
/// range (a normal's unbounded tails under a positive key) is refused, naming the key, the
/// value and the rule; a rule that joins several keys can still fail a single case's row.
pub fn check_extremes(
    src: &str,
    file: &str,
    tyres: &(dyn Fn(&str) -> Result<String, String> + Sync),
    vary: &[Vary],
) -> Result<(), SweepError> {
    for v in vary.iter().filter(|v| setting_of(&v.key).is_none()) {
        let lowest = v.values.iter().copied().fold(f64::INFINITY, f64::min);
        let highest = v.values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for (x, which) in [(lowest, "smallest"), (highest, "largest")] {
            if !x.is_finite() {
                continue;
            }
            let (text, _) = edit::set_number(src, &v.key, x)?;
            if let Err(e) = from_toml_with(&text, file, tyres) {
                let e = without_positions(e);
                return Err(SweepError::Key(KeyError {
                    key: v.key.clone(),
                    message: format!(
                        "its {which} value (of {n} cases), {value}, makes a vehicle the file's rules refuse \
                         ({e}); narrow its range (a normal distribution's tails are unbounded: \
                         a smaller SD, or a uniform range)",
                        n = v.values.len(),
                        value = crate::number::short(x),
                    ),
                    suggestions: Vec::new(),
                }));
            }
        }
    }
    Ok(())
}

/// Checks the keys that address manoeuvre parameters (`manoeuvre.KEY`): the job must run one
/// manoeuvre, and it must have the parameter; the error lists the parameters it has. A value
/// outside the parameter's range fails only its case.
pub fn check_settings(vary: &[Vary], job: &Job) -> Result<(), SweepError> {
    for v in vary {
        let Some(param) = setting_of(&v.key) else {
            continue;
        };
        let key_error = |message: String, suggestions: Vec<String>| {
            SweepError::Key(KeyError {
                key: v.key.clone(),
                message,
                suggestions,
            })
        };
        let Job::Manoeuvre { name, .. } = job else {
            return Err(key_error(
                "a manoeuvre parameter needs a sweep of one manoeuvre (--manoeuvre), not of the assessment".into(),
                Vec::new(),
            ));
        };
        let m = manoeuvre::find(name).ok_or_else(|| SweepError::UnknownManoeuvre(name.clone()))?;
        if !m.all_params().any(|p| p.key == param) {
            return Err(key_error(
                format!("`{name}` has no parameter `{param}`"),
                m.all_params()
                    .map(|p| format!("{SETTING_PREFIX}{}", p.key))
                    .collect(),
            ));
        }
    }
    Ok(())
}

/// A key's base value: the vehicle file's, or for a manoeuvre parameter the job's setting or
/// the parameter's default.
fn base_value(src: &str, key: &str, job: &Job) -> Option<f64> {
    match (setting_of(key), job) {
        (Some(param), Job::Manoeuvre { name, sets }) => sets
            .iter()
            .rev()
            .find(|(k, _)| k == param)
            .map(|(_, v)| *v)
            .or_else(|| {
                manoeuvre::find(name)?
                    .all_params()
                    .find(|p| p.key == param)
                    .map(|p| p.default)
            }),
        (Some(_), Job::Assess { .. }) => None,
        (None, _) => edit::get_number(src, key),
    }
}

/// Peak |x| of the run's main signals: articulation angles, yaw rates and lateral
/// accelerations of every unit.
fn peaks(c: &Combination, t: &Trajectory, out: &mut Vec<(String, f64)>) {
    let peak = |col: &str| {
        t.column(col)
            .map_or(f64::NAN, |x| x.iter().fold(0.0f64, |m, v| m.max(v.abs())))
    };
    for j in 1..c.n_units() {
        out.push((format!("peak_phi{j}_rad"), peak(&format!("phi{j}_rad"))));
    }
    for i in 0..c.n_units() {
        out.push((
            format!("peak_unit{i}_yaw_rate_rad_s"),
            peak(&format!("unit{i}_yaw_rate_rad_s")),
        ));
        out.push((
            format!("peak_unit{i}_ay_m_s2"),
            peak(&format!("unit{i}_ay_m_s2")),
        ));
    }
}

/// Runs one case: the varied vehicle file is validated and built, then `job` is run on it.
/// `all_measures` lists the measure columns every row carries (from [`columns`]), so that rows
/// line up when a measure is missing in some case.
pub fn run_case(
    src: &str,
    file: &str,
    tyres: &(dyn Fn(&str) -> Result<String, String> + Sync),
    vary: &[Vary],
    case: &Case,
    job: &Job,
) -> Result<Row, SweepError> {
    let text = case_source(src, vary, case)?;
    let c = from_toml_with(&text, file, tyres).map_err(|errors| {
        let errors = without_positions(errors);
        SweepError::Vehicle {
            case: case.index,
            values: vary
                .iter()
                .zip(&case.values)
                .map(|(v, x)| format!("{} = {x}", v.key))
                .collect::<Vec<_>>()
                .join(", "),
            errors,
        }
    })?;
    let runs: Vec<ManoeuvreRun> = match job {
        Job::Assess { wheels } => run_with(
            &c,
            &AssessSettings {
                wheels: *wheels,
                ..AssessSettings::default()
            },
        )
        .map_err(|error| SweepError::Manoeuvre {
            case: case.index,
            error,
        })?,
        Job::Manoeuvre { name, sets } => {
            let m =
                manoeuvre::find(name).ok_or_else(|| SweepError::UnknownManoeuvre(name.clone()))?;
            // The job's settings, then the case's own manoeuvre parameters over them.
            let mut sets = sets.clone();
            for (v, &x) in vary.iter().zip(&case.values) {
                if let Some(param) = setting_of(&v.key) {
                    sets.push((param.to_string(), x));
                }
            }
            let (run, direction) = m
                .values(&sets)
                .and_then(|v| Ok((m.prepare(&c, &v)?, v.get("direction"))))
                .map_err(|error| SweepError::Manoeuvre {
                    case: case.index,
                    error,
                })?;
            let trajectory = crate::sim::simulate(&c, &run.inputs, &run.settings);
            vec![ManoeuvreRun {
                name: m.name,
                direction,
                run,
                trajectory,
            }]
        }
    };
    let settings = AssessSettings {
        direction: if runs.iter().all(|r| r.direction < 0.0) {
            Direction::Right
        } else {
            Direction::Left
        },
        ..AssessSettings::default()
    };
    let a = Assessment::judged(&c, &runs, &settings);
    let mut measures: Vec<(String, f64)> = a
        .measures
        .iter()
        .map(|m| (measure_column(m.id, m.unit), m.value().unwrap_or(f64::NAN)))
        .collect();
    let incomplete: Vec<String> = runs
        .iter()
        .filter_map(|r| {
            let e = completion(r.name, &r.trajectory).err()?;
            Some(format!("{}: {e}", r.name))
        })
        .collect();
    if let Job::Manoeuvre { .. } = job {
        let from = measures.len();
        if let Some(r) = runs.first() {
            peaks(&c, &r.trajectory, &mut measures);
        }
        if !incomplete.is_empty() {
            for m in measures.iter_mut().skip(from) {
                m.1 = f64::NAN;
            }
        }
    }
    Ok(Row {
        index: case.index,
        values: case.values.clone(),
        measures,
        stops: runs
            .iter()
            .map(|r| format!("{}: {}", r.name, r.trajectory.stop))
            .collect::<Vec<_>>()
            .join("; "),
        incomplete: incomplete.join("; "),
        events: runs.iter().map(|r| r.trajectory.events.len()).sum(),
    })
}

/// The measure columns of a set of rows, in first-seen order.
pub fn columns(rows: &[Row]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        for (name, _) in &r.measures {
            if !out.contains(name) {
                out.push(name.clone());
            }
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::*;

    #[test]
    fn a_key_given_twice_is_refused() {
        let a = Vary::parse("units.semitrailer.cog_height_m=1.8,2.0").unwrap();
        let b = Vary::parse("units.semitrailer.cog_height_m=2.2").unwrap();
        let e = cases(&[a.clone(), b]).unwrap_err().to_string();
        assert!(
            e.contains("units.semitrailer.cog_height_m") && e.contains("twice"),
            "{e}"
        );
        assert_eq!(cases(&[a]).unwrap().len(), 2);
    }

    #[test]
    fn ranges_and_lists_parse() {
        let v = Vary::parse("units.dolly.axles[0].x_m=3.0:3.4:0.2").unwrap();
        assert_eq!(v.key, "units.dolly.axles[0].x_m");
        assert_eq!(v.values.len(), 3);
        assert!((v.values[2] - 3.4).abs() < 1e-12);
        assert_eq!(Vary::parse("mass_kg=1,2.5").unwrap().values, vec![1.0, 2.5]);
        for bad in ["x", "=1", "x=1:2", "x=2:1:0.5", "x=1:2:0", "x=a"] {
            assert!(Vary::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn cases_cover_the_grid_and_shards_partition_it() {
        let vary = vec![
            Vary {
                key: "a".into(),
                values: vec![1.0, 2.0],
            },
            Vary {
                key: "b".into(),
                values: vec![10.0, 20.0, 30.0],
            },
        ];
        let all = cases(&vary).unwrap();
        assert_eq!(all.len(), 6);
        assert_eq!(all[1].values, vec![1.0, 20.0]);
        assert_eq!(all[5].values, vec![2.0, 30.0]);
        let mut merged: Vec<Case> = (1..=4).flat_map(|k| shard(all.clone(), k, 4)).collect();
        merged.sort_by_key(|c| c.index);
        assert_eq!(merged, all);
    }

    #[test]
    fn measure_columns_carry_units() {
        assert_eq!(measure_column("lssp", "m"), "lssp_m");
        assert_eq!(measure_column("srt", "g"), "srt_g");
        assert_eq!(measure_column("yaw_damping", "-"), "yaw_damping_1");
        assert_eq!(
            measure_column("understeer_gradient", "deg/(m/s²)"),
            "understeer_gradient_deg_per_m_s2"
        );
    }

    fn ems_tyres(f: &str) -> Result<String, String> {
        crate::vehicle::presets::tyre_file(f)
            .map(str::to_string)
            .ok_or_else(|| f.to_string())
    }

    #[test]
    fn drawn_values_outside_a_keys_range_are_refused_before_any_case_runs() {
        let ems = crate::vehicle::presets::find(crate::vehicle::presets::DEFAULT).unwrap();
        let draws = |spec: &str| {
            let d = vec![crate::sample::Draw::parse(spec).unwrap()];
            let cases =
                crate::sample::sample(&d, 200, 7, crate::sample::Design::LatinHypercube).unwrap();
            crate::sample::as_vary(&d, &cases)
        };
        // A normal whose tails reach below zero: its smallest draw is refused with the rule.
        let key = "units.semitrailer.cog_height_m";
        let Err(SweepError::Key(e)) = check_extremes(
            ems.toml,
            "ems.toml",
            &ems_tyres,
            &draws(&format!("{key}=normal:1.0:0.5")),
        ) else {
            panic!("a draw below zero passed");
        };
        assert_eq!(e.key, key);
        assert!(e.message.contains("smallest") && e.message.contains("must not be negative"));
        // A normal CoG height whose draws all stay above zero passes; a uniform mass that
        // starts below zero is refused: the file's rules decide, not the distribution's kind.
        check_extremes(
            ems.toml,
            "ems.toml",
            &ems_tyres,
            &draws(&format!("{key}=normal:1.8:0.1")),
        )
        .unwrap();
        let Err(SweepError::Key(e)) = check_extremes(
            ems.toml,
            "ems.toml",
            &ems_tyres,
            &draws("units.semitrailer.mass_kg=uniform:-5000:30000"),
        ) else {
            panic!("a negative mass passed");
        };
        assert!(e.message.contains("smallest"), "{}", e.message);
        // A manoeuvre parameter is the manoeuvre's to judge, case by case.
        let setting = vec![Vary {
            key: "manoeuvre.speed_kmh".into(),
            values: vec![-1.0, 88.0],
        }];
        check_extremes(ems.toml, "ems.toml", &ems_tyres, &setting).unwrap();
    }

    #[test]
    fn a_manoeuvre_parameter_varies_per_case_as_its_setting_would() {
        let ems = crate::vehicle::presets::find(crate::vehicle::presets::DEFAULT).unwrap();
        let job = |sets: Vec<(String, f64)>| Job::Manoeuvre {
            name: "pbs-lane-change".into(),
            sets,
        };
        let fast = || vec![("calibrate".to_string(), 0.0)];
        let vary = vec![Vary {
            key: "manoeuvre.speed_kmh".into(),
            values: vec![60.0, 88.0],
        }];
        check_keys(ems.toml, "ems.toml", &ems_tyres, &vary).unwrap();
        check_settings(&vary, &job(fast())).unwrap();
        let rows: Vec<Row> = cases(&vary)
            .unwrap()
            .iter()
            .map(|c| run_case(ems.toml, "ems.toml", &ems_tyres, &vary, c, &job(fast())).unwrap())
            .collect();
        // Each case is the run its setting gives, bit for bit.
        for (row, kmh) in rows.iter().zip([60.0, 88.0]) {
            let mut sets = fast();
            sets.push(("speed_kmh".into(), kmh));
            let base = Case {
                index: row.index,
                values: Vec::new(),
            };
            let alone = run_case(ems.toml, "ems.toml", &ems_tyres, &[], &base, &job(sets)).unwrap();
            let bits = |r: &Row| -> Vec<(String, u64)> {
                r.measures
                    .iter()
                    .map(|(n, v)| (n.clone(), v.to_bits()))
                    .collect()
            };
            assert_eq!(bits(row), bits(&alone), "{kmh} km/h");
        }
        // The two speeds are two different runs.
        assert_ne!(rows[0].measures[4].1, rows[1].measures[4].1);
        // The sensitivity's base is the parameter's setting, or its default.
        let sens =
            sensitivity_cases(ems.toml, &["manoeuvre.speed_kmh".into()], &job(fast())).unwrap();
        assert_eq!(sens[0].values, vec![88.0]);
        assert!((sens[2].values[0] - 96.8).abs() < 1e-9);
        // A parameter the manoeuvre does not have, or one for the assessment, is refused.
        let bad = vec![Vary {
            key: "manoeuvre.spede_kmh".into(),
            values: vec![80.0],
        }];
        let e = check_settings(&bad, &job(fast())).unwrap_err().to_string();
        assert!(
            e.contains("has no parameter `spede_kmh`") && e.contains("manoeuvre.speed_kmh"),
            "{e}"
        );
        assert!(check_settings(
            &vary,
            &Job::Assess {
                wheels: WheelModel::Dynamic
            }
        )
        .is_err());
    }
}
