// Builds the static site into web/dist (docs/web.md): the roadtrain-web crate compiled for
// wasm32-unknown-unknown (cargo profile `web`), wasm-bindgen's glue for a classic worker,
// and the page. Every file is a classic script or plain data, so the folder works from any
// static host and from file:// (a module worker or a fetch of the .wasm would not): the
// module travels base64-encoded in roadtrain-wasm.js, and the worker's source (the glue and
// src/worker.js) as a string the page turns into a Blob worker.
//
// Usage: node build.mjs [--out DIR]. Installs the wasm32 target (rustup) and the
// wasm-bindgen-cli of the version Cargo.lock pins (cargo install) when they are missing.
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "..");
const outArg = process.argv.indexOf("--out");
const out = path.resolve(outArg > 0 ? process.argv[outArg + 1] : path.join(here, "dist"));
const target = process.env.CARGO_TARGET_DIR ? path.resolve(process.env.CARGO_TARGET_DIR) : path.join(root, "target");

function run(cmd, args, opts = {}) {
  console.log(`build: ${cmd} ${args.join(" ")}`);
  return execFileSync(cmd, args, { cwd: root, stdio: opts.capture ? ["ignore", "pipe", "inherit"] : "inherit", encoding: "utf8" });
}

function quiet(cmd, args) {
  try {
    return execFileSync(cmd, args, { cwd: root, stdio: ["ignore", "pipe", "ignore"], encoding: "utf8" });
  } catch {
    return "";
  }
}

// The wasm-bindgen version Cargo.lock pins: the CLI must be the same.
const lock = fs.readFileSync(path.join(root, "Cargo.lock"), "utf8");
const pinned = /name = "wasm-bindgen"\nversion = "([^"]+)"/.exec(lock);
if (!pinned) throw new Error("Cargo.lock pins no wasm-bindgen: is crates/roadtrain-web in the workspace?");
const version = pinned[1];

if (!quiet("rustup", ["target", "list", "--installed"]).split("\n").includes("wasm32-unknown-unknown")) {
  run("rustup", ["target", "add", "wasm32-unknown-unknown"]);
}
if (!quiet("wasm-bindgen", ["--version"]).includes(version)) {
  // Not --locked: the CLI's own lock file names crate versions some registries do not carry.
  run("cargo", ["install", "wasm-bindgen-cli", "--version", version]);
}

run("cargo", ["build", "--profile", "web", "-p", "roadtrain-web", "--target", "wasm32-unknown-unknown"]);
const wasm = path.join(target, "wasm32-unknown-unknown", "web", "roadtrain_web.wasm");
const pkg = path.join(target, "web-pkg");
fs.rmSync(pkg, { recursive: true, force: true });
run("wasm-bindgen", ["--target", "no-modules", "--no-typescript", "--out-dir", pkg, wasm]);

const glue = fs.readFileSync(path.join(pkg, "roadtrain_web.js"), "utf8");
const bytes = fs.readFileSync(path.join(pkg, "roadtrain_web_bg.wasm"));
const worker = fs.readFileSync(path.join(here, "src", "worker.js"), "utf8");

// Written beside the target and renamed into place: a failed build leaves the old site.
const tmp = fs.mkdtempSync(path.join(path.dirname(out), ".dist-"));
fs.chmodSync(tmp, 0o755);
try {
  for (const f of ["index.html", "app.js", "style.css"]) {
    fs.copyFileSync(path.join(here, "src", f), path.join(tmp, f));
  }
  // The optional base map's library (npm's leaflet, BSD-2-Clause), with its licence.
  const leaflet = path.join(here, "node_modules", "leaflet");
  if (!fs.existsSync(path.join(leaflet, "dist", "leaflet.js"))) throw new Error("leaflet is missing: run npm ci in web/ first");
  fs.mkdirSync(path.join(tmp, "leaflet", "images"), { recursive: true });
  for (const f of ["leaflet.js", "leaflet.css"]) fs.copyFileSync(path.join(leaflet, "dist", f), path.join(tmp, "leaflet", f));
  for (const f of fs.readdirSync(path.join(leaflet, "dist", "images"))) fs.copyFileSync(path.join(leaflet, "dist", "images", f), path.join(tmp, "leaflet", "images", f));
  fs.copyFileSync(path.join(leaflet, "LICENSE"), path.join(tmp, "leaflet", "LICENSE"));
  fs.writeFileSync(
    path.join(tmp, "roadtrain-wasm.js"),
    `// roadtrain-web (wasm-bindgen ${version}): the WebAssembly module, base64.\nvar ROADTRAIN_WASM_BASE64 = "${bytes.toString("base64")}";\n`,
  );
  fs.writeFileSync(
    path.join(tmp, "roadtrain-worker.js"),
    `// The worker's source: wasm-bindgen's glue, then src/worker.js.\nvar ROADTRAIN_WORKER_SOURCE = ${JSON.stringify(glue + "\n" + worker)};\n`,
  );
  fs.writeFileSync(
    path.join(tmp, "build.json"),
    JSON.stringify({ wasm_bytes: bytes.length, wasm_bindgen: version }, null, 2) + "\n",
  );
  fs.rmSync(out, { recursive: true, force: true });
  fs.renameSync(tmp, out);
} catch (e) {
  fs.rmSync(tmp, { recursive: true, force: true });
  throw e;
}
console.log(`build: the site is in ${out} (module ${(bytes.length / 1e6).toFixed(2)} MB); open ${path.join(out, "index.html")}`);
