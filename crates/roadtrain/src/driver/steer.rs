//! Open-loop steer inputs: the driver's road-wheel angle δ(t) of the driver-steered axles
//! \[rad\], left positive (CCW).

use std::f64::consts::TAU;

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
                    amplitude * (TAU * frequency * (t - start)).sin()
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
                    amplitude * (TAU * frequency * tau).sin()
                } else {
                    0.0
                }
            }
            SteerInput::Table {
                ref time,
                ref angle,
            } => interpolate(time, angle, t),
        }
    }

    /// The same input with the sign of every angle reversed (the mirror manoeuvre).
    pub fn mirrored(&self) -> SteerInput {
        let mut m = self.clone();
        match &mut m {
            SteerInput::Constant { angle }
            | SteerInput::Step { angle, .. }
            | SteerInput::Ramp { angle, .. } => *angle = -*angle,
            SteerInput::Sine { amplitude, .. } | SteerInput::SingleSine { amplitude, .. } => {
                *amplitude = -*amplitude
            }
            SteerInput::Table { angle, .. } => angle.iter_mut().for_each(|a| *a = -*a),
        }
        m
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
            SteerInput::Table { time, .. } => time.clone(),
        }
    }
}

/// Linear interpolation in a table with strictly increasing `x`, clamped at both ends.
fn interpolate(x: &[f64], y: &[f64], t: f64) -> f64 {
    match x.iter().position(|&xi| xi > t) {
        Some(0) => y[0],
        None => *y.last().unwrap_or(&0.0),
        Some(k) => {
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
