//! Reversing (`driver/reverse.rs`, `kinematics.rs`, `manoeuvre/reversing.rs`): the open-loop
//! instability of a backing combination, the LQ driver's convergence and tracking, mirror
//! symmetry, and the steady reversing turn against the kinematic chain.

use std::f64::consts::PI;

use roadtrain::drive::{BrakeApplication, BrakeLevel, BrakeUnits};
use roadtrain::driver::{Path, ReverseLaw, Reverser, SpeedControl, SteerInput};
use roadtrain::kinematics::KinematicChain;
use roadtrain::manoeuvre;
use roadtrain::measure::reversing::road_width;
use roadtrain::measure::Geometry;
use roadtrain::road::Road;
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{presets, Combination};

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

/// The EMS's jackknife limits at the reversing driver's lock.
fn limits(c: &Combination) -> [f64; 8] {
    let chain = KinematicChain::new(c).unwrap();
    let path = Path::builder(0.0, 0.0, PI).straight(1.0).build();
    ReverseLaw::new(chain, &Reverser::new(path)).unwrap().limits
}

#[test]
fn open_loop_reversing_folds_and_the_driver_straightens_it() {
    let c = ems();
    // Open loop, straight steer, backing at 5 km/h from a 5° kink at the drawbar: the
    // kink grows until the chain folds.
    let v = -5.0 / 3.6;
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target: v },
        v,
    );
    inputs.initial_articulation = vec![5f64.to_radians(), 0.0];
    let t = simulate(&c, &inputs, &Settings::new(120.0));
    eprintln!("open loop from 5°: {} at {:.1} s", t.stop, t.stop_time);
    assert!(
        matches!(
            t.stop,
            StopReason::Jackknife { .. } | StopReason::TrailerSwing { .. }
        ),
        "{}",
        t.stop
    );
    // A hinge's own limit ends the run there, the others keep the run's.
    let mut s = Settings::new(120.0);
    s.hinge_limits[0] = 0.2;
    let tight = simulate(&c, &inputs, &s);
    eprintln!(
        "open loop, hinge 1 held to 0.2 rad: {} at {:.1} s",
        tight.stop, tight.stop_time
    );
    assert!(
        matches!(tight.stop, StopReason::Jackknife { hinge: 1, limit } | StopReason::TrailerSwing { hinge: 1, limit } if limit == 0.2),
        "{}",
        tight.stop
    );
    assert!(tight.stop_time < t.stop_time);
    assert!((tight.last("phi1_rad").abs() - 0.2).abs() < 1e-6);
    // The bare law, from the same kink and 0.2 m beside the line: onto it, straight. From
    // 0.3 m it saturates the lock and the chain folds: a linear law's reach is limited.
    let bare = |offset: f64| {
        run(
            &c,
            "reverse-straight",
            &[("lateral_offset_m", offset), ("planned", 0.0)],
        )
    };
    let t = bare(0.2);
    assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
    let e = t.last("driver_lateral_error_m");
    let (p1, p2) = (t.last("phi1_rad"), t.last("phi2_rad"));
    eprintln!(
        "reverse-straight, bare law, from 5°, 0.2 m off: peak error {:.3} m, final {e:.1e} m, φ {p1:.1e} / {p2:.1e} rad, peak φ {:.1}° / {:.1}°",
        peak(&t, "driver_lateral_error_m"),
        peak(&t, "phi1_rad").to_degrees(),
        peak(&t, "phi2_rad").to_degrees()
    );
    assert!(e.abs() < 0.01 && p1.abs() < 1e-3 && p2.abs() < 1e-3);
    let t = bare(0.3);
    eprintln!("reverse-straight, bare law, from 5°, 0.3 m off: {}", t.stop);
    assert!(matches!(
        t.stop,
        StopReason::Jackknife { .. } | StopReason::TrailerSwing { .. }
    ));
    // Along an approach planned from where it stands (driver/plan.rs), from 15° and 5 m
    // beside the line: onto it, straight, following the plan closely.
    let t = run(
        &c,
        "reverse-straight",
        &[("lateral_offset_m", 5.0), ("articulation_deg", 15.0)],
    );
    assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
    let e = t.last("driver_lateral_error_m");
    let (p1, p2) = (t.last("phi1_rad"), t.last("phi2_rad"));
    let worst = peak(&t, "driver_lateral_error_m");
    eprintln!(
        "reverse-straight, planned, from 15°, 5 m off: within {worst:.3} m of the plan, final {e:.1e} m, φ {p1:.1e} / {p2:.1e} rad, peak φ {:.1}° / {:.1}° (limits {:.1}° / {:.1}°)",
        peak(&t, "phi1_rad").to_degrees(),
        peak(&t, "phi2_rad").to_degrees(),
        limits(&c)[0].to_degrees(),
        limits(&c)[1].to_degrees()
    );
    assert!(worst < 0.2 && e.abs() < 0.01 && p1.abs() < 1e-3 && p2.abs() < 1e-3);
}

/// The drawbar's jackknife limit, from the kinematic chain with its axle groups as their
/// no-slip points, checked on the full model: backing at walking speed at full lock, a kink
/// inside the limit closes and one beyond it opens further. (The runs start with the chain
/// at rest in yaw; the first metre's transient opens the kink by ~3°, so each is read from
/// t = 1 s on.)
#[test]
fn at_full_lock_the_drawbar_recovers_inside_its_jackknife_limit_only() {
    let c = ems();
    let limit = limits(&c)[0];
    let lock = Reverser::new(Path::builder(0.0, 0.0, PI).straight(1.0).build()).max_angle;
    let v = -1.0;
    let run = |phi1: f64| {
        let mut inputs = Inputs::new(
            SteerInput::Constant { angle: lock },
            SpeedControl::Hold { target: v },
            v,
        );
        inputs.initial_articulation = vec![phi1, 0.0];
        let mut s = Settings::new(4.0);
        s.output_interval = 0.5;
        let t = simulate(&c, &inputs, &s);
        assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
        let phi = t.get("phi1_rad");
        assert_eq!(t.get("t_s")[2], 1.0);
        (phi[2], t.last("phi1_rad"))
    };
    let (inside, beyond) = (run(limit - 3f64.to_radians()), run(limit));
    eprintln!(
        "drawbar limit {:.2}°, full lock backing at 1 m/s: from {:.2}° at 1 s to {:.2}° at 4 s, from {:.2}° to {:.2}°",
        limit.to_degrees(),
        inside.0.to_degrees(),
        inside.1.to_degrees(),
        beyond.0.to_degrees(),
        beyond.1.to_degrees()
    );
    assert!(inside.0 < limit && inside.1 < inside.0);
    assert!(beyond.0 > limit && beyond.1 > beyond.0);
}

/// Must-show: the EMS backs along a 90° curve of 20 m radius at 5 km/h with its last axle
/// within 0.2 m of the path and every hinge within its jackknife limit; the mirrored run
/// is its mirror image.
#[test]
fn the_ems_backs_into_a_bay_around_a_90_degree_curve_of_20_m() {
    let c = ems();
    let t = run(&c, "reverse-90-bay", &[]);
    assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
    let lim = limits(&c);
    let e = peak(&t, "driver_lateral_error_m");
    let (p1, p2) = (peak(&t, "phi1_rad"), peak(&t, "phi2_rad"));
    eprintln!(
        "reverse-90-bay, R 20 m, 5 km/h: peak rear-axle error {e:.3} m, final {:.3} m, peak φ {:.1}° / {:.1}° (limits {:.1}° / {:.1}°), peak steer {:.1}°",
        t.last("driver_lateral_error_m"),
        p1.to_degrees(),
        p2.to_degrees(),
        lim[0].to_degrees(),
        lim[1].to_degrees(),
        peak(&t, "steer_rad").to_degrees()
    );
    assert!(e <= 0.2, "tracking error {e} m");
    assert!(p1 < lim[0] && p2 < lim[1]);
    let m = run(&c, "reverse-90-bay", &[("direction", -1.0)]);
    for col in [
        "steer_rad",
        "phi1_rad",
        "phi2_rad",
        "driver_lateral_error_m",
        "unit2_y_m",
    ] {
        let worst = t
            .get(col)
            .iter()
            .zip(m.get(col))
            .fold(0.0f64, |w, (a, b)| w.max((a + b).abs()));
        assert!(worst < 1e-9, "{col}: mirrored runs differ by {worst:e}");
    }
}

/// Backing steadily on a circle, the articulation angles settle where the kinematic chain's
/// steady turn puts them — the same angles as forwards (`kinematics.rs`).
#[test]
fn steady_reversing_on_a_circle_holds_the_kinematic_articulation() {
    let c = ems();
    let radius = 25.0;
    let k = 1.0 / radius;
    let path = Path::builder(0.0, 0.0, PI)
        .straight(5.0)
        .clothoid(20.0, k)
        .arc(radius, 1.5 * PI)
        .build();
    let chain = KinematicChain::new(&c).unwrap();
    let law = ReverseLaw::new(chain.clone(), &Reverser::new(path.clone())).unwrap();
    let speed = 3.0 / 3.6;
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target: -speed },
        -speed,
    );
    inputs.reverse = Some(law);
    let mut s = Settings::new(path.length() / speed);
    s.output_interval = 0.1;
    let t = simulate(&c, &inputs, &s);
    assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
    let mut phi = [0.0; 2];
    chain.steady_for_last(-k, &mut phi).unwrap();
    let (p1, p2) = (t.last("phi1_rad"), t.last("phi2_rad"));
    eprintln!(
        "reversing on R = 25 m at 3 km/h: φ {p1:.4} / {p2:.4} rad, kinematic {:.4} / {:.4} rad",
        phi[0], phi[1]
    );
    // The axle groups enter as their no-slip points, solved along the chain with the
    // scrub forces they pass on (`kinematics::no_slip_point`); what is left is the
    // centripetal load of 3 km/h and the tyres' nonlinearity (measured 3e-4 / 4e-4 rad; with
    // each group's load-weighted centre instead it was 5e-3 / 9e-3 rad).
    assert!((p1 - phi[0]).abs() < 1e-3 && (p2 - phi[1]).abs() < 1e-3);
}

/// Rolling backwards freely, the run stops when the backward speed falls below the stop
/// speed — the stop event looks along the direction of travel.
#[test]
fn a_free_rolling_reverse_stops_at_the_stop_speed() {
    let c = ems();
    let inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::FreeRolling,
        -2.0,
    );
    let t = simulate(&c, &inputs, &Settings::new(300.0));
    assert!(matches!(t.stop, StopReason::Stopped { .. }), "{}", t.stop);
    let u = t.last("unit0_vx_m_s");
    assert!((u + 0.1).abs() < 1e-6, "{u}");
    assert!(t.last("unit0_x_m") < -1.0);
}

/// Forwards, a stop and backwards through standstill: the run goes through zero without a
/// stop event, NaN or force spike, and the tyres' work equals the kinetic energy's change
/// (dT/dt = Σ F_x v − Σ k |u|³ on the straight; 2 ms samples).
#[test]
fn stop_and_reverse_goes_through_standstill_and_balances_energy() {
    let c = ems();
    let m = manoeuvre::find("stop-and-reverse").unwrap();
    let mut r = m.prepare(&c, &m.values(&[]).unwrap()).unwrap();
    r.settings.output_interval = 0.002;
    let t = simulate(&c, &r.inputs, &r.settings);
    assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
    assert!(t.first_non_finite().is_none());
    // Straight there and back: the road it sweeps is its widest body, centred.
    let (width, from_edge) = road_width(&Geometry::new(&c, &t));
    let widest = c
        .units
        .iter()
        .map(|u| 2.0 * u.body.half_width)
        .fold(0.0f64, f64::max);
    assert!((width - widest).abs() < 1e-9 && (from_edge - 0.5 * widest).abs() < 1e-9);
    let change = t
        .events
        .iter()
        .find(|e| {
            e.what
                .starts_with("direction of travel changed: now backwards")
        })
        .expect("a direction change");
    let time = t.get("t_s");
    let v = t.get("unit0_vx_m_s");
    assert!(
        v[v.len() - 1] < -1.3,
        "backing at the end: {}",
        v[v.len() - 1]
    );
    let fx: Vec<f64> = (0..t.len())
        .map(|k| {
            c.wheels
                .iter()
                .map(|w| t.get(&format!("wheel_{}_fx_n", w.name))[k])
                .sum()
        })
        .collect();
    let drag = c.drag_coefficient();
    let (mut work, mut gross) = (0.0, 0.0);
    for k in 1..t.len() {
        let p = |k: usize| fx[k] * v[k] - drag * v[k] * v[k] * v[k].abs();
        work += 0.5 * (p(k) + p(k - 1)) * (time[k] - time[k - 1]);
        gross += 0.5 * (p(k).abs() + p(k - 1).abs()) * (time[k] - time[k - 1]);
    }
    let e = t.get("kinetic_energy_j");
    let de = e[e.len() - 1] - e[0];
    eprintln!(
        "stop-and-reverse: direction change at {:.2} s; ΔT {de:.1} J, ∫ P dt {work:.1} J, ∫ |P| dt {gross:.1} J",
        change.time
    );
    assert!((work - de).abs() < 2e-3 * gross, "{work} vs {de}");
    // No spike: the tyres never push harder than the speed controller's limit allows
    // (2 m/s² of the whole mass), least of all at standstill.
    let worst = fx.iter().fold(0.0f64, |w, f| w.max(f.abs()));
    let near = (0..t.len())
        .filter(|&k| (time[k] - change.time).abs() < 1.0)
        .fold(0.0f64, |w, k| w.max(fx[k].abs()));
    eprintln!(
        "largest Σ F_x {worst:.0} N, within 1 s of the change {near:.0} N (limit {:.0} N)",
        2.0 * c.total_mass()
    );
    assert!(worst <= 2.0 * c.total_mass());
}

/// Parked on a 10 % grade with every wheel braked, and with the wheels steered over at
/// standstill: the combination does not creep.
#[test]
fn a_braked_combination_at_rest_does_not_creep_on_a_grade_or_when_steered() {
    let c = ems();
    let lock = BrakeApplication {
        units: BrakeUnits::All,
        axle: None,
        side: None,
        level: BrakeLevel::Lock,
        start: 0.0,
        ramp: 0.0,
    };
    for (what, grade, steer) in [
        ("10 % grade", 0.10, SteerInput::Constant { angle: 0.0 }),
        (
            "steered at rest",
            0.0,
            SteerInput::Ramp {
                angle: 0.5,
                rate: 0.25,
                start: 1.0,
            },
        ),
    ] {
        let mut inputs = Inputs::new(steer, SpeedControl::FreeRolling, 0.0);
        inputs.brakes = vec![lock];
        inputs.road = Road::uniform(grade, 0.0);
        let mut s = Settings::new(30.0);
        s.stop_speed = f64::NEG_INFINITY;
        let t = simulate(&c, &inputs, &s);
        assert_eq!(t.stop, StopReason::EndTime, "{what}: {}", t.stop);
        let x = t.get("unit0_x_m");
        let k10 = t.get("t_s").iter().position(|&s| s >= 10.0).unwrap();
        let (settle, creep) = (x[k10], x[x.len() - 1] - x[k10]);
        eprintln!(
            "{what}: settles {settle:.2e} m in 10 s, then creeps {creep:.2e} m in 20 s; final speed {:.1e} m/s",
            t.last("unit0_vx_m_s")
        );
        assert!(settle.abs() < 0.05 && creep.abs() < 1e-4, "{what}");
    }
}

/// The three-point turn goes forwards, backwards under the reversing driver and forwards
/// again through two standstills without a stop event, NaN or force spike, the hinges within
/// their limits, and the last axle on its path backwards.
#[test]
fn a_three_point_turn_changes_direction_twice_and_completes() {
    let c = ems();
    let t = run(&c, "three-point-turn", &[]);
    assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
    assert!(t.first_non_finite().is_none());
    let changes: Vec<f64> = t
        .events
        .iter()
        .filter(|e| e.what.starts_with("direction of travel changed"))
        .map(|e| e.time)
        .collect();
    assert_eq!(changes.len(), 2, "{:?}", t.events);
    let time = t.get("t_s");
    let e = t.get("driver_lateral_error_m");
    let back = (0..t.len())
        .filter(|&k| time[k] > changes[0] && time[k] < changes[1])
        .fold(0.0f64, |m, k| m.max(e[k].abs()));
    let lim = limits(&c);
    let (p1, p2) = (peak(&t, "phi1_rad"), peak(&t, "phi2_rad"));
    let fx = (0..t.len()).fold(0.0f64, |m, k| {
        m.max(
            c.wheels
                .iter()
                .map(|w| t.get(&format!("wheel_{}_fx_n", w.name))[k])
                .sum::<f64>()
                .abs(),
        )
    });
    eprintln!(
        "three-point turn: direction changes at {:.2} s and {:.2} s; backwards the last axle within {back:.3} m of its path; peak φ {:.1}° / {:.1}°, steer {:.1}°, Σ F_x {fx:.0} N; turned {:.1}°",
        changes[0],
        changes[1],
        p1.to_degrees(),
        p2.to_degrees(),
        peak(&t, "steer_rad").to_degrees(),
        t.last("unit0_heading_rad").to_degrees()
    );
    assert!(back < 0.2, "{back}");
    assert!(p1 < lim[0] && p2 < lim[1]);
    assert!(fx <= 2.0 * c.total_mass());
    // The road it needs: at least what each body needs turned to its final heading (a
    // rectangle of length l and width w across a road at θ spans l |sin θ| + w |cos θ|).
    let g = Geometry::new(&c, &t);
    let (width, from_edge) = road_width(&g);
    let turned = (0..c.n_units())
        .map(|i| {
            let b = &c.units[i].body;
            let theta = t.last(&format!("unit{i}_heading_rad"));
            (b.front - b.rear) * libm::sin(theta).abs()
                + 2.0 * b.half_width * libm::cos(theta).abs()
        })
        .fold(0.0f64, f64::max);
    eprintln!(
        "three-point turn: sweeps a road {width:.2} m wide (the truck's centre {from_edge:.2} m from its right edge at the start); the widest unit at its final heading alone spans {turned:.2} m"
    );
    assert!(width >= turned && from_edge > 0.0 && from_edge < width);
}

/// The stepping simulator (the FMUs' engine) turns round when its target-speed channel asks
/// for the other direction, and a state saved while backing restores bit for bit.
#[test]
fn the_stepping_simulator_backs_up_when_its_target_turns_negative() {
    use roadtrain::simulator::{Simulator, SimulatorSettings};
    let c = ems();
    let v = 5.0 / 3.6;
    let mut sim = Simulator::new(&c, &SimulatorSettings::new(v)).unwrap();
    sim.advance_to(5.0).unwrap();
    sim.set_input("target_speed_m_s", -v).unwrap();
    let mut events = Vec::new();
    for k in 1..=60 {
        let a = sim.advance_to(5.0 + 0.5 * k as f64).unwrap();
        assert!(a.stop.is_none(), "{:?}", a.stop);
        events.extend(a.events.iter().map(|e| e.what.clone()));
    }
    assert!(
        events
            .iter()
            .any(|e| e.starts_with("direction of travel changed: now backwards")),
        "{events:?}"
    );
    let u = sim.output("unit0_vx_m_s").unwrap();
    assert!((u + v).abs() < 0.01, "{u}");
    let saved = sim.state();
    sim.advance_to(40.0).unwrap();
    let later = sim.outputs().to_vec();
    sim.set_state(&saved).unwrap();
    sim.advance_to(40.0).unwrap();
    assert_eq!(sim.outputs(), &later[..]);
}
