"""The C toolchain every FMU flavour and the master's native engine compile with: the C
compiler, the mingw-w64 cross compiler for Windows binaries, and the FMI standard headers.

The FMI 2.0.1 and 3.0 headers in ``include/`` are the Modelica Association's (2-clause BSD
licence), byte for byte as fmpy ships them: the native FMUs, the pythonfmu shim and the
native engine (at install too) compile against them, so no build needs fmpy.
"""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

FMI_HEADERS = Path(__file__).resolve().parent / "include"


class BuildError(RuntimeError):
    """An FMU could not be built (the message says which and why)."""


class BackendMissing(BuildError):
    """A backend whose optional dependency is not installed (the message names the extra)."""


def fmi_headers() -> Path:
    """The folder of the FMI 2.0.1 and 3.0 standard headers."""
    return FMI_HEADERS


def compiler() -> str:
    """The C compiler to use: ``CC``, else ``cc``, else ``gcc``."""
    found = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if found is None:
        raise BuildError("no C compiler found (set CC, or install gcc): an FMU's binary is "
                         "compiled at build time")
    return found


WINDOWS_COMPILER = "x86_64-w64-mingw32-gcc"


def windows_compiler() -> str | None:
    """The mingw-w64 cross compiler (``HYDROFMU_MINGW``, else ``x86_64-w64-mingw32-gcc``), or
    None where there is none: the FMUs are then built for Linux only."""
    return shutil.which(os.environ.get("HYDROFMU_MINGW", WINDOWS_COMPILER))


WINDOWS_MISSING = (f"Windows binaries (win64) left out: no {WINDOWS_COMPILER}; "
                   "apt-get install gcc-mingw-w64-x86-64 to build them too")


def run_compiler(command: list[str], what: str) -> None:
    """Run a compiler command; a BuildError naming ``what`` with the command and its output
    if it fails."""
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"{what} failed:\n{' '.join(command)}\n{result.stderr}")
