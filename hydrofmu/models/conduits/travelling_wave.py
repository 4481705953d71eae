"""Nonlinear turbine with an elastic penstock: travelling waves (the paper's Fig. 4, sec. 2.3).

The penstock runs from a constant-head reservoir (head 1 pu) to the turbine. Water
compressibility and wall elasticity make pressure and flow travel as waves (eqs. 9-13): with
``Zo = Tw / Te`` and ``Te = L / a``, head and flow at the turbine obey ``dh = -Zo tanh(Te s) dq``
(eq. 9), in the time domain the exact delay relation of :mod:`hydrofmu.models.conduits.waves`. As in
Fig. 4 the friction loss ``f_p q^2`` is lumped at the turbine::

    h_wave(t) = K(t) - Zo q(t)      K(t) from the head and flow 2 Te and Te before
    h(t) = h_wave(t) - f_p q(t)^2   q(t) = G sqrt(h(t))
    Pm = At h (q - q_nl) - D G dw

With the history known, ``q^2 (1 + f_p G^2) + Zo G^2 q - G^2 K = 0`` gives the flow in closed
form at every instant, no iteration. Turbine: upstream conduit only, exact for an impulse
(Pelton) turbine and the usual assumption for a reaction turbine with a short draft tube. A
head at or below zero at the turbine (column separation) gives zero flow.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import parameter
from ...plant import PlantDataSheet, appendix_per_unit, per_unit
from ..base import Model, State
from ..ranges import WAVE_TRAVEL_TIME
from ..schematic import Diagram, Equation, function
from .turbine import (GATE_CLOSED, PENSTOCK_LIMIT_FLAG, POWER, TURBINE_INPUTS, TURBINE_OUTPUTS,
                      InelasticTurbineParameters)
from ..limits import PENSTOCK_FLAGS, limit_flag, limit_flag_port
from .waves import WaveLine


@dataclass(frozen=True)
class TravellingWaveTurbineParameters(InelasticTurbineParameters):
    """Fig. 4: Fig. 2's parameters and the penstock's wave travel time."""

    label = "travelling-wave turbine"
    Te: float = parameter(appendix_per_unit().penstock.Te, unit="s", **WAVE_TRAVEL_TIME,
                          description="wave travel time of the penstock, L/a (eq. 11)")

    @property
    def Zo(self) -> float:
        """Surge impedance of the penstock, Tw / Te (eq. 10)."""
        return self.Tw / self.Te

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "TravellingWaveTurbineParameters":
        """The Fig. 4 parameters of a plant's penstock and turbine."""
        lumped = InelasticTurbineParameters.from_plant(sheet).as_dict()
        return cls(**lumped, Te=per_unit(sheet).penstock.Te)


def turbine_flow(known: float, zo: float, f: float, gate: float) -> float:
    """Flow through the gate when the head upstream of it is ``known - zo q - f q^2``.

    The positive root of ``q^2 (1 + f G^2) + zo G^2 q - G^2 known = 0``, written without
    cancellation; zero when ``known <= 0`` (no head left: column separation).
    """
    if known <= 0.0:
        return 0.0
    g2 = gate * gate
    return 2.0 * g2 * known / (zo * g2 + math.sqrt((zo * g2) ** 2 + 4.0 * (1.0 + f * g2) * g2
                                                   * known))


class TravellingWaveTurbine(Model):
    """Fig. 4: turbine on an elastic penstock, exact travelling-wave delay form, friction."""

    Parameters = TravellingWaveTurbineParameters
    figure = "Fig. 4, eqs. 9-13"
    has_ode = False
    inputs = TURBINE_INPUTS
    outputs = TURBINE_OUTPUTS + (limit_flag_port(PENSTOCK_FLAGS),)
    limit_flags = PENSTOCK_FLAGS
    states = (State("q_turbine", "pu", "flow through the turbine"),
              State("h_wave", "pu", "head at the penstock's lower end before friction"))
    feedthrough = {"mech_power": ("gate", "speed"), "flow": (), "head": (),
                   "limit_flag": ("gate",)}
    native = "turbine_travelling_wave"
    symbols = {"G": ("gate",), "w": ("speed",), "q": ("q_turbine", "flow"), "h_w": ("h_wave",),
               "h": ("head",), "Pm": ("mech_power",)}
    equations = (
        Equation("Zo = Tw/Te", "eq. 10"),
        Equation("K_d = 2 - delay(h_w, 2*Te) + Zo*delay(q, 2*Te)",
                 "eqs. 9-13: dh = -Zo tanh(Te s) dq in the time domain, reservoir head 1"),
        Equation("h_w = K_d - Zo*q", "Fig. 4"),
        Equation("h = h_w - f_p*q**2", "Fig. 4: friction lumped at the turbine"),
        Equation("q = max(G, 1e-6)*sqrt(h)", "eq. 4, solved with the two above in closed form",
                 when="K_d > 0"),
        Equation("q = 0", "column separation", when="K_d <= 0"),
        POWER,
        PENSTOCK_LIMIT_FLAG,
    )
    diagram = Diagram((
        function("2 - delay(h_w, 2*Te) + Zo*delay(q, 2*Te)", "h_wave q_turbine", "K_d",
                 "penstock waves (eqs. 9-13)"),
        function("max(G, 1e-6)*sqrt(K_d - Zo*q - f_p*q**2)", "K_d gate", "q_turbine",
                 "gate (eq. 4), solved for q"),
        function("K_d - Zo*q", "K_d q_turbine", "h_wave", "wave head (Fig. 4)"),
        function("h_w - f_p*q**2", "h_wave q_turbine", "head", "friction (Fig. 4)"),
        function("At*h*(q - q_nl) - D*G*(w - 1)", "head q_turbine gate speed", "mech_power",
                 "power (eq. 5)"),
        function("(4 if h < 0 else 0) + (8 if G < 0 or G > 1 else 0)", "head gate",
                 "limit_flag", "limit flag"),
    ), outputs_from={"flow": "q_turbine"})

    def __init__(self, params=None):
        super().__init__(params)
        self._zo = self.p.Zo
        self._max_step = self.p.Te / 10.0  # history resolution: ten samples per travel time

    def initialize(self, u):
        gate = u[0]
        g = max(gate, GATE_CLOSED)
        q0 = g / math.sqrt(1.0 + self.p.f_p * g * g)
        line = WaveLine(self.p.Te, self._zo)
        line.fill_steady(1.0, 1.0, q0)  # frictionless line at rest: head 1 along it
        return (q0, 1.0, line, gate)

    def derivatives(self, x, u):
        raise NotImplementedError("the travelling-wave model is a delay-algebraic system; "
                                  "use advance()")

    def _solve(self, line: WaveLine, t: float, gate: float) -> tuple[float, float]:
        known = line.downstream_known(t)
        q = turbine_flow(known, self._zo, self.p.f_p, max(gate, GATE_CLOSED))
        return q, known - self._zo * q

    def advance(self, x, u, h):
        q, h_wave, line, last_gate = x
        gate = u[0]
        t = line.now
        if gate != last_gate:  # the gate jumped at t: record the right limit, a sharp front
            q, h_wave = self._solve(line, t, gate)
            line.record(t, 1.0, h_wave, q)
        n = max(1, math.ceil(h / self._max_step - 1e-9))
        for k in range(1, n + 1):
            tk = t + h * k / n
            q, h_wave = self._solve(line, tk, gate)
            line.record(tk, 1.0, h_wave, q)
        return (q, h_wave, line, gate)

    def output(self, x, u):
        q, h_wave = x[0], x[1]
        gate, speed = u
        p = self.p
        head = h_wave - p.f_p * q * q
        return (p.At * head * (q - p.q_nl) - p.D * gate * (speed - 1.0), q, head,
                limit_flag(None, head, gate=gate))

    def state_to_list(self, x):
        q, h_wave, line, gate = x
        return [q, h_wave, gate, *line.to_list()]

    def state_from_list(self, values):
        return (values[0], values[1], WaveLine.from_list(self.p.Te, self._zo, values[3:]),
                values[2])
