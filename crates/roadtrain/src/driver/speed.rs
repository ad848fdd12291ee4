//! Longitudinal control: a PI controller follows a speed profile (a constant target or a
//! ramp) by commanding a total longitudinal force, which `sim.rs` turns into traction torque
//! on the driven hubs or brake torque on the braked hubs (`drive.rs`); or the combination
//! rolls freely (no drive, no brake).

use crate::scalar::Scalar;

/// What the longitudinal controller does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedControl {
    /// Hold `target` \[m/s\] (the towing unit's forward speed v0).
    Hold {
        /// Target speed \[m/s\].
        target: f64,
    },
    /// Follow target(t) = `from` + `rate`·t \[m/s\] (a slow ramp gives quasi-steady tests).
    Ramp {
        /// Target at t = 0 \[m/s\].
        from: f64,
        /// Rate of change of the target \[m/s²\].
        rate: f64,
    },
    /// No drive or brake torque: the combination rolls from its initial speed.
    FreeRolling,
}

/// PI speed controller: F = m_total·(k_p·e + k_i·∫e), e = target − v0, limited to
/// ±`max_acceleration`·m_total, with the integral frozen while the limit holds (anti-windup).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedController {
    /// Mode.
    pub control: SpeedControl,
    /// Proportional gain \[1/s\].
    pub kp: f64,
    /// Integral gain \[1/s²\].
    pub ki: f64,
    /// Force limit as an acceleration of the whole mass \[m/s²\].
    pub max_acceleration: f64,
}

impl SpeedController {
    /// Default gains: k_p = 2 /s, k_i = 1 /s², limit 2 m/s².
    pub fn new(control: SpeedControl) -> Self {
        SpeedController {
            control,
            kp: 2.0,
            ki: 1.0,
            max_acceleration: 2.0,
        }
    }

    /// Total longitudinal force demand \[N\] and the rate of the integral state, at time `t`
    /// \[s\], for speed `v0` \[m/s\], integral state `integral` \[m\] and total mass `mass` \[kg\].
    pub fn demand<T: Scalar>(&self, t: f64, v0: T, integral: T, mass: f64) -> (T, T) {
        let target = match self.control {
            SpeedControl::FreeRolling => return (T::of(0.0), T::of(0.0)),
            SpeedControl::Hold { target } => target,
            SpeedControl::Ramp { from, rate } => from + rate * t,
        };
        let e = -v0 + target;
        let raw = (e * self.kp + integral * self.ki) * mass;
        let limit = mass * self.max_acceleration;
        let force = raw.clamp(-limit, limit);
        let winding_up = (raw > limit && e > 0.0) || (raw < -limit && e < 0.0);
        (force, if winding_up { T::of(0.0) } else { e })
    }
}
