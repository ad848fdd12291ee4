//! The vehicle file's structural rules: units, couplings, axles, the `loads` and
//! `speed_control` tables and given static loads.

use super::axle::validate_axle;
use super::checker::*;
use super::powertrain::validate_powertrain;
use crate::number::short;
use crate::vehicle::spec::{
    CouplingKind, CouplingSpec, LoadModelKind, LoadsSpec, LongitudinalForces, SpeedControlSpec,
    SpeedLawKind, TyreModelKind, VehicleSpec,
};

pub(super) fn validate(spec: &VehicleSpec, ctx: &mut Checker) {
    if spec.name.trim().is_empty() {
        ctx.fail("name", " = \"\": the vehicle needs a name".into());
    }
    if let Some(l) = &spec.loads {
        validate_loads(l, ctx);
    }
    if let Some(sc) = &spec.speed_control {
        validate_speed_control(sc, ctx);
    }
    validate_given_loads(spec, ctx);
    if let Some(p) = &spec.powertrain {
        validate_powertrain(spec, p, ctx);
    }
    if spec.longitudinal_forces == LongitudinalForces::Applied {
        for (i, u) in spec.units.iter().enumerate() {
            for (k, a) in u.axles.iter().enumerate() {
                let model = a.tyre.spec().model;
                if model != TyreModelKind::Linear {
                    ctx.fail(
                        &format!("units[{i}].axles[{k}].tyre.model"),
                        format!(
                            " = \"{}\": longitudinal_forces = \"applied\" needs linear tyres (their slip is set to deliver the applied force)",
                            match model {
                                TyreModelKind::Brush => "brush",
                                _ => "magic_formula",
                            }
                        ),
                    );
                }
            }
        }
    }
    if spec.wheels == crate::vehicle::spec::WheelModel::QuasiStatic
        && spec.longitudinal_forces == LongitudinalForces::Applied
    {
        ctx.fail(
            "wheels",
            " = \"quasi-static\": longitudinal_forces = \"applied\" already has no wheel spin (it applies the hubs' torques as forces); give one of them".into(),
        );
    }
    if spec.units.is_empty() {
        ctx.fail("units", ": a combination needs at least one unit".into());
    }
    let n = spec.units.len();
    for (i, u) in spec.units.iter().enumerate() {
        let p = format!("units[{i}]");
        if u.name.trim().is_empty() {
            ctx.fail(
                &format!("{p}.name"),
                " = \"\": every unit needs a name".into(),
            );
        }
        if spec.units[..i].iter().any(|o| o.name == u.name) {
            ctx.fail(
                &format!("{p}.name"),
                format!(" = \"{}\": unit names must be unique", u.name),
            );
        }
        ctx.positive(&format!("{p}.mass_kg"), u.mass_kg, "the mass");
        ctx.positive(
            &format!("{p}.yaw_inertia_kg_m2"),
            u.yaw_inertia_kg_m2,
            "the yaw inertia",
        );
        ctx.positive(
            &format!("{p}.body.length_m"),
            u.body.length_m,
            "the body length",
        );
        ctx.positive(
            &format!("{p}.body.width_m"),
            u.body.width_m,
            "the body width",
        );
        ctx.non_negative(
            &format!("{p}.cog_height_m"),
            u.cog_height_m,
            "the CoG height",
        );
        let len = u.body.length_m;
        ctx.on_body(&format!("{p}.cog_x_m"), u.cog_x_m, len, "centre of gravity");
        if let Some(a) = &u.aero {
            ctx.positive(
                &format!("{p}.aero.drag_area_m2"),
                a.drag_area_m2,
                "the drag area",
            );
            ctx.plausible(
                &format!("{p}.aero.drag_area_m2"),
                a.drag_area_m2,
                "the drag area",
                plausible((0.0, 50.0), (0.5, 12.0), "m²"),
            );
            ctx.on_body(
                &format!("{p}.aero.x_m"),
                a.x_m,
                len,
                "point of action of the drag",
            );
            ctx.positive(
                &format!("{p}.aero.air_density_kg_m3"),
                a.air_density_kg_m3,
                "the air density",
            );
            // Air on a road: about 0.9 (3 000 m up) to 1.5 (−40 °C at sea level).
            ctx.plausible(
                &format!("{p}.aero.air_density_kg_m3"),
                a.air_density_kg_m3,
                "the air density",
                plausible((0.0, 3.0), (0.9, 1.5), "kg/m³"),
            );
        }

        validate_couplings(spec, i, ctx);
        for (name, c) in [
            ("front_coupling", &u.front_coupling),
            ("rear_coupling", &u.rear_coupling),
        ] {
            if let Some(c) = c {
                ctx.on_body(&format!("{p}.{name}.x_m"), c.x_m, len, "coupling");
                ctx.non_negative(
                    &format!("{p}.{name}.height_m"),
                    c.height_m,
                    "the coupling height",
                );
                coupling_roll(&format!("{p}.{name}"), c, ctx);
            }
        }
        unit_roll(spec, i, ctx);

        if u.axles.is_empty() {
            ctx.fail(
                &format!("{p}.axles"),
                ": a unit needs at least one axle".into(),
            );
        }
        for (k, a) in u.axles.iter().enumerate() {
            validate_axle(&format!("{p}.axles[{k}]"), a, i, n, len, ctx);
        }
    }
}

/// The `loads` table: each key only with the model it belongs to, values in range.
pub(super) fn validate_loads(l: &LoadsSpec, ctx: &mut Checker) {
    let model = match l.model {
        LoadModelKind::Static => "static",
        LoadModelKind::Lagged => "lagged",
        LoadModelKind::Iterated => "iterated",
    };
    for (key, present, owner) in [
        (
            "time_constant_s",
            l.time_constant_s.is_some(),
            LoadModelKind::Lagged,
        ),
        (
            "corrections",
            l.corrections.is_some(),
            LoadModelKind::Lagged,
        ),
        ("correction", l.correction.is_some(), LoadModelKind::Lagged),
        (
            "tolerance_n",
            l.tolerance_n.is_some(),
            LoadModelKind::Iterated,
        ),
    ] {
        if present && l.model != owner {
            ctx.fail(
                &format!("loads.{key}"),
                format!(": does not apply to model = \"{model}\""),
            );
        }
    }
    if let Some(tau) = l.time_constant_s {
        ctx.positive("loads.time_constant_s", tau, "the load lag's time constant");
        ctx.plausible(
            "loads.time_constant_s",
            tau,
            "the load lag's time constant",
            plausible((1e-4, 10.0), (0.005, 0.2), "s"),
        );
    }
    if let Some(k) = l.corrections {
        if k > 10 {
            ctx.fail(
                "loads.corrections",
                format!(" = {k}: at most 10 correction passes"),
            );
        }
    }
    if let Some(tol) = l.tolerance_n {
        ctx.positive("loads.tolerance_n", tol, "the load tolerance");
    }
}

/// The `speed_control` table: gains positive (k_i with `pi` only), one force limit.
pub(super) fn validate_speed_control(s: &SpeedControlSpec, ctx: &mut Checker) {
    if let Some(kp) = s.kp_1_s {
        ctx.positive("speed_control.kp_1_s", kp, "the proportional gain");
    }
    match (s.law, s.ki_1_s2) {
        (SpeedLawKind::P, Some(_)) => ctx.fail(
            "speed_control.ki_1_s2",
            ": does not apply to law = \"p\" (a P controller has no integral)".into(),
        ),
        (SpeedLawKind::Pi, Some(ki)) => {
            ctx.non_negative("speed_control.ki_1_s2", ki, "the integral gain")
        }
        _ => {}
    }
    if let (Some(_), Some(_)) = (s.max_acceleration_m_s2, s.max_force_n) {
        ctx.fail(
            "speed_control.max_force_n",
            ": give one force limit, max_acceleration_m_s2 or max_force_n".into(),
        );
    }
    if let Some(a) = s.max_acceleration_m_s2 {
        ctx.positive("speed_control.max_acceleration_m_s2", a, "the force limit");
    }
    if let Some(f) = s.max_force_n {
        ctx.positive("speed_control.max_force_n", f, "the force limit");
    }
}

/// Static axle loads given directly: on every axle or on none, each positive.
pub(super) fn validate_given_loads(spec: &VehicleSpec, ctx: &mut Checker) {
    let axles = || {
        spec.units.iter().enumerate().flat_map(|(i, u)| {
            u.axles.iter().enumerate().map(move |(k, a)| {
                (
                    format!("units[{i}].axles[{k}].static_load_n"),
                    a.static_load_n,
                )
            })
        })
    };
    if axles().all(|(_, n)| n.is_none()) {
        return;
    }
    for (path, n) in axles() {
        match n {
            Some(n) => {
                ctx.positive(&path, n, "the static axle load");
                ctx.plausible(&path, n, "the static axle load", STATIC_AXLE_LOAD);
            }
            None => ctx.fail(
                &path,
                ": missing: give every axle's static load, or none (then statics decide)".into(),
            ),
        }
    }
}

pub(super) fn validate_couplings(spec: &VehicleSpec, i: usize, ctx: &mut Checker) {
    let u = &spec.units[i];
    let p = format!("units[{i}]");
    match (&u.front_coupling, i) {
        (Some(_), 0) => ctx.fail(
            &format!("{p}.front_coupling"),
            ": the towing unit (the first) has nothing ahead to couple to".into(),
        ),
        (None, i) if i > 0 => ctx.fail(
            &format!("{p}.front_coupling"),
            format!(
                ": a towed unit needs a front coupling to `{}`",
                spec.units[i - 1].name
            ),
        ),
        (Some(f), _) if f.kind.is_rear_half() => ctx.fail(
            &format!("{p}.front_coupling.kind"),
            format!(
                " = \"{}\": a front coupling is a kingpin, drawbar_eye or rigid_drawbar",
                f.kind.name()
            ),
        ),
        _ => {}
    }
    if let Some(r) = &u.rear_coupling {
        if !r.kind.is_rear_half() {
            ctx.fail(
                &format!("{p}.rear_coupling.kind"),
                format!(
                    " = \"{}\": a rear coupling is a fifth_wheel or hitch",
                    r.kind.name()
                ),
            );
        }
    }
    if let Some(next) = spec.units.get(i + 1) {
        match (&u.rear_coupling, &next.front_coupling) {
            (None, _) => ctx.fail(
                &format!("{p}.rear_coupling"),
                format!(
                    ": `{}` tows `{}` and needs a rear coupling",
                    u.name, next.name
                ),
            ),
            (Some(r), Some(f))
                if r.kind.is_rear_half()
                    && !f.kind.is_rear_half()
                    && !r.kind.mates_with(f.kind) =>
            {
                ctx.fail(
                        &format!("units[{}].front_coupling.kind", i + 1),
                        format!(
                            " = \"{}\": does not mate with the {} at the rear of `{}` (a fifth_wheel takes a kingpin; a hitch takes a drawbar_eye or rigid_drawbar)",
                            f.kind.name(),
                            r.kind.name(),
                            u.name
                        ),
                    );
            }
            _ => {}
        }
    }
}

/// A fifth wheel's roll stiffness and free play (dynamic roll): positive and not negative,
/// on a fifth wheel only, the play only with a stiffness.
fn coupling_roll(p: &str, c: &CouplingSpec, ctx: &mut Checker) {
    if let Some(k) = c.roll_stiffness_n_m_per_rad {
        if c.kind != CouplingKind::FifthWheel {
            ctx.fail(
                &format!("{p}.roll_stiffness_n_m_per_rad"),
                format!(
                    " = {}: only a fifth wheel couples roll (a drawbar, a hitch or a kingpin half has no roll stiffness; give it on the fifth_wheel half)",
                    short(k)
                ),
            );
        } else {
            ctx.positive(
                &format!("{p}.roll_stiffness_n_m_per_rad"),
                k,
                "the fifth wheel's roll stiffness",
            );
            ctx.plausible(
                &format!("{p}.roll_stiffness_n_m_per_rad"),
                k,
                "the fifth wheel's roll stiffness",
                FIFTH_WHEEL_ROLL,
            );
        }
    }
    if let Some(l) = c.roll_lash_deg {
        if c.roll_stiffness_n_m_per_rad.is_none() {
            ctx.fail(
                &format!("{p}.roll_lash_deg"),
                format!(
                    " = {}: free play needs a roll stiffness (roll_stiffness_n_m_per_rad); without one the fifth wheel is rigid in roll",
                    short(l)
                ),
            );
        } else {
            ctx.non_negative(&format!("{p}.roll_lash_deg"), l, "the free play");
            ctx.plausible(&format!("{p}.roll_lash_deg"), l, "the free play", ROLL_LASH);
        }
    }
}

/// A unit's dynamic-roll data: its roll inertia, and with `roll = "dynamic"` a sprung mass
/// left over its axles' unsprung masses.
fn unit_roll(spec: &VehicleSpec, i: usize, ctx: &mut Checker) {
    let u = &spec.units[i];
    let p = format!("units[{i}]");
    if let Some(r) = u.roll_inertia_kg_m2 {
        ctx.positive(&format!("{p}.roll_inertia_kg_m2"), r, "the roll inertia");
        ctx.plausible(
            &format!("{p}.roll_inertia_kg_m2"),
            r,
            "the roll inertia",
            ROLL_INERTIA,
        );
    }
    if spec.roll == crate::vehicle::spec::RollModel::Dynamic {
        let unsprung: f64 = u.axles.iter().map(|a| a.unsprung_mass()).sum();
        if unsprung >= u.mass_kg {
            ctx.fail(
                &format!("{p}.mass_kg"),
                format!(
                    " = {}: dynamic roll needs a sprung mass, but the axles' unsprung masses add up to {} kg (unsprung_mass_kg; 800 kg per axle, 1 100 kg with twins, where not given)",
                    short(u.mass_kg),
                    short(unsprung)
                ),
            );
        }
    }
}
