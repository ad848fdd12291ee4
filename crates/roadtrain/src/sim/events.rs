//! The event functions of a run: articulation limits, the stop speed, wheel lift and, with
//! dynamic roll, rollover.

use crate::chain::MAX_UNITS;

/// The event functions of a run, positive while nothing has happened: one per hinge
/// (articulation limit), the stop speed, and two per axle (wheel lift on the left / right)
/// with lagged loads.
pub(super) struct Events {
    pub(super) n: usize,
    pub(super) n_axles: usize,
    pub(super) load: usize,
    pub(super) transfer: usize,
    /// Per hinge: the articulation limit (the run's, or the hinge's own if tighter) \[rad\].
    pub(super) limits: [f64; MAX_UNITS],
    pub(super) stop_speed: f64,
    /// Direction of travel (±1): the run stops when the speed that way falls below the stop
    /// speed.
    pub(super) direction: f64,
    /// The speed controller asks for the other direction: no stop while it does (the run
    /// goes through zero instead).
    pub(super) turning_back: bool,
    /// The speed program changes direction during the run: it never stops at the stop speed.
    pub(super) through_zero: bool,
    /// The stop event is armed once the speed along the direction of travel has exceeded the
    /// stop speed (at the start, or since the last direction change): a combination that
    /// starts at rest, or has just turned round, is not stopped.
    pub(super) armed: bool,
    /// Dynamic roll: per roll-coupled group its axles but the steer axles, then every body's
    /// roll-angle limit (`None`: quasi-static roll, no rollover events).
    pub(super) rollover: Option<Rollover>,
}

/// The rollover event functions (dynamic roll, `roll.rs`): two per roll-coupled group (every
/// axle but the steer axles lifted on the left / right side: max_k (N_k/2 ∓ Δ_k) ≤ 0), then
/// one per roll body (|φ_b| reaches the limit).
pub(super) struct Rollover {
    /// Per group, its axles that count (the global axle indices; none: the group cannot
    /// roll over this way).
    pub(super) groups: Vec<Vec<usize>>,
    /// Where the bodies' roll angles start in the state (every second entry).
    pub(super) roll: usize,
    pub(super) bodies: usize,
    /// The roll-angle limit \[rad\].
    pub(super) limit: f64,
}

impl Events {
    pub(super) fn count(&self) -> usize {
        self.n
            + 2 * self.n_axles
            + self
                .rollover
                .as_ref()
                .map_or(0, |r| 2 * r.groups.len() + r.bodies)
    }

    /// A rollover event (`which` past the wheel lifts): the group and side, or the body.
    pub(super) fn rollover(&self, which: usize) -> Option<RolloverKind> {
        let r = self.rollover.as_ref()?;
        let k = which.checked_sub(self.n + 2 * self.n_axles)?;
        Some(if k < 2 * r.groups.len() {
            RolloverKind::Lift {
                group: k / 2,
                side: if k.is_multiple_of(2) { "left" } else { "right" },
            }
        } else {
            RolloverKind::Angle {
                body: k - 2 * r.groups.len(),
                limit: r.limit,
            }
        })
    }

    pub(super) fn value(&self, y: &[f64], which: usize) -> f64 {
        let n = self.n;
        if which < n - 1 {
            self.limits[which] - y[3 + which].abs()
        } else if which == n - 1 {
            if self.turning_back || self.through_zero || !self.armed {
                1.0
            } else {
                self.direction * y[n + 2] - self.stop_speed
            }
        } else if let Some(kind) = self.rollover(which) {
            let r = self.rollover.as_ref().expect("a rollover event");
            match kind {
                RolloverKind::Lift { group, side } => {
                    let sign = if side == "left" { -1.0 } else { 1.0 };
                    if r.groups[group].is_empty() {
                        return 1.0;
                    }
                    r.groups[group]
                        .iter()
                        .map(|&k| 0.5 * y[self.load + k].max(0.0) + sign * y[self.transfer + k])
                        .fold(f64::NEG_INFINITY, f64::max)
                }
                RolloverKind::Angle { body, limit } => limit - y[r.roll + 2 * body].abs(),
            }
        } else {
            let (k, side) = self.lift(which);
            let left = side == "left";
            let (half, d) = (0.5 * y[self.load + k], y[self.transfer + k]);
            if left {
                half - d
            } else {
                half + d
            }
        }
    }

    pub(super) fn is_wheel_lift(&self, which: usize) -> bool {
        which >= self.n && which < self.n + 2 * self.n_axles
    }

    /// Axle and side of a wheel-lift event function.
    pub(super) fn lift(&self, which: usize) -> (usize, &'static str) {
        let k = which - self.n;
        (k / 2, if k.is_multiple_of(2) { "left" } else { "right" })
    }
}

/// What a rollover event watches.
#[derive(Debug, Clone, Copy)]
pub(super) enum RolloverKind {
    /// Every counted axle of `group` lifted its wheels on `side`.
    Lift { group: usize, side: &'static str },
    /// Body `body`'s roll angle reached `limit` \[rad\].
    Angle { body: usize, limit: f64 },
}
