//! Limits: the Australian PBS levels 1–4 and the EU ring (`docs/standards.md`). The NTC rules'
//! own tables could not be read; the PBS thresholds agree with a secondary source, a PBS
//! assessment post-processor that cites the rules' clauses, except the semitrailer frontal
//! swings; [`source`] says where each limit stands.

/// How a measure is judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limit {
    /// PBS levels 1–4: the value must not exceed the level's threshold (lower is better).
    LevelsAtMost([f64; 4]),
    /// PBS levels 1–4: the value must reach the level's threshold (higher is better).
    LevelsAtLeast([f64; 4]),
    /// One threshold the value must not exceed.
    AtMost(f64),
    /// One threshold the value must reach.
    AtLeast(f64),
}

/// A judged value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// The limit applied (for levels: the best level met, or level 4's if none).
    pub limit: Option<f64>,
    /// Best PBS level met (1 … 4), for level-graded measures.
    pub level: Option<u8>,
    /// Whether the value meets the limit.
    pub pass: Option<bool>,
}

impl Limit {
    /// The same limit with every threshold multiplied by `k` (another unit: fraction to
    /// percent, m/s to km/h).
    pub fn scaled(self, k: f64) -> Limit {
        match self {
            Limit::LevelsAtMost(t) => Limit::LevelsAtMost(t.map(|x| x * k)),
            Limit::LevelsAtLeast(t) => Limit::LevelsAtLeast(t.map(|x| x * k)),
            Limit::AtMost(x) => Limit::AtMost(x * k),
            Limit::AtLeast(x) => Limit::AtLeast(x * k),
        }
    }

    /// The verdict on `value`: for levels, the best level met and a pass when any is.
    pub fn judge(&self, value: f64) -> Verdict {
        self.judge_at(value, None)
    }

    /// The verdict on `value` for an assessor aiming at PBS level `aim` (1–4): a level-graded
    /// measure passes when it meets that level's threshold, which is the limit reported; the
    /// best level met is reported either way. Single thresholds ignore the aim.
    pub fn judge_at(&self, value: f64, aim: Option<u8>) -> Verdict {
        let levels = match *self {
            Limit::LevelsAtMost(t) => Some((t, true)),
            Limit::LevelsAtLeast(t) => Some((t, false)),
            _ => None,
        };
        if let Some((t, at_most)) = levels {
            let meets = |x: f64| if at_most { value <= x } else { value >= x };
            let level = t.iter().position(|&x| meets(x)).map(|k| k as u8 + 1);
            // Aiming at a level: its threshold; otherwise the best level met (level 4's if none).
            let threshold = match (aim, level) {
                (Some(l), _) => t[(l.clamp(1, 4) - 1) as usize],
                (None, Some(k)) => t[k as usize - 1],
                (None, None) => t[3],
            };
            return Verdict {
                limit: Some(threshold),
                level,
                pass: Some(meets(threshold)),
            };
        }
        match *self {
            Limit::LevelsAtMost(_) | Limit::LevelsAtLeast(_) => unreachable!("judged above"),
            Limit::AtMost(l) => Verdict {
                limit: Some(l),
                level: None,
                pass: Some(value <= l),
            },
            Limit::AtLeast(l) => Verdict {
                limit: Some(l),
                level: None,
                pass: Some(value >= l),
            },
        }
    }
}

/// PBS low-speed swept path, levels 1–4 \[m\] .
pub const LSSP: Limit = Limit::LevelsAtMost([7.4, 8.7, 10.6, 13.7]);
/// PBS frontal swing of a prime mover (truck) \[m\] .
pub const FRONTAL_SWING: Limit = Limit::AtMost(0.7);
/// PBS frontal swing of a semitrailer: maximum of difference \[m\] .
pub const FRONTAL_SWING_MOD: Limit = Limit::AtMost(0.4);
/// PBS frontal swing of a semitrailer: difference of maxima \[m\] .
pub const FRONTAL_SWING_DOM: Limit = Limit::AtMost(0.2);
/// PBS tail swing, levels 1–4 \[m\] .
pub const TAIL_SWING: Limit = Limit::LevelsAtMost([0.30, 0.35, 0.35, 0.50]);
/// PBS steer-tyre friction demand \[-\] .
pub const STEER_TYRE_FRICTION: Limit = Limit::AtMost(0.80);
/// PBS static rollover threshold \[g\] .
pub const SRT: Limit = Limit::AtLeast(0.35);
/// PBS rearward amplification: ≤ 5.7 × SRT of the rearmost roll-coupled unit (in g), rounded
/// down to 0.01 as the secondary source applies it.
pub fn rearward_amplification(srt_g: f64) -> Limit {
    // The tiny offset keeps an exact product such as 5.7 × 0.4 = 2.28 from rounding to 2.27.
    Limit::AtMost(((5.7 * srt_g * 100.0) + 1e-9).floor() / 100.0)
}
/// PBS high-speed transient off-tracking, levels 1–4 \[m\] .
pub const HSTO: Limit = Limit::LevelsAtMost([0.6, 0.8, 1.0, 1.2]);
/// PBS tracking ability on a straight path, levels 1–4 \[m\] (level 4 at 90 km/h, the
/// others at 100 km/h).
pub const TASP: Limit = Limit::LevelsAtMost([2.9, 3.0, 3.1, 3.3]);
/// PBS yaw damping coefficient \[-\] .
pub const YAW_DAMPING: Limit = Limit::AtLeast(0.15);
/// EU ring: inner radius \[m\] (97/27/EC).
pub const EU_INNER_RADIUS: Limit = Limit::AtLeast(5.30);
/// EU ring: outer radius \[m\] (97/27/EC).
pub const EU_OUTER_RADIUS: Limit = Limit::AtMost(12.50);
/// PBS startability: the grade it starts on, per level \[-\] (15 / 12 / 10 / 5 %).
pub const STARTABILITY: Limit = Limit::LevelsAtLeast([0.15, 0.12, 0.10, 0.05]);
/// PBS gradeability A: the grade on which it keeps moving, per level \[-\] (20 / 15 / 12 /
/// 10 %; level 4 as the secondary source gives it, where a remembered 8 % differs).
pub const GRADEABILITY_A: Limit = Limit::LevelsAtLeast([0.20, 0.15, 0.12, 0.10]);
/// PBS gradeability B: the speed held on 1 %, per level \[m/s\] (80 / 70 / 70 / 60 km/h).
pub const GRADEABILITY_B: Limit =
    Limit::LevelsAtLeast([80.0 / 3.6, 70.0 / 3.6, 70.0 / 3.6, 60.0 / 3.6]);
/// PBS acceleration capability: the time to cover 100 m from rest, per level \[s\].
pub const ACCELERATION_CAPABILITY: Limit = Limit::LevelsAtMost([20.0, 23.0, 26.0, 29.0]);
/// EU ring: the annulus between the two circles, 12.50 − 5.30 m \[m\].
pub const EU_ANNULUS: Limit = Limit::AtMost(7.20);
/// EU ring: swing-out beyond the entry tangent \[m\] (StVZO §32d; the same in EU 1230/2012 ).
pub const EU_TAIL_SWING: Limit = Limit::AtMost(0.80);

/// Where a limit's value stands (`docs/standards.md`, "Sources").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitSource {
    /// Read in the regulation itself (the EU ring: 96/53/EC Annex I 1.5, 97/27/EC Annex I 7.6.1).
    Primary,
    /// The rules' tables could not be read, but a public assessor's tool that cites them gives
    /// the same value (the PBS thresholds).
    Secondary,
    /// No source read agrees (the semitrailer MoD/DoM; the EU 0.80 m swing-out for lorries).
    ToBeConfirmed,
}

impl LimitSource {
    /// In words, for reports and summary.json.
    pub fn words(self) -> &'static str {
        match self {
            LimitSource::Primary => "primary source",
            LimitSource::Secondary => "secondary source",
            LimitSource::ToBeConfirmed => "to be confirmed",
        }
    }
}

/// Where the limit of measure `id` stands.
pub fn source(id: &str) -> LimitSource {
    match id {
        "eu_ring_inner_radius" | "eu_ring_outer_radius" | "eu_ring_annulus" => LimitSource::Primary,
        "frontal_swing_mod" | "frontal_swing_dom" | "eu_tail_swing" => LimitSource::ToBeConfirmed,
        _ => LimitSource::Secondary,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Floors and ceilings are graded alike: the best level met, its threshold; none met is a
    /// fail against level 4's; aiming at a level judges against that level's.
    #[test]
    fn levels_grade_floors_and_ceilings() {
        let v = STARTABILITY.judge(0.11);
        assert_eq!(
            (v.level, v.limit, v.pass),
            (Some(3), Some(0.10), Some(true))
        );
        let v = STARTABILITY.judge(0.04);
        assert_eq!((v.level, v.limit, v.pass), (None, Some(0.05), Some(false)));
        let v = STARTABILITY.judge_at(0.11, Some(2));
        assert_eq!(
            (v.level, v.limit, v.pass),
            (Some(3), Some(0.12), Some(false))
        );
        let v = ACCELERATION_CAPABILITY.judge(19.8);
        assert_eq!(
            (v.level, v.limit, v.pass),
            (Some(1), Some(20.0), Some(true))
        );
        let v = HSTO.judge_at(0.7, Some(1));
        assert_eq!(
            (v.level, v.limit, v.pass),
            (Some(2), Some(0.6), Some(false))
        );
    }
}
