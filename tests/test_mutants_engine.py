"""The master's pulls where the other tests leave a one-line error unseen (tools/mutation.py):
a scaled connection (y = factor x + offset) pulled by :meth:`Node.pull` (the initialization's
pull) and by each algorithm's inline pull, and detach / attach of plain and scaled pulls, on
in-process nodes with the values worked out by hand."""

from __future__ import annotations

import pytest

from orchestrator.engine.algorithm import GaussSeidel, Jacobi
from orchestrator.engine.node import Node
from orchestrator.fmi.protocol import Instance
from orchestrator.fmi.versions import FMI2


def node_with_two_inputs() -> tuple[Node, list[float], list[float]]:
    node = Node("n", Instance("n", FMI2), 1, 1.0, lambda t, h: 0)
    inputs, outputs = [0.0, 0.0], [3.0, -2.0]
    node.connect(inputs, 0, outputs, 0)  # plain
    node.connect(inputs, 1, outputs, 1, factor=2.5, offset=-1.0)  # scaled
    return node, inputs, outputs


def test_pull_writes_plain_and_scaled_inputs():
    node, inputs, _outputs = node_with_two_inputs()
    node.pull()
    assert inputs == [3.0, 2.5 * -2.0 - 1.0]
    assert len(node.pulls) == 1 and len(node.scaled) == 1  # factor 1, offset 0: plain


@pytest.mark.parametrize("factor, offset", [(1.0, 0.5), (0.5, 0.0)])
def test_a_connection_scaled_only_in_part_is_scaled(factor, offset):
    node = Node("n", Instance("n", FMI2), 1, 1.0, lambda t, h: 0)
    inputs, outputs = [0.0], [4.0]
    node.connect(inputs, 0, outputs, 0, factor=factor, offset=offset)
    node.pull()
    assert inputs == [4.0 * factor + offset]


def test_detach_stops_both_pulls_and_attach_restores_them():
    node, inputs, outputs = node_with_two_inputs()
    revision = node.revision
    plain = node.detach(inputs, 0)
    scaled = node.detach(inputs, 1)
    assert node.revision == revision + 2
    assert (len(plain[0]), len(plain[1]), len(scaled[0]), len(scaled[1])) == (1, 0, 0, 1)
    node.pull()
    assert inputs == [0.0, 0.0]  # nothing pulled any more
    node.attach(plain)
    node.attach(scaled)
    assert node.revision == revision + 4
    node.pull()
    assert inputs == [3.0, -6.0]


class Batch:
    def __init__(self, function, values, call=None):
        self.function, self.values, self._call = function, values, call

    def call(self):
        if self._call is not None:
            self._call(self.values)
        return 0


@pytest.mark.parametrize("algorithm, delay", [(GaussSeidel, 0), (Jacobi, 1)])
def test_each_algorithm_pulls_a_scaled_connection(algorithm, delay):
    """a counts its steps (y = k after k steps); b's input is 2.5 y - 1, its output that input."""
    count = {"y": 0.0}

    def step_a(t, h):
        count["y"] += 1.0
        return 0

    a = Node("a", Instance("a", FMI2), 1, 1.0, step_a)
    a.add_get(Batch("fmi2GetReal", [0.0], lambda v: v.__setitem__(0, count["y"])), ["y"],
              hot=True, checked=True)  # fmt: skip
    b = Node("b", Instance("b", FMI2), 1, 1.0, lambda t, h: 0)
    received = {"u": 0.0}
    inputs = Batch("fmi2SetReal", [0.0], lambda v: received.__setitem__("u", v[0]))
    b.add_set(inputs)
    b.add_get(Batch("fmi2GetReal", [0.0], lambda v: v.__setitem__(0, received["u"])), ["y"],
              hot=True, checked=True)  # fmt: skip
    b.connect(inputs.values, 0, a.gets[0].values, 0, factor=2.5, offset=-1.0)
    master = algorithm([a, b], 0.0, 1.0, 6)
    seen = []
    for k in range(6):
        master.step(k)
        seen.append(b.gets[0].values[0])
    assert seen == [2.5 * max(0, k + 1 - delay) - 1.0 for k in range(6)]


@pytest.mark.parametrize("kind, expected", [
    ("Integer", True), ("Enumeration", True), ("Boolean", True), ("Int8", True),
    ("UInt64", True), ("Real", False), ("Float64", False), ("Float32", False),
])  # fmt: skip
def test_discrete_batches_are_the_integer_enumeration_and_boolean_kinds(kind, expected):
    from types import SimpleNamespace

    from orchestrator.engine.node import discrete

    assert discrete(SimpleNamespace(kind=kind, function="fmi3GetFloat64")) is expected


@pytest.mark.parametrize("function, expected", [
    ("fmi2GetInteger", True), ("fmi2SetBoolean", True), ("fmi2GetReal", False),
])  # fmt: skip
def test_a_batch_without_a_kind_is_discrete_by_its_functions_name(function, expected):
    from types import SimpleNamespace

    from orchestrator.engine.node import discrete

    assert discrete(SimpleNamespace(function=function)) is expected


def _float_batch(kind, *values, status=0):
    import ctypes
    from types import SimpleNamespace

    c_type = ctypes.c_float if kind == "Float32" else ctypes.c_double
    return SimpleNamespace(kind=kind, values=(c_type * len(values))(*values),
                           function=f"fmi3Get{kind}", call=lambda: status)  # fmt: skip


def test_float32_outputs_hot_and_recorded_only_are_checked_finite_by_name():
    from orchestrator.errors import OutputError

    node = Node("n", Instance("n", FMI2), 1, 1.0, lambda t, h: 0)
    hot, cold = _float_batch("Float32", 1.0, 2.0), _float_batch("Float32", 3.0, 4.0)
    node.add_get(hot, ["a", "b"], checked=True)  # hot by default
    node.add_get(cold, ["c", "d"], hot=False, checked=True)
    assert node.gets == [hot] and node.cold == [cold]
    node.check_floats(0.5)
    node.read_cold(0.5)  # every value finite: nothing raised
    hot.values[1] = float("inf")
    message = r"^component n: output b is inf after init \(at t = 1.5 s\)$"
    with pytest.raises(OutputError, match=message) as error:
        node.check_floats(1.5, when="after init")
    assert error.value.variable == "b"
    hot.values[1] = 2.0
    cold.values[1] = float("nan")
    node.fresh = True
    with pytest.raises(OutputError, match=r"^component n: output d is nan \(at t = 2 s\)$"):
        node.read_cold(2.0)
    assert node.fresh is False


def test_recorded_only_gets_report_a_discard_or_worse_and_a_nan_by_name():
    from types import SimpleNamespace

    from orchestrator.errors import OutputError

    checked = []
    slave = SimpleNamespace(name="n", fmi=FMI2, check=lambda *args: checked.append(args))
    node = Node("n", slave, 1, 1.0, lambda t, h: 0)
    warning, discard = _float_batch("Real", 1.0, status=1), _float_batch("Real", 2.0, status=2)
    node.add_get(warning, ["w"], hot=False)
    node.add_get(discard, ["x"], hot=False, checked=True)
    node.read_cold(3.0)
    assert checked == [("fmi3GetReal", 2, 3.0)]  # a warning (1) is not a failure
    discard.values[0] = float("-inf")
    node.fresh = True
    with pytest.raises(OutputError, match=r"^component n: output x is -inf \(at t = 4 s\)$"):
        node.read_cold(4.0)


def test_detaching_one_plain_pull_keeps_the_others():
    node = Node("n", Instance("n", FMI2), 1, 1.0, lambda t, h: 0)
    inputs, outputs = [0.0, 0.0], [3.0, -2.0]
    node.connect(inputs, 0, outputs, 0)
    node.connect(inputs, 1, outputs, 1)
    node.detach(inputs, 0)
    node.pull()
    assert inputs == [0.0, -2.0]
