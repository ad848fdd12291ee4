//! `sweep/lane_change_1000`: a 1 000-case sweep of the PBS lane change on the EMS (the
//! semitrailer's CoG station over 6.0–7.5 m), the cases in parallel with rayon on every core,
//! the way `roadtrain sweep` runs them. Runs per second = 1000 / time.

use criterion::{criterion_group, criterion_main, Criterion};
use rayon::prelude::*;
use roadtrain::sweep::{cases, run_case, Job, Vary};
use roadtrain::vehicle::presets;
use std::hint::black_box;

fn lane_change_1000(c: &mut Criterion) {
    let p = presets::find(presets::DEFAULT).unwrap();
    let vary = vec![Vary {
        key: "units.semitrailer.cog_x_m".into(),
        values: (0..1000).map(|k| 6.0 + 1.5 * k as f64 / 999.0).collect(),
    }];
    let all = cases(&vary).unwrap();
    let job = Job::Manoeuvre {
        name: "pbs-lane-change".into(),
        sets: Vec::new(),
    };
    let tyres = |f: &str| {
        presets::tyre_file(f)
            .map(str::to_string)
            .ok_or_else(|| f.to_string())
    };
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function("lane_change_1000", |b| {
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

criterion_group!(benches, lane_change_1000);
criterion_main!(benches);
