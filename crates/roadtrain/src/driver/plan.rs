//! Planning a reversing approach (docs/driver.md, Planning an approach): a path for the
//! reversing driver's reference point from where it stands — position, direction of travel
//! and the curvature the chain is bent to — onto a straight line, smooth enough to be
//! followed backwards.
//!
//! The reversing law is linear about the path: from far beside it, or crossing it at an
//! angle, its command saturates the lock and the chain folds. A planned approach starts where
//! the combination is, so the law only corrects what the plan could not match (the
//! articulations the steady turn does not explain). In the line's frame (ξ along it in the
//! direction of travel, η to its left) the approach is the quintic η(ξ) with the start's
//! offset, slope and curvature at ξ = 0 and none of them at ξ = D — continuous curvature
//! throughout, as a reversing path needs. Its length D is the shortest on a 10 % ladder that
//! keeps the curvature κ = η″/(1 + η′²)^{3/2} and its rate dκ/ds within the limits.

use nalgebra::{Matrix3, Vector3};

use super::path::{wrap, Path, PathPoint};

/// Bounds on a planned approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanLimits {
    /// Largest curvature \[1/m\].
    pub max_curvature: f64,
    /// Largest rate of change of curvature along the path \[1/m²\].
    pub max_sharpness: f64,
}

impl Default for PlanLimits {
    /// The envelope `reverse-90-bay` proves on the EMS: R = 20 m reached over a 20 m clothoid
    /// (1/20 1/m, 1/400 1/m²).
    fn default() -> Self {
        PlanLimits {
            max_curvature: 1.0 / 20.0,
            max_sharpness: 1.0 / 400.0,
        }
    }
}

/// The approach η(ξ) = Σ c_k ξ^k over 0 ≤ ξ ≤ D.
#[derive(Debug, Clone, Copy)]
struct Quintic {
    c: [f64; 6],
}

impl Quintic {
    /// η(0) = `eta`, η′(0) = `slope`, η″(0) = `second`; η, η′, η″ = 0 at `d`.
    fn new(eta: f64, slope: f64, second: f64, d: f64) -> Option<Quintic> {
        let (c0, c1, c2) = (eta, slope, 0.5 * second);
        let a = Matrix3::new(
            d.powi(3),
            d.powi(4),
            d.powi(5),
            3.0 * d * d,
            4.0 * d.powi(3),
            5.0 * d.powi(4),
            6.0 * d,
            12.0 * d * d,
            20.0 * d.powi(3),
        );
        let r = Vector3::new(-(c0 + c1 * d + c2 * d * d), -(c1 + 2.0 * c2 * d), -2.0 * c2);
        let x = a.lu().solve(&r)?;
        Some(Quintic {
            c: [c0, c1, c2, x[0], x[1], x[2]],
        })
    }

    /// η′, η″, η‴ at ξ.
    fn derivatives(&self, xi: f64) -> (f64, f64, f64) {
        let c = &self.c;
        let d1 = c[1] + xi * (2.0 * c[2] + xi * (3.0 * c[3] + xi * (4.0 * c[4] + xi * 5.0 * c[5])));
        let d2 = 2.0 * c[2] + xi * (6.0 * c[3] + xi * (12.0 * c[4] + xi * 20.0 * c[5]));
        let d3 = 6.0 * c[3] + xi * (24.0 * c[4] + xi * 60.0 * c[5]);
        (d1, d2, d3)
    }

    /// Curvature κ \[1/m\] and its rate along the arc dκ/ds \[1/m²\] at ξ.
    fn curvature(&self, xi: f64) -> (f64, f64) {
        let (d1, d2, d3) = self.derivatives(xi);
        let g = 1.0 + d1 * d1;
        let kappa = d2 / libm::pow(g, 1.5);
        let dkappa = d3 / libm::pow(g, 1.5) - 3.0 * d1 * d2 * d2 / libm::pow(g, 2.5);
        (kappa, dkappa / g.sqrt())
    }
}

/// Samples of a quintic checked against the limits.
const CHECKS: usize = 200;
/// Steps of the arc-length table of the approach.
const STEPS: usize = 400;
/// Largest angle between the start's direction of travel and the line \[rad\] (60°).
const MAX_CROSSING: f64 = std::f64::consts::FRAC_PI_3;

/// A path from `start` (the reference point, its direction of travel and its curvature)
/// onto the line through (`x`, `y`) with `heading` \[m, rad\], continuing `run_on` m along it.
/// The approach is the shortest quintic within `limits` (module doc); the line itself when
/// the start is on it, straight.
///
/// # Errors
/// When the start faces away from the line's direction (more than 60° across it), its
/// curvature already exceeds the limit, or no approach up to 2 km keeps within the limits.
pub fn onto_line(
    start: PathPoint,
    x: f64,
    y: f64,
    heading: f64,
    run_on: f64,
    limits: &PlanLimits,
) -> Result<Path, String> {
    let (sin, cos) = libm::sincos(heading);
    let (dx, dy) = (start.x - x, start.y - y);
    let eta = -dx * sin + dy * cos;
    let theta = wrap(start.heading - heading);
    if theta.abs() >= MAX_CROSSING {
        return Err(format!(
            "no approach planned: the start crosses the line at {:.0}°, more than {:.0}°",
            theta.to_degrees(),
            MAX_CROSSING.to_degrees()
        ));
    }
    if start.curvature.abs() > limits.max_curvature {
        return Err(format!(
            "no approach planned: the start is bent to a radius of {:.1} m, tighter than the plan's {:.1} m",
            1.0 / start.curvature.abs(),
            1.0 / limits.max_curvature
        ));
    }
    let slope = libm::tan(theta);
    let second = start.curvature * libm::pow(1.0 + slope * slope, 1.5);
    let mut b = Path::builder(start.x, start.y, start.heading);
    if eta.abs() < 1e-9 && slope.abs() < 1e-9 && second.abs() < 1e-12 {
        b.straight(run_on);
        return Ok(b.build());
    }
    let within = |q: &Quintic, d: f64| {
        (0..=CHECKS).all(|k| {
            let (kappa, rate) = q.curvature(d * k as f64 / CHECKS as f64);
            kappa.abs() <= limits.max_curvature && rate.abs() <= limits.max_sharpness
        })
    };
    let mut d = (5.0 * eta.abs()).max(5.0);
    let q = loop {
        if d > 2000.0 {
            return Err(format!(
                "no approach planned within {:.1} 1/m and {:.4} 1/m² from {eta:.2} m beside the line",
                limits.max_curvature, limits.max_sharpness
            ));
        }
        if let Some(q) = Quintic::new(eta, slope, second, d).filter(|q| within(q, d)) {
            break q;
        }
        d *= 1.1;
    };
    // Arc length along ξ (Simpson per step), to give the builder κ as a function of s.
    let h = d / STEPS as f64;
    let speed = |xi: f64| (1.0 + q.derivatives(xi).0.powi(2)).sqrt();
    let mut table = Vec::with_capacity(STEPS + 1);
    let mut s = 0.0;
    table.push((0.0, 0.0));
    for k in 0..STEPS {
        let xi = k as f64 * h;
        s += h * (speed(xi) + 4.0 * speed(xi + 0.5 * h) + speed(xi + h)) / 6.0;
        table.push((s, xi + h));
    }
    let xi_at = |s: f64| {
        let k = table.partition_point(|&(sk, _)| sk <= s).clamp(1, STEPS);
        let ((s0, x0), (s1, x1)) = (table[k - 1], table[k]);
        x0 + (x1 - x0) * (s - s0) / (s1 - s0)
    };
    b.curve(s, |s| q.curvature(xi_at(s)).0).straight(run_on);
    Ok(b.build())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The approach ends on the line, along it and straight, starts as the start does, and
    /// keeps within its limits.
    #[test]
    fn an_approach_meets_the_line_tangentially() {
        let limits = PlanLimits::default();
        let start = PathPoint {
            x: 0.0,
            y: 0.0,
            heading: 3.0,
            curvature: 0.01,
        };
        let (lx, ly, lh) = (2.0, 3.0, std::f64::consts::PI);
        let path = onto_line(start, lx, ly, lh, 50.0, &limits).unwrap();
        let p0 = path.at(1e-9);
        assert!(p0.x.abs() < 1e-8 && p0.y.abs() < 1e-8);
        assert!(
            (p0.heading - 3.0).abs() < 1e-8 && (p0.curvature - 0.01).abs() < 1e-8,
            "{p0:?}"
        );
        let end = path.at(path.length());
        let across = -(end.x - lx) * libm::sin(lh) + (end.y - ly) * libm::cos(lh);
        assert!(across.abs() < 1e-6, "{across} m off the line");
        assert!(wrap(end.heading - lh).abs() < 1e-7 && end.curvature.abs() < 1e-12);
        let n = (path.length() / 0.1) as usize;
        let mut worst = 0.0f64;
        for k in 0..n {
            // (At s = 0 exactly a path reads its start tangent, straight.)
            let (a, b) = (
                path.at(k as f64 * 0.1 + 1e-9),
                path.at((k + 1) as f64 * 0.1),
            );
            assert!(a.curvature.abs() <= limits.max_curvature + 1e-9);
            worst = worst.max((b.curvature - a.curvature).abs() / 0.1);
        }
        assert!(worst <= 1.01 * limits.max_sharpness, "{worst}");
        // Starting on the line, straight: the line.
        let on = onto_line(
            PathPoint {
                x: 0.0,
                y: 3.0,
                heading: lh,
                curvature: 0.0,
            },
            lx,
            ly,
            lh,
            10.0,
            &limits,
        )
        .unwrap();
        assert!((on.length() - 10.0).abs() < 1e-12);
    }

    /// Starts it cannot plan from are refused with the reason.
    #[test]
    fn an_approach_is_refused_across_the_line_or_too_tight() {
        let limits = PlanLimits::default();
        let at = |heading: f64, curvature: f64| PathPoint {
            x: 0.0,
            y: 0.0,
            heading,
            curvature,
        };
        let e = onto_line(at(1.2, 0.0), 0.0, 1.0, 0.0, 1.0, &limits).unwrap_err();
        assert!(e.contains("crosses the line at 69°"), "{e}");
        let e = onto_line(at(0.0, 0.1), 0.0, 1.0, 0.0, 1.0, &limits).unwrap_err();
        assert!(e.contains("radius of 10.0 m"), "{e}");
    }
}
