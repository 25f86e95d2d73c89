"""The paper mission's per-step cost from the FMI 2.0 builds and from the FMI 3.0 builds.

    python benchmarks/bench_fmi3.py [--repeat 3] [--stop 20] [--config configs/paper.yaml]

Each run is a fresh process (``quadtrack run``'s engine: ``quadtrack.project.load(config,
fmi=N)`` then ``simulate``); it prints, per FMI version, the median over ``--repeat`` runs of
the process CPU time of a first ``simulate`` (cold: with the FMUs' loading, their imports and
initialization, and the run's files: ``result.csv``, ``run.json``, the metrics), and of the
loop's wall time and the process CPU time of a second one (warm: instantiation,
initialization and loop only; per base step, a 1 ms tick of all components, this is the
figure to compare), and checks that the two versions wrote the same ``result.csv`` bytes.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_CHILD = textwrap.dedent(
    """
    import json, sys, time
    from quadtrack.project import load, simulate
    config, stop, fmi, out = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    system = load(config, fmi=fmi, stop=stop)
    cpu = time.process_time()
    simulate(system, out=out)  # cold: the FMUs are loaded; result.csv, run.json, metrics
    cold = time.process_time() - cpu
    cpu = time.process_time()
    result, info = simulate(system)
    print(json.dumps({"loop": info["wall_time"] - info["setup_wall_time"], "cold": cold,
                      "cpu": time.process_time() - cpu, "ticks": system.experiment.ticks}))
    """
)


def child(config: str, stop: float, fmi: int, out: Path) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", _CHILD, config, str(stop), str(fmi), str(out)],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--stop", type=float, default=20.0)
    parser.add_argument("--config", default="configs/paper.yaml")
    args = parser.parse_args(argv)
    rows = {}
    with tempfile.TemporaryDirectory(prefix="quadtrack_bench_fmi3_") as tmp:
        for fmi in (2, 3):  # build first (not measured)
            subprocess.run([sys.executable, "-m", "quadtrack.cli", "build", "--fmi",
                            str(fmi)], cwd=ROOT, check=True, capture_output=True)  # fmt: skip
        runs = {2: [], 3: []}
        for i in range(args.repeat):
            for fmi in (2, 3):  # interleaved: a change of load hits both alike
                runs[fmi].append(child(args.config, args.stop, fmi, Path(tmp) / f"{fmi}_{i}"))
        same = all(
            (Path(tmp) / f"2_{i}" / "result.csv").read_bytes()
            == (Path(tmp) / f"3_{i}" / "result.csv").read_bytes()
            for i in range(args.repeat)
        )
        for fmi, measured in runs.items():
            ticks = measured[0]["ticks"]
            loop, cold, cpu = (statistics.median(m[key] for m in measured)
                               for key in ("loop", "cold", "cpu"))  # fmt: skip
            rows[fmi] = (loop, cold, cpu, 1e6 * loop / ticks, 1e6 * cpu / ticks)
    print(f"{args.config}, {args.stop:g} s, median of {args.repeat}; result.csv identical: {same}")
    print("| FMI | loop wall [s] | cold simulate CPU [s] | warm simulate CPU [s] | "
          "per step, wall [us] | per step, warm CPU [us] |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for fmi, (loop, cold, cpu, per_wall, per_cpu) in rows.items():
        print(f"| {fmi}.0 | {loop:.2f} | {cold:.2f} | {cpu:.2f} | {per_wall:.1f} | {per_cpu:.1f} |")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
