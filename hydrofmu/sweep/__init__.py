"""Parameter studies: many co-simulations of one scenario, gathered into one table.

``hydrofmu sweep STUDY`` reads a study (:mod:`.study`), runs its cases on dask or one by one
(:mod:`.runner`), computes each run's figures (:mod:`.measures`) and writes the table and its
plot (:mod:`.table`).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..backends.build import build_missing
from .runner import (Interrupted, Progress, package, run_case, run_cases, run_dask, run_serial,
                     unload_all)
from .study import load_study
from .table import plot_study, write_table


@dataclass(frozen=True)
class SweepOutput:
    rows: list[dict]
    table: Path
    png: Path


def sweep(study_path: str | Path, fmu_dir: str | Path = "fmus", out_dir: str | Path = "out",
          scheduler: str | None = None, workers: int = 2, serial: bool = False,
          show_progress: bool = True) -> SweepOutput:
    """Run a study and write ``<out_dir>/<name>.csv`` and ``.png``; FMUs of the scenario that
    are not in ``fmu_dir`` are built first. On Ctrl-C the completed runs are written to
    ``<name>.partial.csv`` and a KeyboardInterrupt saying so is raised."""
    study = load_study(study_path)
    build_missing(study.scenario.components.values(), fmu_dir)
    return run_study(study, package(study, fmu_dir), out_dir, plot_study, scheduler=scheduler,
                     workers=workers, serial=serial, show_progress=show_progress)


def run_study(study, pack, out_dir: str | Path, plot, scheduler: str | None = None,
              workers: int = 2, serial: bool = False, show_progress: bool = True,
              run=run_case, run_batch=run_cases, unload=unload_all) -> SweepOutput:
    """The cases of ``pack`` (a study's and what its runs need) on dask or one by one, each
    by ``run`` (``run_batch`` for a batch), then the table and ``plot(study, rows, path)``;
    ``unload`` frees what the runs loaded. For a scenario study and a grid study's sweep
    alike; Ctrl-C keeps the completed runs in ``<name>.partial.csv``."""
    progress = Progress(len(study.cases)).update if show_progress else None
    out_dir = Path(out_dir)
    try:
        rows = run_serial(pack, progress, run=run, unload=unload) if serial else \
            run_dask(pack, scheduler, workers, progress, run_batch=run_batch, unload=unload)
    except Interrupted as interrupt:  # keep the completed runs, under a name that says so
        if not interrupt.rows:
            raise KeyboardInterrupt("no run had completed") from None
        partial = write_table(study, interrupt.rows, out_dir / f"{study.name}.partial.csv")
        raise KeyboardInterrupt(f"{len(interrupt.rows)} of {len(study.cases)} runs kept in "
                                f"{partial}") from None
    table = write_table(study, rows, out_dir / f"{study.name}.csv")
    try:
        png = plot(study, rows, out_dir / f"{study.name}.png")
    except KeyboardInterrupt:  # every run is done and in the table: say so
        raise KeyboardInterrupt(f"all {len(rows)} runs written to {table}; the plot not "
                                "written") from None
    return SweepOutput(rows, table, png)
