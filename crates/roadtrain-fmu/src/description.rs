//! `modelDescription.xml` of an FMU, FMI 2.0 or 3.0 Co-Simulation, from the variables of its
//! vehicle: SI units with their definitions, causality, variability, start values and a
//! description on every variable.

use std::fmt::Write;

use crate::variables::{unit, Causality, Kind, Variable};

/// The FMI versions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

/// The model identifier: the binary's name inside the FMU.
pub const MODEL_IDENTIFIER: &str = "roadtrain";

/// The log categories the FMU writes.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logStatusError",
        "errors: bad calls, bad values, named with the rule broken",
    ),
    ("logStatusWarning", "warnings: the run ended inside a step"),
    (
        "events",
        "events as they happen: wheel lift, tyre saturation, wheel lock and spin",
    ),
    ("logAll", "everything"),
];

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn number(v: f64) -> String {
    // Shortest text that reads back to the same f64.
    let s = format!("{v:?}");
    s.trim_end_matches(".0").to_string()
}

/// The description, for `model_name` (the vehicle) with `token` (FMI 2 GUID, FMI 3
/// instantiation token), generated at `date` (ISO 8601).
pub fn model_description(
    version: Version,
    model_name: &str,
    model_description: &str,
    token: &str,
    date: &str,
    vars: &[Variable],
) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let tool = format!("roadtrain {}", env!("CARGO_PKG_VERSION"));
    let (fmi, token_attr) = match version {
        Version::Fmi2 => ("2.0", "guid"),
        Version::Fmi3 => ("3.0", "instantiationToken"),
    };
    let _ = writeln!(
        s,
        r#"<fmiModelDescription fmiVersion="{fmi}" modelName="{}" {token_attr}="{token}" description="{}" generationTool="{tool}" generationDateAndTime="{date}" variableNamingConvention="flat"{}>"#,
        esc(model_name),
        esc(model_description),
        if version == Version::Fmi2 {
            r#" numberOfEventIndicators="0""#
        } else {
            ""
        }
    );
    match version {
        Version::Fmi2 => {
            let _ = writeln!(
                s,
                r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" needsExecutionTool="false"/>"#
            );
        }
        Version::Fmi3 => {
            let _ = writeln!(
                s,
                r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canBeInstantiatedOnlyOncePerProcess="false" needsExecutionTool="false" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>"#
            );
        }
    }
    unit_definitions(&mut s, version, vars);
    s.push_str("  <LogCategories>\n");
    for (name, what) in LOG_CATEGORIES {
        let _ = writeln!(
            s,
            r#"    <Category name="{name}" description="{}"/>"#,
            esc(what)
        );
    }
    s.push_str("  </LogCategories>\n");
    s.push_str("  <DefaultExperiment startTime=\"0\" stopTime=\"10\" stepSize=\"0.01\"/>\n");
    s.push_str("  <ModelVariables>\n");
    for v in vars {
        model_variable(&mut s, version, v);
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    model_structure(&mut s, version, vars);
    s.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    s
}

/// The units the variables use, once each in order of first use, with their SI base units;
/// in FMI 3 a type per quantity that carries the unit.
fn unit_definitions(s: &mut String, version: Version, vars: &[Variable]) {
    let mut units: Vec<(&str, &str, [i32; 4])> = Vec::new();
    for v in vars {
        if let Some(u) = unit(v.unit) {
            if !units.iter().any(|x| x.0 == u.0) {
                units.push(u);
            }
        }
    }
    s.push_str("  <UnitDefinitions>\n");
    for (name, _, [kg, m, sec, rad]) in &units {
        let mut base = String::new();
        for (k, e) in [("kg", kg), ("m", m), ("s", sec), ("rad", rad)] {
            if *e != 0 {
                let _ = write!(base, r#" {k}="{e}""#);
            }
        }
        let _ = writeln!(s, r#"    <Unit name="{name}"><BaseUnit{base}/></Unit>"#);
    }
    s.push_str("  </UnitDefinitions>\n");
    // FMI 3: a type per quantity carries the unit, and the variables declare their type.
    if version == Version::Fmi3 {
        s.push_str("  <TypeDefinitions>\n");
        for (name, quantity, _) in &units {
            let _ = writeln!(
                s,
                r#"    <Float64Type name="{quantity}" quantity="{quantity}" unit="{name}"/>"#
            );
        }
        s.push_str("  </TypeDefinitions>\n");
    }
}

/// One variable: its causality, variability, initial, unit and start, as FMI 2 or 3 write it.
fn model_variable(s: &mut String, version: Version, v: &Variable) {
    let causality = match v.causality {
        Causality::Independent => "independent",
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    };
    let variability = match (v.causality, v.kind) {
        (Causality::Parameter, _) => "fixed",
        (_, Kind::Boolean | Kind::Integer) => "discrete",
        _ => "continuous",
    };
    let initial = match v.causality {
        Causality::Parameter => r#" initial="exact""#,
        Causality::Output => r#" initial="calculated""#,
        _ => "",
    };
    let unit_attr = unit(v.unit).map_or(String::new(), |u| format!(r#" unit="{}""#, u.0));
    let start = v.start.map(|x| match v.kind {
        Kind::Boolean => {
            if x != 0.0 {
                "true".to_string()
            } else {
                "false".to_string()
            }
        }
        Kind::Integer => format!("{}", x as i64),
        Kind::Real => number(x),
    });
    let start_attr = start.map_or(String::new(), |x| format!(r#" start="{x}""#));
    let desc = esc(&v.description);
    match version {
        Version::Fmi2 => {
            let element = match v.kind {
                Kind::Real => format!("<Real{unit_attr}{start_attr}/>"),
                Kind::Boolean => format!("<Boolean{start_attr}/>"),
                Kind::Integer => format!("<Integer{start_attr}/>"),
            };
            let _ = writeln!(
                s,
                r#"    <ScalarVariable name="{}" valueReference="{}" description="{desc}" causality="{causality}" variability="{variability}"{initial}>{element}</ScalarVariable>"#,
                esc(&v.name),
                v.vr
            );
        }
        Version::Fmi3 => {
            let tag = match v.kind {
                Kind::Real => "Float64",
                Kind::Boolean => "Boolean",
                Kind::Integer => "Int32",
            };
            let unit_attr = match unit(v.unit) {
                Some(u) if v.kind == Kind::Real => format!(r#" declaredType="{}""#, u.1),
                _ => String::new(),
            };
            let _ = writeln!(
                s,
                r#"    <{tag} name="{}" valueReference="{}" description="{desc}" causality="{causality}" variability="{variability}"{initial}{unit_attr}{start_attr}/>"#,
                esc(&v.name),
                v.vr
            );
        }
    }
}

/// The outputs and the initial unknowns: every output.
fn model_structure(s: &mut String, version: Version, vars: &[Variable]) {
    let outputs: Vec<(usize, &Variable)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .collect();
    match version {
        Version::Fmi2 => {
            s.push_str("    <Outputs>\n");
            for (k, _) in &outputs {
                let _ = writeln!(s, r#"      <Unknown index="{}"/>"#, k + 1);
            }
            s.push_str("    </Outputs>\n    <InitialUnknowns>\n");
            for (k, _) in &outputs {
                let _ = writeln!(s, r#"      <Unknown index="{}"/>"#, k + 1);
            }
            s.push_str("    </InitialUnknowns>\n");
        }
        Version::Fmi3 => {
            for (_, v) in &outputs {
                let _ = writeln!(s, r#"    <Output valueReference="{}"/>"#, v.vr);
            }
            for (_, v) in &outputs {
                let _ = writeln!(s, r#"    <InitialUnknown valueReference="{}"/>"#, v.vr);
            }
        }
    }
}
