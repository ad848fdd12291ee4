//! Yaw damping coefficient from the free decay after a pulse steer (docs/measures.md;
//! NTC PBS 2008 YDC, ISO 14791).
//!
//! Successive extremes of an articulation angle, half a period apart with alternating sign,
//! have magnitudes A_1, A_2, …; the first, shaped by the input, is dropped. With the mean ratio
//! Ā = (1/m) Σ A_{i+1}/A_i over the m usable pairs, ζ = −ln Ā / √(π² + (ln Ā)²) — the
//! half-period form. (OpenPBS's `Damping.mo` uses every extremum with the full-period
//! formula and under-estimates ζ by about 2×; not copied.) YDC is the least ζ over the joints.

use crate::trajectory::Trajectory;

/// Magnitudes of the successive extremes of `x(t)` after `t0` (parabolic refinement of each
/// sampled extreme), stopping when they fall below `floor` × the largest.
pub fn peaks_after(time: &[f64], x: &[f64], t0: f64, floor: f64) -> Vec<f64> {
    let mut peaks = Vec::new();
    for k in 1..x.len().saturating_sub(1) {
        if time[k] <= t0 {
            continue;
        }
        let (a, b, c) = (x[k - 1], x[k], x[k + 1]);
        let is_max = b > a && b >= c;
        let is_min = b < a && b <= c;
        if is_max || is_min {
            // Vertex of the parabola through the three samples (uniform spacing).
            let den = a - 2.0 * b + c;
            let v = if den != 0.0 {
                b - (a - c) * (a - c) / (8.0 * den)
            } else {
                b
            };
            peaks.push(v.abs());
        }
    }
    let top = peaks.iter().fold(0.0f64, |m, &v| m.max(v));
    let cut = peaks
        .iter()
        .position(|&p| p < floor * top)
        .unwrap_or(peaks.len());
    peaks.truncate(cut);
    peaks
}

/// ζ from successive half-period peak magnitudes (the first dropped); `None` with fewer than
/// two usable pairs.
pub fn yaw_damping_of(peaks: &[f64]) -> Option<f64> {
    let usable = peaks.get(1..)?;
    if usable.len() < 3 {
        return None;
    }
    let ratios: Vec<f64> = usable.windows(2).map(|w| w[1] / w[0]).collect();
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    let l = mean.ln();
    Some(-l / (std::f64::consts::PI.powi(2) + l * l).sqrt())
}

/// YDC of a pulse-steer run: the least ζ over the articulation angles after `t0` (the end of
/// the pulse), using peaks down to 5 % of the largest; a single unit's yaw rate instead.
pub fn yaw_damping(t: &Trajectory, n_units: usize, t0: f64) -> Option<f64> {
    let time = t.get("t_s");
    if n_units == 1 {
        return yaw_damping_of(&peaks_after(time, t.get("unit0_yaw_rate_rad_s"), t0, 0.05));
    }
    (1..n_units)
        .filter_map(|j| yaw_damping_of(&peaks_after(time, t.get(&format!("phi{j}_rad")), t0, 0.05)))
        .reduce(f64::min)
}
