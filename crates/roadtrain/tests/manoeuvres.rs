//! Every manoeuvre of the catalogue on the EMS preset, each checked for a physical property,
//! plus the driver's accuracy and the kinematic (tractrix) limit of the low-speed turn.

use roadtrain::loads::GRAVITY;
use roadtrain::manoeuvre::{self, overall_length};
use roadtrain::sim::{simulate, Method};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{from_toml, presets, Combination};

fn ems() -> Combination {
    presets::load(presets::DEFAULT).unwrap().unwrap()
}

fn run(c: &Combination, name: &str, sets: &[(&str, f64)]) -> Trajectory {
    let m = manoeuvre::find(name).unwrap();
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    m.run(c, &m.values(&sets).unwrap()).unwrap()
}

fn peak(t: &Trajectory, col: &str) -> f64 {
    t.get(col).iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Lateral columns change sign in the mirror run, the rest keep it; the two must agree.
fn assert_mirrored(a: &Trajectory, b: &Trajectory, cols: &[&str], tol: f64) {
    for col in cols {
        let odd = ["_y_m", "heading", "yaw_rate", "_ay_", "phi", "steer"]
            .iter()
            .any(|k| col.contains(k));
        for (k, (x, y)) in a.get(col).iter().zip(b.get(col)).enumerate() {
            let y = if odd { -y } else { *y };
            assert!(
                (x - y).abs() <= tol * x.abs().max(1.0),
                "{col}[{k}]: {x} vs mirrored {y}"
            );
        }
    }
}

#[test]
fn low_speed_turn_tracks_the_path_and_mirrors() {
    let c = ems();
    let left = run(&c, "pbs-low-speed-turn", &[]);
    assert_eq!(left.stop, StopReason::EndTime);
    let worst = peak(&left, "driver_lateral_error_m");
    eprintln!("90° turn at 5 km/h: worst lateral error of the outer steer-tyre edge {worst:.4} m");
    assert!(
        worst < 0.05,
        "the reference point left the path by {worst} m"
    );
    // The combination has turned 90° and settled straight.
    for i in 0..3 {
        let h = left.last(&format!("unit{i}_heading_rad"));
        assert!(
            (h - std::f64::consts::FRAC_PI_2).abs() < 2e-3,
            "unit {i} heading {h}"
        );
    }
    let right = run(&c, "pbs-low-speed-turn", &[("direction", -1.0)]);
    let cols = [
        "unit2_y_m",
        "unit2_x_m",
        "phi1_rad",
        "phi2_rad",
        "steer_rad",
    ];
    // The turn steps with ROS34PW2 at rtol 1e-5, whose LU factorisation pivots in an order
    // the mirror does not reverse: rounding differs, the step-size control then picks other
    // steps, and the mirrored run agrees to the integrator's tolerance, not bit for bit. How
    // close is a lottery of the rounding path: measured 5.2e-6 rad on the steer angle before
    // the tyres were scaled to the road, 1.9e-5 after a change of 1e-10 in their scaling
    // (2026-12-24). The bound is five times the stepper's rtol; the symmetry of the model
    // itself is checked on DP5 below, to the bit's neighbourhood.
    assert_mirrored(&left, &right, &cols, 5e-5);
    // On DP5 (error norm summed in sorted order) the model and the driver mirror to the bit's
    // neighbourhood.
    let dp5 = |direction: f64| {
        let m = manoeuvre::find("pbs-low-speed-turn").unwrap();
        let mut run = m
            .prepare(&c, &m.values(&[("direction".into(), direction)]).unwrap())
            .unwrap();
        run.settings.method = Method::default();
        simulate(&c, &run.inputs, &run.settings)
    };
    assert_mirrored(&dp5(1.0), &dp5(-1.0), &cols, 1e-9);
}

/// A tractor with one rear axle and a one-axle semitrailer on very stiff linear tyres: the
/// kinematic limit.
fn single_axle_units() -> Combination {
    let tyre = r#"tyre = { model = "linear", cornering_stiffness_n_per_rad = 3.0e6, friction_coefficient = 1.0, relaxation_length_lateral_m = 0.3 }"#;
    let src = format!(
        r#"
name = "kinematic"
[[units]]
name = "tractor"
mass_kg = 8000.0
yaw_inertia_kg_m2 = 30000.0
cog_x_m = 2.9
cog_height_m = 1.0
body = {{ length_m = 6.0, width_m = 2.55 }}
rear_coupling = {{ kind = "fifth_wheel", x_m = 4.9 }}
[[units.axles]]
x_m = 1.4
half_track_m = 1.0
steering = "driver"
{tyre}
[[units.axles]]
x_m = 5.2
half_track_m = 0.9
driven = true
{tyre}
[[units]]
name = "semitrailer"
mass_kg = 20000.0
yaw_inertia_kg_m2 = 300000.0
cog_x_m = 7.0
cog_height_m = 1.5
body = {{ length_m = 13.6, width_m = 2.55 }}
front_coupling = {{ kind = "kingpin", x_m = 1.6 }}
[[units.axles]]
x_m = 9.3
half_track_m = 1.0
{tyre}
"#
    );
    from_toml(&src, "kinematic.toml").unwrap()
}

#[test]
fn low_speed_turn_reproduces_the_tractrix_integration() {
    // docs/validation.md, closed form C2: each unit's front point P moves; its axle, L behind, follows
    // dθ/dt = (v_P·n)/L; its rear coupling H = P − (L + c) e is the next unit's P.
    let c = single_axle_units();
    let t = run(&c, "pbs-low-speed-turn", &[]);
    assert_eq!(t.stop, StopReason::EndTime);
    let u0 = &c.units[0];
    let u1 = &c.units[1];
    let (steer_x, rear_x) = (u0.axles[0].x, u0.axles[1].x);
    let hitch_x = u0.rear_coupling.unwrap().x;
    let (kingpin_x, trailer_x) = (u1.front_coupling.unwrap().x, u1.axles[0].x);
    let l0 = steer_x - rear_x;
    let c0 = rear_x - hitch_x; // hitch behind the axle: positive
    let l1 = kingpin_x - trailer_x;
    let at = |k: usize, i: usize, x: f64| {
        let h = t.get(&format!("unit{i}_heading_rad"))[k];
        let (cx, cy) = (
            t.get(&format!("unit{i}_x_m"))[k],
            t.get(&format!("unit{i}_y_m"))[k],
        );
        [cx + x * libm::cos(h), cy + x * libm::sin(h)]
    };
    // Integrate the chain along the recorded steer-axle path (midpoint rule per sample).
    let n = t.len();
    let (mut th0, mut th1) = (0.0f64, 0.0f64);
    let mut worst = 0.0f64;
    let step = |theta: f64, p0: [f64; 2], p1: [f64; 2], l: f64| {
        let v = [p1[0] - p0[0], p1[1] - p0[1]];
        let rate = |th: f64| (-v[0] * libm::sin(th) + v[1] * libm::cos(th)) / l;
        let mid = theta + 0.5 * rate(theta);
        theta + rate(mid)
    };
    let mut p = at(0, 0, steer_x);
    let mut hitch = [p[0] - (l0 + c0), p[1]];
    for k in 1..n {
        let q = at(k, 0, steer_x);
        // Sub-steps keep the midpoint rule accurate at this sample spacing.
        let sub = 4;
        let mut hq = hitch;
        for j in 0..sub {
            let a = [
                p[0] + (q[0] - p[0]) * j as f64 / sub as f64,
                p[1] + (q[1] - p[1]) * j as f64 / sub as f64,
            ];
            let b = [
                p[0] + (q[0] - p[0]) * (j + 1) as f64 / sub as f64,
                p[1] + (q[1] - p[1]) * (j + 1) as f64 / sub as f64,
            ];
            th0 = step(th0, a, b, l0);
            let h_new = [
                b[0] - (l0 + c0) * libm::cos(th0),
                b[1] - (l0 + c0) * libm::sin(th0),
            ];
            th1 = step(th1, hq, h_new, l1);
            hq = h_new;
        }
        p = q;
        hitch = hq;
        let axle0 = [p[0] - l0 * libm::cos(th0), p[1] - l0 * libm::sin(th0)];
        let axle1 = [
            hitch[0] - l1 * libm::cos(th1),
            hitch[1] - l1 * libm::sin(th1),
        ];
        let (s0, s1) = (at(k, 0, rear_x), at(k, 1, trailer_x));
        let d0 = libm::hypot(axle0[0] - s0[0], axle0[1] - s0[1]);
        let d1 = libm::hypot(axle1[0] - s1[0], axle1[1] - s1[1]);
        worst = worst.max(d0).max(d1);
    }
    eprintln!("tractrix vs simulation, worst axle-centre distance over the turn: {worst:.4} m");
    assert!(worst < 0.02, "{worst} m");
}

#[test]
fn eu_ring_reaches_its_steady_state() {
    let c = ems();
    // Two and a half turns: on this tight circle the EMS's semitrailer creeps inwards for
    // about two turns before it settles.
    let t = run(&c, "eu-turning-circle", &[("turn_deg", 900.0)]);
    assert_eq!(t.stop, StopReason::EndTime);
    // The outer front corner starts at (front, −half width); the circle's centre lies R to
    // its left at the end of the entry straight.
    let u = &c.units[0];
    let entry = overall_length(&c) + 10.0;
    let centre = [u.body.front + entry, -u.body.half_width + 12.5];
    let radius = |k: usize| {
        let (x, y) = (t.get("unit2_x_m")[k], t.get("unit2_y_m")[k]);
        libm::hypot(x - centre[0], y - centre[1])
    };
    let corner = |k: usize| {
        libm::hypot(
            t.get("driver_ref_x_m")[k] - centre[0],
            t.get("driver_ref_y_m")[k] - centre[1],
        )
    };
    // On the circle the reference corner runs at R within a few centimetres, and the
    // semitrailer's centre of gravity settles on a radius: compare two late quarter turns.
    let station = t.get("driver_station_m");
    let on = |from: f64, to: f64| -> Vec<usize> {
        (0..t.len())
            .filter(|&k| station[k] > entry + from * 12.5 && station[k] < entry + to * 12.5)
            .collect()
    };
    let late = on(12.5, 13.5);
    let later = on(14.5, 15.5);
    let mean = |ks: &[usize]| ks.iter().map(|&k| radius(k)).sum::<f64>() / ks.len() as f64;
    let (a, b) = (mean(&late), mean(&later));
    eprintln!("EU ring: semitrailer CoG radius {a:.4} → {b:.4} m");
    assert!((a - b).abs() < 0.01, "not settled: {a} → {b}");
    for &k in &later {
        assert!(
            (corner(k) - 12.5).abs() < 0.05,
            "corner at radius {}",
            corner(k)
        );
    }
}

#[test]
fn pbs_lane_change_gives_the_prescribed_steer_axle_acceleration() {
    let c = ems();
    let m = manoeuvre::find("pbs-lane-change").unwrap();
    let prepared = m.prepare(&c, &m.values(&[]).unwrap()).unwrap();
    let t = roadtrain::sim::simulate(&c, &prepared.inputs, &prepared.settings);
    assert_eq!(t.stop, StopReason::EndTime);
    // Calibrated: the steer axle's peak a_y is 0.15 g within 1 %.
    let a = peak(&t, "steer_axle_ay_m_s2");
    eprintln!(
        "PBS lane change: steer-axle peak a_y {a:.4} m/s² vs 0.15 g = {:.4}",
        0.15 * GRAVITY
    );
    assert!((a / (0.15 * GRAVITY) - 1.0).abs() < 0.01);
    // The steer axle keeps to the prescribed path within the test's 30 mm.
    let prescribed = prepared.prescribed.as_ref().expect("a prescribed path");
    let miss = manoeuvre::steer_axle_miss(&t, prescribed, 0.5);
    let worst = miss.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(worst < 0.030, "steer axle misses the path by {worst} m");
    // Without the correction the plain path follower misses it by far more.
    let plain = run(&c, "pbs-lane-change", &[("calibrate", 0.0)]);
    let plain_miss = manoeuvre::steer_axle_miss(&plain, prescribed, 0.5);
    assert!(plain_miss.iter().fold(0.0f64, |m, e| m.max(e.abs())) > 3.0 * worst);
    // The path's offset is A/(2π f²) = 1.464 m at A = 0.15 g; the calibrated amplitude
    // differs by the few per cent the transient adds to the peak, and the steer axle ends on
    // it; every unit straightens out.
    let offset = 0.15 * GRAVITY / (std::f64::consts::TAU * 0.4 * 0.4);
    assert!(
        (t.last("steer_axle_y_m") / offset - 1.0).abs() < 0.04,
        "{}",
        t.last("steer_axle_y_m")
    );
    assert!(t.last("phi2_rad").abs() < 0.1 * peak(&t, "phi2_rad"));
}

#[test]
fn iso_lane_change_sets_the_first_unit_to_2_m_s2_and_mirrors() {
    let c = ems();
    let left = run(&c, "iso14791-lane-change", &[]);
    let a = peak(&left, "unit0_ay_m_s2");
    assert!((a / 2.0 - 1.0).abs() < 0.02, "first-unit peak {a}");
    let right = run(&c, "iso14791-lane-change", &[("direction", -1.0)]);
    assert_mirrored(
        &left,
        &right,
        &[
            "unit0_ay_m_s2",
            "unit2_ay_m_s2",
            "phi1_rad",
            "phi2_rad",
            "unit2_y_m",
        ],
        1e-9,
    );
}

#[test]
fn pulse_steer_decays_freely() {
    let t = run(&ems(), "pulse-steer", &[]);
    let phi = t.get("phi2_rad");
    let time = t.get("t_s");
    let p = peak(&t, "phi2_rad");
    let tail = phi
        .iter()
        .zip(time)
        .filter(|(_, &s)| s > 12.0)
        .fold(0.0f64, |m, (v, _)| m.max(v.abs()));
    assert!(p > 1e-3 && tail < 0.05 * p, "peak {p}, tail {tail}");
    // Held at zero after the pulse (a sample at its very end takes the left limit).
    assert!(t
        .get("steer_rad")
        .iter()
        .zip(time)
        .all(|(d, &s)| s <= 1.3 + 1e-6 || *d == 0.0));
}

#[test]
fn steady_circle_stays_quasi_steady() {
    let t = run(&ems(), "steady-circle", &[]);
    assert_eq!(t.stop, StopReason::EndTime);
    // The steer axle on R = 100 m: its lateral acceleration is v²/R throughout the ramp.
    let v = t.get("unit0_vx_m_s");
    let ay = t.get("steer_axle_ay_m_s2");
    for k in (t.len() / 4..t.len()).step_by(100) {
        let want = v[k] * v[k] / 100.0;
        assert!(
            (ay[k] / want - 1.0).abs() < 0.03,
            "t = {}: a_y {} vs v²/R {want}",
            t.get("t_s")[k],
            ay[k]
        );
    }
    assert!((t.last("steer_axle_ay_m_s2") - 3.0).abs() < 0.1);
    // The driver holds the radius within 0.5 % while the speed ramps.
    assert!(peak(&t, "driver_lateral_error_m") < 0.5);
}

#[test]
fn step_steer_reaches_its_steady_state() {
    let t = run(&ems(), "step-steer", &[]);
    let r = t.get("unit0_yaw_rate_rad_s");
    let time = t.get("t_s");
    let k8 = time.iter().position(|&s| s >= 8.0).unwrap();
    let change = (r[r.len() - 1] - r[k8]).abs() / r[k8].abs();
    assert!(change < 5e-3, "yaw rate still changing by {change}");
    assert!((t.last("unit0_ay_m_s2") / 2.0 - 1.0).abs() < 0.02);
}

#[test]
fn sine_sweep_and_random_steer_mirror_exactly() {
    let c = ems();
    for (name, sets) in [
        ("sine-sweep", vec![("sweep_s", 10.0)]),
        ("random-steer", vec![("steer_s", 10.0)]),
    ] {
        let a = run(&c, name, &sets);
        let mut m = sets.clone();
        m.push(("direction", -1.0));
        let b = run(&c, name, &m);
        assert!(peak(&a, "phi2_rad") > 1e-3, "{name}");
        assert_mirrored(
            &a,
            &b,
            &["steer_rad", "phi1_rad", "phi2_rad", "unit2_ay_m_s2"],
            0.0,
        );
    }
}

#[test]
fn straight_braking_balances_energy() {
    // dT/dt = Σ F_w · V_w − Σ k_i |u_i|³: in a straight stop the tyres' longitudinal forces
    // times the speed, less the aerodynamic drag's power (k = ½ ρ C_d A of each unit).
    let c = ems();
    let m = manoeuvre::find("straight-braking").unwrap();
    let mut r = m.prepare(&c, &m.values(&[]).unwrap()).unwrap();
    r.settings.output_interval = 0.002;
    let t = roadtrain::sim::simulate(&c, &r.inputs, &r.settings);
    assert!(matches!(t.stop, StopReason::Stopped { .. }), "{}", t.stop);
    let time = t.get("t_s");
    let v = t.get("unit0_vx_m_s");
    let fx: Vec<f64> = (0..t.len())
        .map(|k| {
            c.wheels
                .iter()
                .map(|w| t.get(&format!("wheel_{}_fx_n", w.name))[k])
                .sum()
        })
        .collect();
    let drag: Vec<f64> = (0..t.len())
        .map(|k| {
            c.units
                .iter()
                .enumerate()
                .filter_map(|(i, u)| u.aero.map(|a| (i, a.coefficient)))
                .map(|(i, a)| {
                    let u = t.get(&format!("unit{i}_vx_m_s"))[k];
                    a * u * u * u.abs()
                })
                .sum()
        })
        .collect();
    assert!(drag[0] > 0.0, "the preset has drag");
    let mut work = 0.0;
    for k in 1..t.len() {
        let p = |k: usize| fx[k] * v[k] - drag[k];
        work += 0.5 * (p(k) + p(k - 1)) * (time[k] - time[k - 1]);
    }
    let e = t.get("kinetic_energy_j");
    let de = e[e.len() - 1] - e[0];
    eprintln!("straight braking: ΔT {de:.1} J, ∫ΣF_x v dt {work:.1} J");
    assert!((work / de - 1.0).abs() < 2e-3, "{work} vs {de}");
}

#[test]
fn braking_in_a_turn_stops_on_the_curve_and_mirrors() {
    let c = ems();
    let a = run(&c, "brake-in-turn", &[]);
    assert!(matches!(a.stop, StopReason::Stopped { .. }), "{}", a.stop);
    assert!(peak(&a, "driver_lateral_error_m") < 0.3);
    let b = run(&c, "brake-in-turn", &[("direction", -1.0)]);
    assert_mirrored(&a, &b, &["unit2_y_m", "phi1_rad", "phi2_rad"], 1e-9);
}

#[test]
fn unknown_parameters_are_refused_with_the_valid_ones() {
    let m = manoeuvre::find("pulse-steer").unwrap();
    let e = m.values(&[("speed".into(), 80.0)]).unwrap_err().to_string();
    assert!(
        e.contains("no parameter `speed`") && e.contains("speed_kmh"),
        "{e}"
    );
    let e = m
        .values(&[("direction".into(), 0.5)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("direction = 0.5"), "{e}");
}

#[test]
fn the_walking_speed_turns_step_with_ros34pw2_and_measure_what_dp5_measures() {
    // Both low-speed turns step with ROS34PW2 at rtol 1e-5 (docs/model.md, "The default per
    // case"); on the EMS every measure they give must be DP5's to 0.1 mm (measured: 3.1e-5 m
    // against a converged run), for fewer evaluations.
    use roadtrain::measure::assessment::{Assessment, ManoeuvreRun};
    let c = ems();
    let runs = |method: Option<Method>| -> Vec<ManoeuvreRun> {
        ["pbs-low-speed-turn", "eu-turning-circle"]
            .iter()
            .map(|name| {
                let m = manoeuvre::find(name).unwrap();
                let mut run = m.prepare(&c, &m.values(&[]).unwrap()).unwrap();
                assert!(matches!(run.settings.method, Method::Rosenbrock { .. }));
                if let Some(method) = method {
                    run.settings.method = method;
                }
                let trajectory = simulate(&c, &run.inputs, &run.settings);
                assert_eq!(trajectory.stop, StopReason::EndTime, "{name}");
                ManoeuvreRun {
                    name: m.name,
                    direction: 1.0,
                    run,
                    trajectory,
                }
            })
            .collect()
    };
    let (ros, dp5) = (runs(None), runs(Some(Method::default())));
    for (r, d) in ros.iter().zip(&dp5) {
        assert!(
            r.trajectory.n_rhs < d.trajectory.n_rhs,
            "{}: {} vs {} evaluations",
            r.name,
            r.trajectory.n_rhs,
            d.trajectory.n_rhs
        );
    }
    let (a, b) = (Assessment::of_runs(&c, &ros), Assessment::of_runs(&c, &dp5));
    let mut compared = 0;
    let mut worst = 0.0f64;
    for (x, y) in a.measures.iter().zip(&b.measures) {
        assert_eq!(x.id, y.id);
        if let (Some(u), Some(v)) = (x.value(), y.value()) {
            if ["pbs-low-speed-turn", "eu-turning-circle"].contains(&x.manoeuvre) {
                worst = worst.max((u - v).abs());
                compared += 1;
            }
        }
    }
    eprintln!("walking-speed turns, ROS34PW2 against DP5: {compared} measures, worst {worst:.1e}");
    assert!(compared >= 10, "{compared} measures compared");
    assert!(worst < 1e-4, "worst difference {worst}");
}
