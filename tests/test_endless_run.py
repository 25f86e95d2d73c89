"""``quadtrack run CONFIG --stop inf``: a run without an end, ended by Ctrl-C as any run is
(exit status 130, what was recorded kept), then the mission's outputs from the streamed
rows."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

from tests.helpers.events import wait_until
from tests.live_helpers import ROOT


def test_ctrl_c_ends_an_endless_run_and_keeps_what_was_recorded(tmp_path):
    out = tmp_path / "run"
    csv = out / "result.csv"
    command = [sys.executable, "-m", "quadtrack.cli", "run", "configs/paper.yaml", "--stop",
               "inf", "--out", str(out), "--quiet", "--set", "mission.figures=false"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen(command, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        # two blocks of a simulated second streamed: the run goes on, its rows on disk
        wait_until(
            lambda: csv.is_file() and csv.read_text().count("\n") > 201, out, "rows", process
        )
        process.send_signal(signal.SIGINT)
        _out, err = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 130, err
    assert "interrupted by SIGINT" in err and "partial result written" in err
    assert "Traceback" not in err
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "interrupted" and record["experiment"]["endless"] is True
    rows = csv.read_text().count("\n") - 1
    assert record["rows"] == rows >= 201
    # the mission's outputs, from the streamed rows
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["control_effort"] > 0
    assert (out / "report.html").stat().st_size > 10_000
    assert not list(out.glob("*.png"))  # figures: false
