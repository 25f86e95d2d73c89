"""Full runs, byte for byte: ``result.csv`` of the paper's configs through the FMUs and in
process, with the compiled loop and kernels and with both forced off.

    python benchmarks/check_identity.py [--stop 120] [--configs configs/paper.yaml ...]

Each config runs four ways, each in a fresh process with its own output folder:

* ``fmu, compiled``: the FMUs (kernels compiled with mypyc where a C compiler is), the
  compiled tick loop: the README's run;
* ``fmu, pure``: FMUs built with ``QUADTRACK_KERNELS=pure`` (into a folder of their own) and
  ``COSIM_LOOP=python``: no compiled code of the project anywhere;
* ``in process, compiled`` and ``in process, pure``: the same two without FMI.

It prints the SHA-256 of each ``result.csv`` (with what ran, from ``run.json``) and exits
1 if any two of a config differ. ``tests/test_kernels.py`` and ``tests/test_native_loop.py``
check the same on short runs.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ["configs/paper.yaml", "configs/paper_multirate.yaml", "configs/paper_rendered.yaml"]

_CHILD = """
import sys
from quadtrack import project
system = project.load(sys.argv[1], stop=float(sys.argv[2]))
project.simulate(system, out=sys.argv[3], in_process=sys.argv[4] == "1")
"""


def run(config: str, stop: float, out: Path, in_process: bool, pure: bool, build: Path) -> dict:
    """One run; its result.csv's digest, the loop and the kernels run.json names."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    for name in ("COSIM_LOOP", "QUADTRACK_KERNELS"):
        env.pop(name, None)
    if pure:
        env.update(COSIM_LOOP="python", QUADTRACK_KERNELS="pure", QUADTRACK_BUILD_DIR=str(build))
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", _CHILD, config, str(stop), str(out),
                           "1" if in_process else "0"], cwd=ROOT, env=env, capture_output=True,
                          text=True)  # fmt: skip
    if done.returncode != 0:
        raise SystemExit(f"{config}: the run failed:\n{done.stderr[-2000:]}")
    record = json.loads((out / "run.json").read_text())
    kernels = sorted({line for lines in record.get("initialization_log", {}).values()
                      for line in lines if "kernels:" in line})  # fmt: skip
    return {"sha256": hashlib.sha256((out / "result.csv").read_bytes()).hexdigest(),
            "loop": record.get("loop"), "kernels": "; ".join(kernels) or "(in process)",
            "wall_s": time.perf_counter() - started}  # fmt: skip


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=120.0)
    parser.add_argument("--configs", nargs="+", default=CONFIGS)
    args = parser.parse_args(argv)
    different = []
    with tempfile.TemporaryDirectory(prefix="check_identity_") as tmp:
        folder = Path(tmp)
        for config in args.configs:
            digests = {}
            for label, in_process, pure in (("fmu, compiled", False, False),
                                            ("fmu, pure", False, True),
                                            ("in process, compiled", True, False),
                                            ("in process, pure", True, True)):  # fmt: skip
                out = folder / f"{Path(config).stem}-{len(digests)}"
                row = run(config, args.stop, out, in_process, pure, folder / "pure-fmus")
                digests[label] = row["sha256"]
                print(f"{config} {args.stop:g} s | {label:21} | {row['sha256'][:16]} | "
                      f"{row['loop']} | {row['kernels']} | {row['wall_s']:.0f} s", flush=True)
            if len(set(digests.values())) != 1:
                different.append(config)
    print("different: " + ", ".join(different) if different else "all identical")
    return 1 if different else 0


if __name__ == "__main__":
    raise SystemExit(main())
