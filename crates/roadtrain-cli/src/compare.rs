//! `roadtrain compare`: the assessment of several vehicles side by side — a terminal table,
//! `compare.csv`, and `compare.html` with the swept paths overlaid and a bar chart of each
//! measure against its limit.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use rayon::prelude::*;
use roadtrain::measure::assessment::{AssessSettings, Assessment, MeasureValue, Outcome};
use roadtrain::measure::SweptPath;
use roadtrain::stability::{least_damped, linearise, OperatingPoint};
use roadtrain::vehicle::Combination;

use crate::assess;
use crate::output;
use crate::report::STYLE;
use crate::svg::{self, esc, Plan, COLOURS};

/// One vehicle's results.
pub struct Entry {
    /// The vehicle as given on the command line.
    pub label: String,
    /// The combination.
    pub combination: Combination,
    /// Its assessment.
    pub assessment: Assessment,
    /// Least damping of straight running at 88 km/h (linear), if it oscillates.
    pub damping_88: Option<f64>,
}

/// Assesses every vehicle (in parallel), each judged by `settings` against its own limits.
pub fn run(vehicles: &[(String, Combination)], settings: &AssessSettings) -> Result<Vec<Entry>> {
    let bar = ProgressBar::hidden();
    vehicles
        .par_iter()
        .map(|(label, c)| {
            let done = assess::run_manoeuvres(c, settings, &bar)
                .with_context(|| format!("assessing `{label}`"))?;
            let assessment = Assessment::judged(c, &done, settings);
            let damping_88 = linearise(c, OperatingPoint::straight(88.0 / 3.6))
                .and_then(|l| l.modes())
                .ok()
                .and_then(|m| least_damped(&m).map(|m| m.mode.damping));
            Ok(Entry {
                label: label.clone(),
                combination: c.clone(),
                assessment,
                damping_88,
            })
        })
        .collect()
}

/// Measure IDs in report order over all entries (the first entry's order, then any others).
fn measure_ids(entries: &[Entry]) -> Vec<&'static str> {
    let mut ids: Vec<&'static str> = Vec::new();
    for e in entries {
        for m in &e.assessment.measures {
            if !ids.contains(&m.id) {
                ids.push(m.id);
            }
        }
    }
    ids
}

fn find<'a>(e: &'a Entry, id: &str) -> Option<&'a MeasureValue> {
    e.assessment.measures.iter().find(|m| m.id == id)
}

fn verdict(m: &MeasureValue) -> &'static str {
    m.verdict_word()
}

/// The value to three decimals, or "–" without one.
fn value3(m: &MeasureValue) -> String {
    m.value_text(3)
}

/// The side-by-side table for the terminal.
pub fn table(entries: &[Entry]) -> String {
    let width = entries
        .iter()
        .map(|e| e.label.chars().count())
        .max()
        .unwrap_or(8)
        .clamp(12, 30);
    let mut s = format!("{:<40} {:<11}", "measure", "unit");
    for e in entries {
        let _ = write!(s, " {:>width$}", e.label);
    }
    s.push('\n');
    for id in measure_ids(entries) {
        let first = entries
            .iter()
            .find_map(|e| find(e, id))
            .expect("a measure of some entry");
        let _ = write!(s, "{:<40} {:<11}", first.name, first.unit);
        for e in entries {
            let cell = find(e, id).map_or("–".to_string(), |m| {
                format!("{} {}", value3(m), verdict(m))
                    .trim_end()
                    .to_string()
            });
            let _ = write!(s, " {cell:>width$}");
        }
        s.push('\n');
    }
    let _ = write!(s, "{:<40} {:<11}", "least damping at 88 km/h (linear)", "-");
    for e in entries {
        let cell = e.damping_88.map_or("–".to_string(), |z| format!("{z:.3}"));
        let _ = write!(s, " {cell:>width$}");
    }
    s.push('\n');
    s
}

fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `compare.csv`: one row per measure; per vehicle its value (in the row's unit) and verdict.
pub fn csv(entries: &[Entry]) -> String {
    let mut s = String::from("measure_id,measure,unit,limit");
    for e in entries {
        let _ = write!(s, ",{0},{0}_verdict", csv_text(&e.label));
    }
    s.push('\n');
    for id in measure_ids(entries) {
        let first = entries.iter().find_map(|e| find(e, id)).expect("a measure");
        let limit = entries
            .iter()
            .find_map(|e| find(e, id).and_then(|m| m.verdict().limit))
            .map_or(String::new(), |l| l.to_string());
        let _ = write!(
            s,
            "{id},{},{},{limit}",
            csv_text(first.name),
            csv_text(first.unit)
        );
        for e in entries {
            match find(e, id) {
                Some(m) => {
                    let value = m.value().map_or(String::new(), |v| v.to_string());
                    let _ = write!(s, ",{value},{}", verdict(m));
                }
                None => s.push_str(",,"),
            }
        }
        s.push('\n');
    }
    let _ = write!(s, "least_damping_88,least damping at 88 km/h (linear),-,");
    for e in entries {
        let _ = write!(
            s,
            ",{},",
            e.damping_88.map_or(String::new(), |z| z.to_string())
        );
    }
    s.push('\n');
    s
}

/// The swept paths of one manoeuvre, one colour per vehicle: outer and inner tyre envelopes.
fn overlay(entries: &[Entry], manoeuvre: &str) -> Option<String> {
    let mut p = Plan {
        lines: Vec::new(),
        polygons: Vec::new(),
        labels: Vec::new(),
    };
    for (k, e) in entries.iter().enumerate() {
        let Some((_, s)) = e.assessment.swept.iter().find(|(n, _)| *n == manoeuvre) else {
            continue;
        };
        let s: &SweptPath = s;
        let colour = COLOURS[k % COLOURS.len()].to_string();
        for edge in [&s.outer, &s.inner] {
            p.lines.push((
                edge.iter().map(|q| (q[0], q[1])).collect(),
                colour.clone(),
                1.5,
                false,
            ));
        }
    }
    (!p.lines.is_empty()).then(|| {
        p.svg(
            &format!("{manoeuvre}: tyre envelopes of every vehicle"),
            900.0,
            &format!("overlay-{manoeuvre}"),
        )
    })
}

/// `compare.html`.
pub fn html(entries: &[Entry]) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>roadtrain comparison</title><style>{STYLE}</style></head><body><h1>Comparison of {} vehicles</h1><ul>",
        entries.len()
    );
    for (k, e) in entries.iter().enumerate() {
        let _ = write!(
            s,
            "<li><span style=\"color:{}\">■</span> <code>{}</code> — {}</li>",
            COLOURS[k % COLOURS.len()],
            esc(&e.label),
            esc(&e.combination.description)
        );
    }
    s.push_str("</ul><h2 id=\"measures\">Measures</h2><div style=\"overflow-x:auto\"><table id=\"compare-table\"><thead><tr><th>measure</th><th>unit</th><th>limit</th>");
    for e in entries {
        let _ = write!(s, "<th>{}</th>", esc(&e.label));
    }
    s.push_str("</tr></thead><tbody>");
    let ids = measure_ids(entries);
    for id in &ids {
        let first = entries.iter().find_map(|e| find(e, id)).expect("a measure");
        let limit = entries
            .iter()
            .find_map(|e| find(e, id).and_then(|m| m.verdict().limit))
            .map_or("–".into(), |l| {
                format!("{}", (l * 1000.0).round() / 1000.0)
            });
        let _ = write!(
            s,
            "<tr><td title=\"{}\">{}</td><td>{}</td><td class=\"num\">{limit}</td>",
            esc(&first.how),
            esc(first.name),
            esc(first.unit)
        );
        for e in entries {
            match find(e, id) {
                Some(m) => {
                    let (class, title) = match (&m.outcome, m.verdict().pass) {
                        (Outcome::DidNotComplete(e), _) => ("dnc", e.to_string()),
                        (Outcome::NotMeasured { why }, _) => {
                            ("info", format!("not measured: {why}"))
                        }
                        (_, Some(true)) => ("pass", "pass".into()),
                        (_, Some(false)) => ("fail", "fail".into()),
                        (_, None) => ("info", String::new()),
                    };
                    let cell = match &m.outcome {
                        Outcome::DidNotComplete(_) => "did not complete".to_string(),
                        _ => value3(m),
                    };
                    let _ = write!(
                        s,
                        "<td class=\"num v {class}\" title=\"{}\">{cell}</td>",
                        esc(&title)
                    );
                }
                None => s.push_str("<td>–</td>"),
            }
        }
        s.push_str("</tr>");
    }
    s.push_str("<tr><td>least damping at 88 km/h (linear)</td><td>-</td><td class=\"num\">–</td>");
    for e in entries {
        let _ = write!(
            s,
            "<td class=\"num\">{}</td>",
            e.damping_88.map_or("–".to_string(), |z| format!("{z:.3}"))
        );
    }
    s.push_str("</tr></tbody></table></div><style>td.v.pass{background:#d9f2d9}td.v.fail{background:#f8d0d0}td.v.info{background:#eee}td.v.dnc{background:#f3e0b5}</style>");
    s.push_str("<h2 id=\"swept\">Swept paths</h2>");
    for m in ["pbs-low-speed-turn", "eu-turning-circle"] {
        if let Some(svg) = overlay(entries, m) {
            s.push_str(&svg);
        }
    }
    s.push_str("<h2 id=\"bars\">Each measure against its limit</h2>");
    for id in &ids {
        let first = entries.iter().find_map(|e| find(e, id)).expect("a measure");
        let items: Vec<(String, f64, &str, Option<bool>)> = entries
            .iter()
            .enumerate()
            .filter_map(|(k, e)| {
                let m = find(e, id)?;
                Some((
                    e.label.clone(),
                    m.value()?,
                    COLOURS[k % COLOURS.len()],
                    m.verdict().pass,
                ))
            })
            .collect();
        let limit = entries
            .iter()
            .find_map(|e| find(e, id).and_then(|m| m.verdict().limit));
        s.push_str(&svg::bars(
            &format!("{} [{}]", first.name, first.unit),
            &items,
            limit,
        ));
    }
    s.push_str("</body></html>\n");
    s
}

/// Writes `compare.csv` and `compare.html` into `dir`.
pub fn write(entries: &[Entry], dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create `{}`", dir.display()))?;
    output::write_text(&dir.join("compare.csv"), &csv(entries))?;
    output::write_text(&dir.join("compare.html"), &html(entries))?;
    Ok(())
}
