//! The readers of the `roadtrain` command line's inputs, as a library for its binary, its
//! tests and the fuzz targets: input specs and tables ([`spec`]) and text files ([`text`]);
//! and the layout check of the drawings ([`svg_check`]).

pub mod spec;
pub mod svg_check;
pub mod text;
