"""Shared fixtures: the project's FMUs (built on demand, content-hash cached, into
build/fmus) and the master's small test FMUs (tests/fmu_sources, built once per session)."""

import os

import pytest
from hypothesis import settings

from fmus.fmi.build import fmu_path
from tests.helpers.master_fmus import build_test_fmus

# CI replays the same examples every run (a found failure stays found, and nothing flakes);
# locally hypothesis explores new ones.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture(scope="session")
def fmu():
    """``fmu("Quadrotor")`` -> path of the up-to-date built FMU."""
    return fmu_path


@pytest.fixture(scope="session")
def test_fmus():
    """The master's test FMUs by name: QttIntegrator, QttGain, QttFaulty, QttFaults, CGain,
    CEnum (tests/helpers/master_fmus.py)."""
    return build_test_fmus()
