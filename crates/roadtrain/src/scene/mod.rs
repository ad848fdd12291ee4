//! Scenes: the road around a manoeuvre (`docs/scenes.md`) — kerbs, obstacles, overrun areas
//! and the paths a driver may follow — read from a file into plain planar geometry (the `geo`
//! types, metres, in the scene's local frame) that the clearance measure
//! ([`crate::measure::clearance`]) checks the swept envelopes against.
//!
//! [`geojson`] reads a GeoJSON FeatureCollection in a local metric frame or in WGS84
//! longitude/latitude ([`projection`] maps the latter to a local tangent plane), [`opendrive`]
//! an OpenDRIVE road network with a route through it; [`drive`]
//! drives one of its paths and checks the clearances.

pub mod drive;
pub mod geojson;
pub mod opendrive;
pub mod projection;

use geo::{Coord, LineString, Polygon};

/// The most features a scene may have (a MultiLineString or MultiPolygon counts each part).
pub const MAX_FEATURES: usize = 100_000;
/// The largest coordinate of a local scene \[m\] (the driver's path has the same bound).
pub const MAX_LOCAL: f64 = 1.0e5;
/// The most vertices one feature may have (a path's: [`crate::driver::MAX_WAYPOINTS`]).
pub const MAX_FEATURE_VERTICES: usize = crate::driver::MAX_WAYPOINTS;
/// The most vertices a scene may have in all.
pub const MAX_VERTICES: usize = 2_000_000;

/// Checks a scene's size before any work on it: `features` yields each feature's name and
/// vertex count. The error names the rule (and the feature over its own bound).
pub fn check_size(features: impl IntoIterator<Item = (String, usize)>) -> Result<(), String> {
    let (mut n, mut total) = (0usize, 0usize);
    for (name, vertices) in features {
        n += 1;
        if n > MAX_FEATURES {
            return Err(format!(
                "more than {MAX_FEATURES} features: a scene has at most {MAX_FEATURES}"
            ));
        }
        if vertices > MAX_FEATURE_VERTICES {
            return Err(format!(
                "{name}: {vertices} vertices: a feature has at most {MAX_FEATURE_VERTICES}"
            ));
        }
        total += vertices;
        if total > MAX_VERTICES {
            return Err(format!(
                "more than {MAX_VERTICES} vertices in all: a scene has at most {MAX_VERTICES}"
            ));
        }
    }
    Ok(())
}

/// What a feature of a scene is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    /// A kerb line: no tyre may cross it; bodies may not either unless the kerb allows
    /// overhang.
    Kerb,
    /// An obstacle (island, pole, building, parked vehicle): nothing may enter it.
    Obstacle,
    /// A mountable overrun area (apron): tyres may run on it and bodies pass over it; its use
    /// is reported, not a conflict.
    Overrun,
    /// A path a driver may follow (a lane centre or a design path).
    Path,
}

impl Kind {
    /// The `kind` property's spelling.
    pub const NAMES: [&'static str; 4] = ["kerb", "obstacle", "overrun", "path"];

    /// The kind spelled `name` in a file.
    pub fn parse(name: &str) -> Option<Kind> {
        match name {
            "kerb" | "curb" => Some(Kind::Kerb),
            "obstacle" => Some(Kind::Obstacle),
            "overrun" => Some(Kind::Overrun),
            "path" => Some(Kind::Path),
            _ => None,
        }
    }

    /// The spelling in files and outputs.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// A kerb line.
#[derive(Debug, Clone, PartialEq)]
pub struct Kerb {
    /// The feature's id (or `kerb #k`, k its index in the file, when it has none).
    pub id: String,
    /// The line \[m\].
    pub line: LineString<f64>,
    /// Whether bodies may overhang it (a low kerb with nothing above it); tyres never may.
    pub body_may_overhang: bool,
    /// The side of the line, looking along the direction it is drawn, where the road is:
    /// `Some(true)` left, `Some(false)` right; `None`: the side the driven path is on where it
    /// passes nearest the kerb.
    pub road_on_left: Option<bool>,
}

/// An obstacle or an overrun area.
#[derive(Debug, Clone, PartialEq)]
pub struct Area {
    /// The feature's id (or `<kind> #k`).
    pub id: String,
    /// Its outline, with holes (an apron ring round an island) \[m\].
    pub polygon: Polygon<f64>,
}

/// A path a driver may follow.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenePath {
    /// The feature's id (required for paths).
    pub id: String,
    /// The path's points in driving order \[m\].
    pub line: LineString<f64>,
}

impl ScenePath {
    /// Length along the polyline \[m\].
    pub fn length(&self) -> f64 {
        self.line
            .lines()
            .map(|l| (l.dx() * l.dx() + l.dy() * l.dy()).sqrt())
            .sum()
    }
}

/// How a scene's coordinates were given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame {
    /// Metres in a local (or projected) frame, X east, Y north, used as they are.
    Local,
    /// WGS84 longitude/latitude \[deg\], projected to the tangent plane at `origin`
    /// (longitude, latitude \[deg\]), X east, Y north.
    Wgs84 {
        /// The tangent point: the centre of the scene's bounding box \[deg\].
        origin: (f64, f64),
    },
}

/// A scene in its local metric frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// How the file gave its coordinates.
    pub frame: Frame,
    /// Kerb lines.
    pub kerbs: Vec<Kerb>,
    /// Obstacles.
    pub obstacles: Vec<Area>,
    /// Overrun areas.
    pub overruns: Vec<Area>,
    /// Paths.
    pub paths: Vec<ScenePath>,
    /// What the reader dropped or changed, in words (an OpenDRIVE road it could not read);
    /// shown to the user and written into drive.json.
    pub warnings: Vec<String>,
}

impl Scene {
    /// The path with id `id`.
    pub fn path(&self, id: &str) -> Option<&ScenePath> {
        self.paths.iter().find(|p| p.id == id)
    }

    /// The path with id `id`, or an error listing the paths there are.
    pub fn require_path(&self, id: &str) -> Result<&ScenePath, SceneError> {
        self.path(id).ok_or_else(|| {
            SceneError(format!(
                "the scene has no path `{id}`; its paths: {}",
                self.path_ids().join(", ")
            ))
        })
    }

    /// Adds `path` to the scene's paths: refused (in words) if it has fewer than two
    /// distinct points, crosses itself, or repeats an id.
    pub fn add_path(&mut self, path: ScenePath) -> Result<(), String> {
        if path.line.0.len() < 2 {
            return Err("a path needs two distinct points".into());
        }
        if let Some((a, b)) = self_intersection(&path.line) {
            return Err(format!("the path crosses itself (segments {a} and {b})"));
        }
        if self.path(&path.id).is_some() {
            return Err(format!("a second path with id `{}`", path.id));
        }
        self.paths.push(path);
        Ok(())
    }

    /// The ids of the paths, in file order.
    pub fn path_ids(&self) -> Vec<&str> {
        self.paths.iter().map(|p| p.id.as_str()).collect()
    }

    /// The scene mirrored about the X axis (y → −y): left turns become right turns.
    pub fn mirrored(&self) -> Scene {
        let flip = |c: Coord<f64>| Coord { x: c.x, y: -c.y };
        let line = |l: &LineString<f64>| LineString::from_iter(l.coords().map(|&c| flip(c)));
        let poly = |p: &Polygon<f64>| {
            Polygon::new(line(p.exterior()), p.interiors().iter().map(line).collect())
        };
        Scene {
            frame: self.frame,
            warnings: self.warnings.clone(),
            kerbs: self
                .kerbs
                .iter()
                .map(|k| Kerb {
                    line: line(&k.line),
                    ..k.clone()
                })
                .collect(),
            obstacles: self
                .obstacles
                .iter()
                .map(|a| Area {
                    polygon: poly(&a.polygon),
                    ..a.clone()
                })
                .collect(),
            overruns: self
                .overruns
                .iter()
                .map(|a| Area {
                    polygon: poly(&a.polygon),
                    ..a.clone()
                })
                .collect(),
            paths: self
                .paths
                .iter()
                .map(|p| ScenePath {
                    line: line(&p.line),
                    ..p.clone()
                })
                .collect(),
        }
    }
}

/// A scene that cannot be read, naming the file, the feature and the rule broken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct SceneError(pub String);

/// The first pair (by the earlier segment) of non-adjacent segments of `l` that meet, if any:
/// each segment against those whose boxes meet its own, found in an R*-tree, O(n log n) for a
/// path that does not fold on itself.
pub(crate) fn self_intersection(l: &LineString<f64>) -> Option<(usize, usize)> {
    use rstar::{primitives::GeomWithData, primitives::Rectangle, RTree, AABB};
    let segments: Vec<geo::Line<f64>> = l.lines().collect();
    let boxes: Vec<_> = segments
        .iter()
        .enumerate()
        .map(|(i, s)| {
            GeomWithData::new(
                Rectangle::from_corners([s.start.x, s.start.y], [s.end.x, s.end.y]),
                i,
            )
        })
        .collect();
    let tree = RTree::bulk_load(boxes);
    let mut first: Option<(usize, usize)> = None;
    for (i, a) in segments.iter().enumerate() {
        let envelope = AABB::from_corners([a.start.x, a.start.y], [a.end.x, a.end.y]);
        for b in tree.locate_in_envelope_intersecting(envelope) {
            let j = b.data;
            if j < i + 2 {
                continue;
            }
            if geo::algorithm::line_intersection::line_intersection(*a, segments[j]).is_some()
                && first.is_none_or(|f| (i, j) < f)
            {
                first = Some((i, j));
            }
        }
        if first.is_some_and(|f| f.0 == i) {
            break;
        }
    }
    first
}
