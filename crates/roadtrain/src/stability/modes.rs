//! The eigen-analysis of a linearisation: eigenvalues, right and left eigenvectors by inverse
//! iteration in one Hessenberg basis, participation factors per group of states.

use nalgebra::{DMatrix, DVector};

use super::*;
use crate::linear::{self, LinearError, Mode};

type ComplexVector = DVector<Complex<f64>>;

/// A matrix in Hessenberg form, A = Q H Qᵀ, for the inverse iterations of all its
/// eigenvectors: each shifted solve is then O(n²) instead of an O(n³) factorisation.
pub(super) struct Hessenberg {
    q: DMatrix<f64>,
    h: DMatrix<f64>,
}

impl Hessenberg {
    pub(super) fn of(m: &DMatrix<f64>) -> Hessenberg {
        let (q, h) = m.clone().hessenberg().unpack();
        Hessenberg { q, h }
    }

    /// Right and left eigenvectors for eigenvalue `l` by three steps of inverse iteration
    /// each, shifted a hair off `l` (real shift for a real eigenvalue), in the Hessenberg
    /// basis: v = Q ṽ with (H − σI) ṽ_{k+1} ∝ ṽ_k, w = Q w̃ with (H − σI)ᵀ w̃_{k+1} ∝ w̃_k.
    pub(super) fn eigenvectors(&self, l: Complex<f64>) -> Option<(ComplexVector, ComplexVector)> {
        let n = self.h.nrows();
        let shift = if l.im == 0.0 {
            Complex::new(l.re + 1e-10 * l.re.abs().max(1.0), 0.0)
        } else {
            l + Complex::new(1.0, 1.0) * (1e-10 * l.norm().max(1.0))
        };
        let lu = linear::HessenbergLu::new(&self.h, shift)?;
        let q = self.q.map(|v| Complex::new(v, 0.0));
        let start = if l.im == 0.0 {
            DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.0))
        } else {
            DVector::from_fn(n, |i, _| Complex::new(1.0, 0.1 * i as f64))
        };
        let iterate = |transposed: bool| -> Option<ComplexVector> {
            let mut x = q.tr_mul(&start);
            for _ in 0..3 {
                if transposed {
                    lu.solve_transposed(&mut x);
                } else {
                    lu.solve(&mut x);
                }
                let norm = x.norm();
                if !(norm.is_finite() && norm > 0.0) {
                    return None;
                }
                x /= Complex::new(norm, 0.0);
            }
            Some(&q * x)
        };
        Some((iterate(false)?, iterate(true)?))
    }
}

impl Linearisation {
    /// Every mode (one of each conjugate pair), sorted as [`linear::eigenvalues`] sorts, with
    /// participation factors.
    pub fn modes(&self) -> Result<Vec<ModeShape>, StabilityError> {
        let (balanced, _) = linear::balance(&self.a);
        let hessenberg = Hessenberg::of(&balanced);
        let groups: Vec<Group> = self.kinds.iter().map(|&k| Group::of(k)).collect();
        let mut out = Vec::new();
        for l in linear::eigenvalues(&self.a)? {
            if l.im < 0.0 {
                continue;
            }
            let (v, w) = hessenberg
                .eigenvectors(l)
                .ok_or_else(|| LinearError(format!("no eigenvector for λ = {l}")))?;
            let p: Vec<f64> = (0..v.len()).map(|i| (v[i] * w[i]).norm()).collect();
            let total: f64 = p.iter().sum();
            let mut participation: Vec<(Group, f64)> = Vec::new();
            for (g, pi) in groups.iter().zip(&p) {
                let share = pi / total;
                match participation.iter_mut().find(|(h, _)| h == g) {
                    Some(e) => e.1 += share,
                    None => participation.push((*g, share)),
                }
            }
            participation.sort_by_key(|e| e.0);
            let dominant = participation
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|e| e.0)
                .unwrap_or(Group::TowingUnit);
            let dominant_joint = participation
                .iter()
                .filter(|e| e.0.is_chain())
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|e| e.0)
                .unwrap_or(Group::TowingUnit);
            let chain_share = participation
                .iter()
                .filter(|e| e.0.is_chain())
                .map(|e| e.1)
                .sum();
            out.push(ModeShape {
                mode: Mode::of(l),
                participation,
                dominant,
                dominant_joint,
                chain_share,
            });
        }
        Ok(out)
    }

    /// The chain's modes (see [`ModeShape::is_chain`]).
    pub fn chain_modes(&self) -> Result<Vec<ModeShape>, StabilityError> {
        Ok(self.modes()?.into_iter().filter(|m| m.is_chain()).collect())
    }
}

/// The least-damped oscillatory chain mode, if any.
pub fn least_damped(modes: &[ModeShape]) -> Option<&ModeShape> {
    modes
        .iter()
        .filter(|m| m.is_chain() && m.mode.eigenvalue.im > 0.0)
        .min_by(|a, b| a.mode.damping.total_cmp(&b.mode.damping))
}

/// The least-damped oscillatory mode that the roll states dominate (dynamic roll), if any.
pub fn least_damped_roll(modes: &[ModeShape]) -> Option<&ModeShape> {
    modes
        .iter()
        .filter(|m| m.dominant == super::Group::Roll && m.mode.eigenvalue.im > 0.0)
        .min_by(|a, b| a.mode.damping.total_cmp(&b.mode.damping))
}

/// The largest real part of the chain's eigenvalues \[1/s\]: negative while straight running
/// is stable, zero at the critical speed (flutter or divergence alike).
pub fn largest_growth_rate(modes: &[ModeShape]) -> f64 {
    modes
        .iter()
        .filter(|m| m.is_chain())
        .map(|m| m.mode.eigenvalue.re)
        .fold(f64::NEG_INFINITY, f64::max)
}
