"""The master algorithms on fake in-process slaves (no FMU): libcosim's way of testing them."""

from __future__ import annotations

import pytest

from orchestrator.engine.algorithm import GaussSeidel, Jacobi, gauss_seidel_order
from orchestrator.engine.node import Node
from orchestrator.errors import OutputError, SlaveError
from orchestrator.fmi.protocol import ERROR, Instance
from orchestrator.fmi.versions import FMI2, FMI3


class FakeBatch:
    def __init__(self, function, n, call=None):
        self.function = function
        self.values = [0.0] * n
        self._call = call

    def call(self):
        if self._call is not None:
            self._call(self.values)
        return 0


class FakeSlave(Instance):
    """The failure protocol of a real slave, with one logged error."""

    def __init__(self, name, fmi=FMI2):
        super().__init__(name, fmi)
        self.messages.append((ERROR, "fake failure"))


def counter(name, multiple=1, step=1.0, fail_at=None, fmi=FMI2):
    """y = number of base steps covered so far (steps of ``multiple``); records step times."""
    state = {"y": 0.0, "times": []}

    def do_step(t, h):
        state["times"].append(t)
        if fail_at is not None and t >= fail_at:
            return 3
        state["y"] += h / step
        return 0

    node = Node(name, FakeSlave(name, fmi), multiple, step, do_step)
    get = FakeBatch(fmi.accessor(False, "Real"), 1, lambda v: v.__setitem__(0, state["y"]))
    node.add_get(get, ["y"], hot=True, checked=True)
    return node, state


def follower(name, source: Node):
    """y = u (direct feedthrough), u pulled from ``source``'s y."""
    state = {"u": 0.0}
    node = Node(name, FakeSlave(name), 1, 1.0, lambda t, h: 0)
    inputs = FakeBatch("fmi2SetReal", 1, lambda v: state.__setitem__("u", v[0]))
    node.add_set(inputs)
    get = FakeBatch("fmi2GetReal", 1, lambda v: v.__setitem__(0, state["u"]))
    node.add_get(get, ["y"], hot=True, checked=True)
    node.connect(inputs.values, 0, source.gets[0].values, 0)
    return node


@pytest.mark.parametrize("algorithm, delay", [(GaussSeidel, 0), (Jacobi, 1)])
def test_one_step_difference(algorithm, delay):
    a, _ = counter("a")
    b = follower("b", a)
    master = algorithm([a, b], 0.0, 1.0, 10)
    seen = []
    for k in range(10):
        master.step(k)
        seen.append(b.gets[0].values[0])
    assert seen == [float(max(0, k + 1 - delay)) for k in range(10)]


def test_chain_of_three_jacobi_delays_by_two_steps():
    a, _ = counter("a")
    b = follower("b", a)
    c = follower("c", b)
    master = Jacobi([a, b, c], 0.0, 1.0, 5)
    out = []
    for k in range(5):
        master.step(k)
        out.append(c.gets[0].values[0])
    assert out == [0.0, 0.0, 1.0, 2.0, 3.0]


def test_multi_rate_holds_between_steps():
    slow, state = counter("slow", multiple=4)
    fast = follower("fast", slow)
    master = GaussSeidel([slow, fast], 0.0, 1.0, 12)
    seen = []
    for k in range(12):
        master.step(k)
        seen.append(fast.gets[0].values[0])
    assert state["times"] == [0.0, 4.0, 8.0]
    assert seen == [4.0] * 4 + [8.0] * 4 + [12.0] * 4


def test_no_step_past_the_stop_time():
    slow, state = counter("slow", multiple=4)
    master = GaussSeidel([slow], 0.0, 1.0, 10)
    for k in range(10):
        master.step(k)
    assert state["times"] == [0.0, 4.0]  # a step at 8 would end at 12 > 10


def test_million_integer_ticks_land_exactly_on_the_stop_time():
    step, n, start = 1e-3, 1_000_000, 0.1
    node, state = counter("a", step=step)
    master = GaussSeidel([node], start, step, n)
    run = master.step
    for k in range(n):
        run(k)
    assert len(state["times"]) == n
    assert state["times"][-1] + step == pytest.approx(start + n * step, abs=0)
    assert start + n * step == 1000.1  # the stop time, exactly
    drifting = start
    for _ in range(n):
        drifting += step
    assert drifting != 1000.1  # what accumulating floats (time += step) would give


@pytest.mark.parametrize("fmi", [FMI2, FMI3], ids=["fmi2", "fmi3"])
def test_failure_status_names_component_its_version_s_function_and_time(fmi):
    node, _ = counter("a", fail_at=3.0, fmi=fmi)
    master = GaussSeidel([node], 0.0, 1.0, 10)
    with pytest.raises(
        SlaveError,
        match=rf"component a: {fmi.prefix}DoStep returned error: fake "
        r"failure \(at t = 3 s\)",
    ):
        for k in range(10):
            master.step(k)
    assert master.current is node  # the node being stepped: named when a step hangs


def test_nan_output_is_caught():
    node, state = counter("a")
    master = Jacobi([node], 0.0, 1.0, 10)
    master.step(0)
    state["y"] = float("inf")
    with pytest.raises(OutputError, match=r"component a: output y is inf \(at t = 2 s\)"):
        master.step(1)


def test_order_sources_first_and_cycles_broken_at_the_first_declared():
    order, delayed = gauss_seidel_order(["c", "b", "a"], [("a", "b"), ("b", "c")])
    assert order == ["a", "b", "c"] and not delayed
    names = ["plant", "camera", "estimator", "controller", "target"]
    edges = [
        ("plant", "camera"),
        ("target", "camera"),
        ("camera", "estimator"),
        ("estimator", "controller"),
        ("plant", "controller"),
        ("controller", "plant"),
    ]
    order, delayed = gauss_seidel_order(names, edges)
    assert delayed == {("controller", "plant")}
    assert order.index("plant") < order.index("camera") < order.index("estimator")
    assert order.index("estimator") < order.index("controller")
    assert order.index("target") < order.index("camera")


def test_an_integer_or_boolean_set_is_made_only_when_a_value_changed():
    source, state = counter("a")
    made = []
    node = Node("b", FakeSlave("b"), 1, 1.0, lambda t, h: 0)
    flags = FakeBatch("fmi2SetBoolean", 1, lambda v: made.append(list(v)))
    reals = FakeBatch("fmi2SetReal", 1, lambda v: made.append("real"))
    node.add_set(reals)
    node.add_set(flags)
    node.connect(flags.values, 0, source.gets[0].values, 0)
    master = GaussSeidel([source, node], 0.0, 1.0, 10)
    for k in range(4):  # the source counts 1, 2, 3, 4: the flag's value changes every step
        master.step(k)
    assert made.count("real") == 4 and len(made) == 8
    state["y"], made[:] = 5.0, []
    source.gets = []  # the source's output stays 4.0: no set of the flag
    for k in range(4, 7):
        master.step(k)
    assert made == ["real"] * 3


def test_cold_gets_are_read_once_per_row_and_only_after_a_step():
    from orchestrator.engine.node import read_cold

    node, state = counter("a", multiple=2)
    reads = []
    cold = FakeBatch("fmi2GetReal", 1, lambda v: reads.append(state["y"]) or v.__setitem__(0, 1.0))
    node.add_get(cold, ["z"], hot=False, checked=True)
    master = GaussSeidel([node], 0.0, 1.0, 10)
    read_cold([node], 0.0)  # the first row: read
    for k in range(4):
        master.step(k)
        read_cold([node], k + 1.0)  # a row every tick; the node steps every second tick
    assert reads == [0.0, 2.0, 4.0]
    cold._call = lambda v: v.__setitem__(0, float("nan"))
    master.step(4)
    with pytest.raises(OutputError, match=r"component a: output z is nan \(at t = 5 s\)"):
        read_cold([node], 5.0)
