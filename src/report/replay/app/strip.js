  // Part of the replay viewer (see src/report/replay/page.rs): the parts
  // share one function scope, in the order page.rs lists them.
  // The coverage strip under the timeline: drawn once per size into an
  // offscreen canvas, then copied with the cursor at each frame.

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
  // The frames [fa, fb) of column c of `cols` (at least one).
  function columnFrames(c, cols) {
    const fa = frameAt((c / cols) * duration);
    return [fa, Math.max(fa + 1, frameAt(((c + 1) / cols) * duration))];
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
        const [fa, fb] = columnFrames(c, cols);
        let gap = false;
        for (let row = 0; row < agentsShown; row++) {
          let seen = false, present = false, failed = true, blocked = false;
          for (let g = fa; g < fb && g < F; g++) {
            if (row >= count[g]) continue;
            present = true;
            const s = A.status[offset[g] + row];
            if (s & 1) seen = true;
            if (s & 16) blocked = true;
            if (!(s & 8)) failed = false;
          }
          if (!present) continue;
          sctx.fillStyle = seen ? "#2ca02c" : blocked ? COLOURS.hiddenLine : failed ? "#c8c8c8" : "#f1f1f1";
          sctx.fillRect(STRIP_LABEL + c, top + ANY_ROW + row * rowH, 1, rowH - (rowH > 3 ? 1 : 0));
        }
        // A gap is amber where some footprint held the target behind something.
        let hiddenGap = false;
        for (let g = fa; g < fb && g < F; g++) {
          let any = false, behind = false;
          for (let i = 0; i < count[g]; i++) {
            const s = A.status[offset[g] + i];
            if (s & 1) { any = true; break; }
            if (s & 16) behind = true;
          }
          if (!any) { gap = true; hiddenGap = hiddenGap || behind; }
        }
        sctx.fillStyle = gap ? (hiddenGap ? COLOURS.hiddenLine : "#d62728") : "#2ca02c";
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
        const [fa, fb] = columnFrames(c, cols);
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
        const [fa, fb] = columnFrames(c, cols);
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
