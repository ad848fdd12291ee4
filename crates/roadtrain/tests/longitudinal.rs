//! The PBS longitudinal measures by simulation against hand calculations: the startability
//! limit set by the drive axle's friction or by the engine, whichever is lower, and the speed
//! held on 1 %.

use roadtrain::loads::GRAVITY;
use roadtrain::measure::longitudinal;
use roadtrain::vehicle::{from_toml, presets, Combination};

/// A 2-axle truck, 18 t, CoG 2 m behind the front axle (wheelbase 5 m) at 1.2 m, rear axle
/// driven, brush tyres of friction `mu`, a 600 N·m engine through a first gear of 40:1.
fn truck(mu: f64) -> Combination {
    truck_with(mu, "[10.0, 7.0, 5.0, 3.5, 2.5, 1.8, 1.3, 1.0]", 4.0, 600.0)
}

/// [`truck`] with other gears, final drive and idle speed \[rpm\].
fn truck_with(mu: f64, gears: &str, final_drive: f64, idle: f64) -> Combination {
    let src = format!(
        r#"
name = "rigid"
[powertrain]
torque_curve_rpm_n_m = [[{idle}, 600], [2000, 600]]
idle_rpm = {idle}
inertia_kg_m2 = 2.0
drag_torque_n_m = 100.0
gear_ratios = {gears}
final_drive_ratio = {final_drive}
clutch_capacity_n_m = 1500.0
clutch_engagement_s = 1.0
launch_rpm = {launch}
upshift_rpm = 1900.0
downshift_rpm = 1000.0
shift_time_s = 0.5
[[units]]
name = "truck"
mass_kg = 18000.0
yaw_inertia_kg_m2 = 90000.0
cog_x_m = 3.0
cog_height_m = 1.2
body = {{ length_m = 8.0, width_m = 2.55 }}
aero = {{ drag_area_m2 = 6.0, x_m = 0.0 }}
[[units.axles]]
x_m = 1.0
half_track_m = 1.025
steering = "driver"
ackermann = false
roll_stiffness_n_m_per_rad = 6.0e5
roll_centre_height_m = 0.5
tyre = {{ model = "brush", cornering_stiffness_n_per_rad = 250000.0, load_exponent = 1.0, friction_coefficient = {mu} }}
[[units.axles]]
x_m = 6.0
half_track_m = 1.025
driven = true
roll_stiffness_n_m_per_rad = 1.4e6
roll_centre_height_m = 0.8
tyre = {{ model = "brush", cornering_stiffness_n_per_rad = 300000.0, load_exponent = 1.0, friction_coefficient = {mu} }}
"#,
        launch = (1.5 * idle).min(1000.0)
    );
    from_toml(&src, "rigid.toml").unwrap()
}

const F_R: f64 = 0.006;

/// The friction limit: traction control passes 0.95 μ N_rear, and on the grade the rear axle
/// carries N_rear = m g (a cos θ + h sin θ)/L, so 0.95 μ (a cos θ + h sin θ)/L = sin θ + f_r cos θ.
fn friction_limit(mu: f64) -> f64 {
    let (a, h, l, k) = (2.0, 1.2, 5.0, 0.95 * mu);
    (k * a / l - F_R) / (1.0 - k * h / l)
}

/// The engine limit: the clutch passes the engine's 600 N·m through first gear,
/// η G T / r = m g (sin θ + f_r cos θ).
fn engine_limit(c: &Combination) -> f64 {
    let p = c.powertrain.as_ref().unwrap();
    let r = c.units[0].axles[1].wheel.rolling_radius;
    let f = p.efficiency(0) * p.ratio(0) * 600.0 / r / (c.total_mass() * GRAVITY);
    // sin θ + f_r cos θ = f  ⇒  θ = asin(f/√(1+f_r²)) − atan(f_r).
    let theta = libm::asin(f / (1.0 + F_R * F_R).sqrt()) - libm::atan(F_R);
    libm::tan(theta)
}

/// The search finds the lower of the two limits, within its resolution and the little the
/// 10 m-in-30 s criterion takes off at the threshold.
#[test]
fn startability_is_the_lower_of_the_friction_and_engine_limits() {
    for mu in [0.3, 1.0] {
        let c = truck(mu);
        let (fl, el) = (friction_limit(mu), engine_limit(&c));
        let limit = fl.min(el);
        let found = longitudinal::startability(&c, roadtrain::DRY_ROAD_FRICTION).unwrap();
        eprintln!(
            "μ = {mu}: friction limit {:.2} %, engine limit {:.2} %, found {:.2} % ({} runs)",
            100.0 * fl,
            100.0 * el,
            100.0 * found.value,
            found.runs
        );
        assert!(!found.at_least);
        assert!(
            found.value <= limit && found.value > limit - 0.005,
            "μ = {mu}: found {} for a limit of {limit}",
            found.value
        );
    }
    // The two cases are limited by different things.
    assert!(friction_limit(0.3) < engine_limit(&truck(0.3)));
    assert!(friction_limit(1.0) > engine_limit(&truck(1.0)));
}

/// Gradeability B against the steady-state balance, in one direct gear of 4:1 on the engine's
/// flat 600 N·m from a 100 rpm idle (so every speed searched lies on the flat curve in that
/// one gear, and the tyres' slip does not change the torque):
/// η G T/r = m g (sin θ + f_r cos θ) + ½ ρ C_d A v² on 1 %.
#[test]
fn gradeability_b_is_the_steady_power_balance() {
    let c = truck_with(1.0, "[1.0]", 4.0, 100.0);
    let p = c.powertrain.clone().unwrap();
    let r = c.units[0].axles[1].wheel.rolling_radius;
    let m = c.total_mass();
    let theta = libm::atan(0.01);
    let drive = p.efficiency(0) * p.ratio(0) * 600.0 / r;
    let resist = m * GRAVITY * (libm::sin(theta) + F_R * libm::cos(theta));
    let v = ((drive - resist) / (0.5 * 1.225 * 6.0)).sqrt();
    let n_rpm = p.ratio(0) * v / r / roadtrain::powertrain::RPM;
    assert!((100.0..2000.0).contains(&n_rpm), "{n_rpm} rpm");
    let found = longitudinal::gradeability_b(&c, roadtrain::DRY_ROAD_FRICTION).unwrap();
    eprintln!(
        "gradeability B: balance {:.2} km/h, found {:.2} km/h ({} runs)",
        3.6 * v,
        3.6 * found.value,
        found.runs
    );
    assert!(
        found.value <= v && found.value > v - 0.5 / 3.6,
        "{} vs {v}",
        found.value
    );
}

/// The EMS: every measure found, none at the top of its range, and the ordering physics asks
/// for (keeping moving is no harder than starting).
#[test]
fn the_ems_gets_all_four() {
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let l = longitudinal::longitudinal(&c, roadtrain::DRY_ROAD_FRICTION).unwrap();
    eprintln!(
        "EMS: startability {:.2} %, gradeability A {:.2} %, B {:.1} km/h, 100 m in {:.2} s",
        100.0 * l.startability.value,
        100.0 * l.gradeability_a.value,
        3.6 * l.gradeability_b.value,
        l.acceleration
    );
    assert!(l.startability.value > 0.05 && !l.startability.at_least);
    assert!(l.gradeability_a.value >= l.startability.value - 0.0025);
    assert!(l.gradeability_b.value > 60.0 / 3.6);
    assert!(l.acceleration > 10.0 && l.acceleration < 40.0);
    // A vehicle without a powertrain (the source model of Ghandriz et al.) has none.
    let source = presets::load("ghandriz-a-double").unwrap().unwrap();
    assert!(matches!(
        longitudinal::startability(&source, roadtrain::DRY_ROAD_FRICTION),
        Err(longitudinal::LongitudinalError::NoPowertrain(_))
    ));
}

/// The catalogue's single runs of the searches on the EMS (startability 14.65 %, docs): it
/// starts on 10 % and not on 16 %; the acceleration run is the measure's own run; 70 km/h is
/// held on 1 %; a vehicle without a powertrain is refused with why.
#[test]
fn the_catalogue_runs_of_the_searches_behave_as_the_measures_say() {
    use roadtrain::manoeuvre;
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let run = |name: &str, sets: &[(&str, f64)]| {
        let m = manoeuvre::find(name).unwrap();
        let sets: Vec<(String, f64)> = sets.iter().map(|(k, v)| (k.to_string(), *v)).collect();
        let t = m.run(&c, &m.values(&sets).unwrap()).unwrap();
        assert!(m.completed(&t), "{name}: {:?}", t.stop);
        t
    };
    let climbed = |t: &roadtrain::trajectory::Trajectory| t.last("unit0_x_m");
    assert!(climbed(&run("startability", &[])) >= longitudinal::START_DISTANCE);
    assert!(climbed(&run("startability", &[("grade_pct", 16.0)])) < longitudinal::START_DISTANCE);
    let t = run("acceleration", &[]);
    let (time, x) = (t.get("t_s"), t.get("unit0_x_m"));
    let k = x.iter().position(|&x| x >= 100.0).unwrap();
    let at_100 = time[k - 1] + (100.0 - x[k - 1]) / (x[k] - x[k - 1]) * (time[k] - time[k - 1]);
    let measure = longitudinal::acceleration_time(&c, roadtrain::DRY_ROAD_FRICTION).unwrap();
    assert!(
        (at_100 - measure).abs() < 1e-9,
        "{at_100} s against {measure} s"
    );
    let t = run("gradeability-b", &[]);
    assert!((t.last("unit0_vx_m_s") - 70.0 / 3.6).abs() < longitudinal::HOLD_TOLERANCE);
    assert!(t.get("gear").iter().all(|&g| g >= 1.0));
    let t = run("gradeability-a", &[("grade_pct", 8.0)]);
    assert!(t.last("unit0_vx_m_s") > 0.05);
    let m = manoeuvre::find("startability").unwrap();
    let bare = presets::load("ghandriz-a-double").unwrap().unwrap();
    let e = m
        .run(&bare, &m.values(&[]).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no powertrain"), "{e}");
}
