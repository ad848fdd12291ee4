//! `roadtrain drive` end to end on the shipped scenes: the verdicts and their ranking, the
//! files and their schema, determinism, and clear errors for broken scenes.

mod common;

use common::{chromium, Browser};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name)
}

fn drive(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .arg("drive")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The validator of `docs/drive.schema.json`.
fn drive_schema() -> jsonschema::Validator {
    let schema: serde_json::Value =
        serde_json::from_str(include_str!("../../../docs/drive.schema.json")).unwrap();
    jsonschema::validator_for(&schema).unwrap()
}

#[test]
fn the_wide_right_turn_ranks_the_layouts_and_writes_every_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let s = scene("t-junction.geojson");
    let o = drive(
        &[
            s.to_str().unwrap(),
            "--path",
            "right-turn-wide",
            "b-double",
            "ems-truck-dolly-semitrailer",
            "--histories",
        ],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(table.contains("limited by"), "{table}");
    let d = json(&out.join("drive.json"));
    let validator = drive_schema();
    let errors: Vec<String> = validator.iter_errors(&d).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    // The schema holds the file to its fields: without a verdict it is refused.
    let mut bad = d.clone();
    bad["vehicles"][1].as_object_mut().unwrap().remove("fits");
    assert!(!validator.is_valid(&bad));
    assert_eq!(d["path"], "right-turn-wide");
    let v = d["vehicles"].as_array().unwrap();
    // The EMS fits with room; the B-double's second semitrailer cuts the 12 m corner.
    assert_eq!(v[0]["vehicle"], "ems-truck-dolly-semitrailer");
    assert_eq!(v[0]["fits"], true);
    assert!(v[0]["min_clearance_m"]["tyres"].as_f64().unwrap() > 0.3);
    assert!(v[0]["conflicts"].as_array().unwrap().is_empty());
    assert_eq!(v[1]["vehicle"], "b-double");
    assert_eq!(v[1]["fits"], false);
    let conflicts = v[1]["conflicts"].as_array().unwrap();
    assert!(!conflicts.is_empty());
    for k in conflicts {
        assert_eq!(k["feature"], "north-east-kerb", "{k}");
        assert!(k["depth_m"].as_f64().unwrap() >= 0.0);
        for key in [
            "unit",
            "part",
            "time_s",
            "station_m",
            "x_m",
            "y_m",
            "start_time_s",
        ] {
            assert!(!k[key].is_null(), "{key} in {k}");
        }
    }
    assert!(v[1]["min_clearance_m"]["body"].as_f64().unwrap() < 0.0);
    for u in v[0]["units"].as_array().unwrap() {
        assert!(
            u["tyres"]["clearance_m"].is_f64() && u["body"]["part"].is_string(),
            "{u}"
        );
    }
    // The conflicts' GeoJSON: one point per conflict, in the scene's (local) frame, near the
    // 12 m corner about (15.5, 15.5).
    let g = json(&out.join("conflicts.geojson"));
    assert_eq!(g["type"], "FeatureCollection");
    assert_eq!(g["frame"], "local");
    let points = g["features"].as_array().unwrap();
    assert_eq!(points.len(), conflicts.len());
    for p in points {
        let c = p["geometry"]["coordinates"].as_array().unwrap();
        let (x, y) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
        let r = libm::hypot(x - 15.5, y - 15.5);
        assert!(
            r < 12.0 && r > 9.0,
            "({x}, {y}) at {r} m from the corner's centre"
        );
    }
    for f in [
        "ems-truck-dolly-semitrailer.csv",
        "b-double.csv",
        "b-double.svg",
        "drive.html",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // Deterministic: the same run gives the same bytes.
    let again = dir.path().join("again");
    assert!(drive(
        &[
            s.to_str().unwrap(),
            "--path",
            "right-turn-wide",
            "b-double",
            "ems-truck-dolly-semitrailer",
            "--histories",
        ],
        &again,
    )
    .status
    .success());
    for f in [
        "drive.json",
        "conflicts.geojson",
        "envelopes.geojson",
        "drive.html",
        "b-double.csv",
    ] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(again.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn an_opendrive_route_is_driven_like_a_geojson_path() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let s = scene("t-junction.xodr");
    let o = drive(&[s.to_str().unwrap(), "--path=-90,-1.75:1.75,90"], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = json(&out.join("drive.json"));
    assert_eq!(d["path"], "-90,-1.75:1.75,90");
    assert_eq!(d["vehicles"][0]["fits"], true);
    assert!(out.join("drive.html").is_file());
}

#[test]
fn broken_scenes_and_unknown_paths_are_clear_errors_with_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.geojson");
    std::fs::write(
        &bad,
        r#"{"type": "FeatureCollection", "frame": "local", "features": [
        {"type": "Feature", "id": "island", "properties": {"kind": "obstacle"},
         "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 4]]]}}]}"#,
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = drive(&[bad.to_str().unwrap(), "--path", "p"], &out);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("bad.geojson") && e.contains("`island`") && e.contains("unclosed"),
        "{e}"
    );
    assert!(!out.exists());
    let s = scene("roundabout.geojson");
    let o = drive(&[s.to_str().unwrap(), "--path", "east-to-nowhere"], &out);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("no path `east-to-nowhere`") && e.contains("east-to-north"),
        "{e}"
    );
    assert!(!out.exists());
    let o = drive(
        &[
            s.to_str().unwrap(),
            "--path",
            "east-to-north",
            "--speed",
            "0",
        ],
        &out,
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--speed"));
}

#[test]
fn the_drive_page_opens_in_a_headless_browser_and_draws_the_vehicle() {
    let Some(browser) = chromium() else {
        return;
    };
    // Kept under target/ so people can look at the page.
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("drive-roundabout");
    let s = scene("roundabout.geojson");
    let o = drive(
        &[
            s.to_str().unwrap(),
            "--path",
            "east-to-south",
            "b-double",
            "tractor-semitrailer",
        ],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Time histories only when asked; the drawings always.
    assert!(!out.join("b-double.csv").exists());
    let drawing = std::fs::read_to_string(out.join("b-double.svg")).unwrap();
    assert!(drawing.contains("class=\"tyres\"") && drawing.contains("class=\"hit\""));
    let dom = Browser::new(browser, &out.join("drive.html")).dom_without_console_messages();
    assert!(dom.contains("id=\"ranking\""));
    // The script drew the first vehicle's envelopes, its conflicts, the units of the first
    // frame, the scale bar and the north arrow.
    assert!(
        dom.contains("class=\"tyres\"") && dom.contains("class=\"bodies\""),
        "no envelopes"
    );
    assert!(dom.contains("class=\"unit\""), "no animation frame");
    assert!(
        dom.contains(" m</text>") && dom.contains(">N</text>"),
        "no scale bar or north arrow"
    );
    let shot = out.join("drive.png");
    let o = Browser::new(browser, &out.join("drive.html")).run(&[
        "--window-size=1200,1100",
        &format!("--screenshot={}", shot.display()),
    ]);
    assert!(o.status.success() && shot.exists());
}

/// `--reverse`: the EMS backs into the loading dock's bay; drive.json has the reversing
/// measures and stays valid; the options that do not apply backwards are refused.
#[test]
fn backing_into_the_loading_dock_writes_the_reversing_measures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dock");
    let s = scene("loading-dock.geojson");
    let args = [
        s.to_str().unwrap(),
        "--path",
        "reverse-into-bay",
        "--reverse",
        "--speed",
        "5",
    ];
    let o = drive(&args, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = json(&out.join("drive.json"));
    let validator = drive_schema();
    let errors: Vec<String> = validator.iter_errors(&d).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    let v = &d["vehicles"][0];
    assert_eq!(v["fits"], true);
    let r = &v["reversing"];
    assert!(r["tracking_error_m"].as_f64().unwrap() < 0.2, "{r}");
    assert_eq!(r["articulation"].as_array().unwrap().len(), 2);
    let mut bad = d.clone();
    bad["vehicles"][0]["reversing"]
        .as_object_mut()
        .unwrap()
        .remove("tracking_error_m");
    assert!(!validator.is_valid(&bad));
    let o = drive(
        &[
            s.to_str().unwrap(),
            "--path",
            "reverse-into-bay",
            "--reverse",
            "--lateral-acceleration",
            "1",
        ],
        &dir.path().join("x"),
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--reverse"));
    assert!(!dir.path().join("x").exists());
}

/// Every coordinate of a local-frame GeoJSON scene, flattened.
fn scene_points(v: &serde_json::Value, out: &mut Vec<(f64, f64)>) {
    match v {
        serde_json::Value::Array(a) if a.len() >= 2 && a.iter().all(|x| x.is_number()) => {
            out.push((a[0].as_f64().unwrap(), a[1].as_f64().unwrap()))
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| scene_points(x, out)),
        _ => {}
    }
}

#[test]
fn the_first_view_is_the_turn_within_the_scene_and_no_clearance_reads_minus_zero() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let s = scene("t-junction.geojson");
    let o = drive(&[s.to_str().unwrap(), "--path", "right-turn-wide"], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(out.join("drive.html")).unwrap();
    let home: Vec<f64> = html
        .split("var home = [")
        .nth(1)
        .unwrap()
        .split(']')
        .next()
        .unwrap()
        .split(", ")
        .map(|v| v.parse().unwrap())
        .collect();
    // The scene's extent in the page's frame (y down) with the 5 % margin of the whole view.
    let scene_json = json(&s);
    let mut pts = Vec::new();
    for f in scene_json["features"].as_array().unwrap() {
        scene_points(&f["geometry"]["coordinates"], &mut pts);
    }
    let (x0, x1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y0, y1) = pts
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(-p.1), b.max(-p.1)));
    let m = 0.05 * (x1 - x0).max(y1 - y0) + 0.01;
    assert!(home[0] >= x0 - m && home[0] + home[2] <= x1 + m, "{home:?}");
    assert!(home[1] >= y0 - m && home[1] + home[3] <= y1 + m, "{home:?}");
    // The turn (the corner at x = 3.5…15.5, y = 3.5…15.5) is in view, with room around it;
    // the empty ground south of the south kerb (y = −3.5) is not, beyond the margin.
    assert!(home[0] < 0.0 && home[0] + home[2] > 20.0, "{home:?}");
    assert!(home[1] < -20.0 && home[1] + home[3] > 3.5, "{home:?}");
    assert!(home[1] + home[3] <= 3.5 + m, "{home:?}");
    // A clearance that rounds to zero is written 0.00 (the Nordic combination's tyres come
    // within a millimetre of a kerb on the roundabout).
    let out = dir.path().join("r");
    let s = scene("roundabout.geojson");
    let o = drive(
        &[
            s.to_str().unwrap(),
            "--path",
            "east-to-west",
            "nordic-truck-dolly-semitrailer",
        ],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = json(&out.join("drive.json"));
    let tyres = d["vehicles"][0]["min_clearance_m"]["tyres"]
        .as_f64()
        .unwrap();
    assert!(tyres < 0.0 && tyres > -0.005, "{tyres}");
    let html = std::fs::read_to_string(out.join("drive.html")).unwrap();
    assert!(html.contains(">0.00<") && !html.contains(">-0.00<"));
}

#[test]
fn the_exit_status_is_3_for_a_run_that_did_not_complete_and_4_for_a_conflict_under_strict() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene("t-junction.geojson");
    // Each drive into a directory of its own: (exit status, standard error).
    let run = |name: &str, args: &[&str]| {
        let o = drive(
            &[&[s.to_str().unwrap()][..], args].concat(),
            &dir.path().join(name),
        );
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    // A conflict is a verdict, not a failure of the command: exit 0, unless --strict.
    let conflict = ["--path", "right-turn-wide", "b-double"];
    assert_eq!(run("a", &conflict).0, Some(0));
    let (code, err) = run("b", &[&conflict[..], &["--strict"]].concat());
    assert_eq!(code, Some(4), "{err}");
    assert!(err.contains("FAIL (--strict): b-double"), "{err}");
    // A vehicle that fits passes --strict.
    let fits = [
        "--path",
        "right-turn-wide",
        "ems-truck-dolly-semitrailer",
        "--strict",
    ];
    assert_eq!(run("c", &fits).0, Some(0));
    // At 40 km/h the tractor–semitrailer jackknifes in the turn: no verdict, status 3 (the
    // status of every command for work that did not complete; 2 is a usage error).
    let (code, err) = run(
        "d",
        &[
            "--path",
            "right-turn",
            "tractor-semitrailer",
            "--speed",
            "40",
        ],
    );
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("did not complete"), "{err}");
}
