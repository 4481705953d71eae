"""Compiles the C of hydrofmu's master (hydrofmu/master/c: the native stepping engine and the
writer of a result's numbers) when hydrofmu is installed, as the shared library
``hydrofmu/master/_engine``, which hydrofmu/master/library.py loads with ctypes. The rest of
the project's build is in pyproject.toml.

The library is optional: without a C compiler the install goes on, and the library is compiled
on first use, or the master runs its fmpy engine and writes CSV in Python. The library carries
the hash of the sources it was compiled from, so an editable install whose C has changed since
is not fooled.
"""
import hashlib
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCES = ["hydrofmu/master/c/engine.c", "hydrofmu/master/c/shortest.c"]  # as library.py


def source_hash() -> str:
    """As hydrofmu/master/library.py's source_hash: each file's name and bytes, in order."""
    digest = hashlib.sha256()
    for source in map(Path, SOURCES):
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    return digest.hexdigest()[:16]


class BuildLibrary(build_ext):
    """Builds the engine as a plain C library for ctypes: it exports its own functions, not
    the module initialisation a Python extension would."""

    def get_export_symbols(self, ext):
        return ext.export_symbols


setup(
    ext_modules=[Extension(
        "hydrofmu.master._engine", SOURCES, include_dirs=["hydrofmu/fmu/include"],
        define_macros=[("HF_ENGINE_SOURCE", f'"{source_hash()}"')],
        # no fused multiply-add (as engine.py compiles it): the times t0 + n h, and so the
        # results, are the fmpy engine's to the bit whatever CFLAGS (-march=native) add
        extra_compile_args=["-std=c99", "-ffp-contract=off"],
        export_symbols=["hf_engine_run", "hf_engine_source", "hf_shortest_tables",
                        "hf_shortest_counts", "hf_shortest_rows", "hf_shortest_max"],
        optional=True)],
    cmdclass={"build_ext": BuildLibrary},
)
