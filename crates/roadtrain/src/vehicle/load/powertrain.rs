//! The `powertrain` table's rules.

use super::checker::*;
use crate::number::short;
use crate::vehicle::spec::{LongitudinalForces, PowertrainSpec, VehicleSpec};

/// The `powertrain` table: a torque curve of increasing speeds, gears decreasing, speeds in
/// order (idle < launch, downshift < upshift ≤ the curve's last speed), shift points that a
/// gear step cannot cross at once, and driven axles to drive.
pub(super) fn validate_powertrain(spec: &VehicleSpec, p: &PowertrainSpec, ctx: &mut Checker) {
    torque_curve(p, ctx);
    engine_clutch_and_final_drive(p, ctx);
    shift_speeds(p, ctx);
    gears(p, ctx);
    driven(spec, ctx);
}

/// `powertrain.KEY`, the path of a key of the table.
fn at(key: &str) -> String {
    format!("powertrain.{key}")
}

/// The torque curve: at least two points, speeds positive and increasing, torques not
/// negative.
fn torque_curve(p: &PowertrainSpec, ctx: &mut Checker) {
    let curve = &p.torque_curve_rpm_n_m;
    if curve.len() < 2 {
        ctx.fail(
            &at("torque_curve_rpm_n_m"),
            ": needs at least two [rpm, N·m] points".into(),
        );
    }
    for (k, pt) in curve.iter().enumerate() {
        let path = format!("powertrain.torque_curve_rpm_n_m[{k}]");
        if ctx.finite(&path, pt[0]) && ctx.finite(&path, pt[1]) {
            if pt[0] <= 0.0 || pt[1] < 0.0 {
                ctx.fail(
                    &path,
                    format!(
                        " = [{}, {}]: speeds must be positive and torques not negative",
                        short(pt[0]),
                        short(pt[1])
                    ),
                );
            }
            if k > 0 && pt[0] <= curve[k - 1][0] {
                ctx.fail(
                    &path,
                    format!(
                        ": speed {} rpm does not increase on {} rpm",
                        short(pt[0]),
                        short(curve[k - 1][0])
                    ),
                );
            }
        }
    }
}

/// The engine's speeds, inertia and torques, the clutch, the shift's times and torque ramps and
/// the final drive, each within its range.
fn engine_clutch_and_final_drive(p: &PowertrainSpec, ctx: &mut Checker) {
    let curve = &p.torque_curve_rpm_n_m;
    let rpm = plausible((1.0, 2.0e4), (300.0, 4000.0), "rpm");
    ctx.plausible(&at("idle_rpm"), p.idle_rpm, "the idle speed", rpm);
    ctx.plausible(&at("launch_rpm"), p.launch_rpm, "the launch speed", rpm);
    ctx.plausible(&at("upshift_rpm"), p.upshift_rpm, "the upshift speed", rpm);
    ctx.plausible(
        &at("downshift_rpm"),
        p.downshift_rpm,
        "the downshift speed",
        rpm,
    );
    ctx.positive(&at("inertia_kg_m2"), p.inertia_kg_m2, "the engine inertia");
    // Plausibility (docs/vehicle-format.md, "Plausibility"): a heavy-vehicle engine gives up
    // to about 3 500 N·m and has 1–6 kg·m² with its flywheel; its gearbox up to 18 gears.
    for (k, pt) in curve.iter().enumerate() {
        ctx.plausible(
            &format!("powertrain.torque_curve_rpm_n_m[{k}]"),
            pt[1],
            "the engine torque",
            plausible((0.0, 1.0e5), (0.0, 5000.0), "N·m"),
        );
    }
    ctx.plausible(
        &at("inertia_kg_m2"),
        p.inertia_kg_m2,
        "the engine inertia",
        plausible((1.0e-3, 1.0e3), (0.3, 20.0), "kg·m²"),
    );
    ctx.plausible(
        &at("clutch_capacity_n_m"),
        p.clutch_capacity_n_m,
        "the clutch capacity",
        plausible((0.0, 2.0e5), (0.0, 1.0e4), "N·m"),
    );
    let gears = p.gear_ratios.len();
    if gears > 40 {
        ctx.implausible(
            &at("gear_ratios"),
            format!(": {gears} gears: a gearbox has at most 40"),
        );
    } else if gears > 24 {
        ctx.warn(
            &at("gear_ratios"),
            format!(": {gears} gears is unusual (usually 1 … 24)"),
        );
    }
    ctx.non_negative(&at("drag_torque_n_m"), p.drag_torque_n_m, "the drag torque");
    if let Some(t) = p.shift_brake_torque_n_m {
        ctx.non_negative(&at("shift_brake_torque_n_m"), t, "the shift brake torque");
    }
    ctx.positive(
        &at("clutch_capacity_n_m"),
        p.clutch_capacity_n_m,
        "the clutch capacity",
    );
    ctx.non_negative(
        &at("clutch_engagement_s"),
        p.clutch_engagement_s,
        "the engagement time",
    );
    ctx.non_negative(&at("shift_time_s"), p.shift_time_s, "the shift time");
    for (key, v) in [
        ("torque_ramp_down_s", p.torque_ramp_down_s),
        ("torque_ramp_up_s", p.torque_ramp_up_s),
    ] {
        if let Some(v) = v {
            if ctx.finite(&at(key), v) && !(0.05..=2.0).contains(&v) {
                ctx.fail(
                    &at(key),
                    format!(
                        " = {}: must lie in 0.05 … 2 s (an automated gearbox ramps the torque; a step cut rings the driveline, and with the drive tyres slipping the gearbox then hunts between two gears)",
                        short(v)
                    ),
                );
            }
        }
    }
    ctx.positive(
        &at("final_drive_ratio"),
        p.final_drive_ratio,
        "the final-drive ratio",
    );
    if let Some(e) = p.final_drive_efficiency {
        ctx.plausible(
            &at("final_drive_efficiency"),
            e,
            "the efficiency",
            plausible((0.5, 1.0), (0.85, 1.0), "-"),
        );
    }
}

/// The speeds in order: idle < launch, downshift < upshift ≤ the torque curve's last speed.
fn shift_speeds(p: &PowertrainSpec, ctx: &mut Checker) {
    let max_rpm = p
        .torque_curve_rpm_n_m
        .last()
        .map_or(f64::INFINITY, |pt| pt[0]);
    if p.launch_rpm <= p.idle_rpm {
        ctx.fail(
            &at("launch_rpm"),
            format!(
                " = {}: must exceed idle_rpm = {}",
                short(p.launch_rpm),
                short(p.idle_rpm)
            ),
        );
    }
    if p.downshift_rpm >= p.upshift_rpm {
        ctx.fail(
            &at("downshift_rpm"),
            format!(
                " = {}: must lie below upshift_rpm = {}",
                short(p.downshift_rpm),
                short(p.upshift_rpm)
            ),
        );
    }
    if p.upshift_rpm > max_rpm {
        ctx.fail(
            &at("upshift_rpm"),
            format!(
                " = {}: beyond the torque curve's last speed {} rpm",
                short(p.upshift_rpm),
                short(max_rpm)
            ),
        );
    }
}

/// The gears: at least one, decreasing, with steps an upshift cannot cross into a downshift;
/// their efficiencies, traction control and the start gear.
fn gears(p: &PowertrainSpec, ctx: &mut Checker) {
    let ratios = &p.gear_ratios;
    if ratios.is_empty() {
        ctx.fail(&at("gear_ratios"), ": needs at least one gear".into());
    }
    for (k, &r) in ratios.iter().enumerate() {
        let path = format!("powertrain.gear_ratios[{k}]");
        ctx.positive(&path, r, "a gear ratio");
        if k > 0 && r >= ratios[k - 1] {
            ctx.fail(
                &path,
                format!(
                    " = {}: gears must decrease (gear {} is {})",
                    short(r),
                    k,
                    short(ratios[k - 1])
                ),
            );
        } else if k > 0 && p.upshift_rpm * r / ratios[k - 1] <= p.downshift_rpm {
            ctx.fail(
                &path,
                format!(
                    " = {}: shifting up from gear {k} at {} rpm would land at {} rpm, below downshift_rpm = {} (the gearbox would hunt): widen the shift speeds or close the step",
                    short(r),
                    short(p.upshift_rpm),
                    short(p.upshift_rpm * r / ratios[k - 1]),
                    short(p.downshift_rpm)
                ),
            );
        }
    }
    if let Some(e) = &p.gear_efficiencies {
        if e.len() != ratios.len() {
            ctx.fail(
                &at("gear_efficiencies"),
                format!(": {} values for {} gears", e.len(), ratios.len()),
            );
        }
        for (k, &x) in e.iter().enumerate() {
            ctx.plausible(
                &format!("powertrain.gear_efficiencies[{k}]"),
                x,
                "the efficiency",
                plausible((0.5, 1.0), (0.9, 1.0), "-"),
            );
        }
    }
    if let Some(k) = p.traction_control_share {
        ctx.plausible(
            &at("traction_control_share"),
            k,
            "the traction-control share",
            plausible((0.1, 1.0), (0.8, 1.0), "-"),
        );
        if p.traction_control == Some(false) {
            ctx.fail(
                &at("traction_control_share"),
                ": has no effect with traction_control = false".into(),
            );
        }
    }
    if let Some(g) = p.start_gear {
        if g == 0 || g > ratios.len() {
            ctx.fail(
                &at("start_gear"),
                format!(" = {g}: gears are 1 … {}", ratios.len()),
            );
        }
    }
}

/// A powertrain needs driven axles with spinning hubs.
fn driven(spec: &VehicleSpec, ctx: &mut Checker) {
    if !spec.units.iter().any(|u| u.axles.iter().any(|a| a.driven)) {
        ctx.fail(
            "powertrain",
            ": the vehicle has no driven axle for it to drive".into(),
        );
    }
    if spec.longitudinal_forces == LongitudinalForces::Applied {
        ctx.fail(
            "powertrain",
            ": needs longitudinal_forces = \"wheel_spin\" (it drives spinning hubs)".into(),
        );
    }
}
