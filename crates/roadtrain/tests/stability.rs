//! The linearised model against closed forms (docs/validation.md, C3 and C5), against
//! small-amplitude nonlinear simulations, and for invariance under a change of units.

use nalgebra::DMatrix;
use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::linear;
use roadtrain::loads::GRAVITY;
use roadtrain::manoeuvre;
use roadtrain::measure::{peaks_after, yaw_damping_of};
use roadtrain::sim::{simulate_from, Inputs, Settings};
use roadtrain::stability::{
    critical_speed, equilibrium, least_damped, linearise, linearise_by_differences, steady_state,
    Group, Linearisation, OperatingPoint,
};
use roadtrain::vehicle::{from_toml, presets, Combination};

/// A tyre with no lag and a wheel that follows its road speed at once (tiny spin inertia),
/// no rolling resistance: the single-track closed forms then hold exactly for the full model.
fn linear_tyre(stiffness: f64) -> String {
    format!(
        "{{ model = \"linear\", cornering_stiffness_n_per_rad = {stiffness:.1}, \
         rolling_resistance = 0.0, spin_inertia_kg_m2 = 0.001, \
         relaxation_length_lateral_m = 0.0, relaxation_length_longitudinal_m = 0.0 }}"
    )
}

/// A two-axle rigid truck: m = 10 t, front axle 2 m ahead of the CoG, rear 3 m behind.
fn rigid(front: f64, rear: f64) -> Combination {
    let src = format!(
        r#"
name = "rigid"
[[units]]
name = "truck"
mass_kg = 10000.0
yaw_inertia_kg_m2 = 40000.0
cog_x_m = 3.0
cog_height_m = 1.0
body = {{ length_m = 8.0, width_m = 2.5 }}
[[units.axles]]
x_m = 1.0
half_track_m = 1.0
steering = "driver"
tyre = {f}
[[units.axles]]
x_m = 6.0
half_track_m = 1.0
driven = true
tyre = {r}
"#,
        f = linear_tyre(front),
        r = linear_tyre(rear)
    );
    from_toml(&src, "rigid.toml").unwrap()
}

/// K = (W_f/C_f − W_r/C_r)/g for the rigid truck with per-tyre stiffnesses \[rad/(m/s²)\].
fn understeer_gradient(front: f64, rear: f64) -> f64 {
    let (m, a, b) = (10000.0, 2.0, 3.0);
    let w_f = m * GRAVITY * b / (a + b);
    let w_r = m * GRAVITY * a / (a + b);
    (w_f / (2.0 * front) - w_r / (2.0 * rear)) / GRAVITY
}

#[test]
fn an_oversteering_truck_diverges_at_the_closed_form_critical_speed() {
    let (front, rear) = (150e3, 60e3);
    let k = understeer_gradient(front, rear);
    assert!(k < 0.0);
    let want = (-5.0 / k).sqrt();
    let c = rigid(front, rear);
    let got = critical_speed(&c, 5.0, 40.0, 0.0).unwrap().unwrap();
    eprintln!("critical speed {got} m/s, closed form {want} m/s");
    assert!(
        (got / want - 1.0).abs() < 1e-3,
        "critical speed {got} m/s, closed form {want} m/s"
    );
    // Below it a real chain eigenvalue is negative, above it positive (divergence).
    for (u, stable) in [(0.9 * want, true), (1.1 * want, false)] {
        let modes = linearise(&c, OperatingPoint::straight(u))
            .unwrap()
            .chain_modes()
            .unwrap();
        let grows = modes.iter().any(|m| m.mode.eigenvalue.re > 0.0);
        assert_eq!(!grows, stable, "at {u} m/s");
    }
}

#[test]
fn an_understeering_truck_has_the_closed_form_yaw_gain_and_characteristic_speed() {
    let (front, rear) = (100e3, 300e3);
    let k = understeer_gradient(front, rear);
    assert!(k > 0.0);
    let c = rigid(front, rear);
    let gain = |u: f64| {
        linearise(&c, OperatingPoint::straight(u))
            .unwrap()
            .steady_gains()
            .unwrap()[0]
    };
    for u in [8.0, 15.0, 25.0] {
        let want = u / (5.0 + k * u * u);
        assert!(
            (gain(u) / want - 1.0).abs() < 1e-3,
            "r/δ at {u} m/s: {} vs {want}",
            gain(u)
        );
    }
    // The characteristic speed: where r/δ peaks (golden-section search on the linear model).
    let want = (5.0 / k).sqrt();
    let (mut a, mut b) = (0.5 * want, 2.0 * want);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    while b - a > 1e-4 * want {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if gain(x1) > gain(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    let got = 0.5 * (a + b);
    eprintln!("characteristic speed {got} m/s, closed form {want} m/s");
    assert!((got / want - 1.0).abs() < 1e-3, "u_ch {got} vs {want}");
    // The steady-state coefficients give back L and K.
    let s = steady_state(&c, 20.0).unwrap();
    assert!((s.equivalent_wheelbase / 5.0 - 1.0).abs() < 1e-3, "{s:?}");
    assert!(
        (s.understeer_gradient / k - 1.0).abs() < 1e-3,
        "{s:?} vs K {k}"
    );
}

/// A single-axle trailer behind a towing unit 10⁴ times heavier, so its hitch moves straight.
fn trailer_behind_a_heavy_truck() -> (Combination, f64, f64, f64) {
    let (m, iz, l_cog, l_axle, c_tyre) = (2000.0, 3000.0, 2.5, 4.0, 50e3);
    let src = format!(
        r#"
name = "heavy-truck-and-trailer"
idealised = true
[[units]]
name = "truck"
mass_kg = 2.0e7
yaw_inertia_kg_m2 = 2.0e8
cog_x_m = 3.0
cog_height_m = 0.1
body = {{ length_m = 8.0, width_m = 2.5 }}
rear_coupling = {{ kind = "fifth_wheel", x_m = 7.5, height_m = 0.1 }}
[[units.axles]]
x_m = 1.0
half_track_m = 1.0
steering = "driver"
roll_stiffness_n_m_per_rad = 1.0e10
tyre = {front}
[[units.axles]]
x_m = 6.0
half_track_m = 1.0
driven = true
roll_stiffness_n_m_per_rad = 1.0e10
tyre = {front}
[[units]]
name = "trailer"
mass_kg = {m:.1}
yaw_inertia_kg_m2 = {iz:.1}
cog_x_m = {l_cog:.1}
cog_height_m = 0.5
body = {{ length_m = 6.0, width_m = 2.5 }}
front_coupling = {{ kind = "kingpin", x_m = 0.0, height_m = 0.1 }}
[[units.axles]]
x_m = {l_axle:.1}
half_track_m = 1.0
tyre = {trailer}
"#,
        front = linear_tyre(1e9),
        trailer = linear_tyre(c_tyre)
    );
    let c = from_toml(&src, "trailer.toml").unwrap();
    (c, iz + m * l_cog * l_cog, l_axle, 2.0 * c_tyre)
}

#[test]
fn a_trailer_whose_hitch_moves_straight_has_the_closed_form_yaw_mode() {
    let (c, ih, l, cy) = trailer_behind_a_heavy_truck();
    let wn = (cy * l / ih).sqrt();
    // ζ = 0.68, 0.51, 0.34 (below 14 m/s this trailer's mode is overdamped).
    for u in [15.0, 20.0, 30.0] {
        let zeta = libm::pow(l, 1.5) * cy.sqrt() / (2.0 * u * ih.sqrt());
        let lin = linearise(&c, OperatingPoint::straight(u)).unwrap();
        let modes = lin.modes().unwrap();
        let trailer = modes
            .iter()
            .filter(|m| m.dominant == Group::Hinge(1))
            .min_by(|a, b| a.mode.damping.total_cmp(&b.mode.damping))
            .expect("a hinge mode");
        eprintln!(
            "{u} m/s: ω_n {} vs {wn}, ζ {} vs {zeta}",
            trailer.mode.natural_frequency, trailer.mode.damping
        );
        assert!(
            (trailer.mode.natural_frequency / wn - 1.0).abs() < 1e-3,
            "{u} m/s: ω_n {} vs {wn}",
            trailer.mode.natural_frequency
        );
        assert!(
            (trailer.mode.damping / zeta - 1.0).abs() < 1e-3,
            "{u} m/s: ζ {} vs {zeta}",
            trailer.mode.damping
        );
    }
}

fn ems() -> Combination {
    presets::load(presets::DEFAULT).unwrap().unwrap()
}

/// Least-squares fit of x(t) ≈ a sin ωt + b cos ωt + c + d t over the samples with t ≥ t0;
/// returns (amplitude, phase) of the sinusoid.
fn sine_fit(time: &[f64], x: &[f64], w: f64, t0: f64) -> (f64, f64) {
    let rows: Vec<usize> = (0..time.len()).filter(|&k| time[k] >= t0).collect();
    let basis = |t: f64| [libm::sin(w * t), libm::cos(w * t), 1.0, t - t0];
    let m = DMatrix::from_fn(rows.len(), 4, |r, j| basis(time[rows[r]])[j]);
    let y = nalgebra::DVector::from_fn(rows.len(), |r, _| x[rows[r]]);
    let p = (m.transpose() * &m)
        .lu()
        .solve(&(m.transpose() * y))
        .unwrap();
    (libm::hypot(p[0], p[1]), libm::atan2(p[1], p[0]))
}

#[test]
fn the_linear_frequency_response_matches_small_sine_simulations() {
    let c = ems();
    let u = 80.0 / 3.6;
    let point = OperatingPoint::straight(u);
    let lin = linearise(&c, point).unwrap();
    let y0 = equilibrium(&c, point).unwrap();
    let amplitude = 0.002;
    for f in [0.2, 0.5, 1.0] {
        let h = lin.frequency_response(f).unwrap();
        let inputs = Inputs::new(
            SteerInput::Sine {
                amplitude,
                frequency: f,
                start: 0.0,
            },
            SpeedControl::Hold { target: u },
            u,
        );
        // 20 s for the start transient to die out, then ten periods (at least 10 s).
        let periods = (10.0 * f).ceil().max(10.0);
        let t0 = 20.0;
        let settings = Settings::new(t0 + periods / f);
        let t = simulate_from(&c, &inputs, &settings, &y0);
        for out in [
            "unit0_yaw_rate_rad_s",
            "unit2_yaw_rate_rad_s",
            "unit0_ay_m_s2",
            "unit2_ay_m_s2",
            "steer_axle_ay_m_s2",
        ] {
            let k = lin.output(out).unwrap();
            let (amp, phase) = sine_fit(t.get("t_s"), t.get(out), std::f64::consts::TAU * f, t0);
            let gain = amp / amplitude;
            let mut dphase = (phase - h[k].arg()).to_degrees();
            dphase -= 360.0 * (dphase / 360.0).round();
            eprintln!(
                "{out} at {f} Hz: gain ratio {}, phase {dphase}°",
                gain / h[k].norm()
            );
            assert!(
                (gain / h[k].norm() - 1.0).abs() < 0.01,
                "{out} at {f} Hz: gain {gain} vs linear {}",
                h[k].norm()
            );
            assert!(
                dphase.abs() < 1.0,
                "{out} at {f} Hz: phase off by {dphase}°"
            );
        }
    }
}

#[test]
fn pulse_steer_damping_agrees_with_the_dominant_eigenmode() {
    // The tractor–semitrailer: one articulation mode, the tractor's yaw mode far better damped.
    let c = presets::load("tractor-semitrailer").unwrap().unwrap();
    let m = manoeuvre::find("pulse-steer").unwrap();
    let sets = vec![
        ("amplitude_deg".to_string(), 0.2),
        ("speed_kmh".to_string(), 88.0),
    ];
    let values = m.values(&sets).unwrap();
    let t = m.run(&c, &values).unwrap();
    // Peaks down to 1 % of the largest: the response to a 0.2° pulse is linear, and with
    // ζ ≈ 0.35 a 5 % floor leaves too few peaks.
    let phi = t.get("phi1_rad");
    let time_domain = yaw_damping_of(&peaks_after(t.get("t_s"), phi, 1.3, 0.01)).unwrap();
    let modes = linearise(&c, OperatingPoint::straight(88.0 / 3.6))
        .unwrap()
        .modes()
        .unwrap();
    let dominant = least_damped(&modes).unwrap();
    assert_eq!(dominant.dominant, Group::Hinge(1));
    let others: Vec<f64> = modes
        .iter()
        .filter(|s| s.is_chain() && s.mode.eigenvalue.im > 0.0 && s != &dominant)
        .map(|s| s.mode.damping)
        .collect();
    assert!(
        others.iter().all(|&z| z > 2.0 * dominant.mode.damping),
        "{others:?}"
    );
    eprintln!("pulse YDC {time_domain}, eigen ζ {}", dominant.mode.damping);
    assert!(
        (time_domain - dominant.mode.damping).abs() < 0.01,
        "pulse YDC {time_domain} vs eigen ζ {}",
        dominant.mode.damping
    );
}

fn eigenvalues(l: &Linearisation) -> Vec<nalgebra::Complex<f64>> {
    linear::eigenvalues(&l.a).unwrap()
}

#[test]
fn eigenvalues_do_not_depend_on_the_units_of_the_states() {
    // The EMS Jacobian mixes N, m, rad and rad/s; restate it with every state in units from
    // 10⁻⁴ to 10⁴ times SI (x' = S x, A' = S A S⁻¹).
    let lin = linearise(&ems(), OperatingPoint::straight(80.0 / 3.6)).unwrap();
    let n = lin.a.nrows();
    let s: Vec<f64> = (0..n).map(|i| 10f64.powi((i % 9) as i32 - 4)).collect();
    let scaled = DMatrix::from_fn(n, n, |i, j| s[i] * lin.a[(i, j)] / s[j]);
    let (a, b) = (eigenvalues(&lin), linear::eigenvalues(&scaled).unwrap());
    // Identical tyres give clusters of equal eigenvalues (−u/σ of every tyre), which no
    // algorithm resolves to better than a root of the rounding error; every simple eigenvalue
    // must come back to 1e-8 (the chain's modes among them).
    let mut simple = 0;
    for x in &a {
        let gap = a
            .iter()
            .filter(|y| *y != x)
            .map(|y| (x - y).norm())
            .fold(f64::INFINITY, f64::min);
        if gap < 1e-3 * x.norm().max(1.0) {
            continue;
        }
        simple += 1;
        let nearest = b
            .iter()
            .map(|y| (x - y).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-8 * x.norm().max(1.0), "{x}: nearest {nearest}");
    }
    let chain = least_damped(&lin.modes().unwrap()).unwrap().mode.eigenvalue;
    assert!(b.iter().any(|y| (chain - y).norm() < 1e-9 * chain.norm()));
    eprintln!("{simple} of {} eigenvalues are simple", a.len());
    assert!(simple >= 20);
}

#[test]
fn left_and_right_steady_turns_have_the_same_modes() {
    let c = ems();
    let u = 70.0 / 3.6;
    let left = linearise(
        &c,
        OperatingPoint {
            speed: u,
            steer: 0.025,
        },
    )
    .unwrap();
    let right = linearise(
        &c,
        OperatingPoint {
            speed: u,
            steer: -0.025,
        },
    )
    .unwrap();
    let straight = linearise(&c, OperatingPoint::straight(u)).unwrap();
    // About 1.5 m/s² of lateral acceleration.
    let ay = left.equilibrium_responses[left.output("unit0_ay_m_s2").unwrap()];
    assert!(ay > 1.0, "a_y {ay}");
    let (l, r) = (
        least_damped(&left.modes().unwrap()).unwrap().mode,
        least_damped(&right.modes().unwrap()).unwrap().mode,
    );
    assert!((l.damping - r.damping).abs() < 1e-6 && (l.frequency - r.frequency).abs() < 1e-6);
    // The turn changes the mode (load transfer, tyre slopes) but not beyond recognition.
    let s = least_damped(&straight.modes().unwrap()).unwrap().mode;
    assert!(
        (l.frequency / s.frequency - 1.0).abs() < 0.2,
        "{l:?} vs {s:?}"
    );
    assert!(l != s);
}

/// Largest entry of |X − Y| relative to the largest entry of its row of X (rows of A, B, C
/// and D span N, m/s², rad/s² … so each is compared on its own scale).
fn row_error(x: &DMatrix<f64>, y: &DMatrix<f64>) -> f64 {
    (0..x.nrows())
        .map(|i| {
            let scale = x.row(i).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err = (x.row(i) - y.row(i))
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            if scale > 0.0 {
                err / scale
            } else {
                err
            }
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_exact_jacobian_matches_central_differences() {
    // The dual-number Jacobian against Richardson-extrapolated central differences of the
    // same right-hand side, at two step sizes, on the EMS (MF tyres, relaxation, load lag,
    // wheel spin) in straight running and in a 1.5 m/s² turn.
    let c = ems();
    for point in [
        OperatingPoint::straight(88.0 / 3.6),
        OperatingPoint {
            speed: 70.0 / 3.6,
            steer: 0.025,
        },
    ] {
        let exact = linearise(&c, point).unwrap();
        for factor in [1.0, 10.0] {
            let fd = linearise_by_differences(&c, point, factor).unwrap();
            let ea = row_error(&exact.a, &fd.a);
            let ec = row_error(&exact.c, &fd.c);
            let eb = (&exact.b - &fd.b).amax() / exact.b.amax();
            let ed = (&exact.d - &fd.d).amax() / exact.d.amax().max(1e-300);
            eprintln!("{point:?}, steps ×{factor}: A {ea:.1e}, B {eb:.1e}, C {ec:.1e}, D {ed:.1e}");
            assert!(ea < 1e-6 && eb < 1e-6 && ec < 1e-6 && ed < 1e-6);
            let (l, m) = (
                least_damped(&exact.modes().unwrap()).unwrap().mode,
                least_damped(&fd.modes().unwrap()).unwrap().mode,
            );
            assert!((l.eigenvalue - m.eigenvalue).norm() < 1e-7 * l.eigenvalue.norm());
        }
    }
}

#[test]
fn the_steady_gains_match_nonlinear_steady_turns_at_small_steer() {
    // The linear model's D − C A⁻¹ B against the central difference of two steady turns
    // (±0.001 rad, a_y ≈ ±0.075 m/s²) found by Newton's method on the nonlinear model.
    let c = ems();
    let u = 80.0 / 3.6;
    let gains = linearise(&c, OperatingPoint::straight(u))
        .unwrap()
        .steady_gains()
        .unwrap();
    let turn = |steer: f64| {
        linearise(&c, OperatingPoint { speed: u, steer })
            .unwrap()
            .equilibrium_responses
    };
    let (left, right) = (turn(0.001), turn(-0.001));
    let names = linearise(&c, OperatingPoint::straight(u)).unwrap().outputs;
    for (k, name) in names.iter().enumerate() {
        let nonlinear = (left[k] - right[k]) / 0.002;
        eprintln!("{name}: linear {} nonlinear {nonlinear}", gains[k]);
        assert!(
            (nonlinear / gains[k] - 1.0).abs() < 1e-3,
            "{name}: linear {} vs nonlinear {nonlinear}",
            gains[k]
        );
    }
}

#[test]
fn a_steady_turn_is_found_for_a_lateral_acceleration() {
    let c = ems();
    let u = 80.0 / 3.6;
    let point = OperatingPoint::turn(&c, u, 2.0).unwrap();
    let lin = linearise(&c, point).unwrap();
    let ay = lin.equilibrium_responses[lin.output("unit0_ay_m_s2").unwrap()];
    assert!((ay - 2.0).abs() < 2e-6, "a_y {ay}");
    // Every unit turns at the same rate in a steady turn, and its a_y is u·r.
    let r: Vec<f64> = (0..3)
        .map(|i| lin.equilibrium_responses[lin.output(&format!("unit{i}_yaw_rate_rad_s")).unwrap()])
        .collect();
    assert!(r.iter().all(|x| (x - r[0]).abs() < 1e-9 * r[0]));
    assert!((ay / (u * r[0]) - 1.0).abs() < 1e-6);
    // Mirror image: the right turn needs the opposite steer angle.
    let right = OperatingPoint::turn(&c, u, -2.0).unwrap();
    assert!((right.steer + point.steer).abs() < 1e-6 * point.steer);
    // A vanishing a_y is straight running to within round-off: the linear guess, ay / gain,
    // the steer per a_y of a 0.01 m/s² turn (it was "no steady turn": its 10⁻⁶ relative
    // tolerance was finer than round-off).
    let tiny = OperatingPoint::turn(&c, u, -1e-300).unwrap();
    let small = OperatingPoint::turn(&c, u, 0.01).unwrap();
    let ratio = (tiny.steer / -1e-300) / (small.steer / 0.01);
    assert!((ratio - 1.0).abs() < 1e-3, "{ratio}");
}

#[test]
fn the_pbs_rearward_amplification_is_referred_to_the_steer_axle() {
    let c = ems();
    let lin = linearise(&c, OperatingPoint::straight(80.0 / 3.6)).unwrap();
    let (k_r0, k_a0, k_s, k_last) = (
        lin.output("unit0_yaw_rate_rad_s").unwrap(),
        lin.output("unit0_ay_m_s2").unwrap(),
        lin.output("steer_axle_ay_m_s2").unwrap(),
        lin.output("unit2_ay_m_s2").unwrap(),
    );
    // The steer axle, x_s ahead of the towing unit's CoG, is a point of a rigid body: its
    // lateral acceleration is the CoG's plus x_s ṙ, so H_s = H_a0 + x_s jω H_r0.
    let (k, _) = c.driver_axle().unwrap();
    let x_s = c.units[0].axles[k].x;
    for f in [0.1, 0.5, 1.5] {
        let h = lin.frequency_response(f).unwrap();
        let jw = nalgebra::Complex::new(0.0, std::f64::consts::TAU * f);
        let kinematic = h[k_a0] + jw * h[k_r0] * x_s;
        assert!((h[k_s] - kinematic).norm() < 1e-9 * h[k_s].norm(), "{f} Hz");
        let ratio = lin.rwa_steer_axle(f).unwrap().unwrap();
        assert!((ratio - h[k_last].norm() / h[k_s].norm()).abs() < 1e-12);
    }
    // At low frequency every point turns alike: both ratios tend to 1 together.
    let (a, b) = (
        lin.rwa(0.005).unwrap(),
        lin.rwa_steer_axle(0.005).unwrap().unwrap(),
    );
    assert!((a - b).abs() < 1e-3 && (a - 1.0).abs() < 0.01, "{a} {b}");
    // Around the sway frequency the steer axle leads the CoG, and the ratios differ: the
    // PBS reference is the larger for the EMS (a smaller steer-axle response).
    let (_, cog) = lin.rwa_peak(0.05, 3.0).unwrap();
    let (_, steer) = lin.rwa_peak_steer_axle(0.05, 3.0).unwrap().unwrap();
    assert!(steer > cog * 1.05, "{steer} vs {cog}");
}
