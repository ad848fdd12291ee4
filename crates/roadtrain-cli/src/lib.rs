//! The readers of the `roadtrain` command line's inputs, as a library for its binary, its
//! tests, the Python package and the fuzz targets: input specs and tables ([`spec`]); text
//! files ([`text`], from the report library).

pub mod spec;
pub use roadtrain_report::text;
