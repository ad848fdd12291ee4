//! `modelDescription.xml` of an FMU, FMI 2.0 or 3.0, Co-Simulation, Model Exchange or both,
//! from the variables of its vehicle: SI units with their definitions, causality, variability,
//! start values and a description on every variable; for Model Exchange the continuous
//! states with their derivatives and the event indicators.

use std::fmt::Write;

use crate::variables::{unit, Causality, Kind, Part, Variable};

/// The FMI versions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

/// The interfaces an FMU offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Interfaces {
    /// Co-Simulation.
    pub co_simulation: bool,
    /// Model Exchange.
    pub model_exchange: bool,
}

/// What the description says of the FMU besides its variables.
#[derive(Debug, Clone, Copy)]
pub struct Header<'a> {
    /// FMI version.
    pub version: Version,
    /// The interfaces.
    pub interfaces: Interfaces,
    /// The vehicle's name.
    pub model_name: &'a str,
    /// The vehicle's description (and the packed manoeuvre's).
    pub model_description: &'a str,
    /// FMI 2 GUID, FMI 3 instantiation token.
    pub token: &'a str,
    /// Generation date and time, ISO 8601.
    pub date: &'a str,
    /// The default experiment's stop time \[s\].
    pub stop_time: f64,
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

/// The description of the FMU `h` says, with variables `vars` (the locals of Model Exchange
/// only where it offers it).
pub fn model_description(h: &Header, vars: &[Variable]) -> String {
    let me = h.interfaces.model_exchange;
    let vars: Vec<Variable> = vars
        .iter()
        .filter(|v| me || v.causality != Causality::Local)
        .cloned()
        .collect();
    let indicators = vars
        .iter()
        .filter(|v| matches!(v.part, Part::Indicator(_)))
        .count();
    let version = h.version;
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let tool = format!("roadtrain {}", env!("CARGO_PKG_VERSION"));
    let (fmi, token_attr) = match version {
        Version::Fmi2 => ("2.0", "guid"),
        Version::Fmi3 => ("3.0", "instantiationToken"),
    };
    let _ = writeln!(
        s,
        r#"<fmiModelDescription fmiVersion="{fmi}" modelName="{}" {token_attr}="{}" description="{}" generationTool="{tool}" generationDateAndTime="{}" variableNamingConvention="flat"{}>"#,
        esc(h.model_name),
        h.token,
        esc(h.model_description),
        h.date,
        if version == Version::Fmi2 {
            format!(r#" numberOfEventIndicators="{indicators}""#)
        } else {
            String::new()
        }
    );
    match version {
        Version::Fmi2 => {
            if me {
                let _ = writeln!(
                    s,
                    r#"  <ModelExchange modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="true"/>"#
                );
            }
            if h.interfaces.co_simulation {
                let _ = writeln!(
                    s,
                    r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" needsExecutionTool="false"/>"#
                );
            }
        }
        Version::Fmi3 => {
            if me {
                let _ = writeln!(
                    s,
                    r#"  <ModelExchange modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="true" providesAdjointDerivatives="false" needsCompletedIntegratorStep="true" providesEvaluateDiscreteStates="false"/>"#
                );
            }
            if h.interfaces.co_simulation {
                let _ = writeln!(
                    s,
                    r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canBeInstantiatedOnlyOncePerProcess="false" needsExecutionTool="false" hasEventMode="false" providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false"/>"#
                );
            }
        }
    }
    unit_definitions(&mut s, version, &vars);
    s.push_str("  <LogCategories>\n");
    for (name, what) in LOG_CATEGORIES {
        let _ = writeln!(
            s,
            r#"    <Category name="{name}" description="{}"/>"#,
            esc(what)
        );
    }
    s.push_str("  </LogCategories>\n");
    let _ = writeln!(
        s,
        r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="0.01"/>"#,
        number(h.stop_time)
    );
    s.push_str("  <ModelVariables>\n");
    for v in &vars {
        model_variable(&mut s, version, v, &vars);
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    model_structure(&mut s, version, &vars);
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

/// One variable of `vars`: its causality, variability, initial, unit and start,
/// as FMI 2 or 3 write it; a derivative names its state (FMI 2 by index, FMI 3 by value
/// reference).
fn model_variable(s: &mut String, version: Version, v: &Variable, vars: &[Variable]) {
    let causality = match v.causality {
        Causality::Independent => "independent",
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    };
    let derivative = match v.part {
        Part::Derivative(i) => {
            vars.iter()
                .position(|x| x.part == Part::State(i))
                .map(|j| match version {
                    Version::Fmi2 => format!(r#" derivative="{}""#, j + 1),
                    Version::Fmi3 => format!(r#" derivative="{}""#, vars[j].vr),
                })
        }
        _ => None,
    }
    .unwrap_or_default();
    let variability = match (v.causality, v.kind) {
        (Causality::Parameter, _) => "fixed",
        (_, Kind::Boolean | Kind::Integer) => "discrete",
        _ => "continuous",
    };
    let initial = match v.causality {
        Causality::Parameter => r#" initial="exact""#,
        Causality::Output | Causality::Local => r#" initial="calculated""#,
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
                Kind::Real => format!("<Real{unit_attr}{start_attr}{derivative}/>"),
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
                r#"    <{tag} name="{}" valueReference="{}" description="{desc}" causality="{causality}" variability="{variability}"{initial}{unit_attr}{start_attr}{derivative}/>"#,
                esc(&v.name),
                v.vr
            );
        }
    }
}

/// The outputs, the state derivatives (Model Exchange) and the initial unknowns: every
/// output, state and derivative (all calculated at initialisation); in FMI 3 the event
/// indicators too.
fn model_structure(s: &mut String, version: Version, vars: &[Variable]) {
    let of = |keep: &dyn Fn(&Variable) -> bool| -> Vec<(usize, &Variable)> {
        vars.iter().enumerate().filter(|(_, v)| keep(v)).collect()
    };
    let outputs = of(&|v| v.causality == Causality::Output);
    let derivatives = of(&|v| matches!(v.part, Part::Derivative(_)));
    let initial = of(&|v| {
        v.causality == Causality::Output || matches!(v.part, Part::State(_) | Part::Derivative(_))
    });
    let indicators = of(&|v| matches!(v.part, Part::Indicator(_)));
    match version {
        Version::Fmi2 => {
            for (tag, list) in [
                ("Outputs", &outputs),
                ("Derivatives", &derivatives),
                ("InitialUnknowns", &initial),
            ] {
                if tag != "Outputs" && list.is_empty() {
                    continue;
                }
                let _ = writeln!(s, "    <{tag}>");
                for (k, _) in list.iter() {
                    let _ = writeln!(s, r#"      <Unknown index="{}"/>"#, k + 1);
                }
                let _ = writeln!(s, "    </{tag}>");
            }
        }
        Version::Fmi3 => {
            for (tag, list) in [
                ("Output", &outputs),
                ("ContinuousStateDerivative", &derivatives),
                ("InitialUnknown", &initial),
                ("EventIndicator", &indicators),
            ] {
                for (_, v) in list.iter() {
                    let _ = writeln!(s, r#"    <{tag} valueReference="{}"/>"#, v.vr);
                }
            }
        }
    }
}
