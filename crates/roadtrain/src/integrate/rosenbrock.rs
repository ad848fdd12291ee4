//! A linearly implicit stepper for stiff runs: the Rosenbrock–W method ROS34PW2 of Rang &
//! Angermann (2005, *BIT* 45, "New Rosenbrock W-methods of order 3 for partial differential
//! algebraic equations of index 1"): 4 stages, order 3 with an embedded order-2 solution for
//! error control, L-stable and stiffly accurate. As a W-method it keeps its order with any
//! approximation of the Jacobian, so the Jacobian is a forward-difference one of the whole
//! right-hand side (driver included), formed at the start, after a rejected step, after a
//! restart and every [`Rosenbrock::jacobian_every`] accepted steps — not every step.
//!
//! Each step solves 4 linear systems with one LU factorisation of (1/(hγ))·I − J (partial
//! pivoting, in preallocated buffers: stepping allocates nothing). States whose rate is
//! identically zero ([`Rosenbrock::freeze`]: a model's frozen states) have a zero row in J and
//! zero stages: the Jacobian's columns and the factorisation are formed for the others alone,
//! which leaves every other number as the whole system gives it. In the transformed form of
//! Hairer & Wanner (*Solving ODEs II*, §IV.7, eq. 7.25), with Γ the method's lower-triangular
//! matrix (γ on the diagonal), A = (α_ij):
//!
//!   ((1/(hγ))·I − J) uᵢ = f(t + αᵢh, y + Σⱼ aᵢⱼuⱼ) + Σⱼ (cᵢⱼ/h)·uⱼ + γᵢ·h·∂f/∂t,
//!   y₁ = y + Σ mᵢuᵢ,   ŷ₁ = y + Σ m̂ᵢuᵢ,
//!
//! with a = A·Γ⁻¹, c = diag(1/γ) − Γ⁻¹, m = b·Γ⁻¹ (computed from the published α, γ, b, b̂
//! in [`Rosenbrock::new`]). Dense output is the cubic Hermite interpolant of y and f at the
//! step's ends (3rd order, as the method); f at the end is the next step's first stage.

// The coefficients as published, digit for digit.
#![allow(clippy::excessive_precision)]

use super::{first_step_guess, hermite, rms, OdeSystem, StepError, Stepper};

/// Stages.
const S: usize = 4;
/// γ, the diagonal of Γ.
const GAMMA: f64 = 4.358_665_215_084_590_0e-1;
/// α_ij (strictly lower).
const ALPHA: [[f64; S]; S] = [
    [0.0; S],
    [8.717_330_430_169_180_1e-1, 0.0, 0.0, 0.0],
    [
        8.445_706_001_536_942_3e-1,
        -1.129_906_423_648_418_5e-1,
        0.0,
        0.0,
    ],
    [0.0, 0.0, 1.0, 0.0],
];
/// γ_ij (strictly lower; the diagonal is [`GAMMA`]).
const GAMMA_IJ: [[f64; S]; S] = [
    [0.0; S],
    [-8.717_330_430_169_180_1e-1, 0.0, 0.0, 0.0],
    [
        -9.033_805_701_304_408_2e-1,
        5.418_067_238_809_532_6e-2,
        0.0,
        0.0,
    ],
    [
        2.421_238_070_609_534_6e-1,
        -1.223_250_583_904_514_7,
        5.452_602_553_351_021_4e-1,
        0.0,
    ],
];
/// Weights of the order-3 solution.
const B: [f64; S] = [
    2.421_238_070_609_534_6e-1,
    -1.223_250_583_904_514_7,
    1.545_260_255_335_102_0,
    4.358_665_215_084_590_0e-1,
];
/// Weights of the embedded order-2 solution.
const B_HAT: [f64; S] = [
    3.781_090_314_581_936_9e-1,
    -9.604_229_221_242_317_8e-2,
    0.5,
    2.179_332_607_542_295_0e-1,
];

/// The method's coefficients in transformed form.
#[derive(Debug, Clone)]
struct Tableau {
    /// a = A·Γ⁻¹.
    a: [[f64; S]; S],
    /// c = diag(1/γ) − Γ⁻¹ (strictly lower).
    c: [[f64; S]; S],
    /// m = b·Γ⁻¹.
    m: [f64; S],
    /// m̂ = b̂·Γ⁻¹.
    m_hat: [f64; S],
    /// αᵢ = Σⱼ αᵢⱼ.
    alpha: [f64; S],
    /// γᵢ = Σⱼ γᵢⱼ (diagonal included).
    gamma: [f64; S],
}

impl Tableau {
    fn new() -> Tableau {
        let mut g = GAMMA_IJ;
        for (i, row) in g.iter_mut().enumerate() {
            row[i] = GAMMA;
        }
        // Γ⁻¹ by forward substitution (Γ is lower triangular).
        let mut inv = [[0.0; S]; S];
        for j in 0..S {
            for i in j..S {
                let mut s = if i == j { 1.0 } else { 0.0 };
                for k in j..i {
                    s -= g[i][k] * inv[k][j];
                }
                inv[i][j] = s / g[i][i];
            }
        }
        let mut t = Tableau {
            a: [[0.0; S]; S],
            c: [[0.0; S]; S],
            m: [0.0; S],
            m_hat: [0.0; S],
            alpha: [0.0; S],
            gamma: [0.0; S],
        };
        for i in 0..S {
            for j in 0..S {
                t.a[i][j] = (0..S).map(|k| ALPHA[i][k] * inv[k][j]).sum();
                if j < i {
                    t.c[i][j] = -inv[i][j];
                }
            }
            t.m[i] = (0..S).map(|k| B[k] * inv[k][i]).sum();
            t.m_hat[i] = (0..S).map(|k| B_HAT[k] * inv[k][i]).sum();
            t.alpha[i] = ALPHA[i].iter().sum();
            t.gamma[i] = g[i].iter().sum();
        }
        t
    }
}

/// Adaptive ROS34PW2 with the mixed error norm of [`super::DormandPrince`].
#[derive(Debug, Clone)]
pub struct Rosenbrock {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step \[s\].
    pub h_max: f64,
    /// Smallest step before giving up \[s\].
    pub h_min: f64,
    /// A fixed step \[s\] instead of error control (for convergence studies).
    pub fixed_step: Option<f64>,
    /// Accepted steps between Jacobian refreshes.
    pub jacobian_every: usize,

    tab: Tableau,
    h: f64,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    f: Vec<f64>,
    f_prev: Vec<f64>,
    ft: Vec<f64>,
    jac: Vec<f64>,
    /// The states whose rate can change (all unless frozen), ascending.
    active: Vec<usize>,
    /// The factorisation of the active states' block, and a right-hand side of that size.
    lu: Vec<f64>,
    piv: Vec<usize>,
    rhs_active: Vec<f64>,
    lu_h: f64,
    u: [Vec<f64>; S],
    stage: Vec<f64>,
    fx: Vec<f64>,
    y_new: Vec<f64>,
    squares: Vec<f64>,
    jac_age: usize,
    fresh: bool,
    rejections: usize,
    n_rhs: usize,
    /// Accepted steps so far.
    pub n_accepted: usize,
    /// Rejected steps so far.
    pub n_rejected: usize,
    /// Jacobians formed so far.
    pub n_jacobians: usize,
    /// LU factorisations so far.
    pub n_factorisations: usize,
}

impl Rosenbrock {
    /// A stepper for systems of dimension `n` with tolerances `rtol`, `atol`.
    pub fn new(n: usize, rtol: f64, atol: f64) -> Self {
        let z = vec![0.0; n];
        Rosenbrock {
            rtol,
            atol,
            h_max: f64::INFINITY,
            h_min: 1e-12,
            fixed_step: None,
            jacobian_every: 50,

            tab: Tableau::new(),
            h: 0.0,
            t: 0.0,
            t_prev: 0.0,
            y: z.clone(),
            y_prev: z.clone(),
            f: z.clone(),
            f_prev: z.clone(),
            ft: z.clone(),
            jac: vec![0.0; n * n],
            active: (0..n).collect(),
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            rhs_active: vec![0.0; n],
            lu_h: f64::NAN,
            u: std::array::from_fn(|_| z.clone()),
            stage: z.clone(),
            fx: z.clone(),
            y_new: z.clone(),
            squares: z,
            jac_age: 0,
            fresh: false,
            rejections: 0,
            n_rhs: 0,
            n_accepted: 0,
            n_rejected: 0,
            n_jacobians: 0,
            n_factorisations: 0,
        }
    }

    /// States whose rate is identically zero whatever the state (`frozen[k]`; before the
    /// first step): their Jacobian columns are not formed and they stay out of the
    /// factorisation. Their stages are then zero, as the whole system would give them.
    pub fn freeze(&mut self, frozen: &[bool]) {
        let n = self.y.len();
        assert_eq!(frozen.len(), n, "one flag per state");
        self.active = (0..n).filter(|&k| !frozen[k]).collect();
        let m = self.active.len();
        self.lu = vec![0.0; m * m];
        self.piv = vec![0; m];
        self.rhs_active = vec![0.0; m];
        self.jac.fill(0.0);
        self.lu_h = f64::NAN;
    }

    /// Forward-difference Jacobian ∂f/∂y (column by column, the active states' columns) and
    /// ∂f/∂t at (t, y), f = `self.f`.
    fn jacobian(&mut self, sys: &mut dyn OdeSystem) {
        let n = self.y.len();
        let eps = f64::EPSILON.sqrt();
        self.stage.copy_from_slice(&self.y);
        let jac = &mut self.jac;
        super::forward_jacobian(
            sys,
            self.t,
            &self.f,
            &mut self.stage,
            &mut self.fx,
            self.active.iter().copied(),
            |i, j, v| {
                jac[i * n + j] = v;
            },
        );
        let dt = eps * self.t.abs().max(1.0);
        sys.rhs(self.t + dt, &self.y, &mut self.fx);
        for i in 0..n {
            self.ft[i] = (self.fx[i] - self.f[i]) / dt;
        }
        self.n_rhs += self.active.len() + 1;
        self.n_jacobians += 1;
        self.jac_age = 0;
        self.fresh = true;
        self.lu_h = f64::NAN;
    }

    /// LU factorisation of (1/(hγ))·I − J on the active states, with partial pivoting, in
    /// place; false if singular.
    fn factorise(&mut self, h: f64) -> bool {
        let (n_all, n) = (self.y.len(), self.active.len());
        let diag = 1.0 / (h * GAMMA);
        self.n_factorisations += 1;
        self.lu_h = h;
        for (row, &i) in self.lu.chunks_exact_mut(n).zip(&self.active) {
            for (l, &j) in row.iter_mut().zip(&self.active) {
                *l = -self.jac[i * n_all + j];
            }
        }
        for i in 0..n {
            self.lu[i * n + i] += diag;
        }
        for k in 0..n {
            let (mut p, mut best) = (k, self.lu[k * n + k].abs());
            for i in k + 1..n {
                let v = self.lu[i * n + k].abs();
                if v > best {
                    (p, best) = (i, v);
                }
            }
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            self.piv[k] = p;
            // Rows k and below as slices (no index checks in the update; the same
            // operations in the same order).
            let (upper, lower) = self.lu.split_at_mut((k + 1) * n);
            let row_k = &mut upper[k * n..];
            if p != k {
                row_k.swap_with_slice(&mut lower[(p - k - 1) * n..(p - k) * n]);
            }
            let pivot = row_k[k];
            let row_k = &row_k[k + 1..];
            for row_i in lower.chunks_exact_mut(n) {
                let l = row_i[k] / pivot;
                row_i[k] = l;
                if l != 0.0 {
                    for (a, &b) in row_i[k + 1..].iter_mut().zip(row_k) {
                        *a -= l * b;
                    }
                }
            }
        }
        true
    }

    /// Solves ((1/(hγ))·I − J) x = b in place: the active states by the factorisation, a
    /// frozen one (a row of J that is zero) as x_k = b_k·hγ's division, b_k/(1/(hγ)).
    /// `scratch` holds the active states' right-hand side.
    fn solve_stage(
        (lu, piv, active): (&[f64], &[usize], &[usize]),
        scratch: &mut [f64],
        h: f64,
        b: &mut [f64],
    ) {
        if active.len() == b.len() {
            return Self::solve(lu, piv, b);
        }
        for (r, &k) in scratch.iter_mut().zip(active) {
            *r = b[k];
        }
        Self::solve(lu, piv, scratch);
        let diag = 1.0 / (h * GAMMA);
        for x in b.iter_mut() {
            *x /= diag;
        }
        for (r, &k) in scratch.iter().zip(active) {
            b[k] = *r;
        }
    }

    /// Solves (LU) x = b in place.
    fn solve(lu: &[f64], piv: &[usize], b: &mut [f64]) {
        let n = b.len();
        for k in 0..n {
            b.swap(k, piv[k]);
        }
        for (i, row) in lu.chunks_exact(n).enumerate() {
            let (done, rest) = b.split_at_mut(i);
            let mut s = rest[0];
            for (a, x) in row[..i].iter().zip(done.iter()) {
                s -= a * x;
            }
            rest[0] = s;
        }
        for (i, row) in lu.chunks_exact(n).enumerate().rev() {
            let (head, done) = b.split_at_mut(i + 1);
            let mut s = head[i];
            for (a, x) in row[i + 1..].iter().zip(done.iter()) {
                s -= a * x;
            }
            head[i] = s / row[i];
        }
    }

    /// Initial step: a small fraction of the state's time scale, DP5's HINIT first guess.
    fn initial_step(&mut self) -> f64 {
        first_step_guess(
            &self.y,
            &self.f,
            (self.atol, self.rtol, self.h_max),
            &mut self.squares,
        )
        .1
    }
}

impl Stepper for Rosenbrock {
    fn init(&mut self, sys: &mut dyn OdeSystem, t0: f64, y0: &[f64]) {
        self.t = t0;
        self.t_prev = t0;
        self.y.copy_from_slice(y0);
        self.y_prev.copy_from_slice(y0);
        sys.rhs(t0, &self.y, &mut self.f);
        self.n_rhs += 1;
        self.f_prev.copy_from_slice(&self.f);
        self.jacobian(sys);
        self.h = self.fixed_step.unwrap_or_else(|| self.initial_step());
    }

    fn step(&mut self, sys: &mut dyn OdeSystem, t_limit: f64) -> Result<(), StepError> {
        let n = self.y.len();
        loop {
            let t = self.t;
            let mut h = self.fixed_step.unwrap_or(self.h).min(self.h_max);
            let last = t + h * 1.01 >= t_limit;
            if last {
                h = t_limit - t;
            }
            if h < self.h_min {
                return Err(StepError::StepTooSmall { t, h });
            }
            // A new factorisation when the step changed (at h_max, or a steady run, it does
            // not).
            if h != self.lu_h && !self.factorise(h) {
                if !self.fresh {
                    self.jacobian(sys);
                    continue;
                }
                self.n_rejected += 1;
                self.h = h * 0.25;
                if self.h < self.h_min {
                    return Err(StepError::NonFinite { t });
                }
                continue;
            }
            let tab = &self.tab;
            for i in 0..S {
                // Stage argument y + Σ aᵢⱼuⱼ and its rate; stage 1 is f(t, y).
                if i == 0 {
                    self.fx.copy_from_slice(&self.f);
                } else {
                    for k in 0..n {
                        let mut s = self.y[k];
                        for j in 0..i {
                            s += tab.a[i][j] * self.u[j][k];
                        }
                        self.stage[k] = s;
                    }
                    sys.rhs(t + tab.alpha[i] * h, &self.stage, &mut self.fx);
                    self.n_rhs += 1;
                }
                let (done, rest) = self.u.split_at_mut(i);
                let ui = &mut rest[0];
                for k in 0..n {
                    let mut s = self.fx[k] + tab.gamma[i] * h * self.ft[k];
                    for (j, uj) in done.iter().enumerate() {
                        s += tab.c[i][j] / h * uj[k];
                    }
                    ui[k] = s;
                }
                Self::solve_stage(
                    (&self.lu, &self.piv, &self.active),
                    &mut self.rhs_active,
                    h,
                    ui,
                );
            }
            let t_new = if last { t_limit } else { t + h };
            let mut finite = true;
            for k in 0..n {
                let mut y1 = self.y[k];
                let mut e = 0.0;
                for i in 0..S {
                    y1 += tab.m[i] * self.u[i][k];
                    e += (tab.m[i] - tab.m_hat[i]) * self.u[i][k];
                }
                self.y_new[k] = y1;
                let sk = self.atol + self.rtol * self.y[k].abs().max(y1.abs());
                self.squares[k] = (e / sk).powi(2);
                finite &= y1.is_finite();
            }
            let err = if finite {
                rms(&mut self.squares)
            } else {
                f64::NAN
            };
            if self.fixed_step.is_some() && err.is_finite() || err <= 1.0 {
                std::mem::swap(&mut self.y_prev, &mut self.y);
                std::mem::swap(&mut self.y, &mut self.y_new);
                std::mem::swap(&mut self.f_prev, &mut self.f);
                sys.rhs(t_new, &self.y, &mut self.f);
                self.n_rhs += 1;
                self.t_prev = t;
                self.t = t_new;
                self.n_accepted += 1;
                self.jac_age += 1;
                self.fresh = false;
                if self.fixed_step.is_none() {
                    // No growth straight after a rejection (Hairer & Wanner II, §IV.8).
                    let most = if self.rejections > 0 { 1.0 } else { 6.0 };
                    self.rejections = 0;
                    let fac = (0.9 * libm::pow(err.max(1e-10), -1.0 / 3.0)).clamp(0.2, most);
                    if !last || h >= self.h {
                        self.h = h * fac;
                    }
                }
                if self.jac_age >= self.jacobian_every {
                    self.jacobian(sys);
                }
                return Ok(());
            }
            self.n_rejected += 1;
            self.rejections += 1;
            if !err.is_finite() && self.h * 0.1 < self.h_min {
                return Err(StepError::NonFinite { t });
            }
            self.h = if err.is_finite() {
                h * (0.9 * libm::pow(err, -1.0 / 3.0)).max(0.2)
            } else {
                h * 0.1
            };
            // Two rejections in a row may mean the Jacobian has gone stale.
            if self.rejections >= 2 && !self.fresh {
                self.jacobian(sys);
            }
        }
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn t_prev(&self) -> f64 {
        self.t_prev
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn dense(&self, t: f64, out: &mut [f64]) {
        hermite(
            (self.t_prev, &self.y_prev, &self.f_prev),
            (self.t, &self.y, &self.f),
            t,
            out,
        );
    }

    fn n_rhs(&self) -> usize {
        self.n_rhs
    }

    fn restart(&mut self, sys: &mut dyn OdeSystem) {
        sys.rhs(self.t, &self.y, &mut self.f);
        self.n_rhs += 1;
        self.jacobian(sys);
    }

    fn step_size(&self) -> f64 {
        self.h
    }

    fn set_step_size(&mut self, h: f64) {
        self.h = h;
    }
}

#[cfg(test)]
mod tests {
    use super::super::DormandPrince;
    use super::*;

    /// A smooth test with a time-dependent and a nonlinear part: y₀' = −y₀ + sin t beside a
    /// pendulum (y₁, y₂).
    struct Forced;
    impl OdeSystem for Forced {
        fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = -y[0] + libm::sin(t);
            dydt[1] = y[2];
            dydt[2] = -libm::sin(y[1]);
        }
    }

    fn run(stepper: &mut dyn Stepper, sys: &mut dyn OdeSystem, y0: &[f64], t_end: f64) -> Vec<f64> {
        stepper.init(sys, 0.0, y0);
        while stepper.t() < t_end {
            stepper.step(sys, t_end).unwrap();
        }
        stepper.y().to_vec()
    }

    #[test]
    fn the_transformed_tableau_reproduces_the_published_method() {
        // Consistency: the order-3 and order-2 weights each sum to one in the original form,
        // and the stiffly accurate last stage: α₄ = 1, b = the last row of (α + Γ).
        assert!((B.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!((B_HAT.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        let t = Tableau::new();
        assert!((t.alpha[3] - 1.0).abs() < 1e-15);
        for j in 0..S {
            let g = if j == 3 { GAMMA } else { GAMMA_IJ[3][j] };
            assert!((ALPHA[3][j] + g - B[j]).abs() < 1e-14, "{j}");
        }
        // γᵢ of the non-autonomous term: Σⱼ γᵢⱼ.
        assert!((t.gamma[0] - GAMMA).abs() < 1e-15);
        assert!(t.gamma[3].abs() < 1e-14);
    }

    #[test]
    fn third_order_with_the_exact_jacobian_and_with_one_frozen_at_the_start() {
        // Order 3 as a Rosenbrock method (the Jacobian formed every step) and as a W-method
        // (the one of t = 0 kept throughout): halving the step divides the error by 2³.
        let y0 = [1.0, 1.0, 0.0];
        let mut reference = DormandPrince::new(3, 1e-13, 1e-14);
        let exact = run(&mut reference, &mut Forced, &y0, 4.0);
        for every in [1, usize::MAX] {
            let error = |h: f64| {
                let mut r = Rosenbrock::new(3, 1e-6, 1e-8);
                r.jacobian_every = every;
                r.fixed_step = Some(h);
                let y = run(&mut r, &mut Forced, &y0, 4.0);
                y.iter()
                    .zip(&exact)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
            };
            let e: Vec<f64> = [0.1, 0.05, 0.025, 0.0125].into_iter().map(error).collect();
            for w in e.windows(2) {
                let p = libm::log2(w[0] / w[1]);
                assert!(
                    (2.85..3.15).contains(&p),
                    "Jacobian every {every} steps: order {p} ({e:?})"
                );
            }
        }
    }

    /// [`Forced`] with a stiff decay and two states whose rates are identically zero, one
    /// between the others: what a model's frozen states look like to the integrator.
    struct WithFrozen;
    impl OdeSystem for WithFrozen {
        fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = -y[0] + libm::sin(t) + y[4];
            dydt[1] = 0.0;
            dydt[2] = y[3];
            dydt[3] = -libm::sin(y[2]) - 200.0 * y[4];
            dydt[4] = -500.0 * (y[4] - 0.01 * y[0]);
            dydt[5] = 0.0;
        }
    }

    #[test]
    fn frozen_states_leave_the_solution_as_it_was_for_fewer_evaluations() {
        // The factorisation of the live states alone gives every number the whole system's
        // gives (its frozen rows and columns are an identity's), with two Jacobian columns
        // fewer each time.
        let y0 = [1.0, 0.3, 1.0, 0.0, 0.0, -2.0];
        let solve = |frozen: Option<[bool; 6]>| {
            let mut r = Rosenbrock::new(6, 1e-6, 1e-8);
            r.jacobian_every = 3;
            if let Some(f) = frozen {
                r.freeze(&f);
            }
            let y = run(&mut r, &mut WithFrozen, &y0, 5.0);
            (y, r.n_rhs(), r.n_jacobians, r.n_accepted)
        };
        let (whole, n_whole, jacobians, steps) = solve(None);
        let (live, n_live, jacobians_live, steps_live) =
            solve(Some([false, true, false, false, false, true]));
        assert!(steps > 20, "{steps} steps");
        assert_eq!((steps_live, jacobians_live), (steps, jacobians));
        for (a, b) in live.iter().zip(&whole) {
            assert_eq!(a.to_bits(), b.to_bits(), "{live:?} against {whole:?}");
        }
        assert_eq!((live[1], live[5]), (0.3, -2.0));
        assert_eq!(n_whole - n_live, 2 * jacobians);
    }

    #[test]
    fn the_dense_output_is_third_order_within_a_step() {
        let y0 = [1.0, 1.0, 0.0];
        let mut reference = DormandPrince::new(3, 1e-13, 1e-14);
        let mut at = |h: f64| {
            let mut r = Rosenbrock::new(3, 1e-6, 1e-8);
            r.fixed_step = Some(h);
            r.init(&mut Forced, 0.0, &y0);
            r.step(&mut Forced, 1.0).unwrap();
            let mut out = [0.0; 3];
            r.dense(0.4 * h, &mut out);
            let exact = run(&mut reference, &mut Forced, &y0, 0.4 * h);
            out.iter()
                .zip(&exact)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        // The local error of a 3rd-order interpolant falls as h⁴.
        let ratio = at(0.2) / at(0.1);
        assert!(ratio > 12.0, "local dense-output error ratio {ratio}");
    }

    /// Van der Pol with μ = 1000: the classic stiff test (Hairer & Wanner II, §IV.1).
    struct VanDerPol(f64);
    impl OdeSystem for VanDerPol {
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = y[1];
            dydt[1] = self.0 * (1.0 - y[0] * y[0]) * y[1] - y[0];
        }
    }

    #[test]
    fn a_stiff_problem_takes_far_fewer_steps_than_dp5_and_agrees_with_it() {
        let y0 = [2.0, 0.0];
        let t_end = 1000.0;
        let mut dp = DormandPrince::new(2, 1e-6, 1e-6);
        let a = run(&mut dp, &mut VanDerPol(1000.0), &y0, t_end);
        let mut ros = Rosenbrock::new(2, 1e-6, 1e-6);
        let b = run(&mut ros, &mut VanDerPol(1000.0), &y0, t_end);
        assert!(
            ros.n_rhs() * 20 < dp.n_rhs(),
            "ROS34PW2 {} evaluations, DP5 {}",
            ros.n_rhs(),
            dp.n_rhs()
        );
        // On the slow manifold y₀ changes slowly: the two agree to the tolerance's order.
        assert!((a[0] - b[0]).abs() < 1e-3, "{a:?} vs {b:?}");
    }
}
