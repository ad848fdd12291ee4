//! Traction, free rolling and braking: the wheels' spin degrees of freedom and the torques
//! on them (`docs/model.md`, "Traction, free rolling and braking").
//!
//! A **hub** is one spin degree of freedom: the tyres on one side of an axle (a twin pair
//! turns together), or, on a driven axle with a locked differential, every tyre of the axle.
//! Its speed Ω obeys I Ω̇ = T_drive − r_e ΣF_x − T_resist, where T_resist = T_brake +
//! f_r r_e ΣF_z opposes rolling. A hub at rest (Ω ≤ 0) whose resisting torque can hold it
//! stays locked (Ω̇ = 0, Karnopp-style stiction) until the net torque exceeds it, so a
//! braked wheel locks and slides instead of spinning backwards.
//!
//! Traction torque is shared equally by the driven hubs: open differentials between sides
//! and between driven axles. Brake torque of a deceleration demand a (from `--brake` or the
//! speed controller) is T = (a/g)·F_z,static·r_e per hub: an ideal, load-proportional brake
//! balance, which on its own decelerates the combination at a.

use crate::loads::GRAVITY;
use crate::scalar::Scalar;
use crate::vehicle::{Combination, Differential, Side};

/// One spin degree of freedom.
#[derive(Debug, Clone)]
pub struct Hub {
    /// Unit index.
    pub unit: usize,
    /// Axle index within the unit (front to rear).
    pub axle: usize,
    /// The side, or `None` for both sides of a locked axle.
    pub side: Option<Side>,
    /// Wheels (indices into `Combination::wheels`) on this hub.
    pub wheels: [usize; 4],
    /// How many of `wheels` are used.
    pub n_wheels: usize,
    /// Spin inertia \[kg·m²\].
    pub inertia: f64,
    /// Effective rolling radius \[m\].
    pub radius: f64,
    /// Driven hub.
    pub driven: bool,
    /// Braked hub.
    pub braked: bool,
    /// Static vertical load on the hub's tyres \[N\].
    pub static_load: f64,
    /// Brake torque limit \[N·m\].
    pub max_brake_torque: f64,
    /// Rolling-resistance coefficient \[-\].
    pub rolling_resistance: f64,
}

impl Hub {
    /// The hub's name in output columns and messages: its unit's name, its axle (from 1)
    /// and side, e.g. `tractor_a2_l` (`_l`/`_r`; none for a locked axle's hub).
    pub fn name(&self, c: &Combination) -> String {
        let side = match self.side {
            Some(Side::Left) => "_l",
            Some(Side::Right) => "_r",
            None => "",
        };
        format!("{}_a{}{side}", c.units[self.unit].name, self.axle + 1)
    }
}

/// The hubs of a combination.
#[derive(Debug, Clone)]
pub struct Driveline {
    /// Every hub, by unit and axle, left before right.
    pub hubs: Vec<Hub>,
    /// Hub of every wheel.
    pub hub_of_wheel: Vec<usize>,
    /// Number of driven hubs.
    pub n_driven: usize,
    /// Σ static load of the braked hubs \[N\].
    pub braked_load: f64,
}

impl Driveline {
    /// Hubs of a combination.
    pub fn new(c: &Combination) -> Self {
        let mut hubs: Vec<Hub> = Vec::new();
        let mut hub_of_wheel = vec![0; c.wheels.len()];
        for (w, wheel) in c.wheels.iter().enumerate() {
            let axle = c.axle_of(wheel);
            let side = if axle.driven && axle.differential == Differential::Locked {
                None
            } else {
                Some(wheel.side)
            };
            let h = match hubs
                .iter()
                .position(|h| h.unit == wheel.unit && h.axle == wheel.axle && h.side == side)
            {
                Some(h) => h,
                None => {
                    hubs.push(Hub {
                        unit: wheel.unit,
                        axle: wheel.axle,
                        side,
                        wheels: [0; 4],
                        n_wheels: 0,
                        inertia: 0.0,
                        radius: axle.wheel.rolling_radius,
                        driven: axle.driven,
                        braked: axle.braked,
                        static_load: 0.0,
                        max_brake_torque: axle.max_brake_torque,
                        rolling_resistance: axle.wheel.rolling_resistance,
                    });
                    hubs.len() - 1
                }
            };
            let hub = &mut hubs[h];
            hub.wheels[hub.n_wheels] = w;
            hub.n_wheels += 1;
            hub.inertia += axle.wheel.spin_inertia * wheel.share;
            hub.static_load += wheel.static_load;
            hub_of_wheel[w] = h;
        }
        Driveline {
            n_driven: hubs.iter().filter(|h| h.driven).count(),
            braked_load: hubs
                .iter()
                .filter(|h| h.braked)
                .map(|h| h.static_load)
                .sum(),
            hubs,
            hub_of_wheel,
        }
    }

    /// Number of hubs.
    pub fn len(&self) -> usize {
        self.hubs.len()
    }

    /// Whether there are no hubs.
    pub fn is_empty(&self) -> bool {
        self.hubs.is_empty()
    }
}

/// Spin acceleration of a hub \[rad/s²\]: speed `omega` \[rad/s\], drive torque `drive`
/// \[N·m\], resisting torque `resist` ≥ 0 \[N·m\] (brake and rolling resistance), tyre
/// longitudinal forces summing to `fx` \[N\] (module documentation), rolling in
/// `direction` (+1 forwards, −1 backwards): the resisting torque opposes that rotation, and a
/// hub at rest or turning against it is held unless the net torque overcomes the resistance
/// in the direction of travel.
#[inline]
pub fn spin_acceleration<T: Scalar>(
    hub: &Hub,
    omega: T,
    drive: T,
    resist: T,
    fx: T,
    direction: f64,
) -> T {
    let net = drive - fx * hub.radius;
    if omega * direction > 0.0 {
        (net - resist * direction) / hub.inertia
    } else {
        // At rest: held by the resisting torque unless the net torque overcomes it.
        (net * direction - resist).max(T::of(0.0)) * direction / hub.inertia
    }
}

/// A hub's circumferential speed Ω r \[m/s\] rolling in `direction`: a hub held at rest
/// while turned slightly against it (the integrator's overshoot) rolls at 0.
#[inline]
pub fn rolling_speed<T: Scalar>(omega: T, radius: f64, direction: f64) -> T {
    if omega * direction > 0.0 {
        omega * radius
    } else {
        T::of(0.0)
    }
}

/// Which units a brake application acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BrakeUnits {
    /// Every unit.
    All,
    /// The towing unit.
    Towing,
    /// Every towed unit.
    Towed,
    /// One unit by index.
    Unit(usize),
}

/// How hard a brake application brakes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BrakeLevel {
    /// Deceleration demand \[m/s²\], as a load-proportional torque per hub.
    Deceleration(f64),
    /// Torque per hub \[N·m\].
    Torque(f64),
    /// Enough torque to lock the wheels on any road: 5·F_z,static·r_e per hub.
    Lock,
}

/// One brake application: which hubs, how hard, from when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrakeApplication {
    /// Units braked.
    pub units: BrakeUnits,
    /// Axle of those units (0-based, front to rear), or all.
    pub axle: Option<usize>,
    /// Side, or both.
    pub side: Option<Side>,
    /// Level.
    pub level: BrakeLevel,
    /// Start \[s\].
    pub start: f64,
    /// Linear rise time \[s\] (0: a step).
    pub ramp: f64,
}

impl BrakeApplication {
    /// Whether the application acts on `hub` of a combination with `n_units` units.
    pub fn acts_on(&self, hub: &Hub) -> bool {
        let unit = match self.units {
            BrakeUnits::All => true,
            BrakeUnits::Towing => hub.unit == 0,
            BrakeUnits::Towed => hub.unit > 0,
            BrakeUnits::Unit(i) => hub.unit == i,
        };
        let side = match (self.side, hub.side) {
            (None, _) | (_, None) => true,
            (Some(a), Some(b)) => a == b,
        };
        unit && side && self.axle.is_none_or(|a| a == hub.axle) && hub.braked
    }

    /// Full torque on `hub` \[N·m\] (before the ramp), within the brake's limit.
    pub fn torque(&self, hub: &Hub) -> f64 {
        if !self.acts_on(hub) {
            return 0.0;
        }
        let t = match self.level {
            BrakeLevel::Deceleration(a) => a / GRAVITY * hub.static_load * hub.radius,
            BrakeLevel::Torque(t) => t,
            BrakeLevel::Lock => 5.0 * hub.static_load * hub.radius,
        };
        t.min(hub.max_brake_torque)
    }

    /// Fraction of the full torque applied at time `t`.
    pub fn fraction(&self, t: f64) -> f64 {
        if t < self.start {
            0.0
        } else if self.ramp > 0.0 {
            ((t - self.start) / self.ramp).min(1.0)
        } else {
            1.0
        }
    }

    /// Times where the brake input has a corner.
    pub fn breakpoints(&self) -> [f64; 2] {
        [self.start, self.start + self.ramp]
    }
}
