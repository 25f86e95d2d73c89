"""Campaign throughput: runs per minute with 1 and 2 Dask worker processes.

    python benchmarks/bench_campaign.py [--runs 12] [--stop 8] [--workers 1 2]
        [--campaign configs/campaign_uncertainty.yaml] [--in-process]

A campaign of ``--runs`` runs of ``configs/paper.yaml`` shortened to ``--stop`` seconds, with
+/-15 % on the plant mass and inertias (or the first ``--runs`` runs of ``--campaign``, each
cut to ``--stop`` seconds), is swept on a fresh ``LocalCluster`` per worker count;
``--in-process``: the project's models as in-process slaves (``in_process: true``). Prints
the wall time and the CPU time of the worker processes (``time.process_time`` summed over the
runs: on a shared machine the wall time is inflated by the other jobs, the CPU time less so).
The clock starts once the cluster is up and every worker has run one warm-up run (FMUs
unpacked and loaded in each process), and stops when the last record is stored: it measures
the steady campaign rate, not the cluster start (a few seconds, paid once per campaign).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from quadtrack.campaign.executors import Dask  # noqa: E402
from quadtrack.campaign.runner import execute_run, make_tasks  # noqa: E402
from quadtrack.campaign.spec import load_campaign  # noqa: E402


def spec(folder: Path, runs: int, stop: float) -> Path:
    path = folder / "bench.yaml"
    data = {
        "base": str(ROOT / "configs" / "paper.yaml"),
        "runs": runs,
        "seed": 1,
        "set": {"experiment.stop": stop, "mission.figures": False},
        "vary": {
            key: {"dist": "uniform", "relative": 0.15}
            for key in ("uav.m", "uav.Ixx", "uav.Iyy", "uav.Izz")
        },
    }
    path.write_text(yaml.safe_dump(data))
    return path


def _cpu_run(task):
    """:func:`execute_run` with the CPU time of the worker process it took."""
    import time as clock

    started = clock.process_time()
    record = execute_run(task)
    record["cpu_time"] = clock.process_time() - started
    return record


def _tasks(camp, indices, stop, in_process):
    tasks = make_tasks(camp, indices)
    for task in tasks:
        task["set"] = [*task["set"], f"experiment.stop={stop}"]
        if in_process:
            task["in_process"] = True
    return tasks


def measure(
    path: Path, workers: int, out: Path, stop: float, runs: int, in_process: bool
) -> tuple[float, int, float]:
    """(seconds, runs, CPU seconds) of a campaign on a warm LocalCluster of ``workers``."""
    from distributed import as_completed, wait

    camp = load_campaign(path)
    executor = Dask(workers, None)
    try:
        # warm up: one short run pinned to each worker
        warm = _tasks(camp, [0], 0.1, in_process)[0]
        addresses = list(executor.client.scheduler_info()["workers"])
        futures = [
            executor.client.submit(execute_run, warm, pure=False, workers=[a], key=f"warm-{i}")
            for i, a in enumerate(addresses)
        ]
        wait(futures)
        tasks = _tasks(camp, range(min(runs, camp.runs)), stop, in_process)
        started = time.perf_counter()
        futures = [
            executor.client.submit(_cpu_run, task, pure=False, key=f"run-{task['index']}")
            for task in tasks
        ]
        records = [future.result() for future in as_completed(futures)]
        seconds = time.perf_counter() - started
    finally:
        executor.close()
    bad = [r for r in records if r["status"] != "ok"]
    if bad:
        raise SystemExit(f"benchmark runs failed: {bad[0]['error']}")
    return seconds, len(records), sum(r["cpu_time"] for r in records)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=12)
    parser.add_argument("--stop", type=float, default=8.0, help="mission length [s]")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--campaign", default=None, help="a campaign file (default: paper.yaml)")
    parser.add_argument("--in-process", action="store_true", help="models without FMI")
    args = parser.parse_args(argv)
    what = args.campaign or "paper.yaml"
    mode = "in process" if args.in_process else "through the FMUs"
    print(f"machine: {os.cpu_count()} CPUs; {args.runs} runs of {what}, stop {args.stop} s, {mode}")
    rates = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(args.campaign) if args.campaign else spec(Path(tmp), args.runs, args.stop)
        for workers in args.workers:
            seconds, runs, cpu = measure(
                path, workers, Path(tmp) / f"out{workers}", args.stop, args.runs, args.in_process
            )
            rates[workers] = 60.0 * runs / seconds
            print(
                f"workers {workers}: {runs} runs in {seconds:6.1f} s"
                f" = {rates[workers]:6.1f} runs/min; CPU {cpu / runs:6.2f} s per run"
            )
    first = args.workers[0]
    for workers in args.workers[1:]:
        print(f"speed-up {workers} vs {first} workers: {rates[workers] / rates[first]:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
