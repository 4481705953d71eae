"""Scenario files: which models, which parameters, which input changes, how long.

A scenario is TOML::

    name = "load_increase"
    description = "..."
    stop_time = 30.0          # s
    step = 0.01               # communication step, s

    [components]              # component name = registry model key
    governor = "governor_mechanical"
    turbine = "turbine_inelastic"
    rotor = "rotor_isolated"

    [parameters.rotor]        # parameter start values, per component
    D_load = 0.0

    [inputs.turbine]          # initial values of inputs that nothing drives
    gate = 0.762

    [[events]]                # scheduled input changes (applied from `time` on)
    time = 1.0
    input = "rotor.load_change"
    value = 0.1

    [plot]
    signals = ["rotor.speed", "governor.gate", "turbine.mech_power", "turbine.head"]

Times are in seconds and every other value in its parameter's or input's unit (``hydrofmu doc
MODEL`` lists them). Any value may instead carry its unit, converted when the file is read::

    step = { value = 10, unit = "ms" }          # 0.01 s
    [parameters.governor]
    TR = { value = 0.1, unit = "min" }          # 6 s

A unit of another quantity (a length for a time) is refused, and a per-unit value takes only
"pu" (:mod:`hydrofmu.units` lists the units and their factors).

Components are wired by port name (:mod:`hydrofmu.master.wiring`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..params import ParameterError
from ..exchange.toml import find_shipped, read_toml, reject_unknown_keys
from ..registry import REGISTRY
from ..units import UnitError, value_in

SCENARIO_DIR = Path(__file__).resolve().parent.parent / "scenarios"


@dataclass(frozen=True)
class Event:
    time: float
    component: str
    input: str
    value: float


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    components: dict[str, str]
    """component name -> registry key"""
    stop_time: float
    step: float
    parameters: dict[str, dict[str, float]] = field(default_factory=dict)
    inputs: dict[str, dict[str, float]] = field(default_factory=dict)
    """initial values of undriven inputs, per component"""
    events: tuple[Event, ...] = ()
    plot_signals: tuple[str, ...] = ()
    federate: dict[str, Any] = field(default_factory=dict)
    """the ``[federate]`` table as written: how ``hydrofmu federate`` runs the scenario
    (checked there, :mod:`hydrofmu.federation.federate`)"""

    def start_values(self) -> dict[str, dict[str, float]]:
        """Parameters and initial input values per component, as a master sets them."""
        names = set(self.parameters) | set(self.inputs)
        return {n: {**self.parameters.get(n, {}), **self.inputs.get(n, {})} for n in names}

    def with_step(self, step: float) -> "Scenario":
        """The same scenario at another communication step (> 0, dividing the stop time)."""
        check_step(step, self.stop_time, "--step")
        return Scenario(**{**self.__dict__, "step": step})


FEDERATE_KEYS = ("name", "components", "period", "broker", "core_type", "init_iterations",
                 "subscriptions")
"""a scenario's ``[federate]`` table: the options of ``hydrofmu federate``"""


def check_step(step, stop_time: float, where: str) -> None:
    """A ParameterError unless ``step`` is a number > 0 that divides ``stop_time``."""
    if isinstance(step, bool) or not isinstance(step, (int, float)) or not step > 0 \
            or step == float("inf"):
        raise ParameterError(f"{where} = {step!r}: expected a number > 0 (s), the "
                             "communication step")
    n_steps = round(stop_time / step)
    if n_steps < 1 or abs(n_steps * step - stop_time) > 1e-9 * max(1.0, stop_time):
        raise ParameterError(f"{where} = {step!r}: stop time {stop_time:g} s is not a whole "
                             f"number of steps of {step!r} s")


def _safe_name(path: Path, name) -> str:
    """A scenario name that is a plain file name: results are written as ``<name>.csv`` in
    the output folder and must stay in it."""
    text = str(name)
    if not text or text in (".", "..") or "/" in text or "\\" in text or "\0" in text:
        raise ParameterError(f"{path}: name = {name!r}: expected a plain file name (no '/', "
                             "'\\' or '..'), since results are written as <name>.csv")
    return text


def _table(path: Path, table: dict, key: str) -> dict:
    value = table.get(key, {})
    if not isinstance(value, dict):
        raise ParameterError(f"{path}: {key} = {value!r}: expected a table [{key}]")
    return value


def find_scenario(name_or_path: str | Path) -> Path:
    """A shipped scenario by name, or a scenario file by path."""
    return find_shipped(name_or_path, SCENARIO_DIR, "scenario", "scenarios")


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Read and check a scenario; errors name the file and the key."""
    path = find_scenario(name_or_path)
    table = read_toml(path, "scenario file")
    reject_unknown_keys(table, {"name", "description", "stop_time", "step", "components",
                                "parameters", "inputs", "events", "plot", "federate"},
                      str(path))
    for key in ("stop_time", "step", "components"):
        if key not in table:
            raise ParameterError(f"{path}: missing key {key!r}")
    components = dict(_table(path, table, "components"))
    for name, key in components.items():
        if key not in REGISTRY:
            raise ParameterError(f"{path}: [components] {name} = {key!r}: unknown model; "
                                 f"expected one of {', '.join(REGISTRY)}")
    step, stop = (_seconds(path, key, table[key]) for key in ("step", "stop_time"))
    if isinstance(stop, bool) or not (isinstance(stop, (int, float)) and 0 < stop < math.inf):
        raise ParameterError(f"{path}: stop_time{_given(table['stop_time'])} = {stop!r}: "
                             "expected a number > 0 (s)")
    check_step(step, float(stop), f"{path}: step{_given(table['step'])}")
    parameters = {}
    for name, values in _table(path, table, "parameters").items():
        if name not in components:
            raise ParameterError(f"{path}: [parameters.{name}]: no component {name!r}")
        if not isinstance(values, dict):
            raise ParameterError(f"{path}: [parameters] {name} = {values!r}: expected a table "
                                 f"[parameters.{name}] of parameter values")
        model = REGISTRY[components[name]].model
        units = {f.name: info.unit for f, info in model.Parameters.fields()}
        for key in values:
            if key not in units:
                raise ParameterError(f"{path}: [parameters.{name}] {key}: not a parameter of "
                                     f"{model.__name__}; expected one of {', '.join(units)}")
        values = {key: _value(f"{path}: [parameters.{name}] {key}", value, units[key])
                  for key, value in values.items()}
        try:
            model.Parameters(**values)
        except (ParameterError, TypeError) as error:
            raise ParameterError(f"{path}: [parameters.{name}]: {error}") from None
        parameters[name] = values
    inputs = {}
    for name, values in _table(path, table, "inputs").items():
        if name not in components:
            raise ParameterError(f"{path}: [inputs.{name}]: no component {name!r}")
        if not isinstance(values, dict):
            raise ParameterError(f"{path}: [inputs] {name} = {values!r}: expected a table "
                                 f"[inputs.{name}] of input values")
        ports = {p.name: p.unit for p in REGISTRY[components[name]].model.inputs}
        for key in values:
            if key not in ports:
                raise ParameterError(f"{path}: [inputs.{name}] {key}: not an input; inputs: "
                                     f"{', '.join(ports)}")
        inputs[name] = {key: _value(f"{path}: [inputs.{name}] {key}", value, ports[key])
                        for key, value in values.items()}
    events = []
    listed = table.get("events", [])
    if not isinstance(listed, list):
        raise ParameterError(f"{path}: events = {listed!r}: expected [[events]] tables")
    for i, event in enumerate(listed):
        where = f"{path}: events[{i}]"
        if not isinstance(event, dict) or set(event) != {"time", "input", "value"}:
            raise ParameterError(f"{where}: expected keys time, input, value; got "
                                 f"{', '.join(event)}")
        component, _, port = str(event["input"]).partition(".")
        if component not in components:
            raise ParameterError(f"{where}: input {event['input']!r}: no component "
                                 f"{component!r}")
        ports = {p.name: p.unit for p in REGISTRY[components[component]].model.inputs}
        if port not in ports:
            raise ParameterError(f"{where}: {component} has no input {port!r}; inputs: "
                                 f"{', '.join(ports)}")
        time = _value(f"{where}: time", event["time"], "s")
        if not 0 <= time < stop:
            raise ParameterError(f"{where}: time{_given(event['time'])} = {time!r}: expected a "
                                 f"time in [0, {stop:g}) s, within the run (stop_time = "
                                 f"{stop:g} s)")
        events.append(Event(time, component, port,
                            _value(f"{where}: value", event["value"], ports[port])))
    signals = _plot_signals(path, _table(path, table, "plot"), components)
    federate = _table(path, table, "federate")
    reject_unknown_keys(federate, set(FEDERATE_KEYS), f"{path}: [federate]")
    return Scenario(name=_safe_name(path, table.get("name", path.stem)),
                    description=str(table.get("description", "")), components=components,
                    stop_time=float(stop), step=float(step), parameters=parameters,
                    inputs=inputs,
                    events=tuple(sorted(events, key=lambda e: e.time)),
                    plot_signals=signals, federate=dict(federate))


def _value(where: str, entry, unit: str) -> float:
    """A number in ``unit``: plain, or ``{ value, unit }`` converted (``value_in``)."""
    try:
        return value_in(entry, unit, where)
    except UnitError as error:
        raise ParameterError(str(error)) from None


def _seconds(path: Path, key: str, entry):
    """``stop_time`` or ``step`` in seconds: a plain value as given (checked by the caller,
    whose messages show it), a value with its unit converted."""
    return _value(f"{path}: {key}", entry, "s") if isinstance(entry, dict) else entry


def _given(entry) -> str:
    """How a value with a unit was written, for messages that show it converted."""
    return f" ({entry['value']!r} {entry['unit']})" if isinstance(entry, dict) else ""


def _plot_signals(path: Path, plot: dict, components: dict[str, str]) -> tuple[str, ...]:
    """The [plot] signals, each ``component.output`` of the scenario's components."""
    reject_unknown_keys(plot, {"signals"}, f"{path}: [plot]")
    signals = plot.get("signals", [])
    if not isinstance(signals, list):
        raise ParameterError(f"{path}: [plot] signals = {signals!r}: expected a list of "
                             "'component.output' names")
    for signal in signals:
        component, _, port = str(signal).partition(".")
        if component not in components:
            raise ParameterError(f"{path}: [plot] signals: {signal!r}: no component "
                                 f"{component!r}; components: {', '.join(components)}")
        outputs = [p.name for p in REGISTRY[components[component]].model.outputs]
        if port not in outputs:
            raise ParameterError(f"{path}: [plot] signals: {signal!r}: {component} has no "
                                 f"output {port!r}; outputs: {', '.join(outputs)}")
    return tuple(str(s) for s in signals)
