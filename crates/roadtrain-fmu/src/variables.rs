//! The FMU's variables, the same for FMI 2.0 and 3.0: value reference, name, causality, type,
//! unit, start value and description. Inputs are the stepping simulator's channels (plus a
//! Boolean per actively steerable axle that switches its angle input on); outputs its output
//! columns; parameters the simulator's settings; two discrete outputs tell whether the run
//! has ended and how many events it has had. For Model Exchange, the continuous states,
//! their derivatives and the event indicators are local variables.

use roadtrain::sim::{Method, Settings};
use roadtrain::simulator::Simulator;

/// Value reference of the independent variable `time`.
pub const VR_TIME: u32 = 0;
/// Value reference of the parameter `initial_speed_m_s`.
pub const VR_INITIAL_SPEED: u32 = 1;
/// Value reference of the parameter `mu_scale`.
pub const VR_MU_SCALE: u32 = 2;
/// Value reference of the parameter `jackknife_limit_rad`.
pub const VR_JACKKNIFE: u32 = 3;
/// Value reference of the parameter `relative_tolerance`.
pub const VR_TOLERANCE: u32 = 4;
/// Value reference of the parameter `abs`.
pub const VR_ABS: u32 = 5;
/// Value reference of the parameter `grade_pct`.
pub const VR_GRADE: u32 = 6;
/// Value reference of the parameter `cross_slope_pct`.
pub const VR_CROSS_SLOPE: u32 = 7;
/// Value reference of the parameter `quasi_static_wheels`.
pub const VR_WHEELS: u32 = 8;
/// Value reference of the discrete output `run_ended`.
pub const VR_RUN_ENDED: u32 = 50;
/// Value reference of the discrete output `event_count`.
pub const VR_EVENT_COUNT: u32 = 51;
/// First value reference of the inputs.
pub const VR_INPUTS: u32 = 1000;
/// First value reference of the outputs.
pub const VR_OUTPUTS: u32 = 100_000;

/// First value reference of the continuous states (Model Exchange).
pub const VR_STATES: u32 = 200_000;
/// First value reference of the states' derivatives.
pub const VR_DERIVATIVES: u32 = 300_000;
/// First value reference of the event indicators.
pub const VR_INDICATORS: u32 = 400_000;

/// Parameter defaults.
pub const DEFAULT_INITIAL_SPEED: f64 = 80.0 / 3.6;

/// Variable types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A real number (FMI 2 `Real`, FMI 3 `Float64`).
    Real,
    /// A Boolean.
    Boolean,
    /// An integer (FMI 2 `Integer`, FMI 3 `Int32`).
    Integer,
}

/// Causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// The independent variable, time.
    Independent,
    /// A parameter, fixed after initialisation.
    Parameter,
    /// An input, held between communication points.
    Input,
    /// An output.
    Output,
    /// A local variable: a continuous state, a derivative or an event indicator.
    Local,
}

/// What a local variable of Model Exchange is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Not one (time, parameters, inputs, outputs).
    None,
    /// Continuous state i.
    State(usize),
    /// The derivative of continuous state i.
    Derivative(usize),
    /// Event indicator k.
    Indicator(usize),
}

/// What an input variable acts on.
#[derive(Debug, Clone, PartialEq)]
pub enum Acts {
    /// The simulator's channel of this name.
    Channel(String),
    /// The target speed, negative meaning "hold the initial speed".
    TargetSpeed,
    /// The backing speed: > 0 backs up at it, overriding the target speed.
    ReverseSpeed,
    /// The speed controller's switch.
    SpeedControllerOn,
    /// Whether the angle input of the channel of this name acts: a steerable axle's, or the
    /// driver's with a packed manoeuvre (whose own driver steers otherwise).
    Override(String),
    /// Nothing (time, parameters, outputs).
    None,
}

/// One variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Value reference.
    pub vr: u32,
    /// Name.
    pub name: String,
    /// Causality.
    pub causality: Causality,
    /// Type.
    pub kind: Kind,
    /// SI unit as the CSV writes it (`-` for none).
    pub unit: &'static str,
    /// Start value (inputs, parameters).
    pub start: Option<f64>,
    /// Description.
    pub description: String,
    /// For an output, its index among the simulator's output columns.
    pub column: Option<usize>,
    /// What it acts on (inputs).
    pub acts: Acts,
    /// What it is in Model Exchange (states, derivatives, indicators).
    pub part: Part,
}

/// The output columns the FMU leaves out: time is the independent variable, and the applied
/// road-wheel angle `steer_rad` is the input of that name.
fn left_out(name: &str) -> bool {
    name == "t_s" || name == "steer_rad"
}

/// The variables of a simulator's vehicle: time, the parameters and the run's state, then
/// the input channels, the output columns, and the local variables of Model Exchange. With a
/// packed manoeuvre, the parameters it sets (speed, friction, road) are left out and its
/// `settings` give the others their defaults (jackknife limit, tolerance, ABS).
pub fn variables(sim: &Simulator, settings: Option<&Settings>) -> Vec<Variable> {
    let manoeuvre = settings.is_some();
    let mut v = vec![
        fixed(
            VR_TIME,
            "time",
            Causality::Independent,
            Kind::Real,
            "s",
            None,
            "simulation time",
        ),
        fixed(
            VR_INITIAL_SPEED,
            "initial_speed_m_s",
            Causality::Parameter,
            Kind::Real,
            "m/s",
            Some(DEFAULT_INITIAL_SPEED),
            "forward speed at the start, straight running; the speed controller holds it unless target_speed_m_s says otherwise",
        ),
        fixed(
            VR_MU_SCALE,
            "mu_scale",
            Causality::Parameter,
            Kind::Real,
            "-",
            Some(1.0),
            "the road's friction over the dry road's (road friction = 0.8 × mu_scale; 1: the dry road, μ 0.8); each wheel's mu_scale input multiplies it",
        ),
        fixed(
            VR_JACKKNIFE,
            "jackknife_limit_rad",
            Causality::Parameter,
            Kind::Real,
            "rad",
            Some(std::f64::consts::FRAC_PI_2),
            "articulation angle that ends the run as a jackknife or trailer swing",
        ),
        fixed(
            VR_TOLERANCE,
            "relative_tolerance",
            Causality::Parameter,
            Kind::Real,
            "-",
            Some(1e-6),
            "relative error tolerance of the adaptive integrator (Dormand–Prince; with a packed manoeuvre, its own method), the absolute one 1/100 of it; co-simulation only: in model exchange the host's solver integrates",
        ),
        fixed(
            VR_ABS,
            "abs",
            Causality::Parameter,
            Kind::Boolean,
            "-",
            Some(0.0),
            "anti-lock braking on the axles fitted with it (the vehicle file's abs); false: braked wheels may lock",
        ),
        fixed(
            VR_GRADE,
            "grade_pct",
            Causality::Parameter,
            Kind::Real,
            "%",
            Some(0.0),
            "road grade along the world x-axis, rising positive (uniform)",
        ),
        fixed(
            VR_CROSS_SLOPE,
            "cross_slope_pct",
            Causality::Parameter,
            Kind::Real,
            "%",
            Some(0.0),
            "road cross-slope, falling to the right positive (uniform)",
        ),
        fixed(
            VR_WHEELS,
            "quasi_static_wheels",
            Causality::Parameter,
            Kind::Boolean,
            "-",
            Some(0.0),
            "true: quasi-static wheels (no spin; each hub's slip from its torque balance, for speed); false: the vehicle file's wheels (spinning by default); refused where the run needs spin (ABS, a locking brake)",
        ),
        fixed(
            VR_RUN_ENDED,
            "run_ended",
            Causality::Output,
            Kind::Boolean,
            "-",
            None,
            "true once the run has ended (jackknife, trailer swing, stop, divergence); the logger says why and when",
        ),
        fixed(
            VR_EVENT_COUNT,
            "event_count",
            Causality::Output,
            Kind::Integer,
            "-",
            None,
            "events so far (wheel lift, tyre saturation, wheel lock and spin, the run's end); each is logged as it happens",
        ),
    ];
    if let Some(s) = settings {
        // The manoeuvre sets the speed, the road and its friction.
        v.retain(|x| ![VR_INITIAL_SPEED, VR_MU_SCALE, VR_GRADE, VR_CROSS_SLOPE].contains(&x.vr));
        let rtol = match s.method {
            Method::DormandPrince { rtol, .. }
            | Method::Rosenbrock { rtol, .. }
            | Method::Auto { rtol, .. } => Some(rtol),
            Method::Rk4 { .. } => None,
        };
        for x in &mut v {
            match x.vr {
                VR_JACKKNIFE => x.start = Some(s.jackknife_limit),
                VR_ABS => x.start = Some(f64::from(u8::from(s.abs))),
                VR_WHEELS => {
                    let quasi = s.wheels == Some(roadtrain::vehicle::spec::WheelModel::QuasiStatic);
                    x.start = Some(f64::from(u8::from(quasi)));
                }
                VR_TOLERANCE => x.start = rtol.or(x.start),
                _ => {}
            }
        }
    }
    inputs(sim, manoeuvre, &mut v);
    outputs(sim, &mut v);
    exchange(sim, &mut v);
    v
}

/// A variable with a fixed value reference that neither reads a column nor acts on an input.
fn fixed(
    vr: u32,
    name: &str,
    causality: Causality,
    kind: Kind,
    unit: &'static str,
    start: Option<f64>,
    description: &str,
) -> Variable {
    Variable {
        vr,
        name: name.into(),
        causality,
        kind,
        unit,
        start,
        description: description.into(),
        column: None,
        acts: Acts::None,
        part: Part::None,
    }
}

/// The input channels of `sim` from [`VR_INPUTS`] on: the speed controller's switch, the
/// reversing speed before the target speed, each steerable axle's angle with its override,
/// and with a packed `manoeuvre` the driver's angle with its override.
fn inputs(sim: &Simulator, manoeuvre: bool, v: &mut Vec<Variable>) {
    let mut vr = VR_INPUTS;
    for c in sim.inputs() {
        if c.name == "steering_wheel_rad" {
            continue;
        }
        let (start, acts, description) = match c.name.as_str() {
            "steer_rad" => (0.0, Acts::Channel(c.name.clone()), "driver's road-wheel angle, positive to the left".to_string()),
            "target_speed_m_s" => (
                -1.0,
                Acts::TargetSpeed,
                "the speed controller's target forward speed of the towing unit; negative: hold initial_speed_m_s".to_string(),
            ),
            n if n.ends_with("_mu_scale") => (1.0, Acts::Channel(c.name.clone()), c.description.replace("; not set: 1", "")),
            n if n.ends_with("_torque_n_m") => (0.0, Acts::Channel(c.name.clone()), c.description.replace("; not set: 0", "")),
            _ => (0.0, Acts::Channel(c.name.clone()), c.description.clone()),
        };
        if c.name == "speed_controller_on" {
            v.push(Variable {
                vr,
                name: c.name.clone(),
                causality: Causality::Input,
                kind: Kind::Boolean,
                unit: "-",
                start: Some(1.0),
                description: "true: the speed controller drives and brakes to hold the target speed; false: only the wheel torques given drive and brake".into(),
                column: None,
                acts: Acts::SpeedControllerOn,
                part: Part::None,
            });
            vr += 1;
            continue;
        }
        if c.name == "target_speed_m_s" {
            v.push(Variable {
                vr,
                name: "reverse_speed_m_s".into(),
                causality: Causality::Input,
                kind: Kind::Real,
                unit: "m/s",
                start: Some(0.0),
                description: format!(
                    "backing speed, 0 … {:.2}: above 0 the combination stops, changes direction and backs up at it, overriding target_speed_m_s; 0: forwards as target_speed_m_s says",
                    roadtrain::simulator::MAX_REVERSE_SPEED
                ),
                column: None,
                acts: Acts::ReverseSpeed,
                part: Part::None,
            });
            vr += 1;
        }
        let is_axle = c.name.starts_with("axle_") || (manoeuvre && c.name == "steer_rad");
        v.push(Variable {
            vr,
            name: c.name.clone(),
            causality: Causality::Input,
            kind: Kind::Real,
            unit: c.unit,
            start: Some(start),
            description: if is_axle {
                format!(
                    "{}; acts while {} is true",
                    description.replace("; not set: the law", ""),
                    override_name(&c.name)
                )
            } else {
                description
            },
            column: None,
            acts,
            part: Part::None,
        });
        vr += 1;
        if is_axle {
            v.push(Variable {
                vr,
                name: override_name(&c.name),
                causality: Causality::Input,
                kind: Kind::Boolean,
                unit: "-",
                start: Some(0.0),
                description: if c.name == "steer_rad" {
                    "true: steer_rad sets the driver's road-wheel angle; false: the manoeuvre's driver steers".into()
                } else {
                    format!("true: {} sets the axle's angle (active steering); false: the vehicle file's steering law", c.name)
                },
                column: None,
                acts: Acts::Override(c.name.clone()),
                part: Part::None,
            });
            vr += 1;
        }
    }
}

/// The name of the Boolean that switches angle input `channel` on.
fn override_name(channel: &str) -> String {
    channel.replace("steer_rad", "steer_override")
}

/// The output columns of `sim` (but time and the applied steer angle), at
/// [`VR_OUTPUTS`] + their column index.
fn outputs(sim: &Simulator, v: &mut Vec<Variable>) {
    for (k, col) in sim.output_columns().iter().enumerate() {
        if left_out(&col.name) {
            continue;
        }
        v.push(Variable {
            vr: VR_OUTPUTS + k as u32,
            name: col.name.clone(),
            causality: Causality::Output,
            kind: Kind::Real,
            unit: col.unit,
            start: None,
            description: format!("as the CSV column {} [{}]", col.name, col.unit),
            column: Some(k),
            acts: Acts::None,
            part: Part::None,
        });
    }
}

/// The local variables of Model Exchange: each continuous state at [`VR_STATES`] + its
/// index, its derivative at [`VR_DERIVATIVES`] + the index, each event indicator at
/// [`VR_INDICATORS`] + its index.
fn exchange(sim: &Simulator, v: &mut Vec<Variable>) {
    let local =
        |vr: u32, name: String, unit: &'static str, description: String, part: Part| Variable {
            vr,
            name,
            causality: Causality::Local,
            kind: Kind::Real,
            unit,
            start: None,
            description,
            column: None,
            acts: Acts::None,
            part,
        };
    let states = sim.continuous_state_names();
    for (i, (name, _)) in states.iter().enumerate() {
        v.push(local(
            VR_STATES + i as u32,
            format!("state.{name}"),
            unit_of_name(name),
            format!("continuous state {i}: {name}"),
            Part::State(i),
        ));
    }
    for (i, (name, _)) in states.iter().enumerate() {
        v.push(local(
            VR_DERIVATIVES + i as u32,
            format!("der(state.{name})"),
            rate_unit(unit_of_name(name)),
            format!("time derivative of state.{name}"),
            Part::Derivative(i),
        ));
    }
    for k in 0..sim.event_indicator_count() {
        v.push(local(
            VR_INDICATORS + k as u32,
            format!("event_indicator_{k}"),
            "-",
            "event indicator (docs/cosimulation.md, Model Exchange): positive while its event has not happened".into(),
            Part::Indicator(k),
        ));
    }
}

/// The unit of a state from the unit at the end of its name.
fn unit_of_name(name: &str) -> &'static str {
    for (suffix, unit) in [
        ("_rad_s", "rad/s"),
        ("_m_s", "m/s"),
        ("_rad", "rad"),
        ("_n", "N"),
        ("_m", "m"),
    ] {
        if name.ends_with(suffix) {
            // ∫e dt of the driver is in m·s: no unit of its own here.
            if name.ends_with("_integral_m_s") {
                return "-";
            }
            return unit;
        }
    }
    "-"
}

/// The unit of a quantity's rate.
fn rate_unit(unit: &str) -> &'static str {
    match unit {
        "m" => "m/s",
        "rad" => "rad/s",
        "m/s" => "m/s²",
        "rad/s" => "rad/s²",
        _ => "-",
    }
}

/// The FMI unit name of a CSV unit (ASCII), the quantity it measures (the name of its FMI 3
/// type definition) and its SI base-unit exponents (kg, m, s, rad); `None` for a
/// dimensionless `-`.
pub fn unit(csv: &str) -> Option<(&'static str, &'static str, [i32; 4])> {
    Some(match csv {
        "s" => ("s", "Time", [0, 0, 1, 0]),
        "m" => ("m", "Length", [0, 1, 0, 0]),
        "rad" => ("rad", "Angle", [0, 0, 0, 1]),
        "rad/s" => ("rad/s", "AngularVelocity", [0, 0, -1, 1]),
        "m/s" => ("m/s", "Velocity", [0, 1, -1, 0]),
        "m/s²" => ("m/s2", "Acceleration", [0, 1, -2, 0]),
        "rad/s²" => ("rad/s2", "AngularAcceleration", [0, 0, -2, 1]),
        "N" => ("N", "Force", [1, 1, -2, 0]),
        "N·m" => ("N.m", "Torque", [1, 2, -2, 0]),
        "J" => ("J", "Energy", [1, 2, -2, 0]),
        _ => return None,
    })
}
