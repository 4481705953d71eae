"""The paper's time-domain figures, each from one or two scenarios: CSV and an overlay PNG.

``hydrofmu figures [NAME ...]`` runs them through the built FMUs. A figure that compares two
models (with and without surge tank, elastic and inelastic, ...) runs one scenario per model
and overlays the same signals; its CSV holds every signal of every variant, prefixed by the
variant's label.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .plot import plot_result
from .results import Result, atomic_path
from .run import co_simulate
from .scenario import load_scenario


@dataclass(frozen=True)
class Figure:
    title: str
    variants: tuple[tuple[str, str], ...]
    """(label, scenario name) per curve family"""
    signals: tuple[str, ...]


FIGURES = {
    "fig20": Figure("Fig. 20: 0.01 pu gate step, linear vs nonlinear, governor off",
                    (("", "fig20_gate_step"),),
                    ("nonlinear.mech_power", "linear.mech_power")),
    "fig21": Figure("Fig. 21: 0.2 pu gate step, linear vs nonlinear, governor off",
                    (("", "fig21_gate_step"),),
                    ("nonlinear.mech_power", "linear.mech_power")),
    "fig22": Figure("Fig. 22: 0.1 pu load increase with and without surge tank effects",
                    (("surge tank", "fig22_surge_tank"),
                     ("no surge tank", "fig22_no_surge_tank")),
                    ("rotor.speed", "turbine.mech_power", "turbine.head")),
    "fig24": Figure("Fig. 24: 0.2 pu load increase, elastic vs inelastic penstock",
                    (("elastic", "fig24_elastic"), ("inelastic", "fig24_inelastic")),
                    ("rotor.speed", "turbine.mech_power", "turbine.head")),
    "fig25": Figure("Fig. 25: total load rejection with and without travelling waves",
                    (("travelling waves", "fig25_characteristics"),
                     ("inelastic", "fig25_inelastic")),
                    ("rotor.speed", "turbine.head", "turbine.flow", "governor.gate")),
    "fig26": Figure("Fig. 26: total load rejection with gate buffering",
                    (("buffered", "fig26_buffering"),
                     ("no special devices", "fig25_characteristics")),
                    ("rotor.speed", "turbine.head", "turbine.flow", "governor.gate")),
    "fig27": Figure("Fig. 27: total load rejection with a relief valve",
                    (("relief valve", "fig27_relief_valve"),
                     ("no special devices", "fig25_characteristics")),
                    ("rotor.speed", "turbine.head", "turbine.flow", "turbine.penstock_flow",
                     "governor.gate")),
    "fig28": Figure("Fig. 28: total load rejection with a jet deflector, gate 10x slower",
                    (("jet deflector", "fig28_deflector"),
                     ("no special devices", "fig25_characteristics")),
                    ("rotor.speed", "turbine.head", "turbine.flow", "turbine.penstock_flow",
                     "governor.gate")),
}

REJECTIONS = (("fig25", "no special devices", "fig25_characteristics"),
              ("fig26", "gate buffering", "fig26_buffering"),
              ("fig27", "relief valve", "fig27_relief_valve"),
              ("fig28", "jet deflector, gate closing rate / 10", "fig28_deflector"))
"""The total load rejection studies of Figs. 25-28 (method of characteristics)."""


def _label(variant: str, signal: str) -> str:
    return f"{variant}: {signal}" if variant else signal


def run_figure(name: str, fmu_dir: str | Path = "fmus", out_dir: str | Path = "out/figures"
               ) -> tuple[Path, Path]:
    """Run a figure's scenarios; write ``<name>.csv`` and ``<name>.png``."""
    figure = FIGURES[name]
    results = {label: co_simulate(load_scenario(scenario), fmu_dir)
               for label, scenario in figure.variants}
    times = [r.time for r in results.values()]
    if any(len(t) != len(times[0]) or np.any(t != times[0]) for t in times):
        raise ValueError(f"{name}: its scenarios must share the time grid")
    names, columns = ["time"], [times[0]]
    for label, result in results.items():
        for signal in result.names[1:]:
            names.append(_label(label, signal))
            columns.append(result[signal])
    merged = Result(names, np.column_stack(columns))
    out_dir = Path(out_dir)
    csv = merged.to_csv(out_dir / f"{name}.csv")
    signals = [_label(label, s) for s in figure.signals for label in results]
    png = plot_result(merged, signals, out_dir / f"{name}.png", title=figure.title)
    return csv, png


def rejection_figures(result: Result) -> dict[str, float]:
    """Peak overspeed, peak and minimum head at the turbine, and when the peak head occurs."""
    speed, head, t = result["rotor.speed"], result["turbine.head"], result.time
    return {"peak_overspeed": float(speed.max() - 1.0), "time_of_peak_speed": float(
        t[np.argmax(speed)]), "peak_head": float(head.max()),
        "time_of_peak_head": float(t[np.argmax(head)]), "minimum_head": float(head.min())}


def run_rejections(fmu_dir: str | Path = "fmus", out_dir: str | Path = "out/rejections"
                   ) -> Path:
    """Figs. 25-28: CSV and PNG each, and one table (Markdown and CSV) of their figures."""
    out_dir = Path(out_dir)
    rows = []
    for figure, devices, scenario in REJECTIONS:
        result = co_simulate(load_scenario(scenario), fmu_dir)
        result.to_csv(out_dir / f"{figure}.csv")
        plot_result(result, load_scenario(scenario).plot_signals, out_dir / f"{figure}.png",
                    title=FIGURES[figure].title)
        rows.append((figure, devices, rejection_figures(result)))
    keys = list(rows[0][2])
    lines = ["| figure | devices | peak overspeed [pu] | at [s] | peak head [pu] | at [s] | "
             "minimum head [pu] |", "|---|---|---|---|---|---|---|"]
    for figure, devices, values in rows:
        lines.append(f"| {figure} | {devices} | {values['peak_overspeed']:.4f} | "
                     f"{values['time_of_peak_speed']:.2f} | {values['peak_head']:.4f} | "
                     f"{values['time_of_peak_head']:.2f} | {values['minimum_head']:.4f} |")
    with atomic_path(out_dir / "rejections.md") as temp:
        temp.write_text("# Total load rejection, Appendix plant (method of characteristics)\n\n"
                        + "\n".join(lines) + "\n")
    with atomic_path(out_dir / "rejections.csv") as temp:
        temp.write_text("figure,devices," + ",".join(keys) + "\n" + "".join(
            f"{figure},{devices}," + ",".join(f"{values[k]:.6g}" for k in keys) + "\n"
            for figure, devices, values in rows))
    return out_dir / "rejections.md"
