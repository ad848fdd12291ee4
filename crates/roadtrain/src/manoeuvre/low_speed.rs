//! Low-speed turns (docs/standards.md): the PBS 90° turn and the EU 12.5 / 5.3 m
//! ring, driven by the path follower at walking speed.

use super::{
    following, outer, overall_length, positive, settings, End, Manoeuvre, ManoeuvreError, Param,
    Run, Values,
};
use std::f64::consts::TAU;

use crate::driver::{Path, ReferencePoint};
use crate::sim::Method;
use crate::vehicle::Combination;

/// PBS low-speed 90° turn: the outer edge of the outer steer tyre on R = 12.5 m.
pub const PBS_LOW_SPEED_TURN: Manoeuvre = Manoeuvre {
    name: "pbs-low-speed-turn",
    summary: "PBS low-speed 90° turn: outer edge of the outer steer tyre on R = 12.5 m at 5 km/h, straight in and out (NTC PBS 2008, LSSP, tail and frontal swing)",
    params: &[
        Param { key: "radius_m", unit: "m", default: 12.5, doc: "radius of the guided point's path on the arc (PBS; confirmed by a secondary source and by OpenPBS)" },
        Param { key: "turn_deg", unit: "°", default: 90.0, doc: "angle turned (PBS; confirmed by a secondary source and by OpenPBS)" },
        Param { key: "speed_kmh", unit: "km/h", default: 5.0, doc: "speed (PBS: ≤ 5 km/h [M])" },
        Param { key: "guide_body", unit: "0/1", default: 0.0, doc: "0: the outer steer tyre's outer edge follows the path (PBS [M]); 1: the first unit's outer front corner (the Swedish draft)" },
        Param { key: "entry_m", unit: "m", default: 0.0, doc: "straight before the arc; 0: the combination's length + 10 m, so the whole vehicle starts on it" },
        Param { key: "exit_m", unit: "m", default: 0.0, doc: "straight after the arc; 0: three combination lengths, for the last unit to settle" },
    ],
    end: End::EndTime,
    build: pbs_low_speed_turn,
};

fn pbs_low_speed_turn(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let side = outer(v.get("direction"));
    let reference = if v.get("guide_body") != 0.0 {
        ReferencePoint::OuterFrontCorner { side }
    } else {
        ReferencePoint::OuterSteerTyreEdge { side }
    };
    turn(c, v, name, reference, 3.0, 0.0)
}

/// EU ring: the outer front corner on R = 12.5 m for 360°.
pub const EU_TURNING_CIRCLE: Manoeuvre = Manoeuvre {
    name: "eu-turning-circle",
    summary: "EU turning circle: outer front corner of the towing unit on R = 12.5 m for 360° (then further turns for the steady state), entered from the tangent (Directive 97/27/EC, 96/53/EC; StVZO §32d)",
    params: &[
        Param { key: "radius_m", unit: "m", default: 12.5, doc: "radius of the outer front corner's circle (EU)" },
        Param { key: "turn_deg", unit: "°", default: 360.0, doc: "angle turned on the circle (EU: a complete circle)" },
        Param { key: "speed_kmh", unit: "km/h", default: 5.0, doc: "speed (walking speed; not set by the rule)" },
        Param { key: "entry_m", unit: "m", default: 0.0, doc: "tangent straight before the circle; 0: the combination's length + 10 m" },
        Param { key: "steady_turns", unit: "turns", default: 2.0, doc: "further full turns on the circle after the prescribed angle, for the steady-state radii (long combinations still move inwards after 360°)" },
        Param { key: "exit_m", unit: "m", default: 5.0, doc: "straight after the circle" },
    ],
    end: End::EndTime,
    build: eu_turning_circle,
};

fn eu_turning_circle(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    turn(
        c,
        v,
        name,
        ReferencePoint::OuterFrontCorner {
            side: outer(v.get("direction")),
        },
        0.0,
        v.get("steady_turns"),
    )
}

/// The stepper of the walking-speed turns (docs/model.md, "The default per case"):
/// ROS34PW2 at rtol 1e-5 with steps up to 0.2 s. Minutes of slow, mostly steady running are
/// where the implicit method's long steps pay; the measures of both turns lie within
/// 3.1e-5 m of a converged DP5 run on every preset (1.2e-4 m on `seed-fixture`), and the
/// EMS runs them in 45 % (turn, against DP5) and 35 % (ring, against auto) less time.
pub const WALKING_PACE: Method = Method::Rosenbrock {
    rtol: 1e-5,
    atol: 1e-7,
    h_max: 0.2,
};

/// Straight, arc, straight for `reference`; an `exit_m` of 0 means `exit_lengths` ×
/// the combination's length; the arc goes on for `extra_turns` full turns.
fn turn(
    c: &Combination,
    v: &Values,
    name: &str,
    reference: ReferencePoint,
    exit_lengths: f64,
    extra_turns: f64,
) -> Result<Run, ManoeuvreError> {
    let radius = positive(name, v, "radius_m")?;
    let angle = positive(name, v, "turn_deg")?.to_radians() + extra_turns.max(0.0) * TAU;
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let length = overall_length(c);
    let entry = match v.get("entry_m") {
        x if x > 0.0 => x,
        _ => length + 10.0,
    };
    let exit = match v.get("exit_m") {
        x if x > 0.0 => x,
        _ => (exit_lengths * length).max(1.0),
    };
    let mut b = Path::builder(0.0, 0.0, 0.0);
    b.straight(entry)
        .arc(radius, v.get("direction") * angle)
        .straight(exit);
    let path = b.build();
    // The outer edge travels a little faster than the towing unit's centre: time to cover
    // the path at the speed of the centre, plus 5 %.
    let duration = 1.05 * path.length() / speed;
    let mut settings = settings(duration, v);
    // Sample every ~7 cm of travel at 5 km/h.
    settings.output_interval = (0.07 / speed).clamp(0.005, 0.05);
    settings.method = WALKING_PACE;
    Ok(Run {
        inputs: following(c, name, path, reference, speed)?,
        settings,
        prescribed: None,
    })
}
