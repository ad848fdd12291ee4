//! The longitudinal family: the searches of `measure/longitudinal.rs` as measures, grades in
//! percent and speeds in km/h.

use super::findings::{Findings, Found};
use super::*;
use crate::measure::longitudinal::{Found as SearchFound, LongitudinalError, Searches};
use crate::measure::rules::Rules;

impl Findings {
    /// Startability, gradeability A and B and acceleration capability from the searches, on
    /// the roads `rules` ask for.
    pub(super) fn longitudinal(&mut self, l: &Searches, rules: &Rules) {
        self.ended.push(("longitudinal", Ok(())));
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
                Ok(f) if f.at_least => self.bounds.push((
                    id,
                    Found::AtLeast(
                        f.value * k,
                        "the search reached the top of its range: a lower bound".into(),
                    ),
                    how,
                )),
                Ok(f) => self.push(id, f.value * k, format!("{how} ({} runs)", f.runs)),
                Err(e @ LongitudinalError::NoPowertrain(_)) => {
                    self.missed.push((id, e.to_string()));
                }
                Err(LongitudinalError::DidNotComplete { at, reason, time }) => self.failed.push((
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
}
