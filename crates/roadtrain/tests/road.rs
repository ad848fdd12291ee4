//! Road grade and cross-slope against closed forms: the drive force that holds a speed on a
//! grade, the pitch transfer a grade causes, the side force a cross-slope asks of the tyres,
//! and mirror symmetry across the road.

use roadtrain::driver::{Path, PathFollower, ReferencePoint, SpeedControl, SteerInput};
use roadtrain::loads::GRAVITY;
use roadtrain::road::{Profile, Road};
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::trajectory::{StopReason, Trajectory};
use roadtrain::vehicle::{from_toml, presets, Combination};

/// A two-axle rigid truck, 18 t, CoG 3 m ahead of the rear axle at height 1.2 m, with drag.
fn rigid_truck() -> Combination {
    let src = r#"
name = "rigid"
[[units]]
name = "truck"
mass_kg = 18000.0
yaw_inertia_kg_m2 = 90000.0
cog_x_m = 3.0
cog_height_m = 1.2
body = { length_m = 8.0, width_m = 2.55 }
aero = { drag_area_m2 = 6.0, x_m = 0.0 }
[[units.axles]]
x_m = 1.0
half_track_m = 1.025
steering = "driver"
ackermann = false
roll_stiffness_n_m_per_rad = 6.0e5
roll_centre_height_m = 0.5
tyre = { model = "brush", cornering_stiffness_n_per_rad = 250000.0, load_exponent = 1.0, friction_coefficient = 1.0 }
[[units.axles]]
x_m = 6.0
half_track_m = 1.025
driven = true
roll_stiffness_n_m_per_rad = 1.4e6
roll_centre_height_m = 0.8
tyre = { model = "brush", cornering_stiffness_n_per_rad = 300000.0, load_exponent = 1.0, friction_coefficient = 1.0 }
"#;
    from_toml(src, "rigid.toml").unwrap()
}

fn ems() -> Combination {
    presets::load(presets::DEFAULT).unwrap().unwrap()
}

/// Holds `v` \[m/s\] on `road` for `duration` s, open loop, straight.
fn hold(c: &Combination, v: f64, road: Road, duration: f64) -> Trajectory {
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target: v },
        v,
    );
    inputs.road = road;
    let t = simulate(c, &inputs, &Settings::new(duration));
    assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
    t
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Steady speed up a 6 % grade: the drive force the controller settles on is
/// m g (sin θ + f_r cos θ) + ½ ρ C_d A v² (every hub rolls at steady slip, so the hubs'
/// torques balance the tyres' and the rolling resistance on the normal load m g cos θ).
#[test]
fn drive_force_on_a_grade_balances_gravity_rolling_resistance_and_drag() {
    let c = rigid_truck();
    let (v, p) = (20.0, 0.06);
    let t = hold(&c, v, Road::uniform(p, 0.0), 60.0);
    let theta = libm::atan(p);
    let m = c.total_mass();
    let f_r = 0.006;
    let drag = 0.5 * 1.225 * 6.0 * v * v;
    let expected = m * GRAVITY * (libm::sin(theta) + f_r * libm::cos(theta)) + drag;
    let got = t.last("drive_force_n");
    eprintln!(
        "rigid truck, 6 %: drive force error {:.2e}",
        rel(got, expected)
    );
    assert!(
        rel(got, expected) < 1e-3,
        "drive force {got:.2} N, closed form {expected:.2} N"
    );
    assert!((t.last("unit0_vx_m_s") - v).abs() < 1e-3);
    // The same truck on the level needs only rolling resistance and drag.
    let level = hold(&c, v, Road::flat(), 60.0).last("drive_force_n");
    assert!(rel(level, m * GRAVITY * f_r + drag) < 1e-3, "{level}");
}

/// The pitch transfer of a grade on a two-axle truck: N_front = m g (b cos θ − h sin θ)/L,
/// the axles together m g cos θ (at steady speed the drag and tyre forces act at the road).
#[test]
fn grade_unloads_the_front_axle_by_m_g_sin_theta_h_over_l() {
    let c = rigid_truck();
    let p = 0.15;
    let t = hold(&c, 5.0, Road::uniform(p, 0.0), 40.0);
    let theta = libm::atan(p);
    let m = c.total_mass();
    let (b, h, l) = (3.0, 1.2, 5.0);
    let front = m * GRAVITY * (b * libm::cos(theta) - h * libm::sin(theta)) / l;
    let total = m * GRAVITY * libm::cos(theta);
    let got_front = t.last("axle_truck_a1_fz_n");
    let got_total = got_front + t.last("axle_truck_a2_fz_n");
    eprintln!(
        "rigid truck, 15 %: front axle error {:.2e}",
        rel(got_front, front)
    );
    assert!(
        rel(got_front, front) < 1e-3,
        "front axle {got_front:.1} N, closed form {front:.1} N"
    );
    assert!(rel(got_total, total) < 1e-6, "{got_total} vs {total}");
}

/// The EMS up a 5 % grade at 60 km/h: the delivered drive force of the whole chain against the
/// closed form, m g (sin θ + f_r cos θ) + Σ ½ ρ C_d A v².
#[test]
fn ems_drive_force_on_a_grade() {
    let c = ems();
    let (v, p) = (60.0 / 3.6, 0.05);
    let t = hold(&c, v, Road::uniform(p, 0.0), 60.0);
    let theta = libm::atan(p);
    let m = c.total_mass();
    let drag = c.drag_coefficient();
    assert!(drag > 0.0, "the preset has drag");
    let expected = m * GRAVITY * (libm::sin(theta) + 0.006 * libm::cos(theta)) + drag * v * v;
    let got = t.last("drive_force_n");
    eprintln!("EMS, 5 %: drive force error {:.2e}", rel(got, expected));
    assert!(rel(got, expected) < 1e-3, "{got:.1} vs {expected:.1}");
    let axles: f64 = t
        .columns
        .iter()
        .filter(|c| c.name.starts_with("axle_") && c.name.ends_with("_fz_n"))
        .map(|c| t.last(&c.name))
        .sum();
    assert!(rel(axles, m * GRAVITY * libm::cos(theta)) < 1e-6, "{axles}");
}

/// Following a straight path across a 4 % cross-slope, the tyres hold the combination against
/// m g sin β, the low (right) side carries more, and the mirrored slope gives the mirrored run.
#[test]
fn cross_slope_is_held_by_the_tyres_and_mirrors() {
    let c = ems();
    let run = |q: f64| {
        let path = Path::builder(0.0, 0.0, 0.0).straight(600.0).build();
        let mut inputs = Inputs::new(
            SteerInput::Constant { angle: 0.0 },
            SpeedControl::Hold { target: 15.0 },
            15.0,
        );
        inputs.driver = Some(PathFollower::new(path, ReferencePoint::SteerAxleCentre));
        inputs.road = Road::uniform(0.0, q);
        let t = simulate(&c, &inputs, &Settings::new(30.0));
        assert_eq!(t.stop, StopReason::EndTime, "{}", t.stop);
        t
    };
    let (right, left) = (run(0.04), run(-0.04));
    let beta = libm::atan(0.04);
    let m = c.total_mass();
    let fy: f64 = right
        .columns
        .iter()
        .filter(|c| c.name.starts_with("wheel_") && c.name.ends_with("_fy_n"))
        .map(|c| right.last(&c.name))
        .sum();
    eprintln!(
        "EMS, 4 % cross-slope: side force error {:.2e}",
        rel(fy, m * GRAVITY * libm::sin(beta))
    );
    // Straight and steady: every unit's tyres carry its share of m g sin β towards the high side.
    assert!(
        rel(fy, m * GRAVITY * libm::sin(beta)) < 1e-3,
        "Σ F_y {fy:.1} N, m g sin β {:.1} N",
        m * GRAVITY * libm::sin(beta)
    );
    let ltr = right.last("axle_semitrailer_a1_ltr");
    assert!(ltr > 0.0, "the low side carries more: LTR {ltr}");
    for col in ["unit2_y_m", "phi1_rad", "phi2_rad", "axle_truck_a1_ltr"] {
        let (a, b) = (right.last(col), left.last(col));
        assert!((a + b).abs() < 1e-9 * a.abs().max(1.0), "{col}: {a} vs {b}");
    }
}

/// A grade profile against station: the drive force follows the grade under the truck.
#[test]
fn grade_profile_follows_station() {
    let c = rigid_truck();
    let road = Road {
        grade: Profile::table(vec![(0.0, 0.0), (200.0, 0.0), (300.0, 0.04)]).unwrap(),
        cross_slope: Profile::Constant(0.0),
        roughness: None,
    };
    let t = hold(&c, 10.0, road, 60.0);
    let m = c.total_mass();
    let theta = libm::atan(0.04);
    let drag = 0.5 * 1.225 * 6.0 * 100.0;
    let expected = m * GRAVITY * (libm::sin(theta) + 0.006 * libm::cos(theta)) + drag;
    // From 400 m on the truck is on the 4 % grade.
    assert!(t.last("unit0_x_m") > 500.0);
    assert!(rel(t.last("drive_force_n"), expected) < 1e-3);
    let x = t.get("unit0_x_m");
    let f = t.get("drive_force_n");
    let k = x.iter().position(|&x| x > 100.0).unwrap();
    assert!(rel(f[k], m * GRAVITY * 0.006 + drag) < 1e-2, "{}", f[k]);
}
