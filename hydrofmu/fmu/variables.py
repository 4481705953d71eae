"""The variable table of a model's FMU: one list feeds the model description and both flavours
of the FMU (the pythonfmu slave at run time, the native FMU's generated C header).

Value reference 0 is the Integer ``fmu_status`` (the pythonfmu FMU's binary reads it after calls
that can fail, see ``shim.c``); parameters, inputs, outputs, states and setpoints follow, all
Real but for integer outputs (``limit_flag``). A Model Exchange FMU has, after them, the
derivative of each state. FMI 3.0 adds, last, the variables FMI 2.0 leaves implicit: one per
event indicator of a Model Exchange FMU, and the independent variable ``time``; every value
reference before them is the same in both versions.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..models.base import Model
from ..params import Parameters
from ..units import check_unit

STATUS_VR = 0

_CAUSALITY = {"parameter": "parameter", "input": "input", "output": "output", "state": "local",
              "setpoint": "calculatedParameter", "status": "local", "derivative": "local",
              "event_indicator": "local", "time": "independent"}


@dataclass(frozen=True)
class Variable:
    name: str
    vr: int
    kind: str
    """parameter, input, output, state, setpoint, derivative, status; FMI 3.0 also
    event_indicator and time"""
    unit: str
    description: str
    start: float | None = None
    minimum: float | None = None
    maximum: float | None = None
    integer: bool = False
    """an Integer variable (fmu_status, limit_flag); all others are Real"""
    dependencies: tuple[int, ...] | None = None
    """an output's direct dependencies: the value references of the inputs it depends on"""
    derivative_of: int | None = None
    """a derivative's state (value reference)"""
    plausible: tuple[float, float] | None = None
    """an input's plausible values at initialisation"""
    below: str = ""
    """a state with a ``minimum``: what a value under it means"""
    choices: tuple[float, ...] = ()
    """a parameter that switches between forms of the equations: the values it takes (its
    ``minimum`` and ``maximum`` are the least and the greatest of them)"""

    @property
    def causality(self) -> str:
        return _CAUSALITY[self.kind]

    @property
    def variability(self) -> str:
        if self.kind in ("parameter", "setpoint"):
            return "fixed"
        return "discrete" if self.integer else "continuous"

    @property
    def initial(self) -> str | None:
        return {"parameter": "exact", "input": None, "status": "exact",
                "time": None}.get(self.kind, "calculated")


def own(model: type[Model], attribute: str):
    """A class attribute the model declares itself (never inherited: a subclass with other
    ports or equations must not borrow its parent's feedthrough or C file)."""
    return model.__dict__.get(attribute)


def feedthrough(model: type[Model]) -> dict[str, tuple[str, ...]] | None:
    """The model's direct dependencies, checked against its ports; None where the model does
    not declare them (the model description then says every output depends on every input)."""
    declared = own(model, "feedthrough")
    if declared is None:
        return None
    inputs = {port.name for port in model.inputs}
    outputs = [port.name for port in model.outputs]
    if set(declared) != set(outputs):
        raise ValueError(f"{model.__name__}.feedthrough names {sorted(declared)}; its outputs "
                         f"are {outputs}")
    for output, names in declared.items():
        unknown = set(names) - inputs
        if unknown:
            raise ValueError(f"{model.__name__}.feedthrough[{output!r}]: no inputs "
                             f"{sorted(unknown)}")
    return declared


def variable_table(model: type[Model], params: Parameters, model_exchange: bool = False,
                   fmi_version: int = 2) -> list[Variable]:
    """All variables of ``model``'s FMU with start values from ``params``, in vr order;
    ``model_exchange`` adds the states' derivatives; ``fmi_version`` 3 the event indicators
    (of a Model Exchange FMU) and the independent variable."""
    table = [Variable("fmu_status", STATUS_VR, "status", "1",
                      "FMI status: 3 (error) once the instance has failed, else that of the last "
                      "call: 0 OK, 1 warning, 2 discard",
                      start=0, integer=True)]

    def add(name, kind, unit, description, **extra):
        check_unit(unit, f"{model.__name__}.{name}")
        table.append(Variable(name, len(table), kind, unit, description, **extra))

    for f, info in params.fields():
        # A switch's description says what its values mean (FMI has no choices for a Real).
        description = f"{info.description}; {info.range_text()}" if info.choices \
            else info.description
        add(f.name, "parameter", info.unit, description, start=getattr(params, f.name),
            minimum=info.minimum, maximum=info.maximum, choices=info.values)
    input_vr = {}
    for port in model.inputs:
        input_vr[port.name] = len(table)
        add(port.name, "input", port.unit, port.description, start=port.start,
            plausible=port.plausible)
    depends = feedthrough(model)
    for port in model.outputs:
        add(port.name, "output", port.unit, port.description, integer=port.integer,
            dependencies=None if depends is None
            else tuple(sorted(input_vr[name] for name in depends[port.name])))
    state_vr = {}
    for state in model.states:
        state_vr[state.name] = len(table)
        add(state.name, "state", state.unit, state.description, minimum=state.minimum,
            below=state.below)
    for setpoint in model.setpoints:
        add(setpoint.name, "setpoint", setpoint.unit, setpoint.description)
    if model_exchange:
        for state in model.states:
            add(f"der({state.name})", "derivative", _derivative_unit(state.unit),
                f"time derivative of {state.name}", derivative_of=state_vr[state.name])
    if fmi_version == 3:
        for i, surface in enumerate(model.switches if model_exchange else (), start=1):
            add(f"event_indicator[{i}]", "event_indicator", "1",
                f"event indicator: {surface} (zero on the switching surface)")
        add("time", "time", "s", "simulation time (the independent variable)")
    names = [v.name for v in table]
    duplicates = {n for n in names if names.count(n) > 1}
    if duplicates:
        raise ValueError(f"{model.__name__}: variable names used twice: {sorted(duplicates)}")
    return table


def _derivative_unit(unit: str) -> str:
    """The unit of a state's time derivative."""
    return {"pu": "pu/s", "1": "1/s", "pu/s": "pu/s2", "s": "1"}[unit]
