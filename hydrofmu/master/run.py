"""Run a scenario: co-simulate its FMUs, write CSV and PNG."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..fmu.packing import fmu_path
from .cosim import CoSimulation
from .plot import plot_result
from .results import Interrupts, Result, partial_results_kept
from .scenario import Scenario


@dataclass(frozen=True)
class ScenarioOutput:
    result: Result
    csv: Path
    png: Path | None


def scenario_fmus(scenario: Scenario, fmu_dir: str | Path) -> dict[str, Path]:
    """The FMU file of each component, as ``hydrofmu build`` names them."""
    return {name: fmu_path(key, fmu_dir) for name, key in scenario.components.items()}


def co_simulate(scenario: Scenario, fmu_dir: str | Path = "fmus") -> Result:
    """Co-simulate a scenario with the FMUs in ``fmu_dir``."""
    with CoSimulation(scenario_fmus(scenario, fmu_dir), scenario.start_values()) as simulation:
        return simulation.run(scenario.stop_time, scenario.step, scenario.events)


def run_scenario(scenario: Scenario, fmu_dir: str | Path = "fmus",
                 out_dir: str | Path = "out", plot: bool = True) -> ScenarioOutput:
    """Co-simulate and write ``<out_dir>/<name>.csv`` (and ``.png``).

    If an FMU fails mid-run, or the run is interrupted (Ctrl-C), what was computed goes to
    ``<name>.partial.csv`` (never to the name of a complete result) and the error is raised
    with the FMU's message (a KeyboardInterrupt with where the partial results are). A Ctrl-C
    once the run is done waits until its CSV is written whole, and says that the plot is not.
    """
    out_dir = Path(out_dir)
    with partial_results_kept(out_dir / f"{scenario.name}.partial.csv"):
        result = co_simulate(scenario, fmu_dir)
    try:
        with Interrupts():  # the run is done: its CSV is written whole first
            csv = result.to_csv(out_dir / f"{scenario.name}.csv")
        png = None
        if plot:
            png = plot_result(result, scenario.plot_signals, out_dir / f"{scenario.name}.png",
                              title=scenario.description)
    except KeyboardInterrupt:
        raise KeyboardInterrupt(f"the run is whole in {out_dir / scenario.name}.csv; the "
                                "plot not written") from None
    return ScenarioOutput(result, csv, png)
