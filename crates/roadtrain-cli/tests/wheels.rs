//! `--wheels quasi-static` on the commands that run manoeuvres: `simulate` runs it (and refuses
//! a run that needs spin, writing nothing), `sweep` passes it to every case, and an assessment
//! records it in summary.json so that `--replay` runs it again.

use std::path::Path;
use std::process::{Command, Output};

fn roadtrain(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn said(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn simulate_runs_quasi_static_wheels_and_refuses_what_needs_spin() {
    let d = tempfile::tempdir().unwrap();
    let lane = [
        "simulate",
        "--manoeuvre",
        "pbs-lane-change",
        "--set",
        "calibrate=0",
    ];
    let o = roadtrain(
        &[&lane[..], &["--wheels", "quasi-static", "--out", "q.csv"]].concat(),
        d.path(),
    );
    assert!(o.status.success(), "{}", said(&o));
    // The same as the manoeuvre's own switch, bit for bit.
    let o = roadtrain(
        &[
            &lane[..],
            &["--set", "quasi_static_wheels=1", "--out", "s.csv"],
        ]
        .concat(),
        d.path(),
    );
    assert!(o.status.success(), "{}", said(&o));
    let (q, s) = (
        std::fs::read(d.path().join("q.csv")).unwrap(),
        std::fs::read(d.path().join("s.csv")).unwrap(),
    );
    assert_eq!(q, s);
    // The powertrain's launch needs spin: refused with the reason, no file written.
    let o = roadtrain(
        &[
            "simulate",
            "--manoeuvre",
            "startability",
            "--wheels",
            "quasi-static",
            "--out",
            "p.csv",
        ],
        d.path(),
    );
    assert!(!o.status.success());
    assert!(said(&o).contains("powertrain"), "{}", said(&o));
    assert!(!d.path().join("p.csv").exists());
    let o = roadtrain(
        &[&lane[..], &["--wheels", "rigid", "--out", "r.csv"]].concat(),
        d.path(),
    );
    assert!(!o.status.success());
    assert!(said(&o).contains("--wheels"), "{}", said(&o));
}

#[test]
fn an_assessment_records_its_wheel_model_and_replays_it() {
    let d = tempfile::tempdir().unwrap();
    let o = roadtrain(
        &["assess", "--wheels", "quasi-static", "--out", "a"],
        d.path(),
    );
    assert!(o.status.success(), "{}", said(&o));
    let summary = std::fs::read_to_string(d.path().join("a/summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(v["settings"]["wheels"], "quasi-static");
    let o = roadtrain(
        &["assess", "--replay", "a/summary.json", "--out", "b"],
        d.path(),
    );
    assert!(o.status.success(), "{}", said(&o));
    let again = std::fs::read_to_string(d.path().join("b/summary.json")).unwrap();
    let w: serde_json::Value = serde_json::from_str(&again).unwrap();
    assert_eq!(v["measures"], w["measures"]);
    assert_eq!(w["settings"]["wheels"], "quasi-static");
}
