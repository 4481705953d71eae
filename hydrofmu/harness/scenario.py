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

Components are wired by port name (:mod:`hydrofmu.harness.wiring`).
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..params import ParameterError
from ..plant import reject_unknown_keys
from ..registry import REGISTRY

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

    def start_values(self) -> dict[str, dict[str, float]]:
        """Parameters and initial input values per component, as a master sets them."""
        names = set(self.parameters) | set(self.inputs)
        return {n: {**self.parameters.get(n, {}), **self.inputs.get(n, {})} for n in names}

    def with_step(self, step: float) -> "Scenario":
        """The same scenario at another communication step."""
        return Scenario(**{**self.__dict__, "step": step})


def find_scenario(name_or_path: str | Path) -> Path:
    """A shipped scenario by name, or a scenario file by path."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        if not path.exists():
            raise ParameterError(f"{path}: scenario file not found")
        return path
    shipped = SCENARIO_DIR / f"{name_or_path}.toml"
    if not shipped.exists():
        known = ", ".join(sorted(p.stem for p in SCENARIO_DIR.glob("*.toml")))
        raise ParameterError(f"no scenario {name_or_path!r}: give a .toml file or one of "
                             f"the shipped scenarios: {known}")
    return shipped


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Read and check a scenario; errors name the file and the key."""
    path = find_scenario(name_or_path)
    try:
        table = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as error:
        raise ParameterError(f"{path}: not valid TOML: {error}") from None
    reject_unknown_keys(table, {"name", "description", "stop_time", "step", "components",
                                "parameters", "inputs", "events", "plot"}, str(path))
    for key in ("stop_time", "step", "components"):
        if key not in table:
            raise ParameterError(f"{path}: missing key {key!r}")
    components = dict(table["components"])
    for name, key in components.items():
        if key not in REGISTRY:
            raise ParameterError(f"{path}: [components] {name} = {key!r}: unknown model; "
                                 f"expected one of {', '.join(REGISTRY)}")
    step, stop = table["step"], table["stop_time"]
    if not (isinstance(step, (int, float)) and step > 0):
        raise ParameterError(f"{path}: step = {step!r}: expected a number > 0 (s)")
    if not (isinstance(stop, (int, float)) and stop > 0):
        raise ParameterError(f"{path}: stop_time = {stop!r}: expected a number > 0 (s)")
    parameters = {}
    for name, values in table.get("parameters", {}).items():
        if name not in components:
            raise ParameterError(f"{path}: [parameters.{name}]: no component {name!r}")
        model = REGISTRY[components[name]].model
        names = {f.name for f, _ in model.Parameters.fields()}
        for key in values:
            if key not in names:
                raise ParameterError(f"{path}: [parameters.{name}] {key}: not a parameter of "
                                     f"{model.__name__}; expected one of {', '.join(names)}")
        try:
            model.Parameters(**values)
        except (ParameterError, TypeError) as error:
            raise ParameterError(f"{path}: [parameters.{name}]: {error}") from None
        parameters[name] = dict(values)
    inputs = {}
    for name, values in table.get("inputs", {}).items():
        if name not in components:
            raise ParameterError(f"{path}: [inputs.{name}]: no component {name!r}")
        ports = [p.name for p in REGISTRY[components[name]].model.inputs]
        for key, value in values.items():
            if key not in ports:
                raise ParameterError(f"{path}: [inputs.{name}] {key}: not an input; inputs: "
                                     f"{', '.join(ports)}")
            if not isinstance(value, (int, float)) or value != value:
                raise ParameterError(f"{path}: [inputs.{name}] {key} = {value!r}: expected a "
                                     "number")
        inputs[name] = {k: float(v) for k, v in values.items()}
    events = []
    for i, event in enumerate(table.get("events", [])):
        where = f"{path}: events[{i}]"
        if set(event) != {"time", "input", "value"}:
            raise ParameterError(f"{where}: expected keys time, input, value; got "
                                 f"{', '.join(event)}")
        component, _, port = str(event["input"]).partition(".")
        if component not in components:
            raise ParameterError(f"{where}: input {event['input']!r}: no component "
                                 f"{component!r}")
        ports = [p.name for p in REGISTRY[components[component]].model.inputs]
        if port not in ports:
            raise ParameterError(f"{where}: {component} has no input {port!r}; inputs: "
                                 f"{', '.join(ports)}")
        events.append(Event(float(event["time"]), component, port, float(event["value"])))
    return Scenario(name=str(table.get("name", path.stem)),
                    description=str(table.get("description", "")), components=components,
                    stop_time=float(stop), step=float(step), parameters=parameters,
                    inputs=inputs,
                    events=tuple(sorted(events, key=lambda e: e.time)),
                    plot_signals=tuple(table.get("plot", {}).get("signals", ())))
