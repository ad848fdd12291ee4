//! What an assessment was run on and how: the vehicle file's name, text and SHA-256, the
//! settings and the date — summary.json's record, which `--replay` reads back.

use roadtrain::measure::assessment::AssessSettings;
use serde_json::{json, Value};

/// What an assessment was run on and how, for the record in summary.json and the report: the
/// vehicle file's name, full text and hash, the settings, and when it ran.
pub struct Record {
    /// The vehicle file as named on the command line (`presets/NAME.toml` for a preset).
    pub file: String,
    /// Its full text.
    pub text: String,
    /// SHA-256 of the text, in hex.
    pub sha256: String,
    /// The assessment's settings.
    pub settings: AssessSettings,
    /// When it ran: RFC 3339, UTC, to the second.
    pub date: String,
}

/// SHA-256 of `text`, in lower-case hex (summary.json's `vehicle_file.sha256`).
pub fn sha256_hex(text: &str) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Record {
    /// The record of an assessment of `text` (from `file`) with `settings`, run now (by the
    /// system clock, which the web build has not: it gives the browser's date to [`Record::dated`]).
    pub fn new(file: &str, text: &str, settings: AssessSettings) -> Self {
        let now = chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true);
        Self::dated(file, text, settings, now)
    }

    /// The record of an assessment of `text` (from `file`) with `settings`, run at `date`
    /// (RFC 3339, UTC).
    pub fn dated(file: &str, text: &str, settings: AssessSettings, date: String) -> Self {
        Record {
            file: file.to_string(),
            text: text.to_string(),
            sha256: sha256_hex(text),
            settings,
            date,
        }
    }

    /// The settings as summary.json records them (what `--replay` reads back).
    pub fn settings_json(&self) -> Value {
        let s = &self.settings;
        let mut v = json!({
            "rules": s.rules.set.name(),
            "level": s.rules.level,
            "mu": s.mu,
            "direction": s.direction.name(),
        });
        // The wheel model only when not the default: a default run's summary is unchanged.
        if s.wheels == roadtrain::vehicle::spec::WheelModel::QuasiStatic {
            v["wheels"] = json!("quasi-static");
        }
        v
    }
}
