//! The no-slip kinematic chain (docs/driver.md, Reversing): every unit rolls about one
//! effective axle without side slip, hinges join the units. It is what a walking-speed
//! manoeuvre reduces to, forwards and backwards, and what the reversing driver is designed on.
//!
//! Unit i has its effective axle A_i at station a_i, the point of its axle group that rolls
//! without side slip in a low-speed turn: for the towing unit the equivalent wheelbase L of
//! its fixed axles behind the driver-steered axle, for a towed unit that of its fixed and
//! self-steering axles (these are locked while reversing; all axles when there are none)
//! behind its hinge, solved along the chain from the last unit forwards ([`no_slip_point`]:
//! the tyres' side forces, with cornering stiffnesses from the tyre model at the static
//! loads, leave no moment about the hinge; a group's lies behind its centre, and the side
//! force it leaves on its hinge moves the effective axle of the unit ahead; single axles
//! are their own effective axles).
//! Hinge j joins unit j−1 and unit j; it lies L_j ahead of A_j on unit j and M_{j−1} behind
//! A_{j−1} on unit j−1 (M < 0: ahead of it). With v_i the forward speed of A_i, ψ̇_i the yaw
//! rate and φ_j = ψ_{j−1} − ψ_j (the articulation angle of the dynamic model), no side slip at
//! A_j gives (Altafini's general N-trailer, off-axle hitches):
//!
//! ψ̇_j = (v_{j−1} sin φ_j − M_{j−1} ψ̇_{j−1} cos φ_j) / L_j,
//! v_j = v_{j−1} cos φ_j + M_{j−1} ψ̇_{j−1} sin φ_j,
//!
//! with ψ̇_0 = v_0 κ_0 for the towing unit on curvature κ_0 = tan δ / L. Steady turning (every
//! ψ̇ equal) needs the hinge's radius from both sides: R_j² + L_j² = R_{j−1}² + M_{j−1}², and
//! then φ_j = atan(L_j κ_j) + atan(M_{j−1} κ_{j−1}) — the same forwards and backwards, since
//! it depends on the geometry alone.

use crate::chain::MAX_UNITS;
use crate::tyre::TyreModel;
use crate::vehicle::{Axle, Combination, Steering, TyreLayout};

/// Cornering stiffness of a whole axle at its static load \[N/rad\]: its tyres' ∂F_y/∂α
/// from the tyre model, each at its share of the load.
pub fn axle_cornering_stiffness(a: &Axle) -> f64 {
    let tyres = match a.layout {
        TyreLayout::Single => 2.0,
        TyreLayout::Dual => 4.0,
        TyreLayout::Lumped => 1.0,
    };
    tyres * a.tyre.cornering_stiffness(a.static_load / tyres)
}

/// The point of no side slip of a unit's axle group in a slow steady turn, and the side
/// force it passes on ahead (docs/driver.md, effective axles). The unit is held by a point
/// that takes any side force — its front hinge, or the towing unit's steered axle — at
/// station `point`; the unit behind pushes on its rear hinge at station `rear_hinge` with
/// r κ (κ the path curvature, r \[N·m\] from that unit's solution; 0 for the last unit). At
/// walking speed, to first order in κ, axle k at station x_k slips by α_k = κ (x_k − p) and
/// carries −C_k α_k; no moment about the holding point gives
///
/// p = (Σ C_k x_k (x_k − h) − r (h_r − h)) / Σ C_k (x_k − h),
///
/// and the side force on the holding point, passed on as the next unit's r, is
/// r′ = r − Σ C_k (x_k − p). One axle and no force from behind: the axle itself; a group
/// alone: Winkler's equivalent wheelbase h − Σ C ℓ² / Σ C ℓ (ℓ = h − x), behind its centre.
/// The same forwards and backwards: the forces turn round with the speed. `None` for an
/// empty group or one without stiffness behind the point.
pub fn no_slip_point(point: f64, rear_hinge: f64, r: f64, group: &[&Axle]) -> Option<(f64, f64)> {
    let (mut s, mut sx, mut sl, mut sxl) = (0.0, 0.0, 0.0, 0.0);
    for a in group {
        let (c, x) = (axle_cornering_stiffness(a), a.x);
        s += c;
        sx += c * x;
        sl += c * (x - point);
        sxl += c * x * (x - point);
    }
    if !(sl < 0.0 && sxl.is_finite()) {
        return None;
    }
    let p = (sxl - r * (rear_hinge - point)) / sl;
    Some((p, r - (sx - p * s)))
}

/// The chain's effective geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicChain {
    n: usize,
    /// Kinematic wheelbase of the towing unit \[m\]: its steered axle to its effective
    /// axle, so that κ_0 = tan δ / L (the Ackermann geometry of the steering keeps the
    /// vehicle file's `steer_wheelbase_m`).
    pub wheelbase: f64,
    /// a_i: station of each unit's effective axle, relative to its centre of gravity \[m\].
    pub axle: [f64; MAX_UNITS],
    /// L_j: hinge j ahead of the effective axle of unit j (j ≥ 1) \[m\].
    pub front: [f64; MAX_UNITS],
    /// M_j: hinge j+1 behind the effective axle of unit j (j ≤ N−2) \[m\].
    pub rear: [f64; MAX_UNITS],
}

impl KinematicChain {
    /// The chain of a combination.
    ///
    /// # Errors
    /// If the towing unit has no driver-steered axle, or a towed unit's hinge does not lie
    /// ahead of its effective axle.
    pub fn new(c: &Combination) -> Result<Self, String> {
        let n = c.n_units();
        let (k, wheelbase) = c.driver_axle().ok_or_else(|| {
            format!(
                "`{}`: the towing unit has no driver-steered axle with a fixed axle behind it",
                c.name
            )
        })?;
        let mut axle = [0.0; MAX_UNITS];
        let mut front = [0.0; MAX_UNITS];
        let mut rear = [0.0; MAX_UNITS];
        // Self-steering axles are locked while reversing: they count as fixed.
        let rolls_straight =
            |a: &Axle| matches!(a.steering, Steering::Fixed | Steering::SelfSteering(_));
        // From the last unit forwards (docs/driver.md, effective axles): r is the side force
        // per unit curvature that the unit behind puts on this unit's rear hinge [N·m].
        let mut r = 0.0;
        for i in (0..n).rev() {
            let u = &c.units[i];
            let (point, group): (f64, Vec<&Axle>) = if i == 0 {
                let group = u.axles.iter().filter(|a| a.steering == Steering::Fixed);
                (u.axles[k].x, group.collect())
            } else {
                let hinge = u.front_coupling.as_ref().ok_or_else(|| {
                    format!("unit `{}`: a towed unit without a front coupling", u.name)
                })?;
                let fixed = u.axles.iter().any(rolls_straight);
                let group = u.axles.iter().filter(|a| !fixed || rolls_straight(a));
                (hinge.x, group.collect())
            };
            let rear_hinge = u.rear_coupling.as_ref().map_or(point, |h| h.x);
            match no_slip_point(point, rear_hinge, r, &group) {
                Some((p, ahead)) => {
                    axle[i] = p;
                    r = ahead;
                }
                None if i == 0 => axle[0] = u.axles[k].x - wheelbase,
                None => axle[i] = u.axles.iter().map(|a| a.x).sum::<f64>() / u.axles.len() as f64,
            }
            if i > 0 {
                front[i] = point - axle[i];
                if front[i] <= 0.0 {
                    return Err(format!(
                        "unit `{}`: its hinge lies {:.3} m behind its effective axle; the kinematic chain needs it ahead",
                        u.name, -front[i]
                    ));
                }
            }
        }
        let wheelbase = c.units[0].axles[k].x - axle[0];
        for i in 0..n.saturating_sub(1) {
            let hinge = c.units[i]
                .rear_coupling
                .as_ref()
                .ok_or_else(|| format!("unit `{}`: no rear coupling", c.units[i].name))?;
            rear[i] = axle[i] - hinge.x;
        }
        Ok(KinematicChain {
            n,
            wheelbase,
            axle,
            front,
            rear,
        })
    }

    /// Number of units.
    pub fn n_units(&self) -> usize {
        self.n
    }

    /// Yaw rates ψ̇_i \[rad/s\] and effective-axle speeds v_i \[m/s\] of every unit, for the
    /// towing unit's effective-axle speed `v0` \[m/s\] (negative: reversing), its path
    /// curvature `kappa0` \[1/m\] and the articulation angles `phi` (φ_1 … φ_{N−1}) \[rad\].
    pub fn rates(
        &self,
        v0: f64,
        kappa0: f64,
        phi: &[f64],
        yaw: &mut [f64; MAX_UNITS],
        speed: &mut [f64; MAX_UNITS],
    ) {
        speed[0] = v0;
        yaw[0] = v0 * kappa0;
        for j in 1..self.n {
            let (s, c) = libm::sincos(phi[j - 1]);
            let (m, l) = (self.rear[j - 1], self.front[j]);
            yaw[j] = (speed[j - 1] * s - m * yaw[j - 1] * c) / l;
            speed[j] = speed[j - 1] * c + m * yaw[j - 1] * s;
        }
    }

    /// Steady turning with the last unit's effective axle on curvature `kappa_last` (left
    /// positive in that unit's forward sense) \[1/m\]: the articulation angles (φ_1 … φ_{N−1},
    /// into `phi`) and the towing unit's curvature \[1/m\]. `None` where no steady state
    /// exists (a unit ahead would need a negative radius squared).
    pub fn steady_for_last(&self, kappa_last: f64, phi: &mut [f64]) -> Option<f64> {
        let mut kappa = kappa_last;
        for j in (1..self.n).rev() {
            let (m, l) = (self.rear[j - 1], self.front[j]);
            let rho = 1.0 + (l * l - m * m) * kappa * kappa;
            if rho <= 0.0 {
                return None;
            }
            let ahead = kappa / rho.sqrt();
            phi[j - 1] = libm::atan(l * kappa) + libm::atan(m * ahead);
            kappa = ahead;
        }
        Some(kappa)
    }

    /// The last unit's curvature (in its forward sense) \[1/m\] whose steady turn holds the
    /// last hinge at `phi_last` \[rad\]: bisection within ±`bound` 1/m, since the last
    /// hinge's steady articulation rises with the curvature; the bound where `phi_last` is
    /// beyond it. 0 for a single unit.
    pub fn last_curvature_for(&self, phi_last: f64, bound: f64) -> f64 {
        if self.n < 2 {
            return 0.0;
        }
        let mut phi = [0.0; MAX_UNITS];
        let (mut lo, mut hi) = (-bound, bound);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            match self.steady_for_last(mid, &mut phi[..self.n - 1]) {
                Some(_) if phi[self.n - 2] < phi_last => lo = mid,
                _ => hi = mid,
            }
        }
        0.5 * (lo + hi)
    }

    /// Steady turning with the towing unit on curvature `kappa0` \[1/m\]: the articulation
    /// angles into `phi`, and the last unit's curvature; `None` where a towed unit cannot
    /// follow (it would turn about a point ahead of its axle's circle).
    pub fn steady_for_towing(&self, kappa0: f64, phi: &mut [f64]) -> Option<f64> {
        let mut kappa = kappa0;
        for j in 1..self.n {
            let (m, l) = (self.rear[j - 1], self.front[j]);
            let rho = 1.0 + (m * m - l * l) * kappa * kappa;
            if rho <= 0.0 {
                return None;
            }
            let behind = kappa / rho.sqrt();
            phi[j - 1] = libm::atan(l * behind) + libm::atan(m * kappa);
            kappa = behind;
        }
        Some(kappa)
    }

    /// Jackknife limits \[rad\] for a steering lock `lock` (road-wheel angle of the
    /// kinematic bicycle) \[rad\], one per hinge: the critical angle beyond which the unit
    /// ahead, turning as tightly as it can, no longer reduces the hinge while reversing.
    /// Reversing at v < 0 with unit j−1 on curvature κ, φ̇_j = |v| (sin φ_j − κ M_{j−1} cos φ_j
    /// − κ L_j)/L_j, so the hinge recovers while φ_j < atan(κ M) + asin(κ L/√(1 + κ² M²));
    /// with the towing unit at full lock and each towed unit on the tightest curvature it
    /// can hold steadily behind the one ahead, that is the limit. Where the asin has no
    /// solution (κ L > √(1 + κ² M²)) every angle up to the fold is recoverable and the limit
    /// is 90°. The limit of hinge 1 equals its steady articulation at full lock, where that
    /// steady state exists; a towed unit that could only pivot behind the unit ahead at that
    /// curvature leaves the next hinge with no kinematic limit (90°). Axle groups enter as
    /// their effective axle ([`no_slip_point`], solved along the chain).
    pub fn jackknife_limits(&self, lock: f64) -> [f64; MAX_UNITS] {
        let right = std::f64::consts::FRAC_PI_2;
        let mut out = [0.0; MAX_UNITS];
        let mut kappa = libm::tan(lock).abs() / self.wheelbase;
        for j in 1..self.n {
            let (m, l) = (self.rear[j - 1], self.front[j]);
            let critical = if kappa.is_finite() {
                let s = kappa * l / (1.0 + kappa * kappa * m * m).sqrt();
                if s < 1.0 {
                    (libm::atan(kappa * m) + libm::asin(s)).min(right)
                } else {
                    right
                }
            } else {
                right
            };
            out[j - 1] = critical;
            let rho = 1.0 + (m * m - l * l) * kappa * kappa;
            kappa = if rho > 0.0 {
                kappa / rho.sqrt()
            } else {
                f64::INFINITY
            };
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A truck with an off-axle hitch and a trailer, by hand.
    fn chain() -> KinematicChain {
        let mut front = [0.0; MAX_UNITS];
        let mut rear = [0.0; MAX_UNITS];
        front[1] = 7.0;
        rear[0] = 1.5;
        KinematicChain {
            n: 2,
            wheelbase: 4.0,
            axle: [0.0; MAX_UNITS],
            front,
            rear,
        }
    }

    /// The steady state has equal yaw rates, forwards and backwards, and both directions of
    /// the search agree.
    #[test]
    fn a_steady_turn_holds_its_articulation_in_both_directions() {
        let c = chain();
        let mut phi = [0.0; 1];
        let k0 = c.steady_for_last(1.0 / 20.0, &mut phi).unwrap();
        let mut back = [0.0; 1];
        let k_last = c.steady_for_towing(k0, &mut back).unwrap();
        assert!((k_last - 0.05).abs() < 1e-14 && (back[0] - phi[0]).abs() < 1e-14);
        for v in [1.4, -1.4] {
            let (mut yaw, mut speed) = ([0.0; MAX_UNITS], [0.0; MAX_UNITS]);
            c.rates(v, k0, &phi, &mut yaw, &mut speed);
            assert!((yaw[0] - yaw[1]).abs() < 1e-14, "{v}: {yaw:?}");
        }
        // On-axle closed form: sin φ = L κ_0 with M = 0.
        let mut on = chain();
        on.rear[0] = 0.0;
        on.steady_for_towing(0.1, &mut phi).unwrap();
        assert!((libm::sin(phi[0]) - 0.7).abs() < 1e-14);
    }

    /// Reversing, an articulation just beyond the jackknife limit grows even at full lock,
    /// and one just inside it can be reduced.
    #[test]
    fn beyond_the_jackknife_limit_full_lock_cannot_recover() {
        let c = chain();
        let lock = 0.35;
        let limit = c.jackknife_limits(lock)[0];
        // With a steady state at full lock, the limit is its articulation.
        let mut phi = [0.0; 1];
        c.steady_for_towing(libm::tan(lock) / c.wheelbase, &mut phi)
            .unwrap();
        assert!((phi[0] - limit).abs() < 1e-12, "{} vs {limit}", phi[0]);
        let k = libm::tan(lock) / c.wheelbase;
        let rate = |phi: f64| {
            let (mut yaw, mut speed) = ([0.0; MAX_UNITS], [0.0; MAX_UNITS]);
            // φ > 0 (folded to the left) is undone by reversing at full left lock, κ > 0.
            c.rates(-1.0, k, &[phi], &mut yaw, &mut speed);
            yaw[0] - yaw[1]
        };
        assert!(rate(limit * 1.01) > 0.0, "beyond: φ̇ {}", rate(limit * 1.01));
        assert!(rate(limit * 0.99) < 0.0, "inside: φ̇ {}", rate(limit * 0.99));
    }

    fn axle_at(c: &Combination, x: f64) -> Axle {
        Axle {
            x,
            ..c.units[1].axles[0].clone()
        }
    }

    /// A lone axle is its own no-slip point; a lone group's is Winkler's equivalent
    /// wheelbase, behind its centre; and the side force a group leaves on the hinge ahead
    /// balances its axles' forces.
    #[test]
    fn the_no_slip_point_of_an_axle_group() {
        let c = crate::vehicle::presets::load("ems-truck-dolly-semitrailer")
            .unwrap()
            .unwrap();
        let one = axle_at(&c, -6.0);
        let (p, r) = no_slip_point(0.0, 0.0, 0.0, &[&one]).unwrap();
        assert!((p + 6.0).abs() < 1e-12 && r.abs() < 1e-9 * axle_cornering_stiffness(&one));
        let tridem = [axle_at(&c, -6.39), axle_at(&c, -7.70), axle_at(&c, -9.01)];
        let group: Vec<&Axle> = tridem.iter().collect();
        let (p, r) = no_slip_point(0.0, 0.0, 0.0, &group).unwrap();
        let l: [f64; 3] = [6.39, 7.70, 9.01];
        let winkler = l.iter().map(|l| l * l).sum::<f64>() / l.iter().sum::<f64>();
        assert!((p + winkler).abs() < 1e-12, "{p} vs −{winkler}");
        assert!(-p > 7.70);
        // Σ C (x − p) + r = 0: the hinge takes what the tyres leave.
        let side: f64 = tridem
            .iter()
            .map(|a| axle_cornering_stiffness(a) * (a.x - p))
            .sum();
        assert!((side + r).abs() < 1e-9 * side.abs(), "{side} vs {r}");
        // Pushed from behind at a rear hinge behind the axle, the no-slip point moves so
        // that the tyres' moment about the front hinge balances the push.
        let (p, _) = no_slip_point(0.0, -8.0, 1e5, &[&one]).unwrap();
        let moment = -axle_cornering_stiffness(&one) * (one.x - p) * one.x + 1e5 * -8.0;
        assert!(moment.abs() < 1e-6, "{moment}");
    }

    /// A combination of single-axle units is its own kinematic chain: every effective axle
    /// is the axle.
    #[test]
    fn single_axle_units_roll_about_their_axles() {
        let mut c = crate::vehicle::presets::load("ems-truck-dolly-semitrailer")
            .unwrap()
            .unwrap();
        for u in c.units.iter_mut() {
            let keep = if u.axles.len() == 3 && u.front_coupling.is_none() {
                2
            } else {
                1
            };
            u.axles.truncate(keep);
        }
        let chain = KinematicChain::new(&c).unwrap();
        assert!((chain.axle[0] - c.units[0].axles[1].x).abs() < 1e-12);
        for i in 1..3 {
            assert!(
                (chain.axle[i] - c.units[i].axles[0].x).abs() < 1e-12,
                "unit {i}"
            );
        }
    }
}
