"""Linearised turbine with an inelastic water column (the paper's Fig. 3, eqs. 7 and 8).

Small-signal models about the operating point the model is initialised at (the gate and speed
it is given then). The paper recommends them for control tuning and frequency analysis, not for
time simulation (sec. 2.2): Figs. 20-21 show how they fail for large gate steps.

``LinearTurbine`` (eq. 7) linearises Fig. 2 itself. With friction f_p, at the steady state
(G0, q0, h0) of Fig. 2, ``dq = sqrt(h0) dG + G0/(2 sqrt(h0)) dh`` and
``dh = -(Tw s + 2 f_p q0) dq``, so the flow is a first-order lag of the gate,
``dq = K dG / (1 + T s)``, and ``dPm = At (h0 dq + (q0 - q_nl) dh) - D G0 dw``. Without
friction (h0 = 1, q0 = G0) this is exactly eq. 7:
``dPm = At (1 - T1 s)/(1 + T2 s) dG - D G0 dw`` with ``T1 = (q0 - q_nl) Tw``, ``T2 = G0 Tw / 2``.

``ClassicalLinearTurbine`` is eq. 8, the ideal lossless turbine (no friction, no no-load flow,
no damping): ``dPm / dG = At (1 - G0 Tw s)/(1 + G0 Tw s / 2)``.

The flow lag is advanced exactly over a step with the gate held. Like Fig. 2, both model the
upstream conduit only (impulse turbine; reaction turbine with a short draft tube).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import ParameterError, Parameters, parameter
from ...plant import PlantDataSheet, appendix_per_unit, per_unit
from ..base import State
from ..ranges import TURBINE_GAIN, WATER_STARTING_TIME
from ..schematic import Diagram, Equation, function, transfer
from .turbine import TURBINE_INPUTS, TURBINE_OUTPUTS, InelasticTurbine, InelasticTurbineParameters

_APPENDIX = appendix_per_unit()

MIN_OPERATING_GATE = 1e-3
"""A linear model needs an open gate to linearise about [pu]."""


@dataclass(frozen=True)
class LinearTurbineParameters(InelasticTurbineParameters):
    """Eq. 7: the parameters of Fig. 2, whose steady state is the operating point."""

    label = "linearised turbine"


class LinearTurbine(InelasticTurbine):
    """Eq. 7 (Fig. 3): Fig. 2 linearised about the operating point at initialisation."""

    Parameters = LinearTurbineParameters
    figure = "Fig. 3, eq. 7"
    inputs = TURBINE_INPUTS
    outputs = TURBINE_OUTPUTS  # a linear model has no physical limits to flag
    limit_flags = {}
    states = (State("dq_penstock", "pu", "penstock flow deviation from the operating point"),)
    setpoints = (
        State("gate_0", "pu", "gate opening at the operating point"),
        State("flow_0", "pu", "turbine flow at the operating point"),
        State("head_0", "pu", "head at the operating point"),
        State("power_0", "pu", "mechanical power at the operating point (rated speed)"),
    )
    feedthrough = {"mech_power": ("gate", "speed"), "flow": (), "head": ("gate",)}
    native = "turbine_linear"
    native_constants = {"HF_MIN_OPERATING_GATE": MIN_OPERATING_GATE}
    symbols = {"G": ("gate",), "w": ("speed",), "dq": ("dq_penstock",), "q": ("flow",),
               "h": ("head",), "Pm": ("mech_power",), "G_0": ("gate_0",), "q_0": ("flow_0",),
               "h_0": ("head_0",), "Pm_0": ("power_0",)}
    equations = (
        Equation("G_0 >= 0.001", "an open gate to linearise about (initialisation refuses less)"),
        Equation("q_0 = G_0/sqrt(1 + f_p*G_0**2)", "Fig. 2 at steady state (eqs. 2, 4)"),
        Equation("h_0 = (q_0/G_0)**2", "eq. 4"),
        Equation("Pm_0 = At*h_0*(q_0 - q_nl)", "eq. 5 at rated speed"),
        Equation("K = sqrt(h_0)/(1 + G_0*f_p*q_0/sqrt(h_0))", "eq. 4 linearised, with friction"),
        Equation("T = G_0*Tw/(2*sqrt(h_0)*(1 + G_0*f_p*q_0/sqrt(h_0)))",
                 "eq. 7: T2 = G0 Tw / 2 without friction"),
        Equation("dG = G - G_0", "deviation from the operating point"),
        Equation("T*der(dq) = K*dG - dq", "Fig. 3, eq. 7"),
        Equation("dh = -(Tw*der(dq) + 2*f_p*q_0*dq)", "eq. 2 linearised"),
        Equation("Pm = Pm_0 + At*(h_0*dq + (q_0 - q_nl)*dh) - D*G_0*(w - 1)", "eq. 7"),
        Equation("q = q_0 + dq", "Fig. 3"),
        Equation("h = h_0 + dh", "Fig. 3"),
    )
    diagram = Diagram((
        function("G - G_0", "gate", "dG", "gate deviation"),
        transfer("K/(1 + T*s)", "dG", "dq_penstock", "flow lag (eq. 7)"),
        transfer("-(Tw*s + 2*f_p*q_0)", "dq_penstock", "dh", "water column (eq. 2)"),
        function("Pm_0 + At*(h_0*dq + (q_0 - q_nl)*dh) - D*G_0*(w - 1)",
                 "dq_penstock dh speed", "mech_power", "power (eq. 7)"),
        function("q_0 + dq", "dq_penstock", "flow", "flow"),
        function("h_0 + dh", "dh", "head", "head"),
    ))

    def initialize(self, u):
        gate, _ = u
        if not gate >= MIN_OPERATING_GATE:
            raise ParameterError(f"{self.p.label}: cannot linearise at gate = {gate!r} pu; "
                                 f"the operating gate must be >= {MIN_OPERATING_GATE} pu")
        (q0,) = InelasticTurbine.initialize(self, (gate, 1.0, 0.0, 1.0))
        self.gate_0, self.flow_0 = gate, q0
        self.head_0 = (q0 / gate) ** 2
        self.power_0 = self.p.At * self.head_0 * (q0 - self.p.q_nl)
        self.setpoints_changed()
        return (0.0,)

    def setpoints_changed(self):
        p, q0, h0 = self.p, self.flow_0, self.head_0
        a, b = math.sqrt(h0), self.gate_0 / (2.0 * math.sqrt(h0))
        c = 1.0 + 2.0 * b * p.f_p * q0
        self._gain, self._lag = a / c, b * p.Tw / c  # dq = K dG / (1 + T s)

    def derivatives(self, x, u):
        return ((self._gain * (u[0] - self.gate_0) - x[0]) / self._lag,)

    def advance(self, x, u, h):
        target = self._gain * (u[0] - self.gate_0)
        return (target + (x[0] - target) * math.exp(-h / self._lag),)

    def output(self, x, u):
        (dq,), (gate, speed) = x, u
        p = self.p
        dq_dt = (self._gain * (gate - self.gate_0) - dq) / self._lag
        dh = -(p.Tw * dq_dt + 2.0 * p.f_p * self.flow_0 * dq)
        dp = p.At * (self.head_0 * dq + (self.flow_0 - p.q_nl) * dh) \
            - p.D * self.gate_0 * (speed - 1.0)
        return (self.power_0 + dp, self.flow_0 + dq, self.head_0 + dh)


@dataclass(frozen=True)
class ClassicalLinearTurbineParameters(Parameters):
    """Eq. 8: the ideal turbine needs only the water starting time and the turbine gain."""

    label = "classical linear turbine"
    Tw: float = parameter(_APPENDIX.penstock.Tw, unit="s", **WATER_STARTING_TIME,
                          description="water starting time of the penstock (eq. 3)")
    At: float = parameter(_APPENDIX.At, unit="pu", **TURBINE_GAIN,
                          description="turbine gain from flow and head to power (eq. 6)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "ClassicalLinearTurbineParameters":
        """Eq. 8 needs the penstock's water starting time and the turbine gain."""
        pu = per_unit(sheet)
        return cls(Tw=pu.penstock.Tw, At=pu.At)


class ClassicalLinearTurbine(LinearTurbine):
    """Eq. 8: ``dPm/dG = At (1 - G0 Tw s)/(1 + G0 Tw s/2)``, lossless, at the operating gate."""

    Parameters = ClassicalLinearTurbineParameters
    figure = "eq. 8"
    feedthrough = {"mech_power": ("gate",), "flow": (), "head": ("gate",)}  # no speed term
    native = "turbine_linear_classical"
    equations = (
        Equation("G_0 >= 0.001", "an open gate to linearise about (initialisation refuses less)"),
        Equation("q_0 = G_0", "eq. 8: ideal turbine at h0 = 1"),
        Equation("h_0 = 1", "eq. 8"),
        Equation("Pm_0 = At*G_0", "eq. 8"),
        Equation("T = G_0*Tw/2", "eq. 8"),
        Equation("dG = G - G_0", "deviation from the operating point"),
        Equation("T*der(dq) = dG - dq", "eq. 8 (q = G sqrt(h) linearised at h0 = 1)"),
        Equation("dh = -Tw*der(dq)", "eq. 3"),
        Equation("Pm = Pm_0 + At*(dq + G_0*dh)", "eq. 8"),
        Equation("(Pm - Pm_0)/dG = At*(1 - G_0*Tw*s)/(1 + G_0*Tw*s/2)", "eq. 8"),
        Equation("q = G_0 + dq", "eq. 8"),
        Equation("h = 1 + dh", "eq. 8"),
    )
    diagram = Diagram((
        function("G - G_0", "gate", "dG", "gate deviation"),
        transfer("1/(1 + T*s)", "dG", "dq_penstock", "flow lag (eq. 8)"),
        transfer("-Tw*s", "dq_penstock", "dh", "water column (eq. 3)"),
        function("Pm_0 + At*(dq + G_0*dh)", "dq_penstock dh", "mech_power", "power (eq. 8)"),
        function("G_0 + dq", "dq_penstock", "flow", "flow"),
        function("1 + dh", "dh", "head", "head"),
    ))

    def initialize(self, u):
        gate, _ = u
        if not gate >= MIN_OPERATING_GATE:
            raise ParameterError(f"{self.p.label}: cannot linearise at gate = {gate!r} pu; "
                                 f"the operating gate must be >= {MIN_OPERATING_GATE} pu")
        # The ideal turbine at h0 = 1: q0 = G0, Pm0 = At G0.
        self.gate_0, self.flow_0, self.head_0 = gate, gate, 1.0
        self.power_0 = self.p.At * gate
        self.setpoints_changed()
        return (0.0,)

    def setpoints_changed(self):
        self._gain, self._lag = 1.0, self.gate_0 * self.p.Tw / 2.0

    def output(self, x, u):
        (dq,), (gate, _) = x, u
        dh = -self.p.Tw * (gate - self.gate_0 - dq) / self._lag
        return (self.power_0 + self.p.At * (dq + self.gate_0 * dh), self.gate_0 + dq,
                1.0 + dh)
