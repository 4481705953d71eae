"""The FMI cross-check files, re-simulated with fmpy's own master (not hydrofmu's)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv

from hydrofmu.master.cross_check import CASES as CASE_FOLDER
from hydrofmu.master.cross_check import cross_check_cases, input_signals
from hydrofmu.master.results import Result
from hydrofmu.registry import REGISTRY

FOLDER = Path(__file__).resolve().parent / "references" / "cross-check"
REFERENCES = FOLDER.parent / "regression"
CASES = sorted(p.name for p in FOLDER.iterdir() if p.is_dir() and p.name != CASE_FOLDER)


def _options(path: Path) -> dict[str, float]:
    return {k.strip(): float(v) for k, v in (line.split(",") for line in
                                             path.read_text().splitlines() if line.strip())}


def test_every_fmu_has_a_case_and_cross_check_files():
    identifiers = {e.identifier for e in REGISTRY.values()}
    assert set(cross_check_cases(FOLDER, REFERENCES)) == identifiers
    assert set(CASES) == identifiers
    for name, scenario in cross_check_cases(FOLDER, REFERENCES).items():  # each its own FMU
        (key,) = scenario.components.values()
        assert REGISTRY[key].identifier == name


@pytest.mark.parametrize("identifier", CASES)
def test_fmpy_reproduces_the_cross_check_reference(fmu_dir, identifier):
    folder = FOLDER / identifier
    options = _options(folder / f"{identifier}_ref.opt")
    result = simulate_fmu(str(fmu_dir / f"{identifier}.fmu"), start_time=options["StartTime"],
                          stop_time=options["StopTime"], output_interval=options["StepSize"],
                          input=read_csv(str(folder / f"{identifier}_in.csv")))
    reference = Result.from_csv(folder / f"{identifier}_ref.csv")
    assert len(result) == len(reference.time)
    for name in reference.names[1:]:
        bound = options["RelTol"] * np.maximum(1.0, np.abs(reference[name]))
        assert np.all(np.abs(result[name] - reference[name]) <= bound), name


@pytest.mark.parametrize("identifier", CASES)
def test_input_files_are_the_reference_cases(identifier):
    scenario = cross_check_cases(FOLDER, REFERENCES)[identifier]
    written = Result.from_csv(FOLDER / identifier / f"{identifier}_in.csv")
    assert written.data == pytest.approx(input_signals(scenario).data, rel=1e-11)
