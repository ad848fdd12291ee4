//! roadtrain in a browser: the library and its report writers compiled to WebAssembly
//! (`wasm32-unknown-unknown`), behind a JSON interface the page's Web Worker calls
//! (`web/`, docs/web.md). The physics is the native build's; the worker runs on one thread,
//! where the command line runs the assessment's manoeuvres side by side.
//!
//! - [`request`]: what the page asks for, checked as the command line checks its flags;
//! - [`bench`]: the runs — the catalogue, a vehicle's check and edit, an assessment or one
//!   manoeuvre, a scene's paths, a drive;
//! - [`outcome`]: what a run gives back — the document the page reads and the files it offers.
//!
//! The functions below are the page's interface: each takes and returns JSON text, and a
//! long run calls `progress(done, of)` as it goes.

pub mod bench;
pub mod outcome;
pub mod request;

use outcome::Outcome;
use wasm_bindgen::prelude::*;

/// An error for the page: the message with its causes, as the command line prints them.
fn page_error(e: anyhow::Error) -> JsError {
    JsError::new(&format!("{e:#}"))
}

/// The catalogue (JSON): presets, manoeuvres, rule sets, directions.
#[wasm_bindgen]
pub fn catalogue() -> String {
    bench::catalogue().to_string()
}

/// A vehicle's check (JSON in: `{"preset": NAME}` or `{"file", "text", "tyres"}`; JSON out:
/// `ok`, the name and main figures or the library's messages, the form's fields).
#[wasm_bindgen]
pub fn check_vehicle(vehicle: &str) -> Result<String, JsError> {
    let v = request::parse("vehicle", vehicle).map_err(page_error)?;
    Ok(bench::check_vehicle(&v).to_string())
}

/// The vehicle file `text` with the numeric field `key` set to `value`.
#[wasm_bindgen]
pub fn edit_vehicle(text: &str, key: &str, value: f64) -> Result<String, JsError> {
    bench::edit_vehicle(text, key, value).map_err(page_error)
}

/// The manoeuvres' progress callback, for the call in flight (the worker runs one at a time).
#[cfg(target_arch = "wasm32")]
mod progress {
    use std::cell::{Cell, RefCell};

    thread_local! {
        static CALLBACK: RefCell<Option<js_sys::Function>> = const { RefCell::new(None) };
        static DONE: Cell<usize> = const { Cell::new(0) };
    }

    /// Calls `f` with `callback` as the progress callback.
    pub fn with<T>(callback: &js_sys::Function, f: impl FnOnce() -> T) -> T {
        CALLBACK.with(|c| *c.borrow_mut() = Some(callback.clone()));
        DONE.with(|d| d.set(0));
        let out = f();
        CALLBACK.with(|c| *c.borrow_mut() = None);
        out
    }

    /// Reports `done` of `of` (`of` 0: one more done, of an unknown number).
    pub fn report(done: usize, of: usize) {
        let done = if of == 0 {
            DONE.with(|d| {
                d.set(d.get() + 1);
                d.get()
            })
        } else {
            done
        };
        CALLBACK.with(|c| {
            if let Some(f) = c.borrow().as_ref() {
                let _ = f.call2(
                    &wasm_bindgen::JsValue::NULL,
                    &(done as f64).into(),
                    &(of as f64).into(),
                );
            }
        });
    }
}

/// The native build has no page to report to.
#[cfg(not(target_arch = "wasm32"))]
mod progress {
    pub fn with<T>(_: &js_sys::Function, f: impl FnOnce() -> T) -> T {
        f()
    }

    pub fn report(_: usize, _: usize) {}
}

/// An assessment, or one manoeuvre's run (JSON in: vehicle, settings, `manoeuvre`, `date`);
/// `progress(done, 0)` after each manoeuvre.
#[wasm_bindgen]
pub fn run(request: &str, progress: &js_sys::Function) -> Result<Outcome, JsError> {
    let r = request::parse("run", request).map_err(page_error)?;
    progress::with(progress, || bench::run(&r, &|| progress::report(0, 0))).map_err(page_error)
}

/// A scene's paths (JSON in: `{"file", "text"}` and, for OpenDRIVE, the route).
#[wasm_bindgen]
pub fn scene(scene: &str, route: &str) -> Result<String, JsError> {
    let s = request::parse("scene", scene).map_err(page_error)?;
    Ok(bench::scene(&s, route).map_err(page_error)?.to_string())
}

/// A drive of several vehicles along a scene's path (JSON in: scene, path, vehicles,
/// `speed_kmh`, `reverse`); `progress(done, of)` after each vehicle.
#[wasm_bindgen]
pub fn drive(request: &str, progress: &js_sys::Function) -> Result<Outcome, JsError> {
    let r = request::parse("drive", request).map_err(page_error)?;
    progress::with(progress, || bench::drive(&r, &progress::report)).map_err(page_error)
}
