//! The scene campaign (docs/validation.md, "Scenes"): hundreds of generated scenes around one
//! drive, each checked against properties a verdict must have.
//!
//! 1. Moving a feature far away (1–5 km) gives the verdict and clearances of the scene
//!    without it, and a separate road's kerb alongside (20–60 m off, its road side facing
//!    away) changes nothing: no feature the vehicle cannot reach affects the answer.
//! 2. The same scene in WGS84 — anywhere on Earth, across the antimeridian too — gives the
//!    local scene's clearances to a millimetre.
//!
//! The vehicle drives its path once; the clearances of each scene are computed from that run
//! (they depend on the scene, the run does not).

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use roadtrain::driver::ReferencePoint;
use roadtrain::measure::clearance::{clearances, Clearances};
use roadtrain::measure::Geometry;
use roadtrain::scene::drive::{drive, DriveSpec};
use roadtrain::scene::projection::TangentPlane;
use roadtrain::scene::{geojson, Scene};
use roadtrain::vehicle::presets;
use serde_json::{json, Value};

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
}

/// The path: 30 m east, a left quarter circle of 15 m, 40 m north; points every 0.5 m.
fn path() -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = (0..60).map(|k| [k as f64 * 0.5, 0.0]).collect();
    let n = 48;
    for k in 0..n {
        let a = k as f64 / n as f64 * std::f64::consts::FRAC_PI_2;
        p.push([30.0 + 15.0 * libm::sin(a), 15.0 * (1.0 - libm::cos(a))]);
    }
    p.extend((0..=80).map(|k| [45.0, 15.0 + k as f64 * 0.5]));
    p
}

/// One random feature within the box around the path: a kerb of 2–4 points (a road side given
/// or not), a pole, or an overrun area.
fn feature(rng: &mut ChaCha8Rng, id: usize) -> Value {
    let (x, y) = (uniform(rng, -10.0, 60.0), uniform(rng, -15.0, 60.0));
    match rng.next_u64() % 3 {
        0 => {
            let n = 2 + (rng.next_u64() % 3) as usize;
            let mut pts = vec![[x, y]];
            for _ in 1..n {
                let last = pts[pts.len() - 1];
                pts.push([
                    last[0] + uniform(rng, -20.0, 20.0),
                    last[1] + uniform(rng, -20.0, 20.0),
                ]);
            }
            let mut props = json!({"kind": "kerb"});
            match rng.next_u64() % 3 {
                0 => props["road_side"] = json!("left"),
                1 => props["road_side"] = json!("right"),
                _ => {}
            }
            json!({"type": "Feature", "id": format!("f{id}"), "properties": props,
                   "geometry": {"type": "LineString", "coordinates": pts}})
        }
        k => {
            let s = if k == 1 {
                uniform(rng, 0.2, 1.0)
            } else {
                uniform(rng, 2.0, 8.0)
            };
            let kind = if k == 1 { "obstacle" } else { "overrun" };
            json!({"type": "Feature", "id": format!("f{id}"), "properties": {"kind": kind},
                   "geometry": {"type": "Polygon", "coordinates": [[[x, y], [x + s, y], [x + s, y + s], [x, y + s], [x, y]]]}})
        }
    }
}

fn collection(features: &[Value]) -> Value {
    let mut fs = vec![
        json!({"type": "Feature", "id": "p1", "properties": {"kind": "path"},
                             "geometry": {"type": "LineString", "coordinates": path()}}),
    ];
    fs.extend(features.iter().cloned());
    json!({"type": "FeatureCollection", "frame": "local", "features": fs})
}

/// `v`'s coordinates moved by (dx, dy).
fn moved(v: &Value, dx: f64, dy: f64) -> Value {
    match v {
        Value::Array(a) if a.len() == 2 && a.iter().all(Value::is_number) => {
            json!([a[0].as_f64().unwrap() + dx, a[1].as_f64().unwrap() + dy])
        }
        Value::Array(a) => Value::Array(a.iter().map(|x| moved(x, dx, dy)).collect()),
        Value::Object(o) => Value::Object(
            o.iter()
                .map(|(k, x)| {
                    (
                        k.clone(),
                        if k == "coordinates" || k == "geometry" {
                            moved(x, dx, dy)
                        } else {
                            x.clone()
                        },
                    )
                })
                .collect(),
        ),
        other => other.clone(),
    }
}

/// The collection in WGS84 about `origin` (longitude, latitude).
fn wgs84(doc: &Value, origin: (f64, f64)) -> String {
    let plane = TangentPlane::at(origin);
    fn walk(v: &mut Value, plane: &TangentPlane) {
        match v {
            Value::Array(a) if a.len() == 2 && a.iter().all(Value::is_number) => {
                let (lon, lat) = plane.unproject(a[0].as_f64().unwrap(), a[1].as_f64().unwrap());
                *v = json!([lon, lat]);
            }
            Value::Array(a) => a.iter_mut().for_each(|x| walk(x, plane)),
            _ => {}
        }
    }
    let mut d = doc.clone();
    d.as_object_mut().unwrap().remove("frame");
    for f in d["features"].as_array_mut().unwrap() {
        walk(&mut f["geometry"]["coordinates"], &plane);
    }
    d.to_string()
}

/// The conflicts as (unit, part, feature, depth to 0.1 mm).
fn conflicts_of(c: &Clearances) -> Vec<(String, String, String, i64)> {
    c.conflicts
        .iter()
        .map(|k| {
            (
                k.unit.clone(),
                k.part.clone(),
                k.feature.clone(),
                (k.depth * 1e4).round() as i64,
            )
        })
        .collect()
}

/// (verdict, least tyre clearance, least body clearance), rounded to 0.1 mm, a clearance of
/// 100 m or more (or none: nothing to check) counted as 100 m: room that far away is room.
fn answer(c: &Clearances) -> (bool, i64, i64) {
    let (t, b) = c.least();
    let r = |v: Option<f64>| (v.unwrap_or(100.0).min(100.0) * 1e4).round() as i64;
    (c.conflicts.is_empty(), r(t), r(b))
}

#[test]
fn generated_scenes_keep_their_verdicts_under_moves_and_projections() {
    let c = presets::load("tractor-semitrailer").unwrap().unwrap();
    let spec = DriveSpec {
        path: "p1".into(),
        speed: 10.0 / 3.6,
        reference: ReferencePoint::SteerAxleCentre,
        comfort: None,
        reverse: false,
    };
    let base = geojson::read(&collection(&[]).to_string(), "base.geojson").unwrap();
    let d = drive(&c, &base, &spec).unwrap();
    assert_eq!(d.fits(), Some(true));
    let g = Geometry::new(&c, &d.trajectory);
    let time = d.trajectory.get("t_s");
    let check =
        |scene: &Scene| clearances(&g, &d.placement, scene, scene.path("p1").unwrap(), time);
    let mut rng = ChaCha8Rng::seed_from_u64(20_261_224);
    let (mut scenes, mut moves, mut projections, mut conflicts, mut wrong) = (0, 0, 0, 0, 0);
    for s in 0..300 {
        let n = 1 + (rng.next_u64() % 6) as usize;
        let features: Vec<Value> = (0..n).map(|k| feature(&mut rng, k)).collect();
        let doc = collection(&features);
        let Ok(scene) = geojson::read(&doc.to_string(), "campaign.geojson") else {
            continue; // a generated polygon or kerb the reader refuses: not a scene
        };
        scenes += 1;
        let here = answer(&check(&scene));
        conflicts += usize::from(!here.0);
        // 1. One feature moved 1–5 km away = that feature removed.
        let k = (rng.next_u64() % n as u64) as usize;
        let far = uniform(&mut rng, 1000.0, 5000.0);
        let angle = uniform(&mut rng, 0.0, std::f64::consts::TAU);
        let mut away = features.clone();
        away[k] = moved(&features[k], far * libm::cos(angle), far * libm::sin(angle));
        let mut without = features.clone();
        without.remove(k);
        let a = answer(&check(
            &geojson::read(&collection(&away).to_string(), "a.geojson").unwrap(),
        ));
        let b = answer(&check(
            &geojson::read(&collection(&without).to_string(), "b.geojson").unwrap(),
        ));
        moves += 1;
        if a != b {
            wrong += 1;
            eprintln!("scene {s}: feature {k} moved {far:.0} m away gives {a:?}, removed {b:?}");
        }
        // 1b. A separate road's kerb alongside, 20–60 m off the first leg, its road side
        //     facing away from the path: the path lies on its far side but never crosses it,
        //     so it changes nothing (it gave a conflict "21.27 m into" such a kerb).
        let off = uniform(&mut rng, 20.0, 60.0);
        // (South of the path it runs on past the turn; north of it, it stops short of the
        // northbound leg, which it would cross.)
        let (y, side, end) = if rng.next_u64() % 2 == 0 {
            (-off, "right", 160.0)
        } else {
            (off, "left", 25.0)
        };
        let mut beside = features.clone();
        beside.push(json!({"type": "Feature", "id": "beside", "properties": {"kind": "kerb", "road_side": side},
            "geometry": {"type": "LineString", "coordinates": [[-60.0, y], [end, y]]}}));
        // (Its distance may become the least clearance: compare the verdicts and conflicts.)
        let with = check(&geojson::read(&collection(&beside).to_string(), "c.geojson").unwrap());
        moves += 1;
        if conflicts_of(&with) != conflicts_of(&check(&scene)) {
            wrong += 1;
            eprintln!(
                "scene {s}: a kerb {y:.0} m off the path changes the conflicts to {:?}",
                conflicts_of(&with)
            );
        }
        // 2. Every tenth scene in WGS84, about a random point (every fifth of those across
        //    the antimeridian).
        if s % 10 == 0 {
            let origin = if s % 50 == 0 {
                (180.0, uniform(&mut rng, -60.0, 60.0))
            } else {
                (
                    uniform(&mut rng, -179.0, 179.0),
                    uniform(&mut rng, -80.0, 80.0),
                )
            };
            let w = geojson::read(&wgs84(&doc, origin), "w.geojson").unwrap();
            let (placement, _) =
                roadtrain::scene::drive::driver_path(w.path("p1").unwrap()).unwrap();
            let placement = roadtrain::measure::clearance::Placement {
                from: d.placement.from,
                ..placement
            };
            let cw = clearances(&g, &placement, &w, w.path("p1").unwrap(), time);
            let (t0, b0) = check(&scene).least();
            let (t1, b1) = cw.least();
            projections += 1;
            let near = |x: Option<f64>, y: Option<f64>| match (x, y) {
                (Some(x), Some(y)) => (x - y).abs() < 1e-3,
                (None, None) => true,
                _ => false,
            };
            if cw.conflicts.is_empty() != here.0 || !near(t0, t1) || !near(b0, b1) {
                wrong += 1;
                eprintln!(
                    "scene {s} in WGS84 about {origin:?}: {:?} against {:?}",
                    cw.least(),
                    check(&scene).least()
                );
            }
        }
    }
    eprintln!(
        "scene campaign: {scenes} scenes ({conflicts} with conflicts), {moves} far moves, {projections} WGS84 projections, {wrong} wrong"
    );
    assert!(
        scenes >= 250 && conflicts >= 20,
        "{scenes} scenes, {conflicts} with conflicts"
    );
    assert_eq!(wrong, 0);
}
