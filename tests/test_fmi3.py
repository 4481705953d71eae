"""The FMI 3.0 FMUs (``hydrofmu build --fmi 3``): valid for fmpy, the same variables as the FMI 2.0
ones, the same results in fmpy as co-simulation and model exchange, and the FMI 2.0 FMUs' contract
in FMI 3.0's calls (the closed loop in the C host, from sources and under wine is in
test_hosts.py).
"""
from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from hydrofmu.backends.native.build import has_native
from hydrofmu.registry import REGISTRY
from test_native_equivalence import moved_inputs

NATIVE = [key for key in REGISTRY if has_native(key)]


@pytest.mark.parametrize("key", NATIVE)
def test_every_fmi3_fmu_passes_fmpys_validation(fmu3_paths, key):
    """The model description and sources/buildDescription.xml against the FMI 3.0 schemas,
    and fmpy's checks of variable names, start values, causality and variability, units and
    the model structure."""
    assert validate_fmu(str(fmu3_paths[key])) == []


def _fields(v) -> tuple:
    return (v.name, v.valueReference, v.causality, v.variability, v.initial, v.unit, v.start,
            v.min, v.max, v.description)


@pytest.mark.parametrize("key", NATIVE)
def test_the_fmi3_variables_are_the_fmi2_ones_and_what_fmi3_makes_explicit(fmu_paths,
                                                                          fmu3_paths, key):
    """Every FMI 2.0 variable is in the FMI 3.0 FMU with the same value reference, causality,
    unit, range and start (Real as Float64, Integer as Int32); FMI 3.0 adds one variable per
    event indicator and the independent variable time, after them."""
    two = read_model_description(str(fmu_paths[key]))
    three = read_model_description(str(fmu3_paths[key]))
    model = REGISTRY[key].model
    shared = three.modelVariables[:len(two.modelVariables)]
    assert [_fields(v) for v in shared] == [_fields(v) for v in two.modelVariables]
    assert [{"Real": "Float64", "Integer": "Int32"}[v.type] for v in two.modelVariables] == \
        [v.type for v in shared]
    extra = three.modelVariables[len(two.modelVariables):]
    switches = model.switches if model.has_ode else ()
    assert [v.name for v in extra] == [f"event_indicator[{i + 1}]"
                                       for i in range(len(switches))] + ["time"]
    assert extra[-1].causality == "independent"
    assert [u.variable.name for u in three.eventIndicators] == [v.name for v in extra[:-1]]
    assert two.numberOfEventIndicators == len(three.eventIndicators)
    assert [(d.variable.name, d.variable.derivative.name) for d in three.derivatives] == \
        [(d.variable.name, d.variable.derivative.name) for d in two.derivatives]


def _moved_inputs(model, stop: float) -> np.ndarray:
    """Every input moved at 1 s halfway to the end of its test range and back at 5 s, as an
    fmpy input signal (steps at repeated times)."""
    moved = moved_inputs(model)
    times = [0.0, 1.0, 1.0, 5.0, 5.0, stop]
    signal = np.zeros(len(times), dtype=[("time", float)] + [(n, float) for n in moved])
    signal["time"] = times
    for name, (start, value) in moved.items():
        signal[name] = [start, start, value, value, start, start]
    return signal


@pytest.mark.parametrize("key", NATIVE)
def test_each_fmi3_fmu_gives_the_fmi2_results_in_fmpy(fmu_paths, fmu3_paths, key):
    """fmpy runs each FMU as co-simulation (10 ms steps) and, with an ODE form, as model
    exchange (CVode, relative tolerance 1e-10), every input moved and back: the FMI 3.0 FMU
    gives the FMI 2.0 FMU's outputs to 1e-12 (the same instance code under the two layers,
    driven by fmpy's two hosts through the same sequence; measured: bit for bit). Model
    exchange meets each switch a few times, not again and again: at most 20 events, each a
    repeated time in fmpy's result (measured: 2 to 10 per model, the inputs' two steps among
    them; GPWSCC's and G2WSCC's velocity limit, tested on the state alone, gave G2WSCC
    128,000)."""
    model = REGISTRY[key].model
    stop = 8.0
    signal = _moved_inputs(model, stop)
    outputs = [p.name for p in model.outputs]
    for interface in ("CoSimulation", "ModelExchange") if model.has_ode else ("CoSimulation",):
        results = [simulate_fmu(str(paths[key]), fmi_type=interface, stop_time=stop,
                                output_interval=0.01, relative_tolerance=1e-10, input=signal,
                                output=outputs)
                   for paths in (fmu_paths, fmu3_paths)]
        assert len(results[0]) == len(results[1]) > 100
        events = int(np.sum(np.diff(results[0]["time"]) == 0.0))
        assert events <= 20, f"{interface}: {events} events"
        for name in ["time", *outputs]:
            np.testing.assert_allclose(results[1][name], results[0][name], rtol=1e-12,
                                       atol=1e-12, err_msg=f"{interface} {name}")


class Log:
    """The FMU's log: (status, category, message) of every message."""

    def __init__(self):
        self.messages: list[tuple[int, str, str]] = []

    def __call__(self, environment, status, category, message):
        self.messages.append((status, (category or b"").decode(), (message or b"").decode()))

    def text(self) -> str:
        return "\n".join(m for _, _, m in self.messages)


def _open(path, kind=FMU3Slave, token=None):
    md = read_model_description(str(path))
    fmu = kind(guid=token or md.guid, unzipDirectory=extract(str(path)), instanceName="c",
               modelIdentifier=md.coSimulation.modelIdentifier)
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


@pytest.fixture
def turbine(fmu3_paths):
    log = Log()
    fmu, vrs = _open(fmu3_paths["turbine_inelastic"])
    fmu.instantiate(logMessage=log)
    yield fmu, vrs, log
    fmu.freeInstance()


def _error(call, log, message):
    """The call fails with fmi3Error (never fmi3Fatal) and logs ``message``."""
    with pytest.raises(FMICallException, match="status 3"):
        call()
    assert message in log.messages[-1][2], (message, log.messages[-1])
    assert log.messages[-1][:2] == (3, "logStatusError")


def test_a_wrong_token_or_interface_gives_no_instance_and_says_why(fmu3_paths):
    log = Log()
    fmu, _ = _open(fmu3_paths["turbine_inelastic"], token="{not-this-fmu}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(logMessage=log)
    assert "instantiation token does not match" in log.text()
    co_simulation_only = next(k for k in NATIVE if not REGISTRY[k].model.has_ode)
    fmu, _ = _open(fmu3_paths[co_simulation_only], kind=FMU3Model)
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(logMessage=log)
    assert "supports co-simulation only" in log.messages[-1][2]


def test_calls_out_of_order_or_of_the_wrong_kind_are_errors_until_reset(turbine):
    fmu, vrs, log = turbine
    _error(lambda: fmu.getFloat64([vrs["gate"]]), log,  # FMI 3.0: no get in Instantiated
           "fmi3GetFloat64 called in state 'instantiated'")
    fmu.reset()
    _error(lambda: fmu.doStep(0.0, 0.01), log, "fmi3DoStep called in state 'instantiated'")
    _error(lambda: fmu.enterInitializationMode(startTime=0.0), log, "call fmi3Reset")

    def started():
        fmu.reset()
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()

    for call, message in [
            (lambda: fmu.setFloat64([vrs["head"]], [1.0]), "output head cannot be set"),
            (lambda: fmu.setFloat64([vrs["time"]], [1.0]), "independent variable time"),
            (lambda: fmu.getFloat64([vrs["limit_flag"]]), "is not a Float64 variable"),
            (lambda: fmu.getInt32([vrs["head"]]), "is not an Int32 variable"),
            (lambda: fmu.getFloat64([10 ** 6]), "value reference 1000000"),
            (lambda: fmu.getFloat64([vrs["head"]], nValues=2), "2 values for 1 value refer"),
            (lambda: fmu.setFloat64([vrs["Tw"]], [2.0]), "parameter Tw is fixed"),
            (lambda: fmu.getBoolean([vrs["head"]]), "no variables of that type"),
            (lambda: fmu.doStep(0.5, 0.01), "does not match the end"),
            (lambda: fmu.enterEventMode(), "co-simulation instance"),
            (lambda: fmu.enterStepMode(),  # from event mode, which this co-simulation has not
             "fmi3EnterStepMode called in state 'step mode'; it is allowed in 'event mode'"),
            (lambda: fmu.enterConfigurationMode(), "no structural parameters"),
            (lambda: fmu.setDebugLogging(True, ["logNothing"]), "unknown log category")]:
        started()
        _error(call, log, message)
    assert all(status != 4 for status, _, _ in log.messages)  # never fmi3Fatal


def test_outputs_time_limit_flag_and_a_serialised_state(turbine, fmu3_paths):
    """A step of the gate: the outputs, time and the Int32 limit_flag through FMI 3.0's
    getters; a state serialised mid-run and restored in a fresh instance continues the run
    exactly."""
    fmu, vrs, log = turbine
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.setFloat64([vrs["gate"]], [0.5])
    t = 0.0
    for _ in range(50):
        fmu.doStep(t, 0.02)
        t += 0.02
    assert fmu.getFloat64([vrs["time"]]) == [pytest.approx(1.0, abs=1e-12)]
    assert fmu.getInt32([vrs["limit_flag"], vrs["fmu_status"]]) == [0, 0]
    saved = fmu.serializeFMUState(fmu.getFMUState())
    later = []
    for _ in range(25):
        fmu.doStep(t, 0.02)
        t += 0.02
        later.append(fmu.getFloat64([vrs["mech_power"], vrs["head"]]))
    other, _ = _open(fmu3_paths["turbine_inelastic"])
    other.instantiate()
    other.setFMUState(other.deserializeFMUState(saved))
    t, replay = 1.0, []
    for _ in range(25):
        other.doStep(t, 0.02)
        t += 0.02
        replay.append(other.getFloat64([vrs["mech_power"], vrs["head"]]))
    other.freeInstance()
    assert replay == later
    assert later[0][0] != later[-1][0]  # the run moved after the state was saved


def test_calls_this_fmu_does_not_provide_are_errors_with_a_reason(turbine):
    """Clocks, partial derivatives, output derivatives, scheduled execution, dependencies at
    run time (they are in the model description): each is an fmi3Error that says why, never a
    crash or fmi3Fatal."""
    fmu, vrs, log = turbine
    vr = (ctypes.c_uint32 * 1)(vrs["head"])
    values = (ctypes.c_double * 1)()
    calls = {
        "fmi3GetClock": [vr, ctypes.c_size_t(1), ctypes.c_void_p()],
        "fmi3GetIntervalDecimal": [vr, ctypes.c_size_t(1), values, ctypes.c_void_p()],
        "fmi3GetDirectionalDerivative": [vr, ctypes.c_size_t(1), vr, ctypes.c_size_t(1),
                                         values, ctypes.c_size_t(1), values,
                                         ctypes.c_size_t(1)],
        "fmi3GetOutputDerivatives": [vr, ctypes.c_size_t(1), ctypes.c_void_p(), values,
                                     ctypes.c_size_t(1)],
        "fmi3ActivateModelPartition": [ctypes.c_uint32(0), ctypes.c_double(0.0)],
        "fmi3EvaluateDiscreteStates": [],
        "fmi3GetNumberOfVariableDependencies": [ctypes.c_uint32(vrs["head"]),
                                                ctypes.byref(ctypes.c_size_t())],
    }
    library = ctypes.CDLL(fmu.dll._name)  # fmpy's handle has its own argument types set
    for name, arguments in calls.items():
        fmu.reset()
        function = getattr(library, name)
        function.restype = ctypes.c_int
        assert function(ctypes.c_void_p(fmu.component), *arguments) == 3, name
        assert log.messages[-1][2].startswith(name), log.messages[-1]
    fmu.reset()
    fmu.enterInitializationMode(startTime=0.0)
    assert fmu.getFloat64([vrs["gate"]]) == [pytest.approx(0.9)]  # reset cleared the error


def test_model_exchange_states_derivatives_and_the_gate_limit_event(fmu3_paths):
    """The governor as FMI 3.0 model exchange: states and derivatives are the Python model's;
    an integrator overshooting GMAX gives a positive event indicator (also readable as the
    variable event_indicator[4]), and the discrete-state update puts the gate back on the
    limit and says the states changed."""
    from hydrofmu.models.governors.mechanical import MechanicalHydraulicGovernor

    log = Log()
    fmu, vrs = _open(fmu3_paths["governor_mechanical"], kind=FMU3Model)
    fmu.instantiate(logMessage=log)
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    model = MechanicalHydraulicGovernor()
    u = (0.95, 1.0, 0.0)
    x0 = model.initialize(model.default_inputs())
    fmu.setFloat64([vrs["speed"]], [u[0]])
    x = (ctypes.c_double * 3)()
    dx = (ctypes.c_double * 3)()
    fmu.getContinuousStates(x, 3)
    fmu.getContinuousStateDerivatives(dx, 3)
    assert tuple(x) == x0 and tuple(dx) == model.derivatives(x0, u)
    above = (x0[0], model.p.GMAX + 1e-3, x0[2])
    fmu.setContinuousStates((ctypes.c_double * 3)(*above), 3)
    n = len(model.switches)
    z = (ctypes.c_double * n)()
    fmu.getEventIndicators(z, n)
    assert tuple(z) == model.event_indicators(above, u) and z[3] > 0.0
    assert fmu.getFloat64([vrs[f"event_indicator[{i + 1}]"] for i in range(n)]) == list(z)
    fmu.enterEventMode()
    count = ctypes.c_size_t()  # FMI 3.0 asks the number in Instantiated and Event Mode
    fmu.dll.fmi3GetNumberOfEventIndicators(ctypes.c_void_p(fmu.component), ctypes.byref(count))
    assert count.value == n
    update = fmu.updateDiscreteStates()
    assert update[3]  # valuesOfContinuousStatesChanged
    fmu.getContinuousStates(x, 3)
    assert tuple(x) == model.limit(above, u) and x[1] == model.p.GMAX
    fmu.freeInstance()
