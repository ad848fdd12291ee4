//! Reading a vehicle file: TOML → [`VehicleSpec`](crate::vehicle::VehicleSpec) (`parse`) →
//! validation (`validate`, one validator per part: the file's structure, axles and tyres, the
//! powertrain, physical plausibility) → [`Combination`] (`build`).
//!
//! Every broken rule is reported, all at once, as `file:line: path = value: rule`, where the
//! line is that of the offending key in the file (found from the parser's spans).

// Input-driven code: the builder indexes only vectors it sized from the validated file; the
// loader is fuzzed (fuzz/fuzz_targets/vehicle_loader.rs) and mutation-tested
// (tests/campaign.rs).

mod axle;
mod build;
mod checker;
mod parse;
mod plausibility;
mod powertrain;
mod validate;

use build::build;
use checker::Checker;
use parse::{line_col, parse};
use plausibility::validate_plausibility;
use validate::validate;

use crate::vehicle::combination::Combination;
use crate::vehicle::error::{VehicleError, VehicleErrors};

/// Parses, validates and builds a combination from TOML text. `file` names the source in
/// messages. Tyre files are looked up among the shipped tyres ([`crate::vehicle::presets::tyre_file`]).
pub fn from_toml(src: &str, file: &str) -> Result<Combination, VehicleErrors> {
    from_toml_with(src, file, &|name| {
        crate::vehicle::presets::tyre_file(name)
            .map(str::to_string)
            .ok_or_else(|| format!("no shipped tyre file `{name}`"))
    })
}

/// Reads tyre property files named in a vehicle file: the text, or why it cannot be read.
pub type TyreSource<'a> = &'a dyn Fn(&str) -> Result<String, String>;

/// As [`from_toml`], with `tyres` supplying the text of each `.tir` file named.
pub fn from_toml_with(
    src: &str,
    file: &str,
    tyres: TyreSource,
) -> Result<Combination, VehicleErrors> {
    // A byte-order mark is not part of the text; a NUL byte means it is not text at all.
    let src = src.strip_prefix('\u{feff}').unwrap_or(src);
    if let Some(at) = src.find('\0') {
        return Err(VehicleErrors(vec![VehicleError {
            file: file.to_string(),
            line: Some(line_col(src, at).0),
            column: None,
            path: String::new(),
            message: format!("a NUL byte at byte {at}: this is not a text file"),
        }]));
    }
    let spec = parse(src, file)?;
    let mut ctx = Checker {
        file,
        src,
        errors: Vec::new(),
        warnings: Vec::new(),
        idealised: spec.idealised,
    };
    validate(&spec, &mut ctx);
    validate_plausibility(&spec, &mut ctx);
    if !ctx.errors.is_empty() {
        return Err(VehicleErrors(ctx.errors));
    }
    let mut c = build(spec, tyres, &mut ctx).map_err(|()| VehicleErrors(ctx.errors.clone()))?;
    c.warnings = ctx.warnings;
    Ok(c)
}
