"""Surge tank with an elastic penstock (Fig. 6), against Fig. 5 and Joukowsky.

Fig. 6 has no ODE form for a monolithic solver; its independent references are the inelastic
Fig. 5 model for the slow tunnel-tank dynamics (the elastic penstock only adds fast waves) and
the exact Joukowsky rise for the fast ones.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

from hydrofmu.harness.run import co_simulate
from hydrofmu.harness.scenario import Event, Scenario
from hydrofmu.models.surge_tank import SurgeTankTurbine
from hydrofmu.models.surge_tank_elastic import (SurgeTankElasticTurbine,
                                                SurgeTankElasticTurbineParameters)


def _run(fmu_dir, key, stop_time, gate, parameters=None):
    scenario = Scenario(name="s", description="", stop_time=stop_time, step=0.01,
                        components={"turbine": key}, parameters={"turbine": parameters or {}},
                        events=(Event(1.0, "turbine", "gate", gate),))
    return co_simulate(scenario, fmu_dir)


def test_slow_dynamics_agree_with_the_inelastic_surge_tank(fmu_dir):
    """Tank level and tunnel flow after a 0.05 pu gate step, over two surge periods: the
    elastic penstock changes them by less than 1e-4 pu (measured 3e-5)."""
    elastic = _run(fmu_dir, "turbine_surge_tank_elastic", 400.0, 0.85)
    inelastic = _run(fmu_dir, "turbine_surge_tank", 400.0, 0.85)
    for name in ("turbine.tank_level", "turbine.tunnel_flow"):
        assert np.max(np.abs(elastic[name] - inelastic[name])) < 1e-4, name
    late = elastic.time > 20
    assert np.max(np.abs(elastic["turbine.mech_power"] - inelastic["turbine.mech_power"])[
        late]) < 1e-3


def test_joukowsky_rise_at_the_turbine_before_the_reflection(fmu_dir):
    p = SurgeTankElasticTurbineParameters(f_p=0.0)
    result = _run(fmu_dir, "turbine_surge_tank_elastic", 3.0, 0.6, {"f_p": 0.0})
    t, q, h = result.time, result["turbine.flow"], result["turbine.head"]
    window = (t > 1.0) & (t < 1.0 + 2 * p.Te_p - 0.01)
    zo = p.Tw_p / p.Te_p
    assert h[window] - h[0] == pytest.approx(zo * (q[0] - q[window]), rel=1e-12)


def test_continuity_at_the_surge_tank(fmu_dir):
    """Cs (h_s(T) - h_s(0)) against the volume that flowed in (Simpson on the 10 ms samples
    of the tank inflow). The inflow has a kink wherever a wave front reaches the junction
    between two samples; RK4 inside the model and Simpson on the samples integrate those
    differently, by O(kink x step): measured 4.4e-4 pu s at 10 ms steps (2.7e-4 at 2 ms) on a
    2.66 pu s exchange. Without the waves (Fig. 5) the same balance holds to 1e-9."""
    result = _run(fmu_dir, "turbine_surge_tank_elastic", 100.0, 0.6)
    volume = simpson(result["turbine.tank_inflow"], x=result.time)
    stored = SurgeTankElasticTurbineParameters().Cs * (result["turbine.tank_level"][-1]
                                                       - result["turbine.tank_level"][0])
    assert stored > 2.0
    assert volume == pytest.approx(stored, abs=1e-3)


def test_steady_state_equals_the_inelastic_one():
    for gate in (0.3, 0.9):
        elastic, inelastic = SurgeTankElasticTurbine(), SurgeTankTurbine()
        u = (gate, 1.0)
        assert elastic.output(elastic.initialize(u), u) == pytest.approx(
            inelastic.output(inelastic.initialize(u), u), rel=1e-14, abs=1e-15)
