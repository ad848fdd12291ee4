//! The steady state at an operating point: Newton's method on the non-ignorable states, with
//! continuation in the steer angle for a turn.

use nalgebra::{DMatrix, DVector};

use super::jacobian::*;
use super::*;
use crate::sim::Model;
use crate::vehicle::Combination;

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
pub(super) fn newton(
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
