//! The tyre inspector (`roadtrain tyre`): for every axle of a combination, what its tyre
//! realises on a road — peaks over the whole slip curves ([`super::curve`]), sliding
//! friction, slip stiffnesses, relaxation lengths — and the curves themselves.

use super::curve::{realised, RealisedFriction};
use super::{MagicFormula, SlipState, Tyre, TyreModel};
use crate::vehicle::{Combination, TyreLayout};
use serde::Serialize;

/// What one tyre realises at one load on one road.
#[derive(Debug, Clone, Serialize)]
pub struct TyreReport {
    /// Unit name (empty for a bare `.tir` file).
    pub unit: String,
    /// Axle of the unit, 1 = front.
    pub axle: usize,
    /// The axle's name in output columns, e.g. `truck_a1`.
    pub axle_name: String,
    /// `magic_formula`, `linear` or `brush`.
    pub model: &'static str,
    /// `static` (the tyre's static load in the combination), `scaled` (a multiple of it, as
    /// a turn or a stop moves the loads) or `nominal` (FNOMIN).
    pub load_case: &'static str,
    /// The load over the static load \[-\] (`None`: FNOMIN or a bare file).
    pub load_factor: Option<f64>,
    /// Load on the one tyre \[N\].
    pub load_n: f64,
    /// The road's peak friction the tyre is on \[-\] (`None`: a bare file, on its own surface).
    pub road_friction: Option<f64>,
    /// The realised friction.
    #[serde(flatten)]
    pub realised: RealisedFriction,
    /// Cornering stiffness ∂F_y/∂α at zero slip \[N/rad\].
    pub cornering_stiffness_n_rad: f64,
    /// Longitudinal slip stiffness ∂F_x/∂κ at zero slip \[N\].
    pub longitudinal_stiffness_n: f64,
    /// Lateral relaxation length σ_α \[m\] (`None`: a bare file).
    pub relaxation_length_lateral_m: Option<f64>,
    /// Longitudinal relaxation length σ_κ \[m\] (`None`: a bare file).
    pub relaxation_length_longitudinal_m: Option<f64>,
}

/// Tyres on one side of an axle of `layout`.
fn tyres_per_axle(layout: TyreLayout) -> f64 {
    match layout {
        TyreLayout::Dual => 4.0,
        TyreLayout::Single => 2.0,
        TyreLayout::Lumped => 1.0,
    }
}

fn model_name(t: &Tyre) -> &'static str {
    match t {
        Tyre::Linear(_) => "linear",
        Tyre::Brush(_) => "brush",
        Tyre::MagicFormula(_) => "magic_formula",
    }
}

/// One axle's tyre and the load one of its tyres carries statically \[N\].
pub struct AxleTyre<'a> {
    /// Unit name.
    pub unit: &'a str,
    /// Axle, 1 = front.
    pub axle: usize,
    /// The tyre model as the combination runs it (scaled to the dry road).
    pub tyre: &'a Tyre,
    /// Static load of one tyre \[N\].
    pub static_load: f64,
}

impl AxleTyre<'_> {
    /// `unit_aK`, as in the output columns.
    pub fn name(&self) -> String {
        format!("{}_a{}", self.unit, self.axle)
    }
}

/// Every axle's tyre of `c`, front to rear.
pub fn axle_tyres(c: &Combination) -> Vec<AxleTyre<'_>> {
    let mut out = Vec::new();
    for u in &c.units {
        for (k, a) in u.axles.iter().enumerate() {
            out.push(AxleTyre {
                unit: &u.name,
                axle: k + 1,
                tyre: &a.tyre,
                static_load: a.static_load / tyres_per_axle(a.layout),
            });
        }
    }
    out
}

/// The inspector's reports of every axle of `c` on a road of friction `road` \[-\]: at the
/// static load, and for a Magic Formula tyre at its FNOMIN too.
pub fn inspect(c: &Combination, road: f64) -> Vec<TyreReport> {
    inspect_at(c, road, &[])
}

/// As [`inspect`], with each axle also at `factors` × its static load (`scaled`): the loads a
/// stop or a turn moves an axle to, where a load-sensitive tyre realises another friction.
pub fn inspect_at(c: &Combination, road: f64, factors: &[f64]) -> Vec<TyreReport> {
    let scale = road / crate::DRY_ROAD_FRICTION;
    let mut out = Vec::new();
    let axles = c.units.iter().flat_map(|u| u.axles.iter());
    for (a, at) in axles.zip(axle_tyres(c)) {
        let mut loads = vec![("static", Some(1.0), at.static_load)];
        loads.extend(
            factors
                .iter()
                .map(|&k| ("scaled", Some(k), k * at.static_load)),
        );
        if let Tyre::MagicFormula(mf) = at.tyre {
            loads.push(("nominal", None, mf.c.FNOMIN));
        }
        for (case, factor, load) in loads {
            out.push(TyreReport {
                unit: at.unit.to_string(),
                axle: at.axle,
                axle_name: at.name(),
                model: model_name(at.tyre),
                load_case: case,
                load_factor: factor,
                load_n: load,
                road_friction: Some(road),
                realised: realised(at.tyre, load, scale),
                cornering_stiffness_n_rad: at.tyre.cornering_stiffness(load),
                longitudinal_stiffness_n: at.tyre.longitudinal_stiffness(load),
                relaxation_length_lateral_m: Some(a.wheel.relaxation_lateral),
                relaxation_length_longitudinal_m: Some(a.wheel.relaxation_longitudinal),
            });
        }
    }
    out
}

/// The report of a bare Magic Formula file at its FNOMIN, on the file's own surface.
pub fn inspect_file(mf: &MagicFormula) -> TyreReport {
    let load = mf.c.FNOMIN;
    TyreReport {
        unit: String::new(),
        axle: 0,
        axle_name: String::new(),
        model: "magic_formula",
        load_case: "nominal",
        load_factor: None,
        load_n: load,
        road_friction: None,
        realised: realised(mf, load, 1.0),
        cornering_stiffness_n_rad: mf.cornering_stiffness(load),
        longitudinal_stiffness_n: mf.longitudinal_stiffness(load),
        relaxation_length_lateral_m: None,
        relaxation_length_longitudinal_m: None,
    }
}

/// Loads of the curves, as multiples of the static (or nominal) load.
pub const CURVE_LOADS: [f64; 3] = [0.5, 1.0, 1.5];
/// Slip angles of the combined-slip envelope \[°\].
pub const ENVELOPE_ANGLES_DEG: [f64; 5] = [1.0, 2.0, 4.0, 8.0, 16.0];

/// The pure- and combined-slip curves of one tyre at `load` \[N\] on friction scale `scale`.
pub struct Curves {
    /// κ \[-\] and F_x \[N\] at each of [`CURVE_LOADS`] × load.
    pub fx: Vec<(f64, [f64; 3])>,
    /// α \[°\] and F_y \[N\] at each load.
    pub fy: Vec<(f64, [f64; 3])>,
    /// α \[°\] and M_z \[N·m\] at each load.
    pub mz: Vec<(f64, [f64; 3])>,
    /// For each of [`ENVELOPE_ANGLES_DEG`], (κ, F_x, F_y) as κ runs over \[−1, 1\] at `load`.
    pub envelope: Vec<Vec<(f64, f64, f64)>>,
}

/// The curves of `tyre` (as fitted on the left) about `load` \[N\].
pub fn curves<M: TyreModel>(tyre: &M, load: f64, scale: f64) -> Curves {
    let force = |kappa: f64, alpha_deg: f64, fz: f64| {
        tyre.forces(
            &SlipState {
                vx: 1.0,
                slip_ratio: kappa,
                tan_slip_angle: libm::tan(alpha_deg.to_radians()),
            },
            fz,
            scale,
        )
    };
    let at = |f: &dyn Fn(f64) -> f64| CURVE_LOADS.map(|r| f(r * load));
    let kappas: Vec<f64> = (-200..=200).map(|k| k as f64 * 0.005).collect();
    let angles: Vec<f64> = (-180..=180).map(|k| k as f64 * 0.5).collect();
    Curves {
        fx: kappas
            .iter()
            .map(|&k| (k, at(&|fz| force(k, 0.0, fz).longitudinal)))
            .collect(),
        fy: angles
            .iter()
            .map(|&a| (a, at(&|fz| force(0.0, a, fz).lateral)))
            .collect(),
        mz: angles
            .iter()
            .map(|&a| (a, at(&|fz| force(0.0, a, fz).aligning_moment)))
            .collect(),
        envelope: ENVELOPE_ANGLES_DEG
            .iter()
            .map(|&a| {
                kappas
                    .iter()
                    .map(|&k| {
                        let f = force(k, a, load);
                        (k, f.longitudinal, f.lateral)
                    })
                    .collect()
            })
            .collect(),
    }
}
