//! Scenes: the GeoJSON reader's rules, and driving a scene checked against closed forms and
//! against the catalogue's PBS turn (docs/scenes.md).

use roadtrain::driver::ReferencePoint;
use roadtrain::manoeuvre::{self, overall_length};
use roadtrain::measure::assessment::placed;
use roadtrain::measure::clearance::KERB_HEIGHT;
use roadtrain::measure::{swept_path, Geometry, PlacedPath};
use roadtrain::scene::drive::{drive, DriveSpec};
use roadtrain::scene::projection::TangentPlane;
use roadtrain::scene::{geojson, Kind, Scene};
use roadtrain::sim::simulate;
use roadtrain::trajectory::StopReason;
use roadtrain::vehicle::{presets, Combination, Side};
use serde_json::json;

fn ems() -> Combination {
    presets::load(presets::DEFAULT).unwrap().unwrap()
}

/// Points of the PBS turn's path for the EMS: `entry` m straight east, a left arc of radius
/// `radius` through 90°, `exit` m north; every ~0.25 m; rotated by `rot` and moved to `at`.
fn turn_points(entry: f64, radius: f64, exit: f64, at: [f64; 2], rot: f64) -> Vec<[f64; 2]> {
    let mut p = Vec::new();
    let n = (entry / 0.25).ceil() as usize;
    for k in 0..n {
        p.push([k as f64 * entry / n as f64, 0.0]);
    }
    let m = (radius * std::f64::consts::FRAC_PI_2 / 0.25).ceil() as usize;
    for k in 0..m {
        let a = k as f64 / m as f64 * std::f64::consts::FRAC_PI_2;
        p.push([entry + radius * libm::sin(a), radius * (1.0 - libm::cos(a))]);
    }
    let n = (exit / 0.25).ceil() as usize;
    for k in 0..=n {
        p.push([entry + radius, radius + k as f64 * exit / n as f64]);
    }
    let (s, c) = libm::sincos(rot);
    p.into_iter()
        .map(|q| [at[0] + c * q[0] - s * q[1], at[1] + s * q[0] + c * q[1]])
        .collect()
}

/// A local-frame scene: the path `p1` and kerbs and obstacles as (kind, coordinates).
fn scene_text(path: &[[f64; 2]], features: &[(&str, serde_json::Value)]) -> String {
    let mut fs = vec![json!({
        "type": "Feature", "id": "p1",
        "properties": {"kind": "path"},
        "geometry": {"type": "LineString", "coordinates": path},
    })];
    for (k, (kind, geometry)) in features.iter().enumerate() {
        fs.push(json!({
            "type": "Feature", "id": format!("{kind}{k}"),
            "properties": {"kind": kind}, "geometry": geometry,
        }));
    }
    json!({"type": "FeatureCollection", "frame": "local", "features": fs}).to_string()
}

/// An arc of radius `r` about `centre` from angle a0 to a1 as a LineString, chords ≤ 5 cm.
fn arc(centre: [f64; 2], r: f64, a0: f64, a1: f64) -> serde_json::Value {
    let n = ((a1 - a0).abs() * r / 0.05).ceil() as usize;
    let pts: Vec<[f64; 2]> = (0..=n)
        .map(|k| {
            let a = a0 + (a1 - a0) * k as f64 / n as f64;
            [centre[0] + r * libm::cos(a), centre[1] + r * libm::sin(a)]
        })
        .collect();
    json!({"type": "LineString", "coordinates": pts})
}

fn spec(speed_kmh: f64) -> DriveSpec {
    DriveSpec {
        path: "p1".into(),
        speed: speed_kmh / 3.6,
        reference: ReferencePoint::OuterSteerTyreEdge { side: Side::Right },
        comfort: None,
        reverse: false,
    }
}

/// The EMS's PBS turn geometry: entry and exit as the manoeuvre's defaults.
fn pbs_lengths(c: &Combination) -> (f64, f64) {
    let l = overall_length(c);
    (l + 10.0, 3.0 * l)
}

#[test]
fn the_pbs_turn_as_a_scene_sweeps_the_path_of_the_manoeuvre() {
    let c = ems();
    let m = manoeuvre::find("pbs-low-speed-turn").unwrap();
    let run = m.prepare(&c, &m.values(&[]).unwrap()).unwrap();
    let t = simulate(&c, &run.inputs, &run.settings);
    let reference = swept_path(&Geometry::new(&c, &t), &placed(&run, &t).unwrap(), 1.0);
    // The same turn drawn as waypoints in a scene, rotated by 30° and moved away.
    let (entry, exit) = pbs_lengths(&c);
    let pts = turn_points(entry, 12.5, exit, [120.0, -40.0], 30f64.to_radians());
    let text = scene_text(&pts, &[]);
    let scene = geojson::read(&text, "turn.geojson").unwrap();
    let d = drive(&c, &scene, &spec(5.0)).unwrap();
    assert!(d.completed(), "{}", d.trajectory.stop);
    let placed = PlacedPath {
        path: &d.path,
        origin: d.placement.from,
    };
    let swept = swept_path(&Geometry::new(&c, &d.trajectory), &placed, 1.0);
    let diff = (swept.width - reference.width).abs();
    // The waypoint path rounds the curvature steps at the arc's ends over ±0.25 m: measured
    // 0.4 mm.
    assert!(
        diff < 2e-3,
        "scene LSSP {} m, manoeuvre {} m",
        swept.width,
        reference.width
    );
    assert!(reference.width > 5.0);
}

/// Distance from `c` to segment ab.
fn to_segment(c: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let t = (((c[0] - a[0]) * ab[0] + (c[1] - a[1]) * ab[1]) / (ab[0] * ab[0] + ab[1] * ab[1]))
        .clamp(0.0, 1.0);
    libm::hypot(c[0] - a[0] - t * ab[0], c[1] - a[1] - t * ab[1])
}

/// Least radial clearance of the EMS's tyre footprints to a circle of radius `r` about the
/// turn's centre (which lies outside every footprint), by elementary means: the distance from
/// the centre to each footprint's nearest edge, less r (negative: the depth inside).
fn radial_clearance(
    c: &Combination,
    d: &roadtrain::scene::drive::Drive,
    centre: [f64; 2],
    r: f64,
) -> f64 {
    let g = Geometry::new(c, &d.trajectory);
    let mut least = f64::INFINITY;
    for k in 0..g.len() {
        for (w, wheel) in c.wheels.iter().enumerate() {
            let (outer, inner) = g.tyre_edges(k, w);
            let mid = [0.5 * (outer[0] + inner[0]), 0.5 * (outer[1] + inner[1])];
            let axis = [outer[0] - inner[0], outer[1] - inner[1]];
            let half_w = 0.5 * libm::hypot(axis[0], axis[1]);
            let (ax, ay) = (axis[0] / (2.0 * half_w), axis[1] / (2.0 * half_w));
            let rr = c.axle_of(wheel).wheel.rolling_radius;
            let half_l = (2.0 * rr * KERB_HEIGHT - KERB_HEIGHT * KERB_HEIGHT).sqrt();
            let corners: Vec<[f64; 2]> = [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)]
                .iter()
                .map(|&(sl, sw)| {
                    d.placement.place([
                        mid[0] + sl * half_l * ay + sw * half_w * ax,
                        mid[1] - sl * half_l * ax + sw * half_w * ay,
                    ])
                })
                .collect();
            for i in 0..4 {
                least = least.min(to_segment(centre, corners[i], corners[(i + 1) % 4]) - r);
            }
        }
    }
    least
}

#[test]
fn an_inner_kerb_gives_the_clearance_of_the_swept_path_or_catches_the_trailer() {
    let c = ems();
    let (entry, exit) = pbs_lengths(&c);
    let pts = turn_points(entry, 12.5, exit, [0.0, 0.0], 0.0);
    // The turn's centre; the outer steer tyre edge runs at 12.5 m about it.
    let centre = [entry, 12.5];
    let quarter = arc(centre, 4.0, -std::f64::consts::FRAC_PI_2, 0.0);
    let text = scene_text(&pts, &[("kerb", quarter)]);
    let scene = geojson::read(&text, "wide.geojson").unwrap();
    let d = drive(&c, &scene, &spec(5.0)).unwrap();
    let cl = d.clearances.as_ref().expect("completed");
    assert!(cl.conflicts.is_empty(), "{:?}", cl.conflicts);
    let (tyres, _) = cl.least();
    let tyres = tyres.unwrap();
    let radial = radial_clearance(&c, &d, centre, 4.0);
    assert!(tyres > 0.5, "{tyres}");
    // The kerb is a polyline of 5 cm chords (sagitta 0.08 mm at 4 m).
    assert!(
        (tyres - radial).abs() < 2e-4,
        "clearance {tyres} m, radial {radial} m"
    );

    // A kerb 2.5 m further out: the rear of the combination cuts across it.
    let tight = arc(
        centre,
        6.5 + tyres.min(1.5),
        -std::f64::consts::FRAC_PI_2,
        0.0,
    );
    let text = scene_text(&pts, &[("kerb", tight)]);
    let scene = geojson::read(&text, "tight.geojson").unwrap();
    let d = drive(&c, &scene, &spec(5.0)).unwrap();
    let cl = d.clearances.as_ref().expect("completed");
    assert_eq!(d.fits(), Some(false));
    let deepest = cl
        .conflicts
        .iter()
        .filter(|k| k.part.starts_with("tyre"))
        .max_by(|a, b| a.depth.total_cmp(&b.depth))
        .unwrap();
    // The semitrailer's body overhangs the kerb too (the kerb does not allow overhang).
    assert!(cl
        .conflicts
        .iter()
        .any(|k| k.unit == "semitrailer" && k.part == "body left side"));
    // Off-tracking puts the semitrailer's rearmost axles innermost, on the inside (left).
    assert_eq!(deepest.unit, "semitrailer", "{deepest:?}");
    assert!(deepest.part.starts_with("tyre semitrailer_a") && deepest.part.ends_with("_l"));
    let radial = radial_clearance(&c, &d, centre, 6.5 + tyres.min(1.5));
    // Depth sought along the edges every 5 cm, the kerb's 5 cm chords: both below 0.1 mm.
    assert!(
        (deepest.depth + radial).abs() < 2e-4,
        "depth {} vs {radial}",
        deepest.depth
    );
    assert_eq!(deepest.kind, Kind::Kerb);
    // Where: on the arc or just after it, by station along the path.
    let arc_end = entry + 12.5 * std::f64::consts::FRAC_PI_2;
    assert!(
        deepest.station > entry && deepest.station < arc_end + 10.0,
        "{}",
        deepest.station
    );
}

#[test]
fn a_mirrored_scene_gives_mirrored_clearances() {
    let c = ems();
    let (entry, exit) = pbs_lengths(&c);
    let pts = turn_points(entry, 12.5, exit, [10.0, 5.0], 0.0);
    let pole = json!({"type": "Polygon", "coordinates": [[
        [entry + 20.0, 4.0], [entry + 20.3, 4.0], [entry + 20.3, 4.3], [entry + 20.0, 4.3], [entry + 20.0, 4.0]
    ]]});
    // An inner kerb the semitrailer cuts across, and a pole the truck's body passes near.
    let kerb = arc([10.0 + entry, 17.5], 7.0, -std::f64::consts::FRAC_PI_2, 0.0);
    let text = scene_text(&pts, &[("kerb", kerb), ("obstacle", pole)]);
    let scene = geojson::read(&text, "s.geojson").unwrap();
    let mirrored = scene.mirrored();
    let left = drive(&c, &scene, &spec(8.0)).unwrap();
    let mut right_spec = spec(8.0);
    right_spec.reference = ReferencePoint::OuterSteerTyreEdge { side: Side::Left };
    let right = drive(&c, &mirrored, &right_spec).unwrap();
    let (l, r) = (left.clearances.unwrap(), right.clearances.unwrap());
    for (a, b) in l.units.iter().zip(&r.units) {
        for (x, y) in [(&a.tyres, &b.tyres), (&a.body, &b.body)] {
            let (x, y) = (x.as_ref().unwrap(), y.as_ref().unwrap());
            assert!((x.clearance - y.clearance).abs() < 1e-6, "{x:?} vs {y:?}");
            assert_eq!(x.feature, y.feature);
            assert!((x.at[1] + y.at[1]).abs() < 1e-5 && (x.at[0] - y.at[0]).abs() < 1e-5);
        }
    }
    assert!(!l.conflicts.is_empty());
    assert_eq!(l.conflicts.len(), r.conflicts.len());
    for (a, b) in l.conflicts.iter().zip(&r.conflicts) {
        assert_eq!(a.unit, b.unit);
        let mirror = a
            .part
            .replace("_l", "_R")
            .replace("_r", "_l")
            .replace("_R", "_r")
            .replace("left", "RIGHT")
            .replace("right", "left")
            .replace("RIGHT", "right");
        assert_eq!(mirror, b.part);
        assert!((a.depth - b.depth).abs() < 1e-6, "{a:?} vs {b:?}");
        assert!((a.station - b.station).abs() < 1e-5);
    }
}

/// `scene` written in WGS84 about a point in Stuttgart.
fn to_wgs84(text: &str, plane: &TangentPlane) -> String {
    let mut doc: serde_json::Value = serde_json::from_str(text).unwrap();
    doc.as_object_mut().unwrap().remove("frame");
    fn walk(v: &mut serde_json::Value, plane: &TangentPlane) {
        match v {
            serde_json::Value::Array(a) if a.len() == 2 && a.iter().all(|x| x.is_f64()) => {
                let (lon, lat) = plane.unproject(a[0].as_f64().unwrap(), a[1].as_f64().unwrap());
                *v = json!([lon, lat]);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(|x| walk(x, plane)),
            _ => {}
        }
    }
    for f in doc["features"].as_array_mut().unwrap() {
        walk(&mut f["geometry"]["coordinates"], plane);
    }
    doc.to_string()
}

#[test]
fn wgs84_and_local_versions_of_a_scene_agree() {
    let c = ems();
    let (entry, exit) = pbs_lengths(&c);
    let pts = turn_points(entry, 12.5, exit, [-60.0, -20.0], 0.4);
    let kerb = json!({"type": "LineString", "coordinates": turn_points(entry, 7.0, exit, [-60.0, -14.5], 0.4)});
    let text = scene_text(&pts, &[("kerb", kerb)]);
    let local = geojson::read(&text, "local.geojson").unwrap();
    let plane = TangentPlane::at((9.18, 48.78));
    let wgs = geojson::read(&to_wgs84(&text, &plane), "wgs84.geojson").unwrap();
    assert!(matches!(wgs.frame, roadtrain::scene::Frame::Wgs84 { .. }));
    let a = drive(&c, &local, &spec(5.0)).unwrap().clearances.unwrap();
    let b = drive(&c, &wgs, &spec(5.0)).unwrap().clearances.unwrap();
    let (ta, tb) = (a.least().0.unwrap(), b.least().0.unwrap());
    // The WGS84 scene is projected about its own centre, so its frame is the local one moved:
    // the vehicle sees the same geometry to the projection's error.
    // Measured 1e-10 m; the projection's distortion over this 150 m scene is below 2e-6 m.
    assert!((ta - tb).abs() < 1e-5, "local {ta} m, WGS84 {tb} m");
}

fn read_err(features: serde_json::Value) -> String {
    let doc = json!({"type": "FeatureCollection", "frame": "local", "features": features});
    geojson::read(&doc.to_string(), "bad.geojson")
        .unwrap_err()
        .to_string()
}

#[test]
fn a_crs_that_names_nothing_is_refused() {
    // `crs: [1, 2]` was read as metres.
    let doc = json!({"type": "FeatureCollection", "crs": [1, 2], "features": [
        {"type": "Feature", "id": "p", "properties": {"kind": "path"},
         "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [50.0, 0.0]]}}]});
    let e = geojson::read(&doc.to_string(), "crs.geojson")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("crs.geojson") && e.contains("`crs`") && e.contains("not a named CRS"),
        "{e}"
    );
}

#[test]
fn broken_scenes_are_named_errors() {
    let e = read_err(
        json!([{"type": "Feature", "id": "island", "properties": {"kind": "obstacle"},
        "geometry": {"type": "Polygon", "coordinates": [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]]}}]),
    );
    assert!(
        e.contains("bad.geojson") && e.contains("feature 0 (`island`)") && e.contains("unclosed"),
        "{e}"
    );
    let e = read_err(
        json!([{"type": "Feature", "properties": {"kind": "path", "id": "loop"},
        "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [5.0, -5.0]]}}]),
    );
    assert!(e.contains("`loop`") && e.contains("crosses itself"), "{e}");
    let e = read_err(json!([{"type": "Feature", "properties": {"kind": "kurb"},
        "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [1.0, 0.0]]}}]));
    assert!(
        e.contains("feature 0") && e.contains("unknown kind `kurb`") && e.contains("`kerb`"),
        "{e}"
    );
    let e = read_err(json!([{"type": "Feature", "properties": {"kind": "path"},
        "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [1.0, 0.0]]}}]));
    assert!(e.contains("a path needs an `id`"), "{e}");
    let e = read_err(
        json!([{"type": "Feature", "id": "pole", "properties": {"kind": "obstacle"},
        "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [1.0, 0.0]]}}]),
    );
    assert!(e.contains("`pole`") && e.contains("Polygon"), "{e}");
    let e = read_err(
        json!([{"type": "Feature", "id": "bow", "properties": {"kind": "overrun"},
        "geometry": {"type": "Polygon", "coordinates": [[[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0], [0.0, 0.0]]]}}]),
    );
    assert!(
        e.contains("`bow`") && e.contains("self-intersection"),
        "{e}"
    );
    // Metres without "frame": "local" are not longitudes.
    let doc = json!({"type": "FeatureCollection", "features": [{"type": "Feature", "id": "k",
        "properties": {"kind": "kerb"}, "geometry": {"type": "LineString", "coordinates": [[0.0, 0.0], [500.0, 0.0]]}}]});
    let e = geojson::read(&doc.to_string(), "m.geojson")
        .unwrap_err()
        .to_string();
    assert!(e.contains("\"frame\": \"local\""), "{e}");
    assert!(geojson::read("{", "x.geojson")
        .unwrap_err()
        .to_string()
        .contains("x.geojson: not JSON"));
    // A path shorter than the vehicle.
    let short = scene_text(&[[0.0, 0.0], [10.0, 0.0]], &[]);
    let scene: Scene = geojson::read(&short, "short.geojson").unwrap();
    let e = drive(&ems(), &scene, &spec(5.0)).unwrap_err().to_string();
    assert!(e.contains("path `p1` is 10.0 m long, shorter than"), "{e}");
    let e = drive(
        &ems(),
        &scene,
        &DriveSpec {
            path: "p9".into(),
            ..spec(5.0)
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no path `p9`") && e.contains("p1"), "{e}");
}

fn shipped(name: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenes")
            .join(name),
    )
    .unwrap()
}

#[test]
fn the_geojson_and_opendrive_t_junctions_give_the_same_clearances() {
    let c = ems();
    let gj = geojson::read(&shipped("t-junction.geojson"), "t-junction.geojson").unwrap();
    let xodr_text = shipped("t-junction.xodr");
    // Kerbs only: the GeoJSON scene's signpost has no counterpart in the OpenDRIVE network.
    let gj = Scene {
        obstacles: Vec::new(),
        ..gj
    };
    for (id, from, to) in [
        ("right-turn", (90.0, 1.75), (1.75, 90.0)),
        ("left-turn", (-90.0, -1.75), (1.75, 90.0)),
    ] {
        let od =
            roadtrain::scene::opendrive::read(&xodr_text, "t-junction.xodr", id, from, to).unwrap();
        // Where the network stops (x = ±90 m, y = 90 m) the road goes on: no kerb there.
        for k in &od.kerbs {
            for l in k.line.lines() {
                let across_end = (l.start.x.abs() - 90.0).abs() < 0.01
                    && (l.end.x.abs() - 90.0).abs() < 0.01
                    && (l.start.y - l.end.y).abs() > 1.0;
                assert!(
                    !across_end,
                    "{}: a kerb across the open end at {:?}",
                    k.id, l
                );
            }
        }
        let mut s = spec(10.0);
        s.path = id.into();
        s.reference = ReferencePoint::SteerAxleCentre;
        let g = drive(&c, &gj, &s).unwrap().clearances.unwrap().least();
        let o = drive(&c, &od, &s).unwrap().clearances.unwrap().least();
        // Measured: tyres within 1.7 mm, bodies within 10.5 mm.
        for (x, y, what) in [(g.0, o.0, "tyres"), (g.1, o.1, "body")] {
            let (x, y) = (x.unwrap(), y.unwrap());
            assert!(
                (x - y).abs() < 0.02,
                "{id}, {what}: GeoJSON {x} m, OpenDRIVE {y} m"
            );
        }
    }
}

/// The shipped T-junction with one more road: one lane `name` (`id`) of `length` [m] from
/// (0, `y`) heading east, its plan-view `geometry` element as written in the file.
fn with_road(name: &str, id: u32, y: f64, length: f64, geometry: &str) -> String {
    let extra = format!(
        r#"<road name="{name}" length="{length}" id="{id}" junction="-1">
    <planView><geometry s="0" x="0" y="{y}" hdg="0" length="{length}">{geometry}</geometry></planView>
    <lanes><laneSection s="0">
      <left><lane id="1" type="driving" level="false"><width sOffset="0" a="3.5" b="0" c="0" d="0"/></lane></left>
      <center><lane id="0" type="none" level="false"/></center>
    </laneSection></lanes>
  </road>
  <road name="west arm""#
    );
    shipped("t-junction.xodr").replacen(r#"<road name="west arm""#, &extra, 1)
}

#[test]
fn a_lane_that_loops_over_itself_is_refused_before_any_geometry() {
    // A 5 km road coiled on a 10 m circle (80 turns): the union of its lane's strip, with its
    // thousands of crossings, took over 2 minutes and 6 GB (a fuzzed file); the reader now
    // refuses the lane before any geometry is built.
    let text = with_road("coil", 91, -60.0, 5000.0, r#"<arc curvature="0.1"/>"#);
    let e = roadtrain::scene::opendrive::read(&text, "coil.xodr", "r", (90.0, 1.75), (1.75, 90.0))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("coil.xodr: a driving lane from (") && e.contains("crosses itself"),
        "{e}"
    );
}

#[test]
fn broken_opendrive_scenes_are_named_errors() {
    let read = |t: &str| {
        roadtrain::scene::opendrive::read(t, "bad.xodr", "r", (0.0, 0.0), (10.0, 0.0))
            .unwrap_err()
            .to_string()
    };
    let e = read("<OpenDRIVE><road");
    assert!(e.starts_with("bad.xodr: ") && e.contains("XML"), "{e}");
    let e = read("<OpenDRIVE><header/></OpenDRIVE>");
    assert!(e.starts_with("bad.xodr: "), "{e}");
    // A route against the traffic of a one-way network has no way.
    let e = roadtrain::scene::opendrive::read(
        &shipped("t-junction.xodr"),
        "t.xodr",
        "r",
        (1.75, 80.0),
        (1.75, 30.0),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no route from (1.75, 80) to (1.75, 30)"), "{e}");
    // A service road whose curvature is not a number is left out — and the scene says so
    // (the importer's warnings were discarded).
    let text = with_road("service", 90, -40.0, 50.0, r#"<arc curvature="NaN"/>"#);
    let scene =
        roadtrain::scene::opendrive::read(&text, "service.xodr", "r", (90.0, 1.75), (1.75, 90.0))
            .unwrap();
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.starts_with("service.xodr: ")),
        "{:?}",
        scene.warnings
    );
    let plain = roadtrain::scene::opendrive::read(
        &shipped("t-junction.xodr"),
        "t.xodr",
        "r",
        (90.0, 1.75),
        (1.75, 90.0),
    )
    .unwrap();
    assert!(plain.warnings.is_empty(), "{:?}", plain.warnings);
    // The same service road drawn properly, 40 m south and unconnected: its edges are not in
    // the way (they gave "36.02 m into road edge 0").
    let text = with_road("service", 90, -40.0, 50.0, "<line/>");
    let with = roadtrain::scene::opendrive::read(&text, "s.xodr", "r", (90.0, 1.75), (1.75, 90.0))
        .unwrap();
    let mut s = spec(10.0);
    s.path = "r".into();
    let c = ems();
    let a = drive(&c, &plain, &s).unwrap();
    let b = drive(&c, &with, &s).unwrap();
    assert_eq!(a.fits(), b.fits());
    // The same to rounding (the network's edges are traced in another order: 2e-15 m).
    let (a, b) = (a.clearances.unwrap().least(), b.clearances.unwrap().least());
    for (x, y) in [(a.0, b.0), (a.1, b.1)] {
        assert!(
            (x.unwrap() - y.unwrap()).abs() < 1e-9,
            "{a:?} against {b:?}"
        );
    }
}

#[test]
fn a_comfortable_driver_slows_for_the_curve_at_the_limits_asked() {
    let c = ems();
    let scene = geojson::read(&shipped("t-junction.geojson"), "t-junction.geojson").unwrap();
    let mut s = spec(40.0);
    s.path = "right-turn-wide".into();
    s.reference = ReferencePoint::SteerAxleCentre;
    // At 40 km/h all the way the EMS runs wide into the far corner.
    let fast = drive(&c, &scene, &s).unwrap();
    assert_eq!(fast.fits(), Some(false));
    s.comfort = Some(roadtrain::scene::drive::Comfort {
        lateral: 1.5,
        deceleration: 1.0,
    });
    let d = drive(&c, &scene, &s).unwrap();
    assert!(d.completed());
    assert_eq!(
        d.fits(),
        Some(true),
        "{:?}",
        d.clearances.as_ref().unwrap().conflicts
    );
    let t = &d.trajectory;
    let (time, v, station) = (
        t.get("t_s"),
        t.get("unit0_vx_m_s"),
        t.get("driver_station_m"),
    );
    // The arc of the wide turn: radius 16.5 m from station 74.5 m (the straight from x = 90
    // to the corner's centre at x = 15.5) for a quarter turn.
    let (arc_start, radius) = (74.5, 16.5);
    let arc_end = arc_start + radius * std::f64::consts::FRAC_PI_2;
    let want = (1.5f64 * radius).sqrt();
    let worst = (0..t.samples)
        .filter(|&k| station[k] > arc_start + 5.0 && station[k] < arc_end - 5.0)
        .map(|k| (v[k] / want - 1.0).abs())
        .fold(0.0f64, f64::max);
    for k in 0..t.samples {
        if station[k] > arc_start + 5.0 && station[k] < arc_end - 5.0 {
            assert!(
                (v[k] - want).abs() < 0.03 * want,
                "{} m/s at {} m, want {want}",
                v[k],
                station[k]
            );
        }
    }
    // Braking before it: the mean deceleration from 30 km/h down to the curve's speed.
    let first = (0..t.samples).find(|&k| v[k] < 30.0 / 3.6 - 0.1).unwrap();
    let last = (0..t.samples).find(|&k| v[k] < want + 0.1).unwrap();
    let mean = (v[first] - v[last]) / (time[last] - time[first]);
    eprintln!(
        "comfort: within {:.1} % of {want:.2} m/s on the arc, braking at a mean {mean:.3} m/s²",
        100.0 * worst
    );
    assert!((mean - 1.0).abs() < 0.1, "mean deceleration {mean} m/s²");
}

/// Backing on an OpenDRIVE network: along the straight through-route the EMS backs its
/// semitrailer's axle along the lane centre and fits; around the junction's right turn (the
/// lane centre on R = 13.75 m straight out of the straights, a curvature step) it folds
/// its drawbar, and the drive says it did not complete instead of giving a verdict.
#[test]
fn the_ems_backs_along_an_opendrive_lane_and_a_fold_has_no_verdict() {
    let text = shipped("t-junction.xodr");
    let backing = |from: (f64, f64), to: (f64, f64)| {
        let scene =
            roadtrain::scene::opendrive::read(&text, "t-junction.xodr", "back", from, to).unwrap();
        let spec = DriveSpec {
            path: "back".into(),
            speed: 5.0 / 3.6,
            reference: ReferencePoint::SteerAxleCentre,
            comfort: None,
            reverse: true,
        };
        drive(&ems(), &scene, &spec).unwrap()
    };
    let d = backing((90.0, 1.75), (-90.0, 1.75));
    assert!(d.completed(), "{}", d.trajectory.stop);
    assert_eq!(d.fits(), Some(true));
    let r = d.reversing.as_ref().expect("reversing measures");
    let least = d.clearances.as_ref().unwrap().least();
    eprintln!(
        "OpenDRIVE, backing straight through: within {:.4} m of the lane centre, least clearance tyres {:.2} m, body {:.2} m",
        r.tracking_error,
        least.0.unwrap(),
        least.1.unwrap()
    );
    assert!(r.tracking_error < 0.01);
    let d = backing((90.0, 1.75), (1.75, 90.0));
    eprintln!(
        "OpenDRIVE, backing round the right turn: {}",
        d.trajectory.stop
    );
    assert!(!d.completed());
    assert!(matches!(
        d.trajectory.stop,
        StopReason::Jackknife { .. } | StopReason::TrailerSwing { .. }
    ));
    assert_eq!(d.fits(), None);
    assert!(d.reversing.is_none());
}

/// Backing into the loading dock (`roadtrain drive … --reverse`): the EMS backs around the
/// curve into the free bay between the parked semitrailers without a conflict, its
/// semitrailer's axle within 0.2 m of the path, and ends close to the dock face.
#[test]
fn the_ems_backs_into_the_loading_dock_without_a_conflict() {
    let scene = geojson::read(&shipped("loading-dock.geojson"), "loading-dock.geojson").unwrap();
    let spec = DriveSpec {
        path: "reverse-into-bay".into(),
        speed: 5.0 / 3.6,
        reference: ReferencePoint::SteerAxleCentre,
        comfort: None,
        reverse: true,
    };
    let d = drive(&ems(), &scene, &spec).unwrap();
    assert!(d.completed(), "{}", d.trajectory.stop);
    assert_eq!(d.fits(), Some(true));
    let c = d.clearances.as_ref().unwrap();
    let dock = c
        .units
        .iter()
        .filter_map(|u| u.body.as_ref())
        .filter(|n| n.feature == "dock-building")
        .map(|n| n.clearance)
        .fold(f64::INFINITY, f64::min);
    let error = d
        .trajectory
        .get("driver_lateral_error_m")
        .iter()
        .fold(0.0f64, |m, e| m.max(e.abs()));
    eprintln!("loading dock: rear axle within {error:.3} m of the path, semitrailer {dock:.2} m short of the dock face");
    assert!(error < 0.2 && dock > 0.0 && dock < 1.0, "{error} {dock}");
    // The reversing measures: the same tracking error over the backing samples, every hinge
    // short of its jackknife limit, some steering done.
    let r = d.reversing.as_ref().expect("reversing measures");
    eprintln!(
        "loading dock: least margin to a jackknife limit {:.1}°, steer travel {:.2} rad, peak steer {:.1}°",
        r.least_margin().to_degrees(),
        r.steer_travel,
        r.peak_steer.to_degrees()
    );
    assert_eq!(r.tracking_error, error);
    assert_eq!(r.articulation.len(), 2);
    assert!(r.least_margin() > 0.0 && r.steer_travel > 2.0 * r.peak_steer);
    // Slowing for curves does not apply backwards.
    let e = drive(
        &ems(),
        &scene,
        &DriveSpec {
            comfort: Some(roadtrain::scene::drive::Comfort {
                lateral: 1.0,
                deceleration: 1.0,
            }),
            ..spec
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("reversing"), "{e}");
}

/// A straight 7 m road along y = 0 (kerbs at y = ±3.5), driven 120 m east by the EMS, with
/// `extra` features beside it.
fn straight_road(extra: &[serde_json::Value]) -> Scene {
    let path: Vec<[f64; 2]> = (0..=120).map(|k| [k as f64, 0.0]).collect();
    let mut fs = vec![
        json!({"type": "Feature", "id": "p1", "properties": {"kind": "path"},
               "geometry": {"type": "LineString", "coordinates": path}}),
        json!({"type": "Feature", "id": "south", "properties": {"kind": "kerb", "road_side": "left"},
               "geometry": {"type": "LineString", "coordinates": [[-60.0, -3.5], [200.0, -3.5]]}}),
        json!({"type": "Feature", "id": "north", "properties": {"kind": "kerb", "road_side": "right"},
               "geometry": {"type": "LineString", "coordinates": [[-60.0, 3.5], [200.0, 3.5]]}}),
    ];
    fs.extend(extra.iter().cloned());
    let text = json!({"type": "FeatureCollection", "frame": "local", "features": fs}).to_string();
    geojson::read(&text, "straight.geojson").unwrap()
}

/// A kerb from `a` to `b` with the road on `side` (looking along it).
fn kerb_feature(id: &str, a: [f64; 2], b: [f64; 2], side: Option<&str>) -> serde_json::Value {
    let mut props = json!({"kind": "kerb"});
    if let Some(s) = side {
        props["road_side"] = json!(s);
    }
    json!({"type": "Feature", "id": id, "properties": props,
           "geometry": {"type": "LineString", "coordinates": [a, b]}})
}

#[test]
fn a_separate_road_far_away_does_not_change_the_verdict() {
    let c = ems();
    let mut s = spec(10.0);
    s.reference = ReferencePoint::SteerAxleCentre;
    let alone = drive(&c, &straight_road(&[]), &s).unwrap();
    let (tyres, body) = alone.clearances.as_ref().unwrap().least();
    assert_eq!(alone.fits(), Some(true), "{:?}", alone.clearances);
    // A second road 20–27 m north, its kerbs' road sides facing into it: the driven road lies
    // on their far side, but the vehicle never crosses them. (Before, "21.27 m into kerb s2".)
    let far = [
        kerb_feature("s2", [-60.0, 20.0], [200.0, 20.0], Some("left")),
        kerb_feature("n2", [-60.0, 27.0], [200.0, 27.0], Some("right")),
        // A service road's edge 40 m south, drawn the other way, and an island beyond it.
        kerb_feature("service", [200.0, -40.0], [-60.0, -40.0], Some("right")),
        json!({"type": "Feature", "id": "island", "properties": {"kind": "obstacle"},
               "geometry": {"type": "Polygon", "coordinates": [[[50.0, -60.0], [60.0, -60.0], [60.0, -50.0], [50.0, -60.0]]]}}),
    ];
    let with = drive(&c, &straight_road(&far), &s).unwrap();
    assert_eq!(
        with.fits(),
        Some(true),
        "{:?}",
        with.clearances.as_ref().unwrap().conflicts
    );
    assert_eq!(with.clearances.as_ref().unwrap().least(), (tyres, body));
    // Moving any feature of the far road still farther away never changes the verdict or the
    // clearances (a property over offsets from 5 m to 1 km).
    for offset in [5.0, 30.0, 200.0, 1000.0] {
        let moved = [
            kerb_feature(
                "s2",
                [-60.0, 20.0 + offset],
                [200.0, 20.0 + offset],
                Some("left"),
            ),
            kerb_feature(
                "n2",
                [-60.0, 27.0 + offset],
                [200.0, 27.0 + offset],
                Some("right"),
            ),
            kerb_feature(
                "service",
                [200.0, -40.0 - offset],
                [-60.0, -40.0 - offset],
                Some("right"),
            ),
        ];
        let d = drive(&c, &straight_road(&moved), &s).unwrap();
        assert_eq!(d.fits(), Some(true));
        assert_eq!(
            d.clearances.unwrap().least(),
            (tyres, body),
            "offset {offset}"
        );
    }
}

#[test]
fn a_kerb_crossed_and_driven_over_stays_a_conflict_while_beyond() {
    let c = ems();
    let mut s = spec(10.0);
    s.reference = ReferencePoint::SteerAxleCentre;
    // A kerb coming down across the lane's left half, from y = 2 at x = 30 to y = 0.5 at
    // x = 50, then along y = 0.5 (road side south): the left tyres (y ≈ +1) cross it near
    // x = 42 and then run wholly beyond it, touching it no more, to the end of the run.
    let ledge = json!({"type": "Feature", "id": "ledge", "properties": {"kind": "kerb", "road_side": "right"},
        "geometry": {"type": "LineString", "coordinates": [[30.0, 2.0], [50.0, 0.5], [200.0, 0.5]]}});
    let d = drive(&c, &straight_road(&[ledge]), &s).unwrap();
    let end = d.trajectory.stop_time;
    let cl = d.clearances.unwrap();
    let side = |part: &str| part.rsplit('_').next().unwrap().chars().next().unwrap();
    let left: Vec<_> = cl
        .conflicts
        .iter()
        .filter(|x| x.feature == "ledge" && x.part.starts_with("tyre") && side(&x.part) == 'l')
        .collect();
    // Every left tyre of every unit is in conflict from its crossing to the end.
    let left_wheels = c.wheels.iter().filter(|w| side(&w.name) == 'l').count();
    assert_eq!(left.len(), left_wheels, "{:?}", cl.conflicts);
    for x in &left {
        assert!(end - x.end_time < 0.05, "{x:?}: ends at {end}");
        assert!(x.depth > 0.2 && x.depth < 1.0, "{x:?}");
    }
    // The right tyres (y ≈ −1) stay on the road side.
    assert!(!cl
        .conflicts
        .iter()
        .any(|x| x.part.starts_with("tyre") && side(&x.part) == 'r'));
}

#[test]
fn a_corner_drawn_with_few_points_is_driven_through_them_or_reported_off_the_drawn_path() {
    let c = ems();
    // A 90° corner drawn with three points, and again with points every 20 m: the path driven
    // passes through every point (the smoothed polyline of before passed 21.5 m and 5.3 m
    // from the corner point and ended metres from the drawn end), and the run reports how far
    // it left the drawing — beyond the tolerance, "off the drawn path", never "fits".
    for (pts, label) in [
        (vec![[-80.0, 0.0], [0.0, 0.0], [0.0, 80.0]], "three points"),
        (
            (0..=8)
                .map(|k| {
                    if k <= 4 {
                        [-80.0 + 20.0 * k as f64, 0.0]
                    } else {
                        [0.0, 20.0 * (k - 4) as f64]
                    }
                })
                .collect(),
            "every 20 m",
        ),
    ] {
        let scene = geojson::read(&scene_text(&pts, &[]), "corner.geojson").unwrap();
        let d = drive(&c, &scene, &spec(10.0)).unwrap();
        let x = d.departure.expect("a forward drive has a departure");
        assert!(!x.followed() && x.distance > 1.0, "{label}: {x:?}");
        assert!((x.station - 80.0).abs() < 30.0, "{label}: {x:?}");
        assert_eq!(d.fits(), Some(false), "{label}");
        // The driver's path goes through the drawn points and ends at the drawn end.
        // (The driver's path is in the driver's frame, whose origin is the path's start.)
        let driver_frame = roadtrain::measure::clearance::Placement {
            from: [0.0, 0.0],
            ..d.placement
        };
        let placed = |s: f64| {
            let q = d.path.at(s);
            driver_frame.place([q.x, q.y])
        };
        for p in &pts {
            let nearest = (0..=4000)
                .map(|k| {
                    let q = placed(d.path.length() * k as f64 / 4000.0);
                    libm::hypot(q[0] - p[0], q[1] - p[1])
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 0.05,
                "{label}: {p:?} is {nearest} m from the path driven"
            );
        }
        let end = placed(d.path.length());
        assert!(
            libm::hypot(end[0] - 0.0, end[1] - 80.0) < 1e-6,
            "{label}: ends at {end:?}"
        );
    }
    // The same corner drawn as a 15 m radius with points every metre is followed (the
    // reference point within the tolerance all the way) and the verdict is the clearances'.
    let mut pts: Vec<[f64; 2]> = (0..=65).map(|k| [-80.0 + k as f64, 0.0]).collect();
    for k in 1..=24 {
        let a = k as f64 / 24.0 * std::f64::consts::FRAC_PI_2;
        pts.push([-15.0 + 15.0 * libm::sin(a), 15.0 * (1.0 - libm::cos(a))]);
    }
    pts.extend((16..=80).map(|k| [0.0, k as f64]));
    let scene = geojson::read(&scene_text(&pts, &[]), "corner.geojson").unwrap();
    let d = drive(&c, &scene, &spec(10.0)).unwrap();
    let x = d.departure.unwrap();
    assert!(x.followed(), "{x:?}");
    assert_eq!(d.fits(), Some(true));
}

#[test]
fn the_t_junction_gives_the_same_verdict_anywhere_on_earth() {
    let c = ems();
    let text = shipped("t-junction.geojson");
    let local = geojson::read(&text, "t-junction.geojson").unwrap();
    let mut s = spec(10.0);
    s.path = "right-turn-wide".into();
    let base = drive(&c, &local, &s).unwrap();
    let base_least = base.clearances.as_ref().unwrap().least();
    // Across the antimeridian (its points on both sides of 180°), in the southern and western
    // hemispheres, just inside the polar limit, and on the equator at the prime meridian.
    for at in [
        (180.0, 30.0),
        (-179.9995, -45.0),
        (-70.65, -33.45),
        (12.0, 89.3),
        (0.0, 0.0),
    ] {
        let plane = TangentPlane::at(at);
        let wgs_text = to_wgs84(&text, &plane);
        let wgs = geojson::read(&wgs_text, "t-junction-wgs84.geojson")
            .unwrap_or_else(|e| panic!("{at:?}: {e}"));
        let roadtrain::scene::Frame::Wgs84 { origin } = wgs.frame else {
            panic!("{at:?}: not read as WGS84")
        };
        let d = drive(&c, &wgs, &s).unwrap();
        assert_eq!(d.fits(), base.fits(), "{at:?}");
        let least = d.clearances.as_ref().unwrap().least();
        for (a, b) in [(least.0, base_least.0), (least.1, base_least.1)] {
            let (a, b) = (a.unwrap(), b.unwrap());
            assert!(
                (a - b).abs() < 1e-3,
                "{at:?}: {a} m against {b} m in the local frame"
            );
        }
        // Every point written back (nearest approaches, the scene's own corners) is valid
        // WGS84 and lands where it came from.
        let back = TangentPlane::at(origin);
        for u in &d.clearances.as_ref().unwrap().units {
            for n in [&u.tyres, &u.body].into_iter().flatten() {
                let (lon, lat) = back.unproject(n.at[0], n.at[1]);
                assert!(
                    (-180.0..180.0).contains(&lon) && lat.abs() <= 90.0,
                    "{at:?}: {lon} {lat}"
                );
                let (e, nn) = back.project(lon, lat);
                assert!((e - n.at[0]).abs() < 1e-6 && (nn - n.at[1]).abs() < 1e-6);
            }
        }
    }
    // Beyond the polar limit: refused, naming the rule.
    let polar = to_wgs84(&text, &TangentPlane::at((0.0, 89.9)));
    let e = geojson::read(&polar, "polar.geojson")
        .unwrap_err()
        .to_string();
    assert!(e.contains("polar.geojson") && e.contains("89.5"), "{e}");
}

#[test]
fn scene_sizes_are_bounded_before_any_work_and_many_features_are_indexed() {
    use roadtrain::scene::{MAX_FEATURES, MAX_FEATURE_VERTICES};
    let pole = |k: usize, x: f64, y: f64| {
        json!({"type": "Feature", "id": format!("pole{k}"), "properties": {"kind": "obstacle"},
               "geometry": {"type": "Polygon", "coordinates": [[[x, y], [x + 0.3, y], [x + 0.3, y + 0.3], [x, y + 0.3], [x, y]]]}})
    };
    // One feature too many: refused at once, naming the bound.
    let too_many: Vec<_> = (0..=MAX_FEATURES)
        .map(|k| pole(k, 0.0, 10.0 + k as f64))
        .collect();
    let text =
        json!({"type": "FeatureCollection", "frame": "local", "features": too_many}).to_string();
    let e = geojson::read(&text, "many.geojson")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("many.geojson") && e.contains(&MAX_FEATURES.to_string()),
        "{e}"
    );
    // A path of one vertex too many: refused before its self-intersection test (which is
    // O(n log n) now; it was O(n²) and ran first, a minute for 2 × 10⁵ points).
    let long: Vec<[f64; 2]> = (0..=MAX_FEATURE_VERTICES)
        .map(|k| [k as f64 * 0.1, 0.0])
        .collect();
    let text = scene_text(&long, &[]);
    let e = geojson::read(&text, "long.geojson")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("feature 0 (`p1`)") && e.contains("at most 100000"),
        "{e}"
    );
    // A path that folds back across itself far from its start is found by the indexed test.
    let mut folded: Vec<[f64; 2]> = (0..2000).map(|k| [k as f64 * 0.05, 0.0]).collect();
    folded.extend([[100.0, 5.0], [50.0, 5.0], [50.0, -5.0]]);
    let e = geojson::read(&scene_text(&folded, &[]), "folded.geojson")
        .unwrap_err()
        .to_string();
    assert!(e.contains("crosses itself (segments 999 and 2001)"), "{e}");
    // 20 000 poles off the road, found through the index: the verdict and clearances are
    // those of the road alone.
    let c = ems();
    let mut s = spec(10.0);
    s.reference = ReferencePoint::SteerAxleCentre;
    let alone = drive(&c, &straight_road(&[]), &s).unwrap();
    let poles: Vec<_> = (0..20_000)
        .map(|k| {
            let (i, j) = ((k % 200) as f64, (k / 200) as f64);
            pole(
                k,
                -50.0 + 1.5 * i,
                if j < 50.0 {
                    6.0 + 1.5 * j
                } else {
                    -6.3 - 1.5 * (j - 50.0)
                },
            )
        })
        .collect();
    let with = drive(&c, &straight_road(&poles), &s).unwrap();
    assert_eq!(with.fits(), alone.fits());
    let (a, b) = (with.clearances.unwrap(), alone.clearances.unwrap());
    assert_eq!(a.least(), b.least());
}
