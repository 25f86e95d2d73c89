// The live view's page: a WebSocket to the server (quadtrack/live/hub.py), the panels drawn
// with draw.js, pause and resume, the replay's slider; it reconnects when the link drops.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  let ws = null, store = null, hello = null, status = {}, mission = null;
  let picture = null, pixels = null, errors = null, keep = null, dirty = true, chartsDirty = true;
  let cursor = null;  // the replay's time (null: the latest row)
  let playing = null;
  const charts = [];  // the variables' charts
  const rtf = { t: [], v: [] };
  let rtfChart = null;
  const DEFAULT_VARIABLES = 4;

  function connect() {
    ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
    ws.binaryType = "arraybuffer";
    ws.onmessage = (event) => (typeof event.data === "string" ? onText(JSON.parse(event.data)) : onBinary(event.data));
    ws.onclose = () => {
      if (status.state === "ended") return;
      $("state").textContent = "reconnecting"; $("state").className = "badge state";
      setTimeout(connect, 1000);  // the server may be back (or the run still going)
    };
  }

  function onText(message) {
    if (message.type === "hello") start(message);
    else if (message.type === "status") { status = message; showStatus(); }
    else if (message.type === "factors") { rtf.t = message.t; rtf.v = message.v; chartsDirty = true; }
  }

  function onBinary(buffer) {
    const view = new DataView(buffer), tag = view.getUint8(0);
    if (tag === 1 && store) {
      const rows = view.getUint32(4, true), cols = view.getUint32(8, true);
      store.append(new Float64Array(buffer, 16, rows * cols), rows, cols);
      dirty = chartsDirty = true;
    } else if (tag === 2) {
      const size = view.getUint32(4, true);
      const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 8, size)));
      const blob = new Blob([new Uint8Array(buffer, 8 + size)], { type: "image/jpeg" });
      createImageBitmap(blob).then((bitmap) => { picture = bitmap; pixels = header; dirty = true; });
    }
  }

  function start(message) {
    hello = message; mission = message.mission;
    rtf.t = []; rtf.v = [];
    store = new QT.Store(message.names, message.units);
    keep = null; picture = null; pixels = null;
    $("config").textContent = message.config || "";
    document.title = "quadtrack " + (message.mode === "replay" ? "replay" : "live") + ": " + (message.config || "");
    for (const el of document.querySelectorAll(".mission")) el.hidden = !mission;
    $("phase").hidden = $("lock").hidden = !mission;
    $("pause").hidden = message.mode !== "live";
    $("replay").hidden = message.mode !== "replay";
    $("rtf-panel").hidden = message.mode !== "live";
    $("rtf").parentElement.hidden = message.mode !== "live";
    if (mission) {
      $("camera-kind").textContent = mission.camera.renders ? "(rendered from the recorded pose)" : "(the target's projected vertices)";
      $("errors").innerHTML = "";
      for (const old of document.querySelectorAll("#errors-panel .note")) old.remove();
      errors = QT.errorCharts($("errors"), store, mission, () => cursor);
    }
    const names = $("var-names"); names.innerHTML = "";
    for (const n of message.names.slice(1)) { const o = document.createElement("option"); o.value = n; names.appendChild(o); }
    for (const ch of charts.splice(0)) ch.div.remove();
    const wanted = JSON.parse(localStorage.getItem("quadtrack.variables") || "null");
    const first = mission ? [] : message.names.slice(1, 1 + DEFAULT_VARIABLES);
    for (const n of (wanted || first)) if (store.index[n] !== undefined) addVariable(n, false);
    if (message.mode === "live" && !rtfChart) {
      rtfChart = QT.chart($("rtf-chart"), "", [{ label: "real-time factor", stroke: "#1f4e9c", width: 1.5, points: { show: false } }]);
    }
    showFiles(message.files || []);
    dirty = chartsDirty = true;
  }

  function addVariable(name, remember = true) {
    if (!store || store.index[name] === undefined || charts.some((c) => c.name === name)) return;
    const ch = QT.variableChart($("var-charts"), store, name, () => cursor);
    const close = document.createElement("button"); close.className = "close"; close.textContent = "\u00d7";
    close.title = "remove"; close.onclick = () => { ch.div.remove(); charts.splice(charts.indexOf(ch), 1); remember_(); };
    ch.div.appendChild(close);
    charts.push(ch); chartsDirty = true;
    if (remember) remember_();
  }

  function remember_() { localStorage.setItem("quadtrack.variables", JSON.stringify(charts.map((c) => c.name))); }

  function showFiles(files) {
    $("files-panel").hidden = !files.length;
    const list = $("files"); list.innerHTML = "";
    for (const f of files) {
      const li = document.createElement("li"), a = document.createElement("a");
      a.href = "/run/" + encodeURIComponent(f); a.textContent = f; a.target = "_blank";
      li.appendChild(a); list.appendChild(li);
    }
  }

  function showStatus() {
    const state = status.state || "";
    $("state").textContent = state; $("state").className = "badge state " + state;
    $("pause").textContent = state === "paused" ? "Resume" : "Pause";
    $("pause").disabled = !(state === "running" || state === "paused");
    if (status.rtf !== undefined && status.rtf !== null) {
      $("rtf").textContent = status.rtf.toFixed(2) + "\u00d7" + (status.factor ? " (paced " + status.factor + "\u00d7" +
        (status.lag > 0.02 ? ", " + status.lag.toFixed(2) + " s behind" : "") + ")" : "");
      if (status.time !== undefined && state === "running") { rtf.t.push(status.time); rtf.v.push(status.rtf); chartsDirty = true; }
    }
    if (state === "ended" || state === "replay") {
      const r = status.record || {};
      const parts = [];
      if (r.status) parts.push("run " + r.status + (r.message ? ": " + r.message : ""));
      if (r.simulated_time !== undefined) parts.push(r.simulated_time.toFixed(2) + " s simulated");
      if (r.wall_time) parts.push(r.wall_time.toFixed(1) + " s wall");
      if (r.real_time_factor) parts.push("real-time factor " + r.real_time_factor.toFixed(2));
      if (r.realtime) parts.push(r.realtime.kept_up ? "kept real time x" + r.realtime.factor
        : "behind real time " + r.realtime.episodes_behind + " time(s), at most " + r.realtime.max_lag.toFixed(3) + " s");
      if (state === "ended" && !parts.length) parts.push("the run ended");
      $("banner").textContent = parts.join(" \u00b7 "); $("banner").hidden = !parts.length;
    }
    dirty = true;
  }

  function draw() {
    requestAnimationFrame(draw);
    if (!store || !store.n || !dirty) return;
    dirty = false;
    const i = cursor === null ? store.n - 1 : store.rowAt(cursor);
    const t = store.cols[0][i];
    $("time").textContent = t.toFixed(2) + " s" + (hello.stop ? " / " + hello.stop.toFixed(0) + " s" : "");
    if (hello.mode === "replay") {
      $("slider-time").textContent = t.toFixed(2) + " s";
      if (cursor === null) $("slider").value = 1000;
    }
    if (mission) {
      keep = QT.drawTop($("top"), store, mission, i, keep, hello.mode === "replay");
      const phase = QT.phaseAt(store, mission, i);
      if (phase) { $("phase").textContent = phase.name; $("phase").style.background = phase.colour; }
      const lock = QT.lockAt(store, mission, i);
      $("lock").textContent = lock.text; $("lock").className = "badge lock " + (lock.locked ? "locked" : "unlocked");
      const shown = mission.camera.renders ? pixels : QT.pixelsAt(store, mission, i);
      QT.drawCamera($("camera"), mission, shown, mission.camera.renders ? picture : null);
      const when = shown && shown.time !== undefined && shown.time !== null ? "image at t = " + shown.time.toFixed(2) + " s" : "";
      $("camera-caption").textContent = mission.camera.renders ? (picture ? when + ", detected vertices in red" : "waiting for the first image") : "projected vertices at t = " + t.toFixed(2) + " s";
    }
  }

  // the charts: their data at most 4 times a second (setData costs with the rows)
  setInterval(() => {
    if (!store || !chartsDirty) return;
    chartsDirty = false;
    if (errors) errors.update();
    for (const ch of charts) ch.update();
    if (rtfChart) rtfChart.plot.setData([rtf.t, rtf.v]);
  }, 250);

  // -- controls -------------------------------------------------------------------------------
  $("pause").onclick = () => {
    if (ws && ws.readyState === 1) ws.send(JSON.stringify({ command: status.state === "paused" ? "resume" : "pause" }));
  };
  $("var-add").onclick = () => { addVariable($("var-input").value.trim()); $("var-input").value = ""; };
  $("var-input").onkeydown = (e) => { if (e.key === "Enter") $("var-add").onclick(); };

  function seek(fraction) {
    if (!store || !store.n) return;
    const t0 = store.cols[0][0], t1 = store.cols[0][store.n - 1];
    cursor = t0 + (t1 - t0) * fraction;
    dirty = true;
    if (errors) errors.redraw();
    for (const ch of charts) ch.redraw();
    if (ws && ws.readyState === 1) ws.send(JSON.stringify({ command: "seek", time: cursor }));
  }
  $("slider").oninput = () => seek($("slider").value / 1000);
  $("play").onclick = () => {
    if (playing) { clearInterval(playing); playing = null; $("play").textContent = "Play"; return; }
    if (Number($("slider").value) >= 1000) $("slider").value = 0;
    $("play").textContent = "Stop";
    playing = setInterval(() => {  // 4 simulated seconds a second
      const t0 = store.cols[0][0], t1 = store.cols[0][store.n - 1];
      const v = Math.min(1000, Number($("slider").value) + 1000 * 0.4 / Math.max(1e-9, t1 - t0));
      $("slider").value = v; seek(v / 1000);
      if (v >= 1000) $("play").onclick();
    }, 100);
  };

  requestAnimationFrame(draw);
  connect();
})();
