//! `rhs_ems`: one right-hand-side evaluation of the EMS preset (20 Magic Formula tyres), in a
//! turning, articulated state; `rhs_ems_quasi_static` the same on quasi-static wheels,
//! `rhs_ems_linearised` with the load correction linearised (one tyre evaluation).
//! `tyre_mf_x4`: four Magic Formula tyres by the four-lane kernel, `tyre_mf_x4_load_slopes`
//! with the forces' slopes in the load, `tyre_mf_scalar_x4` by the scalar formula.
//! `lane_change_10s_mf`: 10 s of an 80 km/h single-sine steer at the default integrator
//! settings, 100 Hz output; `lane_change_10s_mf_linearised` with the load correction
//! linearised; `lane_change_10s_mf_quasi_static` on quasi-static wheels at rtol 1e-3. `stability/linearise_ems` and `modes_ems`: the linear model of the EMS at 80 km/h and
//! its modes. `cosimulation/step_1ms` and `step_10ms`: one communication step of the stepping
//! simulator. `ghandriz_source_60s`: the source's default case on the `ghandriz-a-double`
//! preset (their single-track model), 10 Hz output.

use criterion::{criterion_group, criterion_main, Criterion};
use roadtrain::driver::{SpeedControl, SpeedController, SteerInput};
use roadtrain::integrate::OdeSystem;
use roadtrain::loads::{LoadCorrection, LoadSolve};
use roadtrain::sim::{simulate, Inputs, Model, Settings};
use roadtrain::stability::{linearise, OperatingPoint};
use roadtrain::vehicle::presets;
use std::hint::black_box;

fn inputs(steer: SteerInput) -> Inputs {
    Inputs::new(steer, SpeedControl::Hold { target: 80.0 / 3.6 }, 80.0 / 3.6)
}

/// Run settings of `end` s with the default lagged loads, their correction linearised.
fn linearised(end: f64) -> Settings {
    let mut settings = Settings::new(end);
    settings.loads = Some(LoadSolve::Lagged {
        time_constant: 0.02,
        corrections: 1,
        correction: LoadCorrection::Linearised,
    });
    settings
}

fn rhs_ems(c: &mut Criterion) {
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let mut model: Model = Model::new(
        &ems,
        &inputs(SteerInput::Constant { angle: 0.03 }),
        &Settings::new(1.0),
    );
    let mut y = model.initial_state(80.0 / 3.6);
    // x, y, ϑ0, φ1, φ2, v0, u0, ω0, φ̇1, φ̇2, ∫e, then hub speeds, tyre deflections and loads:
    // a turning, articulated state with the full force model (MF tyres, one load correction).
    y[3] = 0.05;
    y[4] = -0.03;
    y[6] = 0.2;
    y[7] = 0.1;
    y[8] = 0.02;
    y[9] = -0.01;
    let mut dy = vec![0.0; y.len()];
    c.bench_function("rhs_ems", |b| {
        b.iter(|| {
            model.rhs(black_box(1.0), black_box(&y), &mut dy);
            black_box(dy[5])
        })
    });
    // The same state with the load correction on the tyres' load lines.
    let mut model: Model = Model::new(
        &ems,
        &inputs(SteerInput::Constant { angle: 0.03 }),
        &linearised(1.0),
    );
    c.bench_function("rhs_ems_linearised", |b| {
        b.iter(|| {
            model.rhs(black_box(1.0), black_box(&y), &mut dy);
            black_box(dy[5])
        })
    });
    // The same state on quasi-static wheels: each hub's slip solved in the evaluation.
    let mut settings = Settings::new(1.0);
    settings.wheels = Some(roadtrain::vehicle::spec::WheelModel::QuasiStatic);
    let mut model: Model = Model::new(
        &ems,
        &inputs(SteerInput::Constant { angle: 0.03 }),
        &settings,
    );
    model.rhs(1.0, &y, &mut dy);
    c.bench_function("rhs_ems_quasi_static", |b| {
        b.iter(|| {
            model.rhs(black_box(1.0), black_box(&y), &mut dy);
            black_box(dy[5])
        })
    });
}

/// `tyre_mf_x4`: four combined-slip Magic Formula tyres by the four-lane kernel;
/// `tyre_mf_scalar_x4` the same four by the scalar formula.
fn tyre_mf(c: &mut Criterion) {
    use roadtrain::lanes::F4;
    use roadtrain::tyre::magic_formula_x4::Friction4;
    use roadtrain::tyre::MagicFormula;
    let mf = MagicFormula::from_tir(presets::TYRE_FILES[0].1).unwrap();
    let kappa = [0.01, -0.03, 0.002, 0.05];
    let alpha = [0.02, -0.01, 0.06, -0.004];
    let fz = [30e3, 25e3, 40e3, 35e3];
    let friction = Friction4::of([&mf; 4], [1.0; 4]);
    c.bench_function("tyre_mf_x4", |b| {
        b.iter(|| {
            let f = mf.evaluate_x4(
                black_box(F4::from(kappa)),
                black_box(F4::from(alpha)),
                black_box(F4::from(fz)),
                &friction,
            );
            black_box(f.aligning_moment)
        })
    });
    c.bench_function("tyre_mf_x4_load_slopes", |b| {
        b.iter(|| {
            let (f, s) = mf.evaluate_x4_with_load_slopes(
                black_box(F4::from(kappa)),
                black_box(F4::from(alpha)),
                black_box(F4::from(fz)),
                &friction,
            );
            black_box((f.aligning_moment, s.aligning_moment))
        })
    });
    c.bench_function("tyre_mf_scalar_x4", |b| {
        b.iter(|| {
            for j in 0..4 {
                let f = mf.evaluate(
                    black_box(kappa[j]),
                    black_box(alpha[j]),
                    black_box(fz[j]),
                    1.0,
                );
                black_box(f.aligning_moment);
            }
        })
    });
}

/// The benchmarks' lane change: a 1.5°, 0.4 Hz single sine from t = 1 s.
fn lane_change_inputs() -> Inputs {
    inputs(SteerInput::SingleSine {
        amplitude: 1.5f64.to_radians(),
        frequency: 0.4,
        start: 1.0,
    })
}

/// The 80 km/h single-sine lane change with the full force model (Magic Formula tyres, load
/// transfer, wheel spin, relaxation) at the default integrator settings.
fn lane_change_10s_mf(c: &mut Criterion) {
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let inputs = lane_change_inputs();
    let settings = Settings::new(10.0);
    c.bench_function("lane_change_10s_mf", |b| {
        b.iter(|| black_box(simulate(&ems, &inputs, &settings).n_rhs))
    });
}

/// The same lane change with the load correction linearised (one tyre evaluation per
/// right-hand side).
fn lane_change_10s_mf_linearised(c: &mut Criterion) {
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let inputs = lane_change_inputs();
    let settings = linearised(10.0);
    c.bench_function("lane_change_10s_mf_linearised", |b| {
        b.iter(|| black_box(simulate(&ems, &inputs, &settings).n_rhs))
    });
}

/// The same lane change on quasi-static wheels (`wheel_slip.rs`) at rtol 1e-3: the screening
/// setting, within 1e-4 rad of the spinning wheels' articulation (tests/wheels.rs).
fn lane_change_10s_mf_quasi_static(c: &mut Criterion) {
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let inputs = lane_change_inputs();
    let mut settings = Settings::new(10.0);
    settings.wheels = Some(roadtrain::vehicle::spec::WheelModel::QuasiStatic);
    settings.method = roadtrain::sim::Method::DormandPrince {
        rtol: 1e-3,
        atol: 1e-8,
        h_max: 0.05,
    };
    c.bench_function("lane_change_10s_mf_quasi_static", |b| {
        b.iter(|| black_box(simulate(&ems, &inputs, &settings).n_rhs))
    });
}

/// 60 s on a tight circle at 5 km/h: walking speed, where the tyre modes set the step.
fn low_speed_circle_60s(c: &mut Criterion) {
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let mut inputs = inputs(SteerInput::Constant { angle: 0.3 });
    inputs.speed = SpeedController::new(SpeedControl::Hold { target: 5.0 / 3.6 });
    inputs.initial_speed = 5.0 / 3.6;
    let settings = Settings::new(60.0);
    c.bench_function("low_speed_circle_60s", |b| {
        b.iter(|| black_box(simulate(&ems, &inputs, &settings).n_rhs))
    });
}

/// The Ghandriz et al. (2020) default case on their own model: 30 km/h, steer 0.2 rad·
/// sin(2πt/20), 60 s, samples every 0.1 s (docs/validation.md).
fn ghandriz_source_60s(c: &mut Criterion) {
    let ad = presets::load("ghandriz-a-double").unwrap().unwrap();
    let speed = 30.0 / 3.6;
    let steer = SteerInput::Sine {
        amplitude: 0.2,
        frequency: 0.05,
        start: 0.0,
    };
    let inputs = Inputs::new(steer, SpeedControl::Hold { target: speed }, speed);
    let mut settings = Settings::new(60.0);
    settings.output_interval = 0.1;
    c.bench_function("ghandriz_source_60s", |b| {
        b.iter(|| black_box(simulate(&ad, &inputs, &settings).n_rhs))
    });
}

/// Every manoeuvre of the catalogue on the EMS preset with the full force model, run in
/// parallel (rayon; this machine has 2 cores), at the catalogue's defaults.
fn standard_suite(c: &mut Criterion) {
    use rayon::prelude::*;
    use roadtrain::manoeuvre::CATALOGUE;
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let mut group = c.benchmark_group("suite");
    group.sample_size(10);
    group.bench_function("standard_suite", |b| {
        b.iter(|| {
            let n: usize = CATALOGUE
                .par_iter()
                .map(|m| {
                    let v = m.values(&[]).unwrap();
                    m.run(&ems, &v).unwrap().len()
                })
                .sum();
            black_box(n)
        })
    });
    group.finish();
}

/// Linearising the EMS about straight running at 80 km/h: Newton's method for the steady
/// state, then the exact Jacobian (one dual-number evaluation per state); and the modes with
/// their participation factors.
fn linearise_ems(c: &mut Criterion) {
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let point = OperatingPoint::straight(80.0 / 3.6);
    let mut group = c.benchmark_group("stability");
    group.sample_size(20);
    group.bench_function("linearise_ems", |b| {
        b.iter(|| black_box(linearise(&ems, point).unwrap().a[(0, 0)]))
    });
    let lin = linearise(&ems, point).unwrap();
    group.bench_function("modes_ems", |b| {
        b.iter(|| black_box(lin.modes().unwrap().len()))
    });
    group.finish();
}

/// One communication step of the stepping simulator (`Simulator::advance_to`, then the
/// outputs) on the EMS with the full force model, at 80 km/h in a steady 1° turn with a
/// steer input set at every point: 1 ms and 10 ms steps.
fn cosimulation_step(c: &mut Criterion) {
    use roadtrain::simulator::{Simulator, SimulatorSettings};
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let mut group = c.benchmark_group("cosimulation");
    for (name, h) in [("step_1ms", 0.001), ("step_10ms", 0.01)] {
        let mut sim = Simulator::new(&ems, &SimulatorSettings::new(80.0 / 3.6)).unwrap();
        sim.set_input("steer_rad", 1f64.to_radians()).unwrap();
        sim.advance_to(5.0).unwrap();
        let mut k = 0u64;
        group.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                // A changing input, as a controller gives: the integrator restarts each time.
                let delta = 1f64.to_radians() * (1.0 + 1e-3 * (k % 7) as f64);
                sim.set_input("steer_rad", delta).unwrap();
                sim.step(h).unwrap();
                black_box(sim.outputs()[5])
            })
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    rhs_ems,
    tyre_mf,
    lane_change_10s_mf,
    lane_change_10s_mf_linearised,
    lane_change_10s_mf_quasi_static,
    low_speed_circle_60s,
    ghandriz_source_60s,
    standard_suite,
    linearise_ems,
    cosimulation_step
);
criterion_main!(benches);
