"""Reference results: the committed CSVs that each FMU and scenario is re-simulated against."""
from __future__ import annotations

from pathlib import Path

from ..registry import REGISTRY
from ..models.conduits.travelling_wave import TravellingWaveTurbine
from .reference import simulate_reference, travelling_wave_reference
from .results import Result
from .scenario import Scenario, load_scenario

SAMPLE_INTERVAL = 0.1
"""Reference CSVs keep every 0.1 s: small files, dense enough for the dynamics involved."""


def reference_cases(reference_dir: str | Path) -> dict[str, Scenario]:
    """Name -> scenario: one per FMU (``<FMU>.toml`` in the folder) and the shipped ones."""
    cases = {p.stem: load_scenario(p) for p in sorted(Path(reference_dir).glob("*.toml"))}
    for name in ("load_increase", "load_rejection"):
        cases[name] = load_scenario(name)
    return cases


def thin(result: Result, scenario: Scenario) -> Result:
    """Keep the rows at multiples of SAMPLE_INTERVAL."""
    every = int(round(SAMPLE_INTERVAL / scenario.step))
    return Result(result.names, result.data[::every])


def compute_reference(scenario: Scenario) -> Result:
    """The independent reference of a case: the exact delay solution for a travelling-wave
    turbine alone, the monolithic ODE solution otherwise."""
    models = [REGISTRY[key].model for key in scenario.components.values()]
    if models == [TravellingWaveTurbine]:
        return travelling_wave_reference(scenario)
    return simulate_reference(scenario)


def write_reference(scenario: Scenario, path: str | Path) -> Path:
    return thin(compute_reference(scenario), scenario).to_csv(path, digits=10)
