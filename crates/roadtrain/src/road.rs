//! The road surface under the plane model: its grade along the road and its cross-slope
//! across it, each constant or a profile against station (`docs/model.md`, "Road grade and
//! cross-slope").
//!
//! The road is locally a plane rising at grade p = tan θ along its direction and at q = tan β
//! towards its left (a cross-slope q > 0 falls to the right). The motion stays in that plane;
//! gravity then has an in-plane part −g (sin θ·e + sin β·n) per unit mass (e along the road, n
//! to its left) and a normal part g·cos θ·cos β. Both are exact when one of the slopes is zero
//! and differ by second-order terms (p·q) otherwise.
//!
//! Where the road runs: in a run with a path follower, along the path (a unit's station is the
//! follower's station less the unit's distance behind the reference point, its direction the
//! path's heading there); without one, along the world x-axis (a unit's station is the world x
//! of its centre of gravity).

use crate::loads::GRAVITY;
use crate::number::short;

/// A slope along the road: constant, or a table against station.
#[derive(Debug, Clone, PartialEq)]
pub enum Profile {
    /// The same slope everywhere (rise over run, 0.12 = 12 %).
    Constant(f64),
    /// (station \[m\], slope \[-\]) pairs, stations strictly increasing: linear between them,
    /// the end values beyond them.
    Table(Vec<(f64, f64)>),
}

impl Default for Profile {
    fn default() -> Self {
        Profile::Constant(0.0)
    }
}

/// Why a profile is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ProfileError(pub String);

/// The steepest slope accepted, 100 % (45°): beyond it the plane model is no longer a road.
pub const MAX_SLOPE: f64 = 1.0;

impl Profile {
    /// A checked table: at least one point, finite values, stations strictly increasing,
    /// slopes within ±[`MAX_SLOPE`].
    pub fn table(points: Vec<(f64, f64)>) -> Result<Profile, ProfileError> {
        if points.is_empty() {
            return Err(ProfileError(
                "a slope profile needs at least one point".into(),
            ));
        }
        for (k, &(s, p)) in points.iter().enumerate() {
            if !s.is_finite() || !p.is_finite() {
                return Err(ProfileError(format!(
                    "point {}: station {} m and slope {} must be finite",
                    k + 1,
                    short(s),
                    short(p)
                )));
            }
            if p.abs() > MAX_SLOPE {
                return Err(ProfileError(format!(
                    "point {}: slope {} exceeds ±{MAX_SLOPE} (100 %)",
                    k + 1,
                    short(p)
                )));
            }
            if k > 0 && s <= points[k - 1].0 {
                return Err(ProfileError(format!(
                    "point {}: station {} m does not increase on {} m",
                    k + 1,
                    short(s),
                    short(points[k - 1].0)
                )));
            }
        }
        Ok(Profile::Table(points))
    }

    /// A checked constant slope.
    pub fn constant(p: f64) -> Result<Profile, ProfileError> {
        if !p.is_finite() || p.abs() > MAX_SLOPE {
            return Err(ProfileError(format!(
                "slope {} must be finite and within ±{MAX_SLOPE} (100 %)",
                short(p)
            )));
        }
        Ok(Profile::Constant(p))
    }

    /// The slope at station `s` \[m\].
    pub fn at(&self, s: f64) -> f64 {
        match self {
            Profile::Constant(p) => *p,
            Profile::Table(points) => {
                let k = points.partition_point(|&(x, _)| x <= s);
                if k == 0 {
                    points[0].1
                } else if k == points.len() {
                    points[k - 1].1
                } else {
                    let ((s0, p0), (s1, p1)) = (points[k - 1], points[k]);
                    p0 + (p1 - p0) * (s - s0) / (s1 - s0)
                }
            }
        }
    }

    /// Whether the slope is zero everywhere.
    pub fn is_zero(&self) -> bool {
        match self {
            Profile::Constant(p) => *p == 0.0,
            Profile::Table(points) => points.iter().all(|&(_, p)| p == 0.0),
        }
    }
}

/// The road's grade and cross-slope.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Road {
    /// Grade along the road, rising positive \[-\].
    pub grade: Profile,
    /// Cross-slope, falling to the right of the road's direction positive \[-\].
    pub cross_slope: Profile,
    /// The two wheel tracks' roughness, if the road is rough (`roughness.rs`); stations as
    /// the grade's.
    pub roughness: Option<std::sync::Arc<crate::roughness::TwoTrack>>,
}

/// Gravity on a unit where the road has grade p and cross-slope q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gravity {
    /// In-plane acceleration along the road's direction \[m/s²\] (−g sin θ).
    pub along: f64,
    /// In-plane acceleration towards the road's left \[m/s²\] (−g sin β).
    pub left: f64,
    /// Normal part over g \[-\] (cos θ·cos β): the weight the axles carry is this share.
    pub normal: f64,
}

impl Road {
    /// A level road.
    pub fn flat() -> Road {
        Road::default()
    }

    /// A road of constant grade and cross-slope.
    pub fn uniform(grade: f64, cross_slope: f64) -> Road {
        Road {
            grade: Profile::Constant(grade),
            cross_slope: Profile::Constant(cross_slope),
            roughness: None,
        }
    }

    /// Whether the road is level and smooth everywhere (the model then skips gravity and the
    /// road's roll altogether).
    pub fn is_flat(&self) -> bool {
        self.grade.is_zero() && self.cross_slope.is_zero() && self.roughness.is_none()
    }

    /// Gravity at station `s` \[m\] (module documentation).
    pub fn gravity(&self, s: f64) -> Gravity {
        let (p, q) = (self.grade.at(s), self.cross_slope.at(s));
        let (theta, beta) = (libm::atan(p), libm::atan(q));
        Gravity {
            along: -GRAVITY * libm::sin(theta),
            left: -GRAVITY * libm::sin(beta),
            normal: libm::cos(theta) * libm::cos(beta),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_and_holds_its_ends() {
        let p = Profile::table(vec![(0.0, 0.0), (100.0, 0.1), (200.0, 0.1)]).unwrap();
        assert_eq!(p.at(-5.0), 0.0);
        assert!((p.at(50.0) - 0.05).abs() < 1e-15);
        assert_eq!(p.at(150.0), 0.1);
        assert_eq!(p.at(1e6), 0.1);
        assert!(!p.is_zero());
    }

    #[test]
    fn bad_tables_are_refused_with_the_point() {
        let e = Profile::table(vec![(0.0, 0.0), (0.0, 0.1)]).unwrap_err();
        assert!(
            e.0.contains("point 2") && e.0.contains("does not increase"),
            "{e}"
        );
        let e = Profile::table(vec![(0.0, 1.5)]).unwrap_err();
        assert!(e.0.contains("point 1") && e.0.contains("100 %"), "{e}");
        assert!(Profile::table(Vec::new()).is_err());
        assert!(Profile::constant(f64::NAN).is_err());
    }

    /// A 12 % grade: sin θ = 0.12/√1.0144, cos θ = 1/√1.0144.
    #[test]
    fn gravity_splits_into_plane_and_normal_parts() {
        let g = Road::uniform(0.12, 0.0).gravity(0.0);
        let r = (1.0f64 + 0.0144).sqrt();
        assert!((g.along + GRAVITY * 0.12 / r).abs() < 1e-12);
        assert_eq!(g.left, 0.0);
        assert!((g.normal - 1.0 / r).abs() < 1e-12);
        // Plane part and normal part make up g.
        assert!((libm::hypot(g.along / GRAVITY, g.normal) - 1.0).abs() < 1e-12);
        let c = Road::uniform(0.0, 0.03).gravity(0.0);
        assert!(c.left < 0.0 && c.along == 0.0);
        assert!(Road::flat().is_flat());
    }
}
