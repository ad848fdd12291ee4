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
use crate::trajectory::{StopReason, Trajectory};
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

/// A measure the assessment knows: its stable ID, name, unit and the manoeuvre it reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasureDef {
    /// Stable identifier.
    pub id: &'static str,
    /// Name for people.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// The manoeuvre it comes from (`static` for SRT).
    pub manoeuvre: &'static str,
}

const fn def(
    id: &'static str,
    name: &'static str,
    unit: &'static str,
    manoeuvre: &'static str,
) -> MeasureDef {
    MeasureDef {
        id,
        name,
        unit,
        manoeuvre,
    }
}

/// Every measure, in report order. A run of a manoeuvre yields each of its measures that
/// applies to the combination — as a value, as "did not complete" or as "not measured".
#[rustfmt::skip]
pub const MEASURES: [MeasureDef; 25] = [
    def("lssp", "low-speed swept path", "m", "pbs-low-speed-turn"),
    def("frontal_swing", "frontal swing, prime mover", "m", "pbs-low-speed-turn"),
    def("frontal_swing_mod", "frontal swing, semitrailer MoD", "m", "pbs-low-speed-turn"),
    def("frontal_swing_dom", "frontal swing, semitrailer DoM", "m", "pbs-low-speed-turn"),
    def("tail_swing", "tail swing, worst unit", "m", "pbs-low-speed-turn"),
    def("steer_tyre_friction_demand", "steer-tyre friction demand", "-", "pbs-low-speed-turn"),
    def("eu_ring_inner_radius", "EU ring inner radius", "m", "eu-turning-circle"),
    def("eu_ring_outer_radius", "EU ring outer radius", "m", "eu-turning-circle"),
    def("eu_ring_annulus", "EU ring annulus width", "m", "eu-turning-circle"),
    def("eu_tail_swing", "EU swing-out beyond the entry tangent", "m", "eu-turning-circle"),
    def("low_speed_offtracking", "low-speed off-tracking", "m", "eu-turning-circle"),
    def("rearward_amplification", "rearward amplification (PBS, a_y)", "-", "pbs-lane-change"),
    def("hsto", "high-speed transient off-tracking", "m", "pbs-lane-change"),
    def("rearward_amplification_yaw_iso", "rearward amplification (ISO 14791, yaw rate)", "-", "iso14791-lane-change"),
    def("yaw_damping", "yaw damping coefficient", "-", "pulse-steer"),
    def("srt", "static rollover threshold", "g", "static"),
    def("high_speed_offtracking", "high-speed steady off-tracking", "m", "steady-circle"),
    def("understeer_gradient", "understeer gradient", "deg/(m/s²)", "steady-circle"),
    def("articulation_gradient_1", "articulation-angle gradient, hinge 1", "deg/(m/s²)", "steady-circle"),
    def("articulation_gradient_2", "articulation-angle gradient, hinge 2", "deg/(m/s²)", "steady-circle"),
    def("articulation_gradient_3", "articulation-angle gradient, hinge 3", "deg/(m/s²)", "steady-circle"),
    def("articulation_gradient_4", "articulation-angle gradient, hinge 4", "deg/(m/s²)", "steady-circle"),
    def("articulation_gradient_5", "articulation-angle gradient, hinge 5", "deg/(m/s²)", "steady-circle"),
    def("articulation_gradient_6", "articulation-angle gradient, hinge 6", "deg/(m/s²)", "steady-circle"),
    def("articulation_gradient_7", "articulation-angle gradient, hinge 7", "deg/(m/s²)", "steady-circle"),
];

impl MeasureDef {
    /// Whether the measure applies to `c`: the semitrailer frontal swings need a unit on a
    /// kingpin, an articulation gradient needs its hinge.
    pub fn applies_to(&self, c: &Combination) -> bool {
        match self.id {
            "frontal_swing_mod" | "frontal_swing_dom" => c.units.iter().skip(1).any(|u| {
                u.front_coupling
                    .is_some_and(|f| f.kind == crate::vehicle::CouplingKind::Kingpin)
            }),
            id => match id.strip_prefix("articulation_gradient_") {
                Some(j) => j.parse::<usize>().is_ok_and(|j| j < c.n_units()),
                None => true,
            },
        }
    }
}

/// Why a manoeuvre gave no measures: how its run ended, and when.
#[derive(Debug, Clone, PartialEq)]
pub struct DidNotComplete {
    /// The run's stop reason, in words (e.g. "diverged: …", "jackknife: …").
    pub reason: String,
    /// When the run ended \[s\].
    pub time: f64,
}

impl std::fmt::Display for DidNotComplete {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "did not complete: {} at t = {:.3} s",
            self.reason, self.time
        )
    }
}

/// What an assessment found for one measure.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The manoeuvre completed and gave a finite value.
    Measured {
        /// The value.
        value: f64,
        /// The limit applied, its PBS level and the verdict (limit-free measures: all
        /// `None`).
        verdict: levels::Verdict,
    },
    /// The manoeuvre did not run to its end (diverged, jackknifed, stopped early): no value,
    /// no verdict.
    DidNotComplete(DidNotComplete),
    /// The manoeuvre completed but the measure could not be read from it.
    NotMeasured {
        /// Why, in words.
        why: String,
    },
}

/// One measure's result.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasureValue {
    /// Stable identifier.
    pub id: &'static str,
    /// Name for people.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// The value and verdict, or why there is none.
    pub outcome: Outcome,
    /// Where the limit's value stands.
    pub limit_source: levels::LimitSource,
    /// The manoeuvre it comes from (`static` for SRT).
    pub manoeuvre: &'static str,
    /// How it was obtained, in one line.
    pub how: String,
}

impl MeasureValue {
    /// The value, when the measure was measured.
    pub fn value(&self) -> Option<f64> {
        match self.outcome {
            Outcome::Measured { value, .. } => Some(value),
            _ => None,
        }
    }

    /// The verdict (all `None` without a value or without a limit).
    pub fn verdict(&self) -> levels::Verdict {
        match self.outcome {
            Outcome::Measured { verdict, .. } => verdict,
            _ => levels::Verdict {
                limit: None,
                level: None,
                pass: None,
            },
        }
    }

    /// The verdict in one word: "pass", "FAIL", "" (no limit), "did not complete" or "not
    /// measured".
    pub fn verdict_word(&self) -> &'static str {
        match &self.outcome {
            Outcome::Measured { verdict, .. } => match verdict.pass {
                Some(true) => "pass",
                Some(false) => "FAIL",
                None => "",
            },
            Outcome::DidNotComplete(_) => "did not complete",
            Outcome::NotMeasured { .. } => "not measured",
        }
    }
}

/// A finished assessment.
#[derive(Debug, Clone)]
pub struct Assessment {
    /// Every measure that applies, in report order.
    pub measures: Vec<MeasureValue>,
    /// Swept paths of the low-speed manoeuvres that completed (manoeuvre name, envelope).
    pub swept: Vec<(&'static str, SweptPath)>,
}

/// Whether a run of the manoeuvre `name` completed: it ended as the manoeuvre ends (its end
/// time; a standstill for the braking tests) with every recorded value finite.
pub fn completion(name: &str, t: &Trajectory) -> Result<(), DidNotComplete> {
    let ended_well =
        manoeuvre::find(name).map_or(matches!(t.stop, StopReason::EndTime), |m| m.completed(t));
    if !ended_well {
        return Err(DidNotComplete {
            reason: t.stop.to_string(),
            time: t.stop_time,
        });
    }
    if let Some((column, time)) = t.first_non_finite() {
        return Err(DidNotComplete {
            reason: format!("column `{column}` is not finite"),
            time,
        });
    }
    Ok(())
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

/// Why a measure of a completed run has no value.
fn not_measured_why(id: &str) -> &'static str {
    match id {
        "yaw_damping" => "fewer than four usable sway peaks after the pulse: the decay is too fast (or too small) to count",
        "srt" => "the roll model has no rollover threshold for this combination",
        "high_speed_offtracking" => "the steer axle never reached 0.2 g on the circle",
        "steer_tyre_friction_demand" => "the towing unit has no driver-steered axle",
        "understeer_gradient" => "the steer-axle lateral acceleration did not span 0.5 … 2.5 m/s²",
        id if id.starts_with("articulation_gradient_") => {
            "the steer-axle lateral acceleration did not span 0.5 … 2.5 m/s²"
        }
        _ => "the run's path or geometry did not give this measure",
    }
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

    /// Computes every measure from the runs of [`MANOEUVRES`], looked up by name, with the
    /// turn `direction` the runs used (+1 left). A manoeuvre that was not run drops its
    /// measures; one that did not complete gives each of them [`Outcome::DidNotComplete`]
    /// (no value, no verdict).
    pub fn new<'a>(
        c: &Combination,
        run: impl Fn(&str) -> Option<(&'a Run, &'a Trajectory)>,
        direction: f64,
    ) -> Assessment {
        // Values found, by ID: (value, limit, how).
        let mut found: Vec<(&'static str, f64, Option<Limit>, String)> = Vec::new();
        let mut push = |id, value: f64, limit: Option<Limit>, how: String| {
            found.push((id, value, limit, how));
        };
        let mut swept = Vec::new();
        // How each manoeuvre ended: absent when not run.
        let mut ended: Vec<(&'static str, Result<(), DidNotComplete>)> = vec![("static", Ok(()))];
        let mut completed = |name: &'static str| {
            let r = run(name)?;
            let status = completion(name, r.1);
            let ok = status.is_ok();
            ended.push((name, status));
            ok.then_some(r)
        };
        let n = c.n_units();
        let srt = static_rollover_threshold(c);
        if let Some((r, t)) = completed("pbs-low-speed-turn") {
            let g = Geometry::new(c, t);
            if let Some(p) = placed(r, t) {
                let s = swept_path(&g, &p, direction);
                push(
                    "lssp",
                    s.width,
                    Some(levels::LSSP),
                    "widest tyre envelope across the outer steer-tyre path".into(),
                );
                let fs = frontal_swing(&g, &p, direction);
                push(
                    "frontal_swing",
                    fs.prime_mover,
                    Some(levels::FRONTAL_SWING),
                    "outer front corner beyond the outer steer-tyre path".into(),
                );
                if let (Some(a), Some(b)) = (fs.mod_, fs.dom) {
                    push(
                        "frontal_swing_mod",
                        a,
                        Some(levels::FRONTAL_SWING_MOD),
                        "max_t (d_semitrailer − d_prime mover)".into(),
                    );
                    push(
                        "frontal_swing_dom",
                        b,
                        Some(levels::FRONTAL_SWING_DOM),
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
                worst,
                Some(levels::TAIL_SWING),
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
                    f,
                    Some(levels::STEER_TYRE_FRICTION),
                    "largest friction use of a steer tyre, on its friction ellipse".into(),
                );
            }
        }
        if let Some((r, t)) = completed("eu-turning-circle") {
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
                    ring.inner_radius,
                    Some(levels::EU_INNER_RADIUS),
                    "nearest approach of a towed unit's body to the circle's centre, from a quarter turn after the entry to the end of the 360°"
                        .into(),
                );
                push(
                    "eu_ring_outer_radius",
                    ring.outer_radius,
                    Some(levels::EU_OUTER_RADIUS),
                    "farthest point of the towing unit's body from the centre, referred to the guided corner on its nominal radius".into(),
                );
                push(
                    "eu_ring_annulus",
                    ring.annulus,
                    Some(Limit::AtMost(7.20)),
                    "outer − inner radius".into(),
                );
                push(
                    "eu_tail_swing",
                    ring.tail_swing,
                    Some(levels::EU_TAIL_SWING),
                    "any body point outside the tangent line while entering".into(),
                );
                swept.push(("eu-turning-circle", swept_path(&g, &p, direction)));
                let end = on.iter().rposition(|&x| x).unwrap_or(0);
                if let Some(o) = low_speed_offtracking(&g, end, centre) {
                    push(
                        "low_speed_offtracking",
                        o,
                        None,
                        "steer-axle radius − last-axle radius at the end of the 360°".into(),
                    );
                }
            }
        }
        if let Some((_, t)) = completed("pbs-lane-change") {
            let g = Geometry::new(c, t);
            let ra = rearward_amplification(t, n);
            let limit = srt.map(|(a, _)| levels::rearward_amplification(a / GRAVITY));
            push(
                "rearward_amplification",
                ra,
                limit,
                "peak a_y of the last unit's CoG / peak a_y of the steer axle".into(),
            );
            push(
                "hsto",
                hsto(&g, t),
                Some(levels::HSTO),
                "overshoot of the last axle beyond the steer axle's final offset".into(),
            );
        }
        if let Some((_, t)) = completed("iso14791-lane-change") {
            push(
                "rearward_amplification_yaw_iso",
                rearward_amplification_yaw(t, n),
                None,
                "peak yaw rate of the last unit / of the first".into(),
            );
        }
        if let Some((r, t)) = completed("pulse-steer") {
            let end = match r.inputs.steer {
                crate::driver::SteerInput::Pulse {
                    duration, start, ..
                } => start + duration,
                _ => 0.0,
            };
            if let Some(z) = yaw_damping(t, n, end) {
                push("yaw_damping", z, Some(levels::YAW_DAMPING), "least damping ratio of the articulation angles' free decay (half-period peak ratios)".into());
            }
        }
        if let Some((sr, gi)) = srt {
            push("srt", sr / GRAVITY, Some(levels::SRT), format!("quasi-static roll model: a_y at which every axle of the rearmost roll-coupled unit (from `{}`) has lifted its inner wheels", c.units[gi].name));
        }
        if let Some((r, t)) = completed("steady-circle") {
            let g = Geometry::new(c, t);
            if let Some(p) = placed(r, t) {
                let centre = arc_centre(&p);
                let radius = 1.0 / p.path.at(p.path.length() / 2.0).curvature.abs();
                if let Some(o) =
                    high_speed_offtracking(&g, t.get("steer_axle_ay_m_s2"), centre, 0.2 * GRAVITY)
                {
                    push("high_speed_offtracking", o, None, format!("steer-axle radius − last-axle radius at a_y = 0.2 g on R = {radius:.0} m (negative: the rear runs outside)"));
                }
            }
            if let Some(gr) = SteadyGradients::of(t, n) {
                push(
                    "understeer_gradient",
                    gr.understeer.to_degrees(),
                    None,
                    "dδ/da_y of the steer angle against the steer-axle a_y, 0.5 … 2.5 m/s²".into(),
                );
                for (j, v) in gr.articulation.iter().enumerate() {
                    let id = format!("articulation_gradient_{}", j + 1);
                    if let Some(d) = MEASURES.iter().find(|d| d.id == id) {
                        push(
                            d.id,
                            v.to_degrees(),
                            None,
                            format!("dφ{}/da_y, 0.5 … 2.5 m/s²", j + 1),
                        );
                    }
                }
            }
        }
        let measures = MEASURES
            .iter()
            .filter(|d| d.applies_to(c))
            .filter_map(|d| {
                let status = &ended.iter().find(|(m, _)| *m == d.manoeuvre)?.1;
                let (outcome, how) = match (status, found.iter().find(|f| f.0 == d.id)) {
                    (Err(e), _) => (Outcome::DidNotComplete(e.clone()), String::new()),
                    (Ok(()), Some((_, value, limit, how))) if value.is_finite() => (
                        Outcome::Measured {
                            value: *value,
                            verdict: limit.map_or(
                                levels::Verdict {
                                    limit: None,
                                    level: None,
                                    pass: None,
                                },
                                |l| l.judge(*value),
                            ),
                        },
                        how.clone(),
                    ),
                    (Ok(()), Some((_, value, _, how))) => (
                        Outcome::NotMeasured {
                            why: format!("the run gave a non-finite value ({value})"),
                        },
                        how.clone(),
                    ),
                    (Ok(()), None) => (
                        Outcome::NotMeasured {
                            why: not_measured_why(d.id).into(),
                        },
                        String::new(),
                    ),
                };
                Some(MeasureValue {
                    id: d.id,
                    name: d.name,
                    unit: d.unit,
                    outcome,
                    limit_source: levels::source(d.id),
                    manoeuvre: d.manoeuvre,
                    how,
                })
            })
            .collect();
        Assessment { measures, swept }
    }

    /// Whether every measure's manoeuvre completed.
    pub fn complete(&self) -> bool {
        !self
            .measures
            .iter()
            .any(|m| matches!(m.outcome, Outcome::DidNotComplete(_)))
    }

    /// A measure by ID.
    pub fn get(&self, id: &str) -> Option<&MeasureValue> {
        self.measures.iter().find(|m| m.id == id)
    }
}
