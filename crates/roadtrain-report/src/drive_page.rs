//! drive.html: one self-contained page of a `roadtrain drive` (`docs/scenes.md`) — the
//! ranking, and the scene drawn to scale (metres, north up) with each vehicle's swept tyre and
//! body envelopes, its conflicts marked at their deepest points, and an animation of the
//! combination along the path. The drawing pans (drag) and zooms (wheel, buttons) by its SVG
//! viewBox; a scale bar and a north arrow follow the view.

use roadtrain::chain::Vec2;
use roadtrain::measure::{swept_path, Geometry, PlacedPath};
use roadtrain::scene::Scene;
use serde_json::{json, Value};

use crate::drive_ranking::Entry;
use crate::svg::esc;

/// Time between animation frames \[s\].
const FRAME: f64 = 0.2;

/// SVG points "x,−y" (north up) of scene points, to the millimetre.
fn points(p: impl IntoIterator<Item = Vec2>) -> String {
    p.into_iter()
        .map(|q| format!("{:.3},{:.3}", q[0], -q[1]))
        .collect::<Vec<_>>()
        .join(" ")
}

fn coords(l: &geo::LineString<f64>) -> Vec<Vec2> {
    l.coords().map(|c| [c.x, c.y]).collect()
}

/// The scene's features as SVG.
fn scene_svg(scene: &Scene, driven: &str) -> String {
    let mut s = String::new();
    for (areas, class, what) in [
        (&scene.overruns, "overrun", "overrun area"),
        (&scene.obstacles, "obstacle", "obstacle"),
    ] {
        for a in areas {
            let rings: Vec<String> = std::iter::once(a.polygon.exterior())
                .chain(a.polygon.interiors())
                .map(|r| format!("M{}Z", points(coords(r)).replace(' ', " L")))
                .collect();
            s += &format!(
                "<path class=\"{class}\" fill-rule=\"evenodd\" d=\"{}\"><title>{what} {}</title></path>",
                rings.join(" "),
                esc(&a.id)
            );
        }
    }
    for k in &scene.kerbs {
        s += &format!(
            "<polyline class=\"kerb\" points=\"{}\"><title>kerb {}</title></polyline>",
            points(coords(&k.line)),
            esc(&k.id)
        );
    }
    for p in &scene.paths {
        let class = if p.id == driven {
            "path driven"
        } else {
            "path"
        };
        s += &format!(
            "<polyline class=\"{class}\" points=\"{}\"><title>path {}</title></polyline>",
            points(coords(&p.line)),
            esc(&p.id)
        );
    }
    s
}

/// One vehicle's drawing data: envelopes, conflicts and animation frames (scene frame), or
/// `Value::Null` without a drive. Computed once and shared by [`html`] and [`svg`].
pub fn drawing(e: &Entry) -> Value {
    vehicle_data(e).unwrap_or(Value::Null)
}

fn vehicle_data(e: &Entry) -> Option<Value> {
    let d = e.drive.as_ref().ok()?;
    let c = &e.combination;
    let g = Geometry::new(c, &d.trajectory);
    let placed = PlacedPath {
        path: &d.path,
        origin: d.placement.from,
    };
    let swept = swept_path(&g, &placed, 1.0);
    let place = |v: &[Vec2]| points(v.iter().map(|&p| d.placement.place(p)));
    let t = d.trajectory.get("t_s");
    let step =
        ((FRAME / (t.get(1).copied().unwrap_or(FRAME) - t[0]).max(1e-9)).round() as usize).max(1);
    let frames: Vec<Value> = (0..g.len())
        .step_by(step)
        .map(|k| {
            let outlines: Vec<String> = (0..c.n_units())
                .map(|i| place(&g.corners(i).map(|p| g.point(k, i, p))))
                .collect();
            json!({"t": (t[k] * 100.0).round() / 100.0, "units": outlines})
        })
        .collect();
    let conflicts: Vec<Value> = d
        .clearances
        .as_ref()
        .map(|cl| {
            cl.conflicts
                .iter()
                .map(|k| {
                    json!({
                        "x": k.at[0], "y": -k.at[1],
                        "text": format!("{} {}: {:.2} m into {} `{}` at t = {:.1} s, station {:.1} m",
                            k.unit, k.part, k.depth, k.kind.name(), k.feature, k.time, k.station),
                    })
                })
                .collect()
        })
        .unwrap_or_default();
    Some(json!({
        "tyres": [place(&swept.outer), place(&swept.inner)],
        "bodies": [place(&swept.body_outer), place(&swept.body_inner)],
        "conflicts": conflicts,
        "frames": frames,
    }))
}

/// The first view \[x, y, w, h\] (SVG units, y down): where the driven path turns (its points
/// whose heading changes by more than 2° over the 2 m either side), with 25 m around within
/// the scene's extent; the whole scene if it runs straight.
fn turning_view(scene: &Scene, driven: &str) -> Option<[f64; 4]> {
    let p = coords(&scene.path(driven)?.line);
    let mut s = vec![0.0];
    for w in p.windows(2) {
        s.push(s.last().unwrap() + libm::hypot(w[1][0] - w[0][0], w[1][1] - w[0][1]));
    }
    let heading = |a: usize, b: usize| libm::atan2(p[b][1] - p[a][1], p[b][0] - p[a][0]);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let (mut a, mut b) = (0, 0);
    for k in 0..p.len() {
        while s[k] - s[a] > 2.0 {
            a += 1;
        }
        while b + 1 < p.len() && s[b] - s[k] < 2.0 {
            b += 1;
        }
        if a < k && k < b {
            let turn = (heading(k, b) - heading(a, k) + std::f64::consts::PI)
                .rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            if turn.abs() > 2f64.to_radians() {
                lo = [lo[0].min(p[k][0]), lo[1].min(-p[k][1])];
                hi = [hi[0].max(p[k][0]), hi[1].max(-p[k][1])];
            }
        }
    }
    lo[0].is_finite().then(|| {
        // 25 m around the turn, but no further than the scene's own extent (with its margin),
        // so the first view is centred on what is drawn, not on empty ground beyond a kerb.
        let m = 25.0;
        let (x0, y0) = (lo[0] - m, lo[1] - m);
        let (x1, y1) = (hi[0] + m, hi[1] + m);
        let all = view_box(scene);
        let (cx0, cy0) = (x0.max(all[0]), y0.max(all[1]));
        let (cx1, cy1) = (x1.min(all[0] + all[2]), y1.min(all[1] + all[3]));
        if cx1 - cx0 > 1.0 && cy1 - cy0 > 1.0 {
            [cx0, cy0, cx1 - cx0, cy1 - cy0]
        } else {
            [x0, y0, x1 - x0, y1 - y0]
        }
    })
}

/// The view box \[x, y, w, h\] (SVG units, y down) around every feature, with a margin.
fn view_box(scene: &Scene) -> [f64; 4] {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    let mut add = |l: &geo::LineString<f64>| {
        for c in l.coords() {
            lo = [lo[0].min(c.x), lo[1].min(-c.y)];
            hi = [hi[0].max(c.x), hi[1].max(-c.y)];
        }
    };
    scene.kerbs.iter().for_each(|k| add(&k.line));
    scene.paths.iter().for_each(|p| add(&p.line));
    scene
        .obstacles
        .iter()
        .chain(&scene.overruns)
        .for_each(|a| add(a.polygon.exterior()));
    let m = 0.05 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    [
        lo[0] - m,
        lo[1] - m,
        hi[0] - lo[0] + 2.0 * m,
        hi[1] - lo[1] + 2.0 * m,
    ]
}

/// The scene alone, to scale (metres; SVG x east, y = −north), its viewBox round every
/// feature: the page's scene view, onto which waypoints are clicked (docs/web.md).
pub fn scene_drawing(scene: &Scene) -> String {
    let vb = view_box(scene);
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"scene\" viewBox=\"{:.2} {:.2} {:.2} {:.2}\">\
         <style>{SCENE_STYLE}</style><rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#f7f7f2\"/>\
         <g class=\"features\">{}</g></svg>\n",
        vb[0],
        vb[1],
        vb[2],
        vb[3],
        vb[0] - vb[2],
        vb[1] - vb[3],
        3.0 * vb[2],
        3.0 * vb[3],
        scene_svg(scene, ""),
    )
}

/// A static drawing of one vehicle's drive (`<vehicle>.svg`) from its [`drawing`] `d`: the
/// scene, the vehicle's tyre and body envelopes and its conflicts, with a scale bar and a north
/// arrow; `None` if the vehicle has no drive.
pub fn svg(scene: &Scene, driven: &str, e: &Entry, d: &Value) -> Option<String> {
    if d.is_null() {
        return None;
    }
    let vb = turning_view(scene, driven).unwrap_or_else(|| view_box(scene));
    let width = 900.0;
    let px = vb[2] / width;
    let mut body = String::new();
    for (class, key) in [("tyres", "tyres"), ("bodies", "bodies")] {
        for p in d[key].as_array().into_iter().flatten() {
            body += &format!(
                "<polyline class=\"{class}\" points=\"{}\"/>",
                p.as_str().unwrap_or("")
            );
        }
    }
    for c in d["conflicts"].as_array().into_iter().flatten() {
        body += &format!(
            "<circle class=\"hit\" cx=\"{:.3}\" cy=\"{:.3}\" r=\"0.6\"><title>{}</title></circle>",
            c["x"].as_f64().unwrap_or(0.0),
            c["y"].as_f64().unwrap_or(0.0),
            esc(c["text"].as_str().unwrap_or(""))
        );
    }
    // Scale bar: 1, 2 or 5 × 10^k m near 120 px; north arrow top right.
    let raw = 120.0 * px;
    let p10 = libm::pow(10f64, libm::log10(raw).floor());
    let len = [5.0, 2.0, 1.0]
        .into_iter()
        .find(|m| m * p10 <= raw)
        .unwrap_or(1.0)
        * p10;
    let (x, y) = (vb[0] + 20.0 * px, vb[1] + vb[3] - 20.0 * px);
    let (nx, ny) = (vb[0] + vb[2] - 30.0 * px, vb[1] + 20.0 * px);
    let overlay = format!(
        "<rect x=\"{:.3}\" y=\"{:.3}\" width=\"{:.3}\" height=\"{:.3}\" fill=\"rgba(255,255,255,.8)\"/>\
         <line x1=\"{x:.3}\" y1=\"{y:.3}\" x2=\"{:.3}\" y2=\"{y:.3}\" stroke=\"#000\" stroke-width=\"{:.3}\"/>\
         <text x=\"{x:.3}\" y=\"{:.3}\" font-size=\"{:.3}\">{len} m</text>\
         <path d=\"M{nx:.3},{ny:.3} l{:.3},{:.3} l{:.3},{:.3} l{:.3},{:.3}Z\" fill=\"#000\"/>\
         <text x=\"{:.3}\" y=\"{:.3}\" font-size=\"{:.3}\">N</text>",
        x - 6.0 * px,
        y - 26.0 * px,
        len + 12.0 * px,
        34.0 * px,
        x + len,
        3.0 * px,
        y - 8.0 * px,
        13.0 * px,
        -8.0 * px,
        28.0 * px,
        8.0 * px,
        -8.0 * px,
        8.0 * px,
        8.0 * px,
        nx - 5.0 * px,
        ny + 44.0 * px,
        14.0 * px,
    );
    Some(format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{:.0}\" viewBox=\"{:.2} {:.2} {:.2} {:.2}\">\
         <style>{STYLE}{SCENE_STYLE}</style><rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#f7f7f2\"/>\
         <title>{} on {}: {}</title>{}{body}{overlay}</svg>\n",
        width * vb[3] / vb[2],
        vb[0],
        vb[1],
        vb[2],
        vb[3],
        vb[0],
        vb[1],
        vb[2],
        vb[3],
        esc(&e.label),
        esc(driven),
        esc(&e.verdict()),
        scene_svg(scene, driven),
    ))
}

/// The scene's own rules: kerbs, obstacles, overrun areas, paths.
const SCENE_STYLE: &str = ".kerb{fill:none;stroke:#333;stroke-width:.25}.obstacle{fill:#8c8c8c;stroke:#444;stroke-width:.1}.overrun{fill:#e5d9b6;stroke:#b8a77a;stroke-width:.1}.path{fill:none;stroke:#8fb3d9;stroke-width:.15;stroke-dasharray:.8 .6}.path.driven{stroke:#1f5fa8;stroke-width:.2}";

const STYLE: &str = "body{font:14px system-ui,sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse}td,th{padding:.2em .6em;border-bottom:1px solid #ddd;text-align:left}td.n{text-align:right}.fits{color:#1a7f37}.conflict{color:#b42318}#view{width:100%;height:70vh;border:1px solid #ccc;background:#f7f7f2;cursor:grab;touch-action:none}.tyres{fill:none;stroke:#e6550d;stroke-width:.15}.bodies{fill:none;stroke:#6a51a3;stroke-width:.12;stroke-dasharray:.5 .3}.hit{fill:#d7191c;fill-opacity:.8;stroke:#fff;stroke-width:.1}.unit{fill:rgba(230,85,13,.35);stroke:#a63603;stroke-width:.08}#controls{margin:.5em 0}#controls button{margin-right:.3em}";

/// The page; `data` holds each entry's [`drawing`].
pub fn html(
    scene_file: &str,
    scene: &Scene,
    driven: &str,
    speed: f64,
    entries: &[Entry],
    data: &[Value],
) -> String {
    let vb = turning_view(scene, driven).unwrap_or_else(|| view_box(scene));
    let (rows, options) = ranking_rows(entries, data);
    let data_json = serde_json::to_string(&data)
        .expect("JSON")
        .replace("</", "<\\/");
    format!(
        r##"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>roadtrain drive — {title}</title>
<style>{STYLE}{SCENE_STYLE}</style></head><body>
<h1>{title}: path <code>{path}</code> at {kmh:.1} km/h</h1>
<table id="ranking"><tr><th>rank</th><th>vehicle</th><th>verdict</th><th>tyres [m]</th><th>body [m]</th><th>limited by</th></tr>
{rows}</table>
<p>Clearances are signed: negative values are the depth of an intrusion. Tyre envelope
<span style="color:#e6550d">orange</span>, body envelope <span style="color:#6a51a3">purple, dashed</span>,
conflicts <span style="color:#d7191c">red</span> at their deepest points (hover for details);
the path driven <span style="color:#1f5fa8">dark blue, dashed</span>, the scene's other paths
<span style="color:#8fb3d9">light blue, dashed</span>; kerbs black, obstacles grey, overrun
areas <span style="color:#b8a77a">sand</span>.</p>
<div id="controls"><label>vehicle <select id="vehicle">{options}</select></label>
<button id="play" type="button">play</button><input id="time" type="range" min="0" max="0" value="0">
<span id="clock">0.0 s</span>
<button id="zoom-in" type="button">+</button><button id="zoom-out" type="button">−</button><button id="reset" type="button">reset view</button></div>
<svg id="view" xmlns="http://www.w3.org/2000/svg" viewBox="{vx:.2} {vy:.2} {vw:.2} {vh:.2}" preserveAspectRatio="xMidYMid meet">
<g id="scene">{scene_svg}</g>
<g id="envelopes"></g><g id="hits"></g><g id="units"></g>
<g id="overlay"></g>
</svg>
<script id="drive-data" type="application/json">{data_json}</script>
{script}</body></html>
"##,
        title = esc(scene_file),
        path = esc(driven),
        kmh = speed * 3.6,
        vx = vb[0],
        vy = vb[1],
        vw = vb[2],
        vh = vb[3],
        scene_svg = scene_svg(scene, driven),
        script = viewer_script(vb),
    )
}

/// The ranking's table rows and the vehicle picker's options (vehicles with a drawing).
fn ranking_rows(entries: &[Entry], data: &[Value]) -> (String, String) {
    let mut rows = String::new();
    let mut options = String::new();
    for (i, e) in entries.iter().enumerate() {
        let verdict = e.verdict();
        let class = if verdict == "fits" {
            "fits"
        } else {
            "conflict"
        };
        let (t, b) = e
            .drive
            .as_ref()
            .ok()
            .and_then(|d| d.clearances.as_ref())
            .map_or((None, None), |c| c.least());
        let m = crate::drive_ranking::metres;
        rows += &format!(
            "<tr><td class=\"n\">{}</td><td>{}</td><td class=\"{class}\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td></tr>",
            i + 1,
            esc(&e.label),
            esc(&verdict),
            m(t),
            m(b),
            esc(&e.limit())
        );
        if !data[i].is_null() {
            options += &format!("<option value=\"{i}\">{}</option>", esc(&e.label));
        }
    }
    (rows, options)
}

/// The page's viewer: pan and zoom from the view box `vb`, a scale bar and north arrow, the
/// vehicle picker, the envelopes and conflicts, and the animation's clock.
fn viewer_script(vb: [f64; 4]) -> String {
    format!(
        r##"<script>
(function() {{
  var data = JSON.parse(document.getElementById('drive-data').textContent);
  var svg = document.getElementById('view');
  var NS = 'http://www.w3.org/2000/svg';
  var home = [{vx:.2}, {vy:.2}, {vw:.2}, {vh:.2}], vb = home.slice();
  var sel = document.getElementById('vehicle'), slider = document.getElementById('time');
  var clock = document.getElementById('clock'), timer = null;
  function el(name, attrs, parent) {{
    var e = document.createElementNS(NS, name);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }}
  function clear(id) {{ var g = document.getElementById(id); while (g.firstChild) g.removeChild(g.firstChild); return g; }}
  function nice(x) {{ var p = Math.pow(10, Math.floor(Math.log10(x))), m = x / p; return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p; }}
  function overlay() {{
    var g = clear('overlay'), px = vb[2] / Math.max(svg.clientWidth, 1);
    var len = nice(120 * px), x = vb[0] + 20 * px, y = vb[1] + vb[3] - 20 * px;
    el('rect', {{x: x - 6 * px, y: y - 26 * px, width: len + 12 * px, height: 34 * px, fill: 'rgba(255,255,255,.8)'}}, g);
    el('line', {{x1: x, y1: y, x2: x + len, y2: y, stroke: '#000', 'stroke-width': 3 * px}}, g);
    var t = el('text', {{x: x, y: y - 8 * px, 'font-size': 13 * px}}, g); t.textContent = len + ' m';
    var nx = vb[0] + vb[2] - 30 * px, ny = vb[1] + 20 * px;
    el('path', {{d: 'M' + nx + ',' + ny + ' l' + (-8 * px) + ',' + (28 * px) + ' l' + (8 * px) + ',' + (-8 * px) + ' l' + (8 * px) + ',' + (8 * px) + 'Z', fill: '#000'}}, g);
    var n = el('text', {{x: nx - 5 * px, y: ny + 44 * px, 'font-size': 14 * px}}, g); n.textContent = 'N';
  }}
  function setView() {{ svg.setAttribute('viewBox', vb.join(' ')); overlay(); }}
  function zoom(f, cx, cy) {{
    if (cx === undefined) {{ cx = vb[0] + vb[2] / 2; cy = vb[1] + vb[3] / 2; }}
    vb = [cx - (cx - vb[0]) * f, cy - (cy - vb[1]) * f, vb[2] * f, vb[3] * f]; setView();
  }}
  function toSvg(ev) {{
    var r = svg.getBoundingClientRect(), s = Math.max(vb[2] / r.width, vb[3] / r.height);
    return [vb[0] + vb[2] / 2 + (ev.clientX - r.left - r.width / 2) * s, vb[1] + vb[3] / 2 + (ev.clientY - r.top - r.height / 2) * s, s];
  }}
  svg.addEventListener('wheel', function(ev) {{ ev.preventDefault(); var p = toSvg(ev); zoom(ev.deltaY > 0 ? 1.2 : 1 / 1.2, p[0], p[1]); }}, {{passive: false}});
  var drag = null;
  svg.addEventListener('pointerdown', function(ev) {{ drag = toSvg(ev); svg.setPointerCapture(ev.pointerId); }});
  svg.addEventListener('pointermove', function(ev) {{
    if (!drag) return; var p = toSvg(ev);
    vb[0] -= p[0] - drag[0]; vb[1] -= p[1] - drag[1]; setView(); drag = toSvg(ev);
  }});
  svg.addEventListener('pointerup', function() {{ drag = null; }});
  document.getElementById('zoom-in').onclick = function() {{ zoom(1 / 1.5); }};
  document.getElementById('zoom-out').onclick = function() {{ zoom(1.5); }};
  document.getElementById('reset').onclick = function() {{ vb = home.slice(); setView(); }};
  function frame(i) {{
    var d = data[sel.value]; if (!d) return;
    var f = d.frames[Math.min(i, d.frames.length - 1)], g = clear('units');
    f.units.forEach(function(p) {{ el('polygon', {{points: p, 'class': 'unit'}}, g); }});
    clock.textContent = f.t.toFixed(1) + ' s';
  }}
  function show() {{
    var d = data[sel.value]; if (!d) return;
    var g = clear('envelopes'), h = clear('hits');
    d.tyres.forEach(function(p) {{ el('polyline', {{points: p, 'class': 'tyres'}}, g); }});
    d.bodies.forEach(function(p) {{ el('polyline', {{points: p, 'class': 'bodies'}}, g); }});
    d.conflicts.forEach(function(c) {{
      var m = el('circle', {{cx: c.x, cy: c.y, r: 0.6, 'class': 'hit'}}, h);
      el('title', {{}}, m).textContent = c.text;
    }});
    slider.max = d.frames.length - 1; slider.value = 0; frame(0);
  }}
  sel.onchange = show;
  slider.oninput = function() {{ frame(+slider.value); }};
  document.getElementById('play').onclick = function() {{
    if (timer) {{ clearInterval(timer); timer = null; return; }}
    timer = setInterval(function() {{
      var i = +slider.value + 1;
      if (i > +slider.max) {{ clearInterval(timer); timer = null; return; }}
      slider.value = i; frame(i);
    }}, {interval});
  }};
  setView(); show();
}})();
</script>
"##,
        vx = vb[0],
        vy = vb[1],
        vw = vb[2],
        vh = vb[3],
        interval = (FRAME * 1000.0) as u64,
    )
}
