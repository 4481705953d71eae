"""The travelling-wave penstock (Fig. 4): Joukowsky, reflections, and the inelastic limit."""
from __future__ import annotations

import numpy as np
import pytest

from hydrofmu.master.run import co_simulate
from hydrofmu.master.scenario import Event, Scenario
from hydrofmu.models.conduits.travelling_wave import (TravellingWaveTurbine,
                                                     TravellingWaveTurbineParameters)
from hydrofmu.models.conduits.turbine import InelasticTurbine


def test_instantaneous_partial_closure_gives_the_joukowsky_head_rise(fmu_dir):
    """dh = Zo dq at the turbine until the reflection returns after 2 Te (frictionless line;
    the FMU, through the master, gate 0.9 -> 0.6 pu at t = 1 s)."""
    p = TravellingWaveTurbineParameters(f_p=0.0)
    scenario = Scenario(name="joukowsky", description="", stop_time=3.0, step=0.01,
                        components={"turbine": "turbine_travelling_wave"},
                        parameters={"turbine": {"f_p": 0.0}},
                        events=(Event(1.0, "turbine", "gate", 0.6),))
    result = co_simulate(scenario, fmu_dir)
    t, q, h = result.time, result["turbine.flow"], result["turbine.head"]
    q0, h0 = q[0], h[0]
    before_reflection = (t > 1.0) & (t < 1.0 + 2 * p.Te - 0.01)
    assert before_reflection.sum() > 80
    dq, dh = q0 - q[before_reflection], h[before_reflection] - h0
    assert dh == pytest.approx(p.Zo * dq, rel=1e-12)
    assert dh.min() > 0.5  # a real water hammer: Zo dq with Zo = 4.19
    after = (t > 1.0 + 2 * p.Te + 0.01) & (t < 1.0 + 4 * p.Te - 0.01)
    assert np.all(np.abs((h[after] - h0) - p.Zo * (q0 - q[after])) > 0.1)  # reflected


def _ramp_difference(duration: float) -> float:
    """Largest power difference, elastic vs inelastic, for a 0.2 pu closing ramp."""
    traces = []
    for model in (TravellingWaveTurbine(), InelasticTurbine()):
        rest = tuple(port.start for port in model.inputs[2:])
        x, out = model.initialize((0.9, 1.0, *rest)), []
        for k in range(int(duration / 0.01) + 300):
            u = (0.9 - 0.2 * min(k * 0.01 / duration, 1.0), 1.0, *rest)
            x = model.advance(x, u, 0.01)
            out.append(model.output(x, u)[0])
        traces.append(np.array(out))
    return float(np.max(np.abs(traces[0] - traces[1])))


def test_slow_gate_movements_approach_the_inelastic_model():
    """The difference falls with the gate speed (measured 8.0e-3, 1.9e-3, 4.6e-4 pu for
    ramps of 5, 20, 80 s) and is small against the 0.21 pu power change for slow ones."""
    fast, medium, slow = (_ramp_difference(d) for d in (5.0, 20.0, 80.0))
    assert slow < medium / 3 < fast / 9
    assert slow < 1e-3


def test_steady_state_is_the_inelastic_one():
    """At rest there is no wave: the same flow and head as Fig. 2."""
    for gate in (0.2, 0.762, 1.0):
        wave, lumped = TravellingWaveTurbine(), InelasticTurbine()
        u, u4 = (gate, 1.0), (gate, 1.0, 0.0, 1.0)
        assert wave.output(wave.initialize(u), u) == pytest.approx(
            lumped.output(lumped.initialize(u4), u4), rel=1e-14)


def test_state_round_trip_keeps_the_history():
    model = TravellingWaveTurbine()
    x = model.initialize((0.9, 1.0))
    for k in range(50):
        x = model.advance(x, (0.7, 1.0), 0.01)
    restored = model.state_from_list(model.state_to_list(x))
    a, b = x, restored
    for _ in range(100):
        a = model.advance(a, (0.8, 1.0), 0.01)
        b = model.advance(b, (0.8, 1.0), 0.01)
    assert a[:2] == b[:2]
