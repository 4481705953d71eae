"""Method of characteristics (sec. 4.4, Fig. 23): lattice, convergence to the exact travelling
wave, the inelastic limit, continuity at the surge chamber, relief valve and deflector."""
from __future__ import annotations

import numpy as np
import pytest

from hydrofmu.master.reference import travelling_wave_reference
from hydrofmu.master.scenario import Event, Scenario
from hydrofmu.models.conduits.characteristics import Characteristics, CharacteristicsParameters
from hydrofmu.models.conduits.surge_tank import SurgeTankTurbine
from hydrofmu.params import ParameterError

OPEN = (0.9, 1.0, 0.0, 1.0)  # gate, speed, relief valve, deflector


def _run(model, inputs_at, seconds, step=0.01, initial=None):
    u = initial or inputs_at(0.0)
    x = model.initialize(u)
    rows = [model.output(x, u)]
    for k in range(int(round(seconds / step))):
        u = inputs_at(k * step)
        x = model.advance(x, u, step)
        rows.append(model.output(x, u))
    return np.array(rows)


def test_lattice_has_ten_segments_and_reports_the_adjustment():
    model = Characteristics()
    p, lat = model.p, model.lattice
    assert lat.n_penstock == 10 and lat.n_tunnel >= 10
    assert lat.dt == pytest.approx(p.Te_p / 10)
    assert abs(model.tunnel_Te_lattice - p.Te_t) <= lat.dt / 2  # nearest whole segment
    assert model.tunnel_Te_lattice == pytest.approx(lat.n_tunnel * lat.dt)
    assert dict(zip([s.name for s in model.setpoints], model.setpoint_values()))[
        "tunnel_segments"] == 76


def test_segments_must_be_whole_and_at_least_ten():
    with pytest.raises(ParameterError, match=r"segments = 9.0 .*expected >= 10"):
        CharacteristicsParameters(segments=9.0)
    with pytest.raises(ParameterError, match=r"segments = 12.5 must be a whole number"):
        CharacteristicsParameters(segments=12.5)


def test_converges_to_the_travelling_wave_model_as_segments_increase():
    """A single penstock from a constant head (the surge chamber made huge and lossless,
    frictionless conduits): mean head error against the exact delay solution of Fig. 4 after a
    0.3 pu gate step. Measured 1.2e-3, 7.4e-4, 1.3e-4, <1e-5 pu at 10, 20, 40, 80 segments;
    the fronts, sharp in the exact solution, are one lattice step wide here."""
    scenario = Scenario(name="s", description="", stop_time=6.0, step=0.01,
                        components={"turbine": "turbine_travelling_wave"},
                        parameters={"turbine": {"f_p": 0.0}},
                        events=(Event(1.0, "turbine", "gate", 0.6),))
    exact = travelling_wave_reference(scenario)["turbine.head"]
    errors = []
    for n in (10, 20, 40, 80):
        model = Characteristics(CharacteristicsParameters(segments=n, f_t=0.0, f_o=0.0,
                                                          f_p=0.0, Cs=1e9))
        rows = _run(model, lambda t: (0.9 if t < 1.0 - 1e-9 else 0.6, 1.0, 0.0, 1.0), 6.0)
        errors.append(np.mean(np.abs(rows[:, 2] - exact)))
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[3] < 1e-4


def test_slow_gate_movements_approach_the_inelastic_model():
    """A 60 s closing ramp 0.9 -> 0.7: power and tank level against Fig. 5 (inelastic
    everything) within 3e-3 and 2e-4 pu."""
    ramp = lambda t: (0.9 - 0.2 * min(t / 60.0, 1.0), 1.0, 0.0, 1.0)  # noqa: E731
    moc = _run(Characteristics(), ramp, 100.0)
    inelastic = SurgeTankTurbine()
    x = inelastic.initialize((0.9, 1.0))
    rows = [inelastic.output(x, (0.9, 1.0))]
    for k in range(10000):
        u = ramp(k * 0.01)[:2]
        x = inelastic.advance(x, u, 0.01)
        rows.append(inelastic.output(x, u))
    rows = np.array(rows)
    assert np.max(np.abs(moc[:, 0] - rows[:, 0])) < 3e-3
    assert np.max(np.abs(moc[:, 3] - rows[:, 3])) < 2e-4


def test_continuity_at_the_surge_chamber():
    """Volume from the flows at both ends of chamber and penstock: the integral of the flow
    leaving the tunnel minus the flow at the turbine (trapezoid on the lattice steps) equals
    what the chamber stored, Cs (h_s(T) - h_s(0)), plus what the elastic penstock stored,
    its capacitance g A L / a^2 = Te_p^2 / Tw_p per unit (0.10 s) times the change of its
    mean head, (h_j + h) / 2 with the friction spread along it, at quasi-static flow (63 s
    after a 0.4 pu gate step); constants from the data sheet (tests/independent). The
    penstock's share is 6.7e-3 pu s of 8.9 pu s; measured residual 7e-6 pu s (the mean of
    a profile the waves have not quite left); tolerance 5e-5."""
    from independent.hydraulics import per_unit_constants

    pu = per_unit_constants()
    model = Characteristics()
    dt = model.lattice.dt
    rows = _run(model, lambda t: (0.9 if t < 0.5 * dt else 0.5, 1.0, 0.0, 1.0), 1500 * dt,
                step=dt)
    head, level, tunnel, inflow, flow = (rows[:, i] for i in (2, 3, 4, 5, 6))
    volume = np.trapezoid(tunnel - flow, dx=dt)
    junction = level + pu["f_o"] * inflow * np.abs(inflow)
    mean_head = (junction + head) / 2
    chamber = pu["Cs"] * (level[-1] - level[0])
    penstock = pu["Te_p"] ** 2 / pu["Tw_p"] * (mean_head[-1] - mean_head[0])
    assert chamber > 1.0 and penstock > 5e-3
    assert volume == pytest.approx(chamber + penstock, abs=5e-5)


def test_any_communication_step_meets_the_lattice_at_common_points():
    """With steps of dt/3 the outputs at every third point equal those stepped at dt (the
    gate closes 0.9 -> 0.6 at t = 0, so both see the same inputs)."""
    model = Characteristics()
    dt = model.lattice.dt
    closing = lambda t: (0.6, 1.0, 0.0, 1.0)  # noqa: E731
    coarse = _run(model, closing, 300 * dt, step=dt, initial=OPEN)
    fine = _run(model, closing, 300 * dt, step=dt / 3, initial=OPEN)
    assert fine[::3] == pytest.approx(coarse, abs=1e-12)


def test_relief_valve_bypasses_the_turbine_eq22():
    """Closing the gate while the relief valve opens as much: the penstock flow, and so the
    head, hardly change, and the turbine gets Q G / (G + RV)."""
    swap = lambda t: (0.9, 1.0, 0.0, 1.0) if t < 1.0 - 1e-9 else (0.5, 1.0, 0.4, 1.0)  # noqa
    rows = _run(Characteristics(), swap, 3.0)
    closed = _run(Characteristics(), lambda t: (0.9 if t < 1 - 1e-9 else 0.5, 1.0, 0.0, 1.0),
                  3.0)
    assert np.max(np.abs(rows[:, 2] - rows[0, 2])) < 1e-9  # same opening: same head
    late = rows[-1]
    assert late[1] == pytest.approx(late[6] * 0.5 / 0.9, rel=1e-12)
    assert late[7] == pytest.approx(late[6] * 0.4 / 0.9, rel=1e-12)
    assert closed[:, 2].max() > rows[0, 2] + 0.5  # without the valve: a water hammer


def test_jet_deflector_cuts_power_not_flow_eq23():
    rows = _run(Characteristics(),
                lambda t: (0.9, 1.0, 0.0, 1.0 if t < 1.0 - 1e-9 else 0.3), 2.0)
    before, after = rows[0], rows[-1]
    assert after[6] == pytest.approx(before[6], abs=1e-12)  # the needle sets the flow
    p = CharacteristicsParameters()
    assert after[1] == pytest.approx(after[6] * 0.3 / 0.9, rel=1e-12)  # the runner's share
    assert after[0] == pytest.approx(p.At * after[2] * (after[1] - p.q_nl), rel=1e-12)


def test_heads_along_the_penstock_at_rest_fall_with_friction():
    model = Characteristics()
    y = model.output(model.initialize(OPEN), OPEN)
    level, stations, turbine = y[3], y[8:11], y[2]
    assert level > stations[0] > stations[1] > stations[2] > turbine
