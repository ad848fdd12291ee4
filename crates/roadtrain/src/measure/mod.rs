//! Performance measures, read from recorded trajectories (never re-running physics), each in
//! a small file citing the standard (`docs/measures.md`).
//!
//! [`Geometry`] turns the recorded unit positions into world positions of body corners and
//! tyre edges; the measure files use it. [`levels`] holds the PBS and EU limits.

pub mod assessment;
pub mod braking;
pub mod clearance;
mod damping;
pub mod departure;
mod gradients;
pub mod levels;
pub mod longitudinal;
pub mod marks;
mod offtracking;
mod rearward;
pub mod reversing;
mod ring;
pub mod rules;
mod srt;
mod swept;
mod swing;
mod tasp;

pub use damping::{damping_of, peaks_after, yaw_damping, yaw_damping_of, Damping};
pub use gradients::{gradient, SteadyGradients};
pub use offtracking::{high_speed_offtracking, low_speed_offtracking};
pub use rearward::{hsto, rearward_amplification, rearward_amplification_yaw};
pub use ring::{eu_ring, RingMeasures};
pub use srt::{
    group_cog_height, ramp_steer_srt, rigid_srt_bound, static_rollover_threshold, RampSteer,
    RAMP_STEER_RATE,
};
pub use swept::{swept_path, SweptPath};
pub use swing::{
    frontal_swing, steer_tyre_friction_demand, tail_swing, tail_swing_at, Excursion, FrontalSwing,
};
pub use tasp::{straight_path_width, tasp, StraightPathWidth, Window};

use crate::chain::Vec2;
use crate::driver::{Path, PathFollower};
use crate::trajectory::Trajectory;
use crate::vehicle::{Combination, Side};

/// World positions of points of the combination at the samples of a trajectory.
#[derive(Debug, Clone)]
pub struct Geometry<'a> {
    /// The combination.
    pub combination: &'a Combination,
    x: Vec<&'a [f64]>,
    y: Vec<&'a [f64]>,
    heading: Vec<&'a [f64]>,
    steer: Vec<&'a [f64]>,
}

impl<'a> Geometry<'a> {
    /// The geometry of `c` along `t`.
    pub fn new(c: &'a Combination, t: &'a Trajectory) -> Self {
        let n = c.n_units();
        Geometry {
            combination: c,
            x: (0..n).map(|i| t.get(&format!("unit{i}_x_m"))).collect(),
            y: (0..n).map(|i| t.get(&format!("unit{i}_y_m"))).collect(),
            heading: (0..n)
                .map(|i| t.get(&format!("unit{i}_heading_rad")))
                .collect(),
            steer: c
                .wheels
                .iter()
                .map(|w| t.get(&format!("wheel_{}_steer_rad", w.name)))
                .collect(),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.x.first().map_or(0, |x| x.len())
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// World position at sample `k` of the point `p` of unit `i` (unit frame, from its CoG).
    pub fn point(&self, k: usize, i: usize, p: Vec2) -> Vec2 {
        let (s, c) = libm::sincos(self.heading[i][k]);
        [
            self.x[i][k] + c * p[0] - s * p[1],
            self.y[i][k] + s * p[0] + c * p[1],
        ]
    }

    /// The four body corners of unit `i` (unit frame): front-left, front-right, rear-right,
    /// rear-left.
    pub fn corners(&self, i: usize) -> [Vec2; 4] {
        let b = &self.combination.units[i].body;
        [
            [b.front, b.half_width],
            [b.front, -b.half_width],
            [b.rear, -b.half_width],
            [b.rear, b.half_width],
        ]
    }

    /// Body corner of unit `i` on `side`, front or rear (unit frame).
    pub fn corner(&self, i: usize, front: bool, side: Side) -> Vec2 {
        let b = &self.combination.units[i].body;
        [
            if front { b.front } else { b.rear },
            side.sign() * b.half_width,
        ]
    }

    /// Outer and inner edge of tyre `w` at sample `k` (world), outer = away from the unit's
    /// centre line.
    pub fn tyre_edges(&self, k: usize, w: usize) -> (Vec2, Vec2) {
        let c = self.combination;
        let wheel = &c.wheels[w];
        let half = c.axle_of(wheel).wheel.width / 2.0;
        let (sd, cd) = libm::sincos(self.steer[w][k]);
        let axis = [-sd, cd];
        let sg = wheel.side.sign();
        let contact = [
            wheel.pivot[0] + wheel.lateral_offset * axis[0],
            wheel.pivot[1] + wheel.lateral_offset * axis[1],
        ];
        let outer = [
            contact[0] + sg * half * axis[0],
            contact[1] + sg * half * axis[1],
        ];
        let inner = [
            contact[0] - sg * half * axis[0],
            contact[1] - sg * half * axis[1],
        ];
        (
            self.point(k, wheel.unit, outer),
            self.point(k, wheel.unit, inner),
        )
    }
}

/// A path placed in the world: `path` in its own frame, whose origin is `origin` with the
/// same axes (the driver's frame: the reference point at t = 0, heading +X).
#[derive(Debug, Clone, Copy)]
pub struct PlacedPath<'a> {
    /// The path.
    pub path: &'a Path,
    /// Where its frame's origin lies in the world \[m\].
    pub origin: Vec2,
}

impl<'a> PlacedPath<'a> {
    /// The path `driver` followed in trajectory `t`: its origin at the recorded reference
    /// point at t = 0 (`None` for a run without a path follower).
    pub fn of_driver(driver: Option<&'a PathFollower>, t: &Trajectory) -> Option<Self> {
        Some(PlacedPath {
            path: &driver?.path,
            origin: [
                t.column("driver_ref_x_m")?[0],
                t.column("driver_ref_y_m")?[0],
            ],
        })
    }

    /// Station and signed lateral offset (left positive) of world point `p`, near station
    /// `hint`.
    pub fn project(&self, p: Vec2, hint: f64) -> (f64, f64) {
        self.project_within(p, hint, 6.0)
    }

    /// As [`PlacedPath::project`], searched within `window` \[m\] of `hint`.
    pub fn project_within(&self, p: Vec2, hint: f64, window: f64) -> (f64, f64) {
        self.path
            .project(p[0] - self.origin[0], p[1] - self.origin[1], hint, window)
    }

    /// World point at station `s`.
    pub fn at(&self, s: f64) -> Vec2 {
        let q = self.path.at(s);
        [q.x + self.origin[0], q.y + self.origin[1]]
    }

    /// World left normal at station `s`.
    pub fn normal(&self, s: f64) -> Vec2 {
        let h = self.path.at(s).heading;
        [-libm::sin(h), libm::cos(h)]
    }
}

/// Largest absolute value of a column.
pub fn peak(t: &Trajectory, column: &str) -> f64 {
    t.get(column).iter().fold(0.0f64, |m, v| m.max(v.abs()))
}
