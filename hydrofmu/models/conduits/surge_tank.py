"""Turbine, penstock, surge tank and tunnel, inelastic water columns (the paper's Fig. 5, sec. 2.4).

A tunnel brings water from the reservoir (head 1 pu) to a surge tank with an orifice; a
penstock takes it on to the turbine (Fig. 5)::

    tunnel    Tw_t dq_t/dt = 1 - h_j - f_t q_t |q_t|
    orifice   h_j = h_s + f_o q_s |q_s|,   q_s = q_t - q_p   (flow into the tank, may reverse)
    tank      Cs dh_s/dt = q_s                              (Cs = As h_base / q_base, eq. 14)
    penstock  Tw_p dq_p/dt = h_j - h - f_p q_p |q_p|,  h = (q_p / G)^2
    power     Pm = At h (q_p - q_nl) - D G dw

The tank level oscillates with the period ``2 pi sqrt(Cs Tw_t)`` (eq. 25), about 3 minutes for
the Appendix plant: it matters for studies of minutes, and when a large load increase could
empty the tank (sec. 4.3). Losses keep the sign of the flow, so the tunnel and the orifice may
reverse. Turbine: upstream conduits only (impulse turbine; short draft tube for a reaction one).

Near closure the inelastic penstock equation becomes stiff and stops describing the physics;
as the paper does (sec. 4.4), below ``G_quasi_steady`` the penstock flow is solved as steady
state, ``q_p = G sqrt(h_j / (1 + f_p G^2))``, while tunnel and tank keep their dynamics.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import parameter
from ...plant import PerUnitPlant, PlantDataSheet, appendix_per_unit, per_unit
from ..base import Model, Port, State
from ..ranges import LOSS_COEFFICIENT, STORAGE_CONSTANT, WATER_STARTING_TIME
from ..limits import CONDUIT_FLAGS, LIMIT_FLAG_PORT, limit_flag
from ..schematic import Diagram, Equation, function, summing, transfer
from .turbine import (GATE_CLOSED, MIN_QUASI_STEADY_GATE, TANK_LIMIT_FLAG, TURBINE_INPUTS,
                      TURBINE_OUTPUTS, TurbineParameters, turbine_values)


def surge_chamber_values(pu: PerUnitPlant) -> dict[str, float]:
    """Tunnel, surge chamber, penstock and turbine parameters of a plant (Figs. 5, 6, 23)."""
    return {**turbine_values(pu), "Tw_t": pu.tunnel.Tw, "f_t": pu.tunnel.f, "Cs": pu.Cs,
            "f_o": pu.f_orifice, "Tw_p": pu.penstock.Tw, "f_p": pu.penstock.f}


_APPENDIX = surge_chamber_values(appendix_per_unit())

@dataclass(frozen=True)
class SurgeChamberPlantParameters(TurbineParameters):
    """A turbine fed through tunnel, surge chamber and penstock; the Appendix plant."""

    Tw_t: float = parameter(_APPENDIX["Tw_t"], unit="s", **WATER_STARTING_TIME,
                            description="water starting time of the tunnel")
    f_t: float = parameter(_APPENDIX["f_t"], unit="pu", **LOSS_COEFFICIENT,
                           description="tunnel head loss coefficient, loss = f_t q|q|")
    Cs: float = parameter(_APPENDIX["Cs"], unit="s", **STORAGE_CONSTANT,
                          description="surge tank storage constant As h_base / q_base (eq. 14)")
    f_o: float = parameter(_APPENDIX["f_o"], unit="pu", **LOSS_COEFFICIENT,
                           description="surge tank orifice loss coefficient, loss = f_o q|q|")
    Tw_p: float = parameter(_APPENDIX["Tw_p"], unit="s", **WATER_STARTING_TIME,
                            description="water starting time of the penstock")
    f_p: float = parameter(_APPENDIX["f_p"], unit="pu", **LOSS_COEFFICIENT,
                           description="penstock head loss coefficient, loss = f_p q|q|")
    tank_bottom: float = parameter(0.75, unit="pu",
                                   description="surge tank bottom (level at which it is empty; "
                                               "not in the Appendix)")
    tank_top: float = parameter(1.25, unit="pu",
                                description="surge tank top (level at which it overflows; not "
                                            "in the Appendix)")

    def check_consistency(self) -> None:
        if not self.tank_bottom < self.tank_top:
            self.fail(f"tank_bottom = {self.tank_bottom} pu must be below tank_top = "
                      f"{self.tank_top} pu")

    @property
    def surge_period(self) -> float:
        """Natural period of the tank-tunnel oscillation, 2 pi sqrt(Cs Tw_t) (eq. 25) [s]."""
        return 2.0 * math.pi * math.sqrt(self.Cs * self.Tw_t)


@dataclass(frozen=True)
class SurgeTankTurbineParameters(SurgeChamberPlantParameters):
    """Fig. 5; defaults: the Appendix plant's tunnel, surge chamber, penstock and turbine."""

    label = "surge tank turbine"
    G_quasi_steady: float = parameter(0.02, unit="pu", ge=MIN_QUASI_STEADY_GATE, lt=1,
                                      description="gate below which the penstock flow is "
                                                  "solved as steady state (sec. 4.4)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "SurgeTankTurbineParameters":
        """The Fig. 5 parameters of a plant (it needs a tunnel and a surge chamber)."""
        return cls(**surge_chamber_values(per_unit(sheet)))


class SurgeTankTurbine(Model):
    """Fig. 5: tunnel, orifice, surge tank, penstock and turbine, all inelastic."""

    Parameters = SurgeTankTurbineParameters
    figure = "Fig. 5, eqs. 14, 25"
    inputs = TURBINE_INPUTS
    outputs = TURBINE_OUTPUTS + (
        Port("tank_level", "pu", "surge tank level (head above tailwater)"),
        Port("tunnel_flow", "pu", "tunnel flow"),
        Port("tank_inflow", "pu", "flow into the surge tank through the orifice"),
        LIMIT_FLAG_PORT,
    )
    limit_flags = CONDUIT_FLAGS
    states = (
        State("q_tunnel", "pu", "tunnel flow"),
        State("h_surge", "pu", "surge tank level"),
        State("q_penstock", "pu", "penstock flow"),
    )
    feedthrough = {"mech_power": ("gate", "speed"), "flow": (), "head": ("gate",),
                   "tank_level": (), "tunnel_flow": (), "tank_inflow": (),
                   "limit_flag": ("gate",)}
    switches = ("gate at G_quasi_steady (below it the penstock flow is solved as steady "
                "state)",)
    native = "turbine_surge_tank"
    symbols = {"G": ("gate",), "w": ("speed",), "q_t": ("q_tunnel", "tunnel_flow"),
               "h_s": ("h_surge", "tank_level"), "q_p": ("q_penstock", "flow"),
               "q_s": ("tank_inflow",), "h": ("head",), "Pm": ("mech_power",)}
    equations = (
        Equation("q_s = q_t - q_p", "Fig. 5: continuity at the tank"),
        Equation("h_j = h_s + f_o*q_s*abs(q_s)", "Fig. 5: orifice loss"),
        Equation("Tw_t*der(q_t) = 1 - h_j - f_t*q_t*abs(q_t)", "Fig. 5: tunnel (eq. 2)"),
        Equation("Cs*der(h_s) = q_s", "eq. 14"),
        Equation("Tw_p*der(q_p) = h_j - h - f_p*q_p*abs(q_p)", "Fig. 5: penstock (eq. 2)",
                 when="G >= G_quasi_steady"),
        Equation("h = (q_p/G)**2", "eq. 4", when="G >= G_quasi_steady"),
        Equation("q_p = max(G, 1e-6)*sqrt(max(h_j, 0)/(1 + f_p*max(G, 1e-6)**2))",
                 "sec. 4.4: penstock at steady state", when="G < G_quasi_steady"),
        Equation("h = h_j/(1 + f_p*max(G, 1e-6)**2)", "eq. 4 at steady state",
                 when="G < G_quasi_steady"),
        Equation("Pm = At*h*(q_p - q_nl) - D*G*(w - 1)", "eq. 5"),
        Equation("T_surge = 2*pi*sqrt(Cs*Tw_t)", "eq. 25: period of the tank-tunnel oscillation"),
        TANK_LIMIT_FLAG,
    )
    diagram = Diagram((
        function("1 - h_j - f_t*q_t*abs(q_t)", "h_j q_tunnel", "h_a_t", "tunnel net head"),
        transfer("1/(Tw_t*s)", "h_a_t", "q_tunnel", "tunnel (eq. 2)"),
        summing("+q_tunnel -q_penstock", "tank_inflow", caption="continuity"),
        transfer("1/(Cs*s)", "tank_inflow", "h_surge", "surge tank (eq. 14)"),
        function("h_s + f_o*q_s*abs(q_s)", "h_surge tank_inflow", "h_j", "orifice"),
        function("h_j - h - f_p*q_p*abs(q_p)", "h_j head q_penstock", "h_a_p",
                 "penstock net head"),
        transfer("1/(Tw_p*s)", "h_a_p", "q_penstock",
                 "penstock (eq. 2); below G_quasi_steady: steady state"),
        function("(q_p/G)**2", "q_penstock gate", "head", "turbine (eq. 4)"),
        function("At*h*(q_p - q_nl) - D*G*(w - 1)", "head q_penstock gate speed", "mech_power",
                 "power (eq. 5)"),
        function("", "h_surge head gate", "limit_flag", "limit flag"),
    ), outputs_from={"flow": "q_penstock", "tank_level": "h_surge", "tunnel_flow": "q_tunnel"})
    terms = {"h_j": "head at the junction of tunnel, tank and penstock",
             "h_a_t": "head accelerating the tunnel's water",
             "h_a_p": "head accelerating the penstock's water"}

    def initialize(self, u):
        p = self.p
        g = max(u[0], GATE_CLOSED)
        q0 = 1.0 / math.sqrt(1.0 / (g * g) + p.f_t + p.f_p)
        return (q0, 1.0 - p.f_t * q0 * q0, q0)

    def _quasi_steady(self, q_t: float, h_s: float, gate: float) -> float:
        """Penstock flow at steady state for the current junction head.

        A fixed point: the orifice couples the two weakly at such small gates (contraction
        factor about G f_o |q_s| / sqrt(h_j), below 1e-2), so a few iterations converge.
        """
        p, g = self.p, max(gate, GATE_CLOSED)
        scale = g / math.sqrt(1.0 + p.f_p * g * g)
        q_p = scale * math.sqrt(max(h_s, 0.0))
        for _ in range(20):
            q_s = q_t - q_p
            previous, q_p = q_p, scale * math.sqrt(max(h_s + p.f_o * q_s * abs(q_s), 0.0))
            if abs(q_p - previous) <= 1e-15 * q_p:
                break
        return q_p

    def derivatives(self, x, u):
        q_t, h_s, q_p = x
        gate = u[0]
        p = self.p
        q_s = q_t - q_p
        h_j = h_s + p.f_o * q_s * abs(q_s)
        dq_t = (1.0 - h_j - p.f_t * q_t * abs(q_t)) / p.Tw_t
        if gate < p.G_quasi_steady:
            dq_p = 0.0  # algebraic: set by limit()
        else:
            h = (q_p / gate) ** 2
            dq_p = (h_j - h - p.f_p * q_p * abs(q_p)) / p.Tw_p
        return (dq_t, q_s / p.Cs, dq_p)

    def event_indicators(self, x, u):
        return (u[0] - self.p.G_quasi_steady,)

    def limit(self, x, u):
        if u[0] < self.p.G_quasi_steady:
            return (x[0], x[1], self._quasi_steady(x[0], x[1], u[0]))
        return x

    def step_bound(self, x, u):
        # The fastest of: the penstock mode, -(2 |q_p| / G^2 + 2 f_p |q_p| + 2 f_o |q_s|) / Tw_p
        # (after a sudden closure the flow is still large and the mode fast, so the bound
        # follows the state); the tunnel's, -(2 f_t |q_t| + 2 f_o |q_s|) / Tw_t; the mass
        # oscillation of the tank with the tunnel or the penstock, 1 / sqrt(Tw Cs). Each is
        # resolved at half its time constant. For a plant like the Appendix one only the
        # penstock's matters; a short tunnel or a small tank makes the others the fastest.
        p = self.p
        q_t, q_p, q_s = abs(x[0]), abs(x[2]), abs(x[0] - x[2])
        rate = max((2.0 * p.f_t * q_t + 2.0 * p.f_o * q_s) / p.Tw_t,
                   1.0 / math.sqrt(min(p.Tw_t, p.Tw_p) * p.Cs))
        if u[0] >= p.G_quasi_steady:
            rate = max(rate, (2.0 * q_p / (u[0] * u[0]) + 2.0 * p.f_p * q_p
                              + 2.0 * p.f_o * q_s) / p.Tw_p)
        return min(0.1, 0.5 / rate)

    def output(self, x, u):
        q_t, h_s, q_p = x
        gate, speed = u
        p = self.p
        g = max(gate, GATE_CLOSED)
        if gate < p.G_quasi_steady:
            q_s = q_t - q_p
            h = (h_s + p.f_o * q_s * abs(q_s)) / (1.0 + p.f_p * g * g)
        else:
            h = (q_p / g) ** 2
        power = p.At * h * (q_p - p.q_nl) - p.D * gate * (speed - 1.0)
        return (power, q_p, h, h_s, q_t, q_t - q_p,
                limit_flag(h_s, h, p.tank_bottom, p.tank_top, gate))
