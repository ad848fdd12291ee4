//! `roadtrain assess` end to end: every file, the summary against the shipped schema, the EU
//! ring against its closed form, and the report in a headless browser.

mod common;

use common::{chromium, Browser};
use std::path::Path;
use std::process::Command;

fn assess(vehicle: Option<&str>, out: &Path) -> String {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_roadtrain"));
    cmd.arg("assess");
    if let Some(v) = vehicle {
        cmd.arg(v);
    }
    let o = cmd.arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn assess_writes_every_file_and_a_valid_summary() {
    let dir = tempfile::tempdir().unwrap();
    let table = assess(None, dir.path());
    assert!(
        table.contains("low-speed swept path") && table.contains("static rollover threshold"),
        "{table}"
    );
    for f in [
        "summary.json",
        "report.html",
        "pbs-low-speed-turn.csv",
        "eu-turning-circle.csv",
        "pbs-lane-change.csv",
        "iso14791-lane-change.csv",
        "pulse-steer.csv",
        "steady-circle.csv",
        "pbs-low-speed-turn.events.csv",
        "swept-path-pbs-low-speed-turn.svg",
        "swept-path-pbs-low-speed-turn.geojson",
        "swept-path-eu-turning-circle.svg",
        "swept-path-eu-turning-circle.geojson",
        "stability.json",
        "eigenvalues.csv",
        "frequency-response.csv",
        "root-locus.svg",
        "damping.svg",
        "rwa.svg",
        "longitudinal-acceleration.csv",
        "longitudinal-acceleration.events.csv",
        "longitudinal-startability.csv",
    ] {
        assert!(dir.path().join(f).exists(), "{f} missing");
    }
    let s = summary(dir.path());
    let schema: serde_json::Value =
        serde_json::from_str(include_str!("../../../docs/summary.schema.json")).unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let errors: Vec<String> = validator.iter_errors(&s).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(s["vehicle"], "ems-truck-dolly-semitrailer");
    // Every limit says where it stands (docs/standards.md).
    for (id, standing) in [
        ("lssp", "secondary source"),
        ("rearward_amplification", "secondary source"),
        ("frontal_swing_mod", "to be confirmed"),
        ("eu_ring_inner_radius", "primary source"),
        ("eu_tail_swing", "to be confirmed"),
    ] {
        assert_eq!(s["measures"][id]["limit_source"], standing, "{id}");
    }
    assert!(
        table.contains("(limit: secondary source)") && table.contains("(limit: to be confirmed)")
    );
    // The EMS's sway oscillates: its yaw damping is there too.
    assert!(s["measures"]["yaw_damping"]["value"].as_f64().unwrap() > 0.0);
    // The four longitudinal PBS measures, found by their searches, with levels.
    for (id, unit) in [
        ("startability", "%"),
        ("gradeability_a", "%"),
        ("gradeability_b", "km/h"),
        ("acceleration_capability", "s"),
    ] {
        let m = &s["measures"][id];
        assert_eq!(m["status"], "measured", "{id}: {m}");
        assert_eq!(m["unit"], unit, "{id}");
        assert_eq!(m["manoeuvre"], "longitudinal", "{id}");
        let level = m["level"].as_u64().unwrap_or(0);
        assert!((1..=4).contains(&level) && m["pass"] == true, "{id}: {m}");
    }
    // The GeoJSON parses and closes its polygon.
    let g: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("swept-path-pbs-low-speed-turn.geojson")).unwrap(),
    )
    .unwrap();
    let ring = g["features"][0]["geometry"]["coordinates"][0]
        .as_array()
        .unwrap();
    assert_eq!(ring.first(), ring.last());
    // The report is one file: no external references.
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    assert!(html.contains("id=\"measures-table\"") && html.contains("<svg"));
    // The longitudinal section plots engine speed, clutch slip, gear and wheel slip.
    for title in [
        "id=\"longitudinal\"",
        "acceleration: engine speed and clutch slip",
        "acceleration: gear",
        "acceleration: slip of the driven wheels",
        "startability: engine speed and clutch slip",
    ] {
        assert!(html.contains(title), "{title} missing from the report");
    }
    let events =
        std::fs::read_to_string(dir.path().join("longitudinal-acceleration.events.csv")).unwrap();
    assert!(events.contains("shift up from gear 1 to 2"), "{events}");
}

#[test]
fn eu_ring_of_the_tractor_semitrailer_matches_the_closed_form() {
    // Closed form C6 of docs/validation.md: the outer front corner (FOH 1.45 m ahead of the front axle, 1.275 m
    // out) on 12.5 m puts the drive axle on ρ1 = √(12.5² − (L1 + FOH)²) − 1.275; the
    // semitrailer's inner side then runs at √(ρ1² + e² − L2²) − 1.275, with L1 = 3.80 m, the
    // fifth wheel e = 0.50 m ahead of the drive axle and L2 = 7.70 m to the tridem centre.
    let dir = tempfile::tempdir().unwrap();
    assess(Some("tractor-semitrailer"), dir.path());
    let s = summary(dir.path());
    let measured = s["measures"]["eu_ring_inner_radius"]["value"]
        .as_f64()
        .unwrap();
    let rho1 = (12.5f64.powi(2) - (3.80f64 + 1.45).powi(2)).sqrt() - 1.275;
    let inner = (rho1 * rho1 + 0.5f64.powi(2) - 7.70f64.powi(2)).sqrt() - 1.275;
    eprintln!("EU ring inner radius: measured {measured:.4} m, closed form {inner:.4} m");
    assert!((measured - inner).abs() < 0.05, "{measured} vs {inner}");
}

#[test]
fn a_manoeuvre_the_vehicle_fails_inside_its_window_is_a_fail_with_its_reason() {
    // The tractor–semitrailer on glare ice (its tyres realise μ 0.064): at 88 km/h the
    // lane changes and the steady circle end early (the combination slides to a stop or
    // jackknifes) inside the window their measures read, while the walking-speed turns
    // complete. The vehicle failed those tests: each of their measures is a FAIL with the
    // reason, no value; the assessment is complete (nothing failed numerically), exit 0.
    let dir = tempfile::tempdir().unwrap();
    let vehicle = dir.path().join("ice.toml");
    let text = roadtrain::vehicle::presets::find("tractor-semitrailer")
        .unwrap()
        .toml
        .replace(".tir\" }", ".tir\", friction_coefficient = 0.064 }");
    std::fs::write(&vehicle, text).unwrap();
    let out = dir.path().join("a");
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .arg("assess")
        .arg(&vehicle)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{table}");
    let s = summary(&out);
    let schema: serde_json::Value =
        serde_json::from_str(include_str!("../../../docs/summary.schema.json")).unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let errors: Vec<String> = validator.iter_errors(&s).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(s["complete"], true);
    let mut failed = 0;
    for (name, m) in s["manoeuvres"].as_object().unwrap() {
        let completed = m["stop"] == "reached the end time";
        for (id, v) in s["measures"].as_object().unwrap() {
            if v["manoeuvre"] != name.as_str() {
                continue;
            }
            if completed {
                // A completed run gives a value, or says why it cannot (the lane change's
                // steer axle missing its path on ice).
                assert!(
                    v["status"] == "measured"
                        || (v["status"] == "not_measured" && v["why"].is_string()),
                    "{id}: {v}"
                );
            } else {
                failed += 1;
                assert_eq!(v["status"], "failed", "{id}");
                assert!(v["value"].is_null() && v["pass"] == false, "{id}: {v}");
                let why = v["why"].as_str().unwrap();
                assert!(why.contains(m["stop"].as_str().unwrap()), "{id}: {why}");
                assert!(why.contains("inside the test's window"), "{id}: {why}");
            }
        }
    }
    assert!(failed >= 3, "the lane changes should fail on ice: {table}");
    // The terminal table says FAIL with the reason on every such line.
    let lines: Vec<&str> = table
        .lines()
        .filter(|l| l.contains("inside the test's window"))
        .collect();
    assert_eq!(lines.len(), failed, "{table}");
    assert!(lines
        .iter()
        .all(|l| l.split_whitespace().any(|w| w == "FAIL")));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("inside the test&#39;s window") || html.contains("inside the test's window")
    );
}

#[test]
fn the_report_opens_in_a_headless_browser_without_errors() {
    let Some(browser) = chromium() else {
        return;
    };
    // Kept under target/ so people can look at the report and its screenshot.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("assessment");
    assess(None, &dir);
    let browser = Browser::new(browser, &dir.join("report.html"));
    let dom = browser.dom_without_console_messages();
    assert!(dom.contains("id=\"measures-table\""));
    // Six manoeuvres × (a plan and four charts), the vehicle drawing and the three
    // stability plots.
    assert!(dom.matches("<svg").count() > 6 * 5 + 3, "plots missing");
    assert!(dom.contains("id=\"stability-table\"") && dom.contains("Root locus"));
    // The animation script drew the combination into the first plan.
    assert!(
        dom.contains("rgba(230,85,13,.35)"),
        "animation did not draw"
    );
    let probe = probe_page(
        &dir.join("report.html"),
        "return {height:document.body.scrollHeight};",
    );
    let dom: String = Browser::new(browser.path, &probe)
        .run(&["--window-size=1100,900", "--dump-dom"])
        .stdout
        .iter()
        .map(|&b| b as char)
        .collect();
    let height = probe_result(&dom)["height"].as_f64().unwrap().min(16000.0);
    let shot = dir.join("report.png");
    let o = browser.run(&[
        &format!("--window-size=1100,{height:.0}"),
        &format!("--screenshot={}", shot.display()),
    ]);
    assert!(o.status.success() && shot.exists());
    eprintln!("report and screenshot: {}", dir.display());
}

/// Writes a copy of `page` with a script that measures the layout after load and puts the
/// result (JSON) into the body's `data-probe` attribute; returns that copy's path.
fn probe_page(page: &Path, script: &str) -> std::path::PathBuf {
    let html = std::fs::read_to_string(page).unwrap();
    let probe = page.with_file_name("probe.html");
    let body = format!("<script>window.addEventListener('load',function(){{var r=(function(){{{script}}})();document.body.setAttribute('data-probe',JSON.stringify(r));}});</script></body>");
    std::fs::write(&probe, html.replace("</body>", &body)).unwrap();
    probe
}

/// The `data-probe` JSON of a dumped DOM.
fn probe_result(dom: &str) -> serde_json::Value {
    let start = dom.find("data-probe=\"").expect("the probe ran") + 12;
    let end = dom[start..].find('"').unwrap() + start;
    serde_json::from_str(&dom[start..end].replace("&quot;", "\"")).unwrap()
}

#[test]
fn the_comparison_of_every_preset_reads_at_a_glance() {
    // Kept under target/ so people can look at the comparison and its screenshot.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("comparison");
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(["compare", "all", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    // Every preset completes what its measures need (the doubles fold only after the
    // ring's prescribed 360°): the exit is 0.
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut reader = csv::Reader::from_path(dir.join("compare.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let cell = |id: &str, column: &str| -> String {
        let k = header
            .iter()
            .position(|h| h == column)
            .unwrap_or_else(|| panic!("{column}"));
        rows.iter().find(|r| &r[0] == id).unwrap()[k].to_string()
    };
    // Each vehicle against its own limits: RA's limit follows each vehicle's SRT.
    let vehicles: Vec<&str> = header[3..].iter().step_by(5).map(String::as_str).collect();
    // Every preset but the seed fixture.
    assert_eq!(
        vehicles.len(),
        roadtrain::vehicle::presets::PRESETS.len() - 1,
        "{vehicles:?}"
    );
    let ra: Vec<String> = vehicles
        .iter()
        .map(|v| cell("rearward_amplification", &format!("{v}_limit")))
        .filter(|l| !l.is_empty())
        .collect();
    let mut distinct = ra.clone();
    distinct.sort();
    distinct.dedup();
    assert!(distinct.len() > 3, "RA limits {ra:?}");
    for v in vehicles
        .iter()
        .filter(|v| !ra.is_empty() && !cell("rearward_amplification", v).is_empty())
    {
        let (value, limit): (f64, f64) = (
            cell("rearward_amplification", v).parse().unwrap(),
            cell("rearward_amplification", &format!("{v}_limit"))
                .parse()
                .unwrap(),
        );
        let verdict = cell("rearward_amplification", &format!("{v}_verdict"));
        assert_eq!(
            verdict == "pass",
            value <= limit,
            "{v}: {value} against {limit}: {verdict}"
        );
    }
    // The doubles fold after the EU ring's prescribed 360°: its radii are measured, and the
    // steady state, which they do not have, is a FAIL with why.
    for v in ["a-double", "b-double"] {
        let inner: f64 = cell("eu_ring_inner_radius", v).parse().unwrap();
        assert!(inner < 5.3, "{v}: {inner}");
        assert_eq!(
            cell("eu_ring_inner_radius_steady", &format!("{v}_verdict")),
            "FAIL"
        );
        assert!(
            cell("eu_ring_inner_radius_steady", &format!("{v}_note")).contains("no steady state")
        );
    }
    let html = std::fs::read_to_string(dir.join("compare.html")).unwrap();
    assert!(html.contains("no steady state") && html.contains("per vehicle"));
    let Some(browser) = chromium() else {
        return;
    };
    assert!(Browser::new(browser, &dir.join("compare.html"))
        .dom_without_console_messages()
        .contains("id=\"compare-table\""));
    // At 1400 px the thirteen vehicles fit; narrower, the measure column stays in view while
    // the vehicles scroll under it.
    let probe = probe_page(
        &dir.join("compare.html"),
        "var t=document.getElementById('compare-table'),th=t.querySelectorAll('thead th.veh'),box=document.querySelector('.scroll');\
         var fit=th[th.length-1].getBoundingClientRect().right;box.scrollLeft=box.scrollWidth;\
         var m=t.querySelector('tbody td.m').getBoundingClientRect(),first=th[0].getBoundingClientRect();\
         return {vehicles:th.length,right:fit,width:innerWidth,box:box.getBoundingClientRect().left,measure:m.left,first:first.left,scrolled:box.scrollLeft,height:document.body.scrollHeight};",
    );
    let wide = probe_result(
        &Browser::new(browser, &probe)
            .run(&["--window-size=1400,900", "--dump-dom"])
            .stdout
            .iter()
            .map(|&b| b as char)
            .collect::<String>(),
    );
    assert_eq!(wide["vehicles"], vehicles.len());
    assert!(wide["right"].as_f64().unwrap() <= 1400.0, "{wide}");
    let narrow = probe_result(
        &Browser::new(browser, &probe)
            .run(&["--window-size=800,900", "--dump-dom"])
            .stdout
            .iter()
            .map(|&b| b as char)
            .collect::<String>(),
    );
    assert!(narrow["scrolled"].as_f64().unwrap() > 100.0, "{narrow}");
    assert!(
        (narrow["measure"].as_f64().unwrap() - narrow["box"].as_f64().unwrap()).abs() < 2.0,
        "{narrow}"
    );
    assert!(
        narrow["first"].as_f64().unwrap() < narrow["measure"].as_f64().unwrap(),
        "{narrow}"
    );
    let height = wide["height"].as_f64().unwrap().min(16000.0);
    let shot = dir.join("compare.png");
    let o = Browser::new(browser, &dir.join("compare.html")).run(&[
        &format!("--window-size=1400,{height:.0}"),
        &format!("--screenshot={}", shot.display()),
    ]);
    assert!(o.status.success() && shot.exists());
    eprintln!("comparison and screenshot: {}", dir.display());
}

/// Runs `roadtrain assess` with `args`, returning its exit code and stderr.
fn assess_with(args: &[&str]) -> (Option<i32>, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .arg("assess")
        .args(args)
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into())
}

#[test]
fn an_assessment_records_its_settings_and_replays_identically_apart_from_the_date() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("first");
    let (code, err) = assess_with(&[
        "tractor-semitrailer",
        "--rules",
        "pbs",
        "--level",
        "2",
        "--mu",
        "0.9",
        "--direction",
        "right",
        "--out",
        first.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let s = summary(&first);
    assert_eq!(s["settings"]["rules"], "pbs");
    assert_eq!(s["settings"]["level"], 2);
    assert_eq!(s["settings"]["mu"], 0.9);
    assert_eq!(s["settings"]["direction"], "right");
    assert_eq!(s["rules"]["level"], 2);
    assert_eq!(s["program"]["version"], env!("CARGO_PKG_VERSION"));
    // The vehicle text is the preset's, with its hash.
    let text = s["vehicle_file"]["text"].as_str().unwrap();
    let preset = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(["preset", "tractor-semitrailer"])
        .output()
        .unwrap();
    assert_eq!(text.as_bytes(), preset.stdout.as_slice());
    let hash = s["vehicle_file"]["sha256"].as_str().unwrap();
    assert_eq!(hash.len(), 64);
    // Level 2 judges LSSP by its 8.7 m threshold; the runs turned right.
    assert_eq!(s["measures"]["lssp"]["limit"], 8.7);
    assert_eq!(s["manoeuvres"]["pbs-lane-change"]["direction"], "right");
    // The replay, from summary.json alone, gives the same document apart from the date.
    let second = dir.path().join("second");
    let (code, err) = assess_with(&[
        "--replay",
        first.join("summary.json").to_str().unwrap(),
        "--out",
        second.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let mut a = s.clone();
    let mut b = summary(&second);
    a["date"] = serde_json::Value::Null;
    b["date"] = serde_json::Value::Null;
    assert_eq!(a, b);
    for csv in ["pbs-lane-change.csv", "eu-turning-circle.csv"] {
        assert_eq!(
            std::fs::read(first.join(csv)).unwrap(),
            std::fs::read(second.join(csv)).unwrap(),
            "{csv}"
        );
    }
    // A replay takes no settings of its own.
    let (code, err) = assess_with(&[
        "--replay",
        first.join("summary.json").to_str().unwrap(),
        "--mu",
        "0.5",
        "--out",
        dir.path().join("third").to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1));
    assert!(err.contains("--replay takes the settings"), "{err}");
    // Tampered records are refused, naming the member, and nothing is written.
    let tampered = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut t = s.clone();
        edit(&mut t);
        let file = dir.path().join("tampered.json");
        std::fs::write(&file, t.to_string()).unwrap();
        let out = dir.path().join("tampered-out");
        let (code, err) = assess_with(&[
            "--replay",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        (code, err, out.exists())
    };
    let edited = |t: &mut serde_json::Value| {
        let text = t["vehicle_file"]["text"]
            .as_str()
            .unwrap()
            .replace("tractor", "Tractor");
        t["vehicle_file"]["text"] = text.into();
    };
    for (edit, says) in [
        (
            &edited as &dyn Fn(&mut serde_json::Value),
            "vehicle_file.sha256",
        ),
        (
            &|t: &mut serde_json::Value| t["vehicle_file"]["sha256"] = "00ff".into(),
            "vehicle_file.sha256",
        ),
        (
            &|t: &mut serde_json::Value| {
                t.as_object_mut().unwrap().remove("program");
            },
            "program",
        ),
        (
            &|t: &mut serde_json::Value| t["settings"]["mu"] = "0.5".into(),
            "settings.mu = \"0.5\"",
        ),
        (
            &|t: &mut serde_json::Value| t["settings"]["mu"] = 5.0.into(),
            "settings.mu = 5.0",
        ),
        (
            &|t: &mut serde_json::Value| t["settings"]["level"] = "2".into(),
            "settings.level",
        ),
        (
            &|t: &mut serde_json::Value| t["settings"]["level"] = 1.5.into(),
            "settings.level",
        ),
        (
            &|t: &mut serde_json::Value| t["settings"]["level"] = true.into(),
            "settings.level",
        ),
    ] {
        let (code, err, wrote) = tampered(edit);
        assert_eq!(code, Some(1), "{says}: {err}");
        assert!(err.contains(says) && !err.contains("--mu"), "{says}: {err}");
        assert!(!wrote, "{says}: output written");
    }
    // Another program version replays with a warning.
    let (code, err, _) =
        tampered(&|t: &mut serde_json::Value| t["program"]["version"] = "99.0.0".into());
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("written by roadtrain 99.0.0") && err.contains("results may differ"),
        "{err}"
    );
}

#[test]
fn each_rule_set_judges_its_own_measures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("eu");
    let (code, err) = assess_with(&[
        "tractor-semitrailer",
        "--rules",
        "eu",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let s = summary(&out);
    assert_eq!(s["rules"]["name"], "eu");
    // Under the EU rules the ring is judged and the PBS measures are informative.
    assert_eq!(s["measures"]["eu_ring_inner_radius"]["limit"], 5.3);
    assert_eq!(
        s["measures"]["eu_ring_inner_radius"]["limit_source"],
        "primary source"
    );
    assert!(s["measures"]["lssp"]["limit"].is_null() && s["measures"]["lssp"]["pass"].is_null());
    let out = dir.path().join("nordic");
    let (code, err) = assess_with(&[
        "tractor-semitrailer",
        "--rules",
        "nordic-draft",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(code == Some(0), "{err}");
    let s = summary(&out);
    assert_eq!(
        s["measures"]["rearward_amplification_yaw_iso"]["limit"],
        2.4
    );
    assert_eq!(s["measures"]["hsto_iso"]["limit"], 0.8);
    assert!(s["measures"]["rearward_amplification"]["limit"].is_null());
    // The draft's startability runs on its own road, μ = 0.35 at the drive tyres: lower than on
    // the dry road the EU assessment above ran it on (informative there).
    let eu = summary(&dir.path().join("eu"));
    let start = &s["measures"]["startability"];
    assert_eq!(start["limit"], 12.0);
    assert!(
        start["how"]
            .as_str()
            .unwrap()
            .contains("peak friction 0.35"),
        "{start}"
    );
    assert!(eu["measures"]["startability"]["limit"].is_null());
    let (wet, dry) = (
        start["value"].as_f64().unwrap(),
        eu["measures"]["startability"]["value"].as_f64().unwrap(),
    );
    assert!(wet > 0.0 && wet < dry, "μ 0.35: {wet} %, dry: {dry} %");
    assert_eq!(s["measures"]["gradeability_b"]["limit"], 70.0);
    assert_eq!(
        s["measures"]["gradeability_b"]["value"],
        eu["measures"]["gradeability_b"]["value"]
    );
    // The draft guides the body corner, so frontal swing (from the steer tyre's path) is
    // not measured, with why.
    assert_eq!(s["measures"]["frontal_swing"]["status"], "not_measured");
    // A level belongs to the PBS rules only.
    let (code, err) = assess_with(&[
        "--rules",
        "eu",
        "--level",
        "2",
        "--out",
        dir.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1));
    assert!(err.contains("levels belong to the `pbs` rules"), "{err}");
}

/// Every drawing of a document: no text on another text, none on data.
fn layout_problems(file: &Path) -> Vec<String> {
    let doc = std::fs::read_to_string(file).unwrap();
    let drawings = roadtrain_report::svg_check::drawings(&doc);
    assert!(!drawings.is_empty(), "no drawings in {}", file.display());
    drawings
        .iter()
        .flat_map(|svg| {
            let title = svg
                .split("<title>")
                .nth(1)
                .and_then(|t| t.split("</title>").next())
                .unwrap_or("")
                .to_string();
            roadtrain_report::svg_check::problems(svg, 0.5)
                .into_iter()
                .map(move |p| format!("{}: {title}: {p}", file.display()))
        })
        .collect()
}

#[test]
fn the_drawings_keep_their_text_off_each_other_and_off_the_data() {
    let dir = tempfile::tempdir().unwrap();
    assess(None, dir.path());
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(["compare", "tractor-semitrailer", "a-double", "--out"])
        .arg(dir.path().join("compare"))
        .output()
        .unwrap();
    // The A-double FAILs the EU ring: a verdict, and the command's status is 0 all the same.
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success() && stdout.contains("FAIL"), "{stderr}");
    let mut problems = Vec::new();
    for f in [
        "report.html",
        "swept-path-pbs-low-speed-turn.svg",
        "compare/compare.html",
    ] {
        problems.extend(layout_problems(&dir.path().join(f)));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // The pictures carry the verdict: the PBS turn's plan has its guide path, the LSSP and
    // tail-swing dimension lines and an inset; the ring's has the directive's two circles.
    let report = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    for text in [
        "guide path: outer steer tyre",
        "LSSP ",
        "tail swing ",
        "frontal swing ",
        "pbs-low-speed-turn: enlarged",
        "eu-turning-circle: enlarged",
        "EU outer circle R 12.50 m",
        "EU inner circle R 5.30 m",
        "inner radius ",
    ] {
        assert!(report.contains(text), "the report lacks `{text}`");
    }
}

#[test]
fn a_double_that_folds_after_the_prescribed_ring_is_measured_and_fails() {
    // The A-double folds its last hinge in the ring's extra turns, after the prescribed 360°:
    // the window of the radii was covered, so they are measured and judged; the steady state
    // does not exist, and the summary says which unit and which radii.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let (code, stderr) =
        assess_with(&["a-double", "--rules", "eu", "--out", out.to_str().unwrap()]);
    assert!(code.is_some(), "{stderr}");
    let s = summary(&out);
    let m = &s["measures"];
    let inner = &m["eu_ring_inner_radius"];
    assert_eq!(inner["status"], "measured", "{inner}");
    assert!(inner["value"].as_f64().unwrap() < 5.30, "{inner}");
    assert_eq!(inner["pass"], false, "{inner}");
    assert!(
        inner["how"].as_str().unwrap().contains("jackknife"),
        "{inner}"
    );
    for id in ["eu_ring_inner_radius_steady", "eu_ring_outer_radius_steady"] {
        let steady = &m[id];
        assert_eq!(steady["status"], "failed", "{steady}");
        assert_eq!(steady["pass"], false, "{steady}");
        let why = steady["why"].as_str().unwrap();
        assert!(
            why.contains("no steady state")
                && why.contains("semitrailer2")
                && why.contains("wheelbase"),
            "{why}"
        );
    }
}

#[test]
fn strict_turns_a_fail_into_exit_status_4_and_still_writes_the_assessment() {
    // Judged by the EU rules the 25.25 m EMS cannot keep inside the 12.5 m / 5.3 m ring.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let (code, err) = assess_with(&["--rules", "eu", "--strict", "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(4), "{err}");
    assert!(err.contains("FAIL (--strict): eu_ring_"), "{err}");
    assert_eq!(
        summary(&out)["measures"]["eu_ring_inner_radius"]["pass"],
        false
    );
}

/// `roadtrain rollover` prints every SRT method's figure as the library computes it, and the
/// assessment's `srt` is the tilt table's, saying so.
#[test]
fn rollover_prints_every_method_and_assess_takes_the_tilt_table() {
    use roadtrain::vehicle::presets;
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .arg("rollover")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let tilt = roadtrain::tilt::tilt_table(&c).unwrap();
    let ramp =
        roadtrain::measure::ramp_steer_srt(&c, roadtrain::measure::RAMP_STEER_RATE, true).unwrap();
    let (qs, _) = roadtrain::measure::static_rollover_threshold(&c).unwrap();
    for (label, value) in [
        ("tilt table", tilt.srt_g),
        ("ramp steer", ramp.srt_g.unwrap()),
        ("Winkler", roadtrain::tilt::compliant_srt(&c)),
        ("quasi-static", qs / roadtrain::loads::GRAVITY),
    ] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(label))
            .unwrap_or_else(|| panic!("no {label} in {text}"));
        assert!(line.contains(&format!(" {value:.3}")), "{line}: {value}");
    }
    let dir = tempfile::tempdir().unwrap();
    assess(None, dir.path());
    let srt = &summary(dir.path())["measures"]["srt"];
    assert_eq!(srt["value"].as_f64().unwrap(), tilt.srt_g, "{srt}");
    assert!(
        srt["how"].as_str().unwrap().starts_with("tilt table"),
        "{srt}"
    );
    let bad = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(["rollover", "--rate", "0"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--rate"));
}
