//! Reversing manoeuvres (docs/manoeuvres.md, Reversing): the combination backs at walking
//! speed under the reversing driver (`driver/reverse.rs`), the last unit's effective axle
//! centre on the path.

use std::f64::consts::{FRAC_PI_2, PI};

use super::{
    overall_length, positive, settings, switch, End, Manoeuvre, ManoeuvreError, Param, Run, Values,
};
use crate::driver::{
    onto_line, Path, PathPoint, PlanLimits, ReverseLaw, Reverser, SpeedControl, SteerInput,
};
use crate::kinematics::KinematicChain;
use crate::sim::Inputs;
use crate::vehicle::Combination;

/// Backing onto a straight line from an articulated, offset start.
pub const REVERSE_STRAIGHT: Manoeuvre = Manoeuvre {
    name: "reverse-straight",
    summary: "reverse onto a straight line: the combination starts with its first hinge articulated and its last axle beside the line, and backs onto the line along the last unit's initial axis — along an approach planned from the start, or under the bare law — until it runs straight on it",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 5.0, doc: "reversing speed" },
        Param { key: "articulation_deg", unit: "°", default: 5.0, doc: "articulation of hinge 1 at the start (the towing unit's hinge), towards `direction`" },
        Param { key: "lateral_offset_m", unit: "m", default: 0.0, doc: "how far the last unit's effective axle starts beside the line, towards `direction`" },
        Param { key: "length_m", unit: "m", default: 0.0, doc: "distance backed along the line (after the approach, when planned); 0: four combination lengths" },
        Param { key: "planned", unit: "-", default: 1.0, doc: "1: the driver follows an approach planned from the start onto the line (driver/plan.rs: a quintic within R 20 m and 1/400 1/m²); 0: the bare law, straight onto the line (its reach: 0.2 m beside it from a 5° kink on the EMS)" },
    ],
    end: End::EndTime,
    build: reverse_straight,
};

/// Backing along a 90° curve into a bay.
pub const REVERSE_90_BAY: Manoeuvre = Manoeuvre {
    name: "reverse-90-bay",
    summary: "reverse through a 90° curve into a bay: straight, clothoid, arc of the given radius, clothoid, straight into the bay, followed by the last unit's effective axle (Ljungqvist et al. 2019 for the truck–dolly–semitrailer)",
    params: &[
        Param { key: "radius_m", unit: "m", default: 20.0, doc: "radius of the arc" },
        Param { key: "speed_kmh", unit: "km/h", default: 5.0, doc: "reversing speed" },
        Param { key: "transition_m", unit: "m", default: 20.0, doc: "length of each clothoid between the straights and the arc (a curvature step cannot be followed backwards: the hinges would have to turn at once)" },
        Param { key: "entry_m", unit: "m", default: 10.0, doc: "straight before the curve" },
        Param { key: "exit_m", unit: "m", default: 0.0, doc: "straight after the curve, into the bay; 0: the combination's length + 10 m" },
    ],
    end: End::EndTime,
    build: reverse_90_bay,
};

/// Forwards, a stop, and backwards through standstill on a straight road.
pub const STOP_AND_REVERSE: Manoeuvre = Manoeuvre {
    name: "stop-and-reverse",
    summary: "drive forwards, stop and back up straight through standstill: the speed target ramps from +v to −v (the run goes through zero instead of ending there)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 5.0, doc: "speed forwards and backwards" },
        Param { key: "forward_m", unit: "m", default: 10.0, doc: "distance at speed before the stop" },
        Param { key: "backward_m", unit: "m", default: 10.0, doc: "distance at speed backwards" },
        Param { key: "decel_m_s2", unit: "m/s²", default: 0.5, doc: "rate of the target's change through zero" },
        Param { key: "steer_deg", unit: "°", default: 0.0, doc: "road-wheel angle held throughout, towards `direction` (a turn forwards, the same lock backwards)" },
    ],
    end: End::EndTime,
    build: stop_and_reverse,
};

/// Forwards, backwards, forwards: a three-point turn.
pub const THREE_POINT_TURN: Manoeuvre = Manoeuvre {
    name: "three-point-turn",
    summary: "three-point turn: forwards on a steady lock, stop, back under the reversing driver (the last unit's axle from where it stopped, along a path that straightens the chain), stop, forwards on the lock again",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 5.0, doc: "speed on each leg" },
        Param { key: "steer_deg", unit: "°", default: 15.0, doc: "road-wheel angle of the forward legs, towards `direction` (the EMS from 25° and 10 m brings its drawbar to 85° backing out, from 30° it folds)" },
        Param { key: "leg_m", unit: "m", default: 10.0, doc: "distance at speed on each forward leg" },
        Param { key: "reverse_m", unit: "m", default: 15.0, doc: "distance at speed backwards" },
        Param { key: "reverse_radius_m", unit: "m", default: 15.0, doc: "tightest radius the last axle's path backwards may start on (it starts on the curvature the first leg left the chain in, within this, and straightens)" },
        Param { key: "pause_s", unit: "s", default: 3.0, doc: "standstill between legs" },
        Param { key: "decel_m_s2", unit: "m/s²", default: 0.5, doc: "rate of the target's change into and out of each stop" },
    ],
    end: End::EndTime,
    build: three_point_turn,
};

/// The speed table of a three-point turn: `legs` (distance \[m\] and sign) at `speed`
/// \[m/s\], stops of `pause` s between them, ramps at `a` \[m/s²\]. Returns the points and the
/// end time.
fn legs_table(legs: &[(f64, f64)], speed: f64, pause: f64, a: f64) -> (Vec<(f64, f64)>, f64) {
    let ramp = speed / a;
    let mut points = vec![(0.0, legs[0].1 * speed)];
    let mut t = 0.0;
    for (k, &(length, sign)) in legs.iter().enumerate() {
        if k > 0 {
            t += ramp;
            points.push((t, sign * speed));
        }
        t += length / speed;
        points.push((t, sign * speed));
        if k + 1 < legs.len() {
            t += ramp;
            points.push((t, 0.0));
            t += pause;
            points.push((t, 0.0));
        }
    }
    (points, t)
}

fn three_point_turn(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let error = |message: String| ManoeuvreError {
        manoeuvre: name.to_string(),
        message,
    };
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let a = positive(name, v, "decel_m_s2")?;
    let pause = positive(name, v, "pause_s")?;
    let leg = positive(name, v, "leg_m")?;
    let back = positive(name, v, "reverse_m")?;
    let radius = positive(name, v, "reverse_radius_m")?;
    let dir = v.get("direction");
    let (points, end) = legs_table(&[(leg, 1.0), (back, -1.0), (leg, 1.0)], speed, pause, a);
    let control = table(name, &points)?;
    let steer = SteerInput::Constant {
        angle: dir * v.get("steer_deg").to_radians(),
    };
    let chain = KinematicChain::new(c).map_err(error)?;
    let reversing =
        |path: Path| ReverseLaw::new(chain.clone(), &Reverser::new(path)).map_err(error);
    let mut inputs = Inputs::new(steer, control, speed);
    let mut settings = settings(end, v);
    settings.output_interval = 0.02;
    // Where the first leg stops: a run to the direction change with a stand-in path (it does
    // not act forwards), the same run as the real one up to there.
    inputs.reverse = Some(reversing(
        Path::builder(0.0, 0.0, PI).straight(1.0).build(),
    )?);
    let first = crate::sim::simulate(c, &inputs, &settings);
    let change = first
        .events
        .iter()
        .find(|e| e.what.starts_with("direction of travel changed"))
        .ok_or_else(|| {
            error(format!(
                "the first leg did not come to a stop ({})",
                first.stop
            ))
        })?
        .time;
    let time = first.get("t_s");
    let k = time.partition_point(|&t| t < change).min(time.len() - 1);
    let (x, y) = (
        first.get("driver_ref_x_m")[k],
        first.get("driver_ref_y_m")[k],
    );
    let (x0, y0) = (
        first.get("driver_ref_x_m")[0],
        first.get("driver_ref_y_m")[0],
    );
    let n = c.n_units();
    let heading = first.get(&format!("unit{}_heading_rad", n - 1))[k] + PI;
    // Backwards the last axle starts on the curvature whose steady turn has the last hinge
    // as the first leg left it (the chain is then near the driver's nominal state), and
    // straightens it along a clothoid over the reverse leg.
    let phi_last = first.get(&format!("phi{}_rad", n - 1))[k];
    // The last unit's curvature is −κ_p of its path.
    let start = -chain.last_curvature_for(phi_last, 1.0 / radius);
    let mut b = Path::builder(x - x0, y - y0, heading);
    b.curve(back, |s| start * (1.0 - s / back))
        .straight(2.0 * back + 20.0);
    inputs.reverse = Some(reversing(b.build())?);
    Ok(Run {
        inputs,
        settings,
        prescribed: None,
    })
}

fn stop_and_reverse(_c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let a = positive(name, v, "decel_m_s2")?;
    let t1 = v.get("forward_m") / speed;
    let t2 = t1 + 2.0 * speed / a;
    let t3 = t2 + v.get("backward_m") / speed;
    let control = table(
        name,
        &[(0.0, speed), (t1, speed), (t2, -speed), (t3, -speed)],
    )?;
    let steer = SteerInput::Constant {
        angle: v.get("direction") * v.get("steer_deg").to_radians(),
    };
    let inputs = Inputs::new(steer, control, speed);
    let mut settings = settings(t3, v);
    settings.output_interval = 0.02;
    Ok(Run {
        inputs,
        settings,
        prescribed: None,
    })
}

/// A speed table, or the manoeuvre's error.
fn table(name: &str, points: &[(f64, f64)]) -> Result<SpeedControl, ManoeuvreError> {
    SpeedControl::table(points).map_err(|message| ManoeuvreError {
        manoeuvre: name.to_string(),
        message,
    })
}

/// A reversing run of `c` at `speed` \[m/s\] along `path` for `duration` s, from
/// `articulation`.
/// The run ends when the reference point reaches the path's end ([`ReverseLaw::duration`]).
fn backing(
    c: &Combination,
    name: &str,
    path: Path,
    speed: f64,
    articulation: Vec<f64>,
    v: &Values,
) -> Result<Run, ManoeuvreError> {
    let error = |message: String| ManoeuvreError {
        manoeuvre: name.to_string(),
        message,
    };
    let chain = KinematicChain::new(c).map_err(error)?;
    let law = ReverseLaw::new(chain, &Reverser::new(path)).map_err(error)?;
    let duration = law.duration(speed);
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target: -speed },
        -speed,
    );
    // Each hinge ends the run at its critical angle (kinematics.rs).
    let mut settings = settings(duration, v);
    settings.hinge_limits = law.limits;
    inputs.reverse = Some(law);
    inputs.initial_articulation = articulation;
    settings.output_interval = (0.07 / speed).clamp(0.005, 0.05);
    Ok(Run {
        inputs,
        settings,
        prescribed: None,
    })
}

/// The manoeuvre's error.
fn error(name: &str, message: String) -> ManoeuvreError {
    ManoeuvreError {
        manoeuvre: name.to_string(),
        message,
    }
}

fn reverse_straight(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let dir = v.get("direction");
    let n = c.n_units();
    let mut articulation = vec![0.0; n - 1];
    if n > 1 {
        articulation[0] = dir * v.get("articulation_deg").to_radians();
    }
    let length = match v.get("length_m") {
        x if x > 0.0 => x,
        _ => 4.0 * overall_length(c),
    };
    // The last unit's axis at the start, travelled backwards; the reference point starts
    // `lateral_offset_m` to the `direction` side of it.
    let heading = PI - articulation.iter().sum::<f64>();
    let offset = dir * v.get("lateral_offset_m");
    let (sin, cos) = libm::sincos(heading);
    let (x, y) = (offset * sin, -offset * cos);
    let path = if switch(name, v, "planned", "the bare law", "a planned approach")? {
        // From where the reference point stands, on the curvature whose steady turn has the
        // last hinge as it starts (the last unit's curvature is −κ_p of its path).
        let limits = PlanLimits::default();
        let chain = KinematicChain::new(c).map_err(|m| error(name, m))?;
        let phi_last = articulation.last().copied().unwrap_or(0.0);
        let start = PathPoint {
            x: 0.0,
            y: 0.0,
            heading,
            curvature: -chain.last_curvature_for(phi_last, limits.max_curvature),
        };
        onto_line(start, x, y, heading, length, &limits).map_err(|m| error(name, m))?
    } else {
        Path::builder(x, y, heading).straight(length).build()
    };
    backing(c, name, path, speed, articulation, v)
}

fn reverse_90_bay(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let radius = positive(name, v, "radius_m")?;
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let transition = v.get("transition_m");
    let kappa = 1.0 / radius;
    if transition * kappa >= FRAC_PI_2 {
        return Err(ManoeuvreError {
            manoeuvre: name.to_string(),
            message: format!(
                "transition_m = {transition}: two clothoids of that length turn {:.0}° on R = {radius} m, more than the 90°",
                (transition * kappa).to_degrees()
            ),
        });
    }
    let dir = v.get("direction");
    let exit = match v.get("exit_m") {
        x if x > 0.0 => x,
        _ => overall_length(c) + 10.0,
    };
    let mut b = Path::builder(0.0, 0.0, PI);
    b.straight(v.get("entry_m"));
    if transition > 0.0 {
        b.clothoid(transition, dir * kappa);
    }
    b.arc(radius, dir * (FRAC_PI_2 - transition * kappa));
    if transition > 0.0 {
        b.clothoid(transition, 0.0);
    }
    b.straight(exit);
    backing(c, name, b.build(), speed, Vec::new(), v)
}
