//! Four lanes with, optionally, each lane's derivative in one input: the number type of the
//! four-lane Magic Formula (`tyre/magic_formula_x4.rs`). [`F4`] is the plain value; [`Dual4`]
//! carries ∂/∂F_z beside it (forward mode), so that one evaluation gives the tyre forces and
//! their slopes in the load, from which the load correction pass extrapolates (`forces.rs`,
//! `docs/model.md` "Normal loads").
//!
//! Quantities that do not depend on the load (slips, friction factors, constants) stay [`F4`]
//! and enter through the mixed operations, so a dual costs only where the load acts.

use crate::lanes::{self, F4};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Four lanes of a number the tyre kernel computes with: [`F4`] or [`Dual4`].
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<F4, Output = Self>
    + Sub<F4, Output = Self>
    + Mul<F4, Output = Self>
    + Div<F4, Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A value that does not depend on the input (derivative 0).
    fn lift(x: F4) -> Self;
    /// The lanes' values.
    fn value(self) -> F4;
    /// min(x, 1) lane by lane.
    fn min_one(self) -> Self;
    /// |x|.
    fn abs(self) -> Self;
    /// √x.
    fn sqrt(self) -> Self;
    /// |x| with the sign of `sign`.
    fn copysign(self, sign: F4) -> Self;
    /// `a` where `mask` is set, `b` elsewhere.
    fn select(mask: F4, a: Self, b: Self) -> Self;
    /// atan x (`lanes::atan`).
    fn atan(self) -> Self;
    /// sin x (`lanes::sin_cos`).
    fn sin(self) -> Self;
    /// cos x (`lanes::sin_cos`).
    fn cos(self) -> Self;
    /// e^x (`lanes::exp`).
    fn exp(self) -> Self;
    /// cos(atan x) = 1/√(1 + x²) (`lanes::cos_atan`).
    fn cos_atan(self) -> Self;
}

impl Lane for F4 {
    #[inline(always)]
    fn lift(x: F4) -> Self {
        x
    }
    #[inline(always)]
    fn value(self) -> F4 {
        self
    }
    #[inline(always)]
    fn min_one(self) -> Self {
        self.min(F4::ONE)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F4::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F4::sqrt(self)
    }
    #[inline(always)]
    fn copysign(self, sign: F4) -> Self {
        F4::copysign(self, sign)
    }
    #[inline(always)]
    fn select(mask: F4, a: Self, b: Self) -> Self {
        mask.select(a, b)
    }
    #[inline(always)]
    fn atan(self) -> Self {
        lanes::atan(self)
    }
    #[inline(always)]
    fn sin(self) -> Self {
        lanes::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        lanes::cos(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        lanes::exp(self)
    }
    #[inline(always)]
    fn cos_atan(self) -> Self {
        lanes::cos_atan(self)
    }
}

/// Four values and their derivatives in one input, lane by lane: v + d·ε with ε² = 0. The
/// values are computed exactly as [`F4`] computes them (the same operations in the same
/// order), so the value part has [`F4`]'s bits.
#[derive(Debug, Clone, Copy)]
pub struct Dual4 {
    /// The values.
    pub v: F4,
    /// The derivatives.
    pub d: F4,
}

impl Dual4 {
    /// The input itself: value `v`, derivative 1.
    pub fn variable(v: F4) -> Dual4 {
        Dual4 { v, d: F4::ONE }
    }
}

impl Add for Dual4 {
    type Output = Dual4;
    #[inline(always)]
    fn add(self, o: Dual4) -> Dual4 {
        Dual4 {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}

impl Sub for Dual4 {
    type Output = Dual4;
    #[inline(always)]
    fn sub(self, o: Dual4) -> Dual4 {
        Dual4 {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}

impl Mul for Dual4 {
    type Output = Dual4;
    #[inline(always)]
    fn mul(self, o: Dual4) -> Dual4 {
        Dual4 {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}

impl Div for Dual4 {
    type Output = Dual4;
    #[inline(always)]
    fn div(self, o: Dual4) -> Dual4 {
        let v = self.v / o.v;
        Dual4 {
            v,
            d: (self.d - v * o.d) / o.v,
        }
    }
}

impl Neg for Dual4 {
    type Output = Dual4;
    #[inline(always)]
    fn neg(self) -> Dual4 {
        Dual4 {
            v: -self.v,
            d: -self.d,
        }
    }
}

/// The operations with a constant on the right: `$t` is F4 or f64.
macro_rules! constant_ops {
    ($t:ty) => {
        impl Add<$t> for Dual4 {
            type Output = Dual4;
            #[inline(always)]
            fn add(self, o: $t) -> Dual4 {
                Dual4 {
                    v: self.v + o,
                    d: self.d,
                }
            }
        }
        impl Sub<$t> for Dual4 {
            type Output = Dual4;
            #[inline(always)]
            fn sub(self, o: $t) -> Dual4 {
                Dual4 {
                    v: self.v - o,
                    d: self.d,
                }
            }
        }
        impl Mul<$t> for Dual4 {
            type Output = Dual4;
            #[inline(always)]
            fn mul(self, o: $t) -> Dual4 {
                Dual4 {
                    v: self.v * o,
                    d: self.d * o,
                }
            }
        }
        impl Div<$t> for Dual4 {
            type Output = Dual4;
            #[inline(always)]
            fn div(self, o: $t) -> Dual4 {
                Dual4 {
                    v: self.v / o,
                    d: self.d / o,
                }
            }
        }
    };
}
constant_ops!(F4);
constant_ops!(f64);

impl Lane for Dual4 {
    #[inline(always)]
    fn lift(x: F4) -> Self {
        Dual4 { v: x, d: F4::ZERO }
    }
    #[inline(always)]
    fn value(self) -> F4 {
        self.v
    }
    #[inline(always)]
    fn min_one(self) -> Self {
        let below = self.v.simd_lt(F4::ONE);
        Dual4 {
            v: self.v.min(F4::ONE),
            d: below.select(self.d, F4::ZERO),
        }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Dual4 {
            v: self.v.abs(),
            d: self.v.is_sign_negative().select(-self.d, self.d),
        }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let v = self.v.sqrt();
        Dual4 {
            v,
            d: self.d / (v + v),
        }
    }
    #[inline(always)]
    fn copysign(self, sign: F4) -> Self {
        let v = self.v.copysign(sign);
        let flipped = self.v.is_sign_negative() ^ v.is_sign_negative();
        Dual4 {
            v,
            d: flipped.select(-self.d, self.d),
        }
    }
    #[inline(always)]
    fn select(mask: F4, a: Self, b: Self) -> Self {
        Dual4 {
            v: mask.select(a.v, b.v),
            d: mask.select(a.d, b.d),
        }
    }
    #[inline(always)]
    fn atan(self) -> Self {
        Dual4 {
            v: lanes::atan(self.v),
            d: self.d / (self.v * self.v + 1.0),
        }
    }
    #[inline(always)]
    fn sin(self) -> Self {
        let (s, c) = lanes::sin_cos(self.v);
        Dual4 {
            v: s,
            d: self.d * c,
        }
    }
    #[inline(always)]
    fn cos(self) -> Self {
        let (s, c) = lanes::sin_cos(self.v);
        Dual4 {
            v: c,
            d: -(self.d * s),
        }
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let v = lanes::exp(self.v);
        Dual4 { v, d: self.d * v }
    }
    #[inline(always)]
    fn cos_atan(self) -> Self {
        let v = lanes::cos_atan(self.v);
        // d/dx (1 + x²)^(−1/2) = −x (1 + x²)^(−3/2)
        Dual4 {
            v,
            d: -(self.d * self.v * (v * v * v)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::lanes;

    /// Every operation's derivative against a central difference, and its value against the
    /// plain lanes' bits.
    #[test]
    fn derivatives_match_central_differences_and_values_the_plain_lanes() {
        let x = F4::from([-1.7, -0.2, 0.3, 2.9]);
        let h = 1e-6;
        type Op = (&'static str, fn(Dual4) -> Dual4, fn(F4) -> F4);
        let ops: [Op; 13] = [
            ("atan", |a| a.atan(), |a| a.atan()),
            ("sin", |a| a.sin(), |a| a.sin()),
            ("cos", |a| a.cos(), |a| a.cos()),
            ("exp", |a| a.exp(), |a| a.exp()),
            ("cos_atan", |a| a.cos_atan(), |a| a.cos_atan()),
            ("abs", |a| a.abs(), |a| Lane::abs(a)),
            ("sqrt", |a| (a * a).sqrt(), |a| Lane::sqrt(a * a)),
            ("min_one", |a| (a * 0.7).min_one(), |a| (a * 0.7).min_one()),
            (
                "copysign",
                |a| a.copysign(F4::from([1.0, 1.0, -1.0, -1.0])),
                |a| Lane::copysign(a, F4::from([1.0, 1.0, -1.0, -1.0])),
            ),
            ("mul", |a| a * a * 3.0, |a| a * a * 3.0),
            (
                "div",
                |a| (a + 4.0) / (a * a + 1.0),
                |a| (a + 4.0) / (a * a + 1.0),
            ),
            ("sub", |a| a - (a * a) - 2.0, |a| a - (a * a) - 2.0),
            ("neg", |a| -(a * a), |a| -(a * a)),
        ];
        for (name, dual, plain) in ops {
            let got = dual(Dual4::variable(x));
            assert_eq!(lanes(got.v), lanes(plain(x)), "{name}: values");
            let fd = (plain(x + h) - plain(x - h)) / (2.0 * h);
            for (j, (d, f)) in lanes(got.d).iter().zip(lanes(fd)).enumerate() {
                assert!(
                    (d - f).abs() <= 1e-8 * (1.0 + f.abs()),
                    "{name}, lane {j}: derivative {d}, central difference {f}"
                );
            }
        }
    }
}
