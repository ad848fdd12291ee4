//! The assessment: which manoeuvre each measure reads, and every measure with its limit and
//! verdict (the measure IDs are stable: `docs/summary.schema.json`).

mod findings;
mod high_speed;
mod longitudinal;
mod low_speed;

use findings::Findings;

use super::levels;
use super::marks::Figure;
use super::rules::Rules;
use super::{static_rollover_threshold, PlacedPath, SweptPath};
use crate::loads::GRAVITY;
use crate::manoeuvre::{self, ManoeuvreError, Run};
use crate::measure::longitudinal::Searches;
use crate::trajectory::{StopReason, Trajectory};
use crate::vehicle::spec::WheelModel;
use crate::vehicle::Combination;

/// The manoeuvres an assessment runs, at their catalogue defaults.
pub const MANOEUVRES: [&str; 7] = [
    "pbs-low-speed-turn",
    "eu-turning-circle",
    "pbs-lane-change",
    "iso14791-lane-change",
    "pulse-steer",
    "steady-circle",
    "tasp",
];

/// The manoeuvres that do not turn: an assessment of both directions runs them once (the
/// first direction's sign), since the other would repeat it.
pub const ONE_WAY: [&str; 1] = ["tasp"];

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
pub const MEASURES: [MeasureDef; 34] = [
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
    def("tasp", "tracking ability on a straight path", "m", "tasp"),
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
                    | StopReason::Rollover { .. }
                    | StopReason::Stopped { .. }
            ),
        });
    }
    Ok(())
}

/// The placed path of a path-following run: the path, its origin at the recorded reference
/// point at t = 0.
pub fn placed<'a>(run: &'a Run, t: &Trajectory) -> Option<PlacedPath<'a>> {
    PlacedPath::of_driver(run.inputs.driver.as_ref(), t)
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
    /// Wheel model of the manoeuvres that can take it: with quasi-static wheels the yaw-plane
    /// manoeuvres at speed run without wheel spin; the braking tests and the longitudinal
    /// searches keep the spinning wheels they need, and the walking-speed turns and TASP the
    /// ones that cost them less ([`ManoeuvreRun::with`]).
    pub wheels: WheelModel,
}

impl Default for AssessSettings {
    fn default() -> Self {
        AssessSettings {
            rules: Rules::default(),
            mu: crate::DRY_ROAD_FRICTION,
            direction: Direction::Left,
            wheels: WheelModel::Dynamic,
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

/// Whether a manoeuvre of the assessment runs on quasi-static wheels when they are asked for:
/// where the hubs' spin mode bounds the step — the runs at speed on DP5 over a smooth road.
/// Not the braking tests (a stop needs the wheels' stiction), nor the walking-speed turns
/// (ROS34PW2 steps over the hub mode, and the wheels' balance costs more per evaluation than
/// it saves), nor TASP (its step follows the rough road): measured in docs/performance.md.
fn quasi_static_pays(m: &manoeuvre::Manoeuvre, run: &Run) -> bool {
    m.end == manoeuvre::End::EndTime
        && matches!(
            run.settings.method,
            crate::sim::Method::DormandPrince { .. }
        )
        && run.inputs.road.roughness.is_none()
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
        let mut run = m.prepare(c, &m.values(&settings.manoeuvre_settings(name, sign))?)?;
        if settings.wheels == WheelModel::QuasiStatic && quasi_static_pays(m, &run) {
            // Quasi-static wheels where they can run and save time: not what needs spin
            // (wheel_slip::refusal).
            let mut quasi_static = run.settings;
            quasi_static.wheels = Some(WheelModel::QuasiStatic);
            if crate::wheel_slip::refusal(c, &run.inputs, &quasi_static).is_none() {
                run.settings = quasi_static;
            }
        }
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

/// Every (manoeuvre, turn sign) an assessment with `settings` runs (the [`ONE_WAY`] ones
/// only with the first sign).
pub fn plan(settings: &AssessSettings) -> Vec<(&'static str, f64)> {
    let signs = settings.direction.signs();
    signs
        .iter()
        .enumerate()
        .flat_map(|(j, &d)| {
            MANOEUVRES
                .iter()
                .filter(move |m| j == 0 || !ONE_WAY.contains(m))
                .map(move |&m| (m, d))
        })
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

/// How far the steer axle may miss the PBS lane change's path for the run to count: the
/// secondary source checks 25–30 mm \[m\].
pub const PATH_TOLERANCE: f64 = 0.030;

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
        let mut f = Findings::new();
        if let Some((r, t)) = run("eu-turning-circle") {
            f.ring(c, r, t, direction);
        }
        if let Some((r, t)) = f.completed(&run, "pbs-low-speed-turn") {
            f.low_speed_turn(c, r, t, direction);
        }
        if let Some((r, t)) = f.completed(&run, "pbs-lane-change") {
            f.lane_change(c, r, t);
        }
        if let Some((_, t)) = f.completed(&run, "iso14791-lane-change") {
            f.iso_lane_change(c, t);
        }
        if let Some((r, t)) = f.completed(&run, "pulse-steer") {
            f.pulse(c, r, t);
        }
        let quasi_static = static_rollover_threshold(c);
        // The tilt table where the file gives the dynamic roll data, else the quasi-static
        // estimate; the finding says which.
        let tilt = crate::tilt::has_roll_data(c)
            .then(|| crate::tilt::tilt_table(c).ok())
            .flatten();
        let srt = match (&tilt, quasi_static) {
            (Some(t), _) => {
                let also = quasi_static.map_or(String::new(), |(q, _)| {
                    format!("; the quasi-static estimate {:.3} g", q / GRAVITY)
                });
                f.push(
                    "srt",
                    t.srt_g,
                    format!(
                        "tilt table on the dynamic roll model: tan θ at θ = {:.2}°, where {}; Winkler's compliant-vehicle formula {:.3} g{also}",
                        t.angle.to_degrees(),
                        t.criterion,
                        crate::tilt::compliant_srt(c)
                    ),
                );
                Some((t.srt_g * GRAVITY, t.first_unit))
            }
            (None, Some((sr, gi))) => {
                f.push("srt", sr / GRAVITY, format!("quasi-static roll model: a_y at which every axle of the rearmost roll-coupled unit (from `{}`) has lifted its inner wheels", c.units[gi].name));
                quasi_static
            }
            (None, None) => None,
        };
        if let Some((r, t)) = f.completed(&run, "steady-circle") {
            f.steady_circle(c, r, t);
        }
        if let Some((r, t)) = f.completed(&run, "tasp") {
            f.tasp(c, r, t);
        }
        if let Some(l) = longitudinal {
            f.longitudinal(l, rules);
        }
        f.judge(c, rules, srt)
    }

    /// Whether a value lies beyond its physical bound (a data or model error).
    pub fn implausible(&self) -> bool {
        self.measures
            .iter()
            .any(|m| matches!(m.outcome, Outcome::Implausible { .. }))
    }

    /// The measures whose verdict is FAIL (a value beyond its limit, or a vehicle that failed
    /// physically in the measure's window).
    pub fn failing(&self) -> impl Iterator<Item = &MeasureValue> {
        self.measures
            .iter()
            .filter(|m| m.verdict().pass == Some(false))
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
    use super::findings::implausible;
    use super::*;
    use crate::measure::rigid_srt_bound;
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
