"""``hydrofmu build``: one entry over the two backends.

* ``native`` (:mod:`hydrofmu.backends.native`): the model's C mirror compiled into the FMU,
  which any FMI host loads with nothing else installed; FMI 2.0 and 3.0, co-simulation and
  model exchange;
* ``python`` (:mod:`hydrofmu.backends.pythonfmu`): a pythonfmu FMU that runs the Python model
  itself (a team may change the model code in Python); FMI 2.0 co-simulation. pythonfmu is an
  optional dependency: without it, this backend is one error naming the extra to install.

``auto``, the default, builds the native FMU of every model that has a C implementation and
the pythonfmu FMU of the others.

Several FMUs are built at once, one per processor (:func:`build_each`): a build is mostly
its compiler's run. Each compiled binary is kept in the compile cache
(:mod:`hydrofmu.fmu.compile_cache`), so a build that compiled it before, in this process or
another, only writes the FMU.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Iterable, Iterator, Mapping

from ..fmu.packing import fmu_path
from ..fmu.toolchain import BackendMissing, BuildError
from ..registry import REGISTRY
from .native.build import build_native_fmu, has_native

BACKENDS = ("auto", "native", "python")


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


def build_workers() -> int:
    """How many FMUs :func:`build_each` builds at once: the processors this process may run
    on (an FMU's build is mostly its compiler's run, a process of its own)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def build_each(jobs: Iterable[tuple[str, Mapping[str, float] | None]],
               dest: str | Path = "fmus", backend: str = "auto", fmi_version: int = 2,
               workers: int | None = None) -> Iterator[Path]:
    """Build the FMU of each (model key, parameter values or None) into ``dest``, ``workers``
    at once (:func:`build_workers` by default), and yield their paths in the order of
    ``jobs``, each as soon as it and those before it are built. The first failure is raised
    where its FMU comes; then, as on Ctrl-C or when the caller stops, the builds not started
    are cancelled and those under way finish (each FMU is written whole or not at all)."""
    jobs = list(jobs)
    workers = max(1, min(workers or build_workers(), len(jobs) or 1))
    if workers == 1:
        for key, values in jobs:
            yield build_fmu(key, dest, values, backend, fmi_version)
        return
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="hydrofmu-build")
    try:
        futures = [pool.submit(build_fmu, key, dest, values, backend, fmi_version)
                   for key, values in jobs]
        for future in futures:
            yield future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def build(keys: Iterable[str] | None = None, dest: str | Path = "fmus",
          backend: str = "auto", fmi_version: int = 2,
          workers: int | None = None) -> list[Path]:
    """Build the named FMUs (all registered ones by default), ``workers`` at once."""
    jobs = [(key, None) for key in (list(keys) if keys else list(REGISTRY))]
    return list(build_each(jobs, dest, backend, fmi_version, workers))


def build_missing(keys: Iterable[str], dest: str | Path = "fmus",
                  backend: str = "auto") -> list[Path]:
    """Build those of the named FMUs that ``dest`` does not hold yet."""
    missing = sorted({key for key in keys if not fmu_path(key, dest).exists()})
    return list(build_each([(key, None) for key in missing], dest, backend))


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
