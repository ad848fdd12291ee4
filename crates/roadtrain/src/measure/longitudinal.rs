//! The PBS longitudinal standards by simulation through the vehicle's powertrain
//! (`docs/measures.md`, "Longitudinal performance"): startability, gradeability A and B and
//! acceleration capability. Each is a search over runs of the whole model — tyres, load
//! transfer on the grade, clutch, gears, traction control — not a formula.
//!
//! - **Startability**: the steepest grade on which the combination, standing, starts at full
//!   throttle in its start gear (held there) and climbs [`START_DISTANCE`] within
//!   [`START_TIME`].
//! - **Gradeability A**: the steepest grade on which it keeps moving: rolling at the launch
//!   speed in its start gear (held there) with the clutch closed, at full throttle, it is still
//!   moving forward after [`KEEP_MOVING_TIME`] (the clutch may slip to hold the engine up, as an
//!   automated gearbox does).
//! - **Gradeability B**: the highest speed it holds on a 1 % grade: held at the speed in the
//!   gear the gearbox picks there, the speed controller's integral started at the steady
//!   demand (so the start has no dip to recover), after [`HOLD_TIME`] it is within
//!   [`HOLD_TOLERANCE`] of the speed with torque to spare (at least [`HOLD_MARGIN`] of the
//!   engine's full load). A speed that cannot be held keeps the engine at full load while it
//!   falls away; near the threshold it falls with a time constant of minutes, so the torque,
//!   not the speed alone, decides.
//! - **Acceleration capability**: the time to cover 100 m from rest on the level at full
//!   throttle.
//!
//! Grades are bisected to [`GRADE_RESOLUTION`] and speeds to [`SPEED_RESOLUTION`]; the value
//! reported is the last one that passed (a lower bound within the resolution). Each search
//! starts from a first guess (the engine's torque or power against the road's resistance)
//! and steps out from it, visiting only points the plain bisection visits, so it reports the
//! plain bisection's value with fewer runs. A run that diverges or stops on an event gives
//! no value: the search reports it.

use crate::driver::{SpeedControl, SpeedController, SteerInput};
use crate::powertrain::RPM;
use crate::road::Road;
use crate::sim::{simulate, Inputs, Method, Settings};
use crate::simulator::Simulator;
use crate::trajectory::{StopReason, Trajectory};
use crate::vehicle::Combination;

/// Startability: time allowed to climb [`START_DISTANCE`] \[s\].
pub const START_TIME: f64 = 30.0;
/// Startability: distance to climb \[m\] (about the combination's length: a start, not a creep).
pub const START_DISTANCE: f64 = 10.0;
/// Gradeability A: time after which the combination must still be moving \[s\].
pub const KEEP_MOVING_TIME: f64 = 30.0;
/// Gradeability B: time held \[s\].
pub const HOLD_TIME: f64 = 30.0;
/// Gradeability B: how far below the held speed it may be at the end \[m/s\] (0.1 km/h).
pub const HOLD_TOLERANCE: f64 = 0.1 / 3.6;
/// Gradeability B: the engine holds the speed with this share of its full-load torque to
/// spare \[-\] (a saturated engine is losing speed, however slowly).
pub const HOLD_MARGIN: f64 = 0.001;
/// Gradeability B's grade \[-\].
pub const GRADEABILITY_B_GRADE: f64 = 0.01;
/// Acceleration capability: distance \[m\].
pub const ACCELERATION_DISTANCE: f64 = 100.0;
/// Resolution of the grade searches \[-\] (0.25 %; PBS reports whole percent).
pub const GRADE_RESOLUTION: f64 = 0.0025;
/// Resolution of the speed search \[m/s\] (0.5 km/h).
pub const SPEED_RESOLUTION: f64 = 0.5 / 3.6;
/// The steepest grade searched \[-\] (50 %).
pub const MAX_GRADE: f64 = 0.5;
/// The speed range searched for gradeability B \[m/s\] (5 … 130 km/h).
pub const SPEED_RANGE: (f64, f64) = (5.0 / 3.6, 130.0 / 3.6);

/// Why a longitudinal measure has no value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LongitudinalError {
    /// The vehicle file has no `powertrain` table.
    #[error("`{0}` has no powertrain in its vehicle file")]
    NoPowertrain(String),
    /// A run of the search did not complete.
    #[error("the run at {at} did not complete: {reason} at t = {time:.3} s")]
    DidNotComplete {
        /// The grade or speed of the run, in words.
        at: String,
        /// How it ended.
        reason: String,
        /// When \[s\].
        time: f64,
    },
}

/// A search's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    /// The largest value that passed (grade \[-\], speed \[m/s\]); 0 when none did.
    pub value: f64,
    /// The search reached the top of its range: the value is a lower bound only.
    pub at_least: bool,
    /// Runs it took.
    pub runs: usize,
}

/// The four measures and the road friction they were found on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Longitudinal {
    /// Startability \[-\] (grade).
    pub startability: Found,
    /// Gradeability A \[-\] (grade).
    pub gradeability_a: Found,
    /// Gradeability B \[m/s\].
    pub gradeability_b: Found,
    /// Time to cover 100 m from rest \[s\].
    pub acceleration: f64,
    /// Road friction scale \[-\].
    pub mu: f64,
}

/// One run of a search: which test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Test {
    /// From rest on a grade, the start gear held, up to 15 km/h, for [`START_TIME`].
    Startability,
    /// Rolling at the launch speed on a grade, the start gear held, up to twice that speed,
    /// for [`KEEP_MOVING_TIME`].
    GradeabilityA,
    /// Held at a speed on the 1 % grade (integral at the steady demand), for [`HOLD_TIME`].
    GradeabilityB,
    /// From rest on the level, up to 100 km/h, for 120 s.
    Acceleration,
}

/// The inputs and settings of the run `test` makes at `at` (the grade \[-\] of startability
/// and gradeability A, the speed \[m/s\] of gradeability B; ignored by acceleration) on a
/// road of friction scale `mu`, at full throttle.
pub fn test_run(
    c: &Combination,
    test: Test,
    at: f64,
    mu: f64,
) -> Result<(Inputs, Settings), LongitudinalError> {
    let p = powertrain(c)?;
    let launch = p.launch / p.ratio(p.start_gear) * c.drive_radius();
    let g = GRADEABILITY_B_GRADE;
    let (grade, v0, target, duration, held, integral) = match test {
        Test::Startability => (at, 0.0, 15.0 / 3.6, START_TIME, true, 0.0),
        Test::GradeabilityA => (at, launch, 2.0 * launch, KEEP_MOVING_TIME, true, 0.0),
        Test::GradeabilityB => (g, at, at, HOLD_TIME, false, steady_integral(c, g, at)),
        Test::Acceleration => (0.0, 0.0, 100.0 / 3.6, 120.0, false, 0.0),
    };
    let (mut inputs, s) = setup(c, grade, v0, target, mu, duration, held);
    inputs.speed_integral = integral;
    Ok((inputs, s))
}

/// A straight run through the powertrain from `v0` \[m/s\] on `grade`, at full throttle up to
/// `target` \[m/s\] (the controller may ask any force; the engine's curve and traction
/// control limit it), for `duration` s on a road of friction scale `mu`: its inputs and
/// settings.
fn setup(
    c: &Combination,
    grade: f64,
    v0: f64,
    target: f64,
    mu: f64,
    duration: f64,
    held: bool,
) -> (Inputs, Settings) {
    let mut inputs = Inputs::new(
        SteerInput::Constant { angle: 0.0 },
        SpeedControl::Hold { target },
        v0,
    );
    inputs.speed = SpeedController {
        max_force: Some(1.0e8),
        ..SpeedController::new(SpeedControl::Hold { target })
    };
    if let Some(law) = c.speed_law {
        // The vehicle's own gains, still at full throttle.
        inputs.speed.kp = law.kp;
        inputs.speed.ki = law.ki;
    }
    inputs.road = Road::uniform(grade, 0.0);
    let mut s = Settings::new(duration);
    s.powertrain = true;
    s.hold_start_gear = held;
    s.stop_speed = f64::NEG_INFINITY;
    s.road_friction = mu;
    s.output_interval = 0.05;
    s.method = METHOD;
    (inputs, s)
}

/// Steps the run of [`test_run`] in [`CHECK_INTERVAL`]s, asking `verdict(t, x, v, load)` (time
/// \[s\], the towing unit's station up the road \[m\], its forward speed \[m/s\], and the engine
/// torque over its full-load torque \[-\]) after each: the first answer ends the run; at
/// `duration` it must answer.
fn decide(
    c: &Combination,
    (test, at_value, mu): (Test, f64, f64),
    at: String,
    mut verdict: impl FnMut(f64, f64, f64, f64) -> Option<bool>,
) -> Result<bool, LongitudinalError> {
    let (inputs, s) = test_run(c, test, at_value, mu)?;
    let duration = s.duration;
    let failed = |reason: String, time: f64| LongitudinalError::DidNotComplete {
        at: at.clone(),
        reason,
        time,
    };
    let mut sim = Simulator::with_inputs(c, &inputs, &s).map_err(|e| failed(e.to_string(), 0.0))?;
    let mut t = 0.0;
    loop {
        t = (t + CHECK_INTERVAL).min(duration);
        let step = sim.advance_to(t).map_err(|e| failed(e.to_string(), t))?;
        if let Some(stop) = step.stop {
            return Err(failed(stop.to_string(), step.time));
        }
        let x = sim.output("unit0_x_m").unwrap_or(f64::NAN);
        let v = sim.output("unit0_vx_m_s").unwrap_or(f64::NAN);
        let n = sim.output("engine_speed_rpm").unwrap_or(f64::NAN) * RPM;
        let torque = sim.output("engine_torque_n_m").unwrap_or(f64::NAN);
        let load = torque / powertrain(c)?.full_load(n);
        match verdict(t, x, v, load) {
            Some(pass) => return Ok(pass),
            None if t >= duration => {
                return Err(failed("no verdict at the end time".into(), t));
            }
            None => {}
        }
    }
}

/// The integrator of these runs: DP5 at the default tolerances (traction control is a torque
/// limit, not a stiff slip loop, so the explicit method runs at its usual steps; the
/// 100 m acceleration time is the same to the sample at rtol 1e-8).
pub const METHOD: Method = Method::DormandPrince {
    rtol: 1e-6,
    atol: 1e-8,
    h_max: 0.05,
};

/// How often [`decide`] looks at a run \[s\].
pub const CHECK_INTERVAL: f64 = 0.5;

fn completed(t: &Trajectory, at: String) -> Result<&Trajectory, LongitudinalError> {
    match t.stop {
        StopReason::EndTime => Ok(t),
        ref other => Err(LongitudinalError::DidNotComplete {
            at,
            reason: other.to_string(),
            time: t.stop_time,
        }),
    }
}

/// The largest x in `lo … hi` with `passes(x)` (assumed monotone: passes below a threshold),
/// to `resolution`, searched outwards from `guess`.
///
/// The values it may report are those a plain bisection of `lo … hi` visits: the left ends
/// of the intervals it halves down to `resolution` (the leaves), each computed by the
/// bisection's own halvings, so the answer is the bisection's to the bit. Only the order of
/// the runs differs: the leaf holding `guess` first, then steps of 1, 2, 4 … leaves up (while
/// it passes) or down (while it fails) until the threshold is bracketed, then bisection of
/// the bracket. A guess within a few leaves of the threshold takes 2–6 runs where the plain
/// bisection takes ⌈log₂((hi − lo)/resolution)⌉ + 2. As the bisection does, it reports `hi`
/// (`at_least`) when `hi` passes and 0 when `lo` fails.
fn largest(
    lo: f64,
    hi: f64,
    resolution: f64,
    guess: f64,
    mut passes: impl FnMut(f64) -> Result<bool, LongitudinalError>,
) -> Result<Found, LongitudinalError> {
    // Depth of the bisection: halvings until an interval is no wider than the resolution.
    // (Along the leftmost halvings; the other intervals' widths at a depth differ from these
    // by rounding only.)
    let mut levels = 0u32;
    let mut b = hi;
    while b - lo > resolution {
        b = 0.5 * (lo + b);
        levels += 1;
    }
    let leaves = 1usize << levels;
    // The left end of leaf k (k = leaves: hi), by the halvings that lead to it.
    let leaf = |k: usize| -> f64 {
        if k >= leaves {
            return hi;
        }
        let (mut a, mut b) = (lo, hi);
        for bit in (0..levels).rev() {
            let mid = 0.5 * (a + b);
            if k >> bit & 1 == 1 {
                a = mid;
            } else {
                b = mid;
            }
        }
        a
    };
    let mut runs = 0;
    let mut check = |k: usize| {
        runs += 1;
        passes(leaf(k))
    };
    let start = if guess.is_finite() && hi > lo {
        (((guess - lo) / (hi - lo)).clamp(0.0, 1.0) * leaves as f64) as usize
    } else {
        0
    }
    .min(leaves - 1);
    // A bracket good < bad: leaf `good` passes, leaf `bad` fails.
    let (mut good, mut bad);
    if check(start)? {
        good = start;
        let mut step = 1;
        loop {
            let k = (good + step).min(leaves);
            if !check(k)? {
                bad = k;
                break;
            }
            if k == leaves {
                return Ok(Found {
                    value: hi,
                    at_least: true,
                    runs,
                });
            }
            good = k;
            step *= 2;
        }
    } else {
        bad = start;
        let mut step = 1;
        loop {
            let k = bad.saturating_sub(step);
            if check(k)? {
                good = k;
                break;
            }
            if k == 0 {
                return Ok(Found {
                    value: 0.0,
                    at_least: false,
                    runs,
                });
            }
            bad = k;
            step *= 2;
        }
    }
    while bad - good > 1 {
        let mid = (good + bad) / 2;
        if check(mid)? {
            good = mid;
        } else {
            bad = mid;
        }
    }
    Ok(Found {
        value: leaf(good),
        at_least: false,
        runs,
    })
}

/// The drive force against the road at `speed` \[m/s\] on `grade` \[-\]: m g sin θ, each
/// axle's rolling resistance on its static load times cos θ, and every unit's drag \[N\].
fn resistance(c: &Combination, grade: f64, speed: f64) -> f64 {
    let theta = libm::atan(grade);
    let m = c.total_mass();
    let rolling: f64 = c
        .units
        .iter()
        .flat_map(|u| &u.axles)
        .map(|a| a.wheel.rolling_resistance * a.static_load)
        .sum();
    let drag: f64 = c
        .units
        .iter()
        .filter_map(|u| u.aero)
        .map(|a| a.coefficient * speed * speed)
        .sum();
    m * crate::loads::GRAVITY * libm::sin(theta) + rolling * libm::cos(theta) + drag
}

/// Where the grade searches start \[-\]: the steepest grade whose [`resistance`] at rest the
/// start gear overcomes, with the engine's full-load torque at the launch speed through the
/// gear, or the driven tyres' peak force at their static loads if that is less. A first
/// guess only (it leaves out the clutch, the load shift on the grade and traction control):
/// the runs decide.
fn start_gear_grade(c: &Combination, p: &crate::powertrain::Powertrain, mu: f64) -> f64 {
    let g = p.start_gear;
    let engine = p.full_load(p.launch) * p.ratio(g) * p.efficiency(g) / c.drive_radius();
    let force = engine.min(driven_peak(c, mu).0);
    // The largest grade with resistance ≤ force: resistance rises with the grade up to 45°.
    let (mut a, mut b) = (0.0, 1.0);
    for _ in 0..50 {
        let mid = 0.5 * (a + b);
        if resistance(c, mid, 0.0) <= force {
            a = mid;
        } else {
            b = mid;
        }
    }
    a
}

/// Where the gradeability-B search starts \[m/s\]: the highest speed at which the engine's
/// peak power through the top gear meets the [`resistance`] on the 1 % grade, and the top
/// gear reaches with the engine at its last full-load speed. A first guess only.
fn power_limited_speed(c: &Combination, p: &crate::powertrain::Powertrain) -> f64 {
    let top = p.ratios.len() - 1;
    let power = p.curve.iter().map(|&(n, t)| n * t).fold(0.0, f64::max) * p.efficiency(top);
    let n_max = p.curve.last().map_or(0.0, |&(n, _)| n);
    let reach = n_max / p.ratio(top) * c.drive_radius();
    let (mut a, mut b) = SPEED_RANGE;
    for _ in 0..50 {
        let mid = 0.5 * (a + b);
        if mid * resistance(c, GRADEABILITY_B_GRADE, mid) <= power {
            a = mid;
        } else {
            b = mid;
        }
    }
    a.min(reach)
}

fn powertrain(c: &Combination) -> Result<&crate::powertrain::Powertrain, LongitudinalError> {
    c.powertrain
        .as_ref()
        .ok_or_else(|| LongitudinalError::NoPowertrain(c.name.clone()))
}

/// Whether the combination, standing on `grade`, climbs [`START_DISTANCE`] in [`START_TIME`].
///
/// It ends as soon as it has climbed the distance, or when it has not moved 0.1 m after 10 s
/// (the clutch long engaged, the drive wheels spinning or the clutch slipping in place).
pub fn starts(c: &Combination, grade: f64, mu: f64) -> Result<bool, LongitudinalError> {
    decide(
        c,
        (Test::Startability, grade, mu),
        format!("{:.1} % (startability)", 100.0 * grade),
        |t, x, _, _| {
            if x >= START_DISTANCE {
                Some(true)
            } else if (t >= 10.0 && x < 0.1) || t >= START_TIME {
                Some(false)
            } else {
                None
            }
        },
    )
}

/// Whether, rolling at the launch speed in its start gear on `grade` at full throttle, it is
/// still moving forward after [`KEEP_MOVING_TIME`].
///
/// Moving means forward speed above 0.05 m/s and 0.25 m gained over the last 5 s; a run that
/// has stopped (or rolls back) ends there as failed.
pub fn keeps_moving(c: &Combination, grade: f64, mu: f64) -> Result<bool, LongitudinalError> {
    let mut history: Vec<(f64, f64)> = Vec::new();
    decide(
        c,
        (Test::GradeabilityA, grade, mu),
        format!("{:.1} % (gradeability A)", 100.0 * grade),
        |t, x, v, _| {
            history.push((t, x));
            let before = history
                .iter()
                .rev()
                .find(|(tt, _)| *tt <= t - 5.0)
                .map(|&(_, x)| x);
            let moving = v > 0.05 && before.is_none_or(|b| x - b > 0.25);
            if !moving {
                Some(false)
            } else if t >= KEEP_MOVING_TIME {
                Some(true)
            } else {
                None
            }
        },
    )
}

/// Whether it holds `speed` \[m/s\] on the 1 % grade.
///
/// A speed more than 2 km/h short after a third of the time ends the run as failed.
pub fn holds(c: &Combination, speed: f64, mu: f64) -> Result<bool, LongitudinalError> {
    decide(
        c,
        (Test::GradeabilityB, speed, mu),
        format!("{:.1} km/h (gradeability B)", 3.6 * speed),
        |t, _, v, load| {
            if t >= HOLD_TIME / 3.0 && v < speed - 2.0 / 3.6 {
                Some(false)
            } else if t >= HOLD_TIME {
                Some(v >= speed - HOLD_TOLERANCE && load <= 1.0 - HOLD_MARGIN)
            } else {
                None
            }
        },
    )
}

/// The speed controller's integral that asks for the steady drive force at `speed` \[m/s\] on
/// `grade` from t = 0: the [`resistance`] over m k_i \[m\].
fn steady_integral(c: &Combination, grade: f64, speed: f64) -> f64 {
    let force = resistance(c, grade, speed);
    let ki = c.speed_law.map_or(1.0, |l| l.ki);
    if ki > 0.0 {
        force / (c.total_mass() * ki)
    } else {
        0.0
    }
}

/// Time to cover [`ACCELERATION_DISTANCE`] from rest on the level \[s\] (interpolated between
/// samples).
pub fn acceleration_time(c: &Combination, mu: f64) -> Result<f64, LongitudinalError> {
    acceleration_run(c, mu).map(|(time, _)| time)
}

/// [`acceleration_time`] with its run: 40 s from rest, or 120 s when 40 s do not reach
/// [`ACCELERATION_DISTANCE`].
pub fn acceleration_run(c: &Combination, mu: f64) -> Result<(f64, Trajectory), LongitudinalError> {
    let (inputs, mut s) = test_run(c, Test::Acceleration, 0.0, mu)?;
    let at = || "rest (acceleration)".to_string();
    for duration in [40.0, 120.0] {
        s.duration = duration;
        let t = simulate(c, &inputs, &s);
        completed(&t, at())?;
        let (time, x) = (t.get("t_s"), t.get("unit0_x_m"));
        if let Some(k) = x.iter().position(|&x| x >= ACCELERATION_DISTANCE) {
            let f = (ACCELERATION_DISTANCE - x[k - 1]) / (x[k] - x[k - 1]);
            let reached = time[k - 1] + f * (time[k] - time[k - 1]);
            return Ok((reached, t));
        }
        if duration == 120.0 {
            return Err(LongitudinalError::DidNotComplete {
                at: at(),
                reason: format!("covered {:.1} m in 120 s", x[x.len() - 1]),
                time: 120.0,
            });
        }
    }
    unreachable!("the last duration returns")
}

/// The run of the startability search at `grade` \[-\] (for the report's plots).
pub fn startability_run(
    c: &Combination,
    grade: f64,
    mu: f64,
) -> Result<Trajectory, LongitudinalError> {
    let (inputs, s) = test_run(c, Test::Startability, grade, mu)?;
    let t = simulate(c, &inputs, &s);
    completed(&t, format!("{:.1} % (startability)", 100.0 * grade))?;
    Ok(t)
}

/// Startability \[-\] on a road of friction scale `mu`.
pub fn startability(c: &Combination, mu: f64) -> Result<Found, LongitudinalError> {
    let guess = start_gear_grade(c, powertrain(c)?, mu);
    largest(0.0, MAX_GRADE, GRADE_RESOLUTION, guess, |g| {
        starts(c, g, mu)
    })
}

/// Gradeability A \[-\].
pub fn gradeability_a(c: &Combination, mu: f64) -> Result<Found, LongitudinalError> {
    let guess = start_gear_grade(c, powertrain(c)?, mu);
    largest(0.0, MAX_GRADE, GRADE_RESOLUTION, guess, |g| {
        keeps_moving(c, g, mu)
    })
}

/// Gradeability B \[m/s\].
pub fn gradeability_b(c: &Combination, mu: f64) -> Result<Found, LongitudinalError> {
    let guess = power_limited_speed(c, powertrain(c)?);
    let (lo, hi) = SPEED_RANGE;
    largest(lo, hi, SPEED_RESOLUTION, guess, |v| holds(c, v, mu))
}

/// The road friction on which the driven tyres' realised peak longitudinal friction at their
/// static loads is `mu_peak` on average \[-\] (the Swedish draft's μ = 0.35: 0.35 for tyres
/// that realise the road, as the presets' do); `None` without a driven axle.
pub fn friction_for_peak(c: &Combination, mu_peak: f64) -> Option<f64> {
    let dry = crate::DRY_ROAD_FRICTION;
    let (force, load) = driven_peak(c, dry);
    (force > 0.0).then(|| mu_peak * load / force * dry)
}

/// The driven tyres at their static loads on a road of friction `mu`: the sum of their peak
/// longitudinal forces and the sum of their loads \[N, N\].
fn driven_peak(c: &Combination, mu: f64) -> (f64, f64) {
    let wheels = crate::forces::WheelForces::<f64>::new(c);
    c.wheels
        .iter()
        .enumerate()
        .filter(|(_, wheel)| c.axle_of(wheel).driven)
        .fold((0.0, 0.0), |(force, load), (w, wheel)| {
            (
                force
                    + wheels.peak_longitudinal(w, wheel.static_load, mu / crate::DRY_ROAD_FRICTION),
                load + wheel.static_load,
            )
        })
}

/// The four searches as an assessment runs them, each with its own outcome (one that fails
/// leaves the others their values).
#[derive(Debug, Clone, PartialEq)]
pub struct Searches {
    /// Startability \[-\], and the road friction it ran on \[-\] (the rules may ask for their
    /// own road).
    pub startability: (Result<Found, LongitudinalError>, f64),
    /// Gradeability A \[-\].
    pub gradeability_a: Result<Found, LongitudinalError>,
    /// Gradeability B \[m/s\].
    pub gradeability_b: Result<Found, LongitudinalError>,
    /// Time to cover 100 m from rest \[s\].
    pub acceleration: Result<f64, LongitudinalError>,
    /// Road friction of the other three \[-\].
    pub mu: f64,
}

/// All four, one after the other (the front ends run the four functions side by side).
pub fn longitudinal(c: &Combination, mu: f64) -> Result<Longitudinal, LongitudinalError> {
    Ok(Longitudinal {
        startability: startability(c, mu)?,
        gradeability_a: gradeability_a(c, mu)?,
        gradeability_b: gradeability_b(c, mu)?,
        acceleration: acceleration_time(c, mu)?,
        mu,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plain bisection the searches used to run: `hi`, then `lo`, then halving.
    fn bisection(
        lo: f64,
        hi: f64,
        resolution: f64,
        passes: impl Fn(f64) -> bool,
    ) -> (f64, bool, usize) {
        if passes(hi) {
            return (hi, true, 1);
        }
        if !passes(lo) {
            return (0.0, false, 2);
        }
        let (mut good, mut bad, mut runs) = (lo, hi, 2);
        while bad - good > resolution {
            let mid = 0.5 * (good + bad);
            runs += 1;
            if passes(mid) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        (good, false, runs)
    }

    #[test]
    fn the_search_from_a_guess_reports_the_plain_bisections_value_to_the_bit() {
        // The grade range and the speed range (whose halvings round), thresholds across the
        // range and beyond both ends, guesses good, poor and absurd.
        let ranges = [
            (0.0, MAX_GRADE, GRADE_RESOLUTION),
            (SPEED_RANGE.0, SPEED_RANGE.1, SPEED_RESOLUTION),
        ];
        for (lo, hi, res) in ranges {
            let mut saved = 0i64;
            for k in -3..=103 {
                let threshold = lo + (hi - lo) * (k as f64 / 100.0 + 0.0013);
                let passes = |x: f64| x <= threshold;
                let (value, at_least, plain_runs) = bisection(lo, hi, res, passes);
                for guess in [
                    threshold,
                    threshold + 3.0 * res,
                    threshold - 7.0 * res,
                    lo,
                    hi,
                    -1e9,
                    f64::NAN,
                ] {
                    let found = largest(lo, hi, res, guess, |x| Ok(passes(x))).unwrap();
                    assert_eq!(
                        (found.value.to_bits(), found.at_least),
                        (value.to_bits(), at_least),
                        "threshold {threshold}, guess {guess}: {found:?}"
                    );
                    if guess == threshold {
                        assert!(found.runs <= 3, "a right guess takes {} runs", found.runs);
                        saved += plain_runs as i64 - found.runs as i64;
                    }
                    // However poor the guess, at most twice the levels plus two.
                    assert!(found.runs <= 2 * 8 + 2, "{} runs", found.runs);
                }
            }
            assert!(saved > 0);
        }
    }

    #[test]
    fn the_first_guesses_fall_near_the_searched_values_of_the_ems() {
        // The searched values on the dry road (docs/measures.md): startability 14.65 %,
        // gradeability A 14.45 %, gradeability B 103.6 km/h. A guess only saves runs; these
        // bound how many.
        let c = crate::vehicle::presets::load(crate::vehicle::presets::DEFAULT)
            .unwrap()
            .unwrap();
        let p = c.powertrain.as_ref().unwrap();
        let grade = start_gear_grade(&c, p, crate::DRY_ROAD_FRICTION);
        assert!((grade - 0.146).abs() < 0.005, "start-gear grade {grade}");
        let speed = power_limited_speed(&c, p) * 3.6;
        assert!(
            (speed - 103.6).abs() < 3.0,
            "power-limited speed {speed} km/h"
        );
    }
}
