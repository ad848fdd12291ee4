//! `roadtrain road-profile` and `--road-profile`: the shipped TASP road is the generator's
//! output, a profile drives a run, a bad one is refused before any file is written.

use std::process::Command;

fn roadtrain() -> Command {
    Command::new(env!("CARGO_BIN_EXE_roadtrain"))
}

/// The shipped road, byte for byte, is what `road-profile` writes with its defaults (so the
/// data say how they were made, and remaking them after a change to the generator is one
/// command).
#[test]
fn the_shipped_tasp_road_is_the_generators_output() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("road.csv");
    let o = roadtrain()
        .args(["road-profile", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let made = std::fs::read_to_string(&out).unwrap();
    assert_eq!(made, roadtrain::manoeuvre::tasp::TASP_ROAD_CSV);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("class C, seed 1, 2000 m at 0.5 m; rms elevation 15.3 / 15.4 mm (left / right), rms road roll 0.320°"), "{said}");
    // docs/standards.md states the same figures.
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/standards.md"
    ))
    .unwrap();
    assert!(doc
        .contains("rms elevation of 15.3 / 15.4 mm (left / right) and an rms road roll of 0.32°"));
}

/// A rougher profile (class E for the shipped class C) makes the EMS's last unit sway more
/// and widens its TASP;
/// a malformed one names its file and line and leaves no output.
#[test]
fn a_road_profile_drives_the_run_and_a_bad_one_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let rough = d.path().join("class-e.csv");
    let o = roadtrain()
        .args([
            "road-profile",
            "--class",
            "E",
            "--seed",
            "3",
            "--length",
            "1300",
        ])
        .args(["--out", rough.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = |profile: Option<&std::path::Path>, out: &std::path::Path| {
        let mut c = roadtrain();
        c.args(["simulate", "--manoeuvre", "tasp", "--set", "length_m=500"]);
        c.args(["--roll", "quasi-static", "--out", out.to_str().unwrap()]);
        if let Some(p) = profile {
            c.arg("--road-profile").arg(p);
        }
        c.output().unwrap()
    };
    let (shipped_out, rough_out) = (d.path().join("c.csv"), d.path().join("e.csv"));
    let mut widths = Vec::new();
    for (p, out) in [(None, &shipped_out), (Some(rough.as_path()), &rough_out)] {
        let o = run(p, out);
        let said = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(o.status.success(), "{said}");
        // simulate prints the run's TASP.
        let w: f64 = said
            .split("TASP ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("no TASP in {said}"));
        widths.push(w);
    }
    assert!(
        widths[1] > widths[0],
        "class C {} m, class E {} m",
        widths[0],
        widths[1]
    );
    // The sway of the last unit about its mean, after the lead's transient, grows with the
    // road's class (each class doubles the elevations' rms; E's are four times C's).
    let sway = |f: &std::path::Path| {
        let text = std::fs::read_to_string(f).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (t, k) = (col("t_s"), col("unit2_vy_m_s"));
        let v: Vec<f64> = lines
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|r| r[t].parse::<f64>().unwrap() > 8.0)
            .map(|r| r[k].parse().unwrap())
            .collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let (c, e) = (sway(&shipped_out), sway(&rough_out));
    println!("rms lateral speed of the last unit: class C {c:.4}, class E {e:.4} m/s");
    // A response linear in the road's roll gives four times the sway (different seeds: the
    // ratio scatters about 4).
    assert!(
        (3.0..5.0).contains(&(e / c)),
        "class C {c} vs class E {e} m/s rms lateral speed"
    );
    let bad = d.path().join("bad.csv");
    std::fs::write(&bad, "station_m,left_m,right_m\n0,0,0\n1,0.1\n").unwrap();
    let out = d.path().join("none.csv");
    let o = run(Some(&bad), &out);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.csv") && err.contains("line 3"), "{err}");
    assert!(!out.exists());
}
