//! `roadtrain compare`: the assessment of several vehicles side by side — a terminal table,
//! `compare.csv`, and `compare.html` with the swept paths overlaid and a bar chart of each
//! measure against its limit.

use std::fmt::Write as _;

use anyhow::{Context, Result};
use rayon::prelude::*;
use roadtrain::measure::assessment::{AssessSettings, Assessment, MeasureValue, Outcome};
use roadtrain::measure::marks::{Figure, Mark};
use roadtrain::measure::SweptPath;
use roadtrain::stability::{least_damped, linearise, OperatingPoint};
use roadtrain::vehicle::Combination;

use crate::assess;
use crate::output::Sink;
use crate::report;
use crate::report::STYLE;
use crate::svg::{self, esc, Plan, Swatch, COLOURS};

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
    vehicles
        .par_iter()
        .map(|(label, c)| {
            let (done, searches) = rayon::join(
                || assess::run_manoeuvres(c, settings, &|| {}),
                || assess::searches(c, settings),
            );
            let done = done.with_context(|| format!("assessing `{label}`"))?;
            // Every measure assess gives, the four longitudinal ones included.
            let assessment = Assessment::judged_with(c, &done, Some(&searches), settings);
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

/// A measure's limit as text, to three decimals.
fn limit_text(l: f64) -> String {
    format!("{}", (l * 1000.0).round() / 1000.0)
}

/// Why a cell has no plain value, for the CSV: the bound with its reason, the error.
fn csv_note(m: &MeasureValue) -> String {
    match &m.outcome {
        Outcome::AtLeast { .. } => {
            format!("{} ({})", m.value_text(3), m.note().unwrap_or_default())
        }
        _ => m.note().unwrap_or_default(),
    }
}

/// `compare.csv`: one row per measure; per vehicle its value (in the row's unit), verdict,
/// its own limit and PBS level (each vehicle is judged against its own: RA's limit follows
/// its SRT, a level-graded measure's the level met), and a note where there is no plain
/// value (a bound, did not complete, not measured, a data error).
pub fn csv(entries: &[Entry]) -> String {
    let mut s = String::from("measure_id,measure,unit");
    for e in entries {
        let _ = write!(
            s,
            ",{0},{0}_verdict,{0}_limit,{0}_level,{0}_note",
            csv_text(&e.label)
        );
    }
    s.push('\n');
    for id in measure_ids(entries) {
        let first = entries.iter().find_map(|e| find(e, id)).expect("a measure");
        let _ = write!(s, "{id},{},{}", csv_text(first.name), csv_text(first.unit));
        for e in entries {
            match find(e, id) {
                Some(m) => {
                    let v = m.verdict();
                    let _ = write!(
                        s,
                        ",{},{},{},{},{}",
                        m.value().map_or(String::new(), |v| v.to_string()),
                        verdict(m),
                        v.limit.map_or(String::new(), |l| l.to_string()),
                        v.level.map_or(String::new(), |l| l.to_string()),
                        csv_text(&csv_note(m))
                    );
                }
                None => s.push_str(",,,,,not assessed for this vehicle"),
            }
        }
        s.push('\n');
    }
    let _ = write!(s, "least_damping_88,least damping at 88 km/h (linear),-");
    for e in entries {
        let _ = write!(
            s,
            ",{},,,,{}",
            e.damping_88.map_or(String::new(), |z| z.to_string()),
            if e.damping_88.is_none() {
                "no oscillatory mode"
            } else {
                ""
            }
        );
    }
    s.push('\n');
    s
}

/// The swept paths of one manoeuvre, one colour per vehicle: outer and inner tyre envelopes,
/// each vehicle's run moved so that the manoeuvre's anchor (the turn's entry, the ring's
/// centre) is at the origin: one frame for all, with the rule's guide path and circles.
fn overlay(entries: &[Entry], manoeuvre: &str) -> Option<String> {
    let mut p = Plan::default();
    let mut required = None;
    for (k, e) in entries.iter().enumerate() {
        let a = &e.assessment;
        let (Some((_, s)), Some(f)) = (
            a.swept.iter().find(|(n, _)| *n == manoeuvre),
            a.figures.iter().find(|f| f.manoeuvre == manoeuvre),
        ) else {
            // Said in the key, so a missing envelope is never silent.
            let why = a
                .measures
                .iter()
                .find(|m| m.manoeuvre == manoeuvre && m.note().is_some())
                .and_then(|m| m.note())
                .unwrap_or_else(|| "not run".into());
            p.key.push((
                "#ccc".into(),
                format!("{}: no envelope, {why}", e.label),
                Swatch::Line,
            ));
            continue;
        };
        let s: &SweptPath = s;
        let shift = [-f.anchor[0], -f.anchor[1]];
        let colour = COLOURS[k % COLOURS.len()].to_string();
        for edge in [&s.outer, &s.inner] {
            p.lines.push((
                edge.iter()
                    .map(|q| (q[0] + shift[0], q[1] + shift[1]))
                    .collect(),
                colour.clone(),
                1.5,
                false,
            ));
        }
        p.key.push((colour, e.label.clone(), Swatch::Line));
        required.get_or_insert((f, shift));
    }
    let (f, shift) = required?;
    // What the rule requires, the same for every vehicle: not the measured dimensions.
    let rule = Figure {
        marks: f
            .marks
            .iter()
            .filter(|m| !matches!(m, Mark::Dimension { .. }))
            .cloned()
            .collect(),
        ..f.clone()
    };
    report::add_marks(&mut p, &rule, shift);
    let title = format!("{manoeuvre}: tyre envelopes of every vehicle, in one frame");
    let id = format!("overlay-{manoeuvre}");
    let mut s = p.svg(&title, 900.0, &id);
    if let Some(w) = f.focus {
        let w = [
            w[0] + shift[0],
            w[1] + shift[0],
            w[2] + shift[1],
            w[3] + shift[1],
        ];
        s.push_str(&p.svg_window(
            &format!("{manoeuvre}: enlarged"),
            600.0,
            &format!("{id}-inset"),
            w,
        ));
    }
    Some(s)
}

/// The comparison's own style: the page as wide as the window, the measure column kept in
/// view while the vehicles scroll, vehicle columns narrow enough that twelve fit 1400 px.
const COMPARE_STYLE: &str = "body{max-width:none;margin:1em}.scroll{overflow-x:auto;max-width:100%}#compare-table{font-size:12px}#compare-table th,#compare-table td{padding:.25em .35em}#compare-table .m{position:sticky;left:0;background:#fff;z-index:1;min-width:12em;max-width:16em;box-shadow:1px 0 0 #ccc}#compare-table th.veh{max-width:7em;min-width:4.5em;font-weight:600;vertical-align:bottom}#compare-table td.v small{display:block;color:#555}td.v.pass{background:#d9f2d9}td.v.fail{background:#f8d0d0}td.v.info{background:#eee}td.v.dnc{background:#f3e0b5}";

/// `compare.html`.
pub fn html(entries: &[Entry]) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>roadtrain comparison</title><style>{STYLE}{COMPARE_STYLE}</style></head><body><h1>Comparison of {} vehicles</h1><ul>",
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
    s.push_str("</ul><h2 id=\"measures\">Measures</h2><p>Each vehicle is judged against its own limits: the limit column gives the one limit all share, or says <em>per vehicle</em> when they differ (RA follows each vehicle's SRT; a level-graded measure is judged by the level it meets), and then each cell gives its own.</p><div class=\"scroll\"><table id=\"compare-table\"><thead><tr><th class=\"m\">measure</th><th>unit</th><th>limit</th>");
    for (k, e) in entries.iter().enumerate() {
        let _ = write!(
            s,
            "<th class=\"veh\"><span style=\"color:{}\">■</span> {}</th>",
            COLOURS[k % COLOURS.len()],
            esc(&e.label).replace('-', "-<wbr>")
        );
    }
    s.push_str("</tr></thead><tbody>");
    let ids = measure_ids(entries);
    for id in &ids {
        let first = entries.iter().find_map(|e| find(e, id)).expect("a measure");
        let limits: Vec<Option<f64>> = entries
            .iter()
            .map(|e| find(e, id).and_then(|m| m.verdict().limit))
            .collect();
        let shared = limits
            .iter()
            .flatten()
            .all(|l| Some(*l) == limits.iter().flatten().next().copied());
        let limit = match limits.iter().flatten().next() {
            None => "–".to_string(),
            Some(&l) if shared => limit_text(l),
            Some(_) => "per vehicle".to_string(),
        };
        let _ = write!(
            s,
            "<tr><td class=\"m\" title=\"{}\">{}</td><td>{}</td><td class=\"num\">{limit}</td>",
            esc(&first.how),
            esc(first.name),
            esc(first.unit)
        );
        for e in entries {
            match find(e, id) {
                Some(m) => {
                    let v = m.verdict();
                    let (class, word) = match (&m.outcome, v.pass) {
                        (Outcome::DidNotComplete(_), _) => ("dnc", "did not complete"),
                        (Outcome::NotMeasured { .. }, _) => ("info", "not measured"),
                        (Outcome::Implausible { .. }, _) => ("dnc", "data or model error"),
                        (_, Some(true)) => ("pass", "pass"),
                        (_, Some(false)) => ("fail", "FAIL"),
                        (_, None) => ("info", ""),
                    };
                    let title = m.note().unwrap_or_else(|| word.to_string());
                    let value = match &m.outcome {
                        Outcome::DidNotComplete(_) | Outcome::NotMeasured { .. } => String::new(),
                        _ => value3(m),
                    };
                    let level = v.level.map_or(String::new(), |l| format!(" L{l}"));
                    let own = match v.limit {
                        Some(l) if !shared => format!("<small>limit {}</small>", limit_text(l)),
                        _ => String::new(),
                    };
                    let _ = write!(
                        s,
                        "<td class=\"num v {class}\" title=\"{}\">{value} <b>{word}</b>{level}{own}</td>",
                        esc(&title)
                    );
                }
                None => s.push_str("<td>–</td>"),
            }
        }
        s.push_str("</tr>");
    }
    s.push_str("<tr><td class=\"m\">least damping at 88 km/h (linear)</td><td>-</td><td class=\"num\">–</td>");
    for e in entries {
        let _ = write!(
            s,
            "<td class=\"num\">{}</td>",
            e.damping_88.map_or("–".to_string(), |z| format!("{z:.3}"))
        );
    }
    s.push_str("</tr></tbody></table></div>");
    s.push_str("<h2 id=\"swept\">Swept paths</h2>");
    for m in ["pbs-low-speed-turn", "eu-turning-circle"] {
        if let Some(svg) = overlay(entries, m) {
            s.push_str(&svg);
        }
    }
    s.push_str("<h2 id=\"bars\">Each measure against its limit</h2>");
    for id in &ids {
        let first = entries.iter().find_map(|e| find(e, id)).expect("a measure");
        let items: Vec<svg::Bar> = entries
            .iter()
            .enumerate()
            .filter_map(|(k, e)| {
                let m = find(e, id)?;
                let v = m.verdict();
                Some(svg::Bar {
                    label: e.label.clone(),
                    value: m.value()?,
                    colour: COLOURS[k % COLOURS.len()],
                    pass: v.pass,
                    limit: v.limit,
                    note: v.level.map_or(String::new(), |l| format!("L{l}")),
                })
            })
            .collect();
        s.push_str(&svg::bars(
            &format!("{} [{}]", first.name, first.unit),
            &items,
        ));
    }
    s.push_str("</body></html>\n");
    s
}

/// Writes `compare.csv` and `compare.html` into `out`.
pub fn write(entries: &[Entry], out: &dyn Sink) -> Result<()> {
    out.text("compare.csv", &csv(entries))?;
    out.text("compare.html", &html(entries))?;
    Ok(())
}
