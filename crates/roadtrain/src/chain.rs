//! Kinematics of the articulated chain (docs/model.md, Kinematics), in the tractor frame.
//!
//! Unit 0 is the towing unit; hinge j joins unit j−1 and unit j at K_j. The generalised speeds
//! are s = (v0, u0, ω0, φ̇1, …, φ̇_{N−1}): the velocity of the towing unit's centre of gravity
//! C0 in its own frame, its yaw rate, and the articulation rates, with φ_j = ψ_{j−1} − ψ_j.
//! Every velocity is a linear map of s, V_P = J_P s; these maps are shared by the equations of
//! motion and the linearisation. Nothing here allocates. State-dependent quantities are
//! generic over the number type ([`Scalar`]: `f64`, or dual numbers for the exact Jacobian).

use crate::scalar::Scalar;

/// Most units a chain may have (a triple road train with dollies has 6).
pub const MAX_UNITS: usize = 8;
/// Most generalised speeds: N + 2.
pub const MAX_DOF: usize = MAX_UNITS + 2;

/// A plane vector \[x, y\].
pub type Vec2 = [f64; 2];

/// A plane vector of state-dependent numbers.
pub type V2<T> = [T; 2];

/// A constant vector as a [`V2`].
#[inline]
pub fn lift<T: Scalar>(p: Vec2) -> V2<T> {
    [T::of(p[0]), T::of(p[1])]
}

/// The zero vector.
#[inline]
pub fn zero<T: Scalar>() -> V2<T> {
    [T::of(0.0); 2]
}

/// Scalar cross product a × b = a_x b_y − a_y b_x.
#[inline]
pub fn cross<T: Scalar>(a: V2<T>, b: V2<T>) -> T {
    a[0] * b[1] - a[1] * b[0]
}

#[inline]
fn sub<T: Scalar>(a: V2<T>, b: V2<T>) -> V2<T> {
    [a[0] - b[0], a[1] - b[1]]
}

/// Chain geometry: coupling stations of each unit relative to its centre of gravity.
#[derive(Debug, Clone)]
pub struct Chain {
    n: usize,
    /// p^f_i: front coupling of unit i (unit frame), used for i ≥ 1.
    front: [Vec2; MAX_UNITS],
    /// p^r_i: rear coupling of unit i (unit frame), used for i ≤ N−2.
    rear: [Vec2; MAX_UNITS],
}

/// Positions and orientations of every unit for one set of articulation angles.
#[derive(Debug, Clone, Copy)]
pub struct Pose<T = f64> {
    /// Number of units.
    pub n: usize,
    /// Heading of unit i relative to unit 0: ψ_0 = 0, ψ_j = ψ_{j−1} − φ_j.
    pub psi: [T; MAX_UNITS],
    /// cos ψ_i.
    pub cos: [T; MAX_UNITS],
    /// sin ψ_i.
    pub sin: [T; MAX_UNITS],
    /// ρ_Ci: centre of gravity of unit i relative to C0, tractor frame.
    pub com: [V2<T>; MAX_UNITS],
    /// ρ_Kj: hinge j relative to C0 (index 0 unused).
    pub hinge: [V2<T>; MAX_UNITS],
}

impl<T: Scalar> Default for Pose<T> {
    /// The pose of a straight chain before [`Chain::pose`] fills it.
    fn default() -> Self {
        Pose {
            n: 0,
            psi: [T::of(0.0); MAX_UNITS],
            cos: [T::of(1.0); MAX_UNITS],
            sin: [T::of(0.0); MAX_UNITS],
            com: [zero(); MAX_UNITS],
            hinge: [zero(); MAX_UNITS],
        }
    }
}

impl<T: Scalar> Pose<T> {
    /// Rotates a unit-frame vector of unit i into the tractor frame: R_i p.
    #[inline]
    pub fn to_tractor(&self, i: usize, p: V2<T>) -> V2<T> {
        let (c, s) = (self.cos[i], self.sin[i]);
        [c * p[0] - s * p[1], s * p[0] + c * p[1]]
    }

    /// Rotates a tractor-frame vector into unit i's frame: R_iᵀ v.
    #[inline]
    pub fn to_unit(&self, i: usize, v: V2<T>) -> V2<T> {
        let (c, s) = (self.cos[i], self.sin[i]);
        [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
    }

    /// Position relative to C0 (tractor frame) of a point p given in unit i's frame.
    #[inline]
    pub fn point(&self, i: usize, p: V2<T>) -> V2<T> {
        let r = self.to_tractor(i, p);
        [self.com[i][0] + r[0], self.com[i][1] + r[1]]
    }
}

/// Velocities of every unit for one state.
#[derive(Debug, Clone, Copy)]
pub struct Motion<T = f64> {
    /// V_Ci, tractor frame \[m/s\].
    pub com_velocity: [V2<T>; MAX_UNITS],
    /// ω_i = ω0 − Σ_{j≤i} φ̇_j \[rad/s\].
    pub yaw_rate: [T; MAX_UNITS],
}

impl<T: Scalar> Default for Motion<T> {
    fn default() -> Self {
        Motion {
            com_velocity: [zero(); MAX_UNITS],
            yaw_rate: [T::of(0.0); MAX_UNITS],
        }
    }
}

impl<T: Scalar> Motion<T> {
    /// Velocity (tractor frame) of the point at ρ (relative to C0, tractor frame) fixed to
    /// unit i: V_Ci + ω_i z × (ρ − ρ_Ci).
    #[inline]
    pub fn point_velocity(&self, pose: &Pose<T>, i: usize, rho: V2<T>) -> V2<T> {
        let r = sub(rho, pose.com[i]);
        let w = self.yaw_rate[i];
        [
            self.com_velocity[i][0] - w * r[1],
            self.com_velocity[i][1] + w * r[0],
        ]
    }
}

impl Chain {
    /// Chain of `n` units with front and rear coupling stations (unit frames; entries that do
    /// not exist are ignored). Panics if `n` is 0 or exceeds [`MAX_UNITS`].
    pub fn new(front: &[Vec2], rear: &[Vec2]) -> Self {
        let n = front.len();
        assert!(
            (1..=MAX_UNITS).contains(&n),
            "a chain has 1 … {MAX_UNITS} units"
        );
        assert_eq!(rear.len(), n);
        let mut c = Chain {
            n,
            front: [[0.0; 2]; MAX_UNITS],
            rear: [[0.0; 2]; MAX_UNITS],
        };
        c.front[..n].copy_from_slice(front);
        c.rear[..n].copy_from_slice(rear);
        c
    }

    /// Number of units N.
    pub fn n_units(&self) -> usize {
        self.n
    }

    /// Number of generalised speeds, N + 2.
    pub fn n_dof(&self) -> usize {
        self.n + 2
    }

    /// Front coupling station of unit i (unit frame).
    pub fn front_coupling(&self, i: usize) -> Vec2 {
        self.front[i]
    }

    /// Rear coupling station of unit i (unit frame).
    pub fn rear_coupling(&self, i: usize) -> Vec2 {
        self.rear[i]
    }

    /// Pose for articulation angles `phi` (`phi[j-1]` = φ_j; docs/model.md, Kinematics).
    pub fn pose<T: Scalar>(&self, phi: &[T], pose: &mut Pose<T>) {
        pose.n = self.n;
        pose.psi[0] = T::of(0.0);
        pose.cos[0] = T::of(1.0);
        pose.sin[0] = T::of(0.0);
        pose.com[0] = zero();
        pose.hinge[0] = zero();
        for j in 1..self.n {
            let psi = pose.psi[j - 1] - phi[j - 1];
            pose.psi[j] = psi;
            let (s, c) = psi.sin_cos();
            pose.sin[j] = s;
            pose.cos[j] = c;
            let k = pose.point(j - 1, lift(self.rear[j - 1]));
            pose.hinge[j] = k;
            let f = pose.to_tractor(j, lift(self.front[j]));
            pose.com[j] = [k[0] - f[0], k[1] - f[1]];
        }
    }

    /// Velocities of every unit for speeds s (docs/model.md, Kinematics).
    pub fn motion<T: Scalar>(&self, pose: &Pose<T>, s: &[T], motion: &mut Motion<T>) {
        let (v0, u0, w0) = (s[0], s[1], s[2]);
        motion.com_velocity[0] = [v0, u0];
        motion.yaw_rate[0] = w0;
        for j in 1..self.n {
            // Hinge j moves with unit j−1; unit j turns about it at ω_j.
            let vk = motion.point_velocity(pose, j - 1, pose.hinge[j]);
            let w = motion.yaw_rate[j - 1] - s[2 + j];
            motion.yaw_rate[j] = w;
            let r = sub(pose.com[j], pose.hinge[j]);
            motion.com_velocity[j] = [vk[0] - w * r[1], vk[1] + w * r[0]];
        }
    }

    /// Columns of J_P for a point at ρ (relative to C0, tractor frame) on unit i, model.md
    /// §4.3: v0 ↦ (1,0), u0 ↦ (0,1), ω0 ↦ z×ρ, φ̇_j ↦ −z×(ρ − ρ_Kj) for j ≤ i, else 0.
    pub fn jacobian<T: Scalar>(
        &self,
        pose: &Pose<T>,
        i: usize,
        rho: V2<T>,
        cols: &mut [V2<T>; MAX_DOF],
    ) {
        cols[0] = lift([1.0, 0.0]);
        cols[1] = lift([0.0, 1.0]);
        cols[2] = [-rho[1], rho[0]];
        for j in 1..self.n {
            cols[2 + j] = if j <= i {
                let r = sub(rho, pose.hinge[j]);
                [r[1], -r[0]]
            } else {
                zero()
            };
        }
    }

    /// Velocity-product accelerations β_Ci = J̇_Ci s of every centre of gravity (model.md
    /// §4.5): frame rotation of C0, then the centripetal terms of each unit in turn.
    pub fn bias_accelerations<T: Scalar>(
        &self,
        pose: &Pose<T>,
        s: &[T],
        motion: &Motion<T>,
        beta: &mut [V2<T>; MAX_UNITS],
    ) {
        let (v0, u0, w0) = (s[0], s[1], s[2]);
        beta[0] = [-w0 * u0, w0 * v0];
        for j in 1..self.n {
            let wp = motion.yaw_rate[j - 1];
            let w = motion.yaw_rate[j];
            let a = sub(pose.hinge[j], pose.com[j - 1]);
            let b = sub(pose.com[j], pose.hinge[j]);
            beta[j] = [
                beta[j - 1][0] - wp * wp * a[0] - w * w * b[0],
                beta[j - 1][1] - wp * wp * a[1] - w * w * b[1],
            ];
        }
    }
}
