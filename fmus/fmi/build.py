"""Build the project's FMUs from source with pythonfmu, rebuilding only what changed.

Each FMU bundles the modules of the ``fmus`` and ``estimators`` packages that its model
imports, directly or not (:func:`bundled_files`: the import closure of the model's module and
of the FMI adapter, found by parsing their ``import`` statements with :mod:`ast`, plus the
``__init__`` of each package they are in), under a private package name that carries the
model name and the sources' content hash (``qt_quadrotor_1a2b3c4d_src``). All pythonfmu FMUs
in a process share one interpreter, and a module is imported once per name: with private
names, FMUs built from different sources never pick up each other's code (docs/fmus.md). The
bundled sources import each other with absolute imports (``from fmus.model import Var``) or
relative ones; the build rewrites the absolute ones to the private name.

The hash covers exactly the bundled files (path and content), the FMU script template, the
model's ``fmus.MODELS`` entry, the pythonfmu version and, for each bundled kernel
(:mod:`fmus.kernels`), whether it is compiled and the compiled extension's bytes and flags;
an FMU whose stored hash matches is not rebuilt. A kernel is compiled with mypyc (when mypyc
and a C compiler are there, :func:`compile_kernel`) once per source, into a cache beside the
FMUs, and bundled beside its ``.py`` (the one extension module per kernel, no shared
library: the private renaming of the package does not break its import).

The same table gives an FMI 3.0 FMU of every model (``fmi=3``: pythonfmu3 and
``fmus.fmi.fmi3``, into ``build/fmi3``); the hash then covers that adapter's closure,
the FMI version and the pythonfmu3 version, so that the two builds of a model are two FMUs
with private packages of their own (both may be loaded in one process).
"""

from __future__ import annotations

import ast
import contextlib
import fcntl
import functools
import hashlib
import importlib
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path

from .. import MODELS
from .. import kernels as _kernels

PROJECT_ROOT = Path(__file__).resolve().parents[2]
BUNDLED_PACKAGES = ("fmus", "estimators")
HASH_ENTRY = "resources/quadtrack_source_hash.txt"
#: The FMI versions built, and the adapter module every FMU script of each imports.
FMI_VERSIONS = (2, 3)
ADAPTER_MODULES = {2: "fmus.fmi.fmi2", 3: "fmus.fmi.fmi3"}
ADAPTER_MODULE = ADAPTER_MODULES[2]

_SCRIPT = '''\
"""FMU script written by quadtrack build: the FMI adapter around {model_class}."""
# pythonfmu's loader finds the slave class by the text "class Name(Fmi2Slave):", hence the alias.
from {package}.fmus.fmi.fmi2 import FmuAdapter as Fmi2Slave
from {package}.fmus.{module} import {model_class}


class {model_name}(Fmi2Slave):
    model_class = {model_class}
    source_hash = "{source_hash}"
    script_globals = globals()
    script_globals_refs = [globals()]
'''
_SCRIPT3 = '''\
"""FMU script written by quadtrack build: the FMI 3.0 adapter around {model_class}."""
# pythonfmu3 finds the slave class by a regex: the first class whose bases name Fmi3Slave.
from {package}.fmus.fmi.fmi3 import Fmu3Adapter as Fmi3Slave
from {package}.fmus.{module} import {model_class}


class {model_name}(Fmi3Slave):
    model_class = {model_class}
    source_hash = "{source_hash}"
'''
SCRIPTS = {2: _SCRIPT, 3: _SCRIPT3}
#: What pythonfmu3 would write wrongly unless told (it writes "false" for this flag: the
#: last common option's value, a bug of 0.3.4); the FMI 2.0 build declares it true too.
FMI3_OPTIONS = {"canHandleVariableCommunicationStepSize": True, "needsExecutionTool": True}

_IMPORT = re.compile(r"^(\s*)(from|import)\s+(" + "|".join(BUNDLED_PACKAGES) + r")\b", re.M)


def default_build_dir(fmi: int = 2) -> Path:
    """FMI 2.0: ``$QUADTRACK_BUILD_DIR`` or ``build/fmus`` in the project; FMI 3.0:
    ``$QUADTRACK_BUILD_DIR/fmi3`` or ``build/fmi3``."""
    _check_version(fmi)
    given = os.environ.get("QUADTRACK_BUILD_DIR")
    if fmi == 3:
        return Path(given) / "fmi3" if given else PROJECT_ROOT / "build" / "fmi3"
    return Path(given or PROJECT_ROOT / "build" / "fmus")


def _check_version(fmi) -> None:
    if fmi not in FMI_VERSIONS:
        versions = ", ".join(map(str, FMI_VERSIONS))
        raise ValueError(f"FMI version {fmi!r}: expected one of {versions}")


@contextlib.contextmanager
def _exclusive(folder: Path, name: str):
    """Hold an flock on ``folder/.<name>.lock`` (released on exit, or when the process dies):
    concurrent builders of one FMU or kernel (pytest-xdist or Dask workers, two commands)
    wait for the first and then find its result, instead of building it again."""
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / f".{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield


@dataclass(frozen=True)
class BuildResult:
    model_name: str
    path: Path
    source_hash: str
    rebuilt: bool


def _module_path(module: str) -> Path | None:
    """The source file of a dotted module name of the bundled packages, or None."""
    if module.split(".")[0] not in BUNDLED_PACKAGES:
        return None
    base = PROJECT_ROOT.joinpath(*module.split("."))
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PROJECT_ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported_modules(path: Path) -> set[str]:
    """Every module name that an ``import`` statement of ``path`` may import (anywhere in the
    file, function bodies included): ``from a import b`` gives ``a`` and ``a.b``."""
    return set(_imports_in(_module_name(path), path.name == "__init__.py", path.read_text()))


@functools.lru_cache(maxsize=1024)
def _imports_in(module: str, is_package: bool, text: str) -> frozenset[str]:
    """:func:`_imported_modules` of the source ``text`` of ``module``, memoised on the text:
    every config load hashes each FMU's sources, and parsing them is most of its cost."""
    package = module if is_package else module.rpartition(".")[0]
    names = set()
    for node in ast.walk(ast.parse(text, module)):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module
            names.add(source)
            names.update(f"{source}.{alias.name}" for alias in node.names)
    return frozenset(names)


_COMPILE = """\
from mypyc.build import mypycify
from setuptools import setup
extensions = mypycify([{source!r}], opt_level="2")
for extension in extensions:
    extension.extra_compile_args += {flags!r}
setup(name="quadtrack_kernel", ext_modules=extensions, script_args=["build_ext", "--inplace"])
"""


@functools.cache
def compiler_stamp() -> str | None:
    """The mypy (mypyc) and C compiler versions, or None when either is missing (then the
    kernels run as Python)."""
    try:
        import mypy.version
        import mypyc  # noqa: F401
    except ImportError:
        return None
    cc = (os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc").split()[0]
    if shutil.which(cc) is None:
        return None
    try:
        version = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    first = (version.stdout.splitlines() or [""])[0]
    return f"mypy {mypy.version.__version__}\n{first}\n{' '.join(_kernels.CFLAGS)}\n"


@functools.cache
def _say_pure() -> None:
    """Say once per process why the kernels run as Python (no mypyc or no C compiler)."""
    warnings.warn("no C compiler (or no mypyc) here: the kernels run as Python (the same "
                  "results, slower; docs/fmus.md, Compiled kernels)", stacklevel=3)  # fmt: skip


def compile_kernel(name: str) -> Path | None:
    """The compiled extension of the kernel ``name`` (``fmus/kernels/<name>.py``), built with
    mypyc unless the cache has it for this source, flags, Python, mypyc and compiler; None
    when it cannot be compiled here (no mypyc, no C compiler, ``QUADTRACK_KERNELS=pure``, or a
    failed build, with a warning; the first two said once per process): then the kernel runs
    as Python."""
    if _kernels.pure_forced():
        return None
    stamp = compiler_stamp()
    if stamp is None:
        _say_pure()
        return None
    folder = _kernels.compiled_folder(name)
    extension = folder / _kernels.extension_name(name)
    stamp_file = folder / "stamp.txt"

    def cached() -> bool:
        return extension.is_file() and stamp_file.is_file() and stamp_file.read_text() == stamp

    if cached():
        return extension
    with _exclusive(folder.parent, folder.name):
        if cached():  # another process compiled it while this one waited
            return extension
        return _compile_kernel(name, folder, extension, stamp)


def _compile_kernel(name: str, folder: Path, extension: Path, stamp: str) -> Path | None:
    with tempfile.TemporaryDirectory(prefix=f"quadtrack_kernel_{name}_") as tmp:
        shutil.copyfile(_kernels.HERE / f"{name}.py", Path(tmp) / f"{name}.py")
        env = {k: v for k, v in os.environ.items() if k not in ("CFLAGS", "CPPFLAGS")}
        script = _COMPILE.format(source=f"{name}.py", flags=list(_kernels.CFLAGS))
        try:
            done = subprocess.run(
                [sys.executable, "-c", script], cwd=tmp, env=env, capture_output=True,
                text=True, timeout=600,
            )  # fmt: skip
        except (OSError, subprocess.SubprocessError) as error:
            done = None
            detail = str(error)
        built = Path(tmp) / _kernels.extension_name(name)
        if done is None or done.returncode != 0 or not built.is_file():
            detail = detail if done is None else (done.stderr or done.stdout)[-2000:]
            warnings.warn(f"kernel {name} not compiled, it runs as Python: {detail}", stacklevel=3)
            return None
        (Path(tmp) / "stamp.txt").write_text(stamp)
        # Atomic: a concurrent builder (another worker) sees no folder or a complete one.
        partial = folder.parent / f".{folder.name}.{os.getpid()}.tmp"
        shutil.rmtree(partial, ignore_errors=True)
        partial.mkdir()
        shutil.move(str(built), partial / built.name)
        shutil.move(str(Path(tmp) / "stamp.txt"), partial / "stamp.txt")
        shutil.rmtree(folder, ignore_errors=True)
        try:
            os.replace(partial, folder)
        except OSError:  # another process put it there first
            shutil.rmtree(partial, ignore_errors=True)
    _kernels.use_compiled()
    return extension if extension.is_file() else None


def bundled_kernels(model_name: str, fmi: int = 2) -> dict[str, Path | None]:
    """The kernels the FMU ``model_name`` bundles, each -> its compiled extension or None."""
    here = _kernels.HERE
    return {
        path.stem: compile_kernel(path.stem)
        for path in bundled_files(model_name, fmi)
        if path.parent == here and path.stem in _kernels.NAMES
    }


def bundled_files(model_name: str, fmi: int = 2) -> list[Path]:
    """The source files the FMU ``model_name`` bundles, sorted: the import closure of its
    model's module and of the FMI adapter (of FMI version ``fmi``) within the bundled
    packages, with the ``__init__.py`` of every package (and parent package) of a bundled
    module."""
    module = MODELS[model_name].split(":")[0]
    todo = [f"fmus.{module}", ADAPTER_MODULES[fmi]]
    found: set[Path] = set()
    while todo:
        name = todo.pop()
        parts = name.split(".")
        # importing a.b.c imports a and a.b first
        for k in range(1, len(parts) + 1):
            path = _module_path(".".join(parts[:k]))
            if path is not None and path not in found:
                found.add(path)
                todo.extend(_imported_modules(path))
    return sorted(found)


def source_hash(model_name: str, fmi: int = 2) -> str:
    """Content hash of everything that goes into the FMU ``model_name`` (FMI ``fmi``)."""
    digest = hashlib.sha256()
    digest.update(f"{model_name}\n{MODELS[model_name]}\n{SCRIPTS[fmi]}\n".encode())
    if fmi == 3:
        import pythonfmu3

        digest.update(f"fmi 3\npythonfmu3 {pythonfmu3.__version__}\n{FMI3_OPTIONS}\n".encode())
    else:
        import pythonfmu

        digest.update(f"pythonfmu {pythonfmu.__version__}\n".encode())
    for path in bundled_files(model_name, fmi):
        digest.update(path.relative_to(PROJECT_ROOT).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    for name, extension in bundled_kernels(model_name, fmi).items():
        digest.update(f"kernel {name} {'compiled' if extension else 'pure'}\0".encode())
        if extension is not None:
            digest.update(extension.read_bytes() + b"\0")
            digest.update(" ".join(_kernels.CFLAGS).encode() + b"\0")
    return digest.hexdigest()


def stored_hash(fmu: Path) -> str | None:
    try:
        with zipfile.ZipFile(fmu) as archive:
            return archive.read(HASH_ENTRY).decode().strip()
    except (OSError, KeyError, zipfile.BadZipFile):
        return None


def _stage(model_name: str, digest: str, staging: Path, fmi: int = 2) -> Path:
    """Write the FMU script and the privately named source package into ``staging``."""
    package = f"qt_{model_name.lower()}_{digest[:8]}_src"
    root = staging / package
    root.mkdir()
    (root / "__init__.py").write_text('"""Sources bundled by quadtrack build."""\n')
    for path in bundled_files(model_name, fmi):
        target = root / path.relative_to(PROJECT_ROOT)
        target.parent.mkdir(parents=True, exist_ok=True)
        text = _IMPORT.sub(lambda m: f"{m[1]}{m[2]} {package}.{m[3]}", path.read_text())
        target.write_text(text)
    for extension in bundled_kernels(model_name, fmi).values():
        if extension is not None:  # imported in preference to the .py beside it
            shutil.copyfile(extension, root / "fmus" / "kernels" / extension.name)
    module, model_class = MODELS[model_name].split(":")
    script = staging / f"qt_{model_name.lower()}_{digest[:8]}.py"
    script.write_text(
        SCRIPTS[fmi].format(
            package=package,
            module=module,
            model_class=model_class,
            model_name=model_name,
            source_hash=digest,
        )
    )
    (staging / "quadtrack_source_hash.txt").write_text(digest + "\n")
    return script


def build_fmu(
    model_name: str, build_dir: Path | None = None, force: bool = False, fmi: int = 2
) -> BuildResult:
    """Build ``<build_dir>/<model_name>.fmu`` (FMI ``fmi``: 2 or 3) unless an up-to-date one
    is there."""
    if model_name not in MODELS:
        raise KeyError(f"unknown FMU {model_name!r}; the project's FMUs are {sorted(MODELS)}")
    _check_version(fmi)
    if fmi == 3:
        from pythonfmu3 import FmuBuilder

        options = dict(FMI3_OPTIONS)
    else:
        from pythonfmu import FmuBuilder

        options = {"needsExecutionTool": "true"}
    build_dir = Path(build_dir or default_build_dir(fmi))
    build_dir.mkdir(parents=True, exist_ok=True)
    target = build_dir / f"{model_name}.fmu"
    digest = source_hash(model_name, fmi)

    def current() -> bool:
        return not force and target.exists() and stored_hash(target) == digest

    if current():
        return BuildResult(model_name, target, digest, rebuilt=False)
    with _exclusive(build_dir, target.name):
        if current():  # another process built it while this one waited
            return BuildResult(model_name, target, digest, rebuilt=False)
        _build(model_name, digest, target, FmuBuilder, options, fmi)
    return BuildResult(model_name, target, digest, rebuilt=True)


def _build(model_name: str, digest: str, target: Path, FmuBuilder, options, fmi: int) -> None:
    build_dir = target.parent
    with tempfile.TemporaryDirectory(prefix="quadtrack_build_") as tmp:
        staging = Path(tmp) / "src"
        staging.mkdir()
        script = _stage(model_name, digest, staging, fmi)
        project_files = [p for p in staging.iterdir() if p != script]
        output = Path(tmp) / "out"
        try:
            FmuBuilder.build_FMU(script, dest=output, project_files=project_files, **options)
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


def build_all(
    build_dir: Path | None = None, force: bool = False, fmi: int = 2
) -> list[BuildResult]:
    return [build_fmu(name, build_dir, force, fmi) for name in MODELS]


def fmu_path(model_name: str, build_dir: Path | None = None, fmi: int = 2) -> Path:
    """The path of the up-to-date FMU ``model_name`` (FMI ``fmi``), built first when needed."""
    return build_fmu(model_name, build_dir, fmi=fmi).path
