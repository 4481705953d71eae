"""A hydro unit's start values for the power its generator carries in the power flow.

HYGOV takes the power itself (``Pm_0``). A governor and a turbine start at the gate at which
the turbine, in steady state at rated speed, gives that power: the turbine model's own steady
state solved for the gate (:func:`hydrofmu.master.operating_point.gate_for_power`), so every
conduit model (friction, surge tank, lattice) starts where its FMU will.
"""
from __future__ import annotations

from ..master.operating_point import gate_for_power
from ..params import ParameterError
from ..registry import REGISTRY
from .study import HydroUnit


def _roles(unit: HydroUnit) -> tuple[str | None, str]:
    """(governor, turbine): the component with the gate output and the one with mech_power."""
    def having(port: str) -> list[str]:
        return [name for name, key in unit.components.items()
                if port in {p.name for p in REGISTRY[key].model.outputs}]

    turbine, = having("mech_power")
    governors = [g for g in having("gate") if g != turbine]
    return (governors[0] if governors else None), turbine


def unit_start_values(unit: HydroUnit, power: float, rating: float, where: str
                      ) -> dict[str, dict[str, float]]:
    """Parameter start values (the unit's, and the operating point) for ``power`` [pu,
    machine base] at rated speed, on a generator rated ``rating`` [MVA]."""
    values = {name: dict(unit.parameters.get(name, {})) for name in unit.components}
    governor, turbine = _roles(unit)
    model = REGISTRY[unit.components[turbine]].model
    fields = {f.name for f, _ in model.Parameters.fields()}
    if "MBASE" in fields:  # HYGOV4: the machine base of its power
        values[turbine]["MBASE"] = rating
    if "Pm_0" in fields:  # HYGOV and the other governor-turbines take the power
        values[turbine]["Pm_0"] = power
        return values
    if governor is None:
        raise ParameterError(f"{where}: the turbine {turbine} has no governor driving its gate"
                             " (a component with the output gate)")
    given, defaults = values[governor], REGISTRY[unit.components[governor]].model.Parameters()
    low, high = (given.get(key, getattr(defaults, key)) for key in ("GMIN", "GMAX"))
    try:
        values[governor]["gate_0"] = gate_for_power(
            model(model.Parameters(**values[turbine])), power, low, high)
    except ValueError as error:
        raise ParameterError(f"{where}: the generator's power-flow power cannot be held by "
                             f"{turbine} ({unit.components[turbine]}): {error}") from None
    return values
