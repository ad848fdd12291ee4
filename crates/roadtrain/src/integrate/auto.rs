//! The method chosen per run from evidence. Dormand–Prince 5(4) runs while its steps are set
//! by accuracy. When its stiffness test fires (steps held at the stability boundary on 15
//! accepted steps in a row, [`DormandPrince::stiff`]) the run goes on with ROS34PW2; after
//! [`TRIAL`] ROS34PW2 steps the two are compared by simulated time per unit of work, and the
//! run returns to DP5 if that was faster, not to try again for [`COOLDOWN`] DP5 steps.
//!
//! Work is counted, not timed, so the choice — and the run — is deterministic: a
//! right-hand-side evaluation is 1, an LU factorisation of the n × n system n³/20 000 (on the
//! EMS, n = 86, one factorisation was measured at about 12 evaluations of its Magic Formula
//! right-hand side; the rate is set for the cheaper linear-tyre right-hand sides). A run that is never
//! stiff is the DP5 run, bit for bit.

use super::{DormandPrince, OdeSystem, Rosenbrock, StepError, Stepper};

/// ROS34PW2 steps before its work rate is compared with DP5's; the rate is measured over
/// the second half of them (the first half has the start-up's small steps).
pub const TRIAL: usize = 100;
/// DP5 steps after a return from ROS34PW2 before another switch may happen.
pub const COOLDOWN: usize = 500;

/// Where a stretch of one method began: time, work and accepted steps.
#[derive(Debug, Clone, Copy, Default)]
struct Mark {
    t: f64,
    work: f64,
    steps: usize,
}

/// Which method runs, and how far its trial has got.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// DP5; a switch is allowed once `cooldown` more steps are done.
    Explicit { cooldown: usize },
    /// ROS34PW2's first TRIAL/2 steps (its start-up), not measured.
    Warmup,
    /// ROS34PW2's next TRIAL/2 steps, measured against DP5.
    Trial,
    /// ROS34PW2 for the rest of the run.
    Implicit,
}

/// DP5, switching to ROS34PW2 while the run is stiff and that pays.
#[derive(Debug, Clone)]
pub struct Auto {
    /// The explicit method.
    pub dp: DormandPrince,
    /// The linearly implicit one.
    pub ros: Rosenbrock,
    phase: Phase,
    /// DP5's simulated time per unit of work before the switch.
    dp_rate: f64,
    /// Where the current stretch began.
    mark: Mark,
    /// Switches to ROS34PW2 so far.
    pub n_switches: usize,
    /// Returns to DP5 so far.
    pub n_returns: usize,
}

impl Auto {
    /// Both methods for systems of dimension `n` with tolerances `rtol`, `atol` and the
    /// largest step `h_max` \[s\].
    pub fn new(n: usize, rtol: f64, atol: f64, h_max: f64) -> Self {
        let mut dp = DormandPrince::new(n, rtol, atol);
        dp.h_max = h_max;
        dp.detect_stiffness = true;
        let mut ros = Rosenbrock::new(n, rtol, atol);
        ros.h_max = h_max;
        Auto {
            dp,
            ros,
            phase: Phase::Explicit { cooldown: 0 },
            dp_rate: 0.0,
            mark: Mark::default(),
            n_switches: 0,
            n_returns: 0,
        }
    }

    fn implicit(&self) -> bool {
        !matches!(self.phase, Phase::Explicit { .. })
    }

    /// Work done so far (right-hand sides, and factorisations in their equivalent).
    fn work(&self) -> f64 {
        let n = self.dp.y().len() as f64;
        (self.dp.n_rhs() + self.ros.n_rhs()) as f64
            + self.ros.n_factorisations as f64 * n.powi(3) / 20_000.0
    }

    fn steps(&self) -> usize {
        self.dp.n_accepted + self.ros.n_accepted
    }

    fn mark_now(&mut self) {
        self.mark = Mark {
            t: self.t(),
            work: self.work(),
            steps: self.steps(),
        };
    }

    /// Simulated time per unit of work since the mark.
    fn rate(&self) -> f64 {
        (self.t() - self.mark.t) / (self.work() - self.mark.work).max(1.0)
    }

    fn active(&self) -> &dyn Stepper {
        if self.implicit() {
            &self.ros
        } else {
            &self.dp
        }
    }

    /// Moves to the next phase when its condition holds.
    fn advance_phase(&mut self, sys: &mut dyn OdeSystem) {
        let since = self.steps() - self.mark.steps;
        match self.phase {
            Phase::Explicit { cooldown: 0 } if self.dp.stiff() => {
                self.dp_rate = self.rate();
                self.n_switches += 1;
                let (t, h) = (self.dp.t(), self.dp.step_size());
                self.ros.init(sys, t, self.dp.y());
                self.ros.set_step_size(h);
                self.phase = Phase::Warmup;
                self.mark_now();
            }
            Phase::Warmup if since >= TRIAL / 2 => {
                self.phase = Phase::Trial;
                self.mark_now();
            }
            Phase::Trial if since >= TRIAL / 2 => {
                if self.rate() < self.dp_rate {
                    // ROS34PW2 did less simulated time per unit of work than DP5: back.
                    self.n_returns += 1;
                    let (t, h) = (self.ros.t(), self.ros.step_size());
                    self.dp.init(sys, t, self.ros.y());
                    self.dp.set_step_size(h);
                    self.phase = Phase::Explicit { cooldown: COOLDOWN };
                    self.mark_now();
                } else {
                    self.phase = Phase::Implicit;
                }
            }
            _ => {}
        }
    }
}

impl Stepper for Auto {
    fn init(&mut self, sys: &mut dyn OdeSystem, t0: f64, y0: &[f64]) {
        if self.implicit() {
            self.ros.init(sys, t0, y0);
        } else {
            self.dp.init(sys, t0, y0);
        }
        self.mark_now();
    }

    fn step(&mut self, sys: &mut dyn OdeSystem, t_limit: f64) -> Result<(), StepError> {
        self.advance_phase(sys);
        match &mut self.phase {
            Phase::Explicit { cooldown } => {
                *cooldown = cooldown.saturating_sub(1);
                self.dp.step(sys, t_limit)
            }
            _ => self.ros.step(sys, t_limit),
        }
    }

    fn t(&self) -> f64 {
        self.active().t()
    }

    fn t_prev(&self) -> f64 {
        self.active().t_prev()
    }

    fn y(&self) -> &[f64] {
        if self.implicit() {
            self.ros.y()
        } else {
            self.dp.y()
        }
    }

    fn dense(&self, t: f64, out: &mut [f64]) {
        self.active().dense(t, out)
    }

    fn n_rhs(&self) -> usize {
        self.dp.n_rhs() + self.ros.n_rhs()
    }

    fn restart(&mut self, sys: &mut dyn OdeSystem) {
        if self.implicit() {
            self.ros.restart(sys)
        } else {
            self.dp.restart(sys)
        }
    }

    fn step_size(&self) -> f64 {
        self.active().step_size()
    }

    fn set_step_size(&mut self, h: f64) {
        if self.implicit() {
            self.ros.set_step_size(h)
        } else {
            self.dp.set_step_size(h)
        }
    }

    fn regime(&self) -> u8 {
        match self.phase {
            Phase::Explicit { .. } => 0,
            Phase::Warmup => 1,
            Phase::Trial => 2,
            Phase::Implicit => 3,
        }
    }

    fn set_regime(&mut self, regime: u8) {
        self.phase = match regime {
            1 => Phase::Warmup,
            2 => Phase::Trial,
            3 => Phase::Implicit,
            _ => Phase::Explicit { cooldown: 0 },
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Pendulum;
    impl OdeSystem for Pendulum {
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = y[1];
            dydt[1] = -libm::sin(y[0]);
        }
    }

    /// Van der Pol with μ = 1000 (stiff on its slow branches).
    struct VanDerPol;
    impl OdeSystem for VanDerPol {
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = y[1];
            dydt[1] = 1000.0 * (1.0 - y[0] * y[0]) * y[1] - y[0];
        }
    }

    fn run(s: &mut dyn Stepper, sys: &mut dyn OdeSystem, y0: &[f64], t_end: f64) -> Vec<f64> {
        s.init(sys, 0.0, y0);
        let mut out = Vec::new();
        while s.t() < t_end {
            s.step(sys, t_end).unwrap();
            out.push(s.t());
            out.extend_from_slice(s.y());
        }
        out
    }

    #[test]
    fn a_run_that_is_never_stiff_is_the_dp5_run_bit_for_bit() {
        let mut auto = Auto::new(2, 1e-8, 1e-10, f64::INFINITY);
        let mut dp = DormandPrince::new(2, 1e-8, 1e-10);
        let a = run(&mut auto, &mut Pendulum, &[1.0, 0.0], 30.0);
        let b = run(&mut dp, &mut Pendulum, &[1.0, 0.0], 30.0);
        assert_eq!(a, b);
        assert_eq!(auto.n_switches, 0);
    }

    #[test]
    fn a_stiff_run_switches_and_costs_less_than_dp5() {
        let mut auto = Auto::new(2, 1e-6, 1e-6, f64::INFINITY);
        let mut dp = DormandPrince::new(2, 1e-6, 1e-6);
        let a = run(&mut auto, &mut VanDerPol, &[2.0, 0.0], 1000.0);
        let b = run(&mut dp, &mut VanDerPol, &[2.0, 0.0], 1000.0);
        assert!(auto.n_switches >= 1);
        assert!(
            auto.n_rhs() * 10 < dp.n_rhs(),
            "{} vs {}",
            auto.n_rhs(),
            dp.n_rhs()
        );
        let (ya, yb) = (&a[a.len() - 2..], &b[b.len() - 2..]);
        assert!((ya[0] - yb[0]).abs() < 1e-3, "{ya:?} vs {yb:?}");
    }
}
