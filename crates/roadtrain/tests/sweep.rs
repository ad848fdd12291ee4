//! Sweeps: a key set to its own value changes nothing; a varied value reaches the physics.

use roadtrain::measure::assessment::{Assessment, ManoeuvreRun};
use roadtrain::sweep::{cases, run_case, Case, Job, Vary};
use roadtrain::vehicle::{edit, presets};

fn shipped(f: &str) -> Result<String, String> {
    presets::tyre_file(f)
        .map(str::to_string)
        .ok_or_else(|| format!("no tyre {f}"))
}

#[test]
fn a_key_at_its_own_value_gives_the_unvaried_results_bit_for_bit() {
    let p = presets::find(presets::DEFAULT).unwrap();
    let own = edit::get_number(p.toml, "units.semitrailer.cog_x_m").unwrap();
    let vary = vec![Vary {
        key: "units.semitrailer.cog_x_m".into(),
        values: vec![own],
    }];
    let job = Job::Manoeuvre {
        name: "pbs-lane-change".into(),
        sets: Vec::new(),
    };
    let row = run_case(
        p.toml,
        "ems.toml",
        &shipped,
        &vary,
        &cases(&vary).unwrap()[0],
        &job,
    )
    .unwrap();
    // The same manoeuvre on the preset as shipped.
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let lane_change = ManoeuvreRun::new(&c, "pbs-lane-change").unwrap();
    let a = Assessment::of_runs(&c, &[lane_change]);
    let ra = a
        .measures
        .iter()
        .find(|m| m.id == "rearward_amplification")
        .unwrap()
        .value()
        .unwrap();
    let got = row
        .measures
        .iter()
        .find(|m| m.0 == "rearward_amplification_1")
        .unwrap()
        .1;
    assert_eq!(got.to_bits(), ra.to_bits());
}

#[test]
fn a_varied_field_reaches_the_vehicle() {
    // Moving the semitrailer's CoG back loads the kingpin less and the tridem more: its
    // static kingpin load W(L − x)/L changes, which the dolly's axle loads show.
    let p = presets::find(presets::DEFAULT).unwrap();
    let vary = vec![Vary {
        key: "units.semitrailer.cog_x_m".into(),
        values: vec![6.0, 7.5],
    }];
    let text = |x: f64| {
        edit::set_number(p.toml, "units.semitrailer.cog_x_m", x)
            .unwrap()
            .0
    };
    let load = |x: f64| {
        let c = roadtrain::vehicle::from_toml(&text(x), "ems.toml").unwrap();
        c.units[1].axles[0].static_load
    };
    assert!(load(6.0) > load(7.5));
    let job = Job::Manoeuvre {
        name: "pulse-steer".into(),
        sets: vec![("duration_s".into(), 4.0)],
    };
    let rows: Vec<_> = [0, 1]
        .iter()
        .map(|&i| {
            let case = Case {
                index: i,
                values: vec![vary[0].values[i]],
            };
            run_case(p.toml, "ems.toml", &shipped, &vary, &case, &job).unwrap()
        })
        .collect();
    assert_ne!(rows[0].measures, rows[1].measures);
}

#[test]
fn a_braking_test_that_ends_at_a_standstill_is_complete_and_a_broken_run_is_not() {
    let p = presets::find("tractor-semitrailer").unwrap();
    let vary = vec![Vary {
        key: "units.semitrailer.axles[0].tyre.friction_coefficient".into(),
        values: vec![0.8, 0.064],
    }];
    let all = cases(&vary).unwrap();
    let braking = Job::Manoeuvre {
        name: "straight-braking".into(),
        sets: Vec::new(),
    };
    let row = run_case(p.toml, "ts.toml", &shipped, &vary, &all[0], &braking).unwrap();
    assert!(row.stops.contains("stopped"), "{}", row.stops);
    assert_eq!(row.incomplete, "");
    assert!(
        row.measures.iter().all(|m| m.1.is_finite()),
        "{:?}",
        row.measures
    );
    // The lane change on glare ice ends early (the combination cannot hold its speed and
    // stops): the vehicle failed the test, the row says so with the reason, and its measures
    // are NaN (empty cells).
    let vary = vec![Vary {
        key: "units.tractor.axles[0].tyre.friction_coefficient".into(),
        values: vec![0.064],
    }];
    let text = p
        .toml
        .replace(".tir\" }", ".tir\", friction_coefficient = 0.064 }");
    let lane_change = Job::Manoeuvre {
        name: "pbs-lane-change".into(),
        sets: Vec::new(),
    };
    let row = run_case(
        &text,
        "ice.toml",
        &shipped,
        &vary,
        &cases(&vary).unwrap()[0],
        &lane_change,
    )
    .unwrap();
    assert!(
        row.incomplete.contains("pbs-lane-change: FAIL: stopped")
            && row.incomplete.contains("inside the test's window"),
        "{}",
        row.incomplete
    );
    let ra = row
        .measures
        .iter()
        .find(|m| m.0 == "rearward_amplification_1")
        .unwrap();
    assert!(ra.1.is_nan());
    assert!(row
        .measures
        .iter()
        .filter(|m| m.0.starts_with("peak_"))
        .all(|m| m.1.is_nan()));
}
