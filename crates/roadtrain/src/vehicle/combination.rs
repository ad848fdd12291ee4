//! The validated, simulation-ready form of a vehicle: a [`Combination`] of rigid units, with
//! every station relative to its unit's centre of gravity, x forward, y left (docs/model.md, the
//! paper's letters).

use super::error::VehicleError;
pub use super::spec::LoadCorrection;
use super::spec::{CouplingKind, Differential, TyreLayout, VehicleSpec};
use crate::scalar::Scalar;
use crate::tyre::Tyre;

/// A validated combination of units.
#[derive(Debug, Clone)]
pub struct Combination {
    /// Identifier from the vehicle file.
    pub name: String,
    /// One line for humans.
    pub description: String,
    /// Units from the towing unit (index 0) to the rear.
    pub units: Vec<Unit>,
    /// Every tyre of the combination, grouped by unit and axle. Within an axle the tyres come
    /// as mirror pairs (left, right), outer pair first; sums over wheels add the two members
    /// of a pair first, which makes a mirrored manoeuvre give the mirrored result exactly.
    pub wheels: Vec<Wheel>,
    /// The file this combination came from, as read.
    pub spec: VehicleSpec,
    /// The normal-load model the file asks for (its `loads` table), if it does.
    pub load_model: Option<LoadSolve>,
    /// The speed-control law the file gives (its `speed_control` table), if it does.
    pub speed_law: Option<crate::driver::SpeedLaw>,
    /// Engine, clutch, gearbox and final drive, if the file gives them (`powertrain.rs`).
    pub powertrain: Option<crate::powertrain::Powertrain>,
    /// What the loader found unusual but possible (docs/vehicle-format.md, "Plausibility").
    pub warnings: Vec<VehicleError>,
}

/// How the normal loads follow the motion (the algebraic loop, `docs/model.md`, "Normal loads").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadSolve {
    /// Static loads only: no transfer.
    Static,
    /// Each axle's load and side transfer are state variables that follow the quasi-static
    /// values through a first-order lag of `time_constant` \[s\]; the tyres see the lagged
    /// loads improved by `corrections` fixed-point passes (0: the lagged loads themselves).
    Lagged {
        /// Time constant \[s\].
        time_constant: f64,
        /// Fixed-point passes from the lagged loads in each evaluation.
        corrections: usize,
        /// How a correction pass finds the tyre forces at the corrected loads.
        correction: LoadCorrection,
    },
    /// Fixed-point iteration inside every right-hand-side evaluation until the loads change
    /// by less than `tolerance` \[N\] (at most 100 passes): the reference the lag is tested
    /// against.
    Iterated {
        /// Convergence tolerance on every axle load and transfer \[N\].
        tolerance: f64,
    },
}

impl Default for LoadSolve {
    /// Lagged with τ = 20 ms and one correction pass.
    fn default() -> Self {
        LoadSolve::Lagged {
            time_constant: 0.02,
            corrections: 1,
            correction: LoadCorrection::default(),
        }
    }
}

/// One rigid unit.
#[derive(Debug, Clone)]
pub struct Unit {
    /// Unit name.
    pub name: String,
    /// Mass \[kg\].
    pub mass: f64,
    /// Yaw inertia about the centre of gravity \[kg·m²\].
    pub yaw_inertia: f64,
    /// Centre-of-gravity height \[m\].
    pub cog_height: f64,
    /// Body outline relative to the centre of gravity.
    pub body: Body,
    /// Front coupling (towed units).
    pub front_coupling: Option<Coupling>,
    /// Rear coupling (units that tow).
    pub rear_coupling: Option<Coupling>,
    /// Axles of the unit, front to rear.
    pub axles: Vec<Axle>,
    /// Aerodynamic drag, if the vehicle file gives it.
    pub aero: Option<Aero>,
    /// Dynamic roll: roll inertia of the sprung mass about its centre of gravity \[kg·m²\].
    pub roll_inertia: f64,
}

/// Aerodynamic drag of a unit: F_x = −k·u|u| along the unit's axis at station `x`, with u the
/// forward speed of that point and k = ½ ρ C_d A.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aero {
    /// k = ½ ρ C_d A \[kg/m\].
    pub coefficient: f64,
    /// Station relative to the centre of gravity, forward positive \[m\].
    pub x: f64,
}

/// Rectangular body outline, stations relative to the unit's centre of gravity.
#[derive(Debug, Clone, Copy)]
pub struct Body {
    /// Front face, forward of the centre of gravity \[m\].
    pub front: f64,
    /// Rear face (negative: behind the centre of gravity) \[m\].
    pub rear: f64,
    /// Half of the overall width \[m\].
    pub half_width: f64,
}

/// A coupling half at a station on the unit's axis.
#[derive(Debug, Clone, Copy)]
pub struct Coupling {
    /// Kind of coupling half.
    pub kind: CouplingKind,
    /// Station relative to the centre of gravity, forward positive \[m\].
    pub x: f64,
    /// Height above ground \[m\].
    pub height: f64,
    /// Fifth wheel, dynamic roll: roll stiffness between the units \[N·m/rad\] and the free
    /// play end to end \[rad\]; `None`: rigid in roll.
    pub roll: Option<(f64, f64)>,
}

/// How an axle's road-wheel angles are set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Steering {
    /// Never steered.
    Fixed,
    /// The driver's road-wheel angle δ; with `ackermann_wheelbase` the left and right angles
    /// follow Ackermann geometry (the paper's θ0 and θ0′), otherwise both equal δ.
    Driver {
        /// Wheelbase of the Ackermann geometry \[m\], `None` for parallel steer.
        ackermann_wheelbase: Option<f64>,
    },
    /// Road-wheel angle = `ratio` × articulation angle of hinge `hinge` (1-based).
    Command {
        /// Hinge index, 1 = the first coupling.
        hinge: usize,
        /// Road-wheel angle per articulation angle \[rad/rad\].
        ratio: f64,
    },
    /// A self-steering (castor) axle: its angle is a state (`docs/model.md`, self-steering
    /// axles).
    SelfSteering(SelfSteering),
}

/// A self-steering axle's parameters: d·δ̇ = Σ_w (M_z − t F_y − o F_x) − K δ within ±lock;
/// locked straight (road-wheel angle 0, δ relaxing to 0 in 0.1 s) above `lock_speed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelfSteering {
    /// Which self-steering axle of the combination (0-based, in unit and axle order).
    pub index: usize,
    /// Castor trail t \[m\].
    pub trail: f64,
    /// Centring stiffness K \[N·m/rad\].
    pub stiffness: f64,
    /// Steering damping d \[N·m·s/rad\].
    pub damping: f64,
    /// Largest angle either way \[rad\].
    pub lock: f64,
    /// Forward speed of the towing unit above which the axle is locked straight \[m/s\]
    /// (infinite: never).
    pub lock_speed: f64,
}

/// One axle, stations relative to the unit's centre of gravity.
#[derive(Debug, Clone)]
pub struct Axle {
    /// Station, forward positive \[m\].
    pub x: f64,
    /// Kingpin (or tyre / twin-pair centre) lateral distance \[m\].
    pub half_track: f64,
    /// Single or dual tyres per side, or one lumped tyre.
    pub layout: TyreLayout,
    /// Twin spacing \[m\] (0 for singles).
    pub dual_spacing: f64,
    /// Steering law.
    pub steering: Steering,
    /// Scrub radius \[m\].
    pub scrub_radius: f64,
    /// Driven axle.
    pub driven: bool,
    /// Braked axle.
    pub braked: bool,
    /// Braked axle fitted with anti-lock braking (`abs.rs`).
    pub abs: bool,
    /// Static support group within the unit (axles of a tandem share one id).
    pub support_group: usize,
    /// Share of the group's static load \[-\].
    pub load_share: f64,
    /// Driven axle: its differential.
    pub differential: Differential,
    /// Largest brake torque of one hub \[N·m\] (∞: no limit).
    pub max_brake_torque: f64,
    /// Suspension roll stiffness \[N·m/rad\].
    pub roll_stiffness: f64,
    /// Roll-centre height \[m\].
    pub roll_centre_height: f64,
    /// Dynamic roll: the suspension's damping, the unsprung mass and the tyres' roll
    /// stiffness.
    pub roll: AxleRoll,
    /// The tyre on every wheel position of the axle.
    pub tyre: Tyre,
    /// Wheel data of that tyre (radius, inertia, rolling resistance, relaxation).
    pub wheel: WheelData,
    /// Static vertical load on the whole axle \[N\] (loads.rs).
    pub static_load: f64,
}

/// An axle's dynamic-roll data (`roll.rs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleRoll {
    /// Roll damping of the suspension \[N·m·s/rad\].
    pub damping: f64,
    /// Unsprung mass \[kg\].
    pub unsprung_mass: f64,
    /// Height of the unsprung mass's centre \[m\].
    pub unsprung_height: f64,
    /// Roll inertia of the unsprung mass about its centre on the ground \[kg·m²\].
    pub unsprung_inertia: f64,
    /// Vertical stiffness of one tyre \[N/m\].
    pub tyre_vertical_stiffness: f64,
}

/// Rotational and transient data of one tyre position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelData {
    /// Effective rolling radius r_e \[m\].
    pub rolling_radius: f64,
    /// Section width of the tyre \[m\].
    pub width: f64,
    /// Spin inertia \[kg·m²\].
    pub spin_inertia: f64,
    /// Vertical stiffness of the tyre \[N/m\].
    pub vertical_stiffness: f64,
    /// Rolling-resistance coefficient f_r \[-\].
    pub rolling_resistance: f64,
    /// Lateral relaxation length σ_α \[m\] (0: none).
    pub relaxation_lateral: f64,
    /// Longitudinal relaxation length σ_κ \[m\] (0: none).
    pub relaxation_longitudinal: f64,
}

/// Side of the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Port, y > 0.
    Left,
    /// Starboard, y < 0.
    Right,
}

impl Side {
    /// +1 for left, −1 for right (docs/model.md, Frames and state σ_w).
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// One tyre position.
#[derive(Debug, Clone)]
pub struct Wheel {
    /// Column name stem, e.g. `truck_a1_l`, `truck_a2_lo` (outer) / `truck_a2_li` (inner).
    pub name: String,
    /// Index of the unit.
    pub unit: usize,
    /// Index of the axle within the unit.
    pub axle: usize,
    /// Side.
    pub side: Side,
    /// Steering pivot (kingpin) in the unit frame relative to the centre of gravity \[m\].
    pub pivot: [f64; 2],
    /// Offset of the contact point from the pivot along the wheel's own lateral axis \[m\]:
    /// side × (scrub radius ± half the twin spacing). Contact = pivot + offset·(−sin δ, cos δ)
    /// (docs/model.md, Kinematics).
    pub lateral_offset: f64,
    /// Static vertical load on this tyre \[N\].
    pub static_load: f64,
    /// Share of the axle's tyre model this position stands for: 1, or ½ for each half of a
    /// lumped axle's one tyre (evaluated at the load of the whole tyre, F_z/share, its force
    /// times the share).
    pub share: f64,
}

impl Combination {
    /// Number of units N.
    pub fn n_units(&self) -> usize {
        self.units.len()
    }

    /// Whether any axle is fitted with anti-lock braking.
    pub fn has_abs(&self) -> bool {
        self.units.iter().flat_map(|u| &u.axles).any(|a| a.abs)
    }

    /// Mean rolling radius of the driven axles \[m\] (0 without one): the radius that turns
    /// the powertrain's torque into drive force.
    pub fn drive_radius(&self) -> f64 {
        let radii: Vec<f64> = self
            .units
            .iter()
            .flat_map(|u| &u.axles)
            .filter(|a| a.driven)
            .map(|a| a.wheel.rolling_radius)
            .collect();
        radii.iter().sum::<f64>() / radii.len().max(1) as f64
    }

    /// Total mass \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.units.iter().map(|u| u.mass).sum()
    }

    /// Σ ½ ρ C_d A over the units \[kg/m\]: the drag of the whole combination straight ahead
    /// is this times u².
    pub fn drag_coefficient(&self) -> f64 {
        self.units
            .iter()
            .filter_map(|u| u.aero)
            .map(|a| a.coefficient)
            .sum()
    }

    /// Axle of a wheel.
    pub fn axle_of(&self, wheel: &Wheel) -> &Axle {
        &self.units[wheel.unit].axles[wheel.axle]
    }

    /// Road-wheel angles of every wheel for driver angle `delta` and articulation angles `phi`
    /// (`phi[j-1]` is hinge j), written into `out` (one per wheel).
    pub fn steer_angles<T: Scalar>(&self, delta: T, phi: &[T], self_steer: &[T], out: &mut [T]) {
        for (w, angle) in self.wheels.iter().zip(out.iter_mut()) {
            let axle = self.axle_of(w);
            *angle = match axle.steering {
                Steering::Fixed => T::of(0.0),
                Steering::Driver {
                    ackermann_wheelbase: None,
                } => delta,
                Steering::Driver {
                    ackermann_wheelbase: Some(l),
                } => ackermann_angle(delta, l, w.pivot[1]),
                Steering::Command { hinge, ratio } => phi[hinge - 1] * ratio,
                Steering::SelfSteering(a) => self_steer[a.index],
            };
        }
    }

    /// Track of an axle: distance between the left and right contact centres (twin-pair
    /// centres for duals) at zero steer \[m\].
    pub fn track(&self, unit: usize, axle: usize) -> f64 {
        let a = &self.units[unit].axles[axle];
        2.0 * (a.half_track + a.scrub_radius)
    }

    /// The driver-steered axle of the towing unit and its steering wheelbase L \[m\]: the
    /// Ackermann wheelbase, or the distance to the load-weighted centre of the unit's fixed
    /// axles (the effective rear axle of kinematic turning).
    pub fn driver_axle(&self) -> Option<(usize, f64)> {
        let u = &self.units[0];
        let k = u
            .axles
            .iter()
            .position(|a| matches!(a.steering, Steering::Driver { .. }))?;
        let l = match u.axles[k].steering {
            Steering::Driver {
                ackermann_wheelbase: Some(l),
            } => l,
            _ => {
                let (w, wx) = u
                    .axles
                    .iter()
                    .filter(|a| a.steering == Steering::Fixed)
                    .fold((0.0, 0.0), |(w, wx), a| {
                        (w + a.static_load, wx + a.static_load * a.x)
                    });
                if w > 0.0 {
                    u.axles[k].x - wx / w
                } else {
                    return None;
                }
            }
        };
        Some((k, l))
    }

    /// Index of a unit by name.
    pub fn unit_index(&self, name: &str) -> Option<usize> {
        self.units.iter().position(|u| u.name == name)
    }
}

/// Ackermann road-wheel angle of a wheel whose kingpin is at lateral `y` (left positive) for
/// the bicycle angle `delta` and steering wheelbase `l`: cot δ_w = cot δ − y / l, written with
/// `atan2` so it stays defined through 90°. Odd in (delta, y) exactly.
pub fn ackermann_angle<T: Scalar>(delta: T, l: f64, y: f64) -> T {
    let (s, c) = delta.sin_cos();
    (s * l).atan2(c * l - s * y)
}
