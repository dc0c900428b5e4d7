  // Part of the replay viewer (see src/report/replay/page.rs): the parts
  // share one function scope, in the order page.rs lists them.
  // Time (play, pause, seek, speed, the animation loop) and input: pointer,
  // wheel, strip, slider, buttons and keys.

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
