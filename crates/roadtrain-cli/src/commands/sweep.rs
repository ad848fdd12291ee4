//! `roadtrain sweep`.
//!
//! Sweep vehicle-file fields over grids (every combination a case), vary each by ±10 % one
//! at a time (--sensitivity) or draw them (--sample N); run a manoeuvre or the assessment
//! per case, in parallel, and write the measures as CSV with plots (docs/sweeps.md).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use roadtrain::manoeuvre;
use roadtrain::vehicle::spec::WheelModel;
use roadtrain_cli::spec;
use roadtrain_report::{output, sweep, VehicleSource};

use crate::common::*;

// The arguments of `roadtrain sweep`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Preset name or path to a vehicle TOML file [default: the EMS preset].
    pub vehicle: Option<String>,
    /// KEY=FROM:TO:STEP or KEY=V1,V2,… (KEY alone with --sensitivity; KEY=uniform:LOW:HIGH
    /// or KEY=normal:MEAN:SD with --sample); repeatable. Keys address any numeric field:
    /// `units.dolly.axles[0].x_m`, `units.truck.mass_kg`.
    #[arg(long = "vary", required = true)]
    pub vary: Vec<String>,
    /// Run this manoeuvre per case (see `roadtrain manoeuvres`).
    #[arg(long, conflicts_with = "assess", required_unless_present = "assess")]
    pub manoeuvre: Option<String>,
    /// Manoeuvre parameter KEY=VALUE (repeatable).
    #[arg(long = "set")]
    pub set: Vec<String>,
    /// Run the whole assessment per case.
    #[arg(long)]
    pub assess: bool,
    /// Wheel model of every case: `dynamic` or `quasi-static` (no spin, each hub's slip from
    /// its torque balance: the screening speed; with --manoeuvre it is the manoeuvre's
    /// `quasi_static_wheels = 1`, with --assess the assessment's --wheels) [default: dynamic].
    #[arg(long, value_parser = ["dynamic", "quasi-static"])]
    pub wheels: Option<String>,
    /// One-at-a-time sensitivity: the base vehicle and each key at −10 % and +10 %.
    #[arg(long)]
    pub sensitivity: bool,
    /// A sampled design of N cases instead of the grid (Monte Carlo).
    #[arg(long, conflicts_with = "sensitivity")]
    pub sample: Option<usize>,
    /// Seed of the sampled design: the same seed gives the same cases.
    #[arg(long, default_value_t = 1, requires = "sample")]
    pub seed: u64,
    /// How the sample is drawn: lhs (Latin hypercube) or random.
    #[arg(long, default_value = "lhs", requires = "sample")]
    pub design: String,
    /// Run only shard K of N (every N-th case from case K − 1); merge the shards' CSVs.
    #[arg(long)]
    pub shard: Option<String>,
    /// Format of the cases' table (parquet needs the `parquet` cargo feature).
    #[arg(long, value_enum, default_value = "csv")]
    pub format: TableFormat,
    /// Output directory.
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
}

/// Runs `roadtrain sweep`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args {
        vehicle,
        vary,
        manoeuvre,
        set,
        assess,
        wheels,
        sensitivity,
        sample,
        seed,
        design,
        shard,
        format,
        out,
    } = a;
    let wheels = wheels
        .as_deref()
        .map(WheelModel::parse)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--wheels {e}"))?;
    let source = VehicleSource::open(vehicle.as_deref())?;
    warn_about(&source.build(&source.text)?);
    let (vary, design) = match sample {
        Some(n) => {
            let how = roadtrain::sample::Design::parse(&design)
                .with_context(|| format!("--design `{design}`: expected lhs or random"))?;
            let draws = vary
                .iter()
                .map(|v| roadtrain::sample::Draw::parse(v))
                .collect::<Result<Vec<_>, _>>()?;
            let cases = roadtrain::sample::sample(&draws, n, seed, how)?;
            (
                roadtrain::sample::as_vary(&draws, &cases),
                sweep::Cases::Listed(cases),
            )
        }
        None => (
            vary.iter()
                .map(|v| {
                    if sensitivity && !v.contains('=') {
                        Ok(roadtrain::sweep::Vary {
                            key: v.trim().to_string(),
                            values: Vec::new(),
                        })
                    } else {
                        Ok(roadtrain::sweep::Vary::parse(v)?)
                    }
                })
                .collect::<Result<Vec<_>>>()?,
            if sensitivity {
                sweep::Cases::Sensitivity
            } else {
                sweep::Cases::Grid
            },
        ),
    };
    let job = match (manoeuvre, assess) {
        (Some(name), false) => {
            if manoeuvre::find(&name).is_none() {
                bail!("no manoeuvre `{name}` (see `roadtrain manoeuvres`)");
            }
            let mut sets = set
                .iter()
                .map(|kv| spec::key_value(kv))
                .collect::<Result<Vec<_>>>()?;
            if wheels == Some(WheelModel::QuasiStatic) {
                sets.push(("quasi_static_wheels".into(), 1.0));
            }
            roadtrain::sweep::Job::Manoeuvre { name, sets }
        }
        _ => {
            if !set.is_empty() {
                bail!("--set applies to a --manoeuvre");
            }
            roadtrain::sweep::Job::Assess {
                wheels: wheels.unwrap_or_default(),
            }
        }
    };
    let shard = shard.as_deref().map(sweep::parse_shard).transpose()?;
    if sensitivity && shard.is_some() {
        bail!("--sensitivity runs 2 cases per key: it does not take --shard");
    }
    let start = std::time::Instant::now();
    let plan = sweep::Plan {
        source: &source,
        vary,
        job,
        design,
        shard,
        format: match format {
            TableFormat::Csv => sweep::Format::Csv,
            TableFormat::Parquet => sweep::Format::Parquet,
        },
    };
    let bar = progress(
        plan.cases()?.len(),
        "{spinner} [{bar:30}] {pos}/{len} cases, {elapsed}, eta {eta}",
    );
    let tick = || bar.inc(1);
    // Shards write their one file each into a shared directory; a whole sweep swaps
    // its directory in at the end.
    let summary = if plan.shard.is_some() {
        sweep::sweep(&plan, &out, &tick)
    } else {
        output::OutDir::create(&out).and_then(|dir| {
            let summary = sweep::sweep(&plan, dir.path(), &tick)?;
            dir.commit()?;
            Ok(summary)
        })
    };
    bar.finish_and_clear();
    let outcome = summary?;
    eprintln!(
        "{} in {} ({:.1} s)",
        outcome.summary,
        out.display(),
        start.elapsed().as_secs_f64()
    );
    if outcome.run > 0 && outcome.failed == outcome.run {
        eprintln!("error: every case failed (the table's status column says why): no result");
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}
