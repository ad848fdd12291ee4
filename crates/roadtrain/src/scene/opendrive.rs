//! Scenes from OpenDRIVE (`.xodr`, read by the `xodr` crate; `docs/scenes.md`).
//!
//! - The drivable surface is the union of the network's driving lanes, each the strip of its
//!   width about its centre line (widened by [`OVERLAP`] each side so that neighbouring lanes
//!   overlap instead of leaving rounding slivers). The boundary of that union is the kerbs —
//!   the outer lane borders and road edges — less the cross-sections where the network stops
//!   (a road's open end: the road goes on beyond the map, so that edge is no kerb).
//! - The path is the route along the lane centres, in the direction of traffic, from the
//!   driving lane nearest one point to the driving lane nearest another (the crate's router;
//!   centre points every 2 m on straights, closer on curves).
//!
//! Coordinates are the map's own metres (its inertial frame, X east, Y north).

use geo::{Coord, LineString, Polygon};

use super::{Frame, Kerb, Scene, SceneError, ScenePath};
use crate::number::short;

/// How far each lane's strip is widened on each side \[m\].
pub const OVERLAP: f64 = 0.001;

/// Rings of the union smaller than this are rounding slivers, not kerbs \[m²\].
const SLIVER: f64 = 0.5;

/// Distance within which a boundary point lies on an open road end \[m\].
const ON_END: f64 = 0.01;

fn signed_area(ring: &[[f64; 2]]) -> f64 {
    0.5 * ring
        .windows(2)
        .map(|w| w[0][0] * w[1][1] - w[1][0] * w[0][1])
        .sum::<f64>()
}

fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    libm::hypot(p[0] - a[0] - t * ab[0], p[1] - a[1] - t * ab[1])
}

/// Spacing of the points put on a route's straight pieces \[m\].
const STRAIGHT_STEP: f64 = 0.25;

/// The route's points with the straight pieces filled in every [`STRAIGHT_STEP`]: the router
/// samples straights every 2 m, and a path tabulated through such points would round a
/// straight-to-arc join over 2 m instead of a quarter metre. A segment is straight when it runs
/// on in line with a neighbour (turning angle below 1e-6 rad at one of its ends); arcs keep the
/// points the crate baked on them (which lie on the curve).
fn densify_straights(p: &[Coord<f64>]) -> Vec<Coord<f64>> {
    let turn = |k: usize| -> f64 {
        if k == 0 || k + 1 >= p.len() {
            return 0.0;
        }
        let (a, b) = (
            (p[k].x - p[k - 1].x, p[k].y - p[k - 1].y),
            (p[k + 1].x - p[k].x, p[k + 1].y - p[k].y),
        );
        libm::atan2(a.0 * b.1 - a.1 * b.0, a.0 * b.0 + a.1 * b.1).abs()
    };
    let mut out = vec![p[0]];
    for k in 0..p.len().saturating_sub(1) {
        let (a, b) = (p[k], p[k + 1]);
        let straight = turn(k) < 1e-6 || turn(k + 1) < 1e-6;
        let n = if straight {
            (libm::hypot(b.x - a.x, b.y - a.y) / STRAIGHT_STEP)
                .ceil()
                .max(1.0) as usize
        } else {
            1
        };
        for j in 1..=n {
            let t = j as f64 / n as f64;
            out.push(Coord {
                x: a.x + t * (b.x - a.x),
                y: a.y + t * (b.y - a.y),
            });
        }
    }
    out
}

/// A route as written `X1,Y1:X2,Y2` \[m\]: its two ends, if it is one (finite numbers).
pub fn route_ends(spec: &str) -> Option<((f64, f64), (f64, f64))> {
    let point = |t: &str| -> Option<(f64, f64)> {
        let (x, y) = t.split_once(',')?;
        let (x, y): (f64, f64) = (x.trim().parse().ok()?, y.trim().parse().ok()?);
        (x.is_finite() && y.is_finite()).then_some((x, y))
    };
    let (a, b) = spec.split_once(':')?;
    Some((point(a)?, point(b)?))
}

/// The scene of the OpenDRIVE `text` of file `file` (for messages), with the route from
/// `from` to `to` (x, y \[m\]) as its one path, named `path_id`.
pub fn read(
    text: &str,
    file: &str,
    path_id: &str,
    from: (f64, f64),
    to: (f64, f64),
) -> Result<Scene, SceneError> {
    let err = |m: String| SceneError(format!("{file}: {m}"));
    let (net, provenance) = xodr::load_str_with_provenance(text).map_err(|e| err(e.to_string()))?;
    // What the importer skipped (a road with a non-finite number, an include a string
    // cannot read) reaches the user.
    let mut warnings: Vec<String> = provenance
        .warnings
        .iter()
        .map(|w| format!("{file}: {w}"))
        .collect();
    let lanes: Vec<&xodr::Lane> = net.driving_lanes().collect();
    if lanes.is_empty() {
        return Err(err("the network has no driving lane".into()));
    }
    check_lanes(&lanes).map_err(err)?;
    let (strips, ends) = lane_strips(&lanes, file, &mut warnings);
    let kerbs = road_edges(&strips, &ends);
    let path = route_path(&net, from, to).map_err(err)?;
    Ok(Scene {
        frame: Frame::Local,
        warnings,
        kerbs,
        obstacles: Vec::new(),
        overruns: Vec::new(),
        paths: vec![ScenePath {
            id: path_id.to_string(),
            line: LineString::new(path),
        }],
    })
}

/// The most points the driving lanes of a network may have together: about 50 km of lanes at
/// the reader's spacing. The union of the lanes' strips grows with their crossings.
const MAX_LANE_POINTS: usize = 200_000;

/// The driving lanes are bounded (at most [`MAX_LANE_POINTS`] points) and none crosses itself:
/// a lane that loops over itself (a road of many turns in a few metres, which an edited file
/// can hold) has no road side, and the union of its strip's thousands of crossings would take
/// minutes and gigabytes.
fn check_lanes(lanes: &[&xodr::Lane]) -> Result<(), String> {
    let total: usize = lanes.iter().map(|l| l.center.points().len()).sum();
    if total > MAX_LANE_POINTS {
        return Err(format!(
            "the driving lanes have {total} points; a network has at most {MAX_LANE_POINTS} (about 50 km of lanes)"
        ));
    }
    for lane in lanes {
        let pts = lane.center.points();
        let line = LineString::new(
            pts.iter()
                .map(|p| Coord {
                    x: f64::from(p.x),
                    y: f64::from(p.y),
                })
                .collect(),
        );
        if let Some((a, b)) = super::self_intersection(&line) {
            let p = pts[0];
            return Err(format!(
                "a driving lane from ({}, {}) crosses itself (segments {a} and {b} of its {} points): a lane that loops over itself is not a road",
                short(f64::from(p.x)),
                short(f64::from(p.y)),
                pts.len()
            ));
        }
    }
    Ok(())
}

/// Each driving lane's strip (its centre line widened by half its width and [`OVERLAP`]), and
/// its two end cross-sections (centre, left, right); a lane without a usable direction is left
/// out with a warning.
#[allow(clippy::type_complexity)]
fn lane_strips(
    lanes: &[&xodr::Lane],
    file: &str,
    warnings: &mut Vec<String>,
) -> (Vec<Polygon<f64>>, Vec<([f64; 2], [f64; 2], [f64; 2])>) {
    let mut strips = Vec::new();
    let mut ends: Vec<([f64; 2], [f64; 2], [f64; 2])> = Vec::new(); // (centre, left, right)
    for lane in lanes {
        let pts = lane.center.points();
        let tangents = lane.center.tangents();
        let half = |k: usize| {
            let w = lane.widths.get(k).or(lane.widths.last()).copied();
            0.5 * f64::from(w.unwrap_or(lane.width)) + OVERLAP
        };
        let (mut left, mut right) = (Vec::new(), Vec::new());
        for (k, p) in pts.iter().enumerate() {
            let t = tangents[k.min(tangents.len() - 1)];
            let (tx, ty) = (f64::from(t.x), f64::from(t.y));
            let l = libm::hypot(tx, ty);
            if l.is_nan() || l <= 0.0 {
                continue;
            }
            let n = [-ty / l, tx / l];
            let (x, y, h) = (f64::from(p.x), f64::from(p.y), half(k));
            left.push([x + h * n[0], y + h * n[1]]);
            right.push([x - h * n[0], y - h * n[1]]);
        }
        if left.len() < 2 {
            warnings.push(format!(
                "{file}: a driving lane of {} points without a usable direction was left out",
                pts.len()
            ));
            continue;
        }
        let (c0, c1) = (
            [f64::from(pts[0].x), f64::from(pts[0].y)],
            [
                f64::from(pts[pts.len() - 1].x),
                f64::from(pts[pts.len() - 1].y),
            ],
        );
        ends.push((c0, left[0], right[0]));
        ends.push((c1, left[left.len() - 1], right[right.len() - 1]));
        let ring: Vec<Coord<f64>> = left
            .iter()
            .chain(right.iter().rev())
            .chain(std::iter::once(&left[0]))
            .map(|p| Coord { x: p[0], y: p[1] })
            .collect();
        strips.push(Polygon::new(LineString::new(ring), vec![]));
    }
    (strips, ends)
}

/// The road's edges as kerbs: the rings of the lanes' union, the road on their inner side,
/// without the cross-sections where the network stops (an end no other lane meets).
fn road_edges(strips: &[Polygon<f64>], ends: &[([f64; 2], [f64; 2], [f64; 2])]) -> Vec<Kerb> {
    // An end no other lane meets is where the network stops.
    let open: Vec<([f64; 2], [f64; 2])> = ends
        .iter()
        .enumerate()
        .filter(|(i, e)| {
            !ends.iter().enumerate().any(|(j, o)| {
                j / 2 != i / 2 && libm::hypot(o.0[0] - e.0[0], o.0[1] - e.0[1]) < ON_END
            })
        })
        .map(|(_, e)| (e.1, e.2))
        .collect();
    let on_open_end = |p: [f64; 2]| open.iter().any(|c| to_segment(p, c.0, c.1) < ON_END);
    let surface = geo::unary_union(strips);
    let mut kerbs = Vec::new();
    for polygon in &surface {
        let rings = std::iter::once((polygon.exterior(), true))
            .chain(polygon.interiors().iter().map(|r| (r, false)));
        for (ring, exterior) in rings {
            let pts: Vec<[f64; 2]> = ring.coords().map(|c| [c.x, c.y]).collect();
            let area = signed_area(&pts);
            if area.abs() < SLIVER {
                continue;
            }
            // The road is inside an exterior ring and outside a hole.
            let road_on_left = exterior == (area > 0.0);
            let n = pts.len() - 1;
            let dropped: Vec<bool> = (0..n)
                .map(|j| {
                    let (a, b) = (pts[j], pts[j + 1]);
                    let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
                    on_open_end(a) && on_open_end(b) && on_open_end(mid)
                })
                .collect();
            let runs = runs_kept(&pts, &dropped);
            for run in runs {
                let id = format!("road edge {}", kerbs.len());
                kerbs.push(Kerb {
                    id,
                    line: LineString::new(run.iter().map(|p| Coord { x: p[0], y: p[1] }).collect()),
                    body_may_overhang: false,
                    road_on_left: Some(road_on_left),
                });
            }
        }
    }
    kerbs
}

/// The runs of a closed ring `pts` (first point repeated last) between its `dropped` segments.
fn runs_kept(pts: &[[f64; 2]], dropped: &[bool]) -> Vec<Vec<[f64; 2]>> {
    let n = pts.len() - 1;
    let mut runs: Vec<Vec<[f64; 2]>> = Vec::new();
    match dropped.iter().position(|&d| d) {
        None => runs.push(pts.to_vec()),
        Some(first) => {
            let mut run: Vec<[f64; 2]> = Vec::new();
            for k in 1..=n {
                let j = (first + k) % n;
                if dropped[j] {
                    if run.len() >= 2 {
                        runs.push(std::mem::take(&mut run));
                    }
                    run.clear();
                } else {
                    if run.is_empty() {
                        run.push(pts[j]);
                    }
                    run.push(pts[j + 1]);
                }
            }
            if run.len() >= 2 {
                runs.push(run);
            }
        }
    }
    runs
}

/// The route from `from` to `to` along the driving lanes, points at least 1 cm apart, long
/// straights densified; at least two points.
fn route_path(
    net: &xodr::RoadNetwork,
    from: (f64, f64),
    to: (f64, f64),
) -> Result<Vec<Coord<f64>>, String> {
    let route = net
        .route(
            xodr::Point::new(from.0 as f32, from.1 as f32, 0.0),
            xodr::Point::new(to.0 as f32, to.1 as f32, 0.0),
        )
        .ok_or_else(|| {
            format!(
                "no route from ({}, {}) to ({}, {}) along the driving lanes, in the direction \
                 of traffic",
                from.0, from.1, to.0, to.1
            )
        })?;
    let mut path: Vec<Coord<f64>> = Vec::new();
    for p in route {
        let c = Coord {
            x: f64::from(p.x),
            y: f64::from(p.y),
        };
        if path
            .last()
            .is_none_or(|q: &Coord<f64>| libm::hypot(q.x - c.x, q.y - c.y) > 0.01)
        {
            path.push(c);
        }
    }
    let path = densify_straights(&path);
    if path.len() < 2 {
        return Err(format!(
            "the route from ({}, {}) to ({}, {}) is a single point",
            from.0, from.1, to.0, to.1
        ));
    }
    Ok(path)
}
