//! Low-speed swept path (docs/measures.md; NTC PBS 2008, LSSP): the envelope of every tyre
//! of the combination along the manoeuvre, measured across the path the outer steer tyre's
//! outer edge follows.
//!
//! Every tyre edge at every sample is placed in Frenet coordinates of that path (station s,
//! lateral offset e); in bins of station the outer and inner extremes of e give the envelope,
//! and LSSP is the widest bin: max_s (e_inner(s) − e_outer(s)). Body outlines are swept the
//! same way for the drawing (`body_outer`, `body_inner`); the PBS width uses tyres only — the
//! body's outswing is frontal and tail swing.

use super::{Geometry, PlacedPath};
use crate::chain::Vec2;

/// Width of the station bins \[m\].
const BIN: f64 = 0.25;

/// The swept path of a low-speed manoeuvre.
#[derive(Debug, Clone, PartialEq)]
pub struct SweptPath {
    /// LSSP: largest width between the tyres' outer and inner envelopes across the path \[m\].
    pub width: f64,
    /// Station of that width \[m\].
    pub station: f64,
    /// The ends of that width on the outer and the inner tyre envelope (world) \[m\]: where the
    /// pictures draw its dimension line.
    pub width_ends: [Vec2; 2],
    /// Outer envelope of the tyres (world points along the path).
    pub outer: Vec<Vec2>,
    /// Inner envelope of the tyres.
    pub inner: Vec<Vec2>,
    /// Outer envelope of the bodies.
    pub body_outer: Vec<Vec2>,
    /// Inner envelope of the bodies.
    pub body_inner: Vec<Vec2>,
}

/// Running extremes per bin: (min e, max e).
struct Bins {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Bins {
    fn new(n: usize) -> Self {
        Bins {
            lo: vec![f64::INFINITY; n],
            hi: vec![f64::NEG_INFINITY; n],
        }
    }

    fn add(&mut self, s: f64, e: f64) {
        let k = (s / BIN).floor();
        if k >= 0.0 && (k as usize) < self.lo.len() {
            let k = k as usize;
            self.lo[k] = self.lo[k].min(e);
            self.hi[k] = self.hi[k].max(e);
        }
    }
}

/// The swept path of trajectory geometry `g` about `path`, for a turn to the left
/// (`direction` +1) or right (−1): "outer" is the side away from the turn.
pub fn swept_path(g: &Geometry, path: &PlacedPath, direction: f64) -> SweptPath {
    let c = g.combination;
    let n_bins = (path.path.length() / BIN).ceil() as usize + 1;
    let (mut tyres, mut bodies) = (Bins::new(n_bins), Bins::new(n_bins));
    let mut hint_t = vec![0.0; c.wheels.len()];
    let mut hint_b = vec![[0.0; 4]; c.n_units()];
    for k in 0..g.len() {
        for (w, hint) in hint_t.iter_mut().enumerate() {
            let (outer, inner) = g.tyre_edges(k, w);
            for p in [outer, inner] {
                let (s, e) = path.project(p, *hint);
                *hint = s;
                tyres.add(s, e);
            }
        }
        for (i, hints) in hint_b.iter_mut().enumerate() {
            for (j, corner) in g.corners(i).into_iter().enumerate() {
                let (s, e) = path.project(g.point(k, i, corner), hints[j]);
                hints[j] = s;
                bodies.add(s, e);
            }
        }
    }
    // Outer side is to the right (negative e) in a left turn.
    let side = |b: &Bins, outer: bool| -> Vec<(f64, f64)> {
        (0..n_bins)
            .filter(|&k| b.lo[k].is_finite())
            .map(|k| {
                let s = (k as f64 + 0.5) * BIN;
                let e = match (outer, direction > 0.0) {
                    (true, true) | (false, false) => b.lo[k],
                    _ => b.hi[k],
                };
                (s, e)
            })
            .collect()
    };
    let place = |v: Vec<(f64, f64)>| -> Vec<Vec2> {
        v.into_iter()
            .map(|(s, e)| {
                let (p, n) = (path.at(s), path.normal(s));
                [p[0] + e * n[0], p[1] + e * n[1]]
            })
            .collect()
    };
    let (mut width, mut station) = (0.0f64, 0.0);
    for k in 0..n_bins {
        if tyres.lo[k].is_finite() {
            let w = tyres.hi[k] - tyres.lo[k];
            if w > width {
                width = w;
                station = (k as f64 + 0.5) * BIN;
            }
        }
    }
    let k = (station / BIN).floor() as usize;
    let width_ends = if width > 0.0 {
        let (p, n) = (path.at(station), path.normal(station));
        // Outer is to the right (low e) in a left turn.
        let ends = if direction > 0.0 {
            [tyres.lo[k], tyres.hi[k]]
        } else {
            [tyres.hi[k], tyres.lo[k]]
        };
        ends.map(|e| [p[0] + e * n[0], p[1] + e * n[1]])
    } else {
        [path.at(0.0); 2]
    };
    SweptPath {
        width,
        station,
        width_ends,
        outer: place(side(&tyres, true)),
        inner: place(side(&tyres, false)),
        body_outer: place(side(&bodies, true)),
        body_inner: place(side(&bodies, false)),
    }
}
