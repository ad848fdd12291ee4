//! The host side the FMU tests share: a logger that keeps the FMU's messages, the FMI 2
//! callback table, and a resource directory holding a vehicle file.
#![allow(unsafe_code, dead_code)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::Mutex;

use roadtrain_fmu::instance::VEHICLE_FILE;

/// The messages the FMU has logged, oldest first.
pub static MESSAGES: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// The host's logger. FMI declares it variadic; like fmpy's, this one takes the fixed
/// arguments only, which is all the FMU passes (its messages hold no `%`).
pub unsafe extern "C" fn logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: c_int,
    _category: *const c_char,
    message: *const c_char,
) {
    let m = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    MESSAGES.lock().unwrap().push(m);
}

/// FMI 2's callback table (fmi2CallbackFunctions): the logger, nothing else.
#[repr(C)]
pub struct Callbacks {
    pub logger:
        unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    pub allocate: *const c_void,
    pub free: *const c_void,
    pub step_finished: *const c_void,
    pub env: *mut c_void,
}

impl Callbacks {
    /// The table with [`logger`] and null for the rest.
    pub fn with_logger() -> Self {
        Callbacks {
            logger,
            allocate: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            env: std::ptr::null_mut(),
        }
    }
}

/// The last message logged (empty if none).
pub fn last_message() -> String {
    MESSAGES.lock().unwrap().last().cloned().unwrap_or_default()
}

/// A resource directory holding `text` as the vehicle file, and its `file://` location.
pub fn resources(text: &str) -> (tempfile::TempDir, CString) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(VEHICLE_FILE), text).unwrap();
    let location = CString::new(format!("file://{}", dir.path().display())).unwrap();
    (dir, location)
}
