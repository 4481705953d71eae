"""The paper's time-domain figures, each from one or two scenarios: CSV and an overlay PNG.

``hydrofmu figures [NAME ...]`` runs them through the built FMUs. A figure that compares two
models (with and without surge tank, elastic and inelastic, ...) runs one scenario per model
and overlays the same signals; its CSV holds every signal of every variant, prefixed by the
variant's label.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np

from ..registry import REGISTRY
from .operating_point import gate_for_power, steady_power
from .plot import plot_result
from ..exchange.atomic import atomic_path
from .results import Result
from .run import co_simulate
from .scenario import Scenario, load_scenario


@dataclass(frozen=True)
class Figure:
    title: str
    variants: tuple[tuple[str, str], ...]
    """(label, scenario name) per curve family"""
    signals: tuple[str, ...]
    same_initial_power: bool = False
    """the variants after the first start at the first's mechanical power: their governor's
    initial gate is solved from their turbine's steady state (:func:`same_initial_power`)"""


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
                    ("rotor.speed", "turbine.mech_power", "turbine.head"),
                    same_initial_power=True),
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


def _component(scenario: Scenario, test: Callable[[type], bool]) -> tuple[str, object]:
    """(name, model with the scenario's parameters) of its first component passing ``test``."""
    for name, key in scenario.components.items():
        model = REGISTRY[key].model
        if test(model):
            return name, model(model.Parameters(**scenario.parameters.get(name, {})))
    raise ValueError(f"scenario {scenario.name}: no component of the kind needed")


def _is_governor(model: type) -> bool:
    return "speed" in {p.name for p in model.inputs} and \
        "gate" in {p.name for p in model.outputs}


def _is_turbine(model: type) -> bool:
    return "gate" in {p.name for p in model.inputs} and \
        "mech_power" in {p.name for p in model.outputs}


def initial_power(scenario: Scenario) -> float:
    """The mechanical power a scenario with a governor starts at: its turbine at rest at the
    governor's initial gate (gate_0), rated speed."""
    (turbine_name, turbine), (_, governor) = (_component(scenario, _is_turbine),
                                              _component(scenario, _is_governor))
    return steady_power(turbine, governor.p.gate_0, scenario.inputs.get(turbine_name))


def same_initial_power(reference: Scenario, scenario: Scenario) -> Scenario:
    """``scenario`` with its governor's initial gate (gate_0) solved so that it starts at the
    mechanical power of ``reference``: a plant with and one without tunnel losses start at the
    same power at different gates (Fig. 22)."""
    target = initial_power(reference)
    (turbine_name, turbine), (governor_name, governor) = (
        _component(scenario, _is_turbine), _component(scenario, _is_governor))
    try:
        gate = gate_for_power(turbine, target, governor.p.GMIN, governor.p.GMAX,
                              scenario.inputs.get(turbine_name))
    except ValueError as error:
        raise ValueError(f"scenario {scenario.name}, the power of {reference.name}: "
                         f"{error}") from None
    parameters = {**scenario.parameters,
                  governor_name: {**scenario.parameters.get(governor_name, {}), "gate_0": gate}}
    return replace(scenario, parameters=parameters)


def figure_scenarios(name: str) -> dict[str, Scenario]:
    """A figure's scenarios by variant label, as the figure runs them."""
    figure = FIGURES[name]
    scenarios = {label: load_scenario(scenario) for label, scenario in figure.variants}
    if figure.same_initial_power:
        first = next(iter(scenarios.values()))
        scenarios = {label: scenario if scenario is first else
                     same_initial_power(first, scenario)
                     for label, scenario in scenarios.items()}
    return scenarios


def run_figure(name: str, fmu_dir: str | Path = "fmus", out_dir: str | Path = "out/figures"
               ) -> tuple[Path, Path]:
    """Run a figure's scenarios; write ``<name>.csv`` and ``<name>.png``."""
    figure = FIGURES[name]
    results = {label: co_simulate(scenario, fmu_dir)
               for label, scenario in figure_scenarios(name).items()}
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


def _peak(time: np.ndarray, values: np.ndarray) -> tuple[float, float]:
    """(value, time) of the largest value; the time is NaN when that is the last sample: the
    signal may go on rising after the run, so the peak is not reached and the value is only
    a lower bound."""
    i = int(np.argmax(values))
    return float(values[i]), float(time[i]) if i < len(values) - 1 else math.nan


def rejection_figures(result: Result) -> dict[str, float]:
    """Peak overspeed, peak and minimum head at the turbine, and when the peaks occur (NaN:
    not reached by the end of the run, see :func:`_peak`)."""
    t = result.time
    speed, speed_at = _peak(t, result["rotor.speed"])
    head, head_at = _peak(t, result["turbine.head"])
    return {"peak_overspeed": speed - 1.0, "time_of_peak_speed": speed_at, "peak_head": head,
            "time_of_peak_head": head_at, "minimum_head": float(result["turbine.head"].min())}


@dataclass(frozen=True)
class Rejection:
    """One total load rejection of Figs. 25-28 as run."""

    figure: str
    devices: str
    stop_time: float
    """s: the end of the run, by which an extreme not reached was not reached"""
    figures: dict[str, float]
    """from :func:`rejection_figures`"""

    def value(self, key: str, time_key: str | None = None) -> str:
        """A figure as the tables write it: a lower bound (>=) if it is a peak not reached."""
        text = f"{self.figures[key]:.4f}"
        return text if time_key is None or not math.isnan(self.figures[time_key]) \
            else ">= " + text

    def time(self, time_key: str) -> str:
        """When a peak occurs [s], or that it is not reached by the end of the run."""
        at = self.figures[time_key]
        return f"not reached by t = {self.stop_time:g} s" if math.isnan(at) else f"{at:.2f}"


def simulate_rejections(fmu_dir: str | Path = "fmus", out_dir: str | Path = "out/rejections"
                        ) -> list[Rejection]:
    """Run Figs. 25-28; write each one's CSV and PNG."""
    out_dir = Path(out_dir)
    rejections = []
    for figure, devices, name in REJECTIONS:
        scenario = load_scenario(name)
        result = co_simulate(scenario, fmu_dir)
        result.to_csv(out_dir / f"{figure}.csv")
        plot_result(result, scenario.plot_signals, out_dir / f"{figure}.png",
                    title=FIGURES[figure].title)
        rejections.append(Rejection(figure, devices, scenario.stop_time,
                                    rejection_figures(result)))
    return rejections


REJECTION_COLUMNS = ("peak overspeed [pu]", "at [s]", "peak head [pu]", "at [s]",
                     "minimum head [pu]")
"""the figures of a rejection as the Markdown tables head them"""


def rejection_cells(rejection: Rejection) -> list[str]:
    """The Markdown cells of REJECTION_COLUMNS."""
    return [rejection.value("peak_overspeed", "time_of_peak_speed"),
            rejection.time("time_of_peak_speed"),
            rejection.value("peak_head", "time_of_peak_head"),
            rejection.time("time_of_peak_head"),
            rejection.value("minimum_head")]


def write_rejection_table(rejections: list[Rejection], out_dir: str | Path = "out/rejections"
                          ) -> Path:
    """``rejections.md`` and ``rejections.csv``: one row per figure; a peak not reached by
    the end of the run is a lower bound (>=) in the Markdown and has no time in the CSV."""
    out_dir = Path(out_dir)
    lines = ["| figure | devices | " + " | ".join(REJECTION_COLUMNS) + " |",
             "|---" * (2 + len(REJECTION_COLUMNS)) + "|"]
    lines += [f"| {r.figure} | {r.devices} | " + " | ".join(rejection_cells(r)) + " |"
              for r in rejections]
    with atomic_path(out_dir / "rejections.md") as temp:
        temp.write_text("# Total load rejection, Appendix plant (method of characteristics)\n\n"
                        + "\n".join(lines) + "\n")
    keys = list(rejections[0].figures)
    with atomic_path(out_dir / "rejections.csv") as temp:
        with open(temp, "w", newline="") as stream:
            writer = csv.writer(stream)  # quotes the devices' "jet deflector, gate ..."
            writer.writerow(["figure", "devices", *keys])
            writer.writerows([r.figure, r.devices, *("" if math.isnan(r.figures[k]) else
                                                     f"{r.figures[k]:.6g}" for k in keys)]
                             for r in rejections)
    return out_dir / "rejections.md"


def run_rejections(fmu_dir: str | Path = "fmus", out_dir: str | Path = "out/rejections"
                   ) -> Path:
    """Figs. 25-28: CSV and PNG each, and one table (Markdown and CSV) of their figures."""
    return write_rejection_table(simulate_rejections(fmu_dir, out_dir), out_dir)
