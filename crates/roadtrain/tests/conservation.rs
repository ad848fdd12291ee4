//! Free coasting of the seed chain with every tyre force off (crates/roadtrain/tests/data/eom-fixtures.json): kinetic
//! energy, world linear momentum and angular momentum about the world origin are conserved;
//! RK4 converges at 4th order; our Dormand–Prince agrees with the `differential-equations`
//! crate's DOPRI5 and with the fixture's DOP853 end state.

use differential_equations::prelude::*;
use roadtrain::chain::{Motion, Pose, MAX_DOF, MAX_UNITS};
use roadtrain::dynamics::{Dynamics, UnitLoad};
use roadtrain::integrate::{DormandPrince, OdeSystem, Rk4, Rosenbrock, Stepper};
use roadtrain::vehicle::presets;
use serde_json::Value;

const N: usize = 3;
const LEN: usize = 2 * N + 4;

/// y = (x, y, ϑ0, φ1, φ2, v0, u0, ω0, φ̇1, φ̇2) with no applied force.
struct FreeChain {
    dynamics: Dynamics,
}

fn blank_pose() -> (Pose, Motion) {
    (Pose::default(), Motion::default())
}

impl FreeChain {
    fn new() -> Self {
        let c = presets::load("seed-fixture").unwrap().unwrap();
        FreeChain {
            dynamics: Dynamics::of(&c),
        }
    }

    fn eval(&self, y: &[f64], d: &mut [f64]) {
        let dynamics = &self.dynamics;
        let (mut pose, mut motion) = blank_pose();
        let s = &y[N + 2..];
        dynamics.chain().pose(&y[3..N + 2], &mut pose);
        dynamics.chain().motion(&pose, s, &mut motion);
        let q = [0.0; MAX_DOF];
        let mut sdot = [0.0; MAX_DOF];
        let loads = [UnitLoad::default(); MAX_UNITS];
        let mut qv = q;
        dynamics.generalised_forces(&pose, &loads, &mut qv);
        dynamics
            .accelerations(&pose, s, &motion, &qv, &mut sdot)
            .unwrap();
        let (sn, cs) = libm::sincos(y[2]);
        d[0] = s[0] * cs - s[1] * sn;
        d[1] = s[0] * sn + s[1] * cs;
        d[2] = s[2];
        d[3..N + 2].copy_from_slice(&s[3..]);
        d[N + 2..].copy_from_slice(&sdot[..N + 2]);
    }

    /// (T, P_x, P_y, H) in the world frame.
    fn invariants(&self, y: &[f64]) -> [f64; 4] {
        let dynamics = &self.dynamics;
        let (mut pose, mut motion) = blank_pose();
        dynamics.chain().pose(&y[3..N + 2], &mut pose);
        dynamics.chain().motion(&pose, &y[N + 2..], &mut motion);
        let (sn, cs) = libm::sincos(y[2]);
        let world = |v: [f64; 2]| [cs * v[0] - sn * v[1], sn * v[0] + cs * v[1]];
        let (mut px, mut py, mut h) = (0.0, 0.0, 0.0);
        for i in 0..N {
            let m = dynamics.mass(i);
            let r = world(pose.com[i]);
            let r = [y[0] + r[0], y[1] + r[1]];
            let v = world(motion.com_velocity[i]);
            px += m * v[0];
            py += m * v[1];
            h += m * (r[0] * v[1] - r[1] * v[0]) + dynamics.yaw_inertia(i) * motion.yaw_rate[i];
        }
        [dynamics.kinetic_energy(&motion), px, py, h]
    }
}

impl OdeSystem for FreeChain {
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        self.eval(y, d);
    }
}

impl ODE<f64, [f64; LEN]> for FreeChain {
    fn diff(&self, _t: f64, y: &[f64; LEN], d: &mut [f64; LEN]) {
        self.eval(y, d);
    }
}

fn fixture() -> Value {
    let v: Value = serde_json::from_str(include_str!("data/eom-fixtures.json")).unwrap();
    v["energy_momentum_check"].clone()
}

fn state(v: &Value) -> [f64; LEN] {
    let g = |k: &str| v[k].as_f64().unwrap();
    [
        g("x"),
        g("y"),
        g("theta0"),
        g("phi1"),
        g("phi2"),
        g("v0"),
        g("u0"),
        g("omega0"),
        g("phidot1"),
        g("phidot2"),
    ]
}

fn run(
    stepper: &mut dyn Stepper,
    sys: &mut FreeChain,
    y0: &[f64],
    end: f64,
    mut each: impl FnMut(&[f64]),
) -> Vec<f64> {
    stepper.init(sys, 0.0, y0);
    while stepper.t() < end {
        stepper.step(sys, end).unwrap();
        each(stepper.y());
    }
    stepper.y().to_vec()
}

fn rel_drift(sys: &FreeChain, y0: &[f64], y: &[f64]) -> [f64; 3] {
    let a = sys.invariants(y0);
    let b = sys.invariants(y);
    let p0 = libm::hypot(a[1], a[2]);
    [
        ((b[0] - a[0]) / a[0]).abs(),
        libm::hypot(b[1] - a[1], b[2] - a[2]) / p0,
        ((b[3] - a[3]) / a[3]).abs(),
    ]
}

#[test]
fn free_coasting_conserves_energy_and_momenta() {
    let fx = fixture();
    let y0 = state(&fx["initial_state"]);
    let mut sys = FreeChain::new();
    let mut dp = DormandPrince::new(LEN, 1e-12, 1e-12);
    let mut worst = [0.0f64; 3];
    let yf = run(&mut dp, &mut sys, &y0, 20.0, |y| {
        let d = rel_drift(&FreeChain::new(), &y0, y);
        for k in 0..3 {
            worst[k] = worst[k].max(d[k]);
        }
    });
    eprintln!(
        "free coasting 20 s, DP5 1e-12: max rel drift T {:.2e}, P {:.2e}, H {:.2e}",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] < 1e-9, "energy drift {:.2e}", worst[0]);
    assert!(worst[1] < 1e-9, "linear momentum drift {:.2e}", worst[1]);
    assert!(worst[2] < 1e-9, "angular momentum drift {:.2e}", worst[2]);

    // The fixture's DOP853 end state (the articulation swings through ±0.68 rad on the way).
    let want = state(&fx["runs"][0]["final_state"]);
    let dev = (0..LEN)
        .map(|k| (yf[k] - want[k]).abs() / (1.0 + want[k].abs()))
        .fold(0.0, f64::max);
    eprintln!("end state vs fixture DOP853: max scaled difference {dev:.2e}");
    for k in 0..LEN {
        assert!(
            (yf[k] - want[k]).abs() < 1e-6 * (1.0 + want[k].abs()),
            "final state {k}: {} vs {}",
            yf[k],
            want[k]
        );
    }
}

#[test]
fn rk4_converges_at_fourth_order() {
    let fx = fixture();
    let y0 = state(&fx["initial_state"]);
    let mut sys = FreeChain::new();
    let reference = run(
        &mut DormandPrince::new(LEN, 1e-13, 1e-13),
        &mut sys,
        &y0,
        5.0,
        |_| {},
    );
    let err = |h: f64, sys: &mut FreeChain| {
        let y = run(&mut Rk4::new(LEN, h), sys, &y0, 5.0, |_| {});
        (3..LEN)
            .map(|k| (y[k] - reference[k]).abs())
            .fold(0.0, f64::max)
    };
    let e1 = err(0.01, &mut sys);
    let e2 = err(0.005, &mut sys);
    let ratio = e1 / e2;
    eprintln!("RK4 free coasting 5 s: error {e1:.2e} (10 ms) / {e2:.2e} (5 ms), ratio {ratio:.2}");
    assert!(
        (13.0..19.0).contains(&ratio),
        "halving dt cut the error {ratio:.2}× (want ≈16)"
    );
    // And RK4 at 1 ms conserves energy to the fixture's level.
    let y = run(&mut Rk4::new(LEN, 0.001), &mut sys, &y0, 20.0, |_| {});
    assert!(rel_drift(&sys, &y0, &y)[0] < 1e-10);
}

#[test]
fn rosenbrock_conserves_energy_and_converges_at_third_order() {
    // The free chain is no stiff problem, but it tests the implicit method's bookkeeping on
    // the full nonlinear multibody equations: a tight tolerance keeps the kinetic energy and
    // both momenta, and halving a fixed step divides the error by about 2³.
    let fx = fixture();
    let y0 = state(&fx["initial_state"]);
    let mut sys = FreeChain::new();
    let mut ros = Rosenbrock::new(LEN, 1e-10, 1e-12);
    let mut worst = [0.0f64; 3];
    run(&mut ros, &mut sys, &y0, 20.0, |y| {
        let d = rel_drift(&FreeChain::new(), &y0, y);
        for k in 0..3 {
            worst[k] = worst[k].max(d[k]);
        }
    });
    eprintln!(
        "free coasting 20 s, ROS34PW2 1e-10: max rel drift T {:.2e}, P {:.2e}, H {:.2e}; {} steps",
        worst[0], worst[1], worst[2], ros.n_accepted
    );
    assert!(worst.iter().all(|&d| d < 1e-7), "drifts {worst:?}");
    let reference = run(
        &mut DormandPrince::new(LEN, 1e-13, 1e-13),
        &mut sys,
        &y0,
        5.0,
        |_| {},
    );
    let err = |h: f64, sys: &mut FreeChain| {
        let mut r = Rosenbrock::new(LEN, 1e-6, 1e-8);
        r.fixed_step = Some(h);
        let y = run(&mut r, sys, &y0, 5.0, |_| {});
        (3..LEN)
            .map(|k| (y[k] - reference[k]).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (err(0.01, &mut sys), err(0.005, &mut sys));
    let ratio = e1 / e2;
    eprintln!(
        "ROS34PW2 free coasting 5 s: error {e1:.2e} (10 ms) / {e2:.2e} (5 ms), ratio {ratio:.2}"
    );
    assert!(
        (6.5..9.5).contains(&ratio),
        "halving the step cut the error {ratio:.2}× (want ≈8)"
    );
}

#[test]
fn dormand_prince_agrees_with_the_differential_equations_crate() {
    let fx = fixture();
    let y0 = state(&fx["initial_state"]);
    let mut sys = FreeChain::new();
    let ours = run(
        &mut DormandPrince::new(LEN, 1e-10, 1e-10),
        &mut sys,
        &y0,
        10.0,
        |_| {},
    );
    let theirs = IVP::ode(&sys, 0.0, 10.0, y0)
        .method(ExplicitRungeKutta::dopri5().rtol(1e-10).atol(1e-10))
        .solve()
        .unwrap();
    let yt = theirs.y.last().unwrap();
    let worst = (0..LEN)
        .map(|k| (ours[k] - yt[k]).abs() / (1.0 + yt[k].abs()))
        .fold(0.0, f64::max);
    eprintln!("DP5 vs differential-equations DOPRI5 after 10 s: max scaled difference {worst:.2e}");
    for k in 0..LEN {
        assert!(
            (ours[k] - yt[k]).abs() < 1e-7 * (1.0 + yt[k].abs()),
            "component {k}: {} vs {}",
            ours[k],
            yt[k]
        );
    }
}
