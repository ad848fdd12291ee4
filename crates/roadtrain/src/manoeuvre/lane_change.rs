//! Single lane changes at speed (docs/standards.md).

use std::f64::consts::TAU;

use super::{
    calibrated, following, open_loop, positive, settings, End, Manoeuvre, ManoeuvreError, Param,
    Run, Values,
};
use crate::driver::{Path, ReferencePoint, SteerInput};
use crate::loads::GRAVITY;
use crate::vehicle::Combination;

/// PBS / SAE J2179 lane change: the steer axle follows a path whose lateral acceleration is
/// one sine period.
pub const PBS_LANE_CHANGE: Manoeuvre = Manoeuvre {
    name: "pbs-lane-change",
    summary: "PBS / SAE J2179 single lane change: the steer-axle centre follows a path of one sine period of lateral acceleration, 0.15 g at 0.4 Hz, at 88 km/h (offset 1.464 m; RA, HSTO)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 88.0, doc: "speed (SAE J2179 / PBS [M])" },
        Param { key: "ay_g", unit: "g", default: 0.15, doc: "amplitude of the path's lateral acceleration (PBS [M])" },
        Param { key: "frequency_hz", unit: "Hz", default: 0.4, doc: "frequency of the sine (PBS [M])" },
        Param { key: "lead_s", unit: "s", default: 2.0, doc: "straight running before the lane change" },
        Param { key: "settle_s", unit: "s", default: 8.0, doc: "straight running after it" },
    ],
    end: End::EndTime,
    build: pbs_lane_change,
};

fn pbs_lane_change(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let a = v.get("direction") * positive(name, v, "ay_g")? * GRAVITY;
    let f = positive(name, v, "frequency_hz")?;
    let lead = v.get("lead_s").max(0.0);
    let settle = v.get("settle_s").max(0.0);
    // κ(s) = (A/u²) sin(2π f s/u) over one period: at speed u along it the lateral
    // acceleration is A sin(2π f t), and the offset A/(2π f²).
    let mut b = Path::builder(0.0, 0.0, 0.0);
    b.straight(lead * speed)
        .curve(speed / f, |s| {
            a / (speed * speed) * (TAU * f * s / speed).sin()
        })
        .straight((settle + 2.0) * speed);
    let duration = lead + 1.0 / f + settle;
    Ok(Run {
        inputs: following(c, name, b.build(), ReferencePoint::SteerAxleCentre, speed)?,
        settings: settings(duration, v),
    })
}

/// ISO 14791 open-loop single lane change.
pub const ISO14791_LANE_CHANGE: Manoeuvre = Manoeuvre {
    name: "iso14791-lane-change",
    summary: "ISO 14791 single lane change, open loop: one period of sine steer at 0.4 Hz and 80 km/h, amplitude set so the first unit's lateral acceleration peaks at 2 m/s² (RWA)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 80.0, doc: "speed (ISO 14791 [M]; Swedish HCT)" },
        Param { key: "frequency_hz", unit: "Hz", default: 0.4, doc: "steer frequency (ISO 14791 [M])" },
        Param { key: "ay_first_m_s2", unit: "m/s²", default: 2.0, doc: "peak lateral acceleration of the first unit the amplitude is set for (ISO 14791 [M])" },
        Param { key: "amplitude_deg", unit: "°", default: 0.0, doc: "road-wheel amplitude; 0: found by two runs so the first unit peaks at ay_first_m_s2" },
        Param { key: "start_s", unit: "s", default: 1.0, doc: "start of the sine" },
        Param { key: "settle_s", unit: "s", default: 8.0, doc: "running after it" },
    ],
    end: End::EndTime,
    build: iso_lane_change,
};

fn iso_lane_change(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let f = positive(name, v, "frequency_hz")?;
    let start = v.get("start_s").max(0.0);
    let duration = start + 1.0 / f + v.get("settle_s").max(0.0);
    let make = |amplitude: f64| -> Result<Run, ManoeuvreError> {
        let steer = SteerInput::SingleSine {
            amplitude,
            frequency: f,
            start,
        };
        Ok(Run {
            inputs: open_loop(c, name, steer, speed)?,
            settings: settings(duration, v),
        })
    };
    let target = positive(name, v, "ay_first_m_s2")?;
    calibrated(
        c,
        v,
        v.get("amplitude_deg"),
        target,
        0.5f64.to_radians(),
        make,
        |t| crate::measure::peak(t, "unit0_ay_m_s2"),
    )
}
