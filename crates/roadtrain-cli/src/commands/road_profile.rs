//! `roadtrain road-profile`.
//!
//! A two-track road profile of an ISO 8608 class, as the CSV that `--road-profile` reads
//! (docs/standards.md, TASP): the shipped TASP road is this command's output with the
//! defaults.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use roadtrain_report::output;

use crate::common::*;

// The arguments of `roadtrain road-profile`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// ISO 8608 roughness class, A (smoothest) … H.
    #[arg(long, default_value_t = 'C')]
    pub class: char,
    /// Seed of the random phases.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Length of the profile [m].
    #[arg(long, default_value_t = 2000.0)]
    pub length: f64,
    /// Spacing of its stations [m] (waves shorter than four spacings are left out).
    #[arg(long, default_value_t = 0.5)]
    pub spacing: f64,
    /// The CSV to write (station_m, left_m, right_m).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `roadtrain road-profile`.
pub fn run(a: Args) -> Result<ExitCode> {
    let p = roadtrain::roughness::TwoTrack::iso8608(a.class, a.seed, a.length, a.spacing)
        .map_err(anyhow::Error::msg)?;
    output::check_outputs(&[&a.out])?;
    output::write_text(&a.out, &p.to_csv(&profile_comments(&a)))?;
    let (l, r) = p.elevation_rms();
    say(&format!(
        "{}: ISO 8608 class {}, seed {}, {} m at {} m; rms elevation {:.1} / {:.1} mm (left / right), rms road roll {:.3}°\n",
        a.out.display(),
        a.class.to_ascii_uppercase(),
        a.seed,
        a.length,
        a.spacing,
        l * 1e3,
        r * 1e3,
        p.roll_rms().to_degrees()
    ))?;
    Ok(ExitCode::SUCCESS)
}

/// The comment lines a generated profile carries: what made it.
pub fn profile_comments(a: &Args) -> Vec<String> {
    vec![
        format!(
            "roadtrain road-profile --class {} --seed {} --length {} --spacing {}",
            a.class.to_ascii_uppercase(),
            a.seed,
            a.length,
            a.spacing
        ),
        "ISO 8608 displacement PSD G_d(n) = G_d(0.1)(n/0.1)^-2, sum of cosines with random phases; the tracks' coherence exp(-4 n B) (an assumption); elevations [m]".into(),
    ]
}
