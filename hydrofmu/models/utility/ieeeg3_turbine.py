"""The turbine of PSS/E's IEEEG3: a linearised turbine with fixed coefficients A11..A23.

PSS/E's IEEEG3 block diagram (after the IEEE committee report "Dynamic Models for Steam and
Hydro Turbines in Power System Studies", IEEE Trans. PAS-92, 1973) draws the turbine as one
block from the gate G to the mechanical power::

    Pm / G = (A23 + (A11 A23 - A13 A21) TW s) / (1 + A11 TW s)

The A coefficients are the partial derivatives of a turbine's flow and power at its rated point,
``dq = A11 dh + A13 dG`` and ``dPm = A21 dh + A23 dG``, with the inelastic water column of
eq. 3, ``dh = -TW s dq``; the block above is what those three relations give. This model
computes that way, so that flow and head are outputs too::

    flow    A11 TW dq/dt = A13 G - q
    head    h = 1 + dh,  dh = -TW dq/dt = -(A13 G - q) / A11
    power   Pm = A23 G + A21 dh

**Fixed coefficients, every gate.** IEEEG3 keeps the A's, and so the water time, whatever the
gate: its response is the block above at every operating point. The paper's eq. 8
(``turbine_linear_classical``) instead linearises the ideal turbine at the operating gate G0
(A11 = G0/2, A21 = 1.5 G0), so the two agree only at G0 = 1 with the ideal coefficients
(A11 = 0.5, A13 = 1, A21 = 1.5, A23 = 1), where both are ``(1 - TW s)/(1 + TW s/2)``.

**Operating point.** The block is linear through the origin, as PSS/E initialises it: at rest
(any gate G0, rated speed) ``q0 = A13 G0``, ``h0 = 1`` and ``Pm0 = A23 G0``, so a unit that
carries Pm0 sits at the gate Pm0 / A23. There is no speed damping (IEEEG3 has none): the
``speed`` input is there so the turbine wires like every other one, and nothing depends on it.
There is no friction either; power is on the generator MVA base, as PSS/E's.

**Defaults.** The Appendix plant's frictionless Fig. 2 turbine linearised at its rated gate
G_r (eq. 7's coefficients): A11 = G_r/2, A13 = 1, A21 = At (1.5 G_r - q_nl), A23 = At, with
the penstock's TW and eq. 6's At, so at the rated gate the response is eq. 7's
``At (1 - (G_r - q_nl) TW s)/(1 + G_r TW s/2)``; its static line ``Pm = At G`` passes through
the origin, above Fig. 2's ``At (G - q_nl)`` by At q_nl.

The flow lag is advanced exactly over a step with the gate held. PSS/E's whole IEEEG3, this
turbine driven by its governor, is the unit ``ieeeg3``, which shares these equations.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import Parameters, parameter
from ...plant import PlantDataSheet, appendix_plant, per_unit
from ..base import Model, State
from ..ranges import TURBINE_COEFFICIENT, TURBINE_COEFFICIENT_POSITIVE, WATER_STARTING_TIME
from ..schematic import Diagram, Equation, function, transfer
from ..conduits.turbine import TURBINE_INPUTS, TURBINE_OUTPUTS


def _plant_values(sheet: PlantDataSheet) -> dict[str, float]:
    """IEEEG3 turbine constants of a plant: Fig. 2 without friction linearised at the rated
    gate (h0 = 1, q0 = G_r)."""
    pu = per_unit(sheet)
    gate = pu.gate_rated
    return {"TW": pu.penstock.Tw, "A11": 0.5 * gate, "A13": 1.0,
            "A21": pu.At * (1.5 * gate - pu.q_nl), "A23": pu.At}


_APPENDIX = _plant_values(appendix_plant())


def flow_rate(p, gate: float, q: float) -> float:
    """dq/dt of IEEEG3's flow lag, ``A11 TW dq/dt = A13 G - q``, for the coefficients of ``p``
    (TW, A11, A13, A21, A23, named alike in this turbine and in the unit ``ieeeg3``)."""
    return (p.A13 * gate - q) / (p.A11 * p.TW)


def power_and_head(p, gate: float, q: float) -> tuple[float, float]:
    """IEEEG3's power ``A23 G + A21 dh`` and head ``1 + dh``, ``dh = -(A13 G - q)/A11``."""
    dh = -(p.A13 * gate - q) / p.A11
    return p.A23 * gate + p.A21 * dh, 1.0 + dh


@dataclass(frozen=True)
class Ieeeg3TurbineParameters(Parameters):
    """IEEEG3's turbine CONs (TW, A11, A13, A21, A23); defaults: the Appendix plant."""

    label = "IEEEG3 turbine"
    TW: float = parameter(_APPENDIX["TW"], unit="s", **WATER_STARTING_TIME,
                          description="water starting time of the penstock (eq. 3)")
    A11: float = parameter(_APPENDIX["A11"], unit="pu", **TURBINE_COEFFICIENT_POSITIVE,
                           description="partial derivative of flow with respect to head")
    A13: float = parameter(_APPENDIX["A13"], unit="pu", **TURBINE_COEFFICIENT,
                           description="partial derivative of flow with respect to gate")
    A21: float = parameter(_APPENDIX["A21"], unit="pu", **TURBINE_COEFFICIENT,
                           description="partial derivative of power with respect to head")
    A23: float = parameter(_APPENDIX["A23"], unit="pu", **TURBINE_COEFFICIENT_POSITIVE,
                           description="partial derivative of power with respect to gate")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "Ieeeg3TurbineParameters":
        """The plant's turbine linearised at its rated gate, without friction."""
        return cls(**_plant_values(sheet))


class Ieeeg3Turbine(Model):
    """PSS/E IEEEG3's turbine: ``Pm/G = (A23 + (A11 A23 - A13 A21) TW s)/(1 + A11 TW s)``."""

    Parameters = Ieeeg3TurbineParameters
    figure = "PSS/E IEEEG3 turbine block (IEEE 1973); eq. 7 with coefficients fixed"
    inputs = TURBINE_INPUTS
    outputs = TURBINE_OUTPUTS  # a linear model has no physical limits to flag
    states = (State("q_penstock", "pu", "flow in the penstock"),)
    feedthrough = {"mech_power": ("gate",), "flow": (), "head": ("gate",)}
    native = "turbine_ieeeg3"
    symbols = {"G": ("gate",), "q": ("q_penstock", "flow"), "h": ("head",),
               "Pm": ("mech_power",)}
    equations = (
        Equation("A11*TW*der(q) = A13*G - q",
                 "IEEEG3: dq = A11 dh + A13 dG with eq. 3, dh = -TW s dq"),
        Equation("dh = -(A13*G - q)/A11", "eq. 3"),
        Equation("h = 1 + dh", "IEEEG3 (at rest h0 = 1)"),
        Equation("Pm = A23*G + A21*dh", "IEEEG3: dPm = A21 dh + A23 dG"),
        Equation("Pm/G = (A23 + (A11*A23 - A13*A21)*TW*s)/(1 + A11*TW*s)",
                 "IEEEG3 turbine block; eq. 7 with coefficients fixed"),
    )
    diagram = Diagram((
        transfer("A13/(1 + A11*TW*s)", "gate", "q_penstock", "flow lag"),
        function("-(A13*G - q)/A11", "gate q_penstock", "dh", "head deviation (eq. 3)"),
        function("A23*G + A21*dh", "gate dh", "mech_power", "power"),
        function("1 + dh", "dh", "head", "head"),
    ), outputs_from={"flow": "q_penstock"})

    def __init__(self, params=None):
        super().__init__(params)
        self._lag = self.p.A11 * self.p.TW  # the flow lag's time constant [s]

    def initialize(self, u):
        return (self.p.A13 * u[0],)

    def derivatives(self, x, u):
        return (flow_rate(self.p, u[0], x[0]),)

    def advance(self, x, u, h):
        target = self.p.A13 * u[0]
        return (target + (x[0] - target) * math.exp(-h / self._lag),)

    def output(self, x, u):
        power, head = power_and_head(self.p, u[0], x[0])
        return (power, x[0], head)
