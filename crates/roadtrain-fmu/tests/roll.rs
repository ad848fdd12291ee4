//! An FMU of a vehicle file with `roll = "dynamic"` exposes the roll states and every roll
//! group's LTR as outputs, equal to the stepping simulator's after the same communication
//! steps.
#![allow(unsafe_code)]

mod common;

use std::ffi::{c_int, CString};

use common::{last_message, resources, Callbacks};
use roadtrain::simulator::{Simulator, SimulatorSettings};
use roadtrain::vehicle::{load, presets};
use roadtrain_fmu::fmi2::*;
use roadtrain_fmu::instance::token;
use roadtrain_fmu::variables::{variables, DEFAULT_INITIAL_SPEED};

const OK: c_int = 0;

#[test]
fn a_dynamic_roll_vehicle_exposes_its_roll_and_ltr() {
    // The EMS preset with the dynamic roll model chosen in its file.
    let text = format!(
        "roll = \"dynamic\"\n{}",
        presets::find(presets::DEFAULT).unwrap().toml
    );
    let c = load::from_toml(&text, "ems-dynamic.toml").unwrap();
    let mut lib = Simulator::new(&c, &SimulatorSettings::new(DEFAULT_INITIAL_SPEED)).unwrap();
    let vars = variables(&lib, None);
    let vr = |name: &str| {
        vars.iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .vr
    };
    let names = ["roll_body1_rad", "roll_group0_ltr", "roll_group1_ltr"];
    let outputs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let steer = vr("steer_rad");
    lib.set_input("steer_rad", 0.02).unwrap();
    // The FMU's 0.1 s communication steps, as the host below makes them.
    for k in 1..=30 {
        lib.advance_to(k as f64 * 0.1).unwrap();
    }
    let want: Vec<f64> = names.iter().map(|n| lib.output(n).unwrap()).collect();
    let (_dir, location) = resources(&text);
    let callbacks = Callbacks::with_logger();
    let name = CString::new("roll").unwrap();
    let guid = CString::new(token(&text)).unwrap();
    // SAFETY: valid strings and callbacks; the instance pointer comes from fmi2Instantiate.
    unsafe {
        let cb = &callbacks as *const Callbacks as *const _;
        let m = fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), location.as_ptr(), cb, 0, 1);
        assert!(!m.is_null(), "{}", last_message());
        assert_eq!(fmi2SetupExperiment(m, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(m), OK);
        assert_eq!(fmi2ExitInitializationMode(m), OK);
        assert_eq!(fmi2SetReal(m, &steer, 1, &0.02), OK);
        for k in 0..30 {
            assert_eq!(
                fmi2DoStep(m, k as f64 * 0.1, 0.1, 1),
                OK,
                "{}",
                last_message()
            );
        }
        let mut got = vec![0.0; outputs.len()];
        assert_eq!(
            fmi2GetReal(m, outputs.as_ptr(), outputs.len(), got.as_mut_ptr()),
            OK
        );
        fmi2FreeInstance(m);
        println!("FMU {got:?}, simulator {want:?}");
        // A steady turn at 0.02 rad rolls the bodies and loads the outer wheels.
        assert!(got[0] > 0.005 && got[2] > 0.05, "{got:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g - w).abs() <= 1e-12 * w.abs(),
                "FMU {got:?} vs simulator {want:?}"
            );
        }
    }
}
