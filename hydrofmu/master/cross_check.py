"""FMI cross-check files for every FMU with a reference case: ``<folder>/<FMU>/`` (hydrofmu's
own are committed in ``tests/references/cross-check``).

The layout of the FMI cross-check repository, so that any tool can check our FMUs the way it
checks others: ``<FMU>_in.csv`` (time and the input signals; a step is two rows at the same
time), ``<FMU>_ref.csv`` (time and the outputs, as hydrofmu's master computes them) and
``<FMU>_ref.opt`` (start and stop time, communication step, relative tolerance). Their inputs
are those of the FMU's regression reference case (``tests/references/regression``), or, for the
FMUs that have no reference solution (elastic conduits with a surge tank or several penstocks,
the method of characteristics), of its case in the cross-check folder's ``cases/``; the FMUs
run with their default parameters (the format passes none) at a 50 ms step (small files).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..registry import REGISTRY
from .references import reference_cases
from ..exchange.atomic import atomic_path
from .results import Result
from .run import co_simulate
from .scenario import Scenario, load_scenario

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


CASES = "cases"
"""The subfolder of the cross-check folder with the cases of FMUs without a reference case."""


def cross_check_cases(folder: str | Path, references: str | Path) -> dict[str, Scenario]:
    """FMU identifier -> its one-FMU case: the regression reference cases (in the folder
    ``references``) and the cases of FMUs that have none (``folder/cases/``)."""
    folder = Path(folder)
    cases = {name: scenario for name, scenario in reference_cases(references).items()
             if len(scenario.components) == 1}
    for path in sorted((folder / CASES).glob("*.toml")):
        cases[path.stem] = load_scenario(path)
    return cases


def write_cross_check(folder: str | Path, references: str | Path,
                      fmu_dir: str | Path) -> list[Path]:
    """Regenerate the cross-check files of every one-FMU case (:func:`cross_check_cases`)."""
    folder = Path(folder)
    written = []
    for name, scenario in cross_check_cases(folder, references).items():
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
