//! The Magic Formula 5.2 implementation against an independent evaluation of the published
//! equations (Pacejka 2006, §4.3.2, eqs. 4.E1–4.E78 with γ = 0), written here from the
//! formulas with the coefficients read by a separate minimal reader of the shipped `.tir`.

use std::collections::HashMap;

use roadtrain::tyre::magic_formula::Combination;
use roadtrain::tyre::{MagicFormula, SlipState, TyreModel};

const TIR: &str = include_str!("../../../presets/tyres/335_65R22_5_G275MSA_95psi.tir");
const LOADS: [f64; 4] = [10e3, 20e3, 29.9e3, 40e3];

/// `KEY = number` lines of the file (the file is SI; comments after `$`).
fn coefficients() -> HashMap<String, f64> {
    let mut m = HashMap::new();
    for line in TIR.lines() {
        let line = line.split('$').next().unwrap();
        if let Some((k, v)) = line.split_once('=') {
            if let Ok(x) = v.trim().parse::<f64>() {
                m.insert(k.trim().to_string(), x);
            }
        }
    }
    m
}

struct Mf52 {
    p: HashMap<String, f64>,
}

impl Mf52 {
    fn c(&self, k: &str) -> f64 {
        // Absent optional coefficients are 0, absent scaling factors 1.
        *self
            .p
            .get(k)
            .unwrap_or(if k.starts_with('L') { &1.0 } else { &0.0 })
    }

    fn dfz(&self, fz: f64) -> f64 {
        let fz0 = self.c("FNOMIN") * self.c("LFZO");
        (fz - fz0) / fz0
    }

    /// 4.E9–4.E18.
    fn fx0(&self, kappa: f64, fz: f64) -> f64 {
        let dfz = self.dfz(fz);
        let shx = (self.c("PHX1") + self.c("PHX2") * dfz) * self.c("LHX");
        let kx = kappa + shx;
        let cx = self.c("PCX1") * self.c("LCX");
        let mux = (self.c("PDX1") + self.c("PDX2") * dfz) * self.c("LMUX");
        let dx = mux * fz;
        let ex = (self.c("PEX1") + self.c("PEX2") * dfz + self.c("PEX3") * dfz * dfz)
            * (1.0 - self.c("PEX4") * kx.signum())
            * self.c("LEX");
        let kxk = fz
            * (self.c("PKX1") + self.c("PKX2") * dfz)
            * libm::exp(self.c("PKX3") * dfz)
            * self.c("LKX");
        let bx = kxk / (cx * dx);
        let svx = fz * (self.c("PVX1") + self.c("PVX2") * dfz) * self.c("LVX") * self.c("LMUX");
        dx * libm::sin(cx * libm::atan(bx * kx - ex * (bx * kx - libm::atan(bx * kx)))) + svx
    }

    fn ky(&self, fz: f64) -> f64 {
        let fz0 = self.c("FNOMIN") * self.c("LFZO");
        self.c("PKY1")
            * fz0
            * libm::sin(2.0 * libm::atan(fz / (self.c("PKY2") * fz0)))
            * self.c("LKY")
    }

    /// 4.E19–4.E30 (α* = tan α).
    fn fy0(&self, alpha: f64, fz: f64) -> f64 {
        let dfz = self.dfz(fz);
        let shy = (self.c("PHY1") + self.c("PHY2") * dfz) * self.c("LHY");
        let ay = alpha + shy;
        let cy = self.c("PCY1") * self.c("LCY");
        let muy = (self.c("PDY1") + self.c("PDY2") * dfz) * self.c("LMUY");
        let dy = muy * fz;
        let ey = (self.c("PEY1") + self.c("PEY2") * dfz)
            * (1.0 - self.c("PEY3") * ay.signum())
            * self.c("LEY");
        let by = self.ky(fz) / (cy * dy);
        let svy = fz * (self.c("PVY1") + self.c("PVY2") * dfz) * self.c("LVY") * self.c("LMUY");
        dy * libm::sin(cy * libm::atan(by * ay - ey * (by * ay - libm::atan(by * ay)))) + svy
    }

    /// 4.E50–4.E57.
    fn fx(&self, kappa: f64, alpha: f64, fz: f64) -> f64 {
        let dfz = self.dfz(fz);
        let shxa = self.c("RHX1");
        let bxa = self.c("RBX1") * libm::cos(libm::atan(self.c("RBX2") * kappa)) * self.c("LXAL");
        let cxa = self.c("RCX1");
        let exa = self.c("REX1") + self.c("REX2") * dfz;
        let a_s = alpha + shxa;
        let gxa0 =
            libm::cos(cxa * libm::atan(bxa * shxa - exa * (bxa * shxa - libm::atan(bxa * shxa))));
        let gxa =
            libm::cos(cxa * libm::atan(bxa * a_s - exa * (bxa * a_s - libm::atan(bxa * a_s))))
                / gxa0;
        gxa * self.fx0(kappa, fz)
    }

    /// 4.E58–4.E67.
    fn fy(&self, kappa: f64, alpha: f64, fz: f64) -> f64 {
        let dfz = self.dfz(fz);
        let muy = (self.c("PDY1") + self.c("PDY2") * dfz) * self.c("LMUY");
        let dvyk = muy
            * fz
            * (self.c("RVY1") + self.c("RVY2") * dfz)
            * libm::cos(libm::atan(self.c("RVY4") * alpha));
        let svyk =
            dvyk * libm::sin(self.c("RVY5") * libm::atan(self.c("RVY6") * kappa)) * self.c("LVYKA");
        let shyk = self.c("RHY1") + self.c("RHY2") * dfz;
        let ks = kappa + shyk;
        let byk = self.c("RBY1")
            * libm::cos(libm::atan(self.c("RBY2") * (alpha - self.c("RBY3"))))
            * self.c("LYKA");
        let cyk = self.c("RCY1");
        let eyk = self.c("REY1") + self.c("REY2") * dfz;
        let g0 =
            libm::cos(cyk * libm::atan(byk * shyk - eyk * (byk * shyk - libm::atan(byk * shyk))));
        let g =
            libm::cos(cyk * libm::atan(byk * ks - eyk * (byk * ks - libm::atan(byk * ks)))) / g0;
        g * self.fy0(alpha, fz) + svyk
    }

    /// 4.E31–4.E49 and 4.E71–4.E78: combined aligning moment, given the combined forces.
    fn mz(&self, kappa: f64, alpha: f64, fz: f64, fx: f64, fy: f64, svyk: f64) -> f64 {
        let dfz = self.dfz(fz);
        let fz0 = self.c("FNOMIN") * self.c("LFZO");
        let r0 = self.c("UNLOADED_RADIUS");
        let cos_a = (1.0 / (1.0 + alpha * alpha)).sqrt();
        let sht = self.c("QHZ1") + self.c("QHZ2") * dfz;
        let shy = (self.c("PHY1") + self.c("PHY2") * dfz) * self.c("LHY");
        let svy = fz * (self.c("PVY1") + self.c("PVY2") * dfz) * self.c("LVY") * self.c("LMUY");
        let ky = self.ky(fz);
        let shf = shy + svy / ky;
        let at = alpha + sht;
        let ar = alpha + shf;
        let kx = fz
            * (self.c("PKX1") + self.c("PKX2") * dfz)
            * libm::exp(self.c("PKX3") * dfz)
            * self.c("LKX");
        let at_eq = libm::atan((at * at + (kx / ky).powi(2) * kappa * kappa).sqrt()) * at.signum();
        let ar_eq = libm::atan((ar * ar + (kx / ky).powi(2) * kappa * kappa).sqrt()) * ar.signum();
        let bt = (self.c("QBZ1") + self.c("QBZ2") * dfz + self.c("QBZ3") * dfz * dfz)
            * self.c("LKY")
            / self.c("LMUY");
        let ct = self.c("QCZ1");
        let dt = fz * (self.c("QDZ1") + self.c("QDZ2") * dfz) * self.c("LTR") * r0 / fz0;
        let et = (self.c("QEZ1") + self.c("QEZ2") * dfz + self.c("QEZ3") * dfz * dfz)
            * (1.0 + self.c("QEZ4") * 2.0 / std::f64::consts::PI * libm::atan(bt * ct * at));
        let t = dt
            * libm::cos(ct * libm::atan(bt * at_eq - et * (bt * at_eq - libm::atan(bt * at_eq))))
            * cos_a;
        let cy = self.c("PCY1") * self.c("LCY");
        let dy = (self.c("PDY1") + self.c("PDY2") * dfz) * self.c("LMUY") * fz;
        let br = self.c("QBZ9") * self.c("LKY") / self.c("LMUY")
            + self.c("QBZ10") * (ky / (cy * dy)) * cy;
        let dr = fz
            * r0
            * (self.c("QDZ6") + self.c("QDZ7") * dfz)
            * self.c("LRES")
            * self.c("LMUY")
            * cos_a;
        let mzr = dr * libm::cos(libm::atan(br * ar_eq));
        let s = r0 * (self.c("SSZ1") + self.c("SSZ2") * fy / fz0) * self.c("LS");
        -t * (fy - svyk) + mzr + s * fx
    }
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * b.abs().max(1.0),
        "{what}: implementation {a} vs formula {b}"
    );
}

fn library(combination: Combination) -> MagicFormula {
    let mut mf = MagicFormula::from_tir(TIR).unwrap();
    mf.combination = combination;
    mf
}

#[test]
fn pure_slip_matches_the_published_equations() {
    let reference = Mf52 { p: coefficients() };
    let mf = library(Combination::Uncombined);
    for fz in LOADS {
        for k in -40..=40 {
            let kappa = k as f64 * 0.02;
            close(
                mf.evaluate(kappa, 0.0, fz, 1.0).longitudinal,
                reference.fx0(kappa, fz),
                "Fx0",
            );
            let alpha = libm::tan((k as f64 * 0.4f64).to_radians());
            close(
                mf.evaluate(0.0, alpha, fz, 1.0).lateral,
                reference.fy0(alpha, fz),
                "Fy0",
            );
        }
    }
}

#[test]
fn combined_slip_matches_the_published_equations() {
    let reference = Mf52 { p: coefficients() };
    let mf = library(Combination::Weighting);
    for fz in LOADS {
        for k in -10..=10 {
            for a in -8..=8 {
                let kappa = k as f64 * 0.05;
                let alpha = libm::tan((a as f64 * 1.5f64).to_radians());
                let f = mf.evaluate(kappa, alpha, fz, 1.0);
                let fx = reference.fx(kappa, alpha, fz);
                let fy = reference.fy(kappa, alpha, fz);
                close(f.longitudinal, fx, "Fx");
                close(f.lateral, fy, "Fy");
                // This file has no κ-induced side force: S_Vyκ = 0 (RVY1..6 = 0).
                close(
                    f.aligning_moment,
                    reference.mz(kappa, alpha, fz, fx, fy, 0.0),
                    "Mz",
                );
            }
        }
    }
}

#[test]
fn friction_ellipse_combines_on_the_resultant_slip() {
    // FE_METHOD = 'YES' (this file): F = (|s_i|/ρ)·F̂_i(sgn s_i·ρ) + S_V on the shifted slips.
    let reference = Mf52 { p: coefficients() };
    let mf = MagicFormula::from_tir(TIR).unwrap();
    assert_eq!(mf.combination, Combination::FrictionEllipse);
    let c = coefficients();
    for fz in LOADS {
        let dfz = reference.dfz(fz);
        let shy = c["PHY1"] + c["PHY2"] * dfz;
        let svy = fz * (c["PVY1"] + c["PVY2"] * dfz);
        for (kappa, alpha) in [(-0.1, 0.05), (0.2, -0.1), (-1.0, 0.02), (0.03, 0.2)] {
            let a_s: f64 = alpha + shy;
            let rho = (kappa * kappa + a_s * a_s).sqrt();
            // Pure curves at the resultant slip, shift-free: F̂_y(x) = F_y0(x − S_Hy) − S_Vy.
            let fx = kappa.abs() / rho * reference.fx0(kappa.signum() * rho, fz);
            let fy = a_s.abs() / rho * (reference.fy0(a_s.signum() * rho - shy, fz) - svy) + svy;
            let f = mf.evaluate(kappa, alpha, fz, 1.0);
            close(f.longitudinal, fx, "FE Fx");
            close(f.lateral, fy, "FE Fy");
        }
        // A locked wheel slides: its side force is bounded by μ_y F_z times the sideways share
        // of the slip, |a_s|/ρ — far below the rolling tyre's K_y·tan α.
        let a_s: f64 = 0.05 + shy;
        let locked = mf.evaluate(-1.0, 0.05, fz, 1.0).lateral - svy;
        let mu_y = (c["PDY1"] + c["PDY2"] * dfz).abs();
        let bound = mu_y * fz * a_s.abs() / (1.0 + a_s * a_s).sqrt();
        assert!(locked.abs() <= bound, "locked {locked} vs bound {bound}");
        let rolling = mf.evaluate(0.0, 0.05, fz, 1.0).lateral.abs();
        // μ_y F_z / K_y is 0.15 … 0.19 over these loads.
        assert!(bound < 0.25 * rolling, "bound {bound} vs rolling {rolling}");
    }
}

#[test]
fn cornering_stiffness_is_the_pky_formula() {
    let mf = MagicFormula::from_tir(TIR).unwrap();
    let c = coefficients();
    for fz in LOADS {
        let ky =
            (c["PKY1"] * c["FNOMIN"] * libm::sin(2.0 * libm::atan(fz / (c["PKY2"] * c["FNOMIN"]))))
                .abs();
        close(mf.cornering_stiffness(fz), ky, "K_y");
        // And it is the slope of the pure curve at its shifted origin.
        let mf = library(Combination::Uncombined);
        let dfz = (fz - c["FNOMIN"]) / c["FNOMIN"];
        let a0 = -(c["PHY1"] + c["PHY2"] * dfz);
        let h = 1e-6;
        let slope = (mf.evaluate(0.0, a0 + h, fz, 1.0).lateral
            - mf.evaluate(0.0, a0 - h, fz, 1.0).lateral)
            / (2.0 * h);
        assert!(
            (slope.abs() / ky - 1.0).abs() < 1e-6,
            "slope {slope} vs K_y {ky}"
        );
    }
    // The shipped file's PKY1 and PKY2 at FNOMIN: ≈ 199.4 kN/rad at 29.9 kN.
    assert!((mf.cornering_stiffness(29.9e3) / 199.4e3 - 1.0).abs() < 5e-4);
}

#[test]
fn road_friction_scales_the_peak_not_the_stiffness() {
    let mf = MagicFormula::from_tir(TIR).unwrap();
    let s = |alpha: f64| SlipState {
        vx: 20.0,
        slip_ratio: 0.0,
        tan_slip_angle: alpha,
    };
    let fz = 30e3;
    // This tyre's curve (C_y = 0.55) rises to its asymptote D_y sin(C_y π/2) without a peak:
    // compare at full sliding.
    let sliding = |mu: f64| mf.forces(&s(1e6), fz, mu).lateral;
    let ratio = sliding(0.5) / sliding(1.0);
    assert!((ratio - 0.5).abs() < 1e-3, "sliding ratio {ratio}");
    // Small-slip force barely changes.
    let small =
        |mu: f64| mf.forces(&s(1e-3), fz, mu).lateral - mf.forces(&s(-1e-3), fz, mu).lateral;
    assert!((small(0.5) / small(1.0) - 1.0).abs() < 0.01);
}

#[test]
fn our_slip_angle_convention_gives_restoring_forces() {
    // Contact sliding to the right (tan α > 0 in roadtrain's convention) pushes left.
    let mf = MagicFormula::from_tir(TIR).unwrap();
    let f = mf.forces(
        &SlipState {
            vx: 20.0,
            slip_ratio: 0.0,
            tan_slip_angle: 0.05,
        },
        30e3,
        1.0,
    );
    assert!(f.lateral > 0.0);
    // And the aligning moment turns the wheel towards its velocity (clockwise, negative).
    assert!(f.aligning_moment < 0.0);
    // Driving slip pushes forward.
    let f = mf.forces(
        &SlipState {
            vx: 20.0,
            slip_ratio: 0.05,
            tan_slip_angle: 0.0,
        },
        30e3,
        1.0,
    );
    assert!(f.longitudinal > 0.0);
}

#[test]
fn reader_reports_missing_coefficients_by_name() {
    let broken = TIR.replace("PKY2 ", "XKY2 ").replace("PCX1 ", "XCX1 ");
    let e = MagicFormula::from_tir(&broken).unwrap_err().to_string();
    assert!(
        e.contains("PCX1 in [LONGITUDINAL_COEFFICIENTS]")
            && e.contains("PKY2 in [LATERAL_COEFFICIENTS]"),
        "{e}"
    );
    let e = MagicFormula::from_tir(&TIR.replace("'MF_05'", "'MF_6.1'"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("MF_6.1"), "{e}");
}

/// What a quasi-static wheel iterates on — the longitudinal curve at a fixed slip angle, load
/// and road, and the longitudinal force alone — is the whole formula's F_x to the bit, and
/// in dual numbers value and slope are the whole formula's to rounding (the dual numbers' own
/// division rounds differently from f64's; past the peak the slope is a small difference of
/// terms of the force's size, so its rounding is the force's), in every way of combining
/// slips, zero resultant slip included.
#[test]
fn the_longitudinal_curve_is_the_whole_formulas_force() {
    use roadtrain::scalar::{Dual, Scalar};
    for combination in [
        Combination::Uncombined,
        Combination::Weighting,
        Combination::FrictionEllipse,
    ] {
        let mf = library(combination);
        for &fz in &LOADS {
            for &mu in &[0.3, 0.8, 1.0] {
                for &alpha in &[0.0, 0.002, -0.03, 0.2] {
                    let curve = mf.longitudinal_curve(alpha, fz, mu);
                    for &kappa in &[0.0, 1e-4, -0.004, 0.05, -0.3, 0.9] {
                        let what = format!("{combination:?} Fz {fz} μ {mu} α {alpha} κ {kappa}");
                        let whole = mf.evaluate(kappa, alpha, fz, mu).longitudinal;
                        let alone = mf.longitudinal(kappa, alpha, fz, mu);
                        assert_eq!(curve.at(kappa).to_bits(), whole.to_bits(), "{what}");
                        assert_eq!(alone.to_bits(), whole.to_bits(), "{what}");
                        let along = curve.at(Dual::new(kappa, 1.0));
                        assert!((along.re - whole).abs() <= 1e-15 * whole.abs(), "{what}");
                        let slope = mf
                            .evaluate(Dual::new(kappa, 1.0), Dual::of(alpha), Dual::of(fz), mu)
                            .longitudinal
                            .eps;
                        assert!(
                            (along.eps - slope).abs() <= 1e-14 * slope.abs().max(whole.abs()),
                            "slope {} against {slope}, {what}",
                            along.eps
                        );
                    }
                }
            }
        }
    }
}

/// The simulation's `f64` right-hand side evaluates its Magic Formula tyres four at a time
/// (`tyre/batch.rs`), the linearisation's dual numbers one by one: in a turning, articulated,
/// slipping state of the EMS (20 MF tyres) and of the tractor–semitrailer, every rate agrees
/// to rounding of its scale.
#[test]
fn the_batched_tyres_give_the_scalar_right_hand_side_to_rounding() {
    use roadtrain::driver::{SpeedControl, SteerInput};
    use roadtrain::scalar::{Dual, Scalar};
    use roadtrain::sim::{Inputs, Model, Settings};
    use roadtrain::vehicle::presets;
    for name in [presets::DEFAULT, "tractor-semitrailer"] {
        let c = presets::load(name).unwrap().unwrap();
        let inputs = Inputs::new(
            SteerInput::Constant { angle: 0.03 },
            SpeedControl::Hold { target: 22.0 },
            22.0,
        );
        let mut plain: Model = Model::new(&c, &inputs, &Settings::new(1.0));
        let mut dual: Model<Dual> = Model::new(&c, &inputs, &Settings::new(1.0));
        let mut y = plain.initial_state(22.0);
        (y[3], y[4], y[6], y[7], y[8], y[9]) = (0.05, -0.03, 0.2, 0.1, 0.02, -0.01);
        // Slip the hubs: every other one driven 2 % faster than its wheels roll …
        let n = y.len();
        let names: Vec<String> = plain.state_names().into_iter().map(|s| s.0).collect();
        let hubs: Vec<usize> = (0..n)
            .filter(|&k| names[k].ends_with("_omega_rad_s"))
            .collect();
        assert!(hubs.len() >= 6, "{name}: hub states {hubs:?} of {names:?}");
        for &k in hubs.iter().step_by(2) {
            y[k] *= 1.02;
        }
        // … and deflect the tyres both ways: combined slip on every tyre.
        for k in 0..n {
            if names[k].ends_with("_deflection_x_m") {
                y[k] = if k % 4 == 1 { 4e-3 } else { -2e-3 };
            } else if names[k].ends_with("_deflection_y_m") {
                y[k] += if k % 4 == 0 { 1e-2 } else { -5e-3 };
            }
        }
        let mut dy = vec![0.0; n];
        plain.evaluate(1.0, &y, &mut dy);
        let yd: Vec<Dual> = y.iter().map(|&v| Dual::of(v)).collect();
        let mut dyd = vec![Dual::of(0.0); n];
        dual.evaluate(1.0, &yd, &mut dyd);
        let mut moved = 0;
        for k in 0..n {
            let (a, b) = (dy[k], dyd[k].re());
            let scale = a.abs().max(b.abs()).max(1e-3);
            assert!(
                (a - b).abs() <= 1e-12 * scale,
                "{name}: {} is {a} batched, {b} scalar",
                names[k]
            );
            moved += usize::from(a != b);
        }
        assert!(n > 50, "{name}: {n} states");
        eprintln!("{name}: {moved} of {n} rates differ in their last bits");
    }
}
