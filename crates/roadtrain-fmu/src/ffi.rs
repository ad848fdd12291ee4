//! What the FMI 2 and FMI 3 functions share: the status codes (the same numbers in both
//! versions), the instance behind a pointer with panics caught, errors logged, values got and
//! set by value reference, and saved states behind opaque pointers.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{Instance, Saved, Status};
use crate::variables::Kind;

/// `fmi2Status` / `fmi3Status`.
pub type Code = c_int;
/// Done.
pub const OK: Code = 0;
/// Done, with a warning.
pub const WARNING: Code = 1;
/// Step not completed.
pub const DISCARD: Code = 2;
/// Failed.
pub const ERROR: Code = 3;
/// Unusable.
pub const FATAL: Code = 4;

/// The code of a status.
pub fn code(s: Status) -> Code {
    match s {
        Status::Ok => OK,
        Status::Warning => WARNING,
        Status::Discard => DISCARD,
        Status::Error => ERROR,
        Status::Fatal => FATAL,
    }
}

/// A C string as text ("" for null).
///
/// # Safety
/// `p` is null or a NUL-terminated string.
pub unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// The live instances and saved states this library made. A host holds a *handle*, never an
/// address: a number this registry hands out once and never again (not even after the object
/// is freed and its memory reused), looked up here on every call. So a freed, foreign or
/// garbage pointer (an instance freed twice, stepped after being freed, or an old handle whose
/// address a new instance now occupies) is refused instead of dereferenced. FMI leaves such
/// calls undefined; a host that makes them gets an error, not a crash or another instance.
static LIVE: std::sync::Mutex<Vec<Entry>> = std::sync::Mutex::new(Vec::new());

/// The last handle number handed out.
static LAST: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// A registered object: its handle, what it is, and where it lives.
#[derive(Clone, Copy, PartialEq, Eq)]
struct Entry {
    handle: usize,
    kind: Handle,
    address: usize,
}

/// What a registered handle is.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Handle {
    Instance,
    State,
}

fn live() -> std::sync::MutexGuard<'static, Vec<Entry>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Registers the object at `address`; its new handle, as the opaque pointer a host holds
/// (non-null, 16-byte aligned, never handed out before).
fn enter(address: usize, kind: Handle) -> *mut c_void {
    let n = LAST.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
    let handle = n.wrapping_mul(16);
    live().push(Entry {
        handle,
        kind,
        address,
    });
    handle as *mut c_void
}

/// The address behind a live handle of kind `kind`.
fn address(p: *mut c_void, kind: Handle) -> Option<usize> {
    live()
        .iter()
        .find(|e| e.handle == p as usize && e.kind == kind)
        .map(|e| e.address)
}

/// Unregisters the handle `p`; the address it stood for, if it was live.
fn release(p: *mut c_void, kind: Handle) -> Option<usize> {
    let mut l = live();
    let k = l
        .iter()
        .position(|e| e.handle == p as usize && e.kind == kind)?;
    Some(l.swap_remove(k).address)
}

/// An instance made by an instantiate function, registered; its handle.
pub fn register(inst: Instance) -> *mut c_void {
    enter(Box::into_raw(Box::new(inst)) as usize, Handle::Instance)
}

/// Frees an instance from [`register`]; a null, freed or foreign handle is left alone.
pub fn free_instance(c: *mut c_void) {
    if let Some(a) = release(c, Handle::Instance) {
        // SAFETY: `a` is the Box of an Instance that `register` made, freed once: its entry is
        // gone.
        drop(unsafe { Box::from_raw(a as *mut Instance) });
    }
}

/// Runs `f` on the instance behind `c`, catching panics; a null, freed or foreign instance
/// is an error.
pub fn with(c: *mut c_void, f: impl FnOnce(&mut Instance) -> Code) -> Code {
    let Some(a) = address(c, Handle::Instance) else {
        return ERROR;
    };
    // SAFETY: `a` is a live Instance that `register` made (its entry is still there).
    let inst = unsafe { &mut *(a as *mut Instance) };
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(s) => s,
        Err(_) => {
            inst.log(
                Status::Fatal,
                "logStatusError",
                "internal error (a panic) in roadtrain",
            );
            FATAL
        }
    }
}

/// An error's code, after logging it.
pub fn failed(inst: &Instance, message: &str) -> Code {
    code(inst.fail(message))
}

/// OK, or the error logged.
pub fn result(inst: &Instance, r: Result<(), String>) -> Code {
    match r {
        Ok(()) => OK,
        Err(e) => failed(inst, &e),
    }
}

/// A getter or setter of a type this FMU has no variables of: fine for none, an error otherwise.
pub fn none_of(c: *mut c_void, n: usize, what: &str) -> Code {
    with(c, |i| {
        if n == 0 {
            OK
        } else {
            failed(i, &format!("this FMU has no {what} variables"))
        }
    })
}

/// Reads `n` values of kind `kind` through `put`.
///
/// # Safety
/// `vr` holds `n` entries and `put` writes within a buffer of `n`.
pub unsafe fn get_values(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    kind: Kind,
    mut put: impl FnMut(usize, f64),
) -> Code {
    with(c, |i| {
        if n > 0 && vr.is_null() {
            return failed(i, "a null value-reference array");
        }
        for k in 0..n {
            match i.get(*vr.add(k), kind) {
                Ok(v) => put(k, v),
                Err(e) => return failed(i, &e),
            }
        }
        OK
    })
}

/// Sets `n` values of kind `kind` read through `take`.
///
/// # Safety
/// `vr` holds `n` entries and `take` reads within a buffer of `n`.
pub unsafe fn set_values(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    kind: Kind,
    take: impl Fn(usize) -> f64,
) -> Code {
    with(c, |i| {
        if n > 0 && vr.is_null() {
            return failed(i, "a null value-reference array");
        }
        for k in 0..n {
            if let Err(e) = i.set(*vr.add(k), kind, take(k)) {
                return failed(i, &e);
            }
        }
        OK
    })
}

/// Saves the instance's state behind `*state` (replacing a state passed back in).
///
/// # Safety
/// `state` is null or points to a state pointer (null, or from this function).
pub unsafe fn get_state(c: *mut c_void, state: *mut *mut c_void) -> Code {
    with(c, |i| {
        if state.is_null() {
            return failed(i, "get FMU state: a null state pointer");
        }
        if !(*state).is_null() {
            let Some(old) = release(*state, Handle::State) else {
                return failed(
                    i,
                    "get FMU state: the state passed in is not one of this FMU's",
                );
            };
            drop(Box::from_raw(old as *mut Saved));
        }
        *state = enter(Box::into_raw(Box::new(i.save())) as usize, Handle::State);
        OK
    })
}

/// Restores a state from [`get_state`].
///
/// # Safety
/// `state` is null or from [`get_state`] of this FMU.
pub unsafe fn set_state(c: *mut c_void, state: *mut c_void) -> Code {
    with(c, |i| {
        if state.is_null() {
            return failed(i, "set FMU state: a null state");
        }
        let Some(a) = address(state, Handle::State) else {
            return failed(
                i,
                "set FMU state: not a live state of this FMU (freed, or foreign)",
            );
        };
        let r = i.restore(&*(a as *const Saved));
        result(i, r)
    })
}

/// Frees a state from [`get_state`].
///
/// # Safety
/// `state` is null or points to a state pointer from [`get_state`] (or null).
pub unsafe fn free_state(c: *mut c_void, state: *mut *mut c_void) -> Code {
    with(c, |i| {
        if !state.is_null() && !(*state).is_null() {
            let Some(a) = release(*state, Handle::State) else {
                return failed(
                    i,
                    "free FMU state: not a live state of this FMU (freed, or foreign)",
                );
            };
            drop(Box::from_raw(a as *mut Saved));
            *state = std::ptr::null_mut();
        }
        OK
    })
}

/// The `n` values at `p` as a slice: empty for none, `None` for a null pointer to some.
///
/// # Safety
/// `p` points to `n` values that live through the call.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

/// The `n` values at `p` as a mutable slice: empty for none, `None` for a null pointer.
///
/// # Safety
/// `p` points to `n` writable values that live through the call.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

/// An out-array call: `f` fills the `n` values at `p`.
///
/// # Safety
/// `p` points to `n` writable values.
pub unsafe fn fill(
    c: *mut c_void,
    what: &str,
    p: *mut f64,
    n: usize,
    f: impl FnOnce(&mut Instance, &mut [f64]) -> Result<(), String>,
) -> Code {
    with(c, |i| match slice_mut(p, n) {
        Some(out) => {
            let r = f(i, out);
            result(i, r)
        }
        None => failed(i, &format!("{what}: a null array")),
    })
}
