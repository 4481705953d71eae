"""Surge tank with an elastic penstock (Fig. 6), against Fig. 5 and Joukowsky.

Fig. 6 has no ODE form for a monolithic solver; its independent references are the inelastic
Fig. 5 model for the slow tunnel-tank dynamics (the elastic penstock only adds fast waves) and
the exact Joukowsky rise for the fast ones.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

from hydrofmu.master.run import co_simulate
from hydrofmu.master.scenario import Event, Scenario
from hydrofmu.models.conduits.surge_tank import SurgeTankTurbine
from hydrofmu.models.conduits.surge_tank_elastic import (SurgeTankElasticTurbine,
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
    """Volume from the flows at both ends of tank and penstock: the integral of the tunnel
    flow minus the turbine flow (Simpson on the 10 ms samples) equals what the tank stored,
    Cs (h_s(T) - h_s(0)), plus what the elastic penstock stored, its capacitance
    g A L / a^2 in per unit Te_p^2 / Tw_p (0.10 s) times the change of its head, which at
    quasi-static flow (60 s on, the waves gone) is the junction head
    h_j = h_s + f_o q_s|q_s| (Fig. 6 lumps the friction at the turbine); constants from the
    data sheet (tests/independent). The penstock's share is 5.2e-3 pu s of a 7.2 pu s
    exchange. The inflow has a kink wherever a wave front reaches the junction between two
    samples, which Simpson integrates only to O(kink x step): measured 4.2e-4 pu s;
    tolerance 1e-3 (without the penstock's storage: 4.8e-3)."""
    from independent.hydraulics import per_unit_constants

    pu = per_unit_constants()
    result = _run(fmu_dir, "turbine_surge_tank_elastic", 60.0, 0.6)
    volume = simpson(result["turbine.tunnel_flow"] - result["turbine.flow"], x=result.time)
    level, inflow = result["turbine.tank_level"], result["turbine.tank_inflow"]
    junction = level + pu["f_o"] * inflow * np.abs(inflow)
    tank = pu["Cs"] * (level[-1] - level[0])
    penstock = pu["Te_p"] ** 2 / pu["Tw_p"] * (junction[-1] - junction[0])
    assert tank > 2.0 and penstock > 2e-3
    assert volume == pytest.approx(tank + penstock, abs=1e-3)


def test_steady_state_equals_the_inelastic_one():
    for gate in (0.3, 0.9):
        elastic, inelastic = SurgeTankElasticTurbine(), SurgeTankTurbine()
        u = (gate, 1.0)
        assert elastic.output(elastic.initialize(u), u) == pytest.approx(
            inelastic.output(inelastic.initialize(u), u), rel=1e-14, abs=1e-15)
