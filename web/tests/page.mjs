// The built page in a real browser (Debian's Chromium, driven by playwright-core), opened
// from disk with every network request refused, against the command line's own results:
//   1. the PBS low-speed turn on the default vehicle: LSSP equal to `roadtrain assess`'s;
//   2. the whole assessment: every measure equal to `roadtrain assess`'s (relative 1e-9);
//   3. scenes/roundabout.geojson, path east-to-west, three presets: the verdicts and least
//      clearances of `roadtrain drive` (1e-6 m);
//   3b. waypoints clicked onto the scene, driven, against `roadtrain drive` on a file holding them;
//   3c. the base map for a WGS84 scene: offline, then with tiles served by the test;
//   4. a vehicle file with an error: the library's message, as the command line prints it;
//   5. a run cancelled, then another run in the new worker;
//   6. a deep link that opens and runs.
// A screenshot of each step goes into OUT; OUT/timings.json holds the browser's and the
// command line's run times (docs/performance.md).
//
// Usage: node tests/page.mjs ROADTRAIN_BIN OUT [--site DIR]
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";
import { chromium } from "playwright-core";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "../..");
const [bin, outArg] = process.argv.slice(2);
if (!bin || !outArg) {
  console.error("usage: node tests/page.mjs ROADTRAIN_BIN OUT [--site DIR]");
  process.exit(2);
}
const out = path.resolve(outArg);
const siteArg = process.argv.indexOf("--site");
const site = path.resolve(siteArg > 0 ? process.argv[siteArg + 1] : path.join(here, "..", "dist"));
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(out, { recursive: true });

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
}

// The command line's results, timed.
function cli(args, env = process.env) {
  const start = process.hrtime.bigint();
  let stderr = "";
  let status = 0;
  try {
    execFileSync(path.resolve(bin), args, { cwd: root, stdio: ["ignore", "ignore", "pipe"], encoding: "utf8", env });
  } catch (e) {
    stderr = e.stderr;
    status = e.status;
  }
  return { ms: Number(process.hrtime.bigint() - start) / 1e6, stderr, status };
}
const assessDir = path.join(out, "cli-assess");
const assessCli = cli(["assess", "--out", assessDir]);
check(assessCli.status === 0, `roadtrain assess ran (${(assessCli.ms / 1000).toFixed(1)} s)`);
const summary = JSON.parse(fs.readFileSync(path.join(assessDir, "summary.json"), "utf8"));
// The page runs on one thread; so does this second assessment, for a like-for-like ratio.
const assessCliOne = cli(["assess", "--out", path.join(out, "cli-assess-one-thread")], { ...process.env, RAYON_NUM_THREADS: "1" });
check(assessCliOne.status === 0, `roadtrain assess on one thread ran (${(assessCliOne.ms / 1000).toFixed(1)} s)`);
const turnCli = cli(["simulate", "--manoeuvre", "pbs-low-speed-turn", "--out", path.join(out, "cli-turn.csv")]);
const driveDir = path.join(out, "cli-drive");
const presets = ["ems-truck-dolly-semitrailer", "tractor-semitrailer", "tractor-semitrailer-self-steering"];
const driveCli = cli(["drive", "scenes/roundabout.geojson", "--path", "east-to-west", ...presets, "--out", driveDir]);
check(driveCli.status === 0 || driveCli.status === 4, `roadtrain drive ran (status ${driveCli.status})`);
const drive = JSON.parse(fs.readFileSync(path.join(driveDir, "drive.json"), "utf8"));
const broken = path.join(out, "broken-truck.toml");
fs.writeFileSync(
  broken,
  fs.readFileSync(path.join(root, "presets", "ems-truck-dolly-semitrailer.toml"), "utf8").replace("mass_kg = ", "mass_kg = -"),
);
const brokenCli = cli(["assess", broken, "--out", path.join(out, "cli-broken")]);
const deepCli = cli(["assess", "tractor-semitrailer", "--out", path.join(out, "cli-deep")]);
const deepSummary = JSON.parse(fs.readFileSync(path.join(out, "cli-deep", "summary.json"), "utf8"));

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--allow-file-access-from-files"],
});
const context = await browser.newContext({ viewport: { width: 1200, height: 900 } });
const requests = [];
await context.route("**/*", (route) => {
  const url = route.request().url();
  if (url.startsWith("file:") || url.startsWith("blob:") || url.startsWith("data:")) return route.continue();
  requests.push(url);
  return route.abort();
});
// The base map's tiles (step 3c): refused, then served from here (a one-pixel PNG), never
// fetched from the network; counted apart from the requests that must not happen.
let tilesServed = false;
let tileRequests = 0;
const PIXEL = Buffer.from("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8/5+hHgAHggJ/PchI7wAAAABJRU5ErkJggg==", "base64");
await context.route("https://tile.openstreetmap.org/**", (route) => {
  tileRequests++;
  return tilesServed ? route.fulfill({ status: 200, contentType: "image/png", body: PIXEL }) : route.abort();
});
const page = await context.newPage();
const consoleErrors = [];
page.on("pageerror", (e) => consoleErrors.push(String(e)));
const index = pathToFileURL(path.join(site, "index.html")).href;
const opened = Date.now();
await page.goto(index);
await page.waitForSelector("body[data-ready='1']", { timeout: 120000 });
const firstReady = Date.now() - opened;

async function runManoeuvre(id) {
  await page.selectOption("#manoeuvre", id);
  await page.click("#run");
  await page.waitForFunction(() => /done in|failed/.test(document.getElementById("status").textContent), null, { timeout: 900000 });
  return Number(await page.getAttribute("body", "data-run-ms"));
}

// 1. The PBS low-speed turn.
const turnMs = await runManoeuvre("pbs-low-speed-turn");
const firstResult = Date.now() - opened;
const lssp = Number(await page.getAttribute("tr[data-measure='lssp']", "data-value"));
const lsspCli = summary.measures.lssp.value;
check(Math.abs(lssp - lsspCli) <= 1e-6, `LSSP in the browser ${lssp} m, roadtrain assess ${lsspCli} m (difference ${Math.abs(lssp - lsspCli)} m)`);
await page.screenshot({ path: path.join(out, "1-pbs-low-speed-turn.png"), fullPage: true });

// 2. The whole assessment.
const assessMs = await runManoeuvre("");
let worst = 0;
let compared = 0;
for (const [id, m] of Object.entries(summary.measures)) {
  const cell = await page.$(`tr[data-measure='${id}']`);
  check(cell !== null, `measure ${id} is in the page's table`);
  if (!cell || m.value === null) continue;
  const v = Number(await cell.getAttribute("data-value"));
  const rel = Math.abs(v - m.value) / Math.max(Math.abs(m.value), 1e-12);
  worst = Math.max(worst, rel);
  compared++;
  if (rel > 1e-9) check(false, `${id}: browser ${v}, roadtrain assess ${m.value}`);
  const verdict = await page.getAttribute(`tr[data-measure='${id}'] td[data-verdict]`, "data-verdict");
  const expected = m.pass === true ? "PASS" : m.pass === false ? "FAIL" : null;
  if (expected && m.status === "measured") check(verdict === expected, `${id}: verdict ${verdict}, roadtrain assess ${expected}`);
}
check(compared > 10, `the assessment's ${compared} measured values equal roadtrain assess's (largest relative difference ${worst.toExponential(2)})`);
await page.screenshot({ path: path.join(out, "2-assessment.png"), fullPage: true });

// 3. The roundabout.
await page.setInputFiles("#scene-file", path.join(root, "scenes", "roundabout.geojson"));
await page.waitForSelector("#path option[value='east-to-west']", { state: "attached" });
await page.selectOption("#path", "east-to-west");
for (const p of presets) await page.check(`#drive-vehicles input[value='${p}']`);
await page.click("#drive");
await page.waitForFunction(() => /Driven in|failed/.test(document.getElementById("status").textContent), null, { timeout: 600000 });
for (const v of drive.vehicles) {
  const row = `#ranking tr[data-vehicle='${v.vehicle}']`;
  const verdict = await page.getAttribute(row, "data-verdict");
  check(verdict === v.verdict, `${v.vehicle}: ${verdict} in the browser, ${v.verdict} by roadtrain drive`);
  for (const [part, attr] of [["tyres", "data-min-clearance-tyres"], ["body", "data-min-clearance-body"]]) {
    const got = Number(await page.getAttribute(row, attr));
    const want = v.min_clearance_m[part];
    check(Math.abs(got - want) <= 1e-6, `${v.vehicle}: least clearance of the ${part} ${got} m, roadtrain drive ${want} m`);
  }
}
const order = await page.$$eval("#ranking tbody tr", (rows) => rows.map((r) => r.dataset.vehicle));
check(JSON.stringify(order) === JSON.stringify(drive.vehicles.map((v) => v.vehicle)), `the ranking's order: ${order.join(", ")}`);
await page.screenshot({ path: path.join(out, "3-roundabout.png"), fullPage: true });

// 3b. Waypoints clicked onto the scene along the east-to-west path, driven by one preset, and
// the same points as a path of a scene file driven by `roadtrain drive`.
const roundabout = JSON.parse(fs.readFileSync(path.join(root, "scenes", "roundabout.geojson"), "utf8"));
const drawn = roundabout.features.find((f) => f.id === "east-to-west" || (f.properties && f.properties.id === "east-to-west"));
const vertices = drawn.geometry.coordinates;
// Aimed at the drawn path's vertices nearest every 4 m of its length, as a designer would
// click along a lane (every 8 m is too sparse for the 11 m circle: the curve through the
// points departs from the lane, and the tractor-semitrailer leaves it by 0.56 m).
const stations = [0];
for (let k = 1; k < vertices.length; k++) stations.push(stations[k - 1] + Math.hypot(vertices[k][0] - vertices[k - 1][0], vertices[k][1] - vertices[k - 1][1]));
const length = stations[stations.length - 1];
const picks = [];
for (let s = 0; s <= length + 1e-9; s += length / Math.round(length / 4)) {
  const k = stations.reduce((best, v, i) => (Math.abs(v - s) < Math.abs(stations[best] - s) ? i : best), 0);
  if (!picks.includes(vertices[k])) picks.push(vertices[k]);
}
await page.check("#waypoint-mode");
await page.$eval("#scene-view", (e) => e.scrollIntoView());
for (const [x, y] of picks) {
  const at = await page.$eval("#scene-view svg", (svg, p) => {
    const q = new DOMPoint(p[0], -p[1]).matrixTransform(svg.getScreenCTM());
    return [q.x, q.y];
  }, [x, y]);
  await page.mouse.click(at[0], at[1]);
}
const typed = await page.inputValue("#waypoints");
const clicked = typed.split(";").map((p) => p.split(",").map(Number));
const offset = Math.max(...clicked.map((p, k) => Math.hypot(p[0] - picks[k][0], p[1] - picks[k][1])));
check(clicked.length === picks.length && offset < 0.5, `${clicked.length} waypoints clicked onto the scene, each within ${offset.toFixed(3)} m of the point aimed at`);
check((await page.inputValue("#path")) === "@waypoints", "clicking waypoints picks them as the path");
for (const p of presets) await page.uncheck(`#drive-vehicles input[value='${p}']`);
await page.check("#drive-vehicles input[value='tractor-semitrailer']");
await page.click("#drive");
await page.waitForFunction(() => /Driven in|failed/.test(document.getElementById("status").textContent), null, { timeout: 600000 });
const withPath = { ...roundabout, features: [...roundabout.features, { type: "Feature", id: "waypoints", properties: { kind: "path" }, geometry: { type: "LineString", coordinates: clicked } }] };
const waypointScene = path.join(out, "roundabout-waypoints.geojson");
fs.writeFileSync(waypointScene, JSON.stringify(withPath));
const wpDir = path.join(out, "cli-waypoints");
const wpCli = cli(["drive", waypointScene, "--path", "waypoints", "tractor-semitrailer", "--out", wpDir]);
check(wpCli.status === 0 || wpCli.status === 4, `roadtrain drive ran the waypoints' path (status ${wpCli.status})`);
const wpDrive = JSON.parse(fs.readFileSync(path.join(wpDir, "drive.json"), "utf8")).vehicles[0];
const wpRow = "#ranking tr[data-vehicle='tractor-semitrailer']";
check((await page.getAttribute(wpRow, "data-verdict")) === wpDrive.verdict, `along the waypoints: ${wpDrive.verdict}, as roadtrain drive says`);
for (const [part, attr] of [["tyres", "data-min-clearance-tyres"], ["body", "data-min-clearance-body"]]) {
  const got = Number(await page.getAttribute(wpRow, attr));
  const want = wpDrive.min_clearance_m[part];
  check(Math.abs(got - want) <= 1e-6, `along the waypoints, least clearance of the ${part} ${got} m, roadtrain drive ${want} m`);
}
// Clicked that close, the curve through them is the lane: the same verdict as the drawn path,
// and the least clearances within 3 cm of it.
const drawnTs = drive.vehicles.find((v) => v.vehicle === "tractor-semitrailer");
const near = ["tyres", "body"].map((part) => Math.abs(wpDrive.min_clearance_m[part] - drawnTs.min_clearance_m[part]));
check(wpDrive.verdict === drawnTs.verdict && Math.max(...near) < 0.03, `along the waypoints ${wpDrive.verdict}, along the drawn path ${drawnTs.verdict}; the least clearances ${near.map((d) => d.toFixed(3)).join(" m and ")} m apart`);
await page.screenshot({ path: path.join(out, "3b-waypoints.png"), fullPage: true });
await page.locator("#scene-view").screenshot({ path: path.join(out, "3b-scene-view.png") });

// 3c. The base map, for the roundabout written in WGS84 (about a point in Stuttgart): with the
// tiles refused the scene is drawn all the same; with tiles, they load under it, and a drive's
// envelopes and conflicts join it.
const [lon0, lat0, R] = [9.18, 48.78, 6371008.8];
const toWgs = (c) => (typeof c[0] === "number" ? [lon0 + (c[0] / (R * Math.cos((lat0 * Math.PI) / 180))) * (180 / Math.PI), lat0 + (c[1] / R) * (180 / Math.PI)] : c.map(toWgs));
const wgs = { ...roundabout, features: roundabout.features.map((f) => ({ ...f, geometry: { ...f.geometry, coordinates: toWgs(f.geometry.coordinates) } })) };
delete wgs.frame;
await page.setInputFiles("#scene-file", { name: "roundabout-wgs84.geojson", mimeType: "application/geo+json", buffer: Buffer.from(JSON.stringify(wgs)) });
await page.waitForFunction(() => !document.getElementById("basemap").disabled);
await page.check("#basemap");
await page.waitForFunction(() => /could not be loaded/.test(document.getElementById("basemap-note").textContent), null, { timeout: 30000 });
const offlineFeatures = Number(await page.getAttribute("body", "data-map-features"));
check(offlineFeatures === roundabout.features.length, `offline, the base map still draws the scene's ${offlineFeatures} features (tiles refused)`);
tilesServed = true;
await page.uncheck("#basemap");
await page.check("#basemap");
await page.waitForFunction(() => Number(document.body.dataset.tilesLoaded || 0) > 0, null, { timeout: 30000 });
await page.selectOption("#path", "east-to-west");
await page.click("#drive");
await page.waitForFunction(() => /Driven in|failed/.test(document.getElementById("status").textContent) && document.body.dataset.mapFeatures > 0, null, { timeout: 600000 });
const mapFeatures = Number(await page.getAttribute("body", "data-map-features"));
check(mapFeatures >= roundabout.features.length + 2, `with tiles served, the base map draws the scene and the drive's envelopes and conflicts: ${mapFeatures} features (${roundabout.features.length} of the scene); ${tileRequests} tile requests, none to the network`);
await page.screenshot({ path: path.join(out, "3c-base-map.png"), fullPage: true });
await page.locator("#map").screenshot({ path: path.join(out, "3c-map.png") });
await page.uncheck("#basemap");

// 4. A vehicle file with an error.
await page.setInputFiles("#vehicle-files", broken);
await page.waitForSelector("#vehicle-errors:not([hidden])");
const message = (await page.textContent("#vehicle-errors")).trim();
check(message.length > 0 && message.split("\n").every((l) => brokenCli.stderr.includes(l.replace("broken-truck.toml", broken))) , `the page shows the library's message: ${message.split("\n")[0]}`);
check(await page.isDisabled("#run"), "a broken vehicle cannot be run");
await page.screenshot({ path: path.join(out, "4-vehicle-error.png"), fullPage: true });

// 5. Cancel, then run again.
await page.selectOption("#preset", "ems-truck-dolly-semitrailer");
await page.waitForFunction(() => !document.getElementById("run").disabled);
await page.selectOption("#manoeuvre", "");
await page.click("#run");
await page.waitForTimeout(1000);
await page.click("#cancel");
await page.waitForFunction(() => document.getElementById("status").textContent === "Cancelled.");
const again = await runManoeuvre("pbs-low-speed-turn");
check(again > 0 && Number(await page.getAttribute("tr[data-measure='lssp']", "data-value")) === lssp, "after a cancel, the new worker runs the turn again, to the same LSSP");
await page.screenshot({ path: path.join(out, "5-after-cancel.png"), fullPage: true });

// 6. A deep link.
await page.goto(`${index}?preset=tractor-semitrailer&manoeuvre=pbs-low-speed-turn&run=1`);
await page.waitForSelector("body[data-ready='1']", { timeout: 600000 });
const deep = Number(await page.getAttribute("tr[data-measure='lssp']", "data-value"));
check(Math.abs(deep - deepSummary.measures.lssp.value) <= 1e-6, `the deep link ran the tractor-semitrailer's turn: LSSP ${deep} m, roadtrain assess ${deepSummary.measures.lssp.value} m`);
await page.screenshot({ path: path.join(out, "6-deep-link.png"), fullPage: true });

check(requests.length === 0, `no network request (${requests.length}: ${requests.slice(0, 3).join(", ")})`);
check(consoleErrors.length === 0, `no error in the page (${consoleErrors.join("; ")})`);
await browser.close();

const build = JSON.parse(fs.readFileSync(path.join(site, "build.json"), "utf8"));
const timings = {
  wasm_bytes: build.wasm_bytes,
  first_ready_ms: firstReady,
  first_result_ms: firstResult,
  pbs_low_speed_turn_ms: { browser: turnMs, cli: turnCli.ms },
  assessment_ms: { browser: assessMs, cli: assessCli.ms, cli_one_thread: assessCliOne.ms },
  assessment_worst_relative_difference: worst,
};
fs.writeFileSync(path.join(out, "timings.json"), JSON.stringify(timings, null, 2) + "\n");
console.log(JSON.stringify(timings));
if (failures) {
  console.error(`${failures} check(s) failed; screenshots in ${out}`);
  process.exit(1);
}
console.log(`the page's checks passed; screenshots in ${out}`);
