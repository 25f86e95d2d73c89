// The drawing of a run's page, shared by the live view (app.js) and report.html:
// the rows (Store), the top view, the camera image and the time-series charts (uPlot).
"use strict";

const QT = (() => {
  // -- the rows: one array per column, thinned to every other row beyond LIMIT ----------
  const LIMIT = 40000;

  class Store {
    constructor(names, units) {
      this.names = names;
      this.units = units || [];
      this.index = {};
      names.forEach((n, i) => { this.index[n] = i; });
      this.cols = names.map(() => []);
      this.n = 0;
    }
    append(values, rows, cols) {  // values: row by row, cols per row
      if (cols !== this.cols.length) return;
      for (let r = 0; r < rows; r++) {
        const base = r * cols;
        for (let c = 0; c < cols; c++) {
          const v = values[base + c];
          this.cols[c].push(Number.isFinite(v) ? v : null);
        }
      }
      this.n += rows;
      if (this.n > LIMIT) {
        this.cols = this.cols.map((col) => col.filter((_, i) => i % 2 === 0 || i === col.length - 1));
        this.n = this.cols[0].length;
      }
    }
    col(name) { const i = this.index[name]; return i === undefined ? null : this.cols[i]; }
    get(name, i) { const c = this.col(name); return c && i >= 0 && i < c.length ? c[i] : null; }
    // the last row at or before time t (0 before the first)
    rowAt(t) {
      const time = this.cols[0];
      let lo = 0, hi = time.length - 1;
      if (hi < 0) return -1;
      if (t >= time[hi]) return hi;
      while (lo < hi) {
        const mid = (lo + hi + 1) >> 1;
        if (time[mid] <= t) lo = mid; else hi = mid - 1;
      }
      return lo;
    }
  }

  // -- the mission's state at a row -----------------------------------------------------
  function phaseAt(store, m, i) {
    const p = store.get(m.columns["guidance.phase"], i);
    if (p === null) return null;
    const key = String(Math.round(p));
    return { key, name: m.phases[key] || "?", colour: m.phase_colours[key] || "#888" };
  }

  function lockAt(store, m, i) {
    const phase = phaseAt(store, m, i);
    const error = store.get("truth.horizontal", i);
    if (!phase || phase.name !== "track" || error === null) return { locked: false, text: "no lock", error };
    const locked = error < m.lock_radius;
    return { locked, text: (locked ? "locked " : "tracking ") + error.toFixed(2) + " m", error };
  }

  // -- the top view -------------------------------------------------------------------------
  function niceStep(span) {
    const raw = span / 6, p = Math.pow(10, Math.floor(Math.log10(raw)));
    return [1, 2, 5, 10].map((k) => k * p).find((s) => s >= raw);
  }

  // the search circle's radius: with the guidance's reference recorded, its largest distance
  // from the search centre in the first search (the level R_cca the guidance latched and
  // flies; the figures' top view draws the same), else the camera's mean coverage radius
  function searchRadius(store, m, upto) {
    const c = m.columns, phase = store.col(c["guidance.phase"]);
    if (c["guidance.x_ref"] !== undefined && c["guidance.y_ref"] !== undefined) {
      const xr = store.col(c["guidance.x_ref"]), yr = store.col(c["guidance.y_ref"]);
      let best = 0, searched = false;
      for (let i = 0; i <= upto; i++) {
        if (phase[i] === null || Math.round(phase[i]) !== 1) { if (searched) break; continue; }
        searched = true;
        if (xr[i] !== null && yr[i] !== null) best = Math.max(best, Math.hypot(xr[i] - m.search_centre[0], yr[i] - m.search_centre[1]));
      }
      return best > 0 ? best : null;
    }
    const r = store.col(c["camera.r_cca"]);
    let sum = 0, count = 0;
    for (let i = 0; i <= upto; i++) if (phase[i] !== null && Math.round(phase[i]) === 1 && r[i] > 0) { sum += r[i]; count++; }
    return count ? sum / count : null;
  }

  // bounds: every position so far and the search circle, kept from frame to frame (grows only)
  function topBounds(store, m, upto, previous) {
    const c = m.columns, xs = [store.col(c["uav.x"]), store.col(c["target.xt"])], ys = [store.col(c["uav.y"]), store.col(c["target.yt"])];
    let x0 = m.search_centre[0] - 5, x1 = m.search_centre[0] + 5, y0 = m.search_centre[1] - 5, y1 = m.search_centre[1] + 5;
    for (let k = 0; k < 2; k++) for (let i = 0; i <= upto; i++) {
      const x = xs[k][i], y = ys[k][i];
      if (x === null || y === null) continue;
      if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y;
    }
    x0 -= 3; x1 += 3; y0 -= 3; y1 += 3;  // room for the markers and a low footprint
    const r = searchRadius(store, m, upto);
    if (r) { x0 = Math.min(x0, m.search_centre[0] - r); x1 = Math.max(x1, m.search_centre[0] + r); y0 = Math.min(y0, m.search_centre[1] - r); y1 = Math.max(y1, m.search_centre[1] + r); }
    if (previous && previous.upto <= upto) {
      x0 = Math.min(x0, previous.x0); x1 = Math.max(x1, previous.x1); y0 = Math.min(y0, previous.y0); y1 = Math.max(y1, previous.y1);
    }
    return { x0, x1, y0, y1, upto, radius: r };
  }

  // the top view up to row ``upto``; its bounds those of ``keep`` grown to the rows so far,
  // or with ``whole`` those of every row (a replay: the map stays put under the slider)
  function drawTop(canvas, store, m, upto, keep, whole) {
    const g = canvas.getContext("2d"), W = canvas.width, H = canvas.height;
    g.clearRect(0, 0, W, H);
    if (upto < 0) return keep;
    const b = whole ? topBounds(store, m, store.n - 1, null) : topBounds(store, m, upto, keep), pad = 36;
    const span = Math.max(b.x1 - b.x0, b.y1 - b.y0) * 1.08;
    const scale = Math.min((W - 2 * pad) / span, (H - 2 * pad) / span);
    const cx = (b.x0 + b.x1) / 2, cy = (b.y0 + b.y1) / 2;
    const px = (x) => W / 2 + (x - cx) * scale, py = (y) => H / 2 - (y - cy) * scale;
    // grid and its labels [m]
    const step = niceStep(span);
    g.font = "11px system-ui, sans-serif"; g.fillStyle = "#8a93a0"; g.strokeStyle = "#e6e9ee"; g.lineWidth = 1;
    for (let x = Math.ceil((cx - W / 2 / scale) / step) * step; px(x) < W; x += step) {
      g.beginPath(); g.moveTo(px(x), 0); g.lineTo(px(x), H); g.stroke(); g.fillText(x.toFixed(0), px(x) + 3, H - 4);
    }
    for (let y = Math.ceil((cy - H / 2 / scale) / step) * step; py(y) > 0; y += step) {
      g.beginPath(); g.moveTo(0, py(y)); g.lineTo(W, py(y)); g.stroke(); g.fillText(y.toFixed(0), 3, py(y) - 3);
    }
    g.fillText("x [m] \u2192", W - 60, H - 16); g.fillText("\u2191 y [m]", 8, 14);
    const c = m.columns;
    // the search circle
    if (b.radius) {
      g.setLineDash([5, 5]); g.strokeStyle = "#ff7f0e"; g.lineWidth = 1.5;
      g.beginPath(); g.arc(px(m.search_centre[0]), py(m.search_centre[1]), b.radius * scale, 0, 2 * Math.PI); g.stroke();
      g.setLineDash([]);
    }
    // the target's path
    const xt = store.col(c["target.xt"]), yt = store.col(c["target.yt"]);
    g.setLineDash([4, 4]); g.strokeStyle = "#333"; g.lineWidth = 1.2; g.beginPath();
    for (let i = 0; i <= upto; i++) { if (xt[i] === null) continue; i === 0 ? g.moveTo(px(xt[i]), py(yt[i])) : g.lineTo(px(xt[i]), py(yt[i])); }
    g.stroke(); g.setLineDash([]);
    // the UAV's path, a colour per phase
    const x = store.col(c["uav.x"]), y = store.col(c["uav.y"]), phase = store.col(c["guidance.phase"]);
    g.lineWidth = 2;
    let current = null;
    for (let i = 0; i <= upto; i++) {
      if (x[i] === null) continue;
      const key = String(Math.round(phase[i]));
      if (key !== current) {
        if (current !== null) { g.lineTo(px(x[i]), py(y[i])); g.stroke(); }
        g.strokeStyle = m.phase_colours[key] || "#888"; g.beginPath(); g.moveTo(px(x[i]), py(y[i])); current = key;
      } else g.lineTo(px(x[i]), py(y[i]));
    }
    if (current !== null) g.stroke();
    // the camera's footprint (inscribed circle of the coverage area)
    const r = store.get(c["camera.r_cca"], upto);
    if (r > 0) {
      g.fillStyle = "rgba(44,160,44,0.12)"; g.strokeStyle = "#2ca02c"; g.lineWidth = 1.5;
      g.beginPath(); g.arc(px(store.get(c["camera.x_cca"], upto)), py(store.get(c["camera.y_cca"], upto)), r * scale, 0, 2 * Math.PI);
      g.fill(); g.stroke();
    }
    // the target and the UAV (a triangle along its heading)
    const tx = px(xt[upto]), ty = py(yt[upto]);
    g.fillStyle = "#d62728"; g.fillRect(tx - 5, ty - 5, 10, 10);
    const ux = px(x[upto]), uy = py(y[upto]), psi = store.get(c["uav.psi"], upto) || 0;
    g.save(); g.translate(ux, uy); g.rotate(-psi);
    g.fillStyle = "#1f4e9c"; g.strokeStyle = "#fff"; g.lineWidth = 1.5;
    g.beginPath(); g.moveTo(12, 0); g.lineTo(-8, 7); g.lineTo(-4, 0); g.lineTo(-8, -7); g.closePath(); g.fill(); g.stroke();
    g.restore();
    g.strokeStyle = "#d62728"; g.lineWidth = 2; g.strokeRect(tx - 5, ty - 5, 10, 10);  // on top
    // the altitude beside the UAV
    const z = store.get(c["uav.z"], upto);
    if (z !== null) { g.fillStyle = "#1d2430"; g.font = "12px system-ui, sans-serif"; g.fillText("z " + z.toFixed(1) + " m", ux + 12, uy - 10); }
    return b;
  }

  // -- the camera image: the rendered picture, or the projected target ---------------------
  function drawCamera(canvas, m, pixels, picture) {
    const cam = m.camera, g = canvas.getContext("2d");
    if (canvas.width !== cam.width || canvas.height !== cam.height) { canvas.width = cam.width; canvas.height = cam.height; }
    const W = canvas.width, H = canvas.height;
    if (picture) g.drawImage(picture, 0, 0, W, H);
    else {
      const grad = g.createLinearGradient(0, 0, 0, H);
      grad.addColorStop(0, "#8f9a86"); grad.addColorStop(1, "#7b8673");
      g.fillStyle = grad; g.fillRect(0, 0, W, H);
      g.strokeStyle = "rgba(255,255,255,0.15)"; g.lineWidth = 1;
      for (let u = 0; u <= W; u += 80) { g.beginPath(); g.moveTo(u, 0); g.lineTo(u, H); g.stroke(); }
      for (let n = 0; n <= H; n += 80) { g.beginPath(); g.moveTo(0, n); g.lineTo(W, n); g.stroke(); }
    }
    g.strokeStyle = "rgba(255,255,255,0.5)"; g.lineWidth = 1;
    g.beginPath(); g.moveTo(W / 2 - 10, H / 2); g.lineTo(W / 2 + 10, H / 2); g.moveTo(W / 2, H / 2 - 10); g.lineTo(W / 2, H / 2 + 10); g.stroke();
    if (!pixels) return;
    const seen = (pixels["camera.detected"] !== undefined ? pixels["camera.detected"] : pixels["camera.visible"]) > 0.5;
    if (seen) {
      g.beginPath();
      for (let k = 1; k <= 4; k++) {
        const u = pixels["camera.u" + k], n = pixels["camera.n" + k];
        k === 1 ? g.moveTo(u, n) : g.lineTo(u, n);
      }
      g.closePath();
      if (!picture) { g.fillStyle = "#2b2b2b"; g.fill(); }
      g.strokeStyle = "#ff3b30"; g.lineWidth = 2; g.stroke();
      for (let k = 1; k <= 4; k++) { g.fillStyle = "#ff3b30"; g.fillRect(pixels["camera.u" + k] - 3, pixels["camera.n" + k] - 3, 6, 6); }
    } else {
      g.fillStyle = "rgba(0,0,0,0.55)"; g.fillRect(W / 2 - 110, H - 44, 220, 28);
      g.fillStyle = "#fff"; g.font = "15px system-ui, sans-serif"; g.textAlign = "center";
      g.fillText("target not in view", W / 2, H - 25); g.textAlign = "start";
    }
  }

  function pixelsAt(store, m, i) {
    const out = {};
    for (const [k, col] of Object.entries(m.columns)) if (k.startsWith("camera.")) out[k] = store.get(col, i);
    out.time = store.get("time", i);
    return out;
  }

  // -- charts (uPlot) -----------------------------------------------------------------------
  function cursorPlugin(getTime) {  // a vertical line at the replay's time
    return { hooks: { draw: [(u) => {
      const t = getTime(); if (t === null || t === undefined) return;
      const x = u.valToPos(t, "x", true); if (!Number.isFinite(x)) return;
      const g = u.ctx; g.save(); g.strokeStyle = "#7a4a12"; g.lineWidth = 1.5 * devicePixelRatio;
      g.beginPath(); g.moveTo(x, u.bbox.top); g.lineTo(x, u.bbox.top + u.bbox.height); g.stroke(); g.restore();
    }] } };
  }

  function chart(container, title, series, width, getTime) {
    const div = document.createElement("div"); div.className = "chart"; container.appendChild(div);
    const opts = {
      title, width: width || Math.max(300, div.clientWidth || 360), height: 180,
      scales: { x: { time: false } },
      axes: [{ label: "time [s]", size: 36 }, { size: 56 }],
      series: [{ label: "t [s]", value: (u, v) => (v === null ? "-" : v.toFixed(2)) }].concat(series),
      legend: { live: true }, cursor: { drag: { x: true, y: false } },
      plugins: getTime ? [cursorPlugin(getTime)] : [],
    };
    const plot = new uPlot(opts, [[]].concat(series.map(() => [])), div);
    // the chart follows the width of its cell
    new ResizeObserver(() => {
      const w = Math.floor(div.clientWidth);
      if (w > 100 && w !== plot.width) plot.setSize({ width: w, height: opts.height });
    }).observe(div);
    return { div, plot };
  }

  // the estimated against the true errors: a chart per error, null where the estimate is not valid
  function errorCharts(container, store, m, getTime) {
    const units = { ex: "m", ey: "m", ez: "m", dex: "m/s", dey: "m/s", dez: "m/s" };
    const note = document.createElement("div"); note.className = "caption muted note";
    note.textContent = "no estimate yet: the vision estimate is valid once the target is in view";
    container.before(note);
    const charts = m.errors.map((name) => ({ name, ...chart(container, name + " [" + units[name] + "]", [
      { label: "truth", stroke: "rgba(20,20,20,0.55)", width: 3, points: { show: false } },
      { label: "estimate", stroke: "#d62728", width: 1, points: { show: false } },
    ], null, getTime) }));
    return {
      update() {
        const t = store.cols[0], valid = store.col(m.columns["vision.valid"]);
        note.hidden = valid.some((v) => v > 0.5);
        for (const ch of charts) {
          const est = store.col(m.columns["vision." + ch.name]), truth = store.col("truth." + ch.name);
          const e = new Array(store.n), tr = new Array(store.n);
          for (let i = 0; i < store.n; i++) { const ok = valid[i] > 0.5; e[i] = ok ? est[i] : null; tr[i] = ok ? truth[i] : null; }
          ch.plot.setData([t, tr, e]);
        }
      },
      redraw() { for (const ch of charts) ch.plot.redraw(false); },
    };
  }

  function variableChart(container, store, name, getTime) {
    const i = store.index[name], unit = store.units[i] ? " [" + store.units[i] + "]" : "";
    const ch = chart(container, name + unit, [{ label: name, stroke: "#1f4e9c", width: 1.2, points: { show: false } }], null, getTime);
    return { name, ...ch, update() { ch.plot.setData([store.cols[0], store.col(name)]); }, redraw() { ch.plot.redraw(false); } };
  }

  return { Store, phaseAt, lockAt, drawTop, drawCamera, pixelsAt, chart, errorCharts, variableChart };
})();
