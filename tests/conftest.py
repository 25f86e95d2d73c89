"""Shared test helpers: FMUs are built on demand (content-hash cached) into build/fmus."""

import pytest

from fmus.build import fmu_path


@pytest.fixture(scope="session")
def fmu():
    """``fmu("Quadrotor")`` -> path of the up-to-date built FMU."""
    return fmu_path
