//! Small SVG plots written by hand: line charts with axes, ticks and a legend, and plan views
//! with equal scales. Text is plain SVG text, so no font is needed to write them.

use std::fmt::Write;

/// Colours of successive series.
pub const COLOURS: [&str; 12] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
    "#bcbd22", "#7f7f7f", "#393b79", "#e7ba52",
];

/// Text styles of the charts, inside each SVG so that a chart written as its own file looks
/// as it does in a report.
const STYLE: &str = "<style>.title{font:600 13px sans-serif}.tick{font:10px sans-serif;fill:#444}.label{font:11px sans-serif}.legend{font:10px sans-serif}</style>";

/// The opening of a chart `w` × `h` px with its accessible title and the text styles.
fn open_chart(w: f64, h: f64, title: &str) -> String {
    format!(
        r#"<svg class="chart" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w:.0} {h:.0}" role="img"><title>{}</title>{STYLE}"#,
        esc(title)
    )
}

/// Width of a column of labels at 10 px (≈ 5.5 px a letter), with room for a gap.
fn label_margin<'a>(labels: impl Iterator<Item = &'a str>) -> f64 {
    16.0 + 5.5 * labels.map(|l| l.chars().count()).max().unwrap_or(0) as f64
}

/// A series: name and points.
pub struct Series<'a> {
    /// Legend entry.
    pub name: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub colour: &'a str,
}

/// Ticks at 1, 2 or 5 × 10^k covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi < lo {
        return Vec::new();
    }
    // A span that is zero or below the numbers' own resolution gets a span of its own, so
    // that the step is resolvable at this magnitude.
    let span = (hi - lo).max(1e-9 * lo.abs().max(hi.abs()).max(1.0));
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 7.0)
        .unwrap_or(10.0 * mag);
    // Whole multiples of the step, counted (never accumulated), at most a dozen.
    let first = (lo / step).ceil();
    let last = ((hi + 1e-9 * span) / step).floor();
    let n = (last - first).clamp(-1.0, 11.0) as i64;
    (0..=n)
        .map(|k| {
            let t = (first + k as f64) * step;
            if t.abs() < 1e-12 * span {
                0.0
            } else {
                t
            }
        })
        .collect()
}

fn fmt_tick(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// Escapes text for XML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A line chart.
pub fn line_chart(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> String {
    chart(title, x_label, y_label, series, &[])
}

/// A chart of `lines` (polylines) and `markers` (one dot per point), sharing the axes and
/// the legend.
pub fn chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Series],
    markers: &[Series],
) -> String {
    let (w, h) = (640.0, 300.0);
    let (l, r, t, b) = (64.0, 16.0, 28.0, 44.0);
    let pts = lines
        .iter()
        .chain(markers.iter())
        .flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if y1 - y0 < 1e-12 {
        y0 -= 1.0;
        y1 += 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let sx = |x: f64| l + (x - x0) / (x1 - x0).max(1e-12) * (w - l - r);
    let sy = |y: f64| h - b - (y - y0) / (y1 - y0) * (h - t - b);
    let mut s = open_chart(w, h, title);
    let _ = write!(
        s,
        r#"<text x="{}" y="18" class="title">{}</text>"#,
        l,
        esc(title)
    );
    for tx in ticks(x0, x1) {
        let px = sx(tx);
        let _ = write!(
            s,
            r##"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}" stroke="#eee"/><text x="{px:.1}" y="{:.1}" class="tick" text-anchor="middle">{}</text>"##,
            t,
            h - b,
            h - b + 14.0,
            fmt_tick(tx)
        );
    }
    for ty in ticks(y0, y1) {
        let py = sy(ty);
        let _ = write!(
            s,
            r##"<line x1="{l}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" class="tick" text-anchor="end">{}</text>"##,
            w - r,
            l - 4.0,
            py + 4.0,
            fmt_tick(ty)
        );
    }
    let _ = write!(
        s,
        r##"<rect x="{l}" y="{t}" width="{:.1}" height="{:.1}" fill="none" stroke="#999"/>"##,
        w - l - r,
        h - t - b
    );
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="{:.1}" class="label" text-anchor="middle">{}</text>"#,
        (l + w - r) / 2.0,
        h - 8.0,
        esc(x_label)
    );
    let _ = write!(
        s,
        r#"<text transform="translate(14 {:.1}) rotate(-90)" class="label" text-anchor="middle">{}</text>"#,
        (t + h - b) / 2.0,
        esc(y_label)
    );
    // The legend in the top right corner, as wide as its longest entry (≈ 5.5 px a letter).
    let longest = lines
        .iter()
        .chain(markers.iter())
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0);
    let legend_x = w - r - 26.0 - 5.5 * longest as f64;
    for (k, ser) in lines.iter().chain(markers.iter()).enumerate() {
        let is_marker = k >= lines.len();
        let ly = t + 14.0 + 14.0 * k as f64;
        let _ = write!(
            s,
            r#"<line x1="{:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{}" stroke-width="{}"/><text x="{:.1}" y="{:.1}" class="legend">{}</text>"#,
            legend_x,
            legend_x + 18.0,
            ser.colour,
            if is_marker { 5 } else { 2 },
            legend_x + 22.0,
            ly + 4.0,
            esc(&ser.name)
        );
        if is_marker {
            for &(x, y) in ser
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
            {
                let _ = write!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="2.5" fill="{}"/>"#,
                    sx(x),
                    sy(y),
                    ser.colour
                );
            }
            continue;
        }
        let mut d = String::new();
        // Decimate to ~800 points.
        let stride = (ser.points.len() / 800).max(1);
        for (j, &(x, y)) in ser.points.iter().step_by(stride).enumerate() {
            let _ = write!(
                d,
                "{}{:.1},{:.1}",
                if j == 0 { "M" } else { "L" },
                sx(x),
                sy(y)
            );
        }
        let _ = write!(
            s,
            r#"<path d="{d}" fill="none" stroke="{}" stroke-width="1.5"/>"#,
            ser.colour
        );
    }
    s.push_str("</svg>");
    s
}

/// An open polyline of a plan: points, colour, stroke width, dashed.
pub type Line = (Vec<(f64, f64)>, String, f64, bool);

/// A closed polygon of a plan: points, stroke colour, fill.
pub type Polygon = (Vec<(f64, f64)>, String, String);

/// A plan view: equal scales, Y up.
pub struct Plan {
    /// Open polylines.
    pub lines: Vec<Line>,
    /// Closed polygons.
    pub polygons: Vec<Polygon>,
    /// Labels: position, text.
    pub labels: Vec<((f64, f64), String)>,
}

impl Plan {
    /// The SVG, `width` pixels wide, with a metre scale bar; the id lets scripts find it.
    /// Scales are equal unless the drawing would be flatter than 160 px (a lane change): then
    /// the lateral scale is exaggerated and the drawing says by how much.
    pub fn svg(&self, title: &str, width: f64, id: &str) -> String {
        let all = self
            .lines
            .iter()
            .flat_map(|l| l.0.iter())
            .chain(self.polygons.iter().flat_map(|p| p.0.iter()));
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in all {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        let m = 2.0;
        let (x0, x1, y0, y1) = (x0 - m, x1 + m, y0 - m, y1 + m);
        let mut scale = width / (x1 - x0);
        let natural = (y1 - y0) * scale;
        if natural > 900.0 {
            scale *= 900.0 / natural;
        }
        let exaggeration = if natural < 160.0 {
            (160.0 / natural).floor().max(1.0)
        } else {
            1.0
        };
        let yscale = scale * exaggeration;
        let height = (y1 - y0) * yscale;
        let tx = |x: f64| (x - x0) * scale;
        let ty = |y: f64| height - (y - y0) * yscale;
        let mut s = String::new();
        let _ = write!(
            s,
            r#"<svg class="plan" id="{id}" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width:.0} {height:.0}" data-x0="{x0}" data-y0="{y0}" data-scale="{scale}" data-yscale="{yscale}" data-height="{height}" role="img"><title>{}</title>"#,
            esc(title)
        );
        if exaggeration > 1.0 {
            let _ = write!(
                s,
                r#"<text x="{:.0}" y="14" class="tick" text-anchor="end">lateral scale ×{exaggeration:.0}</text>"#,
                width - 6.0
            );
        }
        for (pts, fill_stroke, fill) in &self.polygons {
            let d: Vec<String> = pts
                .iter()
                .map(|&(x, y)| format!("{:.2},{:.2}", tx(x), ty(y)))
                .collect();
            let _ = write!(
                s,
                r#"<polygon points="{}" fill="{fill}" stroke="{fill_stroke}" stroke-width="0.8"/>"#,
                d.join(" ")
            );
        }
        for (pts, colour, w, dash) in &self.lines {
            let d: Vec<String> = pts
                .iter()
                .map(|&(x, y)| format!("{:.2},{:.2}", tx(x), ty(y)))
                .collect();
            let dash = if *dash {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            };
            let _ = write!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="{w}"{dash}/>"#,
                d.join(" ")
            );
        }
        for ((x, y), text) in &self.labels {
            let _ = write!(
                s,
                r#"<text x="{:.1}" y="{:.1}" class="tick">{}</text>"#,
                tx(*x),
                ty(*y),
                esc(text)
            );
        }
        // Scale bar: 5 m.
        let bar = 5.0 * scale;
        let _ = write!(
            s,
            r##"<line x1="10" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#333" stroke-width="2"/><text x="10" y="{:.1}" class="tick">5 m</text>"##,
            height - 10.0,
            10.0 + bar,
            height - 10.0,
            height - 14.0
        );
        s.push_str("</svg>");
        s
    }
}

/// A tornado chart: per item a bar for its low and its high change (percent), items sorted by
/// their largest change, the largest on top.
pub fn tornado(title: &str, items: &[(String, f64, f64)]) -> String {
    let mut items: Vec<&(String, f64, f64)> = items.iter().collect();
    let size = |i: &(String, f64, f64)| {
        let m = i.1.abs().max(i.2.abs());
        if m.is_finite() {
            m
        } else {
            0.0
        }
    };
    items.sort_by(|a, b| size(b).total_cmp(&size(a)));
    let l = label_margin(items.iter().map(|i| i.0.as_str()));
    let (w, row, t, b) = (l + 420.0, 22.0, 44.0, 36.0);
    let h = t + b + row * items.len() as f64;
    let span = items.iter().map(|&i| size(i)).fold(1e-9, f64::max);
    let x0 = l + 200.0;
    let sx = |v: f64| x0 + v / span * 190.0;
    let mut s = open_chart(w, h, title);
    let _ = write!(
        s,
        r#"<text x="8" y="18" class="title">{}</text>"#,
        esc(title)
    );
    let _ = write!(
        s,
        r##"<rect x="{:.1}" y="26" width="10" height="10" fill="{}"/><text x="{:.1}" y="35" class="legend">key −10 %</text><rect x="{:.1}" y="26" width="10" height="10" fill="{}"/><text x="{:.1}" y="35" class="legend">key +10 %</text>"##,
        l,
        COLOURS[0],
        l + 14.0,
        l + 90.0,
        COLOURS[1],
        l + 104.0
    );
    for (k, (name, lo, hi)) in items.iter().enumerate() {
        let y = t + row * k as f64;
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" class="tick" text-anchor="end">{}</text>"#,
            l - 6.0,
            y + 14.0,
            esc(name)
        );
        for (v, colour, dy) in [(lo, COLOURS[0], 3.0), (hi, COLOURS[1], 11.0)] {
            if !v.is_finite() {
                continue;
            }
            let (a, b2) = (sx(v.min(0.0)), sx(v.max(0.0)));
            let _ = write!(
                s,
                r#"<rect x="{a:.1}" y="{:.1}" width="{:.1}" height="7" fill="{colour}"><title>{v:.3} %</title></rect>"#,
                y + dy,
                (b2 - a).max(0.5)
            );
        }
    }
    let _ = write!(
        s,
        r##"<line x1="{x0:.1}" y1="{t:.1}" x2="{x0:.1}" y2="{:.1}" stroke="#333"/><text x="{:.1}" y="{:.1}" class="tick" text-anchor="middle">{}</text><text x="{x0:.1}" y="{:.1}" class="tick" text-anchor="middle">0</text><text x="{:.1}" y="{:.1}" class="tick" text-anchor="middle">{}</text><text x="{x0:.1}" y="{:.1}" class="label" text-anchor="middle">change of the measure [%]</text>"##,
        h - b,
        sx(-span),
        h - b + 14.0,
        fmt_tick(-span),
        h - b + 14.0,
        sx(span),
        h - b + 14.0,
        fmt_tick(span),
        h - 6.0
    );
    s.push_str("</svg>");
    s
}

/// A horizontal bar chart: one bar per item (label, value, colour, verdict), the value
/// printed at its end (✗ when it fails), and the limit as a dashed line.
pub fn bars(
    title: &str,
    items: &[(String, f64, &str, Option<bool>)],
    limit: Option<f64>,
) -> String {
    let l = label_margin(items.iter().map(|i| i.0.as_str()));
    let (w, row, t, b) = (l + 460.0, 20.0, 30.0, 30.0);
    let h = t + b + row * items.len() as f64;
    let values = items
        .iter()
        .map(|i| i.1)
        .chain(limit)
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((0.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let span = (hi - lo).max(1e-9);
    let sx = |v: f64| l + (v - lo) / span * 380.0;
    let mut s = open_chart(w, h, title);
    let _ = write!(
        s,
        r#"<text x="8" y="18" class="title">{}</text>"#,
        esc(title)
    );
    for (k, (name, v, colour, pass)) in items.iter().enumerate() {
        let y = t + row * k as f64;
        let (a, b2) = (sx(v.min(0.0)), sx(v.max(0.0)));
        let mark = if *pass == Some(false) { " ✗" } else { "" };
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" class="tick" text-anchor="end">{}</text><rect x="{a:.1}" y="{:.1}" width="{:.1}" height="12" fill="{colour}"/><text x="{:.1}" y="{:.1}" class="tick">{}{mark}</text>"#,
            l - 6.0,
            y + 11.0,
            esc(name),
            y + 2.0,
            (b2 - a).max(0.5),
            b2 + 4.0,
            y + 11.0,
            fmt_tick((v * 1000.0).round() / 1000.0)
        );
    }
    if let Some(lim) = limit.filter(|v| v.is_finite()) {
        let x = sx(lim);
        let _ = write!(
            s,
            r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#333" stroke-dasharray="4 3"/><text x="{x:.1}" y="{:.1}" class="tick" text-anchor="middle">limit {}</text>"##,
            t - 4.0,
            h - b + 4.0,
            h - b + 16.0,
            fmt_tick((lim * 1000.0).round() / 1000.0)
        );
    }
    s.push_str("</svg>");
    s
}
