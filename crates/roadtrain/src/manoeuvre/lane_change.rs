//! Single lane changes at speed (docs/standards.md).

use std::f64::consts::TAU;

use super::{
    calibrated, following, open_loop, positive, settings, End, Manoeuvre, ManoeuvreError, Param,
    Run, Values,
};
use crate::driver::{Path, ReferencePoint, SteerInput};
use crate::loads::GRAVITY;
use crate::measure::peak;
use crate::sim::simulate;
use crate::trajectory::Trajectory;
use crate::vehicle::Combination;

/// PBS / SAE J2179 lane change: the steer axle follows a path whose lateral acceleration is
/// one sine period.
pub const PBS_LANE_CHANGE: Manoeuvre = Manoeuvre {
    name: "pbs-lane-change",
    summary: "PBS / SAE J2179 single lane change: the steer-axle centre follows a path of one sine period of lateral acceleration at 0.4 Hz and 88 km/h, its amplitude set so the steer axle's peak a_y is 0.15 g within 1 %, the driver's path corrected run by run until the steer axle keeps to the prescribed path (RA, HSTO, steer-axle path error)",
    params: &[
        Param { key: "speed_kmh", unit: "km/h", default: 88.0, doc: "speed (PBS; secondary source)" },
        Param { key: "ay_g", unit: "g", default: 0.15, doc: "peak lateral acceleration of the steer axle (PBS; secondary source)" },
        Param { key: "frequency_hz", unit: "Hz", default: 0.4, doc: "frequency of the sine (PBS; secondary source, OpenPBS)" },
        Param { key: "calibrate", unit: "0/1", default: 1.0, doc: "1: up to eight runs scale the path's amplitude by target/peak until the steer axle's peak a_y is within 0.5 % of ay_g, and shift the driver's path by the steer axle's miss until it keeps within 10 mm of the prescribed path; 0: one run on the path whose own a_y is ay_g" },
        Param { key: "lead_s", unit: "s", default: 2.0, doc: "straight running before the lane change" },
        Param { key: "settle_s", unit: "s", default: 8.0, doc: "straight running after it" },
    ],
    end: End::EndTime,
    build: pbs_lane_change,
};

/// Runs that correct the driver's path, at most.
const ITERATIONS: usize = 8;

/// How far ahead (in time of travel) the steer axle's miss corrects the driver's path: about
/// the driver's and the tyres' lag \[s\].
const LEARNING_LEAD: f64 = 0.2;

/// Moving average of `x` over ±`half` samples (fewer at the ends).
fn smoothed(x: &[f64], half: usize) -> Vec<f64> {
    (0..x.len())
        .map(|k| {
            let (a, b) = (k.saturating_sub(half), (k + half + 1).min(x.len()));
            x[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// Spacing of the corrected path's waypoints \[m\].
const WAYPOINT_SPACING: f64 = 0.5;

fn pbs_lane_change(c: &Combination, v: &Values, name: &str) -> Result<Run, ManoeuvreError> {
    let speed = positive(name, v, "speed_kmh")? / 3.6;
    let target = positive(name, v, "ay_g")? * GRAVITY;
    let f = positive(name, v, "frequency_hz")?;
    let lead = v.get("lead_s").max(0.0);
    let settle = v.get("settle_s").max(0.0);
    let duration = lead + 1.0 / f + settle;
    let sign = v.get("direction");
    // κ(s) = (A/u²) sin(2π f s/u) over one period: at speed u along it the lateral
    // acceleration is A sin(2π f t), and the offset A/(2π f²).
    let prescribed = |a: f64| -> Path {
        let mut b = Path::builder(0.0, 0.0, 0.0);
        b.straight(lead * speed)
            .curve(speed / f, |s| {
                sign * a / (speed * speed) * libm::sin(TAU * f * s / speed)
            })
            .straight((settle + 2.0) * speed);
        b.build()
    };
    let make = |driven: Path, nominal: Option<Path>| -> Result<Run, ManoeuvreError> {
        Ok(Run {
            inputs: following(c, name, driven, ReferencePoint::SteerAxleCentre, speed)?,
            settings: settings(duration, v),
            prescribed: nominal,
        })
    };
    if v.get("calibrate") == 0.0 {
        return make(prescribed(target), None);
    }
    // The driver lags and the tyres slip, so the steer axle misses the path by 0.1–0.2 m and
    // its peak a_y differs from the path's. Each run shifts the driver's path by the steer
    // axle's lateral miss (iterative learning on the path: the miss 0.2 s of travel ahead, for
    // the driver's lag, smoothed over ±2 m), and, once the miss is below 30 mm, scales the
    // prescribed path's amplitude by target/peak; it stops when the miss is within 10 mm and
    // the peak within 0.5 % of the target.
    let mut a = target;
    let mut nominal = prescribed(a);
    let mut shift: Vec<f64> = Vec::new();
    let mut run = make(nominal.clone(), Some(nominal.clone()))?;
    let lead = (LEARNING_LEAD * speed / WAYPOINT_SPACING).round() as usize;
    // The best run so far (by its miss, then its peak's error), and the learning gain, halved
    // whenever a run misses by more than the one before.
    let mut best: Option<(f64, Run)> = None;
    let mut gain = 1.0;
    let mut last = f64::INFINITY;
    for _ in 0..ITERATIONS {
        let t = simulate(c, &run.inputs, &run.settings);
        // A run that does not reach its end teaches nothing: keep the best complete one (or
        // this, which the assessment will call incomplete).
        if t.stop != crate::trajectory::StopReason::EndTime {
            break;
        }
        let miss = steer_axle_miss(&t, &nominal, WAYPOINT_SPACING);
        let worst = miss.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        let ratio = peak(&t, "steer_axle_ay_m_s2") / target;
        if miss.is_empty() || !worst.is_finite() || ratio.is_nan() || ratio <= 0.0 {
            break;
        }
        let score = worst.max(0.010) + (ratio - 1.0).abs();
        if best.as_ref().is_none_or(|(b, _)| score < *b) {
            best = Some((score, run.clone()));
        }
        if worst < 0.010 && (ratio - 1.0).abs() < 0.005 {
            break;
        }
        if worst > last {
            gain *= 0.5;
        }
        last = worst;
        if worst < 0.030 {
            a /= ratio;
            nominal = prescribed(a);
        }
        shift.resize(miss.len(), 0.0);
        for (k, d) in shift.iter_mut().enumerate() {
            *d -= gain * miss[(k + lead).min(miss.len() - 1)];
        }
        let smooth = smoothed(&shift, (2.0 / WAYPOINT_SPACING) as usize);
        let points: Vec<(f64, f64)> = smooth
            .iter()
            .enumerate()
            .map(|(k, d)| {
                let q = nominal.at(k as f64 * WAYPOINT_SPACING);
                (
                    q.x - d * libm::sin(q.heading),
                    q.y + d * libm::cos(q.heading),
                )
            })
            .collect();
        let driven = Path::from_waypoints(&points).map_err(|e| ManoeuvreError {
            manoeuvre: name.to_string(),
            message: format!("the corrected lane-change path: {e}"),
        })?;
        run = make(driven, Some(nominal.clone()))?;
    }
    Ok(best.map_or(run, |(_, r)| r))
}

/// The steer axle's lateral miss of `path` (left positive) at stations `spacing` apart along
/// it, from the run's steer-axle positions (the path's origin at the steer axle at t = 0);
/// stations the run did not reach keep the last miss.
pub fn steer_axle_miss(t: &Trajectory, path: &Path, spacing: f64) -> Vec<f64> {
    let (Some(x), Some(y)) = (t.column("steer_axle_x_m"), t.column("steer_axle_y_m")) else {
        return Vec::new();
    };
    if x.is_empty() {
        return Vec::new();
    }
    let (x0, y0) = (x[0], y[0]);
    // (station, miss) of every sample.
    let mut hint = 0.0;
    let samples: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .map(|(&xi, &yi)| {
            let (s, e) = path.project(xi - x0, yi - y0, hint, 2.0);
            hint = s;
            (s, e)
        })
        .collect();
    let n = (path.length() / spacing) as usize + 1;
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    for k in 0..n {
        let s = k as f64 * spacing;
        while j + 1 < samples.len() && samples[j + 1].0 < s {
            j += 1;
        }
        let e = match (samples.get(j), samples.get(j + 1)) {
            (Some(&(s0, e0)), Some(&(s1, e1))) if s1 > s0 && s >= s0 => {
                e0 + (e1 - e0) * ((s - s0) / (s1 - s0)).min(1.0)
            }
            (Some(&(_, e0)), _) => e0,
            _ => 0.0,
        };
        out.push(e);
    }
    out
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
            prescribed: None,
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
        |t| peak(t, "unit0_ay_m_s2"),
    )
}
