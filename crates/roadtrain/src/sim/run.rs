//! A whole run: [`simulate`] and its variants, and the stepping loop that samples the output on
//! a fixed grid from the dense output.

use super::inputs::Inputs;
use super::model::Model;
use super::recorder::{Recorder, Sink};
use super::settings::{Method, Settings};
use super::stepping::Core;
use crate::trajectory::{Column, Event, StopReason, Trajectory};
use crate::vehicle::Combination;

/// Simulates `combination` driven by `inputs` for `settings.duration` seconds, from
/// straight running at `inputs.initial_speed` ([`Model::initial_state`]).
pub fn simulate(combination: &Combination, inputs: &Inputs, settings: &Settings) -> Trajectory {
    let model: Model = Model::new(combination, inputs, settings);
    let y0 = model.initial_state(inputs.initial_speed);
    simulate_from(combination, inputs, settings, &y0)
}

/// Simulates from the state `y0` (laid out as [`Model::state_kinds`] says; e.g. an
/// equilibrium found by `stability::equilibrium`).
///
/// # Panics
/// If `y0` does not have [`Model::state_len`] entries.
pub fn simulate_from(
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
    y0: &[f64],
) -> Trajectory {
    simulate_into(combination, inputs, settings, y0, None)
}

/// The output columns (names with units) a run of `combination` under `inputs` and
/// `settings` records, in order (`docs/output-columns.md`).
pub fn output_columns(
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
) -> Vec<Column> {
    let model: Model = Model::new(combination, inputs, settings);
    Recorder::new(&model, None).columns
}

/// Simulates like [`simulate`], passing every sample to `sink` as it is recorded instead of
/// keeping it: memory does not grow with the duration. The trajectory returned has the column
/// names and units, no values.
pub fn simulate_streaming(
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
    sink: Sink<'_>,
) -> Trajectory {
    let model: Model = Model::new(combination, inputs, settings);
    let y0 = model.initial_state(inputs.initial_speed);
    simulate_into(combination, inputs, settings, &y0, Some(sink))
}

fn simulate_into(
    combination: &Combination,
    inputs: &Inputs,
    settings: &Settings,
    y0: &[f64],
    sink: Option<Sink<'_>>,
) -> Trajectory {
    let mut core = Core::new(combination, inputs, settings, y0);
    run(&mut core, settings, sink)
}

/// The stop of a run whose fixed RK4 step `h` \[s\] is beyond the stability region of one of
/// its damped modes at its state `y` now ([`crate::integrate::rk4_limit`]), if it is.
fn rk4_unstable(core: &mut Core, y: &[f64], h: f64) -> Option<StopReason> {
    let t = core.t();
    let (l, h_ok) = crate::integrate::rk4_limit::unstable_mode(&mut core.model, t, y, h)?;
    Some(StopReason::Diverged {
        reason: format!(
            "numerically unstable at t = {}: the fixed RK4 step {} s amplifies the mode λ = {:.4} {} {:.4}i 1/s (RK4 holds it up to {:.3e} s; an adaptive method chooses its own)",
            crate::number::short(t),
            crate::number::short(h),
            l.re,
            if l.im < 0.0 { '−' } else { '+' },
            l.im.abs(),
            h_ok
        ),
    })
}

/// Below this speed a fixed-step RK4 run is not checked again for its stability \[m/s\]: the
/// run ends at the stop speed soon after.
const RK4_CHECK_MIN_SPEED: f64 = 0.5;

/// The stepping loop of [`simulate`]: steps onto input breakpoints, samples on a fixed grid
/// from the dense output, and locates events on the dense output: articulation limit and stop
/// speed end the run; wheel lift is recorded (or ends it with `stop_on_wheel_lift`).
fn run(core: &mut Core, settings: &Settings, sink: Option<Sink<'_>>) -> Trajectory {
    let end = settings.duration;
    let dt = settings.output_interval;
    let mut recorder = Recorder::new(&core.model, sink);
    let mut k_sample = 1usize;
    let mut stop = StopReason::EndTime;
    let mut stop_time = end;
    let y0 = core.stepper.y().to_vec();
    if let Err(s) = recorder.record(&mut core.model, 0.0, &y0) {
        stop = s;
        stop_time = 0.0;
    }
    // A fixed step beyond RK4's stability for the run's damped modes gives a run that stays
    // finite and means nothing: checked at the start, and again each time the speed has
    // halved since the last check (the wheels' modes stiffen as the speed falls).
    let vx = core.model.combination().n_units() + 2;
    let mut checked_speed = y0[vx].abs();
    if let (Method::Rk4 { h }, StopReason::EndTime) = (settings.method, &stop) {
        if let Some(s) = rk4_unstable(core, &y0, h) {
            stop = s;
            stop_time = core.t();
        }
    }
    let mut buf = vec![0.0; y0.len()];
    while matches!(stop, StopReason::EndTime) && core.t() < end {
        let step = match core.step(end) {
            Ok(s) => s,
            Err((s, t)) => {
                stop = s;
                stop_time = t;
                break;
            }
        };
        let t_upto = step.upto();
        while (k_sample as f64) * dt <= t_upto + 1e-12 * end.max(1.0) {
            let ts = (k_sample as f64 * dt).min(end);
            core.stepper.dense(ts, &mut buf);
            if let Err(s) = recorder.record(&mut core.model, ts, &buf) {
                stop = s;
                stop_time = ts;
                break;
            }
            k_sample += 1;
            core.check_wheels(ts, &recorder.friction_use);
        }
        if !matches!(stop, StopReason::EndTime) {
            break;
        }
        if let Method::Rk4 { h } = settings.method {
            let v = core.stepper.y()[vx].abs();
            if v < 0.5 * checked_speed && v > RK4_CHECK_MIN_SPEED {
                checked_speed = v;
                let y = core.stepper.y().to_vec();
                if let Some(s) = rk4_unstable(core, &y, h) {
                    stop = s;
                    stop_time = core.t();
                    break;
                }
            }
        }
        if let Some((te, which)) = step.stop {
            core.stepper.dense(te, &mut buf);
            if let Err(s) = recorder.record(&mut core.model, te, &buf) {
                stop = s;
                stop_time = te;
                break;
            }
            stop = core.stop_reason(which, &buf);
            stop_time = te;
            break;
        }
        core.finish(&step);
    }
    if matches!(stop, StopReason::EndTime) && recorder.last_t < end - 1e-12 {
        let y = core.stepper.y().to_vec();
        if let Err(s) = recorder.record(&mut core.model, end, &y) {
            stop = s;
            stop_time = end;
        }
    }
    let mut log = std::mem::take(&mut core.log);
    if !matches!(stop, StopReason::EndTime) {
        log.push(Event {
            time: stop_time,
            what: stop.to_string(),
        });
    }
    let stepper = &core.stepper;
    let n_steps = core.n_steps;
    Trajectory {
        samples: recorder.samples,
        columns: recorder.columns,
        stop,
        stop_time,
        events: log,
        n_rhs: stepper.n_rhs(),
        n_steps,
    }
}
