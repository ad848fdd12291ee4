//! Open-loop steer tests at speed (docs/standards.md): pulse, step, sine sweep and
//! pseudo-random steer (ISO 14791, ISO 14793).

use super::{
    calibrated, open_loop, positive, settings, End, Manoeuvre, ManoeuvreError, Param, Run, Values,
};
use crate::driver::{PulseShape, SteerInput};
use crate::vehicle::Combination;

/// Pulse steer for the yaw damping of the free decay.
pub const PULSE_STEER: Manoeuvre = Manoeuvre {
    name: "pulse-steer",
    summary: "pulse steer: a short triangular (or half-sine) steer pulse at 100 km/h sized for 0.2 g peak steer-axle a_y, then the steer held at zero; the free decay gives the yaw damping (ISO 14791, PBS YDC)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 100.0, doc: "speed (PBS YDC: 100 km/h, secondary source)" },
        Param { key: "ay_g", unit: "g", default: 0.2, doc: "peak steer-axle lateral acceleration the pulse is sized for (PBS: 0.19–0.21 g, secondary source)" },
        Param { key: "amplitude_deg", unit: "°", default: 0.0, doc: "peak road-wheel angle of the pulse; 0: found by runs so the steer axle peaks at ay_g" },
        Param { key: "pulse_s", unit: "s", default: 0.3, doc: "pulse duration (ISO 14791: ≈ 0.2–0.5 s [M])" },
        Param { key: "half_sine", unit: "0/1", default: 0.0, doc: "1: half-sine pulse, 0: triangle" },
        Param { key: "start_s", unit: "s", default: 1.0, doc: "start of the pulse" },
        Param { key: "duration_s", unit: "s", default: 15.0, doc: "length of the run" },
    ],
    end: End::EndTime,
    build: pulse_steer,
};

fn pulse_steer(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let shape = if v.get("half_sine") != 0.0 {
        PulseShape::HalfSine
    } else {
        PulseShape::Triangle
    };
    let duration = positive(name, v, "pulse_s")?;
    let start = v.get("start_s").max(0.0);
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let length = positive(name, v, "duration_s")?;
    let make = |amplitude: f64| -> Result<Run, ManoeuvreError> {
        let steer = SteerInput::Pulse {
            shape,
            amplitude,
            duration,
            start,
        };
        Ok(Run {
            inputs: open_loop(c, name, steer, speed)?,
            settings: settings(length, v),
            prescribed: None,
        })
    };
    let target = positive(name, v, "ay_g")? * crate::loads::GRAVITY;
    calibrated(
        c,
        v,
        v.get("amplitude_deg"),
        target,
        1.0f64.to_radians(),
        make,
        |t| crate::measure::peak(t, "steer_axle_ay_m_s2"),
    )
}

/// ISO 14793 step steer.
pub const STEP_STEER: Manoeuvre = Manoeuvre {
    name: "step-steer",
    summary: "step steer (ISO 14793): a steer ramp of 0.2 s at 80 km/h to the angle that gives 2 m/s² steady lateral acceleration of the first unit, held (response time, overshoot)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 80.0, doc: "speed (ISO 14793 [M])" },
        Param { key: "ay_m_s2", unit: "m/s²", default: 2.0, doc: "steady lateral acceleration of the first unit the angle is set for (ISO 14793 [M])" },
        Param { key: "amplitude_deg", unit: "°", default: 0.0, doc: "road-wheel angle; 0: found by two runs so the steady state is ay_m_s2" },
        Param { key: "ramp_s", unit: "s", default: 0.2, doc: "steer rise time (ISO 14793: as fast as possible, ≤ 0.2 s [M])" },
        Param { key: "start_s", unit: "s", default: 1.0, doc: "start of the ramp" },
        Param { key: "duration_s", unit: "s", default: 10.0, doc: "length of the run" },
    ],
    end: End::EndTime,
    build: step_steer,
};

fn step_steer(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let ramp = positive(name, v, "ramp_s")?;
    let start = v.get("start_s").max(0.0);
    let duration = positive(name, v, "duration_s")?;
    let make = |angle: f64| -> Result<Run, ManoeuvreError> {
        let steer = SteerInput::Ramp {
            angle,
            rate: angle.abs() / ramp,
            start,
        };
        Ok(Run {
            inputs: open_loop(c, name, steer, speed)?,
            settings: settings(duration, v),
            prescribed: None,
        })
    };
    let target = positive(name, v, "ay_m_s2")?;
    calibrated(
        c,
        v,
        v.get("amplitude_deg"),
        target,
        1f64.to_radians(),
        make,
        |t| t.last("unit0_ay_m_s2").abs(),
    )
}

/// Sine sweep for frequency responses.
pub const SINE_SWEEP: Manoeuvre = Manoeuvre {
    name: "sine-sweep",
    summary: "sine sweep: steer of constant amplitude whose frequency rises linearly from 0.1 to 2 Hz over 40 s at 80 km/h (frequency responses, RWA(f); ISO 14793 continuous sine)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 80.0, doc: "speed" },
        Param { key: "amplitude_deg", unit: "°", default: 0.5, doc: "road-wheel amplitude (small: the linear range)" },
        Param { key: "f0_hz", unit: "Hz", default: 0.1, doc: "start frequency" },
        Param { key: "f1_hz", unit: "Hz", default: 2.0, doc: "end frequency" },
        Param { key: "sweep_s", unit: "s", default: 40.0, doc: "sweep duration" },
        Param { key: "start_s", unit: "s", default: 1.0, doc: "start of the sweep" },
    ],
    end: End::EndTime,
    build: sine_sweep,
};

fn sine_sweep(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let start = v.get("start_s").max(0.0);
    let sweep = positive(name, v, "sweep_s")?;
    let steer = SteerInput::SineSweep {
        amplitude: v.get("direction") * positive(name, v, "amplitude_deg")?.to_radians(),
        f0: positive(name, v, "f0_hz")?,
        f1: positive(name, v, "f1_hz")?,
        duration: sweep,
        start,
    };
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let mut settings = settings(start + sweep + 2.0, v);
    settings.output_interval = 0.02; // 25 samples per period at 2 Hz
    Ok(Run {
        inputs: open_loop(c, name, steer, speed)?,
        settings,
        prescribed: None,
    })
}

/// Pseudo-random steer for frequency responses.
pub const RANDOM_STEER: Manoeuvre = Manoeuvre {
    name: "random-steer",
    summary: "pseudo-random steer (ISO 14791): 40 sines between 0.1 and 2 Hz with seeded random phases, 0.5° RMS, 60 s at 80 km/h (RWA(f) from spectra)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 80.0, doc: "speed (ISO 14791 [M])" },
        Param { key: "rms_deg", unit: "°", default: 0.5, doc: "RMS road-wheel angle" },
        Param { key: "f_min_hz", unit: "Hz", default: 0.1, doc: "lowest frequency (ISO 14791: 0.1 Hz [M])" },
        Param { key: "f_max_hz", unit: "Hz", default: 2.0, doc: "highest frequency (ISO 14791: ≈ 2 Hz [M])" },
        Param { key: "seed", unit: "-", default: 1.0, doc: "seed of the phases (a whole number)" },
        Param { key: "steer_s", unit: "s", default: 60.0, doc: "duration of the random steer" },
    ],
    end: End::EndTime,
    build: random_steer,
};

fn random_steer(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let seed = v.get("seed");
    if seed < 0.0 || seed.fract() != 0.0 {
        return Err(ManoeuvreError {
            manoeuvre: name.to_string(),
            message: format!("seed = {seed} must be a whole number ≥ 0"),
        });
    }
    let duration = positive(name, v, "steer_s")?;
    let steer = SteerInput::Random {
        amplitude: v.get("direction") * positive(name, v, "rms_deg")?.to_radians(),
        f_min: positive(name, v, "f_min_hz")?,
        f_max: positive(name, v, "f_max_hz")?,
        seed: seed as u64,
        duration,
        start: 1.0,
    };
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let mut settings = settings(duration + 3.0, v);
    settings.output_interval = 0.02; // 25 samples per period at 2 Hz
    Ok(Run {
        inputs: open_loop(c, name, steer, speed)?,
        settings,
        prescribed: None,
    })
}
