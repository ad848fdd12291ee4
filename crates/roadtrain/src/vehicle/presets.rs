//! The shipped vehicle files (`presets/*.toml` at the workspace root), embedded in the binary.

use super::{from_toml, Combination, VehicleErrors};

/// A shipped preset: name, one-line summary, TOML text.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// Name used on the command line.
    pub name: &'static str,
    /// One line for `roadtrain presets`.
    pub summary: &'static str,
    /// The vehicle file.
    pub toml: &'static str,
}

/// The default vehicle everywhere: the paper's layout.
pub const DEFAULT: &str = "ems-truck-dolly-semitrailer";

/// Every preset, the default first.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "ems-truck-dolly-semitrailer",
        summary: "EMS 25.25 m / 60 t: 6x2 truck + 2-axle dolly + 3-axle semitrailer (the paper's layout; standards.md §4.2-4.4)",
        toml: include_str!("../../../../presets/ems-truck-dolly-semitrailer.toml"),
    },
    Preset {
        name: "seed-fixture",
        summary: "the parameter set of the equation-of-motion fixtures (model.md §6.1): tractor + dolly + semitrailer",
        toml: include_str!("../../../../presets/seed-fixture.toml"),
    },
    Preset {
        name: "tractor-semitrailer",
        summary: "4x2 tractor + 13.6 m 3-axle semitrailer, 40 t",
        toml: include_str!("../../../../presets/tractor-semitrailer.toml"),
    },
];

/// Looks a preset up by name.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// Loads and validates a preset by name.
pub fn load(name: &str) -> Option<Result<Combination, VehicleErrors>> {
    find(name).map(|p| from_toml(p.toml, &format!("presets/{}.toml", p.name)))
}

/// The shipped tyre property files (`presets/tyres/`): file name and text.
pub const TYRE_FILES: &[(&str, &str)] = &[(
    "335_65R22_5_G275MSA_95psi.tir",
    include_str!("../../../../presets/tyres/335_65R22_5_G275MSA_95psi.tir"),
)];

/// A shipped tyre file by name (a leading `tyres/` is allowed).
pub fn tyre_file(name: &str) -> Option<&'static str> {
    let name = name.strip_prefix("tyres/").unwrap_or(name);
    TYRE_FILES.iter().find(|t| t.0 == name).map(|t| t.1)
}
