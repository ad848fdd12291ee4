//! The readers of the `roadtrain` command line's inputs, as a library for its binary, its
//! tests and the fuzz targets: input specs and tables ([`spec`]) and text files ([`text`]).

pub mod spec;
pub mod text;
