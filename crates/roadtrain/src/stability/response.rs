//! Frequency responses and what is read from them — rearward amplification and its peak,
//! steady-state gains — the critical speed, and the steady state of a turn.

use super::*;
use crate::linear::{self, LinearError};
use crate::vehicle::Combination;

/// The peak of `g(f)` on [f_lo, f_hi] \[Hz\]: (frequency, value), from a scan on 200
/// logarithmically spaced frequencies refined by golden-section search.
pub(super) fn peak_of(
    g: impl Fn(f64) -> Result<f64, StabilityError>,
    f_lo: f64,
    f_hi: f64,
) -> Result<(f64, f64), StabilityError> {
    let grid = peak_grid(f_lo, f_hi);
    let values = grid.iter().map(|&f| g(f)).collect::<Result<Vec<_>, _>>()?;
    refine_peak(&grid, &values, g)
}

/// A peak of a frequency response: (frequency \[Hz\], value).
pub type Peak = (f64, f64);

/// The scan of [`peak_of`]: 201 logarithmically spaced frequencies on [f_lo, f_hi].
pub(super) fn peak_grid(f_lo: f64, f_hi: f64) -> Vec<f64> {
    let k = 200;
    (0..=k)
        .map(|i| f_lo * libm::pow(f_hi / f_lo, i as f64 / k as f64))
        .collect()
}

/// The golden-section refinement of [`peak_of`] about the scan's largest value.
pub(super) fn refine_peak(
    grid: &[f64],
    values: &[f64],
    g: impl Fn(f64) -> Result<f64, StabilityError>,
) -> Result<(f64, f64), StabilityError> {
    let k = grid.len() - 1;
    let mut best = 0;
    for i in 0..values.len() {
        if values[i] > values[best] {
            best = i;
        }
    }
    let (mut a, mut b) = (grid[best.saturating_sub(1)], grid[(best + 1).min(k)]);
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - gr * (b - a), a + gr * (b - a));
    let (mut f1, mut f2) = (g(x1)?, g(x2)?);
    while b - a > 1e-7 * b {
        if f1 > f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - gr * (b - a);
            f1 = g(x1)?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + gr * (b - a);
            f2 = g(x2)?;
        }
    }
    let f = 0.5 * (a + b);
    Ok((f, g(f)?.max(values[best])))
}

impl Linearisation {
    /// Index of output `name` in [`Linearisation::outputs`].
    pub fn output(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o == name)
    }

    /// H(j2πf) of every output per radian of road-wheel angle.
    pub fn frequency_response(&self, f: f64) -> Result<Vec<Complex<f64>>, StabilityError> {
        Ok(self.response().at(f)?)
    }

    /// The frequency response prepared for many frequencies (one O(n³) reduction, then
    /// O(n²) a frequency).
    pub fn response(&self) -> linear::FrequencyResponse {
        linear::FrequencyResponse::new(&self.a, &self.b, &self.c, &self.d)
    }

    /// Rearward amplification of lateral acceleration RWA(f) = |H_ay,last| / |H_ay,first|
    /// (CoG of the last and the first unit, CoG to CoG; ISO 14791's frequency-response form).
    pub fn rwa(&self, f: f64) -> Result<f64, StabilityError> {
        Ok(self.rwa_of(&self.frequency_response(f)?))
    }

    /// [`Linearisation::rwa`] from a response `h` already computed.
    pub fn rwa_of(&self, h: &[Complex<f64>]) -> f64 {
        let n = self.n_units;
        h[2 * n - 1].norm() / h[n].norm()
    }

    /// Rearward amplification of yaw rate |H_r,last| / |H_r,first| (ISO 14791's variant).
    pub fn rwa_yaw(&self, f: f64) -> Result<f64, StabilityError> {
        Ok(self.rwa_yaw_of(&self.frequency_response(f)?))
    }

    /// [`Linearisation::rwa_yaw`] from a response `h` already computed.
    pub fn rwa_yaw_of(&self, h: &[Complex<f64>]) -> f64 {
        h[self.n_units - 1].norm() / h[0].norm()
    }

    /// Rearward amplification referred to the steer axle, as the PBS test measures it:
    /// |H_ay,last CoG| / |H_ay,steer axle|; `None` without a driver-steered axle. At low
    /// frequency it equals [`Linearisation::rwa`] (every point turns alike); above, the steer
    /// axle leads the towing unit's CoG by x_s·ṙ, so the two ratios differ.
    pub fn rwa_steer_axle(&self, f: f64) -> Result<Option<f64>, StabilityError> {
        if self.output("steer_axle_ay_m_s2").is_none() {
            return Ok(None);
        }
        Ok(self.rwa_steer_axle_of(&self.frequency_response(f)?))
    }

    /// [`Linearisation::rwa_steer_axle`] from a response `h` already computed.
    pub fn rwa_steer_axle_of(&self, h: &[Complex<f64>]) -> Option<f64> {
        let k = self.output("steer_axle_ay_m_s2")?;
        Some(h[2 * self.n_units - 1].norm() / h[k].norm())
    }

    /// The peak of RWA(f) on [f_lo, f_hi] \[Hz\]: (frequency \[Hz\], RWA): a scan on 200
    /// logarithmically spaced frequencies, refined by golden-section search.
    pub fn rwa_peak(&self, f_lo: f64, f_hi: f64) -> Result<(f64, f64), StabilityError> {
        peak_of(|f| self.rwa(f), f_lo, f_hi)
    }

    /// The peak of [`Linearisation::rwa_steer_axle`] on [f_lo, f_hi] \[Hz\], as
    /// [`Linearisation::rwa_peak`]; `None` without a driver-steered axle.
    pub fn rwa_peak_steer_axle(
        &self,
        f_lo: f64,
        f_hi: f64,
    ) -> Result<Option<(f64, f64)>, StabilityError> {
        if self.output("steer_axle_ay_m_s2").is_none() {
            return Ok(None);
        }
        peak_of(
            |f| Ok(self.rwa_steer_axle(f)?.unwrap_or(f64::NAN)),
            f_lo,
            f_hi,
        )
        .map(Some)
    }

    /// [`Linearisation::rwa_peak`] and [`Linearisation::rwa_peak_steer_axle`] together, the
    /// scan's responses computed once for both (the same values as the two apart).
    pub fn rwa_peaks(&self, f_lo: f64, f_hi: f64) -> Result<(Peak, Option<Peak>), StabilityError> {
        let grid = peak_grid(f_lo, f_hi);
        let response = self.response();
        let responses = grid
            .iter()
            .map(|&f| response.at(f))
            .collect::<Result<Vec<_>, _>>()?;
        let cog: Vec<f64> = responses.iter().map(|h| self.rwa_of(h)).collect();
        let peak = refine_peak(&grid, &cog, |f| Ok(self.rwa_of(&response.at(f)?)))?;
        let steer = if self.output("steer_axle_ay_m_s2").is_some() {
            let values: Vec<f64> = responses
                .iter()
                .map(|h| self.rwa_steer_axle_of(h).unwrap_or(f64::NAN))
                .collect();
            Some(refine_peak(&grid, &values, |f| {
                Ok(self.rwa_steer_axle_of(&response.at(f)?).unwrap_or(f64::NAN))
            })?)
        } else {
            None
        };
        Ok((peak, steer))
    }

    /// Steady-state gain of every output per radian of road-wheel angle, D − C A⁻¹ B.
    pub fn steady_gains(&self) -> Result<Vec<f64>, StabilityError> {
        let x = self
            .a
            .clone()
            .full_piv_lu()
            .solve(&self.b)
            .ok_or_else(|| LinearError("A is singular: no steady state".into()))?;
        Ok((0..self.c.nrows())
            .map(|k| self.d[k] - self.c.row(k).dot(&x.transpose()))
            .collect())
    }
}

/// The critical speed in [lo, hi] \[m/s\] of straight running (`ay` = 0) or of steady
/// turning at lateral acceleration `ay` \[m/s²\]: where the largest real part of the chain's
/// eigenvalues crosses zero (Illinois root finding to 1 mm/s); `None` if the motion is stable
/// (or unstable) over the whole interval.
pub fn critical_speed(
    c: &Combination,
    lo: f64,
    hi: f64,
    ay: f64,
) -> Result<Option<f64>, StabilityError> {
    let mut error = None;
    let mut margin = |u: f64| -> f64 {
        match OperatingPoint::turn(c, u, ay)
            .and_then(|p| linearise(c, p))
            .and_then(|l| l.modes())
        {
            Ok(m) => -largest_growth_rate(&m),
            Err(e) => {
                error.get_or_insert(e);
                f64::NAN
            }
        }
    };
    let u = linear::critical_speed(&mut margin, lo, hi, 1e-3);
    match error {
        Some(e) => Err(e),
        None => Ok(u),
    }
}

/// Steady-state coefficients of the linear model at speed u (SAE J670 forms, at constant
/// radius): δ = L_eq/R + K a_y and φ_j = A_j/R + B_j a_y, with a_y = u r the towing unit's
/// lateral acceleration. Two linearisations (u and 0.8 u) separate the 1/R and a_y terms.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    /// Speed \[m/s\].
    pub speed: f64,
    /// Yaw-rate gain r/δ of the towing unit \[1/s\].
    pub yaw_rate_gain: f64,
    /// Lateral-acceleration gain a_y/δ \[m/s² per rad\].
    pub lateral_acceleration_gain: f64,
    /// Equivalent wheelbase L_eq \[m\].
    pub equivalent_wheelbase: f64,
    /// Understeer gradient K \[rad/(m/s²)\].
    pub understeer_gradient: f64,
    /// Kinematic articulation A_j per unit curvature \[m\], hinge 1 first.
    pub articulation_per_curvature: Vec<f64>,
    /// Articulation-angle gradient B_j \[rad/(m/s²)\], hinge 1 first.
    pub articulation_gradient: Vec<f64>,
}

/// The [`SteadyState`] coefficients at `speed` \[m/s\].
pub fn steady_state(c: &Combination, speed: f64) -> Result<SteadyState, StabilityError> {
    let gains = |u: f64| -> Result<Vec<f64>, StabilityError> {
        linearise(c, OperatingPoint::straight(u))?.steady_gains()
    };
    let (u1, u2) = (speed, 0.8 * speed);
    let (g1, g2) = (gains(u1)?, gains(u2)?);
    let n = c.n_units();
    // 1/G_a = L/u² + K with G_a = u G_r.
    let (ia1, ia2) = (1.0 / (u1 * g1[0]), 1.0 / (u2 * g2[0]));
    let l = (ia1 - ia2) / (1.0 / (u1 * u1) - 1.0 / (u2 * u2));
    let k = ia1 - l / (u1 * u1);
    let mut per_curvature = Vec::new();
    let mut gradient = Vec::new();
    for j in 1..n {
        // G_φ/G_r = A/u + B u.
        let (q1, q2) = (g1[2 * n + j - 1] / g1[0], g2[2 * n + j - 1] / g2[0]);
        let b = (q1 * u1 - q2 * u2) / (u1 * u1 - u2 * u2);
        per_curvature.push(q1 * u1 - b * u1 * u1);
        gradient.push(b);
    }
    Ok(SteadyState {
        speed,
        yaw_rate_gain: g1[0],
        lateral_acceleration_gain: u1 * g1[0],
        equivalent_wheelbase: l,
        understeer_gradient: k,
        articulation_per_curvature: per_curvature,
        articulation_gradient: gradient,
    })
}
