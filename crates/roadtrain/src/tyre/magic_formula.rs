//! Pacejka Magic Formula 5.2 (Pacejka 2006, *Tyre and Vehicle Dynamics*, 2nd ed., §4.3.2,
//! eqs. 4.E1–4.E71; the TNO MF-Tyre 5.x `.tir` parameter names), steady-state forces and
//! aligning moment for pure and combined slip, read from a `.tir` file.
//!
//! The planar model has no camber, so γ = 0: the camber coefficients are read but have no
//! effect, and no turn slip (ζ_i = 1). In the MF sign convention (ISO W-axes) the slip angle
//! is α_MF = −α of [`super::SlipState`] (tan α_MF = V_y/|V_x|, so that PKY1 < 0 gives a
//! restoring force); forces and M_z are then in the same axes as ours.
//!
//! Combined slip (USE_MODE 4) follows the file: Pacejka's weighting functions G_xα, G_yκ with
//! the R-coefficients (4.E50–4.E67), or, when `FE_METHOD = 'YES'`, the friction ellipse built on
//! the resultant practical slip (`docs/model.md`, "Tyres", says why): with shifted slips
//! κ_s = κ + S_Hx and a_s = tan α_MF + S_Hy, ρ = |(κ_s, a_s)|,
//! F_x = (|κ_s|/ρ)·F̂_x(sgn κ_s·ρ) + S_Vx and F_y = (|a_s|/ρ)·F̂_y(sgn a_s·ρ) + S_Vy,
//! F̂ being the pure-slip sine curves without their vertical shift. USE_MODE 3 uses the pure
//! forces unchanged.
//!
//! Road friction scales the peak friction: λ*_μx = LMUX·μ_road, λ*_μy = LMUY·μ_road
//! (eqs. 4.E7, 4.E13 with λ'_μ = λ*_μ), which leaves the cornering and slip stiffnesses alone.

use super::tir::{TirError, TirFile};
use super::{SlipState, TyreForces, TyreModel};
use crate::number::short;
use crate::scalar::Scalar;
use std::f64::consts::FRAC_2_PI;

macro_rules! coefficients {
    ($( $section:literal : required [$($req:ident),* $(,)?] optional [$($opt:ident),* $(,)?] ; )*) => {
        /// The MF 5.2 coefficients used (names as in the `.tir` file; SI units).
        #[allow(non_snake_case, missing_docs)]
        #[derive(Debug, Clone, PartialEq)]
        pub struct Coefficients { $($(pub $req: f64,)* $(pub $opt: f64,)*)* }

        impl Coefficients {
            /// Reads the coefficients: each required one must be present; optional ones
            /// default to 0, scaling factors (`L…`) to 1.
            fn from_tir(f: &TirFile) -> Result<Self, TirError> {
                let mut missing: Vec<String> = Vec::new();
                let mut need = |key: &str, section: &str| match f.number(key) {
                    Some(v) => v,
                    None => {
                        missing.push(format!("{key} in [{section}]"));
                        f64::NAN
                    }
                };
                let c = Coefficients {
                    $($($req: need(stringify!($req), $section),)*
                      $($opt: f.number(stringify!($opt)).unwrap_or(if $section == "SCALING_COEFFICIENTS" { 1.0 } else { 0.0 }),)*)*
                };
                if missing.is_empty() {
                    Ok(c)
                } else {
                    Err(TirError { line: None, message: format!("missing required coefficient{} {}", if missing.len() > 1 { "s" } else { "" }, missing.join(", ")) })
                }
            }
        }
    };
}

coefficients! {
    "VERTICAL": required [FNOMIN] optional [VERTICAL_STIFFNESS];
    "DIMENSION": required [UNLOADED_RADIUS] optional [WIDTH];
    "SCALING_COEFFICIENTS": required [] optional [LFZO, LCX, LMUX, LEX, LKX, LHX, LVX, LCY, LMUY, LEY,
        LKY, LHY, LVY, LTR, LRES, LXAL, LYKA, LVYKA, LS];
    "LONGITUDINAL_COEFFICIENTS": required [PCX1, PDX1, PDX2, PEX1, PEX2, PEX3, PEX4, PKX1, PKX2, PKX3,
        PHX1, PHX2, PVX1, PVX2] optional [RBX1, RBX2, RCX1, REX1, REX2, RHX1];
    "LATERAL_COEFFICIENTS": required [PCY1, PDY1, PDY2, PEY1, PEY2, PEY3, PKY1, PKY2, PHY1, PHY2,
        PVY1, PVY2] optional [RBY1, RBY2, RBY3, RCY1, REY1, REY2, RHY1, RHY2, RVY1, RVY2, RVY4,
        RVY5, RVY6];
    "ALIGNING_COEFFICIENTS": required [QBZ1, QBZ2, QBZ3, QBZ9, QCZ1, QDZ1, QDZ2, QDZ6, QDZ7, QEZ1,
        QEZ2, QEZ3, QEZ4, QHZ1, QHZ2] optional [QBZ10, SSZ1, SSZ2];
}

/// The ranges of road tyres that [`MagicFormula::from_tir`] accepts, from a 0.15 m
/// wheelbarrow-size tyre to a 1.5 m earthmover's: unloaded radius \[m\], nominal load \[N\],
/// peak friction, cornering stiffness per load \[1/rad\], slip stiffness per load.
const TIR_RADIUS: (f64, f64) = (0.15, 1.5);
const TIR_LOAD: (f64, f64) = (500.0, 2.0e5);
const TIR_FRICTION: (f64, f64) = (0.1, 3.0);
const TIR_CORNERING: (f64, f64) = (1.0, 60.0);
const TIR_SLIP: (f64, f64) = (1.0, 100.0);

/// How combined slip is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Combination {
    /// USE_MODE 3: the pure-slip forces, uncombined.
    Uncombined,
    /// Pacejka's weighting functions (eqs. 4.E50–4.E67).
    Weighting,
    /// `FE_METHOD = 'YES'`: friction ellipse on the resultant practical slip.
    FrictionEllipse,
}

/// A Magic Formula 5.2 tyre.
#[derive(Debug, Clone, PartialEq)]
pub struct MagicFormula {
    /// Coefficients from the file.
    pub c: Coefficients,
    /// Combined-slip method.
    pub combination: Combination,
    /// The realised pure-slip peaks over the peak factors, (max|F_x|/|D_x|, max|F_y|/|D_y|), at
    /// the loads [`PEAK_TABLE_LOADS`] × FNOMIN ([`super::curve::realised`]). Scaling LMUX or
    /// LMUY (or the road) stretches a curve along its slip but keeps this ratio, so the table
    /// stays valid under [`MagicFormula::scale_friction`].
    peak_ratio: [(f64, f64); PEAK_TABLE_LOADS.len()],
}

/// Loads, as multiples of FNOMIN, of the realised-peak table (linear between them, held
/// beyond the ends).
pub const PEAK_TABLE_LOADS: [f64; 12] = [
    0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 1.0, 1.2, 1.4, 1.7, 2.1, 3.0,
];

/// The load- and road-dependent factors of the formulas, computed once per evaluation.
#[derive(Debug, Clone, Copy)]
struct Load<T> {
    fz: T,
    dfz: T,
    fz0: f64,
    /// K_xκ, C_x, D_x, E_x polynomial (before the sign factor), S_Hx, S_Vx.
    kx: T,
    cx: f64,
    dx: T,
    ex: T,
    shx: T,
    svx: T,
    /// K_yα (negative for a left tyre in ISO axes), C_y, D_y, E_y polynomial, S_Hy, S_Vy.
    ky: T,
    cy: f64,
    dy: T,
    ey: T,
    shy: T,
    svy: T,
}

/// a + b·x.
#[inline]
fn lin<T: Scalar>(a: f64, b: f64, x: T) -> T {
    x * b + a
}

/// a + b·x + c·x².
#[inline]
fn quad<T: Scalar>(a: f64, b: f64, c: f64, x: T) -> T {
    (x * c + b) * x + a
}

impl MagicFormula {
    /// Reads a `.tir` file's text. `PROPERTY_FILE_FORMAT` must be 'MF_05' or 'MF_5.2'.
    pub fn from_tir(src: &str) -> Result<MagicFormula, TirError> {
        let f = TirFile::parse(src)?;
        match f.text("PROPERTY_FILE_FORMAT").map(str::to_ascii_uppercase) {
            Some(v) if v == "MF_05" || v == "MF_5.2" => {}
            Some(v) => {
                return Err(TirError {
                    line: f
                        .sections
                        .get("MODEL")
                        .and_then(|m| m.get("PROPERTY_FILE_FORMAT"))
                        .map(|x| x.1),
                    message: format!(
                        "PROPERTY_FILE_FORMAT = '{v}': this reader implements 'MF_05' / 'MF_5.2'"
                    ),
                })
            }
            None => {
                return Err(TirError {
                    line: None,
                    message: "missing PROPERTY_FILE_FORMAT in [MODEL]".into(),
                })
            }
        }
        let use_mode = f.number("USE_MODE").unwrap_or(4.0) as i64 % 10;
        let fe = f
            .text("FE_METHOD")
            .is_some_and(|v| v.eq_ignore_ascii_case("yes"));
        let combination = match (use_mode, fe) {
            (4, true) => Combination::FrictionEllipse,
            (4, false) => Combination::Weighting,
            _ => Combination::Uncombined,
        };
        let mut mf = MagicFormula {
            c: Coefficients::from_tir(&f)?,
            combination,
            peak_ratio: [(1.0, 1.0); PEAK_TABLE_LOADS.len()],
        };
        mf.check(&f)?;
        for (k, r) in PEAK_TABLE_LOADS.iter().enumerate() {
            let fz = r * mf.c.FNOMIN;
            let real = super::curve::realised(&mf, fz, 1.0);
            let (dx, dy) = mf.peak_factors(fz);
            mf.peak_ratio[k] = (real.peak_mu_x / dx, real.peak_mu_y / dy);
        }
        Ok(mf)
    }

    /// As [`MagicFormula::from_tir`], remembering the last few files read in this process (a
    /// sweep builds its vehicle anew for every case, and reading a file scans its curves for
    /// the table of realised peaks): the same text gives the same tyre, bit for bit.
    pub fn from_tir_cached(src: &str) -> Result<MagicFormula, TirError> {
        use std::sync::{Mutex, OnceLock};
        type Cache = Vec<(String, Result<MagicFormula, TirError>)>;
        static CACHE: OnceLock<Mutex<Cache>> = OnceLock::new();
        /// Files remembered; the oldest is forgotten past this.
        const KEPT: usize = 8;
        let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
        if let Ok(kept) = cache.lock() {
            if let Some((_, read)) = kept.iter().find(|(text, _)| text == src) {
                return read.clone();
            }
        }
        let read = MagicFormula::from_tir(src);
        if let Ok(mut kept) = cache.lock() {
            if kept.len() >= KEPT {
                drop(kept.remove(0));
            }
            kept.push((src.to_string(), read.clone()));
        }
        read
    }

    /// Multiplies the friction of both curves, LMUX by `x` and LMUY by `y` (Pacejka 2006
    /// 4.E7, 4.E13: the peaks scale, the slip stiffnesses do not).
    pub fn scale_friction(&mut self, x: f64, y: f64) {
        self.c.LMUX *= x;
        self.c.LMUY *= y;
    }

    /// The sign and positivity rules of the coefficients, then a sanity check of the tyre they
    /// make at its nominal load (radius, load, cornering stiffness per load, peak friction), so
    /// that a zero typed for a coefficient or a wrong `[UNITS]` is caught.
    fn check(&self, f: &TirFile) -> Result<(), TirError> {
        self.check_signs(f)?;
        self.check_nominal(f)?;
        self.check_curves()
    }

    /// Every coefficient that must be positive, non-zero or finite is.
    fn check_signs(&self, f: &TirFile) -> Result<(), TirError> {
        let c = &self.c;
        let fail = |key: &str, message: String| TirError {
            line: f.line(key),
            message: format!("{key} = {}: {message}", short(f.number(key).unwrap_or(0.0))),
        };
        let rules: [(&str, f64, bool, &str); 20] = [
            (
                "FNOMIN",
                c.FNOMIN,
                c.FNOMIN > 0.0,
                "the nominal load must be positive",
            ),
            (
                "UNLOADED_RADIUS",
                c.UNLOADED_RADIUS,
                c.UNLOADED_RADIUS > 0.0,
                "the radius must be positive",
            ),
            (
                "WIDTH",
                c.WIDTH,
                c.WIDTH >= 0.0,
                "the width must not be negative",
            ),
            (
                "VERTICAL_STIFFNESS",
                c.VERTICAL_STIFFNESS,
                c.VERTICAL_STIFFNESS >= 0.0,
                "the vertical stiffness must not be negative",
            ),
            (
                "LFZO",
                c.LFZO,
                c.LFZO > 0.0,
                "the nominal-load scale must be positive",
            ),
            (
                "LMUX",
                c.LMUX,
                c.LMUX > 0.0,
                "the friction scale must be positive",
            ),
            (
                "LMUY",
                c.LMUY,
                c.LMUY > 0.0,
                "the friction scale must be positive",
            ),
            (
                "LCX",
                c.LCX,
                c.LCX > 0.0,
                "the shape scale must be positive",
            ),
            (
                "LCY",
                c.LCY,
                c.LCY > 0.0,
                "the shape scale must be positive",
            ),
            (
                "LKX",
                c.LKX,
                c.LKX > 0.0,
                "the slip-stiffness scale must be positive",
            ),
            (
                "LKY",
                c.LKY,
                c.LKY > 0.0,
                "the cornering-stiffness scale must be positive",
            ),
            (
                "PCX1",
                c.PCX1,
                c.PCX1 > 0.0,
                "the shape factor C_x must be positive",
            ),
            (
                "PCY1",
                c.PCY1,
                c.PCY1 > 0.0,
                "the shape factor C_y must be positive",
            ),
            (
                "PDX1",
                c.PDX1,
                c.PDX1 != 0.0,
                "the friction μ_x at the nominal load must not be 0",
            ),
            (
                "PDY1",
                c.PDY1,
                c.PDY1 != 0.0,
                "the friction μ_y at the nominal load must not be 0",
            ),
            (
                "PKX1",
                c.PKX1,
                c.PKX1 != 0.0,
                "the slip stiffness K_x/F_z must not be 0",
            ),
            (
                "PKY1",
                c.PKY1,
                c.PKY1 != 0.0,
                "the cornering stiffness K_y/F_z0 must not be 0",
            ),
            (
                "PKY2",
                c.PKY2,
                c.PKY2 != 0.0,
                "the load of the cornering-stiffness peak (PKY2 × FNOMIN) must not be 0",
            ),
            ("QBZ1", c.QBZ1, c.QBZ1.is_finite(), "must be finite"),
            ("QDZ1", c.QDZ1, c.QDZ1.is_finite(), "must be finite"),
        ];
        for (key, _, ok, rule) in rules {
            if !ok {
                return Err(fail(key, rule.into()));
            }
        }
        Ok(())
    }

    /// The tyre at its nominal load lies in the range of road tyres: radius, load, realised
    /// peak friction, cornering and slip stiffness per load.
    fn check_nominal(&self, f: &TirFile) -> Result<(), TirError> {
        let c = &self.c;
        let sane = |key: &str, what: &str, v: f64, (lo, hi): (f64, f64), unit: &str, hint: &str| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(TirError {
                    line: f.line(key),
                    message: format!(
                        "{what} {} {unit} lies outside {} … {} {unit}, the range of road tyres{hint}",
                        short(v),
                        short(lo),
                        short(hi)
                    ),
                })
            }
        };
        sane(
            "UNLOADED_RADIUS",
            "the unloaded radius",
            c.UNLOADED_RADIUS,
            TIR_RADIUS,
            "m",
            ": is [UNITS] LENGTH right?",
        )?;
        sane(
            "FNOMIN",
            "the nominal load",
            c.FNOMIN,
            TIR_LOAD,
            "N",
            ": is [UNITS] FORCE right?",
        )?;
        let fz = c.FNOMIN;
        let real = super::curve::realised(self, fz, 1.0);
        let (mux, muy) = (real.peak_mu_x, real.peak_mu_y);
        sane(
            "PDX1",
            "the realised peak friction μ_x at the nominal load",
            mux,
            TIR_FRICTION,
            "",
            "",
        )?;
        sane(
            "PDY1",
            "the realised peak friction μ_y at the nominal load",
            muy,
            TIR_FRICTION,
            "",
            "",
        )?;
        let ky = self.load(fz, 1.0).ky.abs() / fz;
        sane(
            "PKY1",
            "the cornering stiffness per load K_y/F_z at the nominal load",
            ky,
            TIR_CORNERING,
            "1/rad",
            "",
        )?;
        let kx = self.load(fz, 1.0).kx.abs() / fz;
        sane(
            "PKX1",
            "the slip stiffness per load K_x/F_z at the nominal load",
            kx,
            TIR_SLIP,
            "",
            "",
        )?;
        Ok(())
    }

    /// The whole curve, not only its nominal point: combined slips at 0.25 … 2 × FNOMIN give
    /// finite forces within the friction band and aligning moments of a road tyre's trail.
    fn check_curves(&self) -> Result<(), TirError> {
        let c = &self.c;
        let slips = [-1.0, -0.3, -0.1, -0.02, 0.0, 0.02, 0.1, 0.3, 1.0];
        for load in [0.25, 0.5, 1.0, 1.5, 2.0] {
            let fz = load * c.FNOMIN;
            for kappa in slips {
                for tan_alpha in slips {
                    let slip = SlipState {
                        vx: 10.0,
                        slip_ratio: kappa,
                        tan_slip_angle: tan_alpha,
                    };
                    let f = self.forces(&slip, fz, 1.0);
                    let ratio = libm::hypot(f.longitudinal, f.lateral) / fz;
                    let arm = f.aligning_moment.abs() / (fz * c.UNLOADED_RADIUS);
                    if arm.is_nan() || arm > 1.0 {
                        return Err(TirError {
                            line: None,
                            message: format!(
                                "at F_z = {} N, κ = {kappa}, tan α = {tan_alpha} the coefficients give an aligning moment of {} × F_z × UNLOADED_RADIUS (a road tyre's trail is a fraction of its radius): check the [ALIGNING_COEFFICIENTS]",
                                short(fz),
                                short(arm)
                            ),
                        });
                    }
                    if ratio.is_nan() || ratio > TIR_FRICTION.1 {
                        return Err(TirError {
                            line: None,
                            message: format!(
                                "at F_z = {} N, κ = {kappa}, tan α = {tan_alpha} the coefficients give a force of {} × F_z (a road tyre stays below {}): check the [LONGITUDINAL_COEFFICIENTS] and [LATERAL_COEFFICIENTS]",
                                short(fz),
                                short(ratio),
                                short(TIR_FRICTION.1)
                            ),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Effective rolling radius at the nominal load, r_e ≈ R0 − δ/3 with the deflection
    /// δ = FNOMIN/VERTICAL_STIFFNESS (Pacejka 2006 §8.2 for radial tyres); R0 without stiffness.
    pub fn default_rolling_radius(&self) -> f64 {
        let c = &self.c;
        if c.VERTICAL_STIFFNESS > 0.0 {
            c.UNLOADED_RADIUS - c.FNOMIN / (3.0 * c.VERTICAL_STIFFNESS)
        } else {
            c.UNLOADED_RADIUS
        }
    }

    /// The peak factors over the load, (|D_x|/F_z, |D_y|/F_z), at load `fz` on the file's
    /// surface: what the curves would reach with C ≥ 1 and no shifts.
    pub fn peak_factors(&self, fz: f64) -> (f64, f64) {
        let l = self.load(fz, 1.0);
        ((l.dx / fz).abs(), (l.dy / fz).abs())
    }

    /// The realised peak friction (μ_x, μ_y) of pure slip at load `fz` on the file's surface:
    /// the maximum of |F|/F_z over the whole slip curve ([`super::curve`]), from the table of
    /// realised peaks over the peak factors. Allocation-free: the traction limit calls it on
    /// the hot path.
    pub fn peak_friction_xy(&self, fz: f64) -> (f64, f64) {
        let (dx, dy) = self.peak_factors(fz);
        let r = fz / self.c.FNOMIN;
        let t = &PEAK_TABLE_LOADS;
        let n = t.len();
        let (rx, ry) = if r <= t[0] {
            self.peak_ratio[0]
        } else if r >= t[n - 1] {
            self.peak_ratio[n - 1]
        } else {
            let k = t.iter().position(|&x| x > r).unwrap_or(n - 1);
            let w = (r - t[k - 1]) / (t[k] - t[k - 1]);
            let (a, b) = (self.peak_ratio[k - 1], self.peak_ratio[k]);
            (a.0 + w * (b.0 - a.0), a.1 + w * (b.1 - a.1))
        };
        (rx * dx, ry * dy)
    }

    /// The load-dependent factors at load `fz` and road friction `mu` (4.E1–4.E30, γ = 0).
    fn load<T: Scalar>(&self, fz: T, mu: f64) -> Load<T> {
        let c = &self.c;
        let fz0 = c.FNOMIN * c.LFZO;
        let dfz = (fz - fz0) / fz0;
        Load {
            fz,
            dfz,
            fz0,
            kx: fz * lin(c.PKX1, c.PKX2, dfz) * (dfz * c.PKX3).exp() * c.LKX,
            cx: c.PCX1 * c.LCX,
            dx: lin(c.PDX1, c.PDX2, dfz) * fz * (c.LMUX * mu),
            ex: quad(c.PEX1, c.PEX2, c.PEX3, dfz) * c.LEX,
            shx: lin(c.PHX1, c.PHX2, dfz) * c.LHX,
            svx: fz * lin(c.PVX1, c.PVX2, dfz) * (c.LVX * c.LMUX * mu),
            // sin(2 atan x) = 2x/(1 + x²).
            ky: {
                let x = fz / (c.PKY2 * fz0);
                x * 2.0 / (x * x + 1.0) * (c.PKY1 * fz0 * c.LKY)
            },
            cy: c.PCY1 * c.LCY,
            dy: lin(c.PDY1, c.PDY2, dfz) * fz * (c.LMUY * mu),
            ey: lin(c.PEY1, c.PEY2, dfz) * c.LEY,
            shy: lin(c.PHY1, c.PHY2, dfz) * c.LHY,
            svy: fz * lin(c.PVY1, c.PVY2, dfz) * (c.LVY * c.LMUY * mu),
        }
    }

    /// D_x sin(C_x atan(B_x x − E_x(B_x x − atan(B_x x)))) at shifted slip x (4.E9–4.E18).
    #[inline]
    fn fx0_core<T: Scalar>(&self, l: &Load<T>, x: T) -> T {
        let ex = (l.ex * (1.0 - self.c.PEX4 * x.signum())).min(T::of(1.0));
        let bxx = l.kx / (l.dx * l.cx) * x;
        l.dx * ((bxx - ex * (bxx - bxx.atan())).atan() * l.cx).sin()
    }

    /// D_y sin(C_y atan(B_y x − E_y(B_y x − atan(B_y x)))) at shifted slip x (4.E19–4.E30).
    #[inline]
    fn fy0_core<T: Scalar>(&self, l: &Load<T>, x: T) -> T {
        let ey = (l.ey * (1.0 - self.c.PEY3 * x.signum())).min(T::of(1.0));
        let byx = l.ky / (l.dy * l.cy) * x;
        l.dy * ((byx - ey * (byx - byx.atan())).atan() * l.cy).sin()
    }

    /// The longitudinal force as a function of the slip alone at load `fz`, slip α* = `alpha`
    /// and road `mu` ([`LongitudinalCurve`]): the load's factors computed once.
    pub fn longitudinal_curve(&self, alpha: f64, fz: f64, mu: f64) -> LongitudinalCurve {
        let c = &self.c;
        let l = self.load(fz, mu);
        let combined = match self.combination {
            Combination::Uncombined => Curve::Pure,
            Combination::Weighting => Curve::Weighted {
                b1: c.RBX1 * c.LXAL,
                b2: c.RBX2,
                c: c.RCX1,
                e: lin(c.REX1, c.REX2, l.dfz).min(1.0),
                shift: c.RHX1,
            },
            Combination::FrictionEllipse => Curve::Ellipse {
                alpha_shifted: alpha + l.shy,
            },
        };
        LongitudinalCurve {
            kx: l.kx,
            cx: l.cx,
            dx: l.dx,
            ex: l.ex,
            pex4: c.PEX4,
            shx: l.shx,
            svx: l.svx,
            alpha,
            combined,
        }
    }

    /// The longitudinal force alone, as [`MagicFormula::evaluate`] gives it: what a
    /// quasi-static wheel's torque balance iterates on (`wheel_slip.rs`).
    pub fn longitudinal<T: Scalar>(&self, kappa: T, alpha: T, fz: T, mu: f64) -> T {
        self.fx(&self.load(fz, mu), kappa, alpha)
    }

    /// F_x at the load's factors `l`, slip κ and α*: pure (4.E9–4.E18), weighted by G_xα
    /// (4.E50–4.E57) or on the friction ellipse of the resultant slip.
    fn fx<T: Scalar>(&self, l: &Load<T>, kappa: T, alpha: T) -> T {
        let c = &self.c;
        match self.combination {
            Combination::Uncombined => self.fx0_core(l, kappa + l.shx) + l.svx,
            Combination::Weighting => {
                let fx0 = self.fx0_core(l, kappa + l.shx) + l.svx;
                let shxa = T::of(c.RHX1);
                let bxa = cos_atan(kappa * c.RBX2) * (c.RBX1 * c.LXAL);
                let exa = lin(c.REX1, c.REX2, l.dfz).min(T::of(1.0));
                fx0 * weight(bxa, c.RCX1, exa, alpha + shxa) / weight(bxa, c.RCX1, exa, shxa)
            }
            Combination::FrictionEllipse => {
                let k_s = kappa + l.shx;
                let a_s = alpha + l.shy;
                if k_s.re() == 0.0 && a_s.re() == 0.0 {
                    // No resultant slip: the force is the vertical shift, and its slope the
                    // pure-slip stiffness along the slip (|ρ| has no derivative here).
                    l.svx + k_s * (l.kx)
                } else {
                    let rho = (k_s * k_s + a_s * a_s).sqrt();
                    k_s.abs() / rho * self.fx0_core(l, rho.copysign(k_s.signum())) + l.svx
                }
            }
        }
    }

    /// Forces and moment in the MF convention: slip κ, α* = tan α_MF, load F_z, road μ.
    pub fn evaluate<T: Scalar>(&self, kappa: T, alpha: T, fz: T, mu: f64) -> TyreForces<T> {
        let c = &self.c;
        let l = self.load(fz, mu);
        let zero = T::of(0.0);
        let fx = self.fx(&l, kappa, alpha);
        let (fy, fy0, svyk) = match self.combination {
            Combination::Uncombined => {
                let fy0 = self.fy0_core(&l, alpha + l.shy) + l.svy;
                (fy0, fy0, zero)
            }
            Combination::Weighting => {
                let fy0 = self.fy0_core(&l, alpha + l.shy) + l.svy;
                // 4.E58–4.E67: G_yκ and S_Vyκ.
                let mu_y = l.dy / fz;
                let dvyk = mu_y * fz * lin(c.RVY1, c.RVY2, l.dfz) * cos_atan(alpha * c.RVY4);
                let svyk = dvyk * ((kappa * c.RVY6).atan() * c.RVY5).sin() * c.LVYKA;
                let shyk = lin(c.RHY1, c.RHY2, l.dfz);
                let byk = cos_atan((alpha - c.RBY3) * c.RBY2) * (c.RBY1 * c.LYKA);
                let eyk = lin(c.REY1, c.REY2, l.dfz).min(T::of(1.0));
                let fy = fy0 * weight(byk, c.RCY1, eyk, kappa + shyk)
                    / weight(byk, c.RCY1, eyk, shyk)
                    + svyk;
                (fy, fy0, svyk)
            }
            Combination::FrictionEllipse => {
                let k_s = kappa + l.shx;
                let a_s = alpha + l.shy;
                let fy = if k_s.re() == 0.0 && a_s.re() == 0.0 {
                    l.svy + a_s * (l.ky)
                } else {
                    let rho = (k_s * k_s + a_s * a_s).sqrt();
                    a_s.abs() / rho * self.fy0_core(&l, rho.copysign(a_s.signum())) + l.svy
                };
                (fy, fy, zero)
            }
        };
        TyreForces {
            longitudinal: fx,
            lateral: fy,
            aligning_moment: self.mz(&l, kappa, alpha, fx, fy, fy0, svyk, mu),
        }
    }

    /// Aligning moment (4.E31–4.E49 pure, 4.E71–4.E78 combined), γ = 0.
    #[allow(clippy::too_many_arguments)]
    fn mz<T: Scalar>(
        &self,
        l: &Load<T>,
        kappa: T,
        alpha: T,
        fx: T,
        fy: T,
        fy0: T,
        svyk: T,
        mu: f64,
    ) -> T {
        let c = &self.c;
        let (fz, dfz, r0) = (l.fz, l.dfz, c.UNLOADED_RADIUS);
        let cos_a = cos_atan(alpha);
        let lmuy = c.LMUY * mu;
        let alpha_t = alpha + lin(c.QHZ1, c.QHZ2, dfz);
        let alpha_r = alpha + l.shy + l.svy / l.ky;
        let bt = quad(c.QBZ1, c.QBZ2, c.QBZ3, dfz) * (c.LKY / lmuy);
        let ct = c.QCZ1;
        let dt = fz * lin(c.QDZ1, c.QDZ2, dfz) * (c.LTR * r0 / l.fz0);
        let et = (quad(c.QEZ1, c.QEZ2, c.QEZ3, dfz)
            * ((bt * alpha_t * ct).atan() * (c.QEZ4 * FRAC_2_PI) + 1.0))
            .min(T::of(1.0));
        let br = l.ky / l.dy * c.QBZ10 + c.QBZ9 * c.LKY / lmuy;
        let dr = fz * lin(c.QDZ6, c.QDZ7, dfz) * (r0 * c.LRES * lmuy) * cos_a;
        let trail = |a: T| -> T {
            let ba = bt * a;
            dt * ((ba - et * (ba - ba.atan())).atan() * ct).cos() * cos_a
        };
        let residual = |a: T| dr * cos_atan(br * a);
        match self.combination {
            Combination::Uncombined => -trail(alpha_t) * fy0 + residual(alpha_r),
            _ => {
                let r = l.kx / l.ky;
                // α_eq = atan(√(α² + r²κ²))·sgn α (4.E77–4.E78); at α = κ = 0 it is α.
                let eq = |a: T| -> T {
                    if a.re() == 0.0 && kappa.re() == 0.0 {
                        a
                    } else {
                        (a * a + r * r * kappa * kappa)
                            .sqrt()
                            .atan()
                            .copysign(a.signum())
                    }
                };
                let s = lin(c.SSZ1, c.SSZ2, fy / l.fz0) * (r0 * c.LS);
                -trail(eq(alpha_t)) * (fy - svyk) + residual(eq(alpha_r)) + s * fx
            }
        }
    }
}

/// One tyre's longitudinal force F_x(κ) at a fixed load, slip angle and road
/// ([`MagicFormula::longitudinal_curve`]; 4.E9–4.E18 and 4.E50–4.E57 of
/// [`MagicFormula::evaluate`]).
#[derive(Debug, Clone, Copy)]
pub struct LongitudinalCurve {
    kx: f64,
    cx: f64,
    dx: f64,
    ex: f64,
    pex4: f64,
    shx: f64,
    svx: f64,
    alpha: f64,
    combined: Curve,
}

/// How a [`LongitudinalCurve`] combines with the slip angle.
#[derive(Debug, Clone, Copy)]
enum Curve {
    /// No combination: F_x0.
    Pure,
    /// The weighting function G_xα: B_xα = b1 cos(atan(b2 κ)), C_xα = c, E_xα = e, S_Hxα.
    Weighted {
        b1: f64,
        b2: f64,
        c: f64,
        e: f64,
        shift: f64,
    },
    /// The friction ellipse (the scaling of [`MagicFormula::evaluate`]) at the shifted slip
    /// angle α* + S_Hy.
    Ellipse { alpha_shifted: f64 },
}

impl LongitudinalCurve {
    /// F_x at slip `kappa` \[N\], in any number type (a dual number for its slope).
    pub fn at<D: Scalar>(&self, kappa: D) -> D {
        let x = kappa + self.shx;
        match self.combined {
            Curve::Pure => self.core(x) + self.svx,
            Curve::Weighted {
                b1,
                b2,
                c,
                e,
                shift,
            } => {
                let fx0 = self.core(x) + self.svx;
                let b = cos_atan(kappa * b2) * b1;
                let g = |y: f64| weight(b, c, D::of(e), D::of(y));
                if shift == 0.0 {
                    // G_xα's denominator is cos(C atan 0) = 1.
                    fx0 * g(self.alpha)
                } else {
                    fx0 * g(self.alpha + shift) / g(shift)
                }
            }
            Curve::Ellipse { alpha_shifted: a } => {
                // As the whole formula has it: F_x = |κ_s|/ρ · F_x0(ρ sgn κ_s) + S_Vx, and at
                // no resultant slip S_Vx + K_x κ_s.
                if x.re() == 0.0 && a == 0.0 {
                    return x * self.kx + self.svx;
                }
                let rho = (x * x + a * a).sqrt();
                x.abs() / rho * self.core(rho.copysign(x.signum())) + self.svx
            }
        }
    }

    /// D_x sin(C_x atan(B_x x − E_x(B_x x − atan(B_x x)))) at shifted slip x
    /// (`MagicFormula::fx0_core`, the same operations).
    #[inline]
    fn core<D: Scalar>(&self, x: D) -> D {
        let ex = D::of(((1.0 - self.pex4 * x.signum()) * self.ex).min(1.0));
        let bxx = x * (self.kx / (self.dx * self.cx));
        ((bxx - ex * (bxx - bxx.atan())).atan() * self.cx).sin() * self.dx
    }
}

/// cos(C atan(B x − E(B x − atan(B x)))), the weighting functions' shape (4.E53, 4.E61).
#[inline]
fn weight<T: Scalar>(b: T, c: f64, e: T, x: T) -> T {
    let bx = b * x;
    ((bx - e * (bx - bx.atan())).atan() * c).cos()
}

/// cos(atan(x)) = 1/√(1 + x²).
#[inline]
fn cos_atan<T: Scalar>(x: T) -> T {
    T::of(1.0) / (x * x + 1.0).sqrt()
}

impl TyreModel for MagicFormula {
    #[inline]
    fn forces<T: Scalar>(&self, slip: &SlipState<T>, fz: T, friction_scale: f64) -> TyreForces<T> {
        let f = self.evaluate(slip.slip_ratio, -slip.tan_slip_angle, fz, friction_scale);
        if slip.vx < 0.0 {
            // Rolling backwards: the trail lies ahead of the contact (sgn V_x in 4.E42).
            TyreForces {
                aligning_moment: -f.aligning_moment,
                ..f
            }
        } else {
            f
        }
    }

    #[inline]
    fn longitudinal<T: Scalar>(&self, slip: &SlipState<T>, fz: T, friction_scale: f64) -> T {
        self.longitudinal(slip.slip_ratio, -slip.tan_slip_angle, fz, friction_scale)
    }

    fn longitudinal_stiffness(&self, fz: f64) -> f64 {
        self.load(fz, 1.0).kx
    }

    fn cornering_stiffness(&self, fz: f64) -> f64 {
        self.load(fz, 1.0).ky.abs()
    }

    /// The realised peaks over the whole slip curves ([`MagicFormula::peak_friction_xy`]).
    fn peak_friction(&self, fz: f64) -> (f64, f64) {
        self.peak_friction_xy(fz)
    }
}
