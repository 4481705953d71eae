"""Any communication step: large steps are stable and accurate, tiny and variable steps work.

Every FMU alone, its first input stepped by 2 % at t = 0 and held: outputs after 30 s with
1 s steps against 10 ms steps. The exact solutions (turbines, lines) do not care; RK4 models
sub-step to their own max_step; the method of characteristics takes whole lattice steps. The
stated accuracy: 1e-3 relative to the response, which every FMU meets.
"""
from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from hydrofmu.registry import REGISTRY


def _outputs_after(path, steps, nudge=1.02):
    """Outputs after stepping with the given communication steps (first input x nudge)."""
    md = read_model_description(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), instanceName="s",
                    modelIdentifier=md.coSimulation.modelIdentifier)
    inputs = [v for v in md.modelVariables if v.causality == "input"]
    outputs = [v.valueReference for v in md.modelVariables
               if v.causality == "output" and v.type == "Real"]
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    first = inputs[0]
    fmu.setReal([first.valueReference], [float(first.start) * nudge])
    t = 0.0
    for h in steps:
        fmu.doStep(t, h)
        t += h
    values = fmu.getReal(outputs)
    fmu.terminate()
    fmu.freeInstance()
    return np.array(values)


@pytest.mark.parametrize("key", list(REGISTRY))
def test_large_steps_are_stable_and_accurate(fmu_paths, key):
    fine = _outputs_after(fmu_paths[key], [0.01] * 3000)
    coarse = _outputs_after(fmu_paths[key], [1.0] * 30)
    base = _outputs_after(fmu_paths[key], [0.01], nudge=1.0)
    response = np.abs(fine - base)  # how far the 2 % step moved each output
    assert np.all(np.isfinite(coarse))
    assert np.all(np.abs(coarse - fine) <= 1e-3 * np.maximum(response, 1.0))


@pytest.mark.parametrize("key", ["turbine_inelastic", "turbine_characteristics",
                                 "governor_mechanical", "turbine_travelling_wave"])
def test_tiny_and_variable_steps(fmu_paths, key):
    rng = np.random.default_rng(7)
    variable = list(rng.uniform(0.001, 0.05, 200))
    variable.append(10.0 - sum(variable))
    fine = _outputs_after(fmu_paths[key], [0.01] * 1000)
    assert _outputs_after(fmu_paths[key], variable) == pytest.approx(fine, rel=2e-3, abs=2e-4)
    tiny = _outputs_after(fmu_paths[key], [1e-5] * 2000)  # 20 ms in 2000 steps
    assert np.all(np.isfinite(tiny))
