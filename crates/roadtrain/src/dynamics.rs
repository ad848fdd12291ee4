//! Equations of motion of the chain (docs/model.md, Equations of motion): M(φ) ṡ + b(φ, s) = Q, Kane's form,
//! evaluated in the tractor frame. This is the corrected model — not the paper's Eq. (14),
//! whose first three rows drop the trailer inertia (erratum E10).
//!
//! All work is on fixed-size arrays: nothing allocates per call. State-dependent quantities
//! are generic over the number type ([`Scalar`]).

use crate::chain::{cross, zero, Chain, Motion, Pose, Vec2, MAX_DOF, MAX_UNITS, V2};
use crate::scalar::Scalar;
use crate::vehicle::Combination;

/// Resultant of the applied (tyre) forces on one unit, in the tractor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitLoad<T = f64> {
    /// Σ F_w over the unit's wheels \[N\].
    pub force: V2<T>,
    /// Σ ρ_w × F_w about C0, plus any pure yaw moments on the unit \[N·m\].
    pub moment: T,
}

impl<T: Scalar> Default for UnitLoad<T> {
    fn default() -> Self {
        UnitLoad {
            force: zero(),
            moment: T::of(0.0),
        }
    }
}

/// An inertia m \[kg\] that moves with the speed gᵀ s of the chain's generalised speeds s.
#[derive(Debug, Clone, Copy)]
pub struct AddedInertia<T = f64> {
    /// The speed's coefficients g (a velocity's direction in the generalised speeds).
    pub g: [T; MAX_DOF],
    /// The inertia \[kg\].
    pub mass: f64,
}

/// A mass matrix (n ≤ [`MAX_DOF`]), row-major in a fixed array.
pub type MassMatrix<T = f64> = [[T; MAX_DOF]; MAX_DOF];

/// The mass matrix was not positive definite (non-finite input).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the mass matrix is not positive definite (non-finite state?)")]
pub struct SingularMassMatrix;

/// Inertia of the chain.
#[derive(Debug, Clone)]
pub struct Dynamics {
    chain: Chain,
    mass: [f64; MAX_UNITS],
    inertia: [f64; MAX_UNITS],
}

impl Dynamics {
    /// From a chain and each unit's mass \[kg\] and yaw inertia about its CoG \[kg·m²\].
    pub fn new(chain: Chain, mass: &[f64], inertia: &[f64]) -> Self {
        let n = chain.n_units();
        assert_eq!(mass.len(), n);
        assert_eq!(inertia.len(), n);
        let mut d = Dynamics {
            chain,
            mass: [0.0; MAX_UNITS],
            inertia: [0.0; MAX_UNITS],
        };
        d.mass[..n].copy_from_slice(mass);
        d.inertia[..n].copy_from_slice(inertia);
        d
    }

    /// The dynamics of a validated combination.
    pub fn of(c: &Combination) -> Self {
        let station = |k: Option<crate::vehicle::Coupling>| [k.map_or(0.0, |k| k.x), 0.0];
        let front: Vec<Vec2> = c.units.iter().map(|u| station(u.front_coupling)).collect();
        let rear: Vec<Vec2> = c.units.iter().map(|u| station(u.rear_coupling)).collect();
        let mass: Vec<f64> = c.units.iter().map(|u| u.mass).collect();
        let inertia: Vec<f64> = c.units.iter().map(|u| u.yaw_inertia).collect();
        Dynamics::new(Chain::new(&front, &rear), &mass, &inertia)
    }

    /// The chain kinematics.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Mass of unit i \[kg\].
    pub fn mass(&self, i: usize) -> f64 {
        self.mass[i]
    }

    /// Yaw inertia of unit i \[kg·m²\].
    pub fn yaw_inertia(&self, i: usize) -> f64 {
        self.inertia[i]
    }

    /// Mass matrix M(φ) = Σ_i m_i J_Ciᵀ J_Ci + I_i w_iᵀ w_i (docs/model.md, Equations of motion) into `out`
    /// (its leading n × n block, n = N + 2).
    pub fn mass_matrix<T: Scalar>(&self, pose: &Pose<T>, out: &mut MassMatrix<T>) {
        let n = self.chain.n_dof();
        for row in out.iter_mut().take(n) {
            row[..n].fill(T::of(0.0));
        }
        let mut cols = [zero(); MAX_DOF];
        for i in 0..self.chain.n_units() {
            self.chain.jacobian(pose, i, pose.com[i], &mut cols);
            let (m, inertia) = (self.mass[i], self.inertia[i]);
            for a in 0..n {
                let wa = angular_row(i, a);
                for b in a..n {
                    let v = (cols[a][0] * cols[b][0] + cols[a][1] * cols[b][1]) * m
                        + inertia * wa * angular_row(i, b);
                    out[a][b] += v;
                }
            }
        }
        for a in 0..n {
            for b in 0..a {
                out[a][b] = out[b][a];
            }
        }
    }

    /// Bias b(φ, s) = Σ_i m_i J_Ciᵀ β_i (docs/model.md, Equations of motion) into `out`.
    pub fn bias<T: Scalar>(&self, pose: &Pose<T>, s: &[T], motion: &Motion<T>, out: &mut [T]) {
        let n = self.chain.n_dof();
        let mut beta = [zero(); MAX_UNITS];
        self.chain.bias_accelerations(pose, s, motion, &mut beta);
        out[..n].fill(T::of(0.0));
        let mut cols = [zero(); MAX_DOF];
        for i in 0..self.chain.n_units() {
            self.chain.jacobian(pose, i, pose.com[i], &mut cols);
            let m = self.mass[i];
            for a in 0..n {
                out[a] += (cols[a][0] * beta[i][0] + cols[a][1] * beta[i][1]) * m;
            }
        }
    }

    /// Generalised forces Q = Σ_w J_wᵀ F_w (docs/model.md, Equations of motion) from the per-unit resultants:
    /// Q_v0 = ΣF_x, Q_u0 = ΣF_y, Q_ω0 = Σ moments about C0,
    /// Q_φ̇j = −Σ_{i≥j} (moment_i − ρ_Kj × F_i).
    pub fn generalised_forces<T: Scalar>(
        &self,
        pose: &Pose<T>,
        loads: &[UnitLoad<T>],
        q: &mut [T],
    ) {
        let n_units = self.chain.n_units();
        let (mut fx, mut fy, mut mz) = (T::of(0.0), T::of(0.0), T::of(0.0));
        for l in &loads[..n_units] {
            fx += l.force[0];
            fy += l.force[1];
            mz += l.moment;
        }
        q[0] = fx;
        q[1] = fy;
        q[2] = mz;
        for j in 1..n_units {
            let k = pose.hinge[j];
            let mut about_k = T::of(0.0);
            for l in &loads[j..n_units] {
                about_k += l.moment - cross(k, l.force);
            }
            q[2 + j] = -about_k;
        }
    }

    /// Solves M ṡ = Q − b for ṡ (Cholesky; docs/model.md, Equations of motion). `q` holds Q on entry.
    pub fn accelerations<T: Scalar>(
        &self,
        pose: &Pose<T>,
        s: &[T],
        motion: &Motion<T>,
        q: &[T],
        sdot: &mut [T],
    ) -> Result<(), SingularMassMatrix> {
        self.accelerations_with(pose, s, motion, q, &[], sdot)
    }

    /// Solves (M + Σ_h m_h g_h g_hᵀ) ṡ = Q − b: the chain carrying `added` inertias m_h that
    /// move with the speeds g_hᵀ s (a rolling wheel's spin, `wheel_slip.rs`; their bias terms
    /// are the caller's, in Q).
    pub fn accelerations_with<T: Scalar>(
        &self,
        pose: &Pose<T>,
        s: &[T],
        motion: &Motion<T>,
        q: &[T],
        added: &[AddedInertia<T>],
        sdot: &mut [T],
    ) -> Result<(), SingularMassMatrix> {
        self.factor(pose, s, motion, added).solve(q, sdot)
    }

    /// The mass matrix with `added` inertias, factorised, and the bias b of state (pose, s):
    /// what the load passes of one evaluation share, their forces Q apart.
    pub fn factor<T: Scalar>(
        &self,
        pose: &Pose<T>,
        s: &[T],
        motion: &Motion<T>,
        added: &[AddedInertia<T>],
    ) -> FactoredMass<T> {
        let n = self.chain.n_dof();
        let mut bias = [T::of(0.0); MAX_DOF];
        self.bias(pose, s, motion, &mut bias);
        let mut m = [[T::of(0.0); MAX_DOF]; MAX_DOF];
        self.mass_matrix(pose, &mut m);
        for x in added {
            for a in 0..n {
                for c in 0..n {
                    m[a][c] += x.g[a] * x.g[c] * x.mass;
                }
            }
        }
        let positive = cholesky_factor(&mut m, n).is_ok();
        FactoredMass {
            l: m,
            bias,
            n,
            positive,
        }
    }

    /// Accelerations of every centre of gravity, a_Ci = J_Ci ṡ + β_i (tractor frame).
    pub fn com_accelerations<T: Scalar>(
        &self,
        pose: &Pose<T>,
        s: &[T],
        sdot: &[T],
        motion: &Motion<T>,
        out: &mut [V2<T>; MAX_UNITS],
    ) {
        let n = self.chain.n_dof();
        self.chain.bias_accelerations(pose, s, motion, out);
        let mut cols = [zero(); MAX_DOF];
        for (i, a) in out.iter_mut().enumerate().take(self.chain.n_units()) {
            self.chain.jacobian(pose, i, pose.com[i], &mut cols);
            for (c, &sd) in cols[..n].iter().zip(&sdot[..n]) {
                a[0] += c[0] * sd;
                a[1] += c[1] * sd;
            }
        }
    }

    /// Coupling forces Λ_j = Σ_{i≥j} (m_i a_Ci − F_i), the force unit j−1 exerts on unit j
    /// at hinge j, tractor frame (docs/model.md, Equations of motion). `out[0]` is unused (zero).
    pub fn coupling_forces<T: Scalar>(
        &self,
        accelerations: &[V2<T>; MAX_UNITS],
        loads: &[UnitLoad<T>],
        out: &mut [V2<T>; MAX_UNITS],
    ) {
        let n = self.chain.n_units();
        let mut acc = zero::<T>();
        out[0] = zero();
        for i in (1..n).rev() {
            acc[0] += accelerations[i][0] * self.mass[i] - loads[i].force[0];
            acc[1] += accelerations[i][1] * self.mass[i] - loads[i].force[1];
            out[i] = acc;
        }
    }

    /// Kinetic energy T = ½ Σ m_i |V_Ci|² + I_i ω_i² \[J\].
    pub fn kinetic_energy(&self, motion: &Motion) -> f64 {
        (0..self.chain.n_units())
            .map(|i| {
                let v = motion.com_velocity[i];
                0.5 * (self.mass[i] * (v[0] * v[0] + v[1] * v[1])
                    + self.inertia[i] * motion.yaw_rate[i] * motion.yaw_rate[i])
            })
            .sum()
    }
}

/// Solves M x = b in place (`b` → x) by Cholesky factorisation of the leading n × n block
/// of `m` (overwritten): M = L Lᵀ, then forward and back substitution. Fails unless M is
/// positive definite.
fn cholesky_factor<T: Scalar>(m: &mut MassMatrix<T>, n: usize) -> Result<(), SingularMassMatrix> {
    for j in 0..n {
        let mut d = m[j][j];
        for k in 0..j {
            d -= m[j][k] * m[j][k];
        }
        if d.re() <= 0.0 || !d.is_finite() {
            return Err(SingularMassMatrix);
        }
        let d = d.sqrt();
        m[j][j] = d;
        for i in j + 1..n {
            let mut v = m[i][j];
            for k in 0..j {
                v -= m[i][k] * m[j][k];
            }
            m[i][j] = v / d;
        }
    }
    Ok(())
}

/// The chain's mass matrix as L Lᵀ and its bias at one state ([`Dynamics::factor`]).
#[derive(Debug, Clone, Copy)]
pub struct FactoredMass<T> {
    l: MassMatrix<T>,
    bias: [T; MAX_DOF],
    n: usize,
    positive: bool,
}

impl<T: Scalar> Default for FactoredMass<T> {
    /// No chain yet: every solve is singular.
    fn default() -> Self {
        FactoredMass {
            l: [[T::of(0.0); MAX_DOF]; MAX_DOF],
            bias: [T::of(0.0); MAX_DOF],
            n: 0,
            positive: false,
        }
    }
}

impl<T: Scalar> FactoredMass<T> {
    /// ṡ = (L Lᵀ)⁻¹ (Q − b) into `sdot`, by forward and back substitution.
    pub fn solve(&self, q: &[T], sdot: &mut [T]) -> Result<(), SingularMassMatrix> {
        let (m, n) = (&self.l, self.n);
        for a in 0..n {
            sdot[a] = q[a] - self.bias[a];
        }
        if !self.positive {
            return Err(SingularMassMatrix);
        }
        for i in 0..n {
            let mut v = sdot[i];
            for k in 0..i {
                v -= m[i][k] * sdot[k];
            }
            sdot[i] = v / m[i][i];
        }
        for i in (0..n).rev() {
            let mut v = sdot[i];
            for k in i + 1..n {
                v -= m[k][i] * sdot[k];
            }
            sdot[i] = v / m[i][i];
        }
        Ok(())
    }
}

/// Entry a of w_i, the angular-rate row of unit i: ω_i = ω0 − Σ_{j≤i} φ̇_j.
#[inline]
fn angular_row(i: usize, a: usize) -> f64 {
    match a {
        2 => 1.0,
        a if a >= 3 && a - 2 <= i => -1.0,
        _ => 0.0,
    }
}
