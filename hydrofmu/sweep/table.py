"""A study's table (CSV, one row per run) and its plot (PNG)."""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..exchange.atomic import atomic_path
from ..master.results import shortest
from .measures import MEASURES
from .study import Study, unit_of


def columns(study: Study) -> list[str]:
    """run, the swept parameters, the figures, error."""
    return ["run", *study.parameters, *study.figures, "error"]


def write_table(study: Study, rows: list[dict], path: str | Path) -> Path:
    """Write the rows as CSV, whole or not at all; numbers as the shortest text that reads
    back exactly (``repr``), failed runs with their error and empty figures."""
    with atomic_path(path) as temp:
        with open(temp, "w", newline="") as stream:
            writer = csv.writer(stream)
            writer.writerow(columns(study))
            for row in rows:
                writer.writerow([_cell(row[name]) for name in columns(study)])
    return Path(path)


def _cell(value) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else shortest(value)
    return str(value)


def read_table(path: str | Path) -> list[dict]:
    """The rows of a study table: numbers as float (empty: NaN), run as int, error and other
    text as str."""
    rows = []
    with open(path, newline="") as stream:
        for record in csv.DictReader(stream):
            row: dict = {}
            for name, text in record.items():
                if name == "run":
                    row[name] = int(text)
                elif name == "error":
                    row[name] = text
                elif not text:
                    row[name] = math.nan
                else:  # a number, or a case's name (a grid sweep's contingency)
                    try:
                        row[name] = float(text)
                    except ValueError:
                        row[name] = text
            rows.append(row)
    return rows


FAILED, UNSTABLE, NOT_SETTLED = "failed", "unstable", "not settled"
"""What a run's figures say of it beside their values (see :func:`run_status`)."""
_MARKS = {UNSTABLE: ("xx", "unstable (phase margin < 0)"),
          NOT_SETTLED: ("//", "not settled (no settling time by the end of the run)"),
          FAILED: ("..", "failed (see the table's error)")}
"""hatch and legend text of each status; the worst first"""


def run_status(row: dict) -> str:
    """FAILED (the run stopped with an error), UNSTABLE (the speed loop linearised at the
    initial operating point has a negative phase margin), NOT_SETTLED (the speed still
    leaves its settling band near the end: an empty settling_time), or "" for a run whose
    figures compare as they are. Judged from the figures the table has: a study without
    phase_margin or settling_time cannot tell."""
    if row["error"]:
        return FAILED
    if row.get("phase_margin", math.nan) < 0:
        return UNSTABLE
    if "settling_time" in row and math.isnan(row["settling_time"]):
        return NOT_SETTLED
    return ""


def _worst(statuses) -> str:
    """The status of several runs averaged into one cell: the worst of theirs."""
    for status in (FAILED, UNSTABLE, NOT_SETTLED):
        if status in statuses:
            return status
    return ""


def axis_label(study: Study, key: str) -> str:
    """``component.name [unit]``, in the unit the study's values are in (:func:`unit_of`)."""
    return f"{key} [{unit_of(study.scenario, key)}]"


def plot_study(study: Study, rows: list[dict], path: str | Path) -> Path:
    """Write :func:`study_figure` as a PNG, whole or not at all."""
    figure = study_figure(study, rows)
    with atomic_path(path) as temp:
        figure.savefig(temp, dpi=110, format="png")
    _plt().close(figure)
    return Path(path)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def study_figure(study: Study, rows: list[dict]):
    """A heat map of one figure over two grid parameters (a scatter plot for random samples,
    or a line over one parameter), axes labelled with their units. Runs that failed, are
    unstable or have not settled (:func:`run_status`) are marked as such and left out of the
    colour scale, so that a low overspeed of a loop that never settles does not look best."""
    from matplotlib.patches import Patch

    plt = _plt()
    figure_name = study.plot.get("figure", study.figures[0])
    x = study.plot.get("x", study.parameters[0])
    y = study.plot.get("y", study.parameters[1] if len(study.parameters) > 1 else None)
    label = f"{figure_name} [{MEASURES[figure_name].unit}]"
    values = np.array([row[figure_name] for row in rows], dtype=float)
    statuses = np.array([run_status(row) for row in rows], dtype=object)
    xs = np.array([row[x] for row in rows], dtype=float)
    figure, axis = plt.subplots(figsize=(7, 5.5))
    if y is None:
        _line(axis, xs, values, statuses)
        axis.set_ylabel(label)
    else:
        ys = np.array([row[y] for row in rows], dtype=float)
        if study.design == "grid":
            _heat_map(figure, axis, xs, ys, values, statuses, label)
        else:
            _scatter(figure, axis, xs, ys, values, statuses, label)
        axis.set_ylabel(axis_label(study, y))
    axis.set_xlabel(axis_label(study, x))
    shown = [status for status in _MARKS if status in statuses]
    if shown:
        axis.legend(handles=[Patch(facecolor="lightgrey", edgecolor="k", hatch=_MARKS[s][0],
                                   label=_MARKS[s][1]) for s in shown],
                    loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=7, ncol=2)
    judged = {"phase_margin", "settling_time"} & set(study.figures)
    failed = int(np.sum(statuses == FAILED))
    axis.set_title(f"{study.name}: {figure_name}"
                   + (f" ({failed} run{'' if failed == 1 else 's'} failed)" if failed else "")
                   + ("" if judged else "\nstability not judged (the study has neither "
                                        "phase_margin nor settling_time)"), fontsize=10)
    figure.tight_layout()
    return figure


def _line(axis, xs, values, statuses) -> None:
    order = np.argsort(xs)
    axis.plot(xs[order], values[order], "o-", color="C0")
    for status, (hatch, _) in _MARKS.items():
        marked = statuses == status
        if status == FAILED:
            for xv in xs[marked]:
                axis.axvline(xv, color="grey", linestyle="--", linewidth=0.8)
        elif marked.any():
            axis.scatter(xs[marked], values[marked], s=120, facecolor="lightgrey",
                         edgecolor="k", hatch=hatch, zorder=3)


def _scatter(figure, axis, xs, ys, values, statuses, label) -> None:
    good = statuses == ""
    points = axis.scatter(xs[good], ys[good], c=values[good], cmap="viridis")
    figure.colorbar(points, ax=axis, label=label)
    for status, (hatch, _) in _MARKS.items():
        marked = statuses == status
        if marked.any():
            axis.scatter(xs[marked], ys[marked], s=120, facecolor="lightgrey",
                         edgecolor="k", hatch=hatch)


def heat_map_cells(xs, ys, values, statuses) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                      np.ndarray]:
    """The grid of a heat map: x values, y values, each cell's value (the mean over any other
    swept parameters; NaN where none) and status (the worst of its runs')."""
    x_values, y_values = np.unique(xs), np.unique(ys)
    grid = np.full((len(y_values), len(x_values)), np.nan)
    status = np.full(grid.shape, "", dtype=object)
    for i, yv in enumerate(y_values):
        for j, xv in enumerate(x_values):
            here = (xs == xv) & (ys == yv)
            cell = values[here]
            status[i, j] = _worst(set(statuses[here]))
            if cell.size and not np.all(np.isnan(cell)) and status[i, j] != FAILED:
                grid[i, j] = np.nanmean(cell)
    return x_values, y_values, grid, status


def _heat_map(figure, axis, xs, ys, values, statuses, label) -> None:
    """Cells of the grid coloured by value, each labelled; the marked ones grey and hatched,
    with their status and value written in them."""
    from matplotlib.patches import Rectangle

    x_values, y_values, grid, status = heat_map_cells(xs, ys, values, statuses)
    image = axis.imshow(np.where(status == "", grid, np.nan), origin="lower", aspect="auto",
                        cmap="viridis")
    axis.set_xticks(range(len(x_values)), [f"{v:g}" for v in x_values])
    axis.set_yticks(range(len(y_values)), [f"{v:g}" for v in y_values])
    for i in range(len(y_values)):
        for j in range(len(x_values)):
            value = "" if np.isnan(grid[i, j]) else f"{grid[i, j]:.3g}"
            if status[i, j]:
                axis.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, facecolor="lightgrey",
                                         edgecolor="k", linewidth=0.5,
                                         hatch=_MARKS[status[i, j]][0]))
                axis.text(j, i, f"{status[i, j]}\n{value}".strip(), ha="center", va="center",
                          fontsize=7, color="k",
                          bbox={"facecolor": "white", "edgecolor": "none", "pad": 1})
            elif value:
                light = image.norm(grid[i, j]) > 0.5  # viridis: yellow above the middle
                axis.text(j, i, value, ha="center", va="center", fontsize=7,
                          color="k" if light else "white")
    figure.colorbar(image, ax=axis, label=label)
