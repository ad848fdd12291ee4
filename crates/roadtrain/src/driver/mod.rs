//! What drives the vehicle: the road-wheel steer angle as a function of time ([`steer`]) or
//! from a path-following driver ([`follow`] on a [`path`]; backwards [`reverse`], onto a
//! path [`plan`]ned from where it stands), and the
//! longitudinal force from a speed controller ([`speed`]).

pub mod follow;
pub mod path;
pub mod plan;
pub mod reverse;
pub mod speed;
pub mod steer;

pub use follow::{DriverOutput, PathFollower, ReferencePoint, SpeedProfile};
pub use path::{Path, PathError, PathPoint, MAX_WAYPOINTS};
pub use plan::{onto_line, PlanLimits};
pub use reverse::{ReverseLaw, Reverser};
pub use speed::{SpeedControl, SpeedController, SpeedLaw};
pub use steer::{PulseShape, SteerInput};
