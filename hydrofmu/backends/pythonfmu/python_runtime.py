"""The Python a pythonfmu FMU needs, as its binary (``python_start.c``) reads it and as its
model description and documentation state it.

In a Python host the FMU runs in the host's interpreter, which must be :func:`minimum_python`
or newer and find :data:`PYTHON_MODULES`; in a host without Python the FMU's binary starts the
interpreter the FMU was built with (this one), whose executable and shared library
``resources/python.txt`` names.
"""
from __future__ import annotations

import re
import sys
import sysconfig
import tomllib
from importlib.metadata import PackageNotFoundError, metadata
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parents[2]
PYTHON_MODULES = ("numpy", "scipy")
"""The modules beyond the standard library that the model code imports."""


def python_version() -> str:
    """This interpreter's version, major.minor."""
    return f"{sys.version_info.major}.{sys.version_info.minor}"


def minimum_python() -> str:
    """The lowest Python version the model code runs on: hydrofmu's ``requires-python``."""
    try:
        requirement = metadata("hydrofmu")["Requires-Python"] or ""
    except PackageNotFoundError:  # run from a source tree
        pyproject = tomllib.loads((PACKAGE_DIR.parent / "pyproject.toml").read_text())
        requirement = pyproject["project"]["requires-python"]
    match = re.fullmatch(r"\s*>=\s*(\d+\.\d+)\s*", requirement)
    if not match:
        raise ValueError(f"requires-python {requirement!r}: expected '>=X.Y'")
    return match.group(1)


def python_library() -> str:
    """The shared library of this interpreter: its path, or its name (for the dynamic loader
    to find) when the file is not where the interpreter's configuration says."""
    name = sysconfig.get_config_var("INSTSONAME") or ""
    if ".so" not in name:  # a static build names its archive
        name = f"libpython{python_version()}.so.1.0"
    path = Path(sysconfig.get_config_var("LIBDIR") or "/") / name
    return str(path) if path.exists() else name


def python_requirements() -> str:
    """``resources/python.txt`` of a pythonfmu FMU, read by its binary (``python_start.c``):
    the lowest Python version the model code runs on, and the interpreter this FMU was built
    with, which it starts in a host that has no Python."""
    return ("# The Python this FMU needs (hydrofmu writes it; the FMU's binary reads it).\n"
            f"minimum {minimum_python()}\n"
            f"built {python_version()}\n"
            f"executable {sys.executable}\n"
            f"library {python_library()}\n"
            f"modules {' '.join(PYTHON_MODULES)}\n")


def running_text() -> str:
    """What a pythonfmu FMU needs where it runs, for its description and documentation."""
    return (f"needs Python {minimum_python()} or newer with {' and '.join(PYTHON_MODULES)} (a "
            f"Python host's own, else the Python {python_version()} it was built with) on "
            f"Linux x86-64")
