"""The compiled kernels (fmus.kernels): one source, the same bits compiled and as Python.

A kernel compiled with mypyc (-O2 -ffp-contract=off) must give the results of the Python
source to the last bit; the tests that need the compiled extension are skipped where no C
compiler (or no mypyc) is installed.
"""

import importlib.util
import math
import os
import random
import struct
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


def _source(name: str):
    """The kernel ``name`` as Python from its source file, whether or not the package's
    ``plant``/``smc`` is the compiled extension."""
    path = ROOT / "fmus" / "kernels" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"_kernel_source_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert not module.COMPILED
    return module


def _bits(values) -> tuple:
    """The bit patterns of floats (NaN, infinities and signed zeros compared exactly)."""
    return tuple(struct.pack("<d", v) for v in values)


#: inputs where the arithmetic is special: zeros of both signs, quarter turns, the wrap
#: points, huge, tiny and subnormal values, NaN (math.cos refuses infinities)
SPECIAL = (0.0, -0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi, 2 * math.pi, 1e-300,
           -5e-324, 1e6, -1e15, math.nan)  # fmt: skip


def _angles(rng: random.Random, count: int):
    """``count`` random (phi, theta, psi, p, q, r, a), then every special angle in each slot."""
    for _ in range(count):
        yield (*(rng.uniform(-3.2, 3.2) for _ in range(3)), *(rng.uniform(-20, 20) for _ in
               range(3)), rng.uniform(-50, 50))  # fmt: skip
    for special in SPECIAL:
        for slot in range(7):
            values = [0.3, -0.2, 1.1, 2.0, -1.5, 0.4, 7.0]
            values[slot] = special
            yield tuple(values)


@pytest.mark.parametrize("build", ["loaded", "source"])
def test_the_kernels_copies_of_the_kinematics_agree_to_the_last_bit(build):
    """The kernels' copies of eq (5)/(7), eq (8), the angle wrapping and R^T (the
    accelerometer's rotation) against the one source, :mod:`estimators.geometry`, over many
    random and every special input: the kernels as loaded (the compiled extension where one
    is built) and as Python from their source files."""
    kernel_plant, kernel_smc = (plant, smc) if build == "loaded" else map(_source, ("plant", "smc"))
    rng = random.Random(3)
    c = (1.0, 1.0, 1.0, 1.0, 0.0, 0.3, 0.4, 0.5, 0.0, 0.0, 0.0, 9.81)
    for phi, theta, psi, p, q, r, a in _angles(rng, 20000):
        assert _bits(kernel_plant.thrust_direction(phi, theta, psi)) == _bits(
            kinematics.thrust_direction(phi, theta, psi)
        )
        assert _bits(kernel_plant.euler_rates(phi, theta, p, q, r)) == _bits(
            kinematics.euler_rates(phi, theta, p, q, r)
        )
        assert _bits([kernel_smc.wrap_angle(a)]) == _bits([kinematics.wrap_angle(a)])
        # the accelerometer's R^T f: the drag on the velocity relative to the wind (p, q, r
        # as the velocity, the wind (0.1 a, -0.2 a, 0.3)) and a disturbance (no thrust)
        state = (0.0, 0.0, 1.0, p, q, r, phi, theta, psi, 0.0, 0.0, 0.0)
        dist = (a, -a, 0.5 * a, 0.0, 0.0, 0.0, 0.1 * a, -0.2 * a, 0.3)
        force = ((-0.3 * (p - 0.1 * a) + a) / 1.0, (-0.4 * (q - -0.2 * a) + -a) / 1.0,
                 (-0.5 * (r - 0.3) + 0.5 * a) / 1.0)  # fmt: skip
        expected = kinematics.apply_transpose(kinematics.rotation_zyx(phi, theta, psi), force)
        got = kernel_plant.specific_force(state, 0.0, c, dist, False)
        # (+ U1 / m: the thrust along z_body, 0 here)
        assert _bits(got) == _bits((*expected[:2], expected[2] + 0.0))


def test_the_kernels_keep_their_copies_because_an_import_costs_a_compiled_kernel_five_fold():
    """Why the copies stay (benchmarks/bench_kernel_import.py measures it): a compiled
    module calls a function of another, uncompiled module through Python. The copies are
    the kernels' own functions, called natively."""
    source = (ROOT / "fmus" / "kernels" / "plant.py").read_text()
    assert "def thrust_direction(" in source and "def euler_rates(" in source
    assert "estimators" not in "".join(
        line for line in source.splitlines() if line.startswith(("import", "from"))
    )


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
import sys
from quadtrack import project
from fmus.kernels import plant, smc
config, out, stop, modes = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4:]
for mode in modes:  # "fmu" (through the FMUs) or "inproc" (the models in this process)
    system = project.load(config, stop=stop)
    project.simulate(system, out=f"{out}/{mode}", in_process=mode == "inproc")
print(plant.COMPILED, smc.COMPILED)
"""


def _run(config, out, modes, pure, stop=5.0):
    """``{mode: result.csv bytes}`` of one process running ``config`` in each of ``modes``,
    and what it printed (whether its plant and smc kernels were compiled)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if pure:
        env["QUADTRACK_KERNELS"] = "pure"
    done = subprocess.run(
        [sys.executable, "-c", _RUN, config, str(out), str(stop), *modes],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    return {mode: (out / mode / "result.csv").read_bytes() for mode in modes}, done.stdout.split()


@needs_compiler
@pytest.mark.parametrize("config, stop", [("configs/paper.yaml", 5.0),
                                          ("configs/paper_multirate.yaml", 5.0),
                                          ("configs/paper_rendered.yaml", 2.0)])  # fmt: skip
def test_compiled_and_pure_give_the_same_result_csv_bytes(config, stop, tmp_path):
    """A few seconds of the mission: the compiled FMUs, the compiled kernels in process and
    the pure Python kernels in process write the same result.csv, byte for byte (full runs:
    ``benchmarks/check_identity.py``). The two compiled runs share a process (one start and
    import fewer); the pure one needs its own (a kernel is imported once per process)."""
    compiled, flags = _run(config, tmp_path / "compiled", ["fmu", "inproc"], False, stop)
    pure, pure_flags = _run(config, tmp_path / "pure", ["inproc"], True, stop)
    assert flags == ["True", "True"] and pure_flags == ["False", "False"]
    assert compiled["fmu"] == compiled["inproc"] == pure["inproc"]


def test_the_models_name_their_kernels():
    from fmus.controller import SlidingModeControllerModel
    from fmus.quadrotor import QuadrotorModel

    assert QuadrotorModel.KERNELS == (plant,) and SlidingModeControllerModel.KERNELS == (smc,)
    assert isinstance(plant.COMPILED, bool) and isinstance(smc.COMPILED, bool)
    from fmus.kernels import describe

    assert describe(QuadrotorModel) in ("kernels: plant compiled (mypyc)", "kernels: plant Python")
    assert math.isfinite(plant.wrenches(1.0, 2.0, 3.0, 4.0, 1.0, 1.0, 1.0)[0])
