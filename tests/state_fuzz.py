"""A stateful fuzzer of a native FMU, run by test_state_fuzz.py in a process of its own on a
binary compiled from the FMU's own sources with AddressSanitizer and UndefinedBehaviorSanitizer
(a crash or a sanitizer report ends the process and fails the test).

    python state_fuzz.py UNZIPPED_FMU EXAMPLES [STEPS] [--search-only]

First the sequences an importing tool reported (reported_sequences), then the search
(``--search-only``: the search alone, to see what it finds by itself).

A hypothesis RuleBasedStateMachine keeps a model of each instance's state (the standards'
state machines, fmi_calls.STANDARD) and calls every function of the FMU's FMI version and of
each instance's interface with arguments drawn to hurt: value references of the FMU and past
it, values out of range, huge and not finite, times and steps off the communication point;
failing calls followed by more calls, Reset, FMU states got, set and freed across failures
and instances, serialised states with bytes changed, truncated and extended, up to three
instances at once. After each call:

* the status is OK, Warning, Discard or Error, never Fatal, and no message is Fatal or has
  no category;
* an Error comes with a message logged with status Error;
* a call the row of the instance's state allows is not refused for the state; one it does
  not allow is an Error naming the state.

Prints hypothesis's shrunk failing sequence and exits 1 on the first violation.
"""
from __future__ import annotations

import ctypes
import math
import sys
from pathlib import Path

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, precondition, rule

from fmi_calls import (MESSAGES, REFUSED, STANDARD, Binary, EventInfo2, arguments, c_char_p,
                       c_double, c_int, c_size_t, c_void_p)

BINARY: Binary  # set by main
STEPS_PER_EXAMPLE = 60
NUMBERS = st.sampled_from([0.0, 0.5, 0.9, 1.0, -1.0, 1e300, -1e300, math.nan, math.inf,
                           -math.inf, 1e-300, 2.0])
STEPS = st.sampled_from([0.01, 0.01, 0.05, 0.001, 1.0, 0.0, -0.01, 1e-9, math.nan, 30.0])


class Instance:
    """An instance and the state the model of the standard says it is in ('?': unknown, after
    a state of changed bytes was set)."""

    def __init__(self, pointer, me: bool):
        self.pointer, self.me, self.state, self.time = pointer, me, "I", 0.0


class FmuMachine(RuleBasedStateMachine):
    def __init__(self):
        super().__init__()
        self.b = BINARY
        self.instances: list[Instance] = []
        self.saved: list[tuple[c_void_p, str, bool]] = []  # state, its letter, saved by ME
        self.blobs: list[tuple[bytes, str, bool]] = []
        self.new_instance(False)

    # ----------------------------------------------------------------- instances
    def new_instance(self, me: bool) -> None:
        me = me and self.b.model_exchange
        self.instances.append(Instance(self.b.instantiate(me), me))

    @precondition(lambda self: len(self.instances) < 3)
    @rule(me=st.booleans())
    def another_instance(self, me):
        self.new_instance(me)

    @rule(which=st.integers(0, 2), me=st.booleans())
    def free_and_instantiate_again(self, which, me):
        instance = self.instances.pop(which % len(self.instances))
        self.b.free(instance.pointer)
        self.new_instance(me)

    def teardown(self):
        keeper = self.instances[0].pointer if self.instances else None
        word = "FMUstate" if self.b.version == 2 else "FMUState"
        for state, _, _ in self.saved:
            if keeper is not None:
                self.b.call(keeper, f"{self.b.p}Free{word}", ctypes.byref(state))
        for instance in self.instances:
            self.b.free(instance.pointer)

    # ------------------------------------------------------------------ the oracle
    def check(self, instance: Instance, function: str, status: int) -> None:
        messages = list(MESSAGES)
        assert status in (0, 1, 2, 3), f"{function} returned {status}"
        assert all(s in (0, 1, 2, 3) and category for s, category, _ in messages), messages
        if status == 3:
            assert any(s == 3 for s, _, _ in messages), f"{function}: Error without a message"
        refused = [text for _, _, text in messages if REFUSED.search(text)]
        if instance.state != "?":
            allowed = STANDARD[self.b.version][function][instance.me]
            if instance.state in allowed:
                assert not refused, (function, instance.state, refused)
            else:
                assert status == 3 and refused, (function, instance.state, status, messages)

    def after(self, instance: Instance, function: str, status: int, restored=None) -> None:
        """The model's next state: an Error fails the instance; a call that succeeds moves it
        as the standard's state machine does."""
        if status == 3:
            instance.state = "E"
            return
        if status == 2 or instance.state == "?" and not function.endswith("Reset"):
            return
        name = function[4:]
        moves = {"EnterInitializationMode": "N", "Terminate": "T", "Reset": "I",
                 "ExitInitializationMode": "V" if instance.me else "S",
                 "EnterContinuousTimeMode": "C", "EnterEventMode": "V"}
        if name in moves:
            instance.state = moves[name]
        elif name in ("SetFMUstate", "SetFMUState"):
            instance.state = restored
        if name == "Reset":
            instance.time = 0.0

    def call(self, instance: Instance, function: str, args: list, restored=None) -> int:
        MESSAGES.clear()
        status = self.b.call(instance.pointer, function, *args)
        self.check(instance, function, status)
        self.after(instance, function, status, restored)
        return status

    def pick(self, which: int) -> Instance:
        return self.instances[which % len(self.instances)]

    # ------------------------------------------------------------------ the calls
    @rule(which=st.integers(0, 2), data=st.data())
    def any_function(self, which, data):
        instance = self.pick(which)
        functions = [f for f in STANDARD[self.b.version] if hasattr(self.b.dll, f)
                     and not f.endswith(("SetFMUstate", "SetFMUState", "DeSerializeFMUstate",
                                         "DeserializeFMUState", "GetFMUstate", "GetFMUState"))]
        allowed = [f for f in functions if instance.state in
                   STANDARD[self.b.version][f][instance.me]]
        if allowed and data.draw(st.integers(0, 4)):  # mostly what the state allows
            functions = allowed
        function = data.draw(st.sampled_from(functions))
        self.call(instance, function, self.hostile(instance, function, data))

    @rule(which=st.integers(0, 2))
    def the_way_into_stepping(self, which):
        """What a host does first: most calls then act on a running instance."""
        instance, p = self.pick(which), self.b.p
        if instance.state != "I":
            self.call(instance, f"{p}Reset", [])
        if instance.state == "I":
            self.call(instance, f"{p}SetupExperiment" if p == "fmi2"
                      else "fmi3EnterInitializationMode",
                      [c_int(0), c_double(0), c_double(0.0), c_int(0), c_double(0)])
            if p == "fmi2" and instance.state == "I":
                self.call(instance, "fmi2EnterInitializationMode", [])
        if instance.state == "N":
            self.call(instance, f"{p}ExitInitializationMode", [])

    @rule(which=st.integers(0, 2))
    def into_initialization_mode(self, which):
        """Initialisation mode, and the computed values read there (as a host solving the
        initial algebraic loop across FMUs does)."""
        instance, p = self.pick(which), self.b.p
        if instance.state == "I":
            if p == "fmi2":
                self.call(instance, "fmi2SetupExperiment",
                          [c_int(0), c_double(0), c_double(0.0), c_int(0), c_double(0)])
            self.call(instance, f"{p}EnterInitializationMode", [] if p == "fmi2" else
                      [c_int(0), c_double(0), c_double(0.0), c_int(0), c_double(0)])
            self.read_every_computed_value(which)

    @precondition(lambda self: self.b.out_of_range)
    @rule(which=st.integers(0, 2), pick=st.integers(0, 1000))
    def a_parameter_out_of_range(self, which, pick):
        vr, value = self.b.out_of_range[pick % len(self.b.out_of_range)]
        name = "fmi2SetReal" if self.b.version == 2 else "fmi3SetFloat64"
        self.call(self.pick(which), name, [(ctypes.c_uint32 * 1)(vr), c_size_t(1),
                                           (c_double * 1)(value)]
                  + ([c_size_t(1)] if self.b.version == 3 else []))

    @rule(which=st.integers(0, 2), pick=st.integers(0, 1000))
    def read_a_computed_value(self, which, pick):
        """An output or a derivative: what needs the model."""
        vr = self.b.computed[pick % len(self.b.computed)]
        name = "fmi2GetReal" if self.b.version == 2 else "fmi3GetFloat64"
        self.call(self.pick(which), name, [(ctypes.c_uint32 * 1)(vr), c_size_t(1),
                                           (c_double * 1)()]
                  + ([c_size_t(1)] if self.b.version == 3 else []))

    @rule(which=st.integers(0, 2), data=st.data())
    def step_or_integrate(self, which, data):
        self.step_or_integrate_with(which, data.draw(STEPS))

    def step_or_integrate_with(self, which, h):
        instance, p = self.pick(which), self.b.p
        if instance.me:
            if instance.state == "V":
                self.call(instance, f"{p}EnterContinuousTimeMode", [])
            instance.time += 0.01
            self.call(instance, f"{p}SetTime", [c_double(instance.time)])
            self.call(instance, f"{p}CompletedIntegratorStep",
                      arguments(self.b, f"{p}CompletedIntegratorStep", True, instance.pointer))
        else:
            extra = [] if p == "fmi2" else [ctypes.byref(ctypes.c_bool()) for _ in range(3)] \
                + [ctypes.byref(c_double())]
            if self.call(instance, f"{p}DoStep", [c_double(instance.time), c_double(h),
                                                  c_int(1), *extra]) <= 1:
                instance.time += h

    @rule(which=st.integers(0, 2))
    def get_state(self, which):
        instance = self.pick(which)
        state = c_void_p()
        word = "FMUstate" if self.b.version == 2 else "FMUState"
        if self.call(instance, f"{self.b.p}Get{word}", [ctypes.byref(state)]) == 0:
            self.saved.append((state, instance.state, instance.me))
            size = c_size_t()
            if self.b.call(instance.pointer, f"{self.b.p}Serialized{word}Size", state,
                           ctypes.byref(size)) == 0:
                buffer = ctypes.create_string_buffer(size.value)
                if self.b.call(instance.pointer, f"{self.b.p}Serialize{word}", state, buffer,
                               size) == 0:
                    self.blobs.append((buffer.raw, instance.state, instance.me))
            MESSAGES.clear()

    def read_every_computed_value(self, which):
        for k in range(len(self.b.computed)):
            self.read_a_computed_value(which, k)

    @rule(which=st.integers(0, 2))
    def checkpoint_and_roll_back(self, which):
        """A host's checkpoint: the state got and at once set back, the outputs read again."""
        self.get_state(which)
        if self.saved and self.saved[-1][2] == self.pick(which).me:
            self.set_state(which, len(self.saved) - 1)
            self.read_every_computed_value(which)

    @precondition(lambda self: self.saved)
    @rule(which=st.integers(0, 2), pick=st.integers(0, 100))
    def set_state(self, which, pick):
        instance = self.pick(which)
        state, letter, _ = self.saved[pick % len(self.saved)]
        word = "FMUstate" if self.b.version == 2 else "FMUState"
        self.call(instance, f"{self.b.p}Set{word}", [state], restored=letter)

    @precondition(lambda self: self.blobs)
    @rule(which=st.integers(0, 2), pick=st.integers(0, 100),
          change=st.sampled_from(["none", "byte", "truncate", "extend", "zeros"]),
          where=st.integers(0, 10 ** 6), byte=st.integers(0, 255))
    def deserialise(self, which, pick, change, where, byte):
        instance = self.pick(which)
        data, letter, me = self.blobs[pick % len(self.blobs)]
        data = bytearray(data)
        if change == "byte":
            data[where % len(data)] = byte
        elif change == "truncate":
            del data[where % len(data):]
        elif change == "extend":
            data += bytes([byte]) * (1 + where % 16)
        elif change == "zeros":
            data[where % len(data):] = bytes(len(data) - where % len(data))
        state = c_void_p()
        name = "fmi2DeSerializeFMUstate" if self.b.version == 2 else "fmi3DeserializeFMUState"
        buffer = ctypes.create_string_buffer(bytes(data), max(len(data), 1))
        if self.call(instance, name, [buffer, c_size_t(len(data)), ctypes.byref(state)]) == 0:
            self.saved.append((state, letter if change == "none" else "?", me))

    # -------------------------------------------------------- arguments drawn to hurt
    def hostile(self, instance: Instance, function: str, data) -> list:
        b, v = self.b, self.b.version
        if function in ("fmi2GetReal", "fmi3GetFloat64", "fmi2GetInteger", "fmi3GetInt32"):
            vrs = data.draw(st.lists(st.sampled_from(b.vrs + [len(b.vrs), 2 ** 31 - 1]),
                                     max_size=3))
            kind = c_double if "Real" in function or "Float" in function else ctypes.c_int32
            n = len(vrs)
            values = data.draw(st.sampled_from([n, n + 1])) if v == 3 else n
            return [(ctypes.c_uint32 * max(n, 1))(*vrs), c_size_t(n),
                    (kind * max(values, 1))()] + ([c_size_t(values)] if v == 3 else [])
        if function in ("fmi2SetReal", "fmi3SetFloat64"):
            vr = data.draw(st.sampled_from(b.vrs + [len(b.vrs)]))
            value = data.draw(st.one_of(NUMBERS, st.sampled_from(
                [b.starts.get(vr, 1.0)] * 3 + [x + d for x in b.limits[:6] for d in (-1e-9,
                                                                                     1e-9)])))
            return [(ctypes.c_uint32 * 1)(vr), c_size_t(1), (c_double * 1)(value)] + (
                [c_size_t(1)] if v == 3 else [])
        if function.endswith("SetupExperiment") or function == "fmi3EnterInitializationMode":
            start = data.draw(st.sampled_from([0.0, 0.0, 5.0, -1.0, math.nan, math.inf]))
            return [c_int(0), c_double(0), c_double(start), c_int(1), c_double(10.0)]
        if function.endswith("SetDebugLogging"):
            category = data.draw(st.sampled_from([b"logAll", b"logStatusError", b"nothing"]))
            return [c_int(1), c_size_t(1), (c_char_p * 1)(category)]
        if function.endswith("SetTime"):
            return [c_double(data.draw(st.one_of(st.just(instance.time), NUMBERS)))]
        if function.endswith("SetContinuousStates"):
            n = data.draw(st.sampled_from([b.states, b.states, b.states + 1, 0]))
            values = data.draw(st.lists(st.one_of(st.just(1.0), st.just(0.9), NUMBERS),
                                        min_size=max(n, 1), max_size=max(n, 1)))
            return [(c_double * max(n, 1))(*values), c_size_t(n)]
        if function in ("fmi2DoStep", "fmi3DoStep"):
            t = data.draw(st.one_of(st.just(instance.time), NUMBERS))
            extra = [] if v == 2 else [ctypes.byref(ctypes.c_bool()) for _ in range(3)] \
                + [ctypes.byref(c_double())]
            return [c_double(t), c_double(data.draw(STEPS)), c_int(1), *extra]
        if function == "fmi2NewDiscreteStates":
            return [ctypes.byref(EventInfo2())]
        if "EventIndicators" in function or "ContinuousStates" in function \
                or "Derivatives" in function and "Directional" not in function \
                or "Nominals" in function:
            if function.startswith("fmi3GetNumberOf"):
                return [ctypes.byref(c_size_t())]
            n = b.indicators if "EventIndicators" in function else b.states
            n = data.draw(st.sampled_from([n, n, n + 1, 0]))
            return [(c_double * max(n + 1, 1))(), c_size_t(n)]
        return arguments(b, function, instance.me, instance.pointer)


def reported_sequences() -> None:
    """The sequence an importing tool crashed the FMUs with, and variants, on each interface:
    initialisation mode, a computed value read (the steady state), a parameter set out of
    range, the FMU state got and set back (an Error: the model cannot be rebuilt), then every
    computed value, vector and step; then Reset and a proper start. Each call is checked by
    the oracle, as in the fuzzer."""
    me_too = (False, True) if BINARY.model_exchange else (False,)
    for me in me_too:
        for bad in range(min(2, len(BINARY.out_of_range))):
            machine = FmuMachine()
            machine.free_and_instantiate_again(0, me)
            machine.into_initialization_mode(0)
            machine.read_a_computed_value(0, 0)
            machine.a_parameter_out_of_range(0, bad)
            machine.checkpoint_and_roll_back(0)
            for k in range(len(BINARY.computed)):
                machine.read_a_computed_value(0, k)
            instance, p = machine.instances[0], BINARY.p
            for name in STANDARD[BINARY.version]:
                if ("Get" in name and ("States" in name or "Derivatives" in name
                                       or "Indicators" in name) and "Directional" not in name
                        and hasattr(BINARY.dll, name)):
                    machine.call(instance, name, arguments(BINARY, name, me, instance.pointer))
            machine.step_or_integrate_with(0, 0.01)
            machine.get_state(0)
            machine.call(instance, f"{p}Reset", [])
            machine.the_way_into_stepping(0)
            machine.step_or_integrate_with(0, 0.01)
            assert instance.state in ("S", "C"), instance.state
            machine.teardown()


def main() -> int:
    global BINARY, STEPS_PER_EXAMPLE
    arguments_ = [a for a in sys.argv[1:] if a != "--search-only"]
    folder, examples = Path(arguments_[0]), int(arguments_[1])
    if len(arguments_) > 2:
        STEPS_PER_EXAMPLE = int(arguments_[2])
    BINARY = Binary(None, folder)
    FmuMachine.TestCase.settings = settings(
        max_examples=examples, stateful_step_count=STEPS_PER_EXAMPLE, deadline=None,
        derandomize=True, database=None, suppress_health_check=list(HealthCheck),
        print_blob=False)
    try:
        if "--search-only" not in sys.argv:
            reported_sequences()
        FmuMachine.TestCase().runTest()
    except AssertionError as failure:
        print(f"FAILED: {failure}", flush=True)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
