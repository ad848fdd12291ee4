//! `roadtrain assess`.
//!
//! Assess a vehicle: run the manoeuvres the PBS, EU and ISO measures need, print the
//! measures with their limits and levels, and write summary.json, the time histories,
//! report.html and the swept paths into a directory.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use roadtrain::measure::assessment::{plan, AssessSettings, Direction};
use roadtrain::measure::rules::RuleSet;
use roadtrain::vehicle::spec::WheelModel;
use roadtrain_cli::text;
use roadtrain_report::{assess, output, VehicleSource};

use crate::common::*;

// The arguments of `roadtrain assess`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Preset name or path to a vehicle TOML file [default: the EMS preset].
    pub vehicle: Option<String>,
    /// Output directory.
    #[arg(long, default_value = "assessment")]
    pub out: PathBuf,
    #[command(flatten)]
    pub judge: JudgeArgs,
    /// Re-run the assessment recorded in a summary.json: its vehicle text and settings
    /// (no vehicle and no settings flags with it).
    #[arg(long, value_name = "SUMMARY_JSON", conflicts_with = "vehicle")]
    pub replay: Option<PathBuf>,
    /// Exit with status 4 when a measure FAILs its limit, for pipelines that gate on verdicts
    /// (without it a FAIL is a result, and the exit status is 0).
    #[arg(long)]
    pub strict: bool,
}

/// Runs `roadtrain assess`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args {
        vehicle,
        out,
        judge,
        replay,
        strict,
    } = a;
    let (source, settings) = match &replay {
        Some(summary) => {
            if judge.any() {
                bail!("--replay takes the settings recorded in `{}`: give no --rules, --level, --mu, --direction or --wheels with it", summary.display());
            }
            replayed(summary)?
        }
        None => (VehicleSource::open(vehicle.as_deref())?, judge.settings()?),
    };
    let c = source.build(&source.text)?;
    warn_about(&c);
    let start = std::time::Instant::now();
    let dir = output::OutDir::create(&out)?;
    let record = assess::Record::new(&source.file, &source.text, settings);
    let bar = progress(
        plan(&record.settings).len(),
        "{spinner} {msg:<22} [{bar:30}] {pos}/{len} manoeuvres, {elapsed}",
    );
    bar.set_message(c.name.clone());
    let assessed = assess::run(&c, record, &|| bar.inc(1));
    bar.finish_and_clear();
    let assessed = assessed?;
    if let Err(e) = &assessed.study {
        eprintln!("warning: no stability study for {}: {e}", c.name);
    }
    assessed.write(dir.path())?;
    dir.commit()?;
    let a = &assessed.assessment;
    say(&assess::table(a))?;
    eprintln!(
        "{}: assessed in {:.1} s; summary.json, report.html, time histories and swept paths in {}",
        c.name,
        start.elapsed().as_secs_f64(),
        out.display()
    );
    if !a.complete() {
        eprintln!("error: the assessment is incomplete: some manoeuvres did not complete, so their measures have no value and no verdict");
        return Ok(ExitCode::from(INCOMPLETE));
    }
    if a.implausible() {
        eprintln!("error: a measure lies beyond its physical bound (see the table): a data or model error, not a verdict");
        return Ok(ExitCode::from(INCOMPLETE));
    }
    let failing: Vec<&str> = a.failing().map(|m| m.id).collect();
    Ok(verdict_status(strict, &failing))
}

/// The vehicle text and settings recorded in an assessment's summary.json; tyre files are
/// looked up beside it, then among the shipped ones.
fn replayed(summary: &Path) -> Result<(VehicleSource, AssessSettings)> {
    let text = text::read(summary)?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("`{}` is not JSON", summary.display()))?;
    let field = |path: &[&str]| -> Result<&serde_json::Value> {
        path.iter().try_fold(&v, |v, k| v.get(k)).ok_or_else(|| {
            anyhow::anyhow!(
                "`{}`: no `{}`: not the summary.json of `roadtrain assess` 0.1 or later",
                summary.display(),
                path.join(".")
            )
        })
    };
    let string = |path: &[&str]| -> Result<String> {
        field(path)?.as_str().map(str::to_string).ok_or_else(|| {
            anyhow::anyhow!(
                "`{}`: `{}` must be a string",
                summary.display(),
                path.join(".")
            )
        })
    };
    let bad = |what: String| anyhow::anyhow!("`{}`: {what}", summary.display());
    // The record's integrity: written by roadtrain, its vehicle text the one it hashed.
    if string(&["program", "name"])? != "roadtrain" {
        return Err(bad(
            "program.name must be \"roadtrain\": not a roadtrain record".into(),
        ));
    }
    let version = string(&["program", "version"])?;
    let text = string(&["vehicle_file", "text"])?;
    let recorded = string(&["vehicle_file", "sha256"])?;
    let actual = roadtrain_report::assess::sha256_hex(&text);
    if recorded != actual {
        return Err(bad(format!(
            "vehicle_file.sha256 is {recorded}, but the SHA-256 of vehicle_file.text is {actual}: \
             the vehicle text was changed after the run, or the hash was; refusing to replay it"
        )));
    }
    if version != env!("CARGO_PKG_VERSION") {
        eprintln!(
            "warning: `{}` was written by roadtrain {version}; this is {}: results may differ",
            summary.display(),
            env!("CARGO_PKG_VERSION")
        );
    }
    let rules = string(&["settings", "rules"])?;
    let direction = string(&["settings", "direction"])?;
    // Settings typed as summary.json writes them, range-checked against their members.
    let level = match field(&["settings", "level"])? {
        serde_json::Value::Null => None,
        v => Some(v.as_u64().filter(|l| (1..=4).contains(l)).ok_or_else(|| {
            bad(format!(
                "settings.level = {v}: must be null or a PBS level 1, 2, 3 or 4"
            ))
        })? as i64),
    };
    let (lo, hi) = roadtrain::ROAD_FRICTION_RANGE;
    let mu = match field(&["settings", "mu"])? {
        v @ serde_json::Value::Number(_) => {
            let m = v.as_f64().unwrap_or(f64::NAN);
            if !(lo..=hi).contains(&m) {
                return Err(bad(format!(
                    "settings.mu = {v}: the road's friction must lie within {lo} … {hi}"
                )));
            }
            Some(m)
        }
        v => {
            return Err(bad(format!(
                "settings.mu = {v}: must be a number, the road's friction"
            )))
        }
    };
    let judge = JudgeArgs {
        rules: Some(
            RuleSet::parse(&rules)
                .ok_or_else(|| bad(format!("settings.rules = `{rules}` is not a rule set")))?,
        ),
        level,
        mu,
        direction: Some(Direction::parse(&direction).ok_or_else(|| {
            bad(format!(
                "settings.direction = `{direction}` is not left, right or both"
            ))
        })?),
        // Recorded only when not the default.
        wheels: match v.pointer("/settings/wheels") {
            None => None,
            Some(serde_json::Value::String(w)) if WheelModel::parse(w).is_ok() => Some(w.clone()),
            Some(v) => {
                return Err(bad(format!(
                    "settings.wheels = {v}: must be \"dynamic\" or \"quasi-static\""
                )))
            }
        },
    };
    let source = VehicleSource {
        text,
        file: string(&["vehicle_file", "file"])?,
        dir: Some(summary.parent().unwrap_or(Path::new(".")).to_path_buf()),
    };
    Ok((source, judge.settings()?))
}
