//! The vehicle file's speed-control law (`speed_control`): the force the law commands, a P
//! controller's steady speed error against the drag it must overcome, a force limit, and a
//! braking demand as negative drive instead of service-brake torque.

use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::trajectory::Trajectory;
use roadtrain::vehicle::{from_toml_with, presets, Combination};

/// The EMS with `top` added at the top level and drag on the truck.
fn ems_with(top: &str) -> Result<Combination, String> {
    let p = presets::find(presets::DEFAULT).unwrap();
    // The preset's own drag out, the test's in.
    let bare: String = p
        .toml
        .lines()
        .filter(|l| !l.starts_with("aero = "))
        .map(|l| format!("{l}\n"))
        .collect();
    let text = bare
        .replacen("\n[powertrain]", &format!("\n{top}\n\n[powertrain]"), 1)
        .replacen(
            "body = { length_m = 9.80, width_m = 2.55 }",
            "body = { length_m = 9.80, width_m = 2.55 }\naero = { drag_area_m2 = 6.0, air_density_kg_m3 = 1.2 }",
            1,
        );
    from_toml_with(&text, "ems.toml", &|f| {
        presets::tyre_file(f)
            .map(str::to_string)
            .ok_or_else(|| f.to_string())
    })
    .map_err(|e| e.to_string())
}

fn run(c: &Combination, control: SpeedControl, u0: f64, duration: f64) -> Trajectory {
    let inputs = Inputs::new(SteerInput::Constant { angle: 0.0 }, control, u0);
    simulate(c, &inputs, &Settings::new(duration))
}

fn last(t: &Trajectory, col: &str) -> f64 {
    *t.get(col).last().unwrap()
}

#[test]
fn a_p_law_commands_kp_m_e_and_settles_short_of_its_target() {
    let kp = 0.5;
    let c = ems_with(&format!("speed_control = {{ law = \"p\", kp_1_s = {kp} }}")).unwrap();
    let m = c.total_mass();
    let target = 80.0 / 3.6;
    let t = run(&c, SpeedControl::Hold { target }, target, 60.0);
    let u = last(&t, "unit0_vx_m_s");
    let force = last(&t, "drive_force_n");
    // The law, exactly: F = k_p·m·(target − u).
    assert!(
        (force - kp * m * (target - u)).abs() < 1e-6 * force,
        "{force}"
    );
    // Steady: the force covers drag and rolling resistance, so the speed stays below target
    // by F/(k_p m) > the drag alone would need.
    let drag = 0.5 * 1.2 * 6.0 * u * u;
    assert!(last(&t, "unit0_ax_m_s2").abs() < 1e-4);
    assert!(
        force > drag && target - u > drag / (kp * m),
        "{force} {drag} {u}"
    );
    // The default PI law has no steady error.
    let pi = ems_with("").unwrap();
    let t = run(&pi, SpeedControl::Hold { target }, target, 60.0);
    assert!((last(&t, "unit0_vx_m_s") - target).abs() < 1e-3);
}

#[test]
fn a_force_limit_caps_the_demand() {
    let c = ems_with("speed_control = { max_force_n = 5000.0 }").unwrap();
    let t = run(&c, SpeedControl::Hold { target: 25.0 }, 10.0, 5.0);
    let peak = t
        .get("drive_force_n")
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    assert!((peak - 5000.0).abs() < 1e-9, "peak demand {peak}");
}

#[test]
fn negative_drive_brakes_with_the_driven_axles_not_the_service_brakes() {
    let brakes = |t: &Trajectory| -> f64 {
        t.columns
            .iter()
            .filter(|c| c.name.ends_with("_brake_n_m"))
            .map(|c| c.values.iter().fold(0.0f64, |a, v| a.max(v.abs())))
            .fold(0.0, f64::max)
    };
    // Asked to slow from 25 to 20 m/s.
    let control = SpeedControl::Hold { target: 20.0 };
    let service = run(&ems_with("").unwrap(), control, 25.0, 3.0);
    let engine = run(
        &ems_with("speed_control = { negative_drive = true }").unwrap(),
        control,
        25.0,
        3.0,
    );
    assert!(brakes(&service) > 1000.0);
    assert_eq!(brakes(&engine), 0.0);
    // Both slow down: the demand is negative and the speed falls.
    for t in [&service, &engine] {
        assert!(t.get("drive_force_n")[10] < 0.0);
        assert!(last(t, "unit0_vx_m_s") < 24.0);
    }
}

#[test]
fn bad_laws_are_refused_with_the_field() {
    for (table, rule) in [
        (
            "speed_control = { law = \"p\", ki_1_s2 = 1.0 }",
            "speed_control.ki_1_s2: does not apply to law = \"p\"",
        ),
        (
            "speed_control = { kp_1_s = 0.0 }",
            "speed_control.kp_1_s = 0: the proportional gain must be positive",
        ),
        (
            "speed_control = { max_force_n = 1.0, max_acceleration_m_s2 = 1.0 }",
            "give one force limit",
        ),
        ("speed_control = { law = \"pid\" }", "unknown variant `pid`"),
    ] {
        let e = ems_with(table).unwrap_err();
        assert!(e.contains(rule), "{table}: {e}");
    }
}
