//! Tracking ability on a straight path (docs/measures.md; NTC PBS 2008, TASP): the total
//! swept width of the whole vehicle while its steer axle covers the test length of a
//! straight, cross-sloped, rough road.
//!
//! Every body corner and every tyre's outer edge at every sample of the window is placed in
//! Frenet coordinates of the prescribed path (lateral offset e, left positive); TASP is
//! max_t e_max(t) − min_t e_min(t), the standard's "total swept width". The bodies are the
//! planar outlines: their roll (the top corners leaning out) is not in the width, as the
//! vehicle files give no body height.

use super::{Geometry, PlacedPath};
use crate::sim::Inputs;
use crate::trajectory::Trajectory;
use crate::vehicle::Combination;

/// The swept width on a straight path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StraightPathWidth {
    /// TASP: leftmost minus rightmost offset over the window \[m\].
    pub width: f64,
    /// The leftmost offset from the path, left positive \[m\].
    pub left: f64,
    /// The rightmost offset \[m\] (negative: right of the path).
    pub right: f64,
    /// When the leftmost and the rightmost points were reached \[s\].
    pub times: [f64; 2],
    /// Steer-axle stations \[m\] of the first and last samples of the window.
    pub stations: [f64; 2],
    /// The steer-axle centre's largest distance from the path in the window \[m\]: the
    /// driver's wander, which the width includes.
    pub steer_axle_error: f64,
}

/// Why the window could not be measured.
#[derive(Debug, Clone, PartialEq)]
pub enum Window {
    /// The steer axle never reached the window's end: it stopped at `station` \[m\].
    Short {
        /// The steer axle's last station \[m\].
        station: f64,
    },
    /// The combination has no driver-steered axle to place the window by.
    NoSteerAxle,
    /// The run followed no path.
    NoPath,
}

/// TASP of the run of `c` with `inputs` recorded in `t`, over the steer-axle stations
/// `window` \[m\] of the path its driver followed.
pub fn tasp(
    c: &Combination,
    inputs: &Inputs,
    t: &Trajectory,
    window: (f64, f64),
) -> Result<StraightPathWidth, Window> {
    let path = PlacedPath::of_driver(inputs.driver.as_ref(), t).ok_or(Window::NoPath)?;
    let g = Geometry::new(c, t);
    straight_path_width(&g, t.get("t_s"), &path, window.0, window.1)
}

/// The total swept width of geometry `g` about `path` while the steer-axle centre is between
/// stations `from` and `to` \[m\]; `time` holds the samples' times.
pub fn straight_path_width(
    g: &Geometry,
    time: &[f64],
    path: &PlacedPath,
    from: f64,
    to: f64,
) -> Result<StraightPathWidth, Window> {
    let c = g.combination;
    let (axle, _) = c.driver_axle().ok_or(Window::NoSteerAxle)?;
    let steer_x = c.units[0].axles[axle].x;
    let length = c
        .units
        .iter()
        .map(|u| u.body.front - u.body.rear)
        .sum::<f64>();
    let (mut hint, mut last) = (0.0, f64::NEG_INFINITY);
    let mut points: Vec<f64> = Vec::new();
    let mut w = StraightPathWidth {
        width: 0.0,
        left: f64::NEG_INFINITY,
        right: f64::INFINITY,
        times: [0.0; 2],
        stations: [f64::NAN; 2],
        steer_axle_error: 0.0,
    };
    for (k, &tk) in time.iter().enumerate().take(g.len()) {
        let (s, e_steer) = path.project(g.point(k, 0, [steer_x, 0.0]), hint);
        hint = s;
        last = s;
        if s < from || s > to {
            continue;
        }
        w.steer_axle_error = w.steer_axle_error.max(e_steer.abs());
        // Place one sample's points, each searched from where it was a sample before (the
        // first sample of the window: from the steer axle, across the whole length).
        let mut j = 0;
        let mut place = |p, w: &mut StraightPathWidth| {
            let (near, window) = match points.get(j) {
                Some(&h) => (h, 6.0),
                None => (s, 2.0 * length),
            };
            let (sp, e) = path.project_within(p, near, window);
            match points.get_mut(j) {
                Some(h) => *h = sp,
                None => points.push(sp),
            }
            j += 1;
            if e > w.left {
                (w.left, w.times[0]) = (e, tk);
            }
            if e < w.right {
                (w.right, w.times[1]) = (e, tk);
            }
        };
        for i in 0..c.n_units() {
            for corner in g.corners(i) {
                place(g.point(k, i, corner), &mut w);
            }
        }
        for wheel in 0..c.wheels.len() {
            place(g.tyre_edges(k, wheel).0, &mut w);
        }
        if w.stations[0].is_nan() {
            w.stations[0] = s;
        }
        w.stations[1] = s;
    }
    if last < to {
        return Err(Window::Short { station: last });
    }
    w.width = w.left - w.right;
    Ok(w)
}

impl std::fmt::Display for Window {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Window::Short { station } => write!(
                f,
                "the steer axle stopped at {station:.1} m, short of the test length's end"
            ),
            Window::NoSteerAxle => write!(f, "the combination has no driver-steered axle"),
            Window::NoPath => write!(f, "the run followed no path"),
        }
    }
}
