//! Longitudinal control: a PI controller follows a speed profile (a constant target or a
//! ramp) by commanding a total longitudinal force, which the right-hand side (`sim/rhs.rs`)
//! turns into traction torque on the driven hubs or brake torque on the braked hubs
//! (`drive.rs`); or the combination rolls freely (no drive, no brake).

use crate::scalar::Scalar;

/// What the longitudinal controller does.
// The table variant is kept inline (fixed size, no allocation) so that the controller stays
// `Copy`; it is copied once per run, not in the hot path.
#[allow(clippy::large_enum_variant)]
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
    /// Follow a piecewise-linear target through (time \[s\], speed \[m/s\]) points, times
    /// increasing, held beyond the ends; negative speeds reverse (a stop-and-reverse goes
    /// through zero). Build it with [`SpeedControl::table`].
    Table {
        /// The points; the first `len` are used.
        points: [(f64, f64); MAX_TABLE],
        /// Number of points.
        len: usize,
    },
}

/// Most points of a [`SpeedControl::Table`].
pub const MAX_TABLE: usize = 16;

impl SpeedControl {
    /// A target table through `points` (time \[s\], speed \[m/s\]).
    ///
    /// # Errors
    /// If there are none or more than [`MAX_TABLE`], a value is not finite, or the times do
    /// not increase.
    pub fn table(points: &[(f64, f64)]) -> Result<Self, String> {
        if points.is_empty() || points.len() > MAX_TABLE {
            return Err(format!(
                "a speed table needs 1 … {MAX_TABLE} points, not {}",
                points.len()
            ));
        }
        if points.iter().any(|(t, v)| !t.is_finite() || !v.is_finite()) {
            return Err("a speed table's times and speeds must be finite".into());
        }
        if points.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err("a speed table's times must increase".into());
        }
        let mut table = [(0.0, 0.0); MAX_TABLE];
        table[..points.len()].copy_from_slice(points);
        Ok(SpeedControl::Table {
            points: table,
            len: points.len(),
        })
    }

    /// Whether the target changes sign at some time (a ramp through zero, a table with
    /// speeds of both signs): such a run goes through standstill instead of stopping there.
    pub fn changes_direction(&self) -> bool {
        match *self {
            SpeedControl::Ramp { from, rate } => from * rate < 0.0,
            SpeedControl::Table { points, len } => {
                let p = &points[..len];
                p.iter().any(|&(_, v)| v > 0.0) && p.iter().any(|&(_, v)| v < 0.0)
            }
            _ => false,
        }
    }

    /// The target speed at time `t` \[m/s\] (`None`: rolling freely).
    pub fn target(&self, t: f64) -> Option<f64> {
        match *self {
            SpeedControl::Hold { target } => Some(target),
            SpeedControl::Ramp { from, rate } => Some(from + rate * t),
            SpeedControl::FreeRolling => None,
            SpeedControl::Table { points, len } => {
                let p = &points[..len];
                let k = p.partition_point(|&(tk, _)| tk <= t);
                Some(if k == 0 {
                    p[0].1
                } else if k == len {
                    p[len - 1].1
                } else {
                    let ((t0, v0), (t1, v1)) = (p[k - 1], p[k]);
                    v0 + (v1 - v0) * (t - t0) / (t1 - t0)
                })
            }
        }
    }
}

/// PI speed controller: F = m_total·(k_p·e + k_i·∫e), e = target − v0, limited to
/// ±`max_acceleration`·m_total (or ±`max_force`), with the integral frozen while the limit
/// holds (anti-windup). A P controller is k_i = 0.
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
    /// Force limit \[N\], instead of `max_acceleration` when given.
    pub max_force: Option<f64>,
    /// A negative demand is negative drive torque on the driven hubs (a peer's signed drive
    /// force, engine braking) instead of service-brake torque on the braked hubs.
    pub negative_drive: bool,
}

/// A vehicle's own speed-control law (the vehicle file's `speed_control`): replaces the
/// controller's gains and limits in every run of that vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedLaw {
    /// Proportional gain \[1/s\].
    pub kp: f64,
    /// Integral gain \[1/s²\] (0: a P controller).
    pub ki: f64,
    /// Force limit as an acceleration of the whole mass \[m/s²\].
    pub max_acceleration: f64,
    /// Force limit \[N\], instead of `max_acceleration` when given.
    pub max_force: Option<f64>,
    /// Negative demand as negative drive torque.
    pub negative_drive: bool,
}

impl SpeedController {
    /// Default gains: k_p = 2 /s, k_i = 1 /s², limit 2 m/s²; braking by the service brakes.
    pub fn new(control: SpeedControl) -> Self {
        SpeedController {
            control,
            kp: 2.0,
            ki: 1.0,
            max_acceleration: 2.0,
            max_force: None,
            negative_drive: false,
        }
    }

    /// The controller with a vehicle's own law.
    pub fn with_law(self, law: SpeedLaw) -> Self {
        SpeedController {
            kp: law.kp,
            ki: law.ki,
            max_acceleration: law.max_acceleration,
            max_force: law.max_force,
            negative_drive: law.negative_drive,
            ..self
        }
    }

    /// Total longitudinal force demand \[N\] and the rate of the integral state, at time `t`
    /// \[s\], for speed `v0` \[m/s\], integral state `integral` \[m\] and total mass `mass` \[kg\].
    pub fn demand<T: Scalar>(&self, t: f64, v0: T, integral: T, mass: f64) -> (T, T) {
        self.demand_towards(t, None, v0, integral, mass)
    }

    /// [`SpeedController::demand`], with a held speed's target replaced by `profiled` =
    /// (target \[m/s\], its feed-forward acceleration \[m/s²\]) when given: the driver's speed
    /// profile at its station, F = m·(a_ff + k_p·e + k_i·∫e).
    pub fn demand_towards<T: Scalar>(
        &self,
        t: f64,
        profiled: Option<(f64, f64)>,
        v0: T,
        integral: T,
        mass: f64,
    ) -> (T, T) {
        let (target, feed_forward) = match self.control {
            SpeedControl::FreeRolling => return (T::of(0.0), T::of(0.0)),
            SpeedControl::Hold { target } => profiled.unwrap_or((target, 0.0)),
            control => (control.target(t).unwrap_or(0.0), 0.0),
        };
        let e = -v0 + target;
        let raw = (e * self.kp + integral * self.ki + feed_forward) * mass;
        let limit = self.max_force.unwrap_or(mass * self.max_acceleration);
        let force = raw.clamp(-limit, limit);
        let winding_up = (raw > limit && e > 0.0) || (raw < -limit && e < 0.0);
        (force, if winding_up { T::of(0.0) } else { e })
    }
}
