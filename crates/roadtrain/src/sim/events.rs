//! The event functions of a run: articulation limits, the stop speed and wheel lift.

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
}

impl Events {
    pub(super) fn count(&self) -> usize {
        self.n + 2 * self.n_axles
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
        which >= self.n
    }

    /// Axle and side of a wheel-lift event function.
    pub(super) fn lift(&self, which: usize) -> (usize, &'static str) {
        let k = which - self.n;
        (k / 2, if k.is_multiple_of(2) { "left" } else { "right" })
    }
}
