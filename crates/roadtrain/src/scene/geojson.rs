//! Scenes from GeoJSON (RFC 7946; `docs/scenes.md`): a FeatureCollection whose features say
//! what they are in a `kind` property — `kerb` (LineString or MultiLineString), `obstacle`
//! and `overrun` (Polygon or MultiPolygon, holes allowed), `path` (LineString with an `id`).
//!
//! Coordinates are WGS84 longitude/latitude, as RFC 7946 has it, unless the collection says
//! `"frame": "local"` (metres, X east, Y north), or carries a legacy `crs` member naming a
//! projected reference system (metres as exported by QGIS or a CAD tool). WGS84 scenes are
//! projected to the tangent plane at the centre of their bounding box
//! ([`super::projection`]).

use super::projection::{centre_of, TangentPlane, MAX_LATITUDE};
use super::{Area, Frame, Kerb, Kind, Scene, SceneError, ScenePath, MAX_LOCAL};
use crate::number::short;
use geo::{Coord, LineString, Polygon, Validation};
use serde_json::Value;

/// A file's coordinates to the scene's local metres.
type ToLocal = Box<dyn Fn((f64, f64)) -> (f64, f64)>;

/// One feature before projection: its kind, id and rings or lines of raw coordinates.
struct Raw {
    kind: Kind,
    id: String,
    /// Lines (kerbs, paths) or polygons (rings; the first the exterior).
    parts: Vec<Vec<Vec<(f64, f64)>>>,
    body_may_overhang: bool,
    road_on_left: Option<bool>,
}

/// The scene in GeoJSON `text` of file `file` (for messages).
pub fn read(text: &str, file: &str) -> Result<Scene, SceneError> {
    let err = |m: String| SceneError(format!("{file}: {m}"));
    let doc: Value = serde_json::from_str(text).map_err(|e| err(format!("not JSON: {e}")))?;
    let obj = doc
        .as_object()
        .ok_or_else(|| err("a scene is a GeoJSON FeatureCollection object".into()))?;
    if obj.get("type").and_then(Value::as_str) != Some("FeatureCollection") {
        return Err(err(
            "a scene is a GeoJSON FeatureCollection (\"type\": \"FeatureCollection\")".into(),
        ));
    }
    let wgs84 = frame_is_wgs84(obj).map_err(err)?;
    let features = obj
        .get("features")
        .and_then(Value::as_array)
        .ok_or_else(|| err("a FeatureCollection needs a `features` array".into()))?;
    // Bounded before any work on a feature (the parts and vertices once they are read).
    if features.len() > super::MAX_FEATURES {
        return Err(err(format!(
            "{} features: a scene has at most {}",
            features.len(),
            super::MAX_FEATURES
        )));
    }
    let raws = features
        .iter()
        .enumerate()
        .map(|(k, f)| raw_feature(k, f).map_err(err))
        .collect::<Result<Vec<_>, _>>()?;
    super::check_size(raws.iter().enumerate().flat_map(|(k, r)| {
        r.parts.iter().map(move |part| {
            (
                format!("feature {k} (`{}`)", r.id),
                part.iter().map(Vec::len).sum::<usize>(),
            )
        })
    }))
    .map_err(err)?;
    if raws.is_empty() {
        return Err(err("the scene has no features".into()));
    }
    let (frame, to_local) = frame_of(&raws, wgs84).map_err(err)?;
    let mut scene = Scene {
        frame,
        warnings: Vec::new(),
        kerbs: Vec::new(),
        obstacles: Vec::new(),
        overruns: Vec::new(),
        paths: Vec::new(),
    };
    for (k, raw) in raws.into_iter().enumerate() {
        add_feature(&mut scene, k, raw, &to_local).map_err(err)?;
    }
    Ok(scene)
}

/// The scene's frame and the map of its coordinates to the plane: WGS84 ranges checked, then
/// the tangent plane at the scene's own centre; or local metres within their bounds.
fn frame_of(raws: &[Raw], wgs84: bool) -> Result<(Frame, ToLocal), String> {
    // Frame: WGS84 ranges checked, then the tangent plane at the bounding box's centre.
    let all = || raws.iter().flat_map(|r| r.parts.iter().flatten().flatten());
    Ok(if wgs84 {
        if let Some(p) = all().find(|p| !(p.0.abs() <= 180.0 && p.1.abs() <= 90.0)) {
            return Err(format!(
                "({}, {}) is not a WGS84 longitude, latitude: a scene in metres needs \
                 \"frame\": \"local\" in the FeatureCollection",
                p.0, p.1
            ));
        }
        if let Some(p) = all().find(|p| p.1.abs() > MAX_LATITUDE) {
            return Err(format!(
                "({}, {}): latitudes beyond ±{MAX_LATITUDE}° (within about 55 km of a pole) \
                 are not supported: give the scene in metres with \"frame\": \"local\"",
                short(p.0),
                short(p.1)
            ));
        }
        // About the scene's own centre on the ellipsoid (longitudes need no unwrapping: the
        // projection goes through Earth-centred coordinates).
        let origin = centre_of(all().copied());
        let plane = TangentPlane::at(origin);
        if let Some(p) = all().find(|p| {
            let (e, n) = plane.project(p.0, p.1);
            !(e.abs() <= MAX_LOCAL && n.abs() <= MAX_LOCAL)
        }) {
            return Err(format!(
                "({}, {}) lies more than {} km from the scene's centre ({}, {}): a scene spans at most ±{} km",
                short(p.0),
                short(p.1),
                short(MAX_LOCAL / 1e3),
                short(origin.0),
                short(origin.1),
                short(MAX_LOCAL / 1e3)
            ));
        }
        (
            Frame::Wgs84 { origin },
            Box::new(move |p| plane.project(p.0, p.1)),
        )
    } else {
        if let Some(p) = all().find(|p| !(p.0.abs() <= MAX_LOCAL && p.1.abs() <= MAX_LOCAL)) {
            return Err(format!(
                "({}, {}) m lies beyond ±{MAX_LOCAL} m of the local origin",
                p.0, p.1
            ));
        }
        (Frame::Local, Box::new(|p| p))
    })
}

/// Feature `k` of the scene into `scene`, its coordinates mapped by `to_local`: kerbs and
/// paths as lines (a path that crosses itself or repeats an id refused), obstacles and overrun
/// areas as valid closed polygons.
fn add_feature(scene: &mut Scene, k: usize, raw: Raw, to_local: &ToLocal) -> Result<(), String> {
    let name = format!("feature {k} (`{}`)", raw.id);
    let line = |pts: &[(f64, f64)]| -> LineString<f64> {
        let mut out: Vec<Coord<f64>> = Vec::with_capacity(pts.len());
        for &p in pts {
            let (x, y) = to_local(p);
            if out.last().is_none_or(|q: &Coord<f64>| q.x != x || q.y != y) {
                out.push(Coord { x, y });
            }
        }
        LineString::new(out)
    };
    let n_parts = raw.parts.len();
    for (j, part) in raw.parts.iter().enumerate() {
        let id = if n_parts > 1 {
            format!("{}[{j}]", raw.id)
        } else {
            raw.id.clone()
        };
        match raw.kind {
            Kind::Kerb | Kind::Path => {
                let l = line(&part[0]);
                if l.0.len() < 2 {
                    return Err(format!("{name}: a line needs two distinct points"));
                }
                if raw.kind == Kind::Path {
                    scene
                        .add_path(ScenePath { id, line: l })
                        .map_err(|e| format!("{name}: {e}"))?;
                } else {
                    scene.kerbs.push(Kerb {
                        id,
                        line: l,
                        body_may_overhang: raw.body_may_overhang,
                        road_on_left: raw.road_on_left,
                    });
                }
            }
            Kind::Obstacle | Kind::Overrun => {
                for (r, ring) in part.iter().enumerate() {
                    let (first, last) = (ring[0], ring[ring.len() - 1]);
                    if first != last {
                        return Err(format!(
                            "{name}: unclosed polygon: ring {r} starts at ({}, {}) and \
                             ends at ({}, {})",
                            first.0, first.1, last.0, last.1
                        ));
                    }
                }
                let polygon =
                    Polygon::new(line(&part[0]), part[1..].iter().map(|r| line(r)).collect());
                if let Err(e) = polygon.check_validation() {
                    return Err(format!("{name}: invalid polygon: {e}"));
                }
                let area = Area { id, polygon };
                if raw.kind == Kind::Obstacle {
                    scene.obstacles.push(area);
                } else {
                    scene.overruns.push(area);
                }
            }
        }
    }
    Ok(())
}

/// Whether the collection's coordinates are WGS84: its `frame` member if it has one, else a
/// legacy `crs` member (a geographic one is WGS84, any other projected metres), else RFC 7946's
/// WGS84.
fn frame_is_wgs84(obj: &serde_json::Map<String, Value>) -> Result<bool, String> {
    if let Some(f) = obj.get("frame") {
        return match f.as_str() {
            Some("local") => Ok(false),
            Some("wgs84") => Ok(true),
            _ => Err(format!(
                "`frame` = {f}: must be \"local\" (metres) or \"wgs84\" (longitude, latitude)"
            )),
        };
    }
    if let Some(crs) = obj.get("crs") {
        // The legacy member is {"type": "name", "properties": {"name": "urn:ogc:def:crs:…"}};
        // anything else is not a CRS this reader can tell apart (it was taken as metres).
        let Some(name) = crs.pointer("/properties/name").and_then(Value::as_str) else {
            return Err(format!(
                "`crs` = {}: not a named CRS ({{\"type\": \"name\", \"properties\": {{\"name\": \"urn:ogc:def:crs:…\"}}}}); give \"frame\": \"local\" for metres or drop it for WGS84",
                crate::number::clip(&crs.to_string(), 40)
            ));
        };
        let geographic = ["CRS84", "EPSG::4326", "EPSG:4326"]
            .iter()
            .any(|g| name.ends_with(g));
        return Ok(geographic);
    }
    Ok(true)
}

/// Feature `k` read: kind, id and raw coordinates, checked for shape.
fn raw_feature(k: usize, value: &Value) -> Result<Raw, String> {
    let feature: geojson::Feature = serde_json::from_value(value.clone())
        .map_err(|e| format!("feature {k}: not a GeoJSON Feature: {e}"))?;
    let prop = |key: &str| feature.properties.as_ref().and_then(|p| p.get(key));
    let id = match (&feature.id, prop("id")) {
        (Some(geojson::feature::Id::String(s)), _) => Some(s.clone()),
        (Some(geojson::feature::Id::Number(n)), _) => Some(n.to_string()),
        (None, Some(Value::String(s))) => Some(s.clone()),
        (None, Some(Value::Number(n))) => Some(n.to_string()),
        _ => None,
    };
    let label_text = match &id {
        Some(i) => format!("feature {k} (`{i}`)"),
        None => format!("feature {k}"),
    };
    let label = || label_text.clone();
    let kind_name = prop("kind").and_then(Value::as_str).ok_or_else(|| {
        format!(
            "{}: no `kind` property; one of {}",
            label(),
            Kind::NAMES.join(", ")
        )
    })?;
    let kind = Kind::parse(kind_name).ok_or_else(|| {
        let near = Kind::NAMES
            .iter()
            .min_by(|a, b| {
                strsim::levenshtein(kind_name, a).cmp(&strsim::levenshtein(kind_name, b))
            })
            .unwrap();
        format!(
            "{}: unknown kind `{kind_name}` (did you mean `{near}`?); one of {}",
            label(),
            Kind::NAMES.join(", ")
        )
    })?;
    let body_may_overhang = match prop("body_may_overhang") {
        None => false,
        Some(Value::Bool(b)) => *b,
        Some(v) => {
            return Err(format!(
                "{}: `body_may_overhang` = {v}: must be true or false",
                label()
            ))
        }
    };
    let road_on_left = match prop("road_side") {
        None => None,
        Some(Value::String(v)) if v == "left" => Some(true),
        Some(Value::String(v)) if v == "right" => Some(false),
        Some(v) => {
            return Err(format!(
                "{}: `road_side` = {v}: must be \"left\" or \"right\" (looking along the line)",
                label()
            ))
        }
    };
    let id = match (id, kind) {
        (Some(i), _) => i,
        (None, Kind::Path) => return Err(format!("{}: a path needs an `id`", label())),
        (None, _) => format!("{} #{k}", kind.name()),
    };
    let geometry = feature
        .geometry
        .as_ref()
        .ok_or_else(|| format!("feature {k} (`{id}`): no geometry"))?;
    let pts = |ps: &[geojson::Position]| -> Result<Vec<(f64, f64)>, String> {
        ps.iter()
            .map(|p| {
                let s = p.as_slice();
                if s.len() < 2 || !s.iter().all(|v| v.is_finite()) {
                    Err(format!(
                        "feature {k} (`{id}`): a position needs two finite numbers"
                    ))
                } else {
                    Ok((s[0], s[1]))
                }
            })
            .collect()
    };
    use geojson::GeometryValue as G;
    let parts: Vec<Vec<Vec<(f64, f64)>>> = match (kind, &geometry.value) {
        (Kind::Kerb | Kind::Path, G::LineString { coordinates }) => vec![vec![pts(coordinates)?]],
        (Kind::Kerb, G::MultiLineString { coordinates }) => coordinates
            .iter()
            .map(|l| pts(l).map(|p| vec![p]))
            .collect::<Result<_, _>>()?,
        (Kind::Obstacle | Kind::Overrun, G::Polygon { coordinates }) => {
            vec![coordinates
                .iter()
                .map(|r| pts(r))
                .collect::<Result<_, _>>()?]
        }
        (Kind::Obstacle | Kind::Overrun, G::MultiPolygon { coordinates }) => coordinates
            .iter()
            .map(|poly| poly.iter().map(|r| pts(r)).collect::<Result<Vec<_>, _>>())
            .collect::<Result<_, _>>()?,
        (_, other) => {
            let wanted = match kind {
                Kind::Kerb => "a LineString or MultiLineString",
                Kind::Path => "a LineString",
                _ => "a Polygon or MultiPolygon",
            };
            return Err(format!(
                "feature {k} (`{id}`): a {} is {wanted}, not a {}",
                kind.name(),
                other.type_name()
            ));
        }
    };
    for part in &parts {
        if part.is_empty() || part.iter().any(|r| r.is_empty()) {
            return Err(format!("feature {k} (`{id}`): an empty line or ring"));
        }
    }
    Ok(Raw {
        kind,
        id,
        parts,
        body_may_overhang,
        road_on_left,
    })
}
