// replay.html in a real browser: Debian's Chromium, headless, driven by
// playwright-core. Run by tests/browser.sh, which installs what is missing.
//
// Each world below is run with the release `vigil` binary; its replay.html
// is opened from a file:// URL and checked against its trajectory.csv.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync, statSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { inflateSync } from "node:zlib";
import { pathToFileURL } from "node:url";
import { chromium } from "playwright-core";

const ROOT = resolve(import.meta.dirname, "../..");
const VIGIL = process.env.VIGIL_BIN;
if (!VIGIL) throw new Error("VIGIL_BIN is not set: run tests/browser.sh, which builds the binary and finds it");
const CHROMIUM = process.env.CHROMIUM || "/usr/bin/chromium";
const SHIPPED = ["ring-paper", "swarm-1000", "ring-paper-tracked", "ring-paper-radio", "ring-fault-respace", "obstacles-safe", "hexagon"];
// Worlds written here: a ring 100 km from the origin with a hostile name,
// a failure, a sensor that fails and comes back, and two agents joining;
// and swarm-1000 with a target and sensors (1,000 footprints a frame).
const FAR = `[world]
name = "</script><script>window.pwned = 1</script> <!-- \\"far\\" & Ünïcødé ☃"
duration = 80.0
dt = 0.01
seed = 3
settle_time = 30.0
[agent]
radius = 0.25
speed_min = 1.0
speed_max = 2.0
accel_max = 3.0
turn_rate_max_deg_s = 180.0
no_slip = "ideal"
sensor = { fov_deg = 90.0, range_min = 2.0, range_max = 8.0, axis_deg = 90.0 }
[target]
x = 100000.0
y = -50000.0
heading_deg = 0.0
speed = 1.4
[formation]
leader = "target"
b1 = 1.0
spin_deg_s = -4.5
radius = 5.0
agents = 7
on_failure = "respace"
[initial]
region = { x = [99988.0, 100012.0], y = [-50012.0, -49988.0] }
speed = 1.2
[[event]]
at = 30.0
kind = "agent_fail"
agent = 2
[[event]]
at = 40.0
kind = "agent_join"
pose = { x = 100020.0, y = -50020.0, heading_deg = 45.0, speed = 1.0 }
[[event]]
at = 50.0
kind = "sensor_fail"
agent = 3
[[event]]
at = 60.0
kind = "sensor_restore"
agent = 3
[[event]]
at = 65.0
kind = "agent_join"
pose = { x = 100120.0, y = -49980.0, heading_deg = 180.0, speed = 1.0 }
`;
function swarmWithSensors() {
  return readFileSync(join(ROOT, "worlds/swarm-1000.toml"), "utf8")
    .replace("record_every = 25", "record_every = 5")
    .replace('no_slip = "ideal"', 'no_slip = "ideal"\nsensor = { fov_deg = 90.0, range_min = 2.0, range_max = 8.0, axis_deg = 90.0 }')
    .replace("[formation]", "[target]\nx = 0.0\ny = 0.0\nheading_deg = 0.0\nspeed = 1.0\nturn_rate_deg_s = 3.0\n\n[formation]")
    .replace(/\[expect\][\s\S]*$/, "");
}
const WORLDS = [...SHIPPED, "far", "swarm-sensors"];
// plot.svg's agent colours, less its grey (#7f7f7f), which text edges match too.
const PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf"]
  .map((h) => [1, 3, 5].map((k) => parseInt(h.slice(k, k + 2), 16)));

let dir, browser;
const runs = {};

before(async () => {
  dir = mkdtempSync(join(tmpdir(), "vigil-replay-"));
  writeFileSync(join(dir, "far.toml"), FAR);
  writeFileSync(join(dir, "swarm-sensors.toml"), swarmWithSensors());
  for (const w of WORLDS) {
    const out = join(dir, w);
    const file = SHIPPED.includes(w) ? join(ROOT, "worlds", `${w}.toml`) : join(dir, `${w}.toml`);
    execFileSync(VIGIL, ["run", file, "--out", out, "--quiet"], { stdio: "inherit" });
    runs[w] = { out, url: pathToFileURL(join(out, "replay.html")).href };
  }
  browser = await chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync",
      "--disable-default-apps", "--no-first-run", "--disable-background-timer-throttling", "--disable-renderer-backgrounding"],
  });
});

after(async () => {
  await browser?.close();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

// Opens a run's page; records console errors, page errors and every request.
async function open(world, viewport = { width: 1280, height: 860 }) {
  const page = await browser.newPage({ viewport });
  const problems = [];
  const requests = [];
  page.on("console", (m) => { if (m.type() === "error" || m.type() === "warning") problems.push(`console ${m.type()}: ${m.text()}`); });
  page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
  page.on("request", (r) => requests.push(r.url()));
  await page.goto(runs[world].url);
  await page.waitForFunction(() => window.vigil && window.vigil.ready);
  return { page, problems, requests };
}

// trajectory.csv as rows grouped by printed time.
function readCsv(world) {
  const lines = readFileSync(join(runs[world].out, "trajectory.csv"), "utf8").trim().split("\n");
  const header = lines[0].split(",");
  const byTime = new Map();
  for (const line of lines.slice(1)) {
    const cells = line.split(",");
    const row = Object.fromEntries(header.map((h, k) => [h, cells[k]]));
    const t = row.t;
    if (!byTime.has(t)) byTime.set(t, []);
    byTime.get(t).push(row);
  }
  return byTime;
}

// A PNG (8-bit RGB or RGBA, not interlaced, as Chromium writes them) to RGBA pixels.
function decodePng(buf) {
  let pos = 8, width = 0, height = 0, type = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos), kind = buf.toString("ascii", pos + 4, pos + 8), body = buf.subarray(pos + 8, pos + 8 + len);
    if (kind === "IHDR") {
      width = body.readUInt32BE(0); height = body.readUInt32BE(4); type = body[9];
      assert.equal(body[8], 8, "8-bit PNG");
      assert.equal(body[12], 0, "not interlaced");
    } else if (kind === "IDAT") idat.push(body);
    pos += 12 + len;
  }
  const channels = type === 6 ? 4 : type === 2 ? 3 : assert.fail(`PNG colour type ${type}`);
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * channels, out = new Uint8Array(width * height * 4);
  let prev = new Uint8Array(stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const cur = new Uint8Array(stride);
    for (let i = 0; i < stride; i++) {
      const a = i >= channels ? cur[i - channels] : 0, b = prev[i], c = i >= channels ? prev[i - channels] : 0;
      let p = line[i];
      if (filter === 1) p += a;
      else if (filter === 2) p += b;
      else if (filter === 3) p += (a + b) >> 1;
      else if (filter === 4) {
        const q = a + b - c, pa = Math.abs(q - a), pb = Math.abs(q - b), pc = Math.abs(q - c);
        p += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      cur[i] = p & 255;
    }
    for (let x = 0; x < width; x++) for (let k = 0; k < 4; k++) out[(y * width + x) * 4 + k] = k < channels ? cur[x * channels + k] : 255;
    prev = cur;
  }
  return { width, height, pixels: out };
}

function countPixels(png, pred) {
  let n = 0;
  for (let i = 0; i < png.pixels.length; i += 4) if (pred(png.pixels[i], png.pixels[i + 1], png.pixels[i + 2])) n++;
  return n;
}
const colourIndex = (r, g, b) => PALETTE.findIndex(([pr, pg, pb]) => Math.abs(r - pr) + Math.abs(g - pg) + Math.abs(b - pb) < 24);
// Pixels of each agent colour.
function agentColours(png) {
  const n = new Array(PALETTE.length).fill(0);
  for (let i = 0; i < png.pixels.length; i += 4) {
    const k = colourIndex(png.pixels[i], png.pixels[i + 1], png.pixels[i + 2]);
    if (k >= 0) n[k]++;
  }
  return n;
}
// A footprint holding the target: the green at 35 % over white, or two overlapping.
const isFootprintGreen = (r, g, b) => g > 190 && g - r > 25 && g - b > 25 && r > 110;

test("every page loads from a file URL with no console errors and no network requests", async () => {
  for (const w of WORLDS) {
    const { page, problems, requests } = await open(w);
    await page.evaluate(() => { window.vigil.setSpeed(16); window.vigil.play(); });
    await page.waitForTimeout(600);
    await page.mouse.move(640, 400);
    await page.mouse.wheel(0, -300);
    await page.keyboard.press("End");
    await page.waitForTimeout(100);
    assert.deepEqual(problems, [], `${w}: ${problems.join("; ")}`);
    assert.equal(await page.evaluate(() => window.pwned), undefined, `${w}: the world's name ran as script`);
    assert.deepEqual(requests.filter((u) => u !== runs[w].url), [], `${w} made requests`);
    assert.ok(requests.length <= 1);
    await page.close();
  }
});

test("the world's name is shown as text, not markup", async () => {
  const { page } = await open("far");
  const title = await page.locator("#title").innerText();
  assert.ok(title.startsWith("</script><script>window.pwned = 1</script> <!-- "), title);
  assert.ok(title.endsWith("& Ünïcødé ☃"), title);
  assert.ok((await page.title()).includes("<!--"), await page.title());
  await page.close();
});

test("replay.html is smaller than trajectory.csv", () => {
  for (const w of WORLDS) {
    const html = statSync(join(runs[w].out, "replay.html")).size, csv = statSync(join(runs[w].out, "trajectory.csv")).size;
    assert.ok(html <= csv, `${w}: replay ${html} B, trajectory ${csv} B`);
  }
});

test("after scrubbing, every agent, the target and the estimate are where trajectory.csv has them (1 mm, 0.1°)", async () => {
  for (const w of ["ring-paper", "ring-paper-tracked", "ring-fault-respace", "obstacles-safe", "swarm-1000", "far"]) {
    const csv = readCsv(w);
    const { page } = await open(w);
    const { frames, frameEvery } = await page.evaluate(() => ({ frames: window.vigil.frames, frameEvery: window.vigil.data.frame_every }));
    assert.equal(frameEvery, 1, `${w} keeps every recorded frame`);
    assert.equal(frames, csv.size, `${w}: one frame per recorded time`);
    // Every frame of the run, scrubbed to in turn through the slider's path (seek snaps to the nearest frame).
    const got = await page.evaluate(() => {
      const v = window.vigil, out = [];
      for (let f = 0; f < v.frames; f++) {
        v.seek(v.times[f] + 1e-4);
        out.push({ time: v.time, frame: v.frame, agents: v.agents(), target: v.target(), estimate: v.estimate() });
      }
      return out;
    });
    const times = [...csv.keys()];
    let checked = 0;
    got.forEach((g, f) => {
      const rows = csv.get(times[f]);
      assert.equal(g.frame, f);
      assert.ok(Math.abs(g.time - Number(times[f])) <= 1e-6, `${w} frame ${f}: time ${g.time} vs ${times[f]}`);
      const agents = rows.filter((r) => /^\d+$/.test(r.agent));
      assert.equal(g.agents.length, agents.length, `${w} at ${times[f]}`);
      for (const r of agents) {
        const a = g.agents[Number(r.agent)];
        const where = `${w} t=${r.t} agent ${r.agent}`;
        assert.ok(Math.abs(a.x - r.x) <= 5e-4 + 1e-9 && Math.abs(a.y - r.y) <= 5e-4 + 1e-9, `${where}: (${a.x}, ${a.y}) vs (${r.x}, ${r.y})`);
        const dh = Math.abs(((a.heading_deg - r.heading_deg + 540) % 360) - 180);
        assert.ok(dh <= 0.05 + 1e-6, `${where}: heading ${a.heading_deg} vs ${r.heading_deg}`);
        assert.ok(Math.abs(a.speed - r.speed) <= 5e-4 + 1e-6, `${where}: speed`);
        assert.ok(Math.abs(a.turn_rate_deg_s - r.turn_rate_deg_s) <= 0.05 + 1e-4, `${where}: turn rate`);
        assert.ok(Math.abs(a.e_dist - r.e_dist) <= 5e-4 + 1e-6, `${where}: e_dist`);
        assert.ok(Math.abs(a.e_angle_deg - r.e_angle_deg) <= 0.05 + 1e-4, `${where}: e_angle`);
        if (r.sees_target !== "") assert.equal(a.sees_target, r.sees_target === "1", `${where}: sees_target`);
        if (r.filtered !== undefined) assert.equal(a.filtered, Number(r.filtered), `${where}: filtered`);
        checked++;
      }
      const t = rows.find((r) => r.agent === "target");
      if (t) {
        assert.ok(Math.abs(g.target.x - t.x) <= 5e-4 + 1e-9 && Math.abs(g.target.y - t.y) <= 5e-4 + 1e-9, `${w} target at ${t.t}`);
        assert.ok(Math.abs(((g.target.heading_deg - t.heading_deg + 540) % 360) - 180) <= 0.05 + 1e-6, `${w} target heading`);
      }
      const e = rows.find((r) => r.agent === "estimate");
      if (e) assert.ok(Math.abs(g.estimate.x - e.x) <= 5e-4 + 1e-9 && Math.abs(g.estimate.y - e.y) <= 5e-4 + 1e-9, `${w} estimate at ${e.t}`);
    });
    assert.ok(checked > 1000, `${w}: ${checked} agent-frames checked`);
    await page.close();
  }
});

test("failed agents are reported failed from their failure on", async () => {
  const { page } = await open("ring-fault-respace");
  const r = await page.evaluate(() => {
    const v = window.vigil, e = v.data.events.find((x) => x.kind === "agent_fail");
    v.seek(e.t - 1);
    const before = v.agents()[e.agent].failed;
    v.seek(e.t + 1);
    return { before, after: v.agents()[e.agent].failed, layer: "failed" in v.layers };
  });
  assert.deepEqual(r, { before: false, after: true, layer: true });
  await page.close();
});

test("joined agents appear from their join, a failed sensor is marked, positions stay absolute far out", async () => {
  const { page } = await open("far");
  const r = await page.evaluate(() => {
    const v = window.vigil, at = (t) => { v.seek(t); return v.agents(); };
    return {
      before: at(39.5).length, after: at(40.5).length, later: at(70).length,
      sensor: [at(49.5)[3].sensor_failed, at(55)[3].sensor_failed, at(60.5)[3].sensor_failed],
      failed: at(31)[2].failed, x: at(70)[0].x, origin: v.origin,
    };
  });
  assert.deepEqual([r.before, r.after, r.later], [7, 8, 9]);
  assert.deepEqual(r.sensor, [false, true, false]);
  assert.equal(r.failed, true);
  assert.ok(Math.abs(r.x - 100000) < 200 && r.origin.x === 100000, JSON.stringify(r));
  await page.close();
});

test("play advances time at the chosen speed, pause holds it, and the keys move through frames", async () => {
  const { page } = await open("ring-paper");
  for (const speed of [0.5, 4, 16]) {
    const r = await page.evaluate(async (speed) => {
      const v = window.vigil;
      v.seek(0);
      v.setSpeed(speed);
      v.play();
      // Read in animation frames, as the page advances time: (run time, frame timestamp).
      const frame = () => new Promise((ok) => requestAnimationFrame((ts) => requestAnimationFrame(() => ok([v.time, ts]))));
      await frame();
      const [t0, w0] = await frame();
      await new Promise((ok) => setTimeout(ok, 1500));
      const [t1, w1] = await frame();
      v.pause();
      return { rate: (t1 - t0) / ((w1 - w0) / 1000), playing: v.playing };
    }, speed);
    assert.ok(Math.abs(r.rate / speed - 1) < 0.15, `at ${speed}×, run time went ${r.rate.toFixed(3)}× the wall clock`);
  }
  const held = await page.evaluate(async () => {
    const v = window.vigil, t0 = v.time;
    await new Promise((ok) => setTimeout(ok, 500));
    return [t0, v.time, v.playing];
  });
  assert.equal(held[0], held[1], "paused time holds");
  assert.equal(held[2], false);
  // Keyboard: Home, → steps one frame, space plays and pauses, End.
  await page.locator("#view").focus();
  await page.keyboard.press("Home");
  assert.equal(await page.evaluate(() => window.vigil.frame), 0);
  await page.keyboard.press("ArrowRight");
  await page.keyboard.press("ArrowRight");
  assert.equal(await page.evaluate(() => window.vigil.frame), 2);
  await page.keyboard.press("ArrowLeft");
  assert.equal(await page.evaluate(() => window.vigil.frame), 1);
  // From between two frames, ← goes to the earlier of them.
  const between = await page.evaluate(() => {
    const v = window.vigil;
    v.setTime((v.times[50] + v.times[51]) / 2);
    return [v.time > v.times[50] && v.time < v.times[51], v.frame];
  });
  assert.deepEqual(between, [true, 50]);
  await page.keyboard.press("ArrowLeft");
  assert.equal(await page.evaluate(() => window.vigil.frame), 50);
  assert.equal(await page.evaluate(() => window.vigil.time === window.vigil.times[50]), true);
  await page.keyboard.press("ArrowLeft");
  assert.equal(await page.evaluate(() => window.vigil.frame), 49);
  await page.keyboard.press(" ");
  await page.waitForTimeout(300);
  assert.equal(await page.evaluate(() => window.vigil.playing), true);
  await page.keyboard.press(" ");
  assert.equal(await page.evaluate(() => window.vigil.playing), false);
  await page.keyboard.press("End");
  assert.equal(await page.evaluate(() => window.vigil.frame), await page.evaluate(() => window.vigil.frames - 1));
  // The slider scrubs: half way along it is half way through the run.
  const box = await page.locator("#scrub").boundingBox();
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  const mid = await page.evaluate(() => window.vigil.time / window.vigil.times[window.vigil.frames - 1]);
  assert.ok(Math.abs(mid - 0.5) < 0.03, `slider at its middle gave ${mid}`);
  await page.close();
});

test("the first frame shows agents in their colours; ring-paper mid-run shows a green footprint", async () => {
  const { page } = await open("ring-paper");
  // Panels off (key h): the legend's swatches are in the same colours.
  await page.locator("#view").focus();
  await page.keyboard.press("h");
  assert.equal(await page.locator("#legend").isVisible(), false);
  await page.evaluate(() => window.vigil.seek(0));
  const first = agentColours(decodePng(await page.locator("#view").screenshot()));
  // ring-paper's six agents are colours 0–5: each drawn.
  assert.ok(first.slice(0, 6).every((n) => n >= 4), `first frame: pixels per agent colour ${first}`);
  // Panned onto empty ground, none.
  await page.evaluate(() => { window.vigil.setFollow(false); });
  const box = await page.locator("#view").boundingBox();
  await page.mouse.move(box.x + 100, box.y + 100);
  await page.mouse.wheel(0, -2000);
  await page.mouse.move(box.x + 10, box.y + 10);
  const empty = agentColours(decodePng(await page.locator("#view").screenshot()));
  assert.ok(empty.every((n) => n < 4), `zoomed onto empty ground: ${empty}`);
  await page.evaluate(() => window.vigil.fit());
  // Trails off: agent 2's trail is the same green.
  await page.evaluate(() => { window.vigil.setLayer("trails", false); window.vigil.seek(60); });
  const mid = decodePng(await page.locator("#view").screenshot());
  const green = countPixels(mid, isFootprintGreen);
  assert.ok(green >= 300, `mid-run: ${green} footprint-green pixels`);
  // With the footprints layer off, the green goes.
  await page.evaluate(() => { window.vigil.setLayer("footprints", false); window.vigil.seek(60); });
  const off = decodePng(await page.locator("#view").screenshot());
  assert.ok(countPixels(off, isFootprintGreen) < green / 20, "footprints hidden");
  await page.close();
});

test("hovering an agent shows its index, speed, turn rate and errors at the cursor's time", async () => {
  const { page } = await open("ring-paper");
  const a = await page.evaluate(() => {
    const v = window.vigil;
    v.seek(40);
    const a = v.agents()[3];
    const [sx, sy] = v.toScreen(a.x, a.y);
    return { ...a, sx, sy };
  });
  const box = await page.locator("#view").boundingBox();
  await page.mouse.move(box.x + a.sx, box.y + a.sy);
  await page.waitForTimeout(100);
  const info = await page.locator("#info").innerText();
  assert.match(info, /agent 3/);
  assert.ok(info.includes(`${a.speed.toFixed(3)} m/s`), info);
  assert.ok(info.includes(`${a.turn_rate_deg_s.toFixed(1)} °/s`), info);
  assert.ok(info.includes(`${a.e_dist.toFixed(3)} m`), info);
  assert.ok(info.includes(`${a.e_angle_deg.toFixed(1)} °`), info);
  await page.close();
});

test("wheel zooms about the cursor, drag pans, fit restores", async () => {
  const { page } = await open("hexagon");
  await page.click("#fit");
  const box = await page.locator("#view").boundingBox();
  const probe = () => page.evaluate(() => window.vigil.toScreen(0, 0).concat(window.vigil.toScreen(1, 0)));
  const [x0, y0, x1] = await probe();
  await page.mouse.move(box.x + 300, box.y + 200);
  await page.mouse.wheel(0, -400);
  await page.waitForTimeout(50);
  const [zx0, zy0, zx1] = await probe();
  assert.ok(zx1 - zx0 > 1.5 * (x1 - x0), "zoomed in");
  await page.mouse.down();
  await page.mouse.move(box.x + 400, box.y + 260, { steps: 4 });
  await page.mouse.up();
  const [px0, py0] = await probe();
  assert.ok(Math.abs(px0 - zx0 - 100) < 1 && Math.abs(py0 - zy0 - 60) < 1, `panned by (${px0 - zx0}, ${py0 - zy0})`);
  await page.click("#fit");
  const [fx0, fy0] = await probe();
  assert.ok(Math.abs(fx0 - x0) < 1e-6 && Math.abs(fy0 - y0) < 1e-6, "fit restores the first view");
  await page.close();
});

test("a long run opens followed at the formation's size; fit shows all of it; a small window folds the panels", async () => {
  const { page } = await open("ring-fault-respace", { width: 800, height: 560 });
  const inside = (inner, outer) => inner[0] >= outer[0] - 1e-6 && inner[1] >= outer[1] - 1e-6 && inner[2] <= outer[2] + 1e-6 && inner[3] <= outer[3] + 1e-6;
  let r = await page.evaluate(() => ({ following: window.vigil.following, view: window.vigil.viewBox(), run: window.vigil.runBox }));
  assert.equal(r.following, true, "opens following");
  assert.ok(!inside(r.run, r.view) && r.view[2] - r.view[0] < (r.run[2] - r.run[0]) / 2, "zoomed to the formation, not the run");
  // Following, the formation's origin stays put on the screen as it moves.
  const held = await page.evaluate(() => [10, 100].map((t) => { window.vigil.seek(t); const p = window.vigil.agents()[0]; return window.vigil.toScreen(p.x, p.y); }));
  assert.ok(Math.hypot(held[0][0] - held[1][0], held[0][1] - held[1][1]) < 200, `agent 0 on screen at 10 s and 100 s: ${held}`);
  assert.equal(await page.locator("#layers details").evaluate((d) => d.open), false, "layers folded at 560 px");
  // Following, the wheel still zooms about the cursor: the agent under it stays under it.
  const view = await page.locator("#view").boundingBox();
  const before = await page.evaluate(() => { const p = window.vigil.agents()[3]; return window.vigil.toScreen(p.x, p.y); });
  await page.mouse.move(view.x + before[0], view.y + before[1]);
  await page.mouse.wheel(0, -500);
  await page.waitForTimeout(100);
  const after = await page.evaluate(() => ({ following: window.vigil.following, at: (() => { const p = window.vigil.agents()[3]; return window.vigil.toScreen(p.x, p.y); })() }));
  assert.equal(after.following, true);
  assert.ok(Math.hypot(after.at[0] - before[0], after.at[1] - before[1]) < 1, `agent 3 moved from ${before} to ${after.at}`);
  await page.click("#fit");
  r = await page.evaluate(() => ({ following: window.vigil.following, view: window.vigil.viewBox(), run: window.vigil.runBox }));
  assert.equal(r.following, false, "fit stops following");
  assert.ok(inside(r.run, r.view), `fit shows the whole run: ${r.run} in ${r.view}`);
  // A click on the coverage strip seeks there.
  const strip = await page.locator("#strip").boundingBox();
  const label = 56, right = 10;
  await page.mouse.click(strip.x + label + 0.25 * (strip.width - label - right), strip.y + 8);
  const at = await page.evaluate(() => window.vigil.time / window.vigil.times[window.vigil.frames - 1]);
  assert.ok(Math.abs(at - 0.25) < 0.01, `strip click at 25 % gave ${at}`);
  await page.close();
});

test("layers are offered for the features a run has", async () => {
  const layers = {};
  for (const w of ["hexagon", "ring-paper", "ring-paper-tracked", "ring-paper-radio", "obstacles-safe", "ring-fault-respace", "swarm-sensors"]) {
    const { page } = await open(w);
    layers[w] = await page.evaluate(() => Object.keys(window.vigil.layers).sort().join(" "));
    await page.close();
  }
  assert.equal(layers.hexagon, "labels leaders slots trails");
  assert.equal(layers["ring-paper"], "contacts footprints labels leaders slots target trails");
  assert.equal(layers["ring-paper-tracked"], "estimate footprints labels leaders slots target trails");
  assert.equal(layers["ring-paper-radio"], "estimate footprints labels leaders own radio slots target trails");
  assert.equal(layers["obstacles-safe"], "filter labels leaders obstacles slots trails");
  assert.equal(layers["ring-fault-respace"], "contacts failed footprints labels leaders slots target trails");
  assert.equal(layers["swarm-sensors"].includes("footprints"), true, "the swarm was given sensors");
});

test("each agent's own estimate is the one trajectory.csv records", async () => {
  const { page, problems } = await open("ring-paper-radio");
  const rows = readCsv("ring-paper-radio");
  let checked = 0;
  for (const t of [10, 60, 110]) {
    await page.evaluate((t) => window.vigil.seek(t), t);
    const at = await page.evaluate(() => ({ time: window.vigil.time, own: window.vigil.ownEstimates(), target: window.vigil.target() }));
    const key = [...rows.keys()].reduce((best, k) => (Math.abs(+k - at.time) < Math.abs(+best - at.time) ? k : best));
    for (const row of rows.get(key).filter((r) => /^\d+$/.test(r.agent))) {
      const e = at.own[+row.agent];
      const error = Math.hypot(e.x - at.target.x, e.y - at.target.y);
      assert.ok(Math.abs(error - +row.estimate_error) < 3e-3, `t ${key}, agent ${row.agent}: page ${error}, csv ${row.estimate_error}`);
      checked++;
    }
  }
  assert.ok(checked >= 18, `${checked} agents checked`);
  // Hovering an agent joins it to its estimate; the radio layer draws without errors.
  await page.evaluate(() => { window.vigil.select(2); window.vigil.setLayer("radio", true); });
  await page.waitForTimeout(100);
  assert.deepEqual(problems, []);
  await page.close();
});

// Frames drawn per second from requestAnimationFrame while the whole run
// plays at 4× (the work per drawn frame does not depend on the speed).
async function playedFps(world) {
  const { page } = await open(world);
  const r = await page.evaluate(async () => {
    const v = window.vigil, end = v.times[v.frames - 1];
    v.seek(0);
    v.setSpeed(4);
    v.play();
    const start = v.stats.draws, w0 = performance.now();
    await new Promise((ok) => { const check = () => (v.playing ? setTimeout(check, 50) : ok()); check(); });
    const fps = ((v.stats.draws - start) * 1000) / (performance.now() - w0);
    return { fps, last2s: v.fps(), end, parts: v.stats.parts };
  });
  await page.close();
  console.log(`${world}: ${r.fps.toFixed(1)} frames/s over the whole run at 4×; last draw ${JSON.stringify(Object.fromEntries(Object.entries(r.parts).map(([k, x]) => [k, +x.toFixed(1)])))} ms`);
  return r.fps;
}

// The better of two plays: one stall of the machine is not the page's.
const bestFps = async (world, bound) => {
  const first = await playedFps(world);
  return first >= bound ? first : Math.max(first, await playedFps(world));
};

test("swarm-1000 plays at 30 frames per second or more", async () => {
  const fps = await bestFps("swarm-1000", 30);
  assert.ok(fps >= 30, `${fps} fps`);
});

test("1,000 agents with footprints play at 20 frames per second or more", async () => {
  // Measured 31–44 on the 2-core VM (the low end on a fresh CI clone); the
  // bound catches a regression (drawing twice as slow), not a goal.
  const fps = await bestFps("swarm-sensors", 20);
  assert.ok(fps >= 20, `${fps} fps`);
});

test("swarm-100k's replay opens, every one of its 100,000 agents in it (kinematic plant, 2 s)", async () => {
  const out = join(dir, "swarm-100k");
  const world = join(ROOT, "worlds", "swarm-100k.toml");
  try {
    execFileSync(VIGIL, ["run", world, "--plant", "kinematic", "--duration", "2", "--out", out, "--quiet"], { stdio: "inherit" });
  } catch (e) {
    // Exit 1: 2 s is shorter than its settle time, so its [expect] cannot hold; the files are written.
    if (e.status !== 1) throw e;
  }
  runs["swarm-100k"] = { out, url: pathToFileURL(join(out, "replay.html")).href };
  const { page, problems } = await open("swarm-100k");
  const { frames, facts } = await page.evaluate(() => ({ frames: window.vigil.frames, facts: document.getElementById("facts").textContent }));
  assert.ok(frames >= 2, `${frames} frames`);
  assert.match(facts, /agents 100000/);
  assert.deepEqual(problems, []);
  await page.close();
});
