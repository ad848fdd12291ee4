//! `roadtrain longitudinal`.
//!
//! The PBS longitudinal standards of a vehicle with a powertrain, by simulation:
//! startability, gradeability A and B, acceleration capability, with their PBS levels
//! (docs/measures.md); writes them as JSON with --out.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use roadtrain::number::short;
use roadtrain_report::output;

use crate::common::*;

// The arguments of `roadtrain longitudinal`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Preset name or path to a vehicle TOML file [default: the EMS preset].
    pub vehicle: Option<String>,
    /// The road's peak friction [-] (0.8: the dry sealed road; the Swedish draft asks for
    /// startability on μ = 0.35). Every tyre realises its friction_coefficient × μ / 0.8.
    #[arg(long, allow_negative_numbers = true, default_value_t = roadtrain::DRY_ROAD_FRICTION)]
    pub mu: f64,
    /// JSON file for the results.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `roadtrain longitudinal`.
pub fn run(a: Args) -> Result<ExitCode> {
    let Args { vehicle, mu, out } = a;
    longitudinal_command(vehicle.as_deref(), mu, out.as_deref())
}

/// `roadtrain longitudinal`: the four searches, a table with the PBS levels, JSON on request.
fn longitudinal_command(vehicle: Option<&str>, mu: f64, out: Option<&Path>) -> Result<ExitCode> {
    use roadtrain::measure::levels;
    use roadtrain::measure::longitudinal;
    let c = load_vehicle(vehicle)?;
    let mu = within("--mu", mu, roadtrain::ROAD_FRICTION_RANGE, "")?;
    // The four searches side by side (each is sequential).
    let ((start, a), (b, acceleration)) = rayon::join(
        || {
            rayon::join(
                || longitudinal::startability(&c, mu),
                || longitudinal::gradeability_a(&c, mu),
            )
        },
        || {
            rayon::join(
                || longitudinal::gradeability_b(&c, mu),
                || longitudinal::acceleration_time(&c, mu),
            )
        },
    );
    let failed = |e: longitudinal::LongitudinalError| anyhow::anyhow!("{}: {e}", c.name);
    let l = longitudinal::Longitudinal {
        startability: start.map_err(failed)?,
        gradeability_a: a.map_err(failed)?,
        gradeability_b: b.map_err(failed)?,
        acceleration: acceleration.map_err(failed)?,
        mu,
    };
    let rows = [
        (
            "startability",
            "startability",
            100.0 * l.startability.value,
            "%",
            l.startability.at_least,
            levels::STARTABILITY.judge(l.startability.value),
        ),
        (
            "gradeability_a",
            "gradeability A",
            100.0 * l.gradeability_a.value,
            "%",
            l.gradeability_a.at_least,
            levels::GRADEABILITY_A.judge(l.gradeability_a.value),
        ),
        (
            "gradeability_b",
            "gradeability B (1 %)",
            3.6 * l.gradeability_b.value,
            "km/h",
            l.gradeability_b.at_least,
            levels::GRADEABILITY_B.judge(l.gradeability_b.value),
        ),
        (
            "acceleration_capability",
            "acceleration, 100 m",
            l.acceleration,
            "s",
            false,
            levels::ACCELERATION_CAPABILITY.judge(l.acceleration),
        ),
    ];
    let mut text = format!("{} on a road of friction {}:\n", c.name, short(mu));
    let mut json = serde_json::Map::new();
    for (id, name, value, unit, at_least, verdict) in &rows {
        let level = verdict
            .level
            .map_or("no PBS level".to_string(), |k| format!("PBS level {k}"));
        let bound = if *at_least { "≥ " } else { "" };
        text.push_str(&format!(
            "  {name:<22} {bound}{value:8.2} {unit:<5} {level}\n"
        ));
        json.insert(
            id.to_string(),
            serde_json::json!({
                "value": value,
                "unit": unit,
                "at_least": at_least,
                "pbs_level": verdict.level,
            }),
        );
    }
    json.insert("mu".into(), serde_json::json!(mu));
    json.insert("vehicle".into(), serde_json::json!(c.name));
    if let Some(path) = out {
        output::write_text(path, &serde_json::to_string_pretty(&json)?)?;
    }
    say(&text)?;
    Ok(ExitCode::SUCCESS)
}
