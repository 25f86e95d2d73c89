"""Every FMU is self-contained: it runs in a fresh virtual environment that has only fmpy,
numpy and filterpy (not quadtrack, not pythonfmu). Slow (creates a venv, pip-installs from
PyPI): ``python -m pytest -m slow tests/test_fresh_venv.py``."""

import subprocess
import sys
import textwrap

import pytest

from fmus import MODELS

pytestmark = pytest.mark.slow

SCRIPT = textwrap.dedent(
    """
    import sys

    import numpy as np
    from fmpy import read_model_description, simulate_fmu

    for absent in ("orchestrator", "fmus", "pythonfmu"):  # only fmpy, numpy, filterpy here
        try:
            __import__(absent)
        except ImportError:
            continue
        raise SystemExit(f"{absent} is importable in the fresh venv")
    path = sys.argv[1]
    d = read_model_description(path)
    outputs = [v.name for v in d.modelVariables if v.causality == "output"]
    start = {"flow_method": 1} if d.modelName == "VisionEstimator" else {}  # filterpy
    r = simulate_fmu(path, stop_time=0.2, output_interval=0.001, output=outputs,
                     start_values=start)
    assert len(r) == 201, len(r)
    for name in outputs:
        assert np.all(np.isfinite(r[name].astype(float))), name
    print("ok", d.modelName)
    """
)


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    folder = tmp_path_factory.mktemp("venv")
    subprocess.run([sys.executable, "-m", "venv", str(folder)], check=True)
    python = folder / "bin" / "python"
    done = subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "fmpy", "numpy", "filterpy"],
        capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    if done.returncode != 0:
        pytest.skip(f"pip install in a fresh venv failed (no PyPI?): {done.stderr[-300:]}")
    (folder / "run_fmu.py").write_text(SCRIPT)
    return python, folder / "run_fmu.py"


@pytest.mark.parametrize("model", sorted(MODELS))
def test_fmu_runs_in_a_fresh_venv_with_only_fmpy_numpy_filterpy(venv, fmu, model, tmp_path):
    python, script = venv
    done = subprocess.run(
        [str(python), str(script), str(fmu(model))],
        capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 0 and f"ok {model}" in done.stdout, done.stderr[-2000:]
