//! Figures that cannot go stale: every figure README and the docs quote from the program's
//! results on the shipped presets is formatted here from a run of the program and looked up
//! in the text (whitespace and line breaks folded), so a change of the model that moves a
//! figure fails this test instead of leaving a stale number behind. Historical figures (a
//! "before" column, a benchmark's day) are not the program's output and are not checked.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn roadtrain(args: &[&str]) -> std::process::Output {
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "roadtrain {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A document's text with every run of whitespace folded to one space.
fn doc(name: &str) -> String {
    let text = std::fs::read_to_string(Path::new("../..").join(name)).unwrap();
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Collects the claims a document does not make.
struct Claims {
    missing: Vec<String>,
}

impl Claims {
    fn check(&mut self, name: &str, text: &str, claim: String) {
        let claim = claim.split_whitespace().collect::<Vec<_>>().join(" ");
        if !text.contains(&claim) {
            self.missing.push(format!("{name}: «{claim}»"));
        }
    }
}

/// A straight-braking run with `sets`, as `simulate` reports it: the stopping distance it
/// records \[m\], the wheels it locked, and the adhesion utilisation (mean deceleration from
/// full application at 1.3 s to ABS's cut-out speed over the dry road's μg) \[-\].
fn braking(dir: &Path, name: &str, sets: &[&str]) -> (f64, usize, f64) {
    let out = dir.join(format!("{name}.csv"));
    // `name` "static": the EMS file with its demand shared by the static axle loads.
    let file = dir.join("ems-static.toml");
    let mut args = vec!["simulate"];
    if name == "static" {
        args.push(file.to_str().unwrap());
    }
    args.extend(["--manoeuvre", "straight-braking"]);
    for s in sets {
        args.extend(["--set", s]);
    }
    args.extend([
        "--columns",
        "t_s,unit0_vx_m_s",
        "--out",
        out.to_str().unwrap(),
    ]);
    let o = roadtrain(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err
        .lines()
        .find(|l| l.contains("stopping distance: "))
        .unwrap_or_else(|| panic!("no stopping distance in {err}"));
    let after = line.split("stopping distance: ").nth(1).unwrap();
    let distance = after.split(' ').next().unwrap().parse().unwrap();
    let locked = err.lines().filter(|l| l.contains("wheel lock:")).count();
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let mut v = l.split(',').map(|x| x.parse::<f64>().unwrap());
            (v.next().unwrap(), v.next().unwrap())
        })
        .collect();
    let k0 = rows.iter().position(|r| r.0 >= 1.3).unwrap();
    let k1 = rows.iter().position(|r| r.1 < 15.0 / 3.6).unwrap();
    let mean = (rows[k0].1 - rows[k1].1) / (rows[k1].0 - rows[k0].0);
    (distance, locked, mean / (0.8 * 9.80665))
}

/// The locked straight-braking stop at a 1 g demand: the dolly's front axle's mean load over
/// the stop (full application at 1.3 s to 3 m/s) as a multiple of its static load \[-\].
fn dolly_pitch(dir: &Path) -> f64 {
    let out = dir.join("pitch.csv");
    let wheel = "wheel_dolly_a1_l_fz_n";
    let cols = format!("t_s,unit0_vx_m_s,{wheel}");
    roadtrain(&[
        "simulate",
        "--manoeuvre",
        "straight-braking",
        "--set",
        "decel_g=1",
        "--columns",
        &cols,
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    let k0 = rows.iter().position(|r| r[0] >= 1.3).unwrap();
    let k1 = rows.iter().position(|r| r[1] < 3.0).unwrap();
    let mean = rows[k0..k1].iter().map(|r| r[2]).sum::<f64>() / (k1 - k0) as f64;
    let c = roadtrain::vehicle::presets::load("ems-truck-dolly-semitrailer")
        .unwrap()
        .unwrap();
    let tyres = roadtrain::tyre::inspect::axle_tyres(&c);
    let dolly = tyres.iter().find(|a| a.name() == "dolly_a1").unwrap();
    mean / dolly.static_load
}

/// The stability study's least damping at `kmh` from its terminal table.
fn damping_at(table: &str, kmh: f64) -> f64 {
    let row = table
        .lines()
        .find(|l| l.trim_start().starts_with(&format!("{kmh:.0} km/h")))
        .unwrap_or_else(|| panic!("no row at {kmh} km/h in {table}"));
    row.split_whitespace().nth(4).unwrap().parse().unwrap()
}

/// compare.csv as (header, rows).
fn compare_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// One cell of docs/layouts.md's comparison table, from compare.csv: the value to two
/// decimals, bold with ✗ when it fails (the EU ring's inner radius against the directive's
/// 5.30 m), or what there is instead.
fn layout_cell(header: &[String], rows: &[Vec<String>], id: &str, vehicle: &str) -> String {
    let row = rows.iter().find(|r| r[0] == id).unwrap();
    let k = header.iter().position(|h| h == vehicle).unwrap();
    let (value, verdict, note) = (&row[k], &row[k + 1], &row[k + 4]);
    if value.is_empty() {
        return if note.starts_with("no steady state") {
            "**no steady state** ✗".into()
        } else if let Some(bound) = note.strip_prefix("> ") {
            let b: f64 = bound.split(' ').next().unwrap().parse().unwrap();
            format!("> {b:.2}")
        } else if verdict == "FAIL" {
            // A physical failure in the window: what happened.
            format!("**{}** ✗", note.split(':').next().unwrap())
        } else {
            verdict.clone()
        };
    }
    let v: f64 = value.parse().unwrap();
    let fails = verdict == "FAIL" || (id == "eu_ring_inner_radius" && v < 5.30);
    // TASP with its PBS level.
    let level = match &row[k + 3] {
        l if id == "tasp" && !l.is_empty() => format!(" (L{l})"),
        _ => String::new(),
    };
    if fails {
        format!("**{v:.2}** ✗")
    } else {
        format!("{v:.2}{level}")
    }
}

fn number_word(n: usize) -> &'static str {
    [
        "zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
        "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen",
    ][n]
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or(String::new(), |f| {
        f.to_uppercase().collect::<String>() + c.as_str()
    })
}

#[test]
fn readme_and_docs_quote_the_programs_figures() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let assess = d.join("assess");
    roadtrain(&["assess", "--out", assess.to_str().unwrap()]);
    let summary = json(&assess.join("summary.json"));
    let m = |id: &str| summary["measures"][id]["value"].as_f64().unwrap();
    let level = |id: &str| summary["measures"][id]["level"].as_u64().unwrap();
    let limit = |id: &str| summary["measures"][id]["limit"].as_f64().unwrap();
    let stab = d.join("stability");
    let o = roadtrain(&["stability", "--out", stab.to_str().unwrap()]);
    let table = String::from_utf8(o.stdout).unwrap();
    let s = json(&stab.join("stability.json"));
    let damping = |k: &str| s["least_damping"][k].as_f64().unwrap();
    let iso = s["extrapolated_zero_damping_speed_kmh"].as_f64().unwrap();
    let rwa = &s["rwa_peak"];
    let rwa_steer = &s["rwa_peak_steer_axle"];
    let turning = d.join("turning");
    roadtrain(&["stability", "--ay", "2", "--out", turning.to_str().unwrap()]);
    let t = json(&turning.join("stability.json"));
    let (abs, _, utilisation) = braking(d, "abs", &["decel_g=1", "abs=1"]);
    let (locked, locked_wheels, _) = braking(d, "locked", &["decel_g=1"]);
    // The same stop with the demand shared by the static axle loads.
    let fixed = d.join("ems-static.toml");
    let preset = roadtrain(&["preset", "ems-truck-dolly-semitrailer"]);
    std::fs::write(
        &fixed,
        String::from_utf8(preset.stdout).unwrap().replace(
            "brake_distribution = \"load_sensing\"",
            "brake_distribution = \"static\"",
        ),
    )
    .unwrap();
    let (_, _, fixed_utilisation) = braking(d, "static", &["decel_g=1", "abs=1"]);
    // The inspector at the load the locked stop pitches the dolly's front axle onto.
    let pitch = dolly_pitch(d);
    let o = roadtrain(&["tyre", "--json", "--load-factor", &pitch.to_string()]);
    let inspector: Value = serde_json::from_slice(&o.stdout).unwrap();
    let dolly_sliding = |case: &str| {
        inspector
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["axle_name"] == "dolly_a1" && r["load_case"] == case)
            .unwrap()["sliding_mu_x"]
            .as_f64()
            .unwrap()
    };
    let (sliding_static, sliding_pitched) = (dolly_sliding("static"), dolly_sliding("scaled"));
    let wheels = roadtrain::vehicle::presets::load("ems-truck-dolly-semitrailer")
        .unwrap()
        .unwrap()
        .wheels
        .len();

    let mut c = Claims {
        missing: Vec::new(),
    };
    let readme = doc("README.md");
    let r = |c: &mut Claims, claim: String| c.check("README.md", &readme, claim);
    r(&mut c, format!("swept path {:.2} m", m("lssp")));
    r(&mut c, format!("tail swing {:.2} m", m("tail_swing")));
    r(
        &mut c,
        format!("frontal swing {:.2} m)", m("frontal_swing")),
    );
    r(
        &mut c,
        format!(
            "cuts in to {:.2} m from the centre",
            m("eu_ring_inner_radius")
        ),
    );
    r(
        &mut c,
        format!(
            "and to {:.2} m once it has settled",
            m("eu_ring_inner_radius_steady")
        ),
    );
    r(
        &mut c,
        format!("annulus {:.2} m against 7.20 m", m("eu_ring_annulus")),
    );
    r(
        &mut c,
        format!(
            "kept within {:.0} mm of",
            1000.0 * m("steer_axle_path_error")
        ),
    );
    r(
        &mut c,
        format!(
            "rearward amplification is {:.2} (limit 5.7 × SRT = {:.2})",
            m("rearward_amplification"),
            limit("rearward_amplification")
        ),
    );
    r(
        &mut c,
        format!(
            "high-speed transient off-tracking {:.2} m (level {})",
            m("hsto"),
            level("hsto")
        ),
    );
    r(
        &mut c,
        format!(
            "yaw damping after a pulse at 100 km/h is {:.2}",
            m("yaw_damping")
        ),
    );
    r(
        &mut c,
        format!("SRT {:.2} g on a simulated tilt table", m("srt")),
    );
    r(
        &mut c,
        format!("TASP {:.2} m (level {})", m("tasp"), level("tasp")),
    );
    r(
        &mut c,
        format!(
            "damping {:.3} at 80 km/h, {:.3} at 88 km/h, {:.3} at 100 km/h",
            damping("80"),
            damping("88"),
            damping("100")
        ),
    );
    r(
        &mut c,
        format!(
            "(damping {:.3} there; ISO 14791's extrapolated zero-damping speed: {iso:.1} km/h)",
            damping_at(&table, 140.0)
        ),
    );
    r(&mut c, format!(
        "amplified most at {:.2} Hz: RWA {:.2} at 80 km/h CoG to CoG, {:.2} referred to the steer axle",
        rwa["frequency_hz"].as_f64().unwrap(),
        rwa["value"].as_f64().unwrap(),
        rwa_steer["value"].as_f64().unwrap()
    ));
    r(
        &mut c,
        format!(
            "startability {:.2} % (PBS level {}",
            m("startability"),
            level("startability")
        ),
    );
    r(
        &mut c,
        format!("gradeability A {:.2} %", m("gradeability_a")),
    );
    r(
        &mut c,
        format!("gradeability B {:.1} km/h", m("gradeability_b")),
    );
    r(
        &mut c,
        format!("100 m from rest in {:.2} s", m("acceleration_capability")),
    );
    r(
        &mut c,
        format!("stops in {abs:.1} m from the brake application"),
    );
    r(
        &mut c,
        format!("at an adhesion utilisation of {utilisation:.2} of the road"),
    );
    r(
        &mut c,
        format!("{locked:.1} m with {locked_wheels} of its {wheels} wheels locked"),
    );
    r(
        &mut c,
        format!("holds that axle below its grip (utilisation {fixed_utilisation:.2})"),
    );
    let presets = roadtrain(&["presets"]);
    let n = String::from_utf8_lossy(&presets.stdout).lines().count();
    r(
        &mut c,
        format!("{} presets ship", capitalised(number_word(n))),
    );
    let mut scenes: Vec<String> = std::fs::read_dir("../../scenes")
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            p.file_stem().unwrap().to_string_lossy().into_owned()
        })
        .collect();
    scenes.sort();
    scenes.dedup();
    r(
        &mut c,
        format!("{} scenes ship", capitalised(number_word(scenes.len()))),
    );

    let stability_md = doc("docs/stability.md");
    let st = |c: &mut Claims, claim: String| c.check("docs/stability.md", &stability_md, claim);
    st(
        &mut c,
        format!(
            "(the assessment's YDC, at 100 km/h: {:.2})",
            m("yaw_damping")
        ),
    );
    st(
        &mut c,
        format!(
            "least damping {:.3} at 80 km/h, {:.3} at 88 km/h, {:.3} at 100 km/h",
            damping("80"),
            damping("88"),
            damping("100")
        ),
    );
    st(
        &mut c,
        format!("(damping {:.3} there)", damping_at(&table, 140.0)),
    );
    st(&mut c, format!("zero-damping speed {iso:.1} km/h"));
    st(&mut c, format!(
        "peaks at {:.2} at {:.2} Hz CoG to CoG, and at {:.2} at {:.2} Hz referred to the steer axle",
        rwa["value"].as_f64().unwrap(),
        rwa["frequency_hz"].as_f64().unwrap(),
        rwa_steer["value"].as_f64().unwrap(),
        rwa_steer["frequency_hz"].as_f64().unwrap()
    ));
    st(
        &mut c,
        format!(
            "the damping at 80 km/h falls to {:.3} and the RWA peak rises to {:.2} at {:.2} Hz",
            t["least_damping"]["80"].as_f64().unwrap(),
            t["rwa_peak"]["value"].as_f64().unwrap(),
            t["rwa_peak"]["frequency_hz"].as_f64().unwrap()
        ),
    );

    let model_md = doc("docs/model.md");
    c.check(
        "docs/model.md",
        &model_md,
        format!("an adhesion utilisation of {utilisation:.3} and"),
    );
    c.check(
        "docs/model.md",
        &model_md,
        format!("is held by its demand below its grip: utilisation {fixed_utilisation:.3}"),
    );
    c.check(
        "docs/model.md",
        &model_md,
        format!("stopping distance {abs:.2} m against {locked:.2} m locked (μ 0.8)"),
    );

    // docs/output-columns.md: the largest stable RK4 step of the EMS backing into the bay.
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args([
            "simulate",
            "--manoeuvre",
            "reverse-90-bay",
            "--method",
            "rk4",
            "--step",
            "0.05",
            "--out",
        ])
        .arg(d.join("rk4.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    let limit: f64 = err
        .split("RK4 holds it up to ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no RK4 limit in {err}"));
    let columns_md = doc("docs/output-columns.md");
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args([
            "simulate",
            "--manoeuvre",
            "straight-braking",
            "--set",
            "decel_g=0.3",
            "--method",
            "rk4",
            "--step",
            "0.02",
            "--out",
        ])
        .arg(d.join("rk4-stop.csv"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let at: f64 = err
        .split("numerically unstable at t = ")
        .nth(1)
        .and_then(|r| r.split(':').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no instability in {err}"));
    c.check(
        "docs/output-columns.md",
        &columns_md,
        format!("a 0.3 g stop from 80 km/h at 0.02 s ends so at {at:.1} s"),
    );
    c.check(
        "docs/output-columns.md",
        &columns_md,
        format!(
            "the EMS backing at 2 m/s holds RK4 below {:.3} s",
            (limit * 1000.0).floor() / 1000.0
        ),
    );
    let format_md = doc("docs/vehicle-format.md");
    c.check(
        "docs/vehicle-format.md",
        &format_md,
        format!("onto its front axle at {pitch:.1} × its static load, where the shipped tyre slides at {sliding_pitched:.2} of its load against {sliding_static:.2} at the static load"),
    );

    // The "now" column of docs/validation.md's table of what the road's friction moved.
    let validation = doc("docs/validation.md");
    let v = |c: &mut Claims, claim: String| c.check("docs/validation.md", &validation, claim);
    v(
        &mut c,
        format!(
            "| high-speed transient off-tracking, PBS lane change | 0.973 m (L3) | {:.3} m (L{}) |",
            m("hsto"),
            level("hsto")
        ),
    );
    v(
        &mut c,
        format!(
            "| rearward amplification, PBS lane change | 2.092 | {:.3} |",
            m("rearward_amplification")
        ),
    );
    v(
        &mut c,
        format!(
            "| yaw damping, pulse at 100 km/h | 0.175 | {:.3} |",
            m("yaw_damping")
        ),
    );
    v(
        &mut c,
        format!(
            "| EU ring inner radius, 360° / steady | 3.703 / 3.295 m | {:.3} / {:.3} m |",
            m("eu_ring_inner_radius"),
            m("eu_ring_inner_radius_steady")
        ),
    );
    v(
        &mut c,
        format!(
            "| startability | 10.55 % (L3) | {:.2} % (L{}) |",
            m("startability"),
            level("startability")
        ),
    );
    v(&mut c, format!(
        "| 100 m from rest (also: traction control after the engine's inertia, the shift ramps) | 19.80 s | {:.2} s |",
        m("acceleration_capability")
    ));
    v(
        &mut c,
        format!(
            "| gradeability A | 10.55 % (L4) | {:.2} % (L{}) |",
            m("gradeability_a"),
            level("gradeability_a")
        ),
    );
    v(&mut c, format!(
        "passes; EMS on the dry road {:.2} % (L{}), {:.2} % (L{}), {:.1} km/h (L{}), {:.2} s (L{}) |",
        m("startability"),
        level("startability"),
        m("gradeability_a"),
        level("gradeability_a"),
        m("gradeability_b"),
        level("gradeability_b"),
        m("acceleration_capability"),
        level("acceleration_capability")
    ));
    v(
        &mut c,
        format!(
        "| ABS stop from 80 km/h, 1 g demand (from the brake application) | 49.08 m | {abs:.2} m"
    ),
    );
    v(
        &mut c,
        format!(
            "the dolly's front axle to {pitch:.1} × its static load, where the tyre slides at {sliding_pitched:.3} against {sliding_static:.3}"
        ),
    );
    v(
        &mut c,
        format!(
            "| locked stop from 80 km/h, 1 g demand | 52.98 m | {locked:.2} m ({locked_wheels} of {wheels} wheels locked;"
        ),
    );
    v(&mut c, format!(
        "| least damping at 80 / 88 / 100 / 140 km/h (linear) | 0.294 / 0.264 / 0.229 / 0.160 | {:.3} / {:.3} / {:.3} / {:.3} |",
        damping("80"),
        damping("88"),
        damping("100"),
        damping_at(&table, 140.0)
    ));
    v(
        &mut c,
        format!("| ISO 14791 extrapolated zero-damping speed | 208.6 km/h | {iso:.1} km/h |"),
    );

    // docs/measures.md: every row of the longitudinal table.
    let measures = doc("docs/measures.md");
    let rows: Vec<(&str, &str)> = vec![
        (
            "ems-truck-dolly-semitrailer (and both steered variants)",
            "ems-truck-dolly-semitrailer",
        ),
        (
            "tractor-semitrailer (and self-steering)",
            "tractor-semitrailer",
        ),
        ("tractor-semitrailer-6x2", "tractor-semitrailer-6x2"),
        ("a-double", "a-double"),
        ("b-double", "b-double"),
        ("truck-centre-axle-trailer", "truck-centre-axle-trailer"),
        ("truck-full-trailer", "truck-full-trailer"),
        (
            "nordic-truck-dolly-semitrailer",
            "nordic-truck-dolly-semitrailer",
        ),
        ("ghandriz-a-double-two-track", "ghandriz-a-double-two-track"),
    ];
    let found: Vec<(String, Value)> = std::thread::scope(|scope| {
        let jobs: Vec<_> = rows
            .iter()
            .map(|(label, preset)| {
                let file = d.join(format!("{preset}-longitudinal.json"));
                scope.spawn(move || {
                    roadtrain(&["longitudinal", preset, "--out", file.to_str().unwrap()]);
                    (label.to_string(), json(&file))
                })
            })
            .collect();
        jobs.into_iter().map(|j| j.join().unwrap()).collect()
    });
    for (label, l) in found {
        let cell = |id: &str, digits: usize, unit: &str| {
            format!(
                "{:.digits$} {unit} ({})",
                l[id]["value"].as_f64().unwrap(),
                l[id]["pbs_level"]
                    .as_u64()
                    .map_or("none".to_string(), |k| format!("L{k}"))
            )
        };
        c.check(
            "docs/measures.md",
            &measures,
            format!(
                "| {label} | {} | {} | {} | {} |",
                cell("startability", 2, "%"),
                cell("gradeability_a", 2, "%"),
                cell("gradeability_b", 1, "km/h"),
                cell("acceleration_capability", 2, "s")
            ),
        );
    }
    // docs/layouts.md: the comparison table of every layout, and the off-tracking ranking.
    let cmp = d.join("compare");
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(["compare", "all", "--out", cmp.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        o.status.code().is_some(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (header, rows) = compare_csv(&cmp.join("compare.csv"));
    let layouts = doc("docs/layouts.md");
    let columns = [
        "lssp",
        "tail_swing",
        "eu_ring_inner_radius",
        "eu_ring_inner_radius_steady",
        "low_speed_offtracking",
        "rearward_amplification",
        "hsto",
        "yaw_damping",
        "srt",
        "tasp",
        "least_damping_88",
    ];
    let vehicles: Vec<String> = header[3..].iter().step_by(5).cloned().collect();
    for v in &vehicles {
        let cells: Vec<String> = columns
            .iter()
            .map(|id| layout_cell(&header, &rows, id, v))
            .collect();
        c.check(
            "docs/layouts.md",
            &layouts,
            format!("| `{v}` | {} |", cells.join(" | ")),
        );
    }
    for (v, d2) in [
        ("truck-centre-axle-trailer", "69.2"),
        ("tractor-semitrailer", "73.5"),
        ("tractor-semitrailer-6x2", "78.0"),
        ("truck-full-trailer", "80.5"),
        ("ems-truck-dolly-semitrailer", "90.7"),
        ("nordic-truck-dolly-semitrailer", "102.7"),
        ("b-double", "137.5"),
    ] {
        let ot = layout_cell(&header, &rows, "low_speed_offtracking", v);
        c.check(
            "docs/layouts.md",
            &layouts,
            format!("| {v} | {d2} | {ot} |"),
        );
    }
    // docs/layouts.md: the paragraph on the steering layouts quotes the comparison table.
    let cell = |id: &str, v: &str| layout_cell(&header, &rows, id, v);
    let ring = |v: &str| {
        cell("eu_ring_inner_radius", v)
            .replace("**", "")
            .replace(" ✗", "")
    };
    let bare = |s: String| s.replace("**", "").replace(" ✗", "");
    for claim in [
        format!(
            "only the truck + centre-axle trailer meets the EU ring (inner radius {} m); the 4x2 tractor–semitrailer just misses it ({} m against 5.30 m), the EMS is far off ({} m)",
            ring("truck-centre-axle-trailer"),
            ring("tractor-semitrailer"),
            ring("ems-truck-dolly-semitrailer")
        ),
        format!(
            "the steered dolly takes the EMS to {} m, the steered semitrailer axle to {} m; a self-steering rear axle takes the tractor–semitrailer from {} m to {} m",
            ring("ems-steered-dolly"),
            ring("ems-steered-semitrailer-axle"),
            ring("tractor-semitrailer"),
            ring("tractor-semitrailer-self-steering")
        ),
        format!(
            "rearward amplification rises ({} → {} and {}), the steered semitrailer axle's HSTO fails ({} m) and its yaw damping drops below 0.15 ({})",
            cell("rearward_amplification", "ems-truck-dolly-semitrailer"),
            cell("rearward_amplification", "ems-steered-dolly"),
            cell("rearward_amplification", "ems-steered-semitrailer-axle"),
            bare(cell("hsto", "ems-steered-semitrailer-axle")),
            bare(cell("yaw_damping", "ems-steered-semitrailer-axle"))
        ),
    ] {
        c.check("docs/layouts.md", &layouts, claim);
    }
    // …and the self-steering tractor–semitrailer without its speed lock: the linear study,
    // and the pulses (1° at 88 km/h; the assessment's, sized for 0.2 g at 100 km/h).
    let unlocked_text = roadtrain::vehicle::presets::find("tractor-semitrailer-self-steering")
        .unwrap()
        .toml
        .lines()
        .filter(|l| !l.starts_with("steer_lock_speed_kmh"))
        .collect::<Vec<_>>()
        .join("\n");
    let unlocked_file = d.join("self-steering-unlocked.toml");
    std::fs::write(&unlocked_file, &unlocked_text).unwrap();
    let unlocked_stab = d.join("unlocked-stability");
    roadtrain(&[
        "stability",
        unlocked_file.to_str().unwrap(),
        "--out",
        unlocked_stab.to_str().unwrap(),
    ]);
    let us = json(&unlocked_stab.join("stability.json"));
    let unlocked = roadtrain::vehicle::from_toml(&unlocked_text, "unlocked.toml").unwrap();
    let pulse = |sets: &[(&str, f64)]| {
        let m = roadtrain::manoeuvre::find("pulse-steer").unwrap();
        let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
        let t = m.run(&unlocked, &m.values(&sets).unwrap()).unwrap();
        match roadtrain::measure::yaw_damping(&t, unlocked.units.len(), 1.3) {
            Some(roadtrain::measure::Damping::Ratio(z)) => z,
            other => panic!("pulse {sets:?}: {other:?}"),
        }
    };
    c.check(
        "docs/layouts.md",
        &layouts,
        format!(
            "the tractor–semitrailer's sway damping at 88 km/h falls from {} to {:.2} (a 1° pulse at 88 km/h reads {:.3}; the assessment's pulse at 100 km/h, {:.3}) and `roadtrain stability` finds it snaking above {:.0} km/h",
            cell("least_damping_88", "tractor-semitrailer-self-steering"),
            us["least_damping"]["88"].as_f64().unwrap(),
            pulse(&[("speed_kmh", 88.0), ("amplitude_deg", 1.0)]),
            pulse(&[]),
            us["critical_speed_kmh"].as_f64().unwrap().floor()
        ),
    );
    // Scenes: README's roundabout and docs/scenes.md's rankings, every shipped layout at the
    // default 10 km/h.
    let drives: Vec<(&str, &str)> = vec![
        ("roundabout.geojson", "east-to-west"),
        ("roundabout.geojson", "east-to-south"),
        ("roundabout.geojson", "east-to-north"),
        ("t-junction.geojson", "right-turn"),
        ("t-junction.geojson", "right-turn-wide"),
    ];
    let clearances: Vec<Value> = std::thread::scope(|scope| {
        let jobs: Vec<_> = drives
            .iter()
            .map(|(scene, path)| {
                let out = d.join(format!("drive-{path}"));
                let scene = format!("../../scenes/{scene}");
                scope.spawn(move || {
                    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
                        .args(["drive", &scene, "--path", path, "all", "--out"])
                        .arg(&out)
                        .output()
                        .unwrap();
                    assert!(o.status.code().is_some());
                    json(&out.join("drive.json"))
                })
            })
            .collect();
        jobs.into_iter().map(|j| j.join().unwrap()).collect()
    });
    // (tyres, body) clearance of `vehicle` on drive `k` [m], as the tables print it.
    let clear = |k: usize, vehicle: &str, part: &str| -> f64 {
        let v = clearances[k]["vehicles"]
            .as_array()
            .unwrap()
            .iter()
            .find(|v| v["vehicle"] == vehicle)
            .unwrap_or_else(|| panic!("{vehicle} in {:?}", drives[k]));
        v["min_clearance_m"][part].as_f64().unwrap()
    };
    let depth =
        |k: usize, vehicle: &str, part: &str| format!("{:.2}", clear(k, vehicle, part).abs());
    let range = |k: usize, vehicles: &[&str]| {
        let v: Vec<f64> = vehicles.iter().map(|n| clear(k, n, "body").abs()).collect();
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        format!("{lo:.2}–{hi:.2} m")
    };
    let doubles = [
        "b-double",
        "a-double",
        "ghandriz-a-double",
        "ghandriz-a-double-two-track",
    ];
    let long = [
        "ems-truck-dolly-semitrailer",
        "ems-steered-dolly",
        "ems-steered-semitrailer-axle",
        "nordic-truck-dolly-semitrailer",
    ];
    r(&mut c, format!(
        "the self-steering tractor-semitrailer with most room, {} m), every 25 m layout clips the entry kerb with its semitrailer's rear corner (EMS {} m), the B- and A-doubles by {}",
        depth(0, "tractor-semitrailer-self-steering", "body"),
        depth(0, "ems-truck-dolly-semitrailer", "body"),
        range(0, &doubles)
    ));
    let scenes_md = doc("docs/scenes.md");
    let sc = |c: &mut Claims, claim: String| c.check("docs/scenes.md", &scenes_md, claim);
    sc(&mut c, format!(
        "tractor-semitrailer with most room ({} m body); every 25 m layout clips the entry corner (north-east kerb) with its semitrailer's rear corner by {}, and the longer doubles by {}",
        depth(0, "tractor-semitrailer-self-steering", "body"),
        range(0, &long),
        range(0, &doubles)
    ));
    sc(
        &mut c,
        format!(
            "(body: Nordic {} m, B-double {} m)",
            depth(1, "nordic-truck-dolly-semitrailer", "body"),
            depth(1, "b-double", "body")
        ),
    );
    sc(
        &mut c,
        format!(
            "tractor-semitrailer ({} m) and the EMS with the steered semitrailer axle ({} m) make",
            depth(2, "tractor-semitrailer-self-steering", "body"),
            depth(2, "ems-steered-semitrailer-axle", "body")
        ),
    );
    sc(&mut c, format!(
        "cut across the 12 m corner by {} m (tractor-semitrailer with self-steering axles) to {} m (A-double)",
        depth(3, "tractor-semitrailer-self-steering", "tyres"),
        depth(3, "a-double", "tyres")
    ));
    sc(&mut c, format!(
        "the Nordic truck–dolly–semitrailer with least room ({} m, body), the EMS with {} m (tyres) and {} m (body) to spare; the B-double ({} m) and the A-double ({} m)",
        depth(4, "nordic-truck-dolly-semitrailer", "body"),
        depth(4, "ems-truck-dolly-semitrailer", "tyres"),
        depth(4, "ems-truck-dolly-semitrailer", "body"),
        depth(4, "b-double", "body"),
        depth(4, "a-double", "body")
    ));
    assert!(
        c.missing.is_empty(),
        "figures the program no longer gives (update the text, or the model):\n{}",
        c.missing.join("\n")
    );
}

/// docs/performance.md's load-correction table, the PBS lane change's row: φ1, φ2 from the
/// loads iterated to 1 mN, the evaluated and the linearised correction pass (the EMS file
/// with each `loads` table), the largest difference over the run.
#[test]
fn the_load_correction_table_quotes_its_runs() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string("../../presets/ems-truck-dolly-semitrailer.toml").unwrap();
    let run = |name: &str, table: &str| -> (Vec<[f64; 2]>, String) {
        let file = dir.path().join(format!("{name}.toml"));
        let with = text.replacen(
            "\n[powertrain]",
            &format!("\nloads = {table}\n\n[powertrain]"),
            1,
        );
        std::fs::write(&file, with).unwrap();
        let out = dir.path().join(format!("{name}.csv"));
        let o = roadtrain(&[
            "simulate",
            file.to_str().unwrap(),
            "--manoeuvre",
            "pbs-lane-change",
            "--set",
            "calibrate=0",
            "--columns",
            "phi1_rad,phi2_rad",
            "--out",
            out.to_str().unwrap(),
        ]);
        // "…, 4082 right-hand-side evaluations)" on stderr: the count, thousands spaced as the doc's.
        let said = String::from_utf8_lossy(&o.stderr).to_string();
        let n: usize = said
            .split(" right-hand-side evaluations")
            .next()
            .and_then(|h| h.rsplit(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no evaluation count in {said:?}"));
        let count = if n >= 1000 {
            format!("{} {:03}", n / 1000, n % 1000)
        } else {
            n.to_string()
        };
        let phi = std::fs::read_to_string(&out)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                [v[1], v[2]]
            })
            .collect();
        (phi, count)
    };
    let (iterated, _) = run("iterated", r#"{ model = "iterated" }"#);
    let apart = |a: &[[f64; 2]], k: usize| {
        assert_eq!(a.len(), iterated.len());
        a.iter()
            .zip(&iterated)
            .fold(0.0f64, |m, (x, y)| m.max((x[k] - y[k]).abs()))
    };
    let text = doc("docs/performance.md");
    let mut c = Claims { missing: vec![] };
    let (evaluated, n_evaluated) = run("evaluated", r#"{ model = "lagged" }"#);
    let (linearised, n_linearised) = run(
        "linearised",
        r#"{ model = "lagged", correction = "linearised" }"#,
    );
    c.check(
        "docs/performance.md",
        &text,
        format!(
            "| PBS lane change (`calibrate = 0`) | {:.2e}, {:.2e} rad; {n_evaluated} | {:.2e}, {:.2e} rad; {n_linearised} |",
            apart(&evaluated, 0),
            apart(&evaluated, 1),
            apart(&linearised, 0),
            apart(&linearised, 1)
        ),
    );
    assert!(c.missing.is_empty(), "{:#?}", c.missing);
}
