//! Stability of the nonlinear model linearised about an operating point — straight running
//! or a steady turn at a held speed (`docs/stability.md`):
//!
//! 1. [`equilibrium`]: the steady state, by Newton's method on the non-ignorable states
//!    (continuation in the steer angle for a turn);
//! 2. [`linearise`]: ẋ = A x + B δ, y = C x + D δ about it, with x every state the motion
//!    changes except the ignorable position and heading, δ the driver's road-wheel angle and
//!    y the [`Model::responses`] (yaw rates, CoG lateral accelerations, articulation angles);
//! 3. [`Linearisation::modes`]: eigenvalues with participation factors, so each mode is named
//!    by the states it lives in (which hinge dominates);
//! 4. [`Linearisation::frequency_response`], [`Linearisation::rwa_peak`] (CoG to CoG),
//!    [`Linearisation::rwa_peak_steer_axle`] (the PBS steer-axle reference) and
//!    [`steady_state`]: steer → yaw rate and lateral acceleration of every unit, rearward
//!    amplification RWA(f), yaw-rate gain, understeer and articulation gradients;
//! 5. [`critical_speed`]: the speed where the least stable chain mode crosses Re λ = 0.
//!
//! The Jacobian is exact: the same right-hand side that the simulations integrate is
//! evaluated in forward-mode dual numbers ([`crate::scalar::Dual`]), one evaluation per state
//! (and one for δ) giving one column to rounding. [`linearise_by_differences`] takes it by
//! central differences with one Richardson extrapolation instead, as a cross-check.

/// Complex numbers of the frequency responses and eigenvalues (nalgebra's, re-exported).
pub use nalgebra::Complex;
use nalgebra::{DMatrix, DVector};

use crate::driver::{SpeedControl, SteerInput};
use crate::linear::{self, LinearError, Mode};
use crate::scalar::{parts, variable, Dual, Scalar};
use crate::sim::{Inputs, Model, Settings, StateKind};
use crate::vehicle::Combination;

/// Where to linearise: the towing unit's forward speed and the road-wheel angle of the
/// driver-steered wheels (0 for straight running).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Forward speed of the towing unit \[m/s\].
    pub speed: f64,
    /// Road-wheel angle \[rad\] (positive: a left turn).
    pub steer: f64,
}

impl OperatingPoint {
    /// Straight running at `speed` \[m/s\].
    pub fn straight(speed: f64) -> Self {
        OperatingPoint { speed, steer: 0.0 }
    }

    /// The steady turn at `speed` \[m/s\] in which the towing unit's lateral acceleration is
    /// `ay` \[m/s²\] (positive: a left turn): the steer angle by the secant method on the
    /// steady states, from the linear steady-state gain, to 10⁻⁶ relative.
    pub fn turn(c: &Combination, speed: f64, ay: f64) -> Result<Self, StabilityError> {
        if ay == 0.0 {
            return Ok(Self::straight(speed));
        }
        let fail = |reason: String| StabilityError::NoEquilibrium {
            speed_kmh: speed * 3.6,
            steer_deg: f64::NAN,
            reason,
        };
        let straight = linearise(c, Self::straight(speed))?;
        let k = straight
            .output("unit0_ay_m_s2")
            .expect("a lateral-acceleration response");
        let gain = straight.steady_gains()?[k];
        let ay_at = |steer: f64| -> Result<f64, StabilityError> {
            let y = equilibrium(c, OperatingPoint { speed, steer })?;
            let mut m: Model = model(c, OperatingPoint { speed, steer });
            let mut rates = vec![0.0; y.len()];
            let mut out = vec![0.0; m.response_names().len()];
            m.responses(0.0, &y, &mut rates, &mut out);
            Ok(out[k] - ay)
        };
        let (mut x0, mut x1) = (0.0, ay / gain);
        let (mut f0, mut f1) = (-ay, ay_at(x1)?);
        for _ in 0..30 {
            if f1.abs() <= 1e-6 * ay.abs() {
                return Ok(OperatingPoint { speed, steer: x1 });
            }
            let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
            if !x2.is_finite() || x2.abs() > 1.0 {
                break;
            }
            (x0, f0) = (x1, f1);
            x1 = x2;
            f1 = ay_at(x1)?;
        }
        Err(fail(format!(
            "no steady turn with a lateral acceleration of {ay} m/s² (the tyres may not hold it)"
        )))
    }
}

/// Why an analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StabilityError {
    /// Newton's method found no steady state.
    #[error("no steady state at {speed_kmh:.1} km/h with {steer_deg:.3}° steer: {reason}")]
    NoEquilibrium {
        /// Speed \[km/h\].
        speed_kmh: f64,
        /// Road-wheel angle \[deg\].
        steer_deg: f64,
        /// What went wrong.
        reason: String,
    },
    /// The linear algebra failed.
    #[error(transparent)]
    Linear(#[from] LinearError),
}

/// A group of states that a mode can live in (participation factors are summed per group).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Group {
    /// Lateral speed and yaw rate of the towing unit.
    TowingUnit,
    /// Articulation angle and rate of hinge j (1 = between units 0 and 1).
    Hinge(usize),
    /// Forward speed and the speed controller's integral.
    Speed,
    /// Wheel spin.
    WheelSpin,
    /// Tyre relaxation deflections.
    TyreLag,
    /// Lagged axle loads and load transfers.
    LoadLag,
    /// Self-steering axles' angles.
    SelfSteer,
}

impl Group {
    fn of(kind: StateKind) -> Group {
        match kind {
            StateKind::LateralSpeed | StateKind::YawRate => Group::TowingUnit,
            StateKind::Articulation(j) | StateKind::ArticulationRate(j) => Group::Hinge(j),
            StateKind::ForwardSpeed | StateKind::SpeedIntegral => Group::Speed,
            StateKind::WheelSpin(_) | StateKind::EngineSpeed => Group::WheelSpin,
            StateKind::TyreDeflection(_) => Group::TyreLag,
            StateKind::AxleLoad(_) | StateKind::LoadTransfer(_) => Group::LoadLag,
            StateKind::AxleSteer(_) => Group::SelfSteer,
            StateKind::Position | StateKind::Heading | StateKind::Driver => {
                unreachable!("ignorable or frozen states are not kept")
            }
        }
    }

    /// Whether the group belongs to the articulated chain's lateral motion (v, ω, φ, φ̇).
    pub fn is_chain(self) -> bool {
        matches!(self, Group::TowingUnit | Group::Hinge(_))
    }

    /// A readable name, using the units' names (e.g. "hinge 1 (truck–dolly)").
    pub fn label(self, c: &Combination) -> String {
        match self {
            Group::TowingUnit => format!("yaw/sideslip ({})", c.units[0].name),
            Group::Hinge(j) => format!("hinge {j} ({}–{})", c.units[j - 1].name, c.units[j].name),
            Group::Speed => "forward speed".into(),
            Group::WheelSpin => "wheel spin".into(),
            Group::TyreLag => "tyre lag".into(),
            Group::LoadLag => "load lag".into(),
            Group::SelfSteer => "self-steering axle".into(),
        }
    }
}

/// One eigen-mode with its participation factors.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShape {
    /// Eigenvalue, frequency and damping.
    pub mode: Mode,
    /// Participation p_g = Σ_{i∈g} |w_i v_i| / Σ_i |w_i v_i| of each group of states, v and w
    /// the right and left eigenvectors (Pérez-Arriaga et al. 1982); invariant under a change
    /// of units of the states. Sorted by group.
    pub participation: Vec<(Group, f64)>,
    /// The group with the largest participation.
    pub dominant: Group,
    /// The chain group (towing unit or a hinge) with the largest participation: the joint
    /// that dominates the mode's motion of the chain.
    pub dominant_joint: Group,
    /// Participation of the chain's lateral states (v, ω, φ, φ̇) \[-\].
    pub chain_share: f64,
}

impl ModeShape {
    /// Whether the chain's lateral states carry at least half the mode.
    pub fn is_chain(&self) -> bool {
        self.chain_share >= 0.5
    }
}

/// The linear model ẋ = A x + B δ, y = C x + D δ about an operating point.
#[derive(Debug, Clone)]
pub struct Linearisation {
    /// Where it was taken.
    pub point: OperatingPoint,
    /// The steady state, full state vector ([`Model::state_kinds`] layout).
    pub equilibrium: Vec<f64>,
    /// The steady responses ([`Linearisation::outputs`]) at the equilibrium.
    pub equilibrium_responses: Vec<f64>,
    /// Index in the full state vector of each state of x.
    pub states: Vec<usize>,
    /// What each state of x is.
    pub kinds: Vec<StateKind>,
    /// ∂ẋ/∂x (SI units of the states, per second).
    pub a: DMatrix<f64>,
    /// ∂ẋ/∂δ (per radian of road-wheel angle).
    pub b: DVector<f64>,
    /// ∂y/∂x.
    pub c: DMatrix<f64>,
    /// ∂y/∂δ.
    pub d: DVector<f64>,
    /// Names of the outputs y, with units ([`Model::response_names`]).
    pub outputs: Vec<String>,
    /// Number of units.
    pub n_units: usize,
}

/// The model held at `point.speed` with the constant steer `point.steer`, default settings.
pub fn model<T: Scalar>(c: &Combination, point: OperatingPoint) -> Model<T> {
    let inputs = Inputs::new(
        SteerInput::Constant { angle: point.steer },
        SpeedControl::Hold {
            target: point.speed,
        },
        point.speed,
    );
    Model::new(c, &inputs, &Settings::new(1.0))
}

/// The states x of the linear model: all but the ignorable position and heading and the
/// states these settings never change.
fn kept_states<T: Scalar>(model: &Model<T>) -> Vec<usize> {
    let frozen = model.frozen_states();
    model
        .state_kinds()
        .iter()
        .enumerate()
        .filter(|(i, k)| !frozen[*i] && !matches!(k, StateKind::Position | StateKind::Heading))
        .map(|(i, _)| i)
        .collect()
}

/// Scale of each kept state, for the finite-difference steps and Newton's convergence test:
/// 10⁻³ of the range over which the model is close to linear in it (1 % slip for speeds and
/// deflections, 0.01 rad for angles, 1 % of the static load for loads).
fn state_scales<T: Scalar>(model: &Model<T>, y: &[f64], kept: &[usize], speed: f64) -> Vec<f64> {
    let kinds = model.state_kinds();
    let u = speed.abs().max(1.0);
    kept.iter()
        .map(|&i| {
            let range = match kinds[i] {
                StateKind::Articulation(_) => 0.01,
                StateKind::ForwardSpeed | StateKind::LateralSpeed | StateKind::SpeedIntegral => {
                    0.01 * u
                }
                // 1 % slip at a 10 m lever.
                StateKind::YawRate | StateKind::ArticulationRate(_) => 0.001 * u,
                StateKind::WheelSpin(_) | StateKind::EngineSpeed => 0.01 * y[i].abs().max(1.0),
                StateKind::TyreDeflection(_) => 1e-3,
                StateKind::AxleLoad(_) => 0.01 * y[i].abs().max(1e3),
                StateKind::LoadTransfer(_) => 100.0,
                StateKind::AxleSteer(_) => 0.01,
                StateKind::Position | StateKind::Heading | StateKind::Driver => 1.0,
            };
            1e-3 * range
        })
        .collect()
}

/// The exact (A, B, C, D): the model in dual numbers, seeded along one state (or δ) at a time.
struct Exact<'a> {
    model: Model<Dual>,
    kept: &'a [usize],
    y: Vec<Dual>,
    rates: Vec<Dual>,
    out: Vec<Dual>,
}

/// Values and derivatives of (ẋ_kept, y) along one direction.
struct Column {
    f: Vec<f64>,
    df: Vec<f64>,
    g: Vec<f64>,
    dg: Vec<f64>,
}

impl Exact<'_> {
    fn new<'a>(c: &Combination, point: OperatingPoint, kept: &'a [usize]) -> Exact<'a> {
        let model: Model<Dual> = model(c, point);
        let len = model.state_len();
        let m = model.response_names().len();
        Exact {
            model,
            kept,
            y: vec![Dual::of(0.0); len],
            rates: vec![Dual::of(0.0); len],
            out: vec![Dual::of(0.0); m],
        }
    }

    /// (ẋ_kept, y) and their derivatives at state `y`, steer `steer`, along the state `dir`
    /// (or δ when `None`).
    fn column(&mut self, y: &[f64], steer: f64, dir: Option<usize>) -> Column {
        for (d, &v) in self.y.iter_mut().zip(y) {
            *d = Dual::of(v);
        }
        let mut offset = Dual::of(0.0);
        match dir {
            Some(i) => self.y[i] = variable(y[i], 1.0),
            None => offset = variable(0.0, 1.0),
        }
        self.model
            .set_steer_input(SteerInput::Constant { angle: steer });
        self.model.set_steer_offset(offset);
        self.model
            .responses(0.0, &self.y, &mut self.rates, &mut self.out);
        let f: Vec<(f64, f64)> = self.kept.iter().map(|&i| parts(self.rates[i])).collect();
        let g: Vec<(f64, f64)> = self.out.iter().map(|&o| parts(o)).collect();
        Column {
            f: f.iter().map(|p| p.0).collect(),
            df: f.iter().map(|p| p.1).collect(),
            g: g.iter().map(|p| p.0).collect(),
            dg: g.iter().map(|p| p.1).collect(),
        }
    }

    /// (ẋ_kept, y) at (y, steer).
    fn eval(&mut self, y: &[f64], steer: f64) -> (Vec<f64>, Vec<f64>) {
        let c = self.column(y, steer, None);
        (c.f, c.g)
    }

    /// (A, B, C, D) at (y, steer).
    fn jacobian(&mut self, y: &[f64], steer: f64) -> Abcd {
        let n = self.kept.len();
        let m = self.out.len();
        let mut a = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(m, n);
        for (j, &i) in self.kept.iter().enumerate() {
            let col = self.column(y, steer, Some(i));
            a.column_mut(j).copy_from_slice(&col.df);
            c.column_mut(j).copy_from_slice(&col.dg);
        }
        let col = self.column(y, steer, None);
        (a, DVector::from_vec(col.df), c, DVector::from_vec(col.dg))
    }
}

/// Central differences of (ẋ_kept, y) at perturbed states and steer angles (the cross-check
/// of [`Exact`]).
struct Differences<'a> {
    model: &'a mut Model,
    kept: &'a [usize],
    rates: Vec<f64>,
    out: Vec<f64>,
}

impl Differences<'_> {
    fn new<'a>(model: &'a mut Model, kept: &'a [usize]) -> Differences<'a> {
        let len = model.state_len();
        let m = model.response_names().len();
        Differences {
            model,
            kept,
            rates: vec![0.0; len],
            out: vec![0.0; m],
        }
    }

    /// (ẋ_kept, y) at state `y` and steer `steer`.
    fn eval(&mut self, y: &[f64], steer: f64) -> (Vec<f64>, Vec<f64>) {
        self.model
            .set_steer_input(SteerInput::Constant { angle: steer });
        self.model.responses(0.0, y, &mut self.rates, &mut self.out);
        (
            self.kept.iter().map(|&i| self.rates[i]).collect(),
            self.out.clone(),
        )
    }

    /// Central difference of (ẋ_kept, y) along `dir` (a state index, or the steer when
    /// `None`) with step h; with `richardson`, (4 D(h/2) − D(h))/3.
    fn derivative(
        &mut self,
        y: &[f64],
        steer: f64,
        dir: Option<usize>,
        h: f64,
        richardson: bool,
    ) -> (Vec<f64>, Vec<f64>) {
        let mut central = |h: f64| {
            let mut yp = y.to_vec();
            let mut ym = y.to_vec();
            let (mut sp, mut sm) = (steer, steer);
            match dir {
                Some(i) => {
                    yp[i] += h;
                    ym[i] -= h;
                }
                None => {
                    sp += h;
                    sm -= h;
                }
            }
            let (fp, gp) = self.eval(&yp, sp);
            let (fm, gm) = self.eval(&ym, sm);
            let d = |p: &[f64], m: &[f64]| -> Vec<f64> {
                p.iter().zip(m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
            };
            (d(&fp, &fm), d(&gp, &gm))
        };
        let (f1, g1) = central(h);
        if !richardson {
            return (f1, g1);
        }
        let (f2, g2) = central(0.5 * h);
        let r = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter().zip(b).map(|(a, b)| (4.0 * b - a) / 3.0).collect()
        };
        (r(&f1, &f2), r(&g1, &g2))
    }

    /// (A, B, C, D) at (y, steer).
    fn jacobian(
        &mut self,
        y: &[f64],
        steer: f64,
        steps: &[f64],
        richardson: bool,
    ) -> (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>) {
        let n = self.kept.len();
        let m = self.out.len();
        let mut a = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(m, n);
        for (j, &i) in self.kept.to_vec().iter().enumerate() {
            let (f, g) = self.derivative(y, steer, Some(i), steps[j], richardson);
            a.column_mut(j).copy_from_slice(&f);
            c.column_mut(j).copy_from_slice(&g);
        }
        let (f, g) = self.derivative(y, steer, None, 1e-5, richardson);
        (a, DVector::from_vec(f), c, DVector::from_vec(g))
    }
}

/// The steady state at `point`: Newton's method on ẋ_kept = 0 from straight running at the
/// speed; for a turn, continuation in the steer angle with steps that halve when Newton's
/// method fails and double when it succeeds. Returns the full state.
pub fn equilibrium(c: &Combination, point: OperatingPoint) -> Result<Vec<f64>, StabilityError> {
    let start: Model = model(c, point);
    let kept = kept_states(&start);
    let mut y = start.initial_state(point.speed);
    let mut ev = Exact::new(c, point, &kept);
    let fail = |reason: String| StabilityError::NoEquilibrium {
        speed_kmh: point.speed * 3.6,
        steer_deg: point.steer.to_degrees(),
        reason,
    };
    let (mut reached, mut step) = (0.0, point.steer);
    loop {
        let target = if (point.steer - reached).abs() <= step.abs() {
            point.steer
        } else {
            reached + step
        };
        match newton(&mut ev, &start, &kept, &y, target, point.speed) {
            Ok(next) => {
                y = next;
                reached = target;
                if reached == point.steer {
                    return Ok(y);
                }
                step *= 2.0;
            }
            Err(reason) => {
                if point.steer == 0.0 || step.abs() < 1e-7 {
                    return Err(fail(reason));
                }
                step *= 0.5;
            }
        }
    }
}

/// Newton's method from `y` for the steady state at steer `steer`: at most 30 iterations,
/// converged when no state moves by more than 10⁻⁶ of its scale (`state_scales`).
fn newton(
    ev: &mut Exact,
    start: &Model,
    kept: &[usize],
    y: &[f64],
    steer: f64,
    speed: f64,
) -> Result<Vec<f64>, String> {
    let mut y = y.to_vec();
    for _ in 0..30 {
        let steps = state_scales(start, &y, kept, speed);
        let (f, _) = ev.eval(&y, steer);
        if f.iter().any(|v| !v.is_finite()) {
            return Err("the right-hand side is not finite".into());
        }
        let (a, ..) = ev.jacobian(&y, steer);
        // Converged when no rate is more than 10⁻¹⁰ of what moving every state by its scale
        // would change it by (a residual test: at a critical speed the step along the
        // singular direction is arbitrary, the residual is not).
        let residual = (0..a.nrows())
            .map(|i| {
                let reach: f64 = (0..a.ncols()).map(|j| (a[(i, j)] * steps[j]).abs()).sum();
                if reach > 0.0 {
                    f[i].abs() / reach
                } else {
                    0.0
                }
            })
            .fold(0.0f64, f64::max);
        if residual < 1e-10 {
            return Ok(y);
        }
        let f = DVector::from_vec(f);
        let dx = match a.clone().full_piv_lu().solve(&f) {
            Some(dx) if dx.iter().zip(&steps).all(|(d, h)| (d / h).abs() < 1e9) => dx,
            // Singular, or nearly (a real eigenvalue at 0: divergence at a critical speed):
            // least squares through the SVD of the row- and column-scaled Jacobian, which
            // still gives the step in the other directions.
            _ => {
                let rows: Vec<f64> = (0..a.nrows())
                    .map(|i| 1.0 / a.row(i).amax().max(f64::MIN_POSITIVE))
                    .collect();
                let scaled =
                    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] * rows[i] * steps[j]);
                let rhs = DVector::from_fn(f.len(), |i, _| f[i] * rows[i]);
                let z = scaled
                    .svd(true, true)
                    .solve(&rhs, 1e-10)
                    .map_err(|e| format!("the Jacobian's SVD failed: {e}"))?;
                DVector::from_fn(z.len(), |j, _| z[j] * steps[j])
            }
        };
        // Size of the step relative to each state's scale.
        let size = dx
            .iter()
            .zip(&steps)
            .fold(0.0f64, |m, (d, h)| m.max((d / h).abs()));
        if !size.is_finite() {
            return Err("Newton's method diverged".into());
        }
        for (j, &i) in kept.iter().enumerate() {
            y[i] -= dx[j];
        }
        if size < 1e-6 {
            return Ok(y);
        }
    }
    Err("Newton's method did not converge in 30 iterations".into())
}

/// The linear model about the steady state at `point`, with the exact Jacobian.
pub fn linearise(c: &Combination, point: OperatingPoint) -> Result<Linearisation, StabilityError> {
    let y = equilibrium(c, point)?;
    let probe: Model = model(c, point);
    let kept = kept_states(&probe);
    let mut ev = Exact::new(c, point, &kept);
    let (_, responses) = ev.eval(&y, point.steer);
    let abcd = ev.jacobian(&y, point.steer);
    Ok(assemble(&probe, point, y, responses, kept, abcd))
}

/// [`linearise`] with the Jacobian by Richardson-extrapolated central differences, every
/// step (`state_scales`) multiplied by `factor`: the cross-check of the exact one.
pub fn linearise_by_differences(
    c: &Combination,
    point: OperatingPoint,
    factor: f64,
) -> Result<Linearisation, StabilityError> {
    let y = equilibrium(c, point)?;
    let mut probe: Model = model(c, point);
    let kept = kept_states(&probe);
    let steps: Vec<f64> = state_scales(&probe, &y, &kept, point.speed)
        .iter()
        .map(|h| h * factor)
        .collect();
    let mut ev = Differences::new(&mut probe, &kept);
    let (_, responses) = ev.eval(&y, point.steer);
    let abcd = ev.jacobian(&y, point.steer, &steps, true);
    Ok(assemble(&probe, point, y, responses, kept, abcd))
}

/// (A, B, C, D).
type Abcd = (DMatrix<f64>, DVector<f64>, DMatrix<f64>, DVector<f64>);

fn assemble(
    model: &Model,
    point: OperatingPoint,
    y: Vec<f64>,
    responses: Vec<f64>,
    kept: Vec<usize>,
    (a, b, c, d): Abcd,
) -> Linearisation {
    let kinds_all = model.state_kinds();
    Linearisation {
        point,
        equilibrium: y,
        equilibrium_responses: responses,
        kinds: kept.iter().map(|&i| kinds_all[i]).collect(),
        states: kept,
        a,
        b,
        c,
        d,
        outputs: model.response_names(),
        n_units: model.n_units(),
    }
}

type ComplexVector = DVector<Complex<f64>>;

/// A matrix in Hessenberg form, A = Q H Qᵀ, for the inverse iterations of all its
/// eigenvectors: each shifted solve is then O(n²) instead of an O(n³) factorisation.
struct Hessenberg {
    q: DMatrix<f64>,
    h: DMatrix<f64>,
}

impl Hessenberg {
    fn of(m: &DMatrix<f64>) -> Hessenberg {
        let (q, h) = m.clone().hessenberg().unpack();
        Hessenberg { q, h }
    }

    /// Right and left eigenvectors for eigenvalue `l` by three steps of inverse iteration
    /// each, shifted a hair off `l` (real shift for a real eigenvalue), in the Hessenberg
    /// basis: v = Q ṽ with (H − σI) ṽ_{k+1} ∝ ṽ_k, w = Q w̃ with (H − σI)ᵀ w̃_{k+1} ∝ w̃_k.
    fn eigenvectors(&self, l: Complex<f64>) -> Option<(ComplexVector, ComplexVector)> {
        let n = self.h.nrows();
        let shift = if l.im == 0.0 {
            Complex::new(l.re + 1e-10 * l.re.abs().max(1.0), 0.0)
        } else {
            l + Complex::new(1.0, 1.0) * (1e-10 * l.norm().max(1.0))
        };
        let lu = linear::HessenbergLu::new(&self.h, shift)?;
        let q = self.q.map(|v| Complex::new(v, 0.0));
        let start = if l.im == 0.0 {
            DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.0))
        } else {
            DVector::from_fn(n, |i, _| Complex::new(1.0, 0.1 * i as f64))
        };
        let iterate = |transposed: bool| -> Option<ComplexVector> {
            let mut x = q.tr_mul(&start);
            for _ in 0..3 {
                if transposed {
                    lu.solve_transposed(&mut x);
                } else {
                    lu.solve(&mut x);
                }
                let norm = x.norm();
                if !(norm.is_finite() && norm > 0.0) {
                    return None;
                }
                x /= Complex::new(norm, 0.0);
            }
            Some(&q * x)
        };
        Some((iterate(false)?, iterate(true)?))
    }
}

/// The peak of `g(f)` on [f_lo, f_hi] \[Hz\]: (frequency, value), from a scan on 200
/// logarithmically spaced frequencies refined by golden-section search.
fn peak_of(
    g: impl Fn(f64) -> Result<f64, StabilityError>,
    f_lo: f64,
    f_hi: f64,
) -> Result<(f64, f64), StabilityError> {
    let grid = peak_grid(f_lo, f_hi);
    let values = grid.iter().map(|&f| g(f)).collect::<Result<Vec<_>, _>>()?;
    refine_peak(&grid, &values, g)
}

/// A peak of a frequency response: (frequency \[Hz\], value).
pub type Peak = (f64, f64);

/// The scan of [`peak_of`]: 201 logarithmically spaced frequencies on [f_lo, f_hi].
fn peak_grid(f_lo: f64, f_hi: f64) -> Vec<f64> {
    let k = 200;
    (0..=k)
        .map(|i| f_lo * (f_hi / f_lo).powf(i as f64 / k as f64))
        .collect()
}

/// The golden-section refinement of [`peak_of`] about the scan's largest value.
fn refine_peak(
    grid: &[f64],
    values: &[f64],
    g: impl Fn(f64) -> Result<f64, StabilityError>,
) -> Result<(f64, f64), StabilityError> {
    let k = grid.len() - 1;
    let mut best = 0;
    for i in 0..values.len() {
        if values[i] > values[best] {
            best = i;
        }
    }
    let (mut a, mut b) = (grid[best.saturating_sub(1)], grid[(best + 1).min(k)]);
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - gr * (b - a), a + gr * (b - a));
    let (mut f1, mut f2) = (g(x1)?, g(x2)?);
    while b - a > 1e-7 * b {
        if f1 > f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - gr * (b - a);
            f1 = g(x1)?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + gr * (b - a);
            f2 = g(x2)?;
        }
    }
    let f = 0.5 * (a + b);
    Ok((f, g(f)?.max(values[best])))
}

impl Linearisation {
    /// Every mode (one of each conjugate pair), sorted as [`linear::eigenvalues`] sorts, with
    /// participation factors.
    pub fn modes(&self) -> Result<Vec<ModeShape>, StabilityError> {
        let (balanced, _) = linear::balance(&self.a);
        let hessenberg = Hessenberg::of(&balanced);
        let groups: Vec<Group> = self.kinds.iter().map(|&k| Group::of(k)).collect();
        let mut out = Vec::new();
        for l in linear::eigenvalues(&self.a)? {
            if l.im < 0.0 {
                continue;
            }
            let (v, w) = hessenberg
                .eigenvectors(l)
                .ok_or_else(|| LinearError(format!("no eigenvector for λ = {l}")))?;
            let p: Vec<f64> = (0..v.len()).map(|i| (v[i] * w[i]).norm()).collect();
            let total: f64 = p.iter().sum();
            let mut participation: Vec<(Group, f64)> = Vec::new();
            for (g, pi) in groups.iter().zip(&p) {
                let share = pi / total;
                match participation.iter_mut().find(|(h, _)| h == g) {
                    Some(e) => e.1 += share,
                    None => participation.push((*g, share)),
                }
            }
            participation.sort_by_key(|e| e.0);
            let dominant = participation
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|e| e.0)
                .unwrap_or(Group::TowingUnit);
            let dominant_joint = participation
                .iter()
                .filter(|e| e.0.is_chain())
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|e| e.0)
                .unwrap_or(Group::TowingUnit);
            let chain_share = participation
                .iter()
                .filter(|e| e.0.is_chain())
                .map(|e| e.1)
                .sum();
            out.push(ModeShape {
                mode: Mode::of(l),
                participation,
                dominant,
                dominant_joint,
                chain_share,
            });
        }
        Ok(out)
    }

    /// Index of output `name` in [`Linearisation::outputs`].
    pub fn output(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o == name)
    }

    /// H(j2πf) of every output per radian of road-wheel angle.
    pub fn frequency_response(&self, f: f64) -> Result<Vec<Complex<f64>>, StabilityError> {
        Ok(self.response().at(f)?)
    }

    /// The frequency response prepared for many frequencies (one O(n³) reduction, then
    /// O(n²) a frequency).
    pub fn response(&self) -> linear::FrequencyResponse {
        linear::FrequencyResponse::new(&self.a, &self.b, &self.c, &self.d)
    }

    /// Rearward amplification of lateral acceleration RWA(f) = |H_ay,last| / |H_ay,first|
    /// (CoG of the last and the first unit, CoG to CoG; ISO 14791's frequency-response form).
    pub fn rwa(&self, f: f64) -> Result<f64, StabilityError> {
        Ok(self.rwa_of(&self.frequency_response(f)?))
    }

    /// [`Linearisation::rwa`] from a response `h` already computed.
    pub fn rwa_of(&self, h: &[Complex<f64>]) -> f64 {
        let n = self.n_units;
        h[2 * n - 1].norm() / h[n].norm()
    }

    /// Rearward amplification of yaw rate |H_r,last| / |H_r,first| (ISO 14791's variant).
    pub fn rwa_yaw(&self, f: f64) -> Result<f64, StabilityError> {
        Ok(self.rwa_yaw_of(&self.frequency_response(f)?))
    }

    /// [`Linearisation::rwa_yaw`] from a response `h` already computed.
    pub fn rwa_yaw_of(&self, h: &[Complex<f64>]) -> f64 {
        h[self.n_units - 1].norm() / h[0].norm()
    }

    /// Rearward amplification referred to the steer axle, as the PBS test measures it:
    /// |H_ay,last CoG| / |H_ay,steer axle|; `None` without a driver-steered axle. At low
    /// frequency it equals [`Linearisation::rwa`] (every point turns alike); above, the steer
    /// axle leads the towing unit's CoG by x_s·ṙ, so the two ratios differ.
    pub fn rwa_steer_axle(&self, f: f64) -> Result<Option<f64>, StabilityError> {
        if self.output("steer_axle_ay_m_s2").is_none() {
            return Ok(None);
        }
        Ok(self.rwa_steer_axle_of(&self.frequency_response(f)?))
    }

    /// [`Linearisation::rwa_steer_axle`] from a response `h` already computed.
    pub fn rwa_steer_axle_of(&self, h: &[Complex<f64>]) -> Option<f64> {
        let k = self.output("steer_axle_ay_m_s2")?;
        Some(h[2 * self.n_units - 1].norm() / h[k].norm())
    }

    /// The peak of RWA(f) on [f_lo, f_hi] \[Hz\]: (frequency \[Hz\], RWA): a scan on 200
    /// logarithmically spaced frequencies, refined by golden-section search.
    pub fn rwa_peak(&self, f_lo: f64, f_hi: f64) -> Result<(f64, f64), StabilityError> {
        peak_of(|f| self.rwa(f), f_lo, f_hi)
    }

    /// The peak of [`Linearisation::rwa_steer_axle`] on [f_lo, f_hi] \[Hz\], as
    /// [`Linearisation::rwa_peak`]; `None` without a driver-steered axle.
    pub fn rwa_peak_steer_axle(
        &self,
        f_lo: f64,
        f_hi: f64,
    ) -> Result<Option<(f64, f64)>, StabilityError> {
        if self.output("steer_axle_ay_m_s2").is_none() {
            return Ok(None);
        }
        peak_of(
            |f| Ok(self.rwa_steer_axle(f)?.unwrap_or(f64::NAN)),
            f_lo,
            f_hi,
        )
        .map(Some)
    }

    /// [`Linearisation::rwa_peak`] and [`Linearisation::rwa_peak_steer_axle`] together, the
    /// scan's responses computed once for both (the same values as the two apart).
    pub fn rwa_peaks(&self, f_lo: f64, f_hi: f64) -> Result<(Peak, Option<Peak>), StabilityError> {
        let grid = peak_grid(f_lo, f_hi);
        let response = self.response();
        let responses = grid
            .iter()
            .map(|&f| response.at(f))
            .collect::<Result<Vec<_>, _>>()?;
        let cog: Vec<f64> = responses.iter().map(|h| self.rwa_of(h)).collect();
        let peak = refine_peak(&grid, &cog, |f| Ok(self.rwa_of(&response.at(f)?)))?;
        let steer = if self.output("steer_axle_ay_m_s2").is_some() {
            let values: Vec<f64> = responses
                .iter()
                .map(|h| self.rwa_steer_axle_of(h).unwrap_or(f64::NAN))
                .collect();
            Some(refine_peak(&grid, &values, |f| {
                Ok(self.rwa_steer_axle_of(&response.at(f)?).unwrap_or(f64::NAN))
            })?)
        } else {
            None
        };
        Ok((peak, steer))
    }

    /// Steady-state gain of every output per radian of road-wheel angle, D − C A⁻¹ B.
    pub fn steady_gains(&self) -> Result<Vec<f64>, StabilityError> {
        let x = self
            .a
            .clone()
            .full_piv_lu()
            .solve(&self.b)
            .ok_or_else(|| LinearError("A is singular: no steady state".into()))?;
        Ok((0..self.c.nrows())
            .map(|k| self.d[k] - self.c.row(k).dot(&x.transpose()))
            .collect())
    }

    /// The chain's modes (see [`ModeShape::is_chain`]).
    pub fn chain_modes(&self) -> Result<Vec<ModeShape>, StabilityError> {
        Ok(self.modes()?.into_iter().filter(|m| m.is_chain()).collect())
    }
}

/// The least-damped oscillatory chain mode, if any.
pub fn least_damped(modes: &[ModeShape]) -> Option<&ModeShape> {
    modes
        .iter()
        .filter(|m| m.is_chain() && m.mode.eigenvalue.im > 0.0)
        .min_by(|a, b| a.mode.damping.total_cmp(&b.mode.damping))
}

/// The largest real part of the chain's eigenvalues \[1/s\]: negative while straight running
/// is stable, zero at the critical speed (flutter or divergence alike).
pub fn largest_growth_rate(modes: &[ModeShape]) -> f64 {
    modes
        .iter()
        .filter(|m| m.is_chain())
        .map(|m| m.mode.eigenvalue.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The critical speed in [lo, hi] \[m/s\] of straight running (`ay` = 0) or of steady
/// turning at lateral acceleration `ay` \[m/s²\]: where the largest real part of the chain's
/// eigenvalues crosses zero (Illinois root finding to 1 mm/s); `None` if the motion is stable
/// (or unstable) over the whole interval.
pub fn critical_speed(
    c: &Combination,
    lo: f64,
    hi: f64,
    ay: f64,
) -> Result<Option<f64>, StabilityError> {
    let mut error = None;
    let mut margin = |u: f64| -> f64 {
        match OperatingPoint::turn(c, u, ay)
            .and_then(|p| linearise(c, p))
            .and_then(|l| l.modes())
        {
            Ok(m) => -largest_growth_rate(&m),
            Err(e) => {
                error.get_or_insert(e);
                f64::NAN
            }
        }
    };
    let u = linear::critical_speed(&mut margin, lo, hi, 1e-3);
    match error {
        Some(e) => Err(e),
        None => Ok(u),
    }
}

/// Steady-state coefficients of the linear model at speed u (SAE J670 forms, at constant
/// radius): δ = L_eq/R + K a_y and φ_j = A_j/R + B_j a_y, with a_y = u r the towing unit's
/// lateral acceleration. Two linearisations (u and 0.8 u) separate the 1/R and a_y terms.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    /// Speed \[m/s\].
    pub speed: f64,
    /// Yaw-rate gain r/δ of the towing unit \[1/s\].
    pub yaw_rate_gain: f64,
    /// Lateral-acceleration gain a_y/δ \[m/s² per rad\].
    pub lateral_acceleration_gain: f64,
    /// Equivalent wheelbase L_eq \[m\].
    pub equivalent_wheelbase: f64,
    /// Understeer gradient K \[rad/(m/s²)\].
    pub understeer_gradient: f64,
    /// Kinematic articulation A_j per unit curvature \[m\], hinge 1 first.
    pub articulation_per_curvature: Vec<f64>,
    /// Articulation-angle gradient B_j \[rad/(m/s²)\], hinge 1 first.
    pub articulation_gradient: Vec<f64>,
}

/// The [`SteadyState`] coefficients at `speed` \[m/s\].
pub fn steady_state(c: &Combination, speed: f64) -> Result<SteadyState, StabilityError> {
    let gains = |u: f64| -> Result<Vec<f64>, StabilityError> {
        linearise(c, OperatingPoint::straight(u))?.steady_gains()
    };
    let (u1, u2) = (speed, 0.8 * speed);
    let (g1, g2) = (gains(u1)?, gains(u2)?);
    let n = c.n_units();
    // 1/G_a = L/u² + K with G_a = u G_r.
    let (ia1, ia2) = (1.0 / (u1 * g1[0]), 1.0 / (u2 * g2[0]));
    let l = (ia1 - ia2) / (1.0 / (u1 * u1) - 1.0 / (u2 * u2));
    let k = ia1 - l / (u1 * u1);
    let mut per_curvature = Vec::new();
    let mut gradient = Vec::new();
    for j in 1..n {
        // G_φ/G_r = A/u + B u.
        let (q1, q2) = (g1[2 * n + j - 1] / g1[0], g2[2 * n + j - 1] / g2[0]);
        let b = (q1 * u1 - q2 * u2) / (u1 * u1 - u2 * u2);
        per_curvature.push(q1 * u1 - b * u1 * u1);
        gradient.push(b);
    }
    Ok(SteadyState {
        speed,
        yaw_rate_gain: g1[0],
        lateral_acceleration_gain: u1 * g1[0],
        equivalent_wheelbase: l,
        understeer_gradient: k,
        articulation_per_curvature: per_curvature,
        articulation_gradient: gradient,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::OdeSystem;
    use crate::vehicle::presets;

    fn ems() -> Combination {
        presets::load(presets::DEFAULT).unwrap().unwrap()
    }

    #[test]
    fn straight_running_is_an_equilibrium_of_the_ems() {
        let c = ems();
        let y = equilibrium(&c, OperatingPoint::straight(80.0 / 3.6)).unwrap();
        let mut m: Model = model(&c, OperatingPoint::straight(80.0 / 3.6));
        let mut rates = vec![0.0; y.len()];
        m.rhs(0.0, &y, &mut rates);
        let n = c.n_units();
        assert!((y[n + 2] - 80.0 / 3.6).abs() < 1e-9);
        // Every rate but the ignorable x is zero (to rounding of the largest terms).
        for (i, r) in rates.iter().enumerate().skip(1) {
            assert!(r.abs() < 1e-6, "state {i}: rate {r}");
        }
    }

    #[test]
    fn inverse_iteration_gives_right_and_left_eigenvectors_of_the_ems() {
        let lin = linearise(&ems(), OperatingPoint::straight(80.0 / 3.6)).unwrap();
        let (balanced, _) = linear::balance(&lin.a);
        let hessenberg = Hessenberg::of(&balanced);
        let a = balanced.map(|v| Complex::new(v, 0.0));
        let scale = a.norm();
        for l in linear::eigenvalues(&lin.a).unwrap() {
            let (v, w) = hessenberg.eigenvectors(l).unwrap();
            let right = (&a * &v - &v * l).norm();
            let left = (a.transpose() * &w - &w * l).norm();
            assert!(right < 1e-8 * scale, "λ = {l}: ‖Av − λv‖ = {right}");
            assert!(left < 1e-8 * scale, "λ = {l}: ‖Aᵀw − λw‖ = {left}");
        }
        for shape in lin.modes().unwrap() {
            let total: f64 = shape.participation.iter().map(|p| p.1).sum();
            assert!(
                (total - 1.0).abs() < 1e-12,
                "{:?}: shares sum to {total}",
                shape.mode
            );
        }
    }
}
