//! The assessment: which manoeuvre each measure reads, and every measure with its limit and
//! verdict (the measure IDs are stable: `docs/summary.schema.json`).

use super::levels;
use super::marks::{Figure, Mark};
use super::rules::Rules;
use super::{
    eu_ring, frontal_swing, high_speed_offtracking, hsto, low_speed_offtracking,
    rearward_amplification, rearward_amplification_yaw, static_rollover_threshold,
    steer_tyre_friction_demand, swept_path, tail_swing_at, yaw_damping, Damping, Geometry,
    PlacedPath, SteadyGradients, SweptPath,
};
use crate::chain::Vec2;
use crate::loads::GRAVITY;
use crate::manoeuvre::{self, ManoeuvreError, Run};
use crate::measure::longitudinal::{Found as SearchFound, LongitudinalError, Searches};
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

/// A measure the assessment knows: its stable ID, name, unit and the manoeuvre it reads
/// (`static` for SRT, `longitudinal` for the searches of `measure/longitudinal.rs`).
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
pub const MEASURES: [MeasureDef; 33] = [
    def("lssp", "low-speed swept path", "m", "pbs-low-speed-turn"),
    def("frontal_swing", "frontal swing, prime mover", "m", "pbs-low-speed-turn"),
    def("frontal_swing_mod", "frontal swing, semitrailer MoD", "m", "pbs-low-speed-turn"),
    def("frontal_swing_dom", "frontal swing, semitrailer DoM", "m", "pbs-low-speed-turn"),
    def("tail_swing", "tail swing, worst unit", "m", "pbs-low-speed-turn"),
    def("steer_tyre_friction_demand", "steer-tyre friction demand", "-", "pbs-low-speed-turn"),
    def("eu_ring_inner_radius", "EU ring inner radius", "m", "eu-turning-circle"),
    def("eu_ring_outer_radius", "EU ring outer radius", "m", "eu-turning-circle"),
    def("eu_ring_annulus", "EU ring annulus width", "m", "eu-turning-circle"),
    def("eu_ring_inner_radius_steady", "EU ring inner radius, steady state", "m", "eu-turning-circle"),
    def("eu_ring_outer_radius_steady", "EU ring outer radius, steady state", "m", "eu-turning-circle"),
    def("eu_tail_swing", "EU swing-out beyond the entry tangent", "m", "eu-turning-circle"),
    def("low_speed_offtracking", "low-speed off-tracking", "m", "eu-turning-circle"),
    def("rearward_amplification", "rearward amplification (PBS, a_y)", "-", "pbs-lane-change"),
    def("hsto", "high-speed transient off-tracking", "m", "pbs-lane-change"),
    def("steer_axle_path_error", "steer-axle path error, PBS lane change", "m", "pbs-lane-change"),
    def("rearward_amplification_yaw_iso", "rearward amplification (ISO 14791, yaw rate)", "-", "iso14791-lane-change"),
    def("hsto_iso", "high-speed transient off-tracking, ISO 14791", "m", "iso14791-lane-change"),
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
    def("startability", "startability", "%", "longitudinal"),
    def("gradeability_a", "gradeability A (keeps moving)", "%", "longitudinal"),
    def("gradeability_b", "gradeability B (speed held on 1 %)", "km/h", "longitudinal"),
    def("acceleration_capability", "acceleration capability (100 m from rest)", "s", "longitudinal"),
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
    /// Whether the vehicle itself failed the test inside its window (it jackknifed, swung a
    /// trailer out, lifted a wheel it was set to stop on, or could not hold its speed and
    /// stopped): its measures are a FAIL with the reason. Otherwise the solution failed
    /// (diverged, a non-finite value, the step budget): no value, no verdict.
    pub physical: bool,
}

impl std::fmt::Display for DidNotComplete {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.physical {
            write!(
                f,
                "FAIL: {} at t = {:.3} s, inside the test's window",
                self.reason, self.time
            )
        } else {
            write!(
                f,
                "did not complete: {} at t = {:.3} s",
                self.reason, self.time
            )
        }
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
    /// The manoeuvre completed and the measure is known to be at least `lower` (a decay too
    /// fast to count, for example); the verdict judges the bound.
    AtLeast {
        /// The lower bound.
        lower: f64,
        /// The verdict on the bound.
        verdict: levels::Verdict,
        /// Why only a bound, in words.
        why: String,
    },
    /// The run covered the measure's window and the vehicle physically failed in it (no
    /// steady state, a fold): a FAIL without a value.
    Failed {
        /// Why, in words, with what was measured.
        why: String,
    },
    /// The manoeuvre completed but the measure could not be read from it.
    NotMeasured {
        /// Why, in words.
        why: String,
    },
    /// The value lies beyond its physical bound (an SRT above the rigid-vehicle t/(2h), a
    /// friction use above 1, a negative width): a data or model error, never a pass.
    Implausible {
        /// The value found.
        value: f64,
        /// The bound it breaks, in words.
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
            Outcome::Measured { verdict, .. } | Outcome::AtLeast { verdict, .. } => verdict,
            Outcome::Failed { .. } => levels::Verdict {
                limit: None,
                level: None,
                pass: Some(false),
            },
            _ => levels::Verdict {
                limit: None,
                level: None,
                pass: None,
            },
        }
    }

    /// The verdict in one word: "pass", "FAIL", "" (no limit), "did not complete", "not
    /// measured" or "data or model error".
    pub fn verdict_word(&self) -> &'static str {
        match &self.outcome {
            Outcome::Measured { verdict, .. } | Outcome::AtLeast { verdict, .. } => {
                match verdict.pass {
                    Some(true) => "pass",
                    Some(false) => "FAIL",
                    None => "",
                }
            }
            Outcome::DidNotComplete(_) => "did not complete",
            Outcome::Failed { .. } => "FAIL",
            Outcome::NotMeasured { .. } => "not measured",
            Outcome::Implausible { .. } => "data or model error",
        }
    }

    /// The value as text with `digits` decimals: "> x" for a bound, "–" for none.
    pub fn value_text(&self, digits: usize) -> String {
        match &self.outcome {
            Outcome::Measured { value, .. } => format!("{value:.digits$}"),
            Outcome::AtLeast { lower, .. } => format!("> {lower:.digits$}"),
            Outcome::Implausible { value, .. } => format!("({value:.digits$})"),
            _ => "–".into(),
        }
    }

    /// Why there is no plain value, in words (none for a measured value).
    pub fn note(&self) -> Option<String> {
        match &self.outcome {
            Outcome::Measured { .. } => None,
            Outcome::DidNotComplete(e) => Some(e.to_string()),
            Outcome::AtLeast { why, .. } => Some(why.clone()),
            Outcome::Failed { why } => Some(why.clone()),
            Outcome::NotMeasured { why } => Some(format!("not measured: {why}")),
            Outcome::Implausible { why, .. } => Some(format!("data or model error: {why}")),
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
    /// Where the measures of those runs were taken, and what their rules require, for the
    /// pictures.
    pub figures: Vec<Figure>,
}

/// Whether a run of the manoeuvre `name` completed: it ended as the manoeuvre ends (its end
/// time; a standstill for the braking tests) with every recorded value finite.
pub fn completion(name: &str, t: &Trajectory) -> Result<(), DidNotComplete> {
    let ended_well =
        manoeuvre::find(name).map_or(matches!(t.stop, StopReason::EndTime), |m| m.completed(t));
    // A non-finite value says the solution failed, whatever ended the run.
    if let Some((column, time)) = t.first_non_finite() {
        return Err(DidNotComplete {
            reason: format!("column `{column}` is not finite"),
            time,
            physical: false,
        });
    }
    if !ended_well {
        return Err(DidNotComplete {
            reason: t.stop.to_string(),
            time: t.stop_time,
            physical: matches!(
                t.stop,
                StopReason::Jackknife { .. }
                    | StopReason::TrailerSwing { .. }
                    | StopReason::WheelLift { .. }
                    | StopReason::Stopped { .. }
            ),
        });
    }
    Ok(())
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
            let r = (q[0] - centre[0]).hypot(q[1] - centre[1]);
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
fn ring_figure(centre: Vec2, ring: &super::RingMeasures) -> Figure {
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

/// Which way the assessment's turns go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Direction {
    /// Turns (and first steers) to the left.
    #[default]
    Left,
    /// To the right.
    Right,
    /// Both ways; each measure is the worse of the two.
    Both,
}

impl Direction {
    /// Every direction, in the order the CLI lists them.
    pub const ALL: [Direction; 3] = [Direction::Left, Direction::Right, Direction::Both];

    /// The direction of `name`.
    pub fn parse(name: &str) -> Option<Direction> {
        Direction::ALL.into_iter().find(|d| d.name() == name)
    }

    /// Its name on the command line and in summary.json.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Left => "left",
            Direction::Right => "right",
            Direction::Both => "both",
        }
    }

    /// The signs of the turns run (+1 left).
    pub fn signs(self) -> &'static [f64] {
        match self {
            Direction::Left => &[1.0],
            Direction::Right => &[-1.0],
            Direction::Both => &[1.0, -1.0],
        }
    }
}

/// The settings of an assessment: the rules, the road friction and the turn direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssessSettings {
    /// The rule set and level that judge the measures.
    pub rules: Rules,
    /// Road friction scale on every tyre for every manoeuvre (1 = the vehicle file's road).
    pub mu: f64,
    /// Turn direction.
    pub direction: Direction,
}

impl Default for AssessSettings {
    fn default() -> Self {
        AssessSettings {
            rules: Rules::default(),
            mu: crate::DRY_ROAD_FRICTION,
            direction: Direction::Left,
        }
    }
}

impl AssessSettings {
    /// The parameter settings of manoeuvre `name` turning the `sign` way (+1 left): the
    /// rules' own, then the direction and the friction.
    pub fn manoeuvre_settings(&self, name: &str, sign: f64) -> Vec<(String, f64)> {
        let mut sets = self.rules.manoeuvre_settings(name);
        sets.push(("direction".into(), sign));
        sets.push(("mu".into(), self.mu));
        sets
    }
}

/// One manoeuvre of an assessment: its name, turn direction, inputs and settings, and
/// trajectory.
#[derive(Debug, Clone)]
pub struct ManoeuvreRun {
    /// Catalogue name.
    pub name: &'static str,
    /// The way it turned: +1 left, −1 right.
    pub direction: f64,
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
        ManoeuvreRun::with(c, name, &AssessSettings::default(), 1.0)
    }

    /// Runs the catalogue manoeuvre `name` on `c` as `settings` ask, turning the `sign` way.
    ///
    /// # Panics
    /// If `name` is not in the catalogue.
    pub fn with(
        c: &Combination,
        name: &'static str,
        settings: &AssessSettings,
        sign: f64,
    ) -> Result<Self, ManoeuvreError> {
        let m = manoeuvre::find(name).expect("catalogue manoeuvre");
        let run = m.prepare(c, &m.values(&settings.manoeuvre_settings(name, sign))?)?;
        let trajectory = crate::sim::simulate(c, &run.inputs, &run.settings);
        Ok(ManoeuvreRun {
            name,
            direction: sign,
            run,
            trajectory,
        })
    }

    /// The file stem of its time histories: the manoeuvre's name, with `-right` for the right
    /// turns of a two-way assessment.
    pub fn stem(&self, settings: &AssessSettings) -> String {
        if settings.direction == Direction::Both && self.direction < 0.0 {
            format!("{}-right", self.name)
        } else {
            self.name.to_string()
        }
    }
}

/// Every (manoeuvre, turn sign) an assessment with `settings` runs.
pub fn plan(settings: &AssessSettings) -> Vec<(&'static str, f64)> {
    settings
        .direction
        .signs()
        .iter()
        .flat_map(|&d| MANOEUVRES.iter().map(move |&m| (m, d)))
        .collect()
}

/// The [`MANOEUVRES`] on `c` at their defaults, one after another.
pub fn run_manoeuvres(c: &Combination) -> Result<Vec<ManoeuvreRun>, ManoeuvreError> {
    run_with(c, &AssessSettings::default())
}

/// The runs an assessment of `c` with `settings` needs, one after another.
pub fn run_with(
    c: &Combination,
    settings: &AssessSettings,
) -> Result<Vec<ManoeuvreRun>, ManoeuvreError> {
    plan(settings)
        .into_iter()
        .map(|(name, sign)| ManoeuvreRun::with(c, name, settings, sign))
        .collect()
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

/// Why a measure of a completed run has no value.
fn not_measured_why(id: &str) -> &'static str {
    match id {
        "yaw_damping" => "no sway after the pulse that decays: too small to count, or still swaying at the end of the run",
        "eu_ring_inner_radius_steady" | "eu_ring_outer_radius_steady" => "the run made no full turn on the circle beyond the prescribed 360°",
        "srt" => "the roll model has no rollover threshold for this combination",
        "high_speed_offtracking" => "the steer axle never reached 0.2 g on the circle",
        "steer_tyre_friction_demand" => "the towing unit has no driver-steered axle",
        "frontal_swing" | "frontal_swing_mod" | "frontal_swing_dom" => "the turn guided the body corner, not the steer tyre the swing is measured from",
        "understeer_gradient" => "the steer-axle lateral acceleration did not span 0.5 … 2.5 m/s²",
        id if id.starts_with("articulation_gradient_") => {
            "the steer-axle lateral acceleration did not span 0.5 … 2.5 m/s²"
        }
        _ => "the run's path or geometry did not give this measure",
    }
}

/// How far the steer axle may miss the PBS lane change's path for the run to count: the
/// secondary source checks 25–30 mm \[m\].
pub const PATH_TOLERANCE: f64 = 0.030;

/// What the runs gave for one measure.
enum Found {
    /// A value.
    Value(f64),
    /// Only a lower bound, and why.
    AtLeast(f64, String),
}

/// A value beyond its physical bound: why, or `None` when it is possible. `rigid_srt_g` is the
/// rigid-vehicle bound t/(2h) of the SRT's roll group.
fn implausible(id: &str, value: f64, rigid_srt_g: Option<f64>) -> Option<String> {
    match id {
        "srt" => rigid_srt_g.filter(|&b| value > b * (1.0 + 1e-9)).map(|b| {
            format!("{value:.3} g exceeds the rigid-vehicle bound t/(2h) = {b:.3} g of its roll group (widest half track over the group's CoG height): check the CoG heights and tracks")
        }),
        "steer_tyre_friction_demand" if value > 1.0 + 1e-6 => Some(format!(
            "a steer tyre uses {value:.3} of its friction: more than 1 is impossible, so the tyre model or its data is wrong"
        )),
        "lssp" | "eu_ring_annulus" | "eu_ring_inner_radius" | "eu_ring_outer_radius"
        | "eu_ring_inner_radius_steady" | "eu_ring_outer_radius_steady"
            if value < 0.0 =>
        {
            Some(format!("a width or radius of {value:.3} m: it cannot be negative"))
        }
        _ => None,
    }
}

/// The rigid-vehicle rollover bound of the roll group whose first unit is `first` (the group
/// runs to the last unit): the widest half track of its axles over the height of its units'
/// combined centre of mass \[g\]. A rigid body on its widest track rolls over no later.
fn rigid_srt_bound(c: &Combination, first: usize) -> Option<f64> {
    let units = &c.units[first..];
    let t = units
        .iter()
        .flat_map(|u| u.axles.iter().map(|a| a.half_track))
        .fold(0.0f64, f64::max);
    let m: f64 = units.iter().map(|u| u.mass).sum();
    let h = units.iter().map(|u| u.mass * u.cog_height).sum::<f64>() / m;
    (t > 0.0 && h > 0.0).then(|| t / h)
}

impl Assessment {
    /// The measures of `runs` (each manoeuvre's measures where it was run), left turns, PBS
    /// rules.
    pub fn of_runs(c: &Combination, runs: &[ManoeuvreRun]) -> Assessment {
        Assessment::judged(c, runs, &AssessSettings::default())
    }

    /// The measures of `runs` judged by `settings`' rules; with both directions, each measure
    /// is the worse of the left and the right turns. The longitudinal measures are left out
    /// (their searches were not run): see [`Assessment::judged_with`].
    pub fn judged(c: &Combination, runs: &[ManoeuvreRun], settings: &AssessSettings) -> Assessment {
        Assessment::judged_with(c, runs, None, settings)
    }

    /// As [`Assessment::judged`], with the longitudinal searches' results if they were run.
    pub fn judged_with(
        c: &Combination,
        runs: &[ManoeuvreRun],
        longitudinal: Option<&Searches>,
        settings: &AssessSettings,
    ) -> Assessment {
        let one = |sign: f64| {
            Assessment::new(
                c,
                |name| {
                    runs.iter()
                        .find(|r| r.name == name && r.direction == sign)
                        .map(|r| (&r.run, &r.trajectory))
                },
                sign,
                longitudinal,
                &settings.rules,
            )
        };
        match settings.direction {
            Direction::Both => one(1.0).worst_with(one(-1.0)),
            d => one(d.signs()[0]),
        }
    }

    /// Each measure the worse of `self` (left turns) and `right`: an incomplete or implausible
    /// run wins, then a fail, then the value farther on the wrong side of its limit (the larger
    /// one without a limit). The swept paths stay the left turns'.
    fn worst_with(mut self, right: Assessment) -> Assessment {
        for m in &mut self.measures {
            let Some(r) = right.get(m.id) else { continue };
            let rank = |x: &MeasureValue| match x.outcome {
                Outcome::DidNotComplete(_) => 4,
                Outcome::Implausible { .. } => 3,
                Outcome::NotMeasured { .. } => 2,
                _ if x.verdict().pass == Some(false) => 1,
                _ => 0,
            };
            let key = |x: &MeasureValue| -> f64 {
                let v = match x.outcome {
                    Outcome::Measured { value, .. } => value,
                    Outcome::AtLeast { lower, .. } => lower,
                    _ => 0.0,
                };
                // Larger is worse, except for the measures whose limit is a floor.
                let floor = matches!(
                    x.id,
                    "srt"
                        | "yaw_damping"
                        | "eu_ring_inner_radius"
                        | "eu_ring_inner_radius_steady"
                        | "startability"
                        | "gradeability_a"
                        | "gradeability_b"
                );
                if floor {
                    -v
                } else {
                    v
                }
            };
            let right_worse = (rank(r), key(r)) > (rank(m), key(m));
            let side = if right_worse { "right" } else { "left" };
            if right_worse {
                *m = r.clone();
            }
            m.how = format!("{} (worse of the left and right turns: {side})", m.how);
        }
        self
    }

    /// Computes every measure from the runs of [`MANOEUVRES`], looked up by name, with the
    /// turn `direction` the runs used (+1 left), and from the `longitudinal` searches, judged
    /// by `rules`. A manoeuvre (or search) that was not run drops its measures; one that did
    /// not complete gives each of them [`Outcome::DidNotComplete`] (no value, no verdict).
    pub fn new<'a>(
        c: &Combination,
        run: impl Fn(&str) -> Option<(&'a Run, &'a Trajectory)>,
        direction: f64,
        longitudinal: Option<&Searches>,
        rules: &Rules,
    ) -> Assessment {
        // What the runs gave, by ID: (found, how).
        let mut found: Vec<(&'static str, Found, String)> = Vec::new();
        let mut push = |id, value: f64, how: String| {
            found.push((id, Found::Value(value), how));
        };
        let mut bounds: Vec<(&'static str, Found, String)> = Vec::new();
        // Measures a completed run could not give, with why.
        let mut missed: Vec<(&'static str, String)> = Vec::new();
        // Measures whose window the run covered and in which the vehicle physically failed,
        // with why (a measured FAIL without a value).
        let mut failed_ids: Vec<(&'static str, String)> = Vec::new();
        let mut swept = Vec::new();
        let mut figures = Vec::new();
        // How each manoeuvre ended: absent when not run.
        let mut ended: Vec<(&'static str, Result<(), DidNotComplete>)> = vec![("static", Ok(()))];
        // The ring's measures need only their windows: the prescribed 360° for the radii and
        // the swing-out, the last full turn for the steady state. A run that folds after the
        // 360° has covered its window and is judged on it; its steady state is a measured FAIL
        // (there is none), with the unit whose hitch runs inside its own wheelbase named.
        if let Some((r, t)) = run("eu-turning-circle") {
            let status = completion("eu-turning-circle", t);
            let covered = ring_window_covered(r, t);
            ended.push((
                "eu-turning-circle",
                if covered { Ok(()) } else { status.clone() },
            ));
            let folded = status.err().filter(|_| covered);
            let after = folded.as_ref().map_or(String::new(), |e| {
                format!("; the run then ended: {} at t = {:.3} s", e.reason, e.time)
            });
            let mut push = |id, value: f64, how: String| push(id, value, format!("{how}{after}"));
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
                push(
                    "eu_ring_inner_radius",
                    ring.inner_radius,
                    "nearest approach of a towed unit's body to the circle's centre, from a quarter turn after the entry to the end of the prescribed 360°"
                        .into(),
                );
                push(
                    "eu_ring_outer_radius",
                    ring.outer_radius,
                    "farthest point of the towing unit's body from the centre over the prescribed 360°, referred to the guided corner on its nominal radius".into(),
                );
                push(
                    "eu_ring_annulus",
                    ring.annulus,
                    "outer − inner radius, prescribed 360°".into(),
                );
                push(
                    "eu_tail_swing",
                    ring.tail_swing,
                    "any body point outside the tangent line while entering".into(),
                );
                // The steady state: the last full turn, when the run goes on circling.
                if let Some(e) = &folded {
                    let why = no_steady_state(c, &g, centre, &on).unwrap_or_else(|| {
                        format!("no steady state: the run ended on the circle after the prescribed 360° ({} at t = {:.3} s)", e.reason, e.time)
                    });
                    failed_ids.push(("eu_ring_inner_radius_steady", why.clone()));
                    failed_ids.push(("eu_ring_outer_radius_steady", why));
                } else if b - a >= 2.0 * turn - 1e-6 {
                    let last = window(b - turn, b);
                    let steady = eu_ring(&g, centre, p.origin[1], direction, &last, radius);
                    let turns = (b - a) / turn;
                    push(
                        "eu_ring_inner_radius_steady",
                        steady.inner_radius,
                        format!("as the inner radius, over the last of {turns:.0} turns on the circle (steady state)"),
                    );
                    push(
                        "eu_ring_outer_radius_steady",
                        steady.outer_radius,
                        format!("as the outer radius, over the last of {turns:.0} turns on the circle (steady state)"),
                    );
                }
                figures.push(ring_figure(centre, &ring));
                swept.push(("eu-turning-circle", swept_path(&g, &p, direction)));
                let end = on.iter().rposition(|&x| x).unwrap_or(0);
                if let Some(o) = low_speed_offtracking(&g, end, centre) {
                    push(
                        "low_speed_offtracking",
                        o,
                        "steer-axle radius − last-axle radius at the end of the 360°".into(),
                    );
                }
            }
        }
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
                let mut frontal = None;
                push(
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
                    push(
                        "frontal_swing",
                        fs.prime_mover,
                        "outer front corner beyond the outer steer-tyre path".into(),
                    );
                    if let (Some(a), Some(b)) = (fs.mod_, fs.dom) {
                        push(
                            "frontal_swing_mod",
                            a,
                            "max_t (d_semitrailer − d_prime mover)".into(),
                        );
                        push(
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
                figures.push(figure);
                swept.push(("pbs-low-speed-turn", s));
            }
            let swings = tail_swing_at(&g, direction);
            let ts: Vec<f64> = swings.iter().map(|e| e.value).collect();
            let (worst, unit) =
                ts.iter().enumerate().fold(
                    (0.0, 0),
                    |(w, u), (i, &v)| if v > w { (v, i) } else { (w, u) },
                );
            if let Some(f) = figures
                .iter_mut()
                .find(|f| f.manoeuvre == "pbs-low-speed-turn")
            {
                f.marks.push(Mark::Dimension {
                    from: swings[unit].at[0],
                    to: swings[unit].at[1],
                    label: format!("tail swing {worst:.2} m"),
                });
            }
            push(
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
                push(
                    "steer_tyre_friction_demand",
                    f,
                    "largest friction use of a steer tyre, on its friction ellipse".into(),
                );
            }
        }
        if let Some((r, t)) = completed("pbs-lane-change") {
            let g = Geometry::new(c, t);
            // The miss of the prescribed path (the driver may have followed a corrected one).
            let prescribed = r
                .prescribed
                .as_ref()
                .or(r.inputs.driver.as_ref().map(|d| &d.path));
            let miss = prescribed.map(|p| {
                manoeuvre::steer_axle_miss(t, p, 0.5)
                    .iter()
                    .fold(0.0f64, |m, v| m.max(v.abs()))
            });
            if let Some(e) = miss {
                push(
                    "steer_axle_path_error",
                    e,
                    "largest lateral distance of the steer-axle centre from the prescribed lane-change path (the PBS test wants it within 25–30 mm)".into(),
                );
            }
            match miss {
                Some(e) if e > PATH_TOLERANCE => {
                    let why = format!("the steer axle missed the prescribed path by {:.0} mm (the PBS test allows {:.0} mm): the driver could not hold this vehicle on it, so the run is not the prescribed test", e * 1000.0, PATH_TOLERANCE * 1000.0);
                    missed.push(("rearward_amplification", why.clone()));
                    missed.push(("hsto", why));
                }
                _ => {
                    push(
                        "rearward_amplification",
                        rearward_amplification(t, n),
                        format!(
                            "peak a_y of the last unit's CoG / peak a_y of the steer axle ({:.4} g)",
                            super::peak(t, "steer_axle_ay_m_s2") / GRAVITY
                        ),
                    );
                    push(
                        "hsto",
                        hsto(&g, t),
                        "overshoot of the last axle beyond the steer axle's final offset".into(),
                    );
                }
            }
        }
        if let Some((_, t)) = completed("iso14791-lane-change") {
            let g = Geometry::new(c, t);
            push(
                "rearward_amplification_yaw_iso",
                rearward_amplification_yaw(t, n),
                "peak yaw rate of the last unit / of the first".into(),
            );
            push(
                "hsto_iso",
                hsto(&g, t),
                "overshoot of the last axle beyond the steer axle's final offset, ISO 14791 lane change".into(),
            );
        }
        if let Some((r, t)) = completed("pulse-steer") {
            let end = match r.inputs.steer {
                crate::driver::SteerInput::Pulse {
                    duration, start, ..
                } => start + duration,
                _ => 0.0,
            };
            let how = format!(
                "least damping ratio of the articulation angles' free decay (half-period peak ratios), pulse of {:.3} g peak steer-axle a_y",
                super::peak(t, "steer_axle_ay_m_s2") / GRAVITY
            );
            match yaw_damping(t, n, end) {
                Some(Damping::Ratio(z)) => push("yaw_damping", z, how),
                Some(Damping::AtLeast { zeta, half_periods }) => bounds.push((
                    "yaw_damping",
                    Found::AtLeast(
                        zeta,
                        format!(
                            "the sway decays below 5 % within {half_periods} half-period{}, too fast to count three peak ratios: YDC > {zeta:.2}",
                            if half_periods == 1 { "" } else { "s" }
                        ),
                    ),
                    how,
                )),
                None => {}
            }
        }
        if let Some((sr, gi)) = srt {
            push("srt", sr / GRAVITY, format!("quasi-static roll model: a_y at which every axle of the rearmost roll-coupled unit (from `{}`) has lifted its inner wheels", c.units[gi].name));
        }
        if let Some((r, t)) = completed("steady-circle") {
            let g = Geometry::new(c, t);
            if let Some(p) = placed(r, t) {
                let centre = arc_centre(&p);
                let radius = 1.0 / p.path.at(p.path.length() / 2.0).curvature.abs();
                if let Some(o) =
                    high_speed_offtracking(&g, t.get("steer_axle_ay_m_s2"), centre, 0.2 * GRAVITY)
                {
                    push("high_speed_offtracking", o, format!("steer-axle radius − last-axle radius at a_y = 0.2 g on R = {radius:.0} m (negative: the rear runs outside)"));
                }
            }
            if let Some(gr) = SteadyGradients::of(t, n) {
                push(
                    "understeer_gradient",
                    gr.understeer.to_degrees(),
                    "dδ/da_y of the steer angle against the steer-axle a_y, 0.5 … 2.5 m/s²".into(),
                );
                for (j, v) in gr.articulation.iter().enumerate() {
                    let id = format!("articulation_gradient_{}", j + 1);
                    if let Some(d) = MEASURES.iter().find(|d| d.id == id) {
                        push(
                            d.id,
                            v.to_degrees(),
                            format!("dφ{}/da_y, 0.5 … 2.5 m/s²", j + 1),
                        );
                    }
                }
            }
        }
        // The longitudinal searches: grades in percent, speeds in km/h.
        let mut failed: Vec<(&'static str, DidNotComplete)> = Vec::new();
        if let Some(l) = longitudinal {
            ended.push(("longitudinal", Ok(())));
            let (start, start_mu) = &l.startability;
            let on = |mu: f64| format!("on a road of friction {mu:.2}");
            let start_road = match rules.startability_friction() {
                Some(peak) => format!(
                    "{} (the drive tyres' peak friction {peak}, as the rules ask)",
                    on(*start_mu)
                ),
                None => on(*start_mu),
            };
            let searches = [
                (
                    "startability",
                    start.clone(),
                    100.0,
                    format!("steepest grade it starts on from rest in its start gear (held): 10 m within 30 s, {start_road}"),
                ),
                (
                    "gradeability_a",
                    l.gradeability_a.clone(),
                    100.0,
                    format!("steepest grade on which it keeps moving from the launch speed in its start gear (held) for 30 s, {}", on(l.mu)),
                ),
                (
                    "gradeability_b",
                    l.gradeability_b.clone(),
                    3.6,
                    format!("highest speed held on 1 % for 30 s with torque to spare, {}", on(l.mu)),
                ),
                (
                    "acceleration_capability",
                    l.acceleration.clone().map(|t| SearchFound {
                        value: t,
                        at_least: false,
                        runs: 1,
                    }),
                    1.0,
                    format!("time the towing unit takes to cover 100 m from rest on the level at full throttle, {}", on(l.mu)),
                ),
            ];
            for (id, result, k, how) in searches {
                match result {
                    Ok(f) if f.at_least => bounds.push((
                        id,
                        Found::AtLeast(
                            f.value * k,
                            "the search reached the top of its range: a lower bound".into(),
                        ),
                        how,
                    )),
                    Ok(f) => push(id, f.value * k, format!("{how} ({} runs)", f.runs)),
                    Err(e @ LongitudinalError::NoPowertrain(_)) => {
                        missed.push((id, e.to_string()));
                    }
                    Err(LongitudinalError::DidNotComplete { at, reason, time }) => failed.push((
                        id,
                        DidNotComplete {
                            reason: format!("the run at {at}: {reason}"),
                            time,
                            physical: false,
                        },
                    )),
                }
            }
        }
        found.extend(bounds);
        let srt_g = srt.map(|(a, _)| a / GRAVITY);
        let rigid = srt.and_then(|(_, gi)| rigid_srt_bound(c, gi));
        let none = levels::Verdict {
            limit: None,
            level: None,
            pass: None,
        };
        let judge = |id: &str, v: f64| rules.limit(id, srt_g).map_or(none, |l| rules.judge(l, v));
        let measures = MEASURES
            .iter()
            .filter(|d| d.applies_to(c))
            .filter_map(|d| {
                let status = &ended.iter().find(|(m, _)| *m == d.manoeuvre)?.1;
                let failure = failed.iter().find(|f| f.0 == d.id).map(|f| &f.1);
                let (outcome, how) = match (status, found.iter().find(|f| f.0 == d.id)) {
                    // The vehicle failed inside the window: a FAIL with the reason.
                    (Err(e), _) if e.physical => (
                        Outcome::Failed {
                            why: format!(
                                "{} at t = {:.3} s, inside the test's window",
                                e.reason, e.time
                            ),
                        },
                        String::new(),
                    ),
                    (Err(e), _) => (Outcome::DidNotComplete(e.clone()), String::new()),
                    _ if failure.is_some() => (
                        Outcome::DidNotComplete(failure.expect("checked").clone()),
                        String::new(),
                    ),
                    (Ok(()), _) if failed_ids.iter().any(|f| f.0 == d.id) => (
                        Outcome::Failed {
                            why: failed_ids
                                .iter()
                                .find(|f| f.0 == d.id)
                                .map(|f| f.1.clone())
                                .unwrap_or_default(),
                        },
                        String::new(),
                    ),
                    (Ok(()), Some((_, Found::Value(value), how))) if !value.is_finite() => (
                        Outcome::NotMeasured {
                            why: format!("the run gave a non-finite value ({value})"),
                        },
                        how.clone(),
                    ),
                    (Ok(()), Some((_, Found::Value(value), how))) => (
                        match implausible(d.id, *value, rigid) {
                            Some(why) => Outcome::Implausible { value: *value, why },
                            None => Outcome::Measured {
                                value: *value,
                                verdict: judge(d.id, *value),
                            },
                        },
                        how.clone(),
                    ),
                    (Ok(()), Some((_, Found::AtLeast(lower, why), how))) => (
                        Outcome::AtLeast {
                            lower: *lower,
                            verdict: judge(d.id, *lower),
                            why: why.clone(),
                        },
                        how.clone(),
                    ),
                    (Ok(()), None) => (
                        Outcome::NotMeasured {
                            why: missed
                                .iter()
                                .find(|m| m.0 == d.id)
                                .map_or(not_measured_why(d.id).into(), |m| m.1.clone()),
                        },
                        String::new(),
                    ),
                };
                Some(MeasureValue {
                    id: d.id,
                    name: d.name,
                    unit: d.unit,
                    outcome,
                    limit_source: rules.source(d.id),
                    manoeuvre: d.manoeuvre,
                    how,
                })
            })
            .collect();
        Assessment {
            measures,
            swept,
            figures,
        }
    }

    /// Whether a value lies beyond its physical bound (a data or model error).
    pub fn implausible(&self) -> bool {
        self.measures
            .iter()
            .any(|m| matches!(m.outcome, Outcome::Implausible { .. }))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::presets;

    #[test]
    fn values_beyond_their_physical_bounds_are_errors_not_passes() {
        assert!(implausible("srt", 0.80, Some(0.75)).is_some());
        assert!(implausible("srt", 0.50, Some(0.75)).is_none());
        assert!(implausible("steer_tyre_friction_demand", 1.05, None).is_some());
        assert!(implausible("steer_tyre_friction_demand", 0.95, None).is_none());
        assert!(implausible("lssp", -0.01, None).is_some());
        assert!(implausible("eu_ring_annulus", -1.0, None).is_some());
        // Tail swing and off-tracking may be negative (inside the line, rear outside).
        assert!(implausible("tail_swing", -0.1, None).is_none());
        assert!(implausible("high_speed_offtracking", -0.2, None).is_none());
    }

    /// The searches' results as measures: values in percent and km/h judged at their PBS
    /// levels, a bound at the top of the range, a run that did not complete without a value,
    /// a vehicle without a powertrain not measured.
    #[test]
    fn longitudinal_searches_become_measures_with_levels() {
        use crate::measure::longitudinal::{Found, LongitudinalError, Searches};
        let c = presets::load(presets::DEFAULT).unwrap().unwrap();
        let found = |value, at_least| {
            Ok(Found {
                value,
                at_least,
                runs: 9,
            })
        };
        let searches = Searches {
            startability: (found(0.1055, false), 1.0),
            gradeability_a: found(0.5, true),
            gradeability_b: Err(LongitudinalError::DidNotComplete {
                at: "80.0 km/h".into(),
                reason: "diverged".into(),
                time: 3.0,
            }),
            acceleration: Ok(19.78),
            mu: crate::DRY_ROAD_FRICTION,
        };
        let a = Assessment::new(&c, |_| None, 1.0, Some(&searches), &Rules::default());
        let start = a.get("startability").unwrap();
        assert!((start.value().unwrap() - 10.55).abs() < 1e-12);
        assert_eq!(start.verdict().level, Some(3));
        let grade_a = a.get("gradeability_a").unwrap();
        assert!(matches!(grade_a.outcome, Outcome::AtLeast { lower, .. } if lower == 50.0));
        assert_eq!(grade_a.verdict().level, Some(1));
        let grade_b = a.get("gradeability_b").unwrap();
        assert!(matches!(&grade_b.outcome, Outcome::DidNotComplete(e) if e.time == 3.0));
        assert_eq!(grade_b.verdict().pass, None);
        let accel = a.get("acceleration_capability").unwrap();
        assert_eq!(
            (accel.value(), accel.verdict().level),
            (Some(19.78), Some(1))
        );
        // Not run: no longitudinal measures at all.
        let none = Assessment::new(&c, |_| None, 1.0, None, &Rules::default());
        assert!(none.get("startability").is_none());
        // No powertrain: not measured, with why.
        let missing = Searches {
            startability: (Err(LongitudinalError::NoPowertrain("x".into())), 1.0),
            ..searches
        };
        let a = Assessment::new(&c, |_| None, 1.0, Some(&missing), &Rules::default());
        assert!(matches!(
            &a.get("startability").unwrap().outcome,
            Outcome::NotMeasured { why } if why.contains("no powertrain")
        ));
    }

    #[test]
    fn every_presets_srt_lies_below_its_rigid_vehicle_bound() {
        for p in presets::PRESETS {
            let c = presets::load(p.name).unwrap().unwrap();
            let Some((srt, first)) = static_rollover_threshold(&c) else {
                continue;
            };
            let bound = rigid_srt_bound(&c, first).unwrap();
            assert!(
                srt / GRAVITY <= bound,
                "{}: SRT {:.3} g above t/(2h) = {bound:.3} g",
                p.name,
                srt / GRAVITY
            );
        }
    }
}
