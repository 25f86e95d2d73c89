"""The in-process runner (pure models, no FMI) against the FMI master: a second method.

The FMUs run the same model code and values cross FMI as C doubles, so the two must agree to
the last bit on the same config, including noise, multi-rate and the loop broken the same way.
"""

import numpy as np
import pytest

from orchestrator.errors import ConfigError
from orchestrator.inprocess import run_inprocess
from orchestrator.run import run


@pytest.mark.parametrize("config", ["configs/paper.yaml", "configs/paper_multirate.yaml"])
def test_inprocess_equals_the_fmi_master(config):
    fmi = run(config, stop=1.5)
    plain = run_inprocess(config, stop=1.5)
    assert fmi.dtype.names == plain.dtype.names
    different = [n for n in fmi.dtype.names if not np.array_equal(fmi[n], plain[n])]
    assert different == []


def test_inprocess_refuses_what_it_cannot_do():
    with pytest.raises(ConfigError, match="gauss-seidel"):
        run_inprocess("configs/paper.yaml", stop=0.01, algorithm="jacobi")
