//! `roadtrain compare`.
//!
//! Assess several vehicles and put them side by side: the measures table on the terminal,
//! compare.csv, and compare.html with the swept paths overlaid and a bar chart of each
//! measure against its limit.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};
use roadtrain_report::{compare, output};

use crate::common::*;

// The arguments of `roadtrain compare`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Presets or vehicle TOML files (two or more; `all` for every shipped layout).
    #[arg(required = true)]
    pub vehicles: Vec<String>,
    /// Output directory.
    #[arg(long, default_value = "comparison")]
    pub out: PathBuf,
    #[command(flatten)]
    pub judge: JudgeArgs,
    /// Exit with status 4 when a vehicle FAILs a measure, for pipelines that gate on verdicts
    /// (without it a FAIL is a result, and the exit status is 0).
    #[arg(long)]
    pub strict: bool,
}

/// Runs `roadtrain compare`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args {
        vehicles,
        out,
        judge,
        strict,
    } = a;
    let settings = judge.settings()?;
    let names: Vec<String> = if vehicles.len() == 1 && vehicles[0] == "all" {
        all_presets()
    } else {
        vehicles
    };
    if names.len() < 2 {
        bail!("compare needs two or more vehicles (or `all`)");
    }
    let vehicles = names
        .iter()
        .map(|n| Ok((n.clone(), load_vehicle(Some(n))?)))
        .collect::<Result<Vec<_>>>()?;
    let start = std::time::Instant::now();
    let entries = compare::run(&vehicles, &settings)?;
    let dir = output::OutDir::create(&out)?;
    compare::write(&entries, &output::Dir(dir.path()))?;
    dir.commit()?;
    say(&compare::table(&entries))?;
    eprintln!(
        "{} vehicles assessed in {:.1} s; compare.csv and compare.html in {}",
        entries.len(),
        start.elapsed().as_secs_f64(),
        out.display()
    );
    let incomplete: Vec<&str> = entries
        .iter()
        .filter(|e| !e.assessment.complete())
        .map(|e| e.label.as_str())
        .collect();
    if !incomplete.is_empty() {
        eprintln!(
            "error: incomplete assessments (a manoeuvre did not complete): {}",
            incomplete.join(", ")
        );
        return Ok(ExitCode::from(INCOMPLETE));
    }
    let failing: Vec<&str> = entries
        .iter()
        .filter(|e| e.assessment.failing().next().is_some())
        .map(|e| e.label.as_str())
        .collect();
    Ok(verdict_status(strict, &failing))
}
