"""PNG plots of simulation results (matplotlib, no display needed).

A long series is drawn through its min/max envelope per pixel column (:func:`envelope`): the
PNG shows what 60,000 points would, every peak (overspeed, head rise, nadir) exactly where it
is, and draws in a fraction of the time; the CSV keeps every row."""
from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Sequence

import numpy as np

from ..exchange.atomic import atomic_path
from .results import Result

WIDTH, HEIGHT, DPI = 8.0, 2.2, 110
"""The figure's width and the height of a panel [in], and its resolution."""
COLUMNS = int(WIDTH * DPI)
"""Pixel columns across a panel (an upper bound: the axes are narrower than the figure)."""

_GROUPS = (("speed", "speed [pu]"), ("gate", "gate [pu]"), ("power", "power [pu]"),
           ("head", "head [pu]"), ("level", "tank level [pu]"),
           ("relief_valve", "relief valve [pu]"), ("deflector", "deflector [pu]"),
           ("flow", "flow [pu]"))


def _group(signal: str) -> str:
    port = signal.split(".", 1)[-1]
    for key, _ in _GROUPS:
        if key in port:
            return key
    return port


def envelope(time: np.ndarray, values: np.ndarray,
             columns: int = COLUMNS) -> tuple[np.ndarray, np.ndarray]:
    """The points of a series that a plot ``columns`` pixels wide can show: in each of
    ``columns`` equal spans of the samples, its first and last sample and its least and
    greatest, in time order (so the line through them passes through every extreme of every
    column, exactly, and joins the columns as the full series would). A series of at most four
    points a column is returned whole."""
    n = len(values)
    if n <= 4 * columns:
        return time, values
    edges = np.linspace(0, n, columns + 1).astype(int)
    keep = np.zeros(n, dtype=bool)
    keep[edges[:-1]] = keep[edges[1:] - 1] = True  # each column's first and last sample
    for start, stop in zip(edges[:-1], edges[1:]):
        span = values[start:stop]
        keep[start + int(np.argmin(span))] = keep[start + int(np.argmax(span))] = True
    return time[keep], values[keep]


def plot_result(result: Result, signals: Sequence[str], path: str | Path, title: str = "",
                reference: Result | None = None) -> Path:
    """One panel per kind of signal (speed, gate, power, head, flow), written atomically."""
    figure = result_figure(result, signals, title, reference)
    import matplotlib.pyplot as plt  # imported for the Agg backend by result_figure

    with atomic_path(path) as temp:
        figure.savefig(temp, dpi=DPI, format="png")
    plt.close(figure)
    return Path(path)


def result_figure(result: Result, signals: Sequence[str], title: str = "",
                  reference: Result | None = None):
    """The figure :func:`plot_result` writes: each series through its :func:`envelope`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    signals = list(signals) or result.names[1:]
    panels: dict[str, list[str]] = {}
    for signal in signals:
        panels.setdefault(_group(signal), []).append(signal)
    labels = dict(_GROUPS)
    figure, axes = plt.subplots(len(panels), 1, sharex=True,
                                figsize=(WIDTH, HEIGHT * len(panels)), squeeze=False)
    for axis, (group, members) in zip(axes[:, 0], panels.items()):
        for signal in members:
            axis.plot(*envelope(result.time, result[signal]), label=signal)
            if reference is not None and signal in reference.names:
                axis.plot(*envelope(reference.time, reference[signal]), "k--", linewidth=0.8,
                          label=f"{signal} (reference)")
        axis.set_ylabel(labels.get(group, group))
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("time [s]")
    if title:
        figure.suptitle(textwrap.fill(title, 100), fontsize=9)
    figure.tight_layout()
    return figure
