//! The test catalogue: standard manoeuvres, each a small file that turns named parameters into
//! the inputs, driver and settings of a run (`docs/manoeuvres.md` lists them with their
//! sources). Defaults and their sources are in `docs/standards.md`; values marked \[M\] are
//! from memory of the standard, not confirmed: every parameter can be overridden.

mod braking;
mod lane_change;
mod longitudinal;
pub use lane_change::steer_axle_miss;
mod low_speed;
mod open_loop;
mod reversing;
mod steady_circle;
pub mod tasp;

use std::collections::BTreeMap;

use crate::driver::{Path, PathFollower, ReferencePoint, SpeedControl, SteerInput};
use crate::number::short;
use crate::road::Road;
use crate::sim::{simulate, Inputs, Settings};
use crate::trajectory::{StopReason, Trajectory};
use crate::vehicle::spec::WheelModel;
use crate::vehicle::{Combination, Side};

/// One parameter of a manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    /// Key for `--set key=value`; its unit is in the name.
    pub key: &'static str,
    /// Unit, for listings.
    pub unit: &'static str,
    /// Default value.
    pub default: f64,
    /// What it is, and where the default comes from.
    pub doc: &'static str,
}

/// Parameter values of one run: every key of the manoeuvre, defaults replaced by settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Values(BTreeMap<&'static str, f64>);

impl Values {
    /// The value of `key`.
    ///
    /// # Panics
    /// If `key` is not a parameter of the manoeuvre (a programming error).
    pub fn get(&self, key: &str) -> f64 {
        *self
            .0
            .get(key)
            .unwrap_or_else(|| panic!("manoeuvre parameter `{key}` is not declared"))
    }

    /// Every parameter with its value, in key order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.0.iter().map(|(k, v)| (*k, *v))
    }
}

/// Why a manoeuvre cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("manoeuvre `{manoeuvre}`: {message}")]
pub struct ManoeuvreError {
    /// Manoeuvre name.
    pub manoeuvre: String,
    /// What is wrong.
    pub message: String,
}

/// A prepared run.
#[derive(Debug, Clone)]
pub struct Run {
    /// Inputs (steer or driver, speed control, brakes).
    pub inputs: Inputs,
    /// Settings (duration, events, friction).
    pub settings: Settings,
    /// The path the test prescribes for the driver's reference point, when the driver is
    /// given a corrected one to make the reference point follow it (the PBS lane change);
    /// `None`: the driver's path is the prescribed one.
    pub prescribed: Option<Path>,
}

/// A manoeuvre of the catalogue.
#[derive(Debug, Clone, Copy)]
pub struct Manoeuvre {
    /// Name on the command line.
    pub name: &'static str,
    /// One line: what it is and which standard.
    pub summary: &'static str,
    /// Its parameters.
    pub params: &'static [Param],
    /// How a run of it ends when it completes.
    pub end: End,
    build: fn(&Combination, &Values, &str) -> Result<Run, ManoeuvreError>,
}

/// How a manoeuvre's run ends when it completes; any other end means it did not complete.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// At its end time.
    EndTime,
    /// At a standstill (the braking tests), or at its end time.
    Standstill,
}

/// Parameters every manoeuvre shares.
const COMMON: [Param; 5] = [
    Param {
        key: "direction",
        unit: "-",
        default: 1.0,
        doc: "+1 turns (or steers first) left, −1 right",
    },
    Param {
        key: "mu",
        unit: "-",
        default: crate::DRY_ROAD_FRICTION,
        doc: "the road's peak friction, which every tyre of the presets realises (0.8: the dry sealed road the tests assume; 0.35: snow); a tyre realises its friction_coefficient × mu / 0.8",
    },
    Param {
        key: "grade_pct",
        unit: "%",
        default: 0.0,
        doc: "road grade along the test's path (or the x-axis), rising positive",
    },
    Param {
        key: "cross_slope_pct",
        unit: "%",
        default: 0.0,
        doc: "road cross-slope, falling to the right of the direction of travel positive",
    },
    Param {
        key: "quasi_static_wheels",
        unit: "-",
        default: 0.0,
        doc: "1: quasi-static wheels (no spin; each hub's slip from its torque balance, a fidelity level for screening, docs/model.md), 0: the vehicle file's wheels",
    },
];

/// The catalogue, in the order `roadtrain manoeuvres` lists it.
pub const CATALOGUE: &[Manoeuvre] = &[
    low_speed::PBS_LOW_SPEED_TURN,
    low_speed::EU_TURNING_CIRCLE,
    lane_change::PBS_LANE_CHANGE,
    lane_change::ISO14791_LANE_CHANGE,
    open_loop::PULSE_STEER,
    steady_circle::STEADY_CIRCLE,
    tasp::TASP,
    open_loop::STEP_STEER,
    open_loop::SINE_SWEEP,
    open_loop::RANDOM_STEER,
    braking::STRAIGHT_BRAKING,
    braking::BRAKE_IN_TURN,
    longitudinal::STARTABILITY,
    longitudinal::GRADEABILITY_A,
    longitudinal::GRADEABILITY_B,
    longitudinal::ACCELERATION,
    reversing::REVERSE_STRAIGHT,
    reversing::REVERSE_90_BAY,
    reversing::STOP_AND_REVERSE,
    reversing::THREE_POINT_TURN,
];

/// A manoeuvre by name.
pub fn find(name: &str) -> Option<&'static Manoeuvre> {
    CATALOGUE.iter().find(|m| m.name == name)
}

impl Manoeuvre {
    /// Every parameter: the manoeuvre's own, then the common ones it does not declare itself
    /// (a manoeuvre may give a common parameter its own default: the grade of a climb).
    pub fn all_params(&self) -> impl Iterator<Item = &Param> {
        let own = self.params;
        own.iter().chain(
            COMMON
                .iter()
                .filter(move |c| !own.iter().any(|p| p.key == c.key)),
        )
    }

    fn error(&self, message: String) -> ManoeuvreError {
        ManoeuvreError {
            manoeuvre: self.name.to_string(),
            message,
        }
    }

    /// Parameter values: the defaults with `sets` (key, value) applied; an unknown key is an
    /// error that lists the valid ones.
    pub fn values(&self, sets: &[(String, f64)]) -> Result<Values, ManoeuvreError> {
        let mut v: BTreeMap<&'static str, f64> =
            self.all_params().map(|p| (p.key, p.default)).collect();
        for (key, value) in sets {
            match self.all_params().find(|p| p.key == key) {
                Some(p) => {
                    if !value.is_finite() {
                        return Err(self.error(format!("{key} = {value} must be a finite number")));
                    }
                    let (lo, hi) = param_range(p.key);
                    if !(lo..=hi).contains(value) {
                        return Err(self.error(format!(
                            "{key} = {}: must lie within {} … {} {}",
                            short(*value),
                            short(lo),
                            short(hi),
                            p.unit
                        )));
                    }
                    v.insert(p.key, *value);
                }
                None => {
                    let keys: Vec<&str> = self.all_params().map(|p| p.key).collect();
                    return Err(self.error(format!(
                        "no parameter `{key}`; its parameters are {}",
                        keys.join(", ")
                    )));
                }
            }
        }
        let d = v["direction"];
        if d != 1.0 && d != -1.0 {
            return Err(self.error(format!("direction = {d} must be 1 (left) or -1 (right)")));
        }
        if v["mu"] <= 0.0 {
            return Err(self.error(format!("mu = {} must be positive", v["mu"])));
        }
        Ok(Values(v))
    }

    /// The run for combination `c` with values `v`.
    pub fn prepare(&self, c: &Combination, v: &Values) -> Result<Run, ManoeuvreError> {
        let quasi_static = switch(self.name, v, "quasi_static_wheels", "off", "on")?;
        let mut run = (self.build)(c, v, self.name)?;
        if quasi_static {
            run.settings.wheels = Some(WheelModel::QuasiStatic);
        }
        let (grade, cross) = (v.get("grade_pct"), v.get("cross_slope_pct"));
        if grade != 0.0 || cross != 0.0 {
            let roughness = run.inputs.road.roughness.take();
            run.inputs.road = Road {
                roughness,
                ..Road::uniform(grade / 100.0, cross / 100.0)
            };
        }
        Ok(run)
    }

    /// Whether `t` is a completed run of this manoeuvre (see [`End`]).
    pub fn completed(&self, t: &Trajectory) -> bool {
        match t.stop {
            StopReason::EndTime => true,
            StopReason::Stopped { .. } => self.end == End::Standstill,
            _ => false,
        }
    }

    /// Prepares and simulates.
    pub fn run(&self, c: &Combination, v: &Values) -> Result<Trajectory, ManoeuvreError> {
        let run = self.prepare(c, v)?;
        Ok(simulate(c, &run.inputs, &run.settings))
    }
}

/// The values a parameter may take, by the unit in its key: speeds up to 250 km/h, times up
/// to 10 000 s, lengths up to 100 km, steer amplitudes up to 45°, turns up to ten circles,
/// frequencies up to 20 Hz, accelerations up to 2 g, road frictions up to 2.4.
fn param_range(key: &str) -> (f64, f64) {
    match key {
        "direction" => (-1.0, 1.0),
        "mu" => crate::ROAD_FRICTION_RANGE,
        "seed" => (0.0, 9.0e15),
        "half_sine" | "guide_body" | "calibrate" | "abs" | "planned" | "quasi_static_wheels" => {
            (0.0, 1.0)
        }
        "steady_turns" => (0.0, 10.0),
        "turn_deg" => (0.0, 3600.0),
        k if k.ends_with("_pct") => (-100.0, 100.0),
        k if k.ends_with("_kmh") => (0.0, 250.0),
        k if k.ends_with("_s") => (0.0, 1.0e4),
        k if k.ends_with("_m") => (0.0, 1.0e5),
        k if k.ends_with("_deg") => (-45.0, 45.0),
        k if k.ends_with("_hz") => (0.0, 20.0),
        k if k.ends_with("_g") => (0.0, 2.0),
        k if k.ends_with("_m_s2") => (0.0, 20.0),
        _ => (-1.0e6, 1.0e6),
    }
}

/// A switch that must be 0 or 1, for `key` described as `off` and `on` in its error.
fn switch(name: &str, v: &Values, key: &str, off: &str, on: &str) -> Result<bool, ManoeuvreError> {
    match v.get(key) {
        0.0 => Ok(false),
        1.0 => Ok(true),
        x => Err(ManoeuvreError {
            manoeuvre: name.to_string(),
            message: format!("{key} = {x} must be 0 ({off}) or 1 ({on})"),
        }),
    }
}

/// A value that must be positive.
fn positive(name: &str, v: &Values, key: &str) -> Result<f64, ManoeuvreError> {
    let x = v.get(key);
    if x > 0.0 {
        Ok(x)
    } else {
        Err(ManoeuvreError {
            manoeuvre: name.to_string(),
            message: format!("{key} = {x} must be positive"),
        })
    }
}

/// Inputs holding `speed` \[m/s\] with open-loop `steer`.
fn open_loop(
    c: &Combination,
    name: &str,
    steer: SteerInput,
    speed: f64,
) -> Result<Inputs, ManoeuvreError> {
    Ok(Inputs::new(steer, hold(c, name, speed)?, speed))
}

/// Holding a speed needs a driven axle.
fn hold(c: &Combination, name: &str, speed: f64) -> Result<SpeedControl, ManoeuvreError> {
    if c.units.iter().any(|u| u.axles.iter().any(|a| a.driven)) {
        Ok(SpeedControl::Hold { target: speed })
    } else {
        Err(ManoeuvreError {
            manoeuvre: name.to_string(),
            message: format!("`{}` has no driven axle to hold the speed with", c.name),
        })
    }
}

/// Inputs with the path follower on `path` by `reference`, holding `speed` \[m/s\].
fn following(
    c: &Combination,
    name: &str,
    path: Path,
    reference: ReferencePoint,
    speed: f64,
) -> Result<Inputs, ManoeuvreError> {
    if c.driver_axle().is_none() {
        return Err(ManoeuvreError {
            manoeuvre: name.to_string(),
            message: format!(
                "`{}` has no driver-steered axle on its towing unit to follow a path with",
                c.name
            ),
        });
    }
    Ok(Inputs {
        driver: Some(PathFollower::new(path, reference)),
        ..Inputs::new(
            SteerInput::Constant { angle: 0.0 },
            hold(c, name, speed)?,
            speed,
        )
    })
}

/// The outer side of a turn in `direction` (+1 left).
fn outer(direction: f64) -> Side {
    if direction > 0.0 {
        Side::Right
    } else {
        Side::Left
    }
}

/// Overall length of the combination, front of the first body to the rear of the last,
/// straight \[m\].
pub fn overall_length(c: &Combination) -> f64 {
    let mut front = c.units[0].body.front;
    let mut x = 0.0; // station of the current unit's CoG along the straight combination
    let mut rear = f64::INFINITY;
    for (i, u) in c.units.iter().enumerate() {
        if i > 0 {
            let prev = &c.units[i - 1];
            let hinge = x + prev.rear_coupling.map_or(0.0, |k| k.x);
            x = hinge - u.front_coupling.map_or(0.0, |k| k.x);
        }
        front = front.max(x + u.body.front);
        rear = rear.min(x + u.body.rear);
    }
    front - rear
}

/// An open-loop steer amplitude: `given` (≠ 0, in degrees, signed by `direction`), or else
/// found so that `response` of a run reaches `target`: the response is nearly linear at test
/// levels, so a trial amplitude `trial` \[rad\] is scaled by target/response, and corrected
/// once more the same way. `make` builds the run for an amplitude.
fn calibrated(
    c: &Combination,
    v: &Values,
    given: f64,
    target: f64,
    trial: f64,
    make: impl Fn(f64) -> Result<Run, ManoeuvreError>,
    response: impl Fn(&Trajectory) -> f64,
) -> Result<Run, ManoeuvreError> {
    if given != 0.0 {
        return make(v.get("direction") * given.to_radians());
    }
    let mut amplitude = trial;
    for _ in 0..2 {
        let run = make(amplitude)?;
        let r = response(&simulate(c, &run.inputs, &run.settings));
        if r <= 0.0 {
            break;
        }
        amplitude *= target / r;
    }
    make(v.get("direction") * amplitude)
}

/// Settings of `duration` s with the shared defaults, the road friction and the wheel model
/// of `v`.
fn settings(duration: f64, v: &Values) -> Settings {
    let mut s = Settings::new(duration);
    s.road_friction = v.get("mu");
    if v.get("quasi_static_wheels") == 1.0 {
        // The calibration runs too.
        s.wheels = Some(WheelModel::QuasiStatic);
    }
    s
}
