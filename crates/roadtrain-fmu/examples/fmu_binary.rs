//! The FMU binary again, as an example target: `cargo test` builds examples, so the import
//! test finds a freshly built binary without a release build (the FMI functions come from the
//! library, whose `#[no_mangle]` items a cdylib exports).
pub use roadtrain_fmu::fmi2::*;
pub use roadtrain_fmu::fmi3::*;
