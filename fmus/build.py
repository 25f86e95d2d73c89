"""Build the project's FMUs from source with pythonfmu, rebuilding only what changed.

Each FMU bundles its own copy of the ``fmus`` and ``estimators`` packages under a private
package name that carries the model name and the sources' content hash
(``qt_quadrotor_1a2b3c4d_src``). All pythonfmu FMUs in a process share one interpreter, and a
module is imported once per name: with private names, FMUs built from different sources never
pick up each other's code (NOTES section 4). The bundled sources import each other with
absolute imports (``from fmus.model import Var``); the build rewrites those to the private name.

The hash covers every bundled source file, the FMU script template and the pythonfmu version;
an FMU whose stored hash matches is not rebuilt.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import re
import shutil
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

from . import MODELS

PROJECT_ROOT = Path(__file__).resolve().parent.parent
BUNDLED_PACKAGES = ("fmus", "estimators")
HASH_ENTRY = "resources/quadtrack_source_hash.txt"
# Files of the bundled packages that are build tooling, not model code.
_NOT_BUNDLED = {"fmus/build.py"}

_SCRIPT = '''\
"""FMU script written by quadtrack build: the FMI adapter around {model_class}."""
# pythonfmu's loader finds the slave class by the text "class Name(Fmi2Slave):", hence the alias.
from {package}.fmus.fmi_adapter import FmuAdapter as Fmi2Slave
from {package}.fmus.{module} import {model_class}


class {model_name}(Fmi2Slave):
    model_class = {model_class}
    source_hash = "{source_hash}"
    script_globals = globals()
    script_globals_refs = [globals()]
'''

_IMPORT = re.compile(r"^(\s*)(from|import)\s+(" + "|".join(BUNDLED_PACKAGES) + r")\b", re.M)


def default_build_dir() -> Path:
    """``$QUADTRACK_BUILD_DIR`` or ``build/fmus`` in the project."""
    return Path(os.environ.get("QUADTRACK_BUILD_DIR", PROJECT_ROOT / "build" / "fmus"))


@dataclass(frozen=True)
class BuildResult:
    model_name: str
    path: Path
    source_hash: str
    rebuilt: bool


def _bundled_files() -> list[Path]:
    files = []
    for package in BUNDLED_PACKAGES:
        for path in sorted((PROJECT_ROOT / package).rglob("*.py")):
            relative = path.relative_to(PROJECT_ROOT).as_posix()
            if relative not in _NOT_BUNDLED and "__pycache__" not in relative:
                files.append(path)
    return files


def source_hash(model_name: str) -> str:
    """Content hash of everything that goes into the FMU ``model_name``."""
    import pythonfmu

    digest = hashlib.sha256()
    digest.update(f"{model_name}\n{MODELS[model_name]}\n{_SCRIPT}\n".encode())
    digest.update(f"pythonfmu {pythonfmu.__version__}\n".encode())
    for path in _bundled_files():
        digest.update(path.relative_to(PROJECT_ROOT).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def stored_hash(fmu: Path) -> str | None:
    try:
        with zipfile.ZipFile(fmu) as archive:
            return archive.read(HASH_ENTRY).decode().strip()
    except (OSError, KeyError, zipfile.BadZipFile):
        return None


def _stage(model_name: str, digest: str, staging: Path) -> Path:
    """Write the FMU script and the privately named source package into ``staging``."""
    package = f"qt_{model_name.lower()}_{digest[:8]}_src"
    root = staging / package
    root.mkdir()
    (root / "__init__.py").write_text('"""Sources bundled by quadtrack build."""\n')
    for path in _bundled_files():
        target = root / path.relative_to(PROJECT_ROOT)
        target.parent.mkdir(parents=True, exist_ok=True)
        text = _IMPORT.sub(lambda m: f"{m[1]}{m[2]} {package}.{m[3]}", path.read_text())
        target.write_text(text)
    module, model_class = MODELS[model_name].split(":")
    script = staging / f"qt_{model_name.lower()}_{digest[:8]}.py"
    script.write_text(
        _SCRIPT.format(
            package=package,
            module=module,
            model_class=model_class,
            model_name=model_name,
            source_hash=digest,
        )
    )
    (staging / "quadtrack_source_hash.txt").write_text(digest + "\n")
    return script


def build_fmu(model_name: str, build_dir: Path | None = None, force: bool = False) -> BuildResult:
    """Build ``<build_dir>/<model_name>.fmu`` unless an up-to-date one is there."""
    if model_name not in MODELS:
        raise KeyError(f"unknown FMU {model_name!r}; the project's FMUs are {sorted(MODELS)}")
    from pythonfmu import FmuBuilder

    build_dir = Path(build_dir or default_build_dir())
    build_dir.mkdir(parents=True, exist_ok=True)
    target = build_dir / f"{model_name}.fmu"
    digest = source_hash(model_name)
    if not force and target.exists() and stored_hash(target) == digest:
        return BuildResult(model_name, target, digest, rebuilt=False)

    with tempfile.TemporaryDirectory(prefix="quadtrack_build_") as tmp:
        staging = Path(tmp) / "src"
        staging.mkdir()
        script = _stage(model_name, digest, staging)
        project_files = [p for p in staging.iterdir() if p != script]
        output = Path(tmp) / "out"
        try:
            FmuBuilder.build_FMU(
                script, dest=output, project_files=project_files, needsExecutionTool="true"
            )
        finally:
            # pythonfmu imports the script from its folder; leave no trace in this process.
            while str(staging) in sys.path:
                sys.path.remove(str(staging))
            for name in [m for m in sys.modules if m.startswith(script.stem)]:
                del sys.modules[name]
            importlib.invalidate_caches()
        # Atomic: a concurrent reader (another worker) sees the old or the new FMU, never half.
        partial = build_dir / f".{model_name}.fmu.{os.getpid()}.tmp"
        shutil.move(str(output / f"{model_name}.fmu"), partial)
        os.replace(partial, target)
    return BuildResult(model_name, target, digest, rebuilt=True)


def build_all(build_dir: Path | None = None, force: bool = False) -> list[BuildResult]:
    return [build_fmu(name, build_dir, force) for name in MODELS]


def fmu_path(model_name: str, build_dir: Path | None = None) -> Path:
    """The path of the up-to-date FMU ``model_name``, building it first when needed."""
    return build_fmu(model_name, build_dir).path
