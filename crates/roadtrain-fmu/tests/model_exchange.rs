//! The FMI 2 Model Exchange functions as a host calls them: the call sequence (event mode
//! after initialisation, then continuous-time mode), states, derivatives, indicators and
//! nominals through the C interface equal to the library's at the same state, a directional
//! derivative equal to the library's J·v, and the functions of the other interface refused
//! with their reason.
#![allow(unsafe_code)]

mod common;

use std::ffi::{c_int, CString};

use common::{last_message, resources, Callbacks};
use roadtrain::simulator::{Simulator, SimulatorSettings};
use roadtrain::vehicle::presets;
use roadtrain_fmu::fmi2::*;
use roadtrain_fmu::instance::token;
use roadtrain_fmu::variables::{DEFAULT_INITIAL_SPEED, VR_DERIVATIVES, VR_STATES};

#[repr(C)]
#[derive(Default)]
struct Info {
    new_discrete_states_needed: c_int,
    terminate_simulation: c_int,
    nominals_changed: c_int,
    values_changed: c_int,
    next_event_time_defined: c_int,
    next_event_time: f64,
}

const OK: c_int = 0;
const ERROR: c_int = 3;

#[test]
fn a_host_solver_sees_the_librarys_model() {
    let text = presets::find(presets::DEFAULT).unwrap().toml;
    let (_dir, location) = resources(text);
    let callbacks = Callbacks::with_logger();
    let name = CString::new("me").unwrap();
    let guid = CString::new(token(text)).unwrap();
    // The library's own model at the same state, for comparison.
    let c = presets::load(presets::DEFAULT).unwrap().unwrap();
    let mut lib = Simulator::new(&c, &SimulatorSettings::new(DEFAULT_INITIAL_SPEED)).unwrap();
    lib.set_input("steer_rad", 0.0).unwrap();
    lib.enter_exchange();
    let n = lib.continuous_states().len();
    let nz = lib.event_indicator_count();
    // SAFETY: valid strings and callbacks; the instance pointer comes from fmi2Instantiate.
    unsafe {
        let cb = &callbacks as *const Callbacks as *const _;
        let m = fmi2Instantiate(name.as_ptr(), 0, guid.as_ptr(), location.as_ptr(), cb, 0, 1);
        assert!(!m.is_null(), "{}", last_message());
        assert_eq!(fmi2SetupExperiment(m, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(m), OK);
        assert_eq!(fmi2ExitInitializationMode(m), OK);
        // Event mode: a communication step is not Model Exchange's.
        assert_eq!(fmi2DoStep(m, 0.0, 0.01, 1), ERROR);
        assert!(
            last_message().contains("Model Exchange"),
            "{}",
            last_message()
        );
        let mut info = Info::default();
        assert_eq!(
            fmi2NewDiscreteStates(m, &mut info as *mut Info as *mut _),
            OK
        );
        assert_eq!(info.terminate_simulation, 0);
        assert_eq!(fmi2EnterContinuousTimeMode(m), OK);
        // The states and the nominals, with the wrong length refused.
        let mut x = vec![0.0; n];
        assert_eq!(fmi2GetContinuousStates(m, x.as_mut_ptr(), n), OK);
        assert_eq!(x, lib.continuous_states());
        assert_eq!(fmi2GetContinuousStates(m, x.as_mut_ptr(), n - 1), ERROR);
        assert!(
            last_message().contains(&format!("{n} states")),
            "{}",
            last_message()
        );
        let mut nominal = vec![0.0; n];
        assert_eq!(
            fmi2GetNominalsOfContinuousStates(m, nominal.as_mut_ptr(), n),
            OK
        );
        assert!(nominal.iter().all(|&v| v > 0.0));
        // A displaced state at another time: the same derivatives and indicators as the
        // library's.
        x[3] = 0.02;
        x[6] = 0.3;
        lib.set_time(1.5).unwrap();
        lib.set_continuous_states(&x).unwrap();
        assert_eq!(fmi2SetTime(m, 1.5), OK);
        assert_eq!(fmi2SetContinuousStates(m, x.as_ptr(), n), OK);
        let (mut dx, mut want) = (vec![0.0; n], vec![0.0; n]);
        assert_eq!(fmi2GetDerivatives(m, dx.as_mut_ptr(), n), OK);
        lib.derivatives(&mut want);
        assert_eq!(dx, want);
        assert!(dx.iter().any(|&v| v != 0.0));
        let (mut z, mut zw) = (vec![0.0; nz], vec![0.0; nz]);
        assert_eq!(fmi2GetEventIndicators(m, z.as_mut_ptr(), nz), OK);
        lib.event_indicators(&mut zw);
        assert_eq!(z, zw);
        // The directional derivative of every derivative along φ1 and the yaw rate.
        let unknowns: Vec<u32> = (0..n as u32).map(|i| VR_DERIVATIVES + i).collect();
        let knowns = [VR_STATES + 3, VR_STATES + 6];
        let seed = [1.0, -0.5];
        let mut jv = vec![0.0; n];
        assert_eq!(
            fmi2GetDirectionalDerivative(
                m,
                unknowns.as_ptr(),
                n,
                knowns.as_ptr(),
                2,
                seed.as_ptr(),
                jv.as_mut_ptr()
            ),
            OK
        );
        let mut v = vec![0.0; n];
        v[3] = 1.0;
        v[6] = -0.5;
        let mut lib_jv = vec![0.0; n];
        lib.directional_derivative(&v, &mut lib_jv).unwrap();
        assert_eq!(jv, lib_jv);
        assert!(jv.iter().any(|&v| v != 0.0));
        // Only ∂ẋ/∂x: an output as the unknown is refused, named.
        let output = [100_002u32];
        assert_eq!(
            fmi2GetDirectionalDerivative(
                m,
                output.as_ptr(),
                1,
                knowns.as_ptr(),
                1,
                seed.as_ptr(),
                jv.as_mut_ptr()
            ),
            ERROR
        );
        assert!(last_message().contains("100002"), "{}", last_message());
        // An accepted step; nothing due.
        let (mut enter, mut end) = (7, 7);
        assert_eq!(fmi2CompletedIntegratorStep(m, 1, &mut enter, &mut end), OK);
        assert_eq!((enter, end), (0, 0));
        // A non-finite state is refused, named, and nothing changes.
        let mut bad = x.clone();
        bad[5] = f64::NAN;
        assert_eq!(fmi2SetContinuousStates(m, bad.as_ptr(), n), ERROR);
        assert!(last_message().contains("state 5"), "{}", last_message());
        assert_eq!(fmi2GetDerivatives(m, dx.as_mut_ptr(), n), OK);
        assert_eq!(dx, want);
        // Continuous-time mode is left for event mode only.
        assert_eq!(
            fmi2NewDiscreteStates(m, &mut info as *mut Info as *mut _),
            ERROR
        );
        assert!(last_message().contains("event mode"), "{}", last_message());
        assert_eq!(fmi2EnterEventMode(m), OK);
        assert_eq!(
            fmi2NewDiscreteStates(m, &mut info as *mut Info as *mut _),
            OK
        );
        assert_eq!(fmi2Terminate(m), OK);
        fmi2FreeInstance(m);
        // A co-simulation instance refuses Model Exchange's functions.
        let s = fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), location.as_ptr(), cb, 0, 1);
        assert_eq!(fmi2SetupExperiment(s, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(s), OK);
        assert_eq!(fmi2ExitInitializationMode(s), OK);
        assert_eq!(fmi2SetTime(s, 0.5), ERROR);
        assert!(
            last_message().contains("co-simulation"),
            "{}",
            last_message()
        );
        fmi2FreeInstance(s);
    }
}
