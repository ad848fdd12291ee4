//! The simulator as a Model Exchange unit, driven by a host of this test's own — classical
//! RK4 at a fixed step, stepping onto every time event, locating state events by bisection on
//! the indicators' sign changes — against `simulate` at a tight tolerance: the same
//! right-hand side and the same discrete logic give the same run. The directional derivative
//! is checked against central differences of the derivatives.

use roadtrain::manoeuvre;
use roadtrain::sim::{simulate, Method};
use roadtrain::simulator::Simulator;
use roadtrain::trajectory::{Event, StopReason, Trajectory};
use roadtrain::vehicle::{presets, Combination};

fn ems() -> Combination {
    presets::load("ems-truck-dolly-semitrailer")
        .unwrap()
        .unwrap()
}

/// A manoeuvre's run for the EMS, with `sets`, and its settings tightened: DP5 at rtol 1e-10.
fn prepared(id: &str, sets: &[(&str, f64)]) -> (Combination, manoeuvre::Run) {
    let c = ems();
    let m = manoeuvre::find(id).unwrap();
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let mut run = m.prepare(&c, &m.values(&sets).unwrap()).unwrap();
    run.settings.method = Method::DormandPrince {
        rtol: 1e-10,
        atol: 1e-12,
        h_max: 0.01,
    };
    (c, run)
}

/// What the host's run gave: outputs at every multiple of the sample interval, the events,
/// why it ended and when.
struct HostRun {
    times: Vec<f64>,
    rows: Vec<Vec<f64>>,
    events: Vec<Event>,
    stop: Option<(StopReason, f64)>,
    event_updates: usize,
}

/// One RK4 step of `h` from (`t`, `x`), the result in `out`.
fn rk4(sim: &mut Simulator, t: f64, x: &[f64], h: f64, out: &mut [f64]) {
    let n = x.len();
    let mut k = vec![vec![0.0; n]; 4];
    let mut y = x.to_vec();
    for (s, c) in [(0usize, 0.0), (1, 0.5), (2, 0.5), (3, 1.0)] {
        if s > 0 {
            for i in 0..n {
                y[i] = x[i] + c * h * k[s - 1][i];
            }
        }
        sim.set_time(t + c * h).unwrap();
        sim.set_continuous_states(&y).unwrap();
        sim.derivatives(&mut k[s]);
    }
    for i in 0..n {
        out[i] = x[i] + h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
    }
}

fn changed(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(&p, &q)| (p > 0.0) != (q > 0.0))
}

/// The host: RK4 at step `h` up to `end`, outputs every `sample` s (a multiple of `h`).
fn host(mut sim: Simulator, end: f64, h: f64, sample: f64) -> HostRun {
    sim.enter_exchange();
    let nz = sim.event_indicator_count();
    let mut run = HostRun {
        times: Vec::new(),
        rows: Vec::new(),
        events: Vec::new(),
        stop: None,
        event_updates: 0,
    };
    let mut update = sim.event_update();
    run.event_updates += 1;
    let (mut z0, mut z1) = (vec![0.0; nz], vec![0.0; nz]);
    let mut t = sim.time();
    let mut x0 = sim.continuous_states().to_vec();
    let mut x1 = x0.clone();
    let mut next_sample = 0usize;
    loop {
        run.events.append(&mut update.events);
        if let Some(reason) = update.stop.take() {
            run.stop = Some((reason, t));
            break;
        }
        if (t - next_sample as f64 * sample).abs() < 1e-9 {
            run.times.push(t);
            run.rows.push(sim.outputs().to_vec());
            next_sample += 1;
        }
        if t >= end - 1e-9 {
            break;
        }
        let grid = (next_sample as f64 * sample).min(end);
        let limit = update.next_time.map_or(grid, |te| te.min(grid));
        let dt = (limit - t).min(h);
        x0.copy_from_slice(sim.continuous_states());
        sim.event_indicators(&mut z0);
        rk4(&mut sim, t, &x0, dt, &mut x1);
        sim.set_time(t + dt).unwrap();
        sim.set_continuous_states(&x1).unwrap();
        sim.event_indicators(&mut z1);
        let mut state_event = false;
        if changed(&z0, &z1) {
            // Bisection for the earliest sign change, to 1e-10 s.
            let (mut lo, mut hi) = (0.0, dt);
            while hi - lo > 1e-10 {
                let mid = 0.5 * (lo + hi);
                rk4(&mut sim, t, &x0, mid, &mut x1);
                sim.set_time(t + mid).unwrap();
                sim.set_continuous_states(&x1).unwrap();
                sim.event_indicators(&mut z1);
                if changed(&z0, &z1) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            rk4(&mut sim, t, &x0, hi, &mut x1);
            sim.set_time(t + hi).unwrap();
            sim.set_continuous_states(&x1).unwrap();
            t += hi;
            state_event = true;
        } else {
            t += dt;
        }
        let step = sim.completed_integrator_step();
        run.events.extend(step.events);
        if let Some(reason) = step.stop {
            run.stop = Some((reason, t));
            break;
        }
        let time_event = update.next_time.is_some_and(|te| (te - t).abs() < 1e-12);
        if state_event || time_event || step.event_due {
            update = sim.event_update();
            run.event_updates += 1;
        } else {
            update.next_time = sim.next_time_event();
        }
    }
    run
}

/// Largest difference of column `name` between the host's samples and the trajectory's.
fn largest(sim_columns: &[String], run: &HostRun, t: &Trajectory, name: &str) -> f64 {
    let k = sim_columns.iter().position(|c| c == name).unwrap();
    let reference = t.get(name);
    let times = t.get("t_s");
    run.times
        .iter()
        .zip(&run.rows)
        .map(|(&time, row)| {
            let j = times
                .iter()
                .position(|&s| (s - time).abs() < 1e-9)
                .expect("the same sample times");
            (row[k] - reference[j]).abs()
        })
        .fold(0.0, f64::max)
}

fn columns(sim: &Simulator) -> Vec<String> {
    sim.output_columns()
        .iter()
        .map(|c| c.name.clone())
        .collect()
}

#[test]
fn an_outside_solver_drives_the_lane_change_as_simulate_does() {
    let (c, mut run) = prepared("pbs-lane-change", &[("calibrate", 0.0)]);
    run.settings.output_interval = 0.05;
    let reference = simulate(&c, &run.inputs, &run.settings);
    assert!(matches!(reference.stop, StopReason::EndTime));
    let sim = Simulator::with_inputs(&c, &run.inputs, &run.settings).unwrap();
    let cols = columns(&sim);
    let ours = host(sim, run.settings.duration, 1e-3, 0.05);
    assert!(ours.stop.is_none(), "{:?}", ours.stop);
    for name in ["phi1_rad", "phi2_rad"] {
        let d = largest(&cols, &ours, &reference, name);
        println!("{name}: largest difference {d:.2e} rad");
        assert!(d < 1e-8, "{name}: {d}");
    }
    for name in ["unit2_x_m", "unit2_y_m"] {
        let d = largest(&cols, &ours, &reference, name);
        println!("{name}: largest difference {d:.2e} m");
        assert!(d < 1e-6, "{name}: {d}");
    }
}

#[test]
fn directional_derivatives_are_the_jacobians_columns() {
    // The PBS lane change half-way, its path follower steering (the driver's rows by
    // differences, the rest exact).
    let (c, run) = prepared("pbs-lane-change", &[("calibrate", 0.0)]);
    let mut sim = Simulator::with_inputs(&c, &run.inputs, &run.settings).unwrap();
    sim.advance_to(4.0).unwrap();
    sim.enter_exchange();
    let x = sim.continuous_states().to_vec();
    let names = sim.continuous_state_names();
    let n = x.len();
    let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
    // Both Jacobians in scaled form, J_ij · nominal_j / nominal_i.
    let mut exact = vec![vec![0.0; n]; n];
    let mut differences = vec![vec![0.0; n]; n];
    let mut column = vec![0.0; n];
    for j in 0..n {
        let mut seed = vec![0.0; n];
        seed[j] = 1.0;
        sim.directional_derivative(&seed, &mut column).unwrap();
        // A central difference of 10⁻⁶ of the state's nominal size.
        let h = 1e-6 * names[j].1;
        let mut y = x.clone();
        y[j] = x[j] + h;
        sim.set_continuous_states(&y).unwrap();
        sim.derivatives(&mut plus);
        y[j] = x[j] - h;
        sim.set_continuous_states(&y).unwrap();
        sim.derivatives(&mut minus);
        sim.set_continuous_states(&x).unwrap();
        for i in 0..n {
            let scale = names[j].1 / names[i].1;
            exact[i][j] = column[i] * scale;
            differences[i][j] = (plus[i] - minus[i]) / (2.0 * h) * scale;
        }
    }
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for i in 0..n {
        let row = exact[i].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..n {
            let (e, d) = (exact[i][j], differences[i][j]);
            if e != 0.0 || d != 0.0 {
                checked += 1;
            }
            // Against the row's largest entry: the differences' own error is relative to it.
            let err = (e - d).abs() / row.max(1e-12);
            worst = worst.max(err);
            assert!(
                err < 1e-5,
                "∂ẋ[{i}] ({}) / ∂x[{j}] ({}): exact {e} against {d} (row's largest {row})",
                names[i].0,
                names[j].0,
            );
        }
    }
    println!("{checked} nonzero partial derivatives; largest difference {worst:.1e} of its row's largest");
    assert!(checked > 200);
}

/// The events of a run as (time, what) of the kinds both logs have.
fn times_of<'a>(events: &'a [Event], word: &str) -> Vec<(f64, &'a str)> {
    events
        .iter()
        .filter(|e| e.what.contains(word))
        .map(|e| (e.time, e.what.as_str()))
        .collect()
}

#[test]
fn gear_shifts_are_state_events_at_the_same_times() {
    let (c, mut run) = prepared("acceleration", &[]);
    run.settings.output_interval = 0.1;
    let reference = simulate(&c, &run.inputs, &run.settings);
    let sim = Simulator::with_inputs(&c, &run.inputs, &run.settings).unwrap();
    let cols = columns(&sim);
    let ours = host(sim, reference.stop_time, 1e-3, 0.1);
    let (a, b) = (
        times_of(&ours.events, "gear"),
        times_of(&reference.events, "gear"),
    );
    assert!(a.len() >= 4, "{a:?}");
    assert_eq!(a.len(), b.len(), "{a:?}\n{b:?}");
    for ((ta, wa), (tb, wb)) in a.iter().zip(&b) {
        // The same switch (the engine speed in the message is rounded to a turn).
        assert_eq!(wa.split(" at ").next(), wb.split(" at ").next());
        assert!((ta - tb).abs() < 1e-4, "{wa}: {ta} against {tb}");
    }
    let d = largest(&cols, &ours, &reference, "unit0_vx_m_s");
    println!("{} gear events; forward speed within {d:.2e} m/s", a.len());
    assert!(d < 1e-4, "{d}");
}

#[test]
fn turning_round_and_the_abs_are_discrete_changes_as_in_simulate() {
    for (id, sets, word) in [
        ("stop-and-reverse", &[][..], "direction of travel"),
        ("straight-braking", &[][..], "brakes"),
        (
            "brake-in-turn",
            &[("abs", 1.0), ("decel_g", 0.7)][..],
            "ABS regulating",
        ),
    ] {
        let (c, mut run) = prepared(id, sets);
        run.settings.output_interval = 0.1;
        let reference = simulate(&c, &run.inputs, &run.settings);
        let sim = Simulator::with_inputs(&c, &run.inputs, &run.settings).unwrap();
        let cols = columns(&sim);
        let ours = host(sim, reference.stop_time, 1e-3, 0.1);
        let (a, b) = (
            times_of(&ours.events, word),
            times_of(&reference.events, word),
        );
        println!(
            "{id}: {a:?} against {b:?}; stop {:?} against {:?} at {}",
            ours.stop, reference.stop, reference.stop_time
        );
        assert!(!b.is_empty());
        assert_eq!(a.len(), b.len());
        for ((ta, wa), (tb, _)) in a.iter().zip(&b) {
            assert!((ta - tb).abs() < 0.02, "{wa}: {ta} against {tb}");
        }
        let d = largest(&cols, &ours, &reference, "unit0_x_m");
        let a = largest(&cols, &ours, &reference, "phi1_rad");
        println!("{id}: position within {d:.2e} m, φ1 within {a:.2e} rad");
        assert!(d < 1e-3, "{id}: {d}");
        assert!(a < 1e-6, "{id}: {a}");
    }
}

#[test]
fn the_first_model_exchange_call_hands_the_state_over() {
    let (c, run) = prepared("pbs-lane-change", &[("calibrate", 0.0)]);
    let mut sim = Simulator::with_inputs(&c, &run.inputs, &run.settings).unwrap();
    sim.advance_to(1.0).unwrap();
    let held = sim.continuous_states().to_vec();
    assert!(!sim.in_exchange());
    // Setting the time enters the exchange from the simulator's own state.
    sim.set_time(1.0).unwrap();
    assert!(sim.in_exchange());
    assert_eq!(sim.continuous_states(), &held[..]);
    let e = sim.advance_to(2.0).unwrap_err();
    assert!(e.to_string().contains("Model Exchange"), "{e}");
    assert!(sim.set_time(f64::NAN).is_err());
    assert!(sim.set_continuous_states(&held[1..]).is_err());
}
