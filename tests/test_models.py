"""The pure models against closed-form steady states and steps, and, as regression references
(they check the stepping, not the equations), high-accuracy solutions of the models' own
derivatives (scipy solve_ivp, rtol 1e-12). The governors and the rotor against independent
references: tests/test_independent_control.py."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydrofmu.models.governors.mechanical import MechanicalHydraulicGovernor as Governor
from hydrofmu.models.governors.mechanical import (
    MechanicalHydraulicGovernorParameters as GovernorParams)
from hydrofmu.models.machines.rotor import RotorIsolatedLoad, RotorIsolatedLoadParameters
from hydrofmu.models.conduits.turbine import InelasticTurbine
from hydrofmu.registry import REGISTRY


def _run(model, x, u, duration, step):
    n = int(round(duration / step))
    trace = [x]
    for _ in range(n):
        x = model.advance(x, u, step)
        trace.append(x)
    return np.array(trace)


@pytest.mark.parametrize("key", list(REGISTRY))
def test_initial_state_is_steady(key):
    model = REGISTRY[key].model()
    u = model.default_inputs()
    x = model.initialize(u)
    n = len(model.states)
    if model.has_ode:
        assert all(abs(d) < 1e-15 for d in model.derivatives(x, u))
    start = x[:n]
    for _ in range(100):
        x = model.advance(x, u, 0.1)
    assert x[:n] == pytest.approx(start, abs=1e-14)


@pytest.mark.parametrize("gate", [0.05, 0.3, 0.762, 0.9, 1.0])
def test_turbine_steady_state_is_the_closed_form(gate):
    turbine = InelasticTurbine()
    p = turbine.p
    q0 = gate / math.sqrt(1 + p.f_p * gate ** 2)  # 1 - h - f q^2 = 0 with h = (q/G)^2
    (q,) = turbine.initialize((gate, 1.0, 0.0, 1.0))
    assert q == pytest.approx(q0, rel=1e-14)
    power, flow, head, _ = turbine.output((q,), (gate, 1.02, 0.0, 1.0))
    assert head == pytest.approx(1 - p.f_p * q0 ** 2, rel=1e-13)
    assert power == pytest.approx(p.At * head * (q0 - p.q_nl) - p.D * gate * 0.02, rel=1e-13)


@pytest.mark.parametrize("g0, g1", [(0.9, 0.7), (0.762, 0.772), (0.5, 1.0), (0.9, 1e-3)])
def test_turbine_exact_step_regression_against_solve_ivp_of_its_own_derivatives(g0, g1):
    """Regression reference: the Riccati closed form against solve_ivp of the model's own
    derivatives (Tw dq/dt = 1 - (q/G)^2 - f q^2, Fig. 2, eq. 2): it checks the exact step, not
    the equation (a wrong coefficient in derivatives() would be in both)."""
    turbine = InelasticTurbine()
    x0 = turbine.initialize((g0, 1.0, 0.0, 1.0))
    u = (g1, 1.0, 0.0, 1.0)
    times = np.linspace(0, 20, 41)
    exact = solve_ivp(lambda t, x: turbine.derivatives(tuple(x), u), (0, 20), x0,
                      method="Radau", rtol=1e-12, atol=1e-14, t_eval=times).y[0]
    stepped = _run(turbine, x0, u, 20.0, 0.5)[:, 0]
    # Both solve the same ODE; the closed form is exact, so only solve_ivp's error remains.
    assert stepped == pytest.approx(exact, abs=1e-9)
    assert stepped[-1] == pytest.approx(g1 / math.sqrt(1 + turbine.p.f_p * g1 ** 2), rel=1e-5)


def test_turbine_step_size_does_not_change_the_exact_solution():
    turbine = InelasticTurbine()
    x0, u = turbine.initialize((0.9, 1.0, 0.0, 1.0)), (0.6, 1.0, 0.0, 1.0)
    one = turbine.advance(x0, u, 3.0)
    many = _run(turbine, x0, u, 3.0, 1e-3)[-1]
    assert one[0] == pytest.approx(many[0], rel=1e-12)


def test_turbine_shows_the_inverse_response_of_the_water_column():
    """Opening the gate first lowers the power (the water must accelerate), Fig. 21."""
    turbine = InelasticTurbine()
    x = turbine.initialize((0.7, 1.0, 0.0, 1.0))
    p0 = turbine.output(x, (0.7, 1.0, 0.0, 1.0))[0]
    x = turbine.advance(x, (0.8, 1.0, 0.0, 1.0), 0.01)
    assert turbine.output(x, (0.8, 1.0, 0.0, 1.0))[0] < p0 - 0.05


@pytest.mark.parametrize("gate_0", [0.0, 0.2, 0.762, 1.0])
def test_governor_is_steady_at_any_gate_inside_its_limits(gate_0):
    governor = Governor(GovernorParams(gate_0=gate_0))
    u = (1.0, 1.0, 0.0)
    x = governor.initialize(u)
    trace = _run(governor, x, u, 100.0, 0.01)
    assert np.max(np.abs(trace[:, 1] - gate_0)) < 1e-14


def test_governor_speed_regulation_is_the_permanent_droop():
    governor = Governor()
    p = governor.p
    x = governor.initialize((1.0, 1.0, 0.0))
    # The slowest mode has a time constant of about TR (Rp + Rt) / Rp = 80 s.
    final = _run(governor, x, (1.002, 1.0, 0.0), 2000.0, 0.1)[-1]
    assert final[1] == pytest.approx(p.gate_0 - 0.002 / p.Rp, abs=1e-6)


def test_governor_respects_rate_and_gate_limits_without_windup():
    governor = Governor()
    p = governor.p
    x = governor.initialize((1.0, 1.0, 0.0))
    step = 0.01
    low = _run(governor, x, (0.9, 1.0, 0.0), 20.0, step)  # large speed drop: open fully
    rates = np.diff(low[:, 1]) / step
    assert rates.max() <= p.MXGTOR * (1 + 1e-12)
    assert rates.max() == pytest.approx(p.MXGTOR, rel=1e-9)  # the limit is reached
    assert low[:, 1].max() <= p.GMAX and low[-1, 1] == p.GMAX
    # Reverse the demand: the gate leaves GMAX at once (no wind-up) at the closing rate.
    back = _run(governor, tuple(low[-1]), (1.1, 1.0, 0.0), 100.0, step)
    rates = np.diff(back[:, 1]) / step
    assert rates.min() >= p.MXGTCR * (1 + 1e-12)
    assert back[int(0.5 / step), 1] < p.GMAX - 0.01
    assert back[:, 1].min() >= p.GMIN and back[-1, 1] == p.GMIN


def test_governor_regression_rk4_against_solve_ivp_of_its_own_derivatives():
    """Regression reference (Fig. 13): a small speed step keeps the governor linear; its RK4
    sub-steps against solve_ivp of the same derivatives(). It checks the stepping, not the
    equations; the closed form of Fig. 13 is in tests/test_independent_control.py."""
    governor = Governor()
    x0 = governor.initialize((1.0, 1.0, 0.0))
    u = (0.999, 1.0, 0.0)
    times = np.arange(0, 20.0001, 0.01)
    exact = solve_ivp(lambda t, x: governor.derivatives(tuple(x), u), (0, 20), x0,
                      method="DOP853", rtol=1e-12, atol=1e-14, t_eval=times).y.T
    stepped = _run(governor, x0, u, 20.0, 0.01)
    # RK4 at the internal step Tp/2 resolves the pilot mode (-1/Tp) to a relative error of
    # about (h/Tp)^5/120 = 3e-4 per step: 1e-6 pu/s on the pilot velocity, far less on the gate.
    assert np.max(np.abs(stepped[:, 0] - exact[:, 0])) < 1e-6
    assert np.max(np.abs(stepped[:, 1:] - exact[:, 1:])) < 2e-8


def test_rotor_load_step_slope_and_frequency_sensitive_equilibrium():
    rotor = RotorIsolatedLoad(RotorIsolatedLoadParameters(H=4.0, D_load=1.5))
    x0 = rotor.initialize((0.8, 0.0, 1.0))
    u = (0.8, 0.1, 1.0)  # load up 0.1 pu, mechanical power held
    assert rotor.derivatives(x0, u)[0] == pytest.approx(-0.1 / (2 * 4.0), rel=1e-14)
    final = _run(rotor, x0, u, 200.0, 0.05)[-1, 0]
    # (load_0 + 0.1)(1 + D (w - 1)) = Pm
    assert final == pytest.approx(1 + (0.8 / 0.9 - 1) / 1.5, abs=1e-9)
    speed, elec = rotor.output((final,), u)
    assert elec == pytest.approx(0.8, abs=1e-9)


def test_rotor_total_load_rejection_accelerates_at_pm_over_2h():
    rotor = RotorIsolatedLoad()
    x0 = rotor.initialize((0.9, 0.0, 1.0))
    for rejection in ((0.9, -0.9, 1.0), (0.9, 0.0, 0.0)):  # by load change, or breaker
        assert rotor.derivatives(x0, rejection)[0] == pytest.approx(0.9 / (2 * rotor.p.H))
        assert rotor.output(x0, rejection)[1] == 0.0


def test_turbine_relief_valve_and_deflector_eqs_22_23():
    """Gate 0.9 -> 0.5 with the relief valve opening 0.4: the penstock sees the same opening,
    so flow and head stay; the runner gets G/(G + RV) of it. The deflector at 0.3 leaves the
    flow and cuts the runner's share to DEF/G."""
    turbine = InelasticTurbine()
    p = turbine.p
    x = turbine.initialize((0.9, 1.0, 0.0, 1.0))
    power_0, flow_0, head_0, _ = turbine.output(x, (0.9, 1.0, 0.0, 1.0))
    swapped = (0.5, 1.0, 0.4, 1.0)
    x1 = turbine.advance(x, swapped, 5.0)
    power, flow, head, _ = turbine.output(x1, swapped)
    assert x1[0] == pytest.approx(x[0], rel=1e-14) and head == pytest.approx(head_0, rel=1e-13)
    assert flow == pytest.approx(x[0] * 0.5 / 0.9, rel=1e-14)
    deflected = (0.9, 1.0, 0.0, 0.3)
    power, flow, head, _ = turbine.output(turbine.advance(x, deflected, 5.0), deflected)
    assert flow == pytest.approx(x[0] * 0.3 / 0.9, rel=1e-14)
    assert power == pytest.approx(p.At * head * (flow - p.q_nl), rel=1e-14)


def test_rotor_exact_step_regression_against_solve_ivp_of_its_own_derivatives():
    """Regression reference: with D_load = 0, w^2 grows linearly, so the step is exact; checked
    against solve_ivp of the model's own derivatives() at 1e-12, so it checks the step, not the
    swing equation (whose closed form is in tests/test_independent_control.py)."""
    rotor = RotorIsolatedLoad()
    x0 = rotor.initialize((0.9, 0.0, 1.0))
    u = (0.9, -0.3, 1.0)
    exact = solve_ivp(lambda t, x: rotor.derivatives(tuple(x), u), (0, 20), x0, method="DOP853",
                      rtol=1e-12, atol=1e-14).y[0, -1]
    assert rotor.advance(x0, u, 20.0)[0] == pytest.approx(exact, rel=1e-11)
    assert _run(rotor, x0, u, 20.0, 0.01)[-1, 0] == pytest.approx(exact, rel=1e-11)
