//! Tyre force models behind one trait, [`TyreModel`]: the slip of the contact patch and its
//! vertical load in, forces in the wheel frame out.
//!
//! Conventions (ISO 8855 axes: x along the wheel heading, y to its left, z up):
//! - longitudinal slip κ = −V_sx/|V_x|, V_sx = V_x − Ω·r_e (positive when driving);
//! - slip angle α with tan α = −V_y/|V_x|: positive α gives a force to the left.
//!
//! With tyre relaxation (`crate::drive`) κ and tan α are the deflection-based transient slips,
//! defined at a standstill too. Every model is odd in α for a tyre that is its own mirror image;
//! a measured tyre is mirrored for the other side of the vehicle by [`Tyre::forces_on_side`].

pub mod batch;
mod brush;
pub mod curve;
pub mod inspect;
mod linear;
pub mod magic_formula;
pub mod magic_formula_x4;
pub mod tir;

pub use brush::BrushTyre;
pub use linear::{LinearFriction, LinearTyre};
pub use magic_formula::MagicFormula;

use crate::scalar::Scalar;

/// Slip state of one contact patch (wheel frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipState<T = f64> {
    /// Forward speed of the contact point along the wheel heading \[m/s\] (its sign says
    /// whether the wheel rolls forward).
    pub vx: T,
    /// Longitudinal slip κ \[-\].
    pub slip_ratio: T,
    /// tan α, the tangent of the slip angle \[-\]; the Magic Formula's α* (Pacejka 2012 eq. 4.E3).
    pub tan_slip_angle: T,
}

impl<T: Scalar> Default for SlipState<T> {
    fn default() -> Self {
        SlipState {
            vx: T::of(0.0),
            slip_ratio: T::of(0.0),
            tan_slip_angle: T::of(0.0),
        }
    }
}

impl<T: Scalar> SlipState<T> {
    /// Steady-state slips from contact velocities (vx, vy) and the wheel's circumferential
    /// speed Ω·r_e, with |V_x| bounded below by `v_low` \[m/s\].
    pub fn steady(vx: T, vy: T, rolling_speed: T, v_low: f64) -> Self {
        let den = vx.abs().max(T::of(v_low));
        SlipState {
            vx,
            slip_ratio: (rolling_speed - vx) / den,
            tan_slip_angle: -vy / den,
        }
    }

    /// Slip angle α \[rad\].
    pub fn slip_angle(&self) -> T {
        self.tan_slip_angle.atan()
    }
}

/// Forces of the road on the tyre, in the wheel frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreForces<T = f64> {
    /// Longitudinal force, forward positive \[N\] (the paper's −X).
    pub longitudinal: T,
    /// Lateral force, to the left \[N\] (the paper's Y).
    pub lateral: T,
    /// Aligning moment about the vertical axis, anticlockwise seen from above \[N·m\].
    pub aligning_moment: T,
}

impl<T: Scalar> Default for TyreForces<T> {
    fn default() -> Self {
        TyreForces {
            longitudinal: T::of(0.0),
            lateral: T::of(0.0),
            aligning_moment: T::of(0.0),
        }
    }
}

/// A tyre force model.
pub trait TyreModel {
    /// Forces for slip state `slip`, vertical load `fz` \[N\] (≤ 0: no contact, no force) and
    /// road friction scale `friction_scale` (1 = the dry road, μ 0.8, on which the tyre realises
    /// its `friction_coefficient`; the scale is μ / 0.8). Must not allocate.
    fn forces<T: Scalar>(&self, slip: &SlipState<T>, fz: T, friction_scale: f64) -> TyreForces<T>;

    /// The longitudinal force of [`TyreModel::forces`] alone \[N\] (a model may skip the
    /// rest). Must not allocate.
    #[inline]
    fn longitudinal<T: Scalar>(&self, slip: &SlipState<T>, fz: T, friction_scale: f64) -> T {
        self.forces(slip, fz, friction_scale).longitudinal
    }

    /// Longitudinal slip stiffness ∂F_x/∂κ at zero slip and load `fz` \[N\].
    fn longitudinal_stiffness(&self, fz: f64) -> f64;

    /// Cornering stiffness ∂F_y/∂α at zero slip and load `fz` \[N/rad\] (positive).
    fn cornering_stiffness(&self, fz: f64) -> f64;

    /// Realised peak friction coefficients (longitudinal, lateral), max |F|/F_z over the whole
    /// pure-slip curves ([`curve`]), at load `fz` on the dry road (friction scale 1) \[-\].
    fn peak_friction(&self, fz: f64) -> (f64, f64);
}

/// The tyre models a vehicle file can name (enum dispatch keeps the hot path inlinable).
#[derive(Debug, Clone, PartialEq)]
pub enum Tyre {
    /// Linear, friction-limited.
    Linear(LinearTyre),
    /// Brush (Fiala) with combined slip.
    Brush(BrushTyre),
    /// Pacejka Magic Formula 5.2 from a `.tir` file (boxed: it carries ~120 coefficients).
    MagicFormula(Box<MagicFormula>),
}

impl Tyre {
    /// Forces of the tyre fitted on side `left` (true) or right. A tyre is described as
    /// mounted on the left; on the right it is its mirror image: F_y(α) → −F_y(−α),
    /// M_z(α) → −M_z(−α) (MF-Tyre's TYRESIDE convention). Models that are odd in α give the
    /// same result either way.
    #[inline]
    pub fn forces_on_side<T: Scalar>(
        &self,
        left: bool,
        slip: &SlipState<T>,
        fz: T,
        friction_scale: f64,
    ) -> TyreForces<T> {
        if left {
            self.forces(slip, fz, friction_scale)
        } else {
            let f = self.forces(&mirrored(slip), fz, friction_scale);
            TyreForces {
                longitudinal: f.longitudinal,
                lateral: -f.lateral,
                aligning_moment: -f.aligning_moment,
            }
        }
    }

    /// The longitudinal force of [`Tyre::forces_on_side`] alone \[N\].
    #[inline]
    pub fn longitudinal_on_side<T: Scalar>(
        &self,
        left: bool,
        slip: &SlipState<T>,
        fz: T,
        friction_scale: f64,
    ) -> T {
        if left {
            self.longitudinal(slip, fz, friction_scale)
        } else {
            self.longitudinal(&mirrored(slip), fz, friction_scale)
        }
    }
}

/// The slip a right-hand tyre's left-hand description sees: α → −α.
#[inline]
fn mirrored<T: Scalar>(slip: &SlipState<T>) -> SlipState<T> {
    SlipState {
        tan_slip_angle: -slip.tan_slip_angle,
        ..*slip
    }
}

impl TyreModel for Tyre {
    #[inline]
    fn forces<T: Scalar>(&self, slip: &SlipState<T>, fz: T, friction_scale: f64) -> TyreForces<T> {
        if fz <= 0.0 {
            return TyreForces::default();
        }
        match self {
            Tyre::Linear(t) => t.forces(slip, fz, friction_scale),
            Tyre::Brush(t) => t.forces(slip, fz, friction_scale),
            Tyre::MagicFormula(t) => t.forces(slip, fz, friction_scale),
        }
    }

    #[inline]
    fn longitudinal<T: Scalar>(&self, slip: &SlipState<T>, fz: T, friction_scale: f64) -> T {
        if fz <= 0.0 {
            return T::of(0.0);
        }
        match self {
            Tyre::Linear(t) => t.longitudinal(slip, fz, friction_scale),
            Tyre::Brush(t) => t.longitudinal(slip, fz, friction_scale),
            Tyre::MagicFormula(t) => TyreModel::longitudinal(&**t, slip, fz, friction_scale),
        }
    }

    fn longitudinal_stiffness(&self, fz: f64) -> f64 {
        match self {
            Tyre::Linear(t) => t.longitudinal_stiffness(fz),
            Tyre::Brush(t) => t.longitudinal_stiffness(fz),
            Tyre::MagicFormula(t) => t.longitudinal_stiffness(fz),
        }
    }

    fn cornering_stiffness(&self, fz: f64) -> f64 {
        match self {
            Tyre::Linear(t) => t.cornering_stiffness(fz),
            Tyre::Brush(t) => t.cornering_stiffness(fz),
            Tyre::MagicFormula(t) => t.cornering_stiffness(fz),
        }
    }

    fn peak_friction(&self, fz: f64) -> (f64, f64) {
        match self {
            Tyre::Linear(t) => t.peak_friction(fz),
            Tyre::Brush(t) => t.peak_friction(fz),
            Tyre::MagicFormula(t) => t.peak_friction(fz),
        }
    }
}
