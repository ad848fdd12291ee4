//! Wheel kinematics and tyre forces: from the pose and motion of the chain to the force on
//! every tyre and the resultant on every unit (docs/model.md, Kinematics, Equations of motion).
//!
//! For each wheel w on unit i with road-wheel angle δ_w: contact p_w = pivot + offset·(−sin δ,
//! cos δ) in the unit frame; contact velocity V_w in the wheel frame R(ψ_i + δ_w)ᵀ V_w gives
//! the slip state; the tyre model gives (F_long, F_lat); F_w = R(ψ_i + δ_w)(F_long, F_lat).

use crate::chain::{cross, zero, Motion, Pose, Vec2, MAX_UNITS, V2};
use crate::dynamics::UnitLoad;
use crate::scalar::Scalar;
use crate::tyre::batch::{LaneInput, TyreBatches};
use crate::tyre::magic_formula::LongitudinalCurve;
use crate::tyre::{SlipState, Tyre, TyreForces, TyreModel};
use crate::vehicle::{Combination, Side};

/// Speed below which slips without relaxation are referred to this speed instead of |V_x|
/// \[m/s\] (only used with a relaxation length of 0).
pub const LOW_SPEED: f64 = 0.5;

/// Damping time of the tyre's deflection at standstill \[s\] (Pacejka 2006 §8.6, low-speed
/// damping): below [`LOW_SPEED`] the slips read u/σ + τ(V) u̇/σ with τ fading linearly from
/// this at rest to 0 at [`LOW_SPEED`]. The relaxation model's own damping vanishes with |V_x|,
/// so without it a braked combination at rest rings on its tyres' stiffness and creeps.
pub const STANDSTILL_DAMPING: f64 = 0.02;

/// The low-speed damping time at forward speed `vx` \[s\].
#[inline]
fn standstill_damping<T: Scalar>(vx: T) -> T {
    let fade = T::of(1.0) - vx.abs() * (1.0 / LOW_SPEED);
    if fade > 0.0 {
        fade * STANDSTILL_DAMPING
    } else {
        T::of(0.0)
    }
}

/// Per-wheel state of the last evaluation, kept for recording and load transfer.
#[derive(Debug, Clone, Copy)]
pub struct WheelState<T = f64> {
    /// Road-wheel angle \[rad\].
    pub steer: T,
    /// Contact point relative to C0, tractor frame \[m\].
    pub contact: V2<T>,
    /// Slip state (wheel frame).
    pub slip: SlipState<T>,
    /// Vertical load \[N\].
    pub fz: T,
    /// Tyre forces (wheel frame).
    pub forces: TyreForces<T>,
    /// Lateral tyre force in the frame of the wheel's unit \[N\].
    pub unit_lateral: T,
}

impl<T: Scalar> Default for WheelState<T> {
    fn default() -> Self {
        WheelState {
            steer: T::of(0.0),
            contact: zero(),
            slip: SlipState::default(),
            fz: T::of(0.0),
            forces: TyreForces::default(),
            unit_lateral: T::of(0.0),
        }
    }
}

/// One wheel's tyre forces as a straight line in its load: through its forces at load `fz`
/// with their slopes ∂/∂F_z (`WheelForces::linearise_load_correction`).
#[derive(Debug, Clone, Copy, Default)]
struct LoadLine {
    /// The load of the first pass \[N\].
    fz: f64,
    /// The wheel's forces there (wheel frame) \[N, N·m\].
    forces: TyreForces<f64>,
    /// Their slopes in the wheel's load \[N/N, N·m/N\].
    slope: TyreForces<f64>,
    /// Whether the slopes are finite (a tyre whose coefficients overflow the derivative but
    /// not the value is evaluated again instead).
    finite: bool,
}

impl LoadLine {
    /// The forces at load `fz` \[N\].
    #[inline]
    fn at(&self, fz: f64) -> TyreForces<f64> {
        let dfz = fz - self.fz;
        TyreForces {
            longitudinal: self.forces.longitudinal + self.slope.longitudinal * dfz,
            lateral: self.forces.lateral + self.slope.lateral * dfz,
            aligning_moment: self.forces.aligning_moment + self.slope.aligning_moment * dfz,
        }
    }
}

/// Wheel data laid out for the hot loop, and the per-wheel results.
#[derive(Debug, Clone)]
pub struct WheelForces<T = f64> {
    unit: Vec<usize>,
    pivot: Vec<Vec2>,
    offset: Vec<f64>,
    left: Vec<bool>,
    share: Vec<f64>,
    tyre: Vec<Tyre>,
    sigma_long: Vec<f64>,
    sigma_lat: Vec<f64>,
    /// The Magic Formula tyres evaluated four at a time in `f64` (`tyre/batch.rs`).
    batches: TyreBatches,
    /// Each wheel's contact in the last evaluation.
    contacts: Vec<Contact<T>>,
    /// The load correction on a straight line ([`WheelForces::linearise_load_correction`]):
    /// each batched wheel's line from its first pass; `None`: the tyres evaluated again.
    load_lines: Option<Vec<LoadLine>>,
    /// Results of the last [`WheelForces::evaluate`], one per wheel.
    pub state: Vec<WheelState<T>>,
}

/// Per-wheel inputs of one evaluation.
#[derive(Debug, Clone, Copy)]
pub struct WheelInputs<'a, T = f64> {
    /// Road-wheel angle of each wheel \[rad\].
    pub steer: &'a [T],
    /// Vertical load of each wheel \[N\].
    pub fz: &'a [T],
    /// Circumferential speed Ω·r_e of each wheel \[m/s\].
    pub rolling_speed: &'a [T],
    /// Longitudinal force applied at each contact \[N\], in place of the one wheel spin
    /// gives (linear tyres: the slip is the one that delivers it).
    pub applied: Option<&'a [T]>,
    /// Tyre deflections (u, v) of each wheel, interleaved \[m\] (relaxation states).
    pub deflection: &'a [T],
    /// Road friction scale of each wheel \[-\].
    pub friction: &'a [f64],
    /// Quasi-static wheels (`wheel_slip.rs`): every wheel's contact of this evaluation, as
    /// the hubs' balance formed it ([`WheelForces::contact_slip`]); the longitudinal slip is
    /// then the steady one of `rolling_speed` (solved from that balance), without relaxation.
    /// `None`: spinning wheels.
    pub solved_contacts: Option<&'a [(Contact<T>, T)]>,
    /// The pose, motion, steer, spins and deflections are those of the previous
    /// [`WheelForces::evaluate`], only the loads are new (the load correction's pass): the
    /// contacts and slips are kept (unless a slip depends on the load: applied forces,
    /// quasi-static wheels).
    pub same_kinematics: bool,
}

impl<T: Scalar> WheelForces<T> {
    /// Workspace for the wheels of a combination.
    pub fn new(c: &Combination) -> Self {
        let tyre: Vec<Tyre> = c.wheels.iter().map(|w| c.axle_of(w).tyre.clone()).collect();
        WheelForces {
            unit: c.wheels.iter().map(|w| w.unit).collect(),
            pivot: c.wheels.iter().map(|w| w.pivot).collect(),
            offset: c.wheels.iter().map(|w| w.lateral_offset).collect(),
            left: c.wheels.iter().map(|w| w.side == Side::Left).collect(),
            share: c.wheels.iter().map(|w| w.share).collect(),
            batches: TyreBatches::new(&tyre),
            tyre,
            sigma_long: c
                .wheels
                .iter()
                .map(|w| c.axle_of(w).wheel.relaxation_longitudinal)
                .collect(),
            sigma_lat: c
                .wheels
                .iter()
                .map(|w| c.axle_of(w).wheel.relaxation_lateral)
                .collect(),
            contacts: vec![Contact::default(); c.wheels.len()],
            load_lines: None,
            state: vec![WheelState::default(); c.wheels.len()],
        }
    }

    /// Whether a pass that changes the loads alone (`WheelInputs::same_kinematics`) takes the
    /// batched tyres' forces from the straight line through the first pass's forces with
    /// their slopes in the load (`LoadCorrection::Linearised`, `docs/model.md` "Normal
    /// loads"), instead of evaluating them again. In dual numbers the tyres are evaluated
    /// again regardless.
    pub fn linearise_load_correction(&mut self, on: bool) {
        self.load_lines = on.then(|| vec![LoadLine::default(); self.len()]);
    }

    /// Number of wheels.
    pub fn len(&self) -> usize {
        self.unit.len()
    }

    /// Whether there are no wheels.
    pub fn is_empty(&self) -> bool {
        self.unit.is_empty()
    }

    /// Lateral offset of wheel `w`'s contact from its steering pivot, along the wheel's axis
    /// (left positive) \[m\].
    pub fn lateral_offset(&self, w: usize) -> f64 {
        self.offset[w]
    }

    /// Whether wheel `w`'s tyre has (longitudinal, lateral) relaxation states.
    pub fn relaxes(&self, w: usize) -> (bool, bool) {
        (self.sigma_long[w] > 0.0, self.sigma_lat[w] > 0.0)
    }

    /// Evaluates every tyre, sums per unit into `loads` and writes the deflection rates
    /// (u̇, v̇ per wheel, interleaved) into `deflection_rate`. Wheels come in mirror pairs;
    /// each pair is summed before it is added to its unit.
    pub fn evaluate(
        &mut self,
        pose: &Pose<T>,
        motion: &Motion<T>,
        inputs: &WheelInputs<T>,
        loads: &mut [UnitLoad<T>; MAX_UNITS],
        deflection_rate: &mut [T],
    ) {
        *loads = [UnitLoad::default(); MAX_UNITS];
        let n = self.len();
        let same_slips =
            inputs.same_kinematics && inputs.applied.is_none() && inputs.solved_contacts.is_none();
        if same_slips {
            for (s, &fz) in self.state.iter_mut().zip(inputs.fz) {
                s.fz = fz;
            }
        } else {
            for w in 0..n {
                self.slip(w, pose, motion, inputs, deflection_rate);
            }
        }
        self.tyre_forces(inputs.friction, same_slips);
        let mut w = 0;
        while w < n {
            let a = self.resultant(w);
            let b = if w + 1 < n {
                self.resultant(w + 1)
            } else {
                (zero(), T::of(0.0))
            };
            let l = &mut loads[self.unit[w]];
            l.force[0] += a.0[0] + b.0[0];
            l.force[1] += a.0[1] + b.0[1];
            l.moment += a.1 + b.1;
            w += 2;
        }
    }

    /// Every wheel's tyre forces from the slips and loads in `state`: in `f64` the batched
    /// Magic Formula tyres four at a time (`tyre/batch.rs`), or on their load lines when only
    /// the loads changed (`same_slips`) and the correction is linearised; the rest (and every
    /// tyre in dual numbers) one by one.
    fn tyre_forces(&mut self, friction: &[f64], same_slips: bool) {
        if T::DERIVATIVE {
            for w in 0..self.len() {
                self.tyre_force(w, friction[w]);
            }
            return;
        }
        // `T` is f64 here: `re` and `of` are the identity.
        for wheels in self.batches.batches() {
            if let Some(lines) = &self.load_lines {
                // A lane that gains or loses its load leaves the line: evaluate again.
                let on_line = |w: usize| {
                    lines[w].finite && (lines[w].fz > 0.0) == (self.state[w].fz.re() > 0.0)
                };
                if same_slips && wheels.iter().all(|&w| on_line(w)) {
                    for w in wheels {
                        let forces = lines[w].at(self.state[w].fz.re());
                        self.state[w].forces = TyreForces {
                            longitudinal: T::of(forces.longitudinal),
                            lateral: T::of(forces.lateral),
                            aligning_moment: T::of(forces.aligning_moment),
                        };
                    }
                    continue;
                }
            }
            let q = wheels.map(|w| {
                let s = &self.state[w];
                LaneInput {
                    slip: SlipState {
                        vx: s.slip.vx.re(),
                        slip_ratio: s.slip.slip_ratio.re(),
                        tan_slip_angle: s.slip.tan_slip_angle.re(),
                    },
                    fz: s.fz.re() / self.share[w],
                    friction: friction[w],
                }
            });
            let (f, slopes) = match (&self.load_lines, same_slips) {
                (Some(_), false) => {
                    let (f, s) =
                        TyreBatches::evaluate_with_load_slopes(&self.tyre, &self.left, wheels, q);
                    (f, Some(s))
                }
                _ => (
                    TyreBatches::evaluate(&self.tyre, &self.left, wheels, q),
                    None,
                ),
            };
            for (j, (w, f)) in wheels.into_iter().zip(f).enumerate() {
                let share = self.share[w];
                let scaled = |x: f64| if share == 1.0 { x } else { x * share };
                let forces = TyreForces {
                    longitudinal: scaled(f.longitudinal),
                    lateral: scaled(f.lateral),
                    aligning_moment: scaled(f.aligning_moment),
                };
                if let (Some(lines), Some(slopes)) = (&mut self.load_lines, &slopes) {
                    // The wheel carries share·f(F_z/share): its slope in its own load is f′.
                    let slope = slopes[j];
                    lines[w] = LoadLine {
                        fz: self.state[w].fz.re(),
                        forces,
                        slope,
                        finite: slope.longitudinal.is_finite()
                            && slope.lateral.is_finite()
                            && slope.aligning_moment.is_finite(),
                    };
                }
                self.state[w].forces = TyreForces {
                    longitudinal: T::of(forces.longitudinal),
                    lateral: T::of(forces.lateral),
                    aligning_moment: T::of(forces.aligning_moment),
                };
            }
        }
        for k in 0..self.batches.scalar.len() {
            let w = self.batches.scalar[k];
            self.tyre_force(w, friction[w]);
        }
    }

    /// Wheel `w`'s contact this evaluation: (sin δ, cos δ), the contact point ρ and the
    /// wheel's heading in the tractor frame, and the contact's velocity in the wheel frame.
    #[inline]
    fn contact(
        &self,
        w: usize,
        pose: &Pose<T>,
        motion: &Motion<T>,
        inputs: &WheelInputs<T>,
    ) -> Contact<T> {
        let i = self.unit[w];
        let delta = inputs.steer[w];
        let (sd, cd) = if delta.is_zero_constant() {
            (T::of(0.0), T::of(1.0))
        } else {
            delta.sin_cos()
        };
        let rho = pose.point(i, contact_point(self.pivot[w], self.offset[w], sd, cd));
        let v = motion.point_velocity(pose, i, rho);
        let heading = wheel_heading(pose, i, sd, cd);
        let [vx, vy] = rotate_into(heading, v);
        Contact {
            sd,
            cd,
            rho,
            heading,
            vx,
            vy,
        }
    }

    /// tan α of wheel `w` at contact velocities (vx, vy) and lateral deflection `dv`, and the
    /// deflection's rate (relaxation, Pacejka 2006 §7.2: v̇ = −V_sy − |V_x| v/σ_α, tan α' = v/σ_α;
    /// without relaxation the steady slip and rate 0).
    #[inline]
    fn lateral_slip(&self, w: usize, vx: T, vy: T, dv: T) -> (T, T) {
        let sa = self.sigma_lat[w];
        if sa > 0.0 {
            let rate = -vy - vx.abs() * dv / sa;
            ((dv + standstill_damping(vx) * rate) / sa, rate)
        } else {
            (-vy / vx.abs().max(T::of(LOW_SPEED)), T::of(0.0))
        }
    }

    /// Wheel `w`'s contact and tan α this evaluation: what a quasi-static wheel's torque
    /// balance needs before the forces (`wheel_slip.rs`).
    pub fn contact_slip(
        &self,
        w: usize,
        pose: &Pose<T>,
        motion: &Motion<T>,
        inputs: &WheelInputs<T>,
    ) -> (Contact<T>, T) {
        let c = self.contact(w, pose, motion, inputs);
        let tan_alpha = self
            .lateral_slip(w, c.vx, c.vy, inputs.deflection[2 * w + 1])
            .0;
        (c, tan_alpha)
    }

    /// Wheel `w`'s longitudinal force \[N\] at forward contact speed `vx`, slip `kappa`, tan α
    /// `tan_alpha` and load `fz` on a road of friction scale `friction` (a lumped tyre's share).
    #[inline]
    pub fn longitudinal_force<D: Scalar>(
        &self,
        w: usize,
        vx: D,
        kappa: D,
        tan_alpha: D,
        fz: D,
        friction: f64,
    ) -> D {
        let slip = SlipState {
            vx,
            slip_ratio: kappa,
            tan_slip_angle: tan_alpha,
        };
        let share = self.share[w];
        if share == 1.0 {
            self.tyre[w].longitudinal_on_side(self.left[w], &slip, fz, friction)
        } else {
            self.tyre[w].longitudinal_on_side(self.left[w], &slip, fz / share, friction) * share
        }
    }

    /// Wheel `w`'s longitudinal force as a function of its slip alone, at forward contact
    /// speed `vx`, tan α `tan_alpha`, load `fz` and road `friction` (values only): what a
    /// quasi-static wheel's Newton iteration evaluates (`wheel_slip.rs`).
    pub fn longitudinal_curve(
        &self,
        w: usize,
        vx: f64,
        tan_alpha: f64,
        fz: f64,
        friction: f64,
    ) -> WheelCurve<'_> {
        let share = self.share[w];
        let tyre = &self.tyre[w];
        if fz <= 0.0 {
            return WheelCurve::Unloaded;
        }
        match tyre {
            Tyre::MagicFormula(mf) => {
                // The MF's α* is −tan α on the left, the mirror image on the right.
                let alpha = if self.left[w] { -tan_alpha } else { tan_alpha };
                WheelCurve::MagicFormula {
                    curve: mf.longitudinal_curve(alpha, fz / share, friction),
                    share,
                }
            }
            _ => WheelCurve::Other {
                tyre,
                left: self.left[w],
                slip: SlipState {
                    vx,
                    slip_ratio: 0.0,
                    tan_slip_angle: tan_alpha,
                },
                fz: fz / share,
                friction,
                share,
            },
        }
    }

    /// Wheel `w`'s contact, slip and load into `contacts` and `state`, and its deflection
    /// rates.
    #[inline]
    fn slip(
        &mut self,
        w: usize,
        pose: &Pose<T>,
        motion: &Motion<T>,
        inputs: &WheelInputs<T>,
        deflection_rate: &mut [T],
    ) {
        let contact = match inputs.solved_contacts {
            Some(contacts) => contacts[w].0,
            None => self.contact(w, pose, motion, inputs),
        };
        let (vx, vy) = (contact.vx, contact.vy);
        let rolling = inputs.rolling_speed[w];
        let (u, dv) = (inputs.deflection[2 * w], inputs.deflection[2 * w + 1]);
        // First-order relaxation (Pacejka 2006 §7.2): σ_κ u̇ … u̇ = −V_sx − |V_x| u/σ_κ,
        // v̇ = −V_sy − |V_x| v/σ_α; κ' = u/σ_κ, tan α' = v/σ_α.
        let sk = self.sigma_long[w];
        let slip_ratio = if let Some(applied) = inputs.applied {
            // κ = F / (share·K_x): the linear tyre then gives F before its friction law.
            deflection_rate[2 * w] = T::of(0.0);
            let share = self.share[w];
            let k = share * self.tyre[w].longitudinal_stiffness(inputs.fz[w].re() / share);
            applied[w] / k
        } else if sk > 0.0 && inputs.solved_contacts.is_none() {
            let rate = (rolling - vx) - vx.abs() * u / sk;
            deflection_rate[2 * w] = rate;
            (u + standstill_damping(vx) * rate) / sk
        } else {
            // No relaxation, or a quasi-static wheel (its rolling speed solved for this slip).
            deflection_rate[2 * w] = T::of(0.0);
            steady_slip_ratio(vx, rolling)
        };
        let (tan_slip_angle, lateral_rate) = self.lateral_slip(w, vx, vy, dv);
        deflection_rate[2 * w + 1] = lateral_rate;
        self.contacts[w] = contact;
        let state = &mut self.state[w];
        state.steer = inputs.steer[w];
        state.contact = contact.rho;
        state.slip = SlipState {
            vx,
            slip_ratio,
            tan_slip_angle,
        };
        state.fz = inputs.fz[w];
    }

    /// Wheel `w`'s tyre forces by the scalar formula, into `state`.
    #[inline]
    fn tyre_force(&mut self, w: usize, friction: f64) {
        let state = &mut self.state[w];
        let (slip, fz) = (&state.slip, state.fz);
        let share = self.share[w];
        state.forces = if share == 1.0 {
            self.tyre[w].forces_on_side(self.left[w], slip, fz, friction)
        } else {
            // Part of a lumped tyre: the whole tyre at the load it would carry, its share.
            let f = self.tyre[w].forces_on_side(self.left[w], slip, fz / share, friction);
            TyreForces {
                longitudinal: f.longitudinal * share,
                lateral: f.lateral * share,
                aligning_moment: f.aligning_moment * share,
            }
        };
    }

    /// Wheel `w`'s force (tractor frame) and moment about C0 from its tyre forces; its
    /// lateral force in its unit's frame into `state`.
    #[inline]
    fn resultant(&mut self, w: usize) -> (V2<T>, T) {
        let Contact {
            sd,
            cd,
            rho,
            heading,
            ..
        } = self.contacts[w];
        let state = &mut self.state[w];
        let f = state.forces;
        let force = rotate_out(heading, [f.longitudinal, f.lateral]);
        state.unit_lateral = f.longitudinal * sd + f.lateral * cd;
        (force, cross(rho, force) + f.aligning_moment)
    }
}

/// One wheel's longitudinal force as a function of its slip ([`WheelForces::longitudinal_curve`]).
#[derive(Debug, Clone, Copy)]
pub enum WheelCurve<'a> {
    /// No load, no force.
    Unloaded,
    /// A Magic Formula tyre, its load's factors computed once; `share` of the whole tyre.
    MagicFormula {
        /// Its curve at this load, slip angle and road.
        curve: LongitudinalCurve,
        /// The wheel's share of the tyre.
        share: f64,
    },
    /// Any other model, evaluated whole.
    Other {
        /// The tyre.
        tyre: &'a Tyre,
        /// Fitted on the left.
        left: bool,
        /// The slip state but the slip ratio.
        slip: SlipState<f64>,
        /// The whole tyre's load \[N\].
        fz: f64,
        /// The road's friction scale.
        friction: f64,
        /// The wheel's share of the tyre.
        share: f64,
    },
}

impl WheelCurve<'_> {
    /// F_x at slip `kappa` \[N\], in any number type (a dual number for its slope).
    #[inline]
    pub fn at<D: Scalar>(&self, kappa: D) -> D {
        match self {
            WheelCurve::Unloaded => D::of(0.0),
            WheelCurve::MagicFormula { curve, share } => curve.at(kappa) * *share,
            WheelCurve::Other {
                tyre,
                left,
                slip,
                fz,
                friction,
                share,
            } => {
                let slip = SlipState {
                    vx: D::of(slip.vx),
                    slip_ratio: kappa,
                    tan_slip_angle: D::of(slip.tan_slip_angle),
                };
                tyre.longitudinal_on_side(*left, &slip, D::of(*fz), *friction) * *share
            }
        }
    }
}

/// One wheel's contact in an evaluation ([`WheelForces::contact`]).
#[derive(Debug, Clone, Copy)]
pub struct Contact<T> {
    /// sin δ, cos δ of the wheel's steer angle.
    pub sd: T,
    /// cos δ.
    pub cd: T,
    /// Contact point relative to C0, tractor frame \[m\].
    pub rho: V2<T>,
    /// (cos, sin) of the wheel's heading ψ_i + δ in the tractor frame.
    pub heading: V2<T>,
    /// The contact's velocity along the wheel's heading \[m/s\].
    pub vx: T,
    /// … and to its left \[m/s\].
    pub vy: T,
}

impl<T: Scalar> Default for Contact<T> {
    fn default() -> Self {
        Contact {
            sd: T::of(0.0),
            cd: T::of(1.0),
            rho: zero(),
            heading: [T::of(1.0), T::of(0.0)],
            vx: T::of(0.0),
            vy: T::of(0.0),
        }
    }
}

/// Steady longitudinal slip κ = (Ω r − V_x)/max(|V_x|, [`LOW_SPEED`]) of a tyre whose contact
/// moves at `vx` under a wheel rolling at `rolling` = Ω r \[m/s\] (`SlipState::steady`).
#[inline]
pub fn steady_slip_ratio<T: Scalar>(vx: T, rolling: T) -> T {
    (rolling - vx) / vx.abs().max(T::of(LOW_SPEED))
}

/// Contact point in the unit frame: pivot + offset·(−sin δ, cos δ), given (sin δ, cos δ).
#[inline]
pub fn contact_point<T: Scalar>(pivot: Vec2, offset: f64, sin_delta: T, cos_delta: T) -> V2<T> {
    [
        T::of(pivot[0]) - sin_delta * offset,
        T::of(pivot[1]) + cos_delta * offset,
    ]
}

/// (cos, sin) of the wheel heading ψ_i + δ in the tractor frame.
#[inline]
pub fn wheel_heading<T: Scalar>(pose: &Pose<T>, i: usize, sin_delta: T, cos_delta: T) -> V2<T> {
    [
        pose.cos[i] * cos_delta - pose.sin[i] * sin_delta,
        pose.sin[i] * cos_delta + pose.cos[i] * sin_delta,
    ]
}

/// A tractor-frame vector in the wheel frame whose heading is (cos, sin).
#[inline]
pub fn rotate_into<T: Scalar>(heading: V2<T>, v: V2<T>) -> V2<T> {
    let [c, s] = heading;
    [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
}

/// A wheel-frame vector in the tractor frame.
#[inline]
pub fn rotate_out<T: Scalar>(heading: V2<T>, f: V2<T>) -> V2<T> {
    let [c, s] = heading;
    [c * f[0] - s * f[1], s * f[0] + c * f[1]]
}

impl<T: Scalar> WheelForces<T> {
    /// Peak longitudinal force of wheel `w` at load `fz` \[N\] on a road of friction scale
    /// `friction_scale`: μ_x,peak(F_z)·F_z (a lumped tyre's share of its whole tyre's).
    pub fn peak_longitudinal(&self, w: usize, fz: f64, friction_scale: f64) -> f64 {
        let share = self.share[w];
        if fz <= 0.0 {
            return 0.0;
        }
        self.tyre[w].peak_friction(fz / share).0 * friction_scale * fz
    }

    /// The peak of wheel `w`'s braking force in pure longitudinal slip at load `fz` \[N\] on a
    /// road of friction scale `friction_scale`: (the smallest braking slip s = −κ within 0.5 %
    /// of the largest force, that force \[N\]), scanned over s ∈ (0, 1] in steps of 0.002.
    pub fn braking_peak(&self, w: usize, fz: f64, friction_scale: f64) -> (f64, f64) {
        let share = self.share[w];
        if fz <= 0.0 {
            return (0.0, 0.0);
        }
        let force = |s: f64| {
            let slip = SlipState {
                vx: 1.0,
                slip_ratio: -s,
                tan_slip_angle: 0.0,
            };
            -self.tyre[w]
                .forces(&slip, fz / share, friction_scale)
                .longitudinal
                * share
        };
        let grid = (1..=500).map(|k| k as f64 * 0.002);
        let top = grid.clone().map(force).fold(0.0, f64::max);
        let slip = grid
            .into_iter()
            .find(|&s| force(s) >= 0.995 * top)
            .unwrap_or(1.0);
        (slip, top)
    }
}

impl WheelForces<f64> {
    /// Friction use of wheel `w` in the last evaluation, on the friction ellipse:
    /// √((F_x/μ_x F_z)² + (F_y/μ_y F_z)²), μ the tyre's peaks at that load on this road
    /// (0 for an unloaded tyre).
    pub fn friction_use(&self, w: usize, friction_scale: f64) -> f64 {
        let st = &self.state[w];
        if st.fz <= 0.0 {
            return 0.0;
        }
        let (mx, my) = self.tyre[w].peak_friction(st.fz / self.share[w]);
        let d = friction_scale * st.fz;
        libm::hypot(
            st.forces.longitudinal / (mx * d),
            st.forces.lateral / (my * d),
        )
    }
}
