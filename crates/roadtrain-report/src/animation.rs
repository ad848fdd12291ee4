//! A run as a self-contained animated SVG: the bodies' outlines move over the plan by SMIL
//! `<animate>` of their corner points (no script, so it plays where an SVG is shown as an
//! image, e.g. in a README), over the path the driver's reference point took.

use std::fmt::Write as _;

use roadtrain::trajectory::Trajectory;
use roadtrain::vehicle::Combination;

use crate::svg::esc;

/// Most frames of the animation (the run is sampled evenly).
const FRAMES: usize = 160;

/// The SVG, `width` px wide, playing the run in real time (at least 4 s), looped.
pub fn animated_plan(c: &Combination, t: &Trajectory, title: &str, width: f64) -> String {
    let n = t.len();
    if n == 0 {
        return String::new();
    }
    let stride = n.div_ceil(FRAMES).max(1);
    let frames: Vec<usize> = (0..n).step_by(stride).chain([n - 1]).collect();
    // Corners of every unit at every frame, world metres.
    let units: Vec<Vec<[(f64, f64); 4]>> = (0..c.n_units())
        .map(|i| {
            let (x, y, h) = (
                t.get(&format!("unit{i}_x_m")),
                t.get(&format!("unit{i}_y_m")),
                t.get(&format!("unit{i}_heading_rad")),
            );
            let b = &c.units[i].body;
            frames
                .iter()
                .map(|&k| {
                    let (s, co) = libm::sincos(h[k]);
                    let at = |px: f64, py: f64| (x[k] + co * px - s * py, y[k] + s * px + co * py);
                    [
                        at(b.front, b.half_width),
                        at(b.front, -b.half_width),
                        at(b.rear, -b.half_width),
                        at(b.rear, b.half_width),
                    ]
                })
                .collect()
        })
        .collect();
    let trace: Vec<(f64, f64)> = match (t.column("driver_ref_x_m"), t.column("driver_ref_y_m")) {
        (Some(x), Some(y)) => (0..n).step_by(stride).map(|k| (x[k], y[k])).collect(),
        _ => Vec::new(),
    };
    let all = units
        .iter()
        .flatten()
        .flat_map(|c| c.iter().copied())
        .chain(trace.iter().copied());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let m = 2.0;
    let (x0, x1, y0, y1) = (x0 - m, x1 + m, y0 - m, y1 + m);
    let scale = width / (x1 - x0);
    let height = ((y1 - y0) * scale).ceil() + 30.0;
    let px = |(x, y): (f64, f64)| ((x - x0) * scale, 24.0 + (y1 - y) * scale);
    let duration = t.stop_time.max(t.get("t_s")[n - 1]).max(4.0);
    let mut s = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="12"><title>{}</title><rect width="100%" height="100%" fill="#fff"/><text x="6" y="16">{}</text>"##,
        esc(title),
        esc(title)
    );
    // Scale bar: 5 m.
    let (bx, by) = (8.0, height - 8.0);
    let _ = write!(
        s,
        r##"<line x1="{bx:.1}" y1="{by:.1}" x2="{:.1}" y2="{by:.1}" stroke="#000" stroke-width="2"/><text x="{:.1}" y="{:.1}">5 m</text>"##,
        bx + 5.0 * scale,
        bx + 5.0 * scale + 4.0,
        by + 4.0
    );
    if !trace.is_empty() {
        let pts: Vec<String> = trace
            .iter()
            .map(|&p| {
                let (a, b) = px(p);
                format!("{a:.1},{b:.1}")
            })
            .collect();
        let _ = write!(
            s,
            r##"<polyline points="{}" fill="none" stroke="#d62728" stroke-width="1.5" stroke-dasharray="4 3"/>"##,
            pts.join(" ")
        );
    }
    let colours = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#17becf", "#7f7f7f", "#bcbd22",
    ];
    for (i, unit) in units.iter().enumerate() {
        let values: Vec<String> = unit
            .iter()
            .map(|corners| {
                corners
                    .iter()
                    .map(|&p| {
                        let (a, b) = px(p);
                        format!("{a:.1},{b:.1}")
                    })
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect();
        let colour = colours[i % colours.len()];
        let _ = write!(
            s,
            r#"<polygon points="{}" fill="{colour}" fill-opacity="0.35" stroke="{colour}" stroke-width="1.5"><animate attributeName="points" dur="{duration:.2}s" repeatCount="indefinite" values="{}"/></polygon>"#,
            values[0],
            values.join(";")
        );
    }
    s.push_str("</svg>");
    s
}
