//! Linear analysis tools for the stability issue: balancing, eigenvalues and modes, the
//! critical (zero-damping) speed, ISO 14791's extrapolated zero-damping speed, and frequency
//! responses of a state-space model ẋ = A x + B u, y = C x + D u.
//!
//! These work on any (A, B, C, D); `stability/` builds them from the road-train model.

use nalgebra::{Complex, DMatrix, DVector, Schur};

/// Why an analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct LinearError(pub String);

/// Parlett–Reinsch balancing (radix 2): a diagonal similarity D⁻¹ A D whose rows and columns
/// have comparable norms, so that the eigenvalues of badly scaled matrices (mixed units: m,
/// rad, N) come out accurately. Returns the balanced matrix and the diagonal of D (powers of
/// two: no rounding is introduced).
pub fn balance(a: &DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut m = a.clone();
    let mut d = vec![1.0; n];
    let radix = 2.0f64;
    // Each sweep moves the row/column norms closer; a few sweeps suffice (cap for safety).
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += m[(j, i)].abs();
                    r += m[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / radix {
                cc *= radix;
                rr /= radix;
                f *= radix;
            }
            while cc >= rr * radix {
                cc /= radix;
                rr *= radix;
                f /= radix;
            }
            if (cc + rr) < 0.95 * s {
                converged = false;
                d[i] *= f;
                for j in 0..n {
                    m[(i, j)] /= f;
                    m[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    (m, d)
}

/// One eigen-mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// The eigenvalue λ \[1/s\].
    pub eigenvalue: Complex<f64>,
    /// Damped frequency |Im λ|/2π \[Hz\].
    pub frequency: f64,
    /// Undamped natural frequency |λ| \[rad/s\].
    pub natural_frequency: f64,
    /// Damping ratio −Re λ / |λ| \[-\] (1 for a real stable eigenvalue, negative if unstable).
    pub damping: f64,
}

impl Mode {
    /// The mode of eigenvalue `l`.
    pub fn of(l: Complex<f64>) -> Mode {
        let wn = l.norm();
        Mode {
            eigenvalue: l,
            frequency: l.im.abs() / std::f64::consts::TAU,
            natural_frequency: wn,
            damping: if wn > 0.0 { -l.re / wn } else { 1.0 },
        }
    }
}

/// Eigenvalues of `a` after balancing (real Schur form), sorted by real part then imaginary
/// part; an error for non-finite input or when the Schur iteration does not converge.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, LinearError> {
    if a.iter().any(|v| !v.is_finite()) {
        return Err(LinearError("the matrix has non-finite entries".into()));
    }
    let (b, _) = balance(a);
    // nalgebra's Francis iteration can stall on a particular matrix (its shifts cycle); a
    // different deflation tolerance or the unbalanced matrix then converges. The tolerances
    // stay near machine precision, so the eigenvalues are as accurate either way.
    let schur = [
        (&b, 1e-15),
        (&b, 1e-13),
        (a, 1e-15),
        (&b, 1e-12),
        (a, 1e-12),
    ]
    .into_iter()
    .find_map(|(m, eps)| Schur::try_new(m.clone(), eps, 10_000))
    .ok_or_else(|| LinearError("the Schur iteration did not converge".into()))?;
    let mut l = quasi_triangular_eigenvalues(&schur.unpack().1);
    l.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    Ok(l)
}

/// Eigenvalues of a real quasi-triangular (Schur) matrix: its 1 × 1 diagonal entries and the
/// roots of its 2 × 2 diagonal blocks, λ = (a + d)/2 ± √((a − d)²/4 + bc), real when the
/// discriminant is not negative.
fn quasi_triangular_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = t.nrows();
    let mut l = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            let (a, b, c, d) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
            let mean = 0.5 * (a + d);
            let disc = 0.25 * (a - d) * (a - d) + b * c;
            if disc >= 0.0 {
                let r = disc.sqrt();
                l.push(Complex::new(mean + r, 0.0));
                l.push(Complex::new(mean - r, 0.0));
            } else {
                let r = (-disc).sqrt();
                l.push(Complex::new(mean, r));
                l.push(Complex::new(mean, -r));
            }
            i += 2;
        } else {
            l.push(Complex::new(t[(i, i)], 0.0));
            i += 1;
        }
    }
    l
}

/// The oscillatory modes (Im λ > 0, one of each conjugate pair) and real modes of `a`.
pub fn modes(a: &DMatrix<f64>) -> Result<Vec<Mode>, LinearError> {
    Ok(eigenvalues(a)?
        .into_iter()
        .filter(|l| l.im >= 0.0)
        .map(Mode::of)
        .collect())
}

/// The least-damped oscillatory mode, if any.
pub fn least_damped(modes: &[Mode]) -> Option<Mode> {
    modes
        .iter()
        .filter(|m| m.eigenvalue.im > 0.0)
        .copied()
        .min_by(|a, b| a.damping.total_cmp(&b.damping))
}

/// The speed in [lo, hi] where `damping(u)` (the least damping at speed u) crosses zero, by
/// bisection refined with the secant (Illinois) rule to `tol`; `None` if it does not change
/// sign there.
pub fn critical_speed(
    mut damping: impl FnMut(f64) -> f64,
    lo: f64,
    hi: f64,
    tol: f64,
) -> Option<f64> {
    let (mut a, mut b) = (lo, hi);
    let (mut fa, mut fb) = (damping(a), damping(b));
    if fa == 0.0 {
        return Some(a);
    }
    if fa.signum() == fb.signum() {
        return None;
    }
    let mut side = 0;
    for _ in 0..200 {
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = damping(c);
        if fc == 0.0 || (b - a).abs() < tol {
            return Some(c);
        }
        if fc.signum() == fb.signum() {
            b = c;
            fb = fc;
            if side == -1 {
                fa /= 2.0;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb /= 2.0;
            }
            side = 1;
        }
    }
    Some(0.5 * (a + b))
}

/// ISO 14791's zero-damping speed: the least-squares line through (speed, damping) points
/// extrapolated to zero damping; `None` if the damping does not fall with speed.
pub fn extrapolated_zero_damping_speed(points: &[(f64, f64)]) -> Option<f64> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    (slope < 0.0).then(|| mx - my / slope)
}

/// Frequency response H(j2πf) = C (j2πf I − A)⁻¹ B + D of a single-input system, one
/// complex gain per output.
pub fn frequency_response(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    c: &DMatrix<f64>,
    d: &DVector<f64>,
    f: f64,
) -> Result<Vec<Complex<f64>>, LinearError> {
    FrequencyResponse::new(a, b, c, d).at(f)
}

/// H(j2πf) = C (j2πf I − A)⁻¹ B + D prepared for many frequencies: A balanced and reduced
/// to Hessenberg form once, A = S Q H Qᵀ S⁻¹ (S the balancing diagonal, Q orthogonal), so
/// that each frequency is one O(n²) elimination of the Hessenberg matrix j2πf I − H.
#[derive(Debug, Clone)]
pub struct FrequencyResponse {
    h: DMatrix<f64>,
    /// Qᵀ S⁻¹ B.
    b: DVector<f64>,
    /// C S Q.
    c: DMatrix<f64>,
    d: DVector<f64>,
}

impl FrequencyResponse {
    /// The response of (A, B, C, D).
    pub fn new(a: &DMatrix<f64>, b: &DVector<f64>, c: &DMatrix<f64>, d: &DVector<f64>) -> Self {
        let (balanced, s) = balance(a);
        let (q, h) = balanced.hessenberg().unpack();
        let scaled_b = DVector::from_fn(b.len(), |i, _| b[i] / s[i]);
        let scaled_c = DMatrix::from_fn(c.nrows(), c.ncols(), |k, i| c[(k, i)] * s[i]);
        FrequencyResponse {
            h,
            b: q.tr_mul(&scaled_b),
            c: scaled_c * q,
            d: d.clone(),
        }
    }

    /// H(j2πf), one complex gain per output.
    pub fn at(&self, f: f64) -> Result<Vec<Complex<f64>>, LinearError> {
        let w = std::f64::consts::TAU * f;
        // (jω I − H) x = b  ⇔  (H − jω I) x = −b.
        let lu = HessenbergLu::new(&self.h, Complex::new(0.0, w))
            .ok_or_else(|| LinearError(format!("jωI − A is singular at {f} Hz")))?;
        let mut x = self.b.map(|v| Complex::new(-v, 0.0));
        lu.solve(&mut x);
        Ok((0..self.c.nrows())
            .map(|k| {
                let mut y = Complex::new(self.d[k], 0.0);
                for i in 0..x.len() {
                    y += x[i] * self.c[(k, i)];
                }
                y
            })
            .collect())
    }
}

/// Gaussian elimination of H − σI for an upper Hessenberg H: at column k only rows k and
/// k + 1 are candidates for the pivot, so the factors are n multipliers, n swap flags and U.
pub(crate) struct HessenbergLu {
    u: DMatrix<Complex<f64>>,
    multiplier: Vec<Complex<f64>>,
    swapped: Vec<bool>,
}

impl HessenbergLu {
    /// The factors of H − σI, or `None` if a pivot vanishes.
    pub(crate) fn new(h: &DMatrix<f64>, sigma: Complex<f64>) -> Option<HessenbergLu> {
        let n = h.nrows();
        let mut u = h.map(|v| Complex::new(v, 0.0));
        for i in 0..n {
            u[(i, i)] -= sigma;
        }
        let mut multiplier = vec![Complex::new(0.0, 0.0); n];
        let mut swapped = vec![false; n];
        for k in 0..n.saturating_sub(1) {
            if u[(k + 1, k)].norm() > u[(k, k)].norm() {
                u.swap_rows(k, k + 1);
                swapped[k] = true;
            }
            let pivot = u[(k, k)];
            if pivot.norm() == 0.0 {
                return None;
            }
            let l = u[(k + 1, k)] / pivot;
            multiplier[k] = l;
            u[(k + 1, k)] = Complex::new(0.0, 0.0);
            for j in k + 1..n {
                let ukj = u[(k, j)];
                u[(k + 1, j)] -= l * ukj;
            }
        }
        (u[(n - 1, n - 1)].norm() > 0.0).then_some(HessenbergLu {
            u,
            multiplier,
            swapped,
        })
    }

    /// x with (H − σI) x = b.
    pub(crate) fn solve(&self, b: &mut DVector<Complex<f64>>) {
        let n = b.len();
        for k in 0..n.saturating_sub(1) {
            if self.swapped[k] {
                b.swap_rows(k, k + 1);
            }
            let bk = b[k];
            b[k + 1] -= self.multiplier[k] * bk;
        }
        for i in (0..n).rev() {
            let mut v = b[i];
            for j in i + 1..n {
                v -= self.u[(i, j)] * b[j];
            }
            b[i] = v / self.u[(i, i)];
        }
    }

    /// y with (H − σI)ᵀ y = c.
    pub(crate) fn solve_transposed(&self, c: &mut DVector<Complex<f64>>) {
        let n = c.len();
        for i in 0..n {
            let mut v = c[i];
            for j in 0..i {
                v -= self.u[(j, i)] * c[j];
            }
            c[i] = v / self.u[(i, i)];
        }
        for k in (0..n.saturating_sub(1)).rev() {
            let ck1 = c[k + 1];
            c[k] -= self.multiplier[k] * ck1;
            if self.swapped[k] {
                c.swap_rows(k, k + 1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn second_order(wn: f64, zeta: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -wn * wn, -2.0 * zeta * wn])
    }

    #[test]
    fn a_second_order_system_gives_its_damping_and_frequency() {
        let m = modes(&second_order(3.0, 0.2)).unwrap();
        let l = least_damped(&m).unwrap();
        assert!((l.damping - 0.2).abs() < 1e-12);
        assert!((l.natural_frequency - 3.0).abs() < 1e-12);
        let fd = 3.0 * (1.0f64 - 0.04).sqrt() / std::f64::consts::TAU;
        assert!((l.frequency - fd).abs() < 1e-12);
    }

    #[test]
    fn eigenvalues_do_not_depend_on_units() {
        // A badly scaled system: a trailer-like mode in rad and a deflection in µm, coupled.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 1.0, 0.0, 0.0, //
                -40.0, -1.5, 2.0e6, 0.0, //
                0.0, 0.0, 0.0, 1.0, //
                3.0e-6, 0.0, -900.0, -30.0,
            ],
        );
        let base = eigenvalues(&a).unwrap();
        // The same system in other units: x' = S x, A' = S A S⁻¹.
        let s = [1.0, 1.0e-3, 1.0e6, 1.0e9];
        let scaled = DMatrix::from_fn(4, 4, |i, j| s[i] * a[(i, j)] / s[j]);
        let other = eigenvalues(&scaled).unwrap();
        for (x, y) in base.iter().zip(&other) {
            assert!((x - y).norm() <= 1e-9 * x.norm().max(1.0), "{x} vs {y}");
        }
        // Balancing brings the row and column norms together.
        let (b, d) = balance(&scaled);
        assert!(d.iter().all(|v| libm::log2(*v).fract() == 0.0));
        let norms: Vec<f64> = (0..4)
            .map(|i| b.row(i).abs().sum() + b.column(i).abs().sum())
            .collect();
        let spread = norms.iter().fold(0.0f64, |m, v| m.max(*v))
            / norms.iter().fold(f64::INFINITY, |m, v| m.min(*v));
        assert!(spread < 1e4, "{norms:?}");
        assert!(eigenvalues(&DMatrix::from_element(2, 2, f64::NAN)).is_err());
    }

    #[test]
    fn frequency_response_of_a_first_order_lag() {
        // ẋ = (u − x)/τ, y = x: H = 1/(1 + jωτ).
        let tau = 0.3;
        let a = DMatrix::from_element(1, 1, -1.0 / tau);
        let b = DVector::from_element(1, 1.0 / tau);
        let c = DMatrix::from_element(1, 1, 1.0);
        let d = DVector::from_element(1, 0.0);
        for f in [0.1, 0.5, 2.0] {
            let h = frequency_response(&a, &b, &c, &d, f).unwrap()[0];
            let w = std::f64::consts::TAU * f;
            let want = Complex::new(1.0, 0.0) / Complex::new(1.0, w * tau);
            assert!((h - want).norm() < 1e-14, "{f}: {h} vs {want}");
        }
    }

    /// A deterministic, badly scaled test system: entries spanning six decades, as the
    /// vehicle's (hub spin next to heading) do.
    fn scaled_system(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            let v = ((i * 7 + j * 13) % 11) as f64 - 5.0 + if i == j { -20.0 } else { 0.0 };
            v * 10f64.powi(i as i32 - j as i32)
        })
    }

    #[test]
    fn the_hessenberg_response_matches_a_dense_complex_solve() {
        let n = 7;
        let a = scaled_system(n);
        let b = DVector::from_fn(n, |i, _| (i as f64 + 1.0) * 10f64.powi(i as i32 - 3));
        let c = DMatrix::from_fn(2, n, |k, i| ((k + i) % 3) as f64 - 1.0 + 0.5 * k as f64);
        let d = DVector::from_vec(vec![0.1, -0.2]);
        let prepared = FrequencyResponse::new(&a, &b, &c, &d);
        for f in [0.0, 0.05, 0.7, 3.0, 40.0] {
            let w = std::f64::consts::TAU * f;
            let m =
                DMatrix::identity(n, n) * Complex::new(0.0, w) - a.map(|v| Complex::new(v, 0.0));
            let x = m.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
            let dense: Vec<Complex<f64>> = (0..2)
                .map(|k| (0..n).map(|i| x[i] * c[(k, i)]).sum::<Complex<f64>>() + d[k])
                .collect();
            let fast = prepared.at(f).unwrap();
            for k in 0..2 {
                let err = (fast[k] - dense[k]).norm() / dense[k].norm();
                assert!(
                    err < 1e-11,
                    "{f} Hz, output {k}: {} vs {}",
                    fast[k],
                    dense[k]
                );
            }
        }
    }

    #[test]
    fn hessenberg_lu_solves_both_ways() {
        let n = 6;
        let h = scaled_system(n).hessenberg().h();
        let sigma = Complex::new(-0.3, 2.0);
        let lu = HessenbergLu::new(&h, sigma).unwrap();
        let m = h.map(|v| Complex::new(v, 0.0)) - DMatrix::identity(n, n) * sigma;
        let rhs = DVector::from_fn(n, |i, _| Complex::new(i as f64 - 2.0, 1.0 / (i + 1) as f64));
        let mut x = rhs.clone();
        lu.solve(&mut x);
        assert!(
            (&m * &x - &rhs).norm() < 1e-12 * m.norm() * x.norm(),
            "H − σI"
        );
        let mut y = rhs.clone();
        lu.solve_transposed(&mut y);
        assert!(
            (m.transpose() * &y - &rhs).norm() < 1e-12 * m.norm() * y.norm(),
            "transpose"
        );
    }

    #[test]
    fn zero_damping_speeds() {
        let z = |u: f64| 0.3 - 0.003 * u;
        let c = critical_speed(z, 20.0, 140.0, 1e-10).unwrap();
        assert!((c - 100.0).abs() < 1e-8, "{c}");
        assert_eq!(critical_speed(z, 20.0, 60.0, 1e-10), None);
        // A curved damping law: the root of ζ = 0.4 − (u/80)² is 80·√0.4.
        let c = critical_speed(|u| 0.4 - (u / 80.0).powi(2), 10.0, 140.0, 1e-12).unwrap();
        assert!((c - 80.0 * 0.4f64.sqrt()).abs() < 1e-8);
        let pts: Vec<(f64, f64)> = [60.0, 70.0, 80.0, 90.0]
            .iter()
            .map(|&u| (u, z(u)))
            .collect();
        assert!((extrapolated_zero_damping_speed(&pts).unwrap() - 100.0).abs() < 1e-9);
        assert_eq!(
            extrapolated_zero_damping_speed(&[(60.0, 0.1), (80.0, 0.2)]),
            None
        );
    }
}
