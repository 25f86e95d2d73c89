"""What the live view costs a run: ``quadtrack run`` at full speed with and without ``--live``.

    python benchmarks/bench_live.py [--config configs/paper.yaml] [--stop 60] [--repeat 2]
                                    [--realtime FACTOR] [--out benchmarks/RESULTS_live.md]

Three ways, each in a fresh process, interleaved (plain, live, live with a page, plain, ...)
so that the load of the shared machine falls on each alike:

* ``plain``: ``quadtrack run CONFIG --quiet``;
* ``live``: the same with ``--live 0`` (the server process started, fed, nobody watching);
* ``page``: with ``--live 0`` and the page open in headless Chromium (Debian's package,
  playwright) from the first line of output to the end (the browser's own CPU competes for
  the machine's 2 cores too: the whole cost of watching).

The figures are the loop's wall time from ``run.json`` (``wall_time - setup_wall_time``:
the FMUs' loading and the figures after the run are left out) and the CPU time of the run's
process and of its server process (the whole command: start-up and figures included; the
browser's own is not); the cost is the medians' ratio to plain's. With ``--realtime``, the
pacing's record too (a paced run takes its pace's time: what counts is whether it kept up).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.live_helpers import Browser, Served  # noqa: E402

MODES = ("plain", "live", "page")


def cpu_of_children() -> float:
    """CPU seconds (user and system) of the ended children so far: a run's process and its
    server process (which the run waits for)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_once(mode: str, config: str, stop: float, realtime, browser) -> dict:
    cpu = cpu_of_children()
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "run"
        arguments = ["run", config, "--stop", str(stop), "--out", str(out), "--quiet"]
        if realtime is not None:
            arguments += ["--realtime", str(realtime)]
        if mode == "plain":
            env = {**os.environ, "PYTHONPATH": str(ROOT)}
            done = subprocess.run([sys.executable, "-m", "quadtrack.cli", *arguments], cwd=ROOT,
                                  env=env, capture_output=True, text=True)  # fmt: skip
            assert done.returncode == 0, done.stderr[-2000:]
        else:
            served = Served(*arguments, "--live", "0")
            page = browser.page(served.url) if mode == "page" else None
            status, _out, err = served.wait(timeout=3600)
            assert status == 0, err[-2000:]
            if page is not None:
                page.close()
        record = json.loads((out / "run.json").read_text())
    return {
        "mode": mode,
        "loop": record["wall_time"] - record["setup_wall_time"],
        "rtf": record["real_time_factor"],
        "realtime": record.get("realtime"),
        "cpu": cpu_of_children() - cpu,
        "load": os.getloadavg()[0],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="configs/paper.yaml")
    parser.add_argument("--stop", type=float, default=60.0)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--realtime", type=float, default=None)
    parser.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "RESULTS_live.md"))
    args = parser.parse_args()
    browser = Browser() if "page" in args.modes else None
    rows = []
    try:
        for _ in range(args.repeat):
            for mode in args.modes:
                row = run_once(mode, args.config, args.stop, args.realtime, browser)
                rows.append(row)
                print(json.dumps(row), flush=True)
    finally:
        if browser is not None:
            browser.close()
    median = {m: statistics.median(r["loop"] for r in rows if r["mode"] == m) for m in args.modes}
    base = median.get("plain")
    cpu = {m: statistics.median(r["cpu"] for r in rows if r["mode"] == m) for m in args.modes}
    lines = ["| way | loop wall [s] (each run) | median [s] | against plain | CPU [s] (median) | "
             "CPU against plain | real-time factor | pacing | load (1 min) |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for mode in args.modes:
        mine = [r for r in rows if r["mode"] == mode]
        cost = f"{100 * (median[mode] / base - 1):+.1f} %" if base else "-"
        paced = [r["realtime"] for r in mine if r["realtime"]]
        pacing = "; ".join(
            "kept up" if p["kept_up"] else f"behind {p['seconds_behind']:.1f} s, max "
            f"{1000 * p['max_lag']:.0f} ms" for p in paced
        ) or "-"
        loops = ", ".join(f"{r['loop']:.2f}" for r in mine)
        factors = ", ".join(f"{r['rtf']:.2f}" for r in mine)
        loads = ", ".join(f"{r['load']:.1f}" for r in mine)
        cpu_cost = f"{100 * (cpu[mode] / cpu['plain'] - 1):+.1f} %" if base else "-"
        lines.append(f"| {mode} | {loops} | {median[mode]:.2f} | {cost} | {cpu[mode]:.1f} | "
                     f"{cpu_cost} | {factors} | {pacing} | {loads} |")  # fmt: skip
    machine = f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
    paced = f" --realtime {args.realtime:g}" if args.realtime is not None else ""
    text = (f"Command: `python benchmarks/bench_live.py --config {args.config} --stop "
            f"{args.stop:g} --repeat {args.repeat}{paced}`; machine: {machine}, shared with "
            "other agents.\n\n" + "\n".join(lines) + "\n")  # fmt: skip
    Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
