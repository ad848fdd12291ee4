//! Quasi-static wheels (`wheel_slip.rs`, docs/model.md "Quasi-static wheels") against the
//! dynamic wheel they simplify: the limit of a vanishing spin inertia, the yaw modes, steady
//! running, the runs they refuse and the hub they cannot balance.

use roadtrain::manoeuvre;
use roadtrain::sim::simulate;
use roadtrain::stability::{linearise, OperatingPoint};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::spec::WheelModel;
use roadtrain::vehicle::{presets, Combination};

fn ems() -> Combination {
    presets::load(presets::DEFAULT).unwrap().unwrap()
}

/// `name` run on `c` with `sets`, quasi-static wheels when `quasi_static`.
fn run(c: &Combination, name: &str, sets: &[(&str, f64)], quasi_static: bool) -> Trajectory {
    let m = manoeuvre::find(name).unwrap();
    let mut sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    sets.push((
        "quasi_static_wheels".into(),
        f64::from(u8::from(quasi_static)),
    ));
    let run = m.prepare(c, &m.values(&sets).unwrap()).unwrap();
    simulate(c, &run.inputs, &run.settings)
}

/// The largest difference of column `name` between two runs on the same sample grid.
fn largest_difference(a: &Trajectory, b: &Trajectory, name: &str) -> f64 {
    let (x, y) = (a.column(name).unwrap(), b.column(name).unwrap());
    assert_eq!(x.len(), y.len());
    x.iter()
        .zip(y)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// The lane change's articulation angles, dynamic against quasi-static wheels: the largest
/// difference of φ1 and φ2 over the run \[rad\].
fn lane_change_difference(c: &Combination) -> [f64; 2] {
    let sets = [("calibrate", 0.0)];
    let dynamic = run(c, "pbs-lane-change", &sets, false);
    let quasi = run(c, "pbs-lane-change", &sets, true);
    assert_eq!(dynamic.stop, StopReason::EndTime);
    assert_eq!(quasi.stop, StopReason::EndTime);
    [
        largest_difference(&dynamic, &quasi, "phi1_rad"),
        largest_difference(&dynamic, &quasi, "phi2_rad"),
    ]
}

#[test]
fn the_quasi_static_wheel_is_the_limit_of_a_vanishing_spin_inertia() {
    let c = ems();
    let full = lane_change_difference(&c);
    let mut light = c.clone();
    for unit in &mut light.units {
        for axle in &mut unit.axles {
            axle.wheel.spin_inertia *= 0.1;
        }
    }
    let tenth = lane_change_difference(&light);
    for (j, (&f, &t)) in full.iter().zip(&tenth).enumerate() {
        // Measured: 1.46e-4 and 2.42e-4 rad at the presets' inertia, 2.4e-5 and 5.0e-5 at a
        // tenth (docs/validation.md): the difference falls with the inertia.
        assert!(f < 3e-4, "φ{}: {f:.3e} rad from the dynamic wheel", j + 1);
        assert!(
            t < 0.25 * f,
            "φ{}: {t:.3e} rad at a tenth of the inertia, {f:.3e} at it",
            j + 1
        );
    }
}

#[test]
fn the_open_loop_lane_change_stays_within_a_tenth_of_a_milliradian() {
    // The 10 s single-sine lane change of the benchmarks (80 km/h, 1.5°, 0.4 Hz): the aim
    // of 1e-4 rad on the articulation, the quasi-static run at rtol 1e-3 (its speed setting).
    use roadtrain::driver::{SpeedControl, SteerInput};
    use roadtrain::sim::{Inputs, Method, Settings};
    let c = ems();
    let v = 80.0 / 3.6;
    let steer = SteerInput::SingleSine {
        amplitude: 1.5f64.to_radians(),
        frequency: 0.4,
        start: 1.0,
    };
    let inputs = Inputs::new(steer, SpeedControl::Hold { target: v }, v);
    let mut settings = Settings::new(10.0);
    let dynamic = simulate(&c, &inputs, &settings);
    settings.wheels = Some(WheelModel::QuasiStatic);
    settings.method = Method::DormandPrince {
        rtol: 1e-3,
        atol: 1e-8,
        h_max: 0.05,
    };
    let quasi = simulate(&c, &inputs, &settings);
    // Measured: 3.98e-5 and 6.94e-5 rad, in 1 300 evaluations against 3 166.
    for name in ["phi1_rad", "phi2_rad"] {
        let d = largest_difference(&dynamic, &quasi, name);
        assert!(d < 1e-4, "{name}: {d:.3e} rad");
    }
    assert!(
        quasi.n_rhs < dynamic.n_rhs / 2,
        "{} against {}",
        quasi.n_rhs,
        dynamic.n_rhs
    );
}

#[test]
fn the_yaw_modes_are_the_dynamic_wheels() {
    let point = OperatingPoint::straight(80.0 / 3.6);
    let dynamic = ems();
    let mut quasi = ems();
    quasi.spec.wheels = WheelModel::QuasiStatic;
    let least_damped = |c: &Combination| {
        let lin = linearise(c, point).unwrap();
        roadtrain::linear::eigenvalues(&lin.a)
            .unwrap()
            .into_iter()
            .filter(|l| l.im > 1e-6)
            .max_by(|a, b| (a.re / a.norm()).total_cmp(&(b.re / b.norm())))
            .unwrap()
    };
    let (a, b) = (least_damped(&dynamic), least_damped(&quasi));
    // The dolly–semitrailer yaw mode (−1.058 ± 3.415i 1/s on both, measured).
    assert!((a - b).norm() < 1e-3 * a.norm(), "{a} against {b}");
    // No spin states: the quasi-static linearisation has the 36 fewer states of the hubs' spin
    // and longitudinal deflections (16 hubs, 20 tyres).
    let n = |c: &Combination| linearise(c, point).unwrap().a.nrows();
    assert_eq!(n(&dynamic) - n(&quasi), 36);
}

#[test]
fn steady_running_needs_the_same_tyre_forces() {
    // 20 s straight at a held 80 km/h: the driven tyres carry the drag and the rolling
    // resistance, and the spin has settled.
    use roadtrain::driver::{SpeedControl, SteerInput};
    use roadtrain::sim::{Inputs, Settings};
    let c = ems();
    let v = 80.0 / 3.6;
    let inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target: v },
        v,
    );
    let mut settings = Settings::new(20.0);
    let dynamic = simulate(&c, &inputs, &settings);
    settings.wheels = Some(WheelModel::QuasiStatic);
    let quasi = simulate(&c, &inputs, &settings);
    for name in [
        "wheel_truck_a2_lo_fx_n",
        "wheel_truck_a1_l_fx_n",
        "wheel_dolly_a1_l_fx_n",
    ] {
        let (a, b) = (dynamic.column(name).unwrap(), quasi.column(name).unwrap());
        let (a, b) = (a[a.len() - 1], b[b.len() - 1]);
        assert!(
            (a - b).abs() < 1e-4 * a.abs(),
            "{name}: {a} N on the dynamic wheel, {b} N on the quasi-static one"
        );
    }
}

#[test]
fn runs_that_need_spin_are_refused_with_the_reason() {
    let c = ems();
    for (name, sets, why) in [
        ("startability", vec![], "powertrain"),
        ("straight-braking", vec![("abs", 1.0)], "ABS"),
    ] {
        let t = run(&c, name, &sets, true);
        match &t.stop {
            StopReason::WheelModel { reason } => {
                assert!(reason.contains(why), "{name}: {reason}");
                assert!(reason.contains("wheels = \"dynamic\""), "{reason}");
            }
            other => panic!("{name}: {other:?}"),
        }
        assert_eq!(t.stop_time, 0.0);
    }
}

#[test]
fn a_hub_its_tyres_cannot_balance_ends_the_run_with_its_time() {
    // 0.7 g of braking on a road of μ 0.3, no ABS: the braked wheels would lock.
    let c = ems();
    let sets = [("decel_g", 0.7), ("mu", 0.3)];
    let t = run(&c, "straight-braking", &sets, true);
    match &t.stop {
        StopReason::WheelModel { reason } => {
            assert!(reason.contains("lock or spin"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // After the brake application at 1 s, during its 0.3 s rise.
    assert!(t.stop_time > 1.0 && t.stop_time < 1.3, "{}", t.stop_time);
    // The dynamic wheel locks and slides on.
    let dynamic = run(&c, "straight-braking", &sets, false);
    assert!(!matches!(dynamic.stop, StopReason::WheelModel { .. }));
}

#[test]
fn the_same_input_gives_the_same_bits() {
    let c = ems();
    let sets = [("calibrate", 0.0)];
    let a = run(&c, "pbs-lane-change", &sets, true);
    let b = run(&c, "pbs-lane-change", &sets, true);
    for (x, y) in a.columns.iter().zip(&b.columns) {
        let same = x
            .values
            .iter()
            .zip(&y.values)
            .all(|(p, q)| p.to_bits() == q.to_bits());
        assert!(same, "{}", x.name);
    }
}
