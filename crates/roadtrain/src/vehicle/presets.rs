//! The shipped vehicle files (`presets/*.toml` at the workspace root), embedded in the binary.

use super::{from_toml, Combination, VehicleErrors};

/// A shipped preset: name, one-line summary, TOML text, documented static axle loads.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// Name used on the command line.
    pub name: &'static str,
    /// One line for `roadtrain presets`.
    pub summary: &'static str,
    /// The vehicle file.
    pub toml: &'static str,
    /// The static axle loads its header documents, per unit, front axle first \[t\] (to
    /// 0.01 t).
    pub axle_loads_t: &'static [&'static [f64]],
}

/// The default vehicle everywhere: the paper's layout.
pub const DEFAULT: &str = "ems-truck-dolly-semitrailer";

/// Every preset, the default first.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "ems-truck-dolly-semitrailer",
        summary: "EMS 25.25 m / 60 t: 6x2 truck + 2-axle dolly + 3-axle semitrailer (the paper's layout)",
        toml: include_str!("../../../../presets/ems-truck-dolly-semitrailer.toml"),
        axle_loads_t: &[&[7.5, 11.0, 6.5], &[6.5, 6.5], &[7.33, 7.33, 7.33]],
    },
    Preset {
        name: "ems-steered-semitrailer-axle",
        summary: "the EMS with its semitrailer's rear axle command-steered by the dolly–semitrailer angle (the paper's θ2)",
        toml: include_str!("../../../../presets/ems-steered-semitrailer-axle.toml"),
        axle_loads_t: &[&[7.5, 11.0, 6.5], &[6.5, 6.5], &[7.33, 7.33, 7.33]],
    },
    Preset {
        name: "ems-steered-dolly",
        summary: "the EMS with both dolly axles command-steered by the drawbar angle",
        toml: include_str!("../../../../presets/ems-steered-dolly.toml"),
        axle_loads_t: &[&[7.5, 11.0, 6.5], &[6.5, 6.5], &[7.33, 7.33, 7.33]],
    },
    Preset {
        name: "tractor-semitrailer",
        summary: "4x2 tractor + 13.6 m 3-axle semitrailer, 40 t",
        toml: include_str!("../../../../presets/tractor-semitrailer.toml"),
        axle_loads_t: &[&[6.08, 11.92], &[7.33, 7.33, 7.33]],
    },
    Preset {
        name: "tractor-semitrailer-self-steering",
        summary: "the 4x2 tractor–semitrailer with a self-steering (castor) rear semitrailer axle",
        toml: include_str!("../../../../presets/tractor-semitrailer-self-steering.toml"),
        axle_loads_t: &[&[6.08, 11.92], &[7.33, 7.33, 7.33]],
    },
    Preset {
        name: "tractor-semitrailer-6x2",
        summary: "6x2 tractor + 13.6 m 3-axle semitrailer, 40.9 t",
        toml: include_str!("../../../../presets/tractor-semitrailer-6x2.toml"),
        axle_loads_t: &[&[5.96, 7.83, 5.11], &[7.33, 7.33, 7.33]],
    },
    Preset {
        name: "a-double",
        summary: "A-double (OpenPBS Adouble6x4): 6x4 tractor + semitrailer + dolly + semitrailer, 79.9 t",
        toml: include_str!("../../../../presets/a-double.toml"),
        axle_loads_t: &[&[7.32, 8.5, 8.5], &[6.21, 6.21, 6.21], &[10.04, 6.54], &[6.8, 6.8, 6.8]],
    },
    Preset {
        name: "b-double",
        summary: "B-double: 6x4 tractor + link trailer + semitrailer, 62.5 t",
        toml: include_str!("../../../../presets/b-double.toml"),
        axle_loads_t: &[&[6.19, 5.26, 5.26], &[7.61, 7.61, 7.61], &[7.65, 7.65, 7.65]],
    },
    Preset {
        name: "truck-centre-axle-trailer",
        summary: "6x2 truck + centre-axle trailer (rigid drawbar), 43 t",
        toml: include_str!("../../../../presets/truck-centre-axle-trailer.toml"),
        axle_loads_t: &[&[7.21, 11.5, 6.79], &[8.75, 8.75]],
    },
    Preset {
        name: "truck-full-trailer",
        summary: "6x2 truck + full trailer (drawbar dolly with turntable), 47.5 t",
        toml: include_str!("../../../../presets/truck-full-trailer.toml"),
        axle_loads_t: &[&[7.5, 11.0, 6.5], &[5.18, 5.18], &[6.07, 6.07]],
    },
    Preset {
        name: "nordic-truck-dolly-semitrailer",
        summary: "Nordic 6x2 truck + dolly + semitrailer (OpenPBS NordicCombination), 63 t, 23.55 m",
        toml: include_str!("../../../../presets/nordic-truck-dolly-semitrailer.toml"),
        axle_loads_t: &[&[7.5, 9.25, 9.25], &[10.04, 6.54], &[6.8, 6.8, 6.8]],
    },
    Preset {
        name: "ghandriz-a-double",
        summary: "single-track model of Ghandriz et al. 2020 (their code's defaults): A-double, 60.25 t, lumped linear tyres",
        toml: include_str!("../../../../presets/ghandriz-a-double.toml"),
        axle_loads_t: &[&[7.02, 9.77], &[15.85], &[5.44, 5.44], &[16.72]],
    },
    Preset {
        name: "ghandriz-a-double-two-track",
        summary: "the Ghandriz et al. 2020 A-double as a two-track model with load transfer, relaxation and friction-limited linear tyres",
        toml: include_str!("../../../../presets/ghandriz-a-double-two-track.toml"),
        axle_loads_t: &[&[7.18, 10.41], &[14.66], &[6.68, 4.64], &[16.68]],
    },
    Preset {
        name: "seed-fixture",
        summary: "the parameter set of the equation-of-motion fixtures (crates/roadtrain/tests/data/eom-fixtures.json): tractor + dolly + semitrailer",
        toml: include_str!("../../../../presets/seed-fixture.toml"),
        axle_loads_t: &[],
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
