//! End-to-end physics of `simulate`: straight running, mirror symmetry, integrator accuracy at
//! the default settings, stop events, and low-speed off-tracking against the closed-form
//! sum-of-squares result (docs/validation.md, closed form C1).

use roadtrain::driver::{SpeedControl, SpeedController, SteerInput};
use roadtrain::sim::{simulate, Inputs, Method, Settings};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{from_toml, presets, Combination};

fn ems() -> Combination {
    presets::load(presets::DEFAULT).unwrap().unwrap()
}

fn hold(kmh: f64, steer: SteerInput) -> Inputs {
    Inputs::new(steer, SpeedControl::Hold { target: kmh / 3.6 }, kmh / 3.6)
}

fn lane_change() -> SteerInput {
    SteerInput::SingleSine {
        amplitude: 1.5f64.to_radians(),
        frequency: 0.4,
        start: 1.0,
    }
}

#[test]
fn zero_steer_stays_straight() {
    let t = simulate(
        &ems(),
        &hold(80.0, SteerInput::Constant { angle: 0.0 }),
        &Settings::new(20.0),
    );
    assert_eq!(t.stop, StopReason::EndTime);
    for i in 0..3 {
        let worst = t
            .get(&format!("unit{i}_y_m"))
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(worst < 1e-9, "unit {i} drifted {worst} m sideways");
    }
    // And it travels 20 s × 80 km/h, less the distance the speed controller has lost while
    // its integral built up against rolling resistance: x(T) = v·T − ∫(v − v0) dt.
    let lost = t.last("speed_error_integral_m");
    assert!(lost > 0.0);
    assert!((t.last("unit0_x_m") + lost - 20.0 * 80.0 / 3.6).abs() < 1e-6);
}

#[test]
fn mirrored_steer_gives_the_mirrored_trajectory_exactly() {
    let c = ems();
    let settings = Settings::new(10.0);
    let left = simulate(&c, &hold(80.0, lane_change()), &settings);
    let right = simulate(&c, &hold(80.0, lane_change().mirrored()), &settings);
    assert_eq!(left.len(), right.len());
    for col in &left.columns {
        let other = right.get(&col.name);
        // Lateral quantities change sign; longitudinal ones and loads do not. Wheel columns
        // swap sides (l ↔ r) as well.
        let odd = [
            "_y_m",
            "heading_rad",
            "yaw_rate",
            "_vy_",
            "_ay_",
            "phi",
            "steer_rad",
            "steer_axle_y",
            "steer_axle_ay",
            "_fy_",
            "slip_rad",
            "_ltr",
            "roll_rad",
        ]
        .iter()
        .any(|k| col.name.contains(k));
        let name = mirror_name(&col.name);
        let other = if name != col.name {
            right.get(&name)
        } else {
            other
        };
        for (k, (a, b)) in col.values.iter().zip(other).enumerate() {
            let b = if odd { -b } else { *b };
            assert!(
                a.to_bits() == b.to_bits() || (*a == 0.0 && b == 0.0),
                "{}[{k}]: {a} vs mirrored {b}",
                col.name
            );
        }
    }
    // The manoeuvre is not trivial: the semitrailer moved sideways.
    assert!(left.last("unit2_y_m").abs() > 1.0);
}

/// The mirror image of a wheel or hub column name (`_l`/`_r`, `_lo`/`_ro`, `_li`/`_ri`).
fn mirror_name(name: &str) -> String {
    let Some((prefix, rest)) = ["wheel_", "hub_"]
        .iter()
        .find_map(|p| name.strip_prefix(p).map(|r| (*p, r)))
    else {
        return name.to_string();
    };
    let parts: Vec<&str> = rest.split('_').collect();
    // {wheel|hub}_{unit}_a{k}_{side}_{quantity...}
    let mut out: Vec<String> = parts.iter().map(|p| p.to_string()).collect();
    for p in out.iter_mut() {
        if let Some(tail) = p
            .strip_prefix('l')
            .filter(|t| t.is_empty() || *t == "o" || *t == "i")
        {
            *p = format!("r{tail}");
        } else if let Some(tail) = p
            .strip_prefix('r')
            .filter(|t| t.is_empty() || *t == "o" || *t == "i")
        {
            *p = format!("l{tail}");
        }
    }
    format!("{prefix}{}", out.join("_"))
}

fn max_articulation_error(a: &Trajectory, b: &Trajectory) -> f64 {
    let mut worst = 0.0f64;
    for j in 1..=2 {
        let name = format!("phi{j}_rad");
        for (x, y) in a.get(&name).iter().zip(b.get(&name)) {
            worst = worst.max((x - y).abs());
        }
    }
    worst
}

#[test]
fn default_settings_are_accurate_on_the_lane_change() {
    let c = ems();
    let inputs = hold(80.0, lane_change());
    let default = simulate(&c, &inputs, &Settings::new(10.0));
    let mut tight = Settings::new(10.0);
    tight.method = Method::DormandPrince {
        rtol: 1e-11,
        atol: 1e-12,
        h_max: 0.01,
    };
    let reference = simulate(&c, &inputs, &tight);
    let err = max_articulation_error(&default, &reference);
    eprintln!("lane change, default DP5 vs converged: max |Δφ| = {err:.2e} rad");
    assert!(err < 1e-4, "articulation error {err:.2e} rad");
    // RK4 agrees as well, and halving its step shrinks the difference.
    let mut rk = Settings::new(10.0);
    rk.method = Method::Rk4 { h: 0.004 };
    let e2 = max_articulation_error(&simulate(&c, &inputs, &rk), &reference);
    rk.method = Method::Rk4 { h: 0.002 };
    let e1 = max_articulation_error(&simulate(&c, &inputs, &rk), &reference);
    eprintln!("lane change, RK4 4 ms / 2 ms: {e2:.2e} / {e1:.2e} rad");
    assert!(
        e1 < 1e-4 && e1 < e2 / 10.0,
        "RK4 errors {e2:.2e} → {e1:.2e}"
    );
}

#[test]
fn a_fixed_step_beyond_rk4s_stability_ends_the_run_as_unstable() {
    // The EMS backing into the bay at 2 m/s: RK4 at 0.05 s ran to the end, finite, through
    // 10 646 events (tyres saturated everywhere, hubs at ±20 rad/s) and gave reversing measures;
    // the hub mode's eigenvalue (λ ≈ −2.3 + 122i 1/s at the start) holds RK4 below 0.0235 s.
    let c = ems();
    let m = roadtrain::manoeuvre::find("reverse-90-bay").unwrap();
    let run = m.prepare(&c, &m.values(&[]).unwrap()).unwrap();
    let (inputs, mut settings) = (run.inputs, run.settings);
    settings.method = Method::Rk4 { h: 0.05 };
    let t = simulate(&c, &inputs, &settings);
    match &t.stop {
        StopReason::Diverged { reason } => {
            assert!(
                reason.contains("numerically unstable at t = 0") && reason.contains("RK4"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(t.len(), 1);
    // Inside the limit the run goes to the end and agrees with the adaptive default.
    settings.method = Method::Rk4 { h: 0.02 };
    let rk = simulate(&c, &inputs, &settings);
    assert_eq!(rk.stop, StopReason::EndTime);
    // A stop from 80 km/h: 0.02 s is stable at the start, not once the speed has halved (the
    // wheels' modes stiffen as it falls): the run ends there, numerically unstable; 0.01 s
    // stops the combination.
    let m = roadtrain::manoeuvre::find("straight-braking").unwrap();
    let run = m
        .prepare(&c, &m.values(&[("decel_g".into(), 0.3)]).unwrap())
        .unwrap();
    let (inputs, mut settings) = (run.inputs, run.settings);
    settings.method = Method::Rk4 { h: 0.02 };
    let t = simulate(&c, &inputs, &settings);
    match &t.stop {
        StopReason::Diverged { reason } => assert!(
            reason.contains("numerically unstable at t = ") && t.stop_time > 2.0,
            "{reason} at {}",
            t.stop_time
        ),
        other => panic!("{other:?}"),
    }
    settings.method = Method::Rk4 { h: 0.01 };
    let t = simulate(&c, &inputs, &settings);
    assert!(matches!(t.stop, StopReason::Stopped { .. }), "{:?}", t.stop);
}

#[test]
fn the_stiff_methods_agree_with_the_converged_run() {
    // ROS34PW2 at the default tolerances, and the switching method, on the lane change and on
    // the walking-speed circle where the wheel-spin modes are stiff.
    let c = ems();
    let tol = (1e-6, 1e-8, 0.05);
    let methods = [
        Method::Rosenbrock {
            rtol: tol.0,
            atol: tol.1,
            h_max: tol.2,
        },
        Method::Auto {
            rtol: tol.0,
            atol: tol.1,
            h_max: tol.2,
        },
    ];
    let tight = |d: f64| {
        let mut s = Settings::new(d);
        s.method = Method::DormandPrince {
            rtol: 1e-11,
            atol: 1e-12,
            h_max: 0.01,
        };
        s
    };
    for (what, inputs, d) in [
        ("lane change 80 km/h", hold(80.0, lane_change()), 10.0),
        (
            "circle 5 km/h",
            hold(5.0, SteerInput::Constant { angle: 0.3 }),
            20.0,
        ),
    ] {
        let reference = simulate(&c, &inputs, &tight(d));
        for m in methods {
            let mut s = Settings::new(d);
            s.method = m;
            let run = simulate(&c, &inputs, &s);
            assert_eq!(run.stop, StopReason::EndTime, "{what}, {m:?}");
            let err = max_articulation_error(&run, &reference);
            eprintln!("{what}, {m:?}: max |Δφ| = {err:.2e} rad, {} rhs", run.n_rhs);
            assert!(
                err < 1e-4,
                "{what}, {m:?}: articulation error {err:.2e} rad"
            );
        }
    }
}

#[test]
fn identical_runs_are_bit_identical() {
    let c = ems();
    let a = simulate(&c, &hold(80.0, lane_change()), &Settings::new(5.0));
    let b = simulate(&c, &hold(80.0, lane_change()), &Settings::new(5.0));
    assert_eq!(a, b);
}

#[test]
fn jackknife_and_stop_end_the_run_with_reason_and_time() {
    let c = ems();
    // A hard step steer at speed on a slippery road folds the combination.
    let mut s = Settings::new(30.0);
    s.road_friction = 0.18;
    s.jackknife_limit = 30f64.to_radians();
    let t = simulate(
        &c,
        &hold(
            70.0,
            SteerInput::Step {
                angle: 0.15,
                start: 0.5,
            },
        ),
        &s,
    );
    match t.stop {
        StopReason::Jackknife { hinge, limit } => {
            let phi = t.last(&format!("phi{hinge}_rad"));
            assert!((phi.abs() - limit).abs() < 1e-6, "stopped at φ = {phi}");
            assert!((t.last("t_s") - t.stop_time).abs() < 1e-12);
        }
        ref other => panic!("expected a jackknife, got {other}"),
    }
    // Free rolling through a tight turn scrubs the speed away.
    let free = Inputs {
        brakes: Vec::new(),
        driver: None,
        steer: SteerInput::Constant { angle: 0.3 },
        speed: SpeedController::new(SpeedControl::FreeRolling),
        initial_speed: 3.0,
        road: Default::default(),
        speed_integral: 0.0,
        reverse: None,
        initial_articulation: Vec::new(),
    };
    let t = simulate(&c, &free, &Settings::new(600.0));
    assert!(matches!(t.stop, StopReason::Stopped { .. }), "{}", t.stop);
    assert!((t.last("unit0_vx_m_s") - 0.1).abs() < 1e-6);
    assert!(t.stop_time < 600.0);
    // Energy only falls when rolling freely: tyre slip dissipates, nothing drives.
    let e = t.get("kinetic_energy_j");
    assert!(e.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-9)));
}

/// Station (relative to the CoG) of the driver-steered axle and the mean of the others.
fn world_point(t: &Trajectory, unit: usize, x: f64, k: usize) -> [f64; 2] {
    let cx = t.get(&format!("unit{unit}_x_m"))[k];
    let cy = t.get(&format!("unit{unit}_y_m"))[k];
    let h = t.get(&format!("unit{unit}_heading_rad"))[k];
    [cx + x * libm::cos(h), cy + x * libm::sin(h)]
}

/// Kåsa circle fit: radius and centre of the points.
fn circle_fit(points: &[[f64; 2]]) -> (f64, [f64; 2]) {
    use nalgebra::{Matrix3, Vector3};
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for p in points {
        let row = Vector3::new(p[0], p[1], 1.0);
        a += row * row.transpose();
        b += row * -(p[0] * p[0] + p[1] * p[1]);
    }
    let s = a.lu().solve(&b).unwrap();
    let centre = [-s[0] / 2.0, -s[1] / 2.0];
    (
        (centre[0].powi(2) + centre[1].powi(2) - s[2]).sqrt(),
        centre,
    )
}

/// Steady radius of a point fixed to `unit` at CoG-relative station `x`, over the last 40 s.
fn steady_radius(t: &Trajectory, unit: usize, x: f64) -> f64 {
    let n = t.len();
    let from = n - 4000;
    let pts: Vec<[f64; 2]> = (from..n).map(|k| world_point(t, unit, x, k)).collect();
    circle_fit(&pts).0
}

fn drive_circle(c: &Combination, steer_deg: f64) -> Trajectory {
    let mut s = Settings::new(150.0);
    s.output_interval = 0.01;
    let t = simulate(
        c,
        &hold(
            5.0,
            SteerInput::Constant {
                angle: steer_deg.to_radians(),
            },
        ),
        &s,
    );
    assert_eq!(t.stop, StopReason::EndTime);
    t
}

const SINGLE_AXLE_TRACTOR_SEMITRAILER: &str = r#"
name = "single-axle-units"
[[units]]
name = "tractor"
mass_kg = 7500.0
yaw_inertia_kg_m2 = 28000.0
cog_x_m = 2.87
cog_height_m = 1.0
body = { length_m = 5.9, width_m = 2.55 }
rear_coupling = { kind = "fifth_wheel", x_m = 4.75 }
[[units.axles]]
x_m = 1.45
half_track_m = 1.0
steering = "driver"
tyre = { model = "linear", cornering_stiffness_n_per_rad = 200000.0 }
[[units.axles]]
x_m = 5.25
half_track_m = 1.0
driven = true
tyre = { model = "linear", cornering_stiffness_n_per_rad = 400000.0 }
[[units]]
name = "semitrailer"
mass_kg = 32500.0
yaw_inertia_kg_m2 = 510000.0
cog_x_m = 6.812
cog_height_m = 1.9
body = { length_m = 13.6, width_m = 2.55 }
front_coupling = { kind = "kingpin", x_m = 1.6 }
[[units.axles]]
x_m = 9.3
half_track_m = 1.0
tyre = { model = "linear", cornering_stiffness_n_per_rad = 1300000.0 }
"#;

#[test]
fn low_speed_offtracking_matches_the_sum_of_squares_formula() {
    let c = from_toml(SINGLE_AXLE_TRACTOR_SEMITRAILER, "test.toml").unwrap();
    let tractor = &c.units[0];
    let (front, rear) = (tractor.axles[0].x, tractor.axles[1].x);
    let fifth = tractor.rear_coupling.unwrap().x;
    let trailer = &c.units[1];
    let kingpin = trailer.front_coupling.unwrap().x;
    let axle = trailer.axles[0].x;
    // R ≈ 25 m at the steer axle: δ = atan(L1 / ρ1).
    let l1 = front - rear;
    let delta = libm::atan(l1 / (25f64.powi(2) - l1 * l1).sqrt()).to_degrees();
    let t = drive_circle(&c, delta);
    let r1 = steady_radius(&t, 0, front);
    let rho_n = steady_radius(&t, 1, axle);
    // ρ_N² = R1² − L1² − L2² + c1², c1 = fifth wheel behind the drive axle (here ahead: < 0).
    let l2 = kingpin - axle;
    let c1 = rear - fifth;
    let predicted = (r1 * r1 - l1 * l1 - l2 * l2 + c1 * c1).sqrt();
    let err = (rho_n - predicted).abs();
    eprintln!("single-axle off-tracking at R1 = {r1:.3} m: measured {:.4} m, predicted {:.4} m, |Δ| = {err:.4} m", r1 - rho_n, r1 - predicted);
    assert!((r1 - 25.0).abs() < 0.5);
    assert!(err < 0.02, "off-tracking error {err} m");
}

/// The single-axle tractor with the semitrailer's axle replaced by a tridem (6.39 / 7.70 /
/// 9.01 m behind the kingpin, equal tyres).
fn tractor_with_tridem() -> Combination {
    let tridem = (0..3)
        .map(|k| {
            format!(
                "[[units.axles]]\nx_m = {}\nhalf_track_m = 1.0\ngroup = \"tridem\"\ntyre = {{ model = \"linear\", cornering_stiffness_n_per_rad = 225000.0 }}\n",
                7.99 + 1.31 * k as f64
            )
        })
        .collect::<String>();
    let single = "[[units.axles]]\nx_m = 9.3\nhalf_track_m = 1.0\ntyre = { model = \"linear\", cornering_stiffness_n_per_rad = 1300000.0 }\n";
    let src = SINGLE_AXLE_TRACTOR_SEMITRAILER.replace(single, &tridem);
    from_toml(&src, "tridem.toml").unwrap()
}

#[test]
fn tridem_offtracking_lies_between_group_centre_and_effective_wheelbase() {
    let c = tractor_with_tridem();
    let u = &c.units;
    let (front, rear) = (u[0].axles[0].x, u[0].axles[1].x);
    let l1 = front - rear;
    let delta = libm::atan(l1 / (25f64.powi(2) - l1 * l1).sqrt()).to_degrees();
    let t = drive_circle(&c, delta);
    let r1 = steady_radius(&t, 0, front);
    let kingpin = u[1].front_coupling.unwrap().x;
    let xs: Vec<f64> = u[1].axles.iter().map(|a| kingpin - a.x).collect();
    let centre = xs.iter().sum::<f64>() / 3.0;
    let effective = xs.iter().map(|x| x * x).sum::<f64>() / xs.iter().sum::<f64>();
    let measured = steady_radius(&t, 1, kingpin - centre);
    let c1 = rear - u[0].rear_coupling.unwrap().x;
    let base = r1 * r1 - l1 * l1 + c1 * c1;
    let by_centre = (base - centre * centre).sqrt();
    // The group centre lies (L_eq − L_c) ahead of the effective axle, along the unit's axis,
    // which is perpendicular to the radius there.
    let by_effective = (base - effective * effective + (effective - centre).powi(2)).sqrt();
    eprintln!(
        "tridem off-tracking at R1 = {r1:.3} m: measured {:.4} m, group-centre {:.4} m, effective-wheelbase {:.4} m",
        r1 - measured,
        r1 - by_centre,
        r1 - by_effective
    );
    assert!(
        by_effective <= measured && measured <= by_centre,
        "radius {measured} not within [{by_effective}, {by_centre}]"
    );
}
