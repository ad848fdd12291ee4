//! Steady-state gradients from a constant-radius circle with rising speed (ISO 14792;
//! docs/standards.md): understeer gradient U = dδ/da_y − d(L/R)/da_y (the second term is zero
//! at constant radius) and each articulation angle's gradient dφ_j/da_y, by least squares over
//! a range of lateral acceleration.

use crate::trajectory::Trajectory;

/// Least-squares slope of `y` against `x` over the samples with `lo ≤ |x| ≤ hi`.
pub fn gradient(x: &[f64], y: &[f64], lo: f64, hi: f64) -> Option<f64> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, _)| (lo..=hi).contains(&a.abs()))
        .map(|(a, b)| (*a, *b))
        .collect();
    if pts.len() < 3 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Gradients of a steady-circle run against the steer-axle lateral acceleration, over
/// 0.5 … 2.5 m/s² (the linear range).
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyGradients {
    /// Understeer gradient dδ/da_y \[rad/(m/s²)\].
    pub understeer: f64,
    /// dφ_j/da_y for each hinge j = 1 … N−1 \[rad/(m/s²)\].
    pub articulation: Vec<f64>,
}

impl SteadyGradients {
    /// From a steady-circle trajectory of an `n_units` combination.
    pub fn of(t: &Trajectory, n_units: usize) -> Option<Self> {
        let ay = t.get("steer_axle_ay_m_s2");
        Some(SteadyGradients {
            understeer: gradient(ay, t.get("steer_rad"), 0.5, 2.5)?,
            articulation: (1..n_units)
                .map(|j| gradient(ay, t.get(&format!("phi{j}_rad")), 0.5, 2.5))
                .collect::<Option<Vec<_>>>()?,
        })
    }
}
