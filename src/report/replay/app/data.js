  // Part of the replay viewer (see src/report/replay/page.rs): the parts
  // share one function scope, in the order page.rs lists them.
  // The run's data: constants, and the embedded streams decoded into flat
  // arrays (positions relative to ORIGIN; see encode.rs for the coding).

  const DATA = JSON.parse(document.getElementById("vigil-data").textContent);
  const PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
  const COLOURS = {
    seen: "rgba(44,160,44,0.35)", unseen: "rgba(150,150,150,0.16)", target: "#111", targetPath: "#999",
    estimate: "#d6307a", vl1: "#1f77b4", vl2: "#ff7f0e", slot: "#555", filter: "#e6550d", infeasible: "#b00020",
    contact: "#d62728", failed: "#c4c4c4", event: "#8a2be2", obstacle: "#c9c9c9",
    hidden: "rgba(240,163,10,0.4)", hiddenLine: "#f0a30a",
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
  // Each agent's own estimate of the target (per-agent fusion), relative.
  const OWN = S.agent_estimate_x ? { x: perAgent(S.agent_estimate_x, 1e3, ORIGIN.xq), y: perAgent(S.agent_estimate_y, 1e3, ORIGIN.yq) } : null;
  // The radio ([communication]): its range in m, or null for every pair.
  const RADIO = DATA.radio || null;
  const point = (kx, ky, kh) => S[kx] ? { x: scalar(S[kx], 1e3, ORIGIN.xq), y: scalar(S[ky], 1e3, ORIGIN.yq), h: kh && S[kh] ? scalar(S[kh], 10) : null } : null;
  const target = point("target_x", "target_y", "target_heading");
  const estimate = point("estimate_x", "estimate_y", null);
  const ellipse = S.ellipse_major ? { a: scalar(S.ellipse_major, 1e3), b: scalar(S.ellipse_minor, 1e3), angle: scalar(S.ellipse_angle, 10) } : null;
  const vl1 = point("vl1_x", "vl1_y", null), vl2 = point("vl2_x", "vl2_y", null);
  const OBSTACLES = DATA.obstacles.map((o) => o.circle
    ? { circle: { ...o.circle, x: o.circle.x - ORIGIN.x, y: o.circle.y - ORIGIN.y } }
    : o.polygon ? { polygon: o.polygon.points.map(([x, y]) => [x - ORIGIN.x, y - ORIGIN.y]) }
    : { box: { ...o.box, x: o.box.x - ORIGIN.x, y: o.box.y - ORIGIN.y } });
  // A navigation task's goals, relative (null for a formation).
  const GOALS = DATA.goals ? DATA.goals.map((g) => [g[0] - ORIGIN.x, g[1] - ORIGIN.y]) : null;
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
