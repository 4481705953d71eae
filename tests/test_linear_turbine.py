"""Linearised turbines (eqs. 7 and 8) against their closed-form step responses, and against
the nonlinear model as in the paper's Figs. 20-21."""
from __future__ import annotations

import math

import numpy as np
import pytest

from hydrofmu.master.run import co_simulate
from hydrofmu.master.scenario import load_scenario
from hydrofmu.models.conduits.linear_turbine import (ClassicalLinearTurbine, LinearTurbine,
                                            LinearTurbineParameters)
from hydrofmu.params import ParameterError


def _step_response(model, g0, dg, times):
    rest = tuple(port.start for port in model.inputs[2:])  # relief valve, deflector at rest
    before, after = (g0, 1.0, *rest), (g0 + dg, 1.0, *rest)
    x = model.initialize(before)
    p0 = model.output(x, before)[0]
    out, t_prev = [], 0.0
    for t in times:
        x = model.advance(x, after, t - t_prev) if t > t_prev else x
        t_prev = t
        out.append(model.output(x, after)[0] - p0)
    return np.array(out)


def test_eq7_without_friction_is_the_papers_transfer_function():
    """At(1 - T1 s)/(1 + T2 s) step: At dG [1 - (1 + T1/T2) exp(-t/T2)]."""
    p = LinearTurbineParameters(f_p=0.0)
    g0, dg = 0.762, 0.01
    times = np.array([0.0, 0.1, 0.5, 1.0, 3.0, 10.0])
    T1, T2 = (g0 - p.q_nl) * p.Tw, g0 * p.Tw / 2
    exact = p.At * dg * (1 - (1 + T1 / T2) * np.exp(-times / T2))
    assert _step_response(LinearTurbine(p), g0, dg, times) == pytest.approx(exact, abs=1e-14)


def test_eq8_classical_step_response():
    """(1 - G0 Tw s)/(1 + G0 Tw s/2): At dG [1 - 3 exp(-2t/(G0 Tw))], the -2 initial jump."""
    model = ClassicalLinearTurbine()
    g0, dg = 0.9, 0.02
    times = np.array([0.0, 0.2, 1.0, 5.0])
    exact = model.p.At * dg * (1 - 3 * np.exp(-2 * times / (g0 * model.p.Tw)))
    assert _step_response(model, g0, dg, times) == pytest.approx(exact, abs=1e-14)


def test_eq7_slope_matches_the_nonlinear_model_at_the_operating_point():
    """Small-signal: the linear and nonlinear responses to a 1e-6 pu step agree to O(dG^2)."""
    from hydrofmu.models.conduits.turbine import InelasticTurbine

    times = np.linspace(0, 8, 17)
    linear = _step_response(LinearTurbine(), 0.8, 1e-6, times)
    nonlinear = _step_response(InelasticTurbine(), 0.8, 1e-6, times)
    assert linear == pytest.approx(nonlinear, abs=1e-11)


def test_cannot_linearise_at_a_closed_gate():
    with pytest.raises(ParameterError, match=r"cannot linearise at gate = 0.0 pu"):
        LinearTurbine().initialize((0.0, 1.0))


def _figure(fmu_dir, name):
    result = co_simulate(load_scenario(name), fmu_dir)
    t = result.time
    nonlinear = result["nonlinear.mech_power"] - result["nonlinear.mech_power"][0]
    linear = result["linear.mech_power"] - result["linear.mech_power"][0]
    return t, nonlinear, linear


def test_fig20_small_step_linear_agrees_with_nonlinear(fmu_dir):
    t, nonlinear, linear = _figure(fmu_dir, "fig20_gate_step")
    assert np.max(np.abs(linear - nonlinear)) < 0.03 * np.max(np.abs(nonlinear))


def test_fig21_large_step_linear_departs_as_the_paper_reports(fmu_dir):
    """The linear model misses the rise of the effective water time with flow (sec. 4.2): on
    a 0.2 pu opening its initial dip is too deep and its recovery too early."""
    t, nonlinear, linear = _figure(fmu_dir, "fig21_gate_step")
    assert np.max(np.abs(linear - nonlinear)) > 0.2 * np.max(np.abs(nonlinear))
    assert linear.min() < 1.2 * nonlinear.min() < 0
    after = t > 1.0
    recovery = lambda p: t[after][np.argmax(p[after] > 0)]  # noqa: E731
    assert recovery(nonlinear) > recovery(linear) + 0.1
    assert math.isclose(linear[-1], nonlinear[-1], rel_tol=0.03)  # same static gain, about
