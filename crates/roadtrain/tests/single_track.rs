//! The single-track options as physics: a lumped (single-track) axle carries one tyre at the
//! centreline, an applied axle force reaches the road as given, and a two-axle lumped truck
//! on linear tyres turns as the linear bicycle model says in closed form.

use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::trajectory::StopReason;
use roadtrain::tyre::{SlipState, TyreModel};
use roadtrain::vehicle::{from_toml, Combination};

const MASS: f64 = 18000.0;
const INERTIA: f64 = 90000.0;
/// CoG to front axle a, CoG to rear axle b \[m\].
const A: f64 = 3.0;
const B: f64 = 2.0;
const C_FRONT: f64 = 400_000.0;
const C_REAR: f64 = 900_000.0;

/// A two-axle truck with lumped axles: `tyre_front`, `tyre_rear` are the tyre tables, `top`
/// the file's top-level keys, `unit` more keys of the unit.
fn truck_with(tyre_front: &str, tyre_rear: &str, top: &str, unit: &str) -> Combination {
    let src = format!(
        r#"
name = "bicycle"
{top}
[[units]]
name = "truck"
mass_kg = {MASS}
yaw_inertia_kg_m2 = {INERTIA}
cog_x_m = 4.0
cog_height_m = 1.0
body = {{ length_m = 8.0, width_m = 2.55 }}
{unit}
[[units.axles]]
x_m = {front}
half_track_m = 1.025
tyres = "lumped"
steering = "driver"
ackermann = false
tyre = {tyre_front}
[[units.axles]]
x_m = {rear}
half_track_m = 0.9
tyres = "lumped"
driven = true
tyre = {tyre_rear}
"#,
        front = 4.0 - A,
        rear = 4.0 + B,
    );
    from_toml(&src, "bicycle.toml").unwrap()
}

fn truck(tyre_front: &str, tyre_rear: &str, top: &str) -> Combination {
    truck_with(tyre_front, tyre_rear, top, "")
}

fn linear(c: f64) -> String {
    format!(
        r#"{{ model = "linear", cornering_stiffness_n_per_rad = {c}, friction = "none", rolling_resistance = 0.0, relaxation_length_lateral_m = 0.0, relaxation_length_longitudinal_m = 0.0 }}"#
    )
}

const SINGLE_TRACK: &str = r#"loads = { model = "static" }
longitudinal_forces = "applied"
speed_control = { law = "pi", kp_1_s = 2.0, ki_1_s2 = 1.0, max_acceleration_m_s2 = 5.0, negative_drive = true }"#;

#[test]
fn a_lumped_truck_turns_as_the_linear_bicycle_model() {
    // Steady state of the linear bicycle model (e.g. Wong, Theory of Ground Vehicles, §5.2):
    // r/δ = u / (L + K u²), K = m (b/C_f − a/C_r) / L; the CoG sideslip
    // β = δ·(b − m a u²/(C_r L)) / (L + K u²). Small δ keeps tan α ≈ α to 1e-6; measured: 2e-7 relative.
    let c = truck(&linear(C_FRONT), &linear(C_REAR), SINGLE_TRACK);
    let l = A + B;
    let k = MASS * (B / C_FRONT - A / C_REAR) / l;
    for kmh in [30.0, 60.0, 90.0] {
        let u = kmh / 3.6;
        let delta = 0.002;
        let inputs = Inputs::new(
            SteerInput::Constant { angle: delta },
            SpeedControl::Hold { target: u },
            u,
        );
        let tr = simulate(&c, &inputs, &Settings::new(30.0));
        assert_eq!(tr.stop, StopReason::EndTime);
        let r = tr.last("unit0_yaw_rate_rad_s");
        let (vx, vy) = (tr.last("unit0_vx_m_s"), tr.last("unit0_vy_m_s"));
        let gain = vx / (l + k * vx * vx);
        let beta = (B - MASS * A * vx * vx / (C_REAR * l)) / (l + k * vx * vx);
        let err_r = (r / delta - gain).abs() / gain;
        let err_beta = ((vy / vx) / delta - beta).abs() / beta.abs();
        assert!(err_r < 1e-5, "{kmh} km/h: r/δ = {} vs {gain}", r / delta);
        assert!(
            err_beta < 1e-5,
            "{kmh} km/h: β/δ = {} vs {beta}",
            vy / vx / delta
        );
        // The speed is held: the controller's error is within a millimetre per second.
        assert!((vx - u).abs() < 1e-3);
    }
}

#[test]
fn a_lumped_axle_is_one_tyre_on_the_centreline_at_the_axle_load() {
    // Brush tyres, whose force is not proportional to load: the lumped axle's two halves must
    // sum to one tyre at the axle's whole load (the axle's stiffness), not to two tyres at
    // half the load each. Static loads: no transfer shifts load between the halves.
    let brush = |c: f64| {
        format!(
            r#"{{ model = "brush", cornering_stiffness_n_per_rad = {c}, friction_coefficient = 0.8, relaxation_length_lateral_m = 0.0 }}"#
        )
    };
    let c = truck(
        &brush(C_FRONT),
        &brush(C_REAR),
        r#"loads = { model = "static" }"#,
    );
    // Both halves stand on the centreline, on the axle's station.
    for w in &c.wheels {
        assert_eq!(w.pivot[1], 0.0);
        assert_eq!(w.lateral_offset, 0.0);
    }
    let u = 40.0 / 3.6;
    let inputs = Inputs::new(
        SteerInput::Constant { angle: 0.05 },
        SpeedControl::Hold { target: u },
        u,
    );
    let tr = simulate(&c, &inputs, &Settings::new(8.0));
    assert_eq!(tr.stop, StopReason::EndTime);
    for (axle, stem) in ["truck_a1", "truck_a2"].iter().enumerate() {
        let col = |side: &str, q: &str| tr.last(&format!("wheel_{stem}_{side}_{q}"));
        let (fy_l, fy_r) = (col("l", "fy_n"), col("r", "fy_n"));
        let (fz_l, fz_r) = (col("l", "fz_n"), col("r", "fz_n"));
        assert_eq!(fz_l, fz_r);
        assert_eq!(fy_l, fy_r);
        let alpha = col("l", "slip_rad");
        let slip = SlipState {
            vx: u,
            slip_ratio: col("l", "slip_ratio"),
            tan_slip_angle: libm::tan(alpha),
        };
        let tyre = &c.units[0].axles[axle].tyre;
        let whole = tyre.forces(&slip, fz_l + fz_r, 1.0).lateral;
        assert!(
            (fy_l + fy_r - whole).abs() < 1e-6 * whole.abs(),
            "{stem}: halves {} vs one tyre {whole}",
            fy_l + fy_r
        );
        // Two tyres at half the load would give a different force (the brush tyre is not
        // homogeneous in load at this slip): the check above can tell them apart.
        let two = 2.0 * tyre.forces(&slip, 0.5 * (fz_l + fz_r), 1.0).lateral;
        assert!((two - whole).abs() > 1e-3 * whole.abs());
    }
}

#[test]
fn an_applied_axle_force_reaches_the_road_as_given() {
    // Applied forces: the drive axle's contact force equals the controller's demand, and on
    // a straight run at constant speed it balances the drag exactly: F = ½ρC_dA·u².
    let with_drag = truck_with(
        &linear(C_FRONT),
        &linear(C_REAR),
        SINGLE_TRACK,
        "aero = { drag_area_m2 = 6.0, x_m = 0.0, air_density_kg_m3 = 1.2 }",
    );
    let u = 80.0 / 3.6;
    let inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target: u },
        u,
    );
    let tr = simulate(&with_drag, &inputs, &Settings::new(60.0));
    assert_eq!(tr.stop, StopReason::EndTime);
    let v = tr.last("unit0_vx_m_s");
    let drag = 0.5 * 1.2 * 6.0 * v * v;
    let fx = tr.last("wheel_truck_a2_l_fx_n") + tr.last("wheel_truck_a2_r_fx_n");
    assert!(
        (fx - drag).abs() < 1e-6 * drag,
        "drive {fx} N vs drag {drag} N"
    );
    // No force on the free-rolling front axle (no rolling resistance), and the wheels carry
    // no spin dynamics: their spin states do not move.
    assert_eq!(tr.last("wheel_truck_a1_l_fx_n"), 0.0);
}

#[test]
fn applied_forces_need_linear_tyres_and_lumped_axles_no_twin_spacing() {
    let src = r#"
name = "bad"
longitudinal_forces = "applied"
[[units]]
name = "truck"
mass_kg = 18000.0
yaw_inertia_kg_m2 = 90000.0
cog_x_m = 4.0
cog_height_m = 1.0
body = { length_m = 8.0, width_m = 2.55 }
[[units.axles]]
x_m = 1.0
half_track_m = 1.025
steering = "driver"
tyre = { model = "brush", cornering_stiffness_n_per_rad = 250000.0 }
[[units.axles]]
x_m = 6.0
half_track_m = 0.9
tyres = "lumped"
dual_spacing_m = 0.35
driven = true
tyre = { model = "linear", cornering_stiffness_n_per_rad = 300000.0 }
"#;
    let e = from_toml(src, "bad.toml").unwrap_err().to_string();
    assert!(
        e.contains("units[0].axles[0].tyre.model") && e.contains("needs linear tyres"),
        "{e}"
    );
    assert!(
        e.contains("units[0].axles[1].dual_spacing_m") && e.contains("lumped axle"),
        "{e}"
    );
}
