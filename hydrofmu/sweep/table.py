"""A study's table (CSV, one row per run) and its plot (PNG)."""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..harness.results import atomic_path, shortest
from .measures import MEASURES
from .study import Study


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
    """The rows of a study table: numbers as float (empty: NaN), run as int, error as str."""
    rows = []
    with open(path, newline="") as stream:
        for record in csv.DictReader(stream):
            row: dict = {}
            for name, text in record.items():
                if name == "run":
                    row[name] = int(text)
                elif name == "error":
                    row[name] = text
                else:
                    row[name] = float(text) if text else math.nan
            rows.append(row)
    return rows


def plot_study(study: Study, rows: list[dict], path: str | Path) -> Path:
    """A heat map of one figure over two grid parameters (a scatter plot for random samples,
    or a line over one parameter); failed or undefined runs are left blank."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure_name = study.plot.get("figure", study.figures[0])
    x = study.plot.get("x", study.parameters[0])
    y = study.plot.get("y", study.parameters[1] if len(study.parameters) > 1 else None)
    label = f"{figure_name} [{MEASURES[figure_name].unit}]"
    values = np.array([row[figure_name] for row in rows], dtype=float)
    xs = np.array([row[x] for row in rows], dtype=float)
    figure, axis = plt.subplots(figsize=(7, 5))
    if y is None:
        order = np.argsort(xs)
        axis.plot(xs[order], values[order], "o-")
        axis.set_ylabel(label)
    else:
        ys = np.array([row[y] for row in rows], dtype=float)
        if study.design == "grid":
            _heat_map(figure, axis, xs, ys, values, label)
        else:
            points = axis.scatter(xs, ys, c=values, cmap="viridis")
            figure.colorbar(points, ax=axis, label=label)
        axis.set_ylabel(y)
    axis.set_xlabel(x)
    failed = sum(bool(row["error"]) for row in rows)
    axis.set_title(f"{study.name}: {figure_name}" + (f" ({failed} runs failed)" if failed
                                                     else ""), fontsize=10)
    figure.tight_layout()
    with atomic_path(path) as temp:
        figure.savefig(temp, dpi=110, format="png")
    plt.close(figure)
    return Path(path)


def _heat_map(figure, axis, xs, ys, values, label) -> None:
    """Cells of the grid coloured by value, each labelled; other swept parameters, if any,
    are averaged over."""
    x_values, y_values = np.unique(xs), np.unique(ys)
    grid = np.full((len(y_values), len(x_values)), np.nan)
    for i, yv in enumerate(y_values):
        for j, xv in enumerate(x_values):
            cell = values[(xs == xv) & (ys == yv)]
            if cell.size and not np.all(np.isnan(cell)):
                grid[i, j] = np.nanmean(cell)
    image = axis.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    axis.set_xticks(range(len(x_values)), [f"{v:g}" for v in x_values])
    axis.set_yticks(range(len(y_values)), [f"{v:g}" for v in y_values])
    for i in range(len(y_values)):
        for j in range(len(x_values)):
            if not np.isnan(grid[i, j]):
                axis.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center", fontsize=7,
                          color="white")
    figure.colorbar(image, ax=axis, label=label)
