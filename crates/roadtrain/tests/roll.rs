//! Dynamic roll (`roll.rs`) as physics: the steady roll of a turn against its closed form,
//! the limit in which it becomes the quasi-static transfer, and the roll mode of a free
//! oscillation against the linearisation's eigenvalue.

use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::loads::GRAVITY;
use roadtrain::sim::{simulate, simulate_from, Inputs, Model, Settings};
use roadtrain::stability::{linearise, Group, OperatingPoint};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{from_toml, presets, Combination};

fn hold(kmh: f64, steer: SteerInput) -> Inputs {
    Inputs::new(steer, SpeedControl::Hold { target: kmh / 3.6 }, kmh / 3.6)
}

/// Roll data of the two-axle truck: (roll stiffness N·m/rad, roll centre m, unsprung kg).
const AXLES: [(f64, f64, f64); 2] = [(6.0e5, 0.5, 700.0), (1.4e6, 0.8, 1100.0)];
const MASS: f64 = 18000.0;
const HEIGHT: f64 = 1.6;
const HALF_TRACK: f64 = 1.025;
const RADIUS: f64 = 0.5;

/// A two-axle rigid truck with dynamic roll: 18 t, CoG 1.6 m high, brush tyres whose
/// stiffness is proportional to load (so the axles' side forces do not depend on the side
/// transfer), tyres of vertical stiffness `kz` \[N/m\], roll centres `centres` \[m\].
fn truck(kz: f64, centres: [f64; 2], unsprung: [f64; 2]) -> Combination {
    truck_of_height(kz, centres, unsprung, HEIGHT)
}

/// [`truck`] with its centre of gravity `height` \[m\] high.
fn truck_of_height(kz: f64, centres: [f64; 2], unsprung: [f64; 2], height: f64) -> Combination {
    let axle = |k: usize, x: f64, extra: &str| {
        let (stiffness, _, _) = AXLES[k];
        format!(
            r#"
[[units.axles]]
x_m = {x}
half_track_m = {HALF_TRACK}
{extra}
roll_stiffness_n_m_per_rad = {stiffness}
roll_centre_height_m = {}
roll_damping_n_m_s_per_rad = 3.0e4
unsprung_mass_kg = {}
unsprung_cog_height_m = {RADIUS}
tyre = {{ model = "brush", cornering_stiffness_n_per_rad = 250000.0, load_exponent = 1.0, friction_coefficient = 1.5, vertical_stiffness_n_per_m = {kz}, rolling_radius_m = {RADIUS} }}
"#,
            centres[k], unsprung[k]
        )
    };
    let src = format!(
        r#"
name = "rigid"
roll = "dynamic"
idealised = true
[[units]]
name = "truck"
mass_kg = {MASS}
yaw_inertia_kg_m2 = 90000.0
roll_inertia_kg_m2 = 12000.0
cog_x_m = 4.0
cog_height_m = {height}
body = {{ length_m = 8.0, width_m = 2.55 }}
{}{}"#,
        axle(0, 1.0, "steering = \"driver\"\nackermann = false"),
        axle(1, 6.0, "driven = true"),
    );
    from_toml(&src, "rigid.toml").unwrap()
}

fn last(t: &Trajectory, name: &str) -> f64 {
    t.last(name)
}

/// Lateral force of an axle in the unit frame, from the recorded wheel forces.
fn axle_fy(t: &Trajectory, axle: &str) -> f64 {
    ["l", "r"]
        .iter()
        .map(|s| {
            let w = format!("wheel_{axle}_{s}");
            let d = last(t, &format!("{w}_steer_rad"));
            last(t, &format!("{w}_fx_n")) * libm::sin(d)
                + last(t, &format!("{w}_fy_n")) * libm::cos(d)
        })
        .sum()
}

/// The steady state of the roll equations (`roll.rs`) for a measured a_y and axle forces:
/// each axle φ_k = (K_k φ + F_k z_k + m_u a_y h_u)/(K_k + K_t,k − G_k) with G_k = (N_k −
/// m_u g) z_k + m_u g h_u (the weight's lateral shift as the axle rolls), and the body's
/// balance Σ K_k (φ − φ_k) = m_s a_y d + m_s g d φ − Σ F_k (z_k − h_ra), solved for φ.
fn steady_roll(c: &Combination, kz: f64, ay: f64, fy: [f64; 2], fz: [f64; 2]) -> (f64, [f64; 2]) {
    let u = &c.units[0];
    let loads = [u.axles[0].static_load, u.axles[1].static_load];
    let unsprung = [u.axles[0].roll.unsprung_mass, u.axles[1].roll.unsprung_mass];
    let centres = [u.axles[0].roll_centre_height, u.axles[1].roll_centre_height];
    let ms = MASS - unsprung[0] - unsprung[1];
    let hs = (MASS * HEIGHT - (unsprung[0] + unsprung[1]) * RADIUS) / ms;
    let h_ra = (loads[0] * centres[0] + loads[1] * centres[1]) / (loads[0] + loads[1]);
    let d = hs - h_ra;
    let kt = 2.0 * kz * HALF_TRACK * HALF_TRACK;
    // φ_k = a_k φ + b_k; the body: Σ K_k ((1 − a_k) φ − b_k) = rhs0 + m_s g d φ.
    let (mut lhs, mut rhs) = (-ms * GRAVITY * d, ms * ay * d);
    let mut ab = [(0.0, 0.0); 2];
    for k in 0..2 {
        let fk = fy[k] - unsprung[k] * ay;
        let g = (fz[k] - unsprung[k] * GRAVITY) * centres[k] + unsprung[k] * GRAVITY * RADIUS;
        let den = AXLES[k].0 + kt - g;
        ab[k] = (
            AXLES[k].0 / den,
            (fk * centres[k] + unsprung[k] * ay * RADIUS) / den,
        );
        lhs += AXLES[k].0 * (1.0 - ab[k].0);
        rhs += AXLES[k].0 * ab[k].1 - fk * (centres[k] - h_ra);
    }
    let phi = rhs / lhs;
    (phi, [ab[0].0 * phi + ab[0].1, ab[1].0 * phi + ab[1].1])
}

#[test]
fn the_steady_roll_of_a_turn_is_the_closed_form() {
    let kz = 8.0e5;
    let c = truck(kz, [0.5, 0.8], [700.0, 1100.0]);
    let t = simulate(
        &c,
        &hold(50.0, SteerInput::Constant { angle: 0.045 }),
        &Settings::new(40.0),
    );
    assert_eq!(t.stop, StopReason::EndTime);
    let ay = last(&t, "unit0_ay_m_s2");
    assert!(ay > 1.5 && ay < 3.0, "a_y = {ay}: a turn of about 0.25 g");
    let fy = [axle_fy(&t, "truck_a1"), axle_fy(&t, "truck_a2")];
    let fz = [
        last(&t, "axle_truck_a1_fz_n"),
        last(&t, "axle_truck_a2_fz_n"),
    ];
    let (phi, phi_k) = steady_roll(&c, kz, ay, fy, fz);
    let body = last(&t, "roll_body0_rad");
    assert!((body - phi).abs() < 1e-6 * phi.abs(), "φ {body} vs {phi}");
    assert!((last(&t, "roll_group0_roll_rad") - body).abs() == 0.0);
    for (k, &p) in phi_k.iter().enumerate() {
        let a = format!("truck_a{}", k + 1);
        let got = last(&t, &format!("axle_{a}_roll_rad"));
        assert!(
            (got - p).abs() < 1e-6 * p.abs(),
            "axle {k}: φ_k {got} vs {p}"
        );
        // The side transfer is the tyres' roll: Δ_k = K_t φ_k / t_k, so LTR = 2Δ_k/N_k.
        let fz = last(&t, &format!("axle_{a}_fz_n"));
        let kt = 2.0 * kz * HALF_TRACK * HALF_TRACK;
        let ltr = 2.0 * kt * p / (2.0 * HALF_TRACK) / fz;
        let got = last(&t, &format!("axle_{a}_ltr"));
        assert!(
            (got - ltr).abs() < 1e-6 * ltr.abs(),
            "axle {k}: LTR {got} vs {ltr}"
        );
    }
    // The whole unit's overturning moment about the ground closes: Σ t_k Δ_k = m a_y h + the
    // weight's lateral shift (m_s g d φ and each axle's G_k φ_k).
    let overturning: f64 = (0..2)
        .map(|k| {
            let a = format!("truck_a{}", k + 1);
            let (fz, ltr) = (
                last(&t, &format!("axle_{a}_fz_n")),
                last(&t, &format!("axle_{a}_ltr")),
            );
            0.5 * fz * ltr * 2.0 * HALF_TRACK
        })
        .sum();
    let u = &c.units[0];
    let shift = {
        let ms = MASS - 1800.0;
        let hs = (MASS * HEIGHT - 1800.0 * RADIUS) / ms;
        let (n1, n2) = (u.axles[0].static_load, u.axles[1].static_load);
        let h_ra = (n1 * 0.5 + n2 * 0.8) / (n1 + n2);
        ms * GRAVITY * (hs - h_ra) * phi
            + (0..2)
                .map(|k| {
                    let a = &u.axles[k];
                    let fz = last(&t, &format!("axle_truck_a{}_fz_n", k + 1));
                    phi_k[k]
                        * ((fz - a.roll.unsprung_mass * GRAVITY) * a.roll_centre_height
                            + a.roll.unsprung_mass * GRAVITY * RADIUS)
                })
                .sum::<f64>()
    };
    let expected = MASS * ay * HEIGHT + shift;
    assert!(
        (overturning - expected).abs() < 1e-5 * expected,
        "Σ t Δ = {overturning} N·m, m a_y h + shift = {expected} N·m"
    );
}

/// With equal roll centres, stiff tyres and light axles the dynamic roll's steady state is
/// the quasi-static transfer of `loads.rs`, and the difference falls with the tyres'
/// compliance.
#[test]
fn dynamic_roll_tends_to_the_quasi_static_transfer() {
    let mut errors = Vec::new();
    for kz in [1.0e6, 1.0e7, 1.0e8] {
        let c = truck(kz, [0.65, 0.65], [10.0, 10.0]);
        let steer = SteerInput::Constant { angle: 0.045 };
        let t = simulate(&c, &hold(50.0, steer.clone()), &Settings::new(40.0));
        let mut qs = Settings::new(40.0);
        qs.roll = Some(roadtrain::vehicle::spec::RollModel::QuasiStatic);
        let q = simulate(&c, &hold(50.0, steer), &qs);
        assert_eq!(t.stop, StopReason::EndTime);
        let n = "axle_truck_a1_ltr";
        errors.push((last(&t, n) - last(&q, n)) / last(&q, n));
    }
    // First order in the tyres' compliance: each tenfold stiffness takes a tenth of the
    // difference (8 … 12 ×), and what is left in the limit (Richardson's extrapolation: the
    // 10 kg axles) is small.
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(ratio > 8.0 && ratio < 12.0, "{errors:?}");
    }
    let limit = errors[2] - (errors[1] - errors[2]) / 9.0;
    println!("LTR differences to the quasi-static {errors:?}, limit {limit:e}");
    assert!(limit.abs() < 1e-4, "{errors:?}: limit {limit}");
}

/// The free roll of the EMS's dolly and semitrailer at 80 km/h, started by a roll rate:
/// its frequency and decay are the roll eigenvalue of the linearisation.
#[test]
fn the_free_roll_is_the_linearisations_roll_mode() {
    let p = presets::find(presets::DEFAULT).unwrap();
    let src = p
        .toml
        .replacen("\nname = ", "\nroll = \"dynamic\"\nname = ", 1);
    let c = from_toml(&src, "ems.toml").unwrap();
    let kmh = 80.0;
    let lin = linearise(&c, OperatingPoint::straight(kmh / 3.6)).unwrap();
    let modes = lin.modes().unwrap();
    // The slowest oscillatory mode the roll states dominate.
    let roll = modes
        .iter()
        .filter(|m| m.dominant == Group::Roll && m.mode.frequency > 0.05)
        .min_by(|a, b| a.mode.frequency.total_cmp(&b.mode.frequency))
        .expect("a roll mode");
    let inputs = hold(kmh, SteerInput::Constant { angle: 0.0 });
    let settings = Settings::new(8.0);
    let model: Model = Model::new(&c, &inputs, &settings);
    let mut y0 = model.initial_state(kmh / 3.6);
    let names = model.state_names();
    let rate = names
        .iter()
        .position(|(n, _)| n == "roll_body1_rate_rad_s")
        .unwrap();
    y0[rate] = 0.02;
    let t = simulate_from(&c, &inputs, &settings, &y0);
    assert_eq!(t.stop, StopReason::EndTime);
    let (time, phi) = (
        t.column("t_s").unwrap(),
        t.column("roll_body1_rad").unwrap(),
    );
    // Successive maxima, each the vertex of the parabola through its three samples: the
    // period and the logarithmic decrement.
    let peaks: Vec<(f64, f64)> = (1..phi.len() - 1)
        .filter(|&i| phi[i] > phi[i - 1] && phi[i] >= phi[i + 1] && phi[i] > 0.0)
        .map(|i| {
            let (a, b, c) = (phi[i - 1], phi[i], phi[i + 1]);
            let h = time[i + 1] - time[i];
            let shift = 0.5 * (a - c) / (a - 2.0 * b + c);
            (time[i] + shift * h, b - 0.25 * (a - c) * shift)
        })
        .collect();
    assert!(peaks.len() >= 3, "{peaks:?}");
    let period = (peaks[2].0 - peaks[0].0) / 2.0;
    let decrement = libm::log(peaks[0].1 / peaks[2].1) / 2.0;
    let zeta = decrement / (4.0 * std::f64::consts::PI.powi(2) + decrement * decrement).sqrt();
    let f = 1.0 / period;
    println!(
        "free roll: {f:.4} Hz, ζ {zeta:.4}; linearisation {:.4} Hz, ζ {:.4}",
        roll.mode.frequency, roll.mode.damping
    );
    assert!(
        (f - roll.mode.frequency).abs() < 0.005 * roll.mode.frequency,
        "free roll {f} Hz, the linearisation's {} Hz",
        roll.mode.frequency
    );
    assert!(
        (zeta - roll.mode.damping).abs() < 0.05 * roll.mode.damping,
        "free roll ζ {zeta}, the linearisation's {}",
        roll.mode.damping
    );
}

/// A tall truck on a tightening circle rolls over: the lift of its one axle that the driver
/// does not steer ends the run as a rollover, at that time; the quasi-static model records
/// the lift and runs on.
#[test]
fn a_rollover_ends_the_run_with_its_time() {
    let tall = truck_of_height(8.0e5, [0.5, 0.8], [700.0, 1100.0], 2.6);
    let steer = SteerInput::Ramp {
        angle: 0.2,
        rate: 0.01,
        start: 1.0,
    };
    let t = simulate(&tall, &hold(60.0, steer.clone()), &Settings::new(30.0));
    let StopReason::Rollover { detail } = &t.stop else {
        panic!("{:?}", t.stop);
    };
    assert!(
        detail.contains("truck") && detail.contains("left wheels"),
        "{detail}"
    );
    let lift = t
        .events
        .iter()
        .find(|e| e.what.contains("wheel lift"))
        .expect("a wheel lift before the rollover");
    assert!(
        lift.what.contains("truck_a2") && lift.time == t.stop_time && t.stop_time < 30.0,
        "{lift:?} {}",
        t.stop_time
    );
    let mut qs = Settings::new(t.stop_time + 1.0);
    qs.roll = Some(roadtrain::vehicle::spec::RollModel::QuasiStatic);
    let q = simulate(&tall, &hold(60.0, steer), &qs);
    assert_eq!(q.stop, StopReason::EndTime);
    assert!(
        q.events.iter().any(|e| e.what.contains("wheel lift")),
        "{:?}",
        q.events
    );
}

/// The EMS in the PBS lane change (0.15 g at the steer axle, 0.4 Hz) on the dynamic roll
/// model beside the planar one: the roll mode (0.82 Hz, ζ 0.08) amplifies the load transfer
/// the 0.4 Hz input gives, so each group's peak LTR rises; RA and HSTO, planar measures,
/// move little (docs/validation.md).
#[test]
fn the_lane_change_with_dynamic_roll() {
    use roadtrain::measure::{hsto, rearward_amplification, Geometry};
    let p = presets::find(presets::DEFAULT).unwrap();
    let m = roadtrain::manoeuvre::find("pbs-lane-change").unwrap();
    let v = m.values(&[]).unwrap();
    let mut results = Vec::new();
    for roll in ["quasi-static", "dynamic"] {
        let src = p
            .toml
            .replacen("\nname = ", &format!("\nroll = \"{roll}\"\nname = "), 1);
        let c = from_toml(&src, "ems.toml").unwrap();
        let t = m.run(&c, &v).unwrap();
        assert_eq!(t.stop, StopReason::EndTime, "{roll}");
        let peak = |name: &str| {
            t.column(name)
                .unwrap()
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()))
        };
        let ltr = [peak("roll_group0_ltr"), peak("roll_group1_ltr")];
        let ra = rearward_amplification(&t, c.n_units());
        let h = hsto(&Geometry::new(&c, &t), &t);
        println!(
            "{roll}: peak LTR truck {:.3}, dolly + semitrailer {:.3}; roll {:.4} rad; RA {ra:.3}; HSTO {h:.3} m",
            ltr[0],
            ltr[1],
            peak("roll_group1_roll_rad")
        );
        results.push((ltr, ra, h));
    }
    let (planar, dynamic) = (results[0], results[1]);
    for g in 0..2 {
        assert!(dynamic.0[g] > planar.0[g], "group {g}: {results:?}");
    }
    assert!((dynamic.1 / planar.1 - 1.0).abs() < 0.1, "RA {results:?}");
    assert!((dynamic.2 - planar.2).abs() < 0.1, "HSTO {results:?}");
}

/// The stepping simulator runs the dynamic roll model from its run settings (the FMU and the
/// Python package step it, and take it from a vehicle file's `roll = "dynamic"`): its outputs
/// carry the bodies' roll and the groups' LTR, `simulate`'s at the same times.
#[test]
fn the_stepping_simulator_exposes_the_roll() {
    use roadtrain::simulator::{Simulator, SimulatorSettings};
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let mut s = SimulatorSettings::new(80.0 / 3.6);
    s.run.roll = Some(roadtrain::vehicle::spec::RollModel::Dynamic);
    s.steer = SteerInput::Constant { angle: 0.02 };
    let mut sim = Simulator::new(&c, &s).unwrap();
    sim.advance_to(3.0).unwrap();
    let roll = sim.output("roll_body1_rad").expect("a roll output");
    let ltr = sim.output("roll_group1_ltr").unwrap();
    let mut run = Settings::new(3.0);
    run.roll = s.run.roll;
    let t = simulate(&c, &hold(80.0, SteerInput::Constant { angle: 0.02 }), &run);
    println!(
        "stepping: roll {roll} rad, LTR {ltr}; simulate: {} rad, {}",
        t.last("roll_body1_rad"),
        t.last("roll_group1_ltr")
    );
    assert!(roll > 0.005 && ltr > 0.05, "roll {roll} rad, LTR {ltr}");
    assert!((roll - t.last("roll_body1_rad")).abs() < 1e-6 * roll.abs());
    assert!((ltr - t.last("roll_group1_ltr")).abs() < 1e-6 * ltr.abs());
}
