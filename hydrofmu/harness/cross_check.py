"""FMI cross-check files for every FMU with a reference case: ``fmus/cross-check/<FMU>/``.

The layout of the FMI cross-check repository, so that any tool can check our FMUs the way it
checks others: ``<FMU>_in.csv`` (time and the input signals; a step is two rows at the same
time), ``<FMU>_ref.csv`` (time and the outputs, as hydrofmu's master computes them) and
``<FMU>_ref.opt`` (start and stop time, communication step, relative tolerance). They come
from the per-FMU reference cases in ``fmus/reference`` (their inputs; the FMUs' default
parameters, as the format passes no parameters) at a 50 ms step (small files).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..registry import REGISTRY
from .references import reference_cases
from .results import Result, atomic_path
from .run import co_simulate
from .scenario import Scenario

STEP = 0.05
"""Communication step of the cross-check files [s]."""
RELATIVE_TOLERANCE = 1e-6
"""What a tool must meet against ``_ref.csv`` (written with 10 significant digits): our FMUs
are deterministic (fixed internal steps), so another master reproduces them to rounding;
1e-6 leaves room for its own time arithmetic."""


def input_signals(scenario: Scenario) -> Result:
    """The inputs of a one-component case as a table: start values, then a step (two rows at
    the same time) at each event."""
    (name, key), = scenario.components.items()
    ports = [p.name for p in REGISTRY[key].model.inputs]
    values = {p.name: scenario.inputs.get(name, {}).get(p.name, p.start)
              for p in REGISTRY[key].model.inputs}
    rows = [[0.0, *values.values()]]
    for event in scenario.events:
        rows.append([event.time, *values.values()])
        values[event.input] = event.value
        rows.append([event.time, *values.values()])
    rows.append([scenario.stop_time, *values.values()])
    return Result(["time", *ports], np.array(rows))


def write_cross_check(folder: str | Path, fmu_dir: str | Path) -> list[Path]:
    """Regenerate the cross-check files of every one-FMU reference case."""
    folder = Path(folder)
    written = []
    for name, scenario in reference_cases(folder.parent / "reference").items():
        if len(scenario.components) != 1:
            continue
        # The cross-check format passes inputs, not parameters: the FMU as built (defaults).
        scenario = Scenario(**{**scenario.with_step(STEP).__dict__, "parameters": {}})
        key = next(iter(scenario.components.values()))
        identifier = REGISTRY[key].identifier
        target = folder / identifier
        input_signals(scenario).to_csv(target / f"{identifier}_in.csv", digits=12)
        result = co_simulate(scenario, fmu_dir)
        outputs = Result(["time", *(n.split(".", 1)[1] for n in result.names[1:])],
                         result.data)
        outputs.to_csv(target / f"{identifier}_ref.csv", digits=10)
        with atomic_path(target / f"{identifier}_ref.opt") as temp:
            temp.write_text(f"StartTime,    0.0\nStopTime,     {scenario.stop_time!r}\n"
                            f"StepSize,     {STEP!r}\nRelTol,       {RELATIVE_TOLERANCE!r}\n")
        written.append(target)
    return written
