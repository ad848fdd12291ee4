//! The assessment: which manoeuvre each measure reads, and every measure with its limit and
//! verdict (the measure IDs are stable: `docs/summary.schema.json`).

use super::levels::{self, Limit};
use super::{
    eu_ring, frontal_swing, high_speed_offtracking, hsto, low_speed_offtracking,
    rearward_amplification, rearward_amplification_yaw, static_rollover_threshold,
    steer_tyre_friction_demand, swept_path, tail_swing, yaw_damping, Geometry, PlacedPath,
    SteadyGradients, SweptPath,
};
use crate::chain::Vec2;
use crate::loads::GRAVITY;
use crate::manoeuvre::{self, ManoeuvreError, Run};
use crate::trajectory::Trajectory;
use crate::vehicle::Combination;

/// The manoeuvres an assessment runs, at their catalogue defaults.
pub const MANOEUVRES: [&str; 6] = [
    "pbs-low-speed-turn",
    "eu-turning-circle",
    "pbs-lane-change",
    "iso14791-lane-change",
    "pulse-steer",
    "steady-circle",
];

/// One measure's result.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasureValue {
    /// Stable identifier.
    pub id: &'static str,
    /// Name for people.
    pub name: &'static str,
    /// The value.
    pub value: f64,
    /// Its unit.
    pub unit: &'static str,
    /// The limit applied, its PBS level and the verdict (limit-free measures: all `None`).
    pub verdict: levels::Verdict,
    /// Whether the limit is confirmed in a retrieved source (else: "to be confirmed").
    pub limit_confirmed: bool,
    /// The manoeuvre it comes from (`static` for SRT).
    pub manoeuvre: &'static str,
    /// How it was obtained, in one line.
    pub how: String,
}

/// A finished assessment.
#[derive(Debug, Clone)]
pub struct Assessment {
    /// Every measure, in report order.
    pub measures: Vec<MeasureValue>,
    /// Swept paths of the low-speed manoeuvres (manoeuvre name, envelope).
    pub swept: Vec<(&'static str, SweptPath)>,
}

/// The placed path of a path-following run: the path, its origin at the recorded reference
/// point at t = 0.
pub fn placed<'a>(run: &'a Run, t: &Trajectory) -> Option<PlacedPath<'a>> {
    let path = &run.inputs.driver.as_ref()?.path;
    Some(PlacedPath {
        path,
        origin: [
            t.column("driver_ref_x_m")?[0],
            t.column("driver_ref_y_m")?[0],
        ],
    })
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
fn arc_centre(p: &PlacedPath) -> Vec2 {
    let s = p.path.length() / 2.0;
    let (q, n) = (p.at(s), p.normal(s));
    let k = p.path.at(s).curvature;
    [q[0] + n[0] / k, q[1] + n[1] / k]
}

/// One manoeuvre of an assessment: its name, inputs and settings, and trajectory.
#[derive(Debug, Clone)]
pub struct ManoeuvreRun {
    /// Catalogue name.
    pub name: &'static str,
    /// The run's inputs and settings.
    pub run: Run,
    /// The trajectory.
    pub trajectory: Trajectory,
}

impl ManoeuvreRun {
    /// Runs the catalogue manoeuvre `name` at its defaults on `c`.
    ///
    /// # Panics
    /// If `name` is not in the catalogue.
    pub fn new(c: &Combination, name: &'static str) -> Result<Self, ManoeuvreError> {
        let m = manoeuvre::find(name).expect("catalogue manoeuvre");
        let run = m.prepare(c, &m.values(&[])?)?;
        let trajectory = crate::sim::simulate(c, &run.inputs, &run.settings);
        Ok(ManoeuvreRun {
            name,
            run,
            trajectory,
        })
    }
}

/// The [`MANOEUVRES`] on `c`, one after another.
pub fn run_manoeuvres(c: &Combination) -> Result<Vec<ManoeuvreRun>, ManoeuvreError> {
    MANOEUVRES
        .iter()
        .map(|&name| ManoeuvreRun::new(c, name))
        .collect()
}

impl Assessment {
    /// The measures of `runs` (each manoeuvre's measures where it was run), left turns.
    pub fn of_runs(c: &Combination, runs: &[ManoeuvreRun]) -> Assessment {
        Assessment::new(
            c,
            |name| {
                runs.iter()
                    .find(|r| r.name == name)
                    .map(|r| (&r.run, &r.trajectory))
            },
            1.0,
        )
    }

    /// Computes every measure from the runs of [`MANOEUVRES`], looked up by name (a missing
    /// run drops its measures), with the turn `direction` the runs used (+1 left).
    pub fn new<'a>(
        c: &Combination,
        run: impl Fn(&str) -> Option<(&'a Run, &'a Trajectory)>,
        direction: f64,
    ) -> Assessment {
        let mut m = Vec::new();
        let mut swept = Vec::new();
        let mut push =
            |id, name, value: f64, unit, limit: Option<Limit>, manoeuvre, how: String| {
                if value.is_finite() {
                    m.push(MeasureValue {
                        id,
                        name,
                        value,
                        unit,
                        verdict: limit.map_or(
                            levels::Verdict {
                                limit: None,
                                level: None,
                                pass: None,
                            },
                            |l| l.judge(value),
                        ),
                        limit_confirmed: levels::confirmed(id),
                        manoeuvre,
                        how,
                    });
                }
            };
        let n = c.n_units();
        let srt = static_rollover_threshold(c);
        if let Some((r, t)) = run("pbs-low-speed-turn") {
            let g = Geometry::new(c, t);
            if let Some(p) = placed(r, t) {
                let s = swept_path(&g, &p, direction);
                push(
                    "lssp",
                    "low-speed swept path",
                    s.width,
                    "m",
                    Some(levels::LSSP),
                    "pbs-low-speed-turn",
                    "widest tyre envelope across the outer steer-tyre path".into(),
                );
                let fs = frontal_swing(&g, &p, direction);
                push(
                    "frontal_swing",
                    "frontal swing, prime mover",
                    fs.prime_mover,
                    "m",
                    Some(levels::FRONTAL_SWING),
                    "pbs-low-speed-turn",
                    "outer front corner beyond the outer steer-tyre path".into(),
                );
                if let (Some(a), Some(b)) = (fs.mod_, fs.dom) {
                    push(
                        "frontal_swing_mod",
                        "frontal swing, semitrailer MoD",
                        a,
                        "m",
                        Some(levels::FRONTAL_SWING_MOD),
                        "pbs-low-speed-turn",
                        "max_t (d_semitrailer − d_prime mover)".into(),
                    );
                    push(
                        "frontal_swing_dom",
                        "frontal swing, semitrailer DoM",
                        b,
                        "m",
                        Some(levels::FRONTAL_SWING_DOM),
                        "pbs-low-speed-turn",
                        "max_t d_semitrailer − max_t d_prime mover".into(),
                    );
                }
                swept.push(("pbs-low-speed-turn", s));
            }
            let ts = tail_swing(&g, direction);
            let (worst, unit) =
                ts.iter().enumerate().fold(
                    (0.0, 0),
                    |(w, u), (i, &v)| if v > w { (v, i) } else { (w, u) },
                );
            push(
                "tail_swing",
                "tail swing, worst unit",
                worst,
                "m",
                Some(levels::TAIL_SWING),
                "pbs-low-speed-turn",
                format!(
                    "outer rear corner of `{}` beyond its initial outer side line; per unit {:?} m",
                    c.units[unit].name,
                    ts.iter()
                        .map(|v| (v * 1000.0).round() / 1000.0)
                        .collect::<Vec<_>>()
                ),
            );
            if let Some(f) = steer_tyre_friction_demand(&g, t) {
                push(
                    "steer_tyre_friction_demand",
                    "steer-tyre friction demand",
                    f,
                    "-",
                    Some(levels::STEER_TYRE_FRICTION),
                    "pbs-low-speed-turn",
                    "largest friction use of a steer tyre, on its friction ellipse".into(),
                );
            }
        }
        if let Some((r, t)) = run("eu-turning-circle") {
            let g = Geometry::new(c, t);
            if let Some(p) = placed(r, t) {
                let centre = arc_centre(&p);
                // The radii over the circle once the towing unit is on it: from a quarter turn
                // after the entry to the end of the 360°.
                let (a, b) = arc_range(&p);
                let a = a + 0.25 * (b - a);
                let station = t.get("driver_station_m");
                let on: Vec<bool> = station.iter().map(|s| (a..=b).contains(s)).collect();
                let radius = 1.0 / p.path.at(p.path.length() / 2.0).curvature.abs();
                let ring = eu_ring(&g, centre, p.origin[1], direction, &on, radius);
                push(
                    "eu_ring_inner_radius",
                    "EU ring inner radius",
                    ring.inner_radius,
                    "m",
                    Some(levels::EU_INNER_RADIUS),
                    "eu-turning-circle",
                    "nearest approach of a towed unit's body to the circle's centre, from a quarter turn after the entry to the end of the 360°"
                        .into(),
                );
                push(
                    "eu_ring_outer_radius",
                    "EU ring outer radius",
                    ring.outer_radius,
                    "m",
                    Some(levels::EU_OUTER_RADIUS),
                    "eu-turning-circle",
                    "farthest point of the towing unit's body from the centre, referred to the guided corner on its nominal radius".into(),
                );
                push(
                    "eu_ring_annulus",
                    "EU ring annulus width",
                    ring.annulus,
                    "m",
                    Some(Limit::AtMost(7.20)),
                    "eu-turning-circle",
                    "outer − inner radius".into(),
                );
                push(
                    "eu_tail_swing",
                    "EU swing-out beyond the entry tangent",
                    ring.tail_swing,
                    "m",
                    Some(levels::EU_TAIL_SWING),
                    "eu-turning-circle",
                    "any body point outside the tangent line while entering".into(),
                );
                swept.push(("eu-turning-circle", swept_path(&g, &p, direction)));
                let end = on.iter().rposition(|&x| x).unwrap_or(0);
                if let Some(o) = low_speed_offtracking(&g, end, centre) {
                    push(
                        "low_speed_offtracking",
                        "low-speed off-tracking",
                        o,
                        "m",
                        None,
                        "eu-turning-circle",
                        "steer-axle radius − last-axle radius at the end of the 360°".into(),
                    );
                }
            }
        }
        if let Some((_, t)) = run("pbs-lane-change") {
            let g = Geometry::new(c, t);
            let ra = rearward_amplification(t, n);
            let limit = srt.map(|(a, _)| levels::rearward_amplification(a / GRAVITY));
            push(
                "rearward_amplification",
                "rearward amplification (PBS, a_y)",
                ra,
                "-",
                limit,
                "pbs-lane-change",
                "peak a_y of the last unit's CoG / peak a_y of the steer axle".into(),
            );
            push(
                "hsto",
                "high-speed transient off-tracking",
                hsto(&g, t),
                "m",
                Some(levels::HSTO),
                "pbs-lane-change",
                "overshoot of the last axle beyond the steer axle's final offset".into(),
            );
        }
        if let Some((_, t)) = run("iso14791-lane-change") {
            push(
                "rearward_amplification_yaw_iso",
                "rearward amplification (ISO 14791, yaw rate)",
                rearward_amplification_yaw(t, n),
                "-",
                None,
                "iso14791-lane-change",
                "peak yaw rate of the last unit / of the first".into(),
            );
        }
        if let Some((r, t)) = run("pulse-steer") {
            let end = match r.inputs.steer {
                crate::driver::SteerInput::Pulse {
                    duration, start, ..
                } => start + duration,
                _ => 0.0,
            };
            if let Some(z) = yaw_damping(t, n, end) {
                push("yaw_damping", "yaw damping coefficient", z, "-", Some(levels::YAW_DAMPING), "pulse-steer", "least damping ratio of the articulation angles' free decay (half-period peak ratios)".into());
            }
        }
        if let Some((sr, gi)) = srt {
            push("srt", "static rollover threshold", sr / GRAVITY, "g", Some(levels::SRT), "static", format!("quasi-static roll model: a_y at which every axle of the rearmost roll-coupled unit (from `{}`) has lifted its inner wheels", c.units[gi].name));
        }
        if let Some((r, t)) = run("steady-circle") {
            let g = Geometry::new(c, t);
            if let Some(p) = placed(r, t) {
                let centre = arc_centre(&p);
                let radius = 1.0 / p.path.at(p.path.length() / 2.0).curvature.abs();
                if let Some(o) =
                    high_speed_offtracking(&g, t.get("steer_axle_ay_m_s2"), centre, 0.2 * GRAVITY)
                {
                    push("high_speed_offtracking", "high-speed steady off-tracking", o, "m", None, "steady-circle", format!("steer-axle radius − last-axle radius at a_y = 0.2 g on R = {radius:.0} m (negative: the rear runs outside)"));
                }
            }
            if let Some(gr) = SteadyGradients::of(t, n) {
                push(
                    "understeer_gradient",
                    "understeer gradient",
                    gr.understeer.to_degrees(),
                    "deg/(m/s²)",
                    None,
                    "steady-circle",
                    "dδ/da_y of the steer angle against the steer-axle a_y, 0.5 … 2.5 m/s²".into(),
                );
                for (j, v) in gr.articulation.iter().enumerate() {
                    let name: &'static str = [
                        "articulation-angle gradient, hinge 1",
                        "articulation-angle gradient, hinge 2",
                        "articulation-angle gradient, hinge 3",
                        "articulation-angle gradient, hinge 4",
                        "articulation-angle gradient, hinge 5",
                        "articulation-angle gradient, hinge 6",
                        "articulation-angle gradient, hinge 7",
                    ][j.min(6)];
                    let id: &'static str = [
                        "articulation_gradient_1",
                        "articulation_gradient_2",
                        "articulation_gradient_3",
                        "articulation_gradient_4",
                        "articulation_gradient_5",
                        "articulation_gradient_6",
                        "articulation_gradient_7",
                    ][j.min(6)];
                    push(
                        id,
                        name,
                        v.to_degrees(),
                        "deg/(m/s²)",
                        None,
                        "steady-circle",
                        format!("dφ{}/da_y, 0.5 … 2.5 m/s²", j + 1),
                    );
                }
            }
        }
        Assessment { measures: m, swept }
    }

    /// A measure by ID.
    pub fn get(&self, id: &str) -> Option<&MeasureValue> {
        self.measures.iter().find(|m| m.id == id)
    }
}
