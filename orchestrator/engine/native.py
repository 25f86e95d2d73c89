"""The tick loop compiled: :class:`CompiledLoop` runs the ticks between two due ticks of the
observers and manipulators in C (``orchestrator/engine/_tickloop.c``, built at install),
with the same steps, in the same order, as the Python loop of
:mod:`orchestrator.engine.algorithm`, which stays the fallback.

Per tick and due node (Gauss-Seidel: each node pulls, sets, steps and gets in turn; Jacobi:
every due node pulls, sets and steps, then every one gets): the pulls with their factors and
offsets, the Integer/Boolean sets only when a value changed, the Real sets, the step, the
hot gets and the NaN/inf check of the float gets (Float64 and FMI 3.0's Float32), with the
multi-rate schedule and the end rule (no step ends after the stop time); on recorded ticks
the cold gets with their check (:meth:`CompiledLoop.refresh`) and the copy of the recorded
values into the result's row (:meth:`CompiledLoop.recorder`). An FMU's batches and step are
calls through its C function pointers (:meth:`orchestrator.fmi.slave.Slave.native_step`,
``Batch.native``), not a ctypes call each; an in-process model's batches read and write the
model's attributes directly (``ModelBatch.attributes``) and its step is the model's own
(``ModelSlave.model_calls``); anything else goes through its Python ``call()`` and
``do_step`` in the same loop. The loop returns to Python at every tick an observer or a
manipulator is due, on a non-OK status (then ``slave.check`` raises today's error), on a NaN
(``node.check_finite`` names it), on a signal (``PyErr_CheckSignals`` after every FMU call)
and for the watchdog (its ``start``/``stop`` around every tick). ``result.csv`` is the same
bytes either way (``tests/test_native_loop.py``).

Which loop runs (:func:`choose`): ``simulate(..., loop="python")`` or the environment
variable :data:`ENVIRONMENT` = ``python`` forces the Python loop; otherwise the compiled one
runs where the extension was built and the system has nothing it cannot move (a String
connection or set, an algorithm other than Gauss-Seidel and Jacobi); ``info["loop"]``
(``run.json``) says which ran and why. With the environment variable :data:`PROFILE` = ``1``
the compiled loop also times every node's sets, steps and gets (``info["loop_profile"]``:
what ``benchmarks/bench_mission.py`` splits into master, crossings and models).
"""

from __future__ import annotations

import ctypes
import os

#: The layout of the node specs this module gives the C loop (``LAYOUT`` in _tickloop.c).
LAYOUT = 2

try:
    from . import _tickloop
except ImportError:  # no compiler at install: the Python loop
    _tickloop = None
    # the module's name, not the error's text: that names the package's folder on this machine,
    # and the message goes into run.json
    MISSING = (f"the compiled loop is not built (no {__name__.rpartition('.')[0]}._tickloop: "
               "pip install -e . or python setup.py build_ext --inplace)")  # fmt: skip
else:
    MISSING = ""
    if getattr(_tickloop, "LAYOUT", None) != LAYOUT:  # built from an older source
        _tickloop = None
        MISSING = ("the compiled loop was built from an older source (rebuild it: pip "
                   "install -e . or python setup.py build_ext --inplace)")  # fmt: skip

#: ``python`` forces the Python loop everywhere (every test passes either way).
ENVIRONMENT = "COSIM_LOOP"
#: ``1``: the compiled loop times each node's sets, steps and gets (``info["loop_profile"]``).
PROFILE = "COSIM_LOOP_PROFILE"
#: What each loop is called in ``info["loop"]``.
COMPILED, PYTHON = "compiled", "python"
#: The element types the C loop moves: ctypes type code -> (signed, size) -> code of the C enum.
_FLOAT = {("d", 8): 0, ("f", 4): 1}
_INTEGER = {(True, 1): 2, (False, 1): 3, (True, 2): 4, (False, 2): 5, (True, 4): 6,
            (False, 4): 7, (True, 8): 8, (False, 8): 9}  # fmt: skip
_BOOL = 10
_VIA = {"python": 0, "attributes": 1, "2": 2, "3": 3, "model": 4}


class Unsupported(Exception):
    """What the C loop cannot move (said in ``info["loop"]``; the Python loop runs)."""


def code(values) -> int:
    """The C type code of the elements of a ctypes array ``values``."""
    if not isinstance(values, ctypes.Array):
        raise Unsupported(f"values in a {type(values).__name__}, not a ctypes array")
    ctype = values._type_
    char, size = getattr(ctype, "_type_", "?"), ctypes.sizeof(ctype)
    if ctype is ctypes.c_bool:
        return _BOOL
    if (char, size) in _FLOAT:
        return _FLOAT[char, size]
    if isinstance(char, str) and char in "bBhHiIlLqQ":
        return _INTEGER[char.islower(), size]
    raise Unsupported(f"values of C type {ctype.__name__}")


def element(values, i: int) -> int:
    """The address of ``values[i]``."""
    return ctypes.addressof(values) + i * ctypes.sizeof(values._type_)


def _pulls(node) -> list[tuple]:
    out = [(element(t, i), code(t), element(s, j), code(s), False, 1.0, 0.0)
           for t, i, s, j in node.pulls]  # fmt: skip
    out += [(element(t, i), code(t), element(s, j), code(s), True, float(f), float(o))
            for t, i, s, j, f, o in node.scaled]  # fmt: skip
    return out


def _batch(batch, setter: bool, discrete: bool) -> tuple:
    values = batch.values
    kind, nbytes = code(values), ctypes.sizeof(values)
    native = getattr(batch, "native", None)
    attributes = getattr(batch, "attributes", None)
    fn = component = vr = None
    dictionary, names, to_bool = None, (), False
    if native is not None:
        via, fn, component = native
        vr = ctypes.addressof(batch.vr)
    elif attributes is not None:
        via = "attributes"
        dictionary, names, to_bool = attributes
    else:
        via = "python"
    return (_VIA[via], setter, kind, fn, component, vr, batch.n, ctypes.addressof(values),
            nbytes, discrete, batch.call, dictionary, tuple(names), to_bool,
            batch.function)  # fmt: skip


def _node(node) -> tuple:
    native = getattr(node.slave, "native_step", None)
    step = native() if callable(native) else None
    via, fn, component = ("python", None, None) if step is None else step
    check = model = None
    own = getattr(node.slave, "model_calls", None)
    if step is None and callable(own) and getattr(node.do_step, "__self__", None) is node.slave:
        via, (check, model) = "model", own()  # an in-process model: its step called directly
    hot = [] if node.real_get is None else [(node.real_get, node.real_names)]
    cold = [] if node.cold_real is None else [(node.cold_real, node.cold_real_names)]
    hot += [(batch, names) for _values, batch, names in node.float_checks]
    cold += [(batch, names) for _values, batch, names in node.cold_float_checks]
    sets = [_batch(b, True, last is not None) for b, last in node.set_plan]
    return (node, node.slave, node.step_function, node.do_step, _VIA[via], fn, component,
            node.multiple, node.h, _pulls(node), sets, [_batch(b, False, False) for b in
            node.gets], _checks(hot), check, model, [_batch(b, False, False) for b in
            node.cold], _checks(cold))  # fmt: skip


def _checks(checked) -> list[tuple]:
    """``(batch, names)`` of the float gets checked for NaN/inf as the C loop takes them."""
    out = []
    for batch, names in checked:
        kind = code(batch.values)
        if kind not in _FLOAT.values():
            raise Unsupported("a checked get that is not of floats")
        out.append((ctypes.addressof(batch.values), kind, batch.n, batch, list(names)))
    return out


#: numpy's type names -> the C loop's type codes (a recorded slice is a numpy view)
_DTYPES = {"float64": 0, "float32": 1, "int8": 2, "uint8": 3, "int16": 4, "uint16": 5,
           "int32": 6, "uint32": 7, "int64": 8, "uint64": 9, "bool": 10}  # fmt: skip


class CompiledLoop:
    """The ticks of ``algorithm`` (a :class:`GaussSeidel` or :class:`Jacobi`) in C; ``run``
    and ``tick`` as :func:`orchestrator.engine.execution.step_ticks` calls them."""

    def __init__(self, algorithm, watchdog=None, declared=None):
        """``declared``: the nodes in declaration order (the order of :meth:`refresh`;
        default the algorithm's)."""
        from .algorithm import GaussSeidel, Jacobi

        if type(algorithm) not in (GaussSeidel, Jacobi):
            raise Unsupported(f"the algorithm {type(algorithm).__name__}")
        self.nodes = list(algorithm.nodes)
        specs = [_node(n) for n in self.nodes]
        order = [self.nodes.index(n) for n in (declared or self.nodes)]
        start, stop = (None, None) if watchdog is None else (watchdog.start, watchdog.stop)
        self.loop = _tickloop.Loop(specs, type(algorithm) is Jacobi, algorithm.start,
                                   algorithm.step_size, algorithm.ticks, algorithm.tail,
                                   start, stop, order)  # fmt: skip
        self.revisions = [n.revision for n in self.nodes]
        self.profiling = os.environ.get(PROFILE, "") == "1"
        self.loop.profile(self.profiling)

    def run(self, tick: int, end: int) -> int:
        """Step ticks ``tick`` to ``end - 1``; returns ``end`` (on an error :attr:`tick` is
        the tick reached). Pulls detached or attached since the last call are taken first."""
        for i, node in enumerate(self.nodes):
            if node.revision != self.revisions[i]:
                self.loop.set_pulls(i, _pulls(node))
                self.revisions[i] = node.revision
        return self.loop.run(tick, end)

    @property
    def tick(self) -> int:
        return self.loop.tick

    def refresh(self, time: float) -> None:
        """:func:`orchestrator.engine.node.read_cold` of every node, in C."""
        self.loop.refresh(time)

    def recorder(self, slices):
        """``record(row address, time)``: the row of a result block (doubles) filled from
        the recorded ``slices`` (``(numpy view, first, last)``, :attr:`Plan.slices`), as
        ``row[first:last] = view`` fills it; None if a view is of no known type."""
        try:
            spec = [(view.ctypes.data, _DTYPES[view.dtype.name], last - first, first)
                    for view, first, last in slices]  # fmt: skip
        except KeyError:
            return None
        self.loop.set_record(spec)
        return self.loop.record

    def profile(self) -> dict:
        """With :data:`PROFILE`: wall seconds in the loop (``run``) and per node in its sets
        (pulls included), steps and gets (NaN check included), and its steps; else {}."""
        if not self.profiling:
            return {}
        nodes, run = self.loop.timings()
        return {"run_s": run * 1e-9, "nodes": {
            node.name: {"steps": steps, "set_s": sets * 1e-9, "step_s": step * 1e-9,
                        "get_s": gets * 1e-9} for node, steps, sets, step, gets in nodes}}

    @property
    def current(self):
        """The node being stepped (read by the reaper's thread while a step hangs)."""
        return self.loop.current


def checked(loop: str | None) -> str | None:
    """``loop`` if it names a loop (or is None), else ValueError."""
    if loop not in (None, PYTHON, COMPILED):
        raise ValueError(f"loop {loop!r}: expected {PYTHON!r} or {COMPILED!r}")
    return loop


def choose(algorithm, watchdog=None, loop: str | None = None, declared=None):
    """``(runner, description)``: a :class:`CompiledLoop` of ``algorithm`` or None (the
    Python loop), and what ``info["loop"]`` says. ``loop``: ``"python"``, ``"compiled"`` (an
    error where it cannot run) or None (the compiled one where it can, unless the
    environment variable :data:`ENVIRONMENT` says ``python``); ``declared``: the nodes in
    declaration order."""
    wanted = checked(loop) or (PYTHON if os.environ.get(ENVIRONMENT, "").lower() == PYTHON
                               else None)  # fmt: skip
    if wanted == PYTHON:
        why = "asked for" if loop else f"{ENVIRONMENT}={PYTHON}"
        return None, f"{PYTHON} ({why})"
    try:
        if _tickloop is None:
            raise Unsupported(MISSING)
        runner = CompiledLoop(algorithm, watchdog, declared)
    except Unsupported as reason:
        if wanted == COMPILED:
            raise ValueError(f"the compiled loop cannot run this system: {reason}") from None
        return None, f"{PYTHON} ({reason})"
    return runner, f"{COMPILED} (C)"
