//! Plane geometry of the clearance search: vectors, segments, boxes, polylines chunked for
//! their distance queries, the depth of a point inside an outline.

use geo::LineString;

use crate::chain::Vec2;

pub(super) fn sub(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] - b[0], a[1] - b[1]]
}
pub(super) fn dot(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
pub(super) fn cross(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
/// Length of `a` (coordinates are bounded to ±1e5 m: no need for `hypot`'s care, which costs
/// several times as much).
pub(super) fn norm(a: Vec2) -> f64 {
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}
pub(super) fn lerp(a: Vec2, b: Vec2, t: f64) -> Vec2 {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// Distance from `p` to segment ab and the foot's parameter t ∈ [0, 1].
pub(super) fn to_segment(p: Vec2, a: Vec2, b: Vec2) -> (f64, f64) {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    let t = if l2 > 0.0 {
        (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (norm(sub(p, lerp(a, b, t))), t)
}

/// Whether segments ab and cd meet.
pub(super) fn segments_meet(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let (d1, d2) = (cross(sub(b, a), sub(c, a)), cross(sub(b, a), sub(d, a)));
    let (d3, d4) = (cross(sub(d, c), sub(a, c)), cross(sub(d, c), sub(b, c)));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2, o: f64| o == 0.0 && to_segment(r, p, q).0 == 0.0;
    on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
}

/// Distance between segments ab and cd (0 if they meet) and the point of ab nearest cd.
pub(super) fn segment_gap(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> (f64, Vec2) {
    if segments_meet(a, b, c, d) {
        return (0.0, a);
    }
    let mut best = (f64::INFINITY, a);
    for (p, on_ab) in [(a, true), (b, true), (c, false), (d, false)] {
        let (dist, t) = if on_ab {
            to_segment(p, c, d)
        } else {
            to_segment(p, a, b)
        };
        if dist < best.0 {
            best = (dist, if on_ab { p } else { lerp(a, b, t) });
        }
    }
    best
}

/// Whether `p` lies inside the convex quadrilateral `q` (either orientation).
pub(super) fn in_quad(p: Vec2, q: &[Vec2; 4]) -> bool {
    let s = [0, 1, 2, 3].map(|i| cross(sub(q[(i + 1) % 4], q[i]), sub(p, q[i])));
    s.iter().all(|&v| v >= 0.0) || s.iter().all(|&v| v <= 0.0)
}

/// An axis-aligned box.
#[derive(Debug, Clone, Copy)]
pub(super) struct Bounds {
    pub(super) lo: Vec2,
    pub(super) hi: Vec2,
}

impl Bounds {
    pub(super) fn of(points: impl IntoIterator<Item = Vec2>) -> Self {
        points.into_iter().fold(
            Bounds {
                lo: [f64::INFINITY; 2],
                hi: [f64::NEG_INFINITY; 2],
            },
            |b, p| Bounds {
                lo: [b.lo[0].min(p[0]), b.lo[1].min(p[1])],
                hi: [b.hi[0].max(p[0]), b.hi[1].max(p[1])],
            },
        )
    }

    /// Gap to another box \[m\] (0 if they overlap).
    pub(super) fn gap(&self, o: &Bounds) -> f64 {
        let dx = (self.lo[0] - o.hi[0]).max(o.lo[0] - self.hi[0]).max(0.0);
        let dy = (self.lo[1] - o.hi[1]).max(o.lo[1] - self.hi[1]).max(0.0);
        norm([dx, dy])
    }

    pub(super) fn gap_to_point(&self, p: Vec2) -> f64 {
        self.gap(&Bounds { lo: p, hi: p })
    }
}

/// Segments of a polyline (a kerb, a polygon's ring) in chunks with their boxes, so that a
/// search skips the chunks farther than what it has found.
pub(super) struct Polyline {
    pub(super) points: Vec<Vec2>,
    /// (first segment, one past the last, box).
    pub(super) chunks: Vec<(usize, usize, Bounds)>,
    pub(super) bounds: Bounds,
}

/// Segments per chunk of a [`Polyline`].
pub(super) const CHUNK: usize = 8;

impl Polyline {
    pub(super) fn new(points: Vec<Vec2>) -> Self {
        let n = points.len() - 1;
        let chunks = (0..n)
            .step_by(CHUNK)
            .map(|a| {
                let b = (a + CHUNK).min(n);
                (a, b, Bounds::of(points[a..=b].iter().copied()))
            })
            .collect();
        let bounds = Bounds::of(points.iter().copied());
        Polyline {
            points,
            chunks,
            bounds,
        }
    }

    pub(super) fn segments(&self) -> usize {
        self.points.len() - 1
    }

    /// The segment nearest `p`: (distance, segment, foot parameter).
    pub(super) fn nearest(&self, p: Vec2) -> (f64, usize, f64) {
        let mut best = (f64::INFINITY, 0, 0.0);
        let search = |a: usize, b: usize, best: &mut (f64, usize, f64)| {
            for j in a..b {
                let (d, t) = to_segment(p, self.points[j], self.points[j + 1]);
                if d < best.0 {
                    *best = (d, j, t);
                }
            }
        };
        // The chunk whose box is nearest first, so that the others are pruned by its result.
        let first = (0..self.chunks.len())
            .min_by(|&x, &y| {
                let (gx, gy) = (
                    self.chunks[x].2.gap_to_point(p),
                    self.chunks[y].2.gap_to_point(p),
                );
                gx.total_cmp(&gy)
            })
            .expect("a polyline has a segment");
        search(self.chunks[first].0, self.chunks[first].1, &mut best);
        for (i, &(a, b, ref bx)) in self.chunks.iter().enumerate() {
            if i != first && bx.gap_to_point(p) < best.0 {
                search(a, b, &mut best);
            }
        }
        // At a vertex two segments are equally near; either may be found, and
        // `PreparedKerb::signed` treats both alike.
        best
    }

    /// Least gap between outline `q` (box `qb`) and the polyline, if below `limit`: (gap,
    /// the outline's point).
    pub(super) fn gap(&self, q: &[Vec2; 4], qb: &Bounds, limit: f64) -> Option<(f64, Vec2)> {
        let mut best: Option<(f64, Vec2)> = None;
        let mut bound = limit;
        for &(a, b, ref bx) in &self.chunks {
            if bx.gap(qb) > bound {
                continue;
            }
            for j in a..b {
                for i in 0..4 {
                    let (d, at) =
                        segment_gap(q[i], q[(i + 1) % 4], self.points[j], self.points[j + 1]);
                    if d <= bound && best.is_none_or(|x| d < x.0) {
                        best = Some((d, at));
                        bound = d;
                    }
                }
            }
        }
        best
    }

    /// The vertices lying inside outline `q` (box `qb`).
    pub(super) fn vertices_in<'s>(
        &'s self,
        q: &'s [Vec2; 4],
        qb: &'s Bounds,
    ) -> impl Iterator<Item = Vec2> + 's {
        self.chunks
            .iter()
            .filter(move |c| c.2.gap(qb) == 0.0)
            .flat_map(move |&(a, b, _)| (a..=b).map(move |j| self.points[j]))
            .filter(move |&v| in_quad(v, q))
    }
}

/// Distance from `p` to the boundary of outline `q`.
pub(super) fn to_outline(p: Vec2, q: &[Vec2; 4]) -> f64 {
    (0..4)
        .map(|i| to_segment(p, q[i], q[(i + 1) % 4]).0)
        .fold(f64::INFINITY, f64::min)
}

/// Spacing of the first search along an outline's edges for its deepest point \[m\]; the
/// best sample is then refined by golden-section search. Beyond a curved kerb or inside a round
/// obstacle the deepest point of a straight edge can lie between its corners.
pub(super) const DEPTH_SPACING: f64 = 0.5;

/// The deepest point of outline `q`'s edges by `depth` (positive inside, or −∞ where not):
/// (depth, point), or `None` if no sample of the edges lies inside.
pub(super) fn deepest_along(q: &[Vec2; 4], depth: impl Fn(Vec2) -> f64) -> Option<(f64, Vec2)> {
    let mut best: Option<(f64, Vec2)> = None;
    for i in 0..4 {
        let (a, b) = (q[i], q[(i + 1) % 4]);
        let n = (norm(sub(b, a)) / DEPTH_SPACING).ceil().max(1.0) as usize;
        let samples: Vec<f64> = (0..=n)
            .map(|k| depth(lerp(a, b, k as f64 / n as f64)))
            .collect();
        let k = (0..=n)
            .max_by(|&x, &y| samples[x].total_cmp(&samples[y]))
            .unwrap();
        if samples[k] == f64::NEG_INFINITY {
            continue;
        }
        // Golden-section search on the two sample intervals about the best sample.
        let (mut lo, mut hi) = (
            k.saturating_sub(1) as f64 / n as f64,
            (k + 1).min(n) as f64 / n as f64,
        );
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (depth(lerp(a, b, x1)), depth(lerp(a, b, x2)));
        for _ in 0..30 {
            if f1 > f2 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - g * (hi - lo);
                f1 = depth(lerp(a, b, x1));
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + g * (hi - lo);
                f2 = depth(lerp(a, b, x2));
            }
        }
        for (d, t) in [(samples[k], k as f64 / n as f64), (f1, x1), (f2, x2)] {
            if best.is_none_or(|x| d > x.0) {
                best = Some((d, lerp(a, b, t)));
            }
        }
    }
    best
}

pub(super) fn coords(l: &LineString<f64>) -> Vec<Vec2> {
    l.coords().map(|c| [c.x, c.y]).collect()
}
