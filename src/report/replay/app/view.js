  // Part of the replay viewer (see src/report/replay/page.rs): the parts
  // share one function scope, in the order page.rs lists them.
  // Layers, the player's state, frame lookup and interpolation, and the
  // camera (relative metres to CSS pixels).

  // ---- layers -----------------------------------------------------------
  const anyFailed = A.status.some((s) => s & 8);
  // Some footprint held the target behind an obstacle or a robot.
  const anyBlocked = A.status.some((s) => s & 16);
  const LAYERS = [
    ["trails", "trails", true, true],
    ["footprints", "sensor footprints", !!sensor, true],
    ["target", "target and its path", !!target, true],
    ["estimate", "estimate and 2\u03c3 ellipse", !!estimate, true],
    ["own", "each agent's own estimate", !!OWN, true],
    ["radio", "radio links", !!RADIO, true],
    // A navigation task's slot points are its goals; its leaders are a placeholder.
    ["leaders", "VL1 and VL2", !DATA.navigation, true],
    ["slots", DATA.navigation ? "goals" : "slot points", true, !!DATA.navigation],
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
  // (`blend`, blendAt(t), may be given when the caller has it.)
  function agentAt(i, t, blend = blendAt(t)) {
    const [f, w] = blend;
    if (i >= count[f]) return null;
    const k = offset[f] + i;
    const out = {
      agent: i, x: A.x[k], y: A.y[k], heading_deg: A.heading[k], speed: A.speed[k], turn_rate_deg_s: A.turn[k],
      e_dist: A.eDist[k], e_angle_deg: A.eAngle[k], sees_target: (A.status[k] & 1) === 1,
      filtered: (A.status[k] >> 1) & 3, failed: (A.status[k] & 8) !== 0, blocked: (A.status[k] & 16) !== 0,
      frame: f, time: times[f],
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
