//! What drives the vehicle: the road-wheel steer angle as a function of time ([`steer`]) and
//! the longitudinal force from a speed controller ([`speed`]). The path-following driver
//! arrives with the manoeuvre issue.

pub mod speed;
pub mod steer;

pub use speed::{SpeedControl, SpeedController};
pub use steer::SteerInput;
