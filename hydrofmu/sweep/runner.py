"""Running a study's cases: one by one in this process, or spread over a dask cluster.

Every case is a separate co-simulation. A process (this one, or each dask worker) extracts and
loads the study's FMUs once and keeps them; between cases it resets the instances (fmi2Reset)
and sets the case's start values, so no run sees another's state. The master steps native FMUs
with its native engine (:mod:`hydrofmu.master.engine`); a case of small models then takes
milliseconds, so a dask task runs a batch of cases (:func:`run_cases`), some eight per worker
in a study, not one: the task's own cost stays small beside its runs. The FMU files travel to the
workers as bytes (sent once per worker), so a remote cluster needs no shared file system, only
hydrofmu installed on its workers.

A case that fails (an FMU error, a figure that cannot be computed) gives a row with its error
message and NaN figures; the study goes on.
"""
from __future__ import annotations

import hashlib
import math
import signal
import sys
import tempfile
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Callable, Iterator

from ..master.cosim import CoSimulation, SimulationError
from ..master.run import scenario_fmus
from .measures import MEASURES, Run
from .study import Case, Study


@dataclass(frozen=True)
class Package:
    """What a worker needs to run any case of a study: the study and its FMUs' bytes."""

    study: Study
    fmus: dict[str, tuple[str, bytes]]
    """component name -> (FMU file name, its bytes)"""

    @cached_property
    def key(self) -> str:
        """Identifies the FMUs and their roles: equal keys can share loaded instances."""
        digest = hashlib.sha256()
        for name, (filename, data) in sorted(self.fmus.items()):
            digest.update(f"{name}={filename}:".encode())
            digest.update(hashlib.sha256(data).digest())
        return digest.hexdigest()


def package(study: Study, fmu_dir: str | Path) -> Package:
    """The study with the bytes of the FMUs of its scenario, read from ``fmu_dir``."""
    fmus = {}
    for name, path in scenario_fmus(study.scenario, fmu_dir).items():
        if not path.exists():
            raise FileNotFoundError(f"{path}: FMU of component {name!r} not found (build it: "
                                    f"hydrofmu build {study.scenario.components[name]})")
        fmus[name] = (path.name, path.read_bytes())
    return Package(study, fmus)


_LOADED: dict[str, CoSimulation] = {}
"""this process's loaded FMUs, by package key"""
_FOLDER: tempfile.TemporaryDirectory | None = None
_RUNNING = threading.Lock()
"""held while a case runs: its instances are not unloaded under it"""
load_count = 0
"""how many times this process has extracted and loaded a package's FMUs"""


def _simulation(pack: Package) -> CoSimulation:
    """This process's instances of the package's FMUs, loaded on first use."""
    global _FOLDER, load_count
    simulation = _LOADED.get(pack.key)
    if simulation is None:
        load_count += 1
        if _FOLDER is None:
            _FOLDER = tempfile.TemporaryDirectory(prefix="hydrofmu_sweep_")
        folder = Path(_FOLDER.name) / pack.key[:16]
        folder.mkdir(exist_ok=True)
        paths = {}
        for name, (filename, data) in pack.fmus.items():
            paths[name] = folder / filename
            paths[name].write_bytes(data)
        # extracted inside the process's folder too, which goes when the process ends even if
        # a case started after the study's end (a cancelled one) loaded the FMUs again
        simulation = _LOADED[pack.key] = CoSimulation(paths, unzip_root=folder)
    return simulation


def _forget(pack: Package) -> None:
    simulation = _LOADED.pop(pack.key, None)
    if simulation is not None:
        simulation.close()


def unload_all() -> None:
    """Free every package this process loaded and remove its extracted FMUs and FMU files
    from the temporary folder: nothing of a study is left behind."""
    global _FOLDER
    with _RUNNING:  # a case running in another thread (a dask worker's) finishes first
        for key in list(_LOADED):
            _LOADED.pop(key).close()
        if _FOLDER is not None:
            _FOLDER.cleanup()
            _FOLDER = None


def run_case(case: Case, pack: Package) -> dict:
    """One row of the study's table: the case's values, its figures, and its error if any."""
    study = pack.study
    row: dict = {"run": case.index, **case.values}
    row.update({figure: math.nan for figure in study.figures})
    row["error"] = ""
    row["engine"] = ""  # the master's engine, once the case has run (not in the table)
    start_values = study.start_values(case)
    with _RUNNING:
        _run(pack, study, start_values, row)
    return row


def _run(pack: Package, study: Study, start_values, row: dict) -> None:
    try:
        simulation = _simulation(pack)
        try:
            simulation.reset(start_values)
        except SimulationError:  # an instance that cannot be reset is replaced
            _forget(pack)
            simulation = _simulation(pack)
            simulation.reset(start_values)
        result = simulation.run(study.scenario.stop_time, study.scenario.step,
                                study.scenario.events)
        row["engine"] = result.engine
        run = Run(result, study.scenario, start_values)
        for figure in study.figures:
            row[figure] = MEASURES[figure].compute(run)
    except Exception as error:  # any failure is the row's, never the study's
        row["error"] = f"{type(error).__name__}: {error}".strip()


def run_cases(cases: list[Case], pack: Package) -> list[dict]:
    """Several cases in one call (one dask task): their rows, in order."""
    return [run_case(case, pack) for case in cases]


def batches(cases: list[Case], workers: int, per_worker: int = 8) -> list[list[Case]]:
    """The cases in consecutive batches, about ``per_worker`` batches for each worker (so the
    load still spreads and the progress still moves), at least one case each."""
    size = max(1, math.ceil(len(cases) / (per_worker * max(1, workers))))
    return [cases[i:i + size] for i in range(0, len(cases), size)]


class Progress:
    """A progress bar on standard error: runs done, failed, elapsed time. On a terminal it is
    redrawn in place after every run; elsewhere (a log file, CI) a line is written at every
    tenth of the study."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.done, self.failed = total, 0, 0
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.in_place = getattr(self.stream, "isatty", lambda: False)()
        self.start = time.perf_counter()

    def update(self, row: dict) -> None:
        self.done += 1
        self.failed += bool(row["error"])
        tenth = self.done * 10 // self.total > (self.done - 1) * 10 // self.total
        if not (self.in_place or tenth):
            return
        filled = round(self.width * self.done / self.total)
        elapsed = time.perf_counter() - self.start
        line = (f"[{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} "
                f"runs, {self.failed} failed, {elapsed:6.1f} s")
        if self.in_place:
            self.stream.write("\r" + line + ("\n" if self.done == self.total else ""))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a study; ``rows`` are the runs completed before it, in case order."""

    def __init__(self, rows: list[dict]):
        super().__init__()
        self.rows = rows


def run_serial(pack, progress: Callable[[dict], None] | None = None, run=run_case,
               unload: Callable[[], None] = unload_all) -> list[dict]:
    """The cases of ``pack.study`` one after the other in this process, in order, each by
    ``run(case, pack)`` (a scenario study's :func:`run_case`, or another kind's); ``unload``
    frees what the runs loaded, at the end."""
    rows = []
    try:
        for case in pack.study.cases:
            rows.append(run(case, pack))
            if progress:
                progress(rows[-1])
    except KeyboardInterrupt:
        raise Interrupted(rows) from None  # the case running is dropped, not a failure
    finally:
        unload()
    return rows


def _completed(client, pack, run_batch) -> Iterator[dict]:
    from distributed import as_completed

    shared = client.scatter(pack, broadcast=True)
    workers = len(client.scheduler_info().get("workers", ())) or 1
    futures = [client.submit(run_batch, batch, shared, pure=False)
               for batch in batches(list(pack.study.cases), workers)]
    try:
        for future in as_completed(futures):
            yield from future.result()
    finally:  # interrupted: no case starts any more
        client.cancel(futures)


@contextmanager
def _workers_ignore_ctrl_c():
    """Ctrl-C on a terminal reaches the whole process group: the local workers, started
    meanwhile, inherit an ignored SIGINT, so they neither print tracebacks nor fail the case
    they run; this process stops the study and closes them."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def run_dask(pack, scheduler: str | None = None, workers: int = 2,
             progress: Callable[[dict], None] | None = None, run_batch=run_cases,
             unload: Callable[[], None] = unload_all) -> list[dict]:
    """The cases on dask: the scheduler at ``scheduler`` (``tcp://host:8786``), or a local
    cluster of ``workers`` single-threaded processes, a batch of them per task by
    ``run_batch(cases, pack)``; ``unload`` runs on every worker at the end. Rows come back in
    case order."""
    import dask
    from distributed import Client, LocalCluster

    scratch = None
    if scheduler:
        clients = [Client(scheduler)]
    else:  # the workers' scratch space too is removed when the study ends
        scratch = tempfile.TemporaryDirectory(prefix="hydrofmu_dask_")
        with _workers_ignore_ctrl_c(), dask.config.set({"temporary-directory": scratch.name}):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=40,
                                   local_directory=scratch.name,
                                   env={"TMPDIR": scratch.name})  # all a worker extracts
        clients = [cluster, Client(cluster)]
    rows = []
    try:
        for row in _completed(clients[-1], pack, run_batch):
            rows.append(row)
            if progress:
                progress(row)
    except KeyboardInterrupt:
        raise Interrupted(sorted(rows, key=lambda row: row["run"])) from None
    finally:
        try:
            clients[-1].run(unload)  # each worker's extracted FMUs, before it stops
        except Exception:  # a worker already gone takes nothing with it but its folder
            pass
        finally:
            for closing in reversed(clients):
                closing.close()
            if scratch is not None:
                scratch.cleanup()
    return sorted(rows, key=lambda row: row["run"])
