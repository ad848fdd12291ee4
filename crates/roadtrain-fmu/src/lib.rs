//! roadtrain as an FMI 2.0 and 3.0 Co-Simulation unit (`docs/cosimulation.md`).
//!
//! Built as a `cdylib`, this crate is the FMU's binary: the FMI functions of both versions
//! ([`fmi2`], [`fmi3`]) over one [`instance::Instance`] each, which drives the library's
//! stepping simulator with the vehicle read from the FMU's resources. Built as an `rlib`, it
//! gives the CLI's `roadtrain fmu` the variables ([`variables`]), the modelDescription
//! ([`description`]) and the packing ([`package`]). The physics stays in `roadtrain`; this
//! crate holds only the FMI glue, and the only `unsafe` code of the project (pointer
//! arguments of a C interface).
#![allow(unsafe_code)]
#![allow(non_snake_case)]
#![allow(missing_docs)]

pub mod description;
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod package;
pub mod variables;
