"""Study files: a scenario run over a grid or a random sample of its parameters.

A study is TOML::

    name = "rt_tr_rejection"
    description = "Peak overspeed of a 0.2 pu load rejection over the temporary droop"
    scenario = "load_rejection"     # a shipped scenario, or a .toml file (beside the study)
    figures = ["peak_overspeed", "peak_head", "settling_time", "phase_margin"]

    [grid]                          # every combination of the values (full factorial)
    "governor.Rt" = [0.2, 0.3, 0.4]
    "governor.TR" = [2.0, 5.0, 8.0]

    # or, instead of [grid]:
    [random]                        # independent uniform samples in [low, high]
    samples = 100
    seed = 1
    "turbine.f_p" = [0.0, 0.04]

    [plot]                          # a heat map of one figure over two grid parameters
    x = "governor.Rt"               # (a scatter plot coloured by the figure for samples)
    y = "governor.TR"
    figure = "peak_overspeed"

Studies ship in ``hydrofmu/studies/`` (give their name) or are files (give a path). A
parameter is ``component.name``: a parameter of the component's model, or the initial value
of one of its inputs. Each case's values replace the scenario's.

Values are in the parameter's unit (``hydrofmu doc MODEL`` lists them), or carry theirs,
converted when the study is read, as in a scenario: the whole list at once or a value each::

    "governor.TR" = { values = [0.05, 0.1, 0.15], unit = "min" }     # 3, 6 and 9 s
    "governor.Tg" = [0.5, { value = 200, unit = "ms" }]              # 0.5 and 0.2 s
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..params import ParameterError
from ..exchange.toml import find_shipped, read_toml, reject_unknown_keys
from ..registry import REGISTRY
from ..master.scenario import Scenario, load_scenario
from ..units import UnitError, value_in
from .measures import MEASURES

STUDY_DIR = Path(__file__).resolve().parent.parent / "studies"


@dataclass(frozen=True)
class Case:
    """One run of a study: its number and the values it gives the swept parameters."""

    index: int
    values: dict[str, float]
    """``component.name`` -> value"""


@dataclass(frozen=True)
class Study:
    name: str
    description: str
    scenario: Scenario
    parameters: tuple[str, ...]
    """the swept ``component.name`` keys, in file order"""
    cases: tuple[Case, ...]
    figures: tuple[str, ...]
    design: str
    """"grid" or "random" """
    plot: dict[str, str]

    def start_values(self, case: Case) -> dict[str, dict[str, float]]:
        """The scenario's start values with the case's values in place."""
        values = {name: dict(v) for name, v in self.scenario.start_values().items()}
        for key, value in case.values.items():
            component, _, name = key.partition(".")
            values.setdefault(component, {})[name] = value
        return values


def _sweepable(scenario: Scenario, component: str) -> dict[str, str]:
    """What a study may set on ``component``, with its unit: the model's parameters (their
    metadata), then its inputs' initial values (their ports)."""
    model = REGISTRY[scenario.components[component]].model
    units = {f.name: info.unit for f, info in model.Parameters.fields()}
    units.update({port.name: port.unit for port in model.inputs if port.name not in units})
    return units


def unit_of(scenario: Scenario, key: str) -> str:
    """The unit of ``component.name``, in which a study's values of it are."""
    component, _, name = key.partition(".")
    return _sweepable(scenario, component)[name]


def _check_parameter(path: Path, scenario: Scenario, key: str) -> None:
    component, _, name = key.partition(".")
    if component not in scenario.components:
        raise ParameterError(f"{path}: {key!r}: the scenario has no component {component!r}; "
                             f"components: {', '.join(scenario.components)}")
    names = _sweepable(scenario, component)
    if name not in names:
        model = REGISTRY[scenario.components[component]].model
        raise ParameterError(f"{path}: {key!r}: {name!r} is not a parameter or input of "
                             f"{model.__name__}; expected one of {', '.join(names)}")


def _check_ranges(path: Path, design: str, scenario: Scenario,
                  value_sets: list[dict[str, float]]) -> None:
    """Every case's parameters within their models' ranges, as a scenario's are checked: a
    value that could only fail is an error in the study, not a failed row."""
    checked = set()
    for values in value_sets:
        by_component: dict[str, dict[str, float]] = {}
        for key, value in values.items():
            component, _, name = key.partition(".")
            model = REGISTRY[scenario.components[component]].model
            if name in {f.name for f, _ in model.Parameters.fields()}:
                by_component.setdefault(component, {})[name] = value
        for component, swept in by_component.items():
            signature = (component, tuple(sorted(swept.items())))
            if signature in checked:
                continue
            checked.add(signature)
            model = REGISTRY[scenario.components[component]].model
            try:
                model.Parameters(**{**scenario.parameters.get(component, {}), **swept})
            except (ParameterError, TypeError) as error:
                given = ", ".join(f"{component}.{k} = {v!r}" for k, v in swept.items())
                raise ParameterError(f"{path}: [{design}] {given}: {error}") from None


def _values(path: Path, where: str, entry, unit: str) -> list[float] | None:
    """A list of values in ``unit``: numbers (in ``unit``) or ``{ value, unit }`` tables, or
    ``{ values = [...], unit = "..." }``; converted. None if ``entry`` is no list of either."""
    if isinstance(entry, dict):
        if set(entry) != {"values", "unit"} or not isinstance(entry["values"], list):
            raise ParameterError(f"{path}: {where} = {entry!r}: expected a list of values (in "
                                 f"{unit}) or {{ values = [...], unit = \"{unit}\" }}")
        entry = [{"value": value, "unit": entry["unit"]} for value in entry["values"]]
    if not isinstance(entry, list):
        return None
    try:
        return [value_in(value, unit, where) for value in entry]
    except UnitError as error:
        raise ParameterError(f"{path}: {error}") from None


def _grid(path: Path, table: dict, units: dict[str, str]
          ) -> tuple[tuple[str, ...], list[dict[str, float]]]:
    """The full factorial of the values of the swept keys (``units``: key -> unit)."""
    keys, axes = [], []
    for key, unit in units.items():
        entry = table[key]
        values = _values(path, f"[grid] {key}", entry, unit)
        if not values:
            raise ParameterError(f"{path}: [grid] {key} = {entry!r}: expected a non-empty "
                                 "list of values")
        keys.append(key)
        axes.append(values)
    return tuple(keys), [dict(zip(keys, combination)) for combination in
                         itertools.product(*axes)]


def _random(path: Path, table: dict, units: dict[str, str]
            ) -> tuple[tuple[str, ...], list[dict[str, float]]]:
    """``samples`` uniform draws within the bounds of the swept keys (``units``: key ->
    unit), from ``seed``."""
    samples = table.get("samples")
    seed = table.get("seed", 0)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise ParameterError(f"{path}: [random] samples = {samples!r}: expected a whole "
                             "number >= 1")
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ParameterError(f"{path}: [random] seed = {seed!r}: expected a whole number")
    ranges = {}
    for key, unit in units.items():
        entry = table[key]
        bounds = _values(path, f"[random] {key}", entry, unit)
        if bounds is None or len(bounds) != 2:
            raise ParameterError(f"{path}: [random] {key} = {entry!r}: expected [low, high]")
        low, high = bounds
        if not low < high:
            raise ParameterError(f"{path}: [random] {key} = {entry!r}: expected low < high")
        ranges[key] = (low, high)
    generator = np.random.default_rng(seed)
    draws = {key: generator.uniform(low, high, samples) for key, (low, high) in ranges.items()}
    return tuple(ranges), [{key: float(draws[key][i]) for key in ranges}
                           for i in range(samples)]


def load_study(path: str | Path) -> Study:
    """Read and check a study (a shipped name or a file); errors name the file and the key."""
    path = find_shipped(path, STUDY_DIR, "study", "studies")
    table = read_toml(path, "study file")
    reject_unknown_keys(table, {"name", "description", "scenario", "figures", "grid",
                                "random", "plot"}, str(path))
    if "scenario" not in table:
        raise ParameterError(f"{path}: missing key 'scenario' (a shipped scenario or a file)")
    scenario_ref = str(table["scenario"])
    beside = path.parent / scenario_ref
    scenario = load_scenario(beside if scenario_ref.endswith(".toml") else scenario_ref)
    if ("grid" in table) == ("random" in table):
        raise ParameterError(f"{path}: give exactly one of [grid] and [random]")
    design = "grid" if "grid" in table else "random"
    if not isinstance(table[design], dict):
        raise ParameterError(f"{path}: {design} = {table[design]!r}: expected a table "
                             f"[{design}]")
    swept = [key for key in table[design] if design == "grid" or key not in ("samples", "seed")]
    for key in swept:
        _check_parameter(path, scenario, key)
    units = {key: unit_of(scenario, key) for key in swept}
    keys, value_sets = (_grid if design == "grid" else _random)(path, table[design], units)
    if not keys:
        raise ParameterError(f"{path}: [{design}] sweeps no parameter")
    _check_ranges(path, design, scenario, value_sets)
    figures = table.get("figures", list(MEASURES))
    if not isinstance(figures, list) or not figures:
        raise ParameterError(f"{path}: figures = {figures!r}: expected a non-empty list of "
                             f"names among {', '.join(MEASURES)}")
    figures = tuple(figures)
    for figure in figures:
        if figure not in MEASURES:
            raise ParameterError(f"{path}: figures: unknown figure {figure!r}; expected any "
                                 f"of {', '.join(MEASURES)}")
    plot = {k: str(v) for k, v in table.get("plot", {}).items()}
    for key in plot:
        if key not in ("x", "y", "figure"):
            raise ParameterError(f"{path}: [plot] {key}: expected x, y and figure")
    for axis in ("x", "y"):
        if axis in plot and plot[axis] not in keys:
            raise ParameterError(f"{path}: [plot] {axis} = {plot[axis]!r}: not a swept "
                                 f"parameter; swept: {', '.join(keys)}")
    if plot.get("figure", figures[0]) not in figures:
        raise ParameterError(f"{path}: [plot] figure = {plot['figure']!r}: not among the "
                             f"study's figures {', '.join(figures)}")
    return Study(name=str(table.get("name", path.stem)),
                 description=str(table.get("description", "")), scenario=scenario,
                 parameters=keys,
                 cases=tuple(Case(i, values) for i, values in enumerate(value_sets)),
                 figures=figures, design=design, plot=plot)
