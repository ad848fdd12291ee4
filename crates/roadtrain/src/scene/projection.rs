//! WGS84 longitude/latitude to a local tangent plane (east, north) \[m\] about an origin on
//! the ellipsoid: geodetic → Earth-centred Earth-fixed → east-north-up, keeping east and north
//! (an orthographic projection onto the tangent plane; points at zero height).
//!
//! Its distortion grows with the square of the distance d from the origin: lengths shrink by
//! about (d/R)²/2, so across a 1 km scene (d ≤ 0.7 km) distances differ from the geodesic
//! ones by less than a millimetre (measured in the tests: 2e-8 relative).

/// WGS84 semi-major axis \[m\].
const A: f64 = 6_378_137.0;
/// WGS84 flattening.
const F: f64 = 1.0 / 298.257_223_563;

/// The tangent plane at one origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentPlane {
    origin_ecef: [f64; 3],
    /// sin and cos of the origin's latitude and longitude.
    sin_lat: f64,
    cos_lat: f64,
    sin_lon: f64,
    cos_lon: f64,
}

/// Earth-centred Earth-fixed position \[m\] of longitude, latitude \[deg\] at zero height.
fn ecef(lon: f64, lat: f64) -> [f64; 3] {
    let e2 = F * (2.0 - F);
    let (sl, cl) = libm::sincos(lat.to_radians());
    let (so, co) = libm::sincos(lon.to_radians());
    let n = A / (1.0 - e2 * sl * sl).sqrt();
    [n * cl * co, n * cl * so, n * (1.0 - e2) * sl]
}

/// The latitude beyond which a scene is refused \[deg\]: within about 55 km of a pole
/// longitude lines converge so fast that a scene's degrees and metres no longer map by one
/// scale, which [`TangentPlane::unproject`] relies on.
pub const MAX_LATITUDE: f64 = 89.5;

/// The geodetic longitude, latitude \[deg\] of the point on the ellipsoid below the centroid
/// of `points` (longitude, latitude \[deg\]) in Earth-centred coordinates: the centre of a
/// scene anywhere on Earth — across the antimeridian, where the centre of the points'
/// longitude range lies on the far side of the planet, and near a pole.
pub fn centre_of(points: impl IntoIterator<Item = (f64, f64)>) -> (f64, f64) {
    let (mut sum, mut n) = ([0.0; 3], 0usize);
    for (lon, lat) in points {
        let p = ecef(lon, lat);
        (0..3).for_each(|i| sum[i] += p[i]);
        n += 1;
    }
    let c = sum.map(|v| v / n.max(1) as f64);
    let e2 = F * (2.0 - F);
    // On the surface tan(geodetic latitude) = z / ((1 − e²)·ρ); the centroid lies a few
    // metres below a small scene, which moves the latitude by far less than the scene.
    let lon = libm::atan2(c[1], c[0]).to_degrees();
    let lat = libm::atan2(c[2], (1.0 - e2) * libm::hypot(c[0], c[1])).to_degrees();
    (lon, lat)
}

/// `lon` \[deg\] wrapped to \[−180°, 180°).
pub fn wrap_longitude(lon: f64) -> f64 {
    (lon + 180.0).rem_euclid(360.0) - 180.0
}

impl TangentPlane {
    /// The plane tangent to the ellipsoid at longitude, latitude `origin` \[deg\].
    pub fn at(origin: (f64, f64)) -> Self {
        let (sin_lat, cos_lat) = libm::sincos(origin.1.to_radians());
        let (sin_lon, cos_lon) = libm::sincos(origin.0.to_radians());
        TangentPlane {
            origin_ecef: ecef(origin.0, origin.1),
            sin_lat,
            cos_lat,
            sin_lon,
            cos_lon,
        }
    }

    /// East and north \[m\] of longitude `lon`, latitude `lat` \[deg\].
    pub fn project(&self, lon: f64, lat: f64) -> (f64, f64) {
        let p = ecef(lon, lat);
        let d = [
            p[0] - self.origin_ecef[0],
            p[1] - self.origin_ecef[1],
            p[2] - self.origin_ecef[2],
        ];
        let east = -self.sin_lon * d[0] + self.cos_lon * d[1];
        let north = -self.sin_lat * self.cos_lon * d[0] - self.sin_lat * self.sin_lon * d[1]
            + self.cos_lat * d[2];
        (east, north)
    }

    /// Longitude, latitude \[deg\] of the point `east`, `north` \[m\] of the plane (on the
    /// ellipsoid below it), by fixed-point iteration of [`TangentPlane::project`]: for
    /// writing results back in the scene's own coordinates.
    pub fn unproject(&self, east: f64, north: f64) -> (f64, f64) {
        // Metres per degree at the origin, then Newton-like corrections with that scale.
        let (lon0, lat0) = (
            libm::atan2(self.sin_lon, self.cos_lon).to_degrees(),
            libm::atan2(self.sin_lat, self.cos_lat).to_degrees(),
        );
        let e2 = F * (2.0 - F);
        let w = (1.0 - e2 * self.sin_lat * self.sin_lat).sqrt();
        let m_lat = (A * (1.0 - e2) / (w * w * w)).to_radians();
        let m_lon = (A / w * self.cos_lat).to_radians();
        let (mut lon, mut lat) = (lon0 + east / m_lon, lat0 + north / m_lat);
        for _ in 0..8 {
            let (e, n) = self.project(lon, lat);
            lon += (east - e) / m_lon;
            lat += (north - n) / m_lat;
        }
        (wrap_longitude(lon), lat)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geo::{Distance, Geodesic, Point};

    #[test]
    fn distances_across_a_kilometre_match_the_geodesic() {
        let origin = (9.18, 48.78);
        let plane = TangentPlane::at(origin);
        let mut worst = 0.0f64;
        // Corners and edge midpoints of a 1 km square about the origin, all pairs.
        let (dlon, dlat) = (
            0.5 / (111.3 * libm::cos(48.78f64.to_radians())),
            0.5 / 111.2,
        );
        let pts: Vec<(f64, f64)> = (-1..=1)
            .flat_map(|i| (-1..=1).map(move |j| (i as f64, j as f64)))
            .map(|(i, j)| (origin.0 + i * dlon, origin.1 + j * dlat))
            .collect();
        for a in &pts {
            for b in &pts {
                if a == b {
                    continue;
                }
                let geodesic = Geodesic.distance(Point::new(a.0, a.1), Point::new(b.0, b.1));
                let (pa, pb) = (plane.project(a.0, a.1), plane.project(b.0, b.1));
                let planar = libm::hypot(pa.0 - pb.0, pa.1 - pb.1);
                worst = worst.max((planar - geodesic).abs() / geodesic);
            }
        }
        assert!(worst < 5e-8, "relative distance error {worst}");
    }

    #[test]
    fn a_scene_across_the_antimeridian_or_near_a_pole_is_centred_on_itself() {
        // Points 100 m either side of 180° at 30° N: the centre of their longitude range is
        // 0°, on the far side of the Earth; the centroid is on the antimeridian.
        let pts = [(179.999, 30.0), (-179.999, 30.0), (179.9995, 30.001)];
        let (lon, lat) = centre_of(pts);
        assert!(
            (lon.abs() - 180.0).abs() < 1e-3 && (lat - 30.0003).abs() < 1e-3,
            "{lon} {lat}"
        );
        let plane = TangentPlane::at((lon, lat));
        let (a, b) = (plane.project(179.999, 30.0), plane.project(-179.999, 30.0));
        // 0.002° of longitude at 30° N: 193 m.
        assert!(
            ((a.0 - b.0).abs() - 193.0).abs() < 1.0 && (a.1 - b.1).abs() < 1e-3,
            "{a:?} {b:?}"
        );
        // Back to valid WGS84 on either side.
        for p in pts {
            let (e, n) = plane.project(p.0, p.1);
            let (lo, la) = plane.unproject(e, n);
            assert!((-180.0..180.0).contains(&lo) && la.abs() <= 90.0);
            assert!((wrap_longitude(lo - p.0)).abs() < 1e-9 && (la - p.1).abs() < 1e-9);
        }
        // Near the south pole, a scene straddling the 0°/180° meridians.
        let pts = [(0.0, -89.4), (180.0, -89.4), (90.0, -89.4), (-90.0, -89.4)];
        let (_, lat) = centre_of(pts);
        assert!(lat < -89.9, "{lat}");
    }

    #[test]
    fn the_origin_maps_to_zero_and_back() {
        let plane = TangentPlane::at((-0.1276, 51.5072));
        let (e, n) = plane.project(-0.1276, 51.5072);
        assert!(e.abs() < 1e-9 && n.abs() < 1e-9);
        let (lon, lat) = plane.unproject(350.0, -420.0);
        let (e, n) = plane.project(lon, lat);
        assert!(
            (e - 350.0).abs() < 1e-7 && (n + 420.0).abs() < 1e-7,
            "{e} {n}"
        );
    }
}
