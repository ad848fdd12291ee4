//! Dynamic roll (`roll = "dynamic"`, `docs/model.md`, "Roll"): the sprung mass of every roll
//! body and the unsprung mass of every axle roll as degrees of freedom, so the lateral load
//! transfer of each axle follows from the state instead of the steady balance of `loads.rs`.
//!
//! **Bodies.** Units joined by a fifth wheel rigid in roll form one roll body; a fifth wheel
//! with a roll stiffness joins two bodies through that spring (with its free play), and
//! drawbars and dolly turntables do not couple roll. Body b's sprung roll angle φ_b (positive
//! rolling to the right, as `loads.rs`) obeys, about its units' roll axes,
//!
//! J_b φ̈_b = Σ_i [m_s,i a_y,i d_i + m_s,i g_n,i d_i φ_b − Σ_c F_c,y (h_c − h_ra,i)]
//!           − Σ_k [M_k + F_k (z_k − h_ra,i)] ± M_joint,
//!
//! with, per unit i, the sprung mass m_s,i (the unit's mass less its axles' unsprung masses),
//! its centre's height above the roll axis d_i, the lateral acceleration a_y,i of the unit's
//! centre of gravity less the in-plane gravity (the planar model's), the normal share of
//! gravity g_n,i and the coupling forces F_c,y at their heights h_c; J_b = Σ_i (I_x,i +
//! m_s,i d_i²). Per axle k: the suspension's moment M_k = K_k (φ_b − φ_k) + C_k (φ̇_b −
//! φ̇_k), and the lateral force F_k = F_y,k − m_u,k a_y,i the sprung mass takes through the
//! roll centre at height z_k.
//!
//! **Axles.** Axle k rolls by φ_k about its centre on the ground on its tyres, of roll
//! stiffness K_t,k = Σ k_z y² over its tyres:
//!
//! I_u,k φ̈_k = M_k + F_k z_k + m_u,k a_y,i h_u,k + [(N_k − m_u,k g_n) z_k + m_u,k g_n h_u,k] φ_k
//!             − t_k Δ̄_k,
//!
//! where the side transfer Δ_k = K_t,k φ_k / t_k (to the right wheels, from the left: the
//! state the run carries in its load-transfer block, so the wheel loads, the lift events and
//! the outputs read it as they read the lagged transfer) is bounded by the axle load,
//! Δ̄_k = clamp(Δ_k, ±N_k/2): past lift-off the axle turns about its loaded tyres. Small
//! roll angles throughout; the planar equations are the paper's (the roll's own lateral
//! inertia, m_s d φ̈, is not fed back into them).
//!
//! In the steady state with rigid tyres and massless axles, t_k Δ_k = K_k φ_b + F_y,k z_k as
//! in `loads.rs`, and the total overturning moment of each unit balances exactly (the
//! quasi-static balance takes all roll centres at the mean roll axis).

use crate::chain::MAX_UNITS;
use crate::loads::{UnitForces, GRAVITY};
use crate::scalar::Scalar;
use crate::vehicle::combination::{Combination, Unit};
use crate::vehicle::spec::{CouplingKind, RollModel, TyreLayout};

/// The roll model named `name` on the command line, in Python and in the vehicle file
/// (`quasi-static`, `dynamic`), checked against `c`: the dynamic model needs every unit
/// heavier than its axles' unsprung masses. The error says why, for a caller to prefix with
/// its option's name.
pub fn roll_model(name: &str, c: &Combination) -> Result<RollModel, String> {
    let model = match name {
        "quasi-static" => RollModel::QuasiStatic,
        "dynamic" => RollModel::Dynamic,
        other => {
            return Err(format!(
                "`{}`: the roll models are `quasi-static` and `dynamic`",
                crate::number::clip(other, 40)
            ))
        }
    };
    if model == RollModel::Dynamic {
        if let Some(u) = c
            .units
            .iter()
            .find(|u| u.axles.iter().map(|a| a.roll.unsprung_mass).sum::<f64>() >= u.mass)
        {
            return Err(format!(
                "dynamic: unit `{}` of `{}` weighs {} kg, no more than its axles' unsprung masses (unsprung_mass_kg; 800 kg per axle, 1 100 kg with twins, where not given): it has no sprung mass to roll",
                u.name, c.name, u.mass
            ));
        }
    }
    Ok(model)
}

/// A unit's sprung mass: the unit less its axles' unsprung masses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sprung {
    /// Mass \[kg\].
    pub mass: f64,
    /// Height of its centre above the ground \[m\].
    pub height: f64,
    /// Height of the unit's roll axis: the static-load-weighted mean of its axles' roll
    /// centres \[m\] (as `loads.rs`).
    pub roll_axis: f64,
}

impl Sprung {
    /// The sprung mass of `u` (its axles' static loads and unsprung data set).
    pub fn of(u: &Unit) -> Self {
        let unsprung: f64 = u.axles.iter().map(|a| a.roll.unsprung_mass).sum();
        let moment: f64 = u
            .axles
            .iter()
            .map(|a| a.roll.unsprung_mass * a.roll.unsprung_height)
            .sum();
        let mass = u.mass - unsprung;
        let load: f64 = u.axles.iter().map(|a| a.static_load).sum();
        let roll_axis = if load > 0.0 {
            u.axles
                .iter()
                .map(|a| a.static_load * a.roll_centre_height)
                .sum::<f64>()
                / load
        } else {
            0.0
        };
        Sprung {
            mass,
            height: if mass > 0.0 {
                (u.mass * u.cog_height - moment) / mass
            } else {
                u.cog_height
            },
            roll_axis,
        }
    }
}

/// An axle's tyres' roll stiffness K_t = Σ k_z y² on a track `track` \[N·m/rad\]: single
/// tyres 2 k_z (t/2)², twins 4 k_z ((t/2)² + (s/2)²), a lumped tyre k_z (t/2)².
pub fn tyre_roll_stiffness(a: &crate::vehicle::combination::Axle, track: f64) -> f64 {
    let half = 0.5 * track;
    let s = 0.5 * a.dual_spacing;
    let kz = a.roll.tyre_vertical_stiffness;
    match a.layout {
        TyreLayout::Single => 2.0 * kz * half * half,
        TyreLayout::Dual => 4.0 * kz * (half * half + s * s),
        TyreLayout::Lumped => kz * half * half,
    }
}

/// The roll bodies, axles and compliant fifth wheels of a combination (module docs).
#[derive(Debug, Clone)]
pub struct DynamicRoll {
    units: Vec<RollUnit>,
    axles: Vec<RollAxle>,
    /// Per body: J_b = Σ (I_x + m_s d²) \[kg·m²\].
    inertia: Vec<f64>,
    joints: Vec<Joint>,
    /// Per body: its roll-coupled group (the groups of `loads.rs`).
    group: Vec<usize>,
}

#[derive(Debug, Clone)]
struct RollUnit {
    body: usize,
    sprung: Sprung,
    front_height: f64,
    rear_height: f64,
}

#[derive(Debug, Clone)]
struct RollAxle {
    unit: usize,
    stiffness: f64,
    damping: f64,
    roll_centre: f64,
    track: f64,
    unsprung_mass: f64,
    unsprung_height: f64,
    unsprung_inertia: f64,
    /// K_t = Σ k_z y² over the axle's tyres \[N·m/rad\].
    tyre_stiffness: f64,
}

/// A fifth wheel with a roll stiffness between the body ahead and the body behind.
#[derive(Debug, Clone, Copy)]
struct Joint {
    ahead: usize,
    behind: usize,
    stiffness: f64,
    half_lash: f64,
}

/// What the roll sees of the planar model in one evaluation.
#[derive(Debug, Clone, Copy)]
pub struct RollInputs<'a, T> {
    /// Per unit: acceleration less the in-plane gravity and the coupling forces, unit frame.
    pub units: &'a [UnitForces<T>],
    /// Per unit: the share of its weight normal to the road.
    pub normal: &'a [f64],
    /// Per axle: its tyres' lateral force, unit frame \[N\].
    pub axle_fy: &'a [T],
    /// Per axle: its load \[N\] (a pulling load counts as 0).
    pub axle_load: &'a [T],
    /// Per axle: the road's roll angle under it φ_r \[rad\] (`roughness.rs`): the tyres
    /// deflect by φ_k − φ_r.
    pub road_roll: &'a [f64],
    /// Per axle: dφ_r/dt \[rad/s\].
    pub road_roll_rate: &'a [f64],
}

impl DynamicRoll {
    /// The roll model of a combination whose static loads are set.
    pub fn new(c: &Combination) -> Self {
        let mut units = Vec::with_capacity(c.n_units());
        let mut joints = Vec::new();
        let mut group = Vec::new();
        let mut body = 0;
        let mut roll_group = 0;
        for (i, u) in c.units.iter().enumerate() {
            let kingpin = u
                .front_coupling
                .is_some_and(|f| f.kind == CouplingKind::Kingpin);
            if i > 0 {
                if !kingpin {
                    roll_group += 1;
                }
                let fifth_wheel = c.units[i - 1].rear_coupling.and_then(|r| r.roll);
                if !kingpin || fifth_wheel.is_some() {
                    body += 1;
                    if let (true, Some((stiffness, lash))) = (kingpin, fifth_wheel) {
                        joints.push(Joint {
                            ahead: body - 1,
                            behind: body,
                            stiffness,
                            half_lash: 0.5 * lash,
                        });
                    }
                }
            }
            if group.len() == body {
                group.push(roll_group);
            }
            units.push(RollUnit {
                body,
                sprung: Sprung::of(u),
                front_height: u.front_coupling.map_or(0.0, |f| f.height),
                rear_height: u.rear_coupling.map_or(0.0, |f| f.height),
            });
        }
        let mut inertia = vec![0.0; body + 1];
        for (u, unit) in units.iter().zip(&c.units) {
            let d = u.sprung.height - u.sprung.roll_axis;
            inertia[u.body] += unit.roll_inertia + u.sprung.mass * d * d;
        }
        let mut axles = Vec::new();
        for (i, u) in c.units.iter().enumerate() {
            for (k, a) in u.axles.iter().enumerate() {
                let track = c.track(i, k);
                let tyre_stiffness = tyre_roll_stiffness(a, track);
                axles.push(RollAxle {
                    unit: i,
                    stiffness: a.roll_stiffness,
                    damping: a.roll.damping,
                    roll_centre: a.roll_centre_height,
                    track,
                    unsprung_mass: a.roll.unsprung_mass,
                    unsprung_height: a.roll.unsprung_height,
                    unsprung_inertia: a.roll.unsprung_inertia,
                    tyre_stiffness,
                });
            }
        }
        DynamicRoll {
            units,
            axles,
            inertia,
            joints,
            group,
        }
    }

    /// Number of roll bodies.
    pub fn n_bodies(&self) -> usize {
        self.inertia.len()
    }

    /// Number of roll states: φ_b and φ̇_b per body, then φ̇_k per axle (φ_k is carried as
    /// the side transfer Δ_k in the run's load-transfer block).
    pub fn n_states(&self) -> usize {
        2 * self.n_bodies() + self.axles.len()
    }

    /// The roll body of unit i.
    pub fn body_of(&self, unit: usize) -> usize {
        self.units[unit].body
    }

    /// The roll-coupled group of body b.
    pub fn group_of(&self, body: usize) -> usize {
        self.group[body]
    }

    /// Roll angle of axle k on its tyres for its side transfer Δ_k: φ_k − φ_r = t_k Δ_k /
    /// K_t,k \[rad\] (φ_r the road's roll under it, zero on a smooth road).
    pub fn axle_roll<T: Scalar>(&self, k: usize, transfer: T) -> T {
        let a = &self.axles[k];
        transfer * (a.track / a.tyre_stiffness)
    }

    /// Roll angle of body b from the roll states `roll` \[rad\].
    pub fn body_roll<T: Scalar>(&self, roll: &[T], body: usize) -> T {
        roll[2 * body]
    }

    /// The rates of the roll states `roll` (`d_roll`) and of the side transfers `transfer`
    /// (`d_transfer`) for the planar model's forces `inputs` (module docs). Allocates nothing.
    pub fn rates<T: Scalar>(
        &self,
        roll: &[T],
        transfer: &[T],
        inputs: &RollInputs<'_, T>,
        d_roll: &mut [T],
        d_transfer: &mut [T],
    ) {
        let nb = self.n_bodies();
        let zero = T::of(0.0);
        let mut moment = [zero; MAX_UNITS];
        for (i, (u, f)) in self.units.iter().zip(inputs.units).enumerate() {
            let s = &u.sprung;
            let d = s.height - s.roll_axis;
            let phi = roll[2 * u.body];
            moment[u.body] += f.acceleration[1] * (s.mass * d)
                + phi * (s.mass * GRAVITY * inputs.normal[i] * d)
                - f.front_coupling[1] * (u.front_height - s.roll_axis)
                - f.rear_coupling[1] * (u.rear_height - s.roll_axis);
        }
        let base = 2 * nb;
        for (k, a) in self.axles.iter().enumerate() {
            let u = &self.units[a.unit];
            let b = u.body;
            let ay = inputs.units[a.unit].acceleration[1];
            let gn = GRAVITY * inputs.normal[a.unit];
            let phi_k = self.axle_roll(k, transfer[k]) + inputs.road_roll[k];
            let rate_k = roll[base + k];
            let suspension =
                (roll[2 * b] - phi_k) * a.stiffness + (roll[2 * b + 1] - rate_k) * a.damping;
            let through = inputs.axle_fy[k] - ay * a.unsprung_mass;
            moment[b] -= suspension + through * (a.roll_centre - u.sprung.roll_axis);
            let load = inputs.axle_load[k].max(zero);
            let half = load * 0.5;
            let ground = transfer[k].max(-half).min(half) * a.track;
            let gravity = phi_k
                * ((load - a.unsprung_mass * gn) * a.roll_centre
                    + T::of(a.unsprung_mass * gn * a.unsprung_height));
            d_roll[base + k] = (suspension
                + through * a.roll_centre
                + ay * (a.unsprung_mass * a.unsprung_height)
                + gravity
                - ground)
                / a.unsprung_inertia;
            d_transfer[k] = (rate_k - inputs.road_roll_rate[k]) * (a.tyre_stiffness / a.track);
        }
        for j in &self.joints {
            let x = roll[2 * j.ahead] - roll[2 * j.behind];
            let play = if x > j.half_lash {
                x - j.half_lash
            } else if x < -j.half_lash {
                x + j.half_lash
            } else {
                zero
            };
            let m = play * j.stiffness;
            moment[j.ahead] -= m;
            moment[j.behind] += m;
        }
        for b in 0..nb {
            d_roll[2 * b] = roll[2 * b + 1];
            d_roll[2 * b + 1] = moment[b] / self.inertia[b];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The EMS without roll damping, its fifth wheel of roll stiffness 5e6 N·m/rad with 0.2°
    /// of free play.
    fn undamped_ems() -> (Combination, DynamicRoll) {
        let mut c = crate::vehicle::presets::load("ems-truck-dolly-semitrailer")
            .unwrap()
            .unwrap();
        for u in &mut c.units {
            for a in &mut u.axles {
                a.roll.damping = 0.0;
            }
        }
        let fifth = c.units[1].rear_coupling.as_mut().unwrap();
        fifth.roll = Some((5.0e6, 0.2f64.to_radians()));
        let r = DynamicRoll::new(&c);
        (c, r)
    }

    /// Kinetic and potential energy of the free roll (no forces from the plane, static
    /// loads): ½Jφ̇² + ½I_uφ̇_k² + ½K(φ_b − φ_k)² + ½K_tφ_k² − ½m_s g d φ_b² − ½G_kφ_k² +
    /// ½k·play².
    fn energy(r: &DynamicRoll, loads: &[f64], roll: &[f64], transfer: &[f64]) -> f64 {
        let nb = r.n_bodies();
        let mut e = 0.0;
        for b in 0..nb {
            e += 0.5 * r.inertia[b] * roll[2 * b + 1] * roll[2 * b + 1];
        }
        for u in &r.units {
            let d = u.sprung.height - u.sprung.roll_axis;
            let phi = roll[2 * u.body];
            e -= 0.5 * u.sprung.mass * GRAVITY * d * phi * phi;
        }
        for (k, a) in r.axles.iter().enumerate() {
            let b = r.units[a.unit].body;
            let phi_k = r.axle_roll(k, transfer[k]);
            let rate = roll[2 * nb + k];
            let g = (loads[k] - a.unsprung_mass * GRAVITY) * a.roll_centre
                + a.unsprung_mass * GRAVITY * a.unsprung_height;
            e += 0.5 * a.unsprung_inertia * rate * rate
                + 0.5 * a.stiffness * (roll[2 * b] - phi_k).powi(2)
                + 0.5 * (a.tyre_stiffness - g) * phi_k * phi_k;
        }
        for j in &r.joints {
            let x = roll[2 * j.ahead] - roll[2 * j.behind];
            let play = (x.abs() - j.half_lash).max(0.0);
            e += 0.5 * j.stiffness * play * play;
        }
        e
    }

    /// Undamped free roll conserves its energy (RK4, 0.1 ms steps, 2 s), through the fifth
    /// wheel's free play and back.
    #[test]
    fn free_roll_without_damping_conserves_energy() {
        let (c, r) = undamped_ems();
        let loads: Vec<f64> = c
            .units
            .iter()
            .flat_map(|u| u.axles.iter().map(|a| a.static_load))
            .collect();
        let n = c.n_units();
        let units = vec![UnitForces::<f64>::default(); n];
        let normal = vec![1.0; n];
        let fy = vec![0.0; loads.len()];
        let inputs = RollInputs {
            units: &units,
            normal: &normal,
            axle_fy: &fy,
            axle_load: &loads,
            road_roll: &fy,
            road_roll_rate: &fy,
        };
        let (nr, na) = (r.n_states(), loads.len());
        // State: the roll states, then the transfers. The semitrailer's body starts rolling.
        let mut y = vec![0.0; nr + na];
        y[2 * r.body_of(2) + 1] = 0.1;
        let rates = |y: &[f64]| {
            let mut d = vec![0.0; nr + na];
            let (dr, dt) = d.split_at_mut(nr);
            r.rates(&y[..nr], &y[nr..], &inputs, dr, dt);
            d
        };
        let e0 = energy(&r, &loads, &y[..nr], &y[nr..]);
        let h = 1e-4;
        let mut crossed_play = false;
        let mut worst: f64 = 0.0;
        for _ in 0..20000 {
            let k1 = rates(&y);
            let y2: Vec<f64> = y.iter().zip(&k1).map(|(a, b)| a + 0.5 * h * b).collect();
            let k2 = rates(&y2);
            let y3: Vec<f64> = y.iter().zip(&k2).map(|(a, b)| a + 0.5 * h * b).collect();
            let k3 = rates(&y3);
            let y4: Vec<f64> = y.iter().zip(&k3).map(|(a, b)| a + h * b).collect();
            let k4 = rates(&y4);
            for i in 0..y.len() {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            let x = y[2 * r.body_of(1)] - y[2 * r.body_of(2)];
            crossed_play |= x.abs() > 0.1f64.to_radians();
            let e = energy(&r, &loads, &y[..nr], &y[nr..]);
            worst = worst.max((e - e0).abs() / e0);
        }
        println!("free roll energy {e0:.3} J, drift {worst:e}");
        assert!(crossed_play, "the fifth wheel's play was not taken up");
        assert!(worst < 1e-6, "energy drift {worst:e} of {e0} J");
    }

    /// The bodies and groups: the EMS's truck alone (drawbar), the dolly and semitrailer one
    /// body (rigid fifth wheel) or two joined by a spring; both ways one roll-coupled group.
    #[test]
    fn fifth_wheels_join_bodies_and_drawbars_do_not() {
        let c = crate::vehicle::presets::load("ems-truck-dolly-semitrailer")
            .unwrap()
            .unwrap();
        let rigid = DynamicRoll::new(&c);
        assert_eq!(rigid.n_bodies(), 2);
        assert_eq!((rigid.body_of(1), rigid.body_of(2)), (1, 1));
        let (_, sprung) = undamped_ems();
        assert_eq!(sprung.n_bodies(), 3);
        assert_eq!((sprung.group_of(1), sprung.group_of(2)), (1, 1));
        assert_eq!(sprung.joints.len(), 1);
    }
}
