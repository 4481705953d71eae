"""Nonlinear turbine with an inelastic water column (the paper's Fig. 2, sec. 2.1).

A simple hydraulic turbine fed by one penstock from a constant-head reservoir (or a very large
surge tank), rigid conduit, incompressible water, unrestricted tailrace. Per unit (sec. 2.1):

* momentum of the water column (eq. 2):  ``Tw dq/dt = 1 - h - f_p q^2``
* turbine law (eq. 4):                   ``q = G sqrt(h)``, so ``h = (q / G)^2``
* mechanical power (eq. 5):              ``Pm = At h (q - q_nl) - D G dw``

A relief valve (opening RV) and a jet deflector (position DEF) may be present (eqs. 22-23): the
penstock then discharges through gate and valve, ``q = (G + RV) sqrt(h)``, and the runner gets
``q G / (G + RV) min(1, DEF / G)``, the output ``flow``. By default RV = 0 and DEF = 1.

with ``dw = speed - 1``. The downstream side is not modelled, which is exact for an impulse
(Pelton) turbine and the usual assumption for a reaction turbine with a short draft tube.

With the gate held over a step (zero-order hold, as in co-simulation) the momentum equation is
a Riccati equation, ``Tw dq/dt = 1 - a q^2`` with ``a = 1/G^2 + f_p``, solved exactly:
``u(t) = (u0 + tanh(k t)) / (1 + u0 tanh(k t))`` for ``u = sqrt(a) q``, ``k = sqrt(a) / Tw``.
So the model is exact for any communication step and stays well behaved as the gate closes
(where the equation becomes stiff: the inelastic column has an infinite water hammer). Gate
openings below ``GATE_CLOSED`` are treated as that small opening (flow decays to ~0, head 1).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import Parameters, parameter
from ...plant import PerUnitPlant, PlantDataSheet, appendix_per_unit, per_unit
from ..base import PLAUSIBLE_SPEED, Model, Port, State
from ..ranges import DAMPING, LOSS_COEFFICIENT, TURBINE_GAIN, WATER_STARTING_TIME
from ..limits import GATE_OUTSIDE, flags, limit_flag, limit_flag_port
from ..schematic import Diagram, Equation, function, transfer

GATE_CLOSED = 1e-6
"""Gate opening [pu] below which the gate counts as closed (guards h = (q/G)^2)."""
MIN_QUASI_STEADY_GATE = 1e-3
"""pu: the lowest G_quasi_steady (the gate below which a penstock's flow is solved as steady
state). At 0 a closed gate divides by zero; just above it the penstock's mode, 2 q / (G^2 Tw)
with q near G, gets so fast that the RK4 sub-steps that follow it (G Tw / 4 each) run into
the millions per second: at 1e-3 they are Tw / 4000."""


def turbine_values(pu: PerUnitPlant) -> dict[str, float]:
    """The turbine's own parameters of a plant (eqs. 5-6), the same in every conduit model."""
    return {"q_nl": pu.q_nl, "At": pu.At, "D": pu.D}


def _plant_values(pu: PerUnitPlant) -> dict[str, float]:
    """The Fig. 2 parameters of a plant: its penstock and turbine."""
    return {**turbine_values(pu), "Tw": pu.penstock.Tw, "f_p": pu.penstock.f}


_APPENDIX = _plant_values(appendix_per_unit())

TURBINE_INPUTS = (
    Port("gate", "pu", "gate opening (1 = fully open)", start=appendix_per_unit().gate_rated),
    Port("speed", "pu", "rotor speed (1 = rated)", start=1.0, plausible=PLAUSIBLE_SPEED),
)
"""The inputs every turbine-conduit model has."""
DEVICE_INPUTS = (
    Port("relief_valve", "pu", "relief valve opening, in gate units (0 = closed)", start=0.0),
    Port("deflector", "pu", "jet deflector position in gate units; at or above the gate it "
                            "deflects nothing", start=1.0),
)
"""The inputs of the turbines that model a relief valve and a jet deflector (eqs. 22-23)."""
TURBINE_OUTPUTS = (
    Port("mech_power", "pu", "mechanical power on the generator MVA base"),
    Port("flow", "pu", "turbine flow"),
    Port("head", "pu", "head at the turbine admission"),
)
"""The outputs every turbine-conduit model has."""


POWER = Equation("Pm = At*h*(q - q_nl) - D*G*(w - 1)", "eq. 5")
"""Eq. 5 for a turbine whose runner gets the whole flow q (no relief valve, no deflector)."""
PENSTOCK_LIMIT_FLAG = Equation("limit_flag = (4 if h < 0 else 0) + (8 if G < 0 or G > 1 else 0)",
                               "limits passed (not in the paper)")
"""The limit flag of a turbine on a penstock without a tank."""
TANK_LIMIT_FLAG = Equation(
    "limit_flag = (1 if h_s < tank_bottom else 2 if h_s > tank_top else 0) + (4 if h < 0 else 0)"
    " + (8 if G < 0 or G > 1 else 0)", "limits passed (not in the paper)")
"""The limit flag of a turbine below a surge tank of level h_s."""


def runner_flow(penstock_flow: float, gate: float, relief: float, deflector: float) -> float:
    """Flow that drives the runner: the gate's share of the penstock flow (eq. 22), reduced by
    the jet deflector (eq. 23)."""
    if gate <= GATE_CLOSED:
        return 0.0
    return penstock_flow * gate / (gate + relief) * min(1.0, deflector / gate)


@dataclass(frozen=True)
class TurbineParameters(Parameters):
    """What every turbine has, whatever its conduits: eqs. 5-6; the Appendix turbine."""

    q_nl: float = parameter(_APPENDIX["q_nl"], unit="pu", ge=0, lt=1,
                            description="no-load flow, accounting for fixed turbine losses")
    At: float = parameter(_APPENDIX["At"], unit="pu", **TURBINE_GAIN,
                          description="turbine gain from flow and head to power (eq. 6)")
    D: float = parameter(_APPENDIX["D"], unit="pu", **DAMPING,
                         description="speed deviation damping, proportional to gate (eq. 5)")


@dataclass(frozen=True)
class InelasticTurbineParameters(TurbineParameters):
    """Fig. 2 turbine-penstock; defaults: the Appendix plant's penstock and turbine."""

    label = "inelastic turbine"
    Tw: float = parameter(_APPENDIX["Tw"], unit="s", **WATER_STARTING_TIME,
                          description="water starting time of the penstock (eq. 3)")
    f_p: float = parameter(_APPENDIX["f_p"], unit="pu", **LOSS_COEFFICIENT,
                           description="penstock head loss coefficient, loss = f_p q^2")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "InelasticTurbineParameters":
        """The Fig. 2 parameters of a plant's penstock and turbine."""
        return cls(**_plant_values(per_unit(sheet)))


class InelasticTurbine(Model):
    """Fig. 2: nonlinear turbine, inelastic water column, penstock friction, q_nl, damping D."""

    Parameters = InelasticTurbineParameters
    figure = "Fig. 2, eqs. 2-6"
    inputs = TURBINE_INPUTS + DEVICE_INPUTS
    # h = (q/G)^2 is never negative: the only limit it can pass is a gate input outside [0, 1]
    limit_flags = flags(GATE_OUTSIDE)
    outputs = TURBINE_OUTPUTS + (limit_flag_port(limit_flags),)
    states = (State("q_penstock", "pu", "flow in the penstock"),)
    feedthrough = {"mech_power": ("gate", "speed", "relief_valve", "deflector"),
                   "flow": ("gate", "relief_valve", "deflector"),
                   "head": ("gate", "relief_valve"), "limit_flag": ("gate",)}
    native = "turbine_inelastic"
    symbols = {"G": ("gate",), "w": ("speed",), "RV": ("relief_valve",), "DEF": ("deflector",),
               "q": ("q_penstock",), "h": ("head",), "q_r": ("flow",), "Pm": ("mech_power",)}
    terms = {"h_a": "head accelerating the water column"}
    equations = (
        Equation("h_a = 1 - h - f_p*q**2", "eq. 2: reservoir head 1, friction loss"),
        Equation("Tw*der(q) = h_a", "eq. 2"),
        Equation("h = (q/max(G + RV, 1e-6))**2",
                 "eq. 4; the penstock discharges through gate and valve (eq. 22)"),
        Equation("q_r = q*G/(G + RV)*min(1, DEF/G)", "eqs. 22-23", when="G > 1e-6"),
        Equation("q_r = 0", "gate closed", when="G <= 1e-6"),
        Equation("Pm = At*h*(q_r - q_nl) - D*G*(w - 1)", "eq. 5"),
        Equation("limit_flag = 8 if G < 0 or G > 1 else 0", "limits passed (not in the paper)"),
    )
    diagram = Diagram((
        function("1 - h - f_p*q**2", "head q_penstock", "h_a", "net head (eq. 2)"),
        transfer("1/(Tw*s)", "h_a", "q_penstock", "water column (eq. 2)"),
        function("(q/max(G + RV, 1e-6))**2", "q_penstock gate relief_valve", "head",
                 "turbine (eq. 4)"),
        function("q*G/(G + RV)*min(1, DEF/G)", "q_penstock gate relief_valve deflector", "flow",
                 "runner flow (eqs. 22-23)"),
        function("At*h*(q_r - q_nl) - D*G*(w - 1)", "head flow gate speed", "mech_power",
                 "power (eq. 5)"),
        function("8 if G < 0 or G > 1 else 0", "gate", "limit_flag", "limit flag"),
    ))

    def initialize(self, u):
        g = max(u[0] + u[2], GATE_CLOSED)  # the penstock discharges through gate and valve
        return (g / math.sqrt(1.0 + self.p.f_p * g * g),)

    def derivatives(self, x, u):
        (q,), g = x, max(u[0] + u[2], GATE_CLOSED)
        return ((1.0 - (q / g) ** 2 - self.p.f_p * q * q) / self.p.Tw,)

    def output(self, x, u):
        (q,), (gate, speed, relief, deflector) = x, u
        h = (q / max(gate + relief, GATE_CLOSED)) ** 2
        p = self.p
        runner = runner_flow(q, gate, relief, deflector)
        return (p.At * h * (runner - p.q_nl) - p.D * gate * (speed - 1.0), runner, h,
                limit_flag(None, h, gate=gate))

    def advance(self, x, u, h):
        """Exact solution of the momentum equation over ``h`` with the openings held."""
        (q,), g = x, max(u[0] + u[2], GATE_CLOSED)
        s = math.sqrt(1.0 / (g * g) + self.p.f_p)
        u0 = s * q
        t = math.tanh(s * h / self.p.Tw)
        return ((u0 + t) / (1.0 + u0 * t) / s,)
