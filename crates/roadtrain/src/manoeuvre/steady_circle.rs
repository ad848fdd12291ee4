//! ISO 14792 steady-state circular test, constant radius (docs/standards.md).

use super::{following, positive, settings, End, Manoeuvre, ManoeuvreError, Param, Run, Values};
use crate::driver::{Path, ReferencePoint, SpeedControl, SpeedController};
use crate::vehicle::Combination;

/// The steer-axle centre on a 100 m circle while the speed rises slowly.
pub const STEADY_CIRCLE: Manoeuvre = Manoeuvre {
    name: "steady-circle",
    summary: "steady circle (ISO 14792, constant radius): the steer-axle centre on R = 100 m while the speed rises slowly from 20 km/h until v²/R = 3 m/s² (understeer and articulation gradients)",
    params: &[
        Param { key: "radius_m", unit: "m", default: 100.0, doc: "radius of the steer axle's circle (ISO 14792: 100 m standard)" },
        Param { key: "start_kmh", unit: "km/h", default: 20.0, doc: "speed at the start" },
        Param { key: "ay_max_m_s2", unit: "m/s²", default: 3.0, doc: "lateral acceleration v²/R at which the ramp ends (the EMS's single open-differential drive axle loses traction on its inner wheel near 3.3 m/s² while it accelerates)" },
        Param { key: "rate_m_s2", unit: "m/s²", default: 0.2, doc: "rate of the speed ramp (quasi-steady: d(a_y)/dt = 2 v a / R ≤ 0.1 m/s³)" },
        Param { key: "entry_m", unit: "m", default: 20.0, doc: "straight before the circle" },
    ],
    end: End::EndTime,
    build: steady_circle,
};

fn steady_circle(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let radius = positive(name, v, "radius_m")?;
    let v0 = positive(name, v, "start_kmh")? / 3.6;
    let rate = positive(name, v, "rate_m_s2")?;
    let v_end = (positive(name, v, "ay_max_m_s2")? * radius).sqrt();
    if v_end <= v0 {
        return Err(ManoeuvreError {
            manoeuvre: name.to_string(),
            message: format!(
                "start_kmh = {} already exceeds the lateral-acceleration limit on this circle ({:.1} km/h)",
                v.get("start_kmh"),
                v_end * 3.6
            ),
        });
    }
    let duration = (v_end - v0) / rate;
    // Laps enough for the run (the path continues on its end tangent otherwise).
    let distance = v0 * duration + 0.5 * rate * duration * duration;
    let mut b = Path::builder(0.0, 0.0, 0.0);
    b.straight(v.get("entry_m").max(0.0))
        .arc(radius, v.get("direction") * (distance / radius + 1.0));
    let mut inputs = following(c, name, b.build(), ReferencePoint::SteerAxleCentre, v0)?;
    inputs.speed = SpeedController::new(SpeedControl::Ramp { from: v0, rate });
    let mut settings = settings(duration, v);
    settings.output_interval = 0.05; // quasi-steady
    Ok(Run {
        inputs,
        settings,
        prescribed: None,
    })
}
