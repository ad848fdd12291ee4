//! Clearance of the swept envelopes to a scene (`docs/scenes.md`, "Verdict rules"): at every
//! sample, every tyre's footprint and every unit's body outline against every kerb, obstacle
//! and overrun area.
//!
//! - A tyre footprint is the rectangle of the tyre's width and of the chord its tread makes at
//!   kerb height ([`KERB_HEIGHT`]), 2·√(2 r h − h²) long, about the contact point, turned
//!   with the wheel's steer angle. A body is the unit's outline rectangle.
//! - Clearance to a kerb is the least distance to the line while the outline stays on the
//!   road side (the kerb's `road_side`, or the side the driven path is on where it passes
//!   nearest the kerb). Crossing the line is a conflict whose depth is how far the outline
//!   reaches beyond it — the signed distance to the nearest segment, the side from that
//!   segment — sought along the outline's edges (or, with no corner beyond, how far the
//!   line's vertices reach into the outline); it lasts while the outline meets the line or
//!   stays beyond it after crossing. An outline on a kerb's far side that never crossed it
//!   (on another road) is only at a distance from it. Bodies are checked against kerbs too
//!   unless the kerb has `body_may_overhang`.
//! - Clearance to an obstacle is the least distance to its outline; an overlap is a
//!   conflict whose depth is how far the outline reaches into it (or it into the outline).
//! - An overrun area is checked for tyres only and its use is reported, not a conflict.
//!
//! Clearances are signed: negative values are intrusion depths. Samples are discrete, so
//! depths and clearances are exact at the samples; the drive command samples every 5 cm of
//! travel or finer.

use super::Geometry;
use crate::chain::Vec2;
use crate::scene::{Kerb, Kind, Scene, ScenePath};
use crate::vehicle::Combination;
use geo::{Contains, Coord, LineString, Point, Polygon};

/// Height at which a tyre meets a kerb \[m\]: its footprint is the tread's chord there.
pub const KERB_HEIGHT: f64 = 0.15;

/// A rigid placement of the simulation's world frame in the scene: scene point =
/// `origin` + R(`heading`)·(p − `from`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The simulation-frame point placed at `origin` \[m\].
    pub from: Vec2,
    /// Where it lies in the scene \[m\].
    pub origin: Vec2,
    /// Rotation from the simulation frame to the scene \[rad\].
    pub heading: f64,
}

impl Placement {
    /// Scene point of simulation point `p`.
    pub fn place(&self, p: Vec2) -> Vec2 {
        let (s, c) = self.heading.sin_cos();
        let (x, y) = (p[0] - self.from[0], p[1] - self.from[1]);
        [
            self.origin[0] + c * x - s * y,
            self.origin[1] + s * x + c * y,
        ]
    }
}

/// The nearest approach of one envelope (a unit's tyres, or its body) to the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Nearest {
    /// Signed clearance \[m\]: negative is the depth of an intrusion.
    pub clearance: f64,
    /// The feature approached (its id) and its kind.
    pub feature: String,
    /// Its kind.
    pub kind: Kind,
    /// The part of the unit: `tyre <wheel>`, or `body <corner>` (`front-left` …) or
    /// `body <edge>` (`front`, `right side`, `rear`, `left side`).
    pub part: String,
    /// Time of the nearest approach \[s\].
    pub time: f64,
    /// Station of that point along the driven path \[m\].
    pub station: f64,
    /// The point of the outline nearest the feature (scene frame) \[m\].
    pub at: Vec2,
}

/// One unit's clearances: `None` where the scene has nothing to check that envelope against.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitClearance {
    /// The unit's name.
    pub unit: String,
    /// Its tyres' nearest approach.
    pub tyres: Option<Nearest>,
    /// Its body's nearest approach.
    pub body: Option<Nearest>,
}

/// A conflict (or a use of an overrun area): one part inside one feature over a span of time.
#[derive(Debug, Clone, PartialEq)]
pub struct Conflict {
    /// The unit's name.
    pub unit: String,
    /// The part, as [`Nearest::part`].
    pub part: String,
    /// The feature's id.
    pub feature: String,
    /// Its kind.
    pub kind: Kind,
    /// First and last sample time of the span \[s\].
    pub start_time: f64,
    /// Last sample time \[s\].
    pub end_time: f64,
    /// Time of the deepest intrusion \[s\].
    pub time: f64,
    /// Station of the deepest point along the driven path \[m\].
    pub station: f64,
    /// Depth of the deepest intrusion \[m\].
    pub depth: f64,
    /// The deepest point (scene frame) \[m\].
    pub at: Vec2,
}

/// Everything the scene check found.
#[derive(Debug, Clone, PartialEq)]
pub struct Clearances {
    /// Per unit, front to rear.
    pub units: Vec<UnitClearance>,
    /// Conflicts, in order of start time.
    pub conflicts: Vec<Conflict>,
    /// Uses of overrun areas by tyres, in order of start time.
    pub overrun_use: Vec<Conflict>,
}

impl Clearances {
    /// Least tyre and body clearance over all units \[m\].
    pub fn least(&self) -> (Option<f64>, Option<f64>) {
        let min = |f: &dyn Fn(&UnitClearance) -> Option<f64>| {
            self.units
                .iter()
                .filter_map(f)
                .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))))
        };
        (
            min(&|u| u.tyres.as_ref().map(|n| n.clearance)),
            min(&|u| u.body.as_ref().map(|n| n.clearance)),
        )
    }
}

/// An outline's signed approach to one feature at one sample.
#[derive(Debug, Clone, Copy)]
struct Approach {
    /// Clearance \[m\] (negative: depth); infinite when nothing lies within the limit asked.
    clearance: f64,
    /// The outline's point that decides it.
    at: Vec2,
    /// Whether the outline meets the feature (a touch counts).
    inside: bool,
}

impl Approach {
    fn none(at: Vec2) -> Self {
        Approach {
            clearance: f64::INFINITY,
            at,
            inside: false,
        }
    }
}

fn sub(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] - b[0], a[1] - b[1]]
}
fn dot(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn cross(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
/// Length of `a` (coordinates are bounded to ±1e5 m: no need for `hypot`'s care, which costs
/// several times as much).
fn norm(a: Vec2) -> f64 {
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}
fn lerp(a: Vec2, b: Vec2, t: f64) -> Vec2 {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// Distance from `p` to segment ab and the foot's parameter t ∈ [0, 1].
fn to_segment(p: Vec2, a: Vec2, b: Vec2) -> (f64, f64) {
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
fn segments_meet(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let (d1, d2) = (cross(sub(b, a), sub(c, a)), cross(sub(b, a), sub(d, a)));
    let (d3, d4) = (cross(sub(d, c), sub(a, c)), cross(sub(d, c), sub(b, c)));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2, o: f64| o == 0.0 && to_segment(r, p, q).0 == 0.0;
    on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
}

/// Distance between segments ab and cd (0 if they meet) and the point of ab nearest cd.
fn segment_gap(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> (f64, Vec2) {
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
fn in_quad(p: Vec2, q: &[Vec2; 4]) -> bool {
    let s = [0, 1, 2, 3].map(|i| cross(sub(q[(i + 1) % 4], q[i]), sub(p, q[i])));
    s.iter().all(|&v| v >= 0.0) || s.iter().all(|&v| v <= 0.0)
}

/// An axis-aligned box.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    lo: Vec2,
    hi: Vec2,
}

impl Bounds {
    fn of(points: impl IntoIterator<Item = Vec2>) -> Self {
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
    fn gap(&self, o: &Bounds) -> f64 {
        let dx = (self.lo[0] - o.hi[0]).max(o.lo[0] - self.hi[0]).max(0.0);
        let dy = (self.lo[1] - o.hi[1]).max(o.lo[1] - self.hi[1]).max(0.0);
        norm([dx, dy])
    }

    fn gap_to_point(&self, p: Vec2) -> f64 {
        self.gap(&Bounds { lo: p, hi: p })
    }
}

/// Segments of a polyline (a kerb, a polygon's ring) in chunks with their boxes, so that a
/// search skips the chunks farther than what it has found.
struct Polyline {
    points: Vec<Vec2>,
    /// (first segment, one past the last, box).
    chunks: Vec<(usize, usize, Bounds)>,
    bounds: Bounds,
}

/// Segments per chunk of a [`Polyline`].
const CHUNK: usize = 8;

impl Polyline {
    fn new(points: Vec<Vec2>) -> Self {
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

    fn segments(&self) -> usize {
        self.points.len() - 1
    }

    /// The segment nearest `p`: (distance, segment, foot parameter).
    fn nearest(&self, p: Vec2) -> (f64, usize, f64) {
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
    fn gap(&self, q: &[Vec2; 4], qb: &Bounds, limit: f64) -> Option<(f64, Vec2)> {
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
    fn vertices_in<'s>(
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
fn to_outline(p: Vec2, q: &[Vec2; 4]) -> f64 {
    (0..4)
        .map(|i| to_segment(p, q[i], q[(i + 1) % 4]).0)
        .fold(f64::INFINITY, f64::min)
}

/// Spacing of the first search along an outline's edges for its deepest point \[m\]; the
/// best sample is then refined by golden-section search. Beyond a curved kerb or inside a round
/// obstacle the deepest point of a straight edge can lie between its corners.
const DEPTH_SPACING: f64 = 0.5;

/// The deepest point of outline `q`'s edges by `depth` (positive inside, or −∞ where not):
/// (depth, point), or `None` if no sample of the edges lies inside.
fn deepest_along(q: &[Vec2; 4], depth: impl Fn(Vec2) -> f64) -> Option<(f64, Vec2)> {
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

fn coords(l: &LineString<f64>) -> Vec<Vec2> {
    l.coords().map(|c| [c.x, c.y]).collect()
}

/// Station of `p` along polyline `line` (nearest segment) \[m\].
pub fn station_on(line: &[Vec2], p: Vec2) -> f64 {
    let (mut best, mut s0, mut station) = (f64::INFINITY, 0.0, 0.0);
    for w in line.windows(2) {
        let (d, t) = to_segment(p, w[0], w[1]);
        let l = norm(sub(w[1], w[0]));
        if d < best {
            best = d;
            station = s0 + t * l;
        }
        s0 += l;
    }
    station
}

/// A kerb prepared for the check: its segments with the road side of each.
struct PreparedKerb<'a> {
    id: &'a str,
    /// Whether bodies are checked against it.
    body: bool,
    line: Polyline,
    /// Unit normal of each segment pointing to the road side.
    normals: Vec<Vec2>,
}

impl<'a> PreparedKerb<'a> {
    fn new(kerb: &'a Kerb, path: &Polyline) -> Self {
        let points = coords(&kerb.line);
        let left: Vec<Vec2> = points
            .windows(2)
            .map(|w| {
                let d = sub(w[1], w[0]);
                let l = norm(d);
                [-d[1] / l, d[0] / l]
            })
            .collect();
        // A kerb has the road on one side all along: the side given, or the side the path is
        // on at the kerb's segment nearest the path.
        let road_on_left = kerb.road_on_left.unwrap_or_else(|| {
            let (mut best, mut on_left) = (f64::INFINITY, true);
            for (j, n) in left.iter().enumerate() {
                let m = lerp(points[j], points[j + 1], 0.5);
                let (d, s, t) = path.nearest(m);
                if d < best {
                    best = d;
                    let foot = lerp(path.points[s], path.points[s + 1], t);
                    on_left = dot(sub(foot, m), *n) >= 0.0;
                }
            }
            on_left
        });
        let normals = left
            .into_iter()
            .map(|n| if road_on_left { n } else { [-n[0], -n[1]] })
            .collect();
        PreparedKerb {
            id: &kerb.id,
            body: !kerb.body_may_overhang,
            line: Polyline::new(points),
            normals,
        }
    }

    /// Signed distance of `p` from the kerb: negative beyond it (on the side away from the
    /// road), positive on the road side or past either open end of the line.
    fn signed(&self, p: Vec2) -> f64 {
        let n = self.line.segments();
        let (best, seg, foot) = self.line.nearest(p);
        if (seg == 0 && foot == 0.0) || (seg == n - 1 && foot == 1.0) {
            return best;
        }
        // At an inner vertex the side is that of the bisector of the two road normals.
        let normal = if foot == 0.0 || foot == 1.0 {
            let (a, b) = if foot == 0.0 {
                (seg - 1, seg)
            } else {
                (seg, seg + 1)
            };
            [
                self.normals[a][0] + self.normals[b][0],
                self.normals[a][1] + self.normals[b][1],
            ]
        } else {
            self.normals[seg]
        };
        let v = self.line.points[if foot == 1.0 { seg + 1 } else { seg }];
        if dot(sub(p, v), normal) < 0.0 {
            -best
        } else {
            best
        }
    }

    /// The approach of outline `q` (box `qb`); a clearance is sought only below `limit`.
    ///
    /// Beyond is decided by crossing, locally: the outline is beyond the kerb while it meets
    /// the line, or — if it was beyond at the sample before (`was_beyond`) — while any of its
    /// corners lies on the kerb's far side of the nearest segment (a part driven wholly over
    /// it). An outline that lies on a kerb's far side without ever having crossed it is on
    /// another road (the far kerb of a separate carriageway, say): its clearance is its
    /// distance to the line, however far, and never a conflict.
    fn approach(&self, q: &[Vec2; 4], qb: &Bounds, limit: f64, was_beyond: bool) -> Approach {
        let gap = self.line.gap(q, qb, limit);
        // A line wholly inside the outline meets it too (no edges cross).
        let contained =
            qb.gap_to_point(self.line.points[0]) == 0.0 && in_quad(self.line.points[0], q);
        let meets = contained || gap.is_some_and(|g| g.0 == 0.0);
        if (meets || was_beyond) && q.iter().any(|&p| self.signed(p) < 0.0) {
            let (d, at) = deepest_along(q, |p| {
                let s = self.signed(p);
                if s < 0.0 {
                    -s
                } else {
                    f64::NEG_INFINITY
                }
            })
            .expect("a corner lies beyond");
            return Approach {
                clearance: -d,
                at,
                inside: true,
            };
        }
        match gap {
            None if !contained => Approach::none(q[0]),
            Some((d, at)) if d > 0.0 && !contained => Approach {
                clearance: d,
                at,
                inside: false,
            },
            _ => {
                let at = gap.map_or(q[0], |g| g.1);
                // The line enters the outline with no corner beyond it: the depth is how far
                // its vertices reach in.
                let (d, at) = self
                    .line
                    .vertices_in(q, qb)
                    .map(|v| (to_outline(v, q), v))
                    .fold((0.0, at), |b, x| if x.0 > b.0 { x } else { b });
                Approach {
                    clearance: -d,
                    at,
                    inside: true,
                }
            }
        }
    }
}

/// An obstacle or overrun area prepared for the check.
struct PreparedArea<'a> {
    id: &'a str,
    kind: Kind,
    polygon: &'a Polygon<f64>,
    /// Every ring (exterior first).
    rings: Vec<Polyline>,
}

impl<'a> PreparedArea<'a> {
    fn new(id: &'a str, kind: Kind, polygon: &'a Polygon<f64>) -> Self {
        let rings = std::iter::once(polygon.exterior())
            .chain(polygon.interiors())
            .map(|r| Polyline::new(coords(r)))
            .collect();
        PreparedArea {
            id,
            kind,
            polygon,
            rings,
        }
    }

    fn bounds(&self) -> &Bounds {
        &self.rings[0].bounds
    }

    fn contains(&self, p: Vec2) -> bool {
        self.bounds().gap_to_point(p) == 0.0
            && self
                .polygon
                .contains(&Point::from(Coord { x: p[0], y: p[1] }))
    }

    /// Distance from `p` to the area's boundary.
    fn to_boundary(&self, p: Vec2) -> f64 {
        self.rings
            .iter()
            .map(|r| r.nearest(p).0)
            .fold(f64::INFINITY, f64::min)
    }

    /// The approach of outline `q` (box `qb`); a clearance is sought only below `limit`.
    fn approach(&self, q: &[Vec2; 4], qb: &Bounds, limit: f64) -> Approach {
        let gap = self
            .rings
            .iter()
            .filter_map(|r| r.gap(q, qb, limit))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let meets = gap.is_some_and(|g| g.0 == 0.0);
        // Without crossing edges the outlines overlap only if one lies wholly inside the other.
        if !meets && !self.contains(q[0]) && !in_quad(self.rings[0].points[0], q) {
            return gap.map_or(Approach::none(q[0]), |(d, at)| Approach {
                clearance: d,
                at,
                inside: false,
            });
        }
        // Overlap: the depth is the farthest any point of the outline's edges reaches into the
        // area, or any vertex of the area into the outline.
        let mut deepest = deepest_along(q, |p| {
            if self.contains(p) {
                self.to_boundary(p)
            } else {
                f64::NEG_INFINITY
            }
        })
        .unwrap_or((0.0, gap.map_or(q[0], |g| g.1)));
        for r in &self.rings {
            for v in r.vertices_in(q, qb) {
                let d = to_outline(v, q);
                if d > deepest.0 {
                    deepest = (d, v);
                }
            }
        }
        Approach {
            clearance: -deepest.0,
            at: deepest.1,
            inside: true,
        }
    }
}

/// An open span of one part inside one feature.
struct Span {
    start_time: f64,
    end_time: f64,
    /// Time, depth, point and (for a body) the part of the outline of the deepest intrusion.
    deepest: (f64, f64, Vec2, Option<&'static str>),
}

/// The tyre footprint of wheel `w` at sample `k` (simulation frame), corners in order.
fn footprint(g: &Geometry, k: usize, w: usize) -> [Vec2; 4] {
    let c = g.combination;
    let wheel = c.axle_of(&c.wheels[w]).wheel;
    let (outer, inner) = g.tyre_edges(k, w);
    let centre = [0.5 * (outer[0] + inner[0]), 0.5 * (outer[1] + inner[1])];
    let a = sub(outer, inner);
    let half_w = 0.5 * norm(a);
    let axis = if half_w > 0.0 {
        [a[0] / (2.0 * half_w), a[1] / (2.0 * half_w)]
    } else {
        [0.0, 1.0]
    };
    let along = [axis[1], -axis[0]];
    let r = wheel.rolling_radius;
    let h = KERB_HEIGHT.min(r);
    let half_l = (2.0 * r * h - h * h).sqrt();
    let corner = |sl: f64, sw: f64| {
        [
            centre[0] + sl * half_l * along[0] + sw * half_w * axis[0],
            centre[1] + sl * half_l * along[1] + sw * half_w * axis[1],
        ]
    };
    [
        corner(1.0, 1.0),
        corner(1.0, -1.0),
        corner(-1.0, -1.0),
        corner(-1.0, 1.0),
    ]
}

const CORNER_NAMES: [&str; 4] = ["front-left", "front-right", "rear-right", "rear-left"];
/// The edges from each corner to the next.
const EDGE_NAMES: [&str; 4] = ["front", "right side", "rear", "left side"];

/// The part of a body outline `q` (corners as [`CORNER_NAMES`]) at point `at`: a corner if
/// within 0.5 m of one, else the edge nearest it.
fn body_part(q: &[Vec2; 4], at: Vec2) -> &'static str {
    let (k, d) = (0..4)
        .map(|k| (k, norm(sub(q[k], at))))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    if d <= 0.5 {
        return CORNER_NAMES[k];
    }
    let e = (0..4)
        .min_by(|&a, &b| {
            to_segment(at, q[a], q[(a + 1) % 4])
                .0
                .total_cmp(&to_segment(at, q[b], q[(b + 1) % 4]).0)
        })
        .unwrap();
    EDGE_NAMES[e]
}

/// The clearances of the trajectory `g`, placed in `scene` by `placement`, driving `path`:
/// every sample's tyre footprints and body outlines against the scene's features.
pub fn clearances(
    g: &Geometry,
    placement: &Placement,
    scene: &Scene,
    path: &ScenePath,
    time: &[f64],
) -> Clearances {
    let c = g.combination;
    let path_points = coords(&path.line);
    let path_line = Polyline::new(path_points.clone());
    let mut search = Search::new(c, scene, &path_line, &path_points);
    let mut candidates: Vec<usize> = Vec::new();
    for k in 0..g.len() {
        for part in 0..search.n_parts {
            let (outline, body, unit) = if part < c.wheels.len() {
                let q = footprint(g, k, part).map(|p| placement.place(p));
                (q, false, c.wheels[part].unit)
            } else {
                let i = part - c.wheels.len();
                let q = g.corners(i).map(|p| placement.place(g.point(k, i, p)));
                (q, true, i)
            };
            let qb = Bounds::of(outline);
            search.candidates(k, part, unit, usize::from(body), &qb, &mut candidates);
            for &f in &candidates {
                search.check(k, time[k], (part, unit, body), f, &outline, &qb);
            }
        }
    }
    search.finish()
}

/// The state of a clearance search: the prepared features in an R*-tree, every unit's nearest
/// approach so far (tyres, body), the spans a part is inside a feature (open until it leaves),
/// and the closed conflicts and overrun uses.
struct Search<'a> {
    c: &'a Combination,
    path_points: &'a [Vec2],
    kerbs: Vec<PreparedKerb<'a>>,
    areas: Vec<PreparedArea<'a>>,
    /// The features' boxes: past the first sample a part is checked against the features
    /// whose box lies within the clearance still worth seeking, and those it is inside of,
    /// in feature order (so the result is that of checking every feature).
    tree: rstar::RTree<rstar::primitives::GeomWithData<rstar::primitives::Rectangle<Vec2>, usize>>,
    /// Parts are the wheels, then the bodies.
    n_parts: usize,
    n_features: usize,
    nearest: Vec<[Option<Nearest>; 2]>,
    /// Open spans by key part · n_features + feature: a map, not a table of every pair
    /// (100 000 features and 50 parts made a table of 5 million entries).
    open: std::collections::BTreeMap<usize, Span>,
    /// Per part, the features it is inside of.
    inside_of: Vec<Vec<usize>>,
    conflicts: Vec<Conflict>,
    overrun_use: Vec<Conflict>,
}

impl<'a> Search<'a> {
    /// A search of `c`'s parts against `scene`'s features, the driven path `path_line`
    /// (`path_points`) deciding the kerbs' road sides.
    fn new(
        c: &'a Combination,
        scene: &'a Scene,
        path_line: &Polyline,
        path_points: &'a [Vec2],
    ) -> Self {
        let kerbs: Vec<PreparedKerb> = scene
            .kerbs
            .iter()
            .map(|k| PreparedKerb::new(k, path_line))
            .collect();
        let areas: Vec<PreparedArea> = scene
            .obstacles
            .iter()
            .map(|a| PreparedArea::new(&a.id, Kind::Obstacle, &a.polygon))
            .chain(
                scene
                    .overruns
                    .iter()
                    .map(|a| PreparedArea::new(&a.id, Kind::Overrun, &a.polygon)),
            )
            .collect();
        let n_units = c.n_units();
        let n_parts = c.wheels.len() + n_units;
        let n_features = kerbs.len() + areas.len();
        let tree = {
            use rstar::primitives::{GeomWithData, Rectangle};
            let boxes = (0..n_features)
                .map(|f| {
                    let b = if f < kerbs.len() {
                        kerbs[f].line.bounds
                    } else {
                        *areas[f - kerbs.len()].bounds()
                    };
                    GeomWithData::new(Rectangle::from_corners(b.lo, b.hi), f)
                })
                .collect();
            rstar::RTree::bulk_load(boxes)
        };
        Search {
            c,
            path_points,
            kerbs,
            areas,
            tree,
            n_parts,
            n_features,
            nearest: vec![[None, None]; n_units],
            open: std::collections::BTreeMap::new(),
            inside_of: vec![Vec::new(); n_parts],
            conflicts: Vec::new(),
            overrun_use: Vec::new(),
        }
    }

    /// The unit and the name of `part` (a body's with the part of its outline).
    fn part_name(&self, part: usize, body_part: Option<&str>) -> (usize, String) {
        let c = self.c;
        if part < c.wheels.len() {
            (c.wheels[part].unit, format!("tyre {}", c.wheels[part].name))
        } else {
            let i = part - c.wheels.len();
            (i, format!("body {}", body_part.unwrap_or("outline")))
        }
    }

    /// The id and kind of feature `f`.
    fn feature(&self, f: usize) -> (&'a str, Kind) {
        if f < self.kerbs.len() {
            (self.kerbs[f].id, Kind::Kerb)
        } else {
            let a = &self.areas[f - self.kerbs.len()];
            (a.id, a.kind)
        }
    }

    /// Closes `span` of `part` inside feature `f`: a conflict, or an overrun area's use.
    fn close(&mut self, span: Span, part: usize, f: usize) {
        let (time, depth, at, corner) = span.deepest;
        let (unit, name) = self.part_name(part, corner);
        let (id, kind) = self.feature(f);
        let conflict = Conflict {
            unit: self.c.units[unit].name.clone(),
            part: name,
            feature: id.to_string(),
            kind,
            start_time: span.start_time,
            end_time: span.end_time,
            time,
            station: station_on(self.path_points, at),
            depth,
            at,
        };
        if kind == Kind::Overrun {
            self.overrun_use.push(conflict);
        } else {
            self.conflicts.push(conflict);
        }
    }

    /// The features worth checking `part` (of `unit`, `slot` 0 tyres, 1 body, its outline's
    /// box `qb`) against at sample `k`, in feature order: every feature at the first sample;
    /// later those within the clearance still worth seeking, and those it is inside of.
    fn candidates(
        &self,
        k: usize,
        part: usize,
        unit: usize,
        slot: usize,
        qb: &Bounds,
        out: &mut Vec<usize>,
    ) {
        out.clear();
        if k == 0 {
            out.extend(0..self.n_features);
            return;
        }
        let reach = self.nearest[unit][slot]
            .as_ref()
            .map_or(f64::INFINITY, |n| n.clearance)
            .max(0.0);
        if reach.is_finite() {
            let r = reach * (1.0 + 1e-12) + 1e-9;
            let envelope = rstar::AABB::from_corners(
                [qb.lo[0] - r, qb.lo[1] - r],
                [qb.hi[0] + r, qb.hi[1] + r],
            );
            out.extend(
                self.tree
                    .locate_in_envelope_intersecting(envelope)
                    .map(|b| b.data),
            );
        } else {
            out.extend(0..self.n_features);
        }
        out.extend(self.inside_of[part].iter().copied());
        out.sort_unstable();
        out.dedup();
    }

    /// `part` (of `unit`, a body or a tyre) with `outline` (box `qb`) at sample `k`, time `t`,
    /// against feature `f`: its nearest approach, and the span it is inside the feature.
    fn check(
        &mut self,
        k: usize,
        t: f64,
        (part, unit, body): (usize, usize, bool),
        f: usize,
        outline: &[Vec2; 4],
        qb: &Bounds,
    ) {
        let slot = usize::from(body);
        let n_kerbs = self.kerbs.len();
        let (bounds, kind) = if f < n_kerbs {
            if body && !self.kerbs[f].body {
                return;
            }
            (&self.kerbs[f].line.bounds, Kind::Kerb)
        } else {
            let a = &self.areas[f - n_kerbs];
            if body && a.kind == Kind::Overrun {
                return;
            }
            (a.bounds(), a.kind)
        };
        let best_so_far = self.nearest[unit][slot]
            .as_ref()
            .map_or(f64::INFINITY, |n| n.clearance);
        // The clearance worth seeking: below the best so far (overrun areas have none).
        let limit = if kind == Kind::Overrun {
            0.0
        } else {
            best_so_far.max(0.0)
        };
        let key = part * self.n_features + f;
        // A part gets beyond a kerb or into an area only by crossing its line, which the
        // samples (5 cm of travel apart) see (and a kerb is only ever counted crossed so:
        // `PreparedKerb::approach`); so past the first sample a part with no open span whose
        // box is farther than the limit can be skipped.
        let was_open = self.open.contains_key(&key);
        if k > 0 && !was_open && bounds.gap(qb) > limit {
            return;
        }
        let a = if f < n_kerbs {
            self.kerbs[f].approach(outline, qb, limit, was_open)
        } else {
            self.areas[f - n_kerbs].approach(outline, qb, limit)
        };
        let corner = body.then(|| body_part(outline, a.at));
        if kind != Kind::Overrun && a.clearance < best_so_far {
            self.nearest[unit][slot] = Some(Nearest {
                clearance: a.clearance,
                feature: self.feature(f).0.to_string(),
                kind,
                part: self.part_name(part, corner).1,
                time: t,
                // Found once the nearest approach is known, in `finish`.
                station: f64::NAN,
                at: a.at,
            });
        }
        if a.inside {
            let depth = -a.clearance;
            if !was_open {
                self.inside_of[part].push(f);
            }
            let span = self.open.entry(key).or_insert(Span {
                start_time: t,
                end_time: t,
                deepest: (t, depth, a.at, corner),
            });
            span.end_time = t;
            if depth > span.deepest.1 {
                span.deepest = (t, depth, a.at, corner);
            }
        } else if let Some(span) = self.open.remove(&key) {
            self.inside_of[part].retain(|&x| x != f);
            self.close(span, part, f);
        }
    }

    /// The spans still open closed at the run's end, conflicts in order of their start, the
    /// nearest approaches' stations.
    fn finish(mut self) -> Clearances {
        for (key, span) in std::mem::take(&mut self.open) {
            let (part, f) = (key / self.n_features, key % self.n_features);
            self.close(span, part, f);
        }
        let order = |a: &Conflict, b: &Conflict| {
            a.start_time
                .total_cmp(&b.start_time)
                .then_with(|| a.unit.cmp(&b.unit))
                .then_with(|| a.part.cmp(&b.part))
        };
        self.conflicts.sort_by(order);
        self.overrun_use.sort_by(order);
        for n in self.nearest.iter_mut().flatten().flatten() {
            n.station = station_on(self.path_points, n.at);
        }
        let c = self.c;
        Clearances {
            units: self
                .nearest
                .into_iter()
                .enumerate()
                .map(|(i, [tyres, body])| UnitClearance {
                    unit: c.units[i].name.clone(),
                    tyres,
                    body,
                })
                .collect(),
            conflicts: self.conflicts,
            overrun_use: self.overrun_use,
        }
    }
}
