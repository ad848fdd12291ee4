//! One module per subcommand: its arguments and what it does with them; the work itself is
//! in the library (`roadtrain`) and the report crate (`roadtrain-report`), where the Python
//! package reuses it.

pub mod assess;
pub mod compare;
pub mod drive;
pub mod fmu;
pub mod jackknife;
pub mod lists;
pub mod longitudinal;
pub mod road_profile;
pub mod rollover;
pub mod simulate;
pub mod stability;
pub mod sweep;
pub mod tyre;
pub mod web;
