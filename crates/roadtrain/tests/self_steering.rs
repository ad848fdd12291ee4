//! Self-steering (castor) axles: the limits of the law (a stiff centring spring is a fixed
//! axle; a soft one lets the axle follow its path), and left/right symmetry.

use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{from_toml, presets, Combination};

/// The 4x2 tractor–semitrailer preset with the rear axle of its tridem self-steering.
fn with_self_steering(stiffness: f64) -> Combination {
    with_self_steering_locked(stiffness, None)
}

/// The same, locked straight above `lock_kmh`.
fn with_self_steering_locked(stiffness: f64, lock_kmh: Option<f64>) -> Combination {
    let src = presets::find("tractor-semitrailer").unwrap().toml;
    let at = src.rfind("x_m = 10.61").unwrap();
    let (head, tail) = src.split_at(at);
    let tail = tail.replacen(
        "group = \"tridem\"\n",
        &format!(
            "group = \"tridem\"\nsteering = \"self\"\ncastor_trail_m = 0.15\ncentring_stiffness_n_m_per_rad = {stiffness:.1}\nsteer_damping_n_m_s_per_rad = 5000.0\nsteer_lock_deg = 25.0\n{}",
            lock_kmh.map_or(String::new(), |v| format!("steer_lock_speed_kmh = {v:.1}\n"))
        ),
        1,
    );
    from_toml(&format!("{head}{tail}"), "self-steering.toml").unwrap()
}

fn circle(c: &Combination, steer_deg: f64) -> Trajectory {
    let t = simulate(
        c,
        &Inputs::new(
            SteerInput::Constant {
                angle: steer_deg.to_radians(),
            },
            SpeedControl::Hold { target: 5.0 / 3.6 },
            5.0 / 3.6,
        ),
        &Settings::new(120.0),
    );
    assert_eq!(t.stop, StopReason::EndTime);
    t
}

/// Steady values at the end of the run: the self-steering axle's left-wheel angle, the
/// semitrailer's articulation, and the summed lateral force of its three axles.
fn steady(t: &Trajectory) -> (f64, f64, f64) {
    let fy: f64 = ["a1_l", "a1_r", "a2_l", "a2_r", "a3_l", "a3_r"]
        .iter()
        .map(|w| t.last(&format!("wheel_semitrailer_{w}_fy_n")))
        .sum();
    (
        t.last("wheel_semitrailer_a3_l_steer_rad"),
        t.last("phi1_rad"),
        fy,
    )
}

#[test]
fn a_stiff_centring_spring_is_a_fixed_axle_and_a_soft_one_follows_the_path() {
    let fixed = circle(
        &presets::load("tractor-semitrailer").unwrap().unwrap(),
        15.0,
    );
    // A stiff spring (10⁶ N·m/rad; its mode, −K/d = −200 s⁻¹, stays explicit-friendly).
    let stiff = circle(&with_self_steering(1e6), 15.0);
    let soft = circle(&with_self_steering(1e3), 15.0);
    let (d_stiff, phi_stiff, _) = steady(&stiff);
    let (d_soft, phi_soft, _) = steady(&soft);
    let (_, phi_fixed, _) = steady(&fixed);
    eprintln!("axle angle: stiff {d_stiff:.2e}, soft {d_soft:.4} rad; φ fixed {phi_fixed:.5}, stiff {phi_stiff:.5}, soft {phi_soft:.5}");
    // Stiff: the axle turns by only the castor moment over K (δ = M/K, a few mrad) and the
    // combination turns like the fixed-axle one.
    assert!(d_stiff.abs() < 0.05 * d_soft.abs(), "{d_stiff} vs {d_soft}");
    assert!((phi_stiff - phi_fixed).abs() < 5e-3 * phi_fixed.abs());
    // Soft: in a left turn the rear axle steers right (it trails its path), and the trailer
    // turns on a smaller articulation: its effective wheelbase is shorter.
    assert!(d_soft < -0.02, "{d_soft}");
    assert!(phi_soft < phi_fixed - 0.01, "{phi_soft} vs {phi_fixed}");
    // At steady state the castor moment balances the spring: K δ = Σ (M_z − t F_y − o F_x),
    // so a soft spring leaves the steered axle almost no side force.
    let fy_soft =
        soft.last("wheel_semitrailer_a3_l_fy_n") + soft.last("wheel_semitrailer_a3_r_fy_n");
    let fy_fixed =
        fixed.last("wheel_semitrailer_a3_l_fy_n") + fixed.last("wheel_semitrailer_a3_r_fy_n");
    eprintln!("rear-axle side force: fixed {fy_fixed:.0} N, soft {fy_soft:.0} N");
    assert!(fy_soft.abs() < 0.1 * fy_fixed.abs());
}

#[test]
fn self_steering_mirrors_exactly() {
    let c = with_self_steering(2e4);
    let (l, r) = (circle(&c, 12.0), circle(&c, -12.0));
    for col in ["wheel_semitrailer_a3_l_steer_rad", "phi1_rad", "unit1_y_m"] {
        let (a, b) = (l.get(col), r.get(col));
        let mirror = if col.contains("_l_") {
            r.get(&col.replace("_l_", "_r_"))
        } else {
            b
        };
        for (x, y) in a.iter().zip(mirror) {
            assert!(*x == -y, "{col}: {x} vs {y}");
        }
    }
}

#[test]
fn locked_at_speed_it_is_a_fixed_axle() {
    // The PBS lane change at 88 km/h with the axle locked above 30 km/h against the same
    // vehicle with a fixed axle: the same motion (the extra, idle state only changes the
    // integrator's error norm).
    let m = roadtrain::manoeuvre::find("pbs-lane-change").unwrap();
    let run = |c: &Combination| {
        let r = m.prepare(c, &m.values(&[]).unwrap()).unwrap();
        simulate(c, &r.inputs, &r.settings)
    };
    let fixed = run(&presets::load("tractor-semitrailer").unwrap().unwrap());
    let locked = run(&with_self_steering_locked(2e4, Some(30.0)));
    let free = run(&with_self_steering(2e4));
    let diff = |a: &Trajectory, b: &Trajectory| {
        a.get("phi1_rad")
            .iter()
            .zip(b.get("phi1_rad"))
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
    };
    let (d_locked, d_free) = (diff(&fixed, &locked), diff(&fixed, &free));
    eprintln!("max |Δφ1| against the fixed axle: locked {d_locked:.2e}, free {d_free:.2e} rad");
    assert!(locked
        .get("wheel_semitrailer_a3_l_steer_rad")
        .iter()
        .all(|d| *d == 0.0));
    assert!(d_locked < 1e-6, "{d_locked}");
    assert!(d_free > 1e-3, "{d_free}");
}
