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

mod features;
mod geometry;

use features::{PreparedArea, PreparedKerb};
use geometry::*;

use super::Geometry;
use crate::chain::Vec2;
use crate::scene::{Kind, Scene, ScenePath};
use crate::vehicle::Combination;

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
        let (s, c) = libm::sincos(self.heading);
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
