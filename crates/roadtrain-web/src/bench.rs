//! The test bench behind the page, in plain Rust (so the native tests run it as the browser
//! does): what the library offers ([`catalogue`]), a vehicle's check ([`check_vehicle`]), an
//! assessment or one manoeuvre ([`run`]), a scene's paths ([`scene`]) and a drive
//! ([`drive`]). Each produces the files the command line writes, through the report crate's
//! own writers, into memory.

use anyhow::Result;
use roadtrain::driver::ReferencePoint;
use roadtrain::manoeuvre::CATALOGUE;
use roadtrain::measure::assessment::{Assessment, Direction, ManoeuvreRun, MANOEUVRES};
use roadtrain::measure::rules::RuleSet;
use roadtrain::scene::drive::{driver_path, DriveSpec};
use roadtrain::scene::{Scene, ScenePath};
use roadtrain::vehicle::{edit, presets};
use roadtrain_report::assess::{self, Record};
use roadtrain_report::output::{Memory, Sink};
use roadtrain_report::{animation, Tick};
use serde_json::{json, Value};

use crate::outcome::Outcome;
use crate::request::{route_ends, DriveRequest, RunRequest, SceneRequest, VehicleRequest};

/// The keys of a vehicle file the page's form offers: the main dimensions and masses.
fn form_key(key: &str) -> bool {
    [
        "mass_kg",
        "length_m",
        "width_m",
        "cog_height_m",
        "x_m",
        "wheelbase_m",
    ]
    .iter()
    .any(|end| key.ends_with(end))
}

/// What the page can pick from: the presets (name, summary, text), the catalogue's
/// manoeuvres (id, title, whether the assessment runs it), the rule sets and directions.
pub fn catalogue() -> Value {
    json!({
        "version": env!("CARGO_PKG_VERSION"),
        "default_preset": presets::DEFAULT,
        "presets": presets::PRESETS.iter().map(|p| json!({
            "name": p.name, "summary": p.summary, "text": p.toml,
        })).collect::<Vec<_>>(),
        "manoeuvres": CATALOGUE.iter().map(|m| json!({
            "id": m.name,
            "summary": m.summary,
            "assessed": MANOEUVRES.contains(&m.name),
        })).collect::<Vec<_>>(),
        "rules": RuleSet::ALL.iter().map(|r| json!({"name": r.name(), "title": r.title()})).collect::<Vec<_>>(),
        "directions": Direction::ALL.iter().map(|d| d.name()).collect::<Vec<_>>(),
    })
}

/// A vehicle's check: its name and main figures when it builds, else the library's messages
/// as they are; and the numeric fields the form edits (key, value).
pub fn check_vehicle(vehicle: &VehicleRequest) -> Value {
    let source = match vehicle.source() {
        Ok(s) => s,
        Err(e) => return json!({"ok": false, "errors": [format!("{e:#}")]}),
    };
    let fields: Vec<Value> = edit::numeric_keys(&source.text)
        .unwrap_or_default()
        .into_iter()
        .filter(|k| form_key(k))
        .filter_map(|k| edit::get_number(&source.text, &k).map(|v| json!({"key": k, "value": v})))
        .collect();
    match source.build() {
        Ok(c) => json!({
            "ok": true,
            "file": source.file,
            "name": c.name,
            "units": c.units.len(),
            "mass_kg": c.total_mass(),
            "length_m": roadtrain::manoeuvre::overall_length(&c),
            "fields": fields,
        }),
        Err(e) => json!({
            "ok": false,
            "file": source.file,
            "errors": format!("{e:#}").lines().collect::<Vec<_>>(),
            "fields": fields,
        }),
    }
}

/// The vehicle file `text` with the numeric field `key` set to `value` (the sweeps' editor:
/// the result goes through every check a hand-edited file would).
pub fn edit_vehicle(text: &str, key: &str, value: f64) -> Result<String> {
    Ok(edit::set_number(text, key, value)?.0)
}

/// An assessment of the request's vehicle (every file `roadtrain assess` writes), or the run
/// of one catalogue manoeuvre with the measures it gives (its time history and events, its
/// swept path when it has one, its animated plan, and the summary of its measures).
pub fn run(request: &RunRequest, tick: Tick) -> Result<Outcome> {
    let source = request.vehicle.source()?;
    let c = source.build()?;
    let settings = request.settings.settings()?;
    let record = Record::dated(&source.file, &source.text, settings, request.date.clone());
    let files = Memory::new();
    let summary = match &request.manoeuvre {
        None => {
            let assessed = assess::run(&c, record, tick)?;
            assessed.write_to(&files)?;
            assessed.summary()
        }
        Some(id) => {
            let m = roadtrain::manoeuvre::find(id).ok_or_else(|| {
                anyhow::anyhow!(
                    "`{id}` is not a catalogue manoeuvre; they are {}",
                    CATALOGUE
                        .iter()
                        .map(|m| m.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?;
            let settings = &record.settings;
            let mut done = Vec::new();
            for &sign in settings.direction.signs() {
                done.push(ManoeuvreRun::with(&c, m.name, settings, sign)?);
                tick();
            }
            let assessment = Assessment::judged(&c, &done, settings);
            assess::write_histories(&done, settings, &files)?;
            for d in &done {
                let stem = d.stem(settings);
                let title = format!("{} — {stem}", c.name);
                files.text(
                    &format!("{stem}.animation.svg"),
                    &animation::animated_plan(&c, &d.trajectory, &title, 900.0),
                )?;
            }
            assess::write_swept(&c, &assessment, &done, settings, &files)?;
            let mut summary = assess::summary(&c, &assessment, &done, false, &record);
            // Only the measures this manoeuvre gives: the others were not run.
            if let Some(measures) = summary["measures"].as_object_mut() {
                measures.retain(|_, v| v["manoeuvre"] == json!(m.name));
            }
            files.text("summary.json", &serde_json::to_string_pretty(&summary)?)?;
            summary
        }
    };
    Ok(Outcome::new(serde_json::to_string(&summary)?, files))
}

/// The scene of the request's file (`path` names the route of an OpenDRIVE scene).
fn read_scene(s: &SceneRequest, path: &str) -> Result<Scene> {
    Ok(if s.is_opendrive() {
        let (from, to) = route_ends(path)?;
        roadtrain::scene::opendrive::read(&s.text, &s.file, path, from, to)?
    } else {
        roadtrain::scene::geojson::read(&s.text, &s.file)?
    })
}

/// A scene's paths (id, length \[m\]), its frame, its warnings and its drawing (the scene view
/// waypoints are clicked onto), for the path picker; an OpenDRIVE scene has its route's one
/// path (`route`, `X1,Y1:X2,Y2`).
pub fn scene(s: &SceneRequest, route: &str) -> Result<Value> {
    let scene = read_scene(s, route)?;
    Ok(json!({
        "file": s.file,
        "drawing": roadtrain_report::drive_page::scene_drawing(&scene),
        "opendrive": s.is_opendrive(),
        "local": scene.frame == roadtrain::scene::Frame::Local,
        "paths": scene.paths.iter().map(|p| json!({"id": p.id, "length_m": p.length()})).collect::<Vec<_>>(),
        "warnings": scene.warnings,
    }))
}

/// The path `id` through `points` (scene metres): each finite and within the local scene's
/// bound, repeated points dropped.
fn waypoint_path(id: &str, points: &[[f64; 2]]) -> Result<ScenePath> {
    use roadtrain::scene::MAX_LOCAL;
    if id.trim().is_empty() {
        anyhow::bail!("the waypoints' path needs a name");
    }
    if points.len() > roadtrain::scene::MAX_FEATURE_VERTICES {
        anyhow::bail!(
            "{} waypoints: a path has at most {}",
            points.len(),
            roadtrain::scene::MAX_FEATURE_VERTICES
        );
    }
    let mut line: Vec<geo::Coord<f64>> = Vec::with_capacity(points.len());
    for (k, &[x, y]) in points.iter().enumerate() {
        if !(x.abs() <= MAX_LOCAL && y.abs() <= MAX_LOCAL) {
            anyhow::bail!(
                "waypoint {k} at ({x}, {y}) m: each must be finite and within ±{MAX_LOCAL} m of the scene's origin"
            );
        }
        if line.last().is_none_or(|q| q.x != x || q.y != y) {
            line.push(geo::Coord { x, y });
        }
    }
    Ok(ScenePath {
        id: id.to_string(),
        line: geo::LineString::new(line),
    })
}

/// Every vehicle of the request along its path, ranked by clearance: drive.json (the
/// document), conflicts.geojson, envelopes.geojson, drive.html and each vehicle's drawing.
pub fn drive(request: &DriveRequest, done: &(dyn Fn(usize, usize) + Sync)) -> Result<Outcome> {
    let scene = match &request.waypoints {
        None => read_scene(&request.scene, &request.path)?,
        Some(points) => {
            // An OpenDRIVE scene's roads are read along its route (the page's route field).
            let route = request.route.as_deref().unwrap_or("");
            let mut scene = read_scene(&request.scene, route)?;
            scene
                .add_path(waypoint_path(&request.path, points)?)
                .map_err(|e| anyhow::anyhow!("the waypoints: {e}"))?;
            scene
        }
    };
    let speed_kmh = request.speed_kmh.unwrap_or(10.0);
    if !(0.5..=60.0).contains(&speed_kmh) {
        anyhow::bail!("speed {speed_kmh} km/h: it must be from 0.5 to 60 km/h");
    }
    if request.vehicles.is_empty() {
        anyhow::bail!("no vehicle to drive: choose at least one");
    }
    let vehicles = request
        .vehicles
        .iter()
        .map(|v| {
            let s = v.source()?;
            Ok((s.label.clone(), s.build()?))
        })
        .collect::<Result<Vec<_>>>()?;
    let spec = DriveSpec {
        path: request.path.clone(),
        speed: speed_kmh / 3.6,
        reference: ReferencePoint::SteerAxleCentre,
        comfort: None,
        reverse: request.reverse,
    };
    // The path is checked once, as the command line checks it.
    driver_path(scene.require_path(&spec.path)?)?;
    let entries = roadtrain_report::drive::run_with_progress(&vehicles, &scene, &spec, done);
    let files = Memory::new();
    let file = &request.scene.file;
    roadtrain_report::drive::write(&files, file, &scene, &spec, &entries, false)?;
    let document = roadtrain_report::drive::json(file, &scene, &spec, &entries);
    Ok(Outcome::new(serde_json::to_string(&document)?, files))
}
