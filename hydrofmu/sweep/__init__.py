"""Parameter studies: many co-simulations of one scenario, gathered into one table.

``hydrofmu sweep STUDY`` reads a study (:mod:`.study`), runs its cases on dask or one by one
(:mod:`.runner`), computes each run's figures (:mod:`.measures`) and writes the table and its
plot (:mod:`.table`).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..backends.build import build_missing
from .runner import Interrupted, Progress, package, run_dask, run_serial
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
    pack = package(study, fmu_dir)
    progress = Progress(len(study.cases)).update if show_progress else None
    out_dir = Path(out_dir)
    try:
        rows = run_serial(pack, progress=progress) if serial else \
            run_dask(pack, scheduler, workers, progress=progress)
    except Interrupted as interrupt:  # keep the completed runs, under a name that says so
        if not interrupt.rows:
            raise KeyboardInterrupt("no run had completed") from None
        partial = write_table(study, interrupt.rows, out_dir / f"{study.name}.partial.csv")
        raise KeyboardInterrupt(f"{len(interrupt.rows)} of {len(study.cases)} runs kept in "
                                f"{partial}") from None
    table = write_table(study, rows, out_dir / f"{study.name}.csv")
    try:
        png = plot_study(study, rows, out_dir / f"{study.name}.png")
    except KeyboardInterrupt:  # every run is done and in the table: say so
        raise KeyboardInterrupt(f"all {len(rows)} runs written to {table}; the plot not "
                                "written") from None
    return SweepOutput(rows, table, png)
