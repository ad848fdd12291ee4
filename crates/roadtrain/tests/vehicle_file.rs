//! Vehicle files: the presets load with their documented static loads, and every validation
//! rule reports file, line, field path and the rule broken.

use roadtrain::loads::GRAVITY;
use roadtrain::vehicle::{ackermann_angle, from_toml, presets, Steering};

/// A small valid file; tests break one thing at a time.
const BASE: &str = r#"name = "base"
[[units]]
name = "tractor"
mass_kg = 7500.0
yaw_inertia_kg_m2 = 28000.0
cog_x_m = 2.87
cog_height_m = 1.0
body = { length_m = 5.9, width_m = 2.55 }
rear_coupling = { kind = "fifth_wheel", x_m = 4.75 }

[[units.axles]]
x_m = 1.45
half_track_m = 0.95
steering = "driver"
tyre = { model = "linear", cornering_stiffness_n_per_rad = 200000.0 }

[[units.axles]]
x_m = 5.25
half_track_m = 0.915
driven = true
tyre = { model = "linear", cornering_stiffness_n_per_rad = 195000.0 }

[[units]]
name = "semitrailer"
mass_kg = 32500.0
yaw_inertia_kg_m2 = 510000.0
cog_x_m = 6.812
cog_height_m = 1.95
body = { length_m = 13.6, width_m = 2.55 }
front_coupling = { kind = "kingpin", x_m = 1.60 }

[[units.axles]]
x_m = 9.30
half_track_m = 1.025
tyre = { model = "linear", cornering_stiffness_n_per_rad = 225500.0 }
"#;

/// The error text for `src`, which must be rejected.
fn error(src: &str) -> String {
    match from_toml(src, "vehicle.toml") {
        Ok(_) => panic!("accepted:\n{src}"),
        Err(e) => e.to_string(),
    }
}

/// Replaces the first occurrence of `from` after the `nth` match of `anchor`.
fn edit(anchor: &str, nth: usize, from: &str, to: &str) -> String {
    let start = BASE.match_indices(anchor).nth(nth).expect("anchor").0;
    let at = start + BASE[start..].find(from).expect("text to replace");
    format!("{}{}{}", &BASE[..at], to, &BASE[at + from.len()..])
}

fn line_of(src: &str, needle: &str) -> usize {
    src[..src.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn the_base_file_is_valid() {
    let c = from_toml(BASE, "vehicle.toml").unwrap();
    assert_eq!(c.n_units(), 2);
    assert_eq!(c.wheels.len(), 6);
}

#[test]
fn axle_outside_the_body() {
    let src = edit("[[units.axles]]", 2, "x_m = 9.30", "x_m = 14.2");
    let line = line_of(&src, "x_m = 14.2");
    assert_eq!(
        error(&src),
        format!("vehicle.toml:{line}: units[1].axles[0].x_m = 14.2: the axle lies outside the unit's body (0 … 13.6 m)")
    );
}

#[test]
fn coupling_outside_the_body() {
    let src = edit("rear_coupling", 0, "x_m = 4.75", "x_m = 6.5");
    let e = error(&src);
    let line = line_of(&src, "rear_coupling");
    assert_eq!(
        e,
        format!("vehicle.toml:{line}: units[0].rear_coupling.x_m = 6.5: the coupling lies outside the unit's body (0 … 5.9 m)")
    );
}

#[test]
fn non_positive_mass_and_inertia() {
    let src = edit("mass_kg", 1, "32500.0", "0.0");
    let line = line_of(&src, "mass_kg = 0.0");
    assert!(error(&src).contains(&format!(
        "vehicle.toml:{line}: units[1].mass_kg = 0: the mass must be positive"
    )));
    let src = edit("yaw_inertia", 0, "28000.0", "-5.0");
    assert!(
        error(&src).contains("units[0].yaw_inertia_kg_m2 = -5: the yaw inertia must be positive")
    );
}

#[test]
fn unit_without_axles() {
    let cut = BASE.rfind("[[units.axles]]").unwrap();
    let src = format!("{}axles = []\n", &BASE[..cut]).replace(
        "front_coupling = { kind = \"kingpin\", x_m = 1.60 }\n",
        "front_coupling = { kind = \"kingpin\", x_m = 1.60 }\naxles = []\n",
    );
    let src = src.trim_end_matches("axles = []\n").to_string();
    let line = line_of(&src, "axles = []");
    assert_eq!(
        error(&src),
        format!("vehicle.toml:{line}: units[1].axles: a unit needs at least one axle")
    );
    // Leaving the key out altogether is reported by the parser.
    let e = error(&BASE[..cut]);
    assert!(e.contains("units[1]: missing field `axles`"), "{e}");
}

#[test]
fn couplings_that_do_not_mate() {
    let src = edit("front_coupling", 0, "\"kingpin\"", "\"drawbar_eye\"");
    let line = line_of(&src, "front_coupling");
    assert_eq!(
        error(&src),
        format!("vehicle.toml:{line}: units[1].front_coupling.kind = \"drawbar_eye\": does not mate with the fifth_wheel at the rear of `tractor` (a fifth_wheel takes a kingpin; a hitch takes a drawbar_eye or rigid_drawbar)")
    );
    let src = edit(
        "rear_coupling",
        0,
        "rear_coupling = { kind = \"fifth_wheel\", x_m = 4.75 }\n",
        "",
    );
    assert!(error(&src).contains(
        "units[0].rear_coupling: `tractor` tows `semitrailer` and needs a rear coupling"
    ));
}

#[test]
fn steered_trailer_axle_needs_a_steering_law() {
    let src = edit(
        "[[units.axles]]",
        2,
        "half_track_m = 1.025",
        "half_track_m = 1.025\nsteering = \"driver\"",
    );
    let line = line_of(&src, "steering = \"driver\"\ntyre = { model = \"linear\", cornering_stiffness_n_per_rad = 225500.0");
    let e = error(&src);
    assert!(e.starts_with(&format!("vehicle.toml:{line}: units[1].axles[0].steering = \"driver\": the driver steers only the towing unit")), "{e}");
    let src = edit(
        "[[units.axles]]",
        2,
        "half_track_m = 1.025",
        "half_track_m = 1.025\nsteering = \"command\"",
    );
    assert!(error(&src).contains("units[1].axles[0].steering = \"command\": a command-steered axle needs its steering law, command_hinge and command_ratio"));
    // With the law it is accepted and follows the articulation angle.
    let src = edit(
        "[[units.axles]]",
        2,
        "half_track_m = 1.025",
        "half_track_m = 1.025\nsteering = \"command\"\ncommand_hinge = 1\ncommand_ratio = -0.4",
    );
    let c = from_toml(&src, "vehicle.toml").unwrap();
    assert_eq!(
        c.units[1].axles[0].steering,
        Steering::Command {
            hinge: 1,
            ratio: -0.4
        }
    );
    let mut angles = vec![0.0; c.wheels.len()];
    c.steer_angles(0.0, &[0.1], &[], &mut angles);
    assert!((angles[4] + 0.04).abs() < 1e-15);
}

#[test]
fn nan_and_infinite_numbers() {
    let src = edit("cog_height_m", 0, "1.0", "nan");
    let line = line_of(&src, "cog_height_m = nan");
    assert!(error(&src).contains(&format!(
        "vehicle.toml:{line}: units[0].cog_height_m = NaN: must be a finite number"
    )));
    let src = edit("half_track_m", 1, "0.915", "inf");
    assert!(error(&src).contains("units[0].axles[1].half_track_m = inf: must be a finite number"));
}

#[test]
fn unknown_keys_and_wrong_types() {
    let src = edit("cog_x_m", 0, "cog_x_m", "cog_z_m = 1.0\ncog_x_m");
    let line = line_of(&src, "cog_z_m");
    let e = error(&src);
    assert!(e.starts_with(&format!("vehicle.toml:{line}:1: units[0].cog_z_m: unknown field `cog_z_m`, expected one of `name`, `mass_kg`")), "{e}");
    let src = edit("mass_kg", 0, "7500.0", "\"heavy\"");
    let line = line_of(&src, "\"heavy\"");
    let e = error(&src);
    assert!(e.starts_with(&format!("vehicle.toml:{line}:")), "{e}");
    assert!(
        e.contains("units[0].mass_kg: invalid type: string \"heavy\", expected f64"),
        "{e}"
    );
}

#[test]
fn malformed_toml_reports_line_and_column() {
    let src = BASE.replace("mass_kg = 7500.0", "mass_kg = = 7500.0");
    let line = line_of(&src, "mass_kg = =");
    let e = error(&src);
    assert!(e.starts_with(&format!("vehicle.toml:{line}:11: ")), "{e}");
}

#[test]
fn statically_indeterminate_and_impossible_units() {
    // Three separate supports on the tractor.
    let src = edit("[[units.axles]]", 1, "[[units.axles]]", "[[units.axles]]\nx_m = 4.0\nhalf_track_m = 0.9\ntyre = { model = \"linear\", cornering_stiffness_n_per_rad = 1.0e5 }\n\n[[units.axles]]");
    assert!(error(&src).contains(
        "units[0].axles: the unit has 3 separate supports and is statically indeterminate"
    ));
    // A centre of gravity behind a drawbar trailer's only axle.
    let src = edit("front_coupling", 0, "\"kingpin\"", "\"drawbar_eye\"")
        .replace("\"fifth_wheel\"", "\"hitch\"");
    assert!(error(&src).contains("it cannot stand"));
}

#[test]
fn dual_tyres_need_their_spacing() {
    let src = edit(
        "half_track_m",
        1,
        "half_track_m = 0.915",
        "half_track_m = 0.915\ntyres = \"dual\"",
    );
    assert!(
        error(&src).contains("units[0].axles[1].tyres = \"dual\": dual tyres need dual_spacing_m")
    );
}

#[test]
fn all_problems_are_reported_together() {
    let src = edit("mass_kg", 1, "32500.0", "-1.0").replace("x_m = 9.30", "x_m = 20.0");
    let e = error(&src);
    assert_eq!(e.lines().count(), 2, "{e}");
}

#[test]
fn presets_load_with_their_documented_axle_loads() {
    let tonnes = |n: f64| n / GRAVITY / 1000.0;
    let ems = presets::load("ems-truck-dolly-semitrailer")
        .unwrap()
        .unwrap();
    let loads: Vec<Vec<f64>> = ems
        .units
        .iter()
        .map(|u| u.axles.iter().map(|a| tonnes(a.static_load)).collect())
        .collect();
    let want = [vec![7.5, 11.0, 6.5], vec![6.5, 6.5], vec![22.0 / 3.0; 3]];
    for (got, want) in loads.iter().zip(&want) {
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-3, "EMS axle loads {loads:?}");
        }
    }
    assert_eq!(ems.wheels.len(), 20);
    assert!((ems.total_mass() - 60000.0).abs() < 1e-9);
    // Overall length 25.25 m from the stations (front of truck to rear of semitrailer,
    // coupled straight).
    let u = &ems.units;
    let length = (u[0].body.front - u[0].rear_coupling.unwrap().x)
        + (u[1].front_coupling.unwrap().x - u[1].rear_coupling.unwrap().x)
        + (u[2].front_coupling.unwrap().x - u[2].body.rear);
    assert!((length - 25.25).abs() < 1e-9, "length {length}");

    let ts = presets::load("tractor-semitrailer").unwrap().unwrap();
    let t: Vec<f64> = ts.units[0]
        .axles
        .iter()
        .map(|a| tonnes(a.static_load))
        .collect();
    assert!(
        (t[0] - 6.1).abs() < 0.05 && (t[1] - 11.9).abs() < 0.05,
        "{t:?}"
    );
    assert!(presets::load("seed-fixture").unwrap().is_ok());
    // Every wheel's static load adds up to the weight (where the loads follow from statics;
    // a peer's given loads are checked in tests/presets.rs).
    for p in presets::PRESETS {
        let c = presets::load(p.name).unwrap().unwrap();
        if c.spec
            .units
            .iter()
            .flat_map(|u| &u.axles)
            .all(|a| a.static_load_n.is_some())
        {
            continue;
        }
        let sum: f64 = c.wheels.iter().map(|w| w.static_load).sum();
        assert!((sum - c.total_mass() * GRAVITY).abs() < 1e-6, "{}", p.name);
    }
}

#[test]
fn ackermann_angles_turn_the_inner_wheel_more() {
    let ems = presets::load("ems-truck-dolly-semitrailer")
        .unwrap()
        .unwrap();
    let Steering::Driver {
        ackermann_wheelbase: Some(l),
    } = ems.units[0].axles[0].steering
    else {
        panic!("EMS steer axle is Ackermann-steered");
    };
    // Default wheelbase: to the load-weighted centre of the fixed axles, 5.101 m.
    assert!((l - (11.0 * 4.60 + 6.5 * 5.95) / 17.5).abs() < 1e-9);
    let mut angles = vec![0.0; ems.wheels.len()];
    ems.steer_angles(0.2, &[0.0, 0.0], &[], &mut angles);
    let (left, right) = (angles[0], angles[1]);
    assert!(left > 0.2 && right < 0.2);
    // Both wheel axes pass through one turn centre on the line of the reference axle.
    let y = 0.95;
    let centre = l / libm::tan(0.2f64);
    assert!((l / libm::tan(left) - (centre - y)).abs() < 1e-9);
    assert!((l / libm::tan(right) - (centre + y)).abs() < 1e-9);
    assert_eq!(ackermann_angle(-0.2, l, -y), -left);
}

#[test]
fn tyre_files_and_tyre_models() {
    use roadtrain::tyre::Tyre;
    use roadtrain::vehicle::from_toml_with;
    let tir = "335_65R22_5_G275MSA_95psi.tir";
    // A bare file name is a Magic Formula tyre with default wheel data.
    let src = edit(
        "x_m = 5.25",
        0,
        r#"tyre = { model = "linear", cornering_stiffness_n_per_rad = 195000.0 }"#,
        &format!(r#"tyre = "{tir}""#),
    );
    let c = from_toml(&src, "v.toml").unwrap();
    let drive = &c.units[0].axles[1];
    assert!(matches!(drive.tyre, Tyre::MagicFormula(_)));
    // r_e = R0 − F_nom/(3 k_z) = 0.499 − 29912/(3·848550).
    assert!((drive.wheel.rolling_radius - (0.499 - 29912.0 / (3.0 * 848550.0))).abs() < 1e-12);
    // Unknown file: the field and the file are named.
    let e = error(&src.replace(tir, "nope.tir"));
    assert!(
        e.contains("units[0].axles[1].tyre.file = \"nope.tir\"") && e.contains("no shipped tyre"),
        "{e}"
    );
    // A malformed .tir names its line.
    let broken = presets::tyre_file(tir)
        .unwrap()
        .replace("PKY1                  =", "PKY1");
    let e = from_toml_with(&src, "v.toml", &|_| Ok(broken.clone()))
        .unwrap_err()
        .to_string();
    let line = broken.lines().position(|l| l.starts_with("PKY1")).unwrap() + 1;
    assert!(
        e.contains(&format!("line {line}: expected `KEY = value`")),
        "{e}"
    );
    // Keys of another model are refused, required ones demanded.
    let e = error(&src.replace(
        &format!(r#"tyre = "{tir}""#),
        &format!(r#"tyre = {{ model = "magic_formula", file = "{tir}", cornering_stiffness_n_per_rad = 1.0 }}"#),
    ));
    assert!(
        e.contains("cornering_stiffness_n_per_rad: does not apply to model = \"magic_formula\""),
        "{e}"
    );
    // So is an unbounded friction on a tyre that is not linear.
    let e = error(&src.replace(
        &format!(r#"tyre = "{tir}""#),
        &format!(r#"tyre = {{ model = "magic_formula", file = "{tir}", friction = "none" }}"#),
    ));
    assert!(
        e.contains("tyre.friction: does not apply to model = \"magic_formula\""),
        "{e}"
    );
    let e = error(&edit(
        "x_m = 9.30",
        0,
        "model = \"linear\", cornering_stiffness_n_per_rad = 225500.0",
        "model = \"brush\"",
    ));
    assert!(
        e.contains("units[1].axles[0].tyre.cornering_stiffness_n_per_rad: missing"),
        "{e}"
    );
    let e = error(&edit(
        "x_m = 9.30",
        0,
        "225500.0 }",
        "225500.0, relaxation_length_lateral_m = -0.1 }",
    ));
    assert!(
        e.contains(
            "relaxation_length_lateral_m = -0.1: the relaxation length must not be negative"
        ),
        "{e}"
    );
}

#[test]
fn roll_data_is_validated() {
    let e = error(&edit(
        "x_m = 9.30",
        0,
        "half_track_m = 1.025",
        "half_track_m = 1.025\nroll_stiffness_n_m_per_rad = 0.0",
    ));
    assert!(
        e.contains("roll_stiffness_n_m_per_rad = 0: the roll stiffness must be positive"),
        "{e}"
    );
    // Soft enough to fall over standing: the roll-coupled tractor + semitrailer is rejected.
    let soft = BASE.replace(
        "half_track_m = 1.025",
        "half_track_m = 1.025\nroll_stiffness_n_m_per_rad = 1000.0",
    );
    let soft = soft.replace(
        "half_track_m = 0.95\n",
        "half_track_m = 0.95\nroll_stiffness_n_m_per_rad = 1000.0\n",
    );
    let soft = soft.replace(
        "half_track_m = 0.915\n",
        "half_track_m = 0.915\nroll_stiffness_n_m_per_rad = 1000.0\n",
    );
    let e = error(&soft);
    assert!(e.contains("would roll over standing still"), "{e}");
}

/// The dynamic-roll keys: signs, the fifth wheel's roll on a fifth wheel only, its free play
/// only with a stiffness, a sprung mass left over, and the ranges.
#[test]
fn dynamic_roll_data_is_validated() {
    let cases = [
        (
            edit("x_m = 9.30", 0, "half_track_m = 1.025", "half_track_m = 1.025\nunsprung_mass_kg = -5.0"),
            "unsprung_mass_kg = -5: the unsprung mass must be positive",
        ),
        (
            edit("x_m = 9.30", 0, "half_track_m = 1.025", "half_track_m = 1.025\nroll_damping_n_m_s_per_rad = -1.0"),
            "roll_damping_n_m_s_per_rad = -1: the roll damping must not be negative",
        ),
        (
            BASE.replace(
                r#"rear_coupling = { kind = "fifth_wheel", x_m = 4.75 }"#,
                r#"rear_coupling = { kind = "fifth_wheel", x_m = 4.75, roll_lash_deg = 1.0 }"#,
            ),
            "roll_lash_deg = 1: free play needs a roll stiffness",
        ),
        (
            BASE.replace(
                r#"rear_coupling = { kind = "fifth_wheel", x_m = 4.75 }"#,
                r#"rear_coupling = { kind = "fifth_wheel", x_m = 4.75, roll_stiffness_n_m_per_rad = 1e12 }"#,
            ),
            "roll_stiffness_n_m_per_rad = 1e12: the fifth wheel's roll stiffness must lie within",
        ),
        (
            BASE.replacen("[[units]]", "roll = \"dynamic\"\n[[units]]", 1).replace(
                "half_track_m = 0.95\n",
                "half_track_m = 0.95\nunsprung_mass_kg = 7000.0\n",
            ),
            "dynamic roll needs a sprung mass",
        ),
        (
            BASE.replacen("[[units]]", "roll = \"sideways\"\n[[units]]", 1),
            "unknown variant `sideways`",
        ),
    ];
    for (src, message) in cases {
        let e = error(&src);
        assert!(e.contains(message), "{e}");
        assert!(e.contains("vehicle.toml:"), "no file and line: {e}");
    }
    // A kingpin half has no roll stiffness: it belongs on the fifth wheel.
    let e = error(&BASE.replace(
        r#"kind = "kingpin""#,
        r#"kind = "kingpin", roll_stiffness_n_m_per_rad = 5e6"#,
    ));
    assert!(e.contains("only a fifth wheel couples roll"), "{e}");
    // Both spellings of the default read, and a good dynamic file loads.
    for roll in ["quasi-static", "quasi_static", "dynamic"] {
        from_toml(
            &BASE.replacen("[[units]]", &format!("roll = \"{roll}\"\n[[units]]"), 1),
            "v.toml",
        )
        .unwrap();
    }
}

#[test]
fn the_load_model_is_checked_like_any_table() {
    let with =
        |table: &str| BASE.replacen("[[units]]", &format!("loads = {table}\n\n[[units]]"), 1);
    let c = from_toml(
        &with(r#"{ model = "lagged", time_constant_s = 0.05 }"#),
        "v.toml",
    )
    .unwrap();
    assert_eq!(
        c.load_model,
        Some(roadtrain::loads::LoadSolve::Lagged {
            time_constant: 0.05,
            corrections: 1,
            correction: roadtrain::loads::LoadCorrection::Evaluated,
        })
    );
    for (table, rule) in [
        (
            r#"{ model = "static", tolerance_n = 1.0 }"#,
            "loads.tolerance_n: does not apply to model = \"static\"",
        ),
        (
            r#"{ model = "lagged", time_constant_s = -1.0 }"#,
            "loads.time_constant_s = -1: the load lag's time constant must be positive",
        ),
        (
            r#"{ model = "lagged", corrections = 50 }"#,
            "loads.corrections = 50: at most 10 correction passes",
        ),
        (r#"{ model = "quasi" }"#, "unknown variant `quasi`"),
        (
            r#"{ model = "iterated", correction = "linearised" }"#,
            "loads.correction: does not apply to model = \"iterated\"",
        ),
        (
            r#"{ model = "lagged", correction = "extrapolated" }"#,
            "unknown variant `extrapolated`",
        ),
    ] {
        let e = error(&with(table));
        assert!(e.contains(rule), "{table}: {e}");
    }
}

#[test]
fn static_axle_loads_can_be_given_instead_of_derived() {
    // BASE's three axles with loads of our choosing (a peer's identified values), 392.4 kN
    // in all as the weights: they are taken as given.
    let given = [68_000.0, 110_000.0, 214_400.0];
    let mut src = BASE.to_string();
    for (anchor, n) in ["x_m = 1.45", "x_m = 5.25", "x_m = 9.30"].iter().zip(given) {
        src = src.replacen(anchor, &format!("{anchor}\nstatic_load_n = {n}"), 1);
    }
    let c = from_toml(&src, "v.toml").unwrap();
    let loads: Vec<f64> = c
        .units
        .iter()
        .flat_map(|u| &u.axles)
        .map(|a| a.static_load)
        .collect();
    assert_eq!(loads, given);
    assert!(
        c.warnings
            .iter()
            .all(|w| !w.to_string().contains("static axle loads")),
        "{:?}",
        c.warnings
    );
    // Loads that do not add up to the weights are kept, with a warning that says by how much.
    let heavy = src.replacen("static_load_n = 214400", "static_load_n = 250000", 1);
    let c = from_toml(&heavy, "v.toml").unwrap();
    let w: Vec<String> = c.warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        w.iter()
            .any(|w| w.contains("sum to 428.00 kN, the weights to 392.40 kN (+9.1 %)")),
        "{w:?}"
    );
    // Some axles but not all: refused, naming the first missing one.
    let partial = BASE.replacen("x_m = 1.45", "x_m = 1.45\nstatic_load_n = 68000.0", 1);
    let e = error(&partial);
    assert!(
        e.contains(
            "units[0].axles[1].static_load_n: missing: give every axle's static load, or none"
        ),
        "{e}"
    );
}
