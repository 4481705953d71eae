"""Model faults that an FMU must report instead of answering OK: a state that leaves the domain
where the model's equations hold. Run on both flavours (native and pythonfmu) and, where the
model has an ODE form, as model exchange in fmpy.
"""
from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from hypothesis import given, settings
from hypothesis import strategies as st

from hydrofmu.master.cosim import CoSimulation, SimulationError
from hydrofmu.models.machines.rotor import STALL_SPEED, RotorIsolatedLoad
from hydrofmu.registry import REGISTRY
from test_native_equivalence import INPUT_RANGES, _stem


@pytest.fixture(scope="module", params=["native", "python"])
def fmu_paths(request, fmu_paths, python_fmu_paths):
    return fmu_paths if request.param == "native" else python_fmu_paths


def _stall_time(model: RotorIsolatedLoad, load: float) -> float:
    """When the speed reaches STALL_SPEED with no mechanical power and a load that does not
    fall with speed, from energy alone: the kinetic energy H w^2 (pu of the rating, seconds)
    falls at the rate of the load, so w^2 = 1 - load t / H."""
    return model.p.H * (1.0 - STALL_SPEED ** 2) / load


def test_a_stalling_rotor_is_an_error_not_a_trajectory_through_zero_speed(fmu_paths):
    """The mechanical power stepped to 0 at full load: the speed falls as the load drains the
    rotor's kinetic energy; at STALL_SPEED the run stops with an error naming the state and
    what happened (before: the speed went through 0 at 5.9 s and swung between -7.5 and 7.5
    pu with status OK)."""
    model = RotorIsolatedLoad()
    load = RotorIsolatedLoad.inputs[0].start  # the load balances the mechanical power
    step = 0.01
    with CoSimulation({"rotor": fmu_paths["rotor_isolated"]}) as simulation:
        with pytest.raises(SimulationError) as failure:
            simulation.run(20.0, step, signals={"rotor.mech_power": lambda t: 0.0})
    message = str(failure.value)
    assert "state rotor_speed" in message and "fell below 0.05 pu" in message, message
    assert "stalled" in message
    t_failed = float(message.split("fell below")[1].split("at t = ")[1].split(" s")[0])
    assert _stall_time(model, load) <= t_failed <= _stall_time(model, load) + step, t_failed
    recorded = failure.value.partial
    assert min(recorded["rotor.speed"]) >= STALL_SPEED  # nothing below it was given out


def test_a_stalling_rotor_with_a_frequency_sensitive_load_is_an_error_too(fmu_paths):
    """With D_load > 0 the rotor steps by RK4 (no exact solution): the sub-steps shrink with
    the speed, and the run ends with the same error rather than stepping past standstill."""
    with CoSimulation({"rotor": fmu_paths["rotor_isolated"]},
                      {"rotor": {"D_load": 0.5}}) as simulation:
        with pytest.raises(SimulationError, match="fell below 0.05 pu"):
            simulation.run(60.0, 0.05, signals={"rotor.mech_power": lambda t: 0.0})


def test_a_stalling_rotor_is_an_error_in_model_exchange(fmu_paths, request):
    """fmpy integrating the native rotor (CVode) with the mechanical power stepped to 0: the
    integrator step that takes the speed below STALL_SPEED fails with fmi2Error, rather than
    a result through zero speed."""
    if request.node.callspec.params["fmu_paths"] == "python":
        pytest.skip("the pythonfmu FMUs are co-simulation only")
    load = RotorIsolatedLoad.inputs[0].start
    signal = np.array([(0.0, load), (0.1, load), (0.1, 0.0), (20.0, 0.0)],
                      dtype=[("time", float), ("mech_power", float)])
    with pytest.raises(FMICallException, match="status 3"):
        simulate_fmu(str(fmu_paths["rotor_isolated"]), fmi_type="ModelExchange",
                     stop_time=20.0, output_interval=0.01, input=signal)


def test_each_model_claims_only_the_limit_flags_its_equations_can_set(fmu_paths):
    """The Fig. 2 turbine's head h = (q/G)^2 is never negative: neither its limit_flags nor
    its FMU's description of limit_flag claim the negative-head bit (before: every model
    claimed all five, governors a surge tank included)."""
    from fmpy import read_model_description

    from hydrofmu.models.limits import (DEMAND_BEYOND, GATE_OUTSIDE, NEGATIVE_HEAD,
                                        TANK_EMPTY)

    turbine = REGISTRY["turbine_inelastic"].model
    assert set(turbine.limit_flags) == {GATE_OUTSIDE}
    described = {v.name: v.description for v in read_model_description(
        str(fmu_paths["turbine_inelastic"])).modelVariables}["limit_flag"]
    assert "negative" not in described and "8 the gate input" in described
    for key in ("governor_mechanical", "governor_enhanced", "governor_pid",
                "governor_proportional", "hygov", "hygov4", "ieeeg2", "ieeeg3", "pidgov",
                "wehgov", "wpidhy"):
        assert set(REGISTRY[key].model.limit_flags) == {DEMAND_BEYOND}, key
    assert {NEGATIVE_HEAD, TANK_EMPTY} <= set(REGISTRY["turbine_surge_tank"].model.limit_flags)


@settings(max_examples=60, deadline=None)
@given(st.sampled_from([k for k, e in REGISTRY.items() if e.model.limit_flags]),
       st.data())
def test_no_model_sets_a_limit_flag_it_does_not_claim(key, data):
    """Random inputs from the test ranges and beyond them (gates below 0 and above 1), held
    for 30 steps of 50 ms: every bit of limit_flag the Python model sets is one it declares."""
    model = REGISTRY[key].model()
    u = list(model.default_inputs())
    x = model.initialize(u)
    index = [p.name for p in model.outputs].index("limit_flag")
    declared = int(sum(model.limit_flags))
    for _ in range(3):
        u = [data.draw(_beyond(port.name), label=port.name) if port.name != "breaker"
             else value for port, value in zip(model.inputs, u)]
        for _ in range(10):
            x = model.advance(x, u, 0.05)
            flag = int(model.output(x, u)[index])
            assert flag & ~declared == 0, (flag, declared, u)


def _beyond(name: str):
    low, high = INPUT_RANGES[_stem(name)]
    return st.floats(low - 0.2 * (high - low), high + 0.2 * (high - low))


@pytest.mark.parametrize("key", ["turbine_surge_tank", "penstocks_inelastic_1",
                                 "penstocks_inelastic_3"])
def test_a_quasi_steady_gate_of_zero_is_refused_by_its_range(fmu_paths, key):
    """G_quasi_steady = 0 was accepted, and a closed gate then divided by zero
    (ZeroDivisionError in Python, inf in C): now its range starts at 1e-3, and the FMU says
    so at initialisation."""
    from hydrofmu.params import ParameterError

    model = REGISTRY[key].model
    with pytest.raises(ParameterError, match="G_quasi_steady = 0.0 pu is out of range: "
                                             "expected >= 0.001"):
        model.Parameters(G_quasi_steady=0.0)
    with CoSimulation({"c": fmu_paths[key]}, {"c": {"G_quasi_steady": 0.0}}) as simulation:
        with pytest.raises(SimulationError, match="G_quasi_steady = 0.0 pu is out of range"):
            simulation.run(1.0, 0.01)
