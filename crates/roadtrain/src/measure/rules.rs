//! Rule sets: which limits judge the measures, and how their manoeuvres are run
//! (`docs/standards.md`, "Rule sets").
//!
//! - `pbs`: the Australian PBS levels 1–4 (NTC 2008, thresholds from a secondary source);
//!   optionally aimed at one level.
//! - `nordic-draft`: the Swedish draft "typical requirements" of the FFI project *Performance
//!   Based Standards for High Capacity Transports in Sweden* as OpenPBS publishes them: LSSP
//!   < 8.5 m with the first unit's body edge on the 12.5 m path, HSTO < 0.8 m and yaw-rate RA
//!   < 2.4 in the ISO 14791 lane change at 80 km/h, SRT > 3.5 m/s², startability > 12 % on a
//!   road of μ = 0.35, gradeability B: 70 km/h held on 1 %.
//! - `eu`: the EU turning circle (96/53/EC, 97/27/EC) and the swing-out.
//!
//! Every rule set runs the same manoeuvres and reports every measure; a measure the set has
//! no limit for is shown without a verdict ("informative").

use super::levels::{self, Limit, LimitSource};
use crate::loads::GRAVITY;

/// A set of rules to judge an assessment by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RuleSet {
    /// Australian PBS, levels 1–4.
    #[default]
    Pbs,
    /// The Swedish draft requirements (OpenPBS).
    NordicDraft,
    /// The EU turning circle and swing-out.
    Eu,
}

impl RuleSet {
    /// Every rule set, in the order the CLI lists them.
    pub const ALL: [RuleSet; 3] = [RuleSet::Pbs, RuleSet::NordicDraft, RuleSet::Eu];

    /// Its name on the command line and in summary.json.
    pub fn name(self) -> &'static str {
        match self {
            RuleSet::Pbs => "pbs",
            RuleSet::NordicDraft => "nordic-draft",
            RuleSet::Eu => "eu",
        }
    }

    /// The rule set of `name`.
    pub fn parse(name: &str) -> Option<RuleSet> {
        RuleSet::ALL.into_iter().find(|r| r.name() == name)
    }

    /// In words, for reports.
    pub fn title(self) -> &'static str {
        match self {
            RuleSet::Pbs => "Australian PBS (NTC 2008), levels 1–4",
            RuleSet::NordicDraft => {
                "Swedish draft PBS requirements (FFI HCT project, as published by OpenPBS)"
            }
            RuleSet::Eu => "EU turning circle (96/53/EC, 97/27/EC) and swing-out",
        }
    }
}

/// The rules an assessment is judged by: the set and, for PBS, the level aimed at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rules {
    /// The rule set.
    pub set: RuleSet,
    /// The PBS level (1–4) the assessor aims at; `None`: the best level each measure meets.
    pub level: Option<u8>,
}

/// Swedish draft LSSP \[m\].
pub const NORDIC_LSSP: Limit = Limit::AtMost(8.5);
/// Swedish draft HSTO in the ISO 14791 lane change \[m\].
pub const NORDIC_HSTO: Limit = Limit::AtMost(0.8);
/// Swedish draft yaw-rate rearward amplification \[-\].
pub const NORDIC_RA_YAW: Limit = Limit::AtMost(2.4);
/// Swedish draft SRT: 3.5 m/s², in g.
pub const NORDIC_SRT: Limit = Limit::AtLeast(3.5 / GRAVITY);
/// Swedish draft startability \[%\], on a road of [`NORDIC_STARTABILITY_FRICTION`].
pub const NORDIC_STARTABILITY: Limit = Limit::AtLeast(12.0);
/// The Swedish draft's road for startability: the drive tyres' peak friction \[-\].
pub const NORDIC_STARTABILITY_FRICTION: f64 = 0.35;
/// Swedish draft gradeability: the speed held on 1 % \[km/h\].
pub const NORDIC_GRADEABILITY_B: Limit = Limit::AtLeast(70.0);

impl Rules {
    /// Rules of `set` aimed at `level`; a level needs the PBS set and must be 1–4.
    pub fn new(set: RuleSet, level: Option<u8>) -> Result<Rules, String> {
        match level {
            Some(l) if !(1..=4).contains(&l) => {
                Err(format!("--level {l}: PBS levels are 1, 2, 3 and 4"))
            }
            Some(l) if set != RuleSet::Pbs => Err(format!(
                "--level {l}: levels belong to the `pbs` rules, not to `{}`",
                set.name()
            )),
            _ => Ok(Rules { set, level }),
        }
    }

    /// The limit of measure `id` under these rules, with `srt_g` the combination's SRT in g
    /// (rearward amplification's PBS limit depends on it); `None`: informative.
    pub fn limit(&self, id: &str, srt_g: Option<f64>) -> Option<Limit> {
        match self.set {
            RuleSet::Pbs => match id {
                "lssp" => Some(levels::LSSP),
                "frontal_swing" => Some(levels::FRONTAL_SWING),
                "frontal_swing_mod" => Some(levels::FRONTAL_SWING_MOD),
                "frontal_swing_dom" => Some(levels::FRONTAL_SWING_DOM),
                "tail_swing" => Some(levels::TAIL_SWING),
                "steer_tyre_friction_demand" => Some(levels::STEER_TYRE_FRICTION),
                "srt" => Some(levels::SRT),
                "rearward_amplification" => srt_g.map(levels::rearward_amplification),
                "hsto" => Some(levels::HSTO),
                "yaw_damping" => Some(levels::YAW_DAMPING),
                "tasp" => Some(levels::TASP),
                // The assessment reports grades in percent and speeds in km/h.
                "startability" => Some(levels::STARTABILITY.scaled(100.0)),
                "gradeability_a" => Some(levels::GRADEABILITY_A.scaled(100.0)),
                "gradeability_b" => Some(levels::GRADEABILITY_B.scaled(3.6)),
                "acceleration_capability" => Some(levels::ACCELERATION_CAPABILITY),
                _ => None,
            },
            RuleSet::NordicDraft => match id {
                "lssp" => Some(NORDIC_LSSP),
                "hsto_iso" => Some(NORDIC_HSTO),
                "rearward_amplification_yaw_iso" => Some(NORDIC_RA_YAW),
                "srt" => Some(NORDIC_SRT),
                "startability" => Some(NORDIC_STARTABILITY),
                "gradeability_b" => Some(NORDIC_GRADEABILITY_B),
                _ => None,
            },
            RuleSet::Eu => match id {
                "eu_ring_inner_radius" => Some(levels::EU_INNER_RADIUS),
                "eu_ring_outer_radius" => Some(levels::EU_OUTER_RADIUS),
                "eu_ring_annulus" => Some(levels::EU_ANNULUS),
                "eu_tail_swing" => Some(levels::EU_TAIL_SWING),
                _ => None,
            },
        }
    }

    /// Where the limit of `id` stands under these rules.
    pub fn source(&self, id: &str) -> LimitSource {
        match self.set {
            RuleSet::Pbs | RuleSet::Eu => levels::source(id),
            // OpenPBS publishes the draft itself: a secondary source for every value.
            RuleSet::NordicDraft => LimitSource::Secondary,
        }
    }

    /// The drive tyres' peak friction the rules put the startability search on, if they name
    /// a road (otherwise it runs on the assessment's friction scale) \[-\].
    pub fn startability_friction(&self) -> Option<f64> {
        match self.set {
            RuleSet::NordicDraft => Some(NORDIC_STARTABILITY_FRICTION),
            _ => None,
        }
    }

    /// The parameters the rules set on manoeuvre `name` (before the user's own settings).
    pub fn manoeuvre_settings(&self, name: &str) -> Vec<(String, f64)> {
        match (self.set, name) {
            // The draft puts the first unit's body edge, not the steer tyre, on the 12.5 m path.
            (RuleSet::NordicDraft, "pbs-low-speed-turn") => vec![("guide_body".into(), 1.0)],
            // Level 4's TASP is driven at 90 km/h, the other levels' at 100 km/h.
            (RuleSet::Pbs, "tasp") if self.level == Some(4) => vec![("speed_kmh".into(), 90.0)],
            _ => Vec::new(),
        }
    }

    /// The verdict on `value` under `limit`, at the level aimed at.
    pub fn judge(&self, limit: Limit, value: f64) -> levels::Verdict {
        limit.judge_at(value, self.level)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_belong_to_pbs_and_run_from_one_to_four() {
        assert!(Rules::new(RuleSet::Pbs, Some(2)).is_ok());
        assert!(Rules::new(RuleSet::Pbs, Some(5)).is_err());
        assert!(Rules::new(RuleSet::Pbs, Some(0)).is_err());
        assert!(Rules::new(RuleSet::Eu, Some(1)).is_err());
        for r in RuleSet::ALL {
            assert_eq!(RuleSet::parse(r.name()), Some(r));
        }
    }

    #[test]
    fn each_set_judges_its_own_measures() {
        let pbs = Rules::default();
        let nordic = Rules::new(RuleSet::NordicDraft, None).unwrap();
        let eu = Rules::new(RuleSet::Eu, None).unwrap();
        assert_eq!(pbs.limit("lssp", None), Some(levels::LSSP));
        assert_eq!(nordic.limit("lssp", None), Some(Limit::AtMost(8.5)));
        assert_eq!(eu.limit("lssp", None), None);
        assert_eq!(pbs.limit("eu_ring_inner_radius", None), None);
        assert_eq!(
            eu.limit("eu_ring_inner_radius", None),
            Some(levels::EU_INNER_RADIUS)
        );
        assert_eq!(
            pbs.limit("rearward_amplification", Some(0.4)),
            Some(Limit::AtMost(2.28))
        );
        assert_eq!(nordic.limit("rearward_amplification", Some(0.4)), None);
        assert_eq!(
            nordic.limit("rearward_amplification_yaw_iso", None),
            Some(Limit::AtMost(2.4))
        );
    }

    #[test]
    fn a_level_aimed_at_is_the_threshold_that_judges() {
        // LSSP 9.0 m meets level 3 (10.6 m), not level 2 (8.7 m).
        let best = Rules::default().judge(levels::LSSP, 9.0);
        assert_eq!(
            (best.level, best.pass, best.limit),
            (Some(3), Some(true), Some(10.6))
        );
        let l2 = Rules::new(RuleSet::Pbs, Some(2))
            .unwrap()
            .judge(levels::LSSP, 9.0);
        assert_eq!(
            (l2.level, l2.pass, l2.limit),
            (Some(3), Some(false), Some(8.7))
        );
        let l4 = Rules::new(RuleSet::Pbs, Some(4))
            .unwrap()
            .judge(levels::LSSP, 9.0);
        assert_eq!(
            (l4.level, l4.pass, l4.limit),
            (Some(3), Some(true), Some(13.7))
        );
        // A single threshold is the same at every level.
        // Level 4's TASP runs at 90 km/h; the others' (and no aim) at the manoeuvre's 100.
        let l4_tasp = Rules::new(RuleSet::Pbs, Some(4)).unwrap();
        assert_eq!(
            l4_tasp.manoeuvre_settings("tasp"),
            vec![("speed_kmh".to_string(), 90.0)]
        );
        assert!(Rules::default().manoeuvre_settings("tasp").is_empty());
        let srt = Rules::new(RuleSet::Pbs, Some(1))
            .unwrap()
            .judge(levels::SRT, 0.34);
        assert_eq!(srt.pass, Some(false));
    }
}
