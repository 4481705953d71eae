"""Surge tank with an elastic penstock (the paper's Fig. 6, sec. 2.5).

As Fig. 5, but the penstock carries travelling waves (Fig. 4) whose upstream head is the surge
tank junction head ``h_j`` instead of the reservoir's 1 pu. The tunnel and the tank stay
inelastic: their dynamics are slow, while the lower penstock, subject to abrupt gate changes,
gives the high frequencies (sec. 2.5). At each instant, with the histories of
:class:`~hydrofmu.models.conduits.waves.WaveLine`::

    turbine    h_wave = K_d - Zo q,  h = h_wave - f_p q^2,  q = G sqrt(h)     (closed form)
    penstock   inflow Q_u = K_u + h_j / Zo
    junction   q_s = q_t - Q_u,  h_j = h_s + f_o q_s |q_s|                    (closed form)
    tunnel     Tw_t dq_t/dt = 1 - h_j - f_t q_t |q_t|
    tank       Cs dh_s/dt = q_s

Tunnel and tank are integrated with RK4 in sub-steps of at most Te/10 (and half the time
constant of the tunnel's own mode, for a short tunnel), each stage solving the junction against
the penstock's history. Turbine: upstream conduits only, as in Fig. 4.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import parameter
from ...plant import PlantDataSheet, appendix_per_unit, per_unit
from ..base import Model, State
from ..ranges import WAVE_TRAVEL_TIME
from ..limits import CONDUIT_FLAGS, limit_flag
from .surge_tank import SurgeChamberPlantParameters, SurgeTankTurbine, surge_chamber_values
from .travelling_wave import turbine_flow
from ..schematic import Diagram, Equation, function, summing, transfer
from .turbine import GATE_CLOSED, POWER, TANK_LIMIT_FLAG, TURBINE_INPUTS
from .waves import WaveLine, orifice_flow



@dataclass(frozen=True)
class SurgeTankElasticTurbineParameters(SurgeChamberPlantParameters):
    """Fig. 6: Fig. 5's plant (tunnel, surge chamber, penstock, turbine) and the penstock's wave
    travel time; not Fig. 5's G_quasi_steady: an elastic penstock has no quasi-steady form."""

    label = "surge tank turbine with elastic penstock"
    Te_p: float = parameter(appendix_per_unit().penstock.Te, unit="s", **WAVE_TRAVEL_TIME,
                            description="wave travel time of the penstock, L/a (eq. 11)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "SurgeTankElasticTurbineParameters":
        """Fig. 5's plant parameters of a plant and its penstock's travel time (it needs a
        tunnel and a surge chamber)."""
        pu = per_unit(sheet)
        return cls(**surge_chamber_values(pu), Te_p=pu.penstock.Te)


class SurgeTankElasticTurbine(Model):
    """Fig. 6: tunnel and surge tank inelastic, penstock elastic (travelling waves)."""

    Parameters = SurgeTankElasticTurbineParameters
    figure = "Fig. 6, sec. 2.5"
    has_ode = False
    inputs = TURBINE_INPUTS
    outputs = SurgeTankTurbine.outputs
    limit_flags = CONDUIT_FLAGS
    states = (
        State("q_tunnel", "pu", "tunnel flow"),
        State("h_surge", "pu", "surge tank level"),
        State("q_turbine", "pu", "flow through the turbine"),
        State("h_wave", "pu", "head at the penstock's lower end before friction"),
        State("q_tank", "pu", "flow into the surge tank"),
    )
    feedthrough = {"mech_power": ("gate", "speed"), "flow": (), "head": (), "tank_level": (),
                   "tunnel_flow": (), "tank_inflow": (), "limit_flag": ("gate",)}
    native = "turbine_surge_tank_elastic"
    symbols = {"G": ("gate",), "w": ("speed",), "q_t": ("q_tunnel", "tunnel_flow"),
               "h_s": ("h_surge", "tank_level"), "q": ("q_turbine", "flow"),
               "h_w": ("h_wave",), "q_s": ("q_tank", "tank_inflow"), "h": ("head",),
               "Pm": ("mech_power",)}
    terms = {"h_j": "head at the junction of tunnel, tank and penstock",
             "Q_u": "flow into the penstock at its upper end",
             "h_a_t": "head accelerating the tunnel's water"}
    equations = (
        Equation("Zo = Tw_p/Te_p", "eq. 10"),
        Equation("K_d = 2*delay(h_j, Te_p) - delay(h_w, 2*Te_p) + Zo*delay(q, 2*Te_p)",
                 "eqs. 9-13 (Fig. 4) with the junction head upstream"),
        Equation("K_u = delay(q, Te_p) - delay(h_w, Te_p)/Zo", "eqs. 9-13"),
        Equation("h_w = K_d - Zo*q", "Fig. 4"),
        Equation("h = h_w - f_p*q**2", "Fig. 4: friction lumped at the turbine"),
        Equation("q = max(G, 1e-6)*sqrt(h)", "eq. 4, solved with the two above in closed form",
                 when="K_d > 0"),
        Equation("q = 0", "column separation", when="K_d <= 0"),
        Equation("Q_u = K_u + h_j/Zo", "eqs. 9-13 at the penstock's upper end"),
        Equation("q_s = q_t - Q_u", "Fig. 6: continuity at the tank"),
        Equation("h_j = h_s + f_o*q_s*abs(q_s)", "Fig. 6: orifice (solved with Q_u)"),
        Equation("Tw_t*der(q_t) = 1 - h_j - f_t*q_t*abs(q_t)", "Fig. 6: tunnel (eq. 2)"),
        Equation("Cs*der(h_s) = q_s", "eq. 14"),
        POWER,
        TANK_LIMIT_FLAG,
    )
    diagram = Diagram((
        function("1 - h_j - f_t*q_t*abs(q_t)", "h_j q_tunnel", "h_a_t", "tunnel net head"),
        transfer("1/(Tw_t*s)", "h_a_t", "q_tunnel", "tunnel (eq. 2)"),
        summing("+q_tunnel -Q_u", "q_tank", caption="continuity"),
        transfer("1/(Cs*s)", "q_tank", "h_surge", "surge tank (eq. 14)"),
        function("h_s + f_o*q_s*abs(q_s)", "h_surge q_tank", "h_j", "orifice"),
        function("2*delay(h_j, Te_p) - delay(h_w, 2*Te_p) + Zo*delay(q, 2*Te_p)",
                 "h_j h_wave q_turbine", "K_d", "penstock waves to the turbine (eqs. 9-13)"),
        function("max(G, 1e-6)*sqrt(K_d - Zo*q - f_p*q**2)", "K_d gate", "q_turbine",
                 "gate (eq. 4), solved for q"),
        function("K_d - Zo*q", "K_d q_turbine", "h_wave", "wave head (Fig. 4)"),
        function("h_w - f_p*q**2", "h_wave q_turbine", "head", "friction (Fig. 4)"),
        function("delay(q, Te_p) - delay(h_w, Te_p)/Zo + h_j/Zo", "q_turbine h_wave h_j", "Q_u",
                 "penstock waves to the tank (eqs. 9-13)"),
        function("At*h*(q - q_nl) - D*G*(w - 1)", "head q_turbine gate speed", "mech_power",
                 "power (eq. 5)"),
        function("", "h_surge head gate", "limit_flag", "limit flag"),
    ), outputs_from={"flow": "q_turbine", "tank_level": "h_surge", "tunnel_flow": "q_tunnel",
                     "tank_inflow": "q_tank"})

    def __init__(self, params=None):
        super().__init__(params)
        self._zo = self.p.Tw_p / self.p.Te_p
        self._max_step = self.p.Te_p / 10.0
        self._oscillation = 1.0 / math.sqrt(self.p.Tw_t * self.p.Cs)

    def initialize(self, u):
        p = self.p
        g = max(u[0], GATE_CLOSED)
        q0 = 1.0 / math.sqrt(1.0 / (g * g) + p.f_t + p.f_p)
        h_s = 1.0 - p.f_t * q0 * q0
        line = WaveLine(p.Te_p, self._zo)
        line.fill_steady(h_s, h_s, q0)  # frictionless line at rest: the junction head along it
        return (q0, h_s, q0, h_s, 0.0, line, u[0])

    def derivatives(self, x, u):
        raise NotImplementedError("the elastic penstock is a delay-algebraic system; "
                                  "use advance()")

    def _junction(self, line: WaveLine, t: float, q_t: float, h_s: float):
        """(q_s, h_j): tank inflow and junction head at time t."""
        p = self.p
        drive = q_t - line.upstream_known(t) - h_s / self._zo
        q_s = orifice_flow(drive, p.f_o / self._zo)
        return q_s, h_s + p.f_o * q_s * abs(q_s)

    def _step_bound(self, q_t: float, q_s: float) -> float:
        """Te/10, or half the time constant of the tunnel's mode if it is faster: its losses,
        2 (f_t |q_t| + f_o |q_s|) / Tw_t, the penstock's surge impedance seen at the junction,
        Zo / Tw_t, and the mass oscillation with the tank, 1 / sqrt(Tw_t Cs). Only a tunnel far
        shorter than the Appendix one's (5.8 s) makes it bind."""
        p = self.p
        rate = max((2.0 * p.f_t * abs(q_t) + 2.0 * p.f_o * abs(q_s) + self._zo) / p.Tw_t,
                   self._oscillation)
        return min(self._max_step, 0.5 / rate)

    def _tunnel_tank(self, line, t, y):
        q_t, h_s = y
        q_s, h_j = self._junction(line, t, q_t, h_s)
        return ((1.0 - h_j - self.p.f_t * q_t * abs(q_t)) / self.p.Tw_t, q_s / self.p.Cs)

    def _turbine(self, line: WaveLine, t: float, gate: float):
        known = line.downstream_known(t)
        q = turbine_flow(known, self._zo, self.p.f_p, max(gate, GATE_CLOSED))
        return q, known - self._zo * q

    def advance(self, x, u, h):
        q_t, h_s, q, h_wave, q_s, line, last_gate = x
        gate = u[0]
        t = line.now
        if gate != last_gate:  # sharp front: the right limit at the jump
            q, h_wave = self._turbine(line, t, gate)
            line.record(t, line.head_up[-1], h_wave, q)
        n = max(1, math.ceil(h / self._step_bound(q_t, q_s) - 1e-9))
        dt = h / n
        f = self._tunnel_tank
        for k in range(n):
            t0 = t + k * dt
            y = (q_t, h_s)
            k1 = f(line, t0, y)
            k2 = f(line, t0 + 0.5 * dt, (q_t + 0.5 * dt * k1[0], h_s + 0.5 * dt * k1[1]))
            k3 = f(line, t0 + 0.5 * dt, (q_t + 0.5 * dt * k2[0], h_s + 0.5 * dt * k2[1]))
            k4 = f(line, t0 + dt, (q_t + dt * k3[0], h_s + dt * k3[1]))
            q_t += dt / 6.0 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0])
            h_s += dt / 6.0 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1])
            t1 = t + (k + 1) * dt
            q, h_wave = self._turbine(line, t1, gate)
            q_s, h_j = self._junction(line, t1, q_t, h_s)
            line.record(t1, h_j, h_wave, q)
        return (q_t, h_s, q, h_wave, q_s, line, gate)

    def output(self, x, u):
        q_t, h_s, q, h_wave, q_s = x[:5]
        gate, speed = u
        p = self.p
        head = h_wave - p.f_p * q * q
        return (p.At * head * (q - p.q_nl) - p.D * gate * (speed - 1.0), q, head, h_s, q_t, q_s,
                limit_flag(h_s, head, p.tank_bottom, p.tank_top, gate))

    def state_to_list(self, x):
        return [*x[:5], x[6], *x[5].to_list()]

    def state_from_list(self, values):
        line = WaveLine.from_list(self.p.Te_p, self._zo, values[6:])
        return (*values[:5], line, values[5])
