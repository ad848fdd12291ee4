//! Hostile use of the `roadtrain` binary: output targets that must not be replaced, result
//! directories that must not be mixed or clobbered, signals, absurd values and flags that have
//! no effect, broken tyre files, oversize combinations, binary input, runaway sweeps. Every
//! refusal exits non-zero with a message naming what was wrong, and leaves nothing behind.

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Output};

fn roadtrain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_roadtrain"))
}

fn run(args: &[&str], dir: &Path) -> Output {
    roadtrain().args(args).current_dir(dir).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Names in `dir` that start with a dot: temporary files or directories left behind.
fn hidden(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

const SHORT_RUN: [&str; 6] = ["simulate", "--speed", "60", "--duration", "0.5", "--out"];

#[test]
fn only_regular_files_are_replaced_and_new_ones_honour_the_umask() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("target.txt"), "keep me").unwrap();
    std::os::unix::fs::symlink(d.join("target.txt"), d.join("link.csv")).unwrap();
    std::fs::hard_link(d.join("target.txt"), d.join("hard.csv")).unwrap();
    std::fs::create_dir(d.join("adir.csv")).unwrap();
    for (out, kind) in [
        ("link.csv", "symbolic link"),
        ("hard.csv", "hard links"),
        ("adir.csv", "directory"),
        ("/dev/null", "device"),
    ] {
        let o = run(&[&SHORT_RUN[..], &[out]].concat(), d);
        assert_eq!(o.status.code(), Some(1), "{out}");
        assert!(stderr(&o).contains(kind), "{out}: {}", stderr(&o));
    }
    assert_eq!(
        std::fs::read_to_string(d.join("target.txt")).unwrap(),
        "keep me"
    );
    assert!(std::fs::symlink_metadata(d.join("link.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(hidden(d).is_empty(), "{:?}", hidden(d));
    // Under umask 022 a new file is 0644 (and replacing one keeps the rule).
    for _ in 0..2 {
        let o = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "umask 022 && exec '{}' simulate --speed 60 --duration 0.5 --out run.csv",
                env!("CARGO_BIN_EXE_roadtrain")
            ))
            .current_dir(d)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let mode = std::fs::metadata(d.join("run.csv"))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(mode & 0o777, 0o644);
    }
}

#[test]
fn result_directories_are_swapped_in_whole_and_never_clobber_foreign_ones() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let stability = [
        "stability",
        "tractor-semitrailer",
        "--speeds",
        "60:80:20",
        "--out",
    ];
    // A directory of someone else's files is refused and left as it was.
    std::fs::create_dir(d.join("thesis")).unwrap();
    std::fs::write(d.join("thesis/chapter1.tex"), "text").unwrap();
    let o = run(&[&stability[..], &["thesis"]].concat(), d);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("did not write"), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(d.join("thesis")).unwrap().count(), 1);
    // A file where the directory should go is refused.
    std::fs::write(d.join("afile"), "x").unwrap();
    assert_eq!(
        run(&[&stability[..], &["afile"]].concat(), d).status.code(),
        Some(1)
    );
    // roadtrain's own directory is replaced whole: nothing of the old one survives.
    let o = run(&[&stability[..], &["st"]].concat(), d);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(d.join("st/stale.csv"), "old").unwrap();
    let o = run(&[&stability[..], &["st"]].concat(), d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!d.join("st/stale.csv").exists());
    assert!(d.join("st/stability.json").exists() && d.join("st/.roadtrain").exists());
    // An empty directory is taken.
    std::fs::create_dir(d.join("empty")).unwrap();
    assert!(run(&[&stability[..], &["empty"]].concat(), d)
        .status
        .success());
    assert!(hidden(d).is_empty(), "{:?}", hidden(d));
}

#[test]
fn a_signal_removes_the_temporary_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let child = roadtrain()
        .args([
            "simulate",
            "--speed",
            "60",
            "--duration",
            "5000",
            "--dt",
            "0.01",
            "--out",
            "long.csv",
        ])
        .current_dir(d)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the temporary file has grown, then ask the run to stop.
    let started = std::time::Instant::now();
    while hidden(d).is_empty() && started.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(!hidden(d).is_empty(), "no temporary file appeared");
    std::thread::sleep(std::time::Duration::from_millis(300));
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(hidden(d).is_empty(), "{:?}", hidden(d));
    assert!(!d.join("long.csv").exists());
}

#[test]
fn absurd_values_and_idle_flags_are_refused_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: [(&[&str], &str); 14] = [
        (
            &[
                "simulate",
                "--speed",
                "80",
                "--duration",
                "-1",
                "--out",
                "x.csv",
            ],
            "--duration = -1",
        ),
        (
            &[
                "simulate",
                "--speed",
                "80",
                "--duration",
                "1",
                "--mu",
                "-1",
                "--out",
                "x.csv",
            ],
            "--mu = -1",
        ),
        (
            &[
                "simulate",
                "--speed",
                "80",
                "--duration",
                "1e12",
                "--out",
                "x.csv",
            ],
            "--duration = 1e12",
        ),
        (
            &[
                "simulate",
                "--speed",
                "80",
                "--duration",
                "1",
                "--dt",
                "1e-9",
                "--out",
                "x.csv",
            ],
            "--dt = 1e-9",
        ),
        (
            &[
                "simulate",
                "--speed",
                "80",
                "--duration",
                "5000",
                "--dt",
                "0.001",
                "--out",
                "x.csv",
            ],
            "samples",
        ),
        (
            &[
                "simulate",
                "--speed",
                "1e9",
                "--duration",
                "1",
                "--out",
                "x.csv",
            ],
            "--speed = 1e9",
        ),
        (
            &[
                "simulate",
                "--manoeuvre",
                "pbs-lane-change",
                "--set",
                "speed_kmh=1e9",
                "--out",
                "x.csv",
            ],
            "speed_kmh = 1e9",
        ),
        (
            &[
                "simulate",
                "--speed",
                "80",
                "--duration",
                "1",
                "--method",
                "rk4",
                "--step",
                "10",
                "--out",
                "x.csv",
            ],
            "--step = 10",
        ),
        (
            &[
                "simulate",
                "--speed",
                "80",
                "--duration",
                "1",
                "--method",
                "rk4",
                "--rtol",
                "1e-3",
                "--out",
                "x.csv",
            ],
            "--rtol",
        ),
        (
            &[
                "simulate",
                "--speed",
                "80",
                "--duration",
                "1",
                "--step",
                "0.001",
                "--out",
                "x.csv",
            ],
            "--step",
        ),
        (
            &[
                "simulate",
                "--manoeuvre",
                "pbs-lane-change",
                "--path",
                "p.csv",
                "--out",
                "x.csv",
            ],
            "--path has no effect",
        ),
        (
            &[
                "simulate",
                "--manoeuvre",
                "pbs-lane-change",
                "--steering-ratio",
                "20",
                "--out",
                "x.csv",
            ],
            "--steering-ratio has no effect",
        ),
        (
            &[
                "simulate",
                "--speed",
                "80",
                "--duration",
                "1",
                "--reference",
                "right-tyre-edge",
                "--out",
                "x.csv",
            ],
            "--reference",
        ),
        (
            &[
                "simulate",
                "--steer",
                "const:1e300deg",
                "--speed",
                "80",
                "--duration",
                "1",
                "--out",
                "x.csv",
            ],
            "an angle must lie within",
        ),
    ];
    for (args, says) in cases {
        let o = run(args, d);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let e = stderr(&o);
        assert!(e.contains(says), "{args:?}: {e}");
        assert!(
            e.len() < 400 && !e.contains("0000000000"),
            "{args:?}: a long message: {e}"
        );
        assert!(!d.join("x.csv").exists());
    }
}

#[test]
fn a_broken_tyre_file_is_refused_once_with_its_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tir = roadtrain::vehicle::presets::tyre_file("335_65R22_5_G275MSA_95psi.tir").unwrap();
    let vehicle = roadtrain::vehicle::presets::find("tractor-semitrailer")
        .unwrap()
        .toml;
    std::fs::write(d.join("truck.toml"), vehicle).unwrap();
    for (from, to, says) in [
        (
            "PKY1                  =   -9.5432e+000",
            "PKY1 = 0",
            "PKY1 = 0: the cornering stiffness",
        ),
        (
            "PDY1                  =   -1.1188e+000",
            "PDY1 = nan",
            "PDY1 = nan: must be a finite number",
        ),
        ("'meter'", "'mm'", ""),
    ] {
        assert!(tir.contains(from), "{from}");
        let text = tir.replacen(from, to, 1);
        // Metres read as millimetres make a 0.5 mm tyre.
        let says = if says.is_empty() {
            "is [UNITS] LENGTH right?"
        } else {
            says
        };
        std::fs::write(d.join("335_65R22_5_G275MSA_95psi.tir"), &text).unwrap();
        let o = run(&["assess", "truck.toml", "--out", "a"], d);
        assert_eq!(o.status.code(), Some(1));
        let e = stderr(&o);
        assert!(e.contains(says), "{e}");
        assert!(e.contains("truck.toml:") && e.contains(".tyre.file"), "{e}");
        // Said once, not once per axle.
        assert_eq!(e.matches(says).count(), 1, "{e}");
        assert!(!d.join("a").exists());
    }
}

#[test]
fn a_combination_of_nine_units_and_binary_files_are_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut text = String::from("name = \"nine\"\n");
    for i in 0..9 {
        text.push_str(&format!(
            "[[units]]\nname = \"u{i}\"\nmass_kg = 5000.0\nyaw_inertia_kg_m2 = 20000.0\ncog_x_m = 3.0\ncog_height_m = 1.0\nbody = {{ length_m = 6.0, width_m = 2.5 }}\n"
        ));
        if i > 0 {
            text.push_str(
                "front_coupling = { kind = \"drawbar_eye\", x_m = 0.0, height_m = 0.9 }\n",
            );
        }
        if i < 8 {
            text.push_str("rear_coupling = { kind = \"hitch\", x_m = 5.9, height_m = 0.9 }\n");
        }
        text.push_str("[[units.axles]]\nx_m = 3.0\nhalf_track_m = 1.0\ntyre = { model = \"linear\", cornering_stiffness_n_per_rad = 2.0e5 }\n");
    }
    std::fs::write(d.join("nine.toml"), &text).unwrap();
    let o = run(
        &[
            "simulate",
            "nine.toml",
            "--speed",
            "20",
            "--duration",
            "1",
            "--free-rolling",
            "--out",
            "x.csv",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("9 units: a combination has at most 8"),
        "{}",
        stderr(&o)
    );
    // A file of NUL bytes is named once; a BOM is not an error.
    std::fs::write(d.join("nul.toml"), vec![0u8; 1 << 20]).unwrap();
    let o = run(&["assess", "nul.toml", "--out", "a"], d);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(e.matches("NUL").count(), 1, "{e}");
    assert!(e.len() < 200, "{e}");
    let vehicle = roadtrain::vehicle::presets::find("tractor-semitrailer")
        .unwrap()
        .toml;
    std::fs::write(d.join("bom.toml"), format!("\u{feff}{vehicle}")).unwrap();
    let o = run(
        &[
            "simulate",
            "bom.toml",
            "--speed",
            "60",
            "--duration",
            "0.5",
            "--out",
            "x.csv",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn runaway_sweeps_are_refused_before_work_and_single_values_plot() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let values: String = (1..=300).map(|k| format!("{},", 20000 + k)).collect();
    let keys: Vec<String> = [
        "units.truck.mass_kg",
        "units.dolly.mass_kg",
        "units.semitrailer.mass_kg",
        "units.truck.cog_x_m",
        "units.dolly.cog_x_m",
        "units.semitrailer.cog_x_m",
        "units.truck.yaw_inertia_kgm2",
        "units.semitrailer.yaw_inertia_kgm2",
    ]
    .iter()
    .map(|k| format!("{k}={}", values.trim_end_matches(',')))
    .collect();
    let mut args = vec!["sweep", "--manoeuvre", "pbs-lane-change", "--out", "sw"];
    for key in &keys {
        args.extend(["--vary", key.as_str()]);
    }
    let o = run(&args, d);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cases; a sweep runs at most 100000"),
        "{}",
        stderr(&o)
    );
    // The same key twice: refused (its first values were dropped, its table showed both).
    let o = run(
        &[
            "sweep",
            "--vary",
            "units.semitrailer.cog_height_m=1.8",
            "--vary",
            "units.semitrailer.cog_height_m=2.0",
            "--manoeuvre",
            "pbs-lane-change",
            "--out",
            "sw",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("given twice"), "{}", stderr(&o));
    // Draws that overflow (they wrote `inf` into sweep.csv), a normal whose tail leaves the
    // key's range, and a design of no cases: refused before any case runs, in the words of the
    // flag that is wrong.
    for (n, dist, says) in [
        ("4", "uniform:-1e308:1e308", "overflow"),
        ("4", "normal:1e308:1e308", "overflow"),
        (
            "40",
            "normal:1.0:0.5",
            "--vary key `units.semitrailer.cog_height_m`: its smallest value (of 40 cases)",
        ),
        (
            "0",
            "uniform:1.6:2.0",
            "--sample 0: the number of cases must lie within 1",
        ),
    ] {
        let key = format!("units.semitrailer.cog_height_m={dist}");
        let o = run(
            &[
                "sweep",
                "--sample",
                n,
                "--vary",
                &key,
                "--manoeuvre",
                "pbs-lane-change",
                "--out",
                "sw",
            ],
            d,
        );
        assert_eq!(o.status.code(), Some(1), "{dist}");
        assert!(stderr(&o).contains(says), "{}", stderr(&o));
    }
    assert!(!d.join("sw").exists());
    // Every case failed (every drawn CoG height refused by the vehicle file): not a success.
    let o = run(
        &[
            "sweep",
            "--vary",
            "units.semitrailer.cog_height_m=-5,-4",
            "--manoeuvre",
            "pbs-lane-change",
            "--out",
            "failed",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("every case failed"), "{}", stderr(&o));
    let o = run(
        &[
            "sweep",
            "--vary",
            "units.truck.mass_kg=1:1e19:1e-5",
            "--manoeuvre",
            "pbs-lane-change",
            "--out",
            "sw",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(!d.join("sw").exists());
    // One value of the first key, far from 0: the plot's ticks terminate.
    let o = run(
        &[
            "sweep",
            "--vary",
            "units.truck.mass_kg=25000",
            "--vary",
            "units.semitrailer.cog_x_m=6.9",
            "--manoeuvre",
            "pbs-lane-change",
            "--out",
            "one",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("one/plots").exists() && d.join("one/sweep.csv").exists());
}

#[test]
fn a_run_checks_all_its_outputs_before_writing_the_first() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A flag combination refused: run.csv and its events never written (they were, and
    // replaced an earlier run's).
    std::fs::write(d.join("run.csv"), "earlier run\n").unwrap();
    let o = run(
        &[
            "simulate",
            "--speed",
            "60",
            "--duration",
            "0.5",
            "--out",
            "run.csv",
            "--input",
            "steer_rad=0.01",
            "--animation",
            "a.svg",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--animation takes no --input"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(d.join("run.csv")).unwrap(),
        "earlier run\n"
    );
    assert!(!d.join("run.events.csv").exists() && !d.join("a.svg").exists());
    // The events file a symbolic link: refused before run.csv is replaced, so the pair on
    // disk still belongs to one run.
    std::os::unix::fs::symlink("/dev/null", d.join("run.events.csv")).unwrap();
    let mut args = SHORT_RUN.to_vec();
    args.push("run.csv");
    let o = run(&args, d);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("run.events.csv") && stderr(&o).contains("symbolic link"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(d.join("run.csv")).unwrap(),
        "earlier run\n"
    );
    std::fs::remove_file(d.join("run.events.csv")).unwrap();
    // Two outputs naming one file: refused (the SVG overwrote the CSV).
    let mut args = SHORT_RUN.to_vec();
    args.extend(["x.csv", "--animation", "./x.csv"]);
    let o = run(&args, d);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("name the same file"), "{}", stderr(&o));
    assert!(!d.join("x.csv").exists());
    assert!(hidden(d).is_empty(), "{:?}", hidden(d));
}

#[test]
fn a_signal_while_the_assessment_writes_its_files_leaves_nothing() {
    // The race: the signal arrives while the workers are writing the results into the hidden
    // directory (3 of 52 interrupts left it behind). Wait for the first file in it, then stop.
    for round in 0..2 {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let child = roadtrain()
            .args(["assess", "tractor-semitrailer", "--out", "a"])
            .current_dir(d)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let started = std::time::Instant::now();
        let writing = || {
            hidden(d)
                .iter()
                .any(|h| std::fs::read_dir(d.join(h)).is_ok_and(|mut r| r.next().is_some()))
        };
        while !writing() && started.elapsed().as_secs() < 300 {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        if round == 1 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let _ = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status();
        let out = child.wait_with_output().unwrap();
        // Either it was stopped (130) or it had just finished (0): never a leftover.
        assert!(
            matches!(out.status.code(), Some(130) | Some(0)),
            "{}",
            stderr(&out)
        );
        assert!(hidden(d).is_empty(), "round {round}: {:?}", hidden(d));
    }
}
