"""Every model over the whole of its declared parameter ranges: a parameter set the ranges
accept either is refused with a ParameterError that says why (a constraint between parameters,
no steady state at the operating point) or runs, with finite outputs, through a disturbance.
Nothing else: no ZeroDivisionError, overflow, memory error or run-away with status OK.

Before the ranges (hydrofmu/models/ranges.py), this found: time constants of 5e-324 s dividing
by zero (rotor H, penstock Tw), loss coefficients of 1e6 overflowing the head, tank storage
constants of 5e-324 s giving NaN, governor servo times of 1e-9 s needing billions of RK4
sub-steps, wave travel times of 1e-9 s asking the lattice for 239 GiB.
"""
from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hydrofmu.params import ParameterError
from hydrofmu.registry import REGISTRY
from test_native_equivalence import INPUT_RANGES, _stem, parameter_sets


def _moved(model, u, fraction):
    """Every input but the breaker moved by ``fraction`` of its test range."""
    moved = []
    for port, value in zip(model.inputs, u):
        if _stem(port.name) == "breaker":
            moved.append(value)
        else:
            low, high = INPUT_RANGES[_stem(port.name)]
            moved.append(min(high, max(low, value + fraction * (high - low))))
    return tuple(moved)


@pytest.mark.parametrize("key", list(REGISTRY))
@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_any_parameter_set_the_ranges_accept_runs_or_says_why_not(key, data):
    values = data.draw(parameter_sets(key))
    model_class = REGISTRY[key].model
    try:
        model = model_class(model_class.Parameters(**values))
        u = tuple(model.default_inputs())
        x = model.initialize(u)
    except ParameterError:
        return
    fraction = data.draw(st.sampled_from([-0.3, -0.1, 0.1, 0.3]))
    for n in range(40):
        if n == 5:
            u = _moved(model, u, fraction)
        x = model.advance(x, u, 0.05)
        if any(s.minimum is not None and not v >= s.minimum
               for s, v in zip(model_class.states, x)):
            return  # a state left the model's domain: the FMUs refuse it (test_model_faults)
        y = model.output(x, u)
        assert all(math.isfinite(v) for v in y), (n, y)
