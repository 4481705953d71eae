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

import dataclasses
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
from .andes_hygov import ANDES_DEFAULTS, andes_parameters, pss_e_parameters
from .andes_hygov4 import andes_hygov4_parameters
from .operating_point import unit_start_values
from .study import GridStudy, HydroUnit


@dataclass
class _CoupledUnit:
    unit: HydroUnit
    generator: int | str
    """its generator's ANDES idx"""
    simulation: CoSimulation
    speed_inputs: list[str]
    power_output: str
    machine_to_system: float


def speed_inputs(unit: HydroUnit) -> list[str]:
    return [f"{name}.speed" for name, key in unit.components.items()
            if "speed" in {p.name for p in REGISTRY[key].model.inputs}]


def power_output(unit: HydroUnit) -> str:
    name, = (name for name, key in unit.components.items()
             if "mech_power" in {p.name for p in REGISTRY[key].model.outputs})
    return f"{name}.mech_power"


def andes_of(unit: HydroUnit, machine_to_system: float, rating: float, where: str = ""
             ) -> tuple[str, dict[str, float]] | None:
    """The ANDES model and parameters a unit is compared with on its machine, if any."""
    if unit.matched_model == "HYGOV":
        return "HYGOV", andes_parameters(unit.matched_record, machine_to_system)
    if unit.matched_model == "HYGOV4":
        return "HYGOV4", andes_hygov4_parameters(unit.matched_record, machine_to_system,
                                                 rating, where or unit.name)
    return None if unit.andes_hygov is None else ("HYGOV", {**ANDES_DEFAULTS,
                                                            **unit.andes_hygov})


def andes_device(unit: HydroUnit, twin: tuple[str, dict[str, float]]) -> tuple[str, dict]:
    """ANDES's own model on the unit's generator, with these parameters."""
    model, parameters = twin
    return model, {**parameters, "syn": unit.generator, "idx": f"hydrofmu_{unit.name}",
                   "name": unit.name}


def _fmu_parameters(unit: HydroUnit, machine_to_system: float) -> HydroUnit:
    """The unit with the parameters its FMU takes on its machine: under which it has the
    equations of the ANDES HYGOV it is compared with, where it is to have them (a HYGOV4's
    are its own: ANDES's HYGOV4 takes them all)."""
    if unit.matched_model == "HYGOV" or (unit.andes_hygov is not None and
                                         unit.hygov_from_andes):
        _, andes = andes_of(unit, machine_to_system, 0.0)
        return dataclasses.replace(
            unit, parameters={"hygov": pss_e_parameters(andes, machine_to_system)})
    return unit


def coupled_units(study: GridStudy, andes_models: bool) -> list[HydroUnit]:
    """The units that run as FMUs (with ``andes_models``, those paired with an ANDES model
    run as that model inside ANDES)."""
    return [u for u in study.units if not (andes_models and (u.matched_model or
                                                             u.andes_hygov is not None))]


def unit_simulation(unit: HydroUnit, power: float, rating: float, machine_to_system: float,
                    fmu_dir: str | Path, where: str) -> CoSimulation:
    """The unit's FMUs (not yet started), in steady state at ``power`` [pu, machine base] on a
    generator rated ``rating`` [MVA] with Sn / Sb = ``machine_to_system``."""
    unit = _fmu_parameters(unit, machine_to_system)
    named = (f"{where}: unit {unit.name} (generator {unit.generator}"
             + (f", {unit.record}" if unit.record else "") + ")")
    start_values = unit_start_values(unit, power, rating, named)
    for name, key in unit.components.items():  # refused here, in the unit's words
        try:
            REGISTRY[key].model.Parameters(**start_values.get(name, {}))
        except (ParameterError, TypeError) as error:
            raise ParameterError(f"{named}: {name}: {error}") from None
    return CoSimulation({name: fmu_path(key, fmu_dir) for name, key in unit.components.items()},
                        start_values)


def grid_case(study: GridStudy, andes_models: bool = False, andes_step: float | None = None,
              report: Callable[[str], None] | None = None
              ) -> tuple[GridCase, list[HydroUnit]]:
    """The study's ANDES case, with ANDES's own models in the places of the units that run
    inside it (``andes_models``), and the units that run as FMUs."""
    coupled = coupled_units(study, andes_models)
    inside = [u for u in study.units if u not in coupled]
    where = study.source or study.name

    def twins(machine_of):  # ANDES's own models in the places of the units inside
        return [andes_device(u, andes_of(u, *machine_of(u.generator),
                                         f"{where}: unit {u.name} ({u.record})"))
                for u in inside]

    case = GridCase(study, [u.generator for u in study.units], governors=twins,
                    step=andes_step)
    for note in case.notes if report is not None else ():
        report(note)
    return case, coupled


def unit_output_names(unit: HydroUnit) -> list[str]:
    """``component.output`` of each of the unit's outputs, in its CoSimulation's order."""
    return [f"{name}.{port.name}" for name, key in unit.components.items()
            for port in REGISTRY[key].model.outputs]


def run_grid(study: GridStudy, fmu_dir: str | Path = "fmus", andes_models: bool = False,
             andes_step: float | None = None,
             progress: Callable[[float], None] | None = None,
             report: Callable[[str], None] | None = None) -> Result:
    """Run a grid study. Columns: ``time``, ``omega_<idx>`` per generator (speed, pu), and each
    unit's FMU outputs as ``<unit>.<component>.<output>``.

    ``andes_models``: the units paired with an ANDES model (``andes_hygov``; a HYGOV record of
    a .dyr, as ANDES reads it; a HYGOV or HYGOV4 record with ``hygov_as = "andes"``) run as
    ANDES's own model inside ANDES instead of as FMUs (the reference run). ``andes_step``:
    ANDES's fixed time step if not the communication step (a divisor of it). ``progress`` is
    called with the fraction done, ``report`` with each note on the case (records of its .dyr
    that ANDES does not read).

    An FMU's or ANDES's failure, and Ctrl-C, raise with ``partial``: the rows computed so far.
    """
    if andes_step is not None and not (
            andes_step > 0 and abs(round(study.step / andes_step) * andes_step - study.step)
            <= 1e-12 * study.step):
        raise ParameterError(f"ANDES step {andes_step!r} s: expected a divisor of the "
                             f"communication step {study.step:g} s")
    case, coupled = grid_case(study, andes_models, andes_step, report)
    where = study.source or study.name
    with ExitStack() as stack:
        units = []
        for unit in coupled:
            generator = case.idx(unit.generator)
            k = case.machine_to_system(generator)
            simulation = stack.enter_context(unit_simulation(
                unit, case.mechanical_power(generator) / k, case.rating(generator), k, fmu_dir,
                where))
            units.append(_CoupledUnit(unit, generator, simulation, speed_inputs(unit),
                                      power_output(unit), k))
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
            speeds = [case.speed(u.generator) for u in units]
            for u in units:
                case.set_mechanical_power(u.generator,
                                          u.simulation.output(u.power_output)
                                          * u.machine_to_system)
            case.advance(per_step)
            batch.step(t, study.step, [{name: speed for name in u.speed_inputs}
                                       for u, speed in zip(units, speeds)])
            record(n + 1, t_next)
            if progress is not None:
                progress((n + 1) / n_steps)
    except (SimulationError, GridError, KeyboardInterrupt) as error:
        error.partial = Result.whole_rows(names, data)
        raise
    return Result(names, data)
