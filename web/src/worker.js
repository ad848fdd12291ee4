// The page's Web Worker: it holds the WebAssembly module (roadtrain-web) and runs one request
// at a time, so the page stays responsive; the page cancels a run by ending the worker and
// starting a new one. The build puts wasm-bindgen's glue (`wasm_bindgen`) before this file.
/* global wasm_bindgen */
"use strict";

let ready = null;

// Messages from the page: {init: ArrayBuffer} once, then {id, call, args}.
self.onmessage = (event) => {
  const m = event.data;
  if (m.init) {
    const start = performance.now();
    wasm_bindgen.initSync({ module: m.init });
    ready = true;
    self.postMessage({ ready: true, init_ms: performance.now() - start });
    return;
  }
  if (!ready) {
    self.postMessage({ id: m.id, error: "the module is not loaded yet" });
    return;
  }
  const progress = (done, of) => self.postMessage({ id: m.id, progress: { done, of } });
  const start = performance.now();
  try {
    const reply = call(m.call, m.args, progress);
    reply.id = m.id;
    reply.ms = performance.now() - start;
    self.postMessage(reply);
  } catch (e) {
    self.postMessage({ id: m.id, error: String(e && e.message ? e.message : e) });
  }
};

// One call of the module's interface (crates/roadtrain-web/src/lib.rs).
function call(name, args, progress) {
  const w = wasm_bindgen;
  switch (name) {
    case "catalogue":
      return { value: JSON.parse(w.catalogue()) };
    case "check_vehicle":
      return { value: JSON.parse(w.check_vehicle(JSON.stringify(args.vehicle))) };
    case "edit_vehicle":
      return { value: w.edit_vehicle(args.text, args.key, args.value) };
    case "scene":
      return { value: JSON.parse(w.scene(JSON.stringify(args.scene), args.route || "")) };
    case "run":
      return outcome(w.run(JSON.stringify(args), progress));
    case "drive":
      return outcome(w.drive(JSON.stringify(args), progress));
    default:
      throw new Error(`no call ${name}`);
  }
}

// A run's outcome: its document, its files' text, and the zip of them all.
function outcome(o) {
  try {
    const files = {};
    for (const name of o.names()) files[name] = o.text(name);
    return { value: { document: JSON.parse(o.document()), files, zip: o.zip() } };
  } finally {
    o.free();
  }
}
