"""Real-time pacing: how close simulated time stays to FACTOR x the wall clock.

    python benchmarks/bench_realtime.py [--stop 20] [--factors 1 4] [--config configs/paper.yaml]
                                        [--out benchmarks/RESULTS_realtime.md]

Each factor in a fresh process: ``configs/paper.yaml`` through ``quadtrack.simulate`` with
the pacing of ``quadtrack run --realtime FACTOR`` (:class:`orchestrator.engine.pacing.
RealTime`, rows streamed in blocks of 0.1 s as the command does) and an observer that,
every 10 ms of simulated time, takes the wall clock. The deviation of a sample is
``(t - t0) - FACTOR (wall - wall0)`` in simulated seconds (positive: ahead of the pace), from
the pacing's own origin (its first tick). The bound: within 20 ms after the
first wall second. The machine is shared: the load average is written beside each row.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_CHILD = textwrap.dedent(
    """
    import json, os, sys, time
    from orchestrator.engine.observers import Observer
    from orchestrator.engine.pacing import RealTime
    from quadtrack import load, simulate
    from quadtrack.commands.run import PACED_BLOCK

    config, stop, factor, out = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]

    class Watch(Observer):
        interval = 10
        def __init__(self):
            self.samples = []
        def setup(self, run):
            self.time = run.time
        def step_complete(self, tick):
            self.samples.append((time.perf_counter(), self.time(tick)))

    system = load(config, stop=stop)
    pacer, watch = RealTime(factor), Watch()
    cpu = time.process_time()
    _result, info = simulate(system, out=out, observers=[watch], manipulators=[pacer],
                             block=PACED_BLOCK)
    wall0, time0 = pacer.origin
    rows = [(w - wall0, (t - time0) - factor * (w - wall0)) for w, t in watch.samples]
    after = [d for w, d in rows if w >= 1.0]
    print(json.dumps({
        "factor": factor, "samples": len(rows),
        "max_behind_after_1s": -min(after), "max_ahead_after_1s": max(after),
        "max_abs_after_1s": max(abs(d) for d in after),
        "loop_wall": info["wall_time"] - info["setup_wall_time"],
        "cpu": time.process_time() - cpu, "realtime": info["realtime"],
        "load": os.getloadavg(),
    }))
    """
)


def measure(config: str, stop: float, factor: float) -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with tempfile.TemporaryDirectory() as out:
        command = [sys.executable, "-c", _CHILD, config, str(stop), str(factor), out]
        done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True,
                              check=True)  # fmt: skip
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="configs/paper.yaml")
    parser.add_argument("--stop", type=float, default=20.0)
    parser.add_argument("--factors", type=float, nargs="+", default=[1.0, 4.0])
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "RESULTS_realtime.md"))
    args = parser.parse_args()
    rows = []
    for factor in args.factors:
        row = measure(args.config, args.stop, factor)
        rows.append(row)
        print(json.dumps(row), flush=True)
    lines = [
        "| factor | max behind [ms] | max ahead [ms] | max abs [ms] (after 1 s) | episodes "
        "behind (> 20 ms) | loop wall [s] | CPU of the process [s] | load (1, 5, 15 min) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['factor']:g} | {1000 * r['max_behind_after_1s']:.1f} | "
            f"{1000 * r['max_ahead_after_1s']:.1f} | **{1000 * r['max_abs_after_1s']:.1f}** | "
            f"{r['realtime']['episodes_behind']} | {r['loop_wall']:.2f} | {r['cpu']:.2f} | "
            f"{', '.join(f'{v:.1f}' for v in r['load'])} |"
        )
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, " \
              f"Python {platform.python_version()}"  # fmt: skip
    text = (f"Command: `python benchmarks/bench_realtime.py --stop {args.stop:g} --factors "
            f"{' '.join(f'{f:g}' for f in args.factors)}` ({args.config}); machine: {machine}, "
            "shared with other agents.\n\n" + "\n".join(lines) + "\n")  # fmt: skip
    Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
