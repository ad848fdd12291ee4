//! The single runs of the PBS longitudinal searches (`measure/longitudinal.rs`), to run and
//! plot one at a time: a start on a grade, keeping moving on a grade, a speed held on 1 %,
//! the 100 m acceleration from rest. All drive through the vehicle's powertrain at full
//! throttle, straight ahead.

use super::{End, Manoeuvre, ManoeuvreError, Param, Run, Values};
use crate::measure::longitudinal::{self, Test};
use crate::vehicle::Combination;

/// A start from rest on a grade.
pub const STARTABILITY: Manoeuvre = Manoeuvre {
    name: "startability",
    summary: "PBS startability's run: from rest on a 10 % grade at full throttle in the start gear (held), 30 s (the search asks for 10 m within the 30 s)",
    params: &[
        Param { key: "grade_pct", unit: "%", default: 10.0, doc: "road grade, rising positive (PBS level 3's threshold)" },
    ],
    end: End::EndTime,
    build: startability,
};

/// Keeping moving on a grade.
pub const GRADEABILITY_A: Manoeuvre = Manoeuvre {
    name: "gradeability-a",
    summary: "PBS gradeability A's run: rolling at the launch speed in the start gear (held) on a 12 % grade at full throttle, 30 s (the search asks that it still moves)",
    params: &[
        Param { key: "grade_pct", unit: "%", default: 12.0, doc: "road grade, rising positive (PBS level 3's threshold)" },
    ],
    end: End::EndTime,
    build: gradeability_a,
};

/// A speed held on 1 %.
pub const GRADEABILITY_B: Manoeuvre = Manoeuvre {
    name: "gradeability-b",
    summary: "PBS gradeability B's run: held at 70 km/h on a 1 % grade, shifting as the gearbox does, 30 s (the search asks for the speed with torque to spare)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 70.0, doc: "the speed to hold (PBS levels 2 and 3)" },
        Param { key: "grade_pct", unit: "%", default: 1.0, doc: "road grade (the standard's 1 %)" },
    ],
    end: End::EndTime,
    build: gradeability_b,
};

/// Acceleration from rest.
pub const ACCELERATION: Manoeuvre = Manoeuvre {
    name: "acceleration",
    summary: "PBS acceleration capability's run: from rest on the level at full throttle through the upshifts, 30 s (the measure is the time to 100 m)",
    params: &[
        Param { key: "duration_s", unit: "s", default: 30.0, doc: "run length" },
    ],
    end: End::EndTime,
    build: acceleration,
};

fn build(
    c: &Combination,
    name: &str,
    test: Test,
    at: f64,
    v: &Values,
) -> Result<Run, ManoeuvreError> {
    let (mut inputs, settings) =
        longitudinal::test_run(c, test, at, v.get("mu")).map_err(|e| ManoeuvreError {
            manoeuvre: name.to_string(),
            message: e.to_string(),
        })?;
    // The road as the grade asks (the common cross-slope is applied by `prepare`).
    inputs.road = crate::road::Road::uniform(v.get("grade_pct") / 100.0, 0.0);
    Ok(Run {
        inputs,
        settings,
        prescribed: None,
    })
}

fn startability(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    build(c, name, Test::Startability, v.get("grade_pct") / 100.0, v)
}

fn gradeability_a(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    build(c, name, Test::GradeabilityA, v.get("grade_pct") / 100.0, v)
}

fn gradeability_b(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let speed = super::positive(name, v, "speed_kmh")? / 3.6;
    build(c, name, Test::GradeabilityB, speed, v)
}

fn acceleration(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let mut run = build(c, name, Test::Acceleration, 0.0, v)?;
    run.settings.duration = super::positive(name, v, "duration_s")?;
    Ok(run)
}
