//! Longitudinal control for this issue: either hold a target speed with a PI controller that
//! commands a total tractive force shared equally by the driven wheels, or roll freely (no
//! longitudinal tyre force at all). The force-model issue replaces the direct force with
//! traction and brake torques on spinning wheels.

/// What the longitudinal controller does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedControl {
    /// Hold `target` \[m/s\] (the towing unit's forward speed v0).
    Hold {
        /// Target speed \[m/s\].
        target: f64,
    },
    /// No drive or brake force: the combination rolls from its initial speed.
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

    /// Total tractive force demand \[N\] and the rate of the integral state, for speed `v0`
    /// \[m/s\], integral state `integral` \[m\] and total mass `mass` \[kg\].
    pub fn demand(&self, v0: f64, integral: f64, mass: f64) -> (f64, f64) {
        match self.control {
            SpeedControl::FreeRolling => (0.0, 0.0),
            SpeedControl::Hold { target } => {
                let e = target - v0;
                let raw = mass * (self.kp * e + self.ki * integral);
                let limit = mass * self.max_acceleration;
                let force = raw.clamp(-limit, limit);
                let winding_up = (raw > limit && e > 0.0) || (raw < -limit && e < 0.0);
                (force, if winding_up { 0.0 } else { e })
            }
        }
    }
}
