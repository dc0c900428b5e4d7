  // Part of the replay viewer (see src/report/replay/page.rs): the parts
  // share one function scope, in the order page.rs lists them.
  // The plan view: one draw() per animation frame, each layer a few batched
  // paths (by colour, by fade step), off-screen agents culled.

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
      else if (o.polygon) {
        ctx.moveTo(o.polygon[0][0], o.polygon[0][1]);
        for (const p of o.polygon.slice(1)) ctx.lineTo(p[0], p[1]);
        ctx.closePath();
      } else {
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
  function drawTrails(t, f, agents) {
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
      const now = agents[i];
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
  function drawFootprints(agents, t) {
    const seen = new Path2D(), unseen = new Path2D(), off = new Path2D(), hidden = new Path2D(), lines = new Path2D();
    const box = visibleBox(sensor.range_max);
    const goal = target ? pointAt(target, t) : null;
    let anyOff = false;
    for (const a of agents) {
      // A failed agent has no footprint; a failed sensor's is only outlined;
      // one holding the target behind something is amber, its line dashed.
      if (a.failed || !inBox(box, a.x, a.y)) continue;
      if (a.sensor_failed) { sector(off, a.x, a.y, a.heading_deg); anyOff = true; continue; }
      sector(a.sees_target ? seen : a.blocked ? hidden : unseen, a.x, a.y, a.heading_deg);
      if (a.blocked && goal) { lines.moveTo(a.x, a.y); lines.lineTo(goal.x, goal.y); }
    }
    ctx.fillStyle = COLOURS.unseen;
    ctx.fill(unseen, "nonzero");
    ctx.fillStyle = COLOURS.seen;
    ctx.fill(seen, "nonzero");
    ctx.fillStyle = COLOURS.hidden;
    ctx.fill(hidden, "nonzero");
    ctx.setLineDash([px(4), px(3)]);
    ctx.strokeStyle = COLOURS.hiddenLine;
    ctx.lineWidth = px(1.5);
    ctx.stroke(lines);
    ctx.setLineDash([]);
    if (anyOff) {
      ctx.setLineDash([px(4), px(3)]);
      ctx.strokeStyle = "#888";
      ctx.lineWidth = px(1);
      ctx.stroke(off);
      ctx.setLineDash([]);
    }
  }
  function slotPoint(a, l1) {
    // A navigation task's slot points are its goals, given in the data.
    if (GOALS) return GOALS[a.agent] || [a.x, a.y];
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
  // Each agent's own estimate (agent 0's is the estimate above): a small
  // cross in the agent's colour; the hovered or selected agent's joined to
  // it by a line, with a larger cross.
  function drawOwnEstimates(f, agents) {
    const o = offset[f];
    const picked = state.selected >= 0 ? state.selected : state.hover;
    ctx.lineWidth = px(1.5);
    for (const a of agents) {
      const k = o + a.agent;
      const ex = OWN.x[k], ey = OWN.y[k];
      const s = px(a.agent === picked ? 7 : 3.5);
      ctx.beginPath();
      ctx.moveTo(ex - s, ey - s); ctx.lineTo(ex + s, ey + s); ctx.moveTo(ex - s, ey + s); ctx.lineTo(ex + s, ey - s);
      if (a.agent === picked) { ctx.moveTo(a.x, a.y); ctx.lineTo(ex, ey); }
      ctx.strokeStyle = PALETTE[a.agent % PALETTE.length];
      ctx.stroke();
    }
  }
  // The links of the frame: live agents within the radio's range (every
  // pair for a complete radio), as the radio decides them from positions;
  // its drops are not drawn. Up to 300 agents.
  function drawRadio(agents) {
    if (agents.length > 300) return;
    const live = agents.filter((a) => !a.failed);
    const range = RADIO.range;
    const p = new Path2D();
    for (let i = 0; i < live.length; i++) {
      for (let j = i + 1; j < live.length; j++) {
        const a = live[i], b = live[j];
        if (range === null || Math.hypot(a.x - b.x, a.y - b.y) <= range) { p.moveTo(a.x, a.y); p.lineTo(b.x, b.y); }
      }
    }
    ctx.strokeStyle = "rgba(31,119,180,0.35)";
    ctx.lineWidth = px(1);
    ctx.stroke(p);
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
    const blend = blendAt(t), f = blend[0];
    const out = new Array(count[f]);
    for (let i = 0; i < count[f]; i++) out[i] = agentAt(i, t, blend);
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
    if (layers.trails) drawTrails(t, f, agents);
    t1 = lap("trails", t1);
    if (sensor && layers.footprints) drawFootprints(agents, t);
    t1 = lap("footprints", t1);
    if (RADIO && layers.radio) drawRadio(agents);
    if (layers.slots) drawSlots(agents, pointAt(vl1, t));
    if (layers.leaders) drawLeaders(t);
    drawAgents(agents);
    t1 = lap("agents", t1);
    if (DATA.filter && layers.filter) drawFilter(agents);
    if (target && layers.target) drawTarget(t);
    if (estimate && layers.estimate) drawEstimate(t, f);
    if (OWN && layers.own) drawOwnEstimates(f, agents);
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
