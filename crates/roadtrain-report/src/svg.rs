//! Small SVG plots written by hand: line charts with axes, ticks and a legend, and plan views
//! with equal scales. Text is plain SVG text, so no font is needed to write them.

use std::fmt::Write;

/// Colours of successive series.
pub const COLOURS: [&str; 16] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
    "#bcbd22", "#7f7f7f", "#393b79", "#e7ba52", "#637939", "#843c39", "#7b4173", "#000000",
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
    let mag = libm::pow(10f64, libm::log10(raw).floor());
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
    chart_with_notes(title, x_label, y_label, lines, markers, &[])
}

/// A note written beside a data point: (x, y) in data units, and its text.
pub type Note = (f64, f64, String);

/// As [`chart`], with `notes` written beside their points (a root locus's speeds).
pub fn chart_with_notes(
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Series],
    markers: &[Series],
    notes: &[Note],
) -> String {
    let f = ChartFrame::of(lines, markers);
    let mut s = open_chart(f.w, f.h, title);
    chart_axes(&mut s, &f, title, x_label, y_label);
    chart_series(&mut s, &f, lines, markers);
    chart_notes(&mut s, &f, lines, markers, notes);
    s.push_str("</svg>");
    s
}

/// A line chart's frame: its margins and size \[px\] and the data ranges it shows.
struct ChartFrame {
    l: f64,
    t: f64,
    b: f64,
    r: f64,
    w: f64,
    h: f64,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl ChartFrame {
    /// The frame of `lines` and `markers`: the legend stands in a column right of the plot,
    /// as wide as its longest entry (≈ 5.5 px a letter), so it never covers a curve; the plot
    /// keeps 560 px; the y range padded by 5 %, markers kept inside the frame.
    fn of(lines: &[Series], markers: &[Series]) -> Self {
        let longest = lines
            .iter()
            .chain(markers.iter())
            .map(|s| s.name.chars().count())
            .max()
            .unwrap_or(0);
        let legend_w = 34.0 + 5.5 * longest as f64;
        let entries = lines.len() + markers.len();
        let (l, t, b) = (64.0, 28.0, 44.0);
        let r = 16.0 + legend_w;
        let (w, h) = (
            l + 560.0 + r,
            (300.0f64).max(t + b + 14.0 * entries as f64 + 8.0),
        );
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
        // Markers at the extremes of x keep their whole dot inside the frame.
        let (x0, x1) = if markers.is_empty() {
            (x0, x1)
        } else {
            let pad = 0.03 * (x1 - x0).max(1e-12);
            (x0 - pad, x1 + pad)
        };
        ChartFrame {
            l,
            t,
            b,
            r,
            w,
            h,
            x0,
            x1,
            y0,
            y1,
        }
    }

    /// The x pixel of data `x`.
    fn sx(&self, x: f64) -> f64 {
        self.l + (x - self.x0) / (self.x1 - self.x0).max(1e-12) * (self.w - self.l - self.r)
    }

    /// The y pixel of data `y`.
    fn sy(&self, y: f64) -> f64 {
        self.h - self.b - (y - self.y0) / (self.y1 - self.y0) * (self.h - self.t - self.b)
    }
}

/// The title, the grid with its ticks, the frame and the axis labels.
fn chart_axes(s: &mut String, f: &ChartFrame, title: &str, x_label: &str, y_label: &str) {
    let ChartFrame {
        l,
        t,
        b,
        r,
        w,
        h,
        x0,
        x1,
        y0,
        y1,
        ..
    } = *f;
    let (sx, sy) = (|x| f.sx(x), |y| f.sy(y));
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
}

/// The legend, and each series as a line (decimated to about 800 points) or as markers.
fn chart_series(s: &mut String, f: &ChartFrame, lines: &[Series], markers: &[Series]) {
    let (w, r, t) = (f.w, f.r, f.t);
    let (sx, sy) = (|x| f.sx(x), |y| f.sy(y));
    let legend_x = w - r + 12.0;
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
                    r#"<circle class="data" cx="{:.1}" cy="{:.1}" r="2.5" fill="{}"/>"#,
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
            r#"<path class="data" d="{d}" fill="none" stroke="{}" stroke-width="1.5"/>"#,
            ser.colour
        );
    }
}

/// Each note beside its point where its box covers no data and no other note: right of it,
/// left, above or below, a little farther out if need be; a note with no free place is left
/// out (the title names the speeds).
fn chart_notes(
    s: &mut String,
    f: &ChartFrame,
    lines: &[Series],
    markers: &[Series],
    notes: &[Note],
) {
    let (l, t, b, r, w, h) = (f.l, f.t, f.b, f.r, f.w, f.h);
    let (sx, sy) = (|x| f.sx(x), |y| f.sy(y));
    let boxes_meet =
        |a: [f64; 4], b: [f64; 4]| a[0] < b[1] && b[0] < a[1] && a[2] < b[3] && b[2] < a[3];
    let mut taken: Vec<[f64; 4]> = Vec::new();
    // (Without notes there is nothing to place: the markers' boxes are not needed.)
    for ser in markers.iter().filter(|_| !notes.is_empty()) {
        for &(x, y) in ser
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
        {
            let (px, py) = (sx(x), sy(y));
            taken.push([px - 3.0, px + 3.0, py - 3.0, py + 3.0]);
        }
    }
    let segment_hits = |b: [f64; 4]| {
        lines.iter().any(|ser| {
            ser.points.windows(2).any(|w| {
                let (a, c) = ((sx(w[0].0), sy(w[0].1)), (sx(w[1].0), sy(w[1].1)));
                // Sampled every pixel or closer along the segment.
                let n = (libm::hypot(c.0 - a.0, c.1 - a.1).ceil() as usize).clamp(1, 10_000);
                (0..=n).any(|k| {
                    let t = k as f64 / n as f64;
                    let (x, y) = (a.0 + t * (c.0 - a.0), a.1 + t * (c.1 - a.1));
                    x > b[0] && x < b[1] && y > b[2] && y < b[3]
                })
            })
        })
    };
    let (x_lo, x_hi, y_lo, y_hi) = (l, w - r, t, h - b);
    for (x, y, text) in notes.iter().filter(|n| n.0.is_finite() && n.1.is_finite()) {
        let (px, py) = (sx(*x), sy(*y));
        let width = 5.5 * text.chars().count() as f64;
        // Candidate baselines (left edge, baseline y) around the point.
        let mut spots = Vec::new();
        for d in [5.0, 12.0, 20.0] {
            spots.extend([
                (px + d, py + 3.5),
                (px - d - width, py + 3.5),
                (px - width / 2.0, py - d),
                (px - width / 2.0, py + d + 8.0),
                (px + d, py - d),
                (px - d - width, py - d),
                (px + d, py + d + 8.0),
                (px - d - width, py + d + 8.0),
            ]);
        }
        let free = spots.into_iter().find(|&(tx, ty)| {
            let bx = [tx - 1.0, tx + width + 1.0, ty - 9.0, ty + 3.5];
            bx[0] >= x_lo
                && bx[1] <= x_hi
                && bx[2] >= y_lo
                && bx[3] <= y_hi
                && !taken.iter().any(|&o| boxes_meet(bx, o))
                && !segment_hits(bx)
        });
        if let Some((tx, ty)) = free {
            taken.push([tx - 1.0, tx + width + 1.0, ty - 9.0, ty + 3.5]);
            let _ = write!(
                s,
                r#"<text x="{tx:.1}" y="{ty:.1}" class="tick">{}</text>"#,
                esc(text)
            );
        }
    }
}

/// An open polyline of a plan: points, colour, stroke width, dashed.
pub type Line = (Vec<(f64, f64)>, String, f64, bool);

/// A closed polygon of a plan: points, stroke colour, fill.
pub type Polygon = (Vec<(f64, f64)>, String, String);

/// A circle of a plan: centre, radius, colour; drawn dashed.
pub type Circle = ((f64, f64), f64, String);

/// A dimension line of a plan: from, to, colour; arrows at both ends.
pub type Dimension = ((f64, f64), (f64, f64), String);

/// A key entry under a plan: colour, text, how its swatch looks.
pub type Key = (String, String, Swatch);

/// How a key entry's swatch is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Swatch {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// A filled box.
    Area,
    /// A dimension line with arrows.
    Dimension,
}

/// Margins of a plan's drawing area \[px\]: left (y ticks), right, top (title), bottom (x ticks,
/// scale bar, x label) without the key.
const PLAN_MARGIN: (f64, f64, f64, f64) = (46.0, 12.0, 24.0, 40.0);

/// Height of one row of a plan's key \[px\].
const KEY_ROW: f64 = 15.0;

/// A plan view: equal scales, Y up, with axes in metres, a scale bar and a key under the
/// drawing. Labels inside the drawing are only the free `labels` (the vehicle drawing's);
/// what the lines, circles and dimensions are is said in the key, so nothing is written on
/// top of data.
#[derive(Default)]
pub struct Plan {
    /// Open polylines.
    pub lines: Vec<Line>,
    /// Closed polygons.
    pub polygons: Vec<Polygon>,
    /// Circles.
    pub circles: Vec<Circle>,
    /// Dimension lines.
    pub dimensions: Vec<Dimension>,
    /// Labels inside the drawing: position, text (10 px, left-aligned at the position).
    pub labels: Vec<((f64, f64), String)>,
    /// The key.
    pub key: Vec<Key>,
}

/// The rows of a key `width` px wide: entries laid out left to right, each a swatch of 22 px
/// and its text at 5.5 px a letter.
fn key_rows(key: &[Key], width: f64) -> Vec<Vec<(usize, f64)>> {
    let mut rows: Vec<Vec<(usize, f64)>> = Vec::new();
    let mut x = f64::INFINITY;
    for (k, (_, text, _)) in key.iter().enumerate() {
        let w = 26.0 + 5.5 * text.chars().count() as f64 + 14.0;
        if x + w > width {
            rows.push(Vec::new());
            x = 0.0;
        }
        rows.last_mut().expect("a row").push((k, x));
        x += w;
    }
    rows
}

impl Plan {
    /// The SVG, `width` pixels wide, of everything in the plan; the id lets scripts find it.
    /// Scales are equal unless the drawing would be flatter than 160 px (a lane change): then
    /// the lateral scale is exaggerated and the drawing says by how much.
    pub fn svg(&self, title: &str, width: f64, id: &str) -> String {
        let all = self
            .lines
            .iter()
            .flat_map(|l| l.0.iter().copied())
            .chain(self.polygons.iter().flat_map(|p| p.0.iter().copied()))
            .chain(
                self.circles
                    .iter()
                    .flat_map(|&((x, y), r, _)| [(x - r, y - r), (x + r, y + r)]),
            )
            .chain(self.dimensions.iter().flat_map(|d| [d.0, d.1]))
            // A label's baseline and, about a text's height above it, its top.
            .chain(
                self.labels
                    .iter()
                    .flat_map(|&((x, y), _)| [(x, y - 0.2), (x, y + 0.6)]),
            );
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in all.filter(|p| p.0.is_finite() && p.1.is_finite()) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        let m = 2.0;
        self.svg_window(title, width, id, [x0 - m, x1 + m, y0 - m, y1 + m])
    }

    /// The SVG of the part of the plan inside `window` (x from, x to, y from, y to) \[m\],
    /// clipped to it: the inset of a corner.
    pub fn svg_window(&self, title: &str, width: f64, id: &str, window: [f64; 4]) -> String {
        let [x0, x1, y0, y1] = window;
        let (ml, mr, mt, mb) = PLAN_MARGIN;
        let mut scale = (width - ml - mr) / (x1 - x0).max(1e-9);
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
        let (dw, dh) = ((x1 - x0) * scale, (y1 - y0) * yscale);
        let rows = key_rows(&self.key, width - ml - mr);
        let height = mt + dh + mb + KEY_ROW * rows.len() as f64;
        let tx = |x: f64| ml + (x - x0) * scale;
        let ty = |y: f64| mt + (y1 - y) * yscale;
        let mut s = String::new();
        let _ = write!(
            s,
            r#"<svg class="plan" id="{id}" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width:.0} {height:.0}" data-x0="{x0}" data-y1="{y1}" data-left="{ml}" data-top="{mt}" data-scale="{scale}" data-yscale="{yscale}" role="img"><title>{}</title>{STYLE}"#,
            esc(title)
        );
        let _ = write!(
            s,
            r##"<defs><clipPath id="{id}-clip"><rect x="{ml}" y="{mt}" width="{dw:.1}" height="{dh:.1}"/></clipPath><marker id="{id}-arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="8" markerHeight="8" markerUnits="userSpaceOnUse" orient="auto-start-reverse"><path d="M0,0L10,5L0,10z" fill="context-stroke"/></marker></defs><text x="{ml}" y="16" class="title">{}</text>"##,
            esc(title)
        );
        if exaggeration > 1.0 {
            let _ = write!(
                s,
                r#"<text x="{:.1}" y="16" class="tick" text-anchor="end">lateral scale ×{exaggeration:.0}</text>"#,
                width - mr
            );
        }
        // Axes: ticks in metres on the left and bottom edges, a light grid.
        for t in ticks(x0, x1) {
            let px = tx(t);
            let _ = write!(
                s,
                r##"<line x1="{px:.1}" y1="{mt}" x2="{px:.1}" y2="{:.1}" stroke="#eee"/><text x="{px:.1}" y="{:.1}" class="tick" text-anchor="middle">{}</text>"##,
                mt + dh,
                mt + dh + 13.0,
                fmt_tick(t)
            );
        }
        for t in ticks(y0, y1) {
            let py = ty(t);
            let _ = write!(
                s,
                r##"<line x1="{ml}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" class="tick" text-anchor="end">{}</text>"##,
                ml + dw,
                ml - 4.0,
                py + 3.5,
                fmt_tick(t)
            );
        }
        let _ = write!(
            s,
            r##"<rect x="{ml}" y="{mt}" width="{dw:.1}" height="{dh:.1}" fill="none" stroke="#999"/><g class="data" clip-path="url(#{id}-clip)">"##
        );
        self.write_data(&mut s, id, &tx, &ty, (scale, yscale));
        // Under the drawing: the scale bar on the left, the axis' name on the right.
        let bar_m = ticks(0.0, 0.25 * (x1 - x0))
            .into_iter()
            .rfind(|&v| v > 0.0)
            .unwrap_or(1.0);
        let yb = mt + dh + 28.0;
        let _ = write!(
            s,
            r##"<line x1="{ml}" y1="{yb:.1}" x2="{:.1}" y2="{yb:.1}" stroke="#333" stroke-width="3"/><text x="{:.1}" y="{:.1}" class="tick">{} m</text><text x="{:.1}" y="{:.1}" class="tick" text-anchor="end">x, y [m]</text>"##,
            ml + bar_m * scale,
            ml + bar_m * scale + 6.0,
            yb + 3.5,
            fmt_tick(bar_m),
            ml + dw,
            yb + 3.5
        );
        self.write_key(&mut s, id, &rows, ml, mt + dh + mb);
        s.push_str("</svg>");
        s
    }

    /// The drawing's data, clipped to the frame: polygons, lines, circles (ellipses under a
    /// lateral exaggeration), dimension lines, then the labels; `tx`, `ty` map metres to
    /// pixels at `scale` (x) and `yscale` (y) \[px/m\].
    fn write_data(
        &self,
        s: &mut String,
        id: &str,
        tx: &dyn Fn(f64) -> f64,
        ty: &dyn Fn(f64) -> f64,
        (scale, yscale): (f64, f64),
    ) {
        let pts = |v: &[(f64, f64)]| -> String {
            v.iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|&(x, y)| format!("{:.2},{:.2}", tx(x), ty(y)))
                .collect::<Vec<_>>()
                .join(" ")
        };
        for (v, stroke, fill) in &self.polygons {
            let _ = write!(
                s,
                r#"<polygon points="{}" fill="{fill}" stroke="{stroke}" stroke-width="0.8"/>"#,
                pts(v)
            );
        }
        for (v, colour, w, dash) in &self.lines {
            let dash = if *dash {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            };
            let _ = write!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="{w}"{dash}/>"#,
                pts(v)
            );
        }
        for &((x, y), r, ref colour) in &self.circles {
            let _ = write!(
                s,
                r#"<ellipse cx="{:.2}" cy="{:.2}" rx="{:.2}" ry="{:.2}" fill="none" stroke="{colour}" stroke-width="1.5" stroke-dasharray="8 4"/>"#,
                tx(x),
                ty(y),
                r * scale,
                r * yscale
            );
        }
        for &(a, b, ref colour) in &self.dimensions {
            let _ = write!(
                s,
                r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{colour}" stroke-width="1.6" marker-start="url(#{id}-arrow)" marker-end="url(#{id}-arrow)"/>"#,
                tx(a.0),
                ty(a.1),
                tx(b.0),
                ty(b.1)
            );
        }
        s.push_str("</g>");
        for ((x, y), text) in &self.labels {
            let _ = write!(
                s,
                r#"<text x="{:.1}" y="{:.1}" class="tick">{}</text>"#,
                tx(*x),
                ty(*y),
                esc(text)
            );
        }
    }

    /// The key in `rows` (each entry's index and x offset) under the drawing, from `top`
    /// \[px\], `ml` the left margin.
    fn write_key(&self, s: &mut String, id: &str, rows: &[Vec<(usize, f64)>], ml: f64, top: f64) {
        for (r, row) in rows.iter().enumerate() {
            let y = top + KEY_ROW * r as f64 + 4.0;
            for &(k, x) in row {
                let (colour, text, swatch) = &self.key[k];
                let x = ml + x;
                let _ = match swatch {
                    Swatch::Area => write!(
                        s,
                        r#"<rect x="{x:.1}" y="{:.1}" width="20" height="9" fill="{colour}"/>"#,
                        y - 4.5
                    ),
                    Swatch::Line | Swatch::Dashed => write!(
                        s,
                        r#"<line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="2"{}/>"#,
                        x + 20.0,
                        if *swatch == Swatch::Dashed {
                            r#" stroke-dasharray="5 3""#
                        } else {
                            ""
                        }
                    ),
                    Swatch::Dimension => write!(
                        s,
                        r#"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="1.6" marker-start="url(#{id}-arrow)" marker-end="url(#{id}-arrow)"/>"#,
                        x + 2.0,
                        x + 18.0
                    ),
                };
                let _ = write!(
                    s,
                    r#"<text x="{:.1}" y="{:.1}" class="legend">{}</text>"#,
                    x + 26.0,
                    y + 3.5,
                    esc(text)
                );
            }
        }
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
    // The axis ends at the next 1, 2, 2.5 or 5 × 10^k above the largest change, so that its
    // ticks read as round numbers.
    let largest = items.iter().map(|&i| size(i)).fold(1e-9, f64::max);
    let mag = libm::pow(10f64, libm::log10(largest).floor());
    let span = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|&v| v >= largest * (1.0 - 1e-12))
        .unwrap_or(10.0 * mag);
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

/// One bar of [`bars`].
pub struct Bar<'a> {
    /// Its row's label.
    pub label: String,
    /// The value.
    pub value: f64,
    /// Colour.
    pub colour: &'a str,
    /// Whether it passes its limit.
    pub pass: Option<bool>,
    /// Its own limit (limits differ between vehicles: a level met, an SRT-dependent RA).
    pub limit: Option<f64>,
    /// Said after the value, e.g. "L2".
    pub note: String,
}

/// A horizontal bar chart: one bar per item, the value printed at its end (✗ when it fails),
/// and each bar's own limit as a dashed mark across its row; when every bar has the same
/// limit, one dashed line across the chart labelled under it. A value label never lies under
/// a limit mark: it moves past the mark.
pub fn bars(title: &str, items: &[Bar]) -> String {
    let l = label_margin(items.iter().map(|i| i.label.as_str()));
    let (w, row, t, b) = (l + 500.0, 20.0, 30.0, 30.0);
    let h = t + b + row * items.len() as f64;
    let values = items
        .iter()
        .flat_map(|i| [Some(i.value), i.limit])
        .flatten()
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((0.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let span = (hi - lo).max(1e-9);
    let sx = |v: f64| l + (v - lo) / span * 360.0;
    let mut s = open_chart(w, h, title);
    let _ = write!(
        s,
        r#"<text x="8" y="18" class="title">{}</text>"#,
        esc(title)
    );
    // Negative values: the zero line the bars grow from.
    if lo < 0.0 {
        let x = sx(0.0);
        let _ = write!(
            s,
            r##"<line class="zero" x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#333"/><text x="{x:.1}" y="{:.1}" class="tick" text-anchor="middle">0</text>"##,
            t - 4.0,
            h - b + 4.0,
            h - b + 16.0
        );
    }
    let limits: Vec<Option<f64>> = items
        .iter()
        .map(|i| i.limit.filter(|v| v.is_finite()))
        .collect();
    let common = limits
        .first()
        .copied()
        .flatten()
        .filter(|&first| limits.iter().all(|&x| x == Some(first)));
    if let Some(lim) = common {
        let x = sx(lim);
        let _ = write!(
            s,
            r##"<line class="data limit" x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#333" stroke-dasharray="4 3"/><text x="{x:.1}" y="{:.1}" class="tick" text-anchor="middle">limit {}</text>"##,
            t - 4.0,
            h - b + 4.0,
            h - b + 16.0,
            fmt_tick((lim * 1000.0).round() / 1000.0)
        );
    }
    for (k, item) in items.iter().enumerate() {
        let y = t + row * k as f64;
        let v = item.value;
        let (a, b2) = (sx(v.min(0.0)), sx(v.max(0.0)));
        let mark = if item.pass == Some(false) { " ✗" } else { "" };
        let limit_x = limits[k].map(sx);
        if let (None, Some(x)) = (common, limit_x) {
            let _ = write!(
                s,
                r##"<line class="data limit" x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#333" stroke-width="1.5" stroke-dasharray="3 2"/>"##,
                y - 1.0,
                y + 15.0
            );
        }
        let note = match (common, limits[k]) {
            (None, Some(lim)) => format!(
                " (limit {}{})",
                fmt_tick((lim * 1000.0).round() / 1000.0),
                if item.note.is_empty() {
                    String::new()
                } else {
                    format!(", {}", item.note)
                }
            ),
            _ if !item.note.is_empty() => format!(" ({})", item.note),
            _ => String::new(),
        };
        // Every value to three decimals, so that a column of them reads evenly.
        let text = format!("{v:.3}{mark}{note}");
        // The value stands at the bar's end, or just past the limit mark when the mark would
        // run through it.
        let width = 5.5 * text.chars().count() as f64;
        let mut at = b2 + 4.0;
        if let Some(x) = limit_x.filter(|&x| x > at - 3.0 && x < at + width + 3.0) {
            at = x + 4.0;
        }
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" class="tick" text-anchor="end">{}</text><rect x="{a:.1}" y="{:.1}" width="{:.1}" height="12" fill="{}"/><text x="{at:.1}" y="{:.1}" class="tick">{}</text>"#,
            l - 6.0,
            y + 11.0,
            esc(&item.label),
            y + 2.0,
            (b2 - a).max(0.5),
            item.colour,
            y + 11.0,
            esc(&text)
        );
    }
    s.push_str("</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::COLOURS;

    /// `compare all` draws every shipped preset in a colour of its own.
    #[test]
    fn every_preset_gets_a_colour_of_its_own() {
        assert!(COLOURS.len() >= roadtrain::vehicle::presets::PRESETS.len());
        for (i, a) in COLOURS.iter().enumerate() {
            assert!(!COLOURS[i + 1..].contains(a), "{a} twice");
        }
    }
}
