"""The coupled run: ANDES's grid and hydrofmu's FMUs, exchanging values every communication step.

**Coupling scheme** (Jacobi, both sides from the same instant). At each communication point
``t_n = n h``, with ANDES's state and the FMUs' outputs both at ``t_n``:

1. each unit's ``mech_power`` (machine base) times Sn/Sb becomes its generator's mechanical
   power, held over the step;
2. ANDES advances its whole grid from ``t_n`` to ``t_n + h`` (its fixed step, ``h`` by
   default);
3. each unit's FMUs advance from ``t_n`` to ``t_n + h`` with the generator's speed at ``t_n``
   held on every ``speed`` input.

Holding each side's input over a step is a zero-order hold: the error of the coupled run is of
first order in ``h`` (it halves when ``h`` is halved; tests/test_grid.py shows it at 10, 5 and
2.5 ms). With no disturbance both sides start in steady state (the units at the generators'
power-flow powers, :mod:`hydrofmu.grid.operating_point`) and stay there.
"""
from __future__ import annotations

from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..fmu.packing import fmu_path
from ..master.batch import Batch
from ..master.cosim import CoSimulation, SimulationError
from ..master.results import Result
from ..params import ParameterError
from ..registry import REGISTRY
from .andes_case import GridCase, GridError
from .andes_hygov import ANDES_DEFAULTS, pss_e_parameters
from .operating_point import unit_start_values
from .study import GridStudy, HydroUnit


@dataclass
class _CoupledUnit:
    unit: HydroUnit
    simulation: CoSimulation
    speed_inputs: list[str]
    power_output: str
    machine_to_system: float


def _speed_inputs(unit: HydroUnit) -> list[str]:
    return [f"{name}.speed" for name, key in unit.components.items()
            if "speed" in {p.name for p in REGISTRY[key].model.inputs}]


def _power_output(unit: HydroUnit) -> str:
    name, = (name for name, key in unit.components.items()
             if "mech_power" in {p.name for p in REGISTRY[key].model.outputs})
    return f"{name}.mech_power"


def andes_hygov_device(unit: HydroUnit) -> tuple[str, dict]:
    """ANDES's own HYGOV on the unit's generator, with the unit's parameters."""
    return "HYGOV", {**ANDES_DEFAULTS, **unit.andes_hygov, "syn": unit.generator,
                     "idx": f"hydrofmu_{unit.name}", "name": unit.name}


def run_grid(study: GridStudy, fmu_dir: str | Path = "fmus", andes_models: bool = False,
             andes_step: float | None = None,
             progress: Callable[[float], None] | None = None) -> Result:
    """Run a grid study. Columns: ``time``, ``omega_<idx>`` per generator (speed, pu), and each
    unit's FMU outputs as ``<unit>.<component>.<output>``.

    ``andes_models``: the units given as ``andes_hygov`` run as ANDES's own HYGOV inside ANDES
    instead of as FMUs (the reference run). ``andes_step``: ANDES's fixed time step if not the
    communication step (a divisor of it). ``progress`` is called with the fraction done.

    An FMU's or ANDES's failure, and Ctrl-C, raise with ``partial``: the rows computed so far.
    """
    if andes_step is not None and not (
            andes_step > 0 and abs(round(study.step / andes_step) * andes_step - study.step)
            <= 1e-12 * study.step):
        raise ParameterError(f"ANDES step {andes_step!r} s: expected a divisor of the "
                             f"communication step {study.step:g} s")
    inside = [u for u in study.units if andes_models and u.andes_hygov is not None]
    coupled_units = [u for u in study.units if u not in inside]
    case = GridCase(study, [u.generator for u in study.units],
                    governors=[andes_hygov_device(u) for u in inside], step=andes_step)
    with ExitStack() as stack:
        units = []
        for unit in coupled_units:
            k = case.machine_to_system(unit.generator)
            power = case.mechanical_power(unit.generator) / k
            if unit.andes_hygov is not None:
                unit = HydroUnit(unit.name, unit.generator, unit.components,
                                 {"hygov": pss_e_parameters(unit.andes_hygov, k)},
                                 unit.andes_hygov)
            where = f"{study.source or study.name}: unit {unit.name} (generator {unit.generator})"
            simulation = stack.enter_context(CoSimulation(
                {name: fmu_path(key, fmu_dir) for name, key in unit.components.items()},
                unit_start_values(unit, power, where)))
            units.append(_CoupledUnit(unit, simulation, _speed_inputs(unit),
                                      _power_output(unit), k))
        return _run(study, case, units, progress)


def _run(study: GridStudy, case: GridCase, units: list[_CoupledUnit],
         progress: Callable[[float], None] | None) -> Result:
    names = ["time", *(f"omega_{idx}" for idx in case.generators)]
    for u in units:
        names += [f"{u.unit.name}.{name}" for name in u.simulation.output_names]
    n_steps = int(round(study.stop_time / study.step))
    per_step = int(round(study.step / case.step))  # ANDES's steps in a communication step
    data = np.full((n_steps + 1, len(names)), np.nan)
    for u in units:
        u.simulation.start(0.0, study.stop_time)
    batch = Batch([u.simulation for u in units])  # on the native engine: one call a step

    def record(row: int, t: float) -> None:
        values = [case.speeds(), *(u.simulation.outputs() for u in units)]
        data[row, 1:] = np.concatenate(values)
        data[row, 0] = t  # last: a row with its time is whole

    try:
        record(0, 0.0)
        for n in range(n_steps):
            t, t_next = n * study.step, (n + 1) * study.step
            speeds = [case.speed(u.unit.generator) for u in units]
            for u in units:
                case.set_mechanical_power(u.unit.generator,
                                          u.simulation.output(u.power_output)
                                          * u.machine_to_system)
            case.advance(per_step)
            batch.step(t, study.step, [{name: speed for name in u.speed_inputs}
                                       for u, speed in zip(units, speeds)])
            record(n + 1, t_next)
            if progress is not None:
                progress((n + 1) / n_steps)
    except (SimulationError, GridError, KeyboardInterrupt) as error:
        done = int(np.argmax(np.isnan(data[:, 0]))) if np.isnan(data[:, 0]).any() \
            else len(data)
        error.partial = Result(names, data[:done].copy())
        raise
    return Result(names, data)
