"""What the live view costs the run's own process, in CPU seconds: the same run with and
without ``--live``'s observer, side by side in one process.

    python benchmarks/bench_feed_cpu.py [--config configs/paper.yaml] [--stop 10] [--repeat 3]

On a shared machine the wall time of a run moves by tens of per cent with the load of the
others (``bench_live.py`` compares wall times of fresh processes); the CPU time the run's
process spends is far steadier. Each repeat runs ``plain`` (no observer added) and ``live``
(the :class:`orchestrator.engine.feed.Feed` of ``quadtrack run --live``, feeding a real
server process, :class:`quadtrack.live.launch.LiveServer`, nobody watching) one after the
other in this process (after a first short run, not counted: the imports and the FMUs'
extraction, once per process), each on a freshly loaded system; the figure is
``time.process_time()`` around ``simulate`` (instantiation and initialization included,
alike in both), and the cost is the ratio of the medians. The server process's own CPU
runs on the other core and is not counted (``bench_live.py`` counts it).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def run_once(config: str, stop: float, live: bool) -> tuple[float, float, str]:
    """(CPU seconds of this process in ``simulate``, its wall seconds, the loop that ran)."""
    from quadtrack import load, simulate
    from quadtrack.live.launch import LiveServer

    system = load(config, stop=stop)
    with tempfile.TemporaryDirectory() as out:
        server = LiveServer.start(system, config, out) if live else None
        observers = [server.feed()] if server is not None else []
        cpu, wall = time.process_time(), time.perf_counter()
        try:
            _result, info = simulate(system, out=out, observers=observers)
        finally:
            cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
            if server is not None:
                server.close()
    return cpu, wall, info["loop"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="configs/paper.yaml")
    parser.add_argument("--stop", type=float, default=10.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rows = {"plain": [], "live": []}
    loops = set()
    run_once(args.config, 0.1, False)  # the process's first run: imports, FMUs extracted
    for _ in range(args.repeat):
        for mode in rows:
            cpu, wall, loop = run_once(args.config, args.stop, mode == "live")
            rows[mode].append((cpu, wall, os.getloadavg()[0]))
            loops.add(loop)
            print(f"{mode}: CPU {cpu:.2f} s, wall {wall:.2f} s, load {os.getloadavg()[0]:.1f}",
                  flush=True)  # fmt: skip
    median = {m: statistics.median(c for c, _w, _l in r) for m, r in rows.items()}
    print(f"\nCommand: `python benchmarks/bench_feed_cpu.py --config {args.config} --stop "
          f"{args.stop:g} --repeat {args.repeat}`; loop: {', '.join(sorted(loops))}\n")  # fmt: skip
    print("| way | CPU of the run's process [s] (each run) | median [s] | against plain | "
          "wall [s] (each run) | load (1 min) |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for mode, r in rows.items():
        cost = f"{100 * (median[mode] / median['plain'] - 1):+.1f} %"
        print(f"| {mode} | {', '.join(f'{c:.2f}' for c, _w, _l in r)} | {median[mode]:.2f} | "
              f"{cost} | {', '.join(f'{w:.2f}' for _c, w, _l in r)} | "
              f"{', '.join(f'{lo:.1f}' for _c, _w, lo in r)} |")  # fmt: skip


if __name__ == "__main__":
    main()
