"""The native FMUs compute what the Python models compute: the test that holds the two together.

Every model with a C implementation is driven side by side, as the Python model (the reference
implementation, through its own initialize/advance/output) and as its native FMU (through fmpy),
on the same random input sequences: operating points, input changes between steps (gates closed
to zero, limits hit and left, relief valve and deflector, breaker opened), communication steps
from 1e-5 s to 1 s, outputs read after each input change (direct feedthrough) and after each
step, an FMU state saved mid-run and restored into a fresh instance, and fmi2Reset between
examples.

Bound: 1e-12 relative (to max(1, |value|); per-unit values are of order 1). The C mirrors the
Python arithmetic operation for operation, compiled without fused multiply-add and with the C
library's pow as CPython uses it, so the two agree to the last bit today; the bound leaves room
only for a compiler that rounds a libm call differently. A model whose arithmetic genuinely
differs gets its own bound below, with the reason.
"""
from __future__ import annotations

import ctypes
import math
import re

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hydrofmu.backends.native.build import has_native
from hydrofmu.params import ParameterError
from hydrofmu.registry import REGISTRY

NATIVE = [key for key in REGISTRY if has_native(key)]

RELATIVE = 1e-12
BOUNDS: dict[str, float] = {}
"""Model key -> a bound other than RELATIVE, with its reason (none needed so far)."""

INPUT_RANGES = {
    "gate": (0.0, 1.0), "speed": (0.9, 1.1), "relief_valve": (0.0, 0.3),
    "deflector": (0.0, 1.0), "speed_ref": (0.95, 1.05), "load_ref_change": (-0.3, 0.3),
    "mech_power": (0.0, 1.2), "load_change": (-0.5, 0.5), "elec_power": (0.0, 1.2),
}
"""Values an input takes in the tests, by port name (without a unit number ``_i``): operating
ranges and beyond, so that gates close, governors hit their limits and tanks swing."""


def _stem(name: str) -> str:
    return re.sub(r"_\d+$", "", name)


def moved_inputs(model) -> dict[str, tuple[float, float]]:
    """Input name -> (start value, a value halfway from it to the end of its test range), for
    every input but the breaker: a disturbance that closes gates and runs governors onto
    their limits."""
    moved = {}
    for port in model.inputs:
        if _stem(port.name) != "breaker":
            low, high = INPUT_RANGES[_stem(port.name)]
            end = high if port.start < high else low
            moved[port.name] = (port.start, port.start + 0.5 * (end - port.start))
    return moved


def _input_value(name: str):
    stem = _stem(name)
    if stem == "breaker":
        return st.sampled_from([0.0, 1.0])
    low, high = INPUT_RANGES[stem]
    special = [low, high] + ([0.0] if stem == "gate" else [])
    return st.one_of(st.sampled_from(special), st.floats(low, high))


def _initial_value(name: str, start: float):
    """An operating point: the start value, or a value near it (gates anywhere open)."""
    if _stem(name) == "gate":
        return st.one_of(st.just(start), st.floats(0.05, 1.0))
    if _stem(name) in ("speed", "speed_ref", "breaker"):
        return st.just(start)
    return st.one_of(st.just(start), _input_value(name))


def _value(info, default):
    """Values a range accepts: its ends, just inside them, the default, anywhere (log-uniform
    over a wide range, uniform over a narrow one); a switch's choices."""
    if info.choices:
        return st.sampled_from(info.values)
    low = info.ge if info.ge is not None else info.gt
    high = info.le if info.le is not None else info.lt
    ends = [v for v in (info.ge, info.le) if v is not None]
    ends += [math.nextafter(info.gt, math.inf)] if info.gt is not None else []
    ends += [math.nextafter(info.lt, -math.inf)] if info.lt is not None else []
    if low is None or high is None:  # an unbounded side (tank levels, Pm_0): near the default
        anywhere = st.floats(default - 2.0, default + 2.0)
    elif low > 0 and high / low > 100:
        anywhere = st.floats(math.log(low), math.log(high)).map(math.exp)
    else:
        anywhere = st.floats(low, high)
    candidates = [st.just(default), anywhere] + ([st.sampled_from(ends)] if ends else [])
    return st.one_of(*candidates).filter(info.accepts)


@st.composite
def parameter_sets(draw, key):
    defaults = REGISTRY[key].model.Parameters()
    changed = {}
    for f, info in defaults.fields():
        if draw(st.booleans()):
            changed[f.name] = draw(_value(info, getattr(defaults, f.name)))
    return changed


STEP = st.one_of(st.sampled_from([1e-5, 0.01, 1.0]),
                 st.floats(-5.0, 0.0).map(lambda e: 10.0 ** e))


class _Native:
    """A native FMU through fmpy, its variables by name."""

    def __init__(self, path, name):
        md = read_model_description(str(path))
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), instanceName=name,
                             modelIdentifier=md.coSimulation.modelIdentifier)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.integer = {v.name for v in md.modelVariables if v.type == "Integer"}
        self.fmu.instantiate()

    def get(self, names):
        return [self.fmu.getInteger([self.vr[n]])[0] if n in self.integer
                else self.fmu.getReal([self.vr[n]])[0] for n in names]

    def set(self, values: dict[str, float]):
        if values:
            self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def start(self, inputs: dict[str, float]):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(inputs)
        self.fmu.exitInitializationMode()


_INSTANCES: dict[tuple[str, str], _Native] = {}


def _instance(paths, key, name) -> _Native:
    """One instance per model and role for the whole session, reset before each example."""
    if (key, name) not in _INSTANCES:
        _INSTANCES[(key, name)] = _Native(paths[key], name)
    native = _INSTANCES[(key, name)]
    native.fmu.reset()
    return native


def _below_minimum(model_class, x) -> bool:
    """Whether a state is below the minimum where its model holds (State.minimum)."""
    return any(state.minimum is not None and not value >= state.minimum
               for state, value in zip(model_class.states, x))


def _agree(native, python, names, key, where):
    bound = BOUNDS.get(key, RELATIVE)
    for name, a, b in zip(names, native, python):
        assert math.isfinite(a), (where, name, a)
        assert abs(a - b) <= bound * max(1.0, abs(a), abs(b)), (where, name, a, b)


@st.composite
def scenarios(draw, key):
    model = REGISTRY[key].model
    initial = {p.name: draw(_initial_value(p.name, p.start)) for p in model.inputs}
    steps = []
    for _ in range(draw(st.integers(1, 25))):
        changed = draw(st.lists(st.sampled_from([p.name for p in model.inputs]), max_size=2,
                                unique=True))
        steps.append(({name: draw(_input_value(name)) for name in changed}, draw(STEP)))
    save_at = draw(st.integers(0, len(steps) - 1))
    return initial, steps, save_at


@pytest.mark.parametrize("key", NATIVE)
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_the_native_fmu_computes_what_the_python_model_computes(fmu_paths, key, data):
    """At the default parameters, or at any the declared ranges accept (half the examples)."""
    changed = data.draw(st.one_of(st.just({}), parameter_sets(key)))
    initial, steps, save_at = data.draw(scenarios(key))
    if changed:  # at most 2 s simulated: a travel time at the bottom of its range costs steps
        while len(steps) > 1 and sum(h for _, h in steps) > 2.0:
            steps.pop()
        save_at = min(save_at, len(steps) - 1)
    model_class = REGISTRY[key].model
    outputs = [p.name for p in model_class.outputs]
    native = _instance(fmu_paths, key, "a")
    native.set(changed)
    u = dict(initial)
    try:
        model = model_class(model_class.Parameters(**changed))
        x = model.initialize(tuple(u.values()))
    except ParameterError:  # inconsistent, or no steady state: the FMU refuses to start too
        with pytest.raises(FMICallException):
            native.start(u)
        return
    native.start(u)
    _agree(native.get(outputs), model.output(x, tuple(u.values())), outputs, key, "initial")
    t, saved, trajectory = 0.0, None, []
    for n, (changes, h) in enumerate(steps):
        if n == save_at:
            saved = native.fmu.serializeFMUstate(native.fmu.getFMUstate())
        u.update(changes)
        native.set(changes)
        values = tuple(u.values())
        _agree(native.get(outputs), model.output(x, values), outputs, key, f"set {n}")
        x = model.advance(x, values, h)
        if _below_minimum(model_class, x):  # the model no longer holds: the FMU refuses too
            with pytest.raises(FMICallException):
                native.fmu.doStep(t, h)
            break
        native.fmu.doStep(t, h)
        t += h
        result = native.get(outputs)
        _agree(result, model.output(x, values), outputs, key, f"step {n}, h = {h}")
        trajectory.append(result)
    if saved is None:  # the run ended before the state was saved
        return
    # The state saved before step save_at, restored into another instance, replays the rest.
    other = _instance(fmu_paths, key, "b")
    other.start(initial)
    other.fmu.setFMUstate(other.fmu.deSerializeFMUstate(saved))
    t = sum(h for _, h in steps[:save_at])
    for n in range(save_at, len(trajectory)):
        changes, h = steps[n]
        other.set(changes)
        other.fmu.doStep(t, h)
        t += h
        assert other.get(outputs) == trajectory[n], (key, "restored", n)


@pytest.mark.parametrize("key, values", [
    ("governor_mechanical", {"pilot_limited": 1.0}),
    ("governor_enhanced", {"JDEF": 1.0, "RVLMAX": 0.3, "MXBGCR": -0.02, "GBUF": 0.3}),
    ("governor_pid", {"droop_on_power": 1.0}),
])
def test_switches_other_than_the_default_compute_what_the_python_model_computes(tmp_path, key,
                                                                                 values):
    """The model switches (flags among the parameters) that the random test above leaves at
    their defaults: the FMU built with them against the Python model with them, through speed
    steps that drive the gate to its rate and position limits and back."""
    from hydrofmu.backends.build import build_fmu

    model_class = REGISTRY[key].model
    params = model_class.Parameters(**values)
    model = model_class(params)
    native = _Native(build_fmu(key, tmp_path, params.as_dict()), "switched")
    outputs = [p.name for p in model_class.outputs]
    u = {p.name: p.start for p in model_class.inputs}
    x = model.initialize(tuple(u.values()))
    native.start(u)
    t = 0.0
    for speed, steps in ((0.9, 300), (1.1, 400), (1.0, 600)):
        u["speed"] = speed
        native.set({"speed": speed})
        for _ in range(steps):
            x = model.advance(x, tuple(u.values()), 0.01)
            native.fmu.doStep(t, 0.01)
            t += 0.01
            _agree(native.get(outputs), model.output(x, tuple(u.values())), outputs, key, t)
    native.fmu.terminate()
    native.fmu.freeInstance()


ODE = [key for key in NATIVE if REGISTRY[key].model.has_ode]


class _NativeOde:
    """A native FMU's model-exchange instance through fmpy, in continuous-time mode."""

    def __init__(self, path):
        from fmpy.fmi2 import FMU2Model

        md = read_model_description(str(path))
        self.fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(str(path)), instanceName="ode",
                             modelIdentifier=md.modelExchange.modelIdentifier)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.indicators = md.numberOfEventIndicators
        self.fmu.instantiate()

    def start(self, parameters: dict[str, float], inputs: dict[str, float]) -> None:
        self.fmu.reset()
        if parameters:
            self.fmu.setReal([self.vr[n] for n in parameters], list(parameters.values()))
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.setReal([self.vr[n] for n in inputs], list(inputs.values()))
        self.fmu.exitInitializationMode()
        self.fmu.enterContinuousTimeMode()


_ODES: dict[str, _NativeOde] = {}


@pytest.mark.parametrize("key", ODE)
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_the_ode_form_at_any_parameters_is_the_python_models(fmu_paths, key, data):
    """Model exchange, where an importer's integrator calls the model: at parameters drawn
    from the declared ranges, an operating point, then states and inputs moved off it, the
    FMU's derivatives and event indicators are the Python model's (1e-12, as above)."""
    changed = data.draw(parameter_sets(key))
    model_class = REGISTRY[key].model
    initial = {p.name: data.draw(_initial_value(p.name, p.start)) for p in model_class.inputs}
    if key not in _ODES:
        _ODES[key] = _NativeOde(fmu_paths[key])
    native = _ODES[key]
    try:
        model = model_class(model_class.Parameters(**changed))
        x = model.initialize(tuple(initial.values()))
    except ParameterError:
        with pytest.raises(FMICallException):
            native.start(changed, initial)
        return
    native.start(changed, initial)
    factors = data.draw(st.lists(st.floats(0.9, 1.1), min_size=len(x), max_size=len(x)))
    moved = [value * factor for value, factor in zip(x, factors)]
    if not _below_minimum(model_class, moved):
        x = tuple(moved)
    u = dict(initial)
    u.update({name: data.draw(_input_value(name)) for name in data.draw(
        st.lists(st.sampled_from(list(u)), max_size=2, unique=True))})
    n, m = len(x), native.indicators
    native.fmu.setContinuousStates((ctypes.c_double * n)(*x), n)
    native.fmu.setReal([native.vr[name] for name in u], list(u.values()))
    values = tuple(u.values())
    dx, z = (ctypes.c_double * max(n, 1))(), (ctypes.c_double * max(m, 1))()
    native.fmu.getDerivatives(dx, n)
    native.fmu.getEventIndicators(z, m)
    _agree(list(dx)[:n], model.derivatives(x, values), [s.name for s in model_class.states],
           key, "derivatives")
    _agree(list(z)[:m], model.event_indicators(x, values), [f"z{i}" for i in range(m)], key,
           "event indicators")
