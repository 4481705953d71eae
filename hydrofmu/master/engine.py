"""The native stepping engine of the co-simulation master: the loop of
:meth:`CoSimulation.run <hydrofmu.master.cosim.CoSimulation.run>` in C (``c/engine.c``).

The fmpy engine makes, per communication step and FMU, some five ctypes calls and their Python
around them; for the small models of hydrofmu that is some 200 times the models' own arithmetic.
This engine is handed, once per run, the function pointers of the FMI functions of the
binaries fmpy has loaded, the instances, the connections, the events and the input signals'
values, and it steps the FMUs in C, calling the same FMI functions in the same order with the
same arguments as the fmpy engine: the results are the same to the last bit (a test runs every
shipped scenario on both). Python regains control every :data:`CHUNK` steps (a Ctrl-C keeps
the rows computed) and at a failure, which it reports as the fmpy engine does.

It drives hydrofmu's native FMUs (no Python inside: the loop never waits on the interpreter).
pythonfmu FMUs and FMUs of other tools stay with the fmpy engine, the reference.

The C is compiled with the master's other C (:mod:`~hydrofmu.master.library`, which says when
and where); where it cannot be, the master uses the fmpy engine and says why
(:func:`~hydrofmu.master.library.engine_library` raises
:class:`~hydrofmu.master.library.EngineUnavailable`).
"""
from __future__ import annotations

import ctypes
from typing import Callable, Sequence

import numpy as np

from .library import engine_library
from .results import Interrupts

CHUNK = 4096
"""steps per call into C: some milliseconds of a small plant's run, so a Ctrl-C is prompt"""

CALLS = {1: "event", 2: "signal", 3: "fmi2SetReal", 4: "fmi2DoStep", 5: "fmi2GetReal",
         6: "fmi2GetInteger", 7: "input"}
"""the failing call, as engine.c numbers them (HF_CALL_...)"""


class _Component(ctypes.Structure):
    _fields_ = [("component", ctypes.c_void_p), ("do_step", ctypes.c_void_p),
                ("get_real", ctypes.c_void_p), ("get_integer", ctypes.c_void_p),
                ("set_real", ctypes.c_void_p), ("real_outputs", ctypes.POINTER(ctypes.c_uint)),
                ("n_real", ctypes.c_size_t), ("integer_outputs", ctypes.POINTER(ctypes.c_uint)),
                ("n_integer", ctypes.c_size_t), ("integer_values", ctypes.POINTER(ctypes.c_int)),
                ("outputs", ctypes.POINTER(ctypes.c_double))]


class _Transfer(ctypes.Structure):
    _fields_ = [("target", ctypes.c_size_t), ("inputs", ctypes.POINTER(ctypes.c_uint)),
                ("n", ctypes.c_size_t), ("source", ctypes.POINTER(ctypes.c_size_t)),
                ("index", ctypes.POINTER(ctypes.c_size_t)),
                ("values", ctypes.POINTER(ctypes.c_double))]


class _Event(ctypes.Structure):
    _fields_ = [("time", ctypes.c_double), ("component", ctypes.c_size_t),
                ("input", ctypes.c_uint), ("value", ctypes.c_double)]


class _System(ctypes.Structure):
    _fields_ = [("components", ctypes.POINTER(_Component)), ("n_components", ctypes.c_size_t),
                ("transfers", ctypes.POINTER(_Transfer)), ("n_transfers", ctypes.c_size_t),
                ("events", ctypes.POINTER(_Event)), ("n_events", ctypes.c_size_t),
                ("next_event", ctypes.c_size_t), ("n_signals", ctypes.c_size_t),
                ("signal_component", ctypes.POINTER(ctypes.c_size_t)),
                ("signal_input", ctypes.POINTER(ctypes.c_uint)),
                ("signal_values", ctypes.POINTER(ctypes.c_double)),
                ("start_time", ctypes.c_double), ("step", ctypes.c_double),
                ("tolerance", ctypes.c_double), ("data", ctypes.POINTER(ctypes.c_double)),
                ("n_columns", ctypes.c_size_t)]


class Inputs(ctypes.Structure):
    """The inputs another master sets before a step: ``n`` of them, each the index of its
    component in the system, its value reference and its value (engine.c's HfInputs)."""

    _fields_ = [("n", ctypes.c_size_t), ("component", ctypes.POINTER(ctypes.c_size_t)),
                ("input", ctypes.POINTER(ctypes.c_uint)),
                ("values", ctypes.POINTER(ctypes.c_double))]


class Failure(ctypes.Structure):
    """Where the loop stopped: step ``step``, component index ``component``, the call
    (:data:`CALLS`), the event's or signal's index ``item`` and the FMI status."""

    _fields_ = [("step", ctypes.c_long), ("component", ctypes.c_size_t), ("call", ctypes.c_int),
                ("item", ctypes.c_size_t), ("status", ctypes.c_int)]


def _typed(library: ctypes.CDLL) -> ctypes.CDLL:
    """The library with the engine's argument types declared (without them, ctypes would pass
    the step numbers as C ints)."""
    library.hf_engine_run.argtypes = [ctypes.POINTER(_System), ctypes.c_long, ctypes.c_long,
                                      ctypes.POINTER(Failure)]
    library.hf_engine_run.restype = ctypes.c_int
    library.hf_engine_step.argtypes = [ctypes.POINTER(ctypes.POINTER(_System)),
                                       ctypes.POINTER(Inputs), ctypes.c_size_t, ctypes.c_double,
                                       ctypes.c_double, ctypes.POINTER(Failure)]
    library.hf_engine_step.restype = ctypes.c_int
    return library


def _address(fmu, name: str) -> int:
    return ctypes.cast(getattr(fmu.dll, name), ctypes.c_void_p).value


def _array(kind, values):
    values = list(values)
    return (kind * max(1, len(values)))(*values)


class NativeLoop:
    """One run's stepping loop in C, over the components and transfer plan of a
    :class:`~hydrofmu.master.cosim.CoSimulation` (its private ``_Component`` records and
    ``_plan_transfers()``): built after initialisation, stepped by :meth:`run`, or, for a
    system that another master steps, by :class:`ExternalSteps` (then with no events, signals
    or rows: :meth:`external`)."""

    def __init__(self, components: Sequence, plan, events: Sequence[tuple[float, int, int, float]],
                 signals: Sequence[tuple[int, int]], signal_values: np.ndarray, data: np.ndarray,
                 start_time: float, step: float, tolerance: float):
        self._library = _typed(engine_library())
        self._keep: list = []  # every array the C structure points into
        index = {id(c): i for i, c in enumerate(components)}
        records = (_Component * len(components))()
        for record, c in zip(records, components):
            fmu = c.fmu
            integers = _array(ctypes.c_int, [0] * len(c.int_vrs))
            self._keep.append(integers)
            record.component = fmu.component
            record.do_step = _address(fmu, "fmi2DoStep")
            record.get_real = _address(fmu, "fmi2GetReal")
            record.get_integer = _address(fmu, "fmi2GetInteger")
            record.set_real = _address(fmu, "fmi2SetReal")
            record.real_outputs = ctypes.cast(c.out_vrs, ctypes.POINTER(ctypes.c_uint))
            record.n_real = len(c.out_vrs)
            record.integer_outputs = ctypes.cast(c.int_vrs, ctypes.POINTER(ctypes.c_uint))
            record.n_integer = len(c.int_vrs)
            record.integer_values = integers
            record.outputs = ctypes.cast(c.out_values, ctypes.POINTER(ctypes.c_double))
        transfers = (_Transfer * max(1, len(plan)))()
        for record, (target, vrs, sources, values) in zip(transfers, plan):
            source = _array(ctypes.c_size_t, [index[id(s)] for s, _ in sources])
            output = _array(ctypes.c_size_t, [i for _, i in sources])
            self._keep += [source, output]
            record.target = index[id(target)]
            record.inputs = ctypes.cast(vrs, ctypes.POINTER(ctypes.c_uint))
            record.n = len(vrs)
            record.source = source
            record.index = output
            record.values = ctypes.cast(values, ctypes.POINTER(ctypes.c_double))
        event_records = _array(_Event, [_Event(*e) for e in events])
        signal_values = np.ascontiguousarray(signal_values, dtype=np.float64)
        self._signal_values = signal_values  # (steps x signals) for (component, input) each
        self._data = data
        signal_component = _array(ctypes.c_size_t, [s[0] for s in signals])
        signal_input = _array(ctypes.c_uint, [s[1] for s in signals])
        self._keep += [records, transfers, event_records, signal_component, signal_input]
        self._system = _System(
            records, len(components), transfers, len(plan), event_records, len(events), 0,
            len(signals), signal_component, signal_input,
            signal_values.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), start_time, step,
            tolerance, data.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), data.shape[1])

    @classmethod
    def external(cls, components: Sequence, plan) -> "NativeLoop":
        """The system of a plant stepped from outside: its components and connections."""
        return cls(components, plan, [], [], np.empty((0, 0)), np.empty((1, 1)), 0.0, 0.0, 0.0)

    def run(self, n_steps: int, on_failure: Callable[[Failure], None]) -> None:
        """Steps 0 .. n_steps - 1, :data:`CHUNK` at a time; ``on_failure`` raises the error of
        a failed call."""
        failure = Failure()
        with Interrupts() as interrupts:  # the loop's only Python is an FMU's log callback
            for first in range(0, n_steps, CHUNK):
                last = min(n_steps, first + CHUNK)
                if self._library.hf_engine_run(ctypes.byref(self._system), first, last,
                                               ctypes.byref(failure)):
                    on_failure(failure)
                interrupts.check()


class StepInputs:
    """The inputs of one system for :class:`ExternalSteps`, by name resolved once: ``targets``
    are (component index, value reference) pairs; :meth:`set` writes this step's values."""

    def __init__(self, targets: Sequence[tuple[int, int]]):
        self.component = _array(ctypes.c_size_t, [c for c, _ in targets])
        self.input = _array(ctypes.c_uint, [vr for _, vr in targets])
        self.values = (ctypes.c_double * max(1, len(targets)))()
        self.record = Inputs(len(targets), self.component, self.input, self.values)

    def set(self, values) -> None:
        for i, value in enumerate(values):
            self.values[i] = value


class ExternalSteps:
    """Systems that another master steps, together: :meth:`step` is one call into C for all
    of them (hf_engine_step), each with its :class:`StepInputs` set first."""

    def __init__(self, loops: Sequence[NativeLoop], inputs: Sequence[StepInputs]):
        self._library = loops[0]._library
        self._loops, self._inputs = list(loops), list(inputs)  # kept: C points into them
        self._systems = (ctypes.POINTER(_System) * len(loops))(
            *(ctypes.pointer(loop._system) for loop in loops))
        self._records = (Inputs * len(loops))(*(i.record for i in inputs))
        self._failure = Failure()

    def step(self, t: float, step: float) -> Failure | None:
        """One communication step from ``t`` over ``step`` of each system, in order; the
        failure (``failure.step``: the index of the system that failed, the ones after it
        not stepped) or None."""
        if self._library.hf_engine_step(self._systems, self._records, len(self._loops), t,
                                        step, ctypes.byref(self._failure)):
            return self._failure
        return None
