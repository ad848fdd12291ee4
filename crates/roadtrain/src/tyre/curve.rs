//! What a tyre realises on the road: the peaks of its pure-slip curves found by scanning the
//! whole curve (κ from locked to fully spinning, α from −90° to 90°), not read off a
//! coefficient. A Magic Formula curve with a shape factor C < 1 never reaches its D; one with
//! C > 1 peaks at D inside the slip range. This is the friction a tyre gives a vehicle, and the
//! quantity the road's friction is stated in (`docs/vehicle-format.md`, "Road friction").

use super::{SlipState, TyreModel};

/// Longitudinal slip range scanned: locked braking to a wheel spinning at twice road speed.
pub const SLIP_RANGE: (f64, f64) = (-1.0, 1.0);
/// Slip angles scanned \[rad\]: ±90°.
pub const SLIP_ANGLE_RANGE: f64 = std::f64::consts::FRAC_PI_2;

/// The realised friction of one tyre at one load, in pure slip.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RealisedFriction {
    /// max |F_x|/F_z over κ ∈ \[−1, 1\] \[-\].
    pub peak_mu_x: f64,
    /// κ at that peak \[-\] (negative: braking).
    pub slip_at_peak_x: f64,
    /// max |F_x|/F_z in braking alone, κ ∈ \[−1, 0\] \[-\].
    pub peak_mu_x_braking: f64,
    /// max |F_y|/F_z over α ∈ \[−90°, 90°\] \[-\].
    pub peak_mu_y: f64,
    /// |α| at that peak \[rad\].
    pub slip_angle_at_peak_y_rad: f64,
    /// |F_x|/F_z with the wheel locked, κ = −1 \[-\].
    pub sliding_mu_x: f64,
    /// |F_y|/F_z at α = 10° \[-\].
    pub mu_y_10deg: f64,
    /// |F_y|/F_z at α = 30° \[-\].
    pub mu_y_30deg: f64,
}

/// |F_x|/F_z at slip `kappa` (no slip angle).
fn mu_x<M: TyreModel>(tyre: &M, fz: f64, scale: f64, kappa: f64) -> f64 {
    let slip = SlipState {
        vx: 1.0,
        slip_ratio: kappa,
        tan_slip_angle: 0.0,
    };
    (tyre.forces(&slip, fz, scale).longitudinal / fz).abs()
}

/// |F_y|/F_z at slip angle `alpha` \[rad\] (no longitudinal slip).
fn mu_y<M: TyreModel>(tyre: &M, fz: f64, scale: f64, alpha: f64) -> f64 {
    let slip = SlipState {
        vx: 1.0,
        slip_ratio: 0.0,
        tan_slip_angle: libm::tan(alpha),
    };
    (tyre.forces(&slip, fz, scale).lateral / fz).abs()
}

/// The largest of `f` over \[lo, hi\]: a grid of `n` intervals, then golden-section search in
/// the two intervals around the best grid point. Returns (argument, value).
fn maximise(f: impl Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> (f64, f64) {
    let h = (hi - lo) / n as f64;
    let (mut best_x, mut best) = (lo, f(lo));
    for k in 1..=n {
        let x = if k == n { hi } else { lo + h * k as f64 };
        let v = f(x);
        if v > best {
            (best_x, best) = (x, v);
        }
    }
    let (mut a, mut b) = ((best_x - h).max(lo), (best_x + h).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..40 {
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - g * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let (x, v) = if fc > fd { (c, fc) } else { (d, fd) };
    if v > best {
        (x, v)
    } else {
        (best_x, best)
    }
}

/// The realised friction of `tyre` at load `fz` \[N\] on a road of friction scale `scale`
/// (the scale the tyre's forces take; 1 = the dry road).
pub fn realised<M: TyreModel>(tyre: &M, fz: f64, scale: f64) -> RealisedFriction {
    let (lo, hi) = SLIP_RANGE;
    // Grids of 0.0025 in κ and 0.25° in α, then the search. (With grids four times coarser the
    // scaled tyres came out different enough that a mirrored turn's steer differed by 3e-5 and
    // the linearisation missed its central differences by more than 1e-7: not pursued.)
    let (kb, braking) = maximise(|k| mu_x(tyre, fz, scale, k), lo, 0.0, 400);
    let (kd, driving) = maximise(|k| mu_x(tyre, fz, scale, k), 0.0, hi, 400);
    let a = SLIP_ANGLE_RANGE;
    let (ap, left) = maximise(|x| mu_y(tyre, fz, scale, x), 0.0, a, 360);
    let (an, right) = maximise(|x| mu_y(tyre, fz, scale, x), -a, 0.0, 360);
    let (peak_mu_x, slip_at_peak_x) = if driving > braking {
        (driving, kd)
    } else {
        (braking, kb)
    };
    let (peak_mu_y, slip_angle_at_peak_y_rad) = if left >= right {
        (left, ap)
    } else {
        (right, an.abs())
    };
    let both = |deg: f64| {
        let r = deg.to_radians();
        mu_y(tyre, fz, scale, r).max(mu_y(tyre, fz, scale, -r))
    };
    RealisedFriction {
        peak_mu_x,
        slip_at_peak_x,
        peak_mu_x_braking: braking,
        peak_mu_y,
        slip_angle_at_peak_y_rad,
        sliding_mu_x: mu_x(tyre, fz, scale, -1.0),
        mu_y_10deg: both(10.0),
        mu_y_30deg: both(30.0),
    }
}
