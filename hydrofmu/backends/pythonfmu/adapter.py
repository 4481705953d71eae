"""One generic pythonfmu slave for every registered model.

A generated script (see :mod:`hydrofmu.backends.build`) subclasses :class:`ModelSlave` and sets
``model_class`` (and the parameter values baked in at build time). Everything else is here:

* variables come from :func:`~hydrofmu.fmu.variables.variable_table`, values live in one list
  indexed by value reference;
* during initialisation mode the outputs follow the inputs through the model's steady state, so
  a master can propagate values before ``fmi2ExitInitializationMode``; that mode ends with an
  error if an input is not a plausible operating point (``Port.plausible``);
* outputs are computed from the current state and the current inputs: after ``fmi2SetReal``
  on an input, ``fmi2GetReal`` gives the outputs at the new inputs (direct feedthrough, as
  the model description declares it);
* ``do_step`` advances the model over the communication step with the inputs held;
* nothing raises into pythonfmu (which would turn any exception into fmi2Fatal and free the
  instance). Problems are logged and recorded in ``fmu_status``; the FMU's binary
  (``shim.c``) reads it and returns fmi2Error. After an error the instance stays failed until
  ``fmi2Reset``;
* refusals are fmi2Error, not fmi2Discard: each is an error of the call or its values (bad
  parameters, non-finite inputs, wrong call sequence, mismatched time) or a state that became
  non-finite, and none would succeed if retried with a shorter step (the internal sub-steps do
  not depend on the communication step), the case the standard keeps fmi2Discard for;
* the FMU state is everything that shapes the future: variable values, model state, setpoints,
  time and mode; it serialises to JSON (exact float round trip).
"""
from __future__ import annotations

import json
import math
from typing import Any, ClassVar

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Status

from ...models.base import Model
from ...params import ParameterError
from ...fmu.variables import STATUS_VR, variable_table

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3

_TIME_TOLERANCE = 1e-9
"""Relative tolerance on the current communication point (rounding of t0 + n h)."""


class ModelSlave(Fmi2Slave):
    """pythonfmu slave running any :class:`~hydrofmu.models.base.Model`."""

    model_class: ClassVar[type[Model]]
    parameter_values: ClassVar[dict[str, float]] = {}
    """Parameter values baked in at build time (start values of the parameters)."""

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        params = self.model_class.Parameters(**self.parameter_values)
        self._table = variable_table(self.model_class, params)
        self._kind = [v.kind for v in self._table]
        self._name = [v.name for v in self._table]
        self._start = [None if v.integer else v.start for v in self._table]
        self._real_vrs = frozenset(v.vr for v in self._table if not v.integer)
        self._integer_outputs = frozenset(v.vr for v in self._table
                                          if v.integer and v.kind == "output")
        self._plausible = [(v.name, v.vr, v.plausible, v.start, v.unit) for v in self._table
                           if v.plausible is not None]
        self._vr = {kind: [v.vr for v in self._table if v.kind == kind]
                    for kind in ("parameter", "input", "output", "state", "setpoint")}
        self._input_vrs = self._vr["input"]
        names = [port.name for port in self.model_class.outputs]
        self._flag_index = names.index("limit_flag") if "limit_flag" in names else None
        self._flag = 0.0
        self._n_states = len(self._vr["state"])
        self._minima = [(i, state) for i, state in enumerate(self.model_class.states)
                        if state.minimum is not None]
        self._reset_instance()

    # ---------------------------------------------------------------- bookkeeping
    def _reset_instance(self) -> None:
        self._values = list(self._start)
        self._model: Model | None = None
        self._x: tuple[float, ...] = ()
        self._mode = "instantiated"
        self._time = 0.0
        self._status = OK
        self._failed = False
        self._stale = True  # the steady state needs computing from parameters and inputs
        self._outputs_stale = False  # an input changed since the outputs were computed

    def _begin(self) -> bool:
        """Start an FMI call: clear the status unless the instance has failed."""
        if self._failed:
            self._status = ERROR
            self.log("the instance is in error state after an earlier error; "
                     "call fmi2Reset or fmi2FreeInstance", Fmi2Status.error)
            return False
        self._status = OK
        return True

    def _error(self, message: str) -> None:
        self.log(message, Fmi2Status.error)
        self._status = ERROR
        self._failed = True

    def _internal_error(self, where: str, exc: Exception) -> None:
        self._error(f"{where}: {type(exc).__name__}: {exc}")

    def _inputs(self) -> tuple[float, ...]:
        values = self._values
        return tuple([values[vr] for vr in self._input_vrs])

    def _build_model(self) -> Model:
        values = {self._name[vr]: self._values[vr] for vr in self._vr["parameter"]}
        return self.model_class(self.model_class.Parameters(**values))

    def _publish(self, x: tuple[float, ...], u: tuple[float, ...],
                 setpoints: bool = False) -> bool:
        """Write outputs and states (and setpoints, which change only at initialisation);
        refuse with an error, keeping the previous values, if any is not finite."""
        y = self._model.output(x, u)
        s = self._model.setpoint_values() if setpoints else ()
        named = x if len(x) == self._n_states else x[:self._n_states]
        # One test for all: a sum is finite only if every term is (per-unit values are far
        # from overflowing a double).
        if not math.isfinite(sum(y) + sum(named) + sum(s)):
            self._report_non_finite(y, named, s)
            return False
        for i, state in self._minima:
            if not named[i] >= state.minimum:
                self._error(f"state {state.name} = {named[i]!r} {state.unit} fell below "
                            f"{state.minimum!r} {state.unit} at t = {self._time:.9g} s: "
                            f"{state.below}")
                return False
        values = self._values
        for vr, value in zip(self._vr["output"], y):
            values[vr] = value
        for vr, value in zip(self._vr["state"], x):
            values[vr] = value
        for vr, value in zip(self._vr["setpoint"], s):
            values[vr] = value
        self._x = x
        if self._flag_index is not None and y[self._flag_index] != self._flag:
            self._report_limits(y[self._flag_index])
        return True

    def _report_limits(self, flag: float) -> None:
        """Log, as a warning, each physical limit the model has newly passed."""
        new = int(flag) & ~int(self._flag)
        self._flag = flag
        for bit, meaning in self._model.limit_flags.items():
            if new & int(bit):
                self.log(f"t = {self._time:.9g} s: {meaning}; limit_flag = {flag:g}",
                         Fmi2Status.warning)
                self._status = max(self._status, WARNING)

    def _report_non_finite(self, y, x, s) -> None:
        for kind, numbers in (("output", y), ("state", x), ("setpoint", s)):
            for vr, value in zip(self._vr[kind], numbers):
                if not math.isfinite(value):
                    self._error(f"{kind} {self._name[vr]} became {value!r} at t = "
                                f"{self._time:.9g} s; the inputs were "
                                + ", ".join(f"{self._name[i]} = {self._values[i]!r}"
                                            for i in self._vr["input"]))
                    return

    def _check_plausible_inputs(self) -> bool:
        """At the end of initialisation: every input an operating point the model describes."""
        for name, vr, (low, high), start, unit in self._plausible:
            value = self._values[vr]
            if not low <= value <= high:
                self._error(f"fmi2ExitInitializationMode: input {name} = {value!r} {unit} is not "
                            f"a plausible operating point (expected {low:g} to {high:g}): "
                            f"connect {name} to the output that drives it, set it at the "
                            f"operating point, or leave it unset (its start value is "
                            f"{start:g} {unit})")
                return False
        return True

    def _steady_state(self) -> bool:
        """Initialise the model from the current parameters and inputs (init mode)."""
        u = self._inputs()
        self._stale = False
        try:
            self._model = self._build_model()
            x = self._model.initialize(u)
        except ParameterError as error:  # bad parameters, or no steady state at these inputs
            self._error(str(error))
            return False
        return self._publish(x, u, setpoints=True)

    # ---------------------------------------------------------------- FMI calls
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        if self._begin():
            self._time = float(start_time)

    def enter_initialization_mode(self):
        if not self._begin():
            return
        if self._mode != "instantiated":
            self._error(f"fmi2EnterInitializationMode called in mode {self._mode!r}")
            return
        self._mode = "initialization"

    def exit_initialization_mode(self):
        if not self._begin():
            return
        if self._mode != "initialization":
            self._error(f"fmi2ExitInitializationMode called in mode {self._mode!r}")
            return
        try:
            if self._check_plausible_inputs() and self._steady_state():
                self._mode = "step"
        except Exception as exc:  # never let an exception reach pythonfmu (fmi2Fatal)
            self._internal_error("initialisation", exc)

    def do_step(self, current_time: float, step_size: float) -> bool:
        if (self._failed or self._mode != "step" or not step_size > 0.0
                or abs(current_time - self._time) > _TIME_TOLERANCE * max(1.0, abs(self._time))):
            self._refuse_step(current_time, step_size)
            return False
        self._status = OK
        try:
            u = self._inputs()
            x = self._model.advance(self._x, u, step_size)
            self._time = current_time + step_size
            self._outputs_stale = False
            return self._publish(x, u)
        except Exception as exc:  # never let an exception reach pythonfmu (fmi2Fatal)
            self._internal_error("fmi2DoStep", exc)
            return False

    def _refuse_step(self, current_time: float, step_size: float) -> None:
        """Say why a step cannot be taken (the checks of do_step, one by one)."""
        if not self._begin():
            return
        if self._mode != "step":
            self._error(f"fmi2DoStep called in mode {self._mode!r}; "
                        "call fmi2ExitInitializationMode first")
        elif not step_size > 0.0:
            self._error(f"fmi2DoStep: communication step size {step_size!r} s must be > 0")
        else:
            self._error(f"fmi2DoStep: current time {current_time!r} s does not match the end "
                        f"of the previous step, {self._time!r} s")

    def terminate(self):
        if self._begin():
            self._mode = "terminated"

    def _current(self, vrs) -> list:
        """The values of ``vrs``, outputs brought up to date with the inputs first."""
        if not self._failed:
            if self._mode == "initialization" and self._stale:
                self._steady_state()
            elif self._outputs_stale and self._model is not None:
                self._outputs_stale = False
                self._publish(self._x, self._inputs())
        values = self._values
        return [values[vr] for vr in vrs]

    def _without_value(self, function: str, vrs) -> bool:
        """Before initialisation, outputs, states and calculated parameters have no value
        (their start values are unknown): an error naming the first asked for, as the native
        FMU gives (pythonfmu would turn the missing value into fmi2Fatal)."""
        if self._mode != "instantiated":
            return False
        computed = [vr for vr in vrs if self._kind[vr] not in ("parameter", "input", "status")]
        if computed:
            self._begin()
            self._error(f"{function}: value reference {computed[0]} ({self._name[computed[0]]}) "
                        "has no value before fmi2EnterInitializationMode: outputs, states and "
                        "calculated parameters are computed from the parameters and inputs")
        return bool(computed)

    def _known(self, function: str, vrs, values: list, zero) -> list:
        """``values``, or zeros and an error if any has none (the instance failed before it
        computed it): pythonfmu would turn a missing value into an exception in the host."""
        missing = [vr for vr, value in zip(vrs, values) if value is None]
        if not missing:
            return values
        self._error(f"{function}: {self._name[missing[0]]} has no value: the instance failed "
                    "before it computed one")
        return [zero] * len(vrs)

    def get_real(self, vrs):
        try:
            if not self._real_vrs.issuperset(vrs):
                bad = [vr for vr in vrs if vr not in self._real_vrs]
                self._begin()
                self._error(f"fmi2GetReal: value reference(s) {bad} are not Real variables")
                return [0.0] * len(vrs)
            if self._without_value("fmi2GetReal", vrs):
                return [0.0] * len(vrs)
            return self._known("fmi2GetReal", vrs, self._current(vrs), 0.0)
        except Exception as exc:
            self._internal_error("fmi2GetReal", exc)
            return [0.0] * len(vrs)

    def set_real(self, vrs, values):
        if not self._begin():
            return
        try:
            for vr, value in zip(vrs, values):
                if vr not in self._real_vrs:
                    self._error(f"fmi2SetReal: value reference {vr} is not a Real variable")
                    return
                kind, name = self._kind[vr], self._name[vr]
                if not math.isfinite(value):
                    self._error(f"fmi2SetReal: {kind} {name} = {value!r} is not finite")
                    return
                if kind == "parameter" and self._mode not in ("instantiated", "initialization"):
                    self._error(f"fmi2SetReal: parameter {name} is fixed: it can be set only "
                                f"before fmi2ExitInitializationMode (mode is {self._mode!r})")
                    return
                if kind not in ("parameter", "input"):
                    self._error(f"fmi2SetReal: {kind} {name} cannot be set")
                    return
                self._values[vr] = float(value)
                self._stale = True
                self._outputs_stale = True
        except Exception as exc:
            self._internal_error("fmi2SetReal", exc)

    def get_integer(self, vrs):
        """fmu_status (the status of the last call) and the integer outputs (limit_flag)."""
        try:
            if not all(vr == STATUS_VR or vr in self._integer_outputs for vr in vrs):
                self._begin()
                self._error(f"fmi2GetInteger: value references {list(vrs)} are not Integer "
                            "variables")
                return [0] * len(vrs)
            if self._without_value("fmi2GetInteger", vrs):
                return [0] * len(vrs)
            flag_vrs = [vr for vr in vrs if vr != STATUS_VR]
            flags = iter(self._known("fmi2GetInteger", flag_vrs, self._current(flag_vrs), 0)
                         if flag_vrs else ())
            status = ERROR if self._failed else self._status
            return [status if vr == STATUS_VR else int(next(flags)) for vr in vrs]
        except Exception as exc:
            self._internal_error("fmi2GetInteger", exc)
            return [0] * len(vrs)

    def _no_such(self, function: str, vrs) -> list:
        self._begin()
        if vrs:
            self._error(f"{function}: this FMU has no variables of that type "
                        f"(value references {list(vrs)})")
        return []

    def set_integer(self, vrs, values):
        self._no_such("fmi2SetInteger", vrs)

    def get_boolean(self, vrs):
        return self._no_such("fmi2GetBoolean", vrs)

    def set_boolean(self, vrs, values):
        self._no_such("fmi2SetBoolean", vrs)

    def get_string(self, vrs):
        return self._no_such("fmi2GetString", vrs)

    def set_string(self, vrs, values):
        self._no_such("fmi2SetString", vrs)

    # ---------------------------------------------------------------- FMU state
    def _get_fmu_state(self) -> dict[str, Any]:
        self._status = OK if not self._failed else ERROR
        x = self._model.state_to_list(self._x) if self._model else []
        return {"values": list(self._values), "x": x, "initialised": self._model is not None,
                "mode": self._mode,
                "time": self._time, "failed": self._failed,
                "setpoints": list(self._model.setpoint_values()) if self._model else []}

    _STATE_KEYS = frozenset({"values", "x", "initialised", "mode", "time", "failed",
                             "setpoints"})

    @staticmethod
    def _fmu_state_from_bytes(state: bytes) -> dict[str, Any]:
        """A serialised state read back; bytes that are not one become a state that
        fmi2SetFMUstate refuses with a message (an exception here would reach pythonfmu, which
        makes it fmi2Fatal and leaves the instance unable to be freed)."""
        try:
            read = json.loads(bytes(state).decode("utf-8"))
        except (UnicodeDecodeError, ValueError):
            read = None
        if not isinstance(read, dict) or set(read) != ModelSlave._STATE_KEYS:
            return {"not_a_state": len(state)}
        return read

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        if "not_a_state" in state:
            self._begin()
            self._error(f"fmi2SetFMUstate: the state was deserialised from {state['not_a_state']} "
                        "bytes that are not a serialised state of this FMU")
            return
        try:
            self._status = OK
            self._values = list(state["values"])
            self._mode, self._time, self._failed = state["mode"], state["time"], state["failed"]
            self._model = self._build_model() if state["initialised"] else None
            self._x = ()
            if self._model is not None:
                self._x = self._model.state_from_list(state["x"])
                self._model.restore_setpoints(state["setpoints"])
            if self._flag_index is not None:
                self._flag = self._values[self._vr["output"][self._flag_index]] or 0.0
        except Exception as exc:
            self._internal_error("fmi2SetFMUstate", exc)
