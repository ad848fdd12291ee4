//! `roadtrain assess`: runs the manoeuvres the measures need in parallel, prints the measures
//! table and writes the assessment directory (summary.json, CSVs, report, swept paths), with
//! the linear stability study (`roadtrain stability` at 20–140 km/h in 10 km/h steps).

use std::path::Path;

use anyhow::{Context, Result};
use indicatif::{ParallelProgressIterator, ProgressBar, ProgressStyle};
use rayon::prelude::*;
use roadtrain::measure::assessment::{
    plan, AssessSettings, Assessment, ManoeuvreRun, MeasureValue, Outcome,
};
use roadtrain::measure::levels::LimitSource;
use roadtrain::vehicle::Combination;
use serde_json::{json, Map, Value};

use crate::{output, report, stability, svg};

/// One manoeuvre's run and result.
pub type Done = ManoeuvreRun;

/// What an assessment was run on and how, for the record in summary.json and the report: the
/// vehicle file's name, full text and hash, the settings, and when it ran.
pub struct Record<'a> {
    /// The vehicle file as named on the command line (`presets/NAME.toml` for a preset).
    pub file: &'a str,
    /// Its full text.
    pub text: &'a str,
    /// SHA-256 of the text, in hex.
    pub sha256: String,
    /// The assessment's settings.
    pub settings: AssessSettings,
    /// When it ran: RFC 3339, UTC, to the second.
    pub date: String,
}

impl<'a> Record<'a> {
    /// The record of an assessment of `text` (from `file`) with `settings`, run now.
    pub fn new(file: &'a str, text: &'a str, settings: AssessSettings) -> Self {
        use sha2::{Digest, Sha256};
        Record {
            file,
            text,
            sha256: Sha256::digest(text.as_bytes())
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect(),
            settings,
            date: chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true),
        }
    }

    /// The settings as summary.json records them (what `--replay` reads back).
    pub fn settings_json(&self) -> Value {
        let s = &self.settings;
        json!({
            "rules": s.rules.set.name(),
            "level": s.rules.level,
            "mu": s.mu,
            "direction": s.direction.name(),
        })
    }
}

/// Runs the assessment of `c` into `dir`, as `record` says.
pub fn assess(c: &Combination, dir: &Path, record: &Record) -> Result<Assessment> {
    let settings = &record.settings;
    let bar = ProgressBar::new(plan(settings).len() as u64).with_style(
        ProgressStyle::with_template(
            "{spinner} {msg:<22} [{bar:30}] {pos}/{len} manoeuvres, {elapsed}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(c.name.clone());
    // The manoeuvres and the linear stability study (20–140 km/h) run side by side.
    let speeds: Vec<f64> = (2..=14).map(|k| 10.0 * k as f64).collect();
    let (done, study) = rayon::join(
        || run_manoeuvres(c, settings, &bar),
        || stability::study(c, &speeds, 80.0, 0.0),
    );
    bar.finish_and_clear();
    let done = done?;
    // A vehicle the linearisation cannot handle still gets its assessment; the report says why
    // its stability section is missing.
    let study = study.map_err(|e| format!("{e:#}"));
    if let Err(e) = &study {
        eprintln!("warning: no stability study for {}: {e}", c.name);
    }
    let assessment = Assessment::judged(c, &done, settings);
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create `{}`", dir.display()))?;
    for d in &done {
        let stem = d.stem(settings);
        output::write_csv(&dir.join(format!("{stem}.csv")), &d.trajectory)?;
        output::write_events(&dir.join(format!("{stem}.events.csv")), &d.trajectory)?;
    }
    // The pictures show the first direction's runs (left turns unless only right ones ran).
    let first = settings.direction.signs()[0];
    let pictured: Vec<&Done> = done.iter().filter(|d| d.direction == first).collect();
    for (name, swept) in &assessment.swept {
        output::write_text(
            &dir.join(format!("swept-path-{name}.svg")),
            &report::swept_svg(
                c,
                swept,
                assessment.figures.iter().find(|f| f.manoeuvre == *name),
                pictured.iter().find(|d| d.name == *name).copied(),
            ),
        )?;
        output::write_text(
            &dir.join(format!("swept-path-{name}.geojson")),
            &report::swept_geojson(swept),
        )?;
    }
    let section = match &study {
        Ok(s) => {
            stability::write(c, s, dir)?;
            stability::html_section(c, s)?
        }
        Err(e) => format!(
            "<h2 id=\"stability\">Stability (linearised)</h2><p class=\"tbc\">The linear stability study failed: {}</p>",
            svg::esc(e)
        ),
    };
    output::write_text(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary(c, &assessment, &done, study.is_ok(), record))?,
    )?;
    output::write_text(
        &dir.join("report.html"),
        &report::html(c, &assessment, &pictured, &section, record),
    )?;
    Ok(assessment)
}

/// Runs the assessment's manoeuvres in parallel, ticking `bar`.
pub fn run_manoeuvres(
    c: &Combination,
    settings: &AssessSettings,
    bar: &ProgressBar,
) -> Result<Vec<Done>> {
    let done: Vec<Result<Done>> = plan(settings)
        .par_iter()
        .progress_with(bar.clone())
        .map(|&(name, sign)| Ok(ManoeuvreRun::with(c, name, settings, sign)?))
        .collect();
    done.into_iter().collect()
}

/// One measure as the summary's object.
fn measure_json(m: &MeasureValue) -> Value {
    let v = m.verdict();
    let (status, why, bound) = match &m.outcome {
        Outcome::Measured { .. } => ("measured", Value::Null, Value::Null),
        Outcome::AtLeast { lower, why, .. } => ("at_least", json!(why), json!(lower)),
        Outcome::DidNotComplete(e) => ("did_not_complete", json!(e.to_string()), Value::Null),
        Outcome::NotMeasured { why } => ("not_measured", json!(why), Value::Null),
        Outcome::Implausible { value, why } => ("implausible", json!(why), json!(value)),
    };
    json!({
        "status": status,
        "why": why,
        "value": m.value(),
        "bound": bound,
        "unit": m.unit,
        "limit": v.limit,
        "level": v.level,
        "pass": v.pass,
        "limit_confirmed": m.limit_source != LimitSource::ToBeConfirmed,
        "limit_source": m.limit_source.words(),
        "name": m.name,
        "manoeuvre": m.manoeuvre,
        "how": m.how,
    })
}

/// The summary document (`docs/summary.schema.json`).
pub fn summary(
    c: &Combination,
    a: &Assessment,
    done: &[Done],
    stability: bool,
    record: &Record,
) -> Value {
    let mut measures = Map::new();
    for m in &a.measures {
        measures.insert(m.id.to_string(), measure_json(m));
    }
    let mut manoeuvres = Map::new();
    for d in done {
        let t = &d.trajectory;
        let stem = d.stem(&record.settings);
        manoeuvres.insert(
            stem.clone(),
            json!({
                "csv": format!("{stem}.csv"),
                "events_csv": format!("{stem}.events.csv"),
                "direction": if d.direction > 0.0 { "left" } else { "right" },
                "duration_s": t.stop_time,
                "stop": t.stop.to_string(),
                "events": t.events.iter().map(|e| json!({"t_s": e.time, "event": e.what})).collect::<Vec<_>>(),
            }),
        );
    }
    let rules = record.settings.rules;
    json!({
        "vehicle": c.name,
        "complete": a.complete(),
        "plausible": !a.implausible(),
        "rules": {
            "name": rules.set.name(),
            "title": rules.set.title(),
            "level": rules.level,
        },
        "settings": record.settings_json(),
        "vehicle_file": {
            "file": record.file,
            "sha256": record.sha256,
            "text": record.text,
        },
        "program": {"name": "roadtrain", "version": env!("CARGO_PKG_VERSION")},
        "date": record.date,
        "description": c.description,
        "measures": measures,
        "manoeuvres": manoeuvres,
        "stability": if stability { json!("stability.json") } else { Value::Null },
    })
}

/// The measures table for the terminal.
pub fn table(a: &Assessment) -> String {
    let mut s = format!(
        "{:<44} {:>10} {:<11} {:>8} {:>5}  {}\n",
        "measure", "value", "unit", "limit", "level", "verdict"
    );
    for m in &a.measures {
        let v = m.verdict();
        let limit = v.limit.map_or("–".to_string(), |l| {
            format!("{}", (l * 1000.0).round() / 1000.0)
        });
        let level = v.level.map_or("–".to_string(), |l| format!("L{l}"));
        let value = m.value_text(3);
        let note = match &m.outcome {
            Outcome::Measured { .. }
                if v.limit.is_some() && m.limit_source != LimitSource::Primary =>
            {
                format!(" (limit: {})", m.limit_source.words())
            }
            Outcome::Measured { .. } => String::new(),
            Outcome::DidNotComplete(e) => {
                format!(" ({}: {} at t = {:.3} s)", m.manoeuvre, e.reason, e.time)
            }
            Outcome::AtLeast { why, .. } | Outcome::NotMeasured { why } => format!(" ({why})"),
            Outcome::Implausible { why, .. } => format!(" ({why})"),
        };
        s.push_str(&format!(
            "{:<44} {value:>10} {:<11} {:>8} {:>5}  {}{note}\n",
            m.name,
            m.unit,
            limit,
            level,
            m.verdict_word()
        ));
    }
    s
}
