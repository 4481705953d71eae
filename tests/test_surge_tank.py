"""The inelastic surge tank model (Fig. 5): period, continuity, steady state, flow reversal."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

from hydrofmu.master.run import co_simulate
from hydrofmu.master.scenario import Event, Scenario
from hydrofmu.models.conduits.surge_tank import SurgeTankTurbine, SurgeTankTurbineParameters


def _gate_step(fmu_dir, stop_time=600.0, gate=0.85):
    scenario = Scenario(name="surge", description="", stop_time=stop_time, step=0.01,
                        components={"turbine": "turbine_surge_tank"},
                        events=(Event(1.0, "turbine", "gate", gate),))
    return co_simulate(scenario, fmu_dir)


def test_surge_period_agrees_with_eq25(fmu_dir):
    """Period of the tank level from its crossings of the final level, against
    2 pi sqrt(Cs Tw_t) (eq. 25): measured 179.4-179.7 s against 177.7 s, +1 % (the penstock's
    inertia and the turbine characteristic shift it a little); the issue asks for 2 %."""
    result = _gate_step(fmu_dir)
    t, level = result.time, result["turbine.tank_level"]
    final = SurgeTankTurbine().initialize((0.85, 1.0))[1]
    d = level - final
    i = np.where(np.diff(np.sign(d)) != 0)[0]
    crossings = t[i] - d[i] * (t[i + 1] - t[i]) / (d[i + 1] - d[i])
    periods = 2 * np.diff(crossings[1:])  # the first crossing is the penstock's fast transient
    assert len(periods) >= 3
    expected = SurgeTankTurbineParameters().surge_period
    assert expected == pytest.approx(177.7, abs=0.1)
    assert np.mean(periods) == pytest.approx(expected, rel=0.02)


def test_continuity_at_the_surge_tank(fmu_dir):
    """Tunnel, orifice, tank and penstock from the outputs alone, constants from the data
    sheet (tests/independent): the tunnel's momentum Tw_t dq_t/dt = 1 - h_j - f_t q_t|q_t|
    and the penstock's Tw_p dq_p/dt = h_j - h - f_p q_p|q_p|, with the junction head
    h_j = h_s + f_o q_s|q_s| and the tank inflow q_s = q_t - q_p from the flows at both ends
    (rates by central differences of the 10 ms samples: tolerances 1e-5 and 5e-4 pu, measured
    2.4e-6 and 1.8e-4, the samples next to the gate step left out); and the volume,
    Cs (h_s(T) - h_s(0)) with Cs = As h_base / q_base from the data sheet, equals the
    integral of q_t - q_p (Simpson on the 10 ms samples, 1e-9 pu s)."""
    from independent.hydraulics import per_unit_constants

    pu, h = per_unit_constants(), 0.01
    result = _gate_step(fmu_dir, stop_time=300.0, gate=0.6)
    t = result.time
    tunnel, flow = result["turbine.tunnel_flow"], result["turbine.flow"]
    level, head = result["turbine.tank_level"], result["turbine.head"]
    inflow = tunnel - flow
    junction = level + pu["f_o"] * inflow * np.abs(inflow)
    mid, away = slice(1, -1), np.abs(t[1:-1] - 1.0) > 0.015

    def rate(x):
        return (x[2:] - x[:-2]) / (2 * h)

    residual = pu["Tw_t"] * rate(tunnel) - (1 - junction[mid]
                                             - pu["f_t"] * tunnel[mid] * np.abs(tunnel[mid]))
    assert np.max(np.abs(residual)) < 1e-5
    residual = pu["Tw_p"] * rate(flow) - (junction[mid] - head[mid]
                                          - pu["f_p"] * flow[mid] * np.abs(flow[mid]))
    assert np.max(np.abs(residual[away])) < 5e-4
    volume = simpson(inflow, x=t)
    stored = pu["Cs"] * (level[-1] - level[0])
    assert abs(stored) > 0.1  # a real exchange
    assert volume == pytest.approx(stored, abs=1e-9)


def test_steady_state_closed_form():
    p = SurgeTankTurbineParameters()
    gate = 0.762
    q0 = 1 / np.sqrt(1 / gate ** 2 + p.f_t + p.f_p)
    model = SurgeTankTurbine()
    x = model.initialize((gate, 1.0))
    assert x == pytest.approx((q0, 1 - p.f_t * q0 ** 2, q0), rel=1e-14)
    power, flow, head, level, tunnel, inflow, flag = model.output(x, (gate, 1.0))
    assert head == pytest.approx(level - p.f_p * q0 ** 2, rel=1e-14)
    assert inflow == 0.0


def test_closure_reverses_the_orifice_flow_and_fills_the_tank(fmu_dir):
    """Closing the gate: the tunnel keeps flowing into the tank, which rises above the lake
    level; then the flow reverses (the tank drains back through the tunnel)."""
    result = _gate_step(fmu_dir, stop_time=200.0, gate=0.0)
    assert result["turbine.flow"][-1] < 1e-3
    assert result["turbine.tank_level"].max() > 1.0
    assert result["turbine.tunnel_flow"].min() < -0.05
    assert result["turbine.tank_inflow"].min() < -0.05


def test_quasi_steady_penstock_near_closure():
    model = SurgeTankTurbine()
    x = model.initialize((0.9, 1.0))
    x = model.limit(x, (0.01, 1.0))
    q_t, h_s, q_p = x
    h_j = h_s + model.p.f_o * (q_t - q_p) * abs(q_t - q_p)
    assert q_p == pytest.approx(0.01 * np.sqrt(h_j / (1 + model.p.f_p * 1e-4)), rel=1e-14)
