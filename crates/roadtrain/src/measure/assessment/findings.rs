//! What the runs of an assessment gave, measure by measure, before judging: values, bounds,
//! why a measure could not be read, how each manoeuvre ended; and the judging itself.

use super::*;
use crate::loads::GRAVITY;
use crate::manoeuvre::Run;
use crate::measure::levels;
use crate::measure::marks::Figure;
use crate::measure::rigid_srt_bound;
use crate::measure::rules::Rules;
use crate::measure::SweptPath;
use crate::trajectory::Trajectory;
use crate::vehicle::Combination;

/// What the runs gave for one measure.
pub(super) enum Found {
    /// A value.
    Value(f64),
    /// Only a lower bound, and why.
    AtLeast(f64, String),
}

/// What an assessment's runs gave, collected by the families' methods, judged by
/// [`Findings::judge`].
pub(super) struct Findings {
    /// Values by measure ID: (found, how).
    pub(super) found: Vec<(&'static str, Found, String)>,
    /// Lower bounds by ID, added after the values.
    pub(super) bounds: Vec<(&'static str, Found, String)>,
    /// Measures a completed run could not give, with why.
    pub(super) missed: Vec<(&'static str, String)>,
    /// Measures whose window the run covered and in which the vehicle physically failed, with
    /// why (a measured FAIL without a value).
    pub(super) failed_ids: Vec<(&'static str, String)>,
    /// Searches that did not complete.
    pub(super) failed: Vec<(&'static str, DidNotComplete)>,
    /// Swept paths of the low-speed runs.
    pub(super) swept: Vec<(&'static str, SweptPath)>,
    /// The figures of the pictures.
    pub(super) figures: Vec<Figure>,
    /// How each manoeuvre ended: absent when not run.
    pub(super) ended: Vec<(&'static str, Result<(), DidNotComplete>)>,
}

impl Findings {
    /// Nothing found yet; the static measures (SRT) have "run".
    pub(super) fn new() -> Self {
        Findings {
            found: Vec::new(),
            bounds: Vec::new(),
            missed: Vec::new(),
            failed_ids: Vec::new(),
            failed: Vec::new(),
            swept: Vec::new(),
            figures: Vec::new(),
            ended: vec![("static", Ok(()))],
        }
    }

    /// A value of measure `id`, and how it was found.
    pub(super) fn push(&mut self, id: &'static str, value: f64, how: String) {
        self.found.push((id, Found::Value(value), how));
    }

    /// The run of manoeuvre `name`, recording how it ended; `None` unless it completed.
    pub(super) fn completed<'a>(
        &mut self,
        run: &impl Fn(&str) -> Option<(&'a Run, &'a Trajectory)>,
        name: &'static str,
    ) -> Option<(&'a Run, &'a Trajectory)> {
        let r = run(name)?;
        let status = completion(name, r.1);
        let ok = status.is_ok();
        self.ended.push((name, status));
        ok.then_some(r)
    }

    /// Every measure that applies to `c`, in report order, judged by `rules` (RA's limit
    /// follows the SRT `srt`).
    pub(super) fn judge(
        mut self,
        c: &Combination,
        rules: &Rules,
        srt: Option<(f64, usize)>,
    ) -> Assessment {
        let bounds = std::mem::take(&mut self.bounds);
        self.found.extend(bounds);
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
                let status = &self.ended.iter().find(|(m, _)| *m == d.manoeuvre)?.1;
                let failure = self.failed.iter().find(|f| f.0 == d.id).map(|f| &f.1);
                let (outcome, how) = match (status, self.found.iter().find(|f| f.0 == d.id)) {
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
                    (Ok(()), _) if self.failed_ids.iter().any(|f| f.0 == d.id) => (
                        Outcome::Failed {
                            why: self
                                .failed_ids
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
                            why: self
                                .missed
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
            swept: self.swept,
            figures: self.figures,
        }
    }
}

/// A value beyond its physical bound: why, or `None` when it is possible. `rigid_srt_g` is the
/// rigid-vehicle bound t/(2h) of the SRT's roll group.
pub(super) fn implausible(id: &str, value: f64, rigid_srt_g: Option<f64>) -> Option<String> {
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
