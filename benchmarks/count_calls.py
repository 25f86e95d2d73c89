"""Count the FMI calls the master makes per tick (a wrapper around every batched get/set and
every doStep, named for the FMU's FMI version; nothing guessed).

    python benchmarks/count_calls.py configs/paper.yaml --stop 2

prints the calls per tick by FMI function (and the values they carry), and the totals.
"""

from __future__ import annotations

import argparse
import collections
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from orchestrator.fmi import slave  # noqa: E402
from quadtrack import project  # noqa: E402


def count(config: str, stop: float) -> tuple[dict, int]:
    """``({function: calls per tick}, ticks)`` of the tick loop of ``config`` to ``stop``."""
    counts: collections.Counter = collections.Counter()
    original_call = slave.Batch.call
    original_stepper = slave.Slave.stepper

    def call(batch):
        counts[batch.function] += 1
        counts[batch.function + " values"] += batch.n
        return original_call(batch)

    def stepper(self):
        raw = original_stepper(self)

        function = self.fmi.do_step

        def step(t, h):
            counts[function] += 1
            return raw(t, h)

        return step

    system = project.load(config, stop=stop)
    slave.Batch.call = call
    slave.Slave.stepper = stepper
    try:
        # the calls of the setup and one tick: the same run one step long
        project.simulate(project.load(config, stop=system.experiment.step))
        setup = collections.Counter(counts)
        counts.clear()
        project.simulate(system)
    finally:
        slave.Batch.call = original_call
        slave.Slave.stepper = original_stepper
    ticks = system.experiment.ticks
    # a one-tick run costs the setup plus one tick: the difference is ticks - 1 ticks
    per_tick = {f: (counts[f] - setup[f]) / (ticks - 1) for f in counts}
    return per_tick, ticks


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config")
    parser.add_argument("--stop", type=float, default=2.0)
    args = parser.parse_args(argv)
    per_tick, ticks = count(args.config, args.stop)
    calls = {f: n for f, n in per_tick.items() if not f.endswith(" values")}
    for function, n in sorted(calls.items()):
        values = per_tick.get(function + " values")
        carried = "" if values is None else f"  {values:8.3f} values"
        print(f"{function:20s} {n:7.3f} calls{carried}")
    values = sum(n for f, n in per_tick.items() if f.endswith(" values"))
    print(
        f"{'total':20s} {sum(calls.values()):7.3f} calls  {values:8.3f} values"
        f"   per tick ({ticks} ticks, {args.config})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
