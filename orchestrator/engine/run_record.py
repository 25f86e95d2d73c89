"""The run's record, ``run.json``: what is needed to reproduce and audit a run.

The config as given and as resolved (with its SHA-256), the experiment, every component's
parameter and start values, each FMU (portable path, SHA-256, model name, GUID, version,
generation tool and date), the warnings, the extra sections, what the execution reported
(status, message, phase, rows, timings, ...) and ``versions``: Python, the platform and the
version of every installed distribution whose modules the process had imported when the
record was written (what the run actually loaded, the FMUs' own Python packages included
when they run in this interpreter), plus what the caller's ``provenance()`` adds (an
application's own commit, say).
"""

from __future__ import annotations

import functools
import json
import platform
import re
import sys
from importlib import metadata
from pathlib import Path

from .results import json_value, write_json


@functools.cache
def _distributions() -> dict[str, list[str]]:
    """Top-level module -> the installed distributions that provide it (read once: the
    installed set does not change while a run is recorded)."""
    return metadata.packages_distributions()


@functools.cache
def _version(distribution: str) -> str | None:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


def loaded_versions() -> dict:
    """Python, the platform, and ``distribution -> version`` for every distribution of a
    top-level module imported in this process, by normalized name (PEP 503: ``pyyaml``,
    ``fmpy``), sorted."""
    provided = _distributions()
    names = {d for module in list(sys.modules) if "." not in module
             for d in provided.get(module, ())}  # fmt: skip
    out = {"python": sys.version.split()[0], "platform": platform.platform()}
    named = {re.sub(r"[-_.]+", "-", name).lower(): name for name in names}
    out.update((key, _version(named[key])) for key in sorted(named))
    return out


def portable_path(path, config_dir: Path | None = None, run_dir: Path | None = None) -> str:
    """``path`` as it means something on another machine, never a path of this one:
    ``archive!member`` for a file extracted from an archive, else relative to the working
    directory (the project a command runs in), else to the config's folder, else to the run's
    folder (``run_dir``) when it lies inside one of them, else its file name alone (run.json
    has its SHA-256 beside it: a build folder in /tmp means nothing elsewhere)."""
    from ..fmi.archive import origin

    found = origin(path)
    if found is not None:
        return f"{portable_path(found[0], config_dir, run_dir)}!{found[1]}"
    path = Path(path).resolve()
    for base in (Path.cwd(), config_dir, run_dir):
        if base is None:
            continue
        try:
            return path.relative_to(Path(base).resolve()).as_posix()
        except ValueError:
            pass
    return path.name


def config_hash(system) -> str:
    """SHA-256 of the resolved config (after extends, include and overrides)."""
    import hashlib

    text = json.dumps(json_value(system.resolved), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def fmu_info(system, config_dir: Path | None = None, run_dir: Path | None = None) -> dict:
    from ..fmi.archive import file_hash

    info = {}
    for comp in system.components:
        d = comp.description
        info[comp.name] = {
            "fmu": portable_path(comp.fmu, config_dir, run_dir),
            "sha256": file_hash(comp.fmu),
            "modelName": d.modelName,
            "guid": d.guid,
            "version": d.version,
            "generationTool": d.generationTool,
            "generationDateAndTime": d.generationDateAndTime,
        }
    return info


def _portable_config(system, config_dir, run_dir) -> dict:
    """The resolved config with its FMU file paths made portable (model names stay)."""
    resolved = dict(system.resolved)
    components = resolved.get("components")
    if isinstance(components, dict):
        resolved["components"] = {
            name: {**spec, "fmu": portable_path(spec["fmu"], config_dir, run_dir)}
            if isinstance(spec, dict) and Path(str(spec.get("fmu", ""))).is_absolute()
            else spec
            for name, spec in components.items()
        }
    return resolved


def write_run_json(path: str | Path, system, info: dict, provenance=None) -> None:
    """``run.json`` of ``system`` with the execution's ``info``; ``provenance()``, if given,
    returns entries added to ``versions``."""
    exp = system.experiment
    source = system.source
    config_dir = None if source.startswith("<") else Path(source).resolve().parent
    run_dir = Path(path).resolve().parent
    record = {
        "config": source if source.startswith("<") else portable_path(source, None, run_dir),
        "config_sha256": config_hash(system),
        "resolved": _portable_config(system, config_dir, run_dir),
        "experiment": {
            "start": exp.start,
            "stop": None if exp.endless else exp.stop,
            "endless": exp.endless,
            "step": exp.step,
            "ticks": exp.ticks,
            "seed": exp.seed,
            "algorithm": exp.algorithm,
        },
        "component_values": {c.name: dict(c.values) for c in system.components},
        "versions": {**loaded_versions(), **(provenance() if provenance else {})},
        "fmus": fmu_info(system, config_dir, run_dir),
        "warnings": list(system.warnings),
        "sections": {k: getattr(v, "as_dict", lambda v=v: v)() for k, v in system.sections.items()},
        **info,
    }
    write_json(path, record)
