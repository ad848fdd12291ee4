//! The wheels of a combination in batches of four that share one Magic Formula tyre, up to its
//! friction scales (LMUX, LMUY: a preset scales each axle's tyre to the road): how the `f64`
//! right-hand side evaluates them together ([`MagicFormula::evaluate_x4`]), each lane mirrored
//! for its side as [`Tyre::forces_on_side`] does. Wheels on other models, and the remainder of
//! a tyre's wheels beyond whole batches of four, are left to the scalar formula (a part-filled
//! batch costs the whole four lanes).

use super::magic_formula_x4::{Forces4, Friction4};
use super::{MagicFormula, SlipState, Tyre, TyreForces};
use crate::lanes::{lanes, F4};

/// One batch: four wheels on the same tyre.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Batch {
    wheels: [usize; 4],
}

/// Which wheels go in four-lane batches, and which stay scalar.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TyreBatches {
    batches: Vec<Batch>,
    /// Wheels evaluated by the scalar formula, in wheel order.
    pub scalar: Vec<usize>,
}

/// One wheel's tyre input: its slip, its whole tyre's load (the wheel's over its share) \[N\]
/// and the road's friction scale.
#[derive(Debug, Clone, Copy)]
pub struct LaneInput {
    /// Slip state of the contact.
    pub slip: SlipState<f64>,
    /// Load of the whole tyre \[N\].
    pub fz: f64,
    /// Road friction scale \[-\].
    pub friction: f64,
}

impl TyreBatches {
    /// Groups wheels by tyre (Magic Formula tyres equal but for LMUX and LMUY, other models
    /// equal; in wheel order): whole fours of a Magic Formula tyre become batches, the rest
    /// scalar.
    pub fn new(tyres: &[Tyre]) -> Self {
        let mut seen = vec![false; tyres.len()];
        let mut out = TyreBatches::default();
        for w in 0..tyres.len() {
            if seen[w] {
                continue;
            }
            let group: Vec<usize> = (w..tyres.len())
                .filter(|&v| !seen[v] && kin(&tyres[v], &tyres[w]))
                .collect();
            group.iter().for_each(|&v| seen[v] = true);
            let whole = if matches!(tyres[w], Tyre::MagicFormula(_)) {
                group.len() / 4 * 4
            } else {
                0
            };
            for four in group[..whole].chunks(4) {
                out.batches.push(Batch {
                    wheels: [four[0], four[1], four[2], four[3]],
                });
            }
            out.scalar.extend_from_slice(&group[whole..]);
        }
        out.scalar.sort_unstable();
        out
    }

    /// The batches' wheels, four each.
    pub fn batches(&self) -> impl Iterator<Item = [usize; 4]> + '_ {
        self.batches.iter().map(|b| b.wheels)
    }

    /// Forces of one batch's four `wheels` (from [`TyreBatches::batches`]) at their inputs
    /// `q`, in the wheel frame, for the whole tyre (before the wheel's share): lane by lane
    /// what [`Tyre::forces_on_side`] gives. A lane without load gives no force.
    pub fn evaluate(
        tyres: &[Tyre],
        left: &[bool],
        wheels: [usize; 4],
        q: [LaneInput; 4],
    ) -> [TyreForces<f64>; 4] {
        let lanes = Lanes::of(tyres, left, wheels, &q);
        let f = lanes
            .head
            .evaluate_x4(lanes.kappa, lanes.alpha, lanes.fz, &lanes.friction);
        lanes.mirrored(&q, f)
    }

    /// [`TyreBatches::evaluate`] and each lane's forces' derivatives in its load, ∂/∂F_z
    /// (N/N, N·m/N; mirrored as the forces are; 0 on a lane without load): the load
    /// correction's straight line (`forces.rs`). The forces have `evaluate`'s bits.
    pub fn evaluate_with_load_slopes(
        tyres: &[Tyre],
        left: &[bool],
        wheels: [usize; 4],
        q: [LaneInput; 4],
    ) -> ([TyreForces<f64>; 4], [TyreForces<f64>; 4]) {
        let lanes = Lanes::of(tyres, left, wheels, &q);
        let (f, slope) = lanes.head.evaluate_x4_with_load_slopes(
            lanes.kappa,
            lanes.alpha,
            lanes.fz,
            &lanes.friction,
        );
        (lanes.mirrored(&q, f), lanes.mirrored(&q, slope))
    }
}

/// One batch's inputs laid out on four lanes in the Magic Formula's convention.
struct Lanes<'a> {
    head: &'a MagicFormula,
    side: [f64; 4],
    loaded: [bool; 4],
    kappa: F4,
    alpha: F4,
    fz: F4,
    friction: Friction4,
}

impl<'a> Lanes<'a> {
    #[inline(always)]
    fn of(tyres: &'a [Tyre], left: &[bool], wheels: [usize; 4], q: &[LaneInput; 4]) -> Self {
        let mf = |w: usize| -> &'a MagicFormula {
            let Tyre::MagicFormula(mf) = &tyres[w] else {
                unreachable!("batches hold Magic Formula tyres only")
            };
            mf
        };
        let (lanes_tyres, head) = (wheels.map(mf), mf(wheels[0]));
        // The MF's α* is −tan α on the left and tan α on the right (the mirror image).
        let side = wheels.map(|w| if left[w] { -1.0 } else { 1.0 });
        let loaded = q.map(|q| q.fz > 0.0);
        let lane = |f: &dyn Fn(usize) -> f64| F4::from(std::array::from_fn::<f64, 4, _>(f));
        Lanes {
            head,
            side,
            loaded,
            kappa: lane(&|j| q[j].slip.slip_ratio),
            alpha: lane(&|j| side[j] * q[j].slip.tan_slip_angle),
            // An unloaded lane is evaluated at the nominal load and its result dropped.
            fz: lane(&|j| if loaded[j] { q[j].fz } else { head.c.FNOMIN }),
            friction: Friction4::of(lanes_tyres, q.map(|q| q.friction)),
        }
    }

    /// The lanes' results `f` (or their slopes) in the wheels' frames.
    #[inline(always)]
    fn mirrored(&self, q: &[LaneInput; 4], f: Forces4) -> [TyreForces<f64>; 4] {
        let (fx, fy, mz) = (
            lanes(f.longitudinal),
            lanes(f.lateral),
            lanes(f.aligning_moment),
        );
        std::array::from_fn(|j| {
            if self.loaded[j] {
                // Rolling backwards the trail lies ahead of the contact (sgn V_x, 4.E42); the
                // right side's lateral force and moment are the mirror image's.
                let backwards = if q[j].slip.vx < 0.0 { -1.0 } else { 1.0 };
                TyreForces {
                    longitudinal: fx[j],
                    lateral: -self.side[j] * fy[j],
                    aligning_moment: -self.side[j] * backwards * mz[j],
                }
            } else {
                TyreForces::default()
            }
        })
    }
}

/// Whether two wheels' tyres evaluate in one batch or one scalar group.
fn kin(a: &Tyre, b: &Tyre) -> bool {
    match (a, b) {
        (Tyre::MagicFormula(a), Tyre::MagicFormula(b)) => a.same_but_friction(b),
        _ => a == b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tyre::{LinearFriction, LinearTyre, MagicFormula};

    fn mf() -> Tyre {
        let text = crate::vehicle::presets::TYRE_FILES[0].1;
        Tyre::MagicFormula(Box::new(MagicFormula::from_tir(text).unwrap()))
    }

    #[test]
    fn wheels_on_one_tyre_are_batched_in_fours_and_the_rest_is_scalar() {
        let mut scaled = MagicFormula::from_tir(crate::vehicle::presets::TYRE_FILES[0].1).unwrap();
        scaled.scale_friction(0.9, 0.8);
        let mut other = scaled.clone();
        other.c.PCY1 *= 1.01;
        let lin = Tyre::Linear(LinearTyre {
            cornering_stiffness: 3e5,
            longitudinal_stiffness: 5e5,
            friction_coefficient: 0.8,
            friction: LinearFriction::Circle,
        });
        let other = Tyre::MagicFormula(Box::new(other));
        // Wheels 0–5 on the file's tyre, 6–9 on a scaled copy, 10–11 linear.
        let tyres: Vec<Tyre> = (0..12)
            .map(|w| match w {
                0..=5 => mf(),
                6..=9 => other.clone(),
                _ => lin.clone(),
            })
            .collect();
        let b = TyreBatches::new(&tyres);
        assert_eq!(
            b.batches().collect::<Vec<_>>(),
            [[0, 1, 2, 3], [6, 7, 8, 9]]
        );
        assert_eq!(b.scalar, [4, 5, 10, 11]);
    }

    /// Each lane as [`Tyre::forces_on_side`] gives it, on its own tyre's friction scales, on
    /// both sides, rolling forwards and backwards, loaded and unloaded: to rounding of the load.
    #[test]
    fn a_batch_gives_each_wheel_its_side_and_direction() {
        let tyres: Vec<Tyre> = [(1.0, 1.0), (0.9, 0.8), (1.1, 1.0), (1.0, 0.7)]
            .map(|(x, y)| {
                let mut t =
                    MagicFormula::from_tir(crate::vehicle::presets::TYRE_FILES[0].1).unwrap();
                t.scale_friction(x, y);
                Tyre::MagicFormula(Box::new(t))
            })
            .into();
        let left = [true, false, true, false];
        let mut worst = 0.0_f64;
        for (vx, fz) in [
            (20.0, 40e3),
            (-3.0, 25e3),
            (0.0, 1e3),
            (15.0, -10.0),
            (15.0, 0.0),
        ] {
            let q: [LaneInput; 4] = std::array::from_fn(|j| LaneInput {
                slip: SlipState {
                    vx,
                    slip_ratio: [0.03, -0.2, 0.0, 0.5][j],
                    tan_slip_angle: [0.05, -0.02, 0.3, 0.0][j],
                },
                fz: fz * (1.0 + 0.1 * j as f64),
                friction: [1.0, 0.5, 1.2, 0.3][j],
            });
            let got = TyreBatches::evaluate(&tyres, &left, [0, 1, 2, 3], q);
            for j in 0..4 {
                let want = tyres[j].forces_on_side(left[j], &q[j].slip, q[j].fz, q[j].friction);
                if q[j].fz <= 0.0 {
                    assert_eq!(got[j], TyreForces::default());
                    assert_eq!(want, TyreForces::default());
                    continue;
                }
                for (g, w) in [
                    (got[j].longitudinal, want.longitudinal),
                    (got[j].lateral, want.lateral),
                    (got[j].aligning_moment, want.aligning_moment),
                ] {
                    assert_eq!(
                        g.signum(),
                        w.signum(),
                        "lane {j} at vx {vx}: {g} against {w}"
                    );
                    worst = worst.max((g - w).abs() / q[j].fz);
                }
            }
        }
        assert!(worst <= 4e-16, "{worst:e}");
    }
}
