//! Tyre force models behind one trait, [`TyreModel`]: the slip state of the contact patch and
//! its vertical load in, forces in the wheel frame out. The longitudinal force of this issue
//! is a demand from the speed controller that the tyre realises within its friction limit;
//! wheel-spin slip arrives with the force-model issue and plugs in through [`SlipState`].

mod linear;

pub use linear::LinearTyre;

/// Kinematic state of one contact patch, in the wheel frame (x along the wheel heading,
/// y to its left).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SlipState {
    /// Contact-point velocity along the wheel heading \[m/s\].
    pub vx: f64,
    /// Contact-point velocity across the wheel, to the left \[m/s\].
    pub vy: f64,
    /// Slip angle α = atan2(−vy, |vx|) \[rad\]; positive α gives a force to the left.
    pub slip_angle: f64,
    /// Longitudinal force asked of the tyre by the driveline \[N\] (forward positive).
    pub longitudinal_demand: f64,
}

impl SlipState {
    /// Slip state from a contact velocity in the wheel frame.
    pub fn from_velocity(vx: f64, vy: f64, longitudinal_demand: f64) -> Self {
        SlipState {
            vx,
            vy,
            slip_angle: (-vy).atan2(vx.abs()),
            longitudinal_demand,
        }
    }
}

/// Forces of the road on the tyre, in the wheel frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TyreForces {
    /// Longitudinal force, forward positive \[N\] (the paper's −X).
    pub longitudinal: f64,
    /// Lateral force, to the left \[N\] (the paper's Y).
    pub lateral: f64,
    /// Aligning moment about the vertical axis \[N·m\].
    pub aligning_moment: f64,
}

/// A tyre force model.
pub trait TyreModel {
    /// Forces for slip state `slip`, vertical load `fz` \[N\] and road friction scale
    /// `friction_scale` (1 = the tyre's reference road). Must not allocate.
    fn forces(&self, slip: &SlipState, fz: f64, friction_scale: f64) -> TyreForces;
}

/// The tyre models a vehicle file can name (enum dispatch keeps the hot path inlinable).
#[derive(Debug, Clone, PartialEq)]
pub enum Tyre {
    /// Linear, friction-limited.
    Linear(LinearTyre),
}

impl TyreModel for Tyre {
    #[inline]
    fn forces(&self, slip: &SlipState, fz: f64, friction_scale: f64) -> TyreForces {
        match self {
            Tyre::Linear(t) => t.forces(slip, fz, friction_scale),
        }
    }
}
