"""The tick loop's own cost (no FMU): what observers and manipulators that are not due cost.

    python benchmarks/bench_loop.py [--ticks 2000000] [--repeat 9]

``orchestrator.engine.execution.step_ticks`` with a step that does nothing, and: no observer;
the recorder's rhythm (an observer every 10 ticks, as configs/paper.yaml records at 1 ms);
that plus 10 observers every 1000 ticks and 10 manipulators that never act. Prints the
nanoseconds per tick (CPU time, the lowest of ``--repeat`` runs, interleaved): an observer or
manipulator costs nothing on the ticks it is not due (the loop runs from one due tick to the
next); the observers' heap of due ticks makes each due call cost a little more (log n) as
observers are added. Measured on 2 shared cores: 88, 121 and 154 ns per tick.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from orchestrator.engine.execution import step_ticks  # noqa: E402
from orchestrator.engine.observers import Manipulator, Observer  # noqa: E402


class Every(Observer):
    def __init__(self, interval: int):
        self.interval = interval

    def step_complete(self, tick: int) -> None:
        pass


def cases() -> dict:
    never = [Manipulator() for _ in range(10)]
    return {
        "nothing observed": ([], []),
        "an observer every 10 ticks": ([Every(10)], []),
        "+ 10 observers every 1000, 10 idle manipulators": (
            [Every(10)] + [Every(1000) for _ in range(10)], never
        ),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=2_000_000)
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args(argv)
    runs = {name: [] for name in cases()}
    for _ in range(args.repeat):
        for name, (observers, manipulators) in cases().items():
            started = time.process_time()
            step_ticks(lambda k: None, args.ticks, observers, manipulators, None)
            runs[name].append(time.process_time() - started)
    for name, seconds in runs.items():
        print(f"{name:50s} {min(seconds) / args.ticks * 1e9:7.1f} ns per tick")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
