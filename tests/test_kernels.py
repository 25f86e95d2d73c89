"""The compiled kernels (fmus.kernels): one source, the same bits compiled and as Python.

A kernel compiled with mypyc (-O2 -ffp-contract=off) must give the results of the Python
source to the last bit; the tests that need the compiled extension are skipped where no C
compiler (or no mypyc) is installed.
"""

import math
import os
import random
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from estimators import geometry as kinematics
from fmus.fmi.build import compile_kernel, compiler_stamp, fmu_path
from fmus.kernels import plant, smc

ROOT = Path(__file__).resolve().parent.parent
needs_compiler = pytest.mark.skipif(
    compiler_stamp() is None or os.environ.get("QUADTRACK_KERNELS") == "pure",
    reason="no C compiler or no mypyc here: the kernels run as Python",
)


def test_the_kernels_copies_of_the_kinematics_agree_to_the_last_bit():
    rng = random.Random(3)
    for _ in range(2000):
        phi, theta, psi = (rng.uniform(-3.2, 3.2) for _ in range(3))
        p, q, r = (rng.uniform(-20, 20) for _ in range(3))
        assert plant.thrust_direction(phi, theta, psi) == kinematics.thrust_direction(
            phi, theta, psi
        )
        assert plant.euler_rates(phi, theta, p, q, r) == kinematics.euler_rates(phi, theta, p, q, r)
        a = rng.uniform(-50, 50)
        assert smc.wrap_angle(a) == kinematics.wrap_angle(a)


@needs_compiler
def test_a_compiled_kernel_is_cached_and_bundled_beside_its_source():
    first = compile_kernel("plant")
    assert first is not None and first.name.startswith("plant.")
    stamp = first.stat().st_mtime_ns
    assert compile_kernel("plant") == first and first.stat().st_mtime_ns == stamp  # cached
    with zipfile.ZipFile(fmu_path("Quadrotor")) as archive:
        names = archive.namelist()
    assert any(n.endswith(f"/fmus/kernels/{first.name}") for n in names)
    assert any(n.endswith("/fmus/kernels/plant.py") for n in names)  # the fallback


_RUN = """
import hashlib, sys
from quadtrack import project
from fmus.kernels import plant, smc
system = project.load(sys.argv[1], stop=5.0)
result, info = project.simulate(system, out=sys.argv[2], in_process=sys.argv[3] == "1")
print(plant.COMPILED, smc.COMPILED)
"""


def _run(config, out, in_process, pure):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if pure:
        env["QUADTRACK_KERNELS"] = "pure"
    done = subprocess.run(
        [sys.executable, "-c", _RUN, config, str(out), "1" if in_process else "0"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    return (out / "result.csv").read_bytes(), done.stdout.split()


@needs_compiler
@pytest.mark.parametrize("config", ["configs/paper.yaml", "configs/paper_multirate.yaml"])
def test_compiled_and_pure_give_the_same_result_csv_bytes(config, tmp_path):
    """5 s of the mission: the compiled FMUs, the compiled kernels in process and the pure
    Python kernels in process write the same result.csv, byte for byte."""
    fmus, _ = _run(config, tmp_path / "fmu", in_process=False, pure=False)
    compiled, flags = _run(config, tmp_path / "compiled", in_process=True, pure=False)
    pure, pure_flags = _run(config, tmp_path / "pure", in_process=True, pure=True)
    assert flags == ["True", "True"] and pure_flags == ["False", "False"]
    assert fmus == compiled == pure


def test_the_models_name_their_kernels():
    from fmus.controller import SlidingModeControllerModel
    from fmus.quadrotor import QuadrotorModel

    assert QuadrotorModel.KERNELS == (plant,) and SlidingModeControllerModel.KERNELS == (smc,)
    assert isinstance(plant.COMPILED, bool) and isinstance(smc.COMPILED, bool)
    from fmus.kernels import describe

    assert describe(QuadrotorModel) in ("kernels: plant compiled (mypyc)", "kernels: plant Python")
    assert math.isfinite(plant.wrenches(1.0, 2.0, 3.0, 4.0, 1.0, 1.0, 1.0)[0])
