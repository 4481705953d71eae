"""A grid study's files: ``<name>.csv`` written whole (or ``<name>.partial.csv`` with the rows
computed before a failure or Ctrl-C) and ``<name>.png`` (every generator's speed; each unit's
mechanical power, gate, head and surge tank level), with a progress bar on standard error."""
from __future__ import annotations

import sys
import textwrap
import time
from dataclasses import dataclass
from pathlib import Path

from ..exchange.atomic import atomic_path
from ..master.results import Result, partial_results_kept
from .coupling import run_grid
from .study import GridStudy

UNIT_SIGNALS = ("mech_power", "gate", "head", "tank_level")
"""Each unit's outputs drawn, where it has them (a surge tank's level shows its slow swing)."""


@dataclass(frozen=True)
class GridOutput:
    result: Result
    csv: Path
    png: Path | None


class ProgressBar:
    """Simulated time done, on a terminal redrawn in place, elsewhere a line every tenth."""

    def __init__(self, stop_time: float, stream=None, width: int = 30):
        self.stop_time, self.width = stop_time, width
        self.stream = stream if stream is not None else sys.stderr
        self.in_place = getattr(self.stream, "isatty", lambda: False)()
        self.start, self.tenths = time.perf_counter(), 0

    def __call__(self, fraction: float) -> None:
        tenths = int(fraction * 10 + 1e-9)
        if not self.in_place and tenths == self.tenths:
            return
        self.tenths = tenths
        filled = round(self.width * fraction)
        line = (f"[{'#' * filled}{'.' * (self.width - filled)}] t = "
                f"{fraction * self.stop_time:7.2f} of {self.stop_time:g} s, "
                f"{time.perf_counter() - self.start:6.1f} s")
        end = "\n" if fraction >= 1 or not self.in_place else ""
        self.stream.write(("\r" if self.in_place else "") + line + end)
        self.stream.flush()


LEGEND_LINES = 12
"""a panel with more lines than this names them in the CSV only"""


def plot_grid(result: Result, path: str | Path, title: str = "") -> Path:
    """Speeds of every generator in one panel; one panel per unit signal kind."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = [n for n in result.names if n.startswith("omega_")
              and result[n][0] > 0]  # a generator out of service has no speed
    panels = [("generator speed [pu]", speeds)]
    for signal in UNIT_SIGNALS:
        members = [n for n in result.names if n.endswith(f".{signal}")]
        if members:
            panels.append((f"{signal.replace('_', ' ')} [pu, machine base]", members))
    figure, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(8, 2.4 * len(panels)),
                                squeeze=False)
    for axis, (label, members) in zip(axes[:, 0], panels):
        for name in members:
            axis.plot(result.time, result[name], label=name.replace("omega_", "generator "))
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
        if len(members) <= LEGEND_LINES:
            axis.legend(fontsize=7, loc="best")
        else:  # a legend of a case's every generator would cover the panel
            axis.set_title(f"{len(members)} series (named in the CSV)", fontsize=7, loc="left")
    axes[-1, 0].set_xlabel("time [s]")
    if title:
        figure.suptitle("\n".join(textwrap.wrap(" ".join(title.split()), 110)), fontsize=8)
    figure.tight_layout()
    with atomic_path(path) as temp:
        figure.savefig(temp, dpi=100, format="png")
    plt.close(figure)
    return Path(path)


def run_grid_study(study: GridStudy, fmu_dir: str | Path = "fmus",
                   out_dir: str | Path = "out", andes_models: bool = False, plot: bool = True,
                   progress: bool = True, run=run_grid) -> GridOutput:
    """Run a grid study and write its CSV (and PNG). A failure or Ctrl-C keeps the rows
    computed in ``<name>.partial.csv`` and says so in the error. ``run``: how
    (:func:`~hydrofmu.grid.coupling.run_grid`'s arguments; a federation's run)."""
    out_dir = Path(out_dir)
    bar = ProgressBar(study.stop_time) if progress else None
    with partial_results_kept(out_dir / f"{study.name}.partial.csv"):
        result = run(study, fmu_dir, andes_models=andes_models, progress=bar,
                     report=lambda note: print(f"note: {note}", file=sys.stderr))
    csv = result.to_csv(out_dir / f"{study.name}.csv")
    png = plot_grid(result, out_dir / f"{study.name}.png", study.description) if plot else None
    return GridOutput(result, csv, png)
