  // Part of the replay viewer (see src/report/replay/page.rs): the parts
  // share one function scope, in the order page.rs lists them.
  // The clock, the events under it, the time label and the agent info box.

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
    if (hasCoverage) rows.push(["sees the target", a.sees_target ? "yes" : a.blocked ? "no: line of sight blocked" : "no"]);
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
