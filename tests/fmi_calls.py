"""FMI calls straight into a native FMU's binary with ctypes, for the tests of its state
machine (test_state_machine.py) and the stateful fuzzer (state_fuzz.py): the standards'
tables of which function is allowed in which state, the binary, and well-formed arguments for
a call of any function.

States are letters: I instantiated, N initialization mode, S step mode (FMI 2.0
stepComplete), V event mode, C continuous-time mode, T terminated, E error (FMI 3.0: entered
Terminated on an error), P/F/X step in progress/failed/canceled and K configuration mode (never
entered by these FMUs: they step synchronously, never discard, have no structural parameters).
"""
from __future__ import annotations

import ctypes
import re
import zipfile
from pathlib import Path
from xml.etree import ElementTree

c_double, c_int, c_size_t, c_void_p, c_char_p = (ctypes.c_double, ctypes.c_int, ctypes.c_size_t,
                                                 ctypes.c_void_p, ctypes.c_char_p)
STATE = "IN" + "SVC" + "TE"  # the states an instance reaches, in the order they are reached

# ------------------------------------------------------------------ the standards' tables
_FMI2_GET, _FMI2_STATE = ("NSFXTE", "NVCTE"), ("INSFXTE", "INVCTE")
STANDARD2 = {  # function: (co-simulation, model exchange)
    "fmi2SetDebugLogging": ("INSPFXTE", "INVCTE"),
    "fmi2SetupExperiment": ("I", "I"),
    "fmi2EnterInitializationMode": ("I", "I"),
    "fmi2ExitInitializationMode": ("N", "N"),
    "fmi2Terminate": ("SF", "VC"),
    "fmi2Reset": ("INSFXTE", "INVCTE"),
    "fmi2GetReal": _FMI2_GET, "fmi2GetInteger": _FMI2_GET, "fmi2GetBoolean": _FMI2_GET,
    "fmi2GetString": _FMI2_GET,
    "fmi2SetReal": ("INS", "INVC"), "fmi2SetInteger": ("INS", "INV"),
    "fmi2SetBoolean": ("INS", "INV"), "fmi2SetString": ("INS", "INV"),
    "fmi2GetFMUstate": _FMI2_STATE, "fmi2SetFMUstate": _FMI2_STATE,
    "fmi2FreeFMUstate": _FMI2_STATE, "fmi2SerializedFMUstateSize": _FMI2_STATE,
    "fmi2SerializeFMUstate": _FMI2_STATE, "fmi2DeSerializeFMUstate": _FMI2_STATE,
    "fmi2GetDirectionalDerivative": _FMI2_GET,
    "fmi2SetRealInputDerivatives": ("INS", ""),
    "fmi2GetRealOutputDerivatives": ("SFXTE", ""),
    "fmi2DoStep": ("S", ""),
    "fmi2CancelStep": ("P", ""),
    "fmi2GetStatus": ("SPFT", ""), "fmi2GetRealStatus": ("SPFT", ""),
    "fmi2GetIntegerStatus": ("SPFT", ""), "fmi2GetBooleanStatus": ("SPFT", ""),
    "fmi2GetStringStatus": ("SPFT", ""),
    "fmi2EnterEventMode": ("", "VC"),
    "fmi2NewDiscreteStates": ("", "V"),
    "fmi2EnterContinuousTimeMode": ("", "V"),
    "fmi2CompletedIntegratorStep": ("", "C"),
    "fmi2SetTime": ("", "C"),  # and V for a pure discrete-time FMU, which these are not
    "fmi2SetContinuousStates": ("", "C"),
    "fmi2GetEventIndicators": ("", "NVCTE"), "fmi2GetContinuousStates": ("", "NVCTE"),
    "fmi2GetDerivatives": ("", "NVCTE"),
    "fmi2GetNominalsOfContinuousStates": ("", "INVCTE"),
}

_ALL3 = "INSVCTEK"  # the super state FMU State Settable: every state
_FMI3_GET = ("NSTE", "NVCTE")
FMI3_TYPES = ("Float32", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64",
               "UInt64", "Boolean", "String", "Binary")
STANDARD3 = {
    **{f"fmi3{name}": (_ALL3, _ALL3) for name in (
        "SetDebugLogging", "Reset", "GetFMUState", "SetFMUState", "FreeFMUState",
        "SerializedFMUStateSize", "SerializeFMUState", "DeserializeFMUState",
        # described with the model structure, in no state's list: allowed as the above
        "GetNumberOfVariableDependencies", "GetVariableDependencies")},
    "fmi3EnterInitializationMode": ("I", "I"),
    "fmi3ExitInitializationMode": ("N", "N"),
    "fmi3EnterEventMode": ("", "C"),  # co-simulation: S, with event mode, which it has not
    "fmi3Terminate": ("S", "VC"),
    "fmi3GetFloat64": _FMI3_GET, **{f"fmi3Get{t}": _FMI3_GET for t in FMI3_TYPES},
    "fmi3SetFloat64": ("INS", "INVC"), "fmi3SetFloat32": ("INS", "INVC"),
    **{f"fmi3Set{t}": ("INS", "INV") for t in FMI3_TYPES if t != "Float32"},
    "fmi3GetDirectionalDerivative": _FMI3_GET, "fmi3GetAdjointDerivative": _FMI3_GET,
    "fmi3EnterConfigurationMode": ("IS", "IV"),
    "fmi3ExitConfigurationMode": ("K", "K"),
    "fmi3GetClock": ("", "V"), "fmi3SetClock": ("", "V"),
    **{f"fmi3{verb}{what}{kind}": ("N", "NV") for verb in ("Get", "Set")
       for what in ("Interval", "Shift") for kind in ("Decimal", "Fraction")},
    "fmi3EvaluateDiscreteStates": ("", "V"),
    "fmi3UpdateDiscreteStates": ("", "V"),
    "fmi3ActivateModelPartition": ("", ""),  # scheduled execution
    "fmi3EnterStepMode": ("V", ""),
    "fmi3DoStep": ("S", ""),
    "fmi3GetOutputDerivatives": ("STE", ""),
    "fmi3EnterContinuousTimeMode": ("", "V"),
    "fmi3CompletedIntegratorStep": ("", "C"),
    "fmi3SetTime": ("", "C"),
    "fmi3SetContinuousStates": ("", "C"),
    **{f"fmi3{name}": ("", "NVCTE") for name in (
        "GetContinuousStateDerivatives", "GetEventIndicators", "GetContinuousStates",
        "GetNominalsOfContinuousStates")},
    "fmi3GetNumberOfEventIndicators": ("", "IVK"),
    "fmi3GetNumberOfContinuousStates": ("", "IVK"),
}
STANDARD = {2: STANDARD2, 3: STANDARD3}


# -------------------------------------------------------------------- the FMUs doing it
LOG2 = ctypes.CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p, c_char_p)
"""FMI 2.0's logger, with the first variadic argument: hydrofmu logs every text as "%s"."""
LOG3 = ctypes.CFUNCTYPE(None, c_void_p, c_int, c_char_p, c_char_p)
MESSAGES: list[tuple[int, bytes, str]] = []
"""Every message the FMUs log: (status, category, text)."""
LIBC = ctypes.CDLL(None)


@LOG2
def _log2(environment, name, status, category, message, argument):
    text = argument if message == b"%s" else message
    MESSAGES.append((status, category, (text or b"").decode(errors="replace")))


@LOG3
def _log3(environment, status, category, message):
    MESSAGES.append((status, category, (message or b"").decode()))


class Callbacks2(ctypes.Structure):
    _fields_ = [("logger", LOG2), ("allocateMemory", c_void_p), ("freeMemory", c_void_p),
                ("stepFinished", c_void_p), ("componentEnvironment", c_void_p)]


class EventInfo2(ctypes.Structure):
    _fields_ = [("newDiscreteStatesNeeded", c_int), ("terminateSimulation", c_int),
                ("nominalsOfContinuousStatesChanged", c_int),
                ("valuesOfContinuousStatesChanged", c_int), ("nextEventTimeDefined", c_int),
                ("nextEventTime", c_double)]


REFUSED = re.compile(r" called in state '|in error state after an earlier error|"
                     r"not a function of ")


class Binary:
    """A native FMU's binary, loaded with ctypes (no wrapper between: any call in any state)."""

    def __init__(self, fmu: Path, folder: Path):
        """``fmu`` unzipped into ``folder`` (``fmu`` None: ``folder`` holds it unzipped)."""
        if fmu is not None:
            zipfile.ZipFile(fmu).extractall(folder)
        root = ElementTree.parse(folder / "modelDescription.xml").getroot()
        self.version = 3 if root.get("fmiVersion") == "3.0" else 2
        self.token = (root.get("instantiationToken") or root.get("guid")).encode()
        identifier = root.find("CoSimulation").get("modelIdentifier")
        self.model_exchange = root.find("ModelExchange") is not None
        platform = "x86_64-linux" if self.version == 3 else "linux64"
        self.dll = ctypes.CDLL(str(folder / "binaries" / platform / f"{identifier}.so"))
        variables = list(root.find("ModelVariables"))
        self.vrs = [int(v.get("valueReference")) for v in variables]
        self.reals = [int(v.get("valueReference")) for v in variables
                      if v.tag == "Float64" or v.find("Real") is not None]
        self.starts = {int(v.get("valueReference")): float(
            v.get("start") if self.version == 3 else v.find("Real").get("start"))
            for v in variables if v.get("causality") in ("input", "parameter")
            and (v.tag == "Float64" or v.find("Real") is not None)}
        self.limits = [float((v if self.version == 3 else v.find("Real")).get(bound))
                       for v in variables if v.get("causality") == "parameter"
                       for bound in ("min", "max")
                       if (v if self.version == 3 else v.find("Real")) is not None
                       and (v if self.version == 3 else v.find("Real")).get(bound)]
        self.input = next(int(v.get("valueReference")) for v in variables
                          if v.get("causality") == "input")
        self.output = next(int(v.get("valueReference")) for v in variables
                           if v.get("causality") == "output"
                           and (v.tag == "Float64" or v.find("Real") is not None))
        self.states = sum(1 for v in variables if v.get("derivative") is not None)
        self.computed = [int(v.get("valueReference")) for v in variables
                         if v.get("causality") in ("output", "local")
                         and (v.tag == "Float64" or v.find("Real") is not None)]
        """Outputs, derivatives and other values computed from the model."""
        self.out_of_range = [
            (int(v.get("valueReference")), float(real.get(bound)) + (-1.0 if bound == "min"
                                                                     else 1.0))
            for v in variables if v.get("causality") == "parameter"
            for real in [v if self.version == 3 else v.find("Real")] if real is not None
            for bound in ("min", "max") if real.get(bound)]
        """(parameter, a value just past one of its bounds)."""
        self.indicators = (len(root.findall("ModelStructure/EventIndicator"))
                           if self.version == 3 else int(root.get("numberOfEventIndicators")))
        self.callbacks = Callbacks2(_log2, ctypes.cast(LIBC.calloc, c_void_p),
                                    ctypes.cast(LIBC.free, c_void_p), None, None)
        self.p = f"fmi{self.version}"

    def call(self, instance, name, *arguments) -> int:
        function = getattr(self.dll, name)
        function.restype = c_int
        return function(instance, *arguments)

    def instantiate(self, me: bool):
        if self.version == 2:
            f = self.dll.fmi2Instantiate
            f.restype = c_void_p
            instance = f(b"states", c_int(0 if me else 1), self.token, None,
                         ctypes.byref(self.callbacks), c_int(0), c_int(0))
        elif me:
            f = self.dll.fmi3InstantiateModelExchange
            f.restype = c_void_p
            instance = f(b"states", self.token, None, c_int(0), c_int(0), None, _log3)
        else:
            f = self.dll.fmi3InstantiateCoSimulation
            f.restype = c_void_p
            instance = f(b"states", self.token, None, c_int(0), c_int(0), c_int(0), c_int(0),
                         None, c_size_t(0), None, _log3, None)
        assert instance
        return c_void_p(instance)

    def free(self, instance):
        self.dll[f"{self.p}FreeInstance"].restype = None
        self.dll[f"{self.p}FreeInstance"](instance)

    def reach(self, instance, state: str, me: bool) -> None:
        """Take a fresh instance to ``state`` the way a host does."""
        p = self.p
        steps = {"I": [], "N": ["init"], "S": ["init", "exit"], "V": ["init", "exit"],
                 "C": ["init", "exit", "ct"], "T": ["init", "exit", "terminate"],
                 "E": ["init", "exit", "error"]}[state]
        for step in steps:
            if step == "init":
                if self.version == 2:
                    assert self.call(instance, "fmi2SetupExperiment", c_int(0), c_double(0),
                                     c_double(0.0), c_int(0), c_double(0)) == 0
                    assert self.call(instance, "fmi2EnterInitializationMode") == 0
                else:
                    assert self.call(instance, "fmi3EnterInitializationMode", c_int(0),
                                     c_double(0), c_double(0.0), c_int(0), c_double(0)) == 0
            elif step == "exit":
                assert self.call(instance, f"{p}ExitInitializationMode") == 0
            elif step == "ct":
                assert self.call(instance, f"{p}EnterContinuousTimeMode") == 0
            elif step == "terminate":
                assert self.call(instance, f"{p}Terminate") == 0
            else:  # an output cannot be set: the instance is in error state
                name = "fmi2SetReal" if self.version == 2 else "fmi3SetFloat64"
                extra = [] if self.version == 2 else [c_size_t(1)]
                assert self.call(instance, name, (ctypes.c_uint32 * 1)(self.output),
                                 c_size_t(1), (c_double * 1)(1.0), *extra) == 3

    def saved_state(self, me: bool) -> c_void_p:
        """An FMU state of another instance with the same interface, past initialisation."""
        other = self.instantiate(me)
        self.reach(other, "V" if me else "S", me)
        state = c_void_p()
        word = "FMUstate" if self.version == 2 else "FMUState"
        assert self.call(other, f"{self.p}Get{word}", ctypes.byref(state)) == 0
        self.free(other)  # a state outlives its instance
        return state


def arguments(b: Binary, function: str, me: bool, instance) -> list:
    """Arguments for one call of ``function``: well formed, so that a refusal is the state's."""
    v = b.version
    vr_in, vr_out = (ctypes.c_uint32 * 1)(b.input), (ctypes.c_uint32 * 1)(b.output)
    n_states, n_indicators = b.states, b.indicators
    flag = [ctypes.byref(ctypes.c_bool() if v == 3 else c_int()) for _ in range(6)]
    if function in ("fmi2SetupExperiment", "fmi3EnterInitializationMode"):
        return [c_int(0), c_double(0), c_double(0.0), c_int(0), c_double(0)]
    if function.endswith("SetDebugLogging"):
        return [c_int(1), c_size_t(0), None]
    if function in ("fmi2GetReal", "fmi3GetFloat64"):
        return [vr_out, c_size_t(1), (c_double * 1)()] + ([c_size_t(1)] if v == 3 else [])
    if function in ("fmi2SetReal", "fmi3SetFloat64"):
        value = (c_double * 1)(0.9)
        return [vr_in, c_size_t(1), value] + ([c_size_t(1)] if v == 3 else [])
    if re.match(r"fmi[23][GS]et(Integer|Boolean|String|Float32|U?Int\d+)$", function):
        return [None, c_size_t(0), None] + ([c_size_t(0)] if v == 3 else [])
    if function in ("fmi3GetBinary", "fmi3SetBinary"):
        return [None, c_size_t(0), None, None, c_size_t(0)]
    if function.endswith(("GetFMUstate", "GetFMUState")):
        return [ctypes.byref(c_void_p())]
    if function.endswith(("SetFMUstate", "SetFMUState")):
        return [b.saved_state(me)]
    if function.endswith(("FreeFMUstate", "FreeFMUState")):
        return [ctypes.byref(c_void_p())]
    if function.endswith(("SerializedFMUstateSize", "SerializedFMUStateSize")):
        return [b.saved_state(me), ctypes.byref(c_size_t())]
    if function.endswith(("SerializeFMUstate", "SerializeFMUState")):
        return [b.saved_state(me), ctypes.create_string_buffer(1 << 16), c_size_t(1 << 16)]
    if function.endswith(("DeSerializeFMUstate", "DeserializeFMUState")):
        return [ctypes.create_string_buffer(8), c_size_t(8), ctypes.byref(c_void_p())]
    if function == "fmi2DoStep":
        return [c_double(0.0), c_double(0.01), c_int(1)]
    if function == "fmi3DoStep":
        return [c_double(0.0), c_double(0.01), c_int(1), *flag[:3], ctypes.byref(c_double())]
    if function.startswith("fmi2Get") and function.endswith("Status"):
        value = c_double() if "Real" in function else c_int() if "String" not in function \
            else c_char_p()
        return [c_int(2 if "Real" in function else 3 if "Boolean" in function else 0),
                ctypes.byref(value)]
    if function == "fmi2NewDiscreteStates":
        return [ctypes.byref(EventInfo2())]
    if function == "fmi3UpdateDiscreteStates":
        return [*flag[:5], ctypes.byref(c_double())]
    if function.endswith("CompletedIntegratorStep"):
        return [c_int(1), *flag[:2]]
    if function.endswith("SetTime"):
        return [c_double(0.0)]
    if function.endswith("SetContinuousStates"):
        x = (c_double * max(n_states, 1))()
        if me:  # the states of an instance in continuous-time mode: valid ones
            other = b.instantiate(True)
            b.reach(other, "C", True)
            b.call(other, f"fmi{v}GetContinuousStates", x, c_size_t(n_states))
            b.free(other)
            MESSAGES.clear()
        return [x, c_size_t(n_states)]
    if function.endswith(("GetEventIndicators",)):
        return [(c_double * max(n_indicators, 1))(), c_size_t(n_indicators)]
    if re.search(r"Get(ContinuousStates|Derivatives|ContinuousStateDerivatives|Nominals)",
                 function):
        return [(c_double * max(n_states, 1))(), c_size_t(n_states)]
    if function.startswith("fmi3GetNumberOf") and "Variable" not in function:
        return [ctypes.byref(c_size_t())]
    if function == "fmi3GetNumberOfVariableDependencies":
        return [ctypes.c_uint32(b.output), ctypes.byref(c_size_t())]
    if function == "fmi3GetVariableDependencies":
        return [ctypes.c_uint32(b.output), None, None, None, None, c_size_t(0)]
    # the rest take no arguments, or arguments never read (not provided by this FMU)
    return [None] * {"fmi2GetDirectionalDerivative": 6, "fmi2SetRealInputDerivatives": 4,
                     "fmi2GetRealOutputDerivatives": 4, "fmi3GetDirectionalDerivative": 8,
                     "fmi3GetAdjointDerivative": 8, "fmi3GetClock": 3, "fmi3SetClock": 3,
                     "fmi3GetIntervalDecimal": 4, "fmi3GetIntervalFraction": 5,
                     "fmi3SetIntervalDecimal": 3, "fmi3SetIntervalFraction": 4,
                     "fmi3GetShiftDecimal": 3, "fmi3GetShiftFraction": 4,
                     "fmi3SetShiftDecimal": 3, "fmi3SetShiftFraction": 4,
                     "fmi3ActivateModelPartition": 2, "fmi3GetOutputDerivatives": 5,
                     }.get(function, 0)


