//! `assess/assess_ems`: the whole assessment of the EMS as `roadtrain assess` runs it: every
//! manoeuvre of the plan and the linear stability study on 2 cores, then every file of the
//! assessment directory written (time histories, swept paths, stability files, summary.json,
//! report.html). What is left of the command is start-up and parsing the vehicle file.

use criterion::{criterion_group, criterion_main, Criterion};
use roadtrain::measure::assessment::AssessSettings;
use roadtrain::vehicle::presets;
use roadtrain_report::assess::{run, Record};
use std::hint::black_box;

fn assess_ems(c: &mut Criterion) {
    let p = presets::find(presets::DEFAULT).unwrap();
    let ems = presets::load(p.name).unwrap().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("assess");
    group.sample_size(10);
    group.bench_function("assess_ems", |b| {
        b.iter(|| {
            let record = Record::new(p.name, p.toml, AssessSettings::default());
            let assessed = run(&ems, record, &|| {}).unwrap();
            assessed.write(dir.path()).unwrap();
            black_box(assessed.done.len())
        })
    });
    group.finish();
}

criterion_group!(benches, assess_ems);
criterion_main!(benches);
