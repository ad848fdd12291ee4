//! Time steppers for ẏ = f(t, y): classic fixed-step RK4, the adaptive Dormand–Prince
//! 5(4) pair with its 4th-order dense output (Hairer, Nørsett & Wanner, *Solving ODEs I*,
//! §II.4–II.6, code DOPRI5), and for stiff runs the linearly implicit Rosenbrock–W method
//! ROS34PW2 ([`rosenbrock`]). Each gives a continuous solution over the last step, used for
//! output sampling and for locating events ([`locate_root`]). Buffers are allocated once in
//! `new`; stepping allocates nothing.

pub mod auto;
pub mod rk4_limit;
pub mod rosenbrock;
pub use auto::Auto;
pub use rosenbrock::Rosenbrock;

/// A system of first-order ODEs.
pub trait OdeSystem {
    /// Writes f(t, y) into `dydt`.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);
}

/// The forward-difference Jacobian ∂f/∂y of `sys` at (t, y), column by column for the
/// `columns` asked for: `f0` is f(t, y), `stage` and `fx` are scratch of y's length (`stage`
/// holding y on entry and on return), and `put(i, j, ∂f_i/∂y_j)` receives each entry. The step
/// of column j is √ε·max(|y_j|, 10⁻³), as represented. Used by ROS34PW2 and by the RK4
/// stability check.
pub(crate) fn forward_jacobian(
    sys: &mut dyn OdeSystem,
    t: f64,
    f0: &[f64],
    stage: &mut [f64],
    fx: &mut [f64],
    columns: impl IntoIterator<Item = usize>,
    mut put: impl FnMut(usize, usize, f64),
) {
    let n = stage.len();
    let eps = f64::EPSILON.sqrt();
    for j in columns {
        let yj = stage[j];
        let d = eps * yj.abs().max(1e-3);
        stage[j] = yj + d;
        let d = stage[j] - yj; // the step as represented
        sys.rhs(t, stage, fx);
        for i in 0..n {
            put(i, j, (fx[i] - f0[i]) / d);
        }
        stage[j] = yj;
    }
}

/// Why a step failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The adaptive step fell below the minimum: the solution is too stiff or singular here.
    #[error("step size {h:.3e} s fell below the minimum at t = {t:.6} s")]
    StepTooSmall {
        /// Time \[s\].
        t: f64,
        /// Step size \[s\].
        h: f64,
    },
    /// The derivative or error estimate was not finite.
    #[error("non-finite derivative at t = {t:.6} s")]
    NonFinite {
        /// Time \[s\].
        t: f64,
    },
}

/// A one-step method that owns the current solution and a dense output of the last step.
pub trait Stepper {
    /// Starts at (t0, y0).
    fn init(&mut self, sys: &mut dyn OdeSystem, t0: f64, y0: &[f64]);
    /// Takes one step, never beyond `t_limit`.
    fn step(&mut self, sys: &mut dyn OdeSystem, t_limit: f64) -> Result<(), StepError>;
    /// Current time.
    fn t(&self) -> f64;
    /// Time at the start of the last step.
    fn t_prev(&self) -> f64;
    /// Current state.
    fn y(&self) -> &[f64];
    /// State at `t` within the last step, written into `out`.
    fn dense(&self, t: f64, out: &mut [f64]);
    /// Right-hand-side evaluations so far.
    fn n_rhs(&self) -> usize;
    /// Restarts from the current state (after a discontinuity of f).
    fn restart(&mut self, sys: &mut dyn OdeSystem);
    /// The step it will try next \[s\] (saved and restored with a simulator's state).
    fn step_size(&self) -> f64;
    /// Sets the step it will try next \[s\] (ignored by a fixed-step method).
    fn set_step_size(&mut self, h: f64);
    /// Which of its methods a switching stepper uses (0 for the others; saved with a
    /// simulator's state).
    fn regime(&self) -> u8 {
        0
    }
    /// Sets the method a switching stepper uses from the next `init` on.
    fn set_regime(&mut self, _regime: u8) {}
}

/// Classic 4th-order Runge–Kutta with fixed step `h`; dense output by cubic Hermite
/// interpolation between the step ends (the end derivative is reused as the next k1).
#[derive(Debug, Clone)]
pub struct Rk4 {
    /// Step \[s\].
    pub h: f64,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    f: Vec<f64>,
    f_prev: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
    n_rhs: usize,
}

impl Rk4 {
    /// Fixed step `h` \[s\] for systems of dimension `n`.
    pub fn new(n: usize, h: f64) -> Self {
        let z = vec![0.0; n];
        Rk4 {
            h,
            t: 0.0,
            t_prev: 0.0,
            y: z.clone(),
            y_prev: z.clone(),
            f: z.clone(),
            f_prev: z.clone(),
            k2: z.clone(),
            k3: z.clone(),
            k4: z.clone(),
            tmp: z,
            n_rhs: 0,
        }
    }
}

impl Stepper for Rk4 {
    fn init(&mut self, sys: &mut dyn OdeSystem, t0: f64, y0: &[f64]) {
        self.t = t0;
        self.t_prev = t0;
        self.y.copy_from_slice(y0);
        self.y_prev.copy_from_slice(y0);
        sys.rhs(t0, &self.y, &mut self.f);
        self.f_prev.copy_from_slice(&self.f);
        self.n_rhs += 1;
    }

    fn step(&mut self, sys: &mut dyn OdeSystem, t_limit: f64) -> Result<(), StepError> {
        let t = self.t;
        let h = self.h.min(t_limit - t);
        // Land exactly on t_limit when the remainder is a sliver of a step.
        let h = if t_limit - (t + h) < 1e-9 * self.h {
            t_limit - t
        } else {
            h
        };
        std::mem::swap(&mut self.y, &mut self.y_prev);
        std::mem::swap(&mut self.f, &mut self.f_prev);
        let (y0, k1) = (&self.y_prev, &self.f_prev);
        for i in 0..y0.len() {
            self.tmp[i] = y0[i] + 0.5 * h * k1[i];
        }
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k2);
        for i in 0..y0.len() {
            self.tmp[i] = y0[i] + 0.5 * h * self.k2[i];
        }
        sys.rhs(t + 0.5 * h, &self.tmp, &mut self.k3);
        for i in 0..y0.len() {
            self.tmp[i] = y0[i] + h * self.k3[i];
        }
        sys.rhs(t + h, &self.tmp, &mut self.k4);
        for i in 0..y0.len() {
            self.y[i] = y0[i] + h / 6.0 * (k1[i] + 2.0 * (self.k2[i] + self.k3[i]) + self.k4[i]);
        }
        self.t_prev = t;
        self.t = if t + h == t_limit || t_limit - (t + h) <= 0.0 {
            t_limit
        } else {
            t + h
        };
        sys.rhs(self.t, &self.y, &mut self.f);
        self.n_rhs += 4;
        if self.f.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(StepError::NonFinite { t: self.t })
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
    }

    fn step_size(&self) -> f64 {
        self.h
    }

    fn set_step_size(&mut self, _h: f64) {}
}

// Dormand–Prince 5(4) tableau (DOPRI5).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The cubic Hermite interpolant at `t` of a step from (t₀, y₀, f₀) to (t₁, y₁, f₁), the
/// dense output of RK4 and ROS34PW2 (3rd order); y₁ at a step of zero length.
fn hermite(
    (t0, y0, f0): (f64, &[f64], &[f64]),
    (t1, y1, f1): (f64, &[f64], &[f64]),
    t: f64,
    out: &mut [f64],
) {
    let h = t1 - t0;
    if h == 0.0 {
        out.copy_from_slice(y1);
        return;
    }
    let s = (t - t0) / h;
    let (h00, h10) = ((1.0 + 2.0 * s) * (1.0 - s).powi(2), s * (1.0 - s).powi(2));
    let (h01, h11) = (s * s * (3.0 - 2.0 * s), s * s * (s - 1.0));
    for i in 0..out.len() {
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
    }
}

/// Root mean square of values whose squares are in `squares`, summed smallest first (the
/// order of the components does not matter); reorders `squares`.
fn rms(squares: &mut [f64]) -> f64 {
    squares.sort_unstable_by(f64::total_cmp);
    (squares.iter().sum::<f64>() / squares.len() as f64).sqrt()
}

/// HINIT's first guess of an initial step (Hairer, Nørsett & Wanner I, §II.4): with d0, d1 the
/// weighted RMS norms of the state `y` and its rate `f` (weights atol + rtol·|y|),
/// h0 = 0.01·d0/d1 (1e-6 when either is below 1e-10), at most `h_max`; returns (d1, h0).
/// `squares` is scratch of the state's length.
pub(crate) fn first_step_guess(
    y: &[f64],
    f: &[f64],
    (atol, rtol, h_max): (f64, f64, f64),
    squares: &mut [f64],
) -> (f64, f64) {
    let sk = |y: f64| atol + rtol * y.abs().max(y.abs());
    for i in 0..y.len() {
        squares[i] = (y[i] / sk(y[i])).powi(2);
    }
    let d0 = rms(squares);
    for i in 0..y.len() {
        squares[i] = (f[i] / sk(y[i])).powi(2);
    }
    let d1 = rms(squares);
    let h0 = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
    .min(h_max);
    (d1, h0)
}

/// Adaptive Dormand–Prince 5(4) with error-per-step control on the mixed norm
/// sqrt(mean((err_i / (atol + rtol·max|y_i|))²)) — summed in sorted order, so the norm does not
/// depend on the order of the state components (a mirrored run, whose left and right wheel
/// states trade places, takes exactly the mirrored steps) — a PI step-size controller (β = 0.04) and
/// first-same-as-last stages: 6 evaluations per accepted step.
#[derive(Debug, Clone)]
pub struct DormandPrince {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step \[s\].
    pub h_max: f64,
    /// Smallest step before giving up \[s\].
    pub h_min: f64,
    h: f64,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    k: [Vec<f64>; 7],
    y_new: Vec<f64>,
    tmp: Vec<f64>,
    squares: Vec<f64>,
    cont: [Vec<f64>; 5],
    err_prev: f64,
    n_rhs: usize,
    /// Accepted steps so far.
    pub n_accepted: usize,
    /// Rejected steps so far.
    pub n_rejected: usize,
    /// Whether to run Hairer's stiffness test on each accepted step ([`DormandPrince::stiff`];
    /// only a switching stepper reads it).
    pub detect_stiffness: bool,
    /// Accepted steps in a row at the stability boundary (h·ρ > 3.25), and steps since one
    /// was: Hairer's stiffness test (DOPRI5's IASTI, NONSTI).
    at_boundary: usize,
    off_boundary: usize,
}

/// Steps in a row at DP5's stability boundary after which a run counts as stiff (DOPRI5).
const STIFF_STEPS: usize = 15;

impl DormandPrince {
    /// Integrator for systems of dimension `n` with tolerances `rtol`, `atol`.
    pub fn new(n: usize, rtol: f64, atol: f64) -> Self {
        let z = vec![0.0; n];
        DormandPrince {
            rtol,
            atol,
            h_max: f64::INFINITY,
            h_min: 1e-12,
            h: 0.0,
            t: 0.0,
            t_prev: 0.0,
            y: z.clone(),
            k: std::array::from_fn(|_| z.clone()),
            y_new: z.clone(),
            tmp: z.clone(),
            squares: z.clone(),
            cont: std::array::from_fn(|_| z.clone()),
            err_prev: 1e-4,
            n_rhs: 0,
            n_accepted: 0,
            n_rejected: 0,
            detect_stiffness: false,
            at_boundary: 0,
            off_boundary: 0,
        }
    }

    /// Whether the last steps were limited by stability, not accuracy: h·ρ > 3.25 (ρ ≈ the
    /// spectral radius of ∂f/∂y, from the last two stages: ρ = ‖k₇ − k₆‖ / ‖y₁ − Y₆‖) on 15
    /// accepted steps in a row (Hairer & Wanner, *Solving ODEs II*, §IV.2; DOPRI5's test).
    /// Always false unless `detect_stiffness` is set.
    pub fn stiff(&self) -> bool {
        self.at_boundary >= STIFF_STEPS
    }

    fn scale(&self, a: f64, b: f64) -> f64 {
        self.atol + self.rtol * a.abs().max(b.abs())
    }

    /// Initial step size (Hairer's HINIT): the first guess of [`first_step_guess`], then one
    /// explicit Euler step to estimate the second derivative.
    fn initial_step(&mut self, sys: &mut dyn OdeSystem) -> f64 {
        let (d1, h0) = first_step_guess(
            &self.y,
            &self.k[0],
            (self.atol, self.rtol, self.h_max),
            &mut self.squares,
        );
        for i in 0..self.y.len() {
            self.tmp[i] = self.y[i] + h0 * self.k[0][i];
        }
        sys.rhs(self.t + h0, &self.tmp, &mut self.k[1]);
        self.n_rhs += 1;
        for i in 0..self.y.len() {
            let sk = self.scale(self.y[i], self.y[i]);
            self.squares[i] = ((self.k[1][i] - self.k[0][i]) / sk).powi(2);
        }
        let d2 = rms(&mut self.squares) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            libm::pow(0.01 / d1.max(d2), 0.2)
        };
        (100.0 * h0).min(h1).min(self.h_max)
    }
}

impl Stepper for DormandPrince {
    fn init(&mut self, sys: &mut dyn OdeSystem, t0: f64, y0: &[f64]) {
        self.t = t0;
        self.t_prev = t0;
        self.y.copy_from_slice(y0);
        sys.rhs(t0, &self.y, &mut self.k[0]);
        self.n_rhs += 1;
        self.h = self.initial_step(sys);
        self.err_prev = 1e-4;
    }

    fn step(&mut self, sys: &mut dyn OdeSystem, t_limit: f64) -> Result<(), StepError> {
        let n = self.y.len();
        loop {
            let t = self.t;
            let mut h = self.h.min(self.h_max);
            let last = t + h * 1.01 >= t_limit;
            if last {
                h = t_limit - t;
            }
            if h < self.h_min {
                return Err(StepError::StepTooSmall { t, h });
            }
            let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
            let y = &self.y;
            let tmp = &mut self.tmp;
            for i in 0..n {
                tmp[i] = y[i] + h * A21 * k1[i];
            }
            sys.rhs(t + C2 * h, tmp, k2);
            for i in 0..n {
                tmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
            }
            sys.rhs(t + C3 * h, tmp, k3);
            for i in 0..n {
                tmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
            }
            sys.rhs(t + C4 * h, tmp, k4);
            for i in 0..n {
                tmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
            }
            sys.rhs(t + C5 * h, tmp, k5);
            for i in 0..n {
                tmp[i] = y[i]
                    + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
            }
            let t_new = if last { t_limit } else { t + h };
            sys.rhs(t_new, tmp, k6);
            for i in 0..n {
                self.y_new[i] = y[i]
                    + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
            }
            sys.rhs(t_new, &self.y_new, k7);
            self.n_rhs += 6;
            for i in 0..n {
                let e = h
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let sk = self.atol + self.rtol * y[i].abs().max(self.y_new[i].abs());
                self.squares[i] = (e / sk).powi(2);
            }
            let err = rms(&mut self.squares);
            if !err.is_finite() {
                // Retry with a much smaller step; give up below h_min.
                self.n_rejected += 1;
                self.h = h * 0.1;
                if self.h < self.h_min {
                    return Err(StepError::NonFinite { t });
                }
                continue;
            }
            if err <= 1.0 {
                // Stiffness test on the accepted step (sums in sorted order, as the norm).
                if self.detect_stiffness {
                    for i in 0..n {
                        self.squares[i] = (k7[i] - k6[i]).powi(2);
                    }
                    self.squares.sort_unstable_by(f64::total_cmp);
                    let num: f64 = self.squares.iter().sum();
                    for i in 0..n {
                        self.squares[i] = (self.y_new[i] - tmp[i]).powi(2);
                    }
                    self.squares.sort_unstable_by(f64::total_cmp);
                    let den: f64 = self.squares.iter().sum();
                    if den > 0.0 && h * (num / den).sqrt() > 3.25 {
                        self.off_boundary = 0;
                        self.at_boundary += 1;
                    } else {
                        self.off_boundary += 1;
                        if self.off_boundary >= 6 {
                            self.at_boundary = 0;
                        }
                    }
                }
                // Dense output coefficients, then accept.
                for i in 0..n {
                    let dy = self.y_new[i] - y[i];
                    let bspl = h * k1[i] - dy;
                    self.cont[0][i] = y[i];
                    self.cont[1][i] = dy;
                    self.cont[2][i] = bspl;
                    self.cont[3][i] = dy - h * k7[i] - bspl;
                    self.cont[4][i] = h
                        * (D1 * k1[i]
                            + D3 * k3[i]
                            + D4 * k4[i]
                            + D5 * k5[i]
                            + D6 * k6[i]
                            + D7 * k7[i]);
                }
                std::mem::swap(&mut self.y, &mut self.y_new);
                self.k.swap(0, 6);
                self.t_prev = t;
                self.t = t_new;
                let fac = (0.9 * libm::pow(err.max(1e-10), -0.17) * libm::pow(self.err_prev, 0.04))
                    .clamp(0.2, 10.0);
                self.err_prev = err.max(1e-4);
                if !last || h >= self.h {
                    self.h = h * fac;
                }
                self.n_accepted += 1;
                return Ok(());
            }
            self.n_rejected += 1;
            self.h = h * (0.9 * libm::pow(err, -0.2)).max(0.2);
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
        let h = self.t - self.t_prev;
        if h == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t_prev) / h;
        let s1 = 1.0 - s;
        let c = &self.cont;
        for i in 0..out.len() {
            out[i] = c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * c[4][i])));
        }
    }

    fn n_rhs(&self) -> usize {
        self.n_rhs
    }

    fn restart(&mut self, sys: &mut dyn OdeSystem) {
        sys.rhs(self.t, &self.y, &mut self.k[0]);
        self.n_rhs += 1;
        self.err_prev = 1e-4;
    }

    fn step_size(&self) -> f64 {
        self.h
    }

    fn set_step_size(&mut self, h: f64) {
        self.h = h;
    }
}

/// Root of g on \[a, b\] where g(a) and g(b) differ in sign, by the Illinois variant of
/// regula falsi, to |b − a| ≤ `tol`. Returns the end of the final bracket on the far side,
/// so the event is never reported before it happens.
pub fn locate_root(
    mut a: f64,
    mut b: f64,
    mut ga: f64,
    mut gb: f64,
    tol: f64,
    mut g: impl FnMut(f64) -> f64,
) -> f64 {
    let mut side = 0;
    for _ in 0..100 {
        if (b - a).abs() <= tol {
            break;
        }
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !c.is_finite() || c <= a.min(b) || c >= a.max(b) {
            c = 0.5 * (a + b);
        }
        let gc = g(c);
        if gc == 0.0 {
            return c;
        }
        if gc.signum() == gb.signum() {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator ẍ = −x.
    struct Oscillator;
    impl OdeSystem for Oscillator {
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = y[1];
            d[1] = -y[0];
        }
    }

    #[test]
    fn dopri_matches_the_exact_solution_and_its_dense_output() {
        let mut s = DormandPrince::new(2, 1e-10, 1e-12);
        s.init(&mut Oscillator, 0.0, &[1.0, 0.0]);
        let mut out = [0.0; 2];
        let mut worst_dense: f64 = 0.0;
        while s.t() < 10.0 {
            s.step(&mut Oscillator, 10.0).unwrap();
            let tm = 0.5 * (s.t_prev() + s.t());
            s.dense(tm, &mut out);
            worst_dense = worst_dense.max((out[0] - libm::cos(tm)).abs());
        }
        assert_eq!(s.t(), 10.0);
        assert!((s.y()[0] - libm::cos(10f64)).abs() < 1e-8);
        assert!(worst_dense < 1e-8, "dense error {worst_dense}");
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |h: f64| {
            let mut s = Rk4::new(2, h);
            s.init(&mut Oscillator, 0.0, &[1.0, 0.0]);
            while s.t() < 5.0 {
                s.step(&mut Oscillator, 5.0).unwrap();
            }
            (s.y()[0] - libm::cos(5f64)).abs()
        };
        let ratio = err(0.02) / err(0.01);
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
    }

    /// ẏ = y², y(0) = 1 blows up at t = 1: the stepper must report it, not return NaN.
    struct BlowUp;
    impl OdeSystem for BlowUp {
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = y[0] * y[0];
        }
    }

    #[test]
    fn a_finite_time_blow_up_is_reported() {
        let mut s = DormandPrince::new(1, 1e-8, 1e-8);
        s.init(&mut BlowUp, 0.0, &[1.0]);
        let err = loop {
            if let Err(e) = s.step(&mut BlowUp, 2.0) {
                break e;
            }
            assert!(s.y()[0].is_finite());
        };
        let t = match err {
            StepError::StepTooSmall { t, .. } | StepError::NonFinite { t } => t,
        };
        assert!((t - 1.0).abs() < 1e-3, "stopped at t = {t}");
    }

    #[test]
    fn root_location() {
        let r = locate_root(0.0, 3.0, 1.0, libm::cos(3f64), 1e-12, libm::cos);
        assert!((r - std::f64::consts::FRAC_PI_2).abs() < 1e-11);
    }
}
