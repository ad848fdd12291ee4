//! `roadtrain drive`: one scene, one path, one or more vehicles (`docs/scenes.md`). Each
//! vehicle drives the path; the clearances of its tyre and body envelopes to the scene give
//! its verdict, and the vehicles are ranked by how much room they leave (or how deep they
//! cut). Writes drive.json (schema in docs/scenes.md), conflicts.geojson (the deepest point of
//! every conflict, in the scene file's own coordinates), the page of [`crate::drive_page`] and,
//! when asked, the per-vehicle time histories.

use std::path::Path;

use anyhow::Result;
use rayon::prelude::*;
use roadtrain::measure::clearance::{Conflict, Nearest};
use roadtrain::measure::departure::{Departure, TOLERANCE};
use roadtrain::scene::drive::{drive, Drive, DriveSpec};
use roadtrain::scene::projection::TangentPlane;
use roadtrain::scene::{Frame, Scene};
use roadtrain::vehicle::Combination;
use serde_json::{json, Value};

use crate::output;

/// One vehicle's drive, or why it could not drive the path.
pub struct Entry {
    /// Preset name or file as given.
    pub label: String,
    /// The vehicle.
    pub combination: Combination,
    /// The drive, or the reason there is none.
    pub drive: Result<Drive, String>,
}

impl Entry {
    /// Sort key of the ranking: fitting vehicles by their least clearance (largest first),
    /// then those with conflicts by their deepest intrusion (shallowest first), then runs that
    /// did not complete, then vehicles that could not drive.
    fn rank_key(&self) -> (u8, f64) {
        match &self.drive {
            Ok(d) => match (&d.clearances, d.fits()) {
                (Some(c), Some(true)) => {
                    let (t, b) = c.least();
                    (
                        0,
                        -t.unwrap_or(f64::INFINITY).min(b.unwrap_or(f64::INFINITY)),
                    )
                }
                (Some(_), _) if !d.followed_path() => (2, d.departure.map_or(0.0, |x| x.distance)),
                (Some(c), _) => (1, deepest(&c.conflicts).map_or(0.0, |k| k.depth)),
                _ => (3, 0.0),
            },
            Err(_) => (4, 0.0),
        }
    }

    /// The vehicle's largest departure from the drawn path, if it drove forwards to the end.
    pub fn departure(&self) -> Option<Departure> {
        self.drive.as_ref().ok().and_then(|d| d.departure)
    }

    /// What limits the vehicle, in words: its deepest conflict, or its nearest approach;
    /// empty without clearances.
    pub fn limit(&self) -> String {
        let Some(c) = self.drive.as_ref().ok().and_then(|d| d.clearances.as_ref()) else {
            return String::new();
        };
        if let Some(x) = self.departure().filter(|x| !x.followed()) {
            return format!(
                "left the drawn path by {:.2} m at station {:.1} m (t = {:.1} s): it cannot follow it as drawn",
                x.distance, x.station, x.time
            );
        }
        if let Some(k) = deepest(&c.conflicts) {
            return format!(
                "{} {} {:.2} m into {} `{}` at station {:.1} m",
                k.unit,
                k.part,
                k.depth,
                k.kind.name(),
                k.feature,
                k.station
            );
        }
        c.units
            .iter()
            .flat_map(|u| [(&u.unit, &u.tyres), (&u.unit, &u.body)])
            .filter_map(|(unit, n)| n.as_ref().map(|n| (unit, n)))
            .min_by(|a, b| a.1.clearance.total_cmp(&b.1.clearance))
            .map_or(String::new(), |(unit, n)| {
                format!(
                    "{unit} {} {:.2} m from {} `{}` at station {:.1} m",
                    n.part,
                    n.clearance,
                    n.kind.name(),
                    n.feature,
                    n.station
                )
            })
    }

    /// The verdict in a word or two.
    pub fn verdict(&self) -> String {
        match &self.drive {
            Ok(d) => match d.fits() {
                Some(true) => "fits".into(),
                Some(false) if !d.followed_path() => "off the drawn path".into(),
                Some(false) => "conflict".into(),
                None => format!(
                    "did not complete: {} at t = {:.2} s",
                    d.trajectory.stop, d.trajectory.stop_time
                ),
            },
            Err(e) => format!("cannot drive: {e}"),
        }
    }
}

fn deepest(conflicts: &[Conflict]) -> Option<&Conflict> {
    conflicts.iter().max_by(|a, b| a.depth.total_cmp(&b.depth))
}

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

/// A clearance to the centimetre; a value that rounds to zero is 0.00, not −0.00.
pub(crate) fn metres(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| {
        let s = format!("{v:.2}");
        if s == "-0.00" {
            "0.00".into()
        } else {
            s
        }
    })
}

/// The ranking as a text table: verdict, least tyre and body clearance [m], the largest
/// departure from the drawn path [m], and what limits each vehicle (the nearest approach, the
/// deepest conflict, or where it left the drawn path).
pub fn table(entries: &[Entry]) -> String {
    let mut rows = vec![[
        "rank".to_string(),
        "vehicle".into(),
        "verdict".into(),
        "tyres [m]".into(),
        "body [m]".into(),
        "off path [m]".into(),
        "limited by".into(),
    ]];
    for (i, e) in entries.iter().enumerate() {
        let (tyres, body) = match e.drive.as_ref().ok().and_then(|d| d.clearances.as_ref()) {
            Some(c) => {
                let (t, b) = c.least();
                (metres(t), metres(b))
            }
            None => ("—".into(), "—".into()),
        };
        let limit = e.limit();
        let off = metres(e.departure().map(|x| x.distance));
        rows.push([
            (i + 1).to_string(),
            e.label.clone(),
            e.verdict(),
            tyres,
            body,
            off,
            limit,
        ]);
    }
    let widths: Vec<usize> = (0..7)
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    for r in &rows {
        let line: Vec<String> = (0..7)
            .map(|c| format!("{:<w$}", r[c], w = widths[c]))
            .collect();
        out.push_str(line.join("  ").trim_end());
        out.push('\n');
    }
    out
}

/// Writes drive.json, conflicts.geojson, drive.html, a drawing per vehicle (`<vehicle>.svg`)
/// and, with `histories`, each vehicle's time history (`<vehicle>.csv`) into `dir`.
pub fn write(
    dir: &Path,
    scene_file: &str,
    scene: &Scene,
    spec: &DriveSpec,
    entries: &[Entry],
    histories: bool,
) -> Result<()> {
    let pretty = |v: &Value| serde_json::to_string_pretty(v).expect("JSON") + "\n";
    output::write_text(
        &dir.join("drive.json"),
        &pretty(&json(scene_file, scene, spec, entries)),
    )?;
    output::write_text(
        &dir.join("conflicts.geojson"),
        &pretty(&conflicts_geojson(scene, entries)),
    )?;
    let drawings: Vec<Value> = entries.iter().map(crate::drive_page::drawing).collect();
    output::write_text(
        &dir.join("drive.html"),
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
            output::write_text(&dir.join(format!("{name}.svg")), &svg)?;
        }
        if let (true, Ok(d)) = (histories, &e.drive) {
            output::write_csv(&dir.join(format!("{name}.csv")), &d.trajectory)?;
        }
    }
    Ok(())
}
