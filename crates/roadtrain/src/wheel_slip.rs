//! Quasi-static wheels (`wheels = "quasi-static"`, docs/model.md "Quasi-static wheels"): a
//! fidelity level the user chooses. No hub has a spin degree of freedom or a longitudinal tyre
//! deflection; in every evaluation each hub's rolling speed V_r = Ω r is solved from its
//! torque balance with the slip dynamics left out,
//!
//!   g(V_r) = T_drive − r Σ_w F_x,w(κ_w, α_w, F_z,w) − T_resist · fade − I Ω̇ = 0,
//!   κ_w = (V_r − V_x,w) / max(|V_x,w|, V_low),
//!
//! by a scalar Newton iteration per hub, warm-started from the hub's last slip. T_resist is
//! the brake torque plus rolling resistance f_r r ΣF_z on the tyres' loads of the moment;
//! fade = clamp(V̄_x / V_low, −1, 1) turns it against the hub's mean contact speed V̄_x and lets
//! it vanish at rest (there is no stiction without spin). The spin inertia rolls with the
//! contacts, Ω = V̄_x / r: it is an inertia of the chain along V̄_x ([`rolling_rate`]), and
//! I Ω̇ is the last pass's. The hub's tyres then get the solved slip in the forces pass.
//!
//! A hub whose torque asks for more than its tyres' peak (a wheel that would lock or spin) has
//! no solution on the stable side of the peak: it is reported as saturated, and the run ends
//! with the reason (`sim/recorder.rs`). Whatever needs spin — the powertrain's clutch and
//! engine inertia, ABS, traction control, a locking brake — is refused before the run
//! ([`refusal`]).

use crate::chain::{Chain, Motion, Pose, MAX_DOF, MAX_UNITS, V2};
use crate::drive::{BrakeLevel, Hub};
use crate::dynamics::AddedInertia;
use crate::forces::{Contact, WheelCurve, WheelForces, LOW_SPEED};
use crate::scalar::{Dual, Scalar};
use crate::sim::{Inputs, Settings};
use crate::vehicle::spec::{LongitudinalForces, WheelModel};
use crate::vehicle::Combination;

/// Newton iterations per hub before a hub is called saturated.
const MAX_ITERATIONS: usize = 30;

/// The iteration stops once a step changes every tyre's slip by less than this \[-\]: the
/// slip is then within about (κ_peak⁻¹ · 10⁻¹²) of the root (Newton's error squares each step).
const SLIP_TOLERANCE: f64 = 1e-5;

/// Why a run with quasi-static wheels cannot be done, if it cannot: what it asks for needs
/// the wheels' spin (`None`: it can, or its wheels are dynamic).
pub fn refusal(combination: &Combination, inputs: &Inputs, settings: &Settings) -> Option<String> {
    if settings.wheels.unwrap_or(combination.spec.wheels) != WheelModel::QuasiStatic {
        return None;
    }
    let why = if combination.spec.longitudinal_forces == LongitudinalForces::Applied {
        "longitudinal_forces = \"applied\" already puts the hubs' torques on the road without spin"
    } else if settings.powertrain && combination.powertrain.is_some() {
        "the powertrain's clutch and engine inertia act on the driven hubs' spin (and its traction control on their slip)"
    } else if settings.abs {
        "ABS modulates the brakes on the wheels' spin"
    } else if inputs
        .brakes
        .iter()
        .any(|b| matches!(b.level, BrakeLevel::Lock))
    {
        "a locking brake application locks the wheels, which only a spinning wheel can"
    } else {
        return None;
    };
    Some(format!(
        "quasi-static wheels have no spin: {why}; run it with wheels = \"dynamic\""
    ))
}

/// The working memory of quasi-static wheels in a model (`sim/rhs.rs`): nothing in it is
/// allocated during a run.
#[derive(Debug, Clone)]
pub struct QuasiStatic<T> {
    /// Per hub, the slip of its last solution in the first and in later passes of an
    /// evaluation (the warm starts; NaN before the first).
    pub warm: Vec<[f64; 2]>,
    /// The pass of this evaluation (0: the first, without the hubs' rolling accelerations).
    pub pass: usize,
    /// Whether `contacts`, `inertia` and `bias` are this evaluation's: they follow from the
    /// state alone, which every pass of an evaluation shares (only the loads change).
    pub kinematics_ready: bool,
    /// Per wheel, its contact and tan α in this evaluation.
    pub contacts: Vec<(Contact<T>, T)>,
    /// Per hub, its spin inertia as an inertia of the chain along its rolling speed, and the
    /// bias c of that speed's rate ([`rolling_rate`]).
    pub inertia: Vec<AddedInertia<T>>,
    /// … the bias c \[m/s²\].
    pub bias: Vec<T>,
    /// Per hub, the rate of its rolling speed dV̄/dt of the last pass in this evaluation (0
    /// before the first) \[m/s²\].
    pub acceleration: Vec<T>,
    /// The first hub of the last pass whose torque its tyres could not balance.
    pub saturated: Option<usize>,
}

impl<T: Scalar> QuasiStatic<T> {
    /// For `n_hubs` hubs and `n_wheels` wheels.
    pub fn new(n_hubs: usize, n_wheels: usize) -> Self {
        let zero = T::of(0.0);
        QuasiStatic {
            warm: vec![[f64::NAN; 2]; n_hubs],
            pass: 0,
            kinematics_ready: false,
            contacts: vec![(Contact::default(), zero); n_wheels],
            inertia: vec![
                AddedInertia {
                    g: [zero; MAX_DOF],
                    mass: 0.0
                };
                n_hubs
            ],
            bias: vec![zero; n_hubs],
            acceleration: vec![zero; n_hubs],
            saturated: None,
        }
    }

    /// The working memory for a run of `combination` (with `n_hubs` hubs) under `settings`,
    /// if its wheels are quasi-static.
    pub fn of(combination: &Combination, settings: &Settings, n_hubs: usize) -> Option<Self> {
        let model = settings.wheels.unwrap_or(combination.spec.wheels);
        (model == WheelModel::QuasiStatic).then(|| Self::new(n_hubs, combination.wheels.len()))
    }

    /// At the start of an evaluation: the first pass takes the hubs' spin as steady.
    pub fn start(&mut self) {
        self.acceleration.fill(T::of(0.0));
        self.pass = 0;
        self.kinematics_ready = false;
    }
}

/// One hub's balance in this evaluation: its torques and its tyres' contact slips.
pub struct HubBalance<'a, T> {
    /// The hub.
    pub hub: &'a Hub,
    /// Drive torque on it \[N·m\].
    pub drive: T,
    /// Resisting torque ≥ 0: brake plus rolling resistance on the tyres' loads \[N·m\].
    pub resist: T,
    /// I Ω̇ of the hub's spin as the last pass of this evaluation had it \[N·m\]: the torque
    /// its inertia takes while the wheel rolls with its contacts ([`rolling_rate`]).
    pub inertia_torque: T,
    /// Per wheel (all of the combination): its contact and tan α.
    pub slips: &'a [(Contact<T>, T)],
    /// Per wheel: vertical load \[N\].
    pub fz: &'a [T],
    /// Per wheel: the road's friction scale \[-\].
    pub friction: &'a [f64],
}

impl<T: Scalar> HubBalance<'_, T> {
    /// The balance's residual g(V_r) \[N·m\] with every input's derivative (the implicit
    /// function's last Newton step).
    fn residual(&self, wheels: &WheelForces<T>, v: T) -> T {
        let hub = self.hub;
        let mut fx = T::of(0.0);
        let mut vx_sum = T::of(0.0);
        for &w in &hub.wheels[..hub.n_wheels] {
            let (contact, tan_alpha) = &self.slips[w];
            let vx = contact.vx;
            let kappa = (v - vx) / vx.abs().max(T::of(LOW_SPEED));
            fx += wheels.longitudinal_force(w, vx, kappa, *tan_alpha, self.fz[w], self.friction[w]);
            vx_sum += vx;
        }
        self.drive
            - fx * hub.radius
            - self.resist * fade(vx_sum, hub.n_wheels)
            - self.inertia_torque
    }

    /// The residual g(V_r) \[N·m\] and its slope dg/dV_r on the values, from the hub's tyres'
    /// `curves` (in the order of its wheels) and the resisting torque `resisting` (the faded
    /// T_resist, which does not depend on V_r).
    fn residual_slope(&self, curves: &[WheelCurve<'_>], resisting: f64, v: f64) -> (f64, f64) {
        let hub = self.hub;
        let (mut fx, mut slope) = (0.0, 0.0);
        for (k, &w) in hub.wheels[..hub.n_wheels].iter().enumerate() {
            let vx = self.slips[w].0.vx.re();
            let den = vx.abs().max(LOW_SPEED);
            let f = curves[k].at(Dual::new((v - vx) / den, 1.0));
            fx += f.re;
            slope += f.eps / den;
        }
        let g = self.drive.re() - fx * hub.radius - resisting - self.inertia_torque.re();
        (g, -slope * hub.radius)
    }

    /// The sum of the hub's contact speeds \[m/s\] and the smallest slip reference speed
    /// max(|V_x|, V_low) of its tyres \[m/s\].
    fn speeds(&self) -> (f64, f64) {
        let hub = self.hub;
        let (mut sum, mut den) = (0.0, f64::INFINITY);
        for &w in &hub.wheels[..hub.n_wheels] {
            let vx = self.slips[w].0.vx.re();
            sum += vx;
            den = den.min(vx.abs().max(LOW_SPEED));
        }
        (sum, den)
    }

    /// Solves the balance for the rolling speed V_r \[m/s\], from `warm` (the slip of the
    /// last solution, or NaN: roll with the contacts), which it updates. Returns V_r (in a
    /// dual number with its derivative, by one Newton step at the solution: the implicit
    /// function's) and whether the hub is saturated (no root on the stable side of its tyres'
    /// peak: the best iterate is returned).
    pub fn solve(&self, wheels: &WheelForces<T>, warm: &mut f64) -> (T, bool) {
        let hub = self.hub;
        let (sum, den) = self.speeds();
        let mean = sum / hub.n_wheels as f64;
        let resisting = self.resist.re() * fade(sum, hub.n_wheels);
        // A hub without load passes no force: it rolls with its contacts.
        if hub.wheels[..hub.n_wheels]
            .iter()
            .all(|&w| self.fz[w].re() <= 0.0)
        {
            *warm = 0.0;
            return (T::of(mean), false);
        }
        let mut curves = [WheelCurve::Unloaded; 4];
        for (k, &w) in hub.wheels[..hub.n_wheels].iter().enumerate() {
            let (contact, tan_alpha) = &self.slips[w];
            curves[k] = wheels.longitudinal_curve(
                w,
                contact.vx.re(),
                tan_alpha.re(),
                self.fz[w].re(),
                self.friction[w],
            );
        }
        // The warm start is the hub's slip (V_r − V̄_x)/V_ref: it changes less between
        // evaluations than the rolling speed, which follows the contacts.
        let mut v = if warm.is_finite() {
            mean + *warm * den
        } else {
            mean
        };
        let mut slope = 0.0;
        let mut converged = false;
        for attempt in 0..2 {
            for _ in 0..MAX_ITERATIONS {
                let (g, dg) = self.residual_slope(&curves[..hub.n_wheels], resisting, v);
                slope = dg;
                if slope >= 0.0 || slope.is_nan() {
                    break;
                }
                // A step of at most half the slip range keeps the iteration on the curve.
                let step = (g / slope).clamp(-0.5 * den, 0.5 * den);
                v -= step;
                if step.abs() <= SLIP_TOLERANCE * den {
                    converged = true;
                    break;
                }
            }
            if converged || attempt == 1 {
                break;
            }
            // From the warm start past the peak: once more from free rolling.
            v = mean;
        }
        if !v.is_finite() {
            v = mean;
        }
        *warm = (v - mean) / den;
        let saturated = !converged;
        if T::DERIVATIVE && converged {
            let g = self.residual(wheels, T::of(v));
            (T::of(v) - g / slope, saturated)
        } else {
            (T::of(v), saturated)
        }
    }
}

/// clamp(V̄_x / V_low, −1, 1) from the sum of a hub's `n` contact speeds: how much of the
/// resisting torque acts (against the motion, vanishing at rest).
fn fade<S: Scalar>(vx_sum: S, n: usize) -> S {
    (vx_sum / (n as f64 * LOW_SPEED)).clamp(-1.0, 1.0)
}

/// The hub's rolling speed V̄ (its tyres' mean V_x = h·v_P) as a speed of the chain, and the
/// bias of its rate: V̄ = gᵀ s and dV̄/dt = gᵀ ṡ + c, with g = hᵀ J_P and
/// c = h·(β_C − ω² (P − C)) + ω V_y (the heading turning with its unit; the steer rate's share
/// δ̇ V_y is left out). With the rolling wheel's spin Ω = V̄/r, its inertia I is the added
/// inertia I/r² along g in the chain's equations (`dynamics.rs`) and takes the torque
/// I (gᵀ ṡ + c)/r. `beta` holds every unit's CoG bias acceleration (`Chain::bias_accelerations`).
pub fn rolling_rate<T: Scalar>(
    hub: &Hub,
    contacts: &[(Contact<T>, T)],
    chain: &Chain,
    pose: &Pose<T>,
    motion: &Motion<T>,
    beta: &[V2<T>; MAX_UNITS],
) -> (AddedInertia<T>, T) {
    let n = chain.n_dof();
    let i = hub.unit;
    let share = 1.0 / hub.n_wheels as f64;
    let mut g = [T::of(0.0); MAX_DOF];
    let mut c = T::of(0.0);
    let mut cols = [[T::of(0.0); 2]; MAX_DOF];
    let w_i = motion.yaw_rate[i];
    for &w in &hub.wheels[..hub.n_wheels] {
        let contact = &contacts[w].0;
        let h = contact.heading;
        chain.jacobian(pose, i, contact.rho, &mut cols);
        for (ga, col) in g.iter_mut().zip(&cols).take(n) {
            *ga += (h[0] * col[0] + h[1] * col[1]) * share;
        }
        let r = [
            contact.rho[0] - pose.com[i][0],
            contact.rho[1] - pose.com[i][1],
        ];
        let bias = [beta[i][0] - w_i * w_i * r[0], beta[i][1] - w_i * w_i * r[1]];
        c += ((h[0] * bias[0] + h[1] * bias[1]) + w_i * contact.vy) * share;
    }
    (
        AddedInertia {
            g,
            mass: hub.inertia / (hub.radius * hub.radius),
        },
        c,
    )
}
