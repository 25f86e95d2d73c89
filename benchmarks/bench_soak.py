"""Soak benchmark: one simulated hour of the paper's mission at the 1 ms base step.

    python benchmarks/bench_soak.py [--stop 3600] [--interval 0.1] [--out DIR]

Runs ``configs/paper.yaml`` (mission figures off) for ``--stop`` simulated seconds, recording
every ``--interval`` s, with ``result.csv`` streamed to ``DIR``. It measures:

* the resident set size (``/proc/self`` via psutil) after the first simulated minute and at
  the last tick (before the result is read back): the growth must stay under 20 MB;
* time exactness: the last recorded time equals ``stop`` exactly (integer ticks), and every
  recorded time equals ``start + k * interval`` to the last bit of what the master computes;
* the streamed file: readable by ``fmpy.util.read_csv``, one row per interval.

It writes its numbers to ``benchmarks/RESULTS_soak.md`` (with ``--write``) and exits with
status 1 if a check fails. It takes about a quarter of an hour at the current speed.
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil

ROOT = Path(__file__).resolve().parent.parent


def rss_mb() -> float:
    return psutil.Process().memory_info().rss / 2**20


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=3600.0)
    parser.add_argument("--interval", type=float, default=0.1)
    parser.add_argument("--out", default=None)
    parser.add_argument("--write", action="store_true", help="write benchmarks/RESULTS_soak.md")
    args = parser.parse_args(argv)

    from fmpy.util import read_csv

    from quadtrack import load, simulate

    out = Path(args.out or tempfile.mkdtemp(prefix="quadtrack_soak_"))
    system = load(
        ROOT / "configs" / "paper.yaml",
        {"record.interval": args.interval, "mission.figures": False},
        stop=args.stop,
    )
    exp = system.experiment
    minute = round(60.0 / exp.step)
    samples: dict[str, float] = {}
    started = time.perf_counter()

    def progress(tick):
        if "minute" not in samples and tick >= minute:
            samples["minute"] = rss_mb()
            samples["minute_tick"] = tick
            samples["minute_wall"] = time.perf_counter() - started
        if tick == exp.ticks:
            samples["end"] = rss_mb()
        elif tick % (100 * minute // 10) < 2000:  # a line every ~10 simulated minutes
            print(f"t = {tick * exp.step:8.1f} s  rss {rss_mb():7.1f} MB  "
                  f"wall {time.perf_counter() - started:7.1f} s", flush=True)

    result, info = simulate(system, out=out, progress=progress, logging=False)
    wall = time.perf_counter() - started
    csv = read_csv(str(out / "result.csv"))
    every = system.record_every
    expected = exp.start + np.arange(len(csv)) * every * exp.step
    checks = {
        "rss growth < 20 MB": samples["end"] - samples["minute"] < 20.0,
        "last recorded time == stop": float(csv["time"][-1]) == exp.stop,
        "result time == stop": float(result["time"][-1]) == exp.stop,
        "rows == ticks / every + 1": len(csv) == exp.ticks // every + 1,
        "times exact (start + k interval)": bool(np.all(csv["time"] == expected)),
        "status completed": info["status"] == "completed",
    }
    lines = [
        "# Soak benchmark (benchmarks/bench_soak.py)",
        "",
        f"configs/paper.yaml, stop {exp.stop:g} s, step {exp.step:g} s ({exp.ticks} steps), "
        f"recording every {args.interval:g} s ({len(csv)} rows), result.csv streamed.",
        f"Machine: {platform.machine()}, Python {platform.python_version()}, "
        f"{psutil.cpu_count()} CPUs; date {time.strftime('%Y-%m-%d')}.",
        "",
        "| measure | value |",
        "| --- | --- |",
        f"| RSS after the first simulated minute | {samples['minute']:.1f} MB |",
        f"| RSS at the last tick | {samples['end']:.1f} MB |",
        f"| growth | {samples['end'] - samples['minute']:+.1f} MB (limit 20 MB) |",
        f"| last recorded time | {float(csv['time'][-1])!r} s (stop {exp.stop!r}) |",
        f"| wall time | {wall:.0f} s (real-time factor {info['real_time_factor']:.2f}) |",
        f"| result.csv size | {(out / 'result.csv').stat().st_size / 2**20:.1f} MB |",
        "",
        "| check | |",
        "| --- | --- |",
        *[f"| {name} | {'pass' if ok else 'FAIL'} |" for name, ok in checks.items()],
        "",
    ]
    text = "\n".join(lines)
    print(text)
    if args.write:
        (ROOT / "benchmarks" / "RESULTS_soak.md").write_text(text)
    return 0 if all(checks.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
