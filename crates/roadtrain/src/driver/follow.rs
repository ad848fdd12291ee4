//! The closed-loop driver: steers the driver-steered axle so that a chosen reference point of
//! the towing unit follows a path (`docs/model.md`, "Driver").
//!
//! The law is a Stanley-type controller on the reference point P, in Frenet coordinates of the
//! path (arc length s, lateral error e, left positive). The wanted direction of P's velocity is
//! χ = ψ_path(s + v T_p) − atan((k_e e + k_i ∫e)/(v + v_s)): the path heading a preview time
//! ahead, turned towards the path so that e decays at the rate k_e. The steer angle that gives
//! P that direction in kinematic (no-slip) turning about the effective rear axle, L behind the
//! steer axle, with P at (x_P ahead of the steer axle, y_P to the left):
//! δ = atan2(L sin θ, y_P sin θ + (L + x_P) cos θ), θ = χ − ψ_0 (so P at the steer-axle centre
//! gets δ = θ). The integral removes the steady error that tyre slip and tandem scrub leave.
//! The steering actuator follows with time constant τ, at most `max_rate`, within ±`max_angle`.
//!
//! s is a state with ṡ = (V_P·t + k_s (P − path(s))·t)/(1 − κ e): the Frenet rate plus a
//! correction that keeps path(s) the foot of P, so no search is needed in the right-hand side.

use super::path::{wrap, Path};
use crate::chain::Vec2;
use crate::vehicle::Side;

/// Which point of the towing unit follows the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReferencePoint {
    /// Centre of the driver-steered axle.
    SteerAxleCentre,
    /// Outer edge of the outer steer tyre; `side` is the outer side (the right in a left turn).
    OuterSteerTyreEdge {
        /// Outer side.
        side: Side,
    },
    /// Outer front corner of the body.
    OuterFrontCorner {
        /// Outer side.
        side: Side,
    },
}

/// The path-following driver's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct PathFollower {
    /// The path, in a frame whose origin is the reference point at t = 0 with +X the
    /// towing unit's initial heading (the path should start there, heading along +X).
    pub path: Path,
    /// The point that follows it.
    pub reference: ReferencePoint,
    /// Lateral-error gain k_e \[1/s\] (default 1).
    pub lateral_gain: f64,
    /// Integral gain k_i \[1/s²\] (default 0.3).
    pub integral_gain: f64,
    /// Preview time T_p \[s\] (default 0.2).
    pub preview_time: f64,
    /// Softening speed v_s \[m/s\] (default 1).
    pub soft_speed: f64,
    /// Projection gain k_s \[1/s\] (default 5).
    pub projection_gain: f64,
    /// Steering lock, road-wheel angle \[rad\] (default 45°).
    pub max_angle: f64,
    /// Largest steering rate, road-wheel \[rad/s\] (default 0.5 ≈ 29°/s).
    pub max_rate: f64,
    /// Actuator time constant τ \[s\] (default 0.05).
    pub time_constant: f64,
    /// A target speed along the path, replacing a held speed (`None`: the speed control's).
    pub speed_profile: Option<SpeedProfile>,
}

/// A target speed against the driver's station s: tabulated every `ds`, linear between, the
/// end values held beyond the ends.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    /// Station step \[m\].
    pub ds: f64,
    /// Target speeds at s = 0, ds, 2 ds, … \[m/s\].
    pub speeds: Vec<f64>,
}

impl SpeedProfile {
    /// The speed a comfortable driver keeps along `path`: at most `speed`, at most
    /// √(a_lat/|κ̄|) where the path curves (κ̄ its curvature averaged over 5 m, the heading change
    /// across ±2.5 m over 5 m, so that a drawing's rounding does not make the driver brake;
    /// `lateral` = a_lat \[m/s²\]), slowing
    /// before curves at no more than `deceleration` and speeding up after them at no more than
    /// `acceleration` \[m/s²\] (v² changes by at most 2·a per metre), and never below 1 m/s.
    pub fn comfortable(
        path: &Path,
        speed: f64,
        lateral: f64,
        deceleration: f64,
        acceleration: f64,
    ) -> Self {
        let ds = 0.5;
        let n = (path.length() / ds).ceil() as usize + 1;
        let mut v: Vec<f64> = (0..n)
            .map(|k| {
                let s = k as f64 * ds;
                let kappa = (wrap(path.at(s + 2.5).heading - path.at(s - 2.5).heading) / 5.0).abs();
                let bound = if kappa > 0.0 {
                    (lateral / kappa).sqrt()
                } else {
                    f64::INFINITY
                };
                speed.min(bound).max(1.0)
            })
            .collect();
        for k in (0..n - 1).rev() {
            v[k] = v[k].min((v[k + 1] * v[k + 1] + 2.0 * deceleration * ds).sqrt());
        }
        for k in 1..n {
            v[k] = v[k].min((v[k - 1] * v[k - 1] + 2.0 * acceleration * ds).sqrt());
        }
        SpeedProfile { ds, speeds: v }
    }

    /// The target at station `s` \[m/s\].
    pub fn at(&self, s: f64) -> f64 {
        let n = self.speeds.len();
        let x = (s / self.ds).clamp(0.0, (n - 1) as f64);
        let k = (x.floor() as usize).min(n.saturating_sub(2));
        let f = x - k as f64;
        if n == 1 {
            return self.speeds[0];
        }
        self.speeds[k] + f * (self.speeds[k + 1] - self.speeds[k])
    }

    /// The acceleration that follows the profile at station `s` when driving at its speed,
    /// v·dv/ds \[m/s²\]: the controller's feed-forward.
    pub fn acceleration(&self, s: f64) -> f64 {
        let n = self.speeds.len();
        if n < 2 {
            return 0.0;
        }
        let x = (s / self.ds).clamp(0.0, (n - 1) as f64);
        let k = (x.floor() as usize).min(n - 2);
        let (a, b) = (self.speeds[k], self.speeds[k + 1]);
        (b * b - a * a) / (2.0 * self.ds)
    }

    /// Time to drive the whole path at the profile \[s\].
    pub fn duration(&self) -> f64 {
        self.speeds
            .windows(2)
            .map(|w| 2.0 * self.ds / (w[0] + w[1]))
            .sum()
    }
}

impl PathFollower {
    /// A follower of `path` by `reference` with the default gains and limits.
    pub fn new(path: Path, reference: ReferencePoint) -> Self {
        PathFollower {
            path,
            reference,
            lateral_gain: 1.0,
            integral_gain: 0.3,
            preview_time: 0.2,
            soft_speed: 1.0,
            projection_gain: 5.0,
            max_angle: 45f64.to_radians(),
            max_rate: 0.5,
            time_constant: 0.05,
            speed_profile: None,
        }
    }

    /// The mirror-image manoeuvre: the path mirrored and the outer side swapped.
    pub fn mirrored(&self) -> Self {
        let flip = |s: Side| match s {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        };
        PathFollower {
            path: self.path.mirrored(),
            reference: match self.reference {
                ReferencePoint::SteerAxleCentre => ReferencePoint::SteerAxleCentre,
                ReferencePoint::OuterSteerTyreEdge { side } => {
                    ReferencePoint::OuterSteerTyreEdge { side: flip(side) }
                }
                ReferencePoint::OuterFrontCorner { side } => {
                    ReferencePoint::OuterFrontCorner { side: flip(side) }
                }
            },
            ..self.clone()
        }
    }
}

/// What the driver outputs in one evaluation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriverOutput {
    /// Commanded road-wheel angle, within the lock \[rad\].
    pub command: f64,
    /// ṡ \[m/s\].
    pub station_rate: f64,
    /// Lateral error e of the reference point, left of the path positive \[m\].
    pub lateral_error: f64,
}

impl PathFollower {
    /// The control law. `p`, `v`: world position (in the path's frame) and velocity of the
    /// reference point; `heading`: the towing unit's world heading; `s`, `integral`: the
    /// driver's states; `wheelbase` L and (`x_p`, `y_p`) the reference point relative to the
    /// steer-axle centre (unit frame).
    #[allow(clippy::too_many_arguments)]
    pub fn command(
        &self,
        p: Vec2,
        v: Vec2,
        heading: f64,
        s: f64,
        integral: f64,
        wheelbase: f64,
        x_p: f64,
        y_p: f64,
    ) -> DriverOutput {
        let q = self.path.at(s);
        let (c, sn) = (libm::cos(q.heading), libm::sin(q.heading));
        let (dx, dy) = (p[0] - q.x, p[1] - q.y);
        let along = dx * c + dy * sn;
        let e = -dx * sn + dy * c;
        let speed = libm::hypot(v[0], v[1]);
        let station_rate = (v[0] * c + v[1] * sn + self.projection_gain * along)
            / (1.0 - q.curvature * e).max(0.1);
        let ahead = self.path.at(s + speed * self.preview_time).heading;
        let chi = ahead
            - libm::atan(
                (self.lateral_gain * e + self.integral_gain * integral) / (speed + self.soft_speed),
            );
        let theta = wrap(chi - heading);
        let (st, ct) = libm::sincos(theta);
        let delta = libm::atan2(wheelbase * st, y_p * st + (wheelbase + x_p) * ct);
        DriverOutput {
            command: delta.clamp(-self.max_angle, self.max_angle),
            station_rate,
            lateral_error: e,
        }
    }

    /// Rate of the actual road-wheel angle `delta` towards the command \[rad/s\].
    pub fn actuator_rate(&self, delta: f64, command: f64) -> f64 {
        ((command - delta) / self.time_constant).clamp(-self.max_rate, self.max_rate)
    }
}
