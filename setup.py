"""Compiles the native stepping engine of hydrofmu's master (hydrofmu/master/c/engine.c) when
hydrofmu is installed, as the shared library ``hydrofmu/master/_engine``, which
hydrofmu/master/engine.py loads with ctypes. The rest of the project's build is in
pyproject.toml.

The library is optional: without a C compiler the install goes on, and the engine is compiled
on first use, or the master runs its fmpy engine. The library carries the hash of the source
it was compiled from, so an editable install whose engine.c has changed since is not fooled.
"""
import hashlib
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = "hydrofmu/master/c/engine.c"
SOURCE_HASH = hashlib.sha256(Path(SOURCE).read_bytes()).hexdigest()[:16]  # as engine.py


class BuildLibrary(build_ext):
    """Builds the engine as a plain C library for ctypes: it exports its own functions, not
    the module initialisation a Python extension would."""

    def get_export_symbols(self, ext):
        return ext.export_symbols


setup(
    ext_modules=[Extension(
        "hydrofmu.master._engine", [SOURCE], include_dirs=["hydrofmu/fmu/include"],
        define_macros=[("HF_ENGINE_SOURCE", f'"{SOURCE_HASH}"')],
        # no fused multiply-add (as engine.py compiles it): the times t0 + n h, and so the
        # results, are the fmpy engine's to the bit whatever CFLAGS (-march=native) add
        extra_compile_args=["-std=c99", "-ffp-contract=off"],
        export_symbols=["hf_engine_run", "hf_engine_source"],
        optional=True)],
    cmdclass={"build_ext": BuildLibrary},
)
