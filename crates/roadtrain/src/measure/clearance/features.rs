//! The scene's features prepared for the search: a kerb with its road side decided locally,
//! an obstacle or overrun area; each gives a part's approach (clearance, where, inside).

use geo::{Contains, Coord, Point, Polygon};

use super::geometry::*;
use crate::chain::Vec2;
use crate::scene::{Kerb, Kind};

/// An outline's signed approach to one feature at one sample.
#[derive(Debug, Clone, Copy)]
pub(super) struct Approach {
    /// Clearance \[m\] (negative: depth); infinite when nothing lies within the limit asked.
    pub(super) clearance: f64,
    /// The outline's point that decides it.
    pub(super) at: Vec2,
    /// Whether the outline meets the feature (a touch counts).
    pub(super) inside: bool,
}

impl Approach {
    pub(super) fn none(at: Vec2) -> Self {
        Approach {
            clearance: f64::INFINITY,
            at,
            inside: false,
        }
    }
}

/// A kerb prepared for the check: its segments with the road side of each.
pub(super) struct PreparedKerb<'a> {
    pub(super) id: &'a str,
    /// Whether bodies are checked against it.
    pub(super) body: bool,
    pub(super) line: Polyline,
    /// Unit normal of each segment pointing to the road side.
    pub(super) normals: Vec<Vec2>,
}

impl<'a> PreparedKerb<'a> {
    pub(super) fn new(kerb: &'a Kerb, path: &Polyline) -> Self {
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
    pub(super) fn signed(&self, p: Vec2) -> f64 {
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
    pub(super) fn approach(
        &self,
        q: &[Vec2; 4],
        qb: &Bounds,
        limit: f64,
        was_beyond: bool,
    ) -> Approach {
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
pub(super) struct PreparedArea<'a> {
    pub(super) id: &'a str,
    pub(super) kind: Kind,
    pub(super) polygon: &'a Polygon<f64>,
    /// Every ring (exterior first).
    pub(super) rings: Vec<Polyline>,
}

impl<'a> PreparedArea<'a> {
    pub(super) fn new(id: &'a str, kind: Kind, polygon: &'a Polygon<f64>) -> Self {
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

    pub(super) fn bounds(&self) -> &Bounds {
        &self.rings[0].bounds
    }

    pub(super) fn contains(&self, p: Vec2) -> bool {
        self.bounds().gap_to_point(p) == 0.0
            && self
                .polygon
                .contains(&Point::from(Coord { x: p[0], y: p[1] }))
    }

    /// Distance from `p` to the area's boundary.
    pub(super) fn to_boundary(&self, p: Vec2) -> f64 {
        self.rings
            .iter()
            .map(|r| r.nearest(p).0)
            .fold(f64::INFINITY, f64::min)
    }

    /// The approach of outline `q` (box `qb`); a clearance is sought only below `limit`.
    pub(super) fn approach(&self, q: &[Vec2; 4], qb: &Bounds, limit: f64) -> Approach {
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
