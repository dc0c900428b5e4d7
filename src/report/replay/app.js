// Vigil replay: plays one run back from the data embedded in this page.
// No network: everything it draws is in the JSON document of the page's
// "vigil-data" script element,
// whose streams are base64 zigzag-varint deltas (src/report/replay/encode.rs).
// window.vigil exposes the state for tests and for the curious.
"use strict";
(function () {
  const DATA = JSON.parse(document.getElementById("vigil-data").textContent);
  const PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
  const COLOURS = {
    seen: "rgba(44,160,44,0.35)", unseen: "rgba(150,150,150,0.16)", target: "#111", targetPath: "#999",
    estimate: "#d6307a", vl1: "#1f77b4", vl2: "#ff7f0e", slot: "#555", filter: "#e6550d", infeasible: "#b00020",
    contact: "#d62728", failed: "#c4c4c4", event: "#8a2be2", obstacle: "#c9c9c9",
  };
  const SPEEDS = [0.25, 0.5, 1, 2, 4, 8, 16];
  const TRAIL_S = 12; // seconds of trail behind each agent
  const TRAIL_POINTS = 90; // points per trail at most…
  const TRAIL_BUDGET = 24000; // …and in all trails together (large teams get shorter steps)
  const TRAIL_BUCKETS = 5; // fading steps
  const FLASH_S = 2; // a contact flashes this long (run time)
  const MAX_STRIP_ROWS = 48;

  // ---- decoding ---------------------------------------------------------
  function bytesOf(b64) {
    const s = atob(b64 || "");
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out;
  }
  // Zigzag LEB128 varints to numbers (arithmetic, not bit operations, so
  // values beyond 32 bits stay exact up to 2^53).
  function varints(b64) {
    const b = bytesOf(b64);
    let count = 0;
    for (let i = 0; i < b.length; i++) if (b[i] < 128) count++;
    const out = new Float64Array(count);
    let z = 0, mul = 1, k = 0;
    for (let i = 0; i < b.length; i++) {
      const v = b[i];
      z += (v & 127) * mul;
      if (v < 128) {
        out[k++] = z % 2 === 1 ? -(z + 1) / 2 : z / 2;
        z = 0;
        mul = 1;
      } else mul *= 128;
    }
    return out;
  }
  // Cumulative sums of the deltas, less `origin` (in quanta), in units.
  function scalar(b64, per, origin = 0) {
    const d = varints(b64);
    let acc = 0;
    for (let i = 0; i < d.length; i++) { acc += d[i]; d[i] = (acc - origin) / per; }
    return d;
  }
  const S = DATA.streams;
  const times = scalar(S.time, 1e6);
  const F = times.length;
  const count = scalar(S.agent_count, 1);
  const offset = new Float64Array(F + 1);
  let maxAgents = 0;
  for (let f = 0; f < F; f++) { offset[f + 1] = offset[f] + count[f]; maxAgents = Math.max(maxAgents, count[f]); }
  // Each agent's values, frame after frame, less `origin` (in quanta), in units.
  function perAgent(b64, per, origin = 0) {
    const d = varints(b64);
    const out = new Float64Array(d.length);
    const last = new Float64Array(maxAgents);
    for (let f = 0; f < F; f++) {
      const o = offset[f];
      for (let i = 0; i < count[f]; i++) { last[i] += d[o + i]; out[o + i] = (last[i] - origin) / per; }
    }
    return out;
  }
  // Positions are kept relative to an origin near the run (a whole km), so
  // the canvas, which works in single precision, draws far-off runs sharply.
  // ORIGIN is in metres; everything the page reports is absolute.
  const firstValue = (b64) => varints((b64 || "").slice(0, 16))[0] || 0; // 12 bytes hold any varint
  const firstX = firstValue(S.x), firstY = firstValue(S.y);
  const ORIGIN = { xq: Math.round(firstX / 1e6) * 1e6, yq: Math.round(firstY / 1e6) * 1e6 };
  ORIGIN.x = ORIGIN.xq / 1e3;
  ORIGIN.y = ORIGIN.yq / 1e3;
  const A = {
    x: perAgent(S.x, 1e3, ORIGIN.xq), y: perAgent(S.y, 1e3, ORIGIN.yq),
    heading: perAgent(S.heading, 10), speed: perAgent(S.speed, 1e3),
    turn: perAgent(S.turn_rate, 10), eDist: perAgent(S.distance_error, 1e3),
    eAngle: perAgent(S.angle_error, 10), status: bytesOf(S.status),
  };
  const point = (kx, ky, kh) => S[kx] ? { x: scalar(S[kx], 1e3, ORIGIN.xq), y: scalar(S[ky], 1e3, ORIGIN.yq), h: kh && S[kh] ? scalar(S[kh], 10) : null } : null;
  const target = point("target_x", "target_y", "target_heading");
  const estimate = point("estimate_x", "estimate_y", null);
  const ellipse = S.ellipse_major ? { a: scalar(S.ellipse_major, 1e3), b: scalar(S.ellipse_minor, 1e3), angle: scalar(S.ellipse_angle, 10) } : null;
  const vl1 = point("vl1_x", "vl1_y", null), vl2 = point("vl2_x", "vl2_y", null);
  const OBSTACLES = DATA.obstacles.map((o) => o.circle
    ? { circle: { ...o.circle, x: o.circle.x - ORIGIN.x, y: o.circle.y - ORIGIN.y } }
    : { box: { ...o.box, x: o.box.x - ORIGIN.x, y: o.box.y - ORIGIN.y } });
  // Contacts: [frame, t, x, y, kind, a, b], positions relative.
  const CONTACTS = DATA.contacts.map((c) => [c[0], c[1], c[2] - ORIGIN.x, c[3] - ORIGIN.y, c[4], c[5], c[6]]);
  // Sensor failures from the events: per agent, [from, to) intervals.
  const sensorOff = new Map();
  for (const e of [...DATA.events].sort((a, b) => a.t - b.t)) {
    if (e.agent === null || e.agent === undefined) continue;
    const list = sensorOff.get(e.agent) || [];
    if (e.kind === "sensor_fail" && !(list.length && list[list.length - 1][1] === Infinity)) list.push([e.t, Infinity]);
    if (e.kind === "sensor_restore" && list.length && list[list.length - 1][1] === Infinity) list[list.length - 1][1] = e.t;
    sensorOff.set(e.agent, list);
  }
  const sensorFailed = (i, t) => (sensorOff.get(i) || []).some(([a, b]) => t + 1e-9 >= a && t + 1e-9 < b);
  const sensor = DATA.sensor;
  const hasCoverage = !!(target && sensor);
  const R = DATA.agent_radius;
  const anySensorEvent = DATA.events.some((e) => e.kind === "sensor_fail");
  let FASTEST = 0; // m/s over the ground at most, for what may trail into view
  for (let k = 0; k < A.speed.length; k++) FASTEST = Math.max(FASTEST, Math.abs(A.speed[k]));
  const duration = F > 0 ? times[F - 1] : 0;

  // ---- layers -----------------------------------------------------------
  const anyFailed = A.status.some((s) => s & 8);
  const LAYERS = [
    ["trails", "trails", true, true],
    ["footprints", "sensor footprints", !!sensor, true],
    ["target", "target and its path", !!target, true],
    ["estimate", "estimate and 2\u03c3 ellipse", !!estimate, true],
    ["leaders", "VL1 and VL2", true, true],
    ["slots", "slot points", true, false],
    ["obstacles", "obstacles", DATA.obstacles.length > 0, true],
    ["contacts", "contacts", DATA.contacts.length > 0, true],
    ["filter", "safety filter activity", !!DATA.filter, true],
    ["failed", "failed agents (greyed)", anyFailed || DATA.events.some((e) => e.kind === "agent_fail"), true],
    ["labels", "agent numbers", true, maxAgents <= 20],
  ].filter((l) => l[2]);
  const layers = {};
  for (const [key, , , on] of LAYERS) layers[key] = on;

  // ---- state ------------------------------------------------------------
  const view = document.getElementById("view");
  const ctx = view.getContext("2d");
  const strip = document.getElementById("strip");
  const sctx = strip.getContext("2d");
  const state = {
    time: 0, playing: false, speed: 1, lastTs: null, dirty: true, selected: -1, hover: -1,
    follow: false, followOffset: [0, 0],
    userCamera: false, // the user has moved the camera: a resize no longer reframes
  };
  const cam = { scale: 10, ox: 0, oy: 0 }; // screen = (ox + s·x, oy − s·y), CSS pixels
  const stats = { rafs: 0, draws: 0, drawMs: 0, fpsWindow: [], parts: {} }; // parts: ms per stage of the last draw
  // The strip without its cursor, drawn once per size.
  const stripBase = document.createElement("canvas");
  let stripReady = false;

  function frameAt(t) {
    let lo = 0, hi = F - 1;
    if (t <= times[0]) return 0;
    if (t >= times[hi]) return hi;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (times[mid] <= t) lo = mid; else hi = mid - 1; }
    return lo;
  }
  function nearestFrame(t) {
    const f = frameAt(t);
    return f + 1 < F && times[f + 1] - t < t - times[f] ? f + 1 : f;
  }
  // Frame f and the weight w ∈ [0, 1) of frame f + 1 at time t.
  function blendAt(t) {
    const f = frameAt(t);
    if (f + 1 >= F) return [f, 0];
    const span = times[f + 1] - times[f];
    return [f, span > 0 ? Math.min(1, Math.max(0, (t - times[f]) / span)) : 0];
  }
  function lerpAngleDeg(a, b, w) {
    let d = ((b - a + 540) % 360) - 180;
    return a + d * w;
  }
  // Agent i at time t: interpolated between frames while time is between them.
  function agentAt(i, t) {
    const [f, w] = blendAt(t);
    if (i >= count[f]) return null;
    const k = offset[f] + i;
    const out = {
      agent: i, x: A.x[k], y: A.y[k], heading_deg: A.heading[k], speed: A.speed[k], turn_rate_deg_s: A.turn[k],
      e_dist: A.eDist[k], e_angle_deg: A.eAngle[k], sees_target: (A.status[k] & 1) === 1,
      filtered: (A.status[k] >> 1) & 3, failed: (A.status[k] & 8) !== 0, frame: f, time: times[f],
      sensor_failed: anySensorEvent && sensorFailed(i, times[f]),
    };
    if (w > 0 && i < count[f + 1]) {
      const n = offset[f + 1] + i;
      out.x += (A.x[n] - out.x) * w;
      out.y += (A.y[n] - out.y) * w;
      out.heading_deg = lerpAngleDeg(out.heading_deg, A.heading[n], w);
      out.time = t;
    }
    return out;
  }
  const absolute = (p) => (p ? { ...p, x: p.x + ORIGIN.x, y: p.y + ORIGIN.y } : null);
  function pointAt(p, t) {
    if (!p) return null;
    const [f, w] = blendAt(t);
    const g = Math.min(f + 1, F - 1);
    return { x: p.x[f] + (p.x[g] - p.x[f]) * w, y: p.y[f] + (p.y[g] - p.y[f]) * w, heading_deg: p.h ? lerpAngleDeg(p.h[f], p.h[g], w) : null };
  }

  // ---- camera -----------------------------------------------------------
  function bounds() {
    let minX = Infinity, minY = Infinity, maxX = -Infinity, maxY = -Infinity;
    const add = (x, y, pad) => {
      if (!isFinite(x) || !isFinite(y)) return;
      minX = Math.min(minX, x - pad); maxX = Math.max(maxX, x + pad); minY = Math.min(minY, y - pad); maxY = Math.max(maxY, y + pad);
    };
    for (let k = 0; k < A.x.length; k++) add(A.x[k], A.y[k], R);
    if (target) for (let f = 0; f < F; f++) add(target.x[f], target.y[f], DATA.target_radius || 0);
    for (const o of OBSTACLES) {
      if (o.circle) add(o.circle.x, o.circle.y, o.circle.radius);
      else add(o.box.x, o.box.y, Math.hypot(o.box.half_x, o.box.half_y));
    }
    if (!isFinite(minX)) { minX = -1; maxX = 1; minY = -1; maxY = 1; }
    return { minX, minY, maxX, maxY };
  }
  const BOUNDS = bounds();
  // The live team's largest extent at any frame, footprints included (m).
  const FORMATION_SPAN = (() => {
    let span = 0;
    for (let f = 0; f < F; f++) {
      let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
      for (let i = 0; i < count[f]; i++) {
        const k = offset[f] + i;
        if (A.status[k] & 8) continue;
        x0 = Math.min(x0, A.x[k]); x1 = Math.max(x1, A.x[k]); y0 = Math.min(y0, A.y[k]); y1 = Math.max(y1, A.y[k]);
      }
      if (x1 >= x0) span = Math.max(span, x1 - x0, y1 - y0);
    }
    return span + 2 * (sensor ? sensor.range_max : 0) + 4 * R;
  })();
  function fit() {
    const w = view.clientWidth, h = view.clientHeight;
    const spanX = Math.max(BOUNDS.maxX - BOUNDS.minX, 1), spanY = Math.max(BOUNDS.maxY - BOUNDS.minY, 1);
    cam.scale = 0.92 * Math.min(w / spanX, h / spanY);
    cam.ox = w / 2 - cam.scale * (BOUNDS.minX + BOUNDS.maxX) / 2;
    cam.oy = h / 2 + cam.scale * (BOUNDS.minY + BOUNDS.maxY) / 2;
    state.dirty = true;
  }
  // Relative metres to CSS pixels and back (the API's toScreen takes absolute metres).
  const toScreen = (x, y) => [cam.ox + cam.scale * x, cam.oy - cam.scale * y];
  const toWorld = (sx, sy) => [(sx - cam.ox) / cam.scale, (cam.oy - sy) / cam.scale];

  // ---- drawing ----------------------------------------------------------
  function niceStep(raw) {
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }
  function drawGrid(w, h) {
    const step = niceStep(80 / cam.scale);
    const [x0, y1] = toWorld(0, 0), [x1, y0] = toWorld(w, h);
    ctx.beginPath();
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) { const [sx] = toScreen(x, 0); ctx.moveTo(sx, 0); ctx.lineTo(sx, h); }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) { const [, sy] = toScreen(0, y); ctx.moveTo(0, sy); ctx.lineTo(w, sy); }
    ctx.strokeStyle = "#f0f0f0";
    ctx.lineWidth = 1;
    ctx.stroke();
    // Scale bar.
    const px = step * cam.scale;
    ctx.fillStyle = "#333";
    ctx.fillRect(12, h - 18, px, 3);
    ctx.font = "11px system-ui, sans-serif";
    ctx.fillText(`${+step.toPrecision(3)} m`, 12, h - 24);
  }
  function worldTransform() {
    const dpr = window.devicePixelRatio || 1;
    ctx.setTransform(dpr * cam.scale, 0, 0, -dpr * cam.scale, dpr * cam.ox, dpr * cam.oy);
  }
  function screenTransform() {
    const dpr = window.devicePixelRatio || 1;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  }
  const px = (n) => n / cam.scale; // n CSS pixels in metres

  // The view's extent in relative metres, widened by `margin` m.
  function visibleBox(margin) {
    const [x0, y1] = toWorld(0, 0), [x1, y0] = toWorld(view.clientWidth, view.clientHeight);
    return [x0 - margin, y0 - margin, x1 + margin, y1 + margin];
  }
  const inBox = (b, x, y) => x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3];

  function drawObstacles() {
    ctx.fillStyle = COLOURS.obstacle;
    ctx.strokeStyle = "#999";
    ctx.lineWidth = px(1);
    for (const o of OBSTACLES) {
      ctx.beginPath();
      if (o.circle) ctx.arc(o.circle.x, o.circle.y, o.circle.radius, 0, 2 * Math.PI);
      else {
        const b = o.box, a = (b.angle_deg * Math.PI) / 180, c = Math.cos(a), s = Math.sin(a);
        const corners = [[-1, -1], [1, -1], [1, 1], [-1, 1]].map(([u, v]) => [b.x + c * u * b.half_x - s * v * b.half_y, b.y + s * u * b.half_x + c * v * b.half_y]);
        ctx.moveTo(corners[0][0], corners[0][1]);
        for (const p of corners.slice(1)) ctx.lineTo(p[0], p[1]);
        ctx.closePath();
      }
      ctx.fill();
      ctx.stroke();
    }
  }
  let targetPath = null;
  function drawTargetPath() {
    if (!targetPath) {
      targetPath = new Path2D();
      for (let f = 0; f < F; f++) (f ? targetPath.lineTo : targetPath.moveTo).call(targetPath, target.x[f], target.y[f]);
    }
    ctx.setLineDash([px(5), px(4)]);
    ctx.strokeStyle = COLOURS.targetPath;
    ctx.lineWidth = px(1);
    ctx.stroke(targetPath);
    ctx.setLineDash([]);
  }
  function drawTrails(t, f) {
    const paths = [];
    for (let k = 0; k < PALETTE.length * TRAIL_BUCKETS; k++) paths.push(null);
    let first = f;
    while (first > 0 && times[f] - times[first - 1] <= TRAIL_S) first--;
    const points = Math.max(8, Math.min(TRAIL_POINTS, Math.floor(TRAIL_BUDGET / Math.max(1, count[f]))));
    const stride = Math.max(1, Math.ceil((f - first) / points));
    const n = count[f];
    const greyPaths = [];
    const box = visibleBox(TRAIL_S * (FASTEST + 1));
    for (let i = 0; i < n; i++) {
      const k0 = offset[f] + i;
      const failed = (A.status[k0] & 8) !== 0;
      if (!layers.failed && failed) continue;
      if (!inBox(box, A.x[k0], A.y[k0])) continue;
      const now = agentAt(i, t);
      let px0 = now.x, py0 = now.y, bucket = -1, path = null;
      for (let g = f; g >= first; g -= stride) {
        if (i >= count[g]) break;
        const k = offset[g] + i;
        const age = (t - times[g]) / TRAIL_S;
        const b = Math.min(TRAIL_BUCKETS - 1, Math.floor(age * TRAIL_BUCKETS));
        if (b !== bucket) {
          const slot = (i % PALETTE.length) * TRAIL_BUCKETS + b;
          path = failed ? (greyPaths[b] || (greyPaths[b] = new Path2D())) : paths[slot] || (paths[slot] = new Path2D());
          path.moveTo(px0, py0);
          bucket = b;
        }
        path.lineTo(A.x[k], A.y[k]);
        px0 = A.x[k]; py0 = A.y[k];
      }
    }
    ctx.lineWidth = px(1.5);
    for (let k = 0; k < paths.length; k++) {
      if (!paths[k]) continue;
      ctx.globalAlpha = 0.75 * (1 - (k % TRAIL_BUCKETS) / TRAIL_BUCKETS);
      ctx.strokeStyle = PALETTE[Math.floor(k / TRAIL_BUCKETS)];
      ctx.stroke(paths[k]);
    }
    // A failed agent's trail: dashed grey (palette grey is a live agent's).
    ctx.setLineDash([px(4), px(3)]);
    greyPaths.forEach((p, b) => {
      if (!p) return;
      ctx.globalAlpha = 0.9 * (1 - b / TRAIL_BUCKETS);
      ctx.strokeStyle = "#999";
      ctx.stroke(p);
    });
    ctx.setLineDash([]);
    ctx.globalAlpha = 1;
  }
  function sector(path, x, y, headingDeg) {
    const axis = ((headingDeg + sensor.axis_deg) * Math.PI) / 180;
    const full = sensor.fov_deg >= 359.999;
    const half = (sensor.fov_deg * Math.PI) / 360;
    const a0 = full ? 0 : axis - half, a1 = full ? 2 * Math.PI : axis + half;
    path.moveTo(x + sensor.range_max * Math.cos(a0), y + sensor.range_max * Math.sin(a0));
    path.arc(x, y, sensor.range_max, a0, a1, false);
    if (sensor.range_min > 0) {
      path.lineTo(x + sensor.range_min * Math.cos(a1), y + sensor.range_min * Math.sin(a1));
      path.arc(x, y, sensor.range_min, a1, a0, true);
    } else if (!full) path.lineTo(x, y);
    path.closePath();
  }
  function drawFootprints(agents) {
    const seen = new Path2D(), unseen = new Path2D(), off = new Path2D();
    const box = visibleBox(sensor.range_max);
    let anyOff = false;
    for (const a of agents) {
      // A failed agent has no footprint; a failed sensor's is only outlined.
      if (a.failed || !inBox(box, a.x, a.y)) continue;
      if (a.sensor_failed) { sector(off, a.x, a.y, a.heading_deg); anyOff = true; } else sector(a.sees_target ? seen : unseen, a.x, a.y, a.heading_deg);
    }
    ctx.fillStyle = COLOURS.unseen;
    ctx.fill(unseen, "nonzero");
    ctx.fillStyle = COLOURS.seen;
    ctx.fill(seen, "nonzero");
    if (anyOff) {
      ctx.setLineDash([px(4), px(3)]);
      ctx.strokeStyle = "#888";
      ctx.lineWidth = px(1);
      ctx.stroke(off);
      ctx.setLineDash([]);
    }
  }
  function slotPoint(a, l1) {
    // e_dist = |r − VL1| − d and e_angle = ∠(r − VL1) − φ − α, so the slot
    // is VL1 + d·e(∠(r − VL1) − e_angle).
    const dx = a.x - l1.x, dy = a.y - l1.y;
    const d = Math.hypot(dx, dy) - a.e_dist;
    const ang = Math.atan2(dy, dx) - (a.e_angle_deg * Math.PI) / 180;
    return [l1.x + d * Math.cos(ang), l1.y + d * Math.sin(ang)];
  }
  function drawSlots(agents, l1) {
    const p = new Path2D(), s = px(3);
    for (const a of agents) {
      if (a.failed) continue;
      const [x, y] = slotPoint(a, l1);
      p.moveTo(x - s, y); p.lineTo(x + s, y); p.moveTo(x, y - s); p.lineTo(x, y + s);
    }
    ctx.strokeStyle = COLOURS.slot;
    ctx.lineWidth = px(1);
    ctx.stroke(p);
  }
  function diamond(x, y, size, colour) {
    ctx.beginPath();
    ctx.moveTo(x, y + size); ctx.lineTo(x + size, y); ctx.lineTo(x, y - size); ctx.lineTo(x - size, y); ctx.closePath();
    ctx.fillStyle = colour;
    ctx.fill();
  }
  function drawLeaders(t) {
    const a = pointAt(vl1, t), b = pointAt(vl2, t);
    ctx.beginPath();
    ctx.moveTo(a.x, a.y); ctx.lineTo(b.x, b.y);
    ctx.setLineDash([px(3), px(3)]);
    ctx.strokeStyle = "#888";
    ctx.lineWidth = px(1);
    ctx.stroke();
    ctx.setLineDash([]);
    diamond(a.x, a.y, px(5), COLOURS.vl1);
    diamond(b.x, b.y, px(5), COLOURS.vl2);
  }
  function drawAgents(agents) {
    const r = Math.max(R, px(1.5));
    const bodies = PALETTE.map(() => new Path2D());
    const grey = new Path2D(), noses = new Path2D(), crosses = new Path2D();
    const box = visibleBox(2 * r);
    for (const a of agents) {
      if ((a.failed && !layers.failed) || !inBox(box, a.x, a.y)) continue;
      const path = a.failed ? grey : bodies[a.agent % PALETTE.length];
      path.moveTo(a.x + r, a.y);
      path.arc(a.x, a.y, r, 0, 2 * Math.PI);
      const h = (a.heading_deg * Math.PI) / 180;
      noses.moveTo(a.x, a.y);
      noses.lineTo(a.x + 1.6 * r * Math.cos(h), a.y + 1.6 * r * Math.sin(h));
      if (a.failed) {
        const c = 0.7 * r;
        crosses.moveTo(a.x - c, a.y - c); crosses.lineTo(a.x + c, a.y + c); crosses.moveTo(a.x - c, a.y + c); crosses.lineTo(a.x + c, a.y - c);
      }
    }
    bodies.forEach((p, k) => { ctx.fillStyle = PALETTE[k]; ctx.fill(p); });
    ctx.fillStyle = COLOURS.failed;
    ctx.fill(grey);
    ctx.strokeStyle = "#222";
    ctx.lineWidth = Math.min(px(1.5), 0.5 * r);
    ctx.stroke(noses);
    ctx.strokeStyle = "#333";
    ctx.stroke(crosses);
  }
  function drawFilter(agents) {
    const changed = new Path2D(), infeasible = new Path2D();
    const r = Math.max(R, px(1.5)) + px(3);
    for (const a of agents) {
      if (!a.filtered) continue;
      const p = a.filtered === 2 ? infeasible : changed;
      p.moveTo(a.x + r, a.y);
      p.arc(a.x, a.y, r, 0, 2 * Math.PI);
    }
    ctx.lineWidth = px(2);
    ctx.strokeStyle = COLOURS.filter;
    ctx.stroke(changed);
    ctx.strokeStyle = COLOURS.infeasible;
    ctx.stroke(infeasible);
  }
  function drawTarget(t) {
    const p = pointAt(target, t);
    const r = Math.max(DATA.target_radius || 0, px(4));
    ctx.beginPath();
    ctx.arc(p.x, p.y, r, 0, 2 * Math.PI);
    ctx.fillStyle = COLOURS.target;
    ctx.fill();
    if (p.heading_deg !== null) {
      const h = (p.heading_deg * Math.PI) / 180;
      ctx.beginPath();
      ctx.moveTo(p.x, p.y);
      ctx.lineTo(p.x + 2 * r * Math.cos(h), p.y + 2 * r * Math.sin(h));
      ctx.strokeStyle = COLOURS.target;
      ctx.lineWidth = px(2);
      ctx.stroke();
    }
  }
  function drawEstimate(t, f) {
    const p = pointAt(estimate, t);
    ctx.strokeStyle = COLOURS.estimate;
    ctx.lineWidth = px(1.5);
    if (ellipse && ellipse.a[f] > 0) {
      ctx.beginPath();
      ctx.ellipse(p.x, p.y, Math.max(ellipse.a[f], px(1)), Math.max(ellipse.b[f], px(1)), (ellipse.angle[f] * Math.PI) / 180, 0, 2 * Math.PI);
      ctx.stroke();
    }
    const s = px(6);
    ctx.beginPath();
    ctx.moveTo(p.x - s, p.y - s); ctx.lineTo(p.x + s, p.y + s); ctx.moveTo(p.x - s, p.y + s); ctx.lineTo(p.x + s, p.y - s);
    ctx.lineWidth = px(2);
    ctx.stroke();
  }
  function drawContacts(t) {
    let any = false;
    const p = new Path2D();
    for (const c of CONTACTS) {
      const age = t - c[1];
      if (age < 0 || age > FLASH_S) continue;
      const r = Math.max(2 * R, px(8)) * (1 + age);
      p.moveTo(c[2] + r, c[3]);
      p.arc(c[2], c[3], r, 0, 2 * Math.PI);
      any = true;
    }
    if (!any) return;
    ctx.strokeStyle = COLOURS.contact;
    ctx.lineWidth = px(2.5);
    ctx.stroke(p);
  }
  function drawLabels(agents) {
    screenTransform();
    ctx.font = "11px system-ui, sans-serif";
    ctx.fillStyle = "#222";
    for (const a of agents) {
      const [sx, sy] = toScreen(a.x, a.y);
      ctx.fillText(String(a.agent), sx + Math.max(R * cam.scale, 2) + 3, sy - 3);
    }
    worldTransform();
  }
  function drawSelection(agents) {
    const i = state.selected >= 0 ? state.selected : state.hover;
    if (i < 0 || i >= agents.length) return;
    const a = agents[i];
    ctx.beginPath();
    ctx.arc(a.x, a.y, Math.max(R, px(1.5)) + px(6), 0, 2 * Math.PI);
    ctx.strokeStyle = "#000";
    ctx.lineWidth = px(1.5);
    ctx.stroke();
  }

  function currentAgents(t) {
    const [f] = blendAt(t);
    const out = new Array(count[f]);
    for (let i = 0; i < count[f]; i++) out[i] = agentAt(i, t);
    return out;
  }

  function draw() {
    const t0 = performance.now();
    const dpr = window.devicePixelRatio || 1;
    const w = view.clientWidth, h = view.clientHeight;
    if (view.width !== Math.round(w * dpr) || view.height !== Math.round(h * dpr)) {
      view.width = Math.round(w * dpr);
      view.height = Math.round(h * dpr);
    }
    screenTransform();
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, w, h);
    drawGrid(w, h);
    if (F === 0) return;
    const t = state.time;
    const [f] = blendAt(t);
    const agents = currentAgents(t);
    if (state.follow) {
      // VL1, the formation's origin, held where the user put it (the view's
      // centre plus an offset that drags and wheel zooms move).
      const p = pointAt(vl1, t);
      cam.ox = w / 2 + state.followOffset[0] - cam.scale * p.x;
      cam.oy = h / 2 + state.followOffset[1] + cam.scale * p.y;
    }
    worldTransform();
    const lap = (key, t1) => { const now = performance.now(); stats.parts[key] = now - t1; return now; };
    let t1 = performance.now();
    if (layers.obstacles) drawObstacles();
    if (target && layers.target) drawTargetPath();
    t1 = lap("setup", t0);
    if (layers.trails) drawTrails(t, f);
    t1 = lap("trails", t1);
    if (sensor && layers.footprints) drawFootprints(agents);
    t1 = lap("footprints", t1);
    if (layers.slots) drawSlots(agents, pointAt(vl1, t));
    if (layers.leaders) drawLeaders(t);
    drawAgents(agents);
    t1 = lap("agents", t1);
    if (DATA.filter && layers.filter) drawFilter(agents);
    if (target && layers.target) drawTarget(t);
    if (estimate && layers.estimate) drawEstimate(t, f);
    if (layers.contacts) drawContacts(t);
    if (layers.labels) drawLabels(agents);
    drawSelection(agents);
    screenTransform();
    updateReadouts(t, f, agents);
    t1 = lap("overlays", t1);
    drawStripCursor(t);
    lap("strip", t1);
    stats.draws++;
    stats.drawMs = performance.now() - t0;
  }

  // ---- readouts ---------------------------------------------------------
  const el = (id) => document.getElementById(id);
  const fmt = (v, d) => (Number.isFinite(v) ? v.toFixed(d) : "—");
  const EVENT_SHOW_S = 4; // an event's line stays this long (run time) under the clock
  function describeEvent(e) {
    const who = `agent ${e.agent}`;
    return { agent_fail: `${who} fails`, sensor_fail: `${who}'s sensor fails`, sensor_restore: `${who}'s sensor is back`,
      agent_join: "an agent joins" }[e.kind] || e.kind + (e.agent !== null && e.agent !== undefined ? ` (${who})` : "");
  }
  let eventsShown = "";
  function updateReadouts(t, f, agents) {
    el("clock").textContent = `t = ${fmt(t, 2)} s`;
    const recent = DATA.events.filter((e) => t + 1e-9 >= e.t && t < e.t + EVENT_SHOW_S).map((e) => `${fmt(e.t, 1)} s · ${describeEvent(e)}`).join("\n");
    if (recent !== eventsShown) { el("events").textContent = recent; eventsShown = recent; }
    el("time").textContent = `${fmt(t, 2)} / ${fmt(duration, 2)} s · frame ${f + 1}/${F}`;
    const scrub = el("scrub");
    if (document.activeElement !== scrub || state.playing) scrub.value = String(t);
    el("play").classList.toggle("playing", state.playing);
    const i = state.selected >= 0 ? state.selected : state.hover;
    const info = el("info");
    if (i < 0 || i >= agents.length) { info.hidden = true; return; }
    const a = agents[i];
    const rows = [
      ["speed", `${fmt(a.speed, 3)} m/s`],
      ["turn rate", `${fmt(a.turn_rate_deg_s, 1)} \u00b0/s`],
      ["distance error", `${fmt(a.e_dist, 3)} m`],
      ["angle error", `${fmt(a.e_angle_deg, 1)} \u00b0`],
      ["heading", `${fmt(a.heading_deg, 1)} \u00b0`],
      ["position", `${fmt(a.x + ORIGIN.x, 3)}, ${fmt(a.y + ORIGIN.y, 3)} m`],
    ];
    if (hasCoverage) rows.push(["sees the target", a.sees_target ? "yes" : "no"]);
    if (a.sensor_failed) rows.push(["sensor", "failed"]);
    if (DATA.filter) rows.push(["safety filter", ["left alone", "changed", "infeasible"][a.filtered] || "—"]);
    if (a.failed) rows.push(["state", "failed"]);
    info.innerHTML = "";
    const head = document.createElement("b");
    head.textContent = `agent ${a.agent}` + (state.selected >= 0 ? " (pinned)" : "");
    const table = document.createElement("table");
    for (const [k, v] of rows) {
      const tr = table.insertRow();
      tr.insertCell().textContent = k;
      tr.insertCell().textContent = v;
    }
    info.append(head, table);
    info.hidden = false;
    const [sx, sy] = toScreen(a.x, a.y);
    const left = Math.min(Math.max(sx + 14, 4), view.clientWidth - info.offsetWidth - 4);
    const top = Math.min(Math.max(sy + 14, 4), view.clientHeight - info.offsetHeight - 4);
    info.style.left = `${left}px`;
    info.style.top = `${top}px`;
  }

  // ---- coverage strip ---------------------------------------------------
  const STRIP_LABEL = 56;
  const stripRows = hasCoverage ? Math.min(maxAgents, MAX_STRIP_ROWS) + 1 : 0;
  const ANY_ROW = 10; // the "any agent" row's height, px
  const rowH = hasCoverage ? Math.max(2, Math.min(10, Math.floor(120 / (stripRows - 1)))) : 0; // an agent row's
  const FILTER_ROW = DATA.filter ? 6 : 0; // where the safety filter acted, under the rows
  const stripHeight = (hasCoverage ? ANY_ROW + (stripRows - 1) * rowH + 26 : 70) + FILTER_ROW;
  function stripX(t) {
    const w = strip.clientWidth - STRIP_LABEL - 10;
    return STRIP_LABEL + (duration > 0 ? (t / duration) * w : 0);
  }
  function renderStrip() {
    const dpr = window.devicePixelRatio || 1;
    const w = strip.clientWidth;
    strip.style.height = `${stripHeight}px`;
    strip.width = stripBase.width = Math.round(w * dpr);
    strip.height = stripBase.height = Math.round(stripHeight * dpr);
    const sctx = stripBase.getContext("2d");
    sctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    sctx.fillStyle = "#fff";
    sctx.fillRect(0, 0, w, stripHeight);
    sctx.font = "10px system-ui, sans-serif";
    const cols = Math.max(1, Math.floor(w - STRIP_LABEL - 10));
    const top = 4;
    const y1 = stripHeight - 18;
    if (hasCoverage) {
      const agentsShown = stripRows - 1;
      for (let c = 0; c < cols; c++) {
        const fa = frameAt((c / cols) * duration), fb = Math.max(fa + 1, frameAt(((c + 1) / cols) * duration));
        let gap = false;
        for (let row = 0; row < agentsShown; row++) {
          let seen = false, present = false, failed = true;
          for (let g = fa; g < fb && g < F; g++) {
            if (row >= count[g]) continue;
            present = true;
            const s = A.status[offset[g] + row];
            if (s & 1) seen = true;
            if (!(s & 8)) failed = false;
          }
          if (!present) continue;
          sctx.fillStyle = seen ? "#2ca02c" : failed ? "#c8c8c8" : "#f1f1f1";
          sctx.fillRect(STRIP_LABEL + c, top + ANY_ROW + row * rowH, 1, rowH - (rowH > 3 ? 1 : 0));
        }
        for (let g = fa; g < fb && g < F; g++) {
          let any = false;
          for (let i = 0; i < count[g]; i++) if (A.status[offset[g] + i] & 1) { any = true; break; }
          if (!any) gap = true;
        }
        sctx.fillStyle = gap ? "#d62728" : "#2ca02c";
        sctx.fillRect(STRIP_LABEL + c, top, 1, ANY_ROW - 2);
      }
      sctx.fillStyle = "#333";
      sctx.textBaseline = "middle";
      sctx.fillText("any agent", 4, top + ANY_ROW / 2 - 1);
      if (rowH >= 8) for (let row = 0; row < agentsShown; row++) sctx.fillText(`agent ${row}`, 4, top + ANY_ROW + (row + 0.5) * rowH);
      else {
        sctx.fillText(`agents 0–${agentsShown - 1}`, 4, top + ANY_ROW + 6);
        if (maxAgents > agentsShown) sctx.fillText(`(of ${maxAgents})`, 4, top + ANY_ROW + 18);
      }
    } else {
      // No target: the worst distance error over time.
      const worst = new Float64Array(cols);
      let peak = 0;
      for (let c = 0; c < cols; c++) {
        const fa = frameAt((c / cols) * duration), fb = Math.max(fa + 1, frameAt(((c + 1) / cols) * duration));
        for (let g = fa; g < fb && g < F; g++) for (let i = 0; i < count[g]; i++) {
          const k = offset[g] + i;
          if (!(A.status[k] & 8)) worst[c] = Math.max(worst[c], Math.abs(A.eDist[k]));
        }
        peak = Math.max(peak, worst[c]);
      }
      const hgt = stripHeight - 24 - FILTER_ROW;
      sctx.beginPath();
      sctx.moveTo(STRIP_LABEL, top + hgt);
      for (let c = 0; c < cols; c++) sctx.lineTo(STRIP_LABEL + c, top + hgt - (peak > 0 ? (worst[c] / peak) * hgt : 0));
      sctx.lineTo(STRIP_LABEL + cols, top + hgt);
      sctx.closePath();
      sctx.fillStyle = "rgba(31,119,180,0.35)";
      sctx.fill();
      sctx.fillStyle = "#333";
      sctx.textBaseline = "middle";
      sctx.fillText("worst |e_d|", 4, top + 8);
      sctx.fillText(`${fmt(peak, 2)} m`, 4, top + 22);
    }
    // Settling, events and contacts.
    if (DATA.filter) {
      // Any agent's command changed by the filter (orange), or none feasible (dark red).
      for (let c = 0; c < cols; c++) {
        const fa = frameAt((c / cols) * duration), fb = Math.max(fa + 1, frameAt(((c + 1) / cols) * duration));
        let code = 0;
        for (let g = fa; g < fb && g < F; g++) for (let i = 0; i < count[g]; i++) code = Math.max(code, (A.status[offset[g] + i] >> 1) & 3);
        if (code) { sctx.fillStyle = code === 2 ? COLOURS.infeasible : COLOURS.filter; sctx.fillRect(STRIP_LABEL + c, y1 - FILTER_ROW, 1, FILTER_ROW - 1); }
      }
      sctx.fillStyle = "#333";
      sctx.textBaseline = "middle";
      sctx.fillText("filter", 4, y1 - FILTER_ROW / 2);
    }
    if (DATA.settle_time > 0 && DATA.settle_time < duration) {
      sctx.setLineDash([3, 3]);
      sctx.strokeStyle = "#666";
      sctx.beginPath();
      sctx.moveTo(stripX(DATA.settle_time), 0); sctx.lineTo(stripX(DATA.settle_time), y1);
      sctx.stroke();
      sctx.setLineDash([]);
    }
    sctx.fillStyle = COLOURS.event;
    for (const e of DATA.events) sctx.fillRect(stripX(e.t) - 1, y1, 3, 7);
    sctx.fillStyle = COLOURS.contact;
    for (const c of CONTACTS) sctx.fillRect(stripX(c[1]), y1 + 1, 1, 5);
    sctx.fillStyle = "#555";
    sctx.textBaseline = "alphabetic";
    sctx.fillText("0 s", STRIP_LABEL, stripHeight - 2);
    const end = `${fmt(duration, 1)} s`;
    sctx.fillText(end, stripX(duration) - sctx.measureText(end).width, stripHeight - 2);
    stripReady = true;
  }
  function drawStripCursor(t) {
    if (!stripReady) return;
    sctx.setTransform(1, 0, 0, 1, 0, 0);
    sctx.drawImage(stripBase, 0, 0);
    const dpr = window.devicePixelRatio || 1;
    sctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const x = stripX(t);
    sctx.fillStyle = "#000";
    sctx.fillRect(x - 0.75, 0, 1.5, stripHeight - 18);
  }

  // ---- time -------------------------------------------------------------
  function setTime(t) {
    state.time = Math.min(Math.max(t, 0), duration);
    state.dirty = true;
  }
  function seekFrame(f) {
    f = Math.min(Math.max(f, 0), F - 1);
    setTime(times[f]);
  }
  // n frames back: from between two frames the earlier one counts as the first.
  function frameBefore(n) {
    const f = frameAt(state.time);
    return times[f] === state.time ? f - n : f - n + 1;
  }
  function play() {
    if (state.time >= duration) setTime(0);
    state.playing = true;
    state.lastTs = null;
    state.dirty = true;
  }
  function pause() {
    state.playing = false;
    state.dirty = true;
  }
  function setSpeed(s) {
    state.speed = SPEEDS.includes(s) ? s : 1;
    el("speed").value = String(state.speed);
  }
  function loop(ts) {
    stats.rafs++;
    if (state.playing) {
      if (state.lastTs !== null) {
        const t = state.time + ((ts - state.lastTs) / 1000) * state.speed;
        if (t >= duration) { setTime(duration); state.playing = false; } else setTime(t);
      }
      state.lastTs = ts;
      state.dirty = true;
    }
    if (state.dirty) {
      state.dirty = false;
      draw();
      if (state.playing) {
        stats.fpsWindow.push(ts);
        while (stats.fpsWindow.length > 0 && ts - stats.fpsWindow[0] > 2000) stats.fpsWindow.shift();
      }
    }
    requestAnimationFrame(loop);
  }

  // ---- interaction ------------------------------------------------------
  function agentUnder(sx, sy) {
    const [wx, wy] = toWorld(sx, sy);
    const agents = currentAgents(state.time);
    const reach = Math.max(R, px(8));
    let best = -1, bestD = Infinity;
    for (const a of agents) {
      if (a.failed && !layers.failed) continue;
      const d = Math.hypot(a.x - wx, a.y - wy);
      if (d <= reach && d < bestD) { best = a.agent; bestD = d; }
    }
    return best;
  }
  let drag = null;
  view.addEventListener("pointerdown", (e) => {
    view.focus();
    drag = { x: e.clientX, y: e.clientY, ox: cam.ox, oy: cam.oy, offset: [...state.followOffset], moved: false };
    view.setPointerCapture(e.pointerId);
  });
  view.addEventListener("pointermove", (e) => {
    const r = view.getBoundingClientRect();
    if (drag) {
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (!drag.moved && Math.abs(dx) + Math.abs(dy) > 3) {
        drag.moved = true;
        state.userCamera = true;
        view.classList.add("dragging");
      }
      if (drag.moved) {
        // Following, a drag moves where VL1 is held; otherwise the camera.
        if (state.follow) state.followOffset = [drag.offset[0] + dx, drag.offset[1] + dy];
        else { cam.ox = drag.ox + dx; cam.oy = drag.oy + dy; }
        state.dirty = true;
      }
      return;
    }
    const hover = agentUnder(e.clientX - r.left, e.clientY - r.top);
    if (hover !== state.hover) { state.hover = hover; state.dirty = true; }
  });
  view.addEventListener("pointerup", (e) => {
    const r = view.getBoundingClientRect();
    if (drag && !drag.moved) {
      state.selected = agentUnder(e.clientX - r.left, e.clientY - r.top);
      state.dirty = true;
    }
    drag = null;
    view.classList.remove("dragging");
  });
  view.addEventListener("pointerleave", () => { if (state.hover !== -1) { state.hover = -1; state.dirty = true; } });
  view.addEventListener("wheel", (e) => {
    e.preventDefault();
    const r = view.getBoundingClientRect();
    const sx = e.clientX - r.left, sy = e.clientY - r.top;
    const [wx, wy] = toWorld(sx, sy);
    const k = Math.exp(-e.deltaY * (e.deltaMode === 1 ? 0.05 : 0.0015));
    cam.scale = Math.min(Math.max(cam.scale * k, 1e-4), 1e5);
    cam.ox = sx - cam.scale * wx;
    cam.oy = sy + cam.scale * wy;
    state.userCamera = true;
    if (state.follow) {
      // Keep the point under the cursor still: VL1's new place is the offset.
      const p = pointAt(vl1, state.time);
      state.followOffset = [cam.ox + cam.scale * p.x - view.clientWidth / 2, cam.oy - cam.scale * p.y - view.clientHeight / 2];
    }
    state.dirty = true;
  }, { passive: false });
  function stripSeek(e) {
    const r = strip.getBoundingClientRect();
    const w = strip.clientWidth - STRIP_LABEL - 10;
    const t = ((e.clientX - r.left - STRIP_LABEL) / w) * duration;
    pause();
    seekFrame(nearestFrame(t));
  }
  let stripDrag = false;
  strip.addEventListener("pointerdown", (e) => { stripDrag = true; strip.setPointerCapture(e.pointerId); stripSeek(e); });
  strip.addEventListener("pointermove", (e) => {
    if (stripDrag) { stripSeek(e); return; }
    // Name the events and contacts under the pointer.
    const x = e.clientX - strip.getBoundingClientRect().left;
    const near = DATA.events.filter((ev) => Math.abs(stripX(ev.t) - x) <= 3).map((ev) => `${fmt(ev.t, 2)} s: ${describeEvent(ev)}`);
    for (const c of DATA.contacts) if (Math.abs(stripX(c[1]) - x) <= 2) near.push(`${fmt(c[1], 2)} s: contact (${c[4]}: ${c[5]}${c[6] !== null ? `, ${c[6]}` : ""})`);
    strip.title = near.join("\n");
  });
  strip.addEventListener("pointerup", () => { stripDrag = false; });
  el("scrub").addEventListener("input", (e) => { pause(); seekFrame(nearestFrame(+e.target.value)); });
  el("play").addEventListener("click", () => (state.playing ? pause() : play()));
  el("to-start").addEventListener("click", () => { pause(); seekFrame(0); });
  el("to-end").addEventListener("click", () => { pause(); seekFrame(F - 1); });
  el("step-back").addEventListener("click", () => { pause(); seekFrame(frameBefore(1)); });
  el("step-forward").addEventListener("click", () => { pause(); seekFrame(frameAt(state.time) + 1); });
  // The whole run in view (follow off).
  function fitRun() {
    setFollow(false);
    fit();
    state.userCamera = true;
  }
  el("fit").addEventListener("click", fitRun);
  function setFollow(on) {
    state.follow = !!on;
    state.followOffset = [0, 0];
    el("follow").checked = state.follow;
    state.dirty = true;
  }
  el("follow").addEventListener("change", (e) => { setFollow(e.target.checked); state.userCamera = true; });
  el("speed").addEventListener("change", (e) => setSpeed(+e.target.value));
  document.addEventListener("keydown", (e) => {
    if (e.target instanceof HTMLSelectElement || e.ctrlKey || e.metaKey || e.altKey) return;
    const n = e.shiftKey ? 10 : 1;
    switch (e.key) {
      case " ": state.playing ? pause() : play(); break;
      case "ArrowRight": pause(); seekFrame(frameAt(state.time) + n); break;
      case "ArrowLeft": pause(); seekFrame(frameBefore(n)); break;
      case "Home": pause(); seekFrame(0); break;
      case "End": pause(); seekFrame(F - 1); break;
      case "+": case "=": setSpeed(SPEEDS[Math.min(SPEEDS.indexOf(state.speed) + 1, SPEEDS.length - 1)]); break;
      case "-": setSpeed(SPEEDS[Math.max(SPEEDS.indexOf(state.speed) - 1, 0)]); break;
      case "f": fitRun(); break;
      case "c": setFollow(!state.follow); state.userCamera = true; break;
      case "h": for (const id of ["layers", "legend"]) el(id).hidden = !el(id).hidden; break;
      case "Escape": state.selected = -1; state.dirty = true; break;
      default: return;
    }
    e.preventDefault();
  });

  // The first framing: the whole run; or, for a formation small against its
  // run (a long path, no obstacles to see), the formation followed at its
  // own size. "fit" (f) shows the whole run.
  function initialView() {
    fit();
    const runSpan = Math.max(BOUNDS.maxX - BOUNDS.minX, BOUNDS.maxY - BOUNDS.minY);
    if (FORMATION_SPAN > 0 && OBSTACLES.length === 0 && runSpan > 2.5 * FORMATION_SPAN) {
      cam.scale = (0.85 * Math.min(view.clientWidth, view.clientHeight)) / FORMATION_SPAN;
      setFollow(true);
    }
  }

  // ---- page furniture ---------------------------------------------------
  function setup() {
    el("title").textContent = DATA.name;
    const facts = el("facts");
    const m = DATA.summary || {};
    const items = [["plant", DATA.plant], ["agents", String(maxAgents)], ["duration", `${fmt(duration, 1)} s`]];
    const show = [["coverage_settled", "coverage settled", 3], ["coverage", "coverage", 3], ["contacts", "contacts", 0],
      ["min_separation", "min separation (m)", 3], ["converged_at_s", "formed at (s)", 1], ["filter_active", "filter active", 3]];
    for (const [key, label, d] of show) if (typeof m[key] === "number") items.push([label, d ? fmt(m[key], d) : String(m[key])]);
    for (const [k, v] of items) {
      const span = document.createElement("span");
      const b = document.createElement("b");
      b.textContent = v;
      span.append(`${k} `, b, "  ");
      facts.append(span, " ");
    }
    const notices = [];
    if (DATA.frame_every > 1) notices.push(`Frames decimated: one recorded frame in ${DATA.frame_every} is shown, and the last (frames × agents is capped at ${DATA.max_agent_frames.toLocaleString("en")}; trajectory.csv has them all).`);
    if (DATA.contacts_dropped > 0) notices.push(`${DATA.contacts_dropped} contacts beyond the first ${DATA.contacts.length} are not shown.`);
    if (DATA.contacts_unplaced > 0) notices.push(`${DATA.contacts_unplaced} contacts had no pair within ${DATA.contact_tolerance_m * 1000} mm to show them at.`);
    if (notices.length) { el("notice").textContent = notices.join(" "); el("notice").hidden = false; }
    // Both panels fold (their headings), and start folded in a short window.
    const fold = (id, title) => {
      const d = document.createElement("details");
      d.open = window.innerHeight >= 600;
      const sm = document.createElement("summary");
      sm.textContent = title;
      d.append(sm);
      el(id).append(d);
      return d;
    };
    const panel = fold("layers", "layers");
    for (const [key, label] of LAYERS) {
      const l = document.createElement("label");
      const box = document.createElement("input");
      box.type = "checkbox";
      box.checked = layers[key];
      box.dataset.layer = key;
      box.addEventListener("change", () => { layers[key] = box.checked; state.dirty = true; });
      l.append(box, ` ${label}`);
      panel.append(l);
    }
    const legend = fold("legend", "legend");
    const keys = [["agents (colour per agent)", `linear-gradient(90deg, ${PALETTE.slice(0, 5).map((c, k) => `${c} ${k * 20}% ${(k + 1) * 20}%`).join(", ")})`]];
    if (sensor) keys.push(["footprint holding the target", COLOURS.seen], ["footprint without it", "rgba(150,150,150,0.35)"]);
    if (target) keys.push(["target", COLOURS.target]);
    if (estimate) keys.push(["estimate, 2\u03c3 ellipse", COLOURS.estimate]);
    keys.push(["VL1", COLOURS.vl1], ["VL2", COLOURS.vl2]);
    if (CONTACTS.length) keys.push(["contact", COLOURS.contact]);
    if (DATA.filter) keys.push(["filter changed the command", COLOURS.filter], ["no feasible command", COLOURS.infeasible]);
    if (layers.failed !== undefined) keys.push(["failed agent", COLOURS.failed]);
    for (const [label, colour] of keys) {
      const d = document.createElement("div");
      const i = document.createElement("i");
      i.style.background = colour;
      if (colour.startsWith("linear")) i.style.width = "20px";
      d.append(i, label);
      legend.append(d);
    }
    const help = document.createElement("div");
    help.className = "keys";
    help.textContent = "space play \u00b7 \u2190 \u2192 frame \u00b7 Home End \u00b7 + \u2212 speed \u00b7 f fit \u00b7 c follow \u00b7 h panels \u00b7 wheel zoom, drag pan, click pins an agent";
    legend.append(help);
    const select = el("speed");
    for (const s of SPEEDS) {
      const o = document.createElement("option");
      o.value = String(s);
      o.textContent = `${s}\u00d7`;
      select.append(o);
    }
    select.value = "1";
    el("scrub").max = String(duration);
    renderStrip();
    updateReadouts(0, 0, currentAgents(0)); // the controls take their final size before the view is framed
    initialView();
    new ResizeObserver(() => {
      renderStrip();
      if (!state.userCamera) initialView();
      state.dirty = true;
    }).observe(document.getElementById("stage"));
    requestAnimationFrame(loop);
  }
  setup();

  window.vigil = {
    data: DATA,
    frames: F,
    times,
    get time() { return state.time; },
    get frame() { return frameAt(state.time); },
    get playing() { return state.playing; },
    get speed() { return state.speed; },
    layers,
    stats,
    // Frames drawn per second while playing, over the last two seconds.
    fps() {
      const w = stats.fpsWindow;
      return w.length > 1 ? ((w.length - 1) * 1000) / (w[w.length - 1] - w[0]) : 0;
    },
    play, pause, setSpeed, setFollow,
    fit: fitRun,
    get following() { return state.follow; },
    // Pauses at exactly t (s), between frames if so.
    setTime(t) { pause(); setTime(t); draw(); },
    // The view's extent, absolute metres: [x0, y0, x1, y1].
    viewBox() { const b = visibleBox(0); return [b[0] + ORIGIN.x, b[1] + ORIGIN.y, b[2] + ORIGIN.x, b[3] + ORIGIN.y]; },
    // The whole run's extent, absolute metres.
    runBox: [BOUNDS.minX + ORIGIN.x, BOUNDS.minY + ORIGIN.y, BOUNDS.maxX + ORIGIN.x, BOUNDS.maxY + ORIGIN.y],
    // Jumps to the frame nearest t (s) and pauses there.
    seek(t) { pause(); seekFrame(nearestFrame(t)); draw(); },
    seekFrame(f) { pause(); seekFrame(f); draw(); },
    setLayer(key, on) {
      if (!(key in layers)) return;
      layers[key] = !!on;
      const box = document.querySelector(`#layers input[data-layer="${key}"]`);
      if (box) box.checked = layers[key];
      state.dirty = true;
    },
    select(i) { state.selected = i; state.dirty = true; },
    // The agents at the current time (at a frame, that frame's recorded
    // values), in absolute metres.
    agents() { return currentAgents(state.time).map((a) => ({ ...a, x: a.x + ORIGIN.x, y: a.y + ORIGIN.y })); },
    target() { return absolute(pointAt(target, state.time)); },
    estimate() { return absolute(pointAt(estimate, state.time)); },
    // Absolute metres to CSS pixels in the view.
    toScreen(x, y) { return toScreen(x - ORIGIN.x, y - ORIGIN.y); },
    origin: ORIGIN,
    ready: true,
  };
})();
