//! roadtrain's outputs, in one library for the command line and the Python package, so the
//! two can never drift apart: the assessment ([`assess`]: summary.json, time histories, the
//! report of [`report`]), the linear stability study ([`stability`]), parameter sweeps and
//! sampled designs ([`sweep`]), the comparison of vehicles ([`compare`]), driving a scene
//! ([`drive`], its ranking [`drive_ranking`] and page [`drive_page`]); the drawings they
//! share ([`svg`]), a run as an animated plan ([`animation`]) and their layout check ([`svg_check`]); safe file writing ([`output`]),
//! the record of what an assessment ran on ([`record`]), tables ([`table`]), input text ([`text`]) and the vehicle's source ([`source`]);
//! the tyre inspector's table and curves ([`tyre`]).

pub mod animation;
pub mod assess;
pub mod compare;
pub mod drive;
pub mod drive_page;
pub mod drive_ranking;
pub mod output;
pub mod record;
pub mod report;
pub mod source;
pub mod stability;
pub mod svg;
pub mod svg_check;
#[cfg(unix)]
pub mod sweep;
#[cfg(unix)]
pub mod table;
pub mod text;
pub mod tyre;

pub use source::VehicleSource;

/// Called once per finished unit of work (a manoeuvre, a case): a progress bar's tick.
pub type Tick<'a> = &'a (dyn Fn() + Sync);
