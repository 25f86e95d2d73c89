"""A cure for the exit-order bug of pythonfmu 0.7.0's library (Linux), applied by the FMI
adapter (``fmus.fmi.fmi2``) at instantiation, after initialization and at terminate.
pythonfmu3 0.3.4's library has the same global ``pyState``, the same library destructor and
the same ``finalizePythonInterpreter``: the FMI 3.0 adapter applies the same cure.

Its library keeps the interpreter's lifetime in a global ``std::shared_ptr<PyState> pyState``
and resets it in a library destructor, ``__attribute__((destructor)) onLibraryUnload() ->
finalizePythonInterpreter() { pyState = nullptr; }``. A library that is still loaded when the
process exits (every pythonfmu library: its STB_GNU_UNIQUE symbols make it unloadable) sees
its static destructors (registered with __cxa_atexit at load) run first, in exit()'s
__run_exit_handlers: ``~shared_ptr`` frees the control block and leaves the pointer in
place. The destructor then runs in _dl_fini and ``pyState = nullptr`` decrements the use
count inside the freed block: a 4-byte write into free memory (valgrind: "Invalid read of
size 4 at finalizePythonInterpreter ... inside a block of size 128 free'd ... alloc'd by
pythonfmu::createInstance"). When that chunk sits in a bin, the write corrupts its ``bk``
link and a later free() aborts ("corrupted double-linked list", e.g. in libgfortran's exit
handler _gfortrani_close_units). Where this library owns the interpreter (a non-Python
host), the same static destructor also runs Py_Finalize after the C++ static destructors of
extension modules loaded later (scipy's _uarray) have released their objects without the
GIL, and Py_FinalizeEx crashes collecting them.

The cure from the FMU's side: register the library's own ``finalizePythonInterpreter`` with
``__cxa_atexit`` after the libraries it needs are loaded. exit() runs those handlers last in,
first out, so it runs before the static destructors registered earlier: ``pyState`` is reset
while its control block is alive (the destructor and _dl_fini then find an empty pointer),
and a non-Python host finalizes its interpreter before any extension module's statics are
torn down, the same order as in a Python process. In a Python host the interpreter belongs
to the host (pythonfmu never finalizes it) and the handler only frees the PyState. The
library is held open (dlopen refcount) so that the registered address stays valid.
"""

from __future__ import annotations

import ctypes
import glob
import os
import sys

_exit_guarded: dict[str, ctypes.CDLL] = {}
# library path -> len(sys.modules) at its last registration: a handler is registered again
# only after new modules (possibly extension libraries) were imported.
_exit_guard_epoch: dict[str, int] = {}
_exit_guard_registrations = 0  # how many handlers were registered in this process (tests)
_BINARY_FOLDERS = ("linux64", "x86_64-linux")


def _loaded_fmu_library(resources: str | None) -> tuple[str, ctypes.CDLL] | None:
    """``(path, handle)`` of the loaded pythonfmu library of the FMU at ``resources``."""
    if not resources or not sys.platform.startswith("linux"):
        return None
    root = os.path.dirname(os.path.normpath(resources))
    # FMI 2.0 (pythonfmu) binaries are in linux64, FMI 3.0 (pythonfmu3) ones in x86_64-linux
    found = [glob.glob(os.path.join(root, "binaries", f, "*.so")) for f in _BINARY_FOLDERS]
    for path in sorted(p for paths in found for p in paths):
        if path in _exit_guarded:
            return path, _exit_guarded[path]
        try:
            # RTLD_NOLOAD: a handle to the copy the host loaded, never a second copy.
            library = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
        except OSError:
            continue
        if hasattr(library, "finalizePythonInterpreter"):
            _exit_guarded[path] = library
            return path, library
    return None


def guard_library_exit(resources: str | None) -> bool:
    """Register the FMU library's ``finalizePythonInterpreter`` to run early at process exit.

    Called at instantiation, after the model is set up and at ``terminate``, so that the
    handler is registered after every extension module the model loaded (last in, first
    out); it is registered again only if modules were imported since. Calling
    ``finalizePythonInterpreter`` more than once is harmless (the pointer is empty then).
    Returns whether a handler is registered (False off Linux or outside an FMU library).
    """
    global _exit_guard_registrations
    found = _loaded_fmu_library(resources)
    if found is None:
        return False
    path, library = found
    if _exit_guard_epoch.get(path) == len(sys.modules):
        return True
    cxa_atexit = getattr(ctypes.CDLL(None), "__cxa_atexit")
    cxa_atexit.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    cxa_atexit.restype = ctypes.c_int
    handler = ctypes.cast(library.finalizePythonInterpreter, ctypes.c_void_p)
    if cxa_atexit(handler, None, None) != 0:
        return False
    _exit_guard_epoch[path] = len(sys.modules)
    _exit_guard_registrations += 1
    return True
