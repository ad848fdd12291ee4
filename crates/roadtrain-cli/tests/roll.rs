//! `roadtrain stability --roll dynamic`: the roll states join the linearisation and the
//! least-damped roll mode is printed, as the library finds it.

use std::process::Command;

#[test]
fn stability_prints_the_least_damped_roll_mode() {
    let d = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args(["stability", "--roll", "dynamic", "--speeds", "80:100:20"])
        .args(["--out", d.path().to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stdout);
    let mut c = roadtrain::vehicle::presets::load(roadtrain::vehicle::presets::DEFAULT)
        .unwrap()
        .unwrap();
    c.spec.roll = roadtrain::vehicle::spec::RollModel::Dynamic;
    let s = roadtrain_report::stability::study(&c, &[80.0, 100.0], 80.0, 0.0).unwrap();
    for a in &s.speeds {
        let m = roadtrain::stability::least_damped_roll(&a.modes).expect("a roll mode");
        let line = format!(
            "least-damped roll mode at {} km/h: {:.3} Hz, damping {:.3}",
            a.speed_kmh, m.mode.frequency, m.mode.damping
        );
        assert!(said.contains(&line), "«{line}» not in\n{said}");
        // A body roll mode of a loaded heavy vehicle: under 3 Hz, lightly but positively
        // damped.
        assert!(m.mode.frequency > 0.3 && m.mode.frequency < 3.0, "{line}");
        assert!(m.mode.damping > 0.0 && m.mode.damping < 0.5, "{line}");
    }
    // Without it the EMS preset's quasi-static roll has no roll states.
    let o = Command::new(env!("CARGO_BIN_EXE_roadtrain"))
        .args([
            "stability",
            "--speeds",
            "80:100:20",
            "--out",
            d.path().join("q").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&o.stdout).contains("roll mode"));
}
