//! EU turning circle (docs/standards.md; Directive 97/27/EC Annex I §7.6, 96/53/EC, StVZO
//! §32d): the swept annulus of a 360° turn with the outer front corner on R = 12.5 m.

use super::Geometry;
use crate::chain::Vec2;

/// The ring's measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingMeasures {
    /// Smallest distance from the circle's centre reached by any point of a towed unit's body
    /// (or of the towing unit, for a single unit) \[m\]; EU: ≥ 5.30 m.
    pub inner_radius: f64,
    /// The body point of that nearest approach (world) \[m\].
    pub inner_at: Vec2,
    /// Largest distance reached by any point of the towing unit's body, referred to the guided
    /// corner's nominal radius (r_point − r_corner + R): what sticks out beyond the corner the
    /// driver holds on R \[m\]; EU: ≤ 12.50 m.
    pub outer_radius: f64,
    /// Their difference, the swept annulus \[m\]; EU: ≤ 7.20 m.
    pub annulus: f64,
    /// Largest excursion of any body point beyond the entry tangent, outwards, while entering
    /// \[m\]; EU: ≤ 0.80 m.
    pub tail_swing: f64,
}

/// Distance from `c` to the rectangle of a unit's body at sample `k` (0 inside), and the
/// body's nearest point (world).
fn distance_to_body(g: &Geometry, k: usize, i: usize, c: Vec2) -> (f64, Vec2) {
    // In the unit frame the body is [rear, front] × [−w, w].
    let centre = g.point(k, i, [0.0, 0.0]);
    let ahead = g.point(k, i, [1.0, 0.0]);
    let (cx, sx) = (ahead[0] - centre[0], ahead[1] - centre[1]);
    let (dx, dy) = (c[0] - centre[0], c[1] - centre[1]);
    let (lx, ly) = (cx * dx + sx * dy, -sx * dx + cx * dy);
    let b = &g.combination.units[i].body;
    let (nx, ny) = (
        lx.clamp(b.rear, b.front),
        ly.clamp(-b.half_width, b.half_width),
    );
    let nearest = [centre[0] + cx * nx - sx * ny, centre[1] + sx * nx + cx * ny];
    (libm::hypot(lx - nx, ly - ny), nearest)
}

/// Measures of a ring run: `centre` of the circle, `tangent_y` the world Y of the entry
/// tangent (the outer side of the combination at the start), `direction` +1 for a left turn;
/// `on_circle[k]` tells the samples of the 360° (the radii are taken there, the swing-out
/// until the circle's end); `radius` the circle's on which the outer front corner is guided.
pub fn eu_ring(
    g: &Geometry,
    centre: Vec2,
    tangent_y: f64,
    direction: f64,
    on_circle: &[bool],
    radius: f64,
) -> RingMeasures {
    let side = if direction > 0.0 {
        crate::vehicle::Side::Right
    } else {
        crate::vehicle::Side::Left
    };
    let guided = g.corner(0, true, side);
    let n = g.combination.n_units();
    let towed = if n > 1 { 1..n } else { 0..1 };
    let (mut inner, mut outer, mut swing) = (f64::INFINITY, 0.0f64, 0.0f64);
    let mut inner_at = centre;
    let last = on_circle.iter().rposition(|&b| b).unwrap_or(0);
    for k in 0..=last.min(g.len().saturating_sub(1)) {
        if on_circle[k] {
            for i in towed.clone() {
                let (d, p) = distance_to_body(g, k, i, centre);
                if d < inner {
                    (inner, inner_at) = (d, p);
                }
            }
        }
        for i in 0..n {
            for corner in g.corners(i) {
                let p = g.point(k, i, corner);
                if i == 0 && on_circle[k] {
                    let q = g.point(k, 0, guided);
                    let r_guided = libm::hypot(q[0] - centre[0], q[1] - centre[1]);
                    let r = libm::hypot(p[0] - centre[0], p[1] - centre[1]);
                    outer = outer.max(r - r_guided + radius);
                }
                // Beyond the entry tangent, outwards, on the entry side of the circle.
                if p[0] <= centre[0] {
                    swing = swing.max(-direction * (p[1] - tangent_y));
                }
            }
        }
    }
    RingMeasures {
        inner_radius: inner,
        inner_at,
        outer_radius: outer,
        annulus: outer - inner,
        tail_swing: swing,
    }
}
