//! Wheel kinematics and tyre forces: from the pose and motion of the chain to the force on
//! every tyre and the resultant on every unit (model.md §4.2, §4.3 and §4.6).
//!
//! For each wheel w on unit i with road-wheel angle δ_w: contact p_w = pivot + offset·(−sin δ,
//! cos δ) in the unit frame; contact velocity V_w in the wheel frame R(ψ_i + δ_w)ᵀ V_w gives
//! the slip state; the tyre model gives (F_long, F_lat); F_w = R(ψ_i + δ_w)(F_long, F_lat).

use crate::chain::{cross, Motion, Pose, Vec2, MAX_UNITS};
use crate::dynamics::UnitLoad;
use crate::tyre::{SlipState, Tyre, TyreForces, TyreModel};
use crate::vehicle::Combination;

/// Per-wheel state of the last evaluation, kept for recording.
#[derive(Debug, Clone, Copy, Default)]
pub struct WheelState {
    /// Road-wheel angle \[rad\].
    pub steer: f64,
    /// Contact point relative to C0, tractor frame \[m\].
    pub contact: Vec2,
    /// Slip state (wheel frame).
    pub slip: SlipState,
    /// Vertical load \[N\].
    pub fz: f64,
    /// Tyre forces (wheel frame).
    pub forces: TyreForces,
}

/// Wheel data laid out for the hot loop, and the per-wheel results.
#[derive(Debug, Clone)]
pub struct WheelForces {
    unit: Vec<usize>,
    pivot: Vec<Vec2>,
    offset: Vec<f64>,
    tyre: Vec<Tyre>,
    /// Results of the last [`WheelForces::evaluate`], one per wheel.
    pub state: Vec<WheelState>,
}

impl WheelForces {
    /// Workspace for the wheels of a combination.
    pub fn new(c: &Combination) -> Self {
        WheelForces {
            unit: c.wheels.iter().map(|w| w.unit).collect(),
            pivot: c.wheels.iter().map(|w| w.pivot).collect(),
            offset: c.wheels.iter().map(|w| w.lateral_offset).collect(),
            tyre: c.wheels.iter().map(|w| c.axle_of(w).tyre.clone()).collect(),
            state: vec![WheelState::default(); c.wheels.len()],
        }
    }

    /// Number of wheels.
    pub fn len(&self) -> usize {
        self.unit.len()
    }

    /// Whether there are no wheels.
    pub fn is_empty(&self) -> bool {
        self.unit.is_empty()
    }

    /// Evaluates every tyre and sums per unit. `steer`, `fz` and `demand` hold per wheel the
    /// road-wheel angle \[rad\], vertical load \[N\] and longitudinal force demand \[N\].
    /// Wheels come in mirror pairs; each pair is summed before it is added to its unit.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &mut self,
        pose: &Pose,
        motion: &Motion,
        steer: &[f64],
        fz: &[f64],
        demand: &[f64],
        friction_scale: f64,
        loads: &mut [UnitLoad; MAX_UNITS],
    ) {
        *loads = [UnitLoad::default(); MAX_UNITS];
        let n = self.len();
        let mut w = 0;
        while w + 1 < n {
            let a = self.wheel(w, pose, motion, steer[w], fz[w], demand[w], friction_scale);
            let b = self.wheel(
                w + 1,
                pose,
                motion,
                steer[w + 1],
                fz[w + 1],
                demand[w + 1],
                friction_scale,
            );
            let l = &mut loads[self.unit[w]];
            l.force[0] += a.0[0] + b.0[0];
            l.force[1] += a.0[1] + b.0[1];
            l.moment += a.1 + b.1;
            w += 2;
        }
        if w < n {
            let a = self.wheel(w, pose, motion, steer[w], fz[w], demand[w], friction_scale);
            let l = &mut loads[self.unit[w]];
            l.force[0] += a.0[0];
            l.force[1] += a.0[1];
            l.moment += a.1;
        }
    }

    /// One wheel: returns its force (tractor frame) and moment about C0.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn wheel(
        &mut self,
        w: usize,
        pose: &Pose,
        motion: &Motion,
        delta: f64,
        fz: f64,
        demand: f64,
        friction_scale: f64,
    ) -> (Vec2, f64) {
        let i = self.unit[w];
        let (sd, cd) = if delta == 0.0 {
            (0.0, 1.0)
        } else {
            delta.sin_cos()
        };
        let rho = pose.point(i, contact_point(self.pivot[w], self.offset[w], sd, cd));
        let v = motion.point_velocity(pose, i, rho);
        let heading = wheel_heading(pose, i, sd, cd);
        let [vx, vy] = rotate_into(heading, v);
        let slip = SlipState::from_velocity(vx, vy, demand);
        let f = self.tyre[w].forces(&slip, fz, friction_scale);
        let force = rotate_out(heading, [f.longitudinal, f.lateral]);
        self.state[w] = WheelState {
            steer: delta,
            contact: rho,
            slip,
            fz,
            forces: f,
        };
        (force, cross(rho, force) + f.aligning_moment)
    }
}

/// Contact point in the unit frame: pivot + offset·(−sin δ, cos δ), given (sin δ, cos δ).
#[inline]
pub fn contact_point(pivot: Vec2, offset: f64, sin_delta: f64, cos_delta: f64) -> Vec2 {
    [pivot[0] - offset * sin_delta, pivot[1] + offset * cos_delta]
}

/// (cos, sin) of the wheel heading ψ_i + δ in the tractor frame.
#[inline]
pub fn wheel_heading(pose: &Pose, i: usize, sin_delta: f64, cos_delta: f64) -> Vec2 {
    [
        pose.cos[i] * cos_delta - pose.sin[i] * sin_delta,
        pose.sin[i] * cos_delta + pose.cos[i] * sin_delta,
    ]
}

/// A tractor-frame vector in the wheel frame whose heading is (cos, sin).
#[inline]
pub fn rotate_into(heading: Vec2, v: Vec2) -> Vec2 {
    let [c, s] = heading;
    [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
}

/// A wheel-frame vector in the tractor frame.
#[inline]
pub fn rotate_out(heading: Vec2, f: Vec2) -> Vec2 {
    let [c, s] = heading;
    [c * f[0] - s * f[1], s * f[0] + c * f[1]]
}
