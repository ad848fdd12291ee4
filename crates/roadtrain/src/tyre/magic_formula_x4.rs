//! The Magic Formula on four tyres at once: [`MagicFormula::evaluate`]'s equations (Pacejka
//! 2006 4.E1–4.E78, γ = 0) on four lanes of slip and load ([`crate::lanes`]), the branches of
//! the scalar formula as lane selections. What the simulation's `f64` right-hand side
//! evaluates its Magic Formula tyres with (`forces.rs`); the scalar formula stays for the dual
//! numbers of the linearisation, the quasi-static wheel's Newton iteration and single calls.
//! The two agree to rounding (test below: within a few 1e-16 of the tyre's load).

use super::magic_formula::{Combination, MagicFormula};
use crate::lane_dual::{Dual4, Lane};
use crate::lanes::{atan, cos_atan, sin, F4};
use std::f64::consts::FRAC_2_PI;

/// The load- and road-dependent factors on four lanes (`Load` of the scalar formula), in the
/// kernel's number type `N` (the load's derivative rides along in a [`Dual4`]).
struct Load4<N> {
    fz: N,
    dfz: N,
    fz0: f64,
    kx: N,
    cx: f64,
    dx: N,
    ex: N,
    shx: N,
    svx: N,
    ky: N,
    cy: f64,
    dy: N,
    ey: N,
    shy: N,
    svy: N,
}

/// Forces and moment of four tyres (MF convention, as [`MagicFormula::evaluate`]) \[N, N·m\].
#[derive(Debug, Clone, Copy)]
pub struct Forces4 {
    /// F_x of each lane.
    pub longitudinal: F4,
    /// F_y of each lane.
    pub lateral: F4,
    /// M_z of each lane.
    pub aligning_moment: F4,
}

/// The friction factors of four lanes: λ*_μx = LMUX·μ, LVX·LMUX·μ, λ*_μy = LMUY·μ and
/// LVY·LMUY·μ (4.E7, 4.E13, 4.E15, 4.E29), each from its lane's own tyre and road, formed as the
/// scalar formula forms them. Tyres that differ in LMUX and LMUY alone (a preset's per-axle
/// friction scaling) share a batch through these.
#[derive(Debug, Clone, Copy)]
pub struct Friction4 {
    mux: F4,
    vx: F4,
    muy: F4,
    vy: F4,
}

impl Friction4 {
    /// The factors of tyres `tyres` on roads of friction scale `mu`, lane by lane.
    pub fn of(tyres: [&MagicFormula; 4], mu: [f64; 4]) -> Friction4 {
        let lane = |f: &dyn Fn(&MagicFormula, f64) -> f64| {
            F4::from(std::array::from_fn::<f64, 4, _>(|j| f(tyres[j], mu[j])))
        };
        Friction4 {
            mux: lane(&|t, m| t.c.LMUX * m),
            vx: lane(&|t, m| t.c.LVX * t.c.LMUX * m),
            muy: lane(&|t, m| t.c.LMUY * m),
            vy: lane(&|t, m| t.c.LVY * t.c.LMUY * m),
        }
    }
}

/// a + b·x in the kernel's number type (the scalar `lin`'s order).
#[inline(always)]
fn lin<N: Lane>(a: f64, b: f64, x: N) -> N {
    x * b + a
}

/// a + b·x + c·x² (the scalar `quad`'s order).
#[inline(always)]
fn quad<N: Lane>(a: f64, b: f64, c: f64, x: N) -> N {
    (x * c + b) * x + a
}

impl MagicFormula {
    /// Whether `other` is this tyre but for its friction scales LMUX and LMUY: then the two
    /// evaluate in one batch ([`Friction4`]).
    pub fn same_but_friction(&self, other: &MagicFormula) -> bool {
        let mut c = other.c.clone();
        (c.LMUX, c.LMUY) = (self.c.LMUX, self.c.LMUY);
        c == self.c && other.combination == self.combination
    }

    /// [`MagicFormula::evaluate`] on four lanes: slip κ, α* = tan α_MF, load F_z (> 0 on every
    /// lane) and the friction factors of each lane's tyre and road; every other coefficient is
    /// this tyre's.
    pub fn evaluate_x4(&self, kappa: F4, alpha: F4, fz: F4, mu: &Friction4) -> Forces4 {
        let [fx, fy, mz] = self.lanes4(kappa, alpha, fz, mu);
        Forces4 {
            longitudinal: fx,
            lateral: fy,
            aligning_moment: mz,
        }
    }

    /// [`MagicFormula::evaluate_x4`] and the forces' derivatives in the load, ∂/∂F_z \[N/N,
    /// N·m/N\] (forward mode, [`Dual4`]): the values have `evaluate_x4`'s bits.
    pub fn evaluate_x4_with_load_slopes(
        &self,
        kappa: F4,
        alpha: F4,
        fz: F4,
        mu: &Friction4,
    ) -> (Forces4, Forces4) {
        let [fx, fy, mz] = self.lanes4(kappa, alpha, Dual4::variable(fz), mu);
        (
            Forces4 {
                longitudinal: fx.v,
                lateral: fy.v,
                aligning_moment: mz.v,
            },
            Forces4 {
                longitudinal: fx.d,
                lateral: fy.d,
                aligning_moment: mz.d,
            },
        )
    }

    /// F_x, F_y, M_z of four lanes in the number type of the load.
    #[inline(always)]
    fn lanes4<N: Lane>(&self, kappa: F4, alpha: F4, fz: N, mu: &Friction4) -> [N; 3] {
        let c = &self.c;
        let l = self.load4(fz, mu);
        let fx = self.fx4(&l, kappa, alpha);
        let zero = N::lift(F4::ZERO);
        let (fy, fy0, svyk) = match self.combination {
            Combination::Uncombined => {
                let fy0 = self.fy0_core4(&l, l.shy + alpha) + l.svy;
                (fy0, fy0, zero)
            }
            Combination::Weighting => {
                let fy0 = self.fy0_core4(&l, l.shy + alpha) + l.svy;
                let mu_y = l.dy / fz;
                let dvyk = mu_y * fz * lin(c.RVY1, c.RVY2, l.dfz) * cos_atan(alpha * c.RVY4);
                let svyk = dvyk * sin(atan(kappa * c.RVY6) * c.RVY5) * c.LVYKA;
                let shyk = lin(c.RHY1, c.RHY2, l.dfz);
                let byk = cos_atan((alpha - c.RBY3) * c.RBY2) * (c.RBY1 * c.LYKA);
                let eyk = lin(c.REY1, c.REY2, l.dfz).min_one();
                let fy = fy0 * weight4(N::lift(byk), c.RCY1, eyk, shyk + kappa)
                    / weight4(N::lift(byk), c.RCY1, eyk, shyk)
                    + svyk;
                (fy, fy0, svyk)
            }
            Combination::FrictionEllipse => {
                let k_s = l.shx + kappa;
                let a_s = l.shy + alpha;
                let rho = (k_s * k_s + a_s * a_s).sqrt();
                let fy = a_s.abs() / rho * self.fy0_core4(&l, rho.copysign(a_s.value())) + l.svy;
                let none = k_s.value().simd_eq(F4::ZERO) & a_s.value().simd_eq(F4::ZERO);
                let fy = N::select(none, l.svy + a_s * l.ky, fy);
                (fy, fy, zero)
            }
        };
        let mz = self.mz4(&l, kappa, alpha, [fx, fy, fy0, svyk], mu);
        [fx, fy, mz]
    }

    /// The load's factors (4.E1–4.E30), as the scalar `load`.
    #[inline(always)]
    fn load4<N: Lane>(&self, fz: N, mu: &Friction4) -> Load4<N> {
        let c = &self.c;
        let fz0 = c.FNOMIN * c.LFZO;
        let dfz = (fz - fz0) / fz0;
        let x = fz / (c.PKY2 * fz0);
        Load4 {
            fz,
            dfz,
            fz0,
            kx: fz * lin(c.PKX1, c.PKX2, dfz) * (dfz * c.PKX3).exp() * c.LKX,
            cx: c.PCX1 * c.LCX,
            dx: lin(c.PDX1, c.PDX2, dfz) * fz * mu.mux,
            ex: quad(c.PEX1, c.PEX2, c.PEX3, dfz) * c.LEX,
            shx: lin(c.PHX1, c.PHX2, dfz) * c.LHX,
            svx: fz * lin(c.PVX1, c.PVX2, dfz) * mu.vx,
            ky: x * 2.0 / (x * x + 1.0) * (c.PKY1 * fz0 * c.LKY),
            cy: c.PCY1 * c.LCY,
            dy: lin(c.PDY1, c.PDY2, dfz) * fz * mu.muy,
            ey: lin(c.PEY1, c.PEY2, dfz) * c.LEY,
            shy: lin(c.PHY1, c.PHY2, dfz) * c.LHY,
            svy: fz * lin(c.PVY1, c.PVY2, dfz) * mu.vy,
        }
    }

    /// D_x sin(C_x atan(B_x x − E_x(B_x x − atan(B_x x)))) (4.E9–4.E18).
    #[inline(always)]
    fn fx0_core4<N: Lane>(&self, l: &Load4<N>, x: N) -> N {
        let ex = (l.ex * (F4::ONE - x.value().signum() * self.c.PEX4)).min_one();
        let bxx = l.kx / (l.dx * l.cx) * x;
        l.dx * (((bxx - ex * (bxx - bxx.atan())).atan()) * l.cx).sin()
    }

    /// D_y sin(C_y atan(B_y x − E_y(B_y x − atan(B_y x)))) (4.E19–4.E30).
    #[inline(always)]
    fn fy0_core4<N: Lane>(&self, l: &Load4<N>, x: N) -> N {
        let ey = (l.ey * (F4::ONE - x.value().signum() * self.c.PEY3)).min_one();
        let byx = l.ky / (l.dy * l.cy) * x;
        l.dy * (((byx - ey * (byx - byx.atan())).atan()) * l.cy).sin()
    }

    /// F_x: pure, weighted by G_xα (4.E50–4.E57) or on the friction ellipse (the scalar `fx`).
    #[inline(always)]
    fn fx4<N: Lane>(&self, l: &Load4<N>, kappa: F4, alpha: F4) -> N {
        let c = &self.c;
        match self.combination {
            Combination::Uncombined => self.fx0_core4(l, l.shx + kappa) + l.svx,
            Combination::Weighting => {
                let fx0 = self.fx0_core4(l, l.shx + kappa) + l.svx;
                let shxa = N::lift(F4::splat(c.RHX1));
                let bxa = N::lift(cos_atan(kappa * c.RBX2) * (c.RBX1 * c.LXAL));
                let exa = lin(c.REX1, c.REX2, l.dfz).min_one();
                fx0 * weight4(bxa, c.RCX1, exa, shxa + alpha) / weight4(bxa, c.RCX1, exa, shxa)
            }
            Combination::FrictionEllipse => {
                let k_s = l.shx + kappa;
                let a_s = l.shy + alpha;
                let rho = (k_s * k_s + a_s * a_s).sqrt();
                let fx = k_s.abs() / rho * self.fx0_core4(l, rho.copysign(k_s.value())) + l.svx;
                let none = k_s.value().simd_eq(F4::ZERO) & a_s.value().simd_eq(F4::ZERO);
                N::select(none, l.svx + k_s * l.kx, fx)
            }
        }
    }

    /// M_z (4.E31–4.E49, 4.E71–4.E78; the scalar `mz`), from F_x, F_y, F_y0 and S_Vyκ.
    #[inline(always)]
    fn mz4<N: Lane>(
        &self,
        l: &Load4<N>,
        kappa: F4,
        alpha: F4,
        [fx, fy, fy0, svyk]: [N; 4],
        mu: &Friction4,
    ) -> N {
        let c = &self.c;
        let (fz, dfz, r0) = (l.fz, l.dfz, c.UNLOADED_RADIUS);
        let cos_a = cos_atan(alpha);
        let lmuy = mu.muy;
        let alpha_t = lin(c.QHZ1, c.QHZ2, dfz) + alpha;
        let alpha_r = l.shy + alpha + l.svy / l.ky;
        let bt = quad(c.QBZ1, c.QBZ2, c.QBZ3, dfz) * (F4::splat(c.LKY) / lmuy);
        let ct = c.QCZ1;
        let dt = fz * lin(c.QDZ1, c.QDZ2, dfz) * (c.LTR * r0 / l.fz0);
        let et = (quad(c.QEZ1, c.QEZ2, c.QEZ3, dfz)
            * ((bt * alpha_t * ct).atan() * (c.QEZ4 * FRAC_2_PI) + 1.0))
            .min_one();
        let br = l.ky / l.dy * c.QBZ10 + F4::splat(c.QBZ9 * c.LKY) / lmuy;
        let dr = fz * lin(c.QDZ6, c.QDZ7, dfz) * (lmuy * (r0 * c.LRES)) * cos_a;
        let trail = |a: N| -> N {
            let ba = bt * a;
            dt * ((ba - et * (ba - ba.atan())).atan() * ct).cos() * cos_a
        };
        let residual = |a: N| dr * (br * a).cos_atan();
        match self.combination {
            Combination::Uncombined => -(trail(alpha_t) * fy0) + residual(alpha_r),
            _ => {
                let r = l.kx / l.ky;
                let eq = |a: N| -> N {
                    let e = (a * a + r * r * kappa * kappa)
                        .sqrt()
                        .atan()
                        .copysign(a.value());
                    let none = a.value().simd_eq(F4::ZERO) & kappa.simd_eq(F4::ZERO);
                    N::select(none, a, e)
                };
                let s = lin(c.SSZ1, c.SSZ2, fy / l.fz0) * (r0 * c.LS);
                -(trail(eq(alpha_t)) * (fy - svyk)) + residual(eq(alpha_r)) + s * fx
            }
        }
    }
}

/// cos(C atan(B x − E(B x − atan(B x)))) on four lanes (4.E53, 4.E61).
#[inline(always)]
fn weight4<N: Lane>(b: N, c: f64, e: N, x: N) -> N {
    let bx = b * x;
    ((bx - e * (bx - bx.atan())).atan() * c).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::lanes;

    fn tyre(combination: Combination) -> MagicFormula {
        let text = crate::vehicle::presets::TYRE_FILES[0].1;
        let mut mf = MagicFormula::from_tir(text).unwrap();
        mf.combination = combination;
        // The shipped file leaves the lateral weighting at zero: typical values (Pacejka 2006,
        // table 4.2's car tyre) so that every term of G_yκ and S_Vyκ counts.
        let c = &mut mf.c;
        (c.RBY1, c.RBY2, c.RBY3, c.RCY1, c.RHY1) = (10.6, 7.8, 0.002, 1.06, 0.003);
        (c.RVY1, c.RVY2, c.RVY4, c.RVY5, c.RVY6) = (0.05, 0.02, 12.0, 1.9, 10.0);
        (c.RHX1, c.REX1, c.REY1) = (0.002, 0.3, 0.2);
        mf
    }

    /// Every lane of the four-lane formula against the scalar one over combined slips, loads
    /// and roads, in all three combination modes: within 4e-16 × F_z (forces) and 4e-16 × F_z ×
    /// R0 (moment), a few roundings of the largest term.
    #[test]
    fn four_lanes_agree_with_the_scalar_formula_to_rounding() {
        let slips = [
            -1.0, -0.3, -0.1, -0.02, -1e-3, 0.0, 1e-3, 0.02, 0.1, 0.3, 1.0,
        ];
        for combination in [
            Combination::Uncombined,
            Combination::Weighting,
            Combination::FrictionEllipse,
        ] {
            let mf = tyre(combination);
            let r0 = mf.c.UNLOADED_RADIUS;
            let mut worst = [0.0_f64; 3];
            let mut cases = Vec::new();
            for load in [0.05, 0.3, 1.0, 1.7, 3.0] {
                for mu in [0.2, 1.0, 1.3] {
                    for &k in &slips {
                        for &a in &slips {
                            cases.push((k, a, load * mf.c.FNOMIN, mu));
                        }
                    }
                }
            }
            // The zero-slip case lies off the lane boundaries too: shift the start.
            cases.rotate_left(3);
            for chunk in cases.chunks(4) {
                let mut q = [chunk[0]; 4];
                q[..chunk.len()].copy_from_slice(chunk);
                let f4 = |i: usize| F4::from(q.map(|c| [c.0, c.1, c.2, c.3][i]));
                let got = mf.evaluate_x4(
                    f4(0),
                    f4(1),
                    f4(2),
                    &Friction4::of([&mf; 4], q.map(|c| c.3)),
                );
                let (fx, fy, mz) = (
                    lanes(got.longitudinal),
                    lanes(got.lateral),
                    lanes(got.aligning_moment),
                );
                for (j, &(k, a, fz, mu)) in q.iter().enumerate() {
                    let s = mf.evaluate(k, a, fz, mu);
                    worst[0] = worst[0].max((fx[j] - s.longitudinal).abs() / fz);
                    worst[1] = worst[1].max((fy[j] - s.lateral).abs() / fz);
                    worst[2] = worst[2].max((mz[j] - s.aligning_moment).abs() / (fz * r0));
                }
            }
            assert!(
                worst.iter().all(|w| *w <= 4e-16),
                "{combination:?}: |ΔF_x|/F_z {:e}, |ΔF_y|/F_z {:e}, |ΔM_z|/(F_z R0) {:e}",
                worst[0],
                worst[1],
                worst[2]
            );
        }
    }
    /// The forces' slopes in the load (forward mode) against central differences of the
    /// scalar formula in F_z, in all three modes; the values keep `evaluate_x4`'s bits.
    #[test]
    fn load_slopes_match_central_differences() {
        for combination in [
            Combination::Uncombined,
            Combination::Weighting,
            Combination::FrictionEllipse,
        ] {
            let mf = tyre(combination);
            let r0 = mf.c.UNLOADED_RADIUS;
            let mut worst = 0.0_f64;
            for load in [0.2, 1.0, 2.5] {
                for (k, a) in [
                    (-0.3, 0.1),
                    (-0.01, -0.05),
                    (0.0, 0.02),
                    (0.05, 0.0),
                    (0.4, -0.3),
                ] {
                    let kappa = F4::from([k, -k, k * 0.5, k * 2.0]);
                    let alpha = F4::from([a, a * 0.3, -a, a * 2.0]);
                    let fz = F4::from([1.0, 0.8, 1.3, 0.6]) * (load * mf.c.FNOMIN);
                    let mu = Friction4::of([&mf; 4], [1.0, 0.5, 1.2, 0.8]);
                    let plain = mf.evaluate_x4(kappa, alpha, fz, &mu);
                    let (value, slope) = mf.evaluate_x4_with_load_slopes(kappa, alpha, fz, &mu);
                    for (p, v) in [
                        (plain.longitudinal, value.longitudinal),
                        (plain.lateral, value.lateral),
                        (plain.aligning_moment, value.aligning_moment),
                    ] {
                        let (p, v) = (lanes(p), lanes(v));
                        assert_eq!(p.map(f64::to_bits), v.map(f64::to_bits));
                    }
                    let (kl, al, fl) = (lanes(kappa), lanes(alpha), lanes(fz));
                    let mul = [1.0, 0.5, 1.2, 0.8];
                    for j in 0..4 {
                        let h = 1e-4 * fl[j];
                        let up = mf.evaluate(kl[j], al[j], fl[j] + h, mul[j]);
                        let down = mf.evaluate(kl[j], al[j], fl[j] - h, mul[j]);
                        let fd = [
                            (up.longitudinal - down.longitudinal) / (2.0 * h),
                            (up.lateral - down.lateral) / (2.0 * h),
                            (up.aligning_moment - down.aligning_moment) / (2.0 * h * r0),
                        ];
                        let got = [
                            lanes(slope.longitudinal)[j],
                            lanes(slope.lateral)[j],
                            lanes(slope.aligning_moment)[j] / r0,
                        ];
                        for (g, f) in got.iter().zip(fd) {
                            worst = worst.max((g - f).abs());
                        }
                    }
                }
            }
            // The slopes are of order 1 (N/N): the central difference's truncation and
            // rounding are below 1e-7 of that.
            assert!(
                worst <= 1e-6,
                "{combination:?}: worst slope error {worst:e}"
            );
        }
    }
}
