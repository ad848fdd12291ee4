//! The low-speed families' measures: the EU turning circle (ring radii, annulus, swing-out,
//! steady state, off-tracking) and the PBS 90° turn (swept path, frontal and tail swing,
//! steer-tyre friction demand), with their figures.

use super::findings::Findings;
use super::*;
use crate::chain::Vec2;
use crate::manoeuvre::Run;
use crate::measure::levels;
use crate::measure::marks::{Figure, Mark};
use crate::measure::{
    eu_ring, frontal_swing, low_speed_offtracking, steer_tyre_friction_demand, swept_path,
    tail_swing_at, Geometry, PlacedPath, SweptPath,
};
use crate::trajectory::Trajectory;
use crate::vehicle::Combination;

impl Findings {
    /// The ring's measures need only their windows: the prescribed 360° for the radii and the
    /// swing-out, the last full turn for the steady state. A run that folds after the 360° has
    /// covered its window and is judged on it; its steady state is a measured FAIL (there is
    /// none), with the unit whose hitch runs inside its own wheelbase named.
    pub(super) fn ring(&mut self, c: &Combination, r: &Run, t: &Trajectory, direction: f64) {
        let status = completion("eu-turning-circle", t);
        let covered = ring_window_covered(r, t);
        self.ended.push((
            "eu-turning-circle",
            if covered { Ok(()) } else { status.clone() },
        ));
        let folded = status.err().filter(|_| covered);
        let after = folded.as_ref().map_or(String::new(), |e| {
            format!("; the run then ended: {} at t = {:.3} s", e.reason, e.time)
        });
        let with = |how: String| format!("{how}{after}");
        let g = Geometry::new(c, t);
        if let Some(p) = placed(r, t) {
            let centre = arc_centre(&p);
            let radius = 1.0 / p.path.at(p.path.length() / 2.0).curvature.abs();
            let turn = std::f64::consts::TAU * radius;
            let (a, b) = arc_range(&p);
            let station = t.get("driver_station_m");
            let window = |from: f64, to: f64| -> Vec<bool> {
                station.iter().map(|s| (from..=to).contains(s)).collect()
            };
            // The prescribed 360°, once the towing unit is on the circle: from a quarter
            // turn after the entry to the end of the first turn.
            let on = window(a + 0.25 * turn, (a + turn).min(b));
            let ring = eu_ring(&g, centre, p.origin[1], direction, &on, radius);
            self.push("eu_ring_inner_radius", ring.inner_radius, with("nearest approach of a towed unit's body to the circle's centre, from a quarter turn after the entry to the end of the prescribed 360°"
                    .into()));
            self.push("eu_ring_outer_radius", ring.outer_radius, with("farthest point of the towing unit's body from the centre over the prescribed 360°, referred to the guided corner on its nominal radius".into()));
            self.push(
                "eu_ring_annulus",
                ring.annulus,
                with("outer − inner radius, prescribed 360°".into()),
            );
            self.push(
                "eu_tail_swing",
                ring.tail_swing,
                with("any body point outside the tangent line while entering".into()),
            );
            // The steady state: the last full turn, when the run goes on circling.
            if let Some(e) = &folded {
                let why = no_steady_state(c, &g, centre, &on).unwrap_or_else(|| {
                    format!("no steady state: the run ended on the circle after the prescribed 360° ({} at t = {:.3} s)", e.reason, e.time)
                });
                self.failed_ids
                    .push(("eu_ring_inner_radius_steady", why.clone()));
                self.failed_ids.push(("eu_ring_outer_radius_steady", why));
            } else if b - a >= 2.0 * turn - 1e-6 {
                let last = window(b - turn, b);
                let steady = eu_ring(&g, centre, p.origin[1], direction, &last, radius);
                let turns = (b - a) / turn;
                self.push("eu_ring_inner_radius_steady", steady.inner_radius, with(format!("as the inner radius, over the last of {turns:.0} turns on the circle (steady state)")));
                self.push("eu_ring_outer_radius_steady", steady.outer_radius, with(format!("as the outer radius, over the last of {turns:.0} turns on the circle (steady state)")));
            }
            self.figures.push(ring_figure(centre, &ring));
            self.swept
                .push(("eu-turning-circle", swept_path(&g, &p, direction)));
            let end = on.iter().rposition(|&x| x).unwrap_or(0);
            if let Some(o) = low_speed_offtracking(&g, end, centre) {
                self.push(
                    "low_speed_offtracking",
                    o,
                    with("steer-axle radius − last-axle radius at the end of the 360°".into()),
                );
            }
        }
    }

    /// The PBS 90° turn: LSSP, frontal swing (with the steer tyre guided), tail swing and the
    /// steer tyres' friction demand, and the turn's figure.
    pub(super) fn low_speed_turn(
        &mut self,
        c: &Combination,
        r: &Run,
        t: &Trajectory,
        direction: f64,
    ) {
        let g = Geometry::new(c, t);
        if let Some(p) = placed(r, t) {
            let s = swept_path(&g, &p, direction);
            let mut frontal = None;
            self.push(
                "lssp",
                s.width,
                format!(
                    "widest tyre envelope across the path of the {}",
                    guide_words(r)
                ),
            );
            // Frontal swing is measured from the steer tyre's path: only when it is guided.
            if guide_words(r) == TYRE_GUIDE {
                let fs = frontal_swing(&g, &p, direction);
                frontal = Some(fs);
                self.push(
                    "frontal_swing",
                    fs.prime_mover,
                    "outer front corner beyond the outer steer-tyre path".into(),
                );
                if let (Some(a), Some(b)) = (fs.mod_, fs.dom) {
                    self.push(
                        "frontal_swing_mod",
                        a,
                        "max_t (d_semitrailer − d_prime mover)".into(),
                    );
                    self.push(
                        "frontal_swing_dom",
                        b,
                        "max_t d_semitrailer − max_t d_prime mover".into(),
                    );
                }
            }
            let mut figure = turn_figure(&p, &s, r);
            if let Some(fs) = frontal {
                figure.marks.push(Mark::Dimension {
                    from: fs.prime_mover_at[0],
                    to: fs.prime_mover_at[1],
                    label: format!("frontal swing {:.2} m", fs.prime_mover),
                });
            }
            self.figures.push(figure);
            self.swept.push(("pbs-low-speed-turn", s));
        }
        let swings = tail_swing_at(&g, direction);
        let ts: Vec<f64> = swings.iter().map(|e| e.value).collect();
        let (worst, unit) =
            ts.iter().enumerate().fold(
                (0.0, 0),
                |(w, u), (i, &v)| if v > w { (v, i) } else { (w, u) },
            );
        if let Some(f) = self
            .figures
            .iter_mut()
            .find(|f| f.manoeuvre == "pbs-low-speed-turn")
        {
            f.marks.push(Mark::Dimension {
                from: swings[unit].at[0],
                to: swings[unit].at[1],
                label: format!("tail swing {worst:.2} m"),
            });
        }
        self.push(
            "tail_swing",
            worst,
            format!(
                "outer rear corner of `{}` beyond its initial outer side line; per unit {:?} m",
                c.units[unit].name,
                ts.iter()
                    .map(|v| (v * 1000.0).round() / 1000.0)
                    .collect::<Vec<_>>()
            ),
        );
        if let Some(f) = steer_tyre_friction_demand(&g, t) {
            self.push(
                "steer_tyre_friction_demand",
                f,
                "largest friction use of a steer tyre, on its friction ellipse".into(),
            );
        }
    }
}

/// Whether a ring run covered the prescribed 360° (the window of its radii and swing-out):
/// its towing unit's station reached the end of the first turn on the circle with every
/// value finite up to there, whether or not the run went on to its end.
fn ring_window_covered(r: &Run, t: &Trajectory) -> bool {
    let Some(p) = placed(r, t) else {
        return false;
    };
    let radius = 1.0 / p.path.at(p.path.length() / 2.0).curvature.abs();
    let (a, b) = arc_range(&p);
    let end = (a + std::f64::consts::TAU * radius).min(b);
    let Some(station) = t.column("driver_station_m") else {
        return false;
    };
    let Some(k) = station.iter().position(|&s| s >= end) else {
        return false;
    };
    let time = t.get("t_s")[k];
    t.first_non_finite().is_none_or(|(_, bad)| bad > time)
}

/// The towed unit, if any, that can have no steady state on the circle: its hitch runs on a
/// path of radius below its own wheelbase (hitch to effective axle), so that no radius
/// √(R_h² − L²) exists for its axle (the steady trailer on a circle). Over the last quarter
/// of the samples `on` (the end of the prescribed 360°, the entry left behind).
fn no_steady_state(c: &Combination, g: &Geometry, centre: Vec2, on: &[bool]) -> Option<String> {
    let chain = crate::kinematics::KinematicChain::new(c).ok()?;
    let samples: Vec<usize> = (0..on.len()).filter(|&k| on[k]).collect();
    let tail = &samples[samples.len() * 3 / 4..];
    for j in 1..c.n_units() {
        let hitch = c.units[j].front_coupling?.x;
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for &k in tail {
            let q = g.point(k, j, [hitch, 0.0]);
            let r = libm::hypot(q[0] - centre[0], q[1] - centre[1]);
            (lo, hi) = (lo.min(r), hi.max(r));
        }
        let l = chain.front[j];
        if hi < l {
            return Some(format!(
                "no steady state: `{}` is hitched on a path of radius {lo:.2}–{hi:.2} m over the last quarter of the prescribed 360°, less than its wheelbase {l:.2} m (hitch to effective axle), so its axle has no steady circle and it folds",
                c.units[j].name
            ));
        }
    }
    None
}

/// Stations where the path curves (the arc of the ring).
fn arc_range(p: &PlacedPath) -> (f64, f64) {
    let n = (p.path.length() / 0.05) as usize;
    let curved: Vec<f64> = (0..=n)
        .map(|k| k as f64 * 0.05)
        .filter(|&s| p.path.at(s).curvature.abs() > 1e-9)
        .collect();
    (
        curved.first().copied().unwrap_or(0.0),
        curved.last().copied().unwrap_or(0.0),
    )
}

/// Centre of curvature of a path at its middle station (the ring's and the steady circle's
/// arc).
pub(super) fn arc_centre(p: &PlacedPath) -> Vec2 {
    let s = p.path.length() / 2.0;
    let (q, n) = (p.at(s), p.normal(s));
    let k = p.path.at(s).curvature;
    [q[0] + n[0] / k, q[1] + n[1] / k]
}

/// The PBS turn's figure: laid out from the start of its arc, with the guide path, the
/// swept width where it is widest, and the corner as the inset's region.
fn turn_figure(p: &PlacedPath, s: &SweptPath, r: &Run) -> Figure {
    let (a, b) = arc_range(p);
    let n = (p.path.length() / 0.25).ceil() as usize;
    let points: Vec<Vec2> = (0..=n)
        .map(|k| p.at((k as f64 * 0.25).min(p.path.length())))
        .collect();
    let radius = 1.0 / p.path.at(0.5 * (a + b)).curvature.abs().max(1e-9);
    // The corner: the arc and the widest section, with a margin.
    let mut focus = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let arc = (0..=20).map(|k| p.at(a + (b - a) * k as f64 / 20.0));
    for q in arc.chain(s.width_ends) {
        focus = [
            focus[0].min(q[0]),
            focus[1].max(q[0]),
            focus[2].min(q[1]),
            focus[3].max(q[1]),
        ];
    }
    let m = 3.0;
    Figure {
        manoeuvre: "pbs-low-speed-turn",
        anchor: p.at(a),
        marks: vec![
            Mark::Path {
                points,
                label: format!("guide path: {} on R {radius:.1} m", guide_words(r)),
            },
            Mark::Dimension {
                from: s.width_ends[0],
                to: s.width_ends[1],
                label: format!("LSSP {:.2} m", s.width),
            },
        ],
        focus: Some([focus[0] - m, focus[1] + m, focus[2] - m, focus[3] + m]),
    }
}

/// The EU ring's figure: laid out from the circle's centre, with the directive's two circles
/// and the nearest approach to the centre.
fn ring_figure(centre: Vec2, ring: &crate::measure::RingMeasures) -> Figure {
    let (levels::Limit::AtMost(outer), levels::Limit::AtLeast(inner)) =
        (levels::EU_OUTER_RADIUS, levels::EU_INNER_RADIUS)
    else {
        unreachable!("the EU ring's radii are single bounds")
    };
    Figure {
        manoeuvre: "eu-turning-circle",
        anchor: centre,
        marks: vec![
            Mark::Circle {
                centre,
                radius: outer,
                label: format!("EU outer circle R {outer:.2} m"),
            },
            Mark::Circle {
                centre,
                radius: inner,
                label: format!("EU inner circle R {inner:.2} m"),
            },
            Mark::Dimension {
                from: centre,
                to: ring.inner_at,
                label: format!("inner radius {:.2} m", ring.inner_radius),
            },
        ],
        focus: Some([
            centre[0] - outer - 3.0,
            centre[0] + outer + 3.0,
            centre[1] - outer - 3.0,
            centre[1] + outer + 3.0,
        ]),
    }
}

/// What the low-speed turn's path guides, in words.
fn guide_words(r: &Run) -> &'static str {
    match r.inputs.driver.as_ref().map(|d| d.reference) {
        Some(crate::driver::ReferencePoint::OuterFrontCorner { .. }) => {
            "first unit's outer front corner"
        }
        _ => TYRE_GUIDE,
    }
}

/// The PBS turn's guided point, in words.
const TYRE_GUIDE: &str = "outer steer tyre's outer edge";
