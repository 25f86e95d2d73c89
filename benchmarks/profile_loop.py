"""Profile the tick loop alone: ``load`` and a short run first (imports, FMU loading), then
cProfile over one ``simulate``; prints the top functions and each model's step time.

    python benchmarks/profile_loop.py configs/paper_multirate.yaml [--stop 20] [--in-process]
                                      [--fmi 3]     # the FMI 3.0 builds
"""

from __future__ import annotations

import argparse
import collections
import cProfile
import io
import pstats
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from quadtrack import load, simulate  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config")
    parser.add_argument("--stop", type=float, default=20.0)
    parser.add_argument("--in-process", action="store_true")
    parser.add_argument("--top", type=int, default=16)
    parser.add_argument("--fmi", type=int, choices=(2, 3), default=2)
    args = parser.parse_args(argv)
    system = load(args.config, fmi=args.fmi, stop=args.stop)
    warm = load(args.config, fmi=args.fmi, stop=0.1)
    simulate(warm, in_process=args.in_process)  # warm: imports, FMUs
    profiler = cProfile.Profile()
    profiler.enable()
    simulate(system, in_process=args.in_process)
    profiler.disable()
    out = io.StringIO()
    stats = pstats.Stats(profiler, stream=out)
    stats.sort_stats("tottime").print_stats(args.top)
    text = re.sub(r"/\S*/resources/qt_[a-z]+_[0-9a-f]+_src/", "<fmu>/", out.getvalue())
    text = text.replace(str(Path(__file__).resolve().parent.parent) + "/", "")
    print(text[text.find("ncalls") :].rstrip())
    steps: collections.Counter = collections.Counter()
    for (file, _line, function), (_cc, _nc, _tt, cumulative, _callers) in stats.stats.items():
        if function == "step" and "/fmus/" in file and not file.endswith("model.py"):
            steps[file.rsplit("/", 1)[-1]] += cumulative
    print("models' step, cumulative [s]:", {k: round(v, 3) for k, v in steps.most_common()})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
