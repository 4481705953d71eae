"""The variable table of a model's FMU: one list feeds the model description and the slave.

Value reference 0 is the Integer ``fmu_status``, read by the FMU's binary after calls that can
fail (see ``shim.c``); Real variables follow: parameters, inputs, outputs, states, setpoints.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..models.base import Model
from ..params import Parameters
from ..units import check_unit

STATUS_VR = 0


@dataclass(frozen=True)
class Variable:
    name: str
    vr: int
    kind: str
    """parameter, input, output, state, setpoint (all Real) or status (Integer)"""
    unit: str
    description: str
    start: float | None = None
    minimum: float | None = None
    maximum: float | None = None

    @property
    def causality(self) -> str:
        return {"parameter": "parameter", "input": "input", "output": "output",
                "state": "local", "setpoint": "calculatedParameter",
                "status": "local"}[self.kind]

    @property
    def variability(self) -> str:
        return {"parameter": "fixed", "setpoint": "fixed", "status": "discrete"}.get(
            self.kind, "continuous")

    @property
    def initial(self) -> str | None:
        return {"parameter": "exact", "input": None, "status": "exact"}.get(self.kind,
                                                                           "calculated")


def variable_table(model: type[Model], params: Parameters) -> list[Variable]:
    """All variables of ``model``'s FMU with start values from ``params``, in vr order."""
    table = [Variable("fmu_status", STATUS_VR, "status", "1",
                      "FMI status: 3 (error) once the instance has failed, else that of the last "
                      "call: 0 OK, 1 warning, 2 discard",
                      start=0)]

    def add(name, kind, unit, description, **extra):
        check_unit(unit, f"{model.__name__}.{name}")
        table.append(Variable(name, len(table), kind, unit, description, **extra))

    for f, info in params.fields():
        add(f.name, "parameter", info.unit, info.description, start=getattr(params, f.name),
            minimum=info.minimum, maximum=info.maximum)
    for port in model.inputs:
        add(port.name, "input", port.unit, port.description, start=port.start)
    for port in model.outputs:
        add(port.name, "output", port.unit, port.description)
    for state in model.states:
        add(state.name, "state", state.unit, state.description)
    for setpoint in model.setpoints:
        add(setpoint.name, "setpoint", setpoint.unit, setpoint.description)
    names = [v.name for v in table]
    duplicates = {n for n in names if names.count(n) > 1}
    if duplicates:
        raise ValueError(f"{model.__name__}: variable names used twice: {sorted(duplicates)}")
    return table
