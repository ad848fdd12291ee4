//! The stepping simulator against `simulate`: the same core, the same results within the
//! integrator's tolerance; inputs held between communication points; save and restore exact;
//! bad channels named; events at the step where they happen.

use roadtrain::drive::{BrakeApplication, BrakeLevel, BrakeUnits, Driveline};
use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::simulator::{Simulator, SimulatorSettings};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{presets, Combination};

fn preset(name: &str) -> Combination {
    presets::load(name).unwrap().unwrap()
}

const U: f64 = 80.0 / 3.6;

fn lane_change() -> SteerInput {
    SteerInput::SingleSine {
        amplitude: 1.5f64.to_radians(),
        frequency: 0.4,
        start: 1.0,
    }
}

/// Largest difference of column `name` between the simulator's outputs, sampled every
/// `comm` s by `drive`, and the trajectory `t` at the same times.
fn largest_difference(
    sim: &mut Simulator,
    t: &Trajectory,
    comm: f64,
    names: &[&str],
    mut drive: impl FnMut(&mut Simulator, f64),
) -> Vec<f64> {
    let cols: Vec<usize> = names
        .iter()
        .map(|n| {
            sim.output_columns()
                .iter()
                .position(|c| c.name == *n)
                .unwrap()
        })
        .collect();
    let time = t.get("t_s");
    let mut worst = vec![0.0f64; names.len()];
    let steps = (time[time.len() - 1] / comm).round() as usize;
    for k in 1..=steps {
        let tk = k as f64 * comm;
        drive(sim, (k - 1) as f64 * comm);
        let a = sim.advance_to(tk).unwrap();
        assert!(a.stop.is_none(), "{a:?}");
        // The trajectory's sample at tk (every 10 ms).
        let j = (tk / 0.01).round() as usize;
        if (time[j] - tk).abs() > 1e-9 {
            continue;
        }
        let out = sim.outputs().to_vec();
        for (w, (&c, name)) in worst.iter_mut().zip(cols.iter().zip(names)) {
            *w = w.max((out[c] - t.get(name)[j]).abs());
        }
    }
    worst
}

const COMPARED: [&str; 5] = [
    "phi1_rad",
    "phi2_rad",
    "unit2_x_m",
    "unit2_y_m",
    "unit0_yaw_rate_rad_s",
];

#[test]
fn stepping_reproduces_simulate_within_the_integrators_tolerance() {
    let c = preset(presets::DEFAULT);
    let inputs = Inputs::new(lane_change(), SpeedControl::Hold { target: U }, U);
    let reference = simulate(&c, &inputs, &Settings::new(10.0));
    for comm in [0.001, 0.01] {
        let mut s = SimulatorSettings::new(U);
        s.steer = lane_change();
        s.run.duration = 10.0;
        let mut sim = Simulator::new(&c, &s).unwrap();
        let worst = largest_difference(&mut sim, &reference, comm, &COMPARED, |_, _| {});
        eprintln!("communication step {comm} s: largest differences {worst:?}");
        // DP5 at rtol 1e-6, atol 1e-8; restarting at every point changes its steps only
        // (measured: 2e-10 rad, 2.4e-8 m).
        assert!(worst[0] < 1e-8 && worst[1] < 1e-8, "{comm}: {worst:?}");
        assert!(worst[2] < 1e-6 && worst[3] < 1e-6, "{comm}: {worst:?}");
        assert!(worst[4] < 1e-8, "{comm}: {worst:?}");
    }
}

#[test]
fn an_input_set_at_each_point_is_held_until_the_next() {
    // The lane change given as steer_rad at every 10 ms point, held between them, against
    // `simulate` of the same staircase (a table that jumps within 1 µs after each point).
    let c = preset(presets::DEFAULT);
    let comm = 0.01;
    let f = lane_change();
    let n = 1000;
    let mut time = Vec::new();
    let mut angle = Vec::new();
    for k in 0..n {
        let t = k as f64 * comm;
        let a = f.angle(t);
        if k > 0 {
            time.push(t + 1e-6);
        } else {
            time.push(t);
        }
        angle.push(a);
        time.push(t + comm);
        angle.push(a);
    }
    // Strictly increasing: the hold ends exactly at the next point, the jump takes 1 µs.
    let table = SteerInput::Table { time, angle };
    let inputs = Inputs::new(table, SpeedControl::Hold { target: U }, U);
    let reference = simulate(&c, &inputs, &Settings::new(10.0));
    let mut s = SimulatorSettings::new(U);
    s.run.duration = 10.0;
    let mut sim = Simulator::new(&c, &s).unwrap();
    let worst = largest_difference(&mut sim, &reference, comm, &COMPARED, |sim, t| {
        sim.set_input("steer_rad", f.angle(t)).unwrap();
    });
    eprintln!("held inputs against the staircase table: {worst:?}");
    // The table's 1 µs jumps against instant ones (measured: 1.2e-7 rad, 8e-7 m).
    assert!(worst[0] < 1e-6 && worst[1] < 1e-6, "{worst:?}");
    assert!(worst[2] < 1e-5 && worst[3] < 1e-5, "{worst:?}");
}

#[test]
fn a_saved_state_restored_gives_the_same_outputs_bit_for_bit() {
    let c = preset(presets::DEFAULT);
    let mut s = SimulatorSettings::new(U);
    s.steer = lane_change();
    let mut sim = Simulator::new(&c, &s).unwrap();
    let drive = |sim: &mut Simulator, from: f64, to: f64| -> Vec<Vec<f64>> {
        let mut rows = Vec::new();
        let mut t = from;
        while t < to - 1e-9 {
            t += 0.01;
            // A controller's input that depends on the outputs.
            let phi = sim.output("phi2_rad").unwrap();
            sim.set_input(
                "wheel_semitrailer_a1_l_brake_torque_n_m",
                500.0 + 1e4 * phi.abs(),
            )
            .unwrap();
            sim.advance_to(t).unwrap();
            rows.push(sim.outputs().to_vec());
        }
        rows
    };
    drive(&mut sim, 0.0, 5.0);
    let saved = sim.state();
    assert_eq!(saved.time(), sim.time());
    let first = drive(&mut sim, 5.0, 10.0);
    let events_first = sim.events().to_vec();
    sim.set_state(&saved).unwrap();
    assert_eq!(sim.time(), saved.time());
    let again = drive(&mut sim, 5.0, 10.0);
    assert_eq!(first.len(), again.len());
    for (a, b) in first.iter().zip(&again) {
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    assert_eq!(events_first, sim.events());
}

#[test]
fn a_bad_input_channel_is_named() {
    let c = preset(presets::DEFAULT);
    let mut sim = Simulator::new(&c, &SimulatorSettings::new(U)).unwrap();
    let e = sim
        .set_input("wheel_truck_a9_l_drive_torque_n_m", 10.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("wheel_truck_a9_l_drive_torque_n_m") && e.contains("no such channel"),
        "{e}"
    );
    assert!(
        e.contains("wheel_truck_a1_l_drive_torque_n_m"),
        "the near names: {e}"
    );
    let e = sim
        .set_input("wheel_truck_a2_lo_brake_torque_n_m", f64::NAN)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("wheel_truck_a2_lo_brake_torque_n_m") && e.contains("finite"),
        "{e}"
    );
    let e = sim.set_input("steer_rad", 1.0).unwrap_err().to_string();
    assert!(
        e.contains("steer_rad") && e.contains("steering lock"),
        "{e}"
    );
    let e = sim
        .set_input("wheel_truck_a1_l_brake_torque_n_m", -5.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("only resists"), "{e}");
    // The EMS's semitrailer axles are fixed: no active-steering channel for them.
    assert!(sim
        .set_input("axle_semitrailer_a3_steer_rad", 0.01)
        .is_err());
    // Nothing was set by the failures; a step backwards is refused.
    assert_eq!(sim.input("steer_rad").unwrap(), None);
    sim.advance_to(0.5).unwrap();
    assert!(sim.advance_to(0.2).is_err());
    // One call covers at most an hour of simulated time, and says so in short numbers (the
    // calls below ran for ever).
    for e in [
        sim.advance_to(1e308).unwrap_err(),
        sim.step(1e9).unwrap_err(),
    ] {
        let e = e.to_string();
        assert!(e.contains("at most 3600 s") && e.len() < 200, "{e}");
    }
    assert_eq!(sim.time(), 0.5);
    // A batch with one bad value sets none of them.
    assert!(sim
        .set_inputs(&[("steer_rad", 0.01), ("target_speed_m_s", -10.0)])
        .is_err());
    assert_eq!(sim.input("steer_rad").unwrap(), None);
}

#[test]
fn brake_torque_inputs_brake_as_the_vehicles_brake_applications_do() {
    // 8 kN·m on every hub from t = 0, the speed controller released: once through a brake
    // application of `simulate`, once through the wheels' brake-torque inputs (a twin pair
    // shares its hub's torque).
    let c = preset(presets::DEFAULT);
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target: U },
        U,
    );
    inputs.brakes.push(BrakeApplication {
        units: BrakeUnits::All,
        axle: None,
        side: None,
        level: BrakeLevel::Torque(8000.0),
        start: 0.0,
        ramp: 0.0,
    });
    let reference = simulate(&c, &inputs, &Settings::new(4.0));
    let mut s = SimulatorSettings::new(U);
    s.run.duration = 4.0;
    let mut sim = Simulator::new(&c, &s).unwrap();
    sim.set_input("speed_controller_on", 0.0).unwrap();
    let dl = Driveline::new(&c);
    for hub in dl.hubs.iter().filter(|h| h.braked) {
        for &w in &hub.wheels[..hub.n_wheels] {
            sim.set_input(
                &format!("wheel_{}_brake_torque_n_m", c.wheels[w].name),
                8000.0 / hub.n_wheels as f64,
            )
            .unwrap();
        }
    }
    let worst = largest_difference(
        &mut sim,
        &reference,
        0.01,
        &["unit0_vx_m_s", "unit2_x_m"],
        |_, _| {},
    );
    eprintln!("brake torque inputs against the brake application: {worst:?}");
    assert!(worst[0] < 1e-6 && worst[1] < 1e-6, "{worst:?}");
    assert!(sim.output("unit0_vx_m_s").unwrap() < U - 2.0);
}

#[test]
fn an_active_axle_held_straight_is_the_fixed_axle() {
    // The EMS with a command-steered semitrailer rear axle, its angle held at 0 by the input,
    // drives as the EMS with that axle fixed.
    let steered = preset("ems-steered-semitrailer-axle");
    let fixed = preset(presets::DEFAULT);
    let inputs = Inputs::new(lane_change(), SpeedControl::Hold { target: U }, U);
    let reference = simulate(&fixed, &inputs, &Settings::new(8.0));
    let mut s = SimulatorSettings::new(U);
    s.steer = lane_change();
    s.run.duration = 8.0;
    let mut sim = Simulator::new(&steered, &s).unwrap();
    sim.set_input("axle_semitrailer_a3_steer_rad", 0.0).unwrap();
    let worst = largest_difference(&mut sim, &reference, 0.01, &COMPARED, |_, _| {});
    eprintln!("active axle held straight against the fixed axle: {worst:?}");
    assert!(
        worst[0] < 1e-8 && worst[1] < 1e-8 && worst[3] < 1e-6,
        "{worst:?}"
    );
    // Without the input the law steers it, and the semitrailer runs differently.
    let mut free = Simulator::new(&steered, &s).unwrap();
    let worst = largest_difference(&mut free, &reference, 0.01, &COMPARED, |_, _| {});
    assert!(worst[1] > 1e-3, "{worst:?}");
}

#[test]
fn braking_on_a_mu_split_yaws_towards_the_grippy_side() {
    // Left wheels on ice (scale 0.1), right on the dry road; every wheel braked hard. The
    // right side brakes more, so the combination yaws to the right (negative yaw rate).
    let c = preset(presets::DEFAULT);
    let mut s = SimulatorSettings::new(U);
    s.run.duration = 3.0;
    let mut sim = Simulator::new(&c, &s).unwrap();
    sim.set_input("speed_controller_on", 0.0).unwrap();
    for w in &c.wheels {
        if w.name.contains("_l") {
            sim.set_input(&format!("wheel_{}_mu_scale", w.name), 0.1)
                .unwrap();
        }
        sim.set_input(&format!("wheel_{}_brake_torque_n_m", w.name), 6000.0)
            .unwrap();
    }
    let a = sim.advance_to(1.0).unwrap();
    let r = sim.output("unit0_yaw_rate_rad_s").unwrap();
    assert!(r < -1e-3, "yaw rate {r}: {a:?}");
    // The same without the split goes straight.
    let mut even = Simulator::new(&c, &s).unwrap();
    even.set_input("speed_controller_on", 0.0).unwrap();
    for w in &c.wheels {
        even.set_input(&format!("wheel_{}_brake_torque_n_m", w.name), 6000.0)
            .unwrap();
    }
    even.advance_to(1.0).unwrap();
    assert!(even.output("unit0_yaw_rate_rad_s").unwrap().abs() < 1e-9);
}

#[test]
fn a_jackknife_is_reported_at_the_step_where_it_happens() {
    // The truck's drive and tag axles locked by brake torque in a turn at 80 km/h: the truck
    // spins round the hitch; the advance stops at the event, its outputs finite.
    let c = preset(presets::DEFAULT);
    let mut s = SimulatorSettings::new(U);
    s.run.jackknife_limit = 45f64.to_radians();
    let mut sim = Simulator::new(&c, &s).unwrap();
    sim.set_input("steer_rad", 2f64.to_radians()).unwrap();
    sim.advance_to(2.0).unwrap();
    sim.set_input("speed_controller_on", 0.0).unwrap();
    for w in c
        .wheels
        .iter()
        .filter(|w| w.name.starts_with("truck_a2") || w.name.starts_with("truck_a3"))
    {
        sim.set_input(&format!("wheel_{}_brake_torque_n_m", w.name), 60_000.0)
            .unwrap();
    }
    let mut stop = None;
    let mut t = 2.0;
    while t < 10.0 && stop.is_none() {
        t += 0.1;
        let a = sim.advance_to(t).unwrap();
        stop = a.stop.clone();
        if let Some(reason) = &a.stop {
            assert!(a.time <= t && a.time > t - 0.1 - 1e-9, "{a:?}");
            assert!(
                matches!(reason, StopReason::Jackknife { hinge: 1, .. }),
                "{reason:?}"
            );
        }
    }
    assert!(stop.is_some(), "no jackknife by 10 s");
    // The locked wheels were reported as they locked, before the jackknife.
    let events = sim.events();
    let lock = events
        .iter()
        .position(|e| e.what.contains("wheel lock"))
        .expect("a lock");
    let knife = events
        .iter()
        .position(|e| e.what.contains("jackknife"))
        .unwrap();
    assert!(lock < knife && events[lock].time > 2.0, "{events:?}");
    assert!(sim.outputs().iter().all(|v| v.is_finite()));
    let phi1 = sim.output("phi1_rad").unwrap();
    assert!((phi1.abs() - 45f64.to_radians()).abs() < 1e-6, "{phi1}");
    // The run has ended: a further advance is refused with the reason.
    let e = sim.advance_to(t + 1.0).unwrap_err().to_string();
    assert!(e.contains("jackknife"), "{e}");
}
