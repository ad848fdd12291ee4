//! An axle's rules and its tyre's.

use super::checker::*;
use crate::number::short;
use crate::vehicle::spec::{AxleSpec, SteeringKind, TyreLayout, TyreModelKind, TyreSpec};

/// An axle: its place and track, its tyres' layout, its steering, its group, suspension and
/// brakes, then its tyre.
pub(super) fn validate_axle(
    p: &str,
    a: &AxleSpec,
    unit: usize,
    n_units: usize,
    len: f64,
    ctx: &mut Checker,
) {
    geometry(p, a, len, ctx);
    steering(p, a, unit, n_units, ctx);
    suspension_and_brakes(p, a, ctx);
    validate_tyre(&format!("{p}.tyre"), &a.tyre.spec(), ctx);
}

/// The axle on the body, its half track and scrub radius, and its tyres' layout.
fn geometry(p: &str, a: &AxleSpec, len: f64, ctx: &mut Checker) {
    ctx.on_body(&format!("{p}.x_m"), a.x_m, len, "axle");
    ctx.positive(
        &format!("{p}.half_track_m"),
        a.half_track_m,
        "the half track",
    );
    ctx.non_negative(
        &format!("{p}.scrub_radius_m"),
        a.scrub_radius_m,
        "the scrub radius",
    );
    match (a.tyres, a.dual_spacing_m) {
        (TyreLayout::Dual, None) => ctx.fail(
            &format!("{p}.tyres"),
            " = \"dual\": dual tyres need dual_spacing_m".into(),
        ),
        (TyreLayout::Dual, Some(s)) => {
            let q = format!("{p}.dual_spacing_m");
            ctx.positive(&q, s, "the twin spacing");
            if s.is_finite()
                && a.half_track_m.is_finite()
                && s / 2.0 >= a.half_track_m + a.scrub_radius_m
            {
                ctx.fail(
                    &q,
                    format!(
                        " = {}: the inner twin tyres would cross the centre line",
                        short(s)
                    ),
                );
            }
        }
        (TyreLayout::Single, Some(s)) => ctx.fail(
            &format!("{p}.dual_spacing_m"),
            format!(
                " = {}: only dual tyres have a twin spacing (set tyres = \"dual\")",
                short(s)
            ),
        ),
        (TyreLayout::Single | TyreLayout::Lumped, None) => {}
        (TyreLayout::Lumped, Some(s)) => ctx.fail(
            &format!("{p}.dual_spacing_m"),
            format!(
                " = {}: a lumped axle has one tyre at its centreline, no twin spacing",
                short(s)
            ),
        ),
    }
    if a.tyres == TyreLayout::Lumped && a.scrub_radius_m != 0.0 {
        ctx.fail(
            &format!("{p}.scrub_radius_m"),
            format!(
                " = {}: a lumped axle's tyre stands on the centreline; it has no scrub radius",
                short(a.scrub_radius_m)
            ),
        );
    }
}

/// The steering law: who may steer the axle, and the keys each law takes.
fn steering(p: &str, a: &AxleSpec, unit: usize, n_units: usize, ctx: &mut Checker) {
    match a.steering {
        SteeringKind::Driver if unit > 0 => ctx.fail(
            &format!("{p}.steering"),
            " = \"driver\": the driver steers only the towing unit; a steered axle on a towed unit needs a steering law (steering = \"command\" with command_hinge and command_ratio)".into(),
        ),
        SteeringKind::Command => match (a.command_hinge, a.command_ratio) {
            (Some(h), Some(r)) => {
                if h == 0 || h >= n_units {
                    ctx.fail(
                        &format!("{p}.command_hinge"),
                        format!(" = {h}: hinges are numbered 1 … {} (1 = the first coupling)", n_units - 1),
                    );
                }
                ctx.finite(&format!("{p}.command_ratio"), r);
            }
            _ => ctx.fail(
                &format!("{p}.steering"),
                " = \"command\": a command-steered axle needs its steering law, command_hinge and command_ratio".into(),
            ),
        },
        _ => {}
    }
    if a.steering == SteeringKind::SelfSteering {
        for (key, v) in [
            ("castor_trail_m", a.castor_trail_m),
            ("steer_damping_n_m_s_per_rad", a.steer_damping_n_m_s_per_rad),
            ("steer_lock_deg", a.steer_lock_deg),
            ("steer_lock_speed_kmh", a.steer_lock_speed_kmh),
        ] {
            if let Some(v) = v {
                ctx.positive(&format!("{p}.{key}"), v, "this self-steering parameter");
            }
        }
        if let Some(k) = a.centring_stiffness_n_m_per_rad {
            ctx.non_negative(
                &format!("{p}.centring_stiffness_n_m_per_rad"),
                k,
                "the centring stiffness",
            );
        }
        if let Some(l) = a.steer_lock_deg {
            if l >= 90.0 {
                ctx.fail(
                    &format!("{p}.steer_lock_deg"),
                    format!(" = {}: the steering lock must be below 90°", short(l)),
                );
            }
        }
    } else if a.castor_trail_m.is_some()
        || a.centring_stiffness_n_m_per_rad.is_some()
        || a.steer_damping_n_m_s_per_rad.is_some()
        || a.steer_lock_deg.is_some()
        || a.steer_lock_speed_kmh.is_some()
    {
        ctx.fail(
            &format!("{p}.castor_trail_m"),
            ": castor_trail_m, centring_stiffness_n_m_per_rad, steer_damping_n_m_s_per_rad, steer_lock_deg and steer_lock_speed_kmh apply only to steering = \"self\"".into(),
        );
    }
    if a.steering != SteeringKind::Command
        && (a.command_hinge.is_some() || a.command_ratio.is_some())
    {
        ctx.fail(
            &format!("{p}.command_hinge"),
            ": command_hinge and command_ratio apply only to steering = \"command\"".into(),
        );
    }
    if a.steering != SteeringKind::Driver
        && (a.ackermann.is_some() || a.steer_wheelbase_m.is_some())
    {
        ctx.fail(
            &format!("{p}.ackermann"),
            ": ackermann and steer_wheelbase_m apply only to steering = \"driver\"".into(),
        );
    }
    if let Some(l) = a.steer_wheelbase_m {
        ctx.positive(
            &format!("{p}.steer_wheelbase_m"),
            l,
            "the steering wheelbase",
        );
    }
}

/// The load-sharing group, roll stiffness and roll centre, and the brakes.
fn suspension_and_brakes(p: &str, a: &AxleSpec, ctx: &mut Checker) {
    match (&a.group, a.load_share) {
        (None, Some(s)) => ctx.fail(
            &format!("{p}.load_share"),
            format!(
                " = {}: load_share applies only to axles in a group",
                short(s)
            ),
        ),
        (_, Some(s)) => ctx.positive(&format!("{p}.load_share"), s, "the load share"),
        _ => {}
    }
    ctx.positive(
        &format!("{p}.roll_stiffness_n_m_per_rad"),
        a.roll_stiffness_n_m_per_rad,
        "the roll stiffness",
    );
    ctx.non_negative(
        &format!("{p}.roll_centre_height_m"),
        a.roll_centre_height_m,
        "the roll-centre height",
    );
    if let Some(t) = a.max_brake_torque_n_m {
        ctx.non_negative(&format!("{p}.max_brake_torque_n_m"), t, "the brake torque");
    }
    if let Some(c) = a.roll_damping_n_m_s_per_rad {
        ctx.non_negative(
            &format!("{p}.roll_damping_n_m_s_per_rad"),
            c,
            "the roll damping",
        );
    }
    if let Some(m) = a.unsprung_mass_kg {
        ctx.positive(&format!("{p}.unsprung_mass_kg"), m, "the unsprung mass");
    }
    if let Some(h) = a.unsprung_cog_height_m {
        ctx.positive(
            &format!("{p}.unsprung_cog_height_m"),
            h,
            "the unsprung centre's height",
        );
    }
    if let Some(i) = a.unsprung_roll_inertia_kg_m2 {
        ctx.positive(
            &format!("{p}.unsprung_roll_inertia_kg_m2"),
            i,
            "the unsprung roll inertia",
        );
    }
    if a.abs == Some(true) && !a.braked {
        ctx.fail(
            &format!("{p}.abs"),
            "anti-lock braking needs brakes: the axle has braked = false".into(),
        );
    }
}

pub(super) fn validate_tyre(p: &str, t: &TyreSpec, ctx: &mut Checker) {
    let (allowed, model): (&[&str], &str) = match t.model {
        TyreModelKind::Linear => (&["cornering", "longitudinal", "unlimited"], "linear"),
        TyreModelKind::Brush => (&["cornering", "longitudinal", "brush"], "brush"),
        TyreModelKind::MagicFormula => (&["file"], "magic_formula"),
    };
    let given = [
        (
            "cornering",
            "cornering_stiffness_n_per_rad",
            t.cornering_stiffness_n_per_rad.is_some(),
        ),
        (
            "longitudinal",
            "longitudinal_stiffness_n",
            t.longitudinal_stiffness_n.is_some(),
        ),
        ("brush", "nominal_load_n", t.nominal_load_n.is_some()),
        ("brush", "load_exponent", t.load_exponent.is_some()),
        ("file", "file", t.file.is_some()),
        (
            "unlimited",
            "friction",
            t.friction != crate::vehicle::spec::FrictionLimit::Limited,
        ),
    ];
    for (kind, key, present) in given {
        if present && !allowed.contains(&kind) {
            ctx.fail(
                &format!("{p}.{key}"),
                format!(": does not apply to model = \"{model}\""),
            );
        }
    }
    match t.model {
        TyreModelKind::Linear | TyreModelKind::Brush => {
            match t.cornering_stiffness_n_per_rad {
                Some(c) => ctx.positive(
                    &format!("{p}.cornering_stiffness_n_per_rad"),
                    c,
                    "the cornering stiffness",
                ),
                None => ctx.fail(
                    &format!("{p}.cornering_stiffness_n_per_rad"),
                    format!(": missing; model = \"{model}\" needs the cornering stiffness"),
                ),
            }
            if let Some(k) = t.longitudinal_stiffness_n {
                ctx.positive(
                    &format!("{p}.longitudinal_stiffness_n"),
                    k,
                    "the slip stiffness",
                );
            }
            if let Some(f) = t.nominal_load_n {
                ctx.positive(&format!("{p}.nominal_load_n"), f, "the nominal load");
            }
            if let Some(e) = t.load_exponent {
                if ctx.finite(&format!("{p}.load_exponent"), e) && !(0.0..=2.0).contains(&e) {
                    ctx.fail(
                        &format!("{p}.load_exponent"),
                        format!(" = {}: must lie in 0 … 2", short(e)),
                    );
                }
            }
        }
        TyreModelKind::MagicFormula => {
            if t.file.is_none() {
                ctx.fail(
                    &format!("{p}.file"),
                    ": missing; model = \"magic_formula\" needs its .tir file".into(),
                );
            }
        }
    }
    if t.friction_scale.is_some() {
        ctx.fail(
            &format!("{p}.friction_scale"),
            ": was removed, since scaling LMUX and LMUY does not say what friction the tyre realises (a scale of 0.714 on this shape of curve gave a 0.6 road, not 0.8): state the peak friction the tyre realises on the dry road as friction_coefficient (default 0.8), and the road of a run as its friction (--mu, default 0.8)".into(),
        );
    }
    ctx.positive(
        &format!("{p}.friction_coefficient"),
        t.friction_coefficient,
        "the friction coefficient",
    );
    if let Some(r) = t.rolling_radius_m {
        ctx.positive(&format!("{p}.rolling_radius_m"), r, "the rolling radius");
    }
    if let Some(w) = t.width_m {
        ctx.positive(&format!("{p}.width_m"), w, "the tyre width");
    }
    ctx.positive(
        &format!("{p}.spin_inertia_kg_m2"),
        t.spin_inertia_kg_m2,
        "the spin inertia",
    );
    if let Some(k) = t.vertical_stiffness_n_per_m {
        ctx.positive(
            &format!("{p}.vertical_stiffness_n_per_m"),
            k,
            "the vertical stiffness",
        );
    }
    ctx.non_negative(
        &format!("{p}.rolling_resistance"),
        t.rolling_resistance,
        "the rolling resistance",
    );
    ctx.non_negative(
        &format!("{p}.relaxation_length_lateral_m"),
        t.relaxation_length_lateral_m,
        "the relaxation length",
    );
    ctx.non_negative(
        &format!("{p}.relaxation_length_longitudinal_m"),
        t.relaxation_length_longitudinal_m,
        "the relaxation length",
    );
}
