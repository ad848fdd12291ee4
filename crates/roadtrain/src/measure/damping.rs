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
    let n = above(&peaks, floor);
    peaks.truncate(n);
    peaks
}

/// How many of `peaks` come before the first below `floor` × the largest.
fn above(peaks: &[f64], floor: f64) -> usize {
    let top = peaks.iter().fold(0.0f64, |m, &v| m.max(v));
    peaks
        .iter()
        .position(|&p| p < floor * top)
        .unwrap_or(peaks.len())
}

/// ζ from successive half-period peak magnitudes, counted from the largest (and never from
/// the first, which the input shapes): a joint further down the chain sways up over a peak or
/// two before it decays, and those growing ratios are not damping. `None` with fewer than
/// three usable peaks.
pub fn yaw_damping_of(peaks: &[f64]) -> Option<f64> {
    let usable = peaks.get(largest(peaks).max(1)..)?;
    if usable.len() < 3 {
        return None;
    }
    let ratios: Vec<f64> = usable.windows(2).map(|w| w[1] / w[0]).collect();
    Some(zeta_of_ratio(
        ratios.iter().sum::<f64>() / ratios.len() as f64,
    ))
}

/// Index of the largest of `peaks` (0 when empty).
fn largest(peaks: &[f64]) -> usize {
    peaks
        .iter()
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |(i, m), (k, &p)| if p > m { (k, p) } else { (i, m) },
        )
        .0
}

/// What a free decay says about its damping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// ζ from at least three usable half-period ratios.
    Ratio(f64),
    /// The sway fell below 5 % of its largest peak within `half_periods` half-periods, too
    /// fast to count three ratios: the mean ratio is at most 0.05^(1/half_periods), so ζ is
    /// at least `zeta`.
    AtLeast {
        /// The lower bound on ζ.
        zeta: f64,
        /// Half-periods from the largest peak to the first below 5 %.
        half_periods: usize,
    },
}

impl Damping {
    /// The value (a bound's lower end), for ordering.
    pub fn zeta(self) -> f64 {
        match self {
            Damping::Ratio(z) | Damping::AtLeast { zeta: z, .. } => z,
        }
    }
}

/// ζ of a half-period peak ratio `r`.
fn zeta_of_ratio(r: f64) -> f64 {
    let l = libm::log(r);
    -l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
}

/// The damping of one signal's free decay after `t0`: ζ from the 5 %-cut peaks, or, when the
/// decay is too fast for three ratios, the lower bound the cut gives (a decay with no extreme
/// after its first counts as falling below 5 % within one half-period). `None`: no sway.
pub fn damping_of(time: &[f64], x: &[f64], t0: f64) -> Option<Damping> {
    let all = peaks_after(time, x, t0, 0.0);
    let i_top = largest(&all);
    let top = all.get(i_top).copied().unwrap_or(0.0);
    if top <= 0.0 || !top.is_finite() {
        return None;
    }
    let cut = &all[..above(&all, 0.05)];
    if let Some(z) = yaw_damping_of(cut) {
        return Some(Damping::Ratio(z));
    }
    // A bound needs the sway to have died out by the end of the run.
    if x.last().is_none_or(|v| v.abs() >= 0.05 * top) {
        return None;
    }
    let half_periods = (cut.len() - i_top.min(cut.len())).max(1);
    Some(Damping::AtLeast {
        zeta: zeta_of_ratio(libm::pow(0.05f64, 1.0 / half_periods as f64)),
        half_periods,
    })
}

/// YDC of a pulse-steer run: the least damping over the articulation angles after `t0` (the
/// end of the pulse), using peaks down to 5 % of the largest; a single unit's yaw rate
/// instead. A joint with a value below every other joint's bound gives a value; otherwise the
/// least bound is the answer.
pub fn yaw_damping(t: &Trajectory, n_units: usize, t0: f64) -> Option<Damping> {
    let time = t.get("t_s");
    if n_units == 1 {
        return damping_of(time, t.get("unit0_yaw_rate_rad_s"), t0);
    }
    (1..n_units)
        .filter_map(|j| damping_of(time, t.get(&format!("phi{j}_rad")), t0))
        .reduce(|a, b| if b.zeta() < a.zeta() { b } else { a })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sampled free decay x = e^{−ζωt} cos(ω_d t).
    fn decay(zeta: f64) -> (Vec<f64>, Vec<f64>) {
        let w = std::f64::consts::TAU * 0.5;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let time: Vec<f64> = (0..4000).map(|k| k as f64 * 0.005).collect();
        let x = time
            .iter()
            .map(|&t| libm::exp(-zeta * w * t) * libm::cos(wd * t))
            .collect();
        (time, x)
    }

    #[test]
    fn a_light_decay_gives_its_damping_ratio() {
        let (time, x) = decay(0.1);
        match damping_of(&time, &x, 0.0) {
            Some(Damping::Ratio(z)) => assert!((z - 0.1).abs() < 2e-3, "ζ = {z}"),
            d => panic!("{d:?}"),
        }
    }

    #[test]
    fn a_sway_that_grows_before_it_decays_is_counted_from_its_largest_peak() {
        // A rear joint: 0.5, 1.0 (the largest), then a decay with ratio 0.4 (ζ = 0.28).
        let peaks = [0.1, 0.5, 1.0, 0.4, 0.16, 0.064];
        let z = yaw_damping_of(&peaks).unwrap();
        assert!((z - zeta_of_ratio(0.4)).abs() < 1e-12, "ζ = {z}");
        // A decay from the start drops only the first peak, as before.
        let plain = [1.0, 0.5, 0.25, 0.125];
        assert!((yaw_damping_of(&plain).unwrap() - zeta_of_ratio(0.5)).abs() < 1e-12);
    }

    #[test]
    fn a_fast_decay_gives_a_bound_it_satisfies() {
        for zeta in [0.45, 0.6, 0.8] {
            let (time, x) = decay(zeta);
            match damping_of(&time, &x, 0.0) {
                Some(Damping::AtLeast { zeta: lower, .. }) => {
                    assert!(lower <= zeta && lower >= 0.15, "ζ = {zeta}, bound {lower}")
                }
                d => panic!("ζ = {zeta}: {d:?}"),
            }
        }
    }
}
