//! `roadtrain tyre`.
//!
//! The tyre inspector: for every axle of a vehicle (or a bare .tir file), what its tyre
//! realises on the road — peak |F_x|/F_z and |F_y|/F_z over the whole slip curves, the
//! slips at the peaks, locked-wheel friction, the values at 10° and 30°, stiffnesses and
//! relaxation lengths — at its static load and at FNOMIN; with --out the curves as CSV
//! and SVG (docs/vehicle-format.md, "Road friction").

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use roadtrain_report::output;

use crate::common::*;

// The arguments of `roadtrain tyre`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Preset name, vehicle TOML file or a Magic Formula .tir file [default: the EMS preset].
    pub vehicle: Option<String>,
    /// The road's peak friction [-] (a vehicle's tyres only; a .tir file is shown on its own
    /// test surface) [default: 0.8, the dry road].
    #[arg(long, allow_negative_numbers = true)]
    pub mu: Option<f64>,
    /// Also report every axle at these multiples of its static load [-], comma-separated
    /// (0.05–5; e.g. 2.4 for a dolly axle a stop pitches onto): a load-sensitive tyre
    /// realises another friction there (a vehicle's tyres only).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub load_factor: Vec<f64>,
    /// Print the reports as JSON (a list of objects, one per axle and load) instead of
    /// the table.
    #[arg(long)]
    pub json: bool,
    /// Directory for the curves: F_x(κ), F_y(α), M_z(α) at 0.5, 1 and 1.5 × the static
    /// load and the combined-slip envelope, per axle, as CSV and SVG.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `roadtrain tyre`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args {
        vehicle,
        mu,
        load_factor,
        json,
        out,
    } = a;
    tyre_command(vehicle.as_deref(), mu, &load_factor, json, out.as_deref())
}

fn tyre_command(
    vehicle: Option<&str>,
    mu: Option<f64>,
    load_factors: &[f64],
    json: bool,
    out: Option<&Path>,
) -> Result<ExitCode> {
    use roadtrain::tyre::{inspect, MagicFormula};
    use roadtrain_report::tyre as report;
    let (reports, drawn) = match vehicle.filter(|v| v.to_ascii_lowercase().ends_with(".tir")) {
        Some(file) => {
            if mu.is_some() {
                bail!("--mu applies to a vehicle's tyres: a .tir file is shown on its own test surface");
            }
            if !load_factors.is_empty() {
                bail!("--load-factor applies to a vehicle's tyres (multiples of their static loads): a .tir file is shown at its FNOMIN");
            }
            let text =
                std::fs::read_to_string(file).with_context(|| format!("cannot read `{file}`"))?;
            let mf = MagicFormula::from_tir(&text).map_err(|e| match e.line {
                Some(l) => anyhow::anyhow!("{file}:{l}: {}", e.message),
                None => anyhow::anyhow!("{file}: {}", e.message),
            })?;
            let drawn = report::drawn("file", &mf, mf.c.FNOMIN, 1.0);
            (vec![inspect::inspect_file(&mf)], vec![drawn])
        }
        None => {
            let c = load_vehicle(vehicle)?;
            let mu = match mu {
                Some(m) => within("--mu", m, roadtrain::ROAD_FRICTION_RANGE, "")?,
                None => roadtrain::DRY_ROAD_FRICTION,
            };
            for &k in load_factors {
                within("--load-factor", k, (0.05, 5.0), "")?;
            }
            let scale = mu / roadtrain::DRY_ROAD_FRICTION;
            let drawn = inspect::axle_tyres(&c)
                .iter()
                .map(|a| report::drawn(&a.name(), a.tyre, a.static_load, scale))
                .collect();
            (inspect::inspect_at(&c, mu, load_factors), drawn)
        }
    };
    if let Some(dir) = out {
        let d = output::OutDir::create(dir)?;
        report::write(&drawn, &output::Dir(d.path()))?;
        d.commit()?;
    }
    if json {
        say(&report::json(&reports)?)?;
        say("\n")?;
    } else {
        say(&report::table(&reports))?;
    }
    Ok(ExitCode::SUCCESS)
}
