"""The shape every hydrofmu model has: plain numerics, no FMI.

A model is a class with

* ``Parameters``: its frozen parameter dataclass (:mod:`hydrofmu.params`);
* ``inputs``, ``outputs``: its ports, in a fixed order (values travel as tuples in that order);
* ``states``: its state variables, named as a hydraulic engineer reads them;
* ``setpoints``: quantities fixed at initialisation from the operating point (a load
  reference, the initial load), kept as attributes and saved with the state;
* ``initialize(u)``: the steady state for the inputs ``u`` (sets the setpoints, returns x0);
* ``derivatives(x, u)``, ``output(x, u)``: the equations;
* ``advance(x, u, h)``: the state after ``h`` seconds with the inputs held (zero-order hold, as
  in co-simulation). The default integrates ``derivatives`` with classical Runge-Kutta (RK4) in
  equal sub-steps no longer than ``max_step(u)``, projecting onto the limits after each; a model
  with an exact solution overrides it;
* ``feedthrough``: for each output, the inputs it depends on at the same instant (the FMU's
  model structure declares exactly these, and computes outputs from the current inputs);
* ``switches`` and ``event_indicators(x, u)``: where ``derivatives`` switches (a rate limit, a
  gate on its limit): each switching surface is an event indicator of the Model Exchange FMU,
  which projects the state with ``limit`` at every event;
* ``native``: the model's C file in ``hydrofmu/backends/native/models`` (its C mirror, for the
  native FMU), or "" where there is none;
* ``equations``, ``symbols``, ``terms`` and ``diagram``: what its documentation page shows, its
  equations as formulas and its block diagram (:mod:`hydrofmu.models.schematic`).

The state ``x`` starts with the named ``states`` (published by the FMU). A model with memory
beyond them (the delay history of a travelling wave, a characteristics lattice) keeps it after
the named states, says ``has_ode = False`` (it has no ``derivatives`` for a monolithic ODE
solver) and converts it for the FMU state with ``state_to_list`` / ``state_from_list``.

Values are plain Python floats in tuples: the systems are small and called every communication
step, where numpy's per-call overhead would dominate.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar, Sequence

from ..params import Parameters
from .schematic import Diagram, Equation

Vector = tuple[float, ...]

PLAUSIBLE_SPEED = (0.5, 1.5)
"""Speeds [pu] at which the per-unit equations (power at rated speed, a damping term for the
deviation) describe a unit at an operating point: where an input speed must lie at
initialisation."""


@dataclass(frozen=True)
class Port:
    """An input or output of a model. ``start`` is an input's value when nothing drives it.

    ``plausible`` bounds an input's value at initialisation: outside it the inputs are not an
    operating point the model describes (a speed of 0 from a master that gives every input 0
    during initialisation), and the FMU refuses to start rather than start there. ``integer``
    marks an output that is a whole number (a bit mask), an Integer variable of the FMU.
    """

    name: str
    unit: str
    description: str
    start: float = 0.0
    plausible: tuple[float, float] | None = None
    integer: bool = False


@dataclass(frozen=True)
class State:
    """A state variable of a model. ``minimum`` is the lowest value at which the model's
    equations hold (none by default); ``below`` says in words what a state under it means. An
    FMU that reaches it refuses to go on (an error naming the state), never continuing a
    trajectory the model no longer describes."""

    name: str
    unit: str
    description: str
    minimum: float | None = None
    below: str = ""


class Model(ABC):
    """Base class of every turbine, conduit, governor and rotor model."""

    Parameters: ClassVar[type[Parameters]]
    inputs: ClassVar[tuple[Port, ...]]
    outputs: ClassVar[tuple[Port, ...]]
    states: ClassVar[tuple[State, ...]]
    setpoints: ClassVar[tuple[State, ...]] = ()
    figure: ClassVar[str] = ""
    """Where the model is in the paper (figure and equations)."""
    limit_flags: ClassVar[dict[float, str]] = {}
    """Bits of a ``limit_flag`` output and their meaning (physical limits passed)."""
    has_ode: ClassVar[bool] = True
    """Whether ``derivatives`` describes the whole state (the monolithic reference needs it)."""
    feedthrough: ClassVar[dict[str, tuple[str, ...]]]
    """Output name -> the inputs it depends on directly (at the same instant)."""
    switches: ClassVar[tuple[str, ...]] = ()
    """The switching surfaces of ``derivatives``, one per event indicator (Model Exchange)."""
    native: ClassVar[str] = ""
    """Stem of the model's C file in ``hydrofmu/backends/native/models`` ("" where there is
    none)."""
    equations: ClassVar[tuple[Equation, ...]] = ()
    """The equations the model computes, each citing the paper."""
    symbols: ClassVar[dict[str, tuple[str, ...]]] = {}
    """Symbol of the equations -> the ports, states or calculated parameters it stands for."""
    terms: ClassVar[dict[str, str]] = {}
    """Symbol of the equations that is no model variable -> its meaning."""
    diagram: ClassVar[Diagram | None] = None
    """The block diagram, connected by signal name."""

    def __init__(self, params: Parameters | None = None):
        self.p = params if params is not None else self.Parameters()
        if not isinstance(self.p, self.Parameters):
            raise TypeError(f"{type(self).__name__} needs {self.Parameters.__name__}, "
                            f"not {type(self.p).__name__}")

    @classmethod
    def default_inputs(cls) -> Vector:
        """The inputs' start values: the model's operating point when nothing drives it."""
        return tuple(port.start for port in cls.inputs)

    @abstractmethod
    def initialize(self, u: Sequence[float]) -> Vector:
        """Set the setpoints and return the steady state for the inputs ``u``."""

    @abstractmethod
    def derivatives(self, x: Sequence[float], u: Sequence[float]) -> Vector:
        """Time derivatives of the states."""

    @abstractmethod
    def output(self, x: Sequence[float], u: Sequence[float]) -> Vector:
        """Output values, in the order of ``outputs``."""

    def limit(self, x: Vector, u: Sequence[float]) -> Vector:
        """Project a state onto its admissible set (position limits); identity by default."""
        return x

    def event_indicators(self, x: Sequence[float], u: Sequence[float]) -> Vector:
        """The value of each switching surface of ``switches`` (zero on it); none by default."""
        return ()

    def max_step(self, u: Sequence[float]) -> float:
        """Longest internal integration step [s] that keeps RK4 accurate with inputs ``u``."""
        return math.inf

    def state_to_list(self, x) -> list[float]:
        """The state as plain floats (for saving the FMU state)."""
        return list(x)

    def state_from_list(self, values: Sequence[float]):
        """Inverse of :meth:`state_to_list`."""
        return tuple(values)

    def step_bound(self, x: Vector, u: Sequence[float]) -> float:
        """Longest sub-step from the current state (stiffness can depend on it, as after a
        sudden closure); ``max_step(u)`` by default."""
        return self.max_step(u)

    def advance(self, x: Vector, u: Sequence[float], h: float) -> Vector:
        """State after ``h`` seconds with ``u`` held: RK4 in equal sub-steps."""
        n = max(1, math.ceil(h / self.step_bound(x, u) - 1e-9))
        dt = h / n
        half, sixth = 0.5 * dt, dt / 6.0
        f, limit = self.derivatives, self.limit
        for _ in range(n):
            k1 = f(x, u)
            k2 = f([a + half * b for a, b in zip(x, k1)], u)
            k3 = f([a + half * b for a, b in zip(x, k2)], u)
            k4 = f([a + dt * b for a, b in zip(x, k3)], u)
            x = limit(tuple([a + sixth * (b + 2.0 * (c + d) + e)
                             for a, b, c, d, e in zip(x, k1, k2, k3, k4)]), u)
        return x

    def setpoint_values(self) -> Vector:
        """Current values of the setpoints, in the order of ``setpoints``."""
        return tuple(getattr(self, s.name) for s in self.setpoints)

    def restore_setpoints(self, values: Sequence[float]) -> None:
        """Restore setpoints saved by :meth:`setpoint_values`."""
        for s, value in zip(self.setpoints, values):
            setattr(self, s.name, float(value))
        self.setpoints_changed()

    def setpoints_changed(self) -> None:
        """Recompute what derives from the setpoints (after initialisation or a restore)."""
