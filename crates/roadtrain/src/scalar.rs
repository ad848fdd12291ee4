//! The number type of the right-hand side. Simulations evaluate it in `f64`; the
//! linearisation (`stability/`) evaluates the very same code in forward-mode dual numbers
//! ([`Dual`], from the `num-dual` crate), which carry one exact directional derivative along
//! with each value: one evaluation per state gives one column of the Jacobian, to rounding.
//!
//! Parameters (geometry, masses, tyre coefficients) stay `f64`; only quantities that depend on
//! the state are [`Scalar`]. Comparisons and branches look at the value ([`Scalar::re`]), so a
//! dual evaluation takes the branch the `f64` one takes and differentiates it.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_dual::DualNum;

/// A forward-mode dual number: value and one derivative.
pub type Dual = num_dual::Dual64;

/// A real number the right-hand side can be evaluated in: `f64`, or a [`Dual`].
pub trait Scalar:
    Copy
    + Debug
    + PartialEq
    + PartialOrd
    + PartialOrd<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign<f64>
    + SubAssign<f64>
    + MulAssign<f64>
    + DivAssign<f64>
    + Send
    + Sync
    + 'static
{
    /// Whether the number carries a derivative (a [`Dual`]): an inner solve done on the
    /// values then needs one Newton step in this type to pass the derivative on.
    const DERIVATIVE: bool = false;
    /// A constant (zero derivative).
    fn of(v: f64) -> Self;
    /// The value.
    fn re(self) -> f64;
    /// sin x.
    fn sin(self) -> Self;
    /// cos x.
    fn cos(self) -> Self;
    /// (sin x, cos x).
    fn sin_cos(self) -> (Self, Self);
    /// atan x.
    fn atan(self) -> Self;
    /// atan2(self, x).
    fn atan2(self, x: Self) -> Self;
    /// √x.
    fn sqrt(self) -> Self;
    /// eˣ.
    fn exp(self) -> Self;
    /// ln x.
    fn ln(self) -> Self;
    /// xⁿ for a real n.
    fn powf(self, n: f64) -> Self;
    /// xⁿ for an integer n.
    fn powi(self, n: i32) -> Self;
    /// tanh x.
    fn tanh(self) -> Self;
    /// |x| (derivative sgn x · x').
    fn abs(self) -> Self;
    /// sgn x of the value, as a number (1, −1; 0 and NaN as `f64::signum`).
    fn signum(self) -> f64 {
        self.re().signum()
    }
    /// √(x² + y²).
    fn hypot(self, y: Self) -> Self {
        (self * self + y * y).sqrt()
    }
    /// The larger by value.
    fn max(self, other: Self) -> Self {
        if other.re() > self.re() || self.re().is_nan() {
            other
        } else {
            self
        }
    }
    /// The smaller by value.
    fn min(self, other: Self) -> Self {
        if other.re() < self.re() || self.re().is_nan() {
            other
        } else {
            self
        }
    }
    /// Limits the value to [lo, hi].
    fn clamp(self, lo: f64, hi: f64) -> Self {
        if self.re() < lo {
            Self::of(lo)
        } else if self.re() > hi {
            Self::of(hi)
        } else {
            self
        }
    }
    /// Whether this is exactly the constant 0 (value and derivative), so that work on it can
    /// be skipped.
    fn is_zero_constant(self) -> bool;
    /// Whether the value is finite.
    fn is_finite(self) -> bool {
        self.re().is_finite()
    }
    /// |x| with the sign of `sign`.
    fn copysign(self, sign: f64) -> Self {
        if (self.re() < 0.0) != (sign < 0.0) {
            -self
        } else {
            self
        }
    }
}

impl Scalar for f64 {
    #[inline]
    fn of(v: f64) -> Self {
        v
    }
    #[inline]
    fn re(self) -> f64 {
        self
    }
    #[inline]
    fn sin(self) -> Self {
        libm::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        libm::cos(self)
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline]
    fn atan(self) -> Self {
        libm::atan(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        libm::atan2(self, x)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn exp(self) -> Self {
        libm::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        libm::log(self)
    }
    #[inline]
    fn powf(self, n: f64) -> Self {
        libm::pow(self, n)
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    #[inline]
    fn tanh(self) -> Self {
        libm::tanh(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline]
    fn signum(self) -> f64 {
        f64::signum(self)
    }
    #[inline]
    fn hypot(self, y: Self) -> Self {
        libm::hypot(self, y)
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        f64::clamp(self, lo, hi)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn is_zero_constant(self) -> bool {
        self == 0.0
    }
    #[inline]
    fn copysign(self, sign: f64) -> Self {
        f64::copysign(self, sign)
    }
}

// The dual numbers' functions by the chain rule on libm's values (not num-dual's, which call
// the platform's math library): the linearisation gives the same bits on every target.
impl Scalar for Dual {
    const DERIVATIVE: bool = true;
    fn of(v: f64) -> Self {
        Dual::from(v)
    }
    fn re(self) -> f64 {
        self.re
    }
    fn sin(self) -> Self {
        let (s, c) = libm::sincos(self.re);
        Dual::new(s, c * self.eps)
    }
    fn cos(self) -> Self {
        let (s, c) = libm::sincos(self.re);
        Dual::new(c, -s * self.eps)
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = libm::sincos(self.re);
        (Dual::new(s, c * self.eps), Dual::new(c, -s * self.eps))
    }
    fn atan(self) -> Self {
        Dual::new(libm::atan(self.re), self.eps / (1.0 + self.re * self.re))
    }
    fn atan2(self, x: Self) -> Self {
        // d atan2(y, x) = (x dy − y dx) / (x² + y²).
        let (y, r2) = (self.re, x.re * x.re + self.re * self.re);
        Dual::new(libm::atan2(y, x.re), (x.re * self.eps - y * x.eps) / r2)
    }
    fn sqrt(self) -> Self {
        let r = self.re.sqrt();
        Dual::new(r, 0.5 * self.eps / r)
    }
    fn exp(self) -> Self {
        let e = libm::exp(self.re);
        Dual::new(e, e * self.eps)
    }
    fn ln(self) -> Self {
        Dual::new(libm::log(self.re), self.eps / self.re)
    }
    fn powf(self, n: f64) -> Self {
        // Exact powers as num-dual takes them: x⁰ = 1, x¹ = x.
        if n == 0.0 {
            return Dual::from(1.0);
        }
        if n == 1.0 {
            return self;
        }
        let p = libm::pow(self.re, n - 1.0);
        Dual::new(p * self.re, n * p * self.eps)
    }
    fn powi(self, n: i32) -> Self {
        DualNum::powi(&self, n)
    }
    fn tanh(self) -> Self {
        let t = libm::tanh(self.re);
        Dual::new(t, (1.0 - t * t) * self.eps)
    }
    fn abs(self) -> Self {
        if self.re < 0.0 {
            -self
        } else {
            self
        }
    }
    fn is_zero_constant(self) -> bool {
        self.re == 0.0 && self.eps == 0.0
    }
}

/// The value and derivative of a dual number.
pub fn parts(x: Dual) -> (f64, f64) {
    (x.re, x.eps)
}

/// A variable: value `v`, derivative `d`.
pub fn variable(v: f64, d: f64) -> Dual {
    Dual::new(v, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// d/dx of f at x by dual numbers and by a 4th-order central difference.
    fn check(f: impl Fn(Dual) -> Dual, g: impl Fn(f64) -> f64, x: f64) {
        let (v, d) = parts(f(variable(x, 1.0)));
        assert!((v - g(x)).abs() <= 1e-15 * v.abs().max(1.0));
        let h = 1e-3 * x.abs().max(1.0);
        let fd = (8.0 * (g(x + h) - g(x - h)) - (g(x + 2.0 * h) - g(x - 2.0 * h))) / (12.0 * h);
        assert!(
            (d - fd).abs() < 1e-8 * fd.abs().max(1.0),
            "{d} vs {fd} at {x}"
        );
    }

    #[test]
    fn dual_derivatives_match_differences() {
        for x in [0.3, 1.7, -0.8] {
            check(
                |x| x.sin() * x.cos() + x.atan(),
                |x| libm::sin(x) * libm::cos(x) + libm::atan(x),
                x,
            );
            check(
                |x| (x * x + 1.0).sqrt().ln() + x.exp(),
                |x| libm::log((x * x + 1.0).sqrt()) + libm::exp(x),
                x,
            );
            check(
                |x| (x * 2.0).atan2(x * x + 1.0),
                |x| libm::atan2(x * 2.0, x * x + 1.0),
                x,
            );
            check(
                |x| x.abs().powf(1.5) + x.powi(3) + x.tanh(),
                |x| libm::pow(x.abs(), 1.5) + x.powi(3) + libm::tanh(x),
                x,
            );
            check(
                |x| x.hypot(x * 3.0 - 1.0),
                |x| libm::hypot(x, x * 3.0 - 1.0),
                x,
            );
        }
    }

    #[test]
    fn branches_follow_the_value() {
        let x = variable(2.0, 1.0);
        assert_eq!(parts(x.max(Dual::of(1.0))), (2.0, 1.0));
        assert_eq!(parts(x.min(Dual::of(1.0))), (1.0, 0.0));
        assert_eq!(parts(x.clamp(-1.0, 1.5)), (1.5, 0.0));
        assert_eq!(parts((-x).copysign(1.0)), (2.0, 1.0));
        assert_eq!(parts((-x).abs()), (2.0, 1.0));
    }
}
