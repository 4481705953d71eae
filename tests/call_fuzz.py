"""Random FMI calls in random states, run in a process of its own by test_call_fuzz.py (a crash
then fails the test instead of ending the session).

    python call_fuzz.py FMU SEED CALLS

Loads the FMU's binary with ctypes (no fmpy wrapper between: any call in any mode), makes
CALLS calls drawn at random from every FMI function of its version and interface with random
value references (the FMU's and others), values (finite, non-finite, huge), times and step
sizes, FMU states and byte strings, freeing and instantiating anew now and then. Prints one
line per problem found (a status other than OK, Warning, Discard or Error; a message logged
with status Fatal or without a category) and exits 1 if there was any, 0 otherwise.
"""
from __future__ import annotations

import ctypes
import os
import random
import sys
import zipfile
from pathlib import Path
from tempfile import TemporaryDirectory
from xml.etree import ElementTree

from fmi_calls import LOG2, LOG3, Callbacks2, EventInfo2  # beside this script

c_double, c_int, c_size_t, c_void_p, c_char_p = (ctypes.c_double, ctypes.c_int, ctypes.c_size_t,
                                                 ctypes.c_void_p, ctypes.c_char_p)
PROBLEMS: list[str] = []
LOGGED: list[tuple[int, bytes]] = []
TRACE = bool(os.environ.get("HYDROFMU_FUZZ_TRACE"))


def _logged(status, category, message):
    LOGGED.append((status, category))
    if status not in (0, 1, 2, 3) or not category:
        PROBLEMS.append(f"message logged with status {status} and category {category!r}: "
                        f"{(message or b'')[:200]!r}")


@LOG2
def log2(environment, name, status, category, message, argument):
    _logged(status, category, argument if message == b"%s" else message)


@LOG3
def log3(environment, status, category, message):
    _logged(status, category, message)


LIBC = ctypes.CDLL(None)


class Fuzz:
    def __init__(self, fmu: Path, seed: int, folder: Path):
        self.rng = random.Random(seed)
        zipfile.ZipFile(fmu).extractall(folder)
        root = ElementTree.parse(folder / "modelDescription.xml").getroot()
        self.version = 3 if root.get("fmiVersion") == "3.0" else 2
        self.token = (root.get("instantiationToken") or root.get("guid")).encode()
        cs = root.find("CoSimulation")
        self.identifier = cs.get("modelIdentifier")
        self.model_exchange = root.find("ModelExchange") is not None
        self.resources = (folder / "resources").as_uri().encode()
        platform = "x86_64-linux" if self.version == 3 else "linux64"
        self.dll = ctypes.CDLL(str(folder / "binaries" / platform / f"{self.identifier}.so"))
        variables = root.find("ModelVariables")
        self.vrs = [int(v.get("valueReference")) for v in variables]
        def start(v):
            return float(v.get("start") if self.version == 3 else v.find("Real").get("start"))

        def real(v):
            return v.tag == "Float64" if self.version == 3 else v.find("Real") is not None

        self.inputs = [(int(v.get("valueReference")), start(v)) for v in variables
                       if v.get("causality") == "input"]
        self.reals = [int(v.get("valueReference")) for v in variables if real(v)]
        self.states = sum(1 for v in variables if v.get("derivative") is not None)
        self.indicators = (len(root.findall("ModelStructure/EventIndicator")) if self.version == 3
                           else int(root.get("numberOfEventIndicators", "0")))
        self.callbacks = Callbacks2(log2, ctypes.cast(LIBC.calloc, c_void_p),
                                    ctypes.cast(LIBC.free, c_void_p), None, None)
        self.instance = None
        self.saved: list[c_void_p] = []
        self.statuses: dict[tuple[str, int], int] = {}

    # ------------------------------------------------------------------ random arguments
    def vr_array(self):
        n = self.rng.choice([0, 1, 1, 2, 3])
        pool = self.vrs + [len(self.vrs), 10 ** 6, 2 ** 31 - 1]
        return (ctypes.c_uint32 * max(n, 1))(*[self.rng.choice(pool) for _ in range(n)]), n

    def number(self):
        return self.rng.choice([0.0, 1.0, 0.9, -1.0, 1e300, -1e300, float("nan"), float("inf"),
                                self.rng.uniform(-2, 2), self.rng.uniform(0, 1.5), 1e-300])

    def step(self):
        self.h = self.rng.choice([0.01, 0.01, 0.01, 0.001, 0.3, 1.0, 0.0, -0.01, 1e-9,
                                  float("nan"), 100.0])
        return self.h

    def time(self):
        """Mostly the current communication point, sometimes any time."""
        if self.rng.random() < 0.8:
            return self.t
        return self.rng.choice([0.0, self.rng.uniform(0, 5), -1.0, float("nan")])

    def start(self):
        """The proper way into stepping (or event mode): most random calls then act on an
        initialised instance, not on one refusing everything after its first error."""
        p = f"fmi{self.version}"
        if self.version == 2:
            self.call("fmi2SetupExperiment", c_int(0), c_double(0), c_double(0.0), c_int(0),
                      c_double(0))
            self.call("fmi2EnterInitializationMode")
        else:
            self.call("fmi3EnterInitializationMode", c_int(0), c_double(0), c_double(0.0),
                      c_int(0), c_double(0))
        self.call(f"{p}ExitInitializationMode")
        self.t = 0.0

    # --------------------------------------------------------------------------- calls
    def function(self, name, restype=c_int):
        f = getattr(self.dll, name)
        f.restype = restype
        return f

    def call(self, name, *arguments):
        if TRACE:
            print(name, *arguments, file=sys.stderr, flush=True)
        status = self.function(name)(self.instance, *arguments)
        self.statuses[name, status] = self.statuses.get((name, status), 0) + 1
        self.last = status
        if status not in (0, 1, 2, 3):
            PROBLEMS.append(f"{name} returned {status}")
        return status

    def instantiate(self):
        me = self.model_exchange and self.rng.random() < 0.4
        if self.version == 2:
            f = self.function("fmi2Instantiate", c_void_p)
            self.instance = f(b"fuzz", c_int(0 if me else 1), self.token, self.resources,
                              ctypes.byref(self.callbacks), c_int(0),
                              c_int(self.rng.random() < 0.3))
        elif me:
            f = self.function("fmi3InstantiateModelExchange", c_void_p)
            self.instance = f(b"fuzz", self.token, self.resources, c_int(0), c_int(0), None,
                              log3)
        else:
            f = self.function("fmi3InstantiateCoSimulation", c_void_p)
            self.instance = f(b"fuzz", self.token, self.resources, c_int(0), c_int(0), c_int(0),
                              c_int(0), None, c_size_t(0), None, log3, None)
        if not self.instance:
            PROBLEMS.append("instantiation failed")
        self.instance = c_void_p(self.instance)
        self.me = me
        self.saved = []
        self.t = 0.0

    def free(self):
        for state in self.saved:
            if TRACE:
                print("state", state.value, file=sys.stderr, flush=True)
            self.call(f"fmi{self.version}Free{'FMUstate' if self.version == 2 else 'FMUState'}",
                      ctypes.byref(state))
        self.function(f"fmi{self.version}FreeInstance", None)(self.instance)
        self.instance = None

    def benign(self):
        """A call a host running the FMU properly would make (values near the start values,
        the current communication point), so that the random ones hit running instances."""
        p, v = f"fmi{self.version}", self.version
        draw = self.rng.random()
        if draw < 0.35 and not self.me:
            return f"{p}DoStep", [c_double(self.t), c_double(self.step()), c_int(1),
                                  *([] if v == 2 else [ctypes.byref(ctypes.c_bool())
                                                       for _ in range(3)]
                                    + [ctypes.byref(c_double())])]
        if draw < 0.6 and self.inputs:
            vr, start = self.rng.choice(self.inputs)
            value = start * self.rng.uniform(0.0, 1.3)
            arguments = [(ctypes.c_uint32 * 1)(vr), c_size_t(1), (c_double * 1)(value)]
            return f"{p}SetReal" if v == 2 else "fmi3SetFloat64", arguments + (
                [] if v == 2 else [c_size_t(1)])
        if draw < 0.85 or not self.me:
            n = self.rng.randint(1, 4)
            vrs = [self.rng.choice(self.reals) for _ in range(n)]
            arguments = [(ctypes.c_uint32 * n)(*vrs), c_size_t(n), (c_double * n)()]
            return (f"{p}GetReal" if v == 2 else "fmi3GetFloat64"), arguments + (
                [] if v == 2 else [c_size_t(n)])
        me = [("SetTime", [c_double(self.t + 0.01)]),
              ("CompletedIntegratorStep", [c_int(1), ctypes.byref(ctypes.c_int(0)),
                                           ctypes.byref(ctypes.c_int(0))]),
              ("EnterEventMode", []), ("EnterContinuousTimeMode", []),
              ("GetDerivatives" if v == 2 else "GetContinuousStateDerivatives",
               [(c_double * max(self.states, 1))(), c_size_t(self.states)])]
        name, arguments = self.rng.choice(me)
        return p + name, arguments

    def random_call(self):
        v = self.version
        if self.rng.random() < 0.6:
            name, arguments = self.benign()
            self.name_of_last = name
            self.call(name, *arguments)
            return
        choices = self.calls2() if v == 2 else self.calls3()
        name, arguments = self.rng.choice(choices)()
        self.name_of_last = name
        self.call(name, *arguments)

    def _values(self, n, kind=c_double):
        return (kind * max(n, 1))(*[self.number() if kind is c_double else
                                    self.rng.choice([0, 1, -1, 7]) for _ in range(n)])

    def _state_calls(self, p, state_word):
        def get():
            state = c_void_p()
            self.saved.append(state)
            return f"{p}Get{state_word}", [ctypes.byref(state)]

        def put():
            if not self.saved:
                return get()
            return f"{p}Set{state_word}", [self.rng.choice(self.saved)]

        def size():
            if not self.saved:
                return get()
            return f"{p}Serialized{state_word}Size", [self.rng.choice(self.saved),
                                                      ctypes.byref(c_size_t())]

        def serialize():
            if not self.saved:
                return get()
            state = self.rng.choice(self.saved)
            n = c_size_t(0)
            self.function(f"{p}Serialized{state_word}Size")(self.instance, state,
                                                             ctypes.byref(n))
            buffer = ctypes.create_string_buffer(max(n.value, 1) + 16)
            length = self.rng.choice([n.value, max(n.value - 1, 0)])
            return f"{p}Serialize{state_word}", [state, buffer, c_size_t(length)]

        def deserialize():
            data = bytes(self.rng.getrandbits(8) for _ in range(self.rng.choice([0, 8, 64,
                                                                                 300])))
            state = c_void_p()
            self.saved.append(state)
            name = f"{p}DeSerialize{state_word}" if p == "fmi2" else f"{p}Deserialize{state_word}"
            return name, [ctypes.create_string_buffer(data, max(len(data), 1)),
                          c_size_t(len(data)), ctypes.byref(state)]

        return [get, put, size, serialize, deserialize]

    def _vector_calls(self, p, names):
        def vector(name, n):
            return lambda: (name, [(c_double * max(n + 1, 1))(),
                                   c_size_t(self.rng.choice([n, n, n + 1, 0]))])
        return [vector(name, self.indicators if "EventIndicators" in name else self.states)
                for name in names]

    def calls2(self):
        p = "fmi2"

        def get(name, kind=c_double):
            def make():
                vr, n = self.vr_array()
                return name, [vr, c_size_t(n), (kind * max(n, 1))()]
            return make

        def put(name, kind=c_double):
            def make():
                vr, n = self.vr_array()
                return name, [vr, c_size_t(n), self._values(n, kind)]
            return make

        calls = [
            lambda: ("fmi2SetupExperiment", [c_int(0), c_double(0), c_double(self.time()),
                                             c_int(1), c_double(10.0)]),
            lambda: ("fmi2EnterInitializationMode", []),
            lambda: ("fmi2ExitInitializationMode", []),
            lambda: ("fmi2ExitInitializationMode", []),
            lambda: ("fmi2Terminate", []),
            lambda: ("fmi2Reset", []),
            get("fmi2GetReal"), get("fmi2GetReal"), get("fmi2GetInteger", c_int),
            get("fmi2GetBoolean", c_int),
            put("fmi2SetReal"), put("fmi2SetReal"), put("fmi2SetInteger", c_int),
            put("fmi2SetBoolean", c_int),
            lambda: ("fmi2DoStep", [c_double(self.time()), c_double(self.step()), c_int(1)]),
            lambda: ("fmi2DoStep", [c_double(self.time()), c_double(self.step()), c_int(1)]),
            lambda: ("fmi2CancelStep", []),
            lambda: ("fmi2GetRealStatus", [c_int(self.rng.choice([0, 1, 2, 3])),
                                           ctypes.byref(c_double())]),
            lambda: ("fmi2GetBooleanStatus", [c_int(self.rng.choice([0, 3])),
                                              ctypes.byref(c_int())]),
            lambda: ("fmi2SetDebugLogging", [c_int(1), c_size_t(1),
                                             (c_char_p * 1)(self.rng.choice(
                                                 [b"logAll", b"logNothing"]))]),
            lambda: ("fmi2GetDirectionalDerivative",
                     [(ctypes.c_uint32 * 1)(1), c_size_t(1), (ctypes.c_uint32 * 1)(1),
                      c_size_t(1), (c_double * 1)(1.0), (c_double * 1)()]),
            lambda: ("fmi2SetRealInputDerivatives",
                     [(ctypes.c_uint32 * 1)(1), c_size_t(1), (c_int * 1)(1),
                      (c_double * 1)(0.0)]),
            *self._state_calls(p, "FMUstate"),
        ]
        if self.me:
            calls += [
                lambda: ("fmi2EnterEventMode", []),
                lambda: ("fmi2NewDiscreteStates", [ctypes.byref(EventInfo2())]),
                lambda: ("fmi2EnterContinuousTimeMode", []),
                lambda: ("fmi2CompletedIntegratorStep", [c_int(1), ctypes.byref(c_int()),
                                                         ctypes.byref(c_int())]),
                lambda: ("fmi2SetTime", [c_double(self.time())]),
                lambda: ("fmi2SetContinuousStates",
                         [self._values(self.states), c_size_t(self.states)]),
                *self._vector_calls(p, ["fmi2GetDerivatives", "fmi2GetEventIndicators",
                                        "fmi2GetContinuousStates",
                                        "fmi2GetNominalsOfContinuousStates"]),
            ]
        return calls

    def calls3(self):
        p = "fmi3"

        def get(name, kind=c_double):
            def make():
                vr, n = self.vr_array()
                m = self.rng.choice([n, n, n + 1])
                return name, [vr, c_size_t(n), (kind * max(m, 1))(), c_size_t(m)]
            return make

        def put(name, kind=c_double):
            def make():
                vr, n = self.vr_array()
                return name, [vr, c_size_t(n), self._values(n, kind), c_size_t(n)]
            return make

        flags = [ctypes.byref(ctypes.c_bool()) for _ in range(5)]
        calls = [
            lambda: ("fmi3EnterInitializationMode", [c_int(0), c_double(0),
                                                     c_double(self.time()), c_int(1),
                                                     c_double(10.0)]),
            lambda: ("fmi3ExitInitializationMode", []),
            lambda: ("fmi3ExitInitializationMode", []),
            lambda: ("fmi3Terminate", []),
            lambda: ("fmi3Reset", []),
            lambda: ("fmi3EnterEventMode", []),
            lambda: ("fmi3EnterStepMode", []),
            lambda: ("fmi3EnterConfigurationMode", []),
            lambda: ("fmi3EvaluateDiscreteStates", []),
            get("fmi3GetFloat64"), get("fmi3GetFloat64"), get("fmi3GetInt32", ctypes.c_int32),
            get("fmi3GetUInt8", ctypes.c_uint8), get("fmi3GetFloat32", ctypes.c_float),
            put("fmi3SetFloat64"), put("fmi3SetFloat64"), put("fmi3SetInt32", ctypes.c_int32),
            lambda: ("fmi3DoStep", [c_double(self.time()), c_double(self.step()), c_int(1),
                                    *flags[:3], ctypes.byref(c_double())]),
            lambda: ("fmi3DoStep", [c_double(self.time()), c_double(self.step()), c_int(1),
                                    *flags[:3], ctypes.byref(c_double())]),
            lambda: ("fmi3SetDebugLogging", [c_int(1), c_size_t(1),
                                             (c_char_p * 1)(self.rng.choice(
                                                 [b"logAll", b"logNothing"]))]),
            lambda: ("fmi3GetNumberOfContinuousStates", [ctypes.byref(c_size_t())]),
            lambda: ("fmi3GetNumberOfEventIndicators", [ctypes.byref(c_size_t())]),
            *self._state_calls(p, "FMUState"),
        ]
        if self.me:
            calls += [
                lambda: ("fmi3UpdateDiscreteStates", [*flags, ctypes.byref(c_double())]),
                lambda: ("fmi3EnterContinuousTimeMode", []),
                lambda: ("fmi3CompletedIntegratorStep", [c_int(1), *flags[:2]]),
                lambda: ("fmi3SetTime", [c_double(self.time())]),
                lambda: ("fmi3SetContinuousStates",
                         [self._values(self.states), c_size_t(self.states)]),
                *self._vector_calls(p, ["fmi3GetContinuousStateDerivatives",
                                        "fmi3GetEventIndicators", "fmi3GetContinuousStates",
                                        "fmi3GetNominalsOfContinuousStates"]),
            ]
        return calls

    def run(self, calls: int):
        self.instantiate()
        self.last = 0
        for _ in range(calls):
            draw = self.rng.random()
            if draw < 0.02:
                self.free()
                self.instantiate()
            elif self.last == 3 and draw < 0.5:
                self.call(f"fmi{self.version}Reset")
                self.t = 0.0
            elif draw < 0.1:
                self.start()
            else:
                self.random_call()
                if self.last <= 1 and "DoStep" in self.name_of_last:
                    self.t += self.h
        self.free()


def main() -> int:
    fmu, seed, calls = Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
    with TemporaryDirectory(prefix="hydrofmu_fuzz_") as folder:
        fuzz = Fuzz(fmu, seed, Path(folder))
        fuzz.run(calls)
    if TRACE:
        for (name, status), n in sorted(fuzz.statuses.items()):
            print(f"{name} -> {status}: {n}", file=sys.stderr)
    for problem in dict.fromkeys(PROBLEMS):
        print(problem)
    return 1 if PROBLEMS else 0


if __name__ == "__main__":
    sys.exit(main())
