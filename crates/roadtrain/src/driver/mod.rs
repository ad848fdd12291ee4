//! What drives the vehicle: the road-wheel steer angle as a function of time ([`steer`]) or
//! from a path-following driver ([`follow`] on a [`path`]; backwards [`reverse`]), and the
//! longitudinal force from a speed controller ([`speed`]).

pub mod follow;
pub mod path;
pub mod reverse;
pub mod speed;
pub mod steer;

pub use follow::{DriverOutput, PathFollower, ReferencePoint, SpeedProfile};
pub use path::{Path, PathPoint, MAX_WAYPOINTS};
pub use reverse::{ReverseLaw, Reverser};
pub use speed::{SpeedControl, SpeedController, SpeedLaw};
pub use steer::{PulseShape, SteerInput};
