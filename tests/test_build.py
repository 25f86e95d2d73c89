"""Tests of fmus.fmi.build (what each FMU bundles, the content hash) and fmus.model_class."""

from __future__ import annotations

import shutil
import threading
import zipfile

import pytest

import fmus
from fmus.fmi.build import PROJECT_ROOT, build_fmu, bundled_files, fmu_path, source_hash


def _relative(model: str) -> set[str]:
    return {p.relative_to(PROJECT_ROOT).as_posix() for p in bundled_files(model)}


def _bundled_in_fmu(model: str) -> set[str]:
    """Paths of the bundled sources inside the built FMU, relative to the private package."""
    with zipfile.ZipFile(fmu_path(model)) as archive:
        names = archive.namelist()
    out = set()
    for name in names:
        parts = name.split("/")
        if len(parts) > 2 and parts[0] == "resources" and parts[1].endswith("_src"):
            out.add("/".join(parts[2:]))
    return {n for n in out if n.endswith(".py") and "/" in n}


def test_quadrotor_fmu_bundles_no_estimators():
    inside = _bundled_in_fmu("Quadrotor")
    assert inside == _relative("Quadrotor")
    assert not any(p.startswith("estimators/") for p in inside)
    assert "fmus/fmi/build.py" not in inside


def test_vision_estimator_fmu_bundles_estimators():
    inside = _bundled_in_fmu("VisionEstimator")
    assert inside == _relative("VisionEstimator")
    assert {
        "estimators/__init__.py",
        "estimators/vision/__init__.py",
        "estimators/vision/equations.py",
        "estimators/vision/optic_flow.py",
    } <= inside
    assert "fmus/quadrotor.py" not in inside


@pytest.mark.parametrize("model", sorted(fmus.MODELS))
def test_every_fmu_bundles_its_model_the_adapter_and_package_inits(model):
    module = fmus.MODELS[model].split(":")[0]
    files = _relative(model)
    assert {
        f"fmus/{module}.py",
        "fmus/fmi/fmi2.py",
        "fmus/fmi/__init__.py",
        "fmus/model.py",
        "fmus/__init__.py",
    } <= files
    if any(p.startswith("estimators/") for p in files):
        assert "estimators/__init__.py" in files


def test_hash_covers_exactly_the_bundled_files(tmp_path, monkeypatch):
    """Editing estimators/ changes the VisionEstimator's hash and not the Quadrotor's."""
    import fmus.fmi.build as build

    for package in build.BUNDLED_PACKAGES:
        shutil.copytree(PROJECT_ROOT / package, tmp_path / package)
    monkeypatch.setattr(build, "PROJECT_ROOT", tmp_path)
    before = {m: source_hash(m) for m in ("Quadrotor", "VisionEstimator")}
    with open(tmp_path / "estimators" / "vision" / "equations.py", "a") as f:
        f.write("# edited\n")
    assert source_hash("Quadrotor") == before["Quadrotor"]
    assert source_hash("VisionEstimator") != before["VisionEstimator"]
    with open(tmp_path / "fmus" / "kernels" / "plant.py", "a") as f:  # the plant's kernel
        f.write("# edited\n")
    assert source_hash("Quadrotor") != before["Quadrotor"]


def test_two_builders_at_once_build_an_fmu_once(tmp_path):
    """Two builders of one FMU at the same moment (two pytest-xdist or Dask workers, two
    commands): the second waits for the first's lock and then finds the FMU up to date,
    instead of building it a second time."""
    start = threading.Barrier(2)
    results = []

    def build():
        start.wait()
        results.append(build_fmu("GroundTarget", tmp_path))

    threads = [threading.Thread(target=build) for _ in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert sorted(result.rebuilt for result in results) == [False, True]
    assert results[0].source_hash == results[1].source_hash == source_hash("GroundTarget")


def test_model_class():
    for name, spec in fmus.MODELS.items():
        cls = fmus.model_class(name)
        assert cls.__name__ == spec.split(":")[1]
        assert cls.VARIABLES
    with pytest.raises(KeyError, match="unknown FMU"):
        fmus.model_class("NoSuchModel")
