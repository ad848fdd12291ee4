//! Sweeps (`roadtrain sweep`, `roadtrain.sweep`): grids, one-at-a-time sensitivity and sampled
//! designs over vehicle-file fields, run in parallel into a table (CSV or Parquet) and plots
//! (`docs/sweeps.md`). The pieces — the cases ([`Plan::cases`]), the measure columns
//! ([`measure_columns`]), one case's row ([`run_one`]) and the table ([`table`]) — are public,
//! so a distributed runner (Dask, from Python) gathers rows anywhere and builds the same table.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use roadtrain::sweep::{self, Case, Job, Row, Vary};

use crate::svg::{self, Series, COLOURS};
use crate::table::{Table, Values};
use crate::{output, Tick, VehicleSource};

/// Parses `K/N` (1 ≤ K ≤ N).
pub fn parse_shard(spec: &str) -> Result<(usize, usize)> {
    let bad = || format!("--shard `{spec}`: expected K/N with 1 ≤ K ≤ N, e.g. 2/4");
    let (k, n) = spec.split_once('/').with_context(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().with_context(bad)?,
        n.trim().parse().with_context(bad)?,
    );
    if k == 0 || k > n {
        bail!(bad());
    }
    Ok((k, n))
}

/// What to run and where.
pub struct Plan<'a> {
    /// The vehicle.
    pub source: &'a VehicleSource,
    /// Varied keys.
    pub vary: Vec<Vary>,
    /// Per case: a manoeuvre or the assessment.
    pub job: Job,
    /// Which cases: the grid of `vary`, the sensitivity's, or a list.
    pub design: Cases,
    /// Shard (K, N), 1-based.
    pub shard: Option<(usize, usize)>,
    /// File format of the cases' table.
    pub format: Format,
}

/// The cases of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub enum Cases {
    /// Every combination of the keys' values.
    Grid,
    /// One-at-a-time ±10 % sensitivity: the base vehicle, then each key at −10 % and +10 %.
    Sensitivity,
    /// Given cases, one value per key each (a sampled design, a table from Python); the keys'
    /// `values` hold the same values column by column.
    Listed(Vec<Case>),
}

impl Plan<'_> {
    /// Whether this is a sensitivity study.
    pub fn sensitivity(&self) -> bool {
        self.design == Cases::Sensitivity
    }

    /// Every case of the sweep.
    pub fn all_cases(&self) -> Result<Vec<Case>> {
        Ok(match &self.design {
            Cases::Sensitivity => {
                let keys: Vec<String> = self.vary.iter().map(|v| v.key.clone()).collect();
                sweep::sensitivity_cases(&self.source.text, &keys, &self.job)?
            }
            Cases::Grid => sweep::cases(&self.vary)?,
            Cases::Listed(cases) => cases.clone(),
        })
    }

    /// What every face checks before any case runs, in order: the keys against the vehicle
    /// file, the manoeuvre's settings against the keys, listed cases' extreme values
    /// ([`sweep::check_extremes`]), the measure columns (the vehicle as
    /// given, run once) and every case of the sweep.
    pub fn prepare(&self) -> Result<Prepared> {
        let tyres = |f: &str| self.source.tyre(f);
        sweep::check_keys(&self.source.text, &self.source.file, &tyres, &self.vary)?;
        sweep::check_settings(&self.vary, &self.job)?;
        if matches!(self.design, Cases::Listed(_)) {
            sweep::check_extremes(&self.source.text, &self.source.file, &tyres, &self.vary)?;
        }
        let columns = measure_columns(self)?;
        let cases = self.all_cases()?;
        Ok(Prepared { columns, cases })
    }

    /// The cases this run runs: all of them, or its shard's.
    pub fn cases(&self) -> Result<Vec<Case>> {
        let cases = self.all_cases()?;
        Ok(match self.shard {
            Some((k, n)) => sweep::shard(cases, k, n),
            None => cases,
        })
    }
}

/// A checked sweep ([`Plan::prepare`]): its measure columns and every case.
pub struct Prepared {
    /// The measure columns.
    pub columns: Vec<String>,
    /// Every case (of every shard).
    pub cases: Vec<Case>,
}

/// File format of the sweep's table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Comma-separated text.
    Csv,
    /// Apache Parquet (needs the `parquet` cargo feature).
    Parquet,
}

#[cfg(feature = "parquet")]
fn write_parquet(table: &Table, path: &Path) -> Result<()> {
    table.write_parquet(path)
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(_table: &Table, _path: &Path) -> Result<()> {
    bail!("this roadtrain was built without Parquet: cargo build --release --features parquet")
}

/// One case's row, or why it failed (the table's status). A defect that panics in one case
/// costs that case its row, not the sweep.
pub fn run_one(plan: &Plan, case: &Case) -> std::result::Result<Row, String> {
    let tyres = |f: &str| plan.source.tyre(f);
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        sweep::run_case(
            &plan.source.text,
            &plan.source.file,
            &tyres,
            &plan.vary,
            case,
            &plan.job,
        )
        .map_err(|e| e.to_string())
    }))
    .unwrap_or_else(|_| Err("internal error: this case panicked (please report it)".into()))
}

/// Runs the cases in parallel, calling `tick` after each; a case that fails keeps its place
/// with the error as status.
pub fn run(plan: &Plan, cases: &[Case], tick: Tick) -> Vec<std::result::Result<Row, String>> {
    cases
        .par_iter()
        .map(|case| {
            let row = run_one(plan, case);
            tick();
            row
        })
        .collect()
}

/// The measure columns: those of the vehicle as given (its base case) plus the yaw damping,
/// which only some cases have. Every shard computes the same list.
pub fn measure_columns(plan: &Plan) -> Result<Vec<String>> {
    let tyres = |f: &str| plan.source.tyre(f);
    let base = Case {
        index: 0,
        values: Vec::new(),
    };
    let row = sweep::run_case(
        &plan.source.text,
        &plan.source.file,
        &tyres,
        &[],
        &base,
        &plan.job,
    )
    .context("the vehicle as given (before any change) does not run")?;
    let mut cols = sweep::columns(&[row]);
    let damping = sweep::measure_column("yaw_damping", "-");
    let has_pulse = match &plan.job {
        Job::Assess { .. } => true,
        Job::Manoeuvre { name, .. } => name == "pulse-steer",
    };
    if has_pulse && !cols.contains(&damping) {
        cols.push(damping);
    }
    Ok(cols)
}

fn csv_number(v: f64) -> String {
    if v.is_finite() {
        v.to_string()
    } else {
        String::new()
    }
}

/// The sweep's table: `case`, the keys, `status`, `stops`, `events`, then the measures.
pub fn table(
    vary: &[Vary],
    cases: &[Case],
    rows: &[std::result::Result<Row, String>],
    cols: &[String],
) -> Table {
    let mut columns: Vec<(String, Values)> = vec![(
        "case".into(),
        Values::Int(cases.iter().map(|c| c.index as i64).collect()),
    )];
    for (k, v) in vary.iter().enumerate() {
        columns.push((
            v.key.clone(),
            Values::Float(cases.iter().map(|c| Some(c.values[k])).collect()),
        ));
    }
    let text = |f: &dyn Fn(&std::result::Result<Row, String>) -> String| {
        Values::Text(rows.iter().map(f).collect())
    };
    columns.push((
        "status".into(),
        text(&|r| match r {
            Ok(r) if r.incomplete.is_empty() => "ok".to_string(),
            Ok(r) => r.incomplete.clone(),
            Err(e) => format!("error: {e}"),
        }),
    ));
    columns.push((
        "stops".into(),
        text(&|r| r.as_ref().map_or(String::new(), |r| r.stops.clone())),
    ));
    columns.push((
        "events".into(),
        Values::Int(
            rows.iter()
                .map(|r| r.as_ref().map_or(0, |r| r.events as i64))
                .collect(),
        ),
    ));
    for c in cols {
        columns.push((
            c.clone(),
            Values::Float(
                rows.iter()
                    .map(|r| {
                        r.as_ref()
                            .ok()
                            .and_then(|r| r.measures.iter().find(|(n, _)| n == c))
                            .map(|m| m.1)
                            .filter(|v| v.is_finite())
                    })
                    .collect(),
            ),
        ));
    }
    Table { columns }
}

/// One plot per measure against the first key, a line per combination of the other keys'
/// values (at most 8).
fn plots(
    dir: &Path,
    vary: &[Vary],
    cases: &[Case],
    rows: &[std::result::Result<Row, String>],
    cols: &[String],
) -> Result<()> {
    let dir = dir.join("plots");
    output::create_dir(&dir)?;
    for col in cols {
        let mut series: Vec<Series> = Vec::new();
        for (case, row) in cases.iter().zip(rows) {
            let Ok(r) = row else { continue };
            let Some(&(_, v)) = r.measures.iter().find(|(n, _)| n == col) else {
                continue;
            };
            let others: Vec<String> = vary
                .iter()
                .zip(&case.values)
                .skip(1)
                .map(|(k, x)| format!("{} = {x}", k.key))
                .collect();
            let name = if others.is_empty() {
                col.clone()
            } else {
                others.join(", ")
            };
            let n = series.len();
            match series.iter_mut().find(|s| s.name == name) {
                Some(s) => s.points.push((case.values[0], v)),
                None if n < 8 => series.push(Series {
                    colour: COLOURS[n % COLOURS.len()],
                    name,
                    points: vec![(case.values[0], v)],
                }),
                None => {}
            }
        }
        output::write_text(
            &dir.join(format!("{col}.svg")),
            &svg::line_chart(
                &roadtrain::sweep::column_title(col),
                &vary[0].key,
                &roadtrain::sweep::column_title(col),
                &series,
            ),
        )?;
    }
    Ok(())
}

/// One measure's tornado: its name and per key the changes (percent) at −10 % and +10 %.
type Tornado = (String, Vec<(String, f64, f64)>);

/// The sensitivity table: per key and measure, the base value and the values at −10 % / +10 %
/// of the key, with the changes in percent of the base measure.
fn sensitivity_csv(
    vary: &[Vary],
    cases: &[Case],
    rows: &[std::result::Result<Row, String>],
    cols: &[String],
) -> (String, Vec<Tornado>) {
    let value = |k: usize, col: &str| -> f64 {
        rows[k]
            .as_ref()
            .ok()
            .and_then(|r| r.measures.iter().find(|(n, _)| n == col))
            .map_or(f64::NAN, |m| m.1)
    };
    let mut out = String::from(
        "key,key_base,key_minus_10pct,key_plus_10pct,measure,base,at_minus_10pct,at_plus_10pct,change_minus_10pct_percent,change_plus_10pct_percent\n",
    );
    let mut tornado: Vec<Tornado> = cols.iter().map(|c| (c.clone(), Vec::new())).collect();
    for (k, v) in vary.iter().enumerate() {
        let (lo, hi) = (1 + 2 * k, 2 + 2 * k);
        for (ci, col) in cols.iter().enumerate() {
            let (b, l, h) = (value(0, col), value(lo, col), value(hi, col));
            let pct = |x: f64| 100.0 * (x - b) / b.abs();
            let _ = writeln!(
                out,
                "{},{},{},{},{col},{},{},{},{},{}",
                v.key,
                cases[0].values[k],
                cases[lo].values[k],
                cases[hi].values[k],
                csv_number(b),
                csv_number(l),
                csv_number(h),
                csv_number(pct(l)),
                csv_number(pct(h))
            );
            tornado[ci].1.push((v.key.clone(), pct(l), pct(h)));
        }
    }
    (out, tornado)
}

/// The `q`-quantile of sorted values (linear between order statistics, as numpy's default).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let Some(last) = sorted.len().checked_sub(1) else {
        return f64::NAN;
    };
    let x = q * last as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    let j = (i + 1).min(last);
    sorted[i] + f * (sorted[j] - sorted[i])
}

/// A listed design's statistics: per measure, over the cases that have it, the count, mean,
/// standard deviation (n − 1), minimum, 5th, 50th and 95th percentiles and maximum.
fn statistics_csv(rows: &[std::result::Result<Row, String>], cols: &[String]) -> String {
    let mut out = String::from("measure,cases,mean,sd,min,p5,p50,p95,max\n");
    for col in cols {
        let mut x: Vec<f64> = rows
            .iter()
            .filter_map(|r| r.as_ref().ok())
            .filter(|r| r.incomplete.is_empty())
            .filter_map(|r| r.measures.iter().find(|(n, _)| n == col).map(|m| m.1))
            .filter(|v| v.is_finite())
            .collect();
        x.sort_by(f64::total_cmp);
        let n = x.len();
        // No cases: no mean; one case: no spread (empty cells, not 0).
        let mean = if n > 0 {
            x.iter().sum::<f64>() / n as f64
        } else {
            f64::NAN
        };
        let sd = if n > 1 {
            (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0)).sqrt()
        } else {
            f64::NAN
        };
        let _ = writeln!(
            out,
            "{col},{n},{},{},{},{},{},{},{}",
            csv_number(mean),
            csv_number(sd),
            csv_number(quantile(&x, 0.0)),
            csv_number(quantile(&x, 0.05)),
            csv_number(quantile(&x, 0.5)),
            csv_number(quantile(&x, 0.95)),
            csv_number(quantile(&x, 1.0)),
        );
    }
    out
}

/// What a sweep ran: its summary line, the cases run and how many of them failed.
pub struct Outcome {
    /// `N of M cases run, F failed; FILE` (without the directory, which the caller names:
    /// it may be a temporary one).
    pub summary: String,
    /// Cases run.
    pub run: usize,
    /// Of them, failed.
    pub failed: usize,
}

/// Runs the plan and writes its files into `dir`; returns what it ran.
pub fn sweep(plan: &Plan, dir: &Path, tick: Tick) -> Result<Outcome> {
    let Prepared {
        columns: cols,
        cases: all,
    } = plan.prepare()?;
    let total = all.len();
    let cases = match plan.shard {
        Some((k, n)) => sweep::shard(all, k, n),
        None => all,
    };
    let rows = run(plan, &cases, tick);
    output::create_dir(dir)?;
    let failed = rows.iter().filter(|r| r.is_err()).count();
    let stem = match plan.shard {
        Some((k, n)) => format!("sweep-shard-{k}-of-{n}"),
        None if plan.sensitivity() => "sensitivity-cases".to_string(),
        None => "sweep".to_string(),
    };
    let table = table(&plan.vary, &cases, &rows, &cols);
    let name = match plan.format {
        Format::Csv => {
            let name = format!("{stem}.csv");
            table.write_csv(&dir.join(&name))?;
            name
        }
        Format::Parquet => {
            let name = format!("{stem}.parquet");
            write_parquet(&table, &dir.join(&name))?;
            name
        }
    };
    if plan.sensitivity() {
        let (table, tornado) = sensitivity_csv(&plan.vary, &cases, &rows, &cols);
        output::write_text(&dir.join("sensitivity.csv"), &table)?;
        let tdir = dir.join("tornado");
        output::create_dir(&tdir)?;
        for (col, bars) in &tornado {
            output::write_text(
                &tdir.join(format!("{col}.svg")),
                &svg::tornado(
                    &format!(
                        "{}: change for ±10 % of each key",
                        roadtrain::sweep::column_title(col)
                    ),
                    bars,
                ),
            )?;
        }
    } else if plan.shard.is_none() {
        match plan.design {
            Cases::Listed(_) => {
                output::write_text(&dir.join("statistics.csv"), &statistics_csv(&rows, &cols))?
            }
            _ => plots(dir, &plan.vary, &cases, &rows, &cols)?,
        }
    }
    Ok(Outcome {
        summary: format!(
            "{} of {total} cases run{}, {failed} failed; {name}",
            cases.len(),
            plan.shard
                .map_or(String::new(), |(k, n)| format!(" (shard {k} of {n})")),
        ),
        run: cases.len(),
        failed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse() {
        assert_eq!(parse_shard("2/4").unwrap(), (2, 4));
        for bad in ["0/4", "5/4", "2", "a/b"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}
