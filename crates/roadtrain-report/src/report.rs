//! The assessment report: one self-contained HTML file (inline CSS, SVG and a little script,
//! no network), and the swept-path SVG and GeoJSON files.

use std::fmt::Write;

use roadtrain::chain::Vec2;
use roadtrain::measure::assessment::{Assessment, ManoeuvreRun as Done, Outcome};
use roadtrain::measure::marks::{Figure, Mark};
use roadtrain::measure::{Geometry, SweptPath};
use roadtrain::trajectory::Trajectory;
use roadtrain::vehicle::Combination;

use crate::record::Record;
use crate::svg::{esc, line_chart, Plan, Series, Swatch, COLOURS};

type Pts = Vec<(f64, f64)>;

/// Outline of unit `i` at sample `k` (world).
fn outline(g: &Geometry, k: usize, i: usize) -> Pts {
    g.corners(i)
        .iter()
        .map(|&c| {
            let p = g.point(k, i, c);
            (p[0], p[1])
        })
        .collect()
}

/// Colours of the dimension lines, in the order of a figure's marks.
const DIMENSION_COLOURS: [&str; 4] = ["#000000", "#d62728", "#6a3d9a", "#b15928"];

/// Colours of the required circles.
const CIRCLE_COLOURS: [&str; 2] = ["#000000", "#777777"];

/// Adds a figure's marks to a plan, each with its key entry; `shift` moves them \[m\].
pub fn add_marks(p: &mut Plan, figure: &Figure, shift: Vec2) {
    let (mut dims, mut circles) = (0, 0);
    for mark in &figure.marks {
        match mark.shifted(shift) {
            Mark::Path { points, label } => {
                p.lines.push((
                    points.iter().map(|q| (q[0], q[1])).collect(),
                    "#000".into(),
                    1.2,
                    true,
                ));
                p.key.push(("#000".into(), label, Swatch::Dashed));
            }
            Mark::Circle {
                centre,
                radius,
                label,
            } => {
                let colour = CIRCLE_COLOURS[circles % CIRCLE_COLOURS.len()];
                circles += 1;
                p.circles
                    .push(((centre[0], centre[1]), radius, colour.into()));
                p.key.push((colour.into(), label, Swatch::Dashed));
            }
            Mark::Dimension { from, to, label } => {
                let colour = DIMENSION_COLOURS[dims % DIMENSION_COLOURS.len()];
                dims += 1;
                // A zero distance has no line, only its entry.
                if libm::hypot(from[0] - to[0], from[1] - to[1]) > 0.01 {
                    p.dimensions
                        .push(((from[0], from[1]), (to[0], to[1]), colour.into()));
                }
                p.key.push((colour.into(), label, Swatch::Dimension));
            }
        }
    }
}

/// Plan view of a run: CoG paths of every unit, outlines every `every` seconds, the swept
/// envelope when given, and the figure's marks (guide path, required circles, dimensions).
fn plan(
    c: &Combination,
    t: &Trajectory,
    swept: Option<&SweptPath>,
    figure: Option<&Figure>,
    every: f64,
) -> Plan {
    let g = Geometry::new(c, t);
    let mut p = Plan::default();
    if let Some(s) = swept {
        let mut area: Pts = s.outer.iter().map(|q| (q[0], q[1])).collect();
        area.extend(s.inner.iter().rev().map(|q| (q[0], q[1])));
        p.polygons.push((area, "#9ecae1".into(), "#deebf7".into()));
        p.key
            .push(("#9ecae1".into(), "tyre swept path".into(), Swatch::Area));
        for edge in [&s.body_outer, &s.body_inner] {
            p.lines.push((
                edge.iter().map(|q| (q[0], q[1])).collect(),
                "#e6550d".into(),
                1.0,
                true,
            ));
        }
        p.key
            .push(("#e6550d".into(), "body envelope".into(), Swatch::Dashed));
    }
    let time = t.get("t_s");
    let mut next = 0.0;
    for k in 0..g.len() {
        if time[k] + 1e-9 >= next {
            for i in 0..c.n_units() {
                p.polygons
                    .push((outline(&g, k, i), "#555".into(), "none".into()));
            }
            next += every;
        }
    }
    p.key.push((
        "#555".into(),
        format!("bodies every {every:.0} s"),
        Swatch::Line,
    ));
    for i in 0..c.n_units() {
        let pts: Pts = t
            .get(&format!("unit{i}_x_m"))
            .iter()
            .zip(t.get(&format!("unit{i}_y_m")))
            .map(|(x, y)| (*x, *y))
            .collect();
        let colour = COLOURS[i % COLOURS.len()];
        p.lines.push((pts, colour.into(), 1.5, false));
        p.key.push((
            colour.into(),
            format!("CoG of {}", c.units[i].name),
            Swatch::Line,
        ));
    }
    let guided = figure.is_some_and(|f| f.marks.iter().any(|m| matches!(m, Mark::Path { .. })));
    if let (false, Some(x), Some(y)) = (
        guided,
        t.column("driver_ref_x_m"),
        t.column("driver_ref_y_m"),
    ) {
        p.lines.push((
            x.iter().zip(y).map(|(a, b)| (*a, *b)).collect(),
            "#000".into(),
            0.8,
            true,
        ));
        p.key.push((
            "#000".into(),
            "driver's reference point".into(),
            Swatch::Dashed,
        ));
    }
    if let Some(f) = figure {
        add_marks(&mut p, f, [0.0, 0.0]);
    }
    p
}

/// The swept-path drawing of a low-speed manoeuvre.
pub fn swept_svg(
    c: &Combination,
    swept: &SweptPath,
    figure: Option<&Figure>,
    done: Option<&Done>,
) -> String {
    let p = match done {
        Some(d) => plan(c, &d.trajectory, Some(swept), figure, 8.0),
        None => Plan::default(),
    };
    let svg = p.svg(
        &format!("swept path, LSSP {:.2} m", swept.width),
        900.0,
        "swept",
    );
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{svg}\n")
}

/// The swept path as GeoJSON in local metres (X along the initial heading, Y to its left):
/// the tyre envelope as a polygon and its two edges as lines.
pub fn swept_geojson(swept: &SweptPath) -> String {
    let line =
        |v: &[[f64; 2]]| serde_json::json!(v.iter().map(|p| [p[0], p[1]]).collect::<Vec<_>>());
    let mut ring: Vec<[f64; 2]> = swept.outer.clone();
    ring.extend(swept.inner.iter().rev());
    if let Some(&first) = ring.first() {
        ring.push(first);
    }
    let doc = serde_json::json!({
        "type": "FeatureCollection",
        "properties": {"coordinates": "local metres: x along the combination's initial heading, y to its left", "lssp_m": swept.width},
        "features": [
            {"type": "Feature", "properties": {"name": "tyre swept area"}, "geometry": {"type": "Polygon", "coordinates": [line(&ring)]}},
            {"type": "Feature", "properties": {"name": "outer envelope (tyres)"}, "geometry": {"type": "LineString", "coordinates": line(&swept.outer)}},
            {"type": "Feature", "properties": {"name": "inner envelope (tyres)"}, "geometry": {"type": "LineString", "coordinates": line(&swept.inner)}},
            {"type": "Feature", "properties": {"name": "outer envelope (bodies)"}, "geometry": {"type": "LineString", "coordinates": line(&swept.body_outer)}},
            {"type": "Feature", "properties": {"name": "inner envelope (bodies)"}, "geometry": {"type": "LineString", "coordinates": line(&swept.body_inner)}}
        ]
    });
    serde_json::to_string_pretty(&doc).expect("serialisable")
}

/// Time plots of a run.
fn charts(c: &Combination, t: &Trajectory) -> String {
    let time = t.get("t_s");
    // Series that coincide (axles sharing their group's load equally, say) are drawn once with
    // their names joined: otherwise the last one hides the others' colours.
    let series = |cols: Vec<(String, String)>, scale: f64| -> Vec<Series> {
        let mut out: Vec<Series> = Vec::new();
        for (col, name) in cols {
            let Some(v) = t.column(&col) else { continue };
            let points: Vec<(f64, f64)> =
                time.iter().zip(v).map(|(a, b)| (*a, b * scale)).collect();
            let size = points.iter().fold(1e-12f64, |m, p| m.max(p.1.abs()));
            let same = out.iter_mut().find(|s| {
                s.points
                    .iter()
                    .zip(&points)
                    .all(|(p, q)| (p.1 - q.1).abs() <= 1e-6 * size)
            });
            match same {
                Some(s) => s.name = format!("{} = {name}", s.name),
                None => {
                    let colour = COLOURS[out.len() % COLOURS.len()];
                    out.push(Series {
                        name,
                        points,
                        colour,
                    })
                }
            }
        }
        out
    };
    let n = c.n_units();
    let mut s = String::new();
    s.push_str(&line_chart(
        "articulation angles",
        "t [s]",
        "φ [deg]",
        &series(
            (1..n)
                .map(|j| (format!("phi{j}_rad"), format!("φ{j}")))
                .collect(),
            57.29577951308232,
        ),
    ));
    s.push_str(&line_chart(
        "lateral acceleration",
        "t [s]",
        "a_y [m/s²]",
        &series(
            (0..n)
                .map(|i| (format!("unit{i}_ay_m_s2"), c.units[i].name.clone()))
                .chain(std::iter::once((
                    "steer_axle_ay_m_s2".into(),
                    "steer axle".into(),
                )))
                .collect(),
            1.0,
        ),
    ));
    s.push_str(&line_chart(
        "yaw rates",
        "t [s]",
        "ω [deg/s]",
        &series(
            (0..n)
                .map(|i| (format!("unit{i}_yaw_rate_rad_s"), c.units[i].name.clone()))
                .collect(),
            57.29577951308232,
        ),
    ));
    let axles: Vec<(String, String)> = c
        .units
        .iter()
        .flat_map(|u| {
            (1..=u.axles.len()).map(move |k| {
                (
                    format!("axle_{}_a{k}_fz_n", u.name),
                    format!("{} a{k}", u.name),
                )
            })
        })
        .collect();
    s.push_str(&line_chart(
        "axle loads",
        "t [s]",
        "F_z [kN]",
        &series(axles, 1e-3),
    ));
    if t.column("roll_body0_rad").is_some() {
        // Dynamic roll: each body's roll and each roll-coupled group's load transfer ratio.
        let r = roadtrain::roll::DynamicRoll::new(c);
        let units_of = |keep: &dyn Fn(usize) -> bool| {
            (0..n)
                .filter(|&i| keep(i))
                .map(|i| c.units[i].name.as_str())
                .collect::<Vec<_>>()
                .join(" + ")
        };
        let bodies = (0..r.n_bodies())
            .map(|b| {
                (
                    format!("roll_body{b}_rad"),
                    units_of(&|i| r.body_of(i) == b),
                )
            })
            .collect();
        s.push_str(&line_chart(
            "roll angles (dynamic roll)",
            "t [s]",
            "roll [deg]",
            &series(bodies, 57.29577951308232),
        ));
        let groups = (0..r.n_bodies())
            .map(|b| r.group_of(b))
            .fold(Vec::new(), |mut g, x| {
                if !g.contains(&x) {
                    g.push(x);
                }
                g
            })
            .into_iter()
            .map(|g| {
                (
                    format!("roll_group{g}_ltr"),
                    units_of(&|i| r.group_of(r.body_of(i)) == g),
                )
            })
            .collect();
        s.push_str(&line_chart(
            "load transfer ratio per roll-coupled group",
            "t [s]",
            "LTR [-]",
            &series(groups, 1.0),
        ));
    }
    s
}

/// The report's longitudinal section: for each kept run of the searches (the acceleration
/// from rest, the start on the startability grade found), its speed, engine speed, gear,
/// clutch slip and the driven wheels' slip against time, and its powertrain events.
pub fn longitudinal_section(c: &Combination, runs: &[(&'static str, f64, Trajectory)]) -> String {
    if runs.is_empty() {
        return String::new();
    }
    let mut s = String::from(
        "<h2 id=\"longitudinal\">Longitudinal performance</h2><p>Runs of the searches behind the startability, gradeability and acceleration measures, through the vehicle's engine, clutch and gearbox at full throttle (<code>longitudinal-*.csv</code> beside this report).</p>",
    );
    for (name, grade, t) in runs {
        let time = t.get("t_s");
        let one = |col: &str, label: &str, scale: f64, k: usize| -> Vec<Series<'static>> {
            t.column(col)
                .map(|v| Series {
                    name: label.to_string(),
                    points: time.iter().zip(v).map(|(a, b)| (*a, b * scale)).collect(),
                    colour: COLOURS[k % COLOURS.len()],
                })
                .into_iter()
                .collect()
        };
        let title = match *name {
            "acceleration" => "acceleration from rest on the level".to_string(),
            _ => format!(
                "start on the startability grade found, {:.2} %",
                100.0 * grade
            ),
        };
        let _ = write!(s, "<h3>{}</h3>", esc(&title));
        let shifts: Vec<String> = t
            .events
            .iter()
            .filter(|e| {
                e.what.starts_with("shift")
                    || e.what.starts_with("gear")
                    || e.what.starts_with("clutch")
                    || e.what.starts_with("wheel spin")
            })
            .map(|e| format!("{:.2} s: {}", e.time, e.what))
            .collect();
        if !shifts.is_empty() {
            let _ = write!(s, "<p class=\"events\">{}</p>", esc(&shifts.join("; ")));
        }
        s.push_str(&line_chart(
            &format!("{name}: forward speed"),
            "t [s]",
            "u [km/h]",
            &one("unit0_vx_m_s", "towing unit", 3.6, 0),
        ));
        s.push_str(&line_chart(
            &format!("{name}: engine speed and clutch slip"),
            "t [s]",
            "[rpm]",
            &{
                let mut v = one("engine_speed_rpm", "engine speed", 1.0, 0);
                v.extend(one("clutch_slip_rpm", "clutch slip", 1.0, 1));
                v
            },
        ));
        s.push_str(&line_chart(
            &format!("{name}: gear"),
            "t [s]",
            "gear",
            &one("gear", "gear", 1.0, 0),
        ));
        let driven: Vec<Series> = c
            .wheels
            .iter()
            .filter(|w| c.axle_of(w).driven)
            .enumerate()
            .flat_map(|(k, w)| one(&format!("wheel_{}_slip_ratio", w.name), &w.name, 1.0, k))
            .collect();
        s.push_str(&line_chart(
            &format!("{name}: slip of the driven wheels"),
            "t [s]",
            "κ [-]",
            &driven,
        ));
    }
    s
}

/// Animation data of a run: frames of (x, y, heading) per unit, at most ~400.
fn animation(c: &Combination, t: &Trajectory, id: &str) -> String {
    let n = t.len();
    let stride = (n / 400).max(1);
    let mut frames = Vec::new();
    for k in (0..n).step_by(stride) {
        let f: Vec<f64> = (0..c.n_units())
            .flat_map(|i| {
                [
                    t.get(&format!("unit{i}_x_m"))[k],
                    t.get(&format!("unit{i}_y_m"))[k],
                    t.get(&format!("unit{i}_heading_rad"))[k],
                ]
            })
            .collect();
        frames.push(serde_json::json!({"t": t.get("t_s")[k], "u": f}));
    }
    let bodies: Vec<[f64; 3]> = c
        .units
        .iter()
        .map(|u| [u.body.front, u.body.rear, u.body.half_width])
        .collect();
    let data = serde_json::json!({"plan": id, "bodies": bodies, "frames": frames});
    format!(
        r#"<div class="anim" data-anim='{}'><button type="button" class="play">play</button> <input type="range" class="scrub" min="0" max="{}" value="0"> <span class="clock">0.0 s</span> <span class="legend"><span style="color:#e6550d">■</span> the combination at the time shown (orange; scrub or play)</span></div>"#,
        esc(&data.to_string()).replace('\'', "&#39;"),
        frames.len() - 1
    )
}

/// A top view of the combination, straight, with its main dimensions: axle distances above
/// the bodies, unit names above them, couplings and the overall length below.
fn vehicle_drawing(c: &Combination) -> String {
    let mut p = Plan::default();
    let w_max = c
        .units
        .iter()
        .map(|u| u.body.half_width)
        .fold(0.0f64, f64::max);
    let mut x = 0.0; // CoG station of the current unit, along −X from the first unit's CoG
    let mut front_end = f64::NEG_INFINITY;
    let mut rear_end = f64::INFINITY;
    for (i, u) in c.units.iter().enumerate() {
        if i > 0 {
            let prev = &c.units[i - 1];
            let hinge = x + prev.rear_coupling.map_or(0.0, |k| k.x);
            x = hinge - u.front_coupling.map_or(0.0, |k| k.x);
            p.labels.push((
                (hinge - 0.3, -w_max - 1.0 - 0.6 * ((i - 1) % 2) as f64),
                format!("coupling {i}"),
            ));
            p.polygons.push((
                vec![
                    (hinge - 0.15, -0.15),
                    (hinge + 0.15, -0.15),
                    (hinge + 0.15, 0.15),
                    (hinge - 0.15, 0.15),
                ],
                "#000".into(),
                "#000".into(),
            ));
        }
        let b = &u.body;
        let w = b.half_width;
        p.polygons.push((
            vec![
                (x + b.front, w),
                (x + b.front, -w),
                (x + b.rear, -w),
                (x + b.rear, w),
            ],
            COLOURS[i % COLOURS.len()].into(),
            "none".into(),
        ));
        front_end = front_end.max(x + b.front);
        rear_end = rear_end.min(x + b.rear);
        for (k, a) in u.axles.iter().enumerate() {
            let ht = a.half_track + a.scrub_radius;
            p.lines.push((
                vec![(x + a.x, ht), (x + a.x, -ht)],
                "#333".into(),
                1.0,
                false,
            ));
            for s in [1.0, -1.0] {
                p.polygons.push((
                    vec![
                        (x + a.x - 0.5, s * ht - 0.15),
                        (x + a.x + 0.5, s * ht - 0.15),
                        (x + a.x + 0.5, s * ht + 0.15),
                        (x + a.x - 0.5, s * ht + 0.15),
                    ],
                    "#333".into(),
                    "#333".into(),
                ));
            }
            p.labels.push((
                (x + a.x - 0.4, w_max + 0.6 + 0.5 * (k % 2) as f64),
                format!("{:.2}", u.axles[0].x - a.x),
            ));
        }
        p.labels.push((
            (x + b.rear + 0.3, w_max + 2.0 + 0.6 * (i % 2) as f64),
            format!(
                "{}: {:.2} m, {:.1} t",
                u.name,
                b.front - b.rear,
                u.mass / 1000.0
            ),
        ));
    }
    let y_overall = -w_max - 2.6;
    p.dimensions
        .push(((rear_end, y_overall), (front_end, y_overall), "#000".into()));
    p.labels.push((
        ((front_end + rear_end) / 2.0 - 2.0, y_overall - 0.7),
        format!("overall {:.2} m", front_end - rear_end),
    ));
    p.svg(
        &format!(
            "{}: top view; axle distances behind each unit's first axle [m]",
            c.name
        ),
        900.0,
        "vehicle",
    )
}

/// The reports' style sheet.
pub const STYLE: &str = r#"body{font-family:system-ui,sans-serif;margin:2em;max-width:1000px;color:#222}
table{border-collapse:collapse;margin:1em 0}th,td{padding:.3em .6em;border-bottom:1px solid #ddd;text-align:left}
td.num{text-align:right;font-variant-numeric:tabular-nums}tr.pass td.v{background:#d9f2d9}tr.fail td.v{background:#f8d0d0}tr.info td.v{background:#eee}tr.dnc td.v{background:#f3e0b5}
.tbc{color:#a60;font-size:.85em}svg{max-width:100%;height:auto;display:block;margin:.5em 0}.title{font-weight:600;font-size:13px}.tick{font-size:10px;fill:#444}
.label{font-size:11px}.legend{font-size:10px}.anim{margin:.3em 0 1em}h2{margin-top:2em;border-bottom:2px solid #333}"#;

const SCRIPT: &str = r#"(function(){
document.querySelectorAll('.anim').forEach(function(box){
 var d=JSON.parse(box.getAttribute('data-anim'));var svg=document.getElementById(d.plan);if(!svg)return;
 var x0=+svg.dataset.x0,y1=+svg.dataset.y1,l=+svg.dataset.left,tp=+svg.dataset.top,s=+svg.dataset.scale,sy=+svg.dataset.yscale,ns='http://www.w3.org/2000/svg',g=svg.querySelector('g.data')||svg;
 var polys=d.bodies.map(function(){var p=document.createElementNS(ns,'polygon');p.setAttribute('fill','rgba(230,85,13,.35)');p.setAttribute('stroke','#e6550d');g.appendChild(p);return p;});
 var scrub=box.querySelector('.scrub'),clock=box.querySelector('.clock'),btn=box.querySelector('.play'),timer=null;
 function draw(k){var f=d.frames[k];d.bodies.forEach(function(b,i){var x=f.u[3*i],y=f.u[3*i+1],a=f.u[3*i+2],c=Math.cos(a),sn=Math.sin(a);
  var pts=[[b[0],b[2]],[b[0],-b[2]],[b[1],-b[2]],[b[1],b[2]]].map(function(q){var X=x+c*q[0]-sn*q[1],Y=y+sn*q[0]+c*q[1];return(l+(X-x0)*s).toFixed(1)+','+(tp+(y1-Y)*sy).toFixed(1);});
  polys[i].setAttribute('points',pts.join(' '));});clock.textContent=f.t.toFixed(1)+' s';}
 scrub.addEventListener('input',function(){draw(+scrub.value);});
 btn.addEventListener('click',function(){if(timer){clearInterval(timer);timer=null;btn.textContent='play';return;}
  btn.textContent='pause';timer=setInterval(function(){var k=+scrub.value+1;if(k>=d.frames.length){k=0;}scrub.value=k;draw(k);},40);});
 draw(0);});})();"#;

/// The report.
pub fn html(
    c: &Combination,
    a: &Assessment,
    done: &[&Done],
    stability: &str,
    longitudinal: &str,
    record: &Record,
) -> String {
    let mut s = String::new();
    let _ = write!(s, "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>roadtrain assessment: {}</title><style>{STYLE}</style></head><body>", esc(&c.name));
    let _ = write!(
        s,
        "<h1>Assessment of <code>{}</code></h1><p>{}</p>",
        esc(&c.name),
        esc(&c.description)
    );
    let rules = record.settings.rules;
    let _ = write!(
        s,
        r#"<table id="settings"><tbody><tr><th>rules</th><td><code>{}</code>: {}{}</td></tr><tr><th>road friction μ (peak, every tyre at its static load)</th><td>{}</td></tr><tr><th>turns</th><td>{}</td></tr><tr><th>vehicle file</th><td><code>{}</code>, SHA-256 <code>{}</code> (full text below)</td></tr><tr><th>program</th><td>roadtrain {}, run {}</td></tr></tbody></table>"#,
        rules.set.name(),
        esc(rules.set.title()),
        rules
            .level
            .map_or(String::new(), |l| format!("; aimed at level {l}")),
        record.settings.mu,
        record.settings.direction.name(),
        esc(&record.file),
        record.sha256,
        env!("CARGO_PKG_VERSION"),
        record.date
    );
    s.push_str(r#"<h2 id="measures">Measures</h2><table id="measures-table"><thead><tr><th>measure</th><th>value</th><th>unit</th><th>limit</th><th>PBS level</th><th>verdict</th><th>from</th></tr></thead><tbody>"#);
    for m in &a.measures {
        let v = m.verdict();
        let (class, verdict) = match (&m.outcome, v.pass) {
            (Outcome::DidNotComplete(e), _) => ("dnc", e.to_string()),
            (Outcome::NotMeasured { why }, _) => ("info", format!("not measured: {why}")),
            (Outcome::Implausible { why, .. }, _) => ("dnc", format!("data or model error: {why}")),
            (Outcome::AtLeast { why, .. }, Some(true)) => ("pass", format!("pass: {why}")),
            (Outcome::AtLeast { why, .. }, Some(false)) => ("fail", format!("fail: {why}")),
            (Outcome::Failed { why }, _) => ("fail", format!("fail: {why}")),
            (_, Some(true)) => ("pass", "pass".into()),
            (_, Some(false)) => ("fail", "fail".into()),
            (_, None) => ("info", "informative".into()),
        };
        let tbc = match m.limit_source {
            _ if v.limit.is_none() => String::new(),
            roadtrain::measure::levels::LimitSource::Primary => String::new(),
            s => format!(r#" <span class="tbc">{}</span>"#, s.words()),
        };
        let _ = write!(
            s,
            r#"<tr class="{class}"><td title="{}">{}</td><td class="num v">{}</td><td>{}</td><td class="num">{}{tbc}</td><td>{}</td><td class="v">{}</td><td>{}</td></tr>"#,
            esc(&m.how),
            esc(m.name),
            esc(&m.value_text(3)),
            esc(m.unit),
            v.limit.map_or("–".into(), |l| format!(
                "{}",
                (l * 1000.0).round() / 1000.0
            )),
            v.level.map_or("–".into(), |l| format!("L{l}")),
            esc(&verdict),
            esc(m.manoeuvre)
        );
    }
    s.push_str("</tbody></table><p class=\"tbc\">The EU ring radii are read in the directives; the PBS thresholds agree with a secondary source (a published PBS assessment tool citing the NTC rules), except the semitrailer frontal swings, which are to be confirmed, as is the EU 0.80 m swing-out; the Swedish draft values are as OpenPBS publishes them (docs/standards.md). A measure without a limit under these rules is informative.</p>");
    s.push_str("<h2 id=\"vehicle\">Vehicle</h2>");
    s.push_str(&vehicle_drawing(c));
    s.push_str(stability);
    s.push_str(longitudinal);
    for (k, d) in done.iter().enumerate() {
        let swept = a.swept.iter().find(|(n, _)| *n == d.name).map(|(_, s)| s);
        let figure = a.figures.iter().find(|f| f.manoeuvre == d.name);
        let id = format!("plan{k}");
        let _ = write!(
            s,
            "<h2 id=\"{}\">{}</h2><p>{} — ends: {}</p>",
            esc(d.name),
            esc(d.name),
            esc(roadtrain::manoeuvre::find(d.name).map_or("", |m| m.summary)),
            esc(&d.trajectory.stop.to_string())
        );
        let every = if d.trajectory.stop_time > 40.0 {
            8.0
        } else {
            2.0
        };
        let p = plan(c, &d.trajectory, swept, figure, every);
        s.push_str(&p.svg(&format!("{}: paths of the units", d.name), 900.0, &id));
        if let Some(window) = figure.and_then(|f| f.focus) {
            s.push_str(&p.svg_window(
                &format!("{}: enlarged", d.name),
                600.0,
                &format!("{id}-inset"),
                window,
            ));
        }
        s.push_str(&animation(c, &d.trajectory, &id));
        s.push_str(&charts(c, &d.trajectory));
    }
    let _ = write!(
        s,
        "<h2 id=\"vehicle-file\">Vehicle file</h2><p><code>{}</code>, SHA-256 <code>{}</code>: the assessment can be re-run from it (or from summary.json with <code>roadtrain assess --replay</code>).</p><pre id=\"vehicle-text\">{}</pre>",
        esc(&record.file),
        record.sha256,
        esc(&record.text)
    );
    let _ = writeln!(s, "<script>{SCRIPT}</script></body></html>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use roadtrain::driver::{SpeedControl, SteerInput};
    use roadtrain::sim::{simulate, Inputs, Settings};
    use roadtrain::vehicle::spec::RollModel;

    /// The roll charts appear with dynamic roll only: a quasi-static run's plots stay as
    /// they were.
    #[test]
    fn dynamic_roll_adds_the_roll_and_ltr_charts() {
        let c = roadtrain::vehicle::presets::load(roadtrain::vehicle::presets::DEFAULT)
            .unwrap()
            .unwrap();
        let inputs = Inputs::new(
            SteerInput::Constant { angle: 0.02 },
            SpeedControl::Hold { target: 15.0 },
            15.0,
        );
        let mut settings = Settings::new(2.0);
        let planar = charts(&c, &simulate(&c, &inputs, &settings));
        settings.roll = Some(RollModel::Dynamic);
        let dynamic = charts(&c, &simulate(&c, &inputs, &settings));
        for title in [
            "roll angles (dynamic roll)",
            "load transfer ratio per roll-coupled group",
        ] {
            assert!(
                !planar.contains(title) && dynamic.contains(title),
                "{title}"
            );
        }
        assert!(dynamic.contains("dolly + semitrailer"));
    }
}
