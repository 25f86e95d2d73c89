"""The in-process slaves (pure models, no FMI) against the FMUs: a second method.

One execution runs both kinds of slave. The FMUs run the same model code and values cross FMI
as C doubles, so the two must agree to the last bit on the same config, including noise,
multi-rate, Jacobi and events.
"""

import numpy as np
import pytest

from quadtrack import load, run, simulate


@pytest.mark.parametrize(
    "config, extra",
    [
        ("configs/paper.yaml", {}),
        ("configs/paper_multirate.yaml", {}),
        ("configs/paper.yaml", {"algorithm": "jacobi"}),
    ],
)
def test_in_process_equals_the_fmus(config, extra):
    fmi = run(config, stop=1.5, **extra)
    plain = run(config, stop=1.5, in_process=True, **extra)
    assert fmi.dtype.names == plain.dtype.names
    different = [n for n in fmi.dtype.names if not np.array_equal(fmi[n], plain[n])]
    assert different == []


def test_in_process_applies_events_like_the_fmus():
    events = [{"at": 0.5, "until": 1.0, "set": {"controller.psi_d": 0.3}}]
    system = load({"extends": "configs/paper.yaml", "events": events}, stop=1.5)
    fmi, _ = simulate(system)
    plain, info = simulate(system, in_process=True)
    assert info["status"] == "completed"
    assert all(np.array_equal(fmi[n], plain[n]) for n in fmi.dtype.names)
    assert np.ptp(plain["controller.U4"]) > 0  # the yaw event acted
