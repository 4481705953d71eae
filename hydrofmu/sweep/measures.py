"""The figures a study reports for each run, computed from its result.

Each figure is a number with a unit. A figure that does not apply to a plant (no turbine head
among the outputs, no transfer function for a model) is NaN, which is not a failure.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from ..analysis.frequency import margins
from ..analysis.transfer import governor_speed_to_gate, loop, rotor, turbine_gate_to_power
from ..master.results import Result
from ..master.scenario import Scenario
from ..models.machines.rotor import RotorIsolatedLoad
from ..registry import REGISTRY

SETTLING_BAND = 0.02
"""settled: within 2 % of the largest speed deviation from the final speed (the usual 2 %
criterion of control engineering)"""
SETTLED_TAIL = 0.1
"""a run whose speed still leaves the band in its last 10 % has not settled: NaN"""


@dataclass(frozen=True)
class Run:
    """What the figures look at: a run's result, its scenario and its start values."""

    result: Result
    scenario: Scenario
    start_values: Mapping[str, Mapping[str, float]]

    def column(self, port: str) -> np.ndarray | None:
        """The first component output called ``port`` (None if there is none)."""
        for name in self.result.names[1:]:
            if name.split(".", 1)[1] == port:
                return self.result[name]
        return None

    def component(self, test: Callable[[type], bool]) -> tuple[str, object] | None:
        """(name, model with the run's parameters) of the first component passing ``test``."""
        for name, key in self.scenario.components.items():
            model = REGISTRY[key].model
            if test(model):
                names = {f.name for f, _ in model.Parameters.fields()}
                values = {k: v for k, v in self.start_values.get(name, {}).items()
                          if k in names}
                return name, model(model.Parameters(**values))
        return None


@dataclass(frozen=True)
class Measure:
    unit: str
    description: str
    compute: Callable[[Run], float]


def _speed(run: Run) -> np.ndarray:
    speed = run.column("speed")
    if speed is None:
        raise ValueError("the plant has no speed output")
    return speed


def _extreme(port: str, largest: bool) -> Callable[[Run], float]:
    def compute(run: Run) -> float:
        values = run.column(port)
        if values is None:
            return math.nan
        return float(values.max() if largest else values.min())
    return compute


def settling_time(run: Run) -> float:
    """Seconds from the last scheduled change until the speed stays within the band of its
    final value; NaN if it has not settled by the end of the run."""
    speed, time = _speed(run), run.result.time
    start = run.scenario.events[-1].time if run.scenario.events else time[0]
    after = time >= start - 1e-9
    deviation = np.abs(speed[after] - speed[-1])
    band = SETTLING_BAND * deviation.max()
    if band == 0.0:
        return 0.0
    outside = np.nonzero(deviation > band)[0]
    times = time[after]
    settled_at = times[outside[-1] + 1] if outside.size else times[0]
    if settled_at > time[-1] - SETTLED_TAIL * (time[-1] - start):
        return math.nan
    return float(settled_at - start)


def _is_governor(model: type) -> bool:
    return {"speed"} <= {p.name for p in model.inputs} and \
        "gate" in {p.name for p in model.outputs}


def _is_turbine(model: type) -> bool:
    return "gate" in {p.name for p in model.inputs} and \
        "mech_power" in {p.name for p in model.outputs}


def phase_margin(run: Run) -> float:
    """Phase margin [deg] of the speed loop (governor, turbine, rotor) linearised about the
    run's initial operating point; NaN where a model has no transfer function."""
    governor = run.component(_is_governor)
    turbine = run.component(_is_turbine)
    unit = run.component(lambda model: issubclass(model, RotorIsolatedLoad))
    if governor is None or turbine is None or unit is None:
        return math.nan
    gate = float(run.result[f"{governor[0]}.gate"][0])
    load = float(run.result[f"{unit[0]}.elec_power"][0])
    turbine_model, unit_model = turbine[1], unit[1]
    damping = getattr(turbine_model.p, "D", 0.0) * gate + unit_model.p.D_load * load
    try:
        open_loop = loop(governor_speed_to_gate(governor[1]),
                         turbine_gate_to_power(turbine_model, gate),
                         rotor(unit_model.p.H, damping))
    except TypeError:  # a model without a transfer function here
        return math.nan
    found = margins(open_loop)
    return found.phase_margin if found.crossovers else math.nan


MEASURES: dict[str, Measure] = {
    "peak_overspeed": Measure("pu", "largest speed above rated: max(speed) - 1",
                              lambda run: float(_speed(run).max() - 1.0)),
    "speed_dip": Measure("pu", "largest speed below rated: 1 - min(speed)",
                         lambda run: float(1.0 - _speed(run).min())),
    "peak_head": Measure("pu", "largest head at the turbine", _extreme("head", True)),
    "minimum_head": Measure("pu", "smallest head at the turbine", _extreme("head", False)),
    "settling_time": Measure("s", "from the last input change until the speed stays within "
                             f"{SETTLING_BAND:.0%} of its largest deviation from the final "
                             "speed", settling_time),
    "phase_margin": Measure("deg", "of the speed loop linearised at the initial operating "
                            "point", phase_margin),
}
"""figure name -> how it is computed, in the order of the table's columns"""
