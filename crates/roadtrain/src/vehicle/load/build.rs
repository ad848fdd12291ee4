//! The simulation form of a validated file: stations relative to each unit's centre of
//! gravity, tyres built from their models and files, wheels as mirror pairs, static loads.

use std::collections::BTreeMap;

use super::checker::*;
use super::TyreSource;
use crate::driver::SpeedLaw;
use crate::loads::{static_loads, LoadSolve, LoadTransfer, UnitStatics, GRAVITY};
use crate::number::short;
use crate::powertrain::Powertrain;
use crate::tyre::{curve, BrushTyre, LinearFriction, LinearTyre, MagicFormula, Tyre};
use crate::vehicle::combination::{
    Aero, Axle, AxleRoll, Body, Combination, Coupling, SelfSteering, Side, Steering, Unit, Wheel,
    WheelData,
};
use crate::vehicle::spec::{
    AxleSpec, CouplingSpec, LoadModelKind, LoadsSpec, SpeedLawKind, SteeringKind, TyreLayout,
    TyreModelKind, TyreSpec, VehicleSpec,
};

/// Vertical stiffness of a tyre whose data do not give it \[N/m\] (a 315/80R22.5 at its
/// rated pressure is 0.8–1.0e6).
const DEFAULT_VERTICAL_STIFFNESS: f64 = 8.0e5;

/// The run setting a validated `loads` table stands for.
pub(super) fn load_model_of(l: LoadsSpec) -> LoadSolve {
    match l.model {
        LoadModelKind::Static => LoadSolve::Static,
        LoadModelKind::Lagged => LoadSolve::Lagged {
            time_constant: l.time_constant_s.unwrap_or(0.02),
            corrections: l.corrections.unwrap_or(1),
            correction: l.correction.unwrap_or_default(),
        },
        LoadModelKind::Iterated => LoadSolve::Iterated {
            tolerance: l.tolerance_n.unwrap_or(1e-3),
        },
    }
}

/// The tyre model and wheel data of an axle whose tyres carry `static_load` \[N\] each.
/// `parsed` caches Magic Formula files by name (`None`: the file was refused, and said so
/// once).
pub(super) fn build_tyre(
    p: &str,
    t: &TyreSpec,
    static_load: f64,
    tyres: TyreSource,
    parsed: &mut BTreeMap<String, Option<MagicFormula>>,
    ctx: &mut Checker,
) -> Option<(Tyre, WheelData)> {
    let mut radius = 0.5;
    let mut width = 0.3;
    let mut vertical = DEFAULT_VERTICAL_STIFFNESS;
    let tyre = match t.model {
        TyreModelKind::Linear => {
            let c = t.cornering_stiffness_n_per_rad.unwrap_or(0.0);
            Tyre::Linear(LinearTyre {
                cornering_stiffness: c,
                longitudinal_stiffness: t.longitudinal_stiffness_n.unwrap_or(0.95 * c),
                friction_coefficient: t.friction_coefficient,
                friction: match t.friction {
                    crate::vehicle::spec::FrictionLimit::Limited => LinearFriction::Circle,
                    crate::vehicle::spec::FrictionLimit::None => LinearFriction::Unlimited,
                    crate::vehicle::spec::FrictionLimit::LongitudinalFirst => {
                        LinearFriction::LongitudinalFirst
                    }
                },
            })
        }
        TyreModelKind::Brush => {
            let c = t.cornering_stiffness_n_per_rad.unwrap_or(0.0);
            Tyre::Brush(BrushTyre {
                cornering_stiffness: c,
                longitudinal_stiffness: t.longitudinal_stiffness_n.unwrap_or(0.95 * c),
                nominal_load: t.nominal_load_n.unwrap_or(static_load),
                load_exponent: t.load_exponent.unwrap_or(0.8),
                friction_coefficient: t.friction_coefficient,
            })
        }
        TyreModelKind::MagicFormula => {
            let name = t.file.clone().unwrap_or_default();
            if !parsed.contains_key(&name) {
                let read = tyres(&name).and_then(|text| {
                    MagicFormula::from_tir_cached(&text).map_err(|e| e.to_string())
                });
                if let Err(e) = &read {
                    ctx.fail(&format!("{p}.file"), format!(" = \"{name}\": {e}"));
                }
                parsed.insert(name.clone(), read.ok());
            }
            let mut mf = parsed[&name].clone()?;
            // The road's friction as this tyre realises it at its static load (docs/vehicle-
            // format.md, "Road friction"): LMUX and LMUY scaled so both realised peaks equal
            // friction_coefficient. The peaks scale in proportion to LMU (the slip axis
            // stretches), so one scaling suffices; a second corrects the slip-range ends.
            let target = t.friction_coefficient;
            // The file's own surface, at its nominal load (a point of the file's table of
            // realised peaks), against the road it is to realise.
            let (own_x, own_y) = mf.peak_friction_xy(mf.c.FNOMIN);
            let off = |mu: f64| (mu / target - 1.0).abs() > 0.1;
            if off(own_x) || off(own_y) {
                ctx.warn(
                    &format!("{p}.file"),
                    format!(
                        " = \"{name}\": the file's own tyre realises μ_x {:.3}, μ_y {:.3} at its FNOMIN {:.0} N, more than 10 % from the {} the tyre is to realise (friction_coefficient): its grip is scaled to it",
                        own_x, own_y, mf.c.FNOMIN, short(target)
                    ),
                );
            }
            // First from the table (within 0.5 %), then corrected by one scan of the curves at
            // the static load (the peaks scale in proportion to LMU: exact but for the slip
            // range's ends).
            let (tx, ty) = mf.peak_friction_xy(static_load);
            if tx > 0.0 && ty > 0.0 {
                mf.scale_friction(target / tx, target / ty);
            }
            let real = curve::realised(&mf, static_load, 1.0);
            if real.peak_mu_x > 0.0 && real.peak_mu_y > 0.0 {
                mf.scale_friction(target / real.peak_mu_x, target / real.peak_mu_y);
            }
            radius = mf.default_rolling_radius();
            if mf.c.VERTICAL_STIFFNESS > 0.0 {
                vertical = mf.c.VERTICAL_STIFFNESS;
            }
            if mf.c.WIDTH > 0.0 {
                width = mf.c.WIDTH;
            }
            Tyre::MagicFormula(Box::new(mf))
        }
    };
    Some((
        tyre,
        WheelData {
            rolling_radius: t.rolling_radius_m.unwrap_or(radius),
            width: t.width_m.unwrap_or(width),
            spin_inertia: t.spin_inertia_kg_m2,
            vertical_stiffness: t.vertical_stiffness_n_per_m.unwrap_or(vertical),
            rolling_resistance: t.rolling_resistance,
            relaxation_lateral: t.relaxation_length_lateral_m,
            relaxation_longitudinal: t.relaxation_length_longitudinal_m,
        },
    ))
}

/// Builds the simulation form from a validated spec (stations relative to each CoG).
pub(super) fn build(
    spec: VehicleSpec,
    tyres: TyreSource,
    ctx: &mut Checker,
) -> Result<Combination, ()> {
    // Per unit, the file indices of its axles from front to rear.
    let orders: Vec<Vec<usize>> = spec
        .units
        .iter()
        .map(|u| {
            let mut order: Vec<usize> = (0..u.axles.len()).collect();
            order.sort_by(|&a, &b| u.axles[a].x_m.total_cmp(&u.axles[b].x_m));
            order
        })
        .collect();
    let (mut units, statics) = units_and_statics(&spec, &orders);
    let loads = match static_loads(&statics) {
        Ok(l) => l,
        Err(e) => {
            ctx.fail(
                &format!("units[{}].axles", e.unit),
                format!(": {}", e.message),
            );
            return Err(());
        }
    };
    warn_given_loads(&spec, ctx);
    tyres_and_steering(&spec, &orders, &mut units, &loads.axle_loads, tyres, ctx)?;
    roll_data(&spec, &orders, &mut units);
    let wheels = wheels_of(&units);
    let load_model = spec.loads.map(load_model_of);
    let speed_law = spec.speed_control.map(|s| SpeedLaw {
        kp: s.kp_1_s.unwrap_or(2.0),
        ki: match s.law {
            SpeedLawKind::Pi => s.ki_1_s2.unwrap_or(1.0),
            SpeedLawKind::P => 0.0,
        },
        max_acceleration: s.max_acceleration_m_s2.unwrap_or(2.0),
        max_force: s.max_force_n,
        negative_drive: s.negative_drive,
    });
    let spec_powertrain = spec.powertrain.as_ref().map(Powertrain::of);
    let combination = Combination {
        name: spec.name.clone(),
        description: spec.description.clone(),
        units,
        wheels,
        spec,
        load_model,
        speed_law,
        powertrain: spec_powertrain,
        warnings: Vec::new(),
    };
    if let Err(e) = LoadTransfer::new(&combination) {
        ctx.fail(
            &format!("units[{}].axles", e.unit),
            format!(": {}", e.message),
        );
        return Err(());
    }
    Ok(combination)
}

/// The units with their axles front to rear (`orders`: each unit's file indices of its axles in
/// that order), tyres and steering still unset, and the statics that give their loads.
fn units_and_statics(spec: &VehicleSpec, orders: &[Vec<usize>]) -> (Vec<Unit>, Vec<UnitStatics>) {
    let coupling = |c: &Option<CouplingSpec>, cog: f64| {
        c.map(|c| Coupling {
            kind: c.kind,
            x: cog - c.x_m,
            height: c.height_m,
            roll: c
                .roll_stiffness_n_m_per_rad
                .map(|k| (k, c.roll_lash_deg.unwrap_or(0.0).to_radians())),
        })
    };
    let mut units: Vec<Unit> = Vec::with_capacity(spec.units.len());
    let mut statics = Vec::with_capacity(spec.units.len());
    for (u, order) in spec.units.iter().zip(orders) {
        let cog = u.cog_x_m;
        let mut group_names: Vec<&str> = Vec::new();
        let mut axles = Vec::with_capacity(u.axles.len());
        let mut support = Vec::with_capacity(u.axles.len());
        for &k in order {
            let a = &u.axles[k];
            let id = match &a.group {
                Some(g) => match group_names.iter().position(|n| n == g) {
                    Some(p) => p,
                    None => {
                        group_names.push(g);
                        group_names.len() - 1
                    }
                },
                None => {
                    group_names.push("");
                    group_names.len() - 1
                }
            };
            support.push((cog - a.x_m, id, a.load_share.unwrap_or(1.0)));
            axles.push(axle_of(a, cog, id));
        }
        let front = coupling(&u.front_coupling, cog);
        let rear = coupling(&u.rear_coupling, cog);
        statics.push(UnitStatics {
            mass: u.mass_kg,
            front_support: front
                .filter(|c| c.kind.carries_vertical_load())
                .map(|c| c.x),
            rear_coupling: rear.map(|c| c.x),
            axles: support,
        });
        units.push(Unit {
            name: u.name.clone(),
            mass: u.mass_kg,
            yaw_inertia: u.yaw_inertia_kg_m2,
            cog_height: u.cog_height_m,
            body: Body {
                front: cog,
                rear: cog - u.body.length_m,
                half_width: u.body.width_m / 2.0,
            },
            front_coupling: front,
            rear_coupling: rear,
            axles,
            aero: u.aero.map(|a| Aero {
                coefficient: 0.5 * a.air_density_kg_m3 * a.drag_area_m2,
                x: cog - a.x_m,
            }),
            // Set once the tyres are known (`roll_data`).
            roll_inertia: 0.0,
        });
    }
    (units, statics)
}

/// An axle of a unit whose centre of gravity is at `cog` from its front \[m\], in support
/// group `id`; its tyre and steering are set once the static loads are known.
fn axle_of(a: &AxleSpec, cog: f64, id: usize) -> Axle {
    Axle {
        x: cog - a.x_m,
        half_track: a.half_track_m,
        layout: a.tyres,
        dual_spacing: a.dual_spacing_m.unwrap_or(0.0),
        steering: Steering::Fixed,
        scrub_radius: a.scrub_radius_m,
        driven: a.driven,
        braked: a.braked,
        abs: a.abs.unwrap_or(a.braked),
        support_group: id,
        load_share: a.load_share.unwrap_or(1.0),
        differential: a.differential,
        max_brake_torque: a.max_brake_torque_n_m.unwrap_or(f64::INFINITY),
        roll_stiffness: a.roll_stiffness_n_m_per_rad,
        roll_centre_height: a.roll_centre_height_m,
        // Set once the tyres are known (`roll_data`).
        roll: AxleRoll {
            damping: 0.0,
            unsprung_mass: 0.0,
            unsprung_height: 0.0,
            unsprung_inertia: 0.0,
            tyre_vertical_stiffness: 0.0,
        },
        // Set once the static loads are known (a brush tyre's default nominal load).
        tyre: Tyre::Linear(LinearTyre {
            cornering_stiffness: 0.0,
            longitudinal_stiffness: 0.0,
            friction_coefficient: 0.0,
            friction: LinearFriction::Circle,
        }),
        wheel: WheelData {
            rolling_radius: 0.5,
            width: 0.3,
            spin_inertia: 1.0,
            vertical_stiffness: DEFAULT_VERTICAL_STIFFNESS,
            rolling_resistance: 0.0,
            relaxation_lateral: 0.0,
            relaxation_longitudinal: 0.0,
        },
        static_load: 0.0,
    }
}

/// Loads given directly need not balance the weights (a peer's identified values): say so.
fn warn_given_loads(spec: &VehicleSpec, ctx: &mut Checker) {
    let given: f64 = spec
        .units
        .iter()
        .flat_map(|u| &u.axles)
        .filter_map(|a| a.static_load_n)
        .sum();
    let weight: f64 = spec.units.iter().map(|u| u.mass_kg).sum::<f64>() * GRAVITY;
    if given > 0.0 && (given / weight - 1.0).abs() > 0.005 {
        ctx.warn(
            "units",
            format!(
                ": the given static axle loads sum to {:.2} kN, the weights to {:.2} kN ({:+.1} %); the tyres carry the given loads",
                given / 1e3,
                weight / 1e3,
                100.0 * (given / weight - 1.0)
            ),
        );
    }
}

/// Every axle's static load (given, or `axle_loads` from the statics), tyre and steering law:
/// tyres and steering laws need the static loads (brush nominal load, Ackermann wheelbase).
fn tyres_and_steering(
    spec: &VehicleSpec,
    orders: &[Vec<usize>],
    units: &mut [Unit],
    axle_loads: &[Vec<f64>],
    tyres: TyreSource,
    ctx: &mut Checker,
) -> Result<(), ()> {
    let mut parsed = BTreeMap::new();
    let mut tyre_failed = false;
    let mut self_steering = 0;
    for (i, (u, order)) in spec.units.iter().zip(orders).enumerate() {
        let unit = &mut units[i];
        for (slot, &k) in order.iter().enumerate() {
            let axle = &mut unit.axles[slot];
            axle.static_load = u.axles[k].static_load_n.unwrap_or(axle_loads[i][slot]);
            let per_tyre = axle.static_load
                / match axle.layout {
                    TyreLayout::Dual => 4.0,
                    TyreLayout::Single => 2.0,
                    TyreLayout::Lumped => 1.0,
                };
            let path = format!("units[{i}].axles[{k}].tyre");
            match build_tyre(
                &path,
                &u.axles[k].tyre.spec(),
                per_tyre,
                tyres,
                &mut parsed,
                ctx,
            ) {
                Some((t, w)) => {
                    axle.tyre = t;
                    axle.wheel = w;
                }
                None => tyre_failed = true,
            }
        }
        // Load-weighted centre of the fixed axles: the default Ackermann reference.
        let (sum_w, sum_wx) = order
            .iter()
            .zip(&unit.axles)
            .filter(|(&k, _)| u.axles[k].steering == SteeringKind::Fixed)
            .fold((0.0, 0.0), |(w, wx), (_, a)| {
                (w + a.static_load, wx + a.static_load * a.x)
            });
        for (slot, &k) in order.iter().enumerate() {
            let a = &u.axles[k];
            unit.axles[slot].steering = steering_of(
                a,
                &unit.axles[slot],
                (i, k),
                (sum_w, sum_wx),
                &mut self_steering,
                ctx,
            )?;
        }
    }
    if tyre_failed {
        return Err(());
    }
    Ok(())
}

/// The steering law of axle `a` (its built form `axle`) of unit `i`, file index `k`; the
/// unit's fixed axles' (Σ load, Σ load·x) give the default Ackermann reference, their
/// load-weighted centre; `self_steering` counts the self-steering axles so far.
fn steering_of(
    a: &AxleSpec,
    axle: &Axle,
    (i, k): (usize, usize),
    (sum_w, sum_wx): (f64, f64),
    self_steering: &mut usize,
    ctx: &mut Checker,
) -> Result<Steering, ()> {
    Ok(match a.steering {
        SteeringKind::Fixed => Steering::Fixed,
        SteeringKind::Command => Steering::Command {
            hinge: a.command_hinge.unwrap_or(1),
            ratio: a.command_ratio.unwrap_or(0.0),
        },
        SteeringKind::SelfSteering => {
            *self_steering += 1;
            Steering::SelfSteering(SelfSteering {
                index: *self_steering - 1,
                trail: a.castor_trail_m.unwrap_or(0.15),
                stiffness: a.centring_stiffness_n_m_per_rad.unwrap_or(2.0e4),
                damping: a.steer_damping_n_m_s_per_rad.unwrap_or(5.0e3),
                lock: a.steer_lock_deg.unwrap_or(20.0).to_radians(),
                lock_speed: a.steer_lock_speed_kmh.map_or(f64::INFINITY, |v| v / 3.6),
            })
        }
        SteeringKind::Driver if !a.ackermann.unwrap_or(true) => Steering::Driver {
            ackermann_wheelbase: None,
        },
        SteeringKind::Driver => {
            let l = match a.steer_wheelbase_m {
                Some(l) => l,
                None if sum_w > 0.0 => axle.x - sum_wx / sum_w,
                None => {
                    ctx.fail(
                        &format!("units[{i}].axles[{k}].ackermann"),
                        ": Ackermann steering needs steer_wheelbase_m when the unit has no fixed axle".into(),
                    );
                    return Err(());
                }
            };
            if l <= 0.0 {
                ctx.fail(
                    &format!("units[{i}].axles[{k}].steer_wheelbase_m"),
                    format!(" = {}: the Ackermann wheelbase must be positive (the steered axle must lie ahead of the fixed axles)", short(l)),
                );
                return Err(());
            }
            Steering::Driver {
                ackermann_wheelbase: Some(l),
            }
        }
    })
}

/// Tyre positions of all units, as mirror pairs (outer pair first), with static loads.
pub(super) fn wheels_of(units: &[Unit]) -> Vec<Wheel> {
    let mut wheels = Vec::new();
    for (i, u) in units.iter().enumerate() {
        for (k, a) in u.axles.iter().enumerate() {
            let per_side = match a.layout {
                TyreLayout::Single | TyreLayout::Lumped => 1,
                TyreLayout::Dual => 2,
            };
            let load = a.static_load / (2 * per_side) as f64;
            let tyres: &[(&str, f64)] = match a.layout {
                TyreLayout::Single | TyreLayout::Lumped => &[("", 0.0)],
                TyreLayout::Dual => &[("o", 0.5), ("i", -0.5)],
            };
            // A lumped axle's tyre: two halves on the centreline (the mirror pair every sum
            // over wheels expects), each carrying half of its load and force.
            let (half_track, share) = match a.layout {
                TyreLayout::Lumped => (0.0, 0.5),
                _ => (a.half_track, 1.0),
            };
            for &(tag, twin) in tyres {
                for side in [Side::Left, Side::Right] {
                    let s = side.sign();
                    let letter = if side == Side::Left { "l" } else { "r" };
                    wheels.push(Wheel {
                        name: format!("{}_a{}_{letter}{tag}", u.name, k + 1),
                        unit: i,
                        axle: k,
                        side,
                        pivot: [a.x, s * half_track],
                        lateral_offset: s * (a.scrub_radius + twin * a.dual_spacing),
                        static_load: load,
                        share,
                    });
                }
            }
        }
    }
    wheels
}

/// The dynamic-roll data of every axle and unit, defaults where the file is silent
/// (docs/vehicle-format.md, "Roll"): roll damping 4.0e4 N·m·s/rad; unsprung mass 800 kg
/// (twins 1 100 kg) at the tyre's rolling radius, its roll inertia m_u·(half track)²; the
/// sprung mass a uniform box of the body's width and twice its centre's height above the
/// roll axis.
fn roll_data(spec: &VehicleSpec, orders: &[Vec<usize>], units: &mut [Unit]) {
    for ((u, order), unit) in spec.units.iter().zip(orders).zip(units.iter_mut()) {
        for (&k, axle) in order.iter().zip(unit.axles.iter_mut()) {
            let a = &u.axles[k];
            let mass = a.unsprung_mass();
            axle.roll = AxleRoll {
                damping: a.roll_damping_n_m_s_per_rad.unwrap_or(4.0e4),
                unsprung_mass: mass,
                unsprung_height: a.unsprung_cog_height_m.unwrap_or(axle.wheel.rolling_radius),
                unsprung_inertia: a
                    .unsprung_roll_inertia_kg_m2
                    .unwrap_or(mass * a.half_track_m * a.half_track_m),
                tyre_vertical_stiffness: axle.wheel.vertical_stiffness,
            };
        }
        unit.roll_inertia = u.roll_inertia_kg_m2.unwrap_or_else(|| {
            let s = crate::roll::Sprung::of(unit);
            let height = 2.0 * (s.height - s.roll_axis).max(0.0);
            s.mass * (u.body.width_m * u.body.width_m + height * height) / 12.0
        });
    }
}
