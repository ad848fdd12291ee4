//! Anti-lock braking against the physics it must respect: with ABS the EMS stops from 80 km/h
//! without a locked wheel, decelerating within a stated fraction of what its tyres' peak
//! friction allows and stopping shorter than with locked wheels (the tyres' sliding friction
//! is below their peak); braking in a turn, ABS keeps the trailers in line where locked wheels
//! let them swing.

use roadtrain::forces::WheelForces;
use roadtrain::manoeuvre;
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{presets, Combination};

fn ems() -> Combination {
    presets::load(presets::DEFAULT).unwrap().unwrap()
}

/// The EMS with a fixed brake balance: the demand shared by the static axle loads (a
/// combination without a load-sensing EBS).
fn ems_static() -> Combination {
    let text = presets::find(presets::DEFAULT).unwrap().toml.replace(
        "brake_distribution = \"load_sensing\"",
        "brake_distribution = \"static\"",
    );
    roadtrain::vehicle::from_toml(&text, "ems-static.toml").unwrap()
}

/// As [`run`], on [`ems_static`].
fn run_static(name: &str, sets: &[(&str, f64)]) -> Trajectory {
    let m = manoeuvre::find(name).unwrap();
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let v = m.values(&sets).unwrap();
    m.run(&ems_static(), &v).unwrap()
}

/// A catalogue manoeuvre with `sets` on the EMS.
fn run(name: &str, sets: &[(&str, f64)]) -> Trajectory {
    let m = manoeuvre::find(name).unwrap();
    let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let v = m.values(&sets).unwrap();
    m.run(&ems(), &v).unwrap()
}

fn locks(t: &Trajectory) -> Vec<String> {
    t.events
        .iter()
        .filter(|e| e.what.starts_with("wheel lock"))
        .map(|e| format!("{:.3} s: {}", e.time, e.what))
        .collect()
}

/// The wheel locks above ABS's cut-out speed (below it UN R13 Annex 13 lets wheels lock, and
/// the channels hold their caps).
fn locks_regulated(t: &Trajectory) -> Vec<String> {
    let (time, v) = (t.get("t_s"), t.get("unit0_vx_m_s"));
    t.events
        .iter()
        .filter(|e| e.what.starts_with("wheel lock"))
        .filter(|e| {
            let k = time
                .iter()
                .position(|&s| s >= e.time)
                .unwrap_or(time.len() - 1);
            v[k] >= roadtrain::abs::CUT_OUT
        })
        .map(|e| format!("{:.3} s: {}", e.time, e.what))
        .collect()
}

/// Distance the tractor covers from `t0` to the end of the run \[m\].
fn distance_from(t: &Trajectory, t0: f64) -> f64 {
    let (time, x) = (t.get("t_s"), t.get("unit0_x_m"));
    let k = time.iter().position(|&s| s >= t0).unwrap();
    x[x.len() - 1] - x[k]
}

/// Σ of every tyre's peak braking force at its static load on road `mu`, over the total
/// mass: the deceleration an ideal brake distribution reaches on the tyres' peaks \[m/s²\].
fn peak_deceleration(c: &Combination, mu: f64) -> f64 {
    let wheels = WheelForces::<f64>::new(c);
    let scale = mu / roadtrain::DRY_ROAD_FRICTION;
    let force: f64 = (0..c.wheels.len())
        .map(|w| wheels.braking_peak(w, c.wheels[w].static_load, scale).1)
        .sum();
    force / c.total_mass()
}

/// The locked stop's deceleration as the tyre inspector predicts it \[m/s²\]: Σ over the tyres
/// of the sliding friction (κ = −1) the inspector prints at `load(tyre)` × that load, over
/// the total mass. `load` gives (inspector axle, mean load of one of its tyres \[N\]) → the
/// loads of all the axle's tyres, `None` for the static loads.
fn sliding_deceleration(c: &Combination, mu: f64, t: Option<(&Trajectory, usize, usize)>) -> f64 {
    use roadtrain::tyre::inspect::{axle_tyres, inspect_at};
    let mut force = 0.0;
    for at in axle_tyres(c) {
        // The loads of this axle's tyres: static, or their means over the window of `t`.
        let loads: Vec<f64> = match t {
            None => {
                let axle = &c.units.iter().find(|u| u.name == at.unit).unwrap().axles[at.axle - 1];
                vec![axle.static_load]
            }
            Some((t, k0, k1)) => t
                .columns
                .iter()
                .filter(|col| {
                    col.name.starts_with(&format!("wheel_{}_", at.name()))
                        && col.name.ends_with("_fz_n")
                })
                .map(|col| col.values[k0..k1].iter().sum::<f64>() / (k1 - k0) as f64)
                .collect(),
        };
        for load in loads {
            // The inspector's report at this load (a multiple of the one tyre's static load).
            let factor = match t {
                None => 1.0,
                Some(_) => load / at.static_load,
            };
            let case = if t.is_some() { "scaled" } else { "static" };
            let r = inspect_at(c, mu, &[factor])
                .into_iter()
                .find(|r| r.axle_name == at.name() && r.load_case == case)
                .unwrap();
            force += r.realised.sliding_mu_x * load;
        }
    }
    force / c.total_mass()
}

#[test]
fn abs_stops_the_ems_from_80_without_lock_near_the_peak_deceleration() {
    let c = ems();
    let g = roadtrain::loads::GRAVITY;
    for mu in [0.8, 0.32] {
        // A 1 g demand, above the road, shared by the axle loads of the moment (the preset's
        // load-sensing EBS: braking pitches the dolly onto its front axle, 2.4 × its static
        // load, and a share by the static loads would hold that axle below its grip; see
        // the test below).
        let sets = |abs: f64| [("decel_g", 1.0), ("mu", mu), ("abs", abs)];
        let locked = run("straight-braking", &sets(0.0));
        let abs = run("straight-braking", &sets(1.0));
        for t in [&locked, &abs] {
            assert!(matches!(t.stop, StopReason::Stopped { .. }), "{:?}", t.stop);
        }
        assert!(
            locks(&locked).len() >= 10,
            "locked run: {:?}",
            locks(&locked)
        );
        assert!(
            locks_regulated(&abs).is_empty(),
            "μ {mu}: ABS run locked {:?}",
            locks(&abs)
        );
        assert!(abs
            .events
            .iter()
            .any(|e| e.what.starts_with("ABS regulating")));
        // Mean deceleration from full application (1.3 s) to the ABS cut-out speed.
        let (time, v) = (abs.get("t_s"), abs.get("unit0_vx_m_s"));
        let k0 = time.iter().position(|&s| s >= 1.3).unwrap();
        let k1 = v.iter().position(|&s| s < roadtrain::abs::CUT_OUT).unwrap();
        let mean = (v[k0] - v[k1]) / (time[k1] - time[k0]);
        let ideal = peak_deceleration(&c, mu);
        println!("μ {mu}: {:.1} %", 100.0 * mean / ideal);
        assert!(
            mean >= 0.85 * ideal && mean <= 1.02 * ideal,
            "μ {mu}: ABS decelerates at {mean:.3} m/s², the tyres' peaks allow {ideal:.3}"
        );
        // Stopping distances from the brake application at 1 s: ABS stops shorter than the
        // locked wheels (sliding friction below peak), longer than the ideal peak stop.
        let (d_abs, d_locked) = (distance_from(&abs, 1.0), distance_from(&locked, 1.0));
        let v0: f64 = 80.0 / 3.6;
        let d_ideal = v0 * v0 / (2.0 * ideal);
        assert!(
            d_abs < d_locked && d_abs > d_ideal && d_abs > 0.85 * d_locked,
            "μ {mu}: ABS {d_abs:.2} m, locked {d_locked:.2} m, ideal {d_ideal:.2} m"
        );
        // The road's own bound: no stop is shorter than v²/(2μg) after the 0.3 s brake rise
        // (during a linear rise to μg the combination covers v0·τ − μgτ²/6 and sheds μgτ/2).
        let tau = 0.3;
        let a_max = mu * g;
        let v1 = v0 - a_max * tau / 2.0;
        let d_bound = v0 * tau - a_max * tau * tau / 6.0 + v1 * v1 / (2.0 * a_max);
        assert!(
            d_abs > d_bound,
            "μ {mu}: ABS {d_abs:.2} m, the road's bound {d_bound:.2} m"
        );
        // Adhesion utilisation (UN R13 Annex 13 asks ≥ 0.75): the mean deceleration over the
        // road's friction.
        let utilisation = mean / a_max;
        assert!(
            utilisation >= 0.85,
            "μ {mu}: adhesion utilisation {utilisation:.3}"
        );
        // The locked stop decelerates at the sliding friction the inspector prints at the
        // loads the stop carries (`roadtrain tyre --load-factor`), within 1 % (what is left
        // is air drag, rolling resistance and the one dolly axle pitching unloads to 4 % of its
        // static load, which does not lock). At the static loads the inspector's figure is
        // higher: pitching moves the dolly's front axle to 2.6 × its static load, where this
        // load-sensitive tyre slides at 0.58 of its load against 0.67.
        let (time, v) = (locked.get("t_s"), locked.get("unit0_vx_m_s"));
        let k0 = time.iter().position(|&s| s >= 1.3).unwrap();
        let k1 = v.iter().position(|&s| s < 3.0).unwrap();
        let locked_mean = (v[k0] - v[k1]) / (time[k1] - time[k0]);
        let sliding = sliding_deceleration(&c, mu, Some((&locked, k0, k1)));
        let sliding_static = sliding_deceleration(&c, mu, None);
        assert!(
            (locked_mean / sliding - 1.0).abs() < 0.01,
            "μ {mu}: locked wheels decelerate at {locked_mean:.3} m/s², the sliding friction at the stop's loads gives {sliding:.3}"
        );
        assert!(
            sliding_static > sliding,
            "μ {mu}: the sliding friction at the static loads gives {sliding_static:.3} m/s², at the stop's loads {sliding:.3}"
        );
        println!(
            "μ {mu}: adhesion utilisation {utilisation:.3}; road bound {d_bound:.2} m; locked {locked_mean:.3} m/s² against sliding {sliding:.3} at the stop's loads ({sliding_static:.3} at the static loads)"
        );
        println!(
            "μ {mu}: ABS {d_abs:.2} m ({mean:.3} m/s² against {ideal:.3} = {:.1} %), locked {d_locked:.2} m, ideal {d_ideal:.2} m",
            100.0 * mean / ideal
        );
    }
}

#[test]
fn a_load_sensing_brake_share_lets_abs_use_the_road_where_a_static_share_cannot() {
    // The EMS at a 1 g demand on the dry road, its demand shared by the static axle loads or
    // by those of the moment: pitching loads the dolly's front axle to 2.4 × its static load,
    // which a static share holds below its grip.
    let utilisation = |distribution: &str| {
        let text = presets::find(presets::DEFAULT).unwrap().toml.replace(
            "brake_distribution = \"load_sensing\"",
            &format!("brake_distribution = \"{distribution}\""),
        );
        let c = roadtrain::vehicle::from_toml(&text, "ems.toml").unwrap();
        let m = manoeuvre::find("straight-braking").unwrap();
        let sets: Vec<(String, f64)> = vec![("decel_g".into(), 1.0), ("abs".into(), 1.0)];
        let t = m.run(&c, &m.values(&sets).unwrap()).unwrap();
        let (time, v) = (t.get("t_s"), t.get("unit0_vx_m_s"));
        let k0 = time.iter().position(|&s| s >= 1.3).unwrap();
        let k1 = v.iter().position(|&s| s < roadtrain::abs::CUT_OUT).unwrap();
        (v[k0] - v[k1]) / (time[k1] - time[k0]) / (0.8 * roadtrain::loads::GRAVITY)
    };
    let (fixed, sensing) = (utilisation("static"), utilisation("load_sensing"));
    println!("adhesion utilisation at 1 g: static share {fixed:.3}, load sensing {sensing:.3}");
    assert!(
        fixed < 0.85 && sensing >= 0.85,
        "static {fixed}, load sensing {sensing}"
    );
}

#[test]
fn braking_in_a_turn_abs_keeps_the_trailers_in_line_where_locked_wheels_swing_them() {
    // The reference: a gentle 0.2 g stop on the same curve, which locks nothing. Slowing on
    // the curve raises the articulation towards its low-speed (kinematic) value; a trailer
    // kept in line does no more than that.
    // On a wet road, μ 0.5 (on the dry road locked wheels slide the combination on without
    // swinging it on this curve), with a fixed brake balance (the load-sensing share locks
    // the wheels in another order, and the swing of the second hinge stays below 2.5 ×).
    let gentle = run_static("brake-in-turn", &[("decel_g", 0.2), ("mu", 0.5)]);
    assert!(locks(&gentle).is_empty());
    let sets = |abs: f64| [("decel_g", 1.5), ("abs", abs), ("mu", 0.5)];
    let locked = run_static("brake-in-turn", &sets(0.0));
    let abs = run_static("brake-in-turn", &sets(1.0));
    assert!(locks_regulated(&abs).is_empty(), "{:?}", locks(&abs));
    assert!(locks(&locked).len() >= 10);
    for t in [&gentle, &locked, &abs] {
        assert!(matches!(t.stop, StopReason::Stopped { .. }), "{:?}", t.stop);
    }
    for hinge in [1, 2] {
        let peak = |t: &Trajectory| {
            t.get(&format!("phi{hinge}_rad"))
                .iter()
                .fold(0.0f64, |m, p| m.max(p.abs()))
        };
        let (reference, with_abs, with_lock) = (peak(&gentle), peak(&abs), peak(&locked));
        println!("hinge {hinge}: peak articulation, gentle stop {reference:.4} rad, ABS {with_abs:.4}, locked {with_lock:.4}");
        assert!(
            with_abs <= 1.1 * reference && with_lock > 2.5 * reference,
            "hinge {hinge}: gentle stop {reference:.4} rad, ABS {with_abs:.4}, locked {with_lock:.4}"
        );
    }
}

#[test]
fn locked_trailer_wheels_in_a_turn_still_end_in_a_trailer_swing() {
    // 80 km/h on R = 250 m, μ 0.36; the semitrailer's wheels locked (ABS off or failed), the
    // rest at the manoeuvre's 0.3 g by the static axle loads (a fixed brake balance: shared
    // by the loads of the moment the others brake harder and the combination stops before it
    // swings). A 45° limit ends the run as a trailer swing.
    let c = ems_static();
    let m = manoeuvre::find("brake-in-turn").unwrap();
    let sets: Vec<(String, f64)> = [("speed_kmh", 80.0), ("radius_m", 250.0), ("mu", 0.36)]
        .iter()
        .map(|(k, v)| (k.to_string(), *v))
        .collect();
    let values = m.values(&sets).unwrap();
    for abs in [false, true] {
        let mut run = m.prepare(&c, &values).unwrap();
        run.inputs.brakes.push(roadtrain::drive::BrakeApplication {
            units: roadtrain::drive::BrakeUnits::Unit(2),
            axle: None,
            side: None,
            level: roadtrain::drive::BrakeLevel::Lock,
            start: 6.0,
            ramp: 0.3,
        });
        run.settings.jackknife_limit = 45f64.to_radians();
        run.settings.abs = abs;
        let t = roadtrain::sim::simulate(&c, &run.inputs, &run.settings);
        if abs {
            assert!(matches!(t.stop, StopReason::Stopped { .. }), "{:?}", t.stop);
            assert!(locks(&t).is_empty(), "{:?}", locks(&t));
        } else {
            assert!(
                matches!(t.stop, StopReason::TrailerSwing { .. }),
                "locked trailer wheels: {:?} at {:.2} s",
                t.stop,
                t.stop_time
            );
            assert!(!locks(&t).is_empty());
        }
    }
}

#[test]
fn abs_runs_are_deterministic_and_abs_changes_nothing_below_the_lock() {
    // 0.3 g on a dry road locks nothing: ABS must not touch the run.
    let plain = run("straight-braking", &[("decel_g", 0.3)]);
    let abs = run("straight-braking", &[("decel_g", 0.3), ("abs", 1.0)]);
    assert!(!abs.events.iter().any(|e| e.what.starts_with("ABS")));
    let (a, b) = (plain.get("unit0_x_m"), abs.get("unit0_x_m"));
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(b)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "{worst}");
    let again = run("straight-braking", &[("decel_g", 1.0), ("abs", 1.0)]);
    let first = run("straight-braking", &[("decel_g", 1.0), ("abs", 1.0)]);
    assert_eq!(again.samples, first.samples);
}

/// Through the stepping simulator: a state saved while ABS regulates, restored after the run
/// went on, gives the same outputs bit for bit (the channels' phases, caps and sample clock
/// are part of the state), and the stepped run is the batch run within the integrator's
/// tolerance.
#[test]
fn a_state_saved_while_abs_regulates_restores_bit_for_bit() {
    use roadtrain::simulator::Simulator;
    let c = ems();
    let m = manoeuvre::find("straight-braking").unwrap();
    let sets = vec![("decel_g".to_string(), 1.0), ("abs".to_string(), 1.0)];
    let run = m.prepare(&c, &m.values(&sets).unwrap()).unwrap();
    let batch = roadtrain::sim::simulate(&c, &run.inputs, &run.settings);
    let mut sim = Simulator::with_inputs(&c, &run.inputs, &run.settings).unwrap();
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
    drive(&mut sim, 0.0, 2.0);
    assert!(sim
        .events()
        .iter()
        .any(|e| e.what.starts_with("ABS regulating")));
    let saved = sim.state();
    let first = drive(&mut sim, 2.0, 3.5);
    let x = sim.output("unit0_x_m").unwrap();
    let k = batch
        .get("t_s")
        .iter()
        .position(|&s| (s - 3.5).abs() < 1e-9)
        .unwrap();
    assert!(
        (x - batch.get("unit0_x_m")[k]).abs() < 1e-3,
        "{x} against {}",
        batch.get("unit0_x_m")[k]
    );
    sim.set_state(&saved).unwrap();
    let again = drive(&mut sim, 2.0, 3.5);
    assert_eq!(first.len(), again.len());
    for (a, b) in first.iter().zip(&again) {
        assert!(a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits()));
    }
}

#[test]
fn abs_follows_the_brakes_and_is_refused_without_them() {
    let p = presets::find(presets::DEFAULT).unwrap();
    let tag = "x_m = 7.40                        # spread 1.35 m";
    assert!(p.toml.contains(tag));
    // Every braked axle has ABS unless it says otherwise.
    assert!(ems()
        .units
        .iter()
        .flat_map(|u| &u.axles)
        .all(|a| a.abs == a.braked));
    let off = p.toml.replace(tag, &format!("{tag}\nabs = false"));
    let c = roadtrain::vehicle::from_toml_with(&off, "tag.toml", &|f| {
        presets::tyre_file(f)
            .map(str::to_string)
            .ok_or_else(|| format!("no {f}"))
    })
    .unwrap();
    assert!(!c.units[0].axles[2].abs && c.units[0].axles[2].braked);
    let bad = p
        .toml
        .replace(tag, &format!("{tag}\nbraked = false\nabs = true"));
    let e = roadtrain::vehicle::from_toml_with(&bad, "tag.toml", &|f| {
        presets::tyre_file(f)
            .map(str::to_string)
            .ok_or_else(|| format!("no {f}"))
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("tag.toml") && e.contains("axles[2].abs") && e.contains("braked = false"),
        "{e}"
    );
}

/// The stepping simulator (the FMU's core) with ABS and a grade from its settings: brake
/// torque inputs rising in 0.3 s to 4 × the lock torque lock wheels without ABS and none with
/// it; a simulator on a 4 % grade is `simulate` on it.
#[test]
fn the_stepping_simulator_brakes_with_abs_and_climbs_the_settings_grade() {
    use roadtrain::drive::Driveline;
    use roadtrain::road::Road;
    use roadtrain::simulator::{Simulator, SimulatorSettings};
    let c = ems();
    let u = 80.0 / 3.6;
    let dl = Driveline::new(&c);
    let braked = |abs: bool| {
        let mut s = SimulatorSettings::new(u);
        s.run.abs = abs;
        let mut sim = Simulator::new(&c, &s).unwrap();
        sim.set_input("speed_controller_on", 0.0).unwrap();
        // A brake valve's application: 1.5 × the lock torque, reached in 0.3 s.
        let mut t: f64 = 0.0;
        while t < 3.0 - 1e-9 {
            let share = (t / 0.3).min(1.0);
            for hub in dl.hubs.iter().filter(|h| h.braked) {
                for &w in &hub.wheels[..hub.n_wheels] {
                    let name = format!("wheel_{}_brake_torque_n_m", c.wheels[w].name);
                    let full = 1.5 * hub.static_load * hub.radius / hub.n_wheels as f64;
                    sim.set_input(&name, share * full).unwrap();
                }
            }
            t += 0.01;
            sim.advance_to(t).unwrap();
        }
        sim.events().to_vec()
    };
    let locks = |events: &[roadtrain::trajectory::Event]| {
        events
            .iter()
            .filter(|e| e.what.starts_with("wheel lock"))
            .count()
    };
    let (without, with) = (braked(false), braked(true));
    assert!(locks(&without) >= 10, "{without:?}");
    assert_eq!(locks(&with), 0, "{with:?}");
    assert!(with.iter().any(|e| e.what.starts_with("ABS regulating")));
    // A 4 % climb from the settings against `simulate` on the same road.
    let mut s = SimulatorSettings::new(u);
    s.road = Road::uniform(0.04, 0.0);
    s.run.duration = 5.0;
    let mut sim = Simulator::new(&c, &s).unwrap();
    sim.advance_to(5.0).unwrap();
    let mut inputs = roadtrain::sim::Inputs::new(
        roadtrain::driver::SteerInput::Constant { angle: 0.0 },
        roadtrain::driver::SpeedControl::Hold { target: u },
        u,
    );
    inputs.road = Road::uniform(0.04, 0.0);
    let t = roadtrain::sim::simulate(&c, &inputs, &roadtrain::sim::Settings::new(5.0));
    let x = sim.output("unit0_x_m").unwrap();
    assert!(
        (x - t.last("unit0_x_m")).abs() < 1e-4,
        "{x} against {}",
        t.last("unit0_x_m")
    );
    assert!(
        t.last("unit0_vx_m_s") < u,
        "the climb slows it: {}",
        t.last("unit0_vx_m_s")
    );
}
