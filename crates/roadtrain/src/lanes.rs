//! Four `f64` lanes ([`wide::f64x4`]) and the transcendental functions the Magic Formula needs
//! on them (atan, sin, cos), for the tyre kernel that evaluates four tyres at once
//! (`tyre/magic_formula_x4.rs`).
//!
//! The polynomials are Cephes' (S. L. Moshier, as in Agner Fog's vector class library, which
//! `wide` also follows), written here with separate multiplies and adds: `wide`'s own functions
//! fuse them (`mul_add`) where the target has FMA (aarch64, or x86 built with `-C
//! target-cpu=native`), which would give other bits on other machines. With plain operations
//! the kernel gives the same bits on every target, wasm32 included, as libm does for the
//! scalar path (clippy.toml). Accuracy against libm (tests below, measured): atan within 1 ulp, sin and
//! cos within 1 ulp (of 1 near their zeros) on |x| < 10⁶.

// Cephes' coefficients as published (more digits than an f64 holds; each rounds to its f64).
#![allow(clippy::excessive_precision)]

pub use wide::f64x4 as F4;

/// Cody–Waite reduction bound \[rad\]: below it the quadrant's multiples of the first two parts of
/// π/2 are exact; a call with a lane beyond it (never met by a tyre) is evaluated by libm.
const REDUCIBLE: f64 = 1.0e6;

/// 2⁵², added and taken away to round a non-negative value below 2⁵¹ to the nearest integer.
const ROUNDER: f64 = 4_503_599_627_370_496.0;

/// The lanes as an array.
#[inline]
pub fn lanes(x: F4) -> [f64; 4] {
    x.to_array()
}

/// a + b·x on every lane (the same operation order as the scalar `lin`).
#[inline]
pub fn lin(a: f64, b: f64, x: F4) -> F4 {
    x * b + a
}

/// a + b·x + c·x² (the same operation order as the scalar `quad`).
#[inline]
pub fn quad(a: f64, b: f64, c: f64, x: F4) -> F4 {
    (x * c + b) * x + a
}

/// A polynomial of degree 4 or 5 on coefficients from the lowest power up, by Estrin's scheme
/// (pairs, then pairs of pairs: a third of Horner's dependent steps, which is what bounds the
/// kernel).
#[inline(always)]
fn poly<const N: usize>(x: F4, c: [f64; N]) -> F4 {
    let x2 = x * x;
    let pair = |k: usize| -> F4 {
        if k + 1 < N {
            x * c[k + 1] + c[k]
        } else {
            F4::splat(c[k])
        }
    };
    let low = x2 * pair(2) + pair(0);
    if N <= 4 {
        low
    } else {
        x2 * x2 * pair(4) + low
    }
}

/// Arc tangent of every lane \[rad\] (Cephes `atan`: three ranges, a rational function of
/// degree 4/5 in z², then the range's offset).
#[inline(always)]
pub fn atan(x: F4) -> F4 {
    const P: [f64; 5] = [
        -6.485021904942025371773E1,
        -1.228866684490136173410E2,
        -7.500855792314704667340E1,
        -1.615753718733365076637E1,
        -8.750608600031904122785E-1,
    ];
    const Q: [f64; 6] = [
        1.945506571482613964425E2,
        4.853903996359136964868E2,
        4.328810604912902668951E2,
        1.650270098316988542046E2,
        2.485846490142306297962E1,
        1.0,
    ];
    /// tan(3π/8) = 1 + √2.
    const T3P8: f64 = 2.414_213_562_373_095;
    /// The low part of π/2 (π/2 = FRAC_PI_2 + MORE_BITS to twice the precision).
    const MORE_BITS: f64 = 6.123233995736765886130E-17;
    let t = x.abs();
    let big = t.simd_gt(F4::splat(T3P8));
    let small = t.simd_lt(F4::splat(0.66));
    let one = F4::ONE;
    // small: z = t; medium: z = (t − 1)/(t + 1); big: z = −1/t.
    let num = big.select(-one, small.select(t, t - one));
    let den = big.select(t, small.select(one, t + one));
    let z = num / den;
    // Cephes adds the offset's low part to the small result first, then its high part.
    let (low, high) = (
        big.select(
            F4::splat(MORE_BITS),
            small.select(F4::ZERO, F4::splat(0.5 * MORE_BITS)),
        ),
        big.select(
            F4::splat(std::f64::consts::FRAC_PI_2),
            small.select(F4::ZERO, F4::splat(std::f64::consts::FRAC_PI_4)),
        ),
    );
    let zz = z * z;
    let r = high + (poly(zz, P) / poly(zz, Q) * (z * zz) + z + low);
    r.copysign(x)
}

/// Sine and cosine of every lane (Cephes `sin`/`cos`: reduction by π/2 in three parts, then
/// degree-13/12 polynomials).
#[inline(always)]
pub fn sin_cos(x: F4) -> (F4, F4) {
    const S: [f64; 6] = [
        -1.66666666666666307295E-1,
        8.33333333332211858878E-3,
        -1.98412698295895385996E-4,
        2.75573136213857245213E-6,
        -2.50507477628578072866E-8,
        1.58962301576546568060E-10,
    ];
    const C: [f64; 6] = [
        4.16666666666665929218E-2,
        -1.38888888888730564116E-3,
        2.48015872888517045348E-5,
        -2.75573141792967388112E-7,
        2.08757008419747316778E-9,
        -1.13585365213876817300E-11,
    ];
    /// π/2 in three parts, the first two with trailing zeros so that y·DP1, y·DP2 are exact.
    const DP1: f64 = 7.853981554508209228515625E-1 * 2.0;
    const DP2: f64 = 7.94662735614792836714E-9 * 2.0;
    const DP3: f64 = 3.06161699786838294307E-17 * 2.0;
    let xa = x.abs();
    if !xa.simd_lt(F4::splat(REDUCIBLE)).all() {
        // A lane past the reduction's range, infinite or NaN: libm for all four.
        let a = lanes(x);
        let (s, c): (Vec4, Vec4) = (a.map(libm::sin), a.map(libm::cos));
        return (F4::from(s), F4::from(c));
    }
    let y = (xa * std::f64::consts::FRAC_2_PI + ROUNDER) - ROUNDER;
    // The quadrant q mod 4 from r = y − 4·round(y/4) ∈ {0, 1, ±2, −1} for q ≡ 0, 1, 2, 3.
    let r = y - ((y * 0.25 + ROUNDER) - ROUNDER) * 4.0;
    let xr = ((xa - y * DP1) - y * DP2) - y * DP3;
    let x2 = xr * xr;
    let s = xr * x2 * poly(x2, S) + xr;
    let c = x2 * x2 * poly(x2, C) + (F4::ONE - x2 * 0.5);
    let swap = r.abs().simd_eq(F4::ONE);
    let sin_negative = r.simd_gt(F4::splat(1.5)) | r.simd_lt(F4::splat(-0.5));
    let cos_negative = r.simd_gt(F4::splat(0.5)) | r.simd_lt(F4::splat(-1.5));
    let sin = swap.select(c, s);
    let sin = sin_negative.select(-sin, sin);
    let sin = x.is_sign_negative().select(-sin, sin);
    let cos = swap.select(s, c);
    let cos = cos_negative.select(-cos, cos);
    (sin, cos)
}

type Vec4 = [f64; 4];

/// Sine of every lane.
#[inline]
pub fn sin(x: F4) -> F4 {
    sin_cos(x).0
}

/// Cosine of every lane.
#[inline]
pub fn cos(x: F4) -> F4 {
    sin_cos(x).1
}

/// e^x of every lane, by libm lane by lane (the tyre needs one per evaluation): the scalar
/// path's bits.
#[inline]
pub fn exp(x: F4) -> F4 {
    F4::from(lanes(x).map(libm::exp))
}

/// cos(atan x) = 1/√(1 + x²) on every lane (the scalar `cos_atan`).
#[inline]
pub fn cos_atan(x: F4) -> F4 {
    F4::ONE / (x * x + 1.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units of the last place of `reference` (at least one ulp of 1e-300, so that
    /// an exact zero compares).
    fn ulps(value: f64, reference: f64) -> f64 {
        let ulp = (libm::nextafter(reference.abs(), f64::INFINITY) - reference.abs()).max(1e-300);
        (value - reference).abs() / ulp
    }

    fn grid() -> Vec<f64> {
        let mut xs = vec![0.0, -0.0, 0.66, -0.66, 2.414_213_562_373_095, 1e-300, 1e300];
        let n = 200_000;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            xs.push(-10.0 + 20.0 * t);
            xs.push(libm::exp(-30.0 + 60.0 * t));
            xs.push(-libm::exp(-30.0 + 60.0 * t));
        }
        xs
    }

    #[test]
    fn atan_is_within_one_ulp_of_libm() {
        let xs = grid();
        let mut worst = 0.0_f64;
        for c in xs.chunks(4) {
            let mut a = [0.0; 4];
            a[..c.len()].copy_from_slice(c);
            let got = lanes(atan(F4::from(a)));
            for (g, x) in got.iter().zip(a) {
                worst = worst.max(ulps(*g, libm::atan(x)));
            }
        }
        assert!(worst <= 1.0, "atan: {worst} ulp");
        assert!(lanes(atan(F4::splat(f64::NAN)))[0].is_nan());
        assert_eq!(
            lanes(atan(F4::splat(f64::INFINITY)))[0],
            libm::atan(f64::INFINITY)
        );
        assert_eq!(
            lanes(atan(F4::splat(-0.0)))[0].to_bits(),
            (-0.0f64).to_bits()
        );
    }

    #[test]
    fn sin_and_cos_are_within_one_ulp_of_libm() {
        // Absolute error in ulps of 1 near the zeros (where libm's result is small and the
        // reduction's last bit shows), relative elsewhere.
        let xs = grid();
        let (mut ws, mut wc) = (0.0_f64, 0.0_f64);
        for c in xs.chunks(4) {
            let mut a = [0.0; 4];
            a[..c.len()].copy_from_slice(c);
            let (s, co) = sin_cos(F4::from(a));
            for ((s, co), x) in lanes(s).iter().zip(lanes(co)).zip(a) {
                let (rs, rc) = (libm::sin(x), libm::cos(x));
                ws = ws.max(ulps(*s, rs).min((s - rs).abs() / f64::EPSILON));
                wc = wc.max(ulps(co, rc).min((co - rc).abs() / f64::EPSILON));
            }
        }
        assert!(ws <= 1.0 && wc <= 1.0, "sin {ws} ulp, cos {wc} ulp");
        let (s, c) = sin_cos(F4::from([f64::NAN, f64::INFINITY, 1e200, -1e16]));
        let (s, c) = (lanes(s), lanes(c));
        assert!(s[0].is_nan() && c[1].is_nan());
        assert_eq!((s[2], c[3]), (libm::sin(1e200), libm::cos(-1e16)));
    }
}
