//! The force model as physics: statics, quasi-static roll, braking, locking, traction limits,
//! the algebraic loop of the loads, twin tyres, and the step size at walking speed.

use roadtrain::drive::{BrakeApplication, BrakeLevel, BrakeUnits};
use roadtrain::driver::{SpeedControl, SpeedController, SteerInput};
use roadtrain::loads::GRAVITY;
use roadtrain::sim::{simulate, Inputs, LoadSolve, Settings};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{from_toml, from_toml_with, presets, Combination};

fn ems() -> Combination {
    presets::load(presets::DEFAULT).unwrap().unwrap()
}

fn hold(kmh: f64, steer: SteerInput) -> Inputs {
    Inputs::new(steer, SpeedControl::Hold { target: kmh / 3.6 }, kmh / 3.6)
}

/// A two-axle rigid truck: 18 t, CoG 3.0 m behind the front axle (wheelbase 5.0 m), roll
/// data given per axle. Brush tyres whose stiffness is proportional to load (exponent 1), so
/// an axle's cornering force does not depend on how its load is shared between the sides, and
/// the inner tyres are no nearer their friction limit than the outer ones until they lift.
fn rigid_truck(cog_height: f64) -> Combination {
    let src = format!(
        r#"
name = "rigid"
[[units]]
name = "truck"
mass_kg = 18000.0
yaw_inertia_kg_m2 = 90000.0
cog_x_m = 4.0
cog_height_m = {cog_height}
body = {{ length_m = 8.0, width_m = 2.55 }}
[[units.axles]]
x_m = 1.0
half_track_m = 1.025
steering = "driver"
ackermann = false
roll_stiffness_n_m_per_rad = 6.0e5
roll_centre_height_m = 0.5
tyre = {{ model = "brush", cornering_stiffness_n_per_rad = 250000.0, load_exponent = 1.0, friction_coefficient = 1.5 }}
[[units.axles]]
x_m = 6.0
half_track_m = 1.025
driven = true
roll_stiffness_n_m_per_rad = 1.4e6
roll_centre_height_m = 0.8
tyre = {{ model = "brush", cornering_stiffness_n_per_rad = 300000.0, load_exponent = 1.0, friction_coefficient = 1.5 }}
"#
    );
    from_toml(&src, "rigid.toml").unwrap()
}

/// The EMS with every tyre replaced by a brush tyre of friction `mu` (both directions).
fn ems_brush(mu: f64) -> Combination {
    let p = presets::find(presets::DEFAULT).unwrap();
    let src = p.toml.replace(
        r#"tyre = { model = "magic_formula", file = "335_65R22_5_G275MSA_95psi.tir" }"#,
        &format!(r#"tyre = {{ model = "brush", cornering_stiffness_n_per_rad = 200000.0, friction_coefficient = {mu} }}"#),
    );
    from_toml(&src, "ems-brush.toml").unwrap()
}

#[test]
fn static_loads_balance_and_match_a_hand_calculation() {
    let c = ems();
    let total: f64 = c.wheels.iter().map(|w| w.static_load).sum();
    assert!((total / (c.total_mass() * GRAVITY) - 1.0).abs() < 1e-12);
    // Hand calculation from the preset's geometry: the semitrailer's 32 t sits 5.29375 m behind
    // the kingpin, its tridem centre 7.70 m behind it: kingpin load W·(7.70 − 5.29375)/7.70.
    let kingpin = 32000.0 * GRAVITY * (7.70 - 5.29375) / 7.70;
    let semi: f64 = c.units[2].axles.iter().map(|a| a.static_load).sum();
    assert!((semi + kingpin - 32000.0 * GRAVITY).abs() < 1e-6);
    // The dolly carries it on its fifth wheel 0.655 m behind axle 1, midway between its
    // axles (1.31 m apart): each axle takes half of dolly weight + kingpin load.
    let dolly = &c.units[1].axles;
    for a in dolly {
        assert!((a.static_load - 0.5 * (3000.0 * GRAVITY + kingpin)).abs() < 1e-6);
    }
    // The drawbar eye carries nothing: the truck holds its own weight alone, steer axle
    // W·(x_group − x_cog)/(x_group − x_steer) with the 11 : 6.5 group centre.
    let x_group = (11.0 * 6.05 + 6.5 * 7.40) / 17.5;
    let steer = 25000.0 * GRAVITY * (x_group - 5.021) / (x_group - 1.45);
    assert!((c.units[0].axles[0].static_load - steer).abs() < 1e-6);
    // Every unit's moment balance about its centre of gravity closes.
    for (i, u) in c.units.iter().enumerate() {
        let mut m: f64 = u.axles.iter().map(|a| a.static_load * a.x).sum();
        let mut f: f64 = u.axles.iter().map(|a| a.static_load).sum();
        if i == 2 {
            m += kingpin * u.front_coupling.unwrap().x;
            f += kingpin;
        }
        if i == 1 {
            m -= kingpin * u.rear_coupling.unwrap().x;
            f -= kingpin;
        }
        assert!(m.abs() < 1e-9 * f, "unit {i}: moment {m} N·m");
        assert!(
            (f - u.mass * GRAVITY).abs() < 1e-9 * f,
            "unit {i}: force {f} N"
        );
    }
}

/// Steady state of a run: the last sample.
fn last(t: &Trajectory, name: &str) -> f64 {
    t.last(name)
}

/// Lateral force of a wheel in its unit's frame from the recorded wheel-frame forces.
fn unit_lateral(t: &Trajectory, wheel: &str) -> f64 {
    let d = last(t, &format!("wheel_{wheel}_steer_rad"));
    last(t, &format!("wheel_{wheel}_fx_n")) * libm::sin(d)
        + last(t, &format!("wheel_{wheel}_fy_n")) * libm::cos(d)
}

#[test]
fn lateral_transfer_follows_the_roll_formula() {
    let c = rigid_truck(1.6);
    // About 2 m/s² on a steady circle.
    let t = simulate(
        &c,
        &hold(50.0, SteerInput::Constant { angle: 0.045 }),
        &Settings::new(40.0),
    );
    assert_eq!(t.stop, StopReason::EndTime);
    let ay = last(&t, "unit0_ay_m_s2");
    assert!((ay - 2.0).abs() < 0.3, "a_y = {ay}");
    // φ = m a_y d / (ΣK − m g d), d = h − h_roll axis (static-load-weighted roll centres);
    // Δ_k = (K_k φ + F_y,k z_k)/t_k moves load to the outer (right) wheels.
    let u = &c.units[0];
    let (n1, n2) = (u.axles[0].static_load, u.axles[1].static_load);
    let h_ra = (n1 * 0.5 + n2 * 0.8) / (n1 + n2);
    let d = 1.6 - h_ra;
    let m = 18000.0;
    let phi = m * ay * d / (6.0e5 + 1.4e6 - m * GRAVITY * d);
    assert!((last(&t, "roll_group0_roll_rad") - phi).abs() < 1e-9 * phi.abs().max(1.0));
    for (k, (stiffness, z)) in [(6.0e5, 0.5), (1.4e6, 0.8)].into_iter().enumerate() {
        let a = format!("truck_a{}", k + 1);
        let fy = unit_lateral(&t, &format!("{a}_l")) + unit_lateral(&t, &format!("{a}_r"));
        let expected = (stiffness * phi + fy * z) / 2.05;
        let n = last(&t, &format!("axle_{a}_fz_n"));
        let delta = last(&t, &format!("axle_{a}_ltr")) * n / 2.0;
        assert!(
            (delta - expected).abs() < 1e-6 * expected,
            "{a}: Δ {delta} vs formula {expected}"
        );
        // And the tyres carry it: right minus left is the axle's 2Δ, at the same instant.
        let right = last(&t, &format!("wheel_{a}_r_fz_n"));
        let left = last(&t, &format!("wheel_{a}_l_fz_n"));
        assert!(
            (right - left - 2.0 * delta).abs() < 1e-9 * delta,
            "{a}: right − left {} vs 2Δ {}",
            right - left,
            2.0 * delta
        );
    }
    // Overturning balance of the whole vehicle about the ground: Σ Δ_k t_k = Σ m a_y h + m g d φ
    // holds when the lateral forces sum to m a_y (steady state).
    let lhs: f64 = (1..=2)
        .map(|k| {
            last(&t, &format!("axle_truck_a{k}_ltr")) * last(&t, &format!("axle_truck_a{k}_fz_n"))
                / 2.0
                * 2.05
        })
        .sum();
    let fy_total: f64 = ["truck_a1_l", "truck_a1_r", "truck_a2_l", "truck_a2_r"]
        .iter()
        .map(|w| unit_lateral(&t, w))
        .sum();
    assert!(
        (fy_total / (m * ay) - 1.0).abs() < 1e-3,
        "ΣF_y {fy_total} vs m a_y {}",
        m * ay
    );
    let rhs = fy_total * h_ra + m * ay * d + m * GRAVITY * d * phi;
    assert!((lhs / rhs - 1.0).abs() < 2e-3, "overturning {lhs} vs {rhs}");
}

#[test]
fn a_high_cog_lifts_a_wheel_at_the_predicted_lateral_acceleration() {
    let h = 2.6;
    let c = rigid_truck(h);
    // A slow speed ramp on a constant steer: quasi-steady a_y growing at ~0.03 m/s³.
    let inputs = Inputs {
        brakes: Vec::new(),
        driver: None,
        steer: SteerInput::Constant { angle: 0.1 },
        speed: SpeedController::new(SpeedControl::Ramp {
            from: 8.0,
            rate: 0.04,
        }),
        initial_speed: 8.0,
        road: Default::default(),
        speed_integral: 0.0,
        reverse: None,
        initial_articulation: Vec::new(),
    };
    let mut s = Settings::new(150.0);
    s.stop_on_wheel_lift = true;
    let t = simulate(&c, &inputs, &s);
    let StopReason::WheelLift { detail } = &t.stop else {
        panic!("expected a wheel lift, got {}", t.stop)
    };
    // Prediction: in a steady turn each axle's lateral force is N_k a_y/g, so axle k's inner
    // wheels lift when (K_k φ + N_k (a_y/g) z_k)/t_k = N_k/2 with φ = m a_y d/(ΣK − m g d).
    let u = &c.units[0];
    let m = 18000.0;
    let n: Vec<f64> = u.axles.iter().map(|a| a.static_load).collect();
    let h_ra = (n[0] * 0.5 + n[1] * 0.8) / (n[0] + n[1]);
    let d = h - h_ra;
    let per_ay = m * d / (6.0e5 + 1.4e6 - m * GRAVITY * d);
    let lift = |k: usize, stiffness: f64, z: f64| {
        (n[k] * 2.05 / 2.0) / (stiffness * per_ay + n[k] * z / GRAVITY)
    };
    let (a1, a2) = (lift(0, 6.0e5, 0.5), lift(1, 1.4e6, 0.8));
    let (predicted, axle) = if a1 < a2 {
        (a1, "truck_a1")
    } else {
        (a2, "truck_a2")
    };
    assert!(detail.contains(axle) && detail.contains("left"), "{detail}");
    let ay = last(&t, "unit0_ay_m_s2");
    eprintln!("wheel lift of {axle} at a_y = {ay:.4} m/s², predicted {predicted:.4} m/s²");
    assert!(
        (ay / predicted - 1.0).abs() < 0.02,
        "lift at {ay} vs predicted {predicted}"
    );
}

#[test]
fn braking_decelerates_within_friction_and_the_distance_integrates() {
    let mu = 0.8;
    let c = ems_brush(mu);
    let v0 = 80.0 / 3.6;
    let inputs = Inputs {
        brakes: vec![BrakeApplication {
            units: BrakeUnits::All,
            axle: None,
            side: None,
            level: BrakeLevel::Lock,
            start: 1.0,
            ramp: 0.2,
        }],
        ..hold(80.0, SteerInput::Constant { angle: 0.0 })
    };
    let mut s = Settings::new(20.0);
    s.output_interval = 0.002;
    let t = simulate(&c, &inputs, &s);
    assert!(matches!(t.stop, StopReason::Stopped { .. }), "{}", t.stop);
    let time = t.get("t_s");
    let ax = t.get("unit0_ax_m_s2");
    // The combination's deceleration, Σ m_i a_x,i / Σ m_i (straight: the unit frames agree);
    // one unit alone can decelerate harder, pushed or pulled by its neighbours.
    let masses: Vec<f64> = c.units.iter().map(|u| u.mass).collect();
    let mean: Vec<f64> = (0..time.len())
        .map(|k| {
            (0..3)
                .map(|i| masses[i] * t.get(&format!("unit{i}_ax_m_s2"))[k])
                .sum::<f64>()
                / c.total_mass()
        })
        .collect();
    let worst = mean.iter().fold(0.0f64, |m, a| m.max(-a));
    // The tyres give at most μg; the aerodynamic drag Σ k v² adds at most its value at the
    // start of braking (1e-12: the rounding of the mass-weighted sum).
    let drag = c.drag_coefficient();
    let limit = mu * GRAVITY + drag * v0 * v0 / c.total_mass();
    assert!(
        worst <= limit * (1.0 + 1e-12),
        "deceleration {worst} exceeds μg + drag/m = {limit}"
    );
    // Every wheel locks and slides at μF_z, and ΣF_z = mg: the deceleration reaches μg.
    assert!(worst > 0.999 * mu * GRAVITY, "deceleration {worst}");
    // Stopping distance: ∫∫ a dt dt (trapezoidal, 2 ms samples) against the recorded path.
    let (mut v, mut x) = (v0, 0.0);
    for k in 1..time.len() {
        let dt = time[k] - time[k - 1];
        let v_next = v + 0.5 * (ax[k] + ax[k - 1]) * dt;
        x += 0.5 * (v + v_next) * dt;
        v = v_next;
    }
    let recorded = t.last("unit0_x_m");
    eprintln!("stopping: recorded {recorded:.3} m, integral of the deceleration {x:.3} m");
    assert!(
        (x - recorded).abs() < 0.01,
        "integrated {x} vs recorded {recorded}"
    );
}

fn lock(units: BrakeUnits, axle: Option<usize>, start: f64) -> BrakeApplication {
    BrakeApplication {
        units,
        axle,
        side: None,
        level: BrakeLevel::Lock,
        start,
        ramp: 0.0,
    }
}

#[test]
fn locked_semitrailer_wheels_swing_the_trailer_out() {
    let c = ems();
    let inputs = Inputs {
        brakes: vec![lock(BrakeUnits::Unit(2), None, 2.0)],
        ..hold(
            80.0,
            SteerInput::Constant {
                angle: 2f64.to_radians(),
            },
        )
    };
    let mut s = Settings::new(12.0);
    s.jackknife_limit = 20f64.to_radians();
    let t = simulate(&c, &inputs, &s);
    assert!(
        matches!(t.stop, StopReason::TrailerSwing { hinge: 2, .. }),
        "{}",
        t.stop
    );
    // In the left turn the towed semitrailer ends up turned further left than the dolly: its
    // rear has swung out to the right.
    assert!(t.last("phi2_rad") < 0.0);
}

#[test]
fn locked_truck_rear_axles_jackknife_the_truck() {
    let c = ems();
    let inputs = Inputs {
        brakes: vec![
            lock(BrakeUnits::Unit(0), Some(1), 2.0),
            lock(BrakeUnits::Unit(0), Some(2), 2.0),
        ],
        ..hold(
            80.0,
            SteerInput::Constant {
                angle: 1f64.to_radians(),
            },
        )
    };
    let mut s = Settings::new(12.0);
    s.jackknife_limit = 45f64.to_radians();
    let t = simulate(&c, &inputs, &s);
    assert!(
        matches!(t.stop, StopReason::Jackknife { hinge: 1, .. }),
        "{}",
        t.stop
    );
    // The truck's heading has turned further than the dolly's.
    assert!(t.last("unit0_heading_rad").abs() > t.last("unit1_heading_rad").abs());
}

#[test]
fn traction_on_a_low_friction_drive_axle_is_capped_by_friction() {
    // The tractor's drive axle on ice (its tyres realise μ 0.12), the rest dry.
    let p = presets::find("tractor-semitrailer").unwrap();
    let mut lines: Vec<String> = p.toml.lines().map(str::to_string).collect();
    let driven = lines
        .iter()
        .position(|l| l.starts_with("driven = true"))
        .unwrap();
    let tyre = (driven..lines.len())
        .find(|&k| lines[k].starts_with("tyre = "))
        .unwrap();
    lines[tyre] = lines[tyre].replace(".tir\" }", ".tir\", friction_coefficient = 0.12 }");
    let c = from_toml(&lines.join("\n"), "icy.toml").unwrap();
    // Ask for far more than it can give: the controller saturates at 2 m/s².
    let inputs = Inputs {
        brakes: Vec::new(),
        driver: None,
        steer: SteerInput::Constant { angle: 0.0 },
        speed: SpeedController::new(SpeedControl::Hold { target: 30.0 }),
        initial_speed: 5.0,
        road: Default::default(),
        speed_integral: 0.0,
        reverse: None,
        initial_articulation: Vec::new(),
    };
    let t = simulate(&c, &inputs, &Settings::new(8.0));
    assert_eq!(t.stop, StopReason::EndTime);
    // Peak drive force the tyres can give: μ_x,peak(F_z) F_z per drive tyre, at the recorded
    // (transferred) loads; the combination's acceleration can be no more than Σ/m.
    let m = c.total_mass();
    let drive: Vec<(String, &roadtrain::tyre::Tyre)> = c
        .wheels
        .iter()
        .filter(|w| c.axle_of(w).driven)
        .map(|w| (w.name.clone(), &c.axle_of(w).tyre))
        .collect();
    let ax = t.get("unit0_ax_m_s2");
    let n = ax.len();
    for k in n / 2..n {
        let cap: f64 = drive
            .iter()
            .map(|(w, tyre)| {
                let fz = t.get(&format!("wheel_{w}_fz_n"))[k];
                roadtrain::tyre::TyreModel::peak_friction(*tyre, fz).0 * fz
            })
            .sum();
        assert!(
            ax[k] * m <= cap,
            "t = {}: m·a = {} exceeds the friction cap {cap}",
            t.get("t_s")[k],
            ax[k] * m
        );
    }
    // The drive wheels spin (large slip), and the vehicle still accelerates.
    let slip = t.last(&format!("wheel_{}_slip_ratio", drive[0].0));
    assert!(slip > 0.3, "drive slip {slip}");
    assert!(t.last("unit0_vx_m_s") > 5.5);
}

/// The 80 km/h single-sine lane change (0.03 rad at 0.4 Hz from t = 1 s) of the load tests.
fn lane_change_80() -> Inputs {
    hold(
        80.0,
        SteerInput::SingleSine {
            amplitude: 0.03,
            frequency: 0.4,
            start: 1.0,
        },
    )
}

/// The EMS preset with the vehicle file's `loads` table set to `table`.
fn ems_with_loads(table: &str) -> Combination {
    let text = presets::find(presets::DEFAULT).unwrap().toml;
    from_toml_with(
        &text.replacen(
            "\n[powertrain]",
            &format!("\nloads = {table}\n\n[powertrain]"),
            1,
        ),
        "ems.toml",
        &|f| {
            presets::tyre_file(f)
                .map(str::to_string)
                .ok_or_else(|| f.to_string())
        },
    )
    .unwrap()
}

#[test]
fn lagged_loads_stay_within_a_tenth_of_a_percent_of_the_iterated_solution() {
    let c = ems();
    let inputs = lane_change_80();
    let lagged = simulate(&c, &inputs, &Settings::new(10.0));
    let mut s = Settings::new(10.0);
    s.loads = Some(LoadSolve::Iterated { tolerance: 1e-4 });
    let iterated = simulate(&c, &inputs, &s);
    let peak = |t: &Trajectory, col: &str| t.get(col).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for col in [
        "phi1_rad",
        "phi2_rad",
        "unit2_ay_m_s2",
        "unit2_y_m",
        "roll_group0_ltr",
        "roll_group1_ltr",
        "axle_semitrailer_a3_fz_n",
    ] {
        let (a, b) = (peak(&lagged, col), peak(&iterated, col));
        eprintln!(
            "{col}: lagged {a:.6e} iterated {b:.6e} ({:+.2e})",
            a / b - 1.0
        );
        assert!((a / b - 1.0).abs() < 1e-3, "{col}: {a} vs {b}");
    }
    // The transfer matters: static loads are a percent off.
    s.loads = Some(LoadSolve::Static);
    let fixed = simulate(&c, &inputs, &s);
    assert!((peak(&fixed, "phi2_rad") / peak(&iterated, "phi2_rad") - 1.0).abs() > 3e-3);
    // The vehicle file can ask for either model itself (`loads`): the same runs, bit for bit;
    // a run setting still overrides it.
    let with = ems_with_loads;
    let by_file = simulate(
        &with(r#"{ model = "iterated", tolerance_n = 1e-4 }"#),
        &inputs,
        &Settings::new(10.0),
    );
    assert_eq!(by_file, iterated);
    let static_file = with(r#"{ model = "static" }"#);
    assert_eq!(simulate(&static_file, &inputs, &Settings::new(10.0)), fixed);
    let mut lag = Settings::new(10.0);
    lag.loads = Some(LoadSolve::default());
    assert_eq!(simulate(&static_file, &inputs, &lag), lagged);
}

#[test]
fn twin_tyres_scrub_against_each_other_in_a_turn() {
    // Each twin has its own contact point and both turn with their hub. On the left (inner)
    // side of a left turn the outer twin (lo, further from the centre line) is nearer the
    // turn centre and travels slower, V_x = u − ω y: with one Ω it slips more (driving) than
    // the inner twin (li), κ_lo − κ_li ≈ ω·spacing/u, and the pair scrubs.
    let c = ems();
    let t = simulate(
        &c,
        &hold(10.0, SteerInput::Constant { angle: 0.2 }),
        &Settings::new(30.0),
    );
    let w = "truck_a2_l";
    let dk = t.last(&format!("wheel_{w}o_slip_ratio")) - t.last(&format!("wheel_{w}i_slip_ratio"));
    let predicted = t.last("unit0_yaw_rate_rad_s") * 0.34 / t.last("unit0_vx_m_s");
    assert!(
        (dk / predicted - 1.0).abs() < 0.05,
        "Δκ {dk} vs ω·s/u {predicted}"
    );
    assert!(t.last(&format!("wheel_{w}o_fx_n")) > t.last(&format!("wheel_{w}i_fx_n")));
    // Statics: the twins share their side's load equally.
    let load = |name: &str| {
        c.wheels
            .iter()
            .find(|x| x.name == name)
            .unwrap()
            .static_load
    };
    assert_eq!(load("truck_a2_lo"), load("truck_a2_li"));
    assert_eq!(4.0 * load("truck_a2_lo"), c.units[0].axles[1].static_load);
}

#[test]
fn relaxation_keeps_walking_speed_steps_large() {
    // 5 km/h on a tight circle: with relaxation lengths the tyre and wheel-spin modes have
    // speed-independent frequencies, so the step is set by them, not by the speed.
    let c = ems();
    let t = simulate(
        &c,
        &hold(5.0, SteerInput::Constant { angle: 0.3 }),
        &Settings::new(60.0),
    );
    assert_eq!(t.stop, StopReason::EndTime);
    let mean = 60.0 / t.n_steps as f64;
    eprintln!(
        "5 km/h circle: {} steps, mean step {:.1} ms",
        t.n_steps,
        mean * 1e3
    );
    assert!(mean > 5e-3, "mean step {mean} s");
}

#[test]
fn braking_moves_load_forward_by_m_a_h_over_l() {
    let h = 1.6;
    let c = rigid_truck(h);
    let inputs = Inputs {
        brakes: vec![BrakeApplication {
            units: BrakeUnits::All,
            axle: None,
            side: None,
            level: BrakeLevel::Deceleration(0.3 * GRAVITY),
            start: 0.5,
            ramp: 0.0,
        }],
        ..hold(60.0, SteerInput::Constant { angle: 0.0 })
    };
    let t = simulate(&c, &inputs, &Settings::new(3.0));
    // Quasi-static pitch of one unit: ΔN_front = −m a_x h / L (L = 5 m), whatever the tyres.
    let k = t.len() - 1;
    let ax = t.get("unit0_ax_m_s2")[k];
    assert!((ax / (-0.3 * GRAVITY) - 1.0).abs() < 0.05, "a_x {ax}");
    let front = t.get("axle_truck_a1_fz_n")[k] - c.units[0].axles[0].static_load;
    let rear = t.get("axle_truck_a2_fz_n")[k] - c.units[0].axles[1].static_load;
    let expected = -18000.0 * ax * h / 5.0;
    assert!(
        (front / expected - 1.0).abs() < 1e-6,
        "ΔN_front {front} vs {expected}"
    );
    assert!((front + rear).abs() < 1e-6 * expected);
}

#[test]
fn open_differentials_split_torque_locked_ones_split_speed() {
    let p = presets::find("tractor-semitrailer").unwrap();
    let locked_src = p.toml.replacen(
        "driven = true",
        "driven = true\ndifferential = \"locked\"",
        1,
    );
    let open = from_toml(p.toml, "vehicle.toml").unwrap();
    let locked = from_toml(&locked_src, "vehicle.toml").unwrap();
    let run = |c: &Combination| {
        simulate(
            c,
            &hold(15.0, SteerInput::Constant { angle: 0.15 }),
            &Settings::new(40.0),
        )
    };
    let (to, tl) = (run(&open), run(&locked));
    let fx = |t: &Trajectory, side: &str| {
        t.last(&format!("wheel_tractor_a2_{side}o_fx_n"))
            + t.last(&format!("wheel_tractor_a2_{side}i_fx_n"))
    };
    // Open: equal torque, so in steady state the drive force plus the rolling resistance
    // f_r F_z (f_r = 0.006, the default) is equal left and right.
    let fz = |t: &Trajectory, side: &str| {
        t.last(&format!("wheel_tractor_a2_{side}o_fz_n"))
            + t.last(&format!("wheel_tractor_a2_{side}i_fz_n"))
    };
    let l = fx(&to, "l") + 0.006 * fz(&to, "l");
    let r = fx(&to, "r") + 0.006 * fz(&to, "r");
    assert!(
        (l - r).abs() < 1e-3 * (l + r).abs(),
        "open: left {l} right {r}"
    );
    assert!(to.column("hub_tractor_a2_l_omega_rad_s").is_some());
    // Locked: one spin speed; the inner (left) wheels travel slower, slip more and push more.
    assert!(tl.column("hub_tractor_a2_omega_rad_s").is_some());
    let (l, r) = (fx(&tl, "l"), fx(&tl, "r"));
    assert!(l > r + 500.0, "locked: left {l} right {r}");
    let dk = tl.last("wheel_tractor_a2_lo_slip_ratio") - tl.last("wheel_tractor_a2_ro_slip_ratio");
    // κ_l − κ_r ≈ ω·(y_l − y_r)/u for the outer twins, 2 × 1.085 m apart.
    let predicted = tl.last("unit0_yaw_rate_rad_s") * 2.17 / tl.last("unit0_vx_m_s");
    assert!(
        (dk / predicted - 1.0).abs() < 0.05,
        "Δκ {dk} vs {predicted}"
    );
}

#[test]
fn brake_torque_limits_and_lock_events() {
    // Locking every wheel from 60 km/h: each one is reported locked, once.
    let c = ems();
    let inputs = Inputs {
        brakes: vec![lock(BrakeUnits::All, None, 1.0)],
        ..hold(60.0, SteerInput::Constant { angle: 0.0 })
    };
    let t = simulate(&c, &inputs, &Settings::new(10.0));
    let locks = t
        .events
        .iter()
        .filter(|e| e.what.starts_with("wheel lock"))
        .count();
    assert_eq!(locks, c.wheels.len(), "{:?}", t.events);
    // With the semitrailer's brakes limited to 2 kN·m per hub, a lock demand cannot lock
    // them (μF_z r_e ≈ 0.6 × 36 kN × 0.49 m ≈ 10 kN·m): the torque stays at the limit.
    let p = presets::find(presets::DEFAULT).unwrap();
    let src = p.toml.replace(
        "group = \"tridem\"",
        "group = \"tridem\"\nmax_brake_torque_n_m = 2000.0",
    );
    let limited = from_toml(&src, "limited.toml").unwrap();
    let inputs = Inputs {
        brakes: vec![lock(BrakeUnits::Unit(2), None, 1.0)],
        ..hold(60.0, SteerInput::Constant { angle: 0.0 })
    };
    let t = simulate(&limited, &inputs, &Settings::new(4.0));
    assert!(
        !t.events.iter().any(|e| e.what.starts_with("wheel lock")),
        "{:?}",
        t.events
    );
    assert_eq!(t.last("hub_semitrailer_a1_l_brake_n_m"), 2000.0);
    assert!(t.last("wheel_semitrailer_a1_l_slip_ratio") > -0.1);
}

/// The load correction on the tyres' load lines (`LoadCorrection::Linearised`: one tyre
/// evaluation per right-hand side) against the correction pass that evaluates the tyres again
/// and against loads iterated to 0.1 mN, on the 80 km/h lane change: the articulation stays as
/// close to the iterated loads as the evaluated pass keeps it (measured: closer), and the
/// vehicle file's `correction` gives the same run. Quasi-static wheels solve their slip at
/// the corrected loads, so the setting leaves them alone.
#[test]
fn a_linearised_load_correction_keeps_the_iterated_loads_as_closely_as_an_evaluated_one() {
    use roadtrain::loads::LoadCorrection;
    let c = ems();
    let inputs = lane_change_80();
    let with = |correction: LoadCorrection| {
        let mut s = Settings::new(10.0);
        s.loads = Some(LoadSolve::Lagged {
            time_constant: 0.02,
            corrections: 1,
            correction,
        });
        s
    };
    let evaluated = simulate(&c, &inputs, &with(LoadCorrection::Evaluated));
    let linearised = simulate(&c, &inputs, &with(LoadCorrection::Linearised));
    let mut s = Settings::new(10.0);
    s.loads = Some(LoadSolve::Iterated { tolerance: 1e-4 });
    let iterated = simulate(&c, &inputs, &s);
    // Sampled at the same output times: the largest difference over the run.
    let apart = |a: &Trajectory, b: &Trajectory, col: &str| {
        assert_eq!(a.get("t_s"), b.get("t_s"));
        a.get(col)
            .iter()
            .zip(b.get(col))
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    let mut figures = Vec::new();
    for col in ["phi1_rad", "phi2_rad", "unit2_y_m", "roll_group1_ltr"] {
        let (lin, ev) = (
            apart(&linearised, &iterated, col),
            apart(&evaluated, &iterated, col),
        );
        figures.push((lin, ev));
        let between = apart(&linearised, &evaluated, col);
        eprintln!(
            "{col}: linearised {lin:.3e}, evaluated {ev:.3e} from iterated; {between:.3e} apart"
        );
        assert!(
            lin <= ev,
            "{col}: linearised {lin:e} against evaluated {ev:e}"
        );
        assert!(
            between > 0.0,
            "{col}: the linearised correction changed nothing"
        );
    }
    assert!(linearised.n_rhs < evaluated.n_rhs + evaluated.n_rhs / 20);
    // docs/model.md quotes the articulation figures.
    let claim = format!(
        "φ1, φ2 within {:.1e}, {:.1e} rad (the evaluated pass: {:.1e}, {:.1e} rad;",
        figures[0].0, figures[1].0, figures[0].1, figures[1].1
    );
    let fold = |t: &str| t.split_whitespace().collect::<Vec<_>>().join(" ");
    let model_md = std::fs::read_to_string("../../docs/model.md").unwrap();
    assert!(
        fold(&model_md).contains(&fold(&claim)),
        "docs/model.md: «{claim}»"
    );
    let by_file = ems_with_loads(r#"{ model = "lagged", correction = "linearised" }"#);
    assert_eq!(
        simulate(&by_file, &inputs, &Settings::new(10.0)),
        linearised
    );
    let quasi_static = |correction| {
        let mut s = with(correction);
        s.wheels = Some(roadtrain::vehicle::spec::WheelModel::QuasiStatic);
        simulate(&c, &inputs, &s)
    };
    assert_eq!(
        quasi_static(LoadCorrection::Linearised),
        quasi_static(LoadCorrection::Evaluated)
    );
}

/// A tyre whose coefficients overflow the load slopes but not the forces (QHZ2 = 1e300, a
/// file the loader accepts: the campaign's mutation) runs on the linearised correction as on
/// the evaluated one: a batch whose slopes are not finite is evaluated again, never
/// extrapolated on a NaN.
#[test]
fn a_tyre_that_overflows_its_load_slopes_is_evaluated_again() {
    use roadtrain::loads::LoadCorrection;
    let text = presets::find(presets::DEFAULT).unwrap().toml;
    let tyre = |f: &str| -> Result<String, String> {
        let t = presets::tyre_file(f).ok_or_else(|| f.to_string())?;
        let line = t.lines().find(|l| l.starts_with("QHZ2")).unwrap();
        Ok(t.replacen(line, "QHZ2 = 1e300", 1))
    };
    let c = from_toml_with(text, "ems.toml", &tyre).unwrap();
    let inputs = hold(
        80.0,
        SteerInput::SingleSine {
            amplitude: 0.03,
            frequency: 0.4,
            start: 0.5,
        },
    );
    let run = |correction| {
        let mut s = Settings::new(3.0);
        s.loads = Some(LoadSolve::Lagged {
            time_constant: 0.02,
            corrections: 1,
            correction,
        });
        simulate(&c, &inputs, &s)
    };
    let (evaluated, linearised) = (
        run(LoadCorrection::Evaluated),
        run(LoadCorrection::Linearised),
    );
    assert_eq!(evaluated.stop, StopReason::EndTime);
    assert_eq!(
        linearised.stop,
        StopReason::EndTime,
        "{:?}",
        linearised.stop
    );
    assert_eq!(linearised, evaluated);
}
