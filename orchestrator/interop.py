"""Run our FMUs and SSP archives in other FMI tools (libcosim via libcosimpy, ecos via
ecospy, fmpy).

Each function here loads FMU libraries into the *current* process. A pythonfmu library must
be loaded from one folder only and never unloaded and reloaded in a process (see
:mod:`orchestrator.fmi.slave`), and every tool extracts FMUs to its own folder: so run each tool
in its own process, e.g. through the command line of this module::

    python -m orchestrator.interop libcosim-ssp SYSTEM.ssp --stop 3 --every 10 \\
        --var uav.x --var uav.y --out result.json
    python -m orchestrator.interop ecos-ssp SYSTEM.ssp --stop 3 --every 10 --var uav.x --out r.json
    python -m orchestrator.interop libcosim-fmu Camera.fmu --inputs table.json --out r.json
    python -m orchestrator.interop fmpy-fmu Camera.fmu --inputs table.json --out r.json

An input table (JSON) is ``{"stop": 1.0, "step": 0.001, "start_values": {...}, "time":
[t0, t1, ...], "inputs": {"name": [v0, v1, ...]}, "outputs": ["name", ...]}`` with one row
per step start time: input row k is applied before the step from ``t_k`` (piecewise
constant, as :func:`orchestrator.single.simulate_single` does). Results are JSON
``{"time": [...], "<name>": [...]}`` with the start row and one row after each recorded step.
"""

from __future__ import annotations

import argparse
import io
import json
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree

from .errors import one_line

NS_PER_S = 1_000_000_000
#: The tools of this module that run FMI 2.0 FMUs only (libcosim has no FMI 3.0 support: an
#: FMI 3.0 FMU as a local slave crashes the process, in an SSP it fails the execution).
FMI2_ONLY = ("libcosim-ssp", "libcosim-fmu")


def fmi_versions(path: str | Path) -> dict[str, str]:
    """``{FMU name: fmiVersion}`` of an FMU, or of every FMU inside an SSP archive (read from
    the archives' ``modelDescription.xml``: nothing is loaded)."""

    def version(archive: zipfile.ZipFile) -> str:
        return ElementTree.fromstring(archive.read("modelDescription.xml")).get("fmiVersion", "")

    with zipfile.ZipFile(path) as archive:
        if str(path).endswith(".fmu"):
            return {Path(path).name: version(archive)}
        found = {}
        for name in archive.namelist():
            if name.endswith(".fmu"):
                with zipfile.ZipFile(io.BytesIO(archive.read(name))) as fmu:
                    found[Path(name).name] = version(fmu)
        return found


def refuse_fmi3(tool: str, path: str | Path) -> str | None:
    """The one-line reason ``tool`` cannot run ``path`` (an FMI 3.0 FMU, or an SSP with one),
    or None."""
    if tool not in FMI2_ONLY:
        return None
    newer = sorted(n for n, v in fmi_versions(path).items() if v.startswith("3"))
    if not newer:
        return None
    return (f"{path}: {', '.join(newer)} {'is' if len(newer) == 1 else 'are'} FMI 3.0: "
            "libcosim runs FMI 1.0 and 2.0 FMUs only (fmpy-fmu, ecos-ssp and this master run "
            "take FMI 3.0)")  # fmt: skip


def _quiet_libcosim() -> None:
    """libcosim's warnings only: at its default level it logs every FMI call (debug)."""
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)


def _ns(seconds: float) -> int:
    return int(round(seconds * NS_PER_S))


def _variables(execution, index: int) -> dict:
    out = {}
    for v in execution.slave_variables(index):
        out[v.name.decode()] = (v.reference, v.type)
    return out


def _read(observer, index: int, kind: int, refs: list[int]):
    from libcosimpy.CosimEnums import CosimVariableType as T

    if kind == T.REAL.value:
        return observer.last_real_values(index, refs)
    if kind == T.INTEGER.value:
        return observer.last_integer_values(index, refs)
    if kind == T.BOOLEAN.value:
        return [bool(b) for b in observer.last_boolean_values(index, refs)]
    raise ValueError(f"unsupported variable type {kind}")


class _Probe:
    """Read ``comp.var`` names from a libcosim last-value observer, batched per slave/type."""

    def __init__(self, execution, observer, names: list[str]):
        self.observer = observer
        self.names = names
        self.groups: dict[tuple[int, int], list[tuple[str, int]]] = {}
        cache: dict[str, tuple[int, dict]] = {}
        for full in names:
            comp, _, var = full.partition(".")
            if comp not in cache:
                index = execution.slave_index_from_instance_name(comp)
                cache[comp] = (index, _variables(execution, index))
            index, variables = cache[comp]
            if var not in variables:
                raise KeyError(f"libcosim: component {comp} has no variable {var}")
            ref, kind = variables[var]
            self.groups.setdefault((index, kind), []).append((full, ref))

    def sample(self) -> dict:
        row = {}
        for (index, kind), items in self.groups.items():
            values = _read(self.observer, index, kind, [r for _n, r in items])
            row.update({n: v for (n, _r), v in zip(items, values)})
        return row


def libcosim_ssp(ssp: str | Path, stop: float, names: list[str], every: int = 1) -> dict:
    """Run an SSP archive in libcosim (its SSP loader: base step, step size hints, parameter
    sets, linear transformations) to ``stop``; sample ``names`` every ``every`` base steps."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    from .ssp.reader import read_ssp

    _quiet_libcosim()

    step = read_ssp(ssp)["experiment"].get("step", 1e-3)  # only the XML: no FMU is loaded
    execution = CosimExecution.from_ssp_file(str(Path(ssp).resolve()))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    probe = _Probe(execution, observer, names)
    n = int(round(stop / step))
    out = {"time": [], **{name: [] for name in names}}
    done = 0
    while done < n:
        k = min(every, n - done)
        if not execution.step(k):
            raise RuntimeError(f"libcosim: step failed at tick {done}")
        done += k
        row = probe.sample()
        out["time"].append(execution.status().current_time / NS_PER_S)
        for name in names:
            out[name].append(row[name])
    return out


def ecos_ssp(ssp: str | Path, stop: float, names: list[str], every: int = 1) -> dict:
    """Run an SSP archive in ecos (ecospy) with the parameter set every quadtrack export
    names (:data:`orchestrator.ssp.names.PARAMETER_SET`) to ``stop``; sample ``names`` every
    ``every`` base steps. ecos adds its step to a floating-point time (it drifts): the times
    returned are ecos's own."""
    from ecospy import EcosSimulation

    from .ssp.names import PARAMETER_SET
    from .ssp.reader import read_ssp

    step = read_ssp(ssp)["experiment"].get("step", 1e-3)
    simulation = EcosSimulation(ssp_path=str(Path(ssp).resolve()), step_size=step)
    simulation.init(parameter_set=PARAMETER_SET)
    n = int(round(stop / step))
    out = {"time": [], **{name: [] for name in names}}
    done = 0
    while done < n:
        k = min(every, n - done)
        simulation.step(k)
        done += k
        out["time"].append(simulation.get_time())
        for name in names:
            component, _, variable = name.partition(".")
            out[name].append(simulation.get_real(f"{component}::{variable}"))
    simulation.terminate()
    return out


def libcosim_fmu(fmu: str | Path, table: dict) -> dict:
    """Run one FMU alone in libcosim with the input table (override manipulator)."""
    from libcosimpy.CosimEnums import CosimVariableType as T
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    _quiet_libcosim()
    step = table["step"]
    execution = CosimExecution.from_step_size(_ns(step))
    index = execution.add_local_slave(CosimLocalSlave(str(Path(fmu).resolve()), "fmu"))
    variables = _variables(execution, index)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator)
    initial = {
        T.REAL.value: execution.real_initial_value,
        T.INTEGER.value: execution.integer_initial_value,
        T.BOOLEAN.value: execution.boolean_initial_value,
    }
    override = {
        T.REAL.value: manipulator.slave_real_values,
        T.INTEGER.value: manipulator.slave_integer_values,
        T.BOOLEAN.value: manipulator.slave_boolean_values,
    }
    cast = {T.REAL.value: float, T.INTEGER.value: int, T.BOOLEAN.value: bool}
    first = {name: values[0] for name, values in table["inputs"].items()}
    for name, value in {**table.get("start_values", {}), **first}.items():
        ref, kind = variables[name]
        initial[kind](index, ref, cast[kind](value))
    outputs = table["outputs"]
    groups: dict[int, list] = {}
    for name in outputs:
        ref, kind = variables[name]
        groups.setdefault(kind, []).append((name, ref))

    def sample():
        row = {}
        for kind, items in groups.items():
            values = _read(observer, index, kind, [r for _, r in items])
            row.update(zip([n for n, _ in items], values))
        return row

    out = {"time": [], **{name: [] for name in outputs}}
    n = int(round(table["stop"] / step))
    for k in range(n):
        by_kind: dict[int, tuple[list, list]] = {}
        for name, values in table["inputs"].items():
            ref, kind = variables[name]
            refs, vals = by_kind.setdefault(kind, ([], []))
            refs.append(ref)
            vals.append(cast[kind](values[k]))
        for kind, (refs, vals) in by_kind.items():
            override[kind](index, refs, vals)
        if not execution.step(1):
            raise RuntimeError(f"libcosim: step failed at tick {k}")
        row = sample()
        out["time"].append(execution.status().current_time / NS_PER_S)
        for name in outputs:
            out[name].append(row[name])
    return out


def fmpy_fmu(fmu: str | Path, table: dict) -> dict:
    """Run one FMU alone in ``fmpy.simulate_fmu`` with the table as fmpy's input signal."""
    import numpy as np
    from fmpy import read_model_description, simulate_fmu

    description = read_model_description(str(fmu))
    types = {v.name: v.type for v in description.modelVariables}
    np_type = {"Real": np.float64, "Float64": np.float64, "Integer": np.int32,
               "Int32": np.int32, "Boolean": np.bool_}  # fmt: skip
    names = list(table["inputs"])
    signal = None
    if names:
        dtype = [("time", np.float64)] + [(n, np_type[types[n]]) for n in names]
        signal = np.array(list(zip(table["time"], *[table["inputs"][n] for n in names])), dtype)
    result = simulate_fmu(
        str(fmu),
        start_time=0.0,
        stop_time=table["stop"],
        output_interval=table["step"],
        start_values=dict(table.get("start_values", {})),
        input=signal,
        output=table["outputs"],
        validate=False,
    )
    out = {"time": result["time"].tolist()}
    for name in table["outputs"]:
        out[name] = result[name].tolist()
    return out


def main(argv: list[str] | None = None) -> int:
    raw = argparse.RawDescriptionHelpFormatter  # the examples above, line by line
    parser = argparse.ArgumentParser(prog="python -m orchestrator.interop", description=__doc__,
                                     formatter_class=raw)  # fmt: skip
    sub = parser.add_subparsers(dest="tool", required=True, metavar="TOOL")
    for name, tool in (("libcosim-ssp", "libcosim (FMI 2.0 only)"), ("ecos-ssp", "ecos")):
        ssp = sub.add_parser(name, help=f"run an SSP archive in {tool}")
        ssp.add_argument("ssp", help="the .ssp archive")
        ssp.add_argument("--stop", type=float, required=True, help="stop time [s]")
        ssp.add_argument("--every", type=int, default=1, help="sample every N base steps "
                         "(default 1)")  # fmt: skip
        ssp.add_argument("--var", action="append", default=[], metavar="COMP.VAR",
                         help="a variable to sample (repeatable)")  # fmt: skip
        ssp.add_argument("--out", required=True, help="the result (JSON) to write")
    for name, tool in (("libcosim-fmu", "libcosim (FMI 2.0 only)"), ("fmpy-fmu", "fmpy")):
        p = sub.add_parser(name, help=f"run one FMU alone in {tool} with an input table")
        p.add_argument("fmu", help="the .fmu")
        p.add_argument("--inputs", required=True, help="input table (JSON, see above)")
        p.add_argument("--out", required=True, help="the result (JSON) to write")
    args = parser.parse_args(argv)
    path = args.ssp if args.tool in ("libcosim-ssp", "ecos-ssp") else args.fmu
    try:  # every failure one line on stderr, exit status 1 (no traceback)
        reason = refuse_fmi3(args.tool, path)
        if reason is not None:
            raise ValueError(reason)
        if args.tool in ("libcosim-ssp", "ecos-ssp"):
            run = libcosim_ssp if args.tool == "libcosim-ssp" else ecos_ssp
            result = run(args.ssp, args.stop, args.var, args.every)
        else:
            table = json.loads(Path(args.inputs).read_text())
            run = libcosim_fmu if args.tool == "libcosim-fmu" else fmpy_fmu
            result = run(args.fmu, table)
        Path(args.out).write_text(json.dumps(result))
    except Exception as error:  # noqa: BLE001 - the tool's own exceptions are many
        print(f"error: {args.tool}: {one_line(str(error)) or type(error).__name__}",
              file=sys.stderr)  # fmt: skip
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
