//! The powertrain (engine, clutch, gearbox, final drive) against closed forms and an
//! independent integration of the same force law.

use roadtrain::driver::{SpeedControl, SpeedController, SteerInput};
use roadtrain::loads::GRAVITY;
use roadtrain::powertrain::RPM;
use roadtrain::road::Road;
use roadtrain::sim::{simulate, Inputs, Method, Settings};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{presets, Combination};

fn ems() -> Combination {
    presets::load(presets::DEFAULT).unwrap().unwrap()
}

/// A run through the powertrain from `v0` \[m/s\] holding `target` \[m/s\] with a controller
/// that may ask for any force (full throttle while short of the target).
fn run(c: &Combination, v0: f64, target: f64, road: Road, duration: f64) -> Trajectory {
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target },
        v0,
    );
    inputs.speed = SpeedController {
        max_force: Some(1.0e7),
        ..SpeedController::new(SpeedControl::Hold { target })
    };
    inputs.road = road;
    let mut s = Settings::new(duration);
    s.powertrain = true;
    s.stop_speed = f64::NEG_INFINITY;
    s.output_interval = 0.01;
    s.method = Method::Auto {
        rtol: 1e-6,
        atol: 1e-8,
        h_max: 0.05,
    };
    let t = simulate(c, &inputs, &s);
    assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
    t
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Steady 40 km/h up 3 %: the torque the driveline delivers to the driven hubs, over their
/// radius, is m g (sin θ + f_r cos θ) + Σ ½ ρ C_d A v²; the engine turns at G times the driven hubs' speed and
/// gives that torque over η G.
#[test]
fn steady_climb_balances_the_delivered_drive_force() {
    let c = ems();
    let p = c.powertrain.clone().unwrap();
    let (v, grade) = (40.0 / 3.6, 0.03);
    let t = run(&c, v, v, Road::uniform(grade, 0.0), 60.0);
    let theta = libm::atan(grade);
    let m = c.total_mass();
    let drag = c.drag_coefficient();
    assert!(drag > 0.0, "the preset has drag");
    let expected = m * GRAVITY * (libm::sin(theta) + 0.006 * libm::cos(theta)) + drag * v * v;
    let r = c.units[0].axles[1].wheel.rolling_radius;
    let delivered = t.last("driveline_torque_n_m") / r;
    eprintln!(
        "3 %, 40 km/h: delivered drive force error {:.2e}",
        rel(delivered, expected)
    );
    assert!(rel(delivered, expected) < 1e-3, "{delivered} vs {expected}");
    let gear = t.last("gear") as usize - 1;
    let hubs = ["hub_truck_a2_l_omega_rad_s", "hub_truck_a2_r_omega_rad_s"];
    let mean = hubs.iter().map(|h| t.last(h)).sum::<f64>() / 2.0;
    let n = t.last("engine_speed_rpm") * RPM;
    assert!(
        rel(n, p.ratio(gear) * mean) < 1e-9,
        "{n} vs {}",
        p.ratio(gear) * mean
    );
    let engine = t.last("engine_torque_n_m");
    // T_out = η G (T_e − I_e G ā): what is left is the engine-inertia term of the hubs'
    // residual spin acceleration ā, the integrator's error (measured 2.5e-7 at rtol 1e-6,
    // 1.2e-9 at rtol 1e-9).
    let residual = rel(engine * p.ratio(gear) * p.efficiency(gear), delivered * r);
    assert!(residual < 1e-6, "engine {engine} N·m: {residual:e}");
}

/// Full throttle from 30 km/h on the level for 100 m, through up-shifts, against a point-mass
/// integration of the same force law: (m + ΣI_h/r² + η G² I_e/r²) v̇ = η G T_max(G v/r)/r −
/// f_r m g − Σ ½ ρ C_d A v², no torque for the shift time after each upshift at the upshift
/// speed.
#[test]
fn full_throttle_matches_an_independent_integration_of_the_force_law() {
    let c = ems();
    let p = c.powertrain.clone().unwrap();
    let v0 = 30.0 / 3.6;
    let t = run(&c, v0, 120.0 / 3.6, Road::flat(), 40.0);
    let x = t.get("unit0_x_m");
    let time = t.get("t_s");
    let k = x.iter().position(|&x| x >= 100.0).unwrap();
    let sim_time = time[k - 1] + (100.0 - x[k - 1]) / (x[k] - x[k - 1]) * (time[k] - time[k - 1]);

    let r = c.units[0].axles[1].wheel.rolling_radius;
    let m = c.total_mass();
    let spin: f64 = c
        .units
        .iter()
        .flat_map(|u| &u.axles)
        .map(|a| {
            let tyres = match a.layout {
                roadtrain::vehicle::TyreLayout::Dual => 4.0,
                _ => 2.0,
            };
            tyres * a.wheel.spin_inertia / (a.wheel.rolling_radius * a.wheel.rolling_radius)
        })
        .sum();
    let gear0 = (p.start_gear..p.ratios.len())
        .find(|&g| p.ratio(g) * v0 / r <= p.upshift)
        .unwrap();
    let drag = c.drag_coefficient();
    let (mut gear, mut v, mut s, mut tt) = (gear0, v0, 0.0, 0.0);
    let mut shifting_until = f64::NEG_INFINITY;
    let h = 1e-4;
    while s < 100.0 {
        let n = p.ratio(gear) * v / r;
        if tt >= shifting_until && n >= p.upshift && gear + 1 < p.ratios.len() {
            gear += 1;
            shifting_until = tt + p.shift_time;
        }
        let (g, eta) = (p.ratio(gear), p.efficiency(gear));
        let resist = 0.006 * m * GRAVITY + drag * v * v;
        let a = if tt < shifting_until {
            -resist / (m + spin)
        } else {
            let n = g * v / r;
            (eta * g * p.full_load(n) / r - resist) / (m + spin + eta * g * g * p.inertia / (r * r))
        };
        v += a * h;
        s += v * h;
        tt += h;
    }
    eprintln!(
        "100 m from 30 km/h at full throttle: simulated {sim_time:.3} s, point mass {tt:.3} s ({:+.2e})",
        sim_time / tt - 1.0
    );
    // The point mass rolls its tyres without slip; the simulated driven tyres slip by κ, so
    // the engine turns (1 + κ) faster for the speed and reads the curve there. The times
    // agree to the order of the largest slip.
    let kappa = t.get("wheel_truck_a2_lo_slip_ratio");
    let slip = kappa.iter().take(k + 1).map(|x| x.abs()).sum::<f64>() / (k + 1) as f64;
    eprintln!("mean drive slip {slip:.4}");
    assert!(rel(sim_time, tt) < slip, "{sim_time} vs {tt}, slip {slip}");
    assert!(t.events.iter().any(|e| e.what.starts_with("shift up")));
}

/// From rest: the clutch slips at the launch speed, locks, and the gearbox shifts up through
/// the gears, each shift a torque interruption of the shift time.
#[test]
fn a_launch_from_rest_locks_the_clutch_and_shifts_up() {
    let c = ems();
    let p = c.powertrain.clone().unwrap();
    let t = run(&c, 0.0, 60.0 / 3.6, Road::flat(), 40.0);
    let events: Vec<&str> = t.events.iter().map(|e| e.what.as_str()).collect();
    let first = events
        .iter()
        .find(|e| !e.starts_with("tyre saturation"))
        .unwrap();
    assert_eq!(*first, "clutch locked in gear 1", "{events:?}");
    assert!(
        !events.iter().any(|e| e.starts_with("wheel spin")),
        "{events:?}"
    );
    let shifts: Vec<f64> = t
        .events
        .iter()
        .filter(|e| e.what.starts_with("shift up"))
        .map(|e| e.time)
        .collect();
    let engaged: Vec<f64> = t
        .events
        .iter()
        .filter(|e| e.what.ends_with("engaged"))
        .map(|e| e.time)
        .collect();
    assert!(shifts.len() >= 5, "{events:?}");
    for (a, b) in shifts.iter().zip(&engaged) {
        assert!((b - a - p.shift_time).abs() < 1e-6, "{a} → {b}");
    }
    // During a shift no torque reaches the wheels.
    let (time, torque) = (t.get("t_s"), t.get("driveline_torque_n_m"));
    for (tt, q) in time.iter().zip(torque) {
        if shifts
            .iter()
            .any(|&s| *tt > s + 1e-3 && *tt < s + p.shift_time - 1e-3)
        {
            assert_eq!(*q, 0.0, "t = {tt}");
        }
    }
    let v = t.get("unit0_vx_m_s").iter().fold(0.0f64, |m, &v| m.max(v));
    assert!(v > 0.99 * 60.0 / 3.6, "{v}");
}

/// A broken `powertrain` table is refused with the key and the rule it breaks.
#[test]
fn a_bad_powertrain_names_its_key_and_rule() {
    let text = presets::find(presets::DEFAULT).unwrap().toml;
    let load = |from: &str, to: &str| {
        roadtrain::vehicle::from_toml_with(&text.replacen(from, to, 1), "ems.toml", &|f| {
            presets::tyre_file(f)
                .map(str::to_string)
                .ok_or_else(|| f.to_string())
        })
        .unwrap_err()
        .to_string()
    };
    let e = load("9.93, 7.69", "9.93, 10.5");
    assert!(
        e.contains("powertrain.gear_ratios[3]") && e.contains("must decrease"),
        "{e}"
    );
    let e = load("downshift_rpm = 1100.0", "downshift_rpm = 1400.0");
    assert!(e.contains("would hunt"), "{e}");
    let e = load("[1000, 2700], [1300, 2700]", "[1300, 2700], [1000, 2700]");
    assert!(
        e.contains("torque_curve_rpm_n_m[3]") && e.contains("does not increase"),
        "{e}"
    );
    let e = load("launch_rpm = 1000.0", "launch_rpm = 500.0");
    assert!(
        e.contains("powertrain.launch_rpm") && e.contains("idle_rpm"),
        "{e}"
    );
    assert!(e.contains("ems.toml"), "{e}");
    // Physically impossible engines are refused (they got PBS levels), a torque point of
    // three values too (it was read as its first two).
    let e = load("[1300, 2700]", "[1300, 1e9]");
    assert!(
        e.contains("torque_curve_rpm_n_m[3]") && e.contains("engine torque"),
        "{e}"
    );
    let e = load("inertia_kg_m2 = 4.0", "inertia_kg_m2 = 1e12");
    assert!(
        e.contains("powertrain.inertia_kg_m2") && e.contains("engine inertia"),
        "{e}"
    );
    let e = load("[600, 1300]", "[600, 1300, 5]");
    assert!(
        e.contains("torque_curve_rpm_n_m") && e.contains("3 values"),
        "{e}"
    );
    let many: Vec<String> = (0..200)
        .map(|k| format!("{}", 20.0 - 0.09 * k as f64))
        .collect();
    let e = load(
        "gear_ratios = [16.69, 12.92, 9.93, 7.69, 5.90, 4.57, 3.66, 2.83, 2.17, 1.68, 1.29, 1.00]",
        &format!("gear_ratios = [{}]", many.join(", ")),
    );
    assert!(e.contains("200 gears") && e.contains("at most 40"), "{e}");
    // Unusual but possible: accepted with a warning.
    let c = roadtrain::vehicle::from_toml_with(
        &text.replacen("inertia_kg_m2 = 4.0", "inertia_kg_m2 = 40.0", 1),
        "ems.toml",
        &|f| {
            presets::tyre_file(f)
                .map(str::to_string)
                .ok_or_else(|| f.to_string())
        },
    )
    .unwrap();
    assert!(
        c.warnings
            .iter()
            .any(|w| w.to_string().contains("engine inertia")),
        "{:?}",
        c.warnings
    );
}

/// Through the stepping simulator: a state saved in the middle of a shift, restored after the
/// run went on through further shifts, gives the same outputs bit for bit (the gear and phase
/// are part of the state).
#[test]
fn a_state_saved_during_a_shift_restores_the_gear() {
    use roadtrain::simulator::Simulator;
    let c = ems();
    let target = 60.0 / 3.6;
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target },
        0.0,
    );
    inputs.speed = SpeedController {
        max_force: Some(1.0e7),
        ..SpeedController::new(SpeedControl::Hold { target })
    };
    let mut s = Settings::new(20.0);
    s.powertrain = true;
    s.stop_speed = f64::NEG_INFINITY;
    let mut sim = Simulator::with_inputs(&c, &inputs, &s).unwrap();
    let drive = |sim: &mut Simulator, from: f64, to: f64| -> Vec<Vec<f64>> {
        let mut rows = Vec::new();
        let mut t = from;
        while t < to - 1e-9 {
            t += 0.05;
            sim.advance_to(t).unwrap();
            rows.push(sim.outputs().to_vec());
        }
        rows
    };
    // Find a moment inside a shift.
    let mut t = 0.0;
    loop {
        t += 0.05;
        let a = sim.advance_to(t).unwrap();
        if a.events.iter().any(|e| e.what.starts_with("shift up")) {
            break;
        }
        assert!(t < 10.0, "no shift");
    }
    let saved = sim.state();
    let first = drive(&mut sim, t, t + 8.0);
    sim.set_state(&saved).unwrap();
    let again = drive(&mut sim, t, t + 8.0);
    assert_eq!(first.len(), again.len());
    for (a, b) in first.iter().zip(&again) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}

/// The energy balance across an upshift at full throttle on the level (straight ahead, so every
/// contact moves at its unit's forward speed): the driveline's work on the hubs equals the rise
/// of the kinetic energy of the units and the hubs plus the rolling-resistance work and the
/// tyres' slip work Σ F_x (Ω r − v) — before, during (no driveline work for the shift time:
/// the vehicle only loses) and after the shift. The clutch closing at the end of the shift
/// snaps the engine onto the gear's speed: its energy jump is reported against the vehicle's.
#[test]
fn energy_balances_across_a_gear_shift() {
    use roadtrain::drive::Driveline;
    let c = ems();
    let p = c.powertrain.clone().unwrap();
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold {
            target: 100.0 / 3.6,
        },
        30.0 / 3.6,
    );
    inputs.speed = SpeedController {
        max_force: Some(1.0e7),
        ..SpeedController::new(SpeedControl::Hold {
            target: 100.0 / 3.6,
        })
    };
    let mut s = Settings::new(12.0);
    s.powertrain = true;
    s.output_interval = 1e-3;
    s.method = Method::DormandPrince {
        rtol: 1e-8,
        atol: 1e-10,
        h_max: 0.01,
    };
    let t = simulate(&c, &inputs, &s);
    assert!(matches!(t.stop, StopReason::EndTime), "{:?}", t.stop);
    let up = t
        .events
        .iter()
        .find(|e| e.what.starts_with("shift up"))
        .expect("an upshift")
        .time;
    let engaged = t
        .events
        .iter()
        .find(|e| e.time > up && e.what.starts_with("gear "))
        .expect("the gear engaged")
        .time;
    assert!((engaged - up - p.shift_time).abs() < 1e-6);
    let dl = Driveline::new(&c);
    let time = t.get("t_s");
    let n = time.len();
    // Per sample: E (units and hubs) [J], P_driveline, P_rolling, P_slip [W].
    let mut energy = vec![0.0; n];
    let mut p_in = vec![0.0; n];
    let mut p_loss = vec![0.0; n];
    for (i, u) in c.units.iter().enumerate() {
        let (vx, vy, w) = (
            t.get(&format!("unit{i}_vx_m_s")),
            t.get(&format!("unit{i}_vy_m_s")),
            t.get(&format!("unit{i}_yaw_rate_rad_s")),
        );
        let drag = u.aero.map_or(0.0, |a| a.coefficient);
        for k in 0..n {
            energy[k] +=
                0.5 * u.mass * (vx[k] * vx[k] + vy[k] * vy[k]) + 0.5 * u.yaw_inertia * w[k] * w[k];
            // Aerodynamic drag k·u|u| along the unit's axis: its power k·|u|³.
            p_loss[k] += drag * vx[k] * vx[k] * vx[k].abs();
        }
    }
    let drive = t.get("driveline_torque_n_m");
    for hub in &dl.hubs {
        let side = match hub.side {
            Some(roadtrain::vehicle::Side::Left) => "_l",
            Some(roadtrain::vehicle::Side::Right) => "_r",
            None => "",
        };
        let name = format!(
            "hub_{}_a{}{side}_omega_rad_s",
            c.units[hub.unit].name,
            hub.axle + 1
        );
        let omega = t.get(&name);
        let v = t.get(&format!("unit{}_vx_m_s", hub.unit));
        for k in 0..n {
            energy[k] += 0.5 * hub.inertia * omega[k] * omega[k];
            if hub.driven {
                p_in[k] += drive[k] / dl.n_driven as f64 * omega[k];
            }
            for &w in &hub.wheels[..hub.n_wheels] {
                let wheel = &c.wheels[w].name;
                let (fx, fz) = (
                    t.get(&format!("wheel_{wheel}_fx_n"))[k],
                    t.get(&format!("wheel_{wheel}_fz_n"))[k],
                );
                p_loss[k] += hub.rolling_resistance * hub.radius * fz * omega[k]
                    + fx * (omega[k] * hub.radius - v[k]);
            }
        }
    }
    // Trapezoidal work over [a, b] against the energy change.
    let at = |x: f64| time.iter().position(|&s| s >= x - 1e-12).unwrap();
    let balance = |a: f64, b: f64| {
        let (i, j) = (at(a), at(b));
        let work: f64 = (i..j)
            .map(|k| {
                0.5 * (time[k + 1] - time[k]) * (p_in[k] + p_in[k + 1] - p_loss[k] - p_loss[k + 1])
            })
            .sum();
        let input: f64 = (i..j)
            .map(|k| 0.5 * (time[k + 1] - time[k]) * (p_in[k] + p_in[k + 1]))
            .sum();
        (energy[j] - energy[i], work, input)
    };
    for (what, a, b) in [
        ("before the shift", up - 1.0, up),
        ("during the shift", up + 1e-3, engaged - 1e-3),
        ("after the shift", engaged + 0.05, engaged + 1.0),
        ("across the shift", up - 1.0, engaged + 1.0),
    ] {
        let (de, work, input) = balance(a, b);
        println!("{what}: ΔE {de:.1} J, net work {work:.1} J, driveline work {input:.1} J");
        if what == "during the shift" {
            assert!(
                input.abs() < 1e-6 * de.abs(),
                "{what}: driveline work {input} J"
            );
            assert!(de < 0.0, "{what}: coasting gained {de} J");
        }
        // What is left is the tyres' deflection (relaxation) energy, not counted in E.
        assert!(
            (de - work).abs() < 1e-3 * de.abs().max(input.abs()),
            "{what}: ΔE {de} J against the net work {work} J"
        );
    }
    // The clutch closes under control after the shift (its torque ramping up) and locks at the
    // ramp's end, which puts the engine onto the new gear's speed G Ω̄ at once; the shift
    // governor has brought it there while the clutch was open (drag plus the shift brake) and
    // held it there while the clutch closed, so the snap changes the engine's energy
    // ½ I_e (n₁² − n₀²) by less than 0.1 % of the vehicle's kinetic energy. (With the drag
    // alone the EMS's engine was still 69 rpm fast at the closing: 3.9 kJ, 0.13 %, removed by
    // the snap.)
    let locked = t
        .events
        .iter()
        .find(|e| e.time > engaged && e.what.starts_with("torque back up"))
        .expect("the clutch locked")
        .time;
    assert!((locked - engaged - p.ramp_up).abs() < 1e-6);
    let rpm = t.get("engine_speed_rpm");
    let k = at(locked);
    let (before, after) = (rpm[k - 1] * RPM, rpm[k + 1] * RPM);
    let jump = 0.5 * p.inertia * (after * after - before * before);
    let gear = t.get("gear")[k + 1] as usize - 1;
    let hub: f64 = dl
        .hubs
        .iter()
        .filter(|h| h.driven)
        .map(|h| {
            let side = match h.side {
                Some(roadtrain::vehicle::Side::Left) => "_l",
                Some(roadtrain::vehicle::Side::Right) => "_r",
                None => "",
            };
            t.get(&format!(
                "hub_{}_a{}{side}_omega_rad_s",
                c.units[h.unit].name,
                h.axle + 1
            ))[k + 1]
        })
        .sum::<f64>()
        / dl.n_driven as f64;
    assert!(
        (after - p.ratio(gear) * hub).abs() < 0.05 * RPM,
        "engine {after} rad/s, gear {}",
        p.ratio(gear) * hub
    );
    println!(
        "clutch closing: engine {:.1} → {:.1} rpm, {jump:.1} J against the vehicle's {:.3e} J",
        before / RPM,
        after / RPM,
        energy[k]
    );
    assert!(jump.abs() < 1e-3 * energy[k], "engine energy jump {jump} J");
}

#[test]
fn the_implicit_stepper_launches_as_a_converged_run_does() {
    // ROS34PW2 is a W-method: it keeps its order with a stale Jacobian, but the launch
    // clutch's ramp reaching its cap and the governor reaching full load change the stiff part
    // of the Jacobian within one clutch phase, and the embedded estimate does not see a stale
    // one. With the powertrain it forms one every 5 steps (sim::POWERTRAIN_JACOBIAN_EVERY);
    // with one every 50 the EMS ran 0.08 m/s slow after 1 s and locked its clutch 78 ms late.
    let c = ems();
    let launch = |method: Method| {
        let mut inputs = Inputs::new(
            SteerInput::Constant { angle: 0.0 },
            SpeedControl::Hold { target: 60.0 / 3.6 },
            0.0,
        );
        inputs.speed = SpeedController {
            max_force: Some(1.0e7),
            ..SpeedController::new(SpeedControl::Hold { target: 60.0 / 3.6 })
        };
        let mut s = Settings::new(1.5);
        s.powertrain = true;
        s.stop_speed = f64::NEG_INFINITY;
        s.method = method;
        let t = simulate(&c, &inputs, &s);
        assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
        let k = t.get("t_s").iter().position(|&x| x >= 1.0).unwrap();
        let lock = t
            .events
            .iter()
            .find(|e| e.what.starts_with("clutch locked"))
            .map(|e| e.time)
            .expect("the clutch locks");
        (t.get("unit0_vx_m_s")[k], lock)
    };
    let (v_ref, lock_ref) = launch(Method::DormandPrince {
        rtol: 1e-10,
        atol: 1e-12,
        h_max: 0.05,
    });
    let (v, lock) = launch(Method::Rosenbrock {
        rtol: 1e-6,
        atol: 1e-8,
        h_max: 0.05,
    });
    eprintln!(
        "launch on ROS34PW2: v(1 s) {v:.6} vs {v_ref:.6} m/s, lock at {lock:.5} vs {lock_ref:.5} s"
    );
    assert!((v - v_ref).abs() < 1e-4, "{v} vs {v_ref} m/s");
    assert!((lock - lock_ref).abs() < 1e-4, "{lock} vs {lock_ref} s");
}
