//! The FMI 2 functions called as a careless host calls them: out of order, with unknown value
//! references, a wrong token, a missing vehicle file. Each gives fmi2Error (or a null
//! instance) with a logged reason; nothing aborts the host.
#![allow(unsafe_code)]

mod common;

use std::ffi::{c_int, c_void, CString};

use common::{last_message, resources, Callbacks};
use roadtrain::vehicle::presets;
use roadtrain_fmu::fmi2::*;
use roadtrain_fmu::instance::token;
use roadtrain_fmu::variables::{VR_INITIAL_SPEED, VR_INPUTS};

#[test]
fn a_bad_call_sequence_returns_errors_with_reasons() {
    let text = presets::find(presets::DEFAULT).unwrap().toml;
    let (_dir, location) = resources(text);
    let callbacks = Callbacks::with_logger();
    let name = CString::new("careless").unwrap();
    let good = CString::new(token(text)).unwrap();
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    const ERROR: c_int = 3;
    // SAFETY: valid strings and callbacks; the instance pointers come from fmi2Instantiate.
    unsafe {
        let cb = &callbacks as *const Callbacks as *const _;
        // A token that is not this vehicle's: no instance, and the reason.
        let none = fmi2Instantiate(
            name.as_ptr(),
            1,
            wrong.as_ptr(),
            location.as_ptr(),
            cb,
            0,
            1,
        );
        assert!(none.is_null());
        assert!(
            last_message().contains("instantiation token"),
            "{}",
            last_message()
        );
        // An fmuType that is neither model exchange (0) nor co-simulation (1).
        assert!(
            fmi2Instantiate(name.as_ptr(), 7, good.as_ptr(), location.as_ptr(), cb, 0, 1).is_null()
        );
        assert!(last_message().contains("fmuType 7"), "{}", last_message());
        // A resource directory without the vehicle file.
        let empty = tempfile::tempdir().unwrap();
        let nowhere = CString::new(format!("file://{}", empty.path().display())).unwrap();
        assert!(
            fmi2Instantiate(name.as_ptr(), 1, good.as_ptr(), nowhere.as_ptr(), cb, 0, 1).is_null()
        );
        assert!(
            last_message().contains("vehicle file"),
            "{}",
            last_message()
        );

        let c = fmi2Instantiate(name.as_ptr(), 1, good.as_ptr(), location.as_ptr(), cb, 0, 1);
        assert!(!c.is_null());
        // A step before initialisation.
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), ERROR);
        assert!(last_message().contains("step mode"), "{}", last_message());
        assert_eq!(fmi2ExitInitializationMode(c), ERROR);
        // An unknown value reference, an output set, a bad parameter.
        let mut v = [0.0];
        assert_eq!(fmi2GetReal(c, [424_242].as_ptr(), 1, v.as_mut_ptr()), ERROR);
        assert!(last_message().contains("424242"));
        assert_eq!(
            fmi2SetReal(c, [VR_INITIAL_SPEED].as_ptr(), 1, [-5.0].as_ptr()),
            ERROR
        );
        assert!(
            last_message().contains("initial_speed_m_s"),
            "{}",
            last_message()
        );
        // The proper sequence still works after the errors.
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        // A step from the wrong time, a non-positive step.
        assert_eq!(fmi2DoStep(c, 1.0, 0.01, 1), ERROR);
        assert!(last_message().contains("communication point"));
        assert_eq!(fmi2DoStep(c, 0.0, 0.0, 1), ERROR);
        assert_eq!(fmi2SetReal(c, [VR_INPUTS].as_ptr(), 1, [0.01].as_ptr()), 0);
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), 0);
        // A parameter after initialisation.
        assert_eq!(
            fmi2SetReal(c, [VR_INITIAL_SPEED].as_ptr(), 1, [10.0].as_ptr()),
            ERROR
        );
        assert!(last_message().contains("before the first step"));
        // Null pointers.
        assert_eq!(fmi2GetReal(c, std::ptr::null(), 1, v.as_mut_ptr()), ERROR);
        assert_eq!(fmi2DoStep(std::ptr::null_mut(), 0.0, 0.01, 1), ERROR);
        assert_eq!(fmi2Terminate(c), 0);
        assert_eq!(fmi2DoStep(c, 0.01, 0.01, 1), ERROR);
        assert_eq!(fmi2Terminate(c), ERROR);
        // A state saved, freed, then used and freed again: refused, not dereferenced.
        let mut state: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), 0);
        assert!(!state.is_null());
        let stale = state;
        assert_eq!(fmi2FreeFMUstate(c, &mut state), 0);
        assert_eq!(fmi2SetFMUstate(c, stale), ERROR);
        assert!(
            last_message().contains("not a live state"),
            "{}",
            last_message()
        );
        let mut again = stale;
        assert_eq!(fmi2FreeFMUstate(c, &mut again), ERROR);
        fmi2FreeInstance(c);
        // The instance freed: stepped, read, or freed again, it is refused (it crashed the
        // host: a use after free), and so is a pointer this FMU never made.
        assert_eq!(fmi2DoStep(c, 0.01, 0.01, 1), ERROR);
        assert_eq!(
            fmi2GetReal(c, [VR_INPUTS].as_ptr(), 1, v.as_mut_ptr()),
            ERROR
        );
        fmi2FreeInstance(c);
        // A new instance, whose memory may well be where the freed one was: the old handle
        // still is not it.
        let d = fmi2Instantiate(name.as_ptr(), 1, good.as_ptr(), location.as_ptr(), cb, 0, 1);
        assert!(!d.is_null());
        assert_ne!(d, c, "a handle is never handed out twice");
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), ERROR);
        assert_eq!(fmi2SetupExperiment(d, 0, 0.0, 0.0, 0, 0.0), 0);
        let mut fresh: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(d, &mut fresh), 0);
        assert_ne!(fresh, stale);
        assert_eq!(fmi2SetFMUstate(d, stale), ERROR);
        assert_eq!(fmi2FreeFMUstate(d, &mut fresh), 0);
        fmi2FreeInstance(d);
        assert_eq!(fmi2SetupExperiment(d, 0, 0.0, 0.0, 0, 0.0), ERROR);
        let mut foreign = [0u64; 64];
        let garbage = foreign.as_mut_ptr() as *mut c_void;
        assert_eq!(fmi2DoStep(garbage, 0.0, 0.01, 1), ERROR);
        fmi2FreeInstance(garbage);
        assert_eq!(foreign, [0u64; 64]);
    }
}
