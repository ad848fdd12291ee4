//! `fmu/fmi2_step_1ms` and `fmu/fmi2_step_10ms`: one communication step of the EMS through the
//! FMI 2.0 functions of the FMU binary (fmi2SetReal of the steer input, fmi2DoStep, fmi2GetReal
//! of four outputs), as a host calls them; the library's own step is `cosimulation/step_*` in
//! the roadtrain crate's benches.
#![allow(unsafe_code)]

use std::ffi::CString;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use roadtrain::vehicle::presets;
use roadtrain_fmu::fmi2::*;
use roadtrain_fmu::instance::{token, VEHICLE_FILE};
use roadtrain_fmu::variables::{VR_INPUTS, VR_OUTPUTS};

fn fmu_step(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let text = presets::find(presets::DEFAULT).unwrap().toml;
    std::fs::write(dir.path().join(VEHICLE_FILE), text).unwrap();
    let name = CString::new("bench").unwrap();
    let guid = CString::new(token(text)).unwrap();
    let location = CString::new(format!("file://{}", dir.path().display())).unwrap();
    let mut group = c.benchmark_group("fmu");
    for (label, h) in [("fmi2_step_1ms", 0.001), ("fmi2_step_10ms", 0.01)] {
        // SAFETY: the FMI 2 calling sequence, with valid strings and buffers.
        unsafe {
            let inst = fmi2Instantiate(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                location.as_ptr(),
                std::ptr::null(),
                0,
                0,
            );
            assert!(!inst.is_null());
            assert_eq!(fmi2SetupExperiment(inst, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(fmi2EnterInitializationMode(inst), 0);
            assert_eq!(fmi2ExitInitializationMode(inst), 0);
            let steer = [VR_INPUTS];
            let outputs = [
                VR_OUTPUTS + 2,
                VR_OUTPUTS + 3,
                VR_OUTPUTS + 26,
                VR_OUTPUTS + 27,
            ];
            let mut values = [0.0; 4];
            let mut t = 0.0;
            let mut k = 0u64;
            group.bench_function(label, |b| {
                b.iter(|| {
                    k += 1;
                    let delta = 1f64.to_radians() * (1.0 + 1e-3 * (k % 7) as f64);
                    fmi2SetReal(inst, steer.as_ptr(), 1, &delta);
                    assert_eq!(fmi2DoStep(inst, t, h, 1), 0);
                    t += h;
                    fmi2GetReal(inst, outputs.as_ptr(), 4, values.as_mut_ptr());
                    black_box(values[0])
                })
            });
            fmi2FreeInstance(inst);
        }
    }
    group.finish();
}

criterion_group!(benches, fmu_step);
criterion_main!(benches);
