//! Physical plausibility (docs/vehicle-format.md, "Plausibility"): impossible values are
//! errors, unusual ones warnings.

use super::checker::*;
use crate::chain::MAX_UNITS;
use crate::number::short;
use crate::vehicle::spec::{AxleSpec, TyreSpec, VehicleSpec};

/// Physical ranges of every field, and the ratios between fields and units: impossible values
/// are errors, unusual ones warnings.
pub(super) fn validate_plausibility(spec: &VehicleSpec, ctx: &mut Checker) {
    let n = spec.units.len();
    if n > MAX_UNITS {
        ctx.fail(
            "units",
            format!(": {n} units: a combination has at most {MAX_UNITS} (the towing unit and {} towed units)", MAX_UNITS - 1),
        );
    }
    let total: f64 = spec.units.iter().map(|u| u.mass_kg).sum();
    for (i, u) in spec.units.iter().enumerate() {
        let p = format!("units[{i}]");
        ctx.plausible(&format!("{p}.mass_kg"), u.mass_kg, "the mass", MASS);
        let q = format!("{p}.mass_kg");
        if total.is_finite() && u.mass_kg.is_finite() && !ctx.errors.iter().any(|e| e.path == q) {
            let share = u.mass_kg / total;
            if share < MASS_SHARE {
                ctx.implausible(&q, format!(" = {}: the unit carries {} of the combination's {} kg; below {} the chain's equations lose their precision", short(u.mass_kg), short(share), short(total), short(MASS_SHARE)));
            } else if share < MASS_SHARE_USUAL {
                ctx.warn(
                    &q,
                    format!(
                        " = {}: the unit carries only {} of the combination's {} kg",
                        short(u.mass_kg),
                        short(share),
                        short(total)
                    ),
                );
            }
        }
        ctx.plausible(
            &format!("{p}.body.length_m"),
            u.body.length_m,
            "the body length",
            BODY_LENGTH,
        );
        ctx.plausible(
            &format!("{p}.body.width_m"),
            u.body.width_m,
            "the body width",
            BODY_WIDTH,
        );
        ctx.plausible(
            &format!("{p}.cog_height_m"),
            u.cog_height_m,
            "the CoG height",
            COG_HEIGHT,
        );
        let (m, inertia, len) = (u.mass_kg, u.yaw_inertia_kg_m2, u.body.length_m);
        if m > 0.0 && inertia > 0.0 && len > 0.0 && (m * inertia * len).is_finite() {
            let k = (inertia / m).sqrt();
            let (r, (lo, hi), (ulo, uhi)) = (k / len, GYRATION.possible, GYRATION.usual);
            let said = format!(
                " = {}: the radius of gyration √(I/m) = {} m is {} × the body length ({} m)",
                short(inertia),
                short(k),
                short(r),
                short(len)
            );
            let q = format!("{p}.yaw_inertia_kg_m2");
            if !(lo..=hi).contains(&r) {
                ctx.implausible(
                    &q,
                    format!("{said}; it must lie within {} … {}", short(lo), short(hi)),
                );
            } else if !(ulo..=uhi).contains(&r) {
                ctx.warn(
                    &q,
                    format!(
                        "{said}, which is unusual (usually {} … {})",
                        short(ulo),
                        short(uhi)
                    ),
                );
            }
        }
        for (name, c) in [
            ("front_coupling", &u.front_coupling),
            ("rear_coupling", &u.rear_coupling),
        ] {
            if let Some(c) = c {
                ctx.plausible(
                    &format!("{p}.{name}.height_m"),
                    c.height_m,
                    "the coupling height",
                    COUPLING_HEIGHT,
                );
            }
        }
        for (k, a) in u.axles.iter().enumerate() {
            axle(&format!("{p}.axles[{k}]"), a, ctx);
        }
    }
}

/// An axle's geometry, suspension, brakes and steering within their ranges, then its tyre's.
fn axle(p: &str, a: &AxleSpec, ctx: &mut Checker) {
    ctx.plausible(
        &format!("{p}.half_track_m"),
        a.half_track_m,
        "the half track",
        HALF_TRACK,
    );
    ctx.plausible(
        &format!("{p}.scrub_radius_m"),
        a.scrub_radius_m,
        "the scrub radius",
        SCRUB_RADIUS,
    );
    if let Some(d) = a.dual_spacing_m {
        ctx.plausible(
            &format!("{p}.dual_spacing_m"),
            d,
            "the twin spacing",
            DUAL_SPACING,
        );
    }
    ctx.plausible(
        &format!("{p}.roll_stiffness_n_m_per_rad"),
        a.roll_stiffness_n_m_per_rad,
        "the roll stiffness",
        ROLL_STIFFNESS,
    );
    ctx.plausible(
        &format!("{p}.roll_centre_height_m"),
        a.roll_centre_height_m,
        "the roll-centre height",
        ROLL_CENTRE,
    );
    let optional = [
        (
            "max_brake_torque_n_m",
            a.max_brake_torque_n_m,
            "the brake torque",
            BRAKE_TORQUE,
        ),
        (
            "steer_wheelbase_m",
            a.steer_wheelbase_m,
            "the steering wheelbase",
            STEER_WHEELBASE,
        ),
        (
            "command_ratio",
            a.command_ratio,
            "the command-steer ratio",
            COMMAND_RATIO,
        ),
        (
            "castor_trail_m",
            a.castor_trail_m,
            "the castor trail",
            CASTOR_TRAIL,
        ),
        (
            "centring_stiffness_n_m_per_rad",
            a.centring_stiffness_n_m_per_rad,
            "the centring stiffness",
            CENTRING,
        ),
        (
            "steer_damping_n_m_s_per_rad",
            a.steer_damping_n_m_s_per_rad,
            "the steering damper",
            STEER_DAMPING,
        ),
        (
            "steer_lock_speed_kmh",
            a.steer_lock_speed_kmh,
            "the lock speed",
            LOCK_SPEED,
        ),
        ("load_share", a.load_share, "the load share", LOAD_SHARE),
        (
            "roll_damping_n_m_s_per_rad",
            a.roll_damping_n_m_s_per_rad,
            "the roll damping",
            ROLL_DAMPING,
        ),
        (
            "unsprung_mass_kg",
            a.unsprung_mass_kg,
            "the unsprung mass",
            UNSPRUNG_MASS,
        ),
        (
            "unsprung_cog_height_m",
            a.unsprung_cog_height_m,
            "the unsprung centre's height",
            UNSPRUNG_HEIGHT,
        ),
        (
            "unsprung_roll_inertia_kg_m2",
            a.unsprung_roll_inertia_kg_m2,
            "the unsprung roll inertia",
            UNSPRUNG_INERTIA,
        ),
    ];
    ctx.plausible_optional(p, &optional);
    tyre(&format!("{p}.tyre"), &a.tyre.spec(), ctx);
}

/// A tyre's friction, stiffnesses, load, size, inertia, rolling resistance and relaxation
/// lengths within their ranges.
fn tyre(p: &str, t: &TyreSpec, ctx: &mut Checker) {
    ctx.plausible(
        &format!("{p}.friction_coefficient"),
        t.friction_coefficient,
        "the friction coefficient",
        FRICTION,
    );
    let optional = [
        (
            "cornering_stiffness_n_per_rad",
            t.cornering_stiffness_n_per_rad,
            "the cornering stiffness",
            CORNERING,
        ),
        (
            "longitudinal_stiffness_n",
            t.longitudinal_stiffness_n,
            "the slip stiffness",
            SLIP_STIFFNESS,
        ),
        (
            "nominal_load_n",
            t.nominal_load_n,
            "the nominal load",
            NOMINAL_LOAD,
        ),
        (
            "vertical_stiffness_n_per_m",
            t.vertical_stiffness_n_per_m,
            "the vertical stiffness",
            VERTICAL_STIFFNESS,
        ),
        (
            "rolling_radius_m",
            t.rolling_radius_m,
            "the rolling radius",
            ROLLING_RADIUS,
        ),
        ("width_m", t.width_m, "the tyre width", TYRE_WIDTH),
    ];
    ctx.plausible_optional(p, &optional);
    ctx.plausible(
        &format!("{p}.spin_inertia_kg_m2"),
        t.spin_inertia_kg_m2,
        "the spin inertia",
        SPIN_INERTIA,
    );
    ctx.plausible(
        &format!("{p}.rolling_resistance"),
        t.rolling_resistance,
        "the rolling resistance",
        ROLLING_RESISTANCE,
    );
    for (key, v) in [
        ("relaxation_length_lateral_m", t.relaxation_length_lateral_m),
        (
            "relaxation_length_longitudinal_m",
            t.relaxation_length_longitudinal_m,
        ),
    ] {
        if v != 0.0 {
            ctx.plausible(
                &format!("{p}.{key}"),
                v,
                "the relaxation length (0: none)",
                RELAXATION,
            );
        }
    }
}
