//! The cost of writing a run's time histories (`output::write_csv`, the CSV of `roadtrain
//! simulate` and of the assessment's runs): the 10 s lane change of the EMS at 80 km/h sampled
//! at 100 Hz (1 001 rows), every column and only the articulation columns (`--columns phi*`),
//! against the simulation that produced it.

use criterion::{criterion_group, criterion_main, Criterion};
use roadtrain::driver::{SpeedControl, SteerInput};
use roadtrain::sim::{simulate, Inputs, Settings};
use roadtrain::vehicle::presets;
use roadtrain_report::output::write_csv;
use std::hint::black_box;

fn output(c: &mut Criterion) {
    let ems = presets::load(presets::DEFAULT).unwrap().unwrap();
    let steer = SteerInput::SingleSine {
        amplitude: 1.5f64.to_radians(),
        frequency: 0.4,
        start: 1.0,
    };
    let inputs = Inputs::new(steer, SpeedControl::Hold { target: 80.0 / 3.6 }, 80.0 / 3.6);
    let settings = Settings::new(10.0);
    let all = simulate(&ems, &inputs, &settings);
    let mut phi = all.clone();
    phi.columns
        .retain(|col| col.name == "t_s" || col.name.starts_with("phi"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    let mut group = c.benchmark_group("output");
    group.sample_size(20);
    group.bench_function("simulate_lane_change_10s", |b| {
        b.iter(|| black_box(simulate(&ems, &inputs, &settings).n_rhs))
    });
    group.bench_function(format!("csv_all_{}_columns", all.columns.len()), |b| {
        b.iter(|| write_csv(&path, black_box(&all)).unwrap())
    });
    group.bench_function(format!("csv_phi_{}_columns", phi.columns.len()), |b| {
        b.iter(|| write_csv(&path, black_box(&phi)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, output);
criterion_main!(benches);
