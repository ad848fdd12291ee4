//! Open-loop steer inputs: the driver's road-wheel angle δ(t) of the driver-steered axles
//! \[rad\], left positive (CCW).

use std::f64::consts::TAU;

/// Number of sine lines of [`SteerInput::Random`].
pub const RANDOM_LINES: usize = 40;

/// Shape of a steer pulse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PulseShape {
    /// Linear up to the peak at mid-duration, linear down.
    Triangle,
    /// sin(π τ/D).
    HalfSine,
}

/// SplitMix64: the `k`-th number of the sequence from `seed`, as a fraction in [0, 1).
fn splitmix(seed: u64, k: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(k + 1));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// A road-wheel angle as a function of time. Angles in rad, times in s, frequencies in Hz.
#[derive(Debug, Clone, PartialEq)]
pub enum SteerInput {
    /// δ(t) = `angle`.
    Constant {
        /// Angle \[rad\].
        angle: f64,
    },
    /// δ = 0 before `start`, `angle` after.
    Step {
        /// Angle after the step \[rad\].
        angle: f64,
        /// Step time \[s\].
        start: f64,
    },
    /// δ rises at `rate` from `start` until it reaches `angle`, then holds.
    Ramp {
        /// Final angle \[rad\].
        angle: f64,
        /// Rate of change \[rad/s\], positive.
        rate: f64,
        /// Start time \[s\].
        start: f64,
    },
    /// δ = `amplitude`·sin(2π f (t − start)) for t ≥ start.
    Sine {
        /// Amplitude \[rad\].
        amplitude: f64,
        /// Frequency \[Hz\].
        frequency: f64,
        /// Start time \[s\].
        start: f64,
    },
    /// One full period of [`SteerInput::Sine`], zero before and after (ISO 14791 single lane
    /// change).
    SingleSine {
        /// Amplitude \[rad\].
        amplitude: f64,
        /// Frequency \[Hz\].
        frequency: f64,
        /// Start time \[s\].
        start: f64,
    },
    /// One pulse of `duration` from `start`, zero before and after: a triangle (peak at the
    /// middle) or a half sine (ISO 14791 pulse steer).
    Pulse {
        /// Triangle or half sine.
        shape: PulseShape,
        /// Peak angle \[rad\].
        amplitude: f64,
        /// Duration \[s\].
        duration: f64,
        /// Start time \[s\].
        start: f64,
    },
    /// A linear sine sweep (chirp) from `f0` to `f1` over `duration` from `start`:
    /// δ = A sin(2π (f0 τ + (f1 − f0) τ²/(2 D))), zero outside.
    SineSweep {
        /// Amplitude \[rad\].
        amplitude: f64,
        /// Start frequency \[Hz\].
        f0: f64,
        /// End frequency \[Hz\].
        f1: f64,
        /// Duration \[s\].
        duration: f64,
        /// Start time \[s\].
        start: f64,
    },
    /// Pseudo-random steer (ISO 14791): a sum of `RANDOM_LINES` sines at log-spaced frequencies
    /// from `f_min` to `f_max` with equal amplitudes and phases drawn from `seed`
    /// (SplitMix64), scaled to the RMS `amplitude`; faded in and out over 1 s; zero outside
    /// [start, start + duration]. The same seed gives the same input everywhere.
    Random {
        /// RMS angle \[rad\].
        amplitude: f64,
        /// Lowest frequency \[Hz\].
        f_min: f64,
        /// Highest frequency \[Hz\].
        f_max: f64,
        /// Seed of the phases.
        seed: u64,
        /// Duration \[s\].
        duration: f64,
        /// Start time \[s\].
        start: f64,
    },
    /// Piecewise-linear table (times strictly increasing), held constant outside its range.
    Table {
        /// Times \[s\].
        time: Vec<f64>,
        /// Angles \[rad\].
        angle: Vec<f64>,
    },
}

impl SteerInput {
    /// Road-wheel angle at time `t` \[rad\].
    pub fn angle(&self, t: f64) -> f64 {
        match *self {
            SteerInput::Constant { angle } => angle,
            SteerInput::Step { angle, start } => {
                if t >= start {
                    angle
                } else {
                    0.0
                }
            }
            SteerInput::Ramp { angle, rate, start } => {
                let d = (rate * (t - start).max(0.0)).min(angle.abs());
                d.copysign(angle)
            }
            SteerInput::Sine {
                amplitude,
                frequency,
                start,
            } => {
                if t >= start {
                    amplitude * libm::sin(TAU * frequency * (t - start))
                } else {
                    0.0
                }
            }
            SteerInput::SingleSine {
                amplitude,
                frequency,
                start,
            } => {
                let tau = t - start;
                if tau >= 0.0 && tau * frequency <= 1.0 {
                    amplitude * libm::sin(TAU * frequency * tau)
                } else {
                    0.0
                }
            }
            SteerInput::Pulse {
                shape,
                amplitude,
                duration,
                start,
            } => {
                let tau = (t - start) / duration;
                if !(0.0..=1.0).contains(&tau) {
                    0.0
                } else {
                    amplitude
                        * match shape {
                            PulseShape::Triangle => 1.0 - (2.0 * tau - 1.0).abs(),
                            PulseShape::HalfSine => libm::sin(std::f64::consts::PI * tau),
                        }
                }
            }
            SteerInput::SineSweep {
                amplitude,
                f0,
                f1,
                duration,
                start,
            } => {
                let tau = t - start;
                if !(0.0..=duration).contains(&tau) {
                    0.0
                } else {
                    amplitude
                        * libm::sin(TAU * (f0 * tau + (f1 - f0) * tau * tau / (2.0 * duration)))
                }
            }
            SteerInput::Random {
                amplitude,
                f_min,
                f_max,
                seed,
                duration,
                start,
            } => {
                let tau = t - start;
                if !(0.0..=duration).contains(&tau) {
                    return 0.0;
                }
                let n = RANDOM_LINES;
                // Equal lines of amplitude a have RMS a·sqrt(n/2).
                let a = amplitude / (n as f64 / 2.0).sqrt();
                let ratio = f_max / f_min;
                let sum: f64 = (0..n)
                    .map(|k| {
                        let f = f_min * libm::pow(ratio, k as f64 / (n - 1) as f64);
                        libm::sin(TAU * (f * tau + splitmix(seed, k as u64)))
                    })
                    .sum();
                let fade = (tau.min(duration - tau)).clamp(0.0, 1.0);
                a * sum * fade
            }
            SteerInput::Table {
                ref time,
                ref angle,
            } => interpolate(time, angle, t),
        }
    }

    /// The same input with every angle multiplied by `k` (k = 1/ratio turns a
    /// steering-wheel angle into a road-wheel angle).
    pub fn scaled(&self, k: f64) -> SteerInput {
        let mut m = self.clone();
        match &mut m {
            SteerInput::Constant { angle }
            | SteerInput::Step { angle, .. }
            | SteerInput::Ramp { angle, .. } => *angle *= k,
            SteerInput::Sine { amplitude, .. }
            | SteerInput::SingleSine { amplitude, .. }
            | SteerInput::Pulse { amplitude, .. }
            | SteerInput::SineSweep { amplitude, .. }
            | SteerInput::Random { amplitude, .. } => *amplitude *= k,
            SteerInput::Table { angle, .. } => angle.iter_mut().for_each(|a| *a *= k),
        }
        m
    }

    /// The same input with the sign of every angle reversed (the mirror manoeuvre).
    pub fn mirrored(&self) -> SteerInput {
        self.scaled(-1.0)
    }

    /// Times at which the input has a kink or a jump (integrators step onto them).
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            SteerInput::Constant { .. } => vec![],
            SteerInput::Step { start, .. } | SteerInput::Sine { start, .. } => vec![*start],
            SteerInput::Ramp { angle, rate, start } => vec![*start, start + angle.abs() / rate],
            SteerInput::SingleSine {
                frequency, start, ..
            } => vec![*start, start + 1.0 / frequency],
            SteerInput::Pulse {
                duration, start, ..
            } => vec![*start, start + duration / 2.0, start + duration],
            SteerInput::SineSweep {
                duration, start, ..
            } => vec![*start, start + duration],
            SteerInput::Random {
                duration, start, ..
            } => vec![
                *start,
                start + 1.0,
                start + duration - 1.0,
                start + duration,
            ],
            SteerInput::Table { time, .. } => time.clone(),
        }
    }
}

/// Linear interpolation in a table with strictly increasing `x`, clamped at both ends.
fn interpolate(x: &[f64], y: &[f64], t: f64) -> f64 {
    // Binary search: the first row after t.
    match x.partition_point(|&xi| xi <= t) {
        0 => y.first().copied().unwrap_or(0.0),
        k if k == x.len() => *y.last().unwrap_or(&0.0),
        k => {
            let f = (t - x[k - 1]) / (x[k] - x[k - 1]);
            y[k - 1] + f * (y[k] - y[k - 1])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_sine_is_one_period() {
        let s = SteerInput::SingleSine {
            amplitude: 0.1,
            frequency: 0.5,
            start: 1.0,
        };
        assert_eq!(s.angle(0.9), 0.0);
        assert!((s.angle(1.5) - 0.1).abs() < 1e-12);
        assert!((s.angle(2.5) + 0.1).abs() < 1e-12);
        assert_eq!(s.angle(3.1), 0.0);
        assert_eq!(s.mirrored().angle(1.5), -s.angle(1.5));
    }

    #[test]
    fn pulses_sweeps_and_random_steer() {
        let p = SteerInput::Pulse {
            shape: PulseShape::Triangle,
            amplitude: 0.1,
            duration: 0.4,
            start: 1.0,
        };
        assert_eq!(p.angle(0.99), 0.0);
        assert!((p.angle(1.2) - 0.1).abs() < 1e-12);
        assert!((p.angle(1.1) - 0.05).abs() < 1e-12);
        assert_eq!(p.angle(1.41), 0.0);
        let h = SteerInput::Pulse {
            shape: PulseShape::HalfSine,
            amplitude: 0.1,
            duration: 0.4,
            start: 1.0,
        };
        assert!((h.angle(1.2) - 0.1).abs() < 1e-12);
        // The sweep's instantaneous frequency goes from f0 to f1: count zero crossings.
        let w = SteerInput::SineSweep {
            amplitude: 1.0,
            f0: 0.1,
            f1: 2.0,
            duration: 20.0,
            start: 0.0,
        };
        let crossings = (1..20000)
            .filter(|&k| w.angle(k as f64 * 1e-3) * w.angle((k - 1) as f64 * 1e-3) < 0.0)
            .count();
        // Phase at the end: 2π (0.1·20 + 1.9·20/2) = 2π·21 → 42 half-cycles.
        assert!((crossings as i64 - 42).abs() <= 1, "{crossings}");
        // Random: RMS near the amplitude away from the fades; reproducible; seed matters.
        let r = |seed| SteerInput::Random {
            amplitude: 0.01,
            f_min: 0.1,
            f_max: 2.0,
            seed,
            duration: 200.0,
            start: 0.0,
        };
        let rms = ((0..190000)
            .map(|k| r(7).angle(5.0 + k as f64 * 1e-3).powi(2))
            .sum::<f64>()
            / 190000.0)
            .sqrt();
        assert!((rms / 0.01 - 1.0).abs() < 0.05, "rms {rms}");
        assert_eq!(r(7).angle(12.3), r(7).angle(12.3));
        assert_ne!(r(7).angle(12.3), r(8).angle(12.3));
        assert_eq!(r(7).scaled(0.5).angle(3.0), 0.5 * r(7).angle(3.0));
    }

    #[test]
    fn ramp_and_table() {
        let r = SteerInput::Ramp {
            angle: -0.2,
            rate: 0.1,
            start: 1.0,
        };
        assert_eq!(r.angle(0.0), 0.0);
        assert!((r.angle(2.0) + 0.1).abs() < 1e-12);
        assert_eq!(r.angle(10.0), -0.2);
        let t = SteerInput::Table {
            time: vec![0.0, 1.0, 3.0],
            angle: vec![0.0, 0.1, -0.1],
        };
        assert!((t.angle(0.5) - 0.05).abs() < 1e-12);
        assert!((t.angle(2.0) - 0.0).abs() < 1e-12);
        assert_eq!(t.angle(5.0), -0.1);
        assert_eq!(t.angle(-1.0), 0.0);
    }
}
