//! `roadtrain stability`.
//!
//! Linear stability of a vehicle: modes of straight running against speed (with the
//! hinge that dominates each), the critical speed, rearward amplification against steer
//! frequency and the steady-state gains; writes eigenvalues.csv, frequency-response.csv,
//! stability.json and SVG plots into a directory.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use roadtrain::vehicle::presets;
use roadtrain_report::{output, stability};

use crate::common::*;

// The arguments of `roadtrain stability`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Preset name or path to a vehicle TOML file [default: the EMS preset].
    pub vehicle: Option<String>,
    /// Speeds FROM:TO:STEP [km/h], inclusive.
    #[arg(long, default_value = "20:140:5")]
    pub speeds: String,
    /// Speed of the frequency response and the steady-state gains [km/h] (ISO 14791: 80).
    #[arg(long, allow_negative_numbers = true, default_value_t = 80.0)]
    pub response_speed: f64,
    /// Linearise about steady turns at this lateral acceleration of the towing unit
    /// [m/s², positive left] instead of straight running.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub ay: f64,
    /// Roll model: `quasi-static` or `dynamic` (the roll states join the linearisation, and
    /// the least-damped roll mode is printed) [default: the vehicle file's `roll`].
    #[arg(long, value_parser = ["quasi-static", "dynamic"])]
    pub roll: Option<String>,
    /// Output directory.
    #[arg(long, default_value = "stability")]
    pub out: PathBuf,
}

/// Runs `roadtrain stability`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args {
        vehicle,
        speeds,
        response_speed,
        ay,
        roll,
        out,
    } = a;
    let mut c = load_vehicle(vehicle.as_deref())?;
    if let Some(r) = roll.as_deref() {
        c.spec.roll =
            roadtrain::roll::roll_model(r, &c).map_err(|e| anyhow::anyhow!("--roll {e}"))?;
    }
    let speeds = stability::parse_speeds(&speeds)?;
    stability::check_point(response_speed, ay, ("--response-speed", "--ay"))?;
    let start = std::time::Instant::now();
    let s = stability::study(&c, &speeds, response_speed, ay).with_context(|| {
        format!(
            "the stability study of `{}` ({}) failed",
            c.name,
            vehicle.as_deref().unwrap_or(presets::DEFAULT)
        )
    })?;
    let dir = output::OutDir::create(&out)?;
    stability::write(&c, &s, dir.path())?;
    dir.commit()?;
    say(&stability::table(&c, &s))?;
    eprintln!(
        "{}: {} speeds analysed in {:.1} s; eigenvalues.csv, frequency-response.csv, stability.json and plots in {}",
        c.name,
        speeds.len(),
        start.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
