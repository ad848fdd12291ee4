//! Anti-lock braking (`docs/model.md`, "Anti-lock braking"): a slip controller on every braked hub of an
//! axle fitted with ABS, sampled every [`CYCLE`] s.
//!
//! Each channel (one hub) measures its braking slip s = (v_x − Ω r_e)/max(v_x, [`SLIP_FLOOR`])
//! from the wheel speed and the contact's true forward speed (an ideal reference speed), and
//! caps the hub's brake torque T_b = min(T_demand, C(t)). The cap C is piecewise linear in
//! time, its rate chosen at each sample by a three-phase threshold law with hysteresis around
//! the tyre's peak slip s* (the slip of the largest braking force at the hub's static load on
//! the run's road):
//!
//! - **release** (s > [`RELEASE`]·s*): C falls at [`RELEASE_RATE`] × T_peak per second, where
//!   T_peak = μ_x,peak F_z,static r_e is the torque the hub's tyres can take at the peak;
//! - **build** (s < [`BUILD`]·s*): C rises at [`APPLY_RATE`] × T_peak per second, and the
//!   channel lets go (no cap) once C reaches the demand;
//! - **hold** in between.
//!
//! A channel starts regulating at the first sample where s > [`RELEASE`]·s*, from the demand
//! at that time, and below [`CUT_OUT`] holds its cap to the stop. The cap is continuous in
//! time and changes its slope only at the samples, where the integrator is restarted; between
//! samples the model is smooth.

use crate::drive::{Driveline, Hub};
use crate::forces::WheelForces;
use crate::scalar::Scalar;
use crate::vehicle::Combination;

/// Controller sample period \[s\] (100 Hz).
pub const CYCLE: f64 = 0.01;
/// Release above this multiple of the peak slip \[-\].
pub const RELEASE: f64 = 1.2;
/// Build below this multiple of the peak slip \[-\].
pub const BUILD: f64 = 0.8;
/// Release rate, in the hub's peak torque per second \[1/s\] (the peak torque released in
/// 0.1 s).
pub const RELEASE_RATE: f64 = 10.0;
/// Apply rate, in the hub's peak torque per second \[1/s\] (the peak torque built in 0.25 s).
pub const APPLY_RATE: f64 = 4.0;
/// Forward speed below which the slip is measured against this speed instead \[m/s\]: at
/// low speed the thresholds become wheel-speed differences (1.2 s* · 4 m/s ≈ 0.6 m/s).
pub const SLIP_FLOOR: f64 = 4.0;
/// Below this forward speed a channel stops modulating and holds its cap \[m/s\] (15 km/h,
/// the speed below which UN R13 Annex 13 lets controlled wheels lock; at walking speed the
/// lightly damped hub–tyre mode would otherwise be pumped by the modulation).
pub const CUT_OUT: f64 = 15.0 / 3.6;

/// A hub's set points: its tyres' peak braking slip at their static loads on a
/// road of friction scale `friction`, and the brake torque they take there \[N·m\].
pub fn set_points<T: Scalar>(
    wheels: &WheelForces<T>,
    c: &Combination,
    hub: &Hub,
    friction: f64,
) -> (f64, f64) {
    let mut slip: f64 = 0.0;
    let mut force = 0.0;
    for &w in &hub.wheels[..hub.n_wheels] {
        let (s, f) = wheels.braking_peak(w, c.wheels[w].static_load, friction);
        slip = slip.max(s);
        force += f;
    }
    (slip, force * hub.radius)
}

/// What one channel does over the current cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// Not regulating: the demand passes.
    Off,
    /// Cap falling.
    Release,
    /// Cap held.
    Hold,
    /// Cap rising.
    Build,
}

/// One hub's controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channel {
    /// The hub it brakes.
    pub hub: usize,
    /// Peak braking slip s* of its tyres at their static load \[-\].
    pub peak_slip: f64,
    /// Brake torque its tyres take at the peak, T_peak \[N·m\].
    pub peak_torque: f64,
    /// What it does over the current cycle.
    pub phase: Phase,
    /// Cap at the cycle's start \[N·m\].
    cap: f64,
    /// Cap rate over the cycle \[N·m/s\].
    rate: f64,
    /// Whether it has regulated yet in this run (for the event log).
    pub engaged: bool,
}

impl Channel {
    /// Its cap `dt` \[s\] into the current cycle \[N·m\] (∞ while it does not regulate).
    #[inline]
    fn cap_at(&self, dt: f64) -> f64 {
        if self.phase == Phase::Off {
            f64::INFINITY
        } else {
            (self.cap + self.rate * dt).max(0.0)
        }
    }
}

/// The controllers of a run: their channels and the sample clock.
#[derive(Debug, Clone, PartialEq)]
pub struct Abs {
    /// One channel per hub with ABS.
    pub channels: Vec<Channel>,
    /// Channel of each hub, if it has one.
    of_hub: Vec<Option<usize>>,
    /// Samples taken; the current cycle started at `samples · CYCLE` (or 0).
    samples: u64,
}

/// What a channel measured at a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Braking slip s (positive while braking) \[-\].
    pub slip: f64,
    /// Forward speed of the hub's contacts \[m/s\].
    pub speed: f64,
    /// Brake torque the driver or the brake applications ask for \[N·m\].
    pub demand: f64,
}

impl Abs {
    /// Controllers on the braked hubs of axles fitted with ABS (`fitted[h]`), with their peak
    /// slips and torques (`peaks[h]` = (s*, T_peak)); `None` if no hub has one.
    pub fn new(driveline: &Driveline, fitted: &[bool], peaks: &[(f64, f64)]) -> Option<Abs> {
        let mut of_hub = vec![None; driveline.len()];
        let mut channels = Vec::new();
        for (h, hub) in driveline.hubs.iter().enumerate() {
            if hub.braked && fitted[h] {
                of_hub[h] = Some(channels.len());
                channels.push(Channel {
                    hub: h,
                    peak_slip: peaks[h].0,
                    peak_torque: peaks[h].1,
                    phase: Phase::Off,
                    cap: f64::INFINITY,
                    rate: 0.0,
                    engaged: false,
                });
            }
        }
        (!channels.is_empty()).then_some(Abs {
            channels,
            of_hub,
            samples: 0,
        })
    }

    /// Start of the current cycle \[s\].
    fn since(&self) -> f64 {
        self.samples as f64 * CYCLE
    }

    /// Time of the next sample \[s\].
    pub fn next_sample(&self) -> f64 {
        (self.samples + 1) as f64 * CYCLE
    }

    /// The cap on hub `h`'s brake torque at time `t` within the current cycle \[N·m\]
    /// (∞ where it does not regulate).
    #[inline]
    pub fn cap(&self, h: usize, t: f64) -> f64 {
        match self.of_hub[h] {
            Some(k) => self.channels[k].cap_at(t - self.since()),
            None => f64::INFINITY,
        }
    }

    /// Whether hub `h`'s channel is regulating (its tyres then run at their peak by design).
    pub fn regulating(&self, h: usize) -> bool {
        self.of_hub[h].is_some_and(|k| self.channels[k].phase != Phase::Off)
    }

    /// The sample at [`Abs::next_sample`]: each channel's phase and cap rate for the next
    /// cycle from what it reads (`read(hub)`). Returns the hubs that start regulating for the
    /// first time in this run.
    pub fn sample(&mut self, mut read: impl FnMut(usize) -> Reading) -> Vec<usize> {
        let t = self.next_sample();
        let since = self.since();
        let mut first = Vec::new();
        for c in &mut self.channels {
            let r = read(c.hub);
            let now = c.cap_at(t - since);
            let applied = now.min(r.demand);
            let (release, build) = (RELEASE * c.peak_slip, BUILD * c.peak_slip);
            let phase = if r.speed < CUT_OUT {
                if c.phase == Phase::Off {
                    Phase::Off
                } else {
                    Phase::Hold
                }
            } else if r.slip > release && applied > 0.0 {
                Phase::Release
            } else if c.phase == Phase::Off || (r.slip < build && now >= r.demand) {
                Phase::Off
            } else if r.slip < build {
                Phase::Build
            } else {
                Phase::Hold
            };
            let step = CYCLE * c.peak_torque;
            let end = match phase {
                Phase::Off => f64::INFINITY,
                Phase::Release => (applied - RELEASE_RATE * step).max(0.0),
                Phase::Hold => applied,
                Phase::Build => applied + APPLY_RATE * step,
            };
            if phase == Phase::Off {
                c.cap = f64::INFINITY;
                c.rate = 0.0;
            } else {
                c.cap = applied;
                c.rate = (end - applied) / CYCLE;
                if !c.engaged {
                    c.engaged = true;
                    first.push(c.hub);
                }
            }
            c.phase = phase;
        }
        self.samples += 1;
        first
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One channel (s* = 0.1, T_peak = 1000 N·m) driven by prescribed readings.
    fn channel() -> Abs {
        Abs {
            channels: vec![Channel {
                hub: 0,
                peak_slip: 0.1,
                peak_torque: 1000.0,
                phase: Phase::Off,
                cap: f64::INFINITY,
                rate: 0.0,
                engaged: false,
            }],
            of_hub: vec![Some(0)],
            samples: 0,
        }
    }

    fn read(slip: f64, demand: f64) -> impl FnMut(usize) -> Reading {
        move |_| Reading {
            slip,
            speed: 20.0,
            demand,
        }
    }

    #[test]
    fn the_threshold_law_releases_holds_builds_and_lets_go() {
        let mut abs = channel();
        // Below the release threshold nothing happens.
        assert!(abs.sample(read(0.11, 5000.0)).is_empty());
        assert_eq!(abs.cap(0, 0.015), f64::INFINITY);
        // Above 1.2 s*: release from the demand at 10 T_peak/s, logged once.
        assert_eq!(abs.sample(read(0.13, 5000.0)), vec![0]);
        let t = abs.since();
        assert!((abs.cap(0, t) - 5000.0).abs() < 1e-9);
        assert!((abs.cap(0, t + CYCLE) - 4900.0).abs() < 1e-9);
        // In the band: hold where the cap is.
        assert!(abs.sample(read(0.1, 5000.0)).is_empty());
        assert_eq!(abs.channels[0].phase, Phase::Hold);
        assert!((abs.cap(0, abs.since() + 0.004) - 4900.0).abs() < 1e-9);
        // Below 0.8 s*: build at 4 T_peak/s.
        abs.sample(read(0.05, 5000.0));
        assert_eq!(abs.channels[0].phase, Phase::Build);
        assert!((abs.cap(0, abs.since() + CYCLE) - 4940.0).abs() < 1e-9);
        // A cap at or above the demand lets go.
        abs.sample(read(0.05, 4000.0));
        assert_eq!(abs.channels[0].phase, Phase::Off);
        assert_eq!(abs.cap(0, abs.since()), f64::INFINITY);
        // Below the cut-out speed a regulating channel holds its cap.
        abs.sample(read(0.3, 4000.0));
        let held = abs.cap(0, abs.next_sample());
        abs.sample(|_| Reading {
            slip: 0.5,
            speed: 0.5 * CUT_OUT,
            demand: 4000.0,
        });
        assert_eq!(abs.channels[0].phase, Phase::Hold);
        assert!((abs.cap(0, abs.next_sample()) - held).abs() < 1e-9);
    }
}
