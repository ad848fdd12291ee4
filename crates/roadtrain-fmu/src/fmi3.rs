//! The FMI 3.0 functions (`fmi3Functions.h`): Co-Simulation and Model Exchange over
//! [`Instance`], every other function of the standard present and answering `fmi3Error` with
//! a logged reason (Scheduled Execution, clocks, arrays of other types), so any importer can
//! bind the binary.

use std::ffi::{c_char, c_int, c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::ffi::{
    code, failed, fill, free_state, get_state, none_of, result, set_state, slice, slice_mut, text,
    with, Code as Fmi3Status, OK,
};
use crate::instance::{Instance, Interface, Mode, Status};
use crate::variables::Kind;

type Inst = *mut c_void;
type LogMessage = Option<
    unsafe extern "C" fn(
        env: *mut c_void,
        status: Fmi3Status,
        category: *const c_char,
        message: *const c_char,
    ),
>;

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi3SetDebugLogging(
    c: Inst,
    logging_on: bool,
    _n: usize,
    _categories: *const *const c_char,
) -> Fmi3Status {
    with(c, |i| {
        i.logging_on = logging_on;
        OK
    })
}

/// # Safety
/// The arguments as `fmi3InstantiateCoSimulation` takes them.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    _event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate: *const u32,
    _n_required_intermediate: usize,
    env: *mut c_void,
    log_message: LogMessage,
    _intermediate_update: *mut c_void,
) -> Inst {
    instantiate(
        Interface::CoSimulation,
        instance_name,
        token,
        resource_path,
        logging_on,
        env,
        log_message,
    )
}

/// # Safety
/// The arguments as `fmi3InstantiateModelExchange` takes them.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    env: *mut c_void,
    log_message: LogMessage,
) -> Inst {
    instantiate(
        Interface::ModelExchange,
        instance_name,
        token,
        resource_path,
        logging_on,
        env,
        log_message,
    )
}

/// An instance for `interface`, or null with the reason logged.
unsafe fn instantiate(
    interface: Interface,
    instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    logging_on: bool,
    env: *mut c_void,
    log_message: LogMessage,
) -> Inst {
    let name = text(instance_name);
    let log = move |status: Status, category: &str, message: &str| {
        if let Some(l) = log_message {
            let cat = CString::new(category).unwrap_or_default();
            let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
            l(env, code(status), cat.as_ptr(), msg.as_ptr());
        }
    };
    let made = catch_unwind(AssertUnwindSafe(|| {
        let dir = Instance::resource_dir(&text(resource_path));
        let t = text(token);
        Instance::new(&name, interface, &dir, Some(&t), Box::new(log))
    }));
    match made {
        Ok(Ok(mut inst)) => {
            inst.logging_on = logging_on;
            crate::ffi::register(inst) as Inst
        }
        Ok(Err(e)) => {
            log(Status::Error, "logStatusError", &e);
            std::ptr::null_mut()
        }
        Err(_) => std::ptr::null_mut(),
    }
}

/// # Safety
/// `c` from an `fmi3Instantiate…`, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: Inst) {
    crate::ffi::free_instance(c);
}

#[no_mangle]
pub extern "C" fn fmi3EnterInitializationMode(
    c: Inst,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: bool,
    _stop_time: f64,
) -> Fmi3Status {
    with(c, |i| {
        let r = i.setup(start_time).and_then(|()| i.enter_initialization());
        result(i, r)
    })
}

#[no_mangle]
pub extern "C" fn fmi3ExitInitializationMode(c: Inst) -> Fmi3Status {
    with(c, |i| {
        let r = i.exit_initialization();
        result(i, r)
    })
}

#[no_mangle]
pub extern "C" fn fmi3EnterStepMode(c: Inst) -> Fmi3Status {
    with(c, |i| {
        if i.mode == Mode::Step {
            OK
        } else {
            failed(
                i,
                "fmi3EnterStepMode: only after fmi3ExitInitializationMode",
            )
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi3Terminate(c: Inst) -> Fmi3Status {
    with(c, |i| {
        let r = i.terminate();
        result(i, r)
    })
}

#[no_mangle]
pub extern "C" fn fmi3Reset(c: Inst) -> Fmi3Status {
    with(c, |i| {
        i.reset();
        OK
    })
}

/// FMI 3 passes the values' count beside the value references': for scalars they agree.
fn counts_differ(c: Inst, n: usize, n_values: usize) -> Option<Fmi3Status> {
    (n_values != n).then(|| {
        with(c, |i| {
            failed(i, &format!("{n_values} values for {n} scalar variables"))
        })
    })
}

/// # Safety
/// `vr` holds `n` entries and `put` writes within a buffer of `n_values`.
unsafe fn get_values(
    c: Inst,
    vr: *const u32,
    n: usize,
    n_values: usize,
    kind: Kind,
    put: impl FnMut(usize, f64),
) -> Fmi3Status {
    if let Some(e) = counts_differ(c, n, n_values) {
        return e;
    }
    crate::ffi::get_values(c, vr, n, kind, put)
}

/// # Safety
/// `vr` holds `n` entries and `take` reads within a buffer of `n_values`.
unsafe fn set_values(
    c: Inst,
    vr: *const u32,
    n: usize,
    n_values: usize,
    kind: Kind,
    take: impl Fn(usize) -> f64,
) -> Fmi3Status {
    if let Some(e) = counts_differ(c, n, n_values) {
        return e;
    }
    crate::ffi::set_values(c, vr, n, kind, take)
}

/// # Safety
/// `vr` holds `n` entries, `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: Inst,
    vr: *const u32,
    n: usize,
    values: *mut f64,
    n_values: usize,
) -> Fmi3Status {
    get_values(c, vr, n, n_values, Kind::Real, |k, v| *values.add(k) = v)
}

/// # Safety
/// `vr` holds `n` entries, `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: Inst,
    vr: *const u32,
    n: usize,
    values: *const f64,
    n_values: usize,
) -> Fmi3Status {
    set_values(c, vr, n, n_values, Kind::Real, |k| *values.add(k))
}

/// # Safety
/// `vr` holds `n` entries, `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: Inst,
    vr: *const u32,
    n: usize,
    values: *mut i32,
    n_values: usize,
) -> Fmi3Status {
    get_values(c, vr, n, n_values, Kind::Integer, |k, v| {
        *values.add(k) = v as i32
    })
}

/// # Safety
/// `vr` holds `n` entries, `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: Inst,
    vr: *const u32,
    n: usize,
    values: *const i32,
    n_values: usize,
) -> Fmi3Status {
    set_values(c, vr, n, n_values, Kind::Integer, |k| {
        f64::from(*values.add(k))
    })
}

/// # Safety
/// `vr` holds `n` entries, `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: Inst,
    vr: *const u32,
    n: usize,
    values: *mut bool,
    n_values: usize,
) -> Fmi3Status {
    get_values(c, vr, n, n_values, Kind::Boolean, |k, v| {
        *values.add(k) = v != 0.0
    })
}

/// # Safety
/// `vr` holds `n` entries, `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: Inst,
    vr: *const u32,
    n: usize,
    values: *const bool,
    n_values: usize,
) -> Fmi3Status {
    set_values(c, vr, n, n_values, Kind::Boolean, |k| {
        if *values.add(k) {
            1.0
        } else {
            0.0
        }
    })
}

/// Getters and setters of types this FMU has no variables of: fine for zero variables, an
/// error naming the type otherwise.
macro_rules! no_variables_of {
    ($($name:ident: $ty:ty, $what:literal;)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(c: Inst, _vr: *const u32, n: usize, _values: $ty, _n_values: usize) -> Fmi3Status {
            none_of(c, n, $what)
        }
    )*};
}

no_variables_of! {
    fmi3GetFloat32: *mut f32, "Float32";
    fmi3SetFloat32: *const f32, "Float32";
    fmi3GetInt8: *mut i8, "Int8";
    fmi3SetInt8: *const i8, "Int8";
    fmi3GetUInt8: *mut u8, "UInt8";
    fmi3SetUInt8: *const u8, "UInt8";
    fmi3GetInt16: *mut i16, "Int16";
    fmi3SetInt16: *const i16, "Int16";
    fmi3GetUInt16: *mut u16, "UInt16";
    fmi3SetUInt16: *const u16, "UInt16";
    fmi3GetUInt32: *mut u32, "UInt32";
    fmi3SetUInt32: *const u32, "UInt32";
    fmi3GetInt64: *mut i64, "Int64";
    fmi3SetInt64: *const i64, "Int64";
    fmi3GetUInt64: *mut u64, "UInt64";
    fmi3SetUInt64: *const u64, "UInt64";
    fmi3GetString: *mut *const c_char, "String";
    fmi3SetString: *const *const c_char, "String";
}

#[no_mangle]
pub extern "C" fn fmi3GetBinary(
    c: Inst,
    _vr: *const u32,
    n: usize,
    _sizes: *mut usize,
    _values: *mut *const u8,
    _nv: usize,
) -> Fmi3Status {
    none_of(c, n, "Binary")
}

#[no_mangle]
pub extern "C" fn fmi3SetBinary(
    c: Inst,
    _vr: *const u32,
    n: usize,
    _sizes: *const usize,
    _values: *const *const u8,
    _nv: usize,
) -> Fmi3Status {
    none_of(c, n, "Binary")
}

#[no_mangle]
pub extern "C" fn fmi3GetClock(
    c: Inst,
    _vr: *const u32,
    n: usize,
    _values: *mut bool,
) -> Fmi3Status {
    none_of(c, n, "Clock")
}

#[no_mangle]
pub extern "C" fn fmi3SetClock(
    c: Inst,
    _vr: *const u32,
    n: usize,
    _values: *const bool,
) -> Fmi3Status {
    none_of(c, n, "Clock")
}

#[no_mangle]
pub extern "C" fn fmi3GetNumberOfVariableDependencies(
    c: Inst,
    _vr: u32,
    _n: *mut usize,
) -> Fmi3Status {
    with(c, |i| {
        failed(
            i,
            "this FMU does not give variable dependencies (every output depends on every input)",
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi3GetVariableDependencies(
    c: Inst,
    _dependent: u32,
    _e1: *mut usize,
    _independents: *mut u32,
    _e2: *mut usize,
    _kinds: *mut c_int,
    _n: usize,
) -> Fmi3Status {
    with(c, |i| {
        failed(
            i,
            "this FMU does not give variable dependencies (every output depends on every input)",
        )
    })
}

/// # Safety
/// `state` points to a writable state pointer.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: Inst, state: *mut *mut c_void) -> Fmi3Status {
    get_state(c, state)
}

/// # Safety
/// `state` from `fmi3GetFMUState` of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: Inst, state: *mut c_void) -> Fmi3Status {
    set_state(c, state)
}

/// # Safety
/// `state` points to a state from `fmi3GetFMUState` (or null).
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Inst, state: *mut *mut c_void) -> Fmi3Status {
    free_state(c, state)
}

/// Functions for capabilities this FMU does not declare: an error with the reason.
macro_rules! not_provided {
    ($($name:ident($($arg:ident: $ty:ty),*) => $why:literal;)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(c: Inst, $($arg: $ty),*) -> Fmi3Status {
            $(let _ = $arg;)*
            with(c, |i| failed(i, concat!(stringify!($name), ": ", $why)))
        }
    )*};
}

not_provided! {
    fmi3SerializedFMUStateSize(s: *mut c_void, size: *mut usize) => "this FMU cannot serialise its state (canSerializeFMUState is false)";
    fmi3SerializeFMUState(s: *mut c_void, b: *mut u8, size: usize) => "this FMU cannot serialise its state (canSerializeFMUState is false)";
    fmi3DeserializeFMUState(b: *const u8, size: usize, s: *mut *mut c_void) => "this FMU cannot serialise its state (canSerializeFMUState is false)";
    fmi3GetAdjointDerivative(u: *const u32, nu: usize, k: *const u32, nk: usize, seed: *const f64, ns: usize, sens: *mut f64, nsens: usize) => "no adjoint derivatives";
    fmi3EnterConfigurationMode() => "this FMU has no structural parameters";
    fmi3ExitConfigurationMode() => "this FMU has no structural parameters";
    fmi3GetIntervalDecimal(vr: *const u32, n: usize, intervals: *mut f64, q: *mut c_int) => "this FMU has no clocks";
    fmi3GetIntervalFraction(vr: *const u32, n: usize, counters: *mut u64, resolutions: *mut u64, q: *mut c_int) => "this FMU has no clocks";
    fmi3GetShiftDecimal(vr: *const u32, n: usize, shifts: *mut f64) => "this FMU has no clocks";
    fmi3GetShiftFraction(vr: *const u32, n: usize, counters: *mut u64, resolutions: *mut u64) => "this FMU has no clocks";
    fmi3SetIntervalDecimal(vr: *const u32, n: usize, intervals: *const f64) => "this FMU has no clocks";
    fmi3SetIntervalFraction(vr: *const u32, n: usize, counters: *const u64, resolutions: *const u64) => "this FMU has no clocks";
    fmi3SetShiftDecimal(vr: *const u32, n: usize, shifts: *const f64) => "this FMU has no clocks";
    fmi3SetShiftFraction(vr: *const u32, n: usize, counters: *const u64, resolutions: *const u64) => "this FMU has no clocks";
    fmi3EvaluateDiscreteStates() => "this FMU has no event mode (hasEventMode is false)";
    fmi3GetOutputDerivatives(vr: *const u32, n: usize, orders: *const i32, values: *mut f64, nv: usize) => "no output derivatives (maxOutputDerivativeOrder is 0)";
    fmi3ActivateModelPartition(clock: u32, t: f64) => "co-simulation only: no scheduled execution";
}

/// # Safety
/// The out-pointers are writable (or null).
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: Inst,
    need_update: *mut bool,
    terminate: *mut bool,
    nominals_changed: *mut bool,
    values_changed: *mut bool,
    next_event_defined: *mut bool,
    next_event: *mut f64,
) -> Fmi3Status {
    with(c, |i| {
        let (end, changed, next) = if i.interface == Interface::ModelExchange {
            match i.update_discrete_states() {
                Ok(u) => u,
                Err(e) => return failed(i, &e),
            }
        } else {
            (i.ended.is_some(), false, None)
        };
        for (p, v) in [
            (need_update, false),
            (nominals_changed, false),
            (values_changed, changed),
            (next_event_defined, next.is_some()),
            (terminate, end),
        ] {
            if !p.is_null() {
                *p = v;
            }
        }
        if let (false, Some(t)) = (next_event.is_null(), next) {
            *next_event = t;
        }
        OK
    })
}

#[no_mangle]
pub extern "C" fn fmi3EnterEventMode(c: Inst) -> Fmi3Status {
    with(c, |i| {
        if i.interface == Interface::CoSimulation {
            return failed(i, "fmi3EnterEventMode: this co-simulation FMU has no event mode (hasEventMode is false)");
        }
        let r = i.enter_event_mode();
        result(i, r)
    })
}

#[no_mangle]
pub extern "C" fn fmi3EnterContinuousTimeMode(c: Inst) -> Fmi3Status {
    with(c, |i| {
        let r = i.enter_continuous_time_mode();
        result(i, r)
    })
}

/// # Safety
/// The out-pointers are writable (or null).
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: Inst,
    _no_set_prior: bool,
    enter_event_mode: *mut bool,
    terminate: *mut bool,
) -> Fmi3Status {
    with(c, |i| match i.completed_integrator_step() {
        Ok((event, end)) => {
            if !enter_event_mode.is_null() {
                *enter_event_mode = event;
            }
            if !terminate.is_null() {
                *terminate = end;
            }
            OK
        }
        Err(e) => failed(i, &e),
    })
}

#[no_mangle]
pub extern "C" fn fmi3SetTime(c: Inst, t: f64) -> Fmi3Status {
    with(c, |i| {
        let r = i.set_time(t);
        result(i, r)
    })
}

/// # Safety
/// `x` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(c: Inst, x: *const f64, n: usize) -> Fmi3Status {
    with(c, |i| match slice(x, n) {
        Some(x) => {
            let r = i.set_states(x);
            result(i, r)
        }
        None => failed(i, "fmi3SetContinuousStates: a null array"),
    })
}

/// # Safety
/// `dx` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    c: Inst,
    dx: *mut f64,
    n: usize,
) -> Fmi3Status {
    fill(c, "fmi3GetContinuousStateDerivatives", dx, n, |i, o| {
        i.get_derivatives(o)
    })
}

/// # Safety
/// `z` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(c: Inst, z: *mut f64, n: usize) -> Fmi3Status {
    fill(c, "fmi3GetEventIndicators", z, n, |i, o| {
        i.get_indicators(o)
    })
}

/// # Safety
/// `x` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(c: Inst, x: *mut f64, n: usize) -> Fmi3Status {
    fill(c, "fmi3GetContinuousStates", x, n, |i, o| i.get_states(o))
}

/// # Safety
/// `x` holds `n` values.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    c: Inst,
    x: *mut f64,
    n: usize,
) -> Fmi3Status {
    fill(c, "fmi3GetNominalsOfContinuousStates", x, n, |i, o| {
        i.get_nominals(o)
    })
}

/// # Safety
/// `n` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: Inst, n: *mut usize) -> Fmi3Status {
    count(
        c,
        n,
        "fmi3GetNumberOfEventIndicators",
        Instance::indicator_count,
    )
}

/// # Safety
/// `n` is writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: Inst, n: *mut usize) -> Fmi3Status {
    count(
        c,
        n,
        "fmi3GetNumberOfContinuousStates",
        Instance::state_count,
    )
}

/// A count call `what`: `f`'s number written to `n`.
unsafe fn count(
    c: Inst,
    n: *mut usize,
    what: &str,
    f: fn(&mut Instance) -> Result<usize, String>,
) -> Fmi3Status {
    with(c, |i| match (f(i), n.is_null()) {
        (Ok(k), false) => {
            *n = k;
            OK
        }
        (Err(e), _) => failed(i, &e),
        (_, true) => failed(i, &format!("{what}: a null pointer")),
    })
}

/// # Safety
/// The arrays hold the numbers of values given.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: Inst,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Fmi3Status {
    with(c, |i| {
        let (Some(u), Some(k), Some(s), Some(out)) = (
            slice(unknowns, n_unknowns),
            slice(knowns, n_knowns),
            slice(seed, n_seed),
            slice_mut(sensitivity, n_sensitivity),
        ) else {
            return failed(i, "fmi3GetDirectionalDerivative: a null array");
        };
        if s.len() != k.len() || out.len() != u.len() {
            return failed(
                i,
                "fmi3GetDirectionalDerivative: one seed per known and one sensitivity per unknown (scalar variables)",
            );
        }
        let r = i.directional_derivative(u, k, s, out);
        result(i, r)
    })
}

/// # Safety
/// The out-pointers are writable (or null).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    c: Inst,
    t: f64,
    h: f64,
    _no_set_prior: bool,
    event_handling_needed: *mut bool,
    terminate: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    with(c, |i| {
        let s = match i.do_step(t, h) {
            Ok(s) => s,
            Err(e) => return failed(i, &e),
        };
        let ended = s == Status::Discard;
        if !event_handling_needed.is_null() {
            *event_handling_needed = false;
        }
        if !terminate.is_null() {
            *terminate = ended;
        }
        if !early_return.is_null() {
            *early_return = ended;
        }
        if !last_successful_time.is_null() {
            *last_successful_time = i.time();
        }
        // FMI 3: the run's end inside the step is an early return asking to terminate.
        OK
    })
}

/// # Safety
/// Never callable: this FMU has no scheduled execution.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    _env: *mut c_void,
    _log: LogMessage,
    _clock_update: *mut c_void,
    _lock: *mut c_void,
    _unlock: *mut c_void,
) -> Inst {
    std::ptr::null_mut()
}
