//! Equations of motion of the chain (model.md §4.4–4.8): M(φ) ṡ + b(φ, s) = Q, Kane's form,
//! evaluated in the tractor frame. This is the corrected model — not the paper's Eq. (14),
//! whose first three rows drop the trailer inertia (erratum E10).
//!
//! All work is on fixed-size arrays and one reused matrix: nothing allocates per call.

use nalgebra::{DMatrix, DVector};

use crate::chain::{cross, Chain, Motion, Pose, Vec2, MAX_DOF, MAX_UNITS};
use crate::vehicle::Combination;

/// Resultant of the applied (tyre) forces on one unit, in the tractor frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UnitLoad {
    /// Σ F_w over the unit's wheels \[N\].
    pub force: Vec2,
    /// Σ ρ_w × F_w about C0, plus any pure yaw moments on the unit \[N·m\].
    pub moment: f64,
}

/// The mass matrix was not positive definite (non-finite input).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the mass matrix is not positive definite (non-finite state?)")]
pub struct SingularMassMatrix;

/// Inertia of the chain and the solver workspace.
#[derive(Debug, Clone)]
pub struct Dynamics {
    chain: Chain,
    mass: [f64; MAX_UNITS],
    inertia: [f64; MAX_UNITS],
    m: DMatrix<f64>,
    rhs: DVector<f64>,
}

impl Dynamics {
    /// From a chain and each unit's mass \[kg\] and yaw inertia about its CoG \[kg·m²\].
    pub fn new(chain: Chain, mass: &[f64], inertia: &[f64]) -> Self {
        let n = chain.n_units();
        assert_eq!(mass.len(), n);
        assert_eq!(inertia.len(), n);
        let mut d = Dynamics {
            m: DMatrix::zeros(n + 2, n + 2),
            rhs: DVector::zeros(n + 2),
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

    /// Mass matrix M(φ) = Σ_i m_i J_Ciᵀ J_Ci + I_i w_iᵀ w_i (model.md §4.4) into `out`
    /// (n × n, n = N + 2).
    pub fn mass_matrix(&self, pose: &Pose, out: &mut DMatrix<f64>) {
        let n = self.chain.n_dof();
        out.fill(0.0);
        let mut cols = [[0.0; 2]; MAX_DOF];
        for i in 0..self.chain.n_units() {
            self.chain.jacobian(pose, i, pose.com[i], &mut cols);
            let (m, inertia) = (self.mass[i], self.inertia[i]);
            for a in 0..n {
                let wa = angular_row(i, a);
                for b in a..n {
                    let v = m * (cols[a][0] * cols[b][0] + cols[a][1] * cols[b][1])
                        + inertia * wa * angular_row(i, b);
                    out[(a, b)] += v;
                }
            }
        }
        for a in 0..n {
            for b in 0..a {
                out[(a, b)] = out[(b, a)];
            }
        }
    }

    /// Bias b(φ, s) = Σ_i m_i J_Ciᵀ β_i (model.md §4.5) into `out`.
    pub fn bias(&self, pose: &Pose, s: &[f64], motion: &Motion, out: &mut [f64]) {
        let n = self.chain.n_dof();
        let mut beta = [[0.0; 2]; MAX_UNITS];
        self.chain.bias_accelerations(pose, s, motion, &mut beta);
        out[..n].fill(0.0);
        let mut cols = [[0.0; 2]; MAX_DOF];
        for i in 0..self.chain.n_units() {
            self.chain.jacobian(pose, i, pose.com[i], &mut cols);
            let m = self.mass[i];
            for a in 0..n {
                out[a] += m * (cols[a][0] * beta[i][0] + cols[a][1] * beta[i][1]);
            }
        }
    }

    /// Generalised forces Q = Σ_w J_wᵀ F_w (model.md §4.6) from the per-unit resultants:
    /// Q_v0 = ΣF_x, Q_u0 = ΣF_y, Q_ω0 = Σ moments about C0,
    /// Q_φ̇j = −Σ_{i≥j} (moment_i − ρ_Kj × F_i).
    pub fn generalised_forces(&self, pose: &Pose, loads: &[UnitLoad], q: &mut [f64]) {
        let n_units = self.chain.n_units();
        let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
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
            let mut about_k = 0.0;
            for l in &loads[j..n_units] {
                about_k += l.moment - cross(k, l.force);
            }
            q[2 + j] = -about_k;
        }
    }

    /// Solves M ṡ = Q − b for ṡ (Cholesky), model.md §4.7. `q` holds Q on entry.
    pub fn accelerations(
        &mut self,
        pose: &Pose,
        s: &[f64],
        motion: &Motion,
        q: &[f64],
        sdot: &mut [f64],
    ) -> Result<(), SingularMassMatrix> {
        let n = self.chain.n_dof();
        let mut b = [0.0; MAX_DOF];
        self.bias(pose, s, motion, &mut b);
        let mut m = std::mem::replace(&mut self.m, DMatrix::zeros(0, 0));
        self.mass_matrix(pose, &mut m);
        for a in 0..n {
            self.rhs[a] = q[a] - b[a];
        }
        let Some(chol) = nalgebra::Cholesky::new(m) else {
            self.m = DMatrix::zeros(n, n);
            return Err(SingularMassMatrix);
        };
        chol.solve_mut(&mut self.rhs);
        self.m = chol.unpack_dirty();
        sdot[..n].copy_from_slice(&self.rhs.as_slice()[..n]);
        Ok(())
    }

    /// Accelerations of every centre of gravity, a_Ci = J_Ci ṡ + β_i (tractor frame).
    pub fn com_accelerations(
        &self,
        pose: &Pose,
        s: &[f64],
        sdot: &[f64],
        motion: &Motion,
        out: &mut [Vec2; MAX_UNITS],
    ) {
        let n = self.chain.n_dof();
        self.chain.bias_accelerations(pose, s, motion, out);
        let mut cols = [[0.0; 2]; MAX_DOF];
        for (i, a) in out.iter_mut().enumerate().take(self.chain.n_units()) {
            self.chain.jacobian(pose, i, pose.com[i], &mut cols);
            for (c, sd) in cols[..n].iter().zip(&sdot[..n]) {
                a[0] += c[0] * sd;
                a[1] += c[1] * sd;
            }
        }
    }

    /// Coupling forces Λ_j = Σ_{i≥j} (m_i a_Ci − F_i), the force unit j−1 exerts on unit j
    /// at hinge j, tractor frame (model.md §4.8). `out[0]` is unused (zero).
    pub fn coupling_forces(
        &self,
        accelerations: &[Vec2; MAX_UNITS],
        loads: &[UnitLoad],
        out: &mut [Vec2; MAX_UNITS],
    ) {
        let n = self.chain.n_units();
        let mut acc = [0.0, 0.0];
        out[0] = [0.0, 0.0];
        for i in (1..n).rev() {
            acc[0] += self.mass[i] * accelerations[i][0] - loads[i].force[0];
            acc[1] += self.mass[i] * accelerations[i][1] - loads[i].force[1];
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

/// Entry a of w_i, the angular-rate row of unit i: ω_i = ω0 − Σ_{j≤i} φ̇_j.
#[inline]
fn angular_row(i: usize, a: usize) -> f64 {
    match a {
        2 => 1.0,
        a if a >= 3 && a - 2 <= i => -1.0,
        _ => 0.0,
    }
}
