"""Property-based tests (hypothesis): random valid parameter sets start in steady state and
stay there, balances hold, and random invalid sets and fuzzed files give clear errors only."""
from __future__ import annotations

import math
import warnings

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from hydrofmu.exchange.dyr import DyrWarning, read_dyr
from hydrofmu.exchange.parameter_files import load_parameter_set, load_plant_file
from hydrofmu.params import ParameterError
from hydrofmu.registry import REGISTRY

KEYS = sorted(REGISTRY)
SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


def _valid_value(info, default, factor):
    """A value near the default (x factor), pulled inside the valid range."""
    value = default * factor if default else factor - 1.0
    low = info.ge if info.ge is not None else info.gt
    high = info.le if info.le is not None else info.lt
    if low is not None and value <= low:
        value = low + abs(default or 1.0) * 0.05 if info.gt is not None else low
    if high is not None and value >= high:
        value = high - abs(high - (low or 0.0)) * 0.05 if info.lt is not None else high
    return value


@st.composite
def parameter_sets(draw, key):
    cls = REGISTRY[key].model.Parameters
    values = {}
    for f, info in cls.fields():
        default = f.default
        if f.name in ("segments", "JDEF", "droop_on_power", "pilot_limited"):
            values[f.name] = default
            continue
        values[f.name] = _valid_value(info, default, draw(st.floats(0.7, 1.3)))
    try:
        return cls(**values)
    except ParameterError:
        assume(False)


@SETTINGS
@given(data=st.data())
def test_random_valid_sets_start_steady_and_stay(data):
    key = data.draw(st.sampled_from(KEYS))
    params = data.draw(parameter_sets(key))
    model = REGISTRY[key].model(params)
    u = list(model.default_inputs())
    if model.inputs[0].name in ("gate", "gate_1"):
        u[0] = data.draw(st.floats(0.2, 0.95))
    try:
        x = model.initialize(tuple(u))
    except ParameterError:
        assume(False)  # e.g. HYGOV's Pm_0 needs a gate outside its limits
    n = len(model.states)
    y0 = np.array(model.output(x, tuple(u)))
    for _ in range(50):
        x = model.advance(x, tuple(u), 0.1)
    assert np.all(np.isfinite(y0))
    assert np.max(np.abs(np.array(model.output(x, tuple(u))) - y0)) < 1e-9
    assert np.max(np.abs(np.array(x[:n], dtype=float) - np.array(model.initialize(tuple(u))[:n],
                                                                   dtype=float)), initial=0) < 1e-9


@SETTINGS
@given(data=st.data())
def test_surge_tank_continuity_and_rotor_balance(data):
    from hydrofmu.models.machines.rotor import RotorIsolatedLoad, RotorIsolatedLoadParameters
    from hydrofmu.models.conduits.surge_tank import SurgeTankTurbine

    # Surge tank (Fig. 5, eq. 14): the water stored, Cs times the change of the tank level,
    # against the volume that came in, the integral of the tunnel's flow minus the turbine's
    # (outputs at both ends of the tank, integrated here by the trapezoidal rule, not by the
    # model), after a random gate closure from 0.9, with random parameters.
    params = data.draw(parameter_sets("turbine_surge_tank"))
    model = SurgeTankTurbine(params)
    gate, dt = data.draw(st.floats(0.05, 0.8)), 0.01  # a closure of 0.1 pu or more
    x = model.initialize((0.9, 1.0))
    trace = []
    for _ in range(300):
        trace.append(model.output(x, (gate, 1.0)))
        x = model.advance(x, (gate, 1.0), dt)
    trace.append(model.output(x, (gate, 1.0)))
    _, flow, _, level, tunnel, inflow, _ = np.array(trace[50:]).T
    # From 0.5 s on: the first instants after the step, where the penstock's flow changes by
    # up to 4 pu/s, would need a finer sampling than 10 ms for the rules below.
    came_in = np.trapezoid(tunnel - flow, dx=dt)
    stored = params.Cs * (level[-1] - level[0])
    # The trapezoidal rule errs by T dt^2 max|q''| / 12: measured below 1e-5 pu s over these
    # 2.5 s; a wrong sign or a wrong Cs in the tank's equation is an error of the whole exchange.
    assert abs(came_in) > 1e-3  # a real exchange
    assert abs(stored - came_in) < 1e-4 * max(1.0, abs(came_in))
    # and the inflow output is the rate of the level: Cs dh_s/dt by central differences (error
    # Cs dt^2 d3h_s/dt3 / 6, measured below 2e-5 pu)
    rate = params.Cs * (level[2:] - level[:-2]) / (2 * dt)
    assert np.max(np.abs(rate - inflow[1:-1])) < 1e-4
    # Rotor: the power balance of the swing equation, 2 H w dw/dt = Pm - Pe (torque form, as
    # rotor.py states it), from quantities the model does not tie together: central differences
    # of its speed output, its elec_power output and the mechanical power put in, after a load
    # step from the initial balance, with random H, D_load and operating point.
    inertia, damping = data.draw(st.floats(1.0, 10.0)), data.draw(st.floats(0.0, 2.0))
    rotor = RotorIsolatedLoad(RotorIsolatedLoadParameters(H=inertia, D_load=damping))
    mech, change = data.draw(st.floats(0.2, 1.2)), data.draw(st.floats(-0.2, 0.2))
    dt, u = 1e-3, (mech, change, 1.0)
    x = rotor.initialize((mech, 0.0, 1.0))
    trace = []
    for _ in range(200):
        trace.append(rotor.output(x, u))
        x = rotor.advance(x, u, dt)
    speed, elec = np.array(trace).T
    stored = 2.0 * inertia * speed[1:-1] * (speed[2:] - speed[:-2]) / (2.0 * dt)
    # The central difference errs by 2 H w w''' dt^2 / 6 (dt^2 / 6 = 1.7e-7 s^2): measured below
    # 5e-8 pu at the corners of the drawn ranges. A wrong factor of H (H for 2H) or a load term
    # missing from the derivative is an error of |Pm - Pe|, up to 0.2 pu.
    assert np.max(np.abs(stored - (mech - elec[1:-1]))) < 1e-7


@SETTINGS
@given(key=st.sampled_from(KEYS), data=st.data())
def test_random_invalid_values_name_the_parameter(key, data):
    cls = REGISTRY[key].model.Parameters
    fields = [(f, info) for f, info in cls.fields() if info.minimum is not None
              or info.maximum is not None]
    assume(fields)
    f, info = data.draw(st.sampled_from(fields))
    if info.minimum is not None:
        bad = data.draw(st.sampled_from([info.minimum - 1.0, -1e9, math.nan, math.inf]))
        if info.ge is not None and bad == info.minimum:
            bad -= 1.0
    else:
        bad = data.draw(st.sampled_from([info.maximum + 1.0, 1e9, math.nan]))
    try:
        cls(**{f.name: bad})
    except ParameterError as error:
        assert f.name in str(error)
    else:
        raise AssertionError(f"{key}.{f.name} = {bad!r} was accepted")


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(max_size=300))
def test_fuzzed_parameter_and_plant_files_give_clear_errors_only(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "f.toml"
    path.write_text('model = "governor_mechanical"\n' + text)
    for reader in (load_parameter_set, load_plant_file):
        try:
            reader(path)
        except ParameterError as error:
            assert str(path) in str(error)


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(alphabet=st.sampled_from(list("0123456789.-/ 'HYGOVIEG3\n")), max_size=200))
def test_fuzzed_dyr_files_give_clear_errors_only(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "f.dyr"
    path.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DyrWarning)
        try:
            read_dyr(path)
        except ParameterError as error:
            assert str(path) in str(error)
