//! The lists: `roadtrain presets`, `roadtrain preset NAME` and `roadtrain manoeuvres`.

use std::process::ExitCode;

use anyhow::{bail, Result};
use roadtrain::manoeuvre;
use roadtrain::vehicle::presets;

use crate::common::*;

// The arguments of `roadtrain preset`; the subcommand's own help is its Command variant's doc.
#[derive(clap::Args)]
pub struct Args {
    /// Preset name (see `roadtrain presets`).
    pub name: String,
}

/// `roadtrain presets`: one line per shipped preset.
pub fn presets() -> Result<ExitCode> {
    for p in presets::PRESETS {
        let default = if p.name == presets::DEFAULT {
            " (default)"
        } else {
            ""
        };
        say(&format!("{:<30} {}{default}\n", p.name, p.summary))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `roadtrain preset NAME`: the preset's TOML.
pub fn preset(a: Args) -> Result<ExitCode> {
    let Args { name } = a;
    match presets::find(&name) {
        Some(p) => {
            say(p.toml)?;
            Ok(ExitCode::SUCCESS)
        }
        None => bail!("no preset `{name}` (see `roadtrain presets`)"),
    }
}

/// `roadtrain manoeuvres`: the catalogue with every parameter, its unit and default.
pub fn manoeuvres() -> Result<ExitCode> {
    let mut text = String::new();
    // Keys in one column as wide as the longest.
    let width = manoeuvre::CATALOGUE
        .iter()
        .flat_map(|m| m.all_params())
        .map(|p| p.key.chars().count())
        .max()
        .unwrap_or(16);
    for m in manoeuvre::CATALOGUE {
        text.push_str(&format!("{}\n    {}\n", m.name, m.summary));
        for p in m.all_params() {
            text.push_str(&format!(
                "    {:<width$} {:>8} {:<5} {}\n",
                p.key,
                format!("{}", p.default),
                p.unit,
                p.doc
            ));
        }
        text.push('\n');
    }
    text.push_str("Defaults marked [M] are from memory of the standard, not confirmed: set them with --set KEY=VALUE.\n");
    say(&text)?;
    Ok(ExitCode::SUCCESS)
}
