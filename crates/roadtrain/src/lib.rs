//! # roadtrain
//!
//! Planar dynamics of multi-unit road trains: a towing unit and any number of towed units
//! joined by yaw hinges, with per-tyre forces, driven through open-loop inputs. The model is
//! the corrected, general N-unit form of Sakhno et al.'s three-link road train
//! (`docs/model.md`); the default vehicle is their EMS truck + dolly + semitrailer.
//!
//! The flow: [`vehicle`] (file → validated [`vehicle::Combination`]) → [`sim::simulate`]
//! (inputs, time stepping, events) → [`trajectory::Trajectory`] (named columns with units).
//! The physics lives in [`chain`] (kinematics), [`dynamics`] (equations of motion),
//! [`forces`] and [`tyre`] (tyre forces), [`loads`] (normal loads), [`drive`] (wheel spin,
//! traction and brakes) and [`integrate`].

/// The friction of the dry sealed road the PBS, EU and ISO tests assume (Swedish PBS
/// proposal, OpenPBS "high friction"), and the road every tyre's `friction_coefficient` is
/// stated on \[-\]. A run on a road of friction μ scales every tyre's grip by μ / 0.8.
pub const DRY_ROAD_FRICTION: f64 = 0.8;

/// The road frictions a run may be given \[-\]: from glare ice to three times the dry road.
pub const ROAD_FRICTION_RANGE: (f64, f64) = (0.01, 2.4);

pub mod abs;
pub mod aero;
pub mod chain;
pub mod drive;
pub mod driver;
pub mod dynamics;
pub mod forces;
pub mod integrate;
pub mod kinematics;
pub mod lane_dual;
pub mod lanes;
pub mod linear;
pub mod loads;
pub mod manoeuvre;
pub mod measure;
pub mod number;
pub mod powertrain;
pub mod road;
pub mod roll;
pub mod roughness;
pub mod sample;
pub mod scalar;
pub mod scene;
pub mod sim;
pub mod simulator;
pub mod stability;
pub mod sweep;
pub mod tilt;
pub mod trajectory;
pub mod tyre;
pub mod vehicle;
pub mod wheel_slip;
