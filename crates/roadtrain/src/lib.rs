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

pub mod abs;
pub mod aero;
pub mod chain;
pub mod drive;
pub mod driver;
pub mod dynamics;
pub mod forces;
pub mod integrate;
pub mod kinematics;
pub mod linear;
pub mod loads;
pub mod manoeuvre;
pub mod measure;
pub mod number;
pub mod powertrain;
pub mod road;
pub mod sample;
pub mod scalar;
pub mod scene;
pub mod sim;
pub mod simulator;
pub mod stability;
pub mod sweep;
pub mod trajectory;
pub mod tyre;
pub mod vehicle;
