  // Part of the replay viewer (see src/report/replay/page.rs): the parts
  // share one function scope, in the order page.rs lists them.
  // The page's furniture (title, facts, notices, panels, legend), the first
  // framing, and window.vigil, the API for scripts and tests.

  // ---- page furniture ---------------------------------------------------
  function setup() {
    el("title").textContent = DATA.name;
    const facts = el("facts");
    const m = DATA.summary || {};
    const items = [["plant", DATA.plant], ["agents", String(maxAgents)], ["duration", `${fmt(duration, 1)} s`]];
    if (DATA.controller) items.splice(1, 0, ["controller", DATA.controller]);
    const show = [["coverage_settled", "coverage settled", 3], ["coverage", "coverage", 3], ["contacts", "contacts", 0],
      ["min_separation", "min separation (m)", 3],
      DATA.navigation ? ["arrival_time_max", "all arrived at (s)", 1] : ["converged_at_s", "formed at (s)", 1],
      ["arrived", "arrived", 0], ["path_efficiency", "path efficiency", 3], ["filter_active", "filter active", 3]];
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
    if (anyBlocked) keys.push(["holding it, line of sight blocked (dashed)", COLOURS.hiddenLine]);
    if (target) keys.push(["target", COLOURS.target]);
    if (estimate) keys.push([OWN ? "agent 0's estimate, 2\u03c3 ellipse" : "estimate, 2\u03c3 ellipse", COLOURS.estimate]);
    if (OWN) keys.push(["an agent's own estimate (a cross in its colour)", PALETTE[1]]);
    if (RADIO) keys.push([RADIO.range === null ? "radio link (every pair)" : `radio link (within ${RADIO.range} m)`, "rgba(31,119,180,0.35)"]);
    if (DATA.navigation) keys.push(["goal (a cross)", COLOURS.slot]);
    else keys.push(["VL1", COLOURS.vl1], ["VL2", COLOURS.vl2]);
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
    // Each agent's own estimate at the current frame (per-agent fusion), absolute metres.
    ownEstimates() {
      if (!OWN) return null;
      const f = frameAt(state.time), o = offset[f];
      return Array.from({ length: count[f] }, (_, i) => ({ x: OWN.x[o + i] + ORIGIN.x, y: OWN.y[o + i] + ORIGIN.y }));
    },
    // Absolute metres to CSS pixels in the view.
    toScreen(x, y) { return toScreen(x - ORIGIN.x, y - ORIGIN.y); },
    origin: ORIGIN,
    ready: true,
  };
