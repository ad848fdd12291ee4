//! Sweeps of the PBS lane change on the EMS (the semitrailer's CoG station over 6.0–7.5 m),
//! the cases in parallel with rayon on every core, the way `roadtrain sweep` runs them:
//!
//! - `sweep/lane_change_1000`: 1 000 cases of one run each, the path follower on the
//!   prescribed path (`calibrate = 0`). Runs per second = 1000 / time.
//! - `sweep/lane_change_calibrated_100`: 100 cases of the default lane change, whose
//!   preparation corrects the driver's path over up to eight runs before the run itself.
//!   Cases per second = 100 / time.

use criterion::{criterion_group, criterion_main, Criterion};
use rayon::prelude::*;
use roadtrain::sweep::{cases, run_case, Job, Vary};
use roadtrain::vehicle::presets;
use std::hint::black_box;

/// Benchmarks `n` cases of the lane change with `sets` as `name`.
fn lane_change(c: &mut Criterion, name: &str, n: usize, sets: Vec<(String, f64)>) {
    let p = presets::find(presets::DEFAULT).unwrap();
    let vary = vec![Vary {
        key: "units.semitrailer.cog_x_m".into(),
        values: (0..n)
            .map(|k| 6.0 + 1.5 * k as f64 / (n - 1) as f64)
            .collect(),
    }];
    let all = cases(&vary).unwrap();
    let job = Job::Manoeuvre {
        name: "pbs-lane-change".into(),
        sets,
    };
    let tyres = |f: &str| {
        presets::tyre_file(f)
            .map(str::to_string)
            .ok_or_else(|| f.to_string())
    };
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function(name, |b| {
        b.iter(|| {
            let ok = all
                .par_iter()
                .filter(|case| run_case(p.toml, "ems.toml", &tyres, &vary, case, &job).is_ok())
                .count();
            black_box(ok)
        })
    });
    group.finish();
}

fn lane_change_1000(c: &mut Criterion) {
    lane_change(c, "lane_change_1000", 1000, vec![("calibrate".into(), 0.0)]);
}

fn lane_change_calibrated_100(c: &mut Criterion) {
    lane_change(c, "lane_change_calibrated_100", 100, Vec::new());
}

criterion_group!(benches, lane_change_1000, lane_change_calibrated_100);
criterion_main!(benches);
