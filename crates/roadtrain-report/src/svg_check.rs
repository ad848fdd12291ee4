//! What the tests check of every drawing the program writes: no text box overlaps another,
//! and none lies on top of data (the curves of a chart, everything inside a plan's drawing
//! area). Text boxes are estimated from the font sizes of the drawings' classes and an
//! average letter width (the drawings place their text with the same estimate).

/// A box: x from, x to, y from, y to \[px\].
type Box2 = [f64; 4];

/// A segment \[px\].
type Segment = [(f64, f64); 2];

/// Font size \[px\] and average letter width \[px\] of a text class.
fn font(class: &str) -> (f64, f64) {
    match class {
        "title" => (13.0, 7.2),
        "label" => (11.0, 6.1),
        _ => (10.0, 5.5),
    }
}

/// The value of attribute `name` in tag text `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(&tag[start..end])
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name)
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(0.0)
}

/// Letters of a text, an entity counting as one.
fn letters(text: &str) -> usize {
    let mut n = 0;
    let mut in_entity = false;
    for c in text.chars() {
        match c {
            '&' => {
                in_entity = true;
                n += 1;
            }
            ';' if in_entity => in_entity = false,
            _ if in_entity => {}
            _ => n += 1,
        }
    }
    n
}

/// Text boxes of one SVG, with their text.
pub fn text_boxes(svg: &str) -> Vec<(Box2, String)> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text") {
        rest = &rest[i..];
        let Some(close) = rest.find('>') else { break };
        let tag = &rest[..close];
        let Some(end) = rest.find("</text>") else {
            break;
        };
        let text = &rest[close + 1..end];
        rest = &rest[end..];
        let (size, letter) = font(attr(tag, "class").unwrap_or("tick"));
        let w = letter * letters(text) as f64;
        let shift = match attr(tag, "text-anchor") {
            Some("middle") => -w / 2.0,
            Some("end") => -w,
            _ => 0.0,
        };
        let b = match attr(tag, "transform") {
            // translate(a b) rotate(-90): the text runs upwards from (a, b).
            Some(t) if t.contains("rotate(-90)") => {
                let inner = t
                    .trim_start_matches("translate(")
                    .split(')')
                    .next()
                    .unwrap_or("");
                let mut it = inner.split_whitespace().map(|v| v.parse().unwrap_or(0.0));
                let (a, bb): (f64, f64) = (it.next().unwrap_or(0.0), it.next().unwrap_or(0.0));
                [a - 0.8 * size, a + 0.25 * size, bb - shift - w, bb - shift]
            }
            _ => {
                let (x, y) = (num(tag, "x") + shift, num(tag, "y"));
                [x, x + w, y - 0.8 * size, y + 0.25 * size]
            }
        };
        out.push((b, text.to_string()));
    }
    out
}

/// Points of a `points` attribute or of a path's `d` made of M and L commands.
fn points(v: &str) -> Vec<(f64, f64)> {
    let cleaned: String = v
        .chars()
        .map(|c| if c.is_ascii_alphabetic() { ' ' } else { c })
        .collect();
    cleaned
        .split_whitespace()
        .filter_map(|p| {
            let (x, y) = p.split_once(',')?;
            Some((x.parse().ok()?, y.parse().ok()?))
        })
        .collect()
}

/// The segments of one data element's tag.
fn segments_of(tag: &str, out: &mut Vec<Segment>) {
    let name = tag[1..].split_whitespace().next().unwrap_or("");
    let polyline = |p: Vec<(f64, f64)>, closed: bool, out: &mut Vec<Segment>| {
        for w in p.windows(2) {
            out.push([w[0], w[1]]);
        }
        if closed && p.len() > 2 {
            out.push([p[p.len() - 1], p[0]]);
        }
    };
    match name {
        "polyline" => polyline(points(attr(tag, "points").unwrap_or("")), false, out),
        "polygon" => polyline(points(attr(tag, "points").unwrap_or("")), true, out),
        "path" => polyline(points(attr(tag, "d").unwrap_or("")), false, out),
        "line" => out.push([
            (num(tag, "x1"), num(tag, "y1")),
            (num(tag, "x2"), num(tag, "y2")),
        ]),
        "ellipse" | "circle" => {
            let (cx, cy) = (num(tag, "cx"), num(tag, "cy"));
            let (rx, ry) = if name == "circle" {
                (num(tag, "r"), num(tag, "r"))
            } else {
                (num(tag, "rx"), num(tag, "ry"))
            };
            let p = (0..48)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / 48.0;
                    (cx + rx * libm::cos(a), cy + ry * libm::sin(a))
                })
                .collect();
            polyline(p, true, out);
        }
        _ => {}
    }
}

/// The data of one SVG: the segments of elements of class `data` and of everything inside a
/// `<g class="data">`, and the drawing area they are clipped to (if any).
pub fn data_segments(svg: &str) -> (Vec<Segment>, Option<Box2>) {
    let mut out = Vec::new();
    let mut depth_in_data = 0usize;
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        let Some(close) = rest.find('>') else { break };
        let tag = &rest[..close];
        if tag.starts_with("<g") {
            if depth_in_data > 0 || attr(tag, "class") == Some("data") {
                depth_in_data += 1;
            }
        } else if tag.starts_with("</g") {
            depth_in_data = depth_in_data.saturating_sub(1);
        } else if depth_in_data > 0
            || attr(tag, "class").is_some_and(|c| c.split(' ').any(|w| w == "data"))
        {
            segments_of(tag, &mut out);
        }
        rest = &rest[close..];
    }
    let clip = svg.find("<clipPath").and_then(|i| {
        let r = &svg[i..];
        let j = r.find("<rect")?;
        let tag = &r[j..j + r[j..].find('>')?];
        let (x, y) = (num(tag, "x"), num(tag, "y"));
        Some([x, x + num(tag, "width"), y, y + num(tag, "height")])
    });
    (out, clip)
}

fn overlap(a: &Box2, b: &Box2) -> bool {
    a[0] < b[1] && b[0] < a[1] && a[2] < b[3] && b[2] < a[3]
}

/// Whether segment `s` passes through box `b` (Liang–Barsky clipping).
fn crosses(s: &Segment, b: &Box2) -> bool {
    let [(x0, y0), (x1, y1)] = *s;
    let (dx, dy) = (x1 - x0, y1 - y0);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, x0 - b[0]),
        (dx, b[1] - x0),
        (-dy, y0 - b[2]),
        (dy, b[3] - y0),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Every `<svg>…</svg>` in a document.
pub fn drawings(doc: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = doc;
    while let Some(i) = rest.find("<svg") {
        let Some(j) = rest[i..].find("</svg>") else {
            break;
        };
        out.push(&rest[i..i + j + 6]);
        rest = &rest[i + j + 6..];
    }
    out
}

/// The layout problems of one SVG, in words: texts that overlap each other or lie on data.
/// A text box is shrunk by `slack` px on every side before the tests, for the estimate's
/// error.
pub fn problems(svg: &str, slack: f64) -> Vec<String> {
    let boxes: Vec<(Box2, String)> = text_boxes(svg)
        .into_iter()
        .map(|(b, t)| ([b[0] + slack, b[1] - slack, b[2] + slack, b[3] - slack], t))
        .collect();
    let mut out = Vec::new();
    for (i, (a, ta)) in boxes.iter().enumerate() {
        for (b, tb) in &boxes[i + 1..] {
            if overlap(a, b) {
                out.push(format!("text `{ta}` overlaps text `{tb}`"));
            }
        }
    }
    let (segments, clip) = data_segments(svg);
    for (b, t) in &boxes {
        // Only the part of a text inside the drawing area can cover data there.
        let b = match clip {
            Some(c) if !overlap(b, &c) => continue,
            Some(c) => [
                b[0].max(c[0]),
                b[1].min(c[1]),
                b[2].max(c[2]),
                b[3].min(c[3]),
            ],
            None => *b,
        };
        if segments.iter().any(|s| crosses(s, &b)) {
            out.push(format!("text `{t}` lies on data"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_overlapping_texts_and_text_on_data() {
        let svg = r#"<svg><text x="10" y="20" class="tick">abcdef</text><text x="20" y="22" class="tick">xyz</text><text x="200" y="20" class="tick">free</text><path class="data" d="M0,50L100,50"/><text x="40" y="53" class="tick">on the line</text></svg>"#;
        let p = problems(svg, 0.5);
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(p[0].contains("abcdef") && p[0].contains("xyz"));
        assert!(p[1].contains("on the line"));
    }

    #[test]
    fn data_outside_the_clip_area_does_not_count() {
        let svg = r#"<svg><defs><clipPath id="c"><rect x="50" y="0" width="100" height="100"/></clipPath></defs><g class="data"><polyline points="0,30 40,30"/></g><text x="5" y="33" class="tick">margin</text><text x="60" y="33" class="tick">x</text></svg>"#;
        assert!(problems(svg, 0.5).is_empty());
        let inside = svg.replace("0,30 40,30", "55,30 90,30");
        assert_eq!(problems(&inside, 0.5).len(), 1);
    }

    #[test]
    fn rotated_and_anchored_boxes() {
        let b = text_boxes(
            r#"<text transform="translate(14 100) rotate(-90)" class="label" text-anchor="middle">abcd</text><text x="100" y="10" class="tick" text-anchor="end">ab</text>"#,
        );
        let w = 4.0 * 6.1;
        assert!(
            (b[0].0[2] - (100.0 - w / 2.0)).abs() < 1e-9
                && (b[0].0[3] - (100.0 + w / 2.0)).abs() < 1e-9
        );
        assert!((b[1].0[0] - 89.0).abs() < 1e-9 && (b[1].0[1] - 100.0).abs() < 1e-9);
    }
}
