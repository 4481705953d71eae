"""The FMI contract of the native FMUs, call by call: what a host that calls in the wrong order,
with wrong values or for the wrong interface gets (fmi2Error and a message with a category,
never fmi2Fatal, never a crash), and what model exchange adds (states, derivatives, events).

The contract both flavours share (bad parameters, non-finite inputs, state get/set/serialise,
any communication step, reset) is tested in test_fmu.py on both.
"""
from __future__ import annotations

import ctypes

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, fmi2EventInfo)
from fmpy.logging import addLoggerProxy

from hydrofmu.backends.native.build import has_native
from hydrofmu.params import ParameterError
from hydrofmu.registry import REGISTRY

_LIBC = ctypes.CDLL(None)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(_LIBC.calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(_LIBC.free)


def _log(environment, name, status, category, message):
    _MESSAGES.append((status, (category or b"").decode(), (message or b"").decode()))


_MESSAGES: list[tuple[int, str, str]] = []
_LOGGER = fmi2CallbackLoggerTYPE(_log)
"""fmpy's logger proxy forwards every FMU's messages to the last callback registered, for the
rest of the process: the callback must live as long as the process (as the harness's does)."""


class Log:
    """The FMU's log: (status, category, message) of every message since it was made."""

    def __init__(self):
        _MESSAGES.clear()
        self.messages = _MESSAGES
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = _LOGGER
        self.callbacks.allocateMemory = _ALLOCATE
        self.callbacks.freeMemory = _FREE
        addLoggerProxy(ctypes.byref(self.callbacks))

    def text(self) -> str:
        return "\n".join(m for _, _, m in self.messages)


def _open(path, model_exchange=False, guid=None):
    md = read_model_description(str(path))
    kind = FMU2Model if model_exchange else FMU2Slave
    fmu = kind(guid=guid or md.guid, unzipDirectory=extract(str(path)), instanceName="c",
               modelIdentifier=md.coSimulation.modelIdentifier)
    return fmu, {v.name: v.valueReference for v in md.modelVariables}, md


@pytest.fixture
def turbine(fmu_paths):
    log = Log()
    fmu, vrs, _ = _open(fmu_paths["turbine_inelastic"])
    fmu.instantiate(callbacks=log.callbacks)
    yield fmu, vrs, log
    fmu.freeInstance()


def test_a_wrong_guid_or_interface_gives_no_instance_and_a_message_with_its_category(fmu_paths):
    log = Log()
    fmu, _, _ = _open(fmu_paths["turbine_inelastic"], guid="{not-this-fmu}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(callbacks=log.callbacks)
    assert log.messages[-1][:2] == (3, "logStatusError") and "GUID" in log.messages[-1][2]
    co_simulation_only = next(k for k, e in REGISTRY.items() if has_native(k)
                              and not e.model.has_ode)
    fmu, _, _ = _open(fmu_paths[co_simulation_only], model_exchange=True)
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(callbacks=log.callbacks)
    assert "supports co-simulation only" in log.messages[-1][2]
    fmu.freeLibrary()


def test_outputs_before_initialisation_are_an_error_not_a_crash(turbine):
    """FMI 2.0.5's tables allow no get before initialisation mode, of an output or of an
    input's start value (the model description has those)."""
    fmu, vrs, log = turbine
    for name in ("head", "gate"):
        fmu.reset()
        with pytest.raises(FMICallException, match="status 3"):
            fmu.getReal([vrs[name]])
        assert "fmi2GetReal called in state 'instantiated'; it is allowed in " in log.text()
    assert all(status != 4 for status, _, _ in log.messages)  # never fmi2Fatal


def test_calls_out_of_order_or_of_the_wrong_kind_are_errors_and_the_instance_stays_failed(
        turbine):
    fmu, vrs, log = turbine
    with pytest.raises(FMICallException, match="status 3"):
        fmu.doStep(0.0, 0.01)
    assert "fmi2DoStep called in state 'instantiated'; it is allowed in 'step mode'" in log.text()
    with pytest.raises(FMICallException, match="status 3"):
        fmu.setupExperiment(startTime=0.0)  # refused: the instance failed
    assert "in error state after an earlier error; call fmi2Reset" in log.text()
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    for call, message in [(lambda: fmu.setReal([vrs["head"]], [1.0]), "output head cannot be set"),
                          (lambda: fmu.getReal([vrs["limit_flag"]]), "is not a Real variable"),
                          (lambda: fmu.getReal([10 ** 6]), "value reference 1000000"),
                          (lambda: fmu.setReal([vrs["Tw"]], [2.0]), "parameter Tw is fixed"),
                          (lambda: fmu.doStep(0.5, 0.01), "does not match the end"),
                          (lambda: fmu.setDebugLogging(True, ["logNothing"]),
                           "unknown log category 'logNothing'")]:
        fmu.reset()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        with pytest.raises(FMICallException, match="status 3"):
            call()
        assert message in log.messages[-1][2], (message, log.messages[-1])
        assert log.messages[-1][1] == "logStatusError"


def test_a_state_serialised_by_another_fmu_is_refused(fmu_paths, turbine):
    fmu, _, log = turbine
    other, _, _ = _open(fmu_paths["rotor_isolated"])
    other.instantiate()
    other.setupExperiment(startTime=0.0)
    other.enterInitializationMode()
    other.exitInitializationMode()
    foreign = other.serializeFMUstate(other.getFMUstate())
    other.freeInstance()
    with pytest.raises(FMICallException, match="status 3"):
        fmu.deSerializeFMUstate(foreign)
    assert "saved by another FMU" in log.text() or "do not match" in log.text()
    with pytest.raises(FMICallException, match="status 3"):
        fmu.deSerializeFMUstate(b"\0" * 64)


def test_model_exchange_states_derivatives_and_the_gate_limit_event(fmu_paths):
    """The governor as model exchange: states and derivatives are the Python model's; with the
    speed far below reference the gate runs into GMAX: the indicator gate - GMAX changes sign,
    and at the event the FMU puts the gate back on the limit and says the states changed."""
    from hydrofmu.models.governors.mechanical import MechanicalHydraulicGovernor

    log = Log()
    fmu, vrs, md = _open(fmu_paths["governor_mechanical"], model_exchange=True)
    fmu.instantiate(callbacks=log.callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    info = fmi2EventInfo()
    fmu.fmi2NewDiscreteStates(fmu.component, ctypes.byref(info))
    fmu.enterContinuousTimeMode()
    model = MechanicalHydraulicGovernor()
    u = (0.95, 1.0, 0.0)
    x0 = model.initialize(model.default_inputs())
    fmu.setReal([vrs["speed"]], [u[0]])
    x = (ctypes.c_double * 3)()
    dx = (ctypes.c_double * 3)()
    fmu.fmi2GetContinuousStates(fmu.component, x, 3)
    fmu.fmi2GetDerivatives(fmu.component, dx, 3)
    assert tuple(x) == x0 and tuple(dx) == model.derivatives(x0, u)
    above = (x0[0], model.p.GMAX + 1e-3, x0[2])  # an integrator overshot the limit
    fmu.fmi2SetContinuousStates(fmu.component, (ctypes.c_double * 3)(*above), 3)
    z = (ctypes.c_double * len(model.switches))()
    fmu.fmi2GetEventIndicators(fmu.component, z, len(z))
    assert tuple(z) == model.event_indicators(above, u) and z[3] > 0.0
    assert md.numberOfEventIndicators == len(model.switches)
    fmu.enterEventMode()
    fmu.fmi2NewDiscreteStates(fmu.component, ctypes.byref(info))
    assert info.valuesOfContinuousStatesChanged
    fmu.fmi2GetContinuousStates(fmu.component, x, 3)
    assert tuple(x) == model.limit(above, u) and x[1] == model.p.GMAX
    do_step = fmu.dll.fmi2DoStep  # a co-simulation function, called on a model-exchange instance
    do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    assert do_step(fmu.component, 0.0, 0.01, 1) == 3
    assert "model-exchange instance" in log.text()
    fmu.freeInstance()


SWITCHES = [(key, f.name, info) for key, e in REGISTRY.items() if has_native(key)
            for f, info in e.model.Parameters().fields() if info.choices]
"""Every parameter of a native model that switches between forms of its equations, declared
once with its choices (the flags and PSS/E ICONs)."""


def test_the_flags_and_icons_are_declared_as_switches():
    """What the test below covers is only as good as the declarations: the five models with a
    flag or an ICON declare it as a switch (a range of [0, 1] would let 0.5 through)."""
    assert {(key, name) for key, name, _ in SWITCHES} == {
        ("governor_mechanical", "pilot_limited"), ("governor_enhanced", "JDEF"),
        ("governor_pid", "droop_on_power"), ("pidgov", "M"), ("wehgov", "M")}


@pytest.mark.parametrize("key, name, info", SWITCHES, ids=[f"{k}-{n}" for k, n, _ in SWITCHES])
def test_a_value_between_a_switchs_choices_is_refused_in_the_words_python_uses(fmu_paths, key,
                                                                             name, info):
    """A value between a switch's choices is no form of the equations: Python refuses it, and
    the native FMU (whose check is generated from the same declaration) in the same words; each
    choice is accepted."""
    between = 0.5 * (info.values[0] + info.values[1])
    with pytest.raises(ParameterError) as refused:
        REGISTRY[key].model.Parameters(**{name: between})
    words = str(refused.value)
    assert words.startswith(f"{REGISTRY[key].model.Parameters.label}: {name} = {between!r} "
                            f"must be {info.values[0]:g} (")
    log = Log()
    fmu, vrs, _ = _open(fmu_paths[key])
    fmu.instantiate(callbacks=log.callbacks)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.setReal([vrs[name]], [between])
        fmu.enterInitializationMode()
        with pytest.raises(FMICallException, match=r"fmi2ExitInitializationMode .*status 3"):
            fmu.exitInitializationMode()
        assert words in log.text()
        for value in info.values:
            fmu.reset()
            fmu.setupExperiment(startTime=0.0)
            fmu.setReal([vrs[name]], [value])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
    finally:
        fmu.freeInstance()


ODE = [key for key in REGISTRY if has_native(key) and REGISTRY[key].model.has_ode]


def _out_of_range(key, md):
    """(value reference, a value outside its range) of a parameter with a lower bound."""
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    for f, info in REGISTRY[key].model.Parameters().fields():
        if info.minimum is not None and not info.choices:
            return vrs[f.name], info.minimum - 1.0
    raise AssertionError("no parameter with a lower bound")


@pytest.mark.parametrize("key", ODE)
def test_a_state_that_cannot_be_restored_leaves_the_instance_failed_not_crashing(fmu_paths,
                                                                               key):
    """The legal sequence an importing tool crashed the FMUs with: initialisation mode, an
    output read (the steady state computed), a parameter set out of range, the FMU state got
    and set back (fmi2Error: the model cannot be rebuilt). The restore released the model and
    left the instance marked initialised; any derivative read then went through a NULL model.
    Now the instance is failed and has no values; fmi2Reset brings it back."""
    log = Log()
    fmu, vrs, md = _open(fmu_paths[key])
    fmu.instantiate(callbacks=log.callbacks)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        outputs = [v.valueReference for v in md.modelVariables
                   if v.causality == "output" and v.type == "Real"]
        derivatives = [v.valueReference for v in md.modelVariables if v.derivative is not None]
        fmu.getReal(outputs[:1])
        vr, bad = _out_of_range(key, md)
        fmu.setReal([vr], [bad])
        state = fmu.getFMUstate()
        with pytest.raises(FMICallException, match="status 3"):
            fmu.setFMUstate(state)
        assert "is out of range" in log.text()
        for each in derivatives + outputs:
            with pytest.raises(FMICallException, match="status 3"):
                fmu.getReal([each])
        assert "the instance failed before it had values" in log.text()
        assert all(status != 4 for status, _, _ in log.messages)
        fmu.freeFMUstate(state)
        fmu.reset()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.doStep(0.0, 0.01)
        assert len(fmu.getReal(derivatives + outputs)) == len(derivatives + outputs)
    finally:
        fmu.freeInstance()


def _serialised(fmu):
    """The bytes of the instance's FMU state, and where its values begin (after the magic
    text, the token and the size of the values, as instance.c writes them)."""
    state = fmu.getFMUstate()
    data = bytearray(fmu.serializeFMUstate(state))
    fmu.freeFMUstate(state)
    token = data.index(b"{")
    return data, data.index(b"\0", token) + 1 + 8


CORRUPTIONS = {
    "a mode no instance has": (lambda d, at: d.__setitem__(slice(at, at + 4),
                                                          (99).to_bytes(4, "little")),
                               "its mode is none of this FMU's"),
    "a flag that is not 0 or 1": (lambda d, at: d.__setitem__(slice(at + 4, at + 8),
                                                             (7).to_bytes(4, "little")),
                                  "its flags are not 0 or 1"),
    "uninitialised past initialisation": (lambda d, at: d.__setitem__(
        slice(at + 8, at + 12), (0).to_bytes(4, "little")), "holds no initialised model"),
    "one byte short": (lambda d, at: d.__delitem__(-1), "do not match the state's size"),
    "one byte more": (lambda d, at: d.append(0), "do not match the state's size"),
}


@pytest.mark.parametrize("corruption", CORRUPTIONS)
def test_a_corrupted_serialised_state_is_refused_whole_before_use(turbine, corruption):
    """A deserialised state is checked whole (mode, flags, sizes, values) before anything of
    it is used: a mode out of range once indexed the mode names past their end."""
    fmu, vrs, log = turbine
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    data, values = _serialised(fmu)
    change, message = CORRUPTIONS[corruption]
    change(data, values)
    with pytest.raises(FMICallException, match="status 3"):
        fmu.deSerializeFMUstate(bytes(data))
    assert message in log.text()
    fmu.reset()  # the instance is as it was: it runs
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 0.01)
