"""Every FMU and shipped scenario, re-simulated against the committed reference CSVs.

The references (fmus/reference, see its README) are monolithic solutions of the pure models'
equations with solve_ivp at rtol 1e-10, atol 1e-12, written with 10 significant digits.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hydrofmu.harness.reference import simulate_reference
from hydrofmu.harness.references import reference_cases, thin
from hydrofmu.harness.results import Result
from hydrofmu.harness.run import co_simulate
from hydrofmu.registry import REGISTRY

REFERENCE_DIR = Path(__file__).resolve().parent.parent / "fmus" / "reference"
CASES = reference_cases(REFERENCE_DIR)

# One FMU alone, inputs stepped at communication points: no coupling error, so only the FMU's
# integration error remains (the turbine is exact; the governor's RK4 at Tp/2 is ~3e-9 on the
# gate) plus the references' rounding (5e-10). 1e-7 pu leaves margin and still catches any
# change of the equations.
SINGLE_FMU_TOLERANCE = 1e-7

# Closed loop at 10 ms: the coupling error of the zero-order hold (first order in h, see
# test_cosim.py) measured 1.3e-4 / 1.9e-4 pu on speed and up to 9.7e-4 pu on head in the two
# scenarios; the bounds are about 2x that.
CLOSED_LOOP_TOLERANCE = {"speed": 4e-4, "gate": 1e-3, "mech_power": 1e-3, "flow": 1.5e-3,
                         "head": 2e-3, "elec_power": 1e-9}


def test_there_is_a_reference_for_every_fmu():
    assert {e.identifier for e in REGISTRY.values()} <= set(CASES)


@pytest.mark.parametrize("name", list(CASES))
def test_committed_reference_is_what_the_models_give_now(name):
    """Guards the models against unintended change (regenerate deliberately, see README)."""
    committed = Result.from_csv(REFERENCE_DIR / f"{name}.csv")
    fresh = thin(simulate_reference(CASES[name]), CASES[name])
    assert fresh.names == committed.names
    assert np.max(np.abs(fresh.data - committed.data)) < 2e-9  # 10-digit rounding


@pytest.mark.parametrize("name", list(CASES))
def test_fmus_reproduce_the_reference(fmu_dir, name):
    scenario = CASES[name]
    committed = Result.from_csv(REFERENCE_DIR / f"{name}.csv")
    result = thin(co_simulate(scenario, fmu_dir), scenario)
    assert result.time == pytest.approx(committed.time, abs=1e-12)
    for column in committed.names[1:]:
        error = np.max(np.abs(result[column] - committed[column]))
        if len(scenario.components) == 1:
            bound = SINGLE_FMU_TOLERANCE
        else:
            bound = CLOSED_LOOP_TOLERANCE[column.split(".", 1)[1]]
        assert error < bound, (column, error, bound)
