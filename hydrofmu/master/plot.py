"""PNG plots of simulation results (matplotlib, no display needed)."""
from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Sequence

from ..exchange.atomic import atomic_path
from .results import Result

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


def plot_result(result: Result, signals: Sequence[str], path: str | Path, title: str = "",
                reference: Result | None = None) -> Path:
    """One panel per kind of signal (speed, gate, power, head, flow), written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    signals = list(signals) or result.names[1:]
    panels: dict[str, list[str]] = {}
    for signal in signals:
        panels.setdefault(_group(signal), []).append(signal)
    labels = dict(_GROUPS)
    figure, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(8, 2.2 * len(panels)),
                                squeeze=False)
    for axis, (group, members) in zip(axes[:, 0], panels.items()):
        for signal in members:
            axis.plot(result.time, result[signal], label=signal)
            if reference is not None and signal in reference.names:
                axis.plot(reference.time, reference[signal], "k--", linewidth=0.8,
                          label=f"{signal} (reference)")
        axis.set_ylabel(labels.get(group, group))
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("time [s]")
    if title:
        figure.suptitle(textwrap.fill(title, 100), fontsize=9)
    figure.tight_layout()
    with atomic_path(path) as temp:
        figure.savefig(temp, dpi=110, format="png")
    plt.close(figure)
    return Path(path)
