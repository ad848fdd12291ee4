//! Normal loads: the static distribution through the chain, and the quasi-static transfer
//! along the axles (pitch) and across them (roll) in manoeuvres ([`LoadTransfer`]).
//!
//! Statics of the chain, solved from the last unit forward: each unit carries its own weight
//! and the vertical load of the coupling behind it (a kingpin or rigid drawbar rests on the
//! unit ahead; a hinged drawbar eye carries nothing). Its supports are its axles and, where
//! the front coupling carries load, the unit ahead. Axles that share a `group` act as one
//! support at the share-weighted centre of the group and split the group's load in proportion
//! to `load_share` (an equalising suspension). The vertical force and pitch-moment balance
//! then determine two supports; a unit with more is statically indeterminate and must group
//! its axles, and a unit with one support must have it under its load centre.
//!
//! How the loads follow the motion in a run ([`LoadSolve`]) is a run setting, or the vehicle
//! file's `loads` table.

use crate::chain::{zero, MAX_UNITS, V2};
use crate::scalar::Scalar;
use crate::vehicle::combination::{Combination, Unit};
pub use crate::vehicle::combination::{LoadCorrection, LoadSolve};
use crate::vehicle::spec::{CouplingKind, TyreLayout};

/// Standard gravity used throughout \[m/s²\] (the value of the equation-of-motion fixtures).
pub const GRAVITY: f64 = 9.81;

/// Static-load view of one unit, stations relative to its centre of gravity, forward positive.
#[derive(Debug, Clone)]
pub struct UnitStatics {
    /// Mass \[kg\].
    pub mass: f64,
    /// Station of a front coupling that rests on the unit ahead, if any \[m\].
    pub front_support: Option<f64>,
    /// Station of the rear coupling \[m\] (where the next unit's load, if any, acts).
    pub rear_coupling: Option<f64>,
    /// Axles: station \[m\], support group id (axles with equal ids share), share weight.
    pub axles: Vec<(f64, usize, f64)>,
}

/// Result of the static solution.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticLoads {
    /// Per unit, per axle: vertical load \[N\].
    pub axle_loads: Vec<Vec<f64>>,
    /// Per unit: vertical load its front coupling puts on the unit ahead \[N\] (0 for none).
    pub coupling_loads: Vec<f64>,
}

/// Why a unit's statics cannot be solved.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticsError {
    /// Unit index.
    pub unit: usize,
    /// What is wrong.
    pub message: String,
}

/// Solves the statics of the chain (see the module documentation).
pub fn static_loads(units: &[UnitStatics]) -> Result<StaticLoads, StaticsError> {
    let weights: Vec<f64> = units.iter().map(|u| u.mass * GRAVITY).collect();
    solve(units, &weights, &vec![0.0; units.len()], true)
}

/// Vertical support reactions of the chain for downward loads `weights` \[N\] at each unit's
/// centre of gravity and nose-down pitch moments `moments` \[N·m\] on each unit. With `check`,
/// a support that would pull, or a single support off the load centre, is an error; without
/// it the solution is the linear one (used for load-transfer influence coefficients), and a
/// unit on one support passes its moment on to no one.
fn solve(
    units: &[UnitStatics],
    weights: &[f64],
    moments: &[f64],
    check: bool,
) -> Result<StaticLoads, StaticsError> {
    let n = units.len();
    let mut axle_loads = vec![Vec::new(); n];
    let mut coupling_loads = vec![0.0; n];
    let mut load_from_behind = 0.0;
    for i in (0..n).rev() {
        let u = &units[i];
        let weight = weights[i];
        let rear_x = u.rear_coupling.unwrap_or(0.0);
        // Downward loads and their moment about the centre of gravity (x forward, sum F·x),
        // plus the nose-down moment: Σ R·x = Σ F·x + M.
        let total = weight + load_from_behind;
        let moment = load_from_behind * rear_x + moments[i];

        // Supports: groups of axles, then the front coupling.
        let mut groups: Vec<(usize, f64, f64)> = Vec::new(); // (id, Σ share, Σ share·x)
        for &(x, id, share) in &u.axles {
            match groups.iter_mut().find(|g| g.0 == id) {
                Some(g) => {
                    g.1 += share;
                    g.2 += share * x;
                }
                None => groups.push((id, share, share * x)),
            }
        }
        let mut support_x: Vec<f64> = groups.iter().map(|g| g.2 / g.1).collect();
        if let Some(xf) = u.front_support {
            support_x.push(xf);
        }
        let reactions = match support_x.len() {
            1 => {
                let centre = moment / total;
                if check && (support_x[0] - centre).abs() > 1e-3 {
                    return Err(StaticsError {
                        unit: i,
                        message: format!(
                            "the unit rests on one support at {:.3} m from its centre of gravity but its load centre is at {:.3} m: it cannot stand (give it a load-carrying front coupling, or put the centre of gravity over the axles)",
                            support_x[0], centre
                        ),
                    });
                }
                vec![total]
            }
            2 => {
                let (x1, x2) = (support_x[0], support_x[1]);
                if (x1 - x2).abs() < 1e-6 {
                    return Err(StaticsError {
                        unit: i,
                        message: "the unit's two supports coincide: its statics are undetermined"
                            .to_string(),
                    });
                }
                // R1 + R2 = total, R1 x1 + R2 x2 = moment.
                let r2 = (moment - total * x1) / (x2 - x1);
                vec![total - r2, r2]
            }
            k => {
                return Err(StaticsError {
                    unit: i,
                    message: format!(
                        "the unit has {k} separate supports and is statically indeterminate: give the axles of a tandem or tridem the same `group`"
                    ),
                })
            }
        };
        if let Some(bad) = reactions.iter().find(|&&r| check && r <= 0.0) {
            return Err(StaticsError {
                unit: i,
                message: format!(
                    "a support of the unit would carry {bad:.0} N (it must push up): the centre of gravity lies outside its supports"
                ),
            });
        }
        axle_loads[i] = u
            .axles
            .iter()
            .map(|&(_, id, share)| {
                let g = groups.iter().position(|g| g.0 == id).expect("group exists");
                reactions[g] * share / groups[g].1
            })
            .collect();
        coupling_loads[i] = if u.front_support.is_some() {
            reactions[reactions.len() - 1]
        } else {
            0.0
        };
        load_from_behind = coupling_loads[i];
    }
    Ok(StaticLoads {
        axle_loads,
        coupling_loads,
    })
}

/// Quasi-static load transfer (`docs/model.md`, "Normal loads").
///
/// **Along the axles.** Each unit's horizontal forces above the ground pitch it: the
/// d'Alembert force −m a_x at the CoG height h and the coupling forces F_c at their heights
/// h_c give the nose-down moment M_i = Σ_c F_c,x h_c − m_i a_x,i h_i, which the chain's
/// supports take as in the static solution. The axle loads are linear in the M_i; the
/// influence coefficients ∂N_k/∂M_i are found once from the static solver.
///
/// **Across the axles.** Units joined by a fifth wheel roll together (a roll-coupled group; a
/// drawbar does not couple roll). Each unit's sprung mass rolls about its roll axis, at the
/// static-load-weighted mean height h_ra of its axles' roll centres, d = h − h_ra below the
/// CoG. The group's roll angle φ (positive rolling to the right) balances
/// Σ_k K_k φ = Σ_i [m_i a_y,i d_i + m_i g d_i φ − Σ_c F_c,y (h_c − h_ra,i)],
/// and axle k of track t_k, roll stiffness K_k and roll centre z_k shifts
/// Δ_k = (K_k φ + F_y,k z_k)/t_k from its left to its right wheels (F_y,k: the axle's
/// lateral tyre force). Twin tyres share their side's load equally.
#[derive(Debug, Clone)]
pub struct LoadTransfer {
    axles: Vec<AxleTransfer>,
    units: Vec<UnitTransfer>,
    group_stiffness: Vec<f64>,
    group_mgd: Vec<f64>,
    /// Per wheel: global axle index, side sign (+1 left), share of the side's load.
    wheel_axle: Vec<(usize, f64, f64)>,
}

#[derive(Debug, Clone)]
struct AxleTransfer {
    unit: usize,
    static_load: f64,
    track: f64,
    roll_stiffness: f64,
    roll_centre: f64,
    influence: [f64; MAX_UNITS],
}

#[derive(Debug, Clone)]
struct UnitTransfer {
    mass: f64,
    cog_height: f64,
    front_height: f64,
    rear_height: f64,
    roll_axis: f64,
    group: usize,
}

/// Inputs of the quasi-static transfer for one unit, all in the unit's own frame.
#[derive(Debug, Clone, Copy)]
pub struct UnitForces<T = f64> {
    /// Acceleration of the centre of gravity \[m/s²\].
    pub acceleration: V2<T>,
    /// Force on the unit at its front coupling \[N\].
    pub front_coupling: V2<T>,
    /// Force on the unit at its rear coupling \[N\].
    pub rear_coupling: V2<T>,
}

impl<T: Scalar> Default for UnitForces<T> {
    fn default() -> Self {
        UnitForces {
            acceleration: zero(),
            front_coupling: zero(),
            rear_coupling: zero(),
        }
    }
}

impl LoadTransfer {
    /// Precomputes the transfer for a combination; an error if a roll-coupled group has less
    /// roll stiffness than its own overturning gravity moment (it would fall over standing).
    pub fn new(c: &Combination) -> Result<Self, StaticsError> {
        let statics: Vec<UnitStatics> = c.units.iter().map(UnitStatics::of).collect();
        let n = c.n_units();
        let mut influence = vec![vec![Vec::new(); n]; n];
        for i in 0..n {
            let mut m = vec![0.0; n];
            m[i] = 1.0;
            influence[i] = solve(&statics, &vec![0.0; n], &m, false)?.axle_loads;
        }
        let mut group = 0;
        let mut units = Vec::with_capacity(n);
        let mut axles = Vec::new();
        for (i, u) in c.units.iter().enumerate() {
            if i > 0
                && !u
                    .front_coupling
                    .is_some_and(|f| f.kind == CouplingKind::Kingpin)
            {
                group += 1;
            }
            let load: f64 = u.axles.iter().map(|a| a.static_load).sum();
            let roll_axis = u
                .axles
                .iter()
                .map(|a| a.static_load * a.roll_centre_height)
                .sum::<f64>()
                / load;
            units.push(UnitTransfer {
                mass: u.mass,
                cog_height: u.cog_height,
                front_height: u.front_coupling.map_or(0.0, |f| f.height),
                rear_height: u.rear_coupling.map_or(0.0, |f| f.height),
                roll_axis,
                group,
            });
            for (k, a) in u.axles.iter().enumerate() {
                let mut inf = [0.0; MAX_UNITS];
                for (j, row) in influence.iter().enumerate() {
                    inf[j] = row[i][k];
                }
                axles.push(AxleTransfer {
                    unit: i,
                    static_load: a.static_load,
                    track: c.track(i, k),
                    roll_stiffness: a.roll_stiffness,
                    roll_centre: a.roll_centre_height,
                    influence: inf,
                });
            }
        }
        let n_groups = group + 1;
        let mut group_stiffness = vec![0.0; n_groups];
        let mut group_mgd = vec![0.0; n_groups];
        for a in &axles {
            group_stiffness[units[a.unit].group] += a.roll_stiffness;
        }
        for u in &units {
            group_mgd[u.group] += u.mass * GRAVITY * (u.cog_height - u.roll_axis);
        }
        if let Some(g) = (0..n_groups).find(|&g| group_stiffness[g] <= group_mgd[g]) {
            let unit = units.iter().position(|u| u.group == g).unwrap_or(0);
            return Err(StaticsError {
                unit,
                message: format!(
                    "the roll stiffness of the roll-coupled units from this one on ({:.0} N·m/rad) does not exceed their gravity roll moment m·g·(h − h_roll axis) = {:.0} N·m/rad: they would roll over standing still",
                    group_stiffness[g], group_mgd[g]
                ),
            });
        }
        let mut base = vec![0; n];
        for i in 1..n {
            base[i] = base[i - 1] + c.units[i - 1].axles.len();
        }
        let wheel_axle = c
            .wheels
            .iter()
            .map(|w| {
                let per_side = match c.axle_of(w).layout {
                    TyreLayout::Single | TyreLayout::Lumped => 1.0,
                    TyreLayout::Dual => 0.5,
                };
                (base[w.unit] + w.axle, w.side.sign(), per_side)
            })
            .collect();
        Ok(LoadTransfer {
            axles,
            units,
            group_stiffness,
            group_mgd,
            wheel_axle,
        })
    }

    /// Number of axles.
    pub fn n_axles(&self) -> usize {
        self.axles.len()
    }

    /// Number of roll-coupled groups.
    pub fn n_groups(&self) -> usize {
        self.group_stiffness.len()
    }

    /// Roll-coupled group of each axle.
    pub fn axle_group(&self, k: usize) -> usize {
        self.units[self.axles[k].unit].group
    }

    /// Static load of axle k \[N\].
    pub fn static_load(&self, k: usize) -> f64 {
        self.axles[k].static_load
    }

    /// Quasi-static axle loads `load` \[N\] and side transfers `transfer` \[N\] (to the right
    /// wheels, from the left) for the unit forces `units`, the share `normal` of each unit's
    /// weight that is normal to the road (1 on a level road; each axle's static load scales
    /// with its unit's) and the lateral tyre force of each axle `axle_fy` \[N\] (unit frame);
    /// the groups' roll angles into `roll` \[rad\]. On a slope, `units` carry the
    /// acceleration less the in-plane gravity, which loads the axles as inertia does.
    pub fn quasi_static<T: Scalar>(
        &self,
        units: &[UnitForces<T>],
        normal: &[f64],
        axle_fy: &[T],
        load: &mut [T],
        transfer: &mut [T],
        roll: &mut [T; MAX_UNITS],
    ) {
        let mut pitch = [T::of(0.0); MAX_UNITS];
        let mut roll_moment = [T::of(0.0); MAX_UNITS];
        for (i, (u, f)) in self.units.iter().zip(units).enumerate() {
            pitch[i] = f.front_coupling[0] * u.front_height + f.rear_coupling[0] * u.rear_height
                - f.acceleration[0] * u.mass * u.cog_height;
            roll_moment[u.group] += f.acceleration[1] * u.mass * (u.cog_height - u.roll_axis)
                - f.front_coupling[1] * (u.front_height - u.roll_axis)
                - f.rear_coupling[1] * (u.rear_height - u.roll_axis);
        }
        for g in 0..self.n_groups() {
            roll[g] = roll_moment[g] / (self.group_stiffness[g] - self.group_mgd[g]);
        }
        for (k, a) in self.axles.iter().enumerate() {
            let mut n = T::of(a.static_load * normal[a.unit]);
            for (i, &p) in pitch.iter().enumerate().take(self.units.len()) {
                n += p * a.influence[i];
            }
            load[k] = n;
            transfer[k] = (roll[self.units[a.unit].group] * a.roll_stiffness
                + axle_fy[k] * a.roll_centre)
                / a.track;
        }
    }

    /// Axle loads a tyre can carry: an axle whose quasi-static load would pull (N < 0: it
    /// lifts, pitching its unit) carries 0, and the unit's other axles share the difference in
    /// proportion to their loads, so each unit keeps its vertical balance (and ΣF_z = weight).
    /// The lift itself is an event (`sim/events.rs`).
    pub fn effective_loads<T: Scalar>(&self, load: &[T], out: &mut [T]) {
        let scale = self.lift_scales(load);
        for ((a, &n), o) in self.axles.iter().zip(load).zip(out.iter_mut()) {
            *o = n.max(T::of(0.0)) * scale[a.unit];
        }
    }

    /// Per unit, the factor on its non-negative axle loads that restores its total.
    fn lift_scales<T: Scalar>(&self, load: &[T]) -> [T; MAX_UNITS] {
        let zero = T::of(0.0);
        let mut total = [zero; MAX_UNITS];
        let mut positive = [zero; MAX_UNITS];
        for (a, &n) in self.axles.iter().zip(load) {
            total[a.unit] += n;
            positive[a.unit] += n.max(zero);
        }
        std::array::from_fn(|u| {
            if positive[u] > 0.0 {
                total[u].max(zero) / positive[u]
            } else {
                zero
            }
        })
    }

    /// Tyre loads from axle loads and side transfers: each side carries N/2 ∓ Δ, bounded so
    /// that no tyre pulls (a lifted side carries 0 and the other the whole axle load), with N
    /// from [`LoadTransfer::effective_loads`].
    pub fn wheel_loads<T: Scalar>(&self, load: &[T], transfer: &[T], fz: &mut [T]) {
        let scale = self.lift_scales(load);
        for (f, &(k, sign, share)) in fz.iter_mut().zip(&self.wheel_axle) {
            let n = load[k].max(T::of(0.0)) * scale[self.axles[k].unit];
            let d = transfer[k].max(n * -0.5).min(n * 0.5);
            *f = (n * 0.5 - d * sign) * share;
        }
    }

    /// Global axle index of each wheel.
    pub fn wheel_axle(&self, w: usize) -> usize {
        self.wheel_axle[w].0
    }
}

impl UnitStatics {
    /// The static-load view of a built unit.
    pub fn of(u: &Unit) -> Self {
        UnitStatics {
            mass: u.mass,
            front_support: u
                .front_coupling
                .filter(|c| c.kind.carries_vertical_load())
                .map(|c| c.x),
            rear_coupling: u.rear_coupling.map(|c| c.x),
            axles: u
                .axles
                .iter()
                .map(|a| (a.x, a.support_group, a.load_share))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tractor–semitrailer: kingpin load carried by the tractor; totals and moments balance.
    #[test]
    fn tractor_semitrailer_balances() {
        let units = vec![
            UnitStatics {
                mass: 8000.0,
                front_support: None,
                rear_coupling: Some(-2.0),
                axles: vec![(1.5, 0, 1.0), (-2.3, 1, 1.0)],
            },
            UnitStatics {
                mass: 30000.0,
                front_support: Some(6.0),
                rear_coupling: None,
                axles: vec![(-1.31, 0, 1.0), (-2.62, 0, 1.0), (-3.93, 0, 1.0)],
            },
        ];
        let s = static_loads(&units).unwrap();
        let kingpin = s.coupling_loads[1];
        let trailer: f64 = s.axle_loads[1].iter().sum();
        assert!((trailer + kingpin - 30000.0 * GRAVITY).abs() < 1e-6);
        // Trailer moment about its CoG vanishes.
        let m: f64 = s.axle_loads[1]
            .iter()
            .zip([-1.31, -2.62, -3.93])
            .map(|(f, x)| f * x)
            .sum::<f64>()
            + kingpin * 6.0;
        assert!(m.abs() < 1e-6);
        let tractor: f64 = s.axle_loads[0].iter().sum();
        assert!((tractor - 8000.0 * GRAVITY - kingpin).abs() < 1e-6);
        let mt = s.axle_loads[0][0] * 1.5 - s.axle_loads[0][1] * 2.3 + kingpin * 2.0;
        assert!(mt.abs() < 1e-6);
        // Equal shares in the tridem.
        assert_eq!(s.axle_loads[1][0], s.axle_loads[1][2]);
    }

    #[test]
    fn three_supports_are_indeterminate() {
        let units = vec![UnitStatics {
            mass: 1.0,
            front_support: None,
            rear_coupling: None,
            axles: vec![(1.0, 0, 1.0), (0.0, 1, 1.0), (-1.0, 2, 1.0)],
        }];
        let e = static_loads(&units).unwrap_err();
        assert!(
            e.message.contains("statically indeterminate"),
            "{}",
            e.message
        );
    }
}
