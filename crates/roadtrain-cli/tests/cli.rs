//! The `roadtrain` binary end to end.

use std::process::Command;

fn roadtrain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_roadtrain"))
}

/// The README's 5 s lane change, its output file to follow.
const LANE_CHANGE: [&str; 8] = [
    "simulate",
    "--steer",
    "single-sine:amp=1.5deg,freq=0.4Hz,start=1s",
    "--speed",
    "80",
    "--duration",
    "5",
    "--out",
];

/// The 5 s lane change of the README, written to `out`.
fn lane_change_to(out: &std::path::Path) -> std::process::ExitStatus {
    roadtrain().args(LANE_CHANGE).arg(out).status().unwrap()
}

#[test]
fn simulate_writes_the_documented_columns() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    assert!(lane_change_to(&out).success());
    let text = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    for col in [
        "t_s",
        "steer_rad",
        "unit0_x_m",
        "unit2_y_m",
        "unit1_heading_rad",
        "unit2_yaw_rate_rad_s",
        "unit2_ay_m_s2",
        "unit0_vx_m_s",
        "phi1_rad",
        "phi2_rad",
        "wheel_truck_a1_l_fy_n",
        "wheel_truck_a2_lo_fz_n",
        "wheel_semitrailer_a3_r_slip_rad",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    assert_eq!(text.lines().count(), 1 + 501);
    // Same input, same bytes.
    let again = dir.path().join("again.csv");
    assert!(lane_change_to(&again).success());
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&again).unwrap());
}

#[test]
fn columns_selects_by_glob_with_the_same_values() {
    let dir = tempfile::tempdir().unwrap();
    let all = dir.path().join("all.csv");
    assert!(lane_change_to(&all).success());
    let some = dir.path().join("some.csv");
    let o = roadtrain()
        .args([
            "simulate",
            "--steer",
            "single-sine:amp=1.5deg,freq=0.4Hz,start=1s",
            "--speed",
            "80",
            "--duration",
            "5",
            "--columns",
            "phi?_rad, unit2_a?_m_s2",
            "--out",
        ])
        .arg(&some)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |p: &std::path::Path| {
        let text = std::fs::read_to_string(p).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        (header, rows)
    };
    let (h_all, r_all) = read(&all);
    let (h, r) = read(&some);
    // t_s first, then the matches in the run's column order.
    assert_eq!(
        h,
        [
            "t_s",
            "unit2_ax_m_s2",
            "unit2_ay_m_s2",
            "phi1_rad",
            "phi2_rad"
        ]
    );
    assert_eq!(r.len(), r_all.len());
    for (k, name) in h.iter().enumerate() {
        let j = h_all.iter().position(|n| n == name).unwrap();
        assert!(r.iter().zip(&r_all).all(|(a, b)| a[k] == b[j]), "{name}");
    }
    // A glob that matches nothing names the nearest columns, and writes nothing.
    let none = dir.path().join("none.csv");
    let o = roadtrain()
        .args([
            "simulate",
            "--steer",
            "const:0rad",
            "--speed",
            "80",
            "--duration",
            "1",
        ])
        .args(["--columns", "phy*", "--out"])
        .arg(&none)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("`phy*` matches no column") && e.contains("phi1_rad"),
        "{e}"
    );
    assert!(!none.exists());
}

#[test]
fn a_bad_vehicle_file_fails_cleanly_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let toml = String::from_utf8(
        roadtrain()
            .args(["preset", "tractor-semitrailer"])
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, toml.replace("x_m = 10.61", "x_m = 14.2")).unwrap();
    let out = dir.path().join("run.csv");
    let result = roadtrain()
        .arg("simulate")
        .arg(&bad)
        .args(["--speed", "80", "--duration", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!result.status.success());
    let err = String::from_utf8(result.stderr).unwrap();
    assert!(
        err.contains(
            "units[1].axles[2].x_m = 14.2: the axle lies outside the unit's body (0 … 13.6 m)"
        ),
        "{err}"
    );
    assert!(err.contains("bad.toml:"), "{err}");
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no stray files"
    );
}

#[test]
fn presets_are_listed_and_printable() {
    let list = String::from_utf8(roadtrain().arg("presets").output().unwrap().stdout).unwrap();
    assert_eq!(
        list.lines().count(),
        roadtrain::vehicle::presets::PRESETS.len()
    );
    assert!(list
        .lines()
        .next()
        .unwrap()
        .starts_with("ems-truck-dolly-semitrailer"));
    let missing = roadtrain().args(["preset", "nope"]).output().unwrap();
    assert!(!missing.status.success());
}

#[test]
fn bad_steer_specs_are_refused() {
    let result = roadtrain()
        .args([
            "simulate",
            "--steer",
            "sine:amp=2,freq=0.4Hz",
            "--speed",
            "80",
            "--duration",
            "1",
            "--out",
            "never.csv",
        ])
        .output()
        .unwrap();
    assert!(!result.status.success());
    let err = String::from_utf8(result.stderr).unwrap();
    assert!(err.contains("an angle needs the unit deg or rad"), "{err}");
}

#[test]
fn steer_tables_are_read_from_csv() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("steer.csv");
    std::fs::write(&table, "t_s,steer_deg\n0,0\n1,2\n2,0\n").unwrap();
    let out = dir.path().join("run.csv");
    let status = roadtrain()
        .args([
            "simulate",
            "--speed",
            "60",
            "--duration",
            "3",
            "--dt",
            "0.5",
            "--steer",
        ])
        .arg(format!("file:{}", table.display()))
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let text = std::fs::read_to_string(&out).unwrap();
    let steer: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    let want = [0.0, 1.0, 2.0, 1.0, 0.0, 0.0, 0.0].map(|d: f64| d.to_radians());
    assert_eq!(steer.len(), want.len());
    for (s, w) in steer.iter().zip(want) {
        assert!((s - w).abs() < 1e-9, "{steer:?}");
    }
    // A table whose times do not increase is refused with its line.
    std::fs::write(&table, "t_s,steer_deg\n0,0\n0,2\n").unwrap();
    let result = roadtrain()
        .args(["simulate", "--speed", "60", "--duration", "3", "--steer"])
        .arg(format!("file:{}", table.display()))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!result.status.success());
    assert!(String::from_utf8(result.stderr)
        .unwrap()
        .contains("steer.csv:3: t_s = 0: the times must increase by at least 0.000001 s"));
}

#[test]
fn brake_specs_brake_and_bad_ones_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("brake.csv");
    let o = roadtrain()
        .args([
            "simulate",
            "--speed",
            "60",
            "--duration",
            "10",
            "--brake",
            "all:0.3g@1s/0.2s",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("stopped: forward speed fell to 0.1 m/s"),
        "{err}"
    );
    // Brake torque shows in the hub columns from 1 s on.
    let text = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| h.starts_with("hub_semitrailer_a1_l_brake"))
        .unwrap();
    let at = |t: usize| -> f64 {
        text.lines()
            .nth(t + 1)
            .unwrap()
            .split(',')
            .nth(col)
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(at(50), 0.0);
    assert!(at(200) > 0.0);
    for (spec, why) in [
        ("rear:0.3g@1s", "no unit `rear`"),
        ("truck.a9:0.3g@1s", "unit `truck` has axles a1 … a3"),
        ("all:0.3@1s", "level unit"),
        ("all:0.3g", "expected LEVEL@START"),
        ("trailer-left:-1g@1s", "must not be negative"),
    ] {
        let o = roadtrain()
            .args([
                "simulate",
                "--speed",
                "60",
                "--duration",
                "1",
                "--brake",
                spec,
                "--out",
            ])
            .arg(dir.path().join("x.csv"))
            .output()
            .unwrap();
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(why), "{spec}: {err}");
        assert!(!dir.path().join("x.csv").exists());
    }
}

#[test]
fn tyre_files_are_read_beside_the_vehicle_file() {
    let dir = tempfile::tempdir().unwrap();
    let preset = roadtrain()
        .args(["preset", "tractor-semitrailer"])
        .output()
        .unwrap();
    let toml = String::from_utf8(preset.stdout).unwrap().replace(
        "file = \"335_65R22_5_G275MSA_95psi.tir\"",
        "file = \"my.tir\"",
    );
    std::fs::write(dir.path().join("v.toml"), &toml).unwrap();
    let run = |dir: &std::path::Path| {
        roadtrain()
            .args(["simulate"])
            .arg(dir.join("v.toml"))
            .args(["--speed", "50", "--duration", "1", "--out"])
            .arg(dir.join("o.csv"))
            .output()
            .unwrap()
    };
    let o = run(dir.path());
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("tyre.file = \"my.tir\": no file") && err.contains("v.toml:"),
        "{err}"
    );
    let tir = include_str!("../../../presets/tyres/335_65R22_5_G275MSA_95psi.tir");
    std::fs::write(dir.path().join("my.tir"), tir).unwrap();
    let o = run(dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn manoeuvres_are_listed_and_run_with_settings() {
    let o = roadtrain().arg("manoeuvres").output().unwrap();
    assert!(o.status.success());
    let list = String::from_utf8(o.stdout).unwrap();
    for name in [
        "pbs-low-speed-turn",
        "eu-turning-circle",
        "pbs-lane-change",
        "iso14791-lane-change",
        "pulse-steer",
        "steady-circle",
        "step-steer",
        "sine-sweep",
        "random-steer",
        "straight-braking",
        "brake-in-turn",
    ] {
        assert!(list.contains(name), "{name} missing from the list");
    }
    assert!(list.contains("speed_kmh") && list.contains("km/h") && list.contains("[M]"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("brake.csv");
    let o = roadtrain()
        .args([
            "simulate",
            "--manoeuvre",
            "straight-braking",
            "--set",
            "speed_kmh=50",
            "--set",
            "decel_g=0.3",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("stopped"), "{err}");
    // The events are recorded beside the time histories.
    let events = std::fs::read_to_string(dir.path().join("brake.events.csv")).unwrap();
    assert!(
        events.starts_with("t_s,event\n") && events.contains("stopped: forward speed fell"),
        "{events}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let first: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let v = header.iter().position(|h| *h == "unit0_vx_m_s").unwrap();
    assert!((first[v].parse::<f64>().unwrap() - 50.0 / 3.6).abs() < 1e-9);
    // A wrong key names the valid ones; --speed does not mix with a manoeuvre.
    for (args, why) in [
        (
            vec!["--manoeuvre", "pulse-steer", "--set", "speed=80"],
            "speed_kmh",
        ),
        (
            vec!["--manoeuvre", "pulse-steer", "--set", "speed_kmh"],
            "KEY=VALUE",
        ),
        (
            vec!["--manoeuvre", "pulse-steer", "--speed", "80"],
            "--set speed_kmh",
        ),
        (vec!["--manoeuvre", "no-such"], "no manoeuvre `no-such`"),
    ] {
        let o = roadtrain()
            .arg("simulate")
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("x.csv"))
            .output()
            .unwrap();
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(why), "{args:?}: {err}");
        assert!(!dir.path().join("x.csv").exists());
    }
}

#[test]
fn a_waypoint_path_is_followed() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("x_m,y_m\n");
    for k in 0..=120 {
        let x = k as f64;
        csv.push_str(&format!(
            "{x},{}\n",
            if x < 40.0 {
                0.0
            } else {
                0.02 * (x - 40.0).powi(2) / 2.0
            }
        ));
    }
    std::fs::write(dir.path().join("path.csv"), csv).unwrap();
    let out = dir.path().join("run.csv");
    let o = roadtrain()
        .args(["simulate", "--path"])
        .arg(dir.path().join("path.csv"))
        .args(["--speed", "20", "--duration", "12", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let e = header
        .iter()
        .position(|h| *h == "driver_lateral_error_m")
        .unwrap();
    let worst = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(e).unwrap().parse::<f64>().unwrap().abs())
        .fold(0.0f64, f64::max);
    assert!(worst < 0.3, "lateral error {worst} m");
}

#[test]
fn steering_ratio_scales_steering_wheel_angles() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str], name: &str| {
        let out = dir.path().join(name);
        let o = roadtrain()
            .args([
                "simulate",
                "--speed",
                "50",
                "--duration",
                "2",
                "--dt",
                "0.5",
            ])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(out).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let k = header.iter().position(|h| *h == "steer_rad").unwrap();
        text.lines()
            .last()
            .unwrap()
            .split(',')
            .nth(k)
            .unwrap()
            .parse::<f64>()
            .unwrap()
    };
    let road = run(&["--steer", "const:1deg"], "a.csv");
    let wheel = run(
        &["--steer", "const:20deg", "--steering-ratio", "20"],
        "b.csv",
    );
    assert!((road - 1f64.to_radians()).abs() < 1e-15);
    assert!((wheel - road).abs() < 1e-15, "{wheel} vs {road}");
}

#[test]
fn stability_writes_its_files_and_a_valid_summary() {
    let dir = tempfile::tempdir().unwrap();
    let o = roadtrain()
        .args([
            "stability",
            "tractor-semitrailer",
            "--speeds",
            "60:120:20",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(table.contains("hinge 1 (tractor–semitrailer)"), "{table}");
    for f in [
        "eigenvalues.csv",
        "frequency-response.csv",
        "stability.json",
        "root-locus.svg",
        "damping.svg",
        "rwa.svg",
    ] {
        assert!(dir.path().join(f).exists(), "{f} missing");
    }
    // The root locus labels its poles at the first and last speed, the upper half-plane's.
    let locus = std::fs::read_to_string(dir.path().join("root-locus.svg")).unwrap();
    assert!(locus.contains(">60 km/h</text>") && locus.contains(">120 km/h</text>"));
    assert!(
        !locus.contains(">80 km/h</text>"),
        "only the end speeds are labelled"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("stability.json")).unwrap())
            .unwrap();
    let schema: serde_json::Value =
        serde_json::from_str(include_str!("../../../docs/stability.schema.json")).unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let errors: Vec<String> = validator.iter_errors(&s).map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(
        s["speeds_kmh"],
        serde_json::json!([60.0, 80.0, 100.0, 120.0])
    );
    // The RWA says which ratio it is and gives both.
    assert_eq!(s["rwa_peak"]["reference"], "cog_to_cog");
    assert_eq!(s["rwa_peak_steer_axle"]["reference"], "steer_axle");
    assert!(s["rwa_peak_steer_axle"]["value"].as_f64().unwrap() > 1.0);
    assert!(
        table.contains("CoG to CoG") && table.contains("PBS reference"),
        "{table}"
    );
    // Its damping falls with speed.
    let z = |k: &str| s["least_damping"][k].as_f64().unwrap();
    assert!(z("80") > z("88") && z("88") > z("100") && z("100") > 0.0);
    // eigenvalues.csv: a header with units, and one row per mode per speed.
    let csv = std::fs::read_to_string(dir.path().join("eigenvalues.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("speed_kmh,real_1_s,imag_rad_s,frequency_hz"));
    assert!(lines.all(|l| l.split(',').count() == 9));
}

#[test]
fn stability_rejects_a_bad_speed_range() {
    let dir = tempfile::tempdir().unwrap();
    let o = roadtrain()
        .args(["stability", "--speeds", "140:20:5", "--out"])
        .arg(dir.path().join("s"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--speeds `140:20:5`") && err.contains("FROM ≤ TO"),
        "{err}"
    );
    assert!(!dir.path().join("s").exists(), "nothing is written");
    // Absurd ranges: a count that wrapped to "0 speeds is too many", speeds beyond any road;
    // the response speed and a_y in range, named, in short form (they printed 300 digits).
    for (flag, value, says) in [
        ("--speeds", "1e300:1e301:1", "≤ 250"),
        ("--speeds", "20:140:1e-300", "1.2e302 speeds is too many"),
        (
            "--ay",
            "1e300",
            "--ay = 1e300: must lie within -20 … 20 m/s²",
        ),
        (
            "--response-speed",
            "1e-300",
            "--response-speed = 1e-300: must lie within 1 … 250 km/h",
        ),
    ] {
        let o = roadtrain()
            .args(["stability", &format!("{flag}={value}"), "--out"])
            .arg(dir.path().join("s"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains(says), "{err}");
    }
}

/// Runs `roadtrain sweep` with `args` into `out`; panics with its stderr on failure.
fn sweep_to(out: &std::path::Path, args: &[&str]) {
    let o = roadtrain()
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_sweep_in_four_shards_merges_to_the_same_csv() {
    let dir = tempfile::tempdir().unwrap();
    let grid = [
        "tractor-semitrailer",
        "--vary",
        "units.semitrailer.cog_x_m=5.5:7.0:0.5",
        "--vary",
        "units.tractor.rear_coupling.x_m=4.3,4.5",
        "--manoeuvre",
        "pulse-steer",
        "--set",
        "duration_s=6",
    ];
    let whole = dir.path().join("whole");
    sweep_to(&whole, &grid);
    let text = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 8, "{text}");
    assert!(lines[0]
        .starts_with("case,units.semitrailer.cog_x_m,units.tractor.rear_coupling.x_m,status"));
    assert!(
        lines[1..].iter().all(|l| l.split(',').nth(3) == Some("ok")),
        "{text}"
    );
    assert!(whole.join("plots/peak_phi1_rad.svg").exists());
    // The merge documented in docs/sweeps.md: one header, every shard's rows, by case number.
    let mut rows: Vec<String> = Vec::new();
    let mut header = None;
    for k in 1..=4 {
        let shard = dir.path().join(format!("shard{k}"));
        let mut args = grid.to_vec();
        let spec = format!("{k}/4");
        args.extend(["--shard", &spec]);
        sweep_to(&shard, &args);
        let t = std::fs::read_to_string(shard.join(format!("sweep-shard-{k}-of-4.csv"))).unwrap();
        let mut ls = t.lines();
        header.get_or_insert(ls.next().unwrap().to_string());
        rows.extend(ls.map(str::to_string));
    }
    rows.sort_by_key(|l| l.split(',').next().unwrap().parse::<usize>().unwrap());
    let merged = format!("{}\n{}\n", header.unwrap(), rows.join("\n"));
    assert_eq!(
        merged, text,
        "shards must merge to the whole sweep, bit for bit"
    );
}

#[test]
fn the_slurm_array_script_runs_shards_that_merge_to_the_whole_sweep() {
    // examples/slurm/sweep-array.sh as Slurm runs it: three array tasks, then the merge.
    let dir = tempfile::tempdir().unwrap();
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/slurm/sweep-array.sh"
    );
    let vary = "units.semitrailer.cog_x_m=5.5:7.0:0.5 units.tractor.rear_coupling.x_m=4.3,4.5";
    let job = "--manoeuvre pulse-steer --set duration_s=6";
    let run = |args: &[&str], task: Option<usize>| {
        let mut c = Command::new("bash");
        c.arg(script)
            .args(args)
            .current_dir(dir.path())
            .env("ROADTRAIN", env!("CARGO_BIN_EXE_roadtrain"))
            .env("VEHICLE", "tractor-semitrailer")
            .env("VARY", vary)
            .env("JOB", job)
            .env("OUT", "shards");
        if let Some(k) = task {
            c.env("SLURM_ARRAY_TASK_ID", k.to_string())
                .env("SLURM_ARRAY_TASK_COUNT", "3");
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    // Without the array's variables the script refuses to guess its shard.
    let o = Command::new("bash")
        .arg(script)
        .current_dir(dir.path())
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("sbatch --array=1-N"));
    for k in 1..=3 {
        run(&[], Some(k));
    }
    assert!(run(&["merge"], None).contains("8 cases from 3 shards"));
    let whole = dir.path().join("whole");
    sweep_to(
        &whole,
        &[
            "tractor-semitrailer",
            "--vary",
            "units.semitrailer.cog_x_m=5.5:7.0:0.5",
            "--vary",
            "units.tractor.rear_coupling.x_m=4.3,4.5",
            "--manoeuvre",
            "pulse-steer",
            "--set",
            "duration_s=6",
        ],
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("shards/sweep.csv")).unwrap(),
        std::fs::read_to_string(whole.join("sweep.csv")).unwrap()
    );
}

#[test]
fn a_sampled_design_is_reproducible_from_its_seed() {
    let dir = tempfile::tempdir().unwrap();
    let args = |seed: &'static str| {
        vec![
            "tractor-semitrailer",
            "--vary",
            "units.semitrailer.cog_height_m=uniform:1.6:2.4",
            "--vary",
            "units.semitrailer.mass_kg=normal:28000:2000",
            "--sample",
            "6",
            "--seed",
            seed,
            "--manoeuvre",
            "pulse-steer",
            "--set",
            "duration_s=6",
        ]
    };
    let read =
        |name: &str| std::fs::read_to_string(dir.path().join(name).join("sweep.csv")).unwrap();
    sweep_to(&dir.path().join("a"), &args("4"));
    sweep_to(&dir.path().join("b"), &args("4"));
    sweep_to(&dir.path().join("c"), &args("5"));
    assert_eq!(read("a"), read("b"));
    assert_ne!(read("a"), read("c"));
    let text = read("a");
    assert_eq!(text.lines().count(), 1 + 6);
    // Latin hypercube: one CoG height in each sixth of [1.6, 2.4].
    let mut strata: Vec<usize> = text
        .lines()
        .skip(1)
        .map(|l| {
            let h: f64 = l.split(',').nth(1).unwrap().parse().unwrap();
            ((h - 1.6) / 0.8 * 6.0) as usize
        })
        .collect();
    strata.sort();
    assert_eq!(strata, (0..6).collect::<Vec<_>>());
    let stats = std::fs::read_to_string(dir.path().join("a/statistics.csv")).unwrap();
    assert!(stats.starts_with("measure,cases,mean,sd,min,p5,p50,p95,max\n"));
    assert!(
        stats.lines().any(|l| l.starts_with("yaw_damping_1,6,")),
        "{stats}"
    );
    // A bad distribution is refused with the rule.
    let o = roadtrain()
        .args([
            "sweep",
            "--vary",
            "units.truck.mass_kg=uniform:9:1",
            "--sample",
            "4",
        ])
        .args(["--manoeuvre", "pulse-steer", "--out"])
        .arg(dir.path().join("bad"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("must be below HIGH"));
    assert!(!dir.path().join("bad").exists());
}

#[test]
fn sensitivity_writes_a_tornado_per_measure() {
    let dir = tempfile::tempdir().unwrap();
    sweep_to(
        dir.path(),
        &[
            "tractor-semitrailer",
            "--vary",
            "units.semitrailer.cog_x_m",
            "--vary",
            "units.semitrailer.mass_kg",
            "--sensitivity",
            "--manoeuvre",
            "pulse-steer",
            "--set",
            "duration_s=6",
        ],
    );
    let t = std::fs::read_to_string(dir.path().join("sensitivity.csv")).unwrap();
    let row = t
        .lines()
        .find(|l| l.starts_with("units.semitrailer.mass_kg,") && l.contains(",peak_phi1_rad,"))
        .unwrap();
    let f: Vec<&str> = row.split(',').collect();
    let (base, lo, hi): (f64, f64, f64) = (
        f[1].parse().unwrap(),
        f[2].parse().unwrap(),
        f[3].parse().unwrap(),
    );
    assert!((lo / base - 0.9).abs() < 1e-12 && (hi / base - 1.1).abs() < 1e-12);
    assert!(dir.path().join("tornado/peak_phi1_rad.svg").exists());
}

#[test]
fn an_unknown_sweep_key_names_the_nearest_ones() {
    let dir = tempfile::tempdir().unwrap();
    let o = roadtrain()
        .args([
            "sweep",
            "--vary",
            "units.dolly.axle[0].x_m=3:3.2:0.1",
            "--manoeuvre",
            "pbs-lane-change",
            "--out",
        ])
        .arg(dir.path().join("s"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no `axle`") && err.contains("nearest valid keys: units.dolly.axles[0].x_m"),
        "{err}"
    );
    assert!(!dir.path().join("s").exists());
}

#[test]
fn compare_puts_two_vehicles_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let o = roadtrain()
        .args([
            "compare",
            "tractor-semitrailer",
            "truck-centre-axle-trailer",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    let header = table.lines().next().unwrap();
    assert!(header.contains("tractor-semitrailer") && header.contains("truck-centre-axle-trailer"));
    assert!(table.contains("low-speed swept path") && table.contains("least damping at 88 km/h"));
    let csv = std::fs::read_to_string(dir.path().join("compare.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "measure_id,measure,unit,tractor-semitrailer,tractor-semitrailer_verdict,tractor-semitrailer_limit,tractor-semitrailer_level,tractor-semitrailer_note,truck-centre-axle-trailer,truck-centre-axle-trailer_verdict,truck-centre-axle-trailer_limit,truck-centre-axle-trailer_level,truck-centre-axle-trailer_note"
    );
    let lssp: Vec<&str> = lines
        .find(|l| l.starts_with("lssp,"))
        .unwrap()
        .split(',')
        .collect();
    assert!(lssp[3].parse::<f64>().unwrap() > 3.0 && lssp[8].parse::<f64>().unwrap() > 3.0);
    // Each vehicle's own limit and level: the LSSP limit is the threshold of the level met.
    for (value, limit, level) in [(3, 5, 6), (8, 10, 11)] {
        let (v, l, n): (f64, f64, usize) = (
            lssp[value].parse().unwrap(),
            lssp[limit].parse().unwrap(),
            lssp[level].parse().unwrap(),
        );
        assert!(v <= l && (1..=4).contains(&n), "{lssp:?}");
    }
    let html = std::fs::read_to_string(dir.path().join("compare.html")).unwrap();
    assert!(html.contains("id=\"compare-table\"") && html.contains("overlay-pbs-low-speed-turn"));
    assert!(!html.contains("src=\"http"));
    let one = roadtrain()
        .args(["compare", "tractor-semitrailer", "--out"])
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert!(!one.status.success());
}

#[cfg(feature = "parquet")]
#[test]
fn a_sweep_writes_the_same_table_as_parquet() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "tractor-semitrailer",
        "--vary",
        "units.semitrailer.cog_x_m=6.0,6.5,7.0",
        "--manoeuvre",
        "pulse-steer",
        "--set",
        "duration_s=4",
    ];
    sweep_to(&dir.path().join("csv"), &args);
    let mut with = args.to_vec();
    with.extend(["--format", "parquet"]);
    sweep_to(&dir.path().join("pq"), &with);
    let csv = std::fs::read_to_string(dir.path().join("csv/sweep.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let file = std::fs::File::open(dir.path().join("pq/sweep.parquet")).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    let schema = reader.metadata().file_metadata().schema_descr();
    let names: Vec<&str> = schema.columns().iter().map(|c| c.name()).collect();
    assert_eq!(names, header);
    assert_eq!(reader.metadata().file_metadata().num_rows(), 3);
    // The φ1 peaks, row by row, as in the CSV.
    let k = header.iter().position(|h| *h == "peak_phi1_rad").unwrap();
    let from_csv: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect();
    let from_parquet: Vec<f64> = reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| r.unwrap().get_double(k).unwrap())
        .collect();
    assert_eq!(from_csv, from_parquet);
}

/// The README's `cargo run --release -- …` commands, continuation lines joined.
fn readme_commands() -> Vec<Vec<String>> {
    let readme = include_str!("../../../README.md");
    let mut out = Vec::new();
    let mut current = String::new();
    for line in readme.lines() {
        let line = line.split("   #").next().unwrap_or(line).trim_end();
        if current.is_empty() && !line.starts_with("cargo run --release -- ") {
            continue;
        }
        current.push_str(line.trim_end_matches('\\'));
        current.push(' ');
        if !line.ends_with('\\') {
            let words: Vec<String> = current
                .split_whitespace()
                .skip(4)
                .map(String::from)
                .collect();
            out.push(words);
            current.clear();
        }
    }
    out
}

#[test]
fn the_readme_examples_run_on_the_files_shipped_in_examples() {
    let dir = tempfile::tempdir().unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let with_files: Vec<Vec<String>> = readme_commands()
        .into_iter()
        .filter(|c| c.iter().any(|w| w.contains("examples/")))
        .collect();
    assert!(with_files.len() >= 2, "{with_files:?}");
    for mut args in with_files {
        // Every file a command reads is in the repository.
        for w in &args {
            if let Some(k) = w.find("examples/") {
                assert!(
                    root.join(&w[k..]).exists(),
                    "README names a missing file: {w}"
                );
            }
        }
        if let Some(k) = args.iter().position(|w| w == "--out") {
            args[k + 1] = dir.path().join(&args[k + 1]).display().to_string();
        }
        let o = roadtrain().current_dir(&root).args(&args).output().unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn fmu_packs_the_vehicle_its_description_and_the_binary() {
    use std::io::Read;
    let dir = tempfile::tempdir().unwrap();
    // An ELF header stands in for the binary here (64-bit, shared object); the FMU tests run
    // the real one.
    let binary = dir.path().join("libroadtrain_fmu.so");
    let mut elf = vec![0u8; 64];
    elf[..7].copy_from_slice(b"\x7fELF\x02\x01\x01");
    elf[16] = 3;
    std::fs::write(&binary, &elf).unwrap();
    for (fmi, platform) in [("2", "binaries/linux64"), ("3", "binaries/x86_64-linux")] {
        let out = dir.path().join(format!("ts{fmi}.fmu"));
        let o = roadtrain()
            .args(["fmu", "tractor-semitrailer", "--fmi", fmi, "--binary"])
            .arg(&binary)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let mut z = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
        let names: Vec<String> = z.file_names().map(String::from).collect();
        for n in [
            "modelDescription.xml".to_string(),
            format!("{platform}/roadtrain.so"),
            "resources/vehicle.toml".into(),
        ] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
        let mut md = String::new();
        z.by_name("modelDescription.xml")
            .unwrap()
            .read_to_string(&mut md)
            .unwrap();
        assert!(md.contains(&format!("fmiVersion=\"{fmi}.0\"")));
        assert!(md.contains("name=\"steer_rad\"") && md.contains("causality=\"input\""));
        assert!(
            md.contains("name=\"phi1_rad\"") && md.contains("name=\"wheel_tractor_a1_l_fy_n\"")
        );
        assert!(md.contains("<Unit name=\"m/s2\"><BaseUnit m=\"1\" s=\"-2\"/></Unit>"));
        assert!(!dir.path().join(format!("ts{fmi}.fmu.partial")).exists());
    }
    let o = roadtrain()
        .args(["fmu", "--binary", "/no/such/lib.so", "--out"])
        .arg(dir.path().join("x.fmu"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/no/such/lib.so"));
    assert!(!dir.path().join("x.fmu").exists());
    // Binaries that are not one: a text file, a device (which hung), a directory.
    let text = dir.path().join("notes.txt");
    std::fs::write(&text, "not a library\n").unwrap();
    for (binary, says) in [
        (
            text.to_str().unwrap(),
            "neither a 64-bit ELF shared object nor an x86-64 Windows DLL",
        ),
        ("/dev/zero", "not a regular file"),
        ("/tmp", "not a regular file"),
    ] {
        let o = roadtrain()
            .args(["fmu", "--binary", binary, "--out"])
            .arg(dir.path().join("x.fmu"))
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{binary}: {e}");
        assert!(e.contains(says), "{binary}: {e}");
    }
    // A Windows DLL beside it (a PE header stands in: "MZ", the PE header at 0x40, machine
    // x86-64, the DLL flag): both platforms packed, or the one named; a platform without a
    // binary, or two binaries of one platform, refused.
    let dll = dir.path().join("roadtrain_fmu.dll");
    let mut pe = vec![0u8; 128];
    pe[..2].copy_from_slice(b"MZ");
    pe[0x3C] = 0x40;
    pe[0x40..0x44].copy_from_slice(b"PE\0\0");
    pe[0x44..0x46].copy_from_slice(&0x8664u16.to_le_bytes());
    pe[0x56..0x58].copy_from_slice(&0x2022u16.to_le_bytes());
    std::fs::write(&dll, &pe).unwrap();
    for (fmi, platforms, want) in [
        (
            "2",
            None,
            vec![
                "binaries/linux64/roadtrain.so",
                "binaries/win64/roadtrain.dll",
            ],
        ),
        (
            "3",
            Some("win64"),
            vec!["binaries/x86_64-windows/roadtrain.dll"],
        ),
    ] {
        let out = dir.path().join(format!("both{fmi}.fmu"));
        let mut cmd = roadtrain();
        cmd.args(["fmu", "--fmi", fmi, "--binary"])
            .arg(&binary)
            .arg("--binary")
            .arg(&dll)
            .arg("--out")
            .arg(&out);
        if let Some(p) = platforms {
            cmd.args(["--platform", p]);
        }
        let o = cmd.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let z = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
        let mut names: Vec<&str> = z
            .file_names()
            .filter(|n| n.starts_with("binaries/"))
            .collect();
        names.sort();
        assert_eq!(names, want);
    }
    for (args, says) in [
        (
            vec!["--platform", "win64"],
            "--platform win64: no win64 binary",
        ),
        (vec!["--binary"], "are both linux64 binaries"),
        (
            vec!["--platform", "darwin64"],
            "--platform `darwin64`: expected linux64 or win64",
        ),
    ] {
        let mut cmd = roadtrain();
        cmd.args(["fmu", "--binary"]).arg(&binary).args(&args);
        if args == ["--binary"] {
            cmd.arg(&binary);
        }
        let o = cmd
            .arg("--out")
            .arg(dir.path().join("y.fmu"))
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
        assert!(e.contains(says), "{args:?}: {e}");
    }
    assert!(!dir.path().join("y.fmu").exists());
    // Targets that are not a regular file are refused (as root, `--out /dev/null` turned
    // /dev/null into a regular file), and nothing is left beside them.
    let fifo = dir.path().join("fifo.fmu");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let link = dir.path().join("link.fmu");
    std::os::unix::fs::symlink(&text, &link).unwrap();
    for target in [
        fifo.as_path(),
        link.as_path(),
        std::path::Path::new("/dev/null"),
    ] {
        let o = roadtrain()
            .args(["fmu", "--binary"])
            .arg(&binary)
            .arg("--out")
            .arg(target)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{}: {e}", target.display());
        assert!(e.contains("roadtrain writes only regular files"), "{e}");
    }
    assert_eq!(std::fs::read_to_string(&text).unwrap(), "not a library\n");
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') || n.ends_with(".partial"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn input_channels_hold_from_the_start_and_bad_ones_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("brake.csv");
    let o = roadtrain()
        .args([
            "simulate",
            "--speed",
            "80",
            "--duration",
            "2",
            "--input",
            "speed_controller_on=0",
            "--input",
            "wheel_truck_a1_l_brake_torque_n_m=8000",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    // One front wheel braked: the truck slows and pulls to that (left) side.
    assert!(last[col("unit0_vx_m_s")] < 80.0 / 3.6 - 0.1);
    assert!(last[col("unit0_y_m")] > 0.0, "{}", last[col("unit0_y_m")]);
    for (bad, says) in [
        ("wheel_truck_a9_l_brake_torque_n_m=1", "no such channel"),
        ("steer_rad=1", "steering lock"),
        ("wheel_truck_a1_l_mu_scale=nan", "finite"),
        // A misspelt name gets the nearest ones; a malformed one speaks of --input.
        ("steer_radd=0.01", "near it: steer_rad"),
        ("steer_rad", "--input `steer_rad`: expected NAME=VALUE"),
        ("steer_rad=x", "--input `steer_rad=x`"),
        // Numbers in short form (this printed 300 digits).
        (
            "steer_rad=1e300",
            "`steer_rad` = 1e300: beyond the steering lock",
        ),
    ] {
        let o = roadtrain()
            .args([
                "simulate",
                "--speed",
                "80",
                "--duration",
                "1",
                "--input",
                bad,
            ])
            .arg("--out")
            .arg(dir.path().join("bad.csv"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let name = bad.split('=').next().unwrap();
        assert!(
            !o.status.success() && err.contains(name) && err.contains(says),
            "{err}"
        );
        assert!(!dir.path().join("bad.csv").exists());
    }
}

/// `--grade` as a percentage and as a station profile: up a grade the speed controller asks
/// more; a bad profile names its file and point and writes nothing.
#[test]
fn grades_are_read_as_percentages_and_profiles() {
    let dir = tempfile::tempdir().unwrap();
    let drive_force = |grade: &str| {
        let out = dir.path().join("grade.csv");
        let o = roadtrain()
            .args(["simulate", "--speed", "40", "--duration", "20", "--dt", "1"])
            .args(["--grade", grade, "--columns", "drive_force_n", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(&out).unwrap();
        let last = text.lines().last().unwrap().to_string();
        last.split(',').nth(1).unwrap().parse::<f64>().unwrap()
    };
    let (level, up) = (drive_force("0"), drive_force("3%"));
    // m g sin θ of 60 t on 3 % is ≈ 17.6 kN.
    assert!((up - level - 17_640.0).abs() < 200.0, "{level} → {up}");
    let profile = dir.path().join("profile.csv");
    std::fs::write(&profile, "station_m,slope_pct\n0,3\n1000,3\n").unwrap();
    let from_file = drive_force(profile.to_str().unwrap());
    assert!((from_file - up).abs() < 1e-6 * up, "{from_file} vs {up}");

    std::fs::write(&profile, "station_m,slope_pct\n0,3\n0,4\n").unwrap();
    let out = dir.path().join("bad.csv");
    let o = roadtrain()
        .args(["simulate", "--speed", "40", "--duration", "5", "--grade"])
        .arg(&profile)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("profile.csv") && err.contains("point 2") && err.contains("does not increase"),
        "{err}"
    );
    assert!(!out.exists());
    let o = roadtrain()
        .args([
            "simulate",
            "--speed",
            "40",
            "--duration",
            "5",
            "--cross-slope",
            "150%",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("--cross-slope"),
        "{err}"
    );
}

/// `--powertrain` drives through the engine and gearbox and writes their columns; a vehicle
/// without a `powertrain` table is refused.
#[test]
fn powertrain_runs_write_engine_and_gear() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.csv");
    let o = roadtrain()
        .args([
            "simulate",
            "--speed",
            "30",
            "--duration",
            "10",
            "--dt",
            "1",
            "--powertrain",
        ])
        .args([
            "--grade",
            "4",
            "--columns",
            "gear,engine_speed_rpm",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("t_s,engine_speed_rpm,gear"), "{text}");
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        last[1] > 600.0 && last[1] < 2100.0 && last[2] >= 1.0,
        "{last:?}"
    );
    let o = roadtrain()
        .args([
            "simulate",
            "ghandriz-a-double",
            "--speed",
            "30",
            "--duration",
            "5",
        ])
        .args(["--powertrain", "--out"])
        .arg(dir.path().join("q.csv"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("no `powertrain` table"),
        "{err}"
    );
}

/// `roadtrain longitudinal` refuses a vehicle without a powertrain, with a non-zero exit and no
/// output file.
#[test]
fn longitudinal_needs_a_powertrain() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("l.json");
    let o = roadtrain()
        .args(["longitudinal", "ghandriz-a-double", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("has no powertrain"),
        "{err}"
    );
    assert!(!out.exists());
}

/// `roadtrain jackknife` prints each hinge's critical angle as the library computes it, and
/// `simulate --manoeuvre reverse-90-bay` backs the EMS into the bay without a stop.
#[test]
fn jackknife_limits_are_printed_and_the_bay_is_reversed_into() {
    use roadtrain::driver::{Path, ReverseLaw, Reverser};
    use roadtrain::kinematics::KinematicChain;
    use roadtrain::vehicle::presets;
    let o = roadtrain().args(["jackknife"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let chain = KinematicChain::new(&c).unwrap();
    let path = Path::builder(0.0, 0.0, std::f64::consts::PI)
        .straight(1.0)
        .build();
    let law = ReverseLaw::new(chain, &Reverser::new(path)).unwrap();
    for j in 0..2 {
        let want = format!("{:.1}", law.limits[j].to_degrees());
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{} ", j + 1)))
            .unwrap_or_else(|| panic!("no hinge {} in {text}", j + 1));
        assert!(line.trim_end().ends_with(&want), "{line} against {want}");
    }
    // Beyond a steering lock, and so small a lock that the radius printed was `inf m`.
    for lock in ["95", "1e-300", "0.5"] {
        let bad = roadtrain()
            .args(["jackknife", "--lock-deg", lock])
            .output()
            .unwrap();
        assert_eq!(bad.status.code(), Some(1), "{lock}");
        let e = String::from_utf8_lossy(&bad.stderr);
        assert!(e.contains("--lock-deg") && e.contains("1 … 80 °"), "{e}");
        assert!(!String::from_utf8_lossy(&bad.stdout).contains("inf"));
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bay.csv");
    let o = roadtrain()
        .args(["simulate", "--manoeuvre", "reverse-90-bay", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(&out).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.contains("driver_lateral_error_m"), "{header}");
    // The reversing measures come from completed runs only; a run that turns round also
    // says what road it needs.
    let o = roadtrain()
        .args([
            "simulate",
            "--manoeuvre",
            "reverse-straight",
            "--set",
            "lateral_offset_m=0.3",
        ])
        .args(["--set", "planned=0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stderr);
    assert!(
        text.contains("reversing: no measures, the run did not complete (jackknife")
            && !text.contains("the last axle within"),
        "{text}"
    );
    let o = roadtrain()
        .args(["simulate", "--manoeuvre", "three-point-turn", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stderr);
    assert!(
        text.contains("the last axle within")
            && text.contains("turning round: the bodies sweep a straight road"),
        "{text}"
    );
}

#[test]
fn a_manoeuvre_keeps_its_own_stepper_unless_another_is_asked_for() {
    // The low-speed turn steps with ROS34PW2 at its own tolerances (rtol 1e-5, steps up to
    // 0.2 s). Naming that method changes nothing; naming DP5 runs DP5 at the defaults, with
    // more evaluations; --rtol tightens the manoeuvre's own method.
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str], name: &str| -> (String, Vec<u8>) {
        let out = dir.path().join(name);
        let o = roadtrain()
            .args([
                "simulate",
                "--manoeuvre",
                "pbs-low-speed-turn",
                "--set",
                "exit_m=5",
                "--dt",
                "0.5",
            ])
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        // The run's account (samples, how it ended, evaluations) goes to standard error.
        let said = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(o.status.success(), "{said}");
        (said, std::fs::read(&out).unwrap())
    };
    let evaluations = |said: &str| -> usize {
        let (head, _) = said.split_once(" right-hand-side evaluations").expect(said);
        head.rsplit(' ').next().unwrap().parse().unwrap()
    };
    let (own, own_csv) = run(&[], "own.csv");
    let (named, named_csv) = run(&["--method", "ros34pw2"], "named.csv");
    assert_eq!(own_csv, named_csv);
    assert_eq!(evaluations(&own), evaluations(&named));
    let (dp5, _) = run(&["--method", "dp5"], "dp5.csv");
    let (tight, _) = run(&["--rtol", "1e-7"], "tight.csv");
    assert!(
        evaluations(&own) < evaluations(&dp5) && evaluations(&own) < evaluations(&tight),
        "own {own}, dp5 {dp5}, rtol 1e-7 {tight}"
    );
}

#[test]
fn the_tyre_inspector_prints_json_and_writes_the_curves() {
    let o = roadtrain()
        .args(["tyre", "ems-truck-dolly-semitrailer", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let reports: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let reports = reports.as_array().unwrap();
    // Every axle at its static load, and at FNOMIN for the Magic Formula file.
    assert_eq!(reports.len(), 16);
    for r in reports {
        for key in [
            "unit",
            "axle",
            "load_n",
            "peak_mu_x",
            "peak_mu_y",
            "slip_at_peak_x",
            "slip_angle_at_peak_y_rad",
            "sliding_mu_x",
            "cornering_stiffness_n_rad",
            "longitudinal_stiffness_n",
        ] {
            assert!(r.get(key).is_some(), "{key} missing in {r}");
        }
        if r["load_case"] == "static" {
            for key in ["peak_mu_x", "peak_mu_y"] {
                let mu = r[key].as_f64().unwrap();
                assert!((mu - 0.8).abs() <= 0.01, "{}: {key} {mu}", r["axle_name"]);
            }
        }
    }
    // The curves: four CSVs and four SVGs an axle, units in every header and axis title.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tyres");
    let o = roadtrain()
        .args(["tyre", "tractor-semitrailer", "--mu", "0.35", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(table.starts_with("on a road of friction 0.35"), "{table}");
    let fx = std::fs::read_to_string(out.join("tractor_a1-fx.csv")).unwrap();
    let header = fx.lines().next().unwrap();
    assert!(header.starts_with("slip_ratio_-,fx_n_at_"), "{header}");
    let rows: Vec<Vec<f64>> = fx
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // Locked to spinning, and the braking force opposes the slip.
    assert_eq!(rows.first().unwrap()[0], -1.0);
    assert!(rows.first().unwrap()[2] < 0.0 && rows.last().unwrap()[2] > 0.0);
    for f in [
        "fy.csv",
        "mz.csv",
        "combined.csv",
        "fx.svg",
        "fy.svg",
        "mz.svg",
        "combined.svg",
    ] {
        assert!(out.join(format!("semitrailer_a3-{f}")).is_file(), "{f}");
    }
    let svg = std::fs::read_to_string(out.join("tractor_a1-fy.svg")).unwrap();
    assert!(svg.contains("slip angle α [°]") && svg.contains("F_y [kN]"));
    // A bare .tir file on its own surface; a broken one named with its line.
    let o = roadtrain()
        .args(["tyre", "../../presets/tyres/335_65R22_5_G275MSA_95psi.tir"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("own test surface"));
    let bad = dir.path().join("bad.tir");
    let tir = std::fs::read_to_string("../../presets/tyres/335_65R22_5_G275MSA_95psi.tir").unwrap();
    std::fs::write(&bad, tir.replace("FNOMIN", "FNOMIN_GONE")).unwrap();
    let o = roadtrain().arg("tyre").arg(&bad).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.tir") && e.contains("FNOMIN"), "{e}");
    // Each axle at multiples of its static load: a row per factor, named in the table.
    let o = roadtrain()
        .args(["tyre", "--load-factor", "0.5,2.6"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    assert_eq!(table.matches("2.60×st").count(), 8, "{table}");
    assert_eq!(table.matches("0.50×st").count(), 8, "{table}");
    for bad in ["0", "9", "nan"] {
        let o = roadtrain()
            .args(["tyre", "--load-factor", bad])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "--load-factor {bad}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("--load-factor") && e.contains("0.05"), "{e}");
    }
}

/// `--roll dynamic` adds the roll states' columns and moves the load transfer; the default
/// run is the quasi-static one, the same bytes as `--roll quasi-static`.
#[test]
fn roll_dynamic_is_a_run_setting() {
    let dir = tempfile::tempdir().unwrap();
    let run = |roll: Option<&str>, name: &str| {
        let out = dir.path().join(name);
        let mut cmd = roadtrain();
        cmd.args(LANE_CHANGE).arg(&out);
        if let Some(r) = roll {
            cmd.args(["--roll", r]);
        }
        assert!(cmd.status().unwrap().success(), "{roll:?}");
        std::fs::read_to_string(&out).unwrap()
    };
    let default = run(None, "default.csv");
    assert_eq!(default, run(Some("quasi-static"), "qs.csv"));
    let dynamic = run(Some("dynamic"), "dynamic.csv");
    let header: Vec<&str> = dynamic.lines().next().unwrap().split(',').collect();
    for col in [
        "roll_body0_rad",
        "roll_body1_rad",
        "axle_semitrailer_a1_roll_rad",
    ] {
        assert!(header.contains(&col), "missing column {col}");
        assert!(
            !default.lines().next().unwrap().contains(col),
            "{col} in the default run"
        );
    }
    assert_ne!(default.lines().last(), dynamic.lines().last());
}
