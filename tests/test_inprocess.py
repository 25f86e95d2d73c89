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


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_model_s_own_error_reads_the_same_in_process_and_through_fmi(fmi):
    """The in-process slave shares the FMU's failure protocol: the same one line, naming the
    function of the description's FMI version and the model's own message (its ModelError,
    passed as a type by quadtrack.project, not recognised by name)."""
    from orchestrator.errors import SlaveError

    system = load("configs/paper.yaml", ["uav.m=-1"], fmi, stop=0.01)
    messages = []
    for in_process in (False, True):
        with pytest.raises(SlaveError) as error:
            simulate(system, in_process=in_process)
        messages.append(str(error.value))
    assert messages[0] == messages[1]
    assert messages[1].startswith(
        f"component uav: fmi{fmi}ExitInitializationMode returned error: Quadrotor "
        "initialization failed: parameter m = -1"
    ), messages[1]


class Gain:
    """A model of the QttGain test FMU's variables that fails to initialize with ``error``."""

    def __init__(self, error):
        self.k, self.b, self.delay, self.u, self.y = 1.0, 0.0, 0, 0.0, 0.0
        self.error = error

    def initialize(self):
        raise self.error

    def step(self, t, h):
        self.y = self.k * self.u + self.b


class Refused(Exception):
    """The model's own kind of failure."""


@pytest.mark.parametrize(
    "error, detail",
    [(Refused("k must be > 0"), "k must be > 0"), (KeyError("k"), "KeyError: 'k'")],
    ids=["the-model-s-own", "unexpected"],
)
def test_the_model_s_error_types_are_a_typed_parameter(test_fmus, error, detail):
    from orchestrator.errors import SlaveError
    from orchestrator.fmi.archive import unpacked
    from orchestrator.fmi.model_slave import ModelSlave

    description = unpacked(test_fmus["QttGain"])[1]
    slave = ModelSlave("g", Gain(error), description, model_errors=(Refused,))
    slave.instantiate()
    with pytest.raises(SlaveError) as raised:
        slave.exit_initialization()
    assert str(raised.value) == (
        f"component g: fmi2ExitInitializationMode returned error: QttGain initialization "
        f"failed: {detail}"
    )
    assert slave._step(0.0, 0.001) == 2  # every later step refused: discard
