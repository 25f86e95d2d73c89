"""The models' hot numerics as typed free functions (plain floats and tuples, ``math`` only),
one source for two builds: run as Python, or compiled with mypyc into a C extension.

``plant`` (the quadrotor's wrenches, derivatives, RK4 step and sensors) and ``smc`` (the
sliding mode law) are ordinary modules. Each has ``COMPILED`` (True when the extension runs)
and a model lists the kernels it uses in ``KERNELS``. :mod:`fmus.fmi.build` compiles a kernel when
mypyc and a C compiler are there (``pip install -e ".[fast]"``), with ``-O2
-ffp-contract=off`` (no FMA contraction: the compiled kernel gives the bits of the Python
one), caches the extension under ``<build dir>/kernels/<name>-<key>/`` (``key``: the content
hash of :func:`kernel_key`) and puts it beside the source inside each FMU, where Python's
import prefers it to the ``.py``. Without them every kernel runs as Python (slower, the same
numbers). ``QUADTRACK_KERNELS=pure`` forces the Python path.

In the source tree (this package under its own name, as in-process runs import it), this
``__init__`` puts the cache folder of each kernel whose compiled extension is there for its
current source in front of the package's ``__path__``; a stale extension is never picked
up, since the folder name carries the source's hash. Inside an FMU (the package renamed by
the build) only the extension bundled beside the source is used.
"""

from __future__ import annotations

import hashlib
import os
import sysconfig
from pathlib import Path

#: the kernels, each a module of this package
NAMES = ("plant", "smc", "mems", "access")
#: the C compiler flags of a compiled kernel: no -march=native, no FMA contraction
CFLAGS = ("-O2", "-ffp-contract=off")
HERE = Path(__file__).resolve().parent


def pure_forced() -> bool:
    """``QUADTRACK_KERNELS=pure``: never use or build a compiled kernel."""
    return os.environ.get("QUADTRACK_KERNELS", "").lower() == "pure"


def cache_root() -> Path:
    """``<$QUADTRACK_BUILD_DIR or build/fmus>/kernels``."""
    build = os.environ.get("QUADTRACK_BUILD_DIR", HERE.parent.parent / "build" / "fmus")
    return Path(build) / "kernels"


def kernel_key(name: str) -> str:
    """Content hash of what the compiled kernel ``name`` is made of that a lookup can see:
    its source, the C flags and the Python ABI (the mypyc and compiler versions are checked
    by the build, in the cache folder's stamp)."""
    digest = hashlib.sha256()
    digest.update((HERE / f"{name}.py").read_bytes() + b"\0")
    digest.update(" ".join(CFLAGS).encode() + b"\0")
    digest.update(sysconfig.get_config_var("EXT_SUFFIX").encode())
    return digest.hexdigest()[:16]


def compiled_folder(name: str) -> Path:
    """The cache folder of the compiled kernel ``name`` for its current source."""
    return cache_root() / f"{name}-{kernel_key(name)}"


def extension_name(name: str) -> str:
    return name + sysconfig.get_config_var("EXT_SUFFIX")


def describe(model_class) -> str:
    """One line naming how each kernel of ``model_class`` (its ``KERNELS``) runs, e.g.
    ``"kernels: plant compiled (mypyc)"``, for a log message at instantiation."""
    kernels = getattr(model_class, "KERNELS", ())
    if not kernels:
        return "kernels: none"
    parts = [
        f"{k.__name__.rpartition('.')[2]} {'compiled (mypyc)' if k.COMPILED else 'Python'}"
        for k in kernels
    ]
    return "kernels: " + ", ".join(parts)


def use_compiled() -> None:
    """Put the cache folder of each compiled, up-to-date kernel in front of ``__path__``
    (the source tree only; a kernel already imported stays what it is)."""
    if __name__ != "fmus.kernels" or pure_forced():
        return
    for name in NAMES:
        folder = compiled_folder(name)
        if (folder / extension_name(name)).is_file() and str(folder) not in __path__:
            __path__.insert(0, str(folder))


use_compiled()
