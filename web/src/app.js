// The page: picks a vehicle, runs a test or a drive in the worker, and shows the results.
// Everything runs here; nothing is sent anywhere (the one request out is the optional base
// map's tiles, when the user ticks it). Sections: the worker; the vehicle; the test and its
// results (measures, plan view, time plots, animation, downloads); the scene, its waypoints,
// base map and drive; deep links.
/* global ROADTRAIN_WASM_BASE64, ROADTRAIN_WORKER_SOURCE, L */
"use strict";

const $ = (id) => document.getElementById(id);
const state = { catalogue: null, vehicle: null, vehicleText: null, run: null, scene: null, sceneLocal: true, waypoints: [], drive: null, map: null };

// ---- The worker --------------------------------------------------------------------------

const wasmBytes = Uint8Array.from(atob(ROADTRAIN_WASM_BASE64), (c) => c.charCodeAt(0));
const workerUrl = URL.createObjectURL(new Blob([ROADTRAIN_WORKER_SOURCE], { type: "text/javascript" }));
let worker = null;
let workerReady = null;
let nextId = 1;
const pending = new Map();

function startWorker() {
  worker = new Worker(workerUrl);
  workerReady = new Promise((resolve, reject) => {
    worker.onmessage = (event) => {
      const m = event.data;
      if (m.ready) {
        state.initMs = m.init_ms;
        resolve();
        return;
      }
      const p = pending.get(m.id);
      if (!p) return;
      if (m.progress) {
        p.onProgress(m.progress);
        return;
      }
      pending.delete(m.id);
      if (m.error !== undefined) p.reject(new Error(m.error));
      else p.resolve({ value: m.value, ms: m.ms });
    };
    worker.onerror = (e) => reject(new Error(e.message));
  });
  worker.postMessage({ init: wasmBytes });
}

// Calls the module in the worker; resolves to {value, ms}.
async function call(name, args, onProgress = () => {}) {
  await workerReady;
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve, reject, onProgress });
    worker.postMessage({ id, call: name, args });
  });
}

// Ends the run in flight: the worker is ended and a new one started.
function cancel() {
  worker.terminate();
  for (const p of pending.values()) p.reject(new Error("cancelled"));
  pending.clear();
  startWorker();
}

function status(text) {
  $("status").textContent = text;
}

// ---- Helpers -----------------------------------------------------------------------------

function option(select, value, text, selected = false) {
  const o = document.createElement("option");
  o.value = value;
  o.textContent = text;
  o.selected = selected;
  select.append(o);
}

function number(v, digits = 3) {
  if (v === null || v === undefined) return "";
  if (typeof v !== "number") return String(v);
  return Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(3) : v.toFixed(digits);
}

function download(list, name, data, type) {
  const blob = data instanceof Blob ? data : new Blob([data], { type });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.textContent = name;
  const li = document.createElement("li");
  li.append(a);
  list.append(li);
}

function mime(name) {
  if (name.endsWith(".json") || name.endsWith(".geojson")) return "application/json";
  if (name.endsWith(".csv")) return "text/csv";
  if (name.endsWith(".svg")) return "image/svg+xml";
  if (name.endsWith(".html")) return "text/html";
  return "text/plain";
}

function readFile(file) {
  return new Promise((resolve, reject) => {
    const r = new FileReader();
    r.onload = () => resolve(r.result);
    r.onerror = () => reject(r.error);
    r.readAsText(file);
  });
}

// ---- The vehicle -------------------------------------------------------------------------

async function checkVehicle() {
  const { value } = await call("check_vehicle", { vehicle: state.vehicle });
  const errors = $("vehicle-errors");
  if (value.ok) {
    errors.hidden = true;
    errors.textContent = "";
    $("vehicle-summary").textContent =
      `${value.name}: ${value.units} units, ${(value.mass_kg / 1000).toFixed(1)} t, ${value.length_m.toFixed(2)} m long (${value.file})`;
  } else {
    errors.hidden = false;
    errors.textContent = value.errors.join("\n");
    $("vehicle-summary").textContent = "The vehicle file has errors: mend them in the file or in the form below.";
  }
  $("run").disabled = !value.ok;
  showFields(value.fields || []);
  return value.ok;
}

function showFields(fields) {
  const box = $("fields");
  box.replaceChildren();
  for (const f of fields) {
    const id = `field-${f.key.replace(/[^a-z0-9]/gi, "-")}`;
    const label = document.createElement("label");
    label.htmlFor = id;
    label.textContent = f.key;
    const input = document.createElement("input");
    input.type = "number";
    input.id = id;
    input.step = "any";
    input.value = f.value;
    input.dataset.key = f.key;
    input.addEventListener("change", () => editField(f.key, Number(input.value)));
    const row = document.createElement("div");
    row.className = "field";
    row.append(label, input);
    box.append(row);
  }
}

async function editField(key, value) {
  try {
    const text = (await call("edit_vehicle", { text: currentText(), key, value })).value;
    const file = state.vehicle.file || `${state.vehicle.preset}-edited.toml`;
    state.vehicle = { file, text, tyres: state.vehicle.tyres || {} };
    await checkVehicle();
  } catch (e) {
    $("vehicle-errors").hidden = false;
    $("vehicle-errors").textContent = e.message;
  }
}

function currentText() {
  if (state.vehicle.text) return state.vehicle.text;
  return state.catalogue.presets.find((p) => p.name === state.vehicle.preset).text;
}

async function loadVehicleFiles(files) {
  const list = [...files];
  const toml = list.find((f) => f.name.endsWith(".toml"));
  if (!toml) {
    $("vehicle-errors").hidden = false;
    $("vehicle-errors").textContent = "No vehicle file (.toml) among the files given.";
    return;
  }
  const tyres = {};
  for (const f of list.filter((f) => f.name.endsWith(".tir"))) tyres[f.name] = await readFile(f);
  state.vehicle = { file: toml.name, text: await readFile(toml), tyres };
  driveVehicles();
  await checkVehicle();
}

function choosePreset(name) {
  $("preset").value = name;
  state.vehicle = { preset: name };
  return checkVehicle();
}

// ---- The test and its results ------------------------------------------------------------

function settings() {
  const s = { rules: $("rules").value, mu: Number($("mu").value), direction: $("direction").value };
  if ($("level").value) s.level = Number($("level").value);
  return s;
}

async function runTest() {
  const manoeuvre = $("manoeuvre").value || null;
  const request = { vehicle: state.vehicle, settings: settings(), manoeuvre, date: new Date().toISOString().slice(0, 19) + "Z" };
  const planned = manoeuvre ? ($("direction").value === "both" ? 2 : 1) : 0;
  const bar = $("progress");
  bar.value = 0;
  bar.max = planned || 1;
  $("run").disabled = true;
  $("cancel").disabled = false;
  status(manoeuvre ? `Running ${manoeuvre}…` : "Running the assessment…");
  const t0 = performance.now();
  const tick = setInterval(() => ($("elapsed").textContent = `${((performance.now() - t0) / 1000).toFixed(1)} s`), 200);
  try {
    const { value, ms } = await call("run", request, (p) => {
      if (!planned) bar.removeAttribute("value");
      else bar.value = p.done;
    });
    state.run = value;
    showRun(value, manoeuvre);
    status(`${manoeuvre || "Assessment"} done in ${(ms / 1000).toFixed(2)} s.`);
    document.body.dataset.runMs = ms.toFixed(1);
  } catch (e) {
    status(e.message === "cancelled" ? "Cancelled." : `The run failed: ${e.message}`);
  } finally {
    clearInterval(tick);
    bar.value = bar.max;
    $("run").disabled = false;
    $("cancel").disabled = true;
  }
}

const STANDING_WORDS = { true: "confirmed", false: "to be confirmed" };

function verdictText(m) {
  if (m.status === "did_not_complete") return "did not complete";
  if (m.status === "not_measured") return "not measured";
  if (m.status === "implausible") return "implausible";
  if (m.pass === true) return "PASS";
  if (m.pass === false) return "FAIL";
  return "—";
}

function showRun(value, manoeuvre) {
  const summary = value.document;
  $("results").hidden = false;
  $("measures-caption").textContent =
    `${summary.vehicle}: ${manoeuvre ? `the measures of ${manoeuvre}` : "the assessment"}, by ${summary.rules.title}`;
  const body = $("measures").tBodies[0];
  body.replaceChildren();
  for (const [id, m] of Object.entries(summary.measures)) {
    const tr = document.createElement("tr");
    tr.dataset.measure = id;
    if (m.value !== null) tr.dataset.value = String(m.value);
    const verdict = verdictText(m);
    tr.className = verdict === "PASS" ? "pass" : verdict === "FAIL" ? "fail" : "none";
    const cells = [
      [m.name, m.how],
      [m.value !== null ? number(m.value) : m.status === "at_least" ? `≥ ${number(m.bound)}` : "", m.why || ""],
      [m.unit],
      [number(m.limit)],
      [m.limit === null ? "" : `${STANDING_WORDS[m.limit_confirmed]}: ${m.limit_source}`],
      [m.level === null ? "" : String(m.level)],
      [verdict, m.why || ""],
    ];
    for (const [text, title] of cells) {
      const td = document.createElement("td");
      td.textContent = text;
      if (title) td.title = title;
      tr.append(td);
    }
    tr.cells[6].dataset.verdict = verdict;
    body.append(tr);
  }
  showPlan(value.files);
  showPlots(value.files);
  const anim = Object.keys(value.files).find((n) => n.endsWith(".animation.svg"));
  $("animation-box").hidden = !anim;
  $("animation").innerHTML = anim ? value.files[anim] : "";
  const list = $("downloads");
  list.replaceChildren();
  const names = Object.keys(value.files).sort((a, b) => rank(a) - rank(b) || a.localeCompare(b));
  download(list, manoeuvre ? `${manoeuvre}.zip` : "assessment.zip", new Blob([value.zip], { type: "application/zip" }));
  for (const n of names) download(list, n, value.files[n], mime(n));
  const report = value.files["report.html"];
  $("report-box").hidden = !report;
  if (report) $("report").srcdoc = report;
}

function rank(name) {
  return ["summary.json", "report.html"].includes(name) ? 0 : name.endsWith(".csv") ? 1 : 2;
}

// The plan view: the first swept path's drawing, panned and zoomed through its viewBox (the
// drawing's own scale bar and axes zoom with it).
function showPlan(files) {
  const name = Object.keys(files).find((n) => n.startsWith("swept-path-") && n.endsWith(".svg"));
  $("plan-box").hidden = !name;
  if (!name) return;
  const box = $("plan");
  box.innerHTML = files[name].replace(/^<\?xml[^>]*>\s*/, "");
  panZoom(box, box.querySelector("svg"), { in: $("zoom-in"), out: $("zoom-out"), reset: $("zoom-reset") });
}

// Pans (drag, arrow keys) and zooms (wheel, + and −, the buttons) `svg` in `box` through its
// viewBox; a press that does not move (4 px) is a click, passed to `onClick` in SVG units.
function panZoom(box, svg, buttons, onClick) {
  const base = svg.getAttribute("viewBox").split(/\s+/).map(Number);
  let view = [...base];
  const apply = () => svg.setAttribute("viewBox", view.map((v) => v.toFixed(2)).join(" "));
  const zoom = (f, cx = view[0] + view[2] / 2, cy = view[1] + view[3] / 2) => {
    view = [cx - (cx - view[0]) * f, cy - (cy - view[1]) * f, view[2] * f, view[3] * f];
    apply();
  };
  const toSvg = (e) => {
    const p = new DOMPoint(e.clientX, e.clientY).matrixTransform(svg.getScreenCTM().inverse());
    return [p.x, p.y];
  };
  buttons.in.onclick = () => zoom(1 / 1.25);
  buttons.out.onclick = () => zoom(1.25);
  buttons.reset.onclick = () => {
    view = [...base];
    apply();
  };
  svg.addEventListener("wheel", (e) => {
    e.preventDefault();
    const [cx, cy] = toSvg(e);
    zoom(e.deltaY < 0 ? 1 / 1.15 : 1.15, cx, cy);
  });
  let drag = null;
  svg.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, view: [...view], moved: false, at: toSvg(e) };
    svg.setPointerCapture(e.pointerId);
  });
  svg.addEventListener("pointermove", (e) => {
    if (!drag) return;
    if (Math.hypot(e.clientX - drag.x, e.clientY - drag.y) > 4) drag.moved = true;
    if (!drag.moved) return;
    const r = svg.getBoundingClientRect();
    const scale = Math.max(view[2] / r.width, view[3] / r.height);
    view[0] = drag.view[0] - (e.clientX - drag.x) * scale;
    view[1] = drag.view[1] - (e.clientY - drag.y) * scale;
    apply();
  });
  svg.addEventListener("pointerup", () => {
    if (drag && !drag.moved && onClick) onClick(drag.at);
    drag = null;
  });
  box.onkeydown = (e) => {
    const step = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] }[e.key];
    if (step) {
      view[0] += step[0] * view[2] * 0.1;
      view[1] += step[1] * view[3] * 0.1;
      apply();
      e.preventDefault();
    } else if (e.key === "+" || e.key === "=") zoom(1 / 1.25);
    else if (e.key === "-") zoom(1.25);
  };
}

// Time plots: any column of any run's time history, against time.
function showPlots(files) {
  const runs = Object.keys(files).filter((n) => n.endsWith(".csv") && !n.endsWith(".events.csv") && files[n].startsWith("t_s,"));
  const runSel = $("plot-run");
  runSel.replaceChildren();
  for (const r of runs) option(runSel, r, r.replace(/\.csv$/, ""));
  const pickRun = () => {
    const csv = files[runSel.value];
    if (!csv) return;
    const header = csv.slice(0, csv.indexOf("\n")).split(",");
    const colSel = $("plot-column");
    const keep = colSel.value;
    colSel.replaceChildren();
    header.slice(1).forEach((h, k) => option(colSel, String(k + 1), h, h === keep));
    if (!header.includes(keep)) {
      const yaw = header.findIndex((h) => /articulation|phi/.test(h));
      colSel.value = String(yaw > 0 ? yaw : 1);
    }
    plot(csv, Number(colSel.value), header[Number(colSel.value)]);
  };
  runSel.onchange = pickRun;
  $("plot-column").onchange = () => {
    const csv = files[runSel.value];
    const k = Number($("plot-column").value);
    plot(csv, k, csv.slice(0, csv.indexOf("\n")).split(",")[k]);
  };
  pickRun();
}

function plot(csv, column, name) {
  const lines = csv.trim().split("\n").slice(1);
  const step = Math.max(1, Math.floor(lines.length / 2000));
  const pts = [];
  for (let i = 0; i < lines.length; i += step) {
    const cells = lines[i].split(",");
    pts.push([Number(cells[0]), Number(cells[column])]);
  }
  const [w, h, ml, mb] = [800, 300, 70, 40];
  const xs = pts.map((p) => p[0]);
  const ys = pts.map((p) => p[1]).filter(Number.isFinite);
  const [x0, x1] = [Math.min(...xs), Math.max(...xs)];
  let [y0, y1] = [Math.min(...ys), Math.max(...ys)];
  if (y1 - y0 < 1e-12) [y0, y1] = [y0 - 1, y1 + 1];
  const tx = (x) => ml + ((x - x0) / (x1 - x0 || 1)) * (w - ml - 10);
  const ty = (y) => 10 + (1 - (y - y0) / (y1 - y0)) * (h - 10 - mb);
  const d = pts.filter((p) => Number.isFinite(p[1])).map((p, i) => `${i ? "L" : "M"}${tx(p[0]).toFixed(1)},${ty(p[1]).toFixed(1)}`).join("");
  const ticks = [0, 0.25, 0.5, 0.75, 1];
  const yt = ticks.map((f) => y0 + f * (y1 - y0));
  const xt = ticks.map((f) => x0 + f * (x1 - x0));
  $("plot").innerHTML = `<svg viewBox="0 0 ${w} ${h}" role="img" aria-label="${name} against time">
    <rect x="${ml}" y="10" width="${w - ml - 10}" height="${h - 10 - mb}" class="frame"/>
    ${yt.map((y) => `<text x="${ml - 6}" y="${ty(y) + 4}" text-anchor="end">${number(y, 3)}</text>`).join("")}
    ${xt.map((x) => `<text x="${tx(x)}" y="${h - mb + 16}" text-anchor="middle">${number(x, 1)}</text>`).join("")}
    <text x="${(ml + w) / 2}" y="${h - 4}" text-anchor="middle">time t [s]</text>
    <text x="14" y="${(h - mb) / 2}" transform="rotate(-90 14 ${(h - mb) / 2})" text-anchor="middle">${name}</text>
    <path d="${d}" class="line"/></svg>`;
}

// ---- The scene and its drive -------------------------------------------------------------

function driveVehicles() {
  const box = $("drive-vehicles");
  const checked = new Set([...box.querySelectorAll("input:checked")].map((i) => i.value));
  box.replaceChildren();
  const entries = state.catalogue.presets.map((p) => [p.name, p.name]);
  if (state.vehicle && state.vehicle.file) entries.push([`file:${state.vehicle.file}`, `${state.vehicle.file} (loaded)`]);
  for (const [value, text] of entries) {
    const label = document.createElement("label");
    const input = document.createElement("input");
    input.type = "checkbox";
    input.value = value;
    input.checked = checked.has(value);
    label.append(input, ` ${text}`);
    box.append(label);
  }
}

async function loadScene(file, text) {
  state.scene = { file, text };
  state.drive = null;
  state.waypoints = [];
  $("waypoints").value = "";
  await refreshScene();
}

const WAYPOINTS = "@waypoints";

async function refreshScene() {
  const errors = $("scene-errors");
  const opendrive = state.scene.file.toLowerCase().endsWith(".xodr");
  $("route").disabled = !opendrive;
  try {
    if (opendrive && !$("route").value) {
      $("scene-summary").textContent = `${state.scene.file}: give the route X1,Y1:X2,Y2 to drive.`;
      return;
    }
    const { value } = await call("scene", { scene: state.scene, route: $("route").value });
    errors.hidden = true;
    const sel = $("path");
    sel.replaceChildren();
    for (const p of value.paths) option(sel, p.id, `${p.id} (${p.length_m.toFixed(1)} m)`);
    option(sel, WAYPOINTS, "the waypoints (clicked onto the scene or typed below)");
    $("scene-summary").textContent = `${value.file}: ${value.paths.length} path(s)${value.warnings.length ? `; warnings: ${value.warnings.join("; ")}` : ""}`;
    state.sceneLocal = value.local;
    showScene(value.drawing);
    showBaseMap();
  } catch (e) {
    errors.hidden = false;
    errors.textContent = e.message;
  }
}

// The scene view: the scene to scale (SVG x east, y = −north), panned and zoomed; with
// "click waypoints" on, a click adds a waypoint there.
function showScene(drawing) {
  $("scene-view-box").hidden = false;
  const box = $("scene-view");
  box.innerHTML = drawing;
  const svg = box.querySelector("svg");
  const layer = document.createElementNS("http://www.w3.org/2000/svg", "g");
  layer.id = "waypoint-layer";
  svg.append(layer);
  panZoom(box, svg, { in: $("scene-zoom-in"), out: $("scene-zoom-out"), reset: $("scene-zoom-reset") }, (at) => {
    if (!$("waypoint-mode").checked) return;
    state.waypoints.push([Number(at[0].toFixed(2)), Number((-at[1]).toFixed(2))]);
    writeWaypoints();
  });
  drawWaypoints();
}

function writeWaypoints() {
  $("waypoints").value = state.waypoints.map((p) => `${p[0]},${p[1]}`).join("; ");
  if (state.waypoints.length) $("path").value = WAYPOINTS;
  drawWaypoints();
}

// The waypoints field, "X,Y; X,Y …" [m]; null and a message if it does not read.
function readWaypoints() {
  const text = $("waypoints").value.trim();
  if (!text) return [];
  const points = text.split(";").map((p) => p.split(",").map((v) => Number(v.trim())));
  const bad = points.findIndex((p) => p.length !== 2 || !p.every(Number.isFinite));
  if (bad >= 0) throw new Error(`waypoint ${bad} ("${text.split(";")[bad].trim()}"): write each as X,Y in metres, separated by ";"`);
  return points;
}

function drawWaypoints() {
  const layer = document.getElementById("waypoint-layer");
  if (!layer) return;
  const pts = state.waypoints.map((p) => `${p[0]},${-p[1]}`).join(" ");
  layer.innerHTML = `<polyline class="waypoints" points="${pts}"/>` + state.waypoints.map((p, k) => `<circle class="waypoint" cx="${p[0]}" cy="${-p[1]}" r="0.6"><title>waypoint ${k}: (${p[0]}, ${p[1]}) m</title></circle>`).join("");
}

// The optional base map: Leaflet with the tiles of the URL given, for a WGS84 scene, only when
// the user ticks it (the tiles come from the network); the scene file's features and the
// drive's envelopes and conflicts on top.
function showBaseMap() {
  const wgs84 = state.scene && !state.sceneLocal && !state.scene.file.toLowerCase().endsWith(".xodr");
  $("basemap").disabled = !wgs84 || !window.L;
  $("basemap-note").textContent = !window.L ? "(the map library is missing from this build)" : wgs84 ? "" : "(for WGS84 GeoJSON scenes)";
  const on = wgs84 && window.L && $("basemap").checked;
  $("map").hidden = !on;
  if (state.map) {
    state.map.remove();
    state.map = null;
  }
  if (!on) return;
  const map = L.map("map");
  state.map = map;
  const tiles = L.tileLayer($("tile-url").value, { maxZoom: 21, maxNativeZoom: 19, attribution: "© OpenStreetMap contributors" });
  tiles.on("tileerror", () => ($("basemap-note").textContent = "(some tiles could not be loaded: offline? the scene is drawn all the same)"));
  tiles.on("tileload", () => (document.body.dataset.tilesLoaded = String(Number(document.body.dataset.tilesLoaded || 0) + 1)));
  tiles.addTo(map);
  const kinds = { kerb: { color: "#333", weight: 2 }, obstacle: { color: "#444", fillColor: "#8c8c8c", fillOpacity: 0.7, weight: 1 }, overrun: { color: "#b8a77a", fillColor: "#e5d9b6", fillOpacity: 0.6, weight: 1 }, path: { color: "#1f5fa8", weight: 2, dashArray: "6 4" } };
  const sceneLayer = L.geoJSON(JSON.parse(state.scene.text), { style: (f) => kinds[f.properties && f.properties.kind] || {} }).addTo(map);
  const overlays = [sceneLayer];
  if (state.drive) {
    const envelopes = state.drive.files["envelopes.geojson"];
    if (envelopes) overlays.push(L.geoJSON(JSON.parse(envelopes), { style: (f) => (f.properties.envelope === "tyres" ? { color: "#e6550d", weight: 1, fillOpacity: 0.15 } : { color: "#6a51a3", weight: 1, dashArray: "4 3", fillOpacity: 0.05 }) }).addTo(map));
    const conflicts = state.drive.files["conflicts.geojson"];
    if (conflicts) overlays.push(L.geoJSON(JSON.parse(conflicts), { pointToLayer: (f, at) => L.circleMarker(at, { radius: 5, color: "#d7191c", fillOpacity: 0.8 }).bindTooltip(`${f.properties.vehicle}: ${f.properties.unit} ${f.properties.part}, ${f.properties.depth_m.toFixed(2)} m into ${f.properties.feature}`) }).addTo(map));
  }
  const bounds = L.featureGroup(overlays).getBounds();
  if (bounds.isValid()) map.fitBounds(bounds);
  document.body.dataset.mapFeatures = String(overlays.reduce((n, l) => n + l.getLayers().length, 0));
}

async function runDrive() {
  const chosen = [...$("drive-vehicles").querySelectorAll("input:checked")].map((i) => i.value);
  const vehicles = chosen.map((v) => (v.startsWith("file:") ? { file: state.vehicle.file, text: state.vehicle.text, tyres: state.vehicle.tyres } : { preset: v }));
  const opendrive = state.scene && state.scene.file.toLowerCase().endsWith(".xodr");
  const request = { scene: state.scene, path: opendrive ? $("route").value : $("path").value, vehicles, speed_kmh: Number($("speed").value), reverse: $("reverse").checked };
  try {
    if (request.path === WAYPOINTS || (opendrive && readWaypoints().length)) {
      request.waypoints = readWaypoints();
      request.path = "waypoints";
      if (opendrive) request.route = $("route").value;
    }
  } catch (e) {
    $("scene-errors").hidden = false;
    $("scene-errors").textContent = e.message;
    return;
  }
  const bar = $("progress");
  bar.max = vehicles.length || 1;
  bar.value = 0;
  $("drive").disabled = true;
  $("cancel").disabled = false;
  status(`Driving ${vehicles.length} vehicle(s) along ${request.path}…`);
  try {
    const { value, ms } = await call("drive", request, (p) => (bar.value = p.done));
    state.drive = value;
    $("scene-errors").hidden = true;
    showDrive(value);
    showBaseMap();
    status(`Driven in ${(ms / 1000).toFixed(2)} s.`);
  } catch (e) {
    $("scene-errors").hidden = e.message === "cancelled";
    $("scene-errors").textContent = e.message;
    status(e.message === "cancelled" ? "Cancelled." : `The drive failed: ${e.message}`);
  } finally {
    $("drive").disabled = false;
    $("cancel").disabled = true;
  }
}

function showDrive(value) {
  $("drive-results").hidden = false;
  const body = $("ranking").tBodies[0];
  body.replaceChildren();
  for (const v of value.document.vehicles) {
    const tr = document.createElement("tr");
    tr.dataset.vehicle = v.vehicle;
    const c = v.min_clearance_m || {};
    if (c.tyres !== null && c.tyres !== undefined) tr.dataset.minClearanceTyres = String(c.tyres);
    if (c.body !== null && c.body !== undefined) tr.dataset.minClearanceBody = String(c.body);
    tr.dataset.verdict = v.verdict;
    tr.className = v.verdict === "fits" ? "pass" : "fail";
    const cells = [String(v.rank), v.vehicle, v.error ? `${v.verdict}: ${v.error}` : v.verdict, number(c.tyres), number(c.body), v.departure ? number(v.departure.distance_m) : ""];
    for (const text of cells) {
      const td = document.createElement("td");
      td.textContent = text;
      tr.append(td);
    }
    body.append(tr);
  }
  const list = $("drive-downloads");
  list.replaceChildren();
  download(list, "drive.zip", new Blob([value.zip], { type: "application/zip" }));
  for (const n of ["drive.json", "conflicts.geojson", "envelopes.geojson", "drive.html"]) if (value.files[n]) download(list, n, value.files[n], mime(n));
  $("drive-page").srcdoc = value.files["drive.html"] || "";
}

// ---- Start and deep links ----------------------------------------------------------------

async function start() {
  startWorker();
  await workerReady;
  const { value } = await call("catalogue", {});
  state.catalogue = value;
  $("version").textContent = `roadtrain ${value.version}, compiled to WebAssembly.`;
  for (const p of value.presets) option($("preset"), p.name, `${p.name} — ${p.summary}`, p.name === value.default_preset);
  option($("manoeuvre"), "", "the whole assessment");
  for (const m of value.manoeuvres) option($("manoeuvre"), m.id, `${m.id}${m.assessed ? " (assessed)" : ""}`);
  for (const r of value.rules) option($("rules"), r.name, r.title);
  for (const d of value.directions) option($("direction"), d, d);
  driveVehicles();
  $("preset").onchange = () => choosePreset($("preset").value);
  $("vehicle-files").onchange = (e) => loadVehicleFiles(e.target.files);
  const drop = $("drop");
  drop.ondragover = (e) => {
    e.preventDefault();
    drop.classList.add("over");
  };
  drop.ondragleave = () => drop.classList.remove("over");
  drop.ondrop = (e) => {
    e.preventDefault();
    drop.classList.remove("over");
    loadVehicleFiles(e.dataTransfer.files);
  };
  $("run").onclick = runTest;
  $("cancel").onclick = () => {
    cancel();
    status("Cancelled.");
  };
  $("vehicle-form").onsubmit = (e) => e.preventDefault();
  $("scene-file").onchange = async (e) => {
    const f = e.target.files[0];
    if (f) await loadScene(f.name, await readFile(f));
  };
  $("route").onchange = () => state.scene && refreshScene();
  $("waypoints").onchange = () => {
    try {
      state.waypoints = readWaypoints();
      $("scene-errors").hidden = true;
      writeWaypoints();
    } catch (e) {
      $("scene-errors").hidden = false;
      $("scene-errors").textContent = e.message;
    }
  };
  $("waypoints-undo").onclick = () => {
    state.waypoints.pop();
    writeWaypoints();
  };
  $("waypoints-clear").onclick = () => {
    state.waypoints = [];
    writeWaypoints();
  };
  $("basemap").onchange = showBaseMap;
  $("tile-url").onchange = showBaseMap;
  $("drive").onclick = runDrive;
  await choosePreset(value.default_preset);
  status(`Ready (the simulator loaded in ${state.initMs.toFixed(0)} ms).`);
  await deepLink(new URLSearchParams(location.search));
  document.body.dataset.ready = "1";
}

// ?preset=NAME&manoeuvre=ID&run=1, and &scene=URL&path=ID&vehicles=A,B&drive=1 (or
// &waypoints=X,Y;X,Y… in metres for the path).
async function deepLink(q) {
  if (q.get("preset")) await choosePreset(q.get("preset"));
  if (q.has("manoeuvre")) $("manoeuvre").value = q.get("manoeuvre");
  if (q.get("run") === "1") await runTest();
  if (q.get("scene")) {
    const url = q.get("scene");
    const text = await (await fetch(url)).text();
    await loadScene(url.split("/").pop(), text);
    if (q.get("path")) $("path").value = q.get("path");
    if (q.get("waypoints")) {
      $("waypoints").value = q.get("waypoints");
      state.waypoints = readWaypoints();
      writeWaypoints();
    }
    for (const v of (q.get("vehicles") || "").split(",").filter(Boolean)) {
      const box = $("drive-vehicles").querySelector(`input[value="${CSS.escape(v)}"]`);
      if (box) box.checked = true;
    }
    if (q.get("drive") === "1") await runDrive();
  }
}

start().catch((e) => status(`The simulator did not start: ${e.message}`));
