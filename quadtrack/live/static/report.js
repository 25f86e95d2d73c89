// report.html's script: the run's rows inlined as JSON (quadtrack/live/report.py), drawn
// with draw.js: the top view and the camera at the slider's time, the errors, the variables.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  const data = JSON.parse($("run-data").textContent);
  const store = new QT.Store(data.names, data.units);
  const rows = data.columns[0].length;
  store.cols = data.columns; store.n = rows;
  const mission = data.mission;
  let cursor = null, keep = null;
  const charts = [];

  function draw() {
    const i = cursor === null ? store.n - 1 : store.rowAt(cursor);
    const t = store.cols[0][i];
    $("slider-time").textContent = "t = " + t.toFixed(2) + " s";
    if (!mission) return;
    keep = QT.drawTop($("top"), store, mission, i, null, true);
    const phase = QT.phaseAt(store, mission, i);
    if (phase) { $("phase").textContent = phase.name; $("phase").style.background = phase.colour; }
    const lock = QT.lockAt(store, mission, i);
    $("lock").textContent = lock.text; $("lock").className = "badge lock " + (lock.locked ? "locked" : "unlocked");
    QT.drawCamera($("camera"), mission, QT.pixelsAt(store, mission, i), null);
  }

  const errors = mission ? QT.errorCharts($("errors"), store, mission, () => cursor) : null;
  if (errors) errors.update();
  function addVariable(name) {
    if (store.index[name] === undefined || charts.some((c) => c.name === name)) return;
    const ch = QT.variableChart($("var-charts"), store, name, () => cursor);
    ch.update(); charts.push(ch);
  }
  for (const n of data.plotted) addVariable(n);
  const list = $("var-names");
  for (const n of data.names.slice(1)) { const o = document.createElement("option"); o.value = n; list.appendChild(o); }
  $("var-add").onclick = () => { addVariable($("var-input").value.trim()); $("var-input").value = ""; };
  $("var-input").onkeydown = (e) => { if (e.key === "Enter") $("var-add").onclick(); };
  $("slider").oninput = () => {
    const t0 = store.cols[0][0], t1 = store.cols[0][rows - 1];
    cursor = t0 + (t1 - t0) * $("slider").value / 1000;
    draw();
    if (errors) errors.redraw();
    for (const ch of charts) ch.redraw();
  };
  for (const el of document.querySelectorAll(".mission")) el.hidden = !mission;
  draw();
})();
