//! The simulation: a combination, its inputs and an end time in; a
//! [`Trajectory`](crate::trajectory::Trajectory) out.
//!
//! State y (`docs/model.md`, "State and integration"): the world position and heading of the
//! towing unit's centre of gravity (Eq. 3), the articulation angles, the generalised speeds,
//! the speed controller's integral; then the spin speed Ω of every hub (`drive.rs`), the tyre
//! deflections (u, v) of every wheel (relaxation), and the lagged load of every axle and its
//! side transfer (`loads.rs`) — laid out by `state`.
//!
//! A run is a pipeline of named parts, each a module:
//!
//! - `settings` and `inputs`: what the caller asks for (end time, stepper, limits; steer,
//!   speed, brakes, road, and the inputs set from outside between steps);
//! - `model`: the vehicle and all working memory of the right-hand side, built once;
//! - `rhs`: the right-hand side ẏ = f(t, y) as its stages — pose and motion → steer angles →
//!   driver → hub torques → loads and tyre forces → the rates of each part of the state; it
//!   allocates nothing;
//! - `follower`: the path-following driver resolved against the combination;
//! - `stepping`: the stepping core, one integrator step that never crosses an input breakpoint, with the events it
//!   locates (`events`: articulation limits, the stop speed, wheel lift; the powertrain's
//!   switches);
//! - `recorder`: the output columns, sample by sample;
//! - `run`: the stepping loop of a whole run ([`simulate`] and its variants).
//!
//! [`crate::simulator::Simulator`] steps the same core from outside.

mod discrete;
mod events;
mod follower;
mod inputs;
mod model;
mod recorder;
mod rhs;
mod run;
mod settings;
mod state;
mod stepping;

pub use self::discrete::INDICATOR_BOUND;
pub use self::inputs::{External, Inputs};
pub use self::model::Model;
pub(crate) use self::recorder::Recorder;
pub use self::recorder::Sink;
pub use self::run::{output_columns, simulate, simulate_from, simulate_streaming};
pub use self::settings::{
    Method, Settings, ANTI_WINDUP_TIME, DIRECTION_CHANGE_SPEED, MAX_VALUES_IN_MEMORY,
};
pub use self::state::StateKind;
pub(crate) use self::stepping::Core;
pub use self::stepping::POWERTRAIN_JACOBIAN_EVERY;
pub use crate::loads::LoadSolve;
