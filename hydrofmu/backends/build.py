"""``hydrofmu build``: one entry over the two backends.

* ``native`` (:mod:`hydrofmu.backends.native`): the model's C mirror compiled into the FMU,
  which any FMI host loads with nothing else installed; FMI 2.0 and 3.0, co-simulation and
  model exchange;
* ``python`` (:mod:`hydrofmu.backends.pythonfmu`): a pythonfmu FMU that runs the Python model
  itself (a team may change the model code in Python); FMI 2.0 co-simulation. pythonfmu is an
  optional dependency: without it, this backend is one error naming the extra to install.

``auto``, the default, builds the native FMU of every model that has a C implementation and
the pythonfmu FMU of the others.
"""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import Iterable, Mapping

from ..fmu.packing import fmu_path
from ..fmu.toolchain import BuildError
from ..registry import REGISTRY
from .native.build import build_native_fmu, has_native

BACKENDS = ("auto", "native", "python")


class BackendMissing(BuildError):
    """A backend whose optional dependency is not installed (the message names the extra)."""


def _python_builder():
    """The pythonfmu backend's builder; BackendMissing where pythonfmu is not installed."""
    try:
        from .pythonfmu.build import build_python_fmu
    except ModuleNotFoundError as error:
        if error.name != "pythonfmu":
            raise
        raise BackendMissing("the python backend needs pythonfmu, which is not installed: "
                             'pip install "hydrofmu[pythonfmu]"') from None
    return build_python_fmu


def require_backends(keys: Iterable[str], backend: str = "auto") -> None:
    """Check, before anything is built, that the backend each model gets is installed."""
    if any(backend_of(key, backend) == "python" for key in keys):
        _python_builder()


def backend_of(key: str, backend: str = "auto") -> str:
    """The flavour ``backend`` gives model ``key``: ``native`` or ``python``."""
    if backend not in BACKENDS:
        raise BuildError(f"backend {backend!r}: expected one of {', '.join(BACKENDS)}")
    if backend == "auto":
        return "native" if has_native(key) else "python"
    return backend


def build_fmu(key: str, dest: str | Path = "fmus",
              parameter_values: Mapping[str, float] | None = None,
              backend: str = "auto", fmi_version: int = 2) -> Path:
    """Build the FMU (FMI ``fmi_version``) of registry model ``key`` into ``dest`` in the
    flavour ``backend`` gives it; returns the FMU's path. FMI 3.0 FMUs are native only."""
    if backend_of(key, backend) == "native":
        return build_native_fmu(key, dest, parameter_values, fmi_version)
    if fmi_version != 2:
        raise BuildError(f"{key}: a pythonfmu FMU is FMI 2.0 only (pythonfmu writes no FMI "
                         f"{fmi_version} binary); build FMI {fmi_version} with the native "
                         "backend")
    return _python_builder()(key, dest, parameter_values)


def build(keys: Iterable[str] | None = None, dest: str | Path = "fmus",
          backend: str = "auto") -> list[Path]:
    """Build the named FMUs (all registered ones by default)."""
    return [build_fmu(key, dest, backend=backend)
            for key in (list(keys) if keys else list(REGISTRY))]


def build_missing(keys: Iterable[str], dest: str | Path = "fmus",
                  backend: str = "auto") -> list[Path]:
    """Build those of the named FMUs that ``dest`` does not hold yet."""
    missing = sorted({key for key in keys if not fmu_path(key, dest).exists()})
    return [build_fmu(key, dest, backend=backend) for key in missing]


def build_named(parameter_sets: Iterable[tuple[str, str, Mapping[str, float]]],
                dest: str | Path) -> list[Path]:
    """Build one FMU for each (file name, model key, parameter values) into ``dest`` under that
    name (a ``.dyr`` record's ``HYGOV_101_1.fmu``), each whole or not at all; returns the
    paths in order."""
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, key, values in parameter_sets:
        with tempfile.TemporaryDirectory(prefix="hydrofmu_build_") as scratch:
            fmu = build_fmu(key, scratch, values)
            target = dest / name
            shutil.move(str(fmu), str(target))  # a whole FMU, under its own name
        paths.append(target)
    return paths
