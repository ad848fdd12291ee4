//! `roadtrain drive`: one scene, one path, one or more vehicles (`docs/scenes.md`). Each
//! vehicle drives the path; the clearances of its tyre and body envelopes to the scene give
//! its verdict, and the vehicles are ranked by how much room they leave (or how deep they
//! cut). Writes drive.json (schema in docs/scenes.md), conflicts.geojson (the deepest point of
//! every conflict, in the scene file's own coordinates), envelopes.geojson (the areas each
//! vehicle's tyres and bodies swept, likewise), the page of [`crate::drive_page`] and,
//! when asked, the per-vehicle time histories.

use anyhow::Result;
use rayon::prelude::*;
use roadtrain::measure::clearance::{Conflict, Nearest};
use roadtrain::measure::departure::TOLERANCE;
use roadtrain::measure::{swept_path, Geometry, PlacedPath};
use roadtrain::scene::drive::{drive, DriveSpec};
use roadtrain::scene::projection::TangentPlane;
use roadtrain::scene::{Frame, Scene};
use roadtrain::vehicle::Combination;
use serde_json::{json, Value};

pub use crate::drive_ranking::{table, Entry};
use crate::output::Sink;

/// Drives every vehicle through `scene` by `spec`, in parallel; the entries ranked.
pub fn run(vehicles: &[(String, Combination)], scene: &Scene, spec: &DriveSpec) -> Vec<Entry> {
    run_with_progress(vehicles, scene, spec, &|_, _| {})
}

/// [`run`], calling `done(finished, of)` as each vehicle's drive finishes.
pub fn run_with_progress(
    vehicles: &[(String, Combination)],
    scene: &Scene,
    spec: &DriveSpec,
    done: &(dyn Fn(usize, usize) + Sync),
) -> Vec<Entry> {
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let mut entries: Vec<Entry> = vehicles
        .par_iter()
        .map(|(label, c)| {
            let e = Entry {
                label: label.clone(),
                combination: c.clone(),
                drive: drive(c, scene, spec).map_err(|e| e.to_string()),
            };
            let n = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            done(n, vehicles.len());
            e
        })
        .collect();
    // A stable sort: equal keys keep the order given.
    entries.sort_by(|a, b| {
        let (ka, kb) = (a.rank_key(), b.rank_key());
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    entries
}

/// The scene file's own coordinates of scene point `p` (longitude, latitude for a WGS84
/// scene).
fn file_coordinates(scene: &Scene, p: [f64; 2]) -> [f64; 2] {
    match scene.frame {
        Frame::Local => p,
        Frame::Wgs84 { origin } => {
            let (lon, lat) = TangentPlane::at(origin).unproject(p[0], p[1]);
            [lon, lat]
        }
    }
}

fn nearest_json(n: &Option<Nearest>) -> Value {
    match n {
        None => Value::Null,
        Some(n) => json!({
            "clearance_m": n.clearance,
            "feature": n.feature,
            "kind": n.kind.name(),
            "part": n.part,
            "time_s": n.time,
            "station_m": n.station,
            "x_m": n.at[0],
            "y_m": n.at[1],
        }),
    }
}

fn conflict_json(k: &Conflict) -> Value {
    json!({
        "unit": k.unit,
        "part": k.part,
        "feature": k.feature,
        "kind": k.kind.name(),
        "start_time_s": k.start_time,
        "end_time_s": k.end_time,
        "time_s": k.time,
        "station_m": k.station,
        "depth_m": k.depth,
        "x_m": k.at[0],
        "y_m": k.at[1],
    })
}

/// drive.json: the scene, the path, the speed and per vehicle (in rank order) the verdict, the
/// least clearances and what limits them, per unit, and the conflicts and overrun uses.
pub fn json(scene_file: &str, scene: &Scene, spec: &DriveSpec, entries: &[Entry]) -> Value {
    let vehicles: Vec<Value> = entries
        .iter()
        .enumerate()
        .map(|(rank, e)| {
            let mut v = json!({
                "rank": rank + 1,
                "vehicle": e.label,
                "verdict": e.verdict(),
            });
            match &e.drive {
                Err(msg) => {
                    v["fits"] = Value::Bool(false);
                    v["error"] = json!(msg);
                }
                Ok(d) => {
                    v["completed"] = json!(d.completed());
                    v["stop"] = json!(d.trajectory.stop.to_string());
                    v["stop_time_s"] = json!(d.trajectory.stop_time);
                    v["fits"] = json!(d.fits().unwrap_or(false));
                    if let Some(x) = &d.departure {
                        v["departure"] = json!({
                            "distance_m": x.distance,
                            "station_m": x.station,
                            "time_s": x.time,
                            "tolerance_m": TOLERANCE,
                            "followed": x.followed(),
                        });
                    }
                    if let Some(c) = &d.clearances {
                        let (t, b) = c.least();
                        v["min_clearance_m"] = json!({"tyres": t, "body": b});
                        v["units"] = c
                            .units
                            .iter()
                            .map(|u| {
                                json!({
                                    "unit": u.unit,
                                    "tyres": nearest_json(&u.tyres),
                                    "body": nearest_json(&u.body),
                                })
                            })
                            .collect();
                        v["conflicts"] = c.conflicts.iter().map(conflict_json).collect();
                        v["overrun_use"] = c.overrun_use.iter().map(conflict_json).collect();
                        if let Some(r) = &d.reversing {
                            v["reversing"] = json!({
                                "tracking_error_m": r.tracking_error,
                                "final_error_m": r.final_error,
                                "articulation": r.articulation.iter().enumerate().map(|(j, (peak, limit))| json!({
                                    "hinge": j + 1,
                                    "peak_deg": peak.to_degrees(),
                                    "limit_deg": limit.to_degrees(),
                                })).collect::<Vec<_>>(),
                                "steer_travel_rad": r.steer_travel,
                                "peak_steer_rad": r.peak_steer,
                            });
                        }
                    } else {
                        v["min_clearance_m"] = json!({"tyres": null, "body": null});
                        v["conflicts"] = json!([]);
                    }
                }
            }
            v
        })
        .collect();
    json!({
        "scene": scene_file,
        "frame": match scene.frame {
            Frame::Local => json!("local"),
            Frame::Wgs84 { origin } => json!({"wgs84_origin_deg": [origin.0, origin.1]}),
        },
        "path": spec.path,
        "speed_m_s": spec.speed,
        "warnings": scene.warnings,
        "vehicles": vehicles,
    })
}

/// conflicts.geojson: one Point per conflict at its deepest point, in the scene file's
/// coordinates, with the vehicle, unit, part, feature, depth, time and station.
pub fn conflicts_geojson(scene: &Scene, entries: &[Entry]) -> Value {
    let mut features = Vec::new();
    for e in entries {
        let Ok(d) = &e.drive else { continue };
        let Some(c) = &d.clearances else { continue };
        for k in &c.conflicts {
            let mut properties = conflict_json(k);
            properties["vehicle"] = json!(e.label);
            features.push(json!({
                "type": "Feature",
                "properties": properties,
                "geometry": {"type": "Point", "coordinates": file_coordinates(scene, k.at)},
            }));
        }
    }
    let mut doc = json!({"type": "FeatureCollection", "features": features});
    if scene.frame == Frame::Local {
        doc["frame"] = json!("local");
    }
    doc
}

/// envelopes.geojson: per vehicle that drove, the areas swept by its tyres and by its bodies
/// (each a Polygon traced along the outer envelope and back along the inner one), in the scene
/// file's coordinates, with the vehicle and the envelope (`tyres`, `body`) as properties.
pub fn envelopes_geojson(scene: &Scene, entries: &[Entry]) -> Value {
    let mut features = Vec::new();
    for e in entries {
        let Ok(d) = &e.drive else { continue };
        let g = Geometry::new(&e.combination, &d.trajectory);
        let placed = PlacedPath {
            path: &d.path,
            origin: d.placement.from,
        };
        let swept = swept_path(&g, &placed, 1.0);
        for (envelope, outer, inner) in [
            ("tyres", &swept.outer, &swept.inner),
            ("body", &swept.body_outer, &swept.body_inner),
        ] {
            let mut ring: Vec<[f64; 2]> = outer
                .iter()
                .chain(inner.iter().rev())
                .map(|&p| file_coordinates(scene, d.placement.place(p)))
                .collect();
            if ring.len() < 3 {
                continue;
            }
            ring.push(ring[0]);
            features.push(json!({
                "type": "Feature",
                "properties": {"vehicle": e.label, "envelope": envelope},
                "geometry": {"type": "Polygon", "coordinates": [ring]},
            }));
        }
    }
    let mut doc = json!({"type": "FeatureCollection", "features": features});
    if scene.frame == Frame::Local {
        doc["frame"] = json!("local");
    }
    doc
}

/// Writes drive.json, conflicts.geojson, envelopes.geojson, drive.html, a drawing per vehicle (`<vehicle>.svg`)
/// and, with `histories`, each vehicle's time history (`<vehicle>.csv`) into `out`.
pub fn write(
    out: &dyn Sink,
    scene_file: &str,
    scene: &Scene,
    spec: &DriveSpec,
    entries: &[Entry],
    histories: bool,
) -> Result<()> {
    let pretty = |v: &Value| serde_json::to_string_pretty(v).expect("JSON") + "\n";
    out.text(
        "drive.json",
        &pretty(&json(scene_file, scene, spec, entries)),
    )?;
    out.text(
        "conflicts.geojson",
        &pretty(&conflicts_geojson(scene, entries)),
    )?;
    out.text(
        "envelopes.geojson",
        &pretty(&envelopes_geojson(scene, entries)),
    )?;
    let drawings: Vec<Value> = entries.iter().map(crate::drive_page::drawing).collect();
    out.text(
        "drive.html",
        &crate::drive_page::html(
            scene_file, scene, &spec.path, spec.speed, entries, &drawings,
        ),
    )?;
    for (e, drawing) in entries.iter().zip(&drawings) {
        let name: String = e
            .label
            .chars()
            .map(|c| {
                if c.is_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if let Some(svg) = crate::drive_page::svg(scene, &spec.path, e, drawing) {
            out.text(&format!("{name}.svg"), &svg)?;
        }
        if let (true, Ok(d)) = (histories, &e.drive) {
            out.csv(&format!("{name}.csv"), &d.trajectory)?;
        }
    }
    Ok(())
}
