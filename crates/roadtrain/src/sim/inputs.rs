//! What drives a run: the driver's steer input or path follower, the speed controller, the
//! brake applications, the road, the initial state's speed and articulation; and the inputs
//! set from outside between communication points ([`External`]).

use crate::drive::BrakeApplication;
use crate::driver::reverse::ReverseLaw;
use crate::driver::{PathFollower, SpeedControl, SpeedController, SteerInput};
use crate::road::Road;

/// What drives the vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    /// Driver's road-wheel angle, open loop (ignored when `driver` is given).
    pub steer: SteerInput,
    /// Closed-loop path-following driver, instead of `steer`.
    pub driver: Option<PathFollower>,
    /// Longitudinal control.
    pub speed: SpeedController,
    /// Brake applications. From the first one's start the speed controller is released (the
    /// driver leaves the throttle): no traction, no controller braking.
    pub brakes: Vec<BrakeApplication>,
    /// Forward speed of every unit at t = 0 \[m/s\] (the combination starts straight).
    pub initial_speed: f64,
    /// Grade and cross-slope of the road (`road.rs`); level by default.
    pub road: Road,
    /// The speed controller's integral at t = 0 \[m\] (0 by default; a run that starts in a
    /// steady state sets F_steady/(m k_i)).
    pub speed_integral: f64,
    /// The reversing driver, designed against the combination (`driver/reverse.rs`), instead
    /// of `driver`; it steers while the combination backs. Forwards (a run that changes
    /// direction) `steer` steers through the same actuator and the driver's station waits.
    pub reverse: Option<ReverseLaw>,
    /// Articulation angles at t = 0 (φ_1 … φ_{N−1}) \[rad\]; empty: straight. The towing unit
    /// starts straight at `initial_speed` and the towed units roll without side slip
    /// (their articulation rates from the kinematic chain, `kinematics.rs`).
    pub initial_articulation: Vec<f64>,
}

impl Inputs {
    /// Open-loop `steer` under speed `control`, starting at `initial_speed` \[m/s\], no
    /// brake applications, no path-following driver.
    pub fn new(steer: SteerInput, control: SpeedControl, initial_speed: f64) -> Self {
        Inputs {
            steer,
            driver: None,
            speed: SpeedController::new(control),
            brakes: Vec::new(),
            initial_speed,
            road: Road::flat(),
            speed_integral: 0.0,
            reverse: None,
            initial_articulation: Vec::new(),
        }
    }
}

/// Inputs set from outside a run, between communication points ([`crate::simulator`]): each
/// `Some` acts while it is set and holds until changed — a steer angle instead of the built-in
/// one, torques added to the built-in ones.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct External {
    /// Driver's road-wheel angle \[rad\], instead of the steer input or the path follower.
    pub steer: Option<f64>,
    /// Per hub: drive torque \[N·m\], added to the speed controller's share (switch the
    /// controller off for the torque alone).
    pub drive_torque: Vec<Option<f64>>,
    /// Per hub: brake torque \[N·m\], added to the speed controller's and the brake
    /// applications'; the sum is limited by the hub's brake torque limit.
    pub brake_torque: Vec<Option<f64>>,
    /// Per wheel: road-wheel angle \[rad\], instead of its axle's steering law.
    pub wheel_steer: Vec<Option<f64>>,
}

impl External {
    /// Nothing overridden, for `hubs` hubs and `wheels` wheels.
    pub fn none(hubs: usize, wheels: usize) -> Self {
        External {
            steer: None,
            drive_torque: vec![None; hubs],
            brake_torque: vec![None; hubs],
            wheel_steer: vec![None; wheels],
        }
    }
}
