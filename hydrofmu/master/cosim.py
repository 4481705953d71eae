"""An fmpy-based co-simulation master for FMI 2.0 co-simulation FMUs.

* FMUs are wired by port name (:func:`~hydrofmu.master.wiring.connect_by_name`);
* during initialisation mode, values are propagated along the connections until they no
  longer change, so each FMU computes its steady state from its neighbours' outputs;
* the master steps every FMU with a fixed communication step ``h``, the time of step ``n``
  being ``t0 + n h`` (never accumulated), exchanging values between steps (Jacobi scheme);
* scheduled input changes are applied at the first communication point at or after their
  time;
* every output of every FMU is recorded at every communication point.

Two engines step the FMUs: the fmpy engine (Python, ctypes calls through fmpy), the reference,
which drives any FMI 2.0 co-simulation FMU; and the native engine
(:mod:`hydrofmu.master.engine`), the same loop in C, for hydrofmu's native FMUs, with
results identical to the bit. ``engine="auto"`` (the default) takes the native engine when
every FMU is a native hydrofmu FMU and a C compiler has built the engine, else the fmpy engine;
:attr:`CoSimulation.engine` says which, and :attr:`CoSimulation.engine_reason` why. The
default is ``HYDROFMU_ENGINE`` (:data:`ENGINE_VARIABLE`) where it is set, else ``auto``.

Any FMI call that returns fmi2Error or worse stops the run with a :class:`SimulationError`
that names the FMU, the call, the time and the messages the FMU logged.
"""
from __future__ import annotations

import ctypes
import itertools
import os
import shutil
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping, Sequence

import fmpy
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy

from .engine import CALLS, ExternalSteps, Failure, NativeLoop, StepInputs
from .engine_names import ENGINE_VARIABLE, ENGINES
from .library import EngineUnavailable, engine_library
from .results import Interrupts, Result
from .scenario import Event
from .wiring import Connection, connect_by_name

_STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]
NATIVE_TOOL = "(native C)"
"""the end of a native hydrofmu FMU's generationTool (``hydrofmu 0.1.0 (native C)``)"""
_INIT_PASSES = 50

# FMU log messages. fmpy formats the variadic arguments of the FMI logger in a native proxy
# that forwards to ONE process-wide Python callback, the last one registered. So the callback
# is module-level (it must outlive every FMU that might log, or the proxy calls freed memory)
# and dispatches on the component environment to the simulation the message belongs to.
_LOG_SINKS: dict[int, list[str]] = {}
_LOG_KEYS = itertools.count(1)
_CTRL_C_IN_LOG: list[bool] = []
"""a Ctrl-C that came while an FMU logged, outside the stepping loops' Interrupts: ctypes
would print it and drop it, so _log keeps it here and CoSimulation._call raises it"""


def _log(environment, instance, status, category, message) -> None:
    try:
        text = (f"[{_STATUS[status] if 0 <= status < 6 else status}] "
                f"{(instance or b'').decode(errors='replace')}: "
                f"{(message or b'').decode(errors='replace')}")
        sink = _LOG_SINKS.get(environment or 0)
        if sink is None:
            print(text, file=sys.stderr)
        else:
            sink.append(text)
    except KeyboardInterrupt:
        _CTRL_C_IN_LOG.append(True)


def _raise_ctrl_c_from_log() -> None:
    if _CTRL_C_IN_LOG:
        _CTRL_C_IN_LOG.clear()
        raise KeyboardInterrupt


_LOGGER = fmi2CallbackLoggerTYPE(_log)
# The C library's calloc and free themselves, by address (fmpy's, which are msvcrt's on
# Windows): wrapping the ctypes functions would route every allocation through Python.
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(ctypes.cast(fmpy.calloc, ctypes.c_void_p).value)
_FREE = fmi2CallbackFreeMemoryTYPE(ctypes.cast(fmpy.free, ctypes.c_void_p).value)


def _callbacks(key: int) -> fmi2CallbackFunctions:
    """FMI callbacks whose messages reach the simulation registered under ``key``."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _LOGGER
    callbacks.allocateMemory = _ALLOCATE
    callbacks.freeMemory = _FREE
    addLoggerProxy(ctypes.byref(callbacks))  # (re)points fmpy's proxy at _log
    callbacks.componentEnvironment = key
    return callbacks


class SimulationError(RuntimeError):
    """An FMU failed during a co-simulation; the message says which, where and why.

    ``partial`` holds the rows computed before the failure (None if it failed before the
    first communication point).
    """

    partial: "Result | None" = None


@dataclass
class _Component:
    name: str
    fmu: FMU2Slave
    unzip_dir: str
    inputs: dict[str, int]
    outputs: dict[str, int]
    parameters: dict[str, int]
    out_vrs: ctypes.Array
    out_values: ctypes.Array
    """every output as a double: the Real ones, then the Integer ones (a limit_flag)"""
    int_vrs: ctypes.Array
    int_values: ctypes.Array
    native: bool
    """a native hydrofmu FMU (C, no Python inside), which the native engine drives"""


class CoSimulation:
    """Load FMUs, wire them by port name and co-simulate them.

    ``fmus`` maps component names to FMU files; ``parameters`` gives parameter start values per
    component; ``connections`` replaces the wiring by port name (for systems where a port name
    occurs more than once); ``unzip_root`` is the folder to extract the FMUs in (default: the
    temporary folder); ``engine`` is ``"auto"``, ``"native"`` or ``"fmpy"`` (see the module's
    documentation). Use as a context manager, or call :meth:`close`.
    """

    def __init__(self, fmus: Mapping[str, str | Path],
                 parameters: Mapping[str, Mapping[str, float]] | None = None,
                 debug_logging: bool = False, connections: Sequence[Connection] | None = None,
                 unzip_root: str | Path | None = None, engine: str | None = None):
        source = "engine" if engine is not None else ENGINE_VARIABLE
        engine = engine if engine is not None else os.environ.get(ENGINE_VARIABLE) or "auto"
        if engine not in ENGINES:
            raise SimulationError(f"{source} = {engine!r}: expected one of {', '.join(ENGINES)}")
        self.messages: list[str] = []
        self._log_key = next(_LOG_KEYS)
        _LOG_SINKS[self._log_key] = self.messages
        self._callbacks = _callbacks(self._log_key)
        self._components: dict[str, _Component] = {}
        self._parameters = {k: dict(v) for k, v in (parameters or {}).items()}
        self._unzip_root = None if unzip_root is None else str(unzip_root)
        self._external: NativeLoop | None = None  # a system stepped from outside (start)
        try:
            for name, path in fmus.items():
                self._components[name] = self._load(name, Path(path), debug_logging)
            self.connections: list[Connection] = list(connections) if connections is not None \
                else connect_by_name({c.name: (list(c.inputs), list(c.outputs))
                                      for c in self._components.values()})
            for link in self.connections:
                if link.port not in self._component(link.source).outputs or \
                        link.port not in self._component(link.target).inputs:
                    raise SimulationError(f"connection {link.source}.{link.port} -> "
                                          f"{link.target}.{link.port}: no such output or input")
            self._check_start_values(self._parameters)
            self.output_names = [f"{c.name}.{port}" for c in self._components.values()
                                 for port in c.outputs]
            self.engine, self.engine_reason = self._choose_engine(engine)  # may compile it
        except BaseException:
            self.close()
            raise

    def _choose_engine(self, requested: str) -> tuple[str, str]:
        """The engine that runs, and why."""
        if requested == "fmpy":
            return "fmpy", "asked for"
        foreign = [c.name for c in self._components.values() if not c.native]
        if foreign:
            reason = (f"{', '.join(foreign)}: not a native hydrofmu FMU (the native engine drives "
                      "only those)")
        else:
            try:
                engine_library()
                return "native", "every FMU is a native hydrofmu FMU"
            except EngineUnavailable as error:
                reason = str(error)
        if requested == "native":
            raise SimulationError(f"the native engine cannot run this system: {reason}")
        return "fmpy", reason

    def _check_start_values(self, start_values: Mapping[str, Mapping[str, float]]) -> None:
        for name, values in start_values.items():
            component = self._component(name)
            for key in values:
                if key not in component.parameters and key not in component.inputs:
                    raise SimulationError(f"{name}: no parameter or input {key!r}; "
                                          f"parameters: {', '.join(component.parameters)}")

    def reset(self, parameters: Mapping[str, Mapping[str, float]] | None = None) -> None:
        """Return every FMU to its state after instantiation (fmi2Reset), for another run.

        ``parameters`` replace the start values given so far (None keeps them). The FMUs stay
        loaded and extracted: a study runs many cases through one set of instances.
        """
        if parameters is not None:
            self._check_start_values(parameters)
            self._parameters = {k: dict(v) for k, v in parameters.items()}
        for c in self._components.values():
            self._call(c, "fmi2Reset", c.fmu.reset)
        self.messages.clear()

    # ------------------------------------------------------------------ loading
    def _load(self, name: str, path: Path, debug_logging: bool) -> _Component:
        if not path.exists():
            raise SimulationError(f"{name}: FMU {path} not found (build it: hydrofmu build)")
        try:
            description = read_model_description(str(path))
        except (zipfile.BadZipFile, KeyError, ValueError) as error:  # fmpy's readers' errors
            raise SimulationError(f"{name}: {path} is not an FMU that can be read ({error})") \
                from None
        if description.coSimulation is None:
            raise SimulationError(f"{name}: {path} is not a co-simulation FMU")
        unzip_dir = tempfile.mkdtemp(prefix=f"hydrofmu_{name}_", dir=self._unzip_root)
        try:  # the extracted FMU is removed by close(), or here if loading does not finish
            return self._load_extracted(name, path, description, unzip_dir, debug_logging)
        except BaseException:
            shutil.rmtree(unzip_dir, ignore_errors=True)
            raise

    def _load_extracted(self, name: str, path: Path, description, unzip_dir: str,
                        debug_logging: bool) -> _Component:
        extract(str(path), unzipdir=unzip_dir)
        fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzip_dir, instanceName=name,
                        modelIdentifier=description.coSimulation.modelIdentifier)
        by_causality: dict[str, dict[str, int]] = {"input": {}, "output": {}, "parameter": {}}
        for v in description.modelVariables:
            if v.type == "Real" and v.causality in by_causality:
                by_causality[v.causality][v.name] = v.valueReference
        integers = {v.name: v.valueReference for v in description.modelVariables
                    if v.type == "Integer" and v.causality == "output"}
        outputs = {**by_causality["output"], **integers}
        component = _Component(
            name=name, fmu=fmu, unzip_dir=unzip_dir, inputs=by_causality["input"],
            outputs=outputs, parameters=by_causality["parameter"],
            out_vrs=(ctypes.c_uint * len(by_causality["output"]))(
                *by_causality["output"].values()),
            out_values=(ctypes.c_double * len(outputs))(),
            int_vrs=(ctypes.c_uint * len(integers))(*integers.values()),
            int_values=(ctypes.c_int * len(integers))(),
            native=(description.generationTool or "").startswith("hydrofmu")
            and (description.generationTool or "").endswith(NATIVE_TOOL))
        try:
            fmu.instantiate(callbacks=self._callbacks, loggingOn=debug_logging)
            _raise_ctrl_c_from_log()
        except BaseException as error:
            fmu.freeLibrary()
            if not isinstance(error, Exception):  # Ctrl-C: not the FMU's failure
                raise
            _raise_ctrl_c_from_log()
            raise SimulationError(f"{name}: fmi2Instantiate of {path} failed"
                                  + self._recent_messages()) from None
        return component

    def _component(self, name: str) -> _Component:
        try:
            return self._components[name]
        except KeyError:
            raise SimulationError(f"no component {name!r}; components: "
                                  f"{', '.join(self._components)}") from None

    def _recent_messages(self) -> str:
        return ("\nFMU messages:\n  " + "\n  ".join(self.messages[-10:])) if self.messages else ""

    def _call(self, component: _Component, what: str, function, *args, time=None):
        try:
            result = function(*args)
        except FMICallException as error:
            _raise_ctrl_c_from_log()  # Ctrl-C while the FMU said why: the user's, not its
            when = f" at t = {time:.9g} s" if time is not None else ""
            raise SimulationError(f"{component.name}: {what} failed{when} ({error})"
                                  + self._recent_messages()) from None
        if _CTRL_C_IN_LOG:
            _raise_ctrl_c_from_log()
        return result

    # ------------------------------------------------------------------ running
    def _read_outputs(self, component: _Component) -> None:
        fmu, n_real = component.fmu, len(component.out_vrs)
        fmu.fmi2GetReal(fmu.component, component.out_vrs, n_real, component.out_values)
        if component.int_vrs:
            fmu.fmi2GetInteger(fmu.component, component.int_vrs, len(component.int_vrs),
                               component.int_values)
            for i, value in enumerate(component.int_values):
                component.out_values[n_real + i] = value

    def _plan_transfers(self):
        """For each target component: (input vrs, list of (source, output index))."""
        plan = []
        for target in self._components.values():
            links = [(c, list(self._components[c.source].outputs).index(c.port))
                     for c in self.connections if c.target == target.name]
            if links:
                vrs = (ctypes.c_uint * len(links))(*(target.inputs[c.port] for c, _ in links))
                sources = [(self._components[c.source], index) for c, index in links]
                plan.append((target, vrs, sources, (ctypes.c_double * len(links))()))
        return plan

    def _transfer(self, plan, time=None) -> None:
        for target, vrs, sources, values in plan:
            for i, (source, index) in enumerate(sources):
                values[i] = source.out_values[index]
            self._call(target, "fmi2SetReal", target.fmu.fmi2SetReal, target.fmu.component,
                       vrs, len(vrs), values, time=time)

    def _set(self, component: _Component, name: str, value: float, time=None) -> None:
        vr = component.inputs.get(name, component.parameters.get(name))
        if vr is None:
            raise SimulationError(f"{component.name}: no input or parameter {name!r}")
        self._call(component, f"setting {name} = {value!r}", component.fmu.setReal, [vr],
                   [value], time=time)

    def _initialize(self, start_time: float, stop_time: float, plan, settle: bool) -> None:
        self._enter_initialization(start_time, stop_time)
        if settle:
            self._settle_connections(plan)
        self._exit_initialization()

    def _enter_initialization(self, start_time: float, stop_time: float) -> None:
        for c in self._components.values():
            self._call(c, "fmi2SetupExperiment", c.fmu.setupExperiment, None, start_time,
                       stop_time)
            self._call(c, "fmi2EnterInitializationMode", c.fmu.enterInitializationMode)
            for key, value in self._parameters.get(c.name, {}).items():
                self._set(c, key, value)

    def _exit_initialization(self) -> None:
        for c in self._components.values():
            self._call(c, "fmi2ExitInitializationMode", c.fmu.exitInitializationMode)
            self._call(c, "fmi2GetReal", self._read_outputs, c)

    def _settle_connections(self, plan) -> None:
        """In initialisation mode: pass outputs to inputs until no output changes."""
        previous = None
        for _ in range(_INIT_PASSES):
            for c in self._components.values():
                self._call(c, "fmi2GetReal (initialisation)", self._read_outputs, c)
            current = [tuple(c.out_values) for c in self._components.values()]
            if current == previous:
                return
            self._transfer(plan)
            previous = current
        raise SimulationError(f"initialisation did not settle in {_INIT_PASSES} passes: "
                              "the FMUs' steady states depend on each other in a loop")

    def run(self, stop_time: float, step: float, events: Sequence[Event] = (),
            start_time: float = 0.0,
            signals: Mapping[str, Callable[[float], float]] | None = None,
            initial_connections: str = "settled") -> Result:
        """Co-simulate from ``start_time`` to ``stop_time`` with communication step ``step``.

        ``signals`` drive inputs by functions of time, ``{"component.input": f}``: the master
        sets ``f(t)`` at each communication point ``t`` (a sinusoidal injection, a ramp). Each
        ``f`` is called at every communication point before the run starts, on both engines:
        a function of ``t`` alone (to feed an output back, connect the FMUs).

        ``initial_connections``: ``"settled"`` (the default) propagates values along the
        connections during initialisation until they no longer change, so the first step
        starts from the steady state the FMUs agree on; ``"zero"`` exchanges nothing during
        initialisation and gives every connected input 0 in the first step, as fmpy's SSP
        simulator (``fmpy.ssp.simulation.simulate_ssp``, 0.3) does: to reproduce that tool's
        results, not to study a plant (the first step sees a closed gate, no power, no speed).
        """
        if initial_connections not in ("settled", "zero"):
            raise SimulationError(f"initial_connections = {initial_connections!r}: expected "
                                  "'settled' or 'zero'")
        if not step > 0:
            raise SimulationError(f"communication step {step!r} s must be > 0")
        n_steps = int(round((stop_time - start_time) / step))
        if n_steps < 1 or abs(start_time + n_steps * step - stop_time) > 1e-9 * max(1, stop_time):
            raise SimulationError(f"stop time {stop_time} s is not start time {start_time} s "
                                  f"plus a whole number of steps of {step} s")
        for event in events:
            if event.input not in self._component(event.component).inputs:
                raise SimulationError(f"event at {event.time} s: {event.component} has no input "
                                      f"{event.input!r}")
        driven = []
        signal_values = np.empty((n_steps, len(signals or {})))  # row n: t = start_time + n step
        for k, (name, function) in enumerate((signals or {}).items()):
            component, _, port = name.partition(".")
            if port not in self._component(component).inputs:
                raise SimulationError(f"signal {name}: {component} has no input {port!r}")
            driven.append((self._components[component], port))
            signal_values[:, k] = [function(start_time + n * step) for n in range(n_steps)]
        plan = self._plan_transfers()
        self._initialize(start_time, stop_time, plan, settle=initial_connections == "settled")
        components = list(self._components.values())
        data = np.full((n_steps + 1, 1 + len(self.output_names)), np.nan)

        def record(row: int, t: float) -> None:
            column = 1
            for c in components:
                n = len(c.out_values)
                data[row, column:column + n] = c.out_values
                column += n
            data[row, 0] = t  # last: a row with its time is whole, even if Ctrl-C came here

        record(0, start_time)
        if initial_connections == "zero":
            for _, _, sources, _ in plan:
                for source, index in sources:
                    source.out_values[index] = 0.0  # what the first exchange carries
        try:
            if self.engine == "native":
                self._step_natively(data, n_steps, start_time, step, events, driven,
                                    signal_values, plan)
            else:
                self._step_all(record, n_steps, start_time, step, events, driven,
                               signal_values, plan)
        except (SimulationError, KeyboardInterrupt) as error:  # a failure, or Ctrl-C
            error.partial = Result.whole_rows(["time", *self.output_names], data, self.engine)
            raise
        for c in components:
            self._call(c, "fmi2Terminate", c.fmu.terminate)
        return Result(["time", *self.output_names], data, self.engine)

    def _step_all(self, record, n_steps, start_time, step, events, driven, signal_values,
                  plan):
        """The stepping loop: events and signals, exchange, doStep, outputs, record."""
        components = list(self._components.values())
        pending = sorted(events, key=lambda e: e.time)
        next_event = 0
        tolerance = 1e-9 * max(1.0, abs(start_time + n_steps * step))
        with Interrupts() as interrupts:  # a Ctrl-C between steps, never in an FMU's log
            for n in range(n_steps):
                t = start_time + n * step
                while next_event < len(pending) and pending[next_event].time <= t + tolerance:
                    event = pending[next_event]
                    next_event += 1
                    self._set(self._components[event.component], event.input, event.value, time=t)
                for (component, port), value in zip(driven, signal_values[n].tolist()):
                    self._set(component, port, value, time=t)
                self._transfer(plan, time=t)
                for c in components:
                    self._call(c, "fmi2DoStep", c.fmu.fmi2DoStep, c.fmu.component, t, step, 1,
                               time=t)
                for c in components:
                    self._call(c, "fmi2GetReal", self._read_outputs, c, time=t + step)
                record(n + 1, start_time + (n + 1) * step)
                interrupts.check()

    def _step_natively(self, data, n_steps, start_time, step, events, driven, signal_values,
                       plan):
        """The loop of :meth:`_step_all` in C (:mod:`hydrofmu.master.engine`), with its
        failures reported in the same words."""
        components = list(self._components.values())
        index = {c.name: i for i, c in enumerate(components)}
        pending = sorted(events, key=lambda e: e.time)

        def vr(component: _Component, name: str) -> int:
            return component.inputs.get(name, component.parameters.get(name))

        scheduled = [(e.time, index[e.component], vr(self._components[e.component], e.input),
                      e.value) for e in pending]
        signals = [(index[c.name], vr(c, port)) for c, port in driven]
        tolerance = 1e-9 * max(1.0, abs(start_time + n_steps * step))
        loop = NativeLoop(components, plan, scheduled, signals, signal_values, data, start_time,
                          step, tolerance)

        def item(failure: Failure) -> tuple[str, float]:
            if CALLS[failure.call] == "event":
                event = pending[failure.item]
                return event.input, event.value
            return driven[failure.item][1], float(signal_values[failure.step, failure.item])

        loop.run(n_steps, lambda failure: self._native_failure(
            failure, start_time + failure.step * step, step, item))

    def _native_failure(self, failure: Failure, t: float, step: float,
                        item: Callable[[Failure], tuple[str, float]]) -> None:
        """Raise the error of the native engine's failed call, in the fmpy engine's words;
        ``item`` names the input and value that an event, signal or input call was setting."""
        component = list(self._components.values())[failure.component]
        call = CALLS[failure.call]
        if call in ("event", "signal", "input"):
            port, value = item(failure)
            what, function = f"setting {port} = {value!r}", "fmi2SetReal"
        elif call in ("fmi2GetReal", "fmi2GetInteger"):
            what, function, t = "fmi2GetReal", call, t + step
        else:
            what = function = call
        _raise_ctrl_c_from_log()  # Ctrl-C while the FMU said why: the user's, not its
        raise SimulationError(f"{component.name}: {what} failed at t = {t:.9g} s "
                              f"({FMICallException(function, failure.status)})"
                              + self._recent_messages())

    # ------------------------------------------------ stepped by another master
    def start(self, start_time: float, stop_time: float) -> None:
        """Initialise for a run that another master steps (:meth:`step`), coupling these FMUs
        to a simulator of its own: parameters set and connections settled in initialisation
        mode, as :meth:`run` does. Inputs that no connection drives keep their start values
        (or the values given with the parameters) until :meth:`step` sets them. On the
        native engine, each step is then one call into C (and :class:`~hydrofmu.master.batch.
        Batch` steps several co-simulations in one)."""
        self.initialize(start_time, stop_time)
        self.finish_initialization()

    def initialize(self, start_time: float, stop_time: float) -> None:
        """The first half of :meth:`start`: the FMUs in initialisation mode, parameters set,
        connections settled, outputs read; :meth:`set_initial_inputs` may then set inputs
        that another simulator gives (a federation's initial values), and
        :meth:`finish_initialization` ends it."""
        self._plan = self._plan_transfers()
        self._enter_initialization(start_time, stop_time)
        self._settle_connections(self._plan)

    def set_initial_inputs(self, inputs: Mapping[str, float]) -> None:
        """In initialisation mode: set inputs ({"component.input": value}) and settle the
        connections again; the outputs are then the FMUs' initial ones for those inputs."""
        for name, value in inputs.items():
            component, _, port = name.partition(".")
            self._set(self._component(component), port, value)
        self._settle_connections(self._plan)

    def finish_initialization(self) -> None:
        """Leave initialisation mode (the second half of :meth:`start`): :meth:`step` next."""
        self._exit_initialization()
        self._external = (NativeLoop.external(list(self._components.values()), self._plan)
                          if self.engine == "native" else None)
        self._step_inputs: dict[tuple[str, ...], tuple[StepInputs, ExternalSteps]] = {}

    def step(self, t: float, step: float, inputs: Mapping[str, float]) -> None:
        """One communication step from ``t``: set ``inputs`` ({"component.input": value}),
        exchange along the connections, fmi2DoStep every FMU, read every output. The same
        calls with the same arguments on either engine, so the same outputs to the bit."""
        if self._external is not None:
            step_inputs, steps = self._external_inputs(tuple(inputs))
            step_inputs.set(inputs.values())
            failure = steps.step(t, step)
            if failure is not None:
                self._step_failure(failure, t, step, inputs)
            _raise_ctrl_c_from_log()
            return
        for name, value in inputs.items():
            component, _, port = name.partition(".")
            self._set(self._component(component), port, value, time=t)
        self._transfer(self._plan, time=t)
        for c in self._components.values():
            self._call(c, "fmi2DoStep", c.fmu.fmi2DoStep, c.fmu.component, t, step, 1, time=t)
        for c in self._components.values():
            self._call(c, "fmi2GetReal", self._read_outputs, c, time=t + step)

    def _external_inputs(self, names: tuple[str, ...]) -> tuple[StepInputs, ExternalSteps]:
        """The native step of these inputs, resolved once per set of names (the errors of
        an unknown component or input as :meth:`_set` words them)."""
        found = self._step_inputs.get(names)
        if found is None:
            index = {name: i for i, name in enumerate(self._components)}
            targets = []
            for name in names:
                component, _, port = name.partition(".")
                c = self._component(component)
                vr = c.inputs.get(port, c.parameters.get(port))
                if vr is None:
                    raise SimulationError(f"{component}: no input or parameter {port!r}")
                targets.append((index[component], vr))
            step_inputs = StepInputs(targets)
            found = self._step_inputs[names] = (
                step_inputs, ExternalSteps([self._external], [step_inputs]))
        return found

    def _step_failure(self, failure: Failure, t: float, step: float,
                      inputs: Mapping[str, float]) -> None:
        items = list(inputs.items())

        def item(failure: Failure) -> tuple[str, float]:
            name, value = items[failure.item]
            return name.partition(".")[2], value

        self._native_failure(failure, t, step, item)

    def outputs(self) -> np.ndarray:
        """Every output now, in the order of :attr:`output_names`."""
        return np.concatenate([np.frombuffer(c.out_values) for c in self._components.values()])

    def output(self, name: str) -> float:
        """The output ``component.port`` now."""
        component, _, port = name.partition(".")
        c = self._component(component)
        if port not in c.outputs:
            raise SimulationError(f"{component} has no output {port!r}; outputs: "
                                  f"{', '.join(c.outputs)}")
        return c.out_values[list(c.outputs).index(port)]

    def close(self) -> None:
        """Free every instance and remove the extracted FMUs."""
        for c in self._components.values():
            try:
                c.fmu.freeInstance()  # fmpy frees the instance and unloads the FMU's binary
            except Exception:  # freeing after a failed instance must not mask the failure
                pass
            shutil.rmtree(c.unzip_dir, ignore_errors=True)
        self._components = {}
        _LOG_SINKS.pop(self._log_key, None)
        _raise_ctrl_c_from_log()  # one that came as an instance said goodbye: all is freed

    def __enter__(self) -> "CoSimulation":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
