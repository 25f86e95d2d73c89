"""The one compiled part of the master, built at install: ``orchestrator.engine._tickloop``
(the tick loop in C, ``orchestrator/engine/native.py``). Optional: without a C compiler the
install goes on and the master runs its Python loop (the same results), said once here."""

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

#: No FMA contraction and no -march=native: the loop's arithmetic (source * factor + offset,
#: start + k * step) must round as Python's does.
CFLAGS = ["-O2", "-ffp-contract=off"]


class OptionalBuildExt(build_ext):
    """Build the loop if a compiler is there; otherwise one line, and the install goes on."""

    def run(self):
        try:
            super().run()
        except Exception as error:  # noqa: BLE001 - no compiler: the Python loop
            print(f"warning: the compiled tick loop was not built ({error}); the master "
                  "runs its Python loop (the same results, slower)")

    def build_extension(self, ext):
        try:
            super().build_extension(ext)
        except Exception as error:  # noqa: BLE001 - no compiler: the Python loop
            print(f"warning: {ext.name} was not built ({error}); the master runs its "
                  "Python loop (the same results, slower)")


setup(
    ext_modules=[
        Extension(
            "orchestrator.engine._tickloop",
            ["orchestrator/engine/_tickloop.c"],
            extra_compile_args=CFLAGS,
            optional=True,
        )
    ],
    cmdclass={"build_ext": OptionalBuildExt},
)
