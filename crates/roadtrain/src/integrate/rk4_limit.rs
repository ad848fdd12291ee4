//! Whether a fixed RK4 step is stable for a system's modes at a state: the eigenvalues λ of
//! the Jacobian ∂f/∂y there (forward differences, as ROS34PW2 forms it), each damped mode
//! (Re λ < 0) held to RK4's stability region |R(hλ)| ≤ 1, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24
//! (Hairer & Wanner, *Solving ODEs II*, IV.2). Beyond it the run stays finite for a while and
//! drifts into nonsense — tyre saturation everywhere, hubs swinging at ±20 rad/s — rather than
//! diverging; a run refuses to start so.

use super::OdeSystem;
use crate::stability::Complex;

/// |R(z)| of classical RK4.
fn amplification(z: Complex<f64>) -> f64 {
    let one = Complex::new(1.0, 0.0);
    (one + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0).norm()
}

/// The damped mode that a fixed RK4 step `h` \[s\] makes unstable at (t, y), if any: the
/// eigenvalue \[1/s\] amplified most, and the largest step that keeps every damped mode
/// stable \[s\]. `None` when `h` is stable (or the Jacobian has no finite eigenvalues).
pub fn unstable_mode(
    sys: &mut dyn OdeSystem,
    t: f64,
    y: &[f64],
    h: f64,
) -> Option<(Complex<f64>, f64)> {
    let n = y.len();
    let (mut f0, mut f1) = (vec![0.0; n], vec![0.0; n]);
    sys.rhs(t, y, &mut f0);
    let mut jac = nalgebra::DMatrix::<f64>::zeros(n, n);
    let mut z = y.to_vec();
    super::forward_jacobian(sys, t, &f0, &mut z, &mut f1, 0..n, |i, j, v| {
        jac[(i, j)] = v
    });
    let modes = crate::linear::eigenvalues(&jac).ok()?;
    let damped: Vec<Complex<f64>> = modes.into_iter().filter(|l| l.re < 0.0).collect();
    // The mode amplified most at h; allow a hair above 1 for the difference quotients.
    let (worst, gain) = damped
        .iter()
        .map(|&l| (l, amplification(l * h)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    if gain <= 1.0 + 1e-6 {
        return None;
    }
    // The largest stable step: bisection on the step for every damped mode at once.
    let stable = |s: f64| damped.iter().all(|&l| amplification(l * s) <= 1.0 + 1e-6);
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((worst, lo))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = A y with the eigenvalues of A given (decoupled: −a on the diagonal, an
    /// oscillator's 2 × 2 block).
    struct Linear;
    impl OdeSystem for Linear {
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = -100.0 * y[0];
            // λ = −1 ± 30 i.
            d[1] = -y[1] + 30.0 * y[2];
            d[2] = -30.0 * y[1] - y[2];
        }
    }

    #[test]
    fn the_step_limit_is_rk4s_real_axis_bound_for_a_real_mode() {
        let y = [1.0, 0.5, 0.2];
        // RK4's real-axis limit is hλ = −2.7853: for λ = −100, h < 0.027853 s.
        assert!(unstable_mode(&mut Linear, 0.0, &y, 0.02).is_none());
        let (l, h) = unstable_mode(&mut Linear, 0.0, &y, 0.05).unwrap();
        assert!((l.re + 100.0).abs() < 1e-3 && l.im.abs() < 1e-6, "{l}");
        assert!((h - 0.027_853).abs() < 1e-5, "{h}");
    }
}
