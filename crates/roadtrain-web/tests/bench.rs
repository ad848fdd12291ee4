//! The web page's test bench run natively: the same files as the command line's writers, the
//! same measures whether one manoeuvre or the whole assessment ran, the library's messages for
//! a broken vehicle file, and a drive's ranking equal to the report crate's.

use std::collections::BTreeMap;
use std::path::Path;

use roadtrain::measure::assessment::AssessSettings;
use roadtrain::vehicle::presets;
use roadtrain_report::assess::{self, Record};
use roadtrain_web::bench;
use roadtrain_web::outcome::zip_files;
use roadtrain_web::request::{parse, DriveRequest, RunRequest, VehicleRequest};
use serde_json::{json, Value};

const DATE: &str = "2026-12-24T12:00:00Z";

fn run(request: Value) -> roadtrain_web::outcome::Outcome {
    let r: RunRequest = parse("run", &request.to_string()).unwrap();
    bench::run(&r, &|| {}).unwrap()
}

fn scene_text(name: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    std::fs::read_to_string(root.join(name)).unwrap()
}

#[test]
fn the_assessment_writes_the_bytes_the_command_lines_writer_writes_and_one_manoeuvre_gives_its_measures(
) {
    let preset = presets::find(presets::DEFAULT).unwrap();
    let whole = run(json!({"vehicle": {"preset": preset.name}, "date": DATE}));
    // The command line's path: the same record, written to disk by `Assessed::write`.
    let c = presets::load(preset.name).unwrap().unwrap();
    let file = format!("presets/{}.toml", preset.name);
    let record = Record::dated(&file, preset.toml, AssessSettings::default(), DATE.into());
    let assessed = assess::run(&c, record, &|| {}).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("web-assessment");
    let _ = std::fs::remove_dir_all(&dir);
    assessed.write(&dir).unwrap();
    let mut on_disk = Vec::new();
    let mut stack = vec![dir.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                on_disk.push(p.strip_prefix(&dir).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    on_disk.sort();
    let mut names = whole.names();
    names.sort();
    assert_eq!(names, on_disk);
    assert!(names.iter().any(|n| n == "report.html") && names.iter().any(|n| n == "summary.json"));
    for (name, bytes) in whole.files() {
        assert_eq!(
            &std::fs::read(dir.join(name)).unwrap(),
            bytes,
            "{name} differs from the command line's"
        );
    }
    let summary: Value = serde_json::from_str(&whole.document()).unwrap();
    let lssp = &summary["measures"]["lssp"];
    assert_eq!(lssp["status"], "measured", "{lssp}");
    // One manoeuvre: the same value, bit for bit, and only its own measures.
    let one = run(json!({
        "vehicle": {"preset": preset.name},
        "manoeuvre": "pbs-low-speed-turn",
        "date": DATE,
    }));
    let single: Value = serde_json::from_str(&one.document()).unwrap();
    let measures = single["measures"].as_object().unwrap();
    assert!(measures.contains_key("lssp"));
    assert!(measures
        .values()
        .all(|m| m["manoeuvre"] == "pbs-low-speed-turn"));
    for (id, m) in measures {
        assert_eq!(m, &summary["measures"][id], "{id}");
    }
    let mut names = one.names();
    names.sort();
    assert_eq!(
        names,
        [
            "pbs-low-speed-turn.animation.svg",
            "pbs-low-speed-turn.csv",
            "pbs-low-speed-turn.events.csv",
            "summary.json",
            "swept-path-pbs-low-speed-turn.geojson",
            "swept-path-pbs-low-speed-turn.svg",
        ]
    );
    assert_eq!(
        one.text("pbs-low-speed-turn.csv").unwrap(),
        whole.text("pbs-low-speed-turn.csv").unwrap()
    );
    // The zip holds every file, whole, and is the same bytes every time.
    let zipped = zip_files(one.files()).unwrap();
    assert_eq!(zipped, zip_files(one.files()).unwrap());
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(zipped)).unwrap();
    assert_eq!(archive.len(), one.files().len());
    for (name, bytes) in one.files() {
        let mut f = archive.by_name(name).unwrap();
        let mut read = Vec::new();
        std::io::Read::read_to_end(&mut f, &mut read).unwrap();
        assert_eq!(&read, bytes, "{name}");
    }
}

#[test]
fn a_broken_vehicle_file_gets_the_librarys_messages_with_file_line_and_field() {
    let text =
        presets::find(presets::DEFAULT)
            .unwrap()
            .toml
            .replacen("mass_kg = ", "mass_kg = -", 1);
    let v = VehicleRequest::File {
        file: "broken.toml".into(),
        text: text.clone(),
        tyres: BTreeMap::new(),
    };
    let checked = bench::check_vehicle(&v);
    assert_eq!(checked["ok"], false, "{checked}");
    let errors: Vec<&str> = checked["errors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_str().unwrap())
        .collect();
    // The same words as the library gives the command line.
    let library = roadtrain::vehicle::from_toml(&text, "broken.toml")
        .unwrap_err()
        .to_string();
    assert_eq!(errors.join("\n"), library);
    assert!(errors[0].starts_with("broken.toml:"), "{errors:?}");
    assert!(errors[0].contains("mass_kg"), "{errors:?}");
    // The form still offers the fields, so the user can mend it there.
    assert!(checked["fields"].as_array().unwrap().len() > 5);
    // A preset builds, with its figures; a missing tyre file is named.
    let ok = bench::check_vehicle(&VehicleRequest::Preset {
        preset: presets::DEFAULT.into(),
    });
    assert_eq!(ok["ok"], true, "{ok}");
    assert!(
        (ok["length_m"].as_f64().unwrap() - 25.25).abs() < 0.5,
        "{ok}"
    );
    let tir = presets::PRESETS
        .iter()
        .find(|p| p.toml.contains(".tir"))
        .expect("a preset with a Magic Formula tyre");
    let v = VehicleRequest::File {
        file: "mf.toml".into(),
        text: tir.toml.replace(".tir\"", "-missing.tir\""),
        tyres: BTreeMap::new(),
    };
    let e = bench::check_vehicle(&v);
    assert_eq!(e["ok"], false);
    assert!(e["errors"].to_string().contains("-missing.tir"), "{e}");
}

#[test]
fn a_form_edit_goes_through_the_files_checks() {
    let text = presets::find(presets::DEFAULT).unwrap().toml;
    // The first mass field the form offers, set and read back; then built.
    let checked = bench::check_vehicle(&VehicleRequest::Preset {
        preset: presets::DEFAULT.into(),
    });
    let key = checked["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["key"].as_str().unwrap().to_string())
        .find(|k| k.ends_with(".mass_kg"))
        .unwrap();
    let heavier = bench::edit_vehicle(text, &key, 12345.0).unwrap();
    assert_eq!(
        roadtrain::vehicle::edit::get_number(&heavier, &key),
        Some(12345.0)
    );
    let v = VehicleRequest::File {
        file: "heavier.toml".into(),
        text: heavier,
        tyres: BTreeMap::new(),
    };
    let checked = bench::check_vehicle(&v);
    assert_eq!(checked["ok"], true, "{checked}");
    let e = bench::edit_vehicle(text, "units.nowhere.mass_kg", 1.0).unwrap_err();
    assert!(
        format!("{e:#}").contains("no unit named `nowhere`"),
        "{e:#}"
    );
}

#[test]
fn bad_settings_and_requests_are_refused_in_the_pages_words() {
    let refused = |request: Value| {
        let e = match parse::<RunRequest>("run", &request.to_string()) {
            Err(e) => e,
            Ok(r) => match bench::run(&r, &|| {}) {
                Err(e) => e,
                Ok(_) => panic!("{request} was not refused"),
            },
        };
        format!("{e:#}")
    };
    let preset = json!({"preset": presets::DEFAULT});
    let e = refused(json!({"vehicle": preset, "settings": {"rules": "nowhere"}, "date": DATE}));
    assert!(e.contains("rules `nowhere`") && e.contains("pbs"), "{e}");
    let e = refused(json!({"vehicle": preset, "settings": {"mu": 7.0}, "date": DATE}));
    assert!(e.contains("μ = 7"), "{e}");
    let e = refused(json!({"vehicle": preset, "settings": {"level": 9}, "date": DATE}));
    assert!(e.contains('9'), "{e}");
    let e = refused(json!({"vehicle": preset, "manoeuvre": "moonwalk", "date": DATE}));
    assert!(
        e.contains("moonwalk") && e.contains("pbs-lane-change"),
        "{e}"
    );
    let e = refused(json!({"vehicle": {"preset": "bicycle"}, "date": DATE}));
    assert!(e.contains("bicycle") && e.contains(presets::DEFAULT), "{e}");
    let e = refused(json!({"vehicle": preset, "date": DATE, "speed": 3}));
    assert!(e.contains("run request"), "{e}");
}

#[test]
fn a_drive_ranks_the_vehicles_as_the_report_crate_does() {
    let text = scene_text("roundabout.geojson");
    let names = [
        presets::DEFAULT,
        "tractor-semitrailer",
        "tractor-semitrailer-self-steering",
    ];
    let request = json!({
        "scene": {"file": "roundabout.geojson", "text": text},
        "path": "east-to-west",
        "vehicles": names.iter().map(|n| json!({"preset": n})).collect::<Vec<_>>(),
    });
    let r: DriveRequest = parse("drive", &request.to_string()).unwrap();
    let calls = std::sync::atomic::AtomicUsize::new(0);
    let outcome = bench::drive(&r, &|_, of| {
        assert_eq!(of, 3);
        calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    })
    .unwrap();
    assert_eq!(calls.into_inner(), 3);
    // The report crate's own run of the same drive.
    let scene = roadtrain::scene::geojson::read(&text, "roundabout.geojson").unwrap();
    let vehicles: Vec<_> = names
        .iter()
        .map(|n| (n.to_string(), presets::load(n).unwrap().unwrap()))
        .collect();
    let spec = roadtrain::scene::drive::DriveSpec {
        path: "east-to-west".into(),
        speed: 10.0 / 3.6,
        reference: roadtrain::driver::ReferencePoint::SteerAxleCentre,
        comfort: None,
        reverse: false,
    };
    let entries = roadtrain_report::drive::run(&vehicles, &scene, &spec);
    let expected = roadtrain_report::drive::json("roundabout.geojson", &scene, &spec, &entries);
    // Compared as text: serde_json's number parsing may round a last digit differently.
    assert_eq!(outcome.document(), expected.to_string());
    let document: Value = serde_json::from_str(&outcome.document()).unwrap();
    assert_eq!(document["vehicles"].as_array().unwrap().len(), 3);
    for name in ["drive.json", "conflicts.geojson", "drive.html"] {
        assert!(outcome.text(name).is_some(), "{name}");
    }
    // The scene's paths for the picker.
    let s = parse(
        "scene",
        &json!({"file": "roundabout.geojson", "text": text}).to_string(),
    )
    .unwrap();
    let paths = bench::scene(&s, "").unwrap();
    assert!(paths["paths"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p["id"] == "east-to-west"));
    // A wrong path id is an error, not a row.
    let mut wrong = r.clone();
    wrong.path = "nowhere".into();
    let e = bench::drive(&wrong, &|_, _| {}).err().expect("refused");
    assert!(format!("{e:#}").contains("nowhere"), "{e:#}");
}

#[test]
fn waypoints_on_a_path_drive_as_that_path_and_bad_waypoints_are_refused() {
    let text = scene_text("roundabout.geojson");
    let scene = roadtrain::scene::geojson::read(&text, "roundabout.geojson").unwrap();
    let drawn = scene.path("east-to-west").unwrap();
    let points: Vec<[f64; 2]> = drawn.line.coords().map(|c| [c.x, c.y]).collect();
    let request = |path: &str, waypoints: Option<&[[f64; 2]]>| {
        let mut r = json!({
            "scene": {"file": "roundabout.geojson", "text": text},
            "path": path,
            "vehicles": [{"preset": "tractor-semitrailer"}],
        });
        if let Some(w) = waypoints {
            r["waypoints"] = json!(w);
        }
        parse::<DriveRequest>("drive", &r.to_string()).unwrap()
    };
    let named = bench::drive(&request("east-to-west", None), &|_, _| {}).unwrap();
    let clicked = bench::drive(&request("clicked", Some(&points)), &|_, _| {}).unwrap();
    // The same points make the same path: every figure of the drive is the same, only the
    // path's name differs.
    let mut a: Value = serde_json::from_str(&named.document()).unwrap();
    let b: Value = serde_json::from_str(&clicked.document()).unwrap();
    assert_eq!(b["path"], "clicked");
    a["path"] = json!("clicked");
    assert_eq!(a, b);
    assert!(b["vehicles"][0]["min_clearance_m"]["tyres"].is_number());
    // The areas swept, per vehicle and envelope, closed rings in the scene's local metres.
    let env: Value = serde_json::from_str(&clicked.text("envelopes.geojson").unwrap()).unwrap();
    assert_eq!(env["frame"], "local");
    let features = env["features"].as_array().unwrap();
    assert_eq!(features.len(), 2);
    for f in features {
        let ring = f["geometry"]["coordinates"][0].as_array().unwrap();
        assert!(ring.len() > 20, "{} points", ring.len());
        assert_eq!(ring.first(), ring.last());
        assert_eq!(f["properties"]["vehicle"], "tractor-semitrailer");
    }
    // Refused, naming the rule: a crossing, a repeated name, a point out of bounds, one point.
    let refused = |path: &str, w: &[[f64; 2]]| {
        let e = bench::drive(&request(path, Some(w)), &|_, _| {})
            .err()
            .expect("refused");
        format!("{e:#}")
    };
    let cross = refused("x", &[[0.0, 0.0], [40.0, 0.0], [40.0, 30.0], [20.0, -10.0]]);
    assert!(cross.contains("crosses itself"), "{cross}");
    let twice = refused("east-to-west", &points);
    assert!(
        twice.contains("a second path with id `east-to-west`"),
        "{twice}"
    );
    let far = refused("x", &[[0.0, 0.0], [2.0e5, 0.0]]);
    assert!(
        far.contains("waypoint 1") && far.contains("within"),
        "{far}"
    );
    let one = refused("x", &[[1.0, 1.0], [1.0, 1.0]]);
    assert!(one.contains("two distinct points"), "{one}");
    // The scene view's drawing: an SVG of the scene in metres.
    let s = parse(
        "scene",
        &json!({"file": "roundabout.geojson", "text": text}).to_string(),
    )
    .unwrap();
    let drawing = bench::scene(&s, "").unwrap()["drawing"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(drawing.starts_with("<svg") && drawing.contains("class=\"kerb\""));
}

/// The drawn path's vertices nearest every `spacing` metres of its length, as the browser test
/// clicks them (web/tests/page.mjs).
fn every(points: &[[f64; 2]], spacing: f64) -> Vec<[f64; 2]> {
    let mut stations = vec![0.0];
    for w in points.windows(2) {
        stations.push(stations.last().unwrap() + libm::hypot(w[1][0] - w[0][0], w[1][1] - w[0][1]));
    }
    let length = *stations.last().unwrap();
    let n = (length / spacing).round() as usize;
    let mut picks: Vec<usize> = Vec::new();
    for j in 0..=n {
        let s = length * j as f64 / n as f64;
        let k = (0..points.len())
            .min_by(|&a, &b| (stations[a] - s).abs().total_cmp(&(stations[b] - s).abs()))
            .unwrap();
        if !picks.contains(&k) {
            picks.push(k);
        }
    }
    picks.into_iter().map(|k| points[k]).collect()
}

#[test]
fn waypoints_close_on_a_tight_circle_drive_the_lane_and_sparse_ones_leave_it() {
    let text = scene_text("roundabout.geojson");
    let scene = roadtrain::scene::geojson::read(&text, "roundabout.geojson").unwrap();
    let lane: Vec<[f64; 2]> = scene
        .path("east-to-west")
        .unwrap()
        .line
        .coords()
        .map(|c| [c.x, c.y])
        .collect();
    let drive = |waypoints: Option<Vec<[f64; 2]>>| {
        let mut r = json!({
            "scene": {"file": "roundabout.geojson", "text": text},
            "path": if waypoints.is_some() { "clicked" } else { "east-to-west" },
            "vehicles": [{"preset": "tractor-semitrailer"}],
        });
        if let Some(w) = waypoints {
            r["waypoints"] = json!(w);
        }
        let r: DriveRequest = parse("drive", &r.to_string()).unwrap();
        let d: Value =
            serde_json::from_str(&bench::drive(&r, &|_, _| {}).unwrap().document()).unwrap();
        d["vehicles"][0].clone()
    };
    let drawn = drive(None);
    let dense = drive(Some(every(&lane, 4.0)));
    let sparse = drive(Some(every(&lane, 8.0)));
    // Every 4 m: the drawn lane's verdict, its least clearances within 3 cm.
    assert_eq!(dense["verdict"], drawn["verdict"]);
    for part in ["tyres", "body"] {
        let (a, b) = (
            dense["min_clearance_m"][part].as_f64().unwrap(),
            drawn["min_clearance_m"][part].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 0.03, "{part}: {a} m against {b} m");
    }
    // Every 8 m the curve through them leaves the 11 m circle's lane: the vehicle cannot
    // follow it (docs/web.md gives the figure).
    assert_eq!(sparse["verdict"], "off the drawn path");
    let off = sparse["departure"]["distance_m"].as_f64().unwrap();
    assert!((off - 0.56).abs() < 0.005, "{off} m off the drawn path");
}
