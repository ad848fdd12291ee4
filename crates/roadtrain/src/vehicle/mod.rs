//! The vehicle: a combination of N ≥ 1 rigid units joined by yaw hinges (docs/model.md, Frames and state).
//!
//! [`spec`] is the file format; [`Combination`] ([`combination`]) is the validated,
//! simulation-ready form in which every station is relative to its unit's centre of gravity,
//! x forward, y left (docs/model.md, the paper's letters). [`load`] reads and validates TOML
//! ([`error`]: what it reports); [`presets`] are the shipped files; [`edit`] sets fields of a
//! file by key.

pub mod combination;
pub mod edit;
pub mod error;
pub mod load;
pub mod presets;
pub mod spec;

pub use combination::*;
pub use error::{VehicleError, VehicleErrors};
pub use load::{from_toml, from_toml_with, TyreSource};
pub use spec::{CouplingKind, Differential, SteeringKind, TyreLayout, VehicleSpec};
