//! The FMI 2.0 Co-Simulation and Model Exchange functions (`fmi2Functions.h`), each a thin
//! `extern "C"` shell
//! over [`Instance`]: arguments checked, panics caught, errors through the host's logger and
//! returned as `fmi2Error` — a bad call sequence never aborts the host.

use std::ffi::{c_char, c_int, c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::ffi::{
    code, failed, fill, free_state, get_state, get_values, none_of, result, set_state, set_values,
    slice, slice_mut, text, with, Code as Fmi2Status, DISCARD, OK,
};
use crate::instance::{Instance, Interface, Mode, Status};
use crate::variables::Kind;

type Component = *mut c_void;
type Logger = Option<
    unsafe extern "C" fn(
        env: *mut c_void,
        instance: *const c_char,
        status: Fmi2Status,
        category: *const c_char,
        message: *const c_char,
        ...
    ),
>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Logger,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Fmi2Status)>,
    component_environment: *mut c_void,
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// The arguments as `fmi2Instantiate` takes them.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> Component {
    let name = text(instance_name);
    let (logger, env) = if functions.is_null() {
        (None, std::ptr::null_mut())
    } else {
        ((*functions).logger, (*functions).component_environment)
    };
    let cname = CString::new(name.clone()).unwrap_or_default();
    let log = move |status: Status, category: &str, message: &str| {
        if let Some(l) = logger {
            let cat = CString::new(category).unwrap_or_default();
            // The message is a printf format to the host; with no `%` left in it, no host
            // reads an argument that is not there, and hosts that do not format show it as is.
            let msg = CString::new(message.replace('\0', " ").replace('%', "percent"))
                .unwrap_or_default();
            l(
                env,
                cname.as_ptr(),
                code(status),
                cat.as_ptr(),
                msg.as_ptr(),
            );
        }
    };
    let made = catch_unwind(AssertUnwindSafe(|| {
        let interface = match fmu_type {
            0 => Interface::ModelExchange,
            1 => Interface::CoSimulation,
            _ => {
                return Err(format!(
                    "fmuType {fmu_type}: must be fmi2ModelExchange (0) or fmi2CoSimulation (1)"
                ))
            }
        };
        let dir = Instance::resource_dir(&text(resource_location));
        let g = text(guid);
        Instance::new(&name, interface, &dir, Some(&g), Box::new(log.clone()))
    }));
    match made {
        Ok(Ok(mut inst)) => {
            inst.logging_on = logging_on != 0;
            crate::ffi::register(inst) as Component
        }
        Ok(Err(e)) => {
            log(Status::Error, "logStatusError", &e);
            std::ptr::null_mut()
        }
        Err(_) => std::ptr::null_mut(),
    }
}

/// # Safety
/// `c` from `fmi2Instantiate`, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    crate::ffi::free_instance(c);
}

#[no_mangle]
pub extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> Fmi2Status {
    with(c, |i| {
        i.logging_on = logging_on != 0;
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: c_int,
    _stop_time: f64,
) -> Fmi2Status {
    with(c, |i| {
        let r = i.setup(start_time);
        result(i, r)
    })
}

#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(c: Component) -> Fmi2Status {
    with(c, |i| {
        let r = i.enter_initialization();
        result(i, r)
    })
}

#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(c: Component) -> Fmi2Status {
    with(c, |i| {
        let r = i.exit_initialization();
        result(i, r)
    })
}

#[no_mangle]
pub extern "C" fn fmi2Terminate(c: Component) -> Fmi2Status {
    with(c, |i| {
        let r = i.terminate();
        result(i, r)
    })
}

#[no_mangle]
pub extern "C" fn fmi2Reset(c: Component) -> Fmi2Status {
    with(c, |i| {
        i.reset();
        OK
    })
}

/// # Safety
/// `vr` and `value` hold `n` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Component,
    vr: *const u32,
    n: usize,
    value: *mut f64,
) -> Fmi2Status {
    get_values(c, vr, n, Kind::Real, |k, v| *value.add(k) = v)
}

/// # Safety
/// `vr` and `value` hold `n` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Component,
    vr: *const u32,
    n: usize,
    value: *mut c_int,
) -> Fmi2Status {
    get_values(c, vr, n, Kind::Integer, |k, v| *value.add(k) = v as c_int)
}

/// # Safety
/// `vr` and `value` hold `n` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Component,
    vr: *const u32,
    n: usize,
    value: *mut c_int,
) -> Fmi2Status {
    get_values(c, vr, n, Kind::Boolean, |k, v| {
        *value.add(k) = c_int::from(v != 0.0)
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetString(
    c: Component,
    _vr: *const u32,
    n: usize,
    _value: *mut *const c_char,
) -> Fmi2Status {
    none_of(c, n, "String")
}

/// # Safety
/// `vr` and `value` hold `n` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Component,
    vr: *const u32,
    n: usize,
    value: *const f64,
) -> Fmi2Status {
    set_values(c, vr, n, Kind::Real, |k| *value.add(k))
}

/// # Safety
/// `vr` and `value` hold `n` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Component,
    vr: *const u32,
    n: usize,
    value: *const c_int,
) -> Fmi2Status {
    set_values(c, vr, n, Kind::Integer, |k| f64::from(*value.add(k)))
}

/// # Safety
/// `vr` and `value` hold `n` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Component,
    vr: *const u32,
    n: usize,
    value: *const c_int,
) -> Fmi2Status {
    set_values(c, vr, n, Kind::Boolean, |k| {
        if *value.add(k) != 0 {
            1.0
        } else {
            0.0
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetString(
    c: Component,
    _vr: *const u32,
    n: usize,
    _value: *const *const c_char,
) -> Fmi2Status {
    none_of(c, n, "String")
}

/// # Safety
/// `state` points to a writable state pointer.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut *mut c_void) -> Fmi2Status {
    get_state(c, state)
}

/// # Safety
/// `state` from `fmi2GetFMUstate` of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: *mut c_void) -> Fmi2Status {
    set_state(c, state)
}

/// # Safety
/// `state` points to a state from `fmi2GetFMUstate` (or null).
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut *mut c_void) -> Fmi2Status {
    free_state(c, state)
}

#[no_mangle]
pub extern "C" fn fmi2SerializedFMUstateSize(
    c: Component,
    _s: *mut c_void,
    _size: *mut usize,
) -> Fmi2Status {
    with(c, |i| {
        failed(
            i,
            "this FMU cannot serialise its state (canSerializeFMUstate is false)",
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi2SerializeFMUstate(
    c: Component,
    _s: *mut c_void,
    _b: *mut u8,
    _size: usize,
) -> Fmi2Status {
    with(c, |i| {
        failed(
            i,
            "this FMU cannot serialise its state (canSerializeFMUstate is false)",
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    _b: *const u8,
    _size: usize,
    _s: *mut *mut c_void,
) -> Fmi2Status {
    with(c, |i| {
        failed(
            i,
            "this FMU cannot serialise its state (canSerializeFMUstate is false)",
        )
    })
}

/// # Safety
/// The arrays hold the numbers of values given.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    out: *mut f64,
) -> Fmi2Status {
    with(c, |i| {
        let (Some(u), Some(k), Some(s), Some(o)) = (
            slice(unknowns, n_unknowns),
            slice(knowns, n_knowns),
            slice(seed, n_knowns),
            slice_mut(out, n_unknowns),
        ) else {
            return failed(i, "fmi2GetDirectionalDerivative: a null array");
        };
        let r = i.directional_derivative(u, k, s, o);
        result(i, r)
    })
}

/// `fmi2EventInfo`.
#[repr(C)]
pub struct EventInfo {
    new_discrete_states_needed: c_int,
    terminate_simulation: c_int,
    nominals_of_continuous_states_changed: c_int,
    values_of_continuous_states_changed: c_int,
    next_event_time_defined: c_int,
    next_event_time: f64,
}

#[no_mangle]
pub extern "C" fn fmi2EnterEventMode(c: Component) -> Fmi2Status {
    with(c, |i| {
        let r = i.enter_event_mode();
        result(i, r)
    })
}

/// # Safety
/// `info` points to a writable `fmi2EventInfo`.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Component, info: *mut EventInfo) -> Fmi2Status {
    with(c, |i| {
        if info.is_null() {
            return failed(i, "fmi2NewDiscreteStates: a null fmi2EventInfo");
        }
        match i.update_discrete_states() {
            Ok((end, changed, next)) => {
                *info = EventInfo {
                    new_discrete_states_needed: 0,
                    terminate_simulation: c_int::from(end),
                    nominals_of_continuous_states_changed: 0,
                    values_of_continuous_states_changed: c_int::from(changed),
                    next_event_time_defined: c_int::from(next.is_some()),
                    next_event_time: next.unwrap_or(0.0),
                };
                OK
            }
            Err(e) => failed(i, &e),
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2EnterContinuousTimeMode(c: Component) -> Fmi2Status {
    with(c, |i| {
        let r = i.enter_continuous_time_mode();
        result(i, r)
    })
}

/// # Safety
/// The out-pointers are writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: Component,
    _no_set_prior: c_int,
    enter_event_mode: *mut c_int,
    terminate: *mut c_int,
) -> Fmi2Status {
    with(c, |i| {
        if enter_event_mode.is_null() || terminate.is_null() {
            return failed(i, "fmi2CompletedIntegratorStep: a null pointer");
        }
        match i.completed_integrator_step() {
            Ok((event, end)) => {
                *enter_event_mode = c_int::from(event);
                *terminate = c_int::from(end);
                OK
            }
            Err(e) => failed(i, &e),
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetTime(c: Component, t: f64) -> Fmi2Status {
    with(c, |i| {
        let r = i.set_time(t);
        result(i, r)
    })
}

/// # Safety
/// `x` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: Component,
    x: *const f64,
    n: usize,
) -> Fmi2Status {
    with(c, |i| match slice(x, n) {
        Some(x) => {
            let r = i.set_states(x);
            result(i, r)
        }
        None => failed(i, "fmi2SetContinuousStates: a null array"),
    })
}

/// # Safety
/// `dx` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(c: Component, dx: *mut f64, n: usize) -> Fmi2Status {
    fill(c, "fmi2GetDerivatives", dx, n, |i, o| i.get_derivatives(o))
}

/// # Safety
/// `z` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: Component, z: *mut f64, n: usize) -> Fmi2Status {
    fill(c, "fmi2GetEventIndicators", z, n, |i, o| {
        i.get_indicators(o)
    })
}

/// # Safety
/// `x` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: Component,
    x: *mut f64,
    n: usize,
) -> Fmi2Status {
    fill(c, "fmi2GetContinuousStates", x, n, |i, o| i.get_states(o))
}

/// # Safety
/// `x` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: Component,
    x: *mut f64,
    n: usize,
) -> Fmi2Status {
    fill(c, "fmi2GetNominalsOfContinuousStates", x, n, |i, o| {
        i.get_nominals(o)
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    _vr: *const u32,
    _n: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Fmi2Status {
    with(c, |i| {
        failed(
            i,
            "this FMU holds its inputs constant over a step (canInterpolateInputs is false)",
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const u32,
    _n: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Fmi2Status {
    with(c, |i| {
        failed(
            i,
            "this FMU provides no output derivatives (maxOutputDerivativeOrder is 0)",
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi2DoStep(c: Component, t: f64, h: f64, _no_set_prior: c_int) -> Fmi2Status {
    with(c, |i| match i.do_step(t, h) {
        Ok(s) => code(s),
        Err(e) => failed(i, &e),
    })
}

#[no_mangle]
pub extern "C" fn fmi2CancelStep(c: Component) -> Fmi2Status {
    with(c, |i| {
        failed(i, "fmi2CancelStep: steps are never asynchronous here")
    })
}

const DO_STEP_STATUS: c_int = 0;
const LAST_SUCCESSFUL_TIME: c_int = 2;
const TERMINATED: c_int = 3;

/// # Safety
/// `value` points to a writable status.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Component,
    kind: c_int,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    with(c, |i| {
        if kind != DO_STEP_STATUS || value.is_null() {
            return failed(i, "fmi2GetStatus: only fmi2DoStepStatus is provided");
        }
        *value = if i.ended.is_some() { DISCARD } else { OK };
        OK
    })
}

/// # Safety
/// `value` points to a writable real.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Component,
    kind: c_int,
    value: *mut f64,
) -> Fmi2Status {
    with(c, |i| {
        if kind != LAST_SUCCESSFUL_TIME || value.is_null() {
            return failed(
                i,
                "fmi2GetRealStatus: only fmi2LastSuccessfulTime is provided",
            );
        }
        *value = i.time();
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetIntegerStatus(
    c: Component,
    _kind: c_int,
    _value: *mut c_int,
) -> Fmi2Status {
    with(c, |i| {
        failed(i, "fmi2GetIntegerStatus: no integer status is provided")
    })
}

/// # Safety
/// `value` points to a writable Boolean.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Component,
    kind: c_int,
    value: *mut c_int,
) -> Fmi2Status {
    with(c, |i| {
        if kind != TERMINATED || value.is_null() {
            return failed(i, "fmi2GetBooleanStatus: only fmi2Terminated is provided");
        }
        *value = c_int::from(i.ended.is_some() || i.mode == Mode::Terminated);
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetStringStatus(
    c: Component,
    _kind: c_int,
    _value: *mut *const c_char,
) -> Fmi2Status {
    with(c, |i| {
        failed(i, "fmi2GetStringStatus: no string status is provided")
    })
}
