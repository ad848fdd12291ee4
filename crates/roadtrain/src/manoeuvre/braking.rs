//! Braking: straight, and in a turn (the combination's directional behaviour under braking).

use super::{
    following, open_loop, positive, settings, switch, End, Manoeuvre, ManoeuvreError, Param, Run,
    Values,
};
use crate::drive::{BrakeApplication, BrakeLevel, BrakeUnits};
use crate::driver::{Path, ReferencePoint, SteerInput};
use crate::loads::GRAVITY;
use crate::sim::Settings;
use crate::vehicle::Combination;

/// Straight-line braking to a stop.
pub const STRAIGHT_BRAKING: Manoeuvre = Manoeuvre {
    name: "straight-braking",
    summary: "straight-line braking: from 80 km/h, every braked wheel at a load-proportional 0.5 g demand, ramped in 0.3 s, to a stop (stopping distance, wheel lock, load transfer)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 80.0, doc: "initial speed" },
        Param { key: "decel_g", unit: "g", default: 0.5, doc: "brake demand as a deceleration" },
        Param { key: "ramp_s", unit: "s", default: 0.3, doc: "brake rise time" },
        Param { key: "start_s", unit: "s", default: 1.0, doc: "brake application time" },
        ABS,
    ],
    end: End::Standstill,
    build: straight_braking,
};

/// Whether the run brakes with ABS.
const ABS: Param = Param {
    key: "abs",
    unit: "-",
    default: 0.0,
    doc: "1: anti-lock braking on the axles fitted with it; 0: braked wheels may lock (the worst case)",
};

/// The run's settings, with ABS as `abs` asks.
fn braking_settings(duration: f64, v: &Values, name: &str) -> Result<Settings, ManoeuvreError> {
    let mut s = settings(duration, v);
    s.abs = switch(name, v, "abs", "off", "on")?;
    Ok(s)
}

fn brake(v: &Values, name: &str) -> Result<BrakeApplication, ManoeuvreError> {
    Ok(BrakeApplication {
        units: BrakeUnits::All,
        axle: None,
        side: None,
        level: BrakeLevel::Deceleration(positive(name, v, "decel_g")? * GRAVITY),
        start: v.get("start_s").max(0.0),
        ramp: v.get("ramp_s").max(0.0),
    })
}

/// Long enough to stop from `speed` \[m/s\] at a third of the demand `decel_g` \[g\] or at
/// 0.1 g on a slippery road, whichever is longer, and 2 s more \[s\] (the run ends at the
/// standstill).
fn stopping_time(speed: f64, decel_g: f64) -> f64 {
    speed / (GRAVITY * (decel_g / 3.0).min(0.1)) + 2.0
}

fn straight_braking(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let mut inputs = open_loop(c, name, SteerInput::Constant { angle: 0.0 }, speed)?;
    inputs.brakes.push(brake(v, name)?);
    let duration = v.get("start_s").max(0.0) + stopping_time(speed, v.get("decel_g"));
    Ok(Run {
        inputs,
        settings: braking_settings(duration, v, name)?,
        prescribed: None,
    })
}

/// Braking while the driver holds a curve.
pub const BRAKE_IN_TURN: Manoeuvre = Manoeuvre {
    name: "brake-in-turn",
    summary: "brake in a turn: the steer-axle centre on R = 150 m at 60 km/h (1.9 m/s²), then every braked wheel at 0.3 g while the driver holds the curve, to a stop",
    params: &[
        Param { key: "radius_m", unit: "m", default: 150.0, doc: "radius of the steer axle's path" },
        Param { key: "speed_kmh", unit: "km/h", default: 60.0, doc: "initial speed" },
        Param { key: "decel_g", unit: "g", default: 0.3, doc: "brake demand as a deceleration" },
        Param { key: "ramp_s", unit: "s", default: 0.3, doc: "brake rise time" },
        Param { key: "start_s", unit: "s", default: 6.0, doc: "brake application time (after the combination has settled on the curve)" },
        ABS,
    ],
    end: End::Standstill,
    build: brake_in_turn,
};

fn brake_in_turn(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let radius = positive(name, v, "radius_m")?;
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let start = v.get("start_s").max(0.0);
    let entry = 10.0;
    let arc = speed * (start + stopping_time(speed, v.get("decel_g")) + 5.0);
    let mut b = Path::builder(0.0, 0.0, 0.0);
    b.straight(entry)
        .arc(radius, v.get("direction") * arc / radius);
    let mut inputs = following(c, name, b.build(), ReferencePoint::SteerAxleCentre, speed)?;
    inputs.brakes.push(brake(v, name)?);
    let duration = start + stopping_time(speed, v.get("decel_g"));
    Ok(Run {
        inputs,
        settings: braking_settings(duration, v, name)?,
        prescribed: None,
    })
}
