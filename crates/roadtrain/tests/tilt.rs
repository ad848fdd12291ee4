//! The simulated tilt table (`tilt.rs`): its SRT against the rigid vehicle's T/(2h), which a
//! stiff vehicle reaches, and against Winkler's compliant-vehicle formula; the quasi-static
//! estimate lies above it.

use roadtrain::loads::GRAVITY;
use roadtrain::measure::static_rollover_threshold;
use roadtrain::tilt::{compliant_srt, compliant_srt_on_table, tilt_table};
use roadtrain::vehicle::{from_toml, presets};

/// A three-axle unit on identical single-tyred axles (no steer axle: a trailer on the table
/// alone), CoG 2.0 m high, of suspension roll stiffness `ks` and tyre stiffness `kz` per axle.
fn trailer(ks: f64, kz: f64, unsprung: f64) -> roadtrain::vehicle::Combination {
    let axle = |x: f64| {
        format!(
            r#"
[[units.axles]]
x_m = {x}
half_track_m = 1.0
group = "tridem"
roll_stiffness_n_m_per_rad = {ks}
roll_centre_height_m = 0.75
roll_damping_n_m_s_per_rad = 4.0e4
unsprung_mass_kg = {unsprung}
tyre = {{ model = "linear", cornering_stiffness_n_per_rad = 300000.0, vertical_stiffness_n_per_m = {kz} }}
"#
        )
    };
    let src = format!(
        r#"
name = "trailer"
idealised = true
[[units]]
name = "trailer"
mass_kg = 30000.0
yaw_inertia_kg_m2 = 400000.0
cog_x_m = 8.0
cog_height_m = 2.0
body = {{ length_m = 13.6, width_m = 2.55 }}
{}{}{}"#,
        axle(6.7),
        axle(8.0),
        axle(9.3)
    );
    from_toml(&src, "trailer.toml").unwrap()
}

/// A vehicle that barely rolls on its suspensions or tyres tips when the resultant of its
/// weight passes the lower wheels: tan θ = (T/2)/h, here 1.0/2.0 m.
#[test]
fn a_stiff_vehicle_tips_at_the_rigid_bound() {
    let mut errors = Vec::new();
    for (ks, kz) in [(1e7, 1e6), (1e8, 1e7), (1e9, 1e8)] {
        let t = tilt_table(&trailer(ks, kz, 10.0)).unwrap();
        errors.push(0.5 - t.srt_g);
    }
    println!("T/(2h) − tilt SRT: {errors:?}");
    // Below the bound and towards it: each tenfold stiffness takes most of the difference.
    assert!(errors.iter().all(|&e| e > 0.0), "{errors:?}");
    assert!(
        errors[1] < 0.15 * errors[0] && errors[2] < 0.15 * errors[1],
        "{errors:?}"
    );
    assert!(errors[2] < 1e-3, "{errors:?}");
}

/// On identical axles that all lift together, the table is Winkler's formula with the
/// table's g cos θ on the normal loads, exactly (a level turn would be the formula itself);
/// on the presets, whose axles lift one by one, the table is within 2 % of the formula.
/// Each lies below the quasi-static estimate and the rigid bound.
#[test]
fn the_tilt_table_agrees_with_winklers_formula() {
    let lone = trailer(8.0e5, 8.0e5, 700.0);
    let t = tilt_table(&lone).unwrap();
    let on_table = compliant_srt_on_table(&lone, t.angle);
    println!(
        "trailer: tilt {:.6} g, Winkler on the table {on_table:.6} g, on a level turn {:.6} g ({})",
        t.srt_g,
        compliant_srt(&lone),
        t.criterion
    );
    assert!(
        (t.srt_g - on_table).abs() < 1e-6 * on_table,
        "tilt {} g, Winkler {on_table} g",
        t.srt_g
    );
    assert!(
        t.criterion.contains("every axle of trailer"),
        "{}",
        t.criterion
    );
    for name in ["ems-truck-dolly-semitrailer", "tractor-semitrailer"] {
        let c = presets::load(name).unwrap().unwrap();
        let t = tilt_table(&c).unwrap();
        let w = compliant_srt(&c);
        let (qs, first) = static_rollover_threshold(&c).unwrap();
        let rigid = roadtrain::measure::rigid_srt_bound(&c, first).unwrap();
        println!(
            "{name}: tilt {:.4} g at {:.2}° ({}), Winkler {w:.4} g, quasi-static {:.4} g, T/(2h) {:.4} g",
            t.srt_g,
            t.angle.to_degrees(),
            t.criterion,
            qs / GRAVITY,
            rigid
        );
        assert!(
            (t.srt_g - w).abs() < 0.02 * w,
            "{name}: tilt {} g, Winkler {w} g",
            t.srt_g
        );
        assert!(t.srt_g < qs / GRAVITY && qs / GRAVITY <= rigid, "{name}");
        assert_eq!(t.first_unit, first, "{name}");
        assert!(t.criterion.contains("lifted"), "{name}: {}", t.criterion);
    }
}

/// The table measures the rearmost roll-coupled group alone: on the EMS, whose truck is a
/// roll group of its own ahead of the drawbar, raising the semitrailer's centre of mass
/// lowers the SRT at every step, however high it goes, and no truck axle is ever reported
/// lifted (the truck is held upright; left free, it tipped first above 1.6 m and ended the
/// table at the same 0.5187 g for every height).
#[test]
fn the_table_measures_the_rearmost_group_alone() {
    let text = presets::find("ems-truck-dolly-semitrailer").unwrap().toml;
    // The semitrailer's is the preset's last CoG height.
    let at = text.rfind("cog_height_m = 1.95").unwrap();
    let mut srts = Vec::new();
    for h in [1.4, 1.6, 1.8, 2.0, 2.2] {
        let src = format!("{}cog_height_m = {h:.2}{}", &text[..at], &text[at + 19..]);
        let c = from_toml(&src, "ems.toml").unwrap();
        let t = tilt_table(&c).unwrap();
        let truck_axles = c.units[0].axles.len();
        assert!(
            t.lift_angles[..truck_axles].iter().all(Option::is_none),
            "CoG {h} m: {:?}",
            t.lift_angles
        );
        assert!(t.criterion.contains("semitrailer"), "{}", t.criterion);
        srts.push(t.srt_g);
    }
    println!("EMS tilt SRT against the semitrailer's CoG height 1.4…2.2 m: {srts:?}");
    assert!(srts.windows(2).all(|w| w[1] < w[0]), "{srts:?}");
}

/// The slowly increasing steady turn on the 100 m circle (`ramp_steer_srt`): on the EMS,
/// with the drive axle's differential locked, the rearmost group's lateral acceleration at
/// rollover settles as the speed ramp slows (each halving of the rate moves it less than
/// 0.2 %), lies within 2 % of the tilt table and below the quasi-static estimate. With the
/// open differential it does not settle. The tractor–semitrailer's single drive axle lifts
/// and its wheels spin before the semitrailer rolls: no SRT, and the outcome says so.
#[test]
fn the_ramp_steer_srt_converges_beside_the_tilt_table() {
    use roadtrain::measure::ramp_steer_srt;
    let ems = presets::load("ems-truck-dolly-semitrailer")
        .unwrap()
        .unwrap();
    let tilt = tilt_table(&ems).unwrap().srt_g;
    let (qs, _) = static_rollover_threshold(&ems).unwrap();
    let locked: Vec<f64> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&r| ramp_steer_srt(&ems, r, true).unwrap().srt_g.unwrap())
        .collect();
    let open: Vec<f64> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&r| ramp_steer_srt(&ems, r, false).unwrap().srt_g.unwrap())
        .collect();
    println!("EMS ramp-steer SRT, ramps 0.1 / 0.05 / 0.025 m/s²: locked {locked:?}, open {open:?}; tilt {tilt:.4} g, quasi-static {:.4} g", qs / GRAVITY);
    let d1 = (locked[1] - locked[0]).abs();
    let d2 = (locked[2] - locked[1]).abs();
    assert!(d1 < 2e-3 * locked[1] && d2 < 2e-3 * locked[1], "{locked:?}");
    assert!(
        (locked[1] - tilt).abs() < 0.02 * tilt,
        "ramp {locked:?}, tilt {tilt}"
    );
    assert!(locked.iter().all(|&s| s < qs / GRAVITY), "{locked:?}");
    let ts = presets::load("tractor-semitrailer").unwrap().unwrap();
    let r = ramp_steer_srt(&ts, 0.05, true).unwrap();
    println!("tractor-semitrailer ramp-steer: {r:?}");
    assert!(r.srt_g.is_none(), "{r:?}");
    assert!(!r.outcome.contains("rollover"), "{r:?}");
    assert!(r.reached_g > 0.4, "{r:?}");
}
