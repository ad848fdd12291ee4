//! The hot path allocates nothing: a counting global allocator watches the right-hand side
//! and the integrator steps of both methods on the EMS preset. It counts on the test's own
//! thread only: the test harness's threads allocate when they like.
#![allow(unsafe_code)] // a GlobalAlloc implementation is unsafe by definition

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::integrate::{DormandPrince, OdeSystem, Rk4, Stepper};
use roadtrain::sim::{Inputs, Model, Settings};
use roadtrain::vehicle::presets;
use roadtrain::vehicle::spec::WheelModel;

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether allocations on this thread are counted (const-initialised: no allocation).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn rhs_and_steps_do_not_allocate() {
    for roll in [
        roadtrain::vehicle::spec::RollModel::QuasiStatic,
        roadtrain::vehicle::spec::RollModel::Dynamic,
    ] {
        for rough in [false, true] {
            rhs_and_steps_do_not_allocate_with(roll, rough, WheelModel::Dynamic, false);
        }
    }
    rhs_and_steps_do_not_allocate_with(
        roadtrain::vehicle::spec::RollModel::QuasiStatic,
        false,
        WheelModel::QuasiStatic,
        false,
    );
    rhs_and_steps_do_not_allocate_with(
        roadtrain::vehicle::spec::RollModel::QuasiStatic,
        false,
        WheelModel::Dynamic,
        true,
    );
}

/// The right-hand side and the steppers' steps with the roll model `roll`, on the TASP road's
/// two rough tracks when `rough`, with the wheel model `wheels`, the load correction on the
/// tyres' load lines when `linearised`.
fn rhs_and_steps_do_not_allocate_with(
    roll: roadtrain::vehicle::spec::RollModel,
    rough: bool,
    wheels: WheelModel,
    linearised: bool,
) {
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let steer = SteerInput::Sine {
        amplitude: 0.03,
        frequency: 0.4,
        start: 0.0,
    };
    let mut inputs = Inputs::new(steer, SpeedControl::Hold { target: 20.0 }, 20.0);
    if rough {
        inputs.road.roughness = Some(roadtrain::manoeuvre::tasp::tasp_road());
    }
    let mut settings = Settings::new(1.0);
    settings.roll = Some(roll);
    settings.wheels = Some(wheels);
    if linearised {
        settings.loads = Some(roadtrain::loads::LoadSolve::Lagged {
            time_constant: 0.02,
            corrections: 1,
            correction: roadtrain::loads::LoadCorrection::Linearised,
        });
    }
    let mut model: Model = Model::new(&ems, &inputs, &settings);
    let y0 = model.initial_state(20.0);
    let mut dy = vec![0.0; y0.len()];
    let mut dp = DormandPrince::new(y0.len(), 1e-6, 1e-8);
    dp.h_max = 0.01;
    let mut rk = Rk4::new(y0.len(), 0.005);
    dp.init(&mut model, 0.0, &y0);
    rk.init(&mut model, 0.0, &y0);
    let mut out = vec![0.0; y0.len()];

    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    // A second of each stepper (the rough road's excitation takes shorter adaptive steps).
    for k in 0..2000 {
        model.rhs(k as f64 * 0.01, &y0, &mut dy);
        if dp.t() <= 1.0 {
            dp.step(&mut model, 100.0).unwrap();
            dp.dense(dp.t(), &mut out);
        }
        if rk.t() <= 1.0 {
            rk.step(&mut model, 100.0).unwrap();
        }
    }
    COUNTING.with(|c| c.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(
        after - before,
        0,
        "the hot path allocated {} times ({roll:?} roll, rough road: {rough}, {wheels:?} wheels, linearised: {linearised})",
        after - before
    );
    assert!(dp.t() > 1.0 && rk.t() > 1.0);
}

#[test]
fn a_communication_step_of_the_simulator_does_not_allocate() {
    use roadtrain::simulator::{Simulator, SimulatorSettings};
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let mut sim = Simulator::new(&ems, &SimulatorSettings::new(20.0)).unwrap();
    sim.set_input("steer_rad", 0.02).unwrap();
    sim.advance_to(1.0).unwrap();
    let _ = sim.outputs();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    let mut t = 1.0;
    for k in 0..100 {
        // A controller's step: set inputs, advance, read outputs.
        sim.set_input("steer_rad", 0.02 + 1e-4 * (k % 5) as f64)
            .unwrap();
        sim.set_input("wheel_truck_a1_l_brake_torque_n_m", 100.0 * (k % 3) as f64)
            .unwrap();
        t += 0.01;
        let a = sim.advance_to(t).unwrap();
        assert!(a.stop.is_none());
        let _ = sim.outputs()[5];
    }
    COUNTING.with(|c| c.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(
        after - before,
        0,
        "a step allocated {} times",
        after - before
    );
}
