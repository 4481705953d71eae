"""Rotor of the generating unit with an isolated load (the test harness's other side).

Not in the report's scope, but every study of it needs one (the paper's examples use it): the
swing equation in torque form and a load with frequency sensitivity::

    2 H d(speed)/dt = (Pm - Pe) / speed
    Pe = breaker (load_0 + load_change) (1 + D_load (speed - 1))

``load_0`` is set at initialisation so that the load balances the mechanical power input:
the unit starts in steady state at rated speed whatever its operating point. ``load_change``
is added to it, so any master can apply load steps; ``breaker`` (1 closed, 0 open) rejects the
whole load, as the generator breaker opening does in a total load rejection.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import Parameters, parameter
from ...plant import PlantDataSheet, appendix_per_unit, per_unit
from ..base import Model, Port, State
from ..ranges import DAMPING, INERTIA
from ..conduits.operating_point import appendix_operating_point
from ..schematic import Diagram, Equation, function, summing, transfer

STALL_SPEED = 0.05
"""pu: the lowest speed the rotor model holds for. With a load that does not fall with speed,
the swing equation in torque form, (Pm - Pe) / speed, is singular at standstill; a rotor
falling through 0.05 pu has stalled (a real unit trips on underfrequency near 0.9 pu)."""


@dataclass(frozen=True)
class RotorIsolatedLoadParameters(Parameters):
    """Rotor and isolated load; H defaults to the paper's examples (4 s)."""

    label = "rotor with isolated load"
    H: float = parameter(appendix_per_unit().H, unit="s", **INERTIA,
                         description="inertia constant of the unit")
    D_load: float = parameter(0.0, unit="pu", **DAMPING,
                              description="load frequency sensitivity dPe/dspeed per unit load")


    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "RotorIsolatedLoadParameters":
        """The inertia of the plant's generator; no load sensitivity (a modelling choice)."""
        return cls(H=per_unit(sheet).H)


class RotorIsolatedLoad(Model):
    """Swing equation of the unit feeding an isolated load."""

    Parameters = RotorIsolatedLoadParameters
    figure = "sec. 3.0 (Fig. 10)"
    inputs = (
        Port("mech_power", "pu", "mechanical power on the generator MVA base",
             start=appendix_operating_point().mech_power),
        Port("load_change", "pu", "change of the electrical load from its initial value",
             start=0.0),
        Port("breaker", "pu", "generator breaker: 1 closed, 0 open (total load rejection)",
             start=1.0, plausible=(0.0, 1.0)),
    )
    outputs = (
        Port("speed", "pu", "rotor speed (1 = rated)"),
        Port("elec_power", "pu", "electrical power drawn by the load"),
    )
    states = (State("rotor_speed", "pu", "rotor speed", minimum=STALL_SPEED,
                    below="the unit has stalled: the electrical load exceeds the mechanical "
                          "power until the rotor stops, where the swing equation is singular; "
                          "trip the unit (breaker = 0) or keep the load within the turbine's "
                          "power"),)
    setpoints = (State("load_0", "pu", "electrical load at initialisation and rated speed"),)
    feedthrough = {"speed": (), "elec_power": ("load_change", "breaker")}
    native = "rotor_isolated"
    symbols = {"w": ("rotor_speed", "speed"), "Pm": ("mech_power",), "dP_L": ("load_change",),
               "B": ("breaker",), "Pe": ("elec_power",), "P_L0": ("load_0",)}
    equations = (
        Equation("2*H*der(w) = (Pm - Pe)/w", "swing equation in torque form (sec. 3.0)"),
        Equation("Pe = B*(P_L0 + dP_L)*(1 + D_load*(w - 1))",
                 "isolated load with frequency sensitivity (sec. 3.0)"),
        Equation("P_L0 = Pm/B - dP_L if B > 0 else -dP_L",
                 "at initialisation: the load balances Pm at rated speed"),
        Equation("w >= 0.05", "the rotor stalls below 0.05 pu (the FMU stops with an error)"),
    )
    terms = {"P_a": "accelerating power, Pm - Pe", "dw_dt": "rotor acceleration, dw/dt"}
    diagram = Diagram((
        summing("+mech_power -elec_power", "P_a", caption="accelerating power"),
        function("P_a/(2*H*w)", "P_a rotor_speed", "dw_dt", "swing equation"),
        transfer("1/s", "dw_dt", "rotor_speed", "rotor"),
        function("B*(P_L0 + dP_L)*(1 + D_load*(w - 1))", "breaker load_change rotor_speed",
                 "elec_power", "isolated load"),
    ), outputs_from={"speed": "rotor_speed"})
    native_constants = {"HF_STALL_SPEED": STALL_SPEED}

    def initialize(self, u):
        mech_power, load_change, breaker = u
        if breaker > 0.0:
            self.load_0 = mech_power / breaker - load_change
        else:  # starting with the breaker open: no load to balance
            self.load_0 = -load_change
        return (1.0,)

    def _elec_power(self, speed, load_change, breaker):
        return breaker * (self.load_0 + load_change) * (1.0 + self.p.D_load * (speed - 1.0))

    def derivatives(self, x, u):
        (speed,), (mech_power, load_change, breaker) = x, u
        return ((mech_power - self._elec_power(speed, load_change, breaker))
                / (2.0 * self.p.H * speed),)

    def output(self, x, u):
        speed = x[0]
        return (speed, self._elec_power(speed, u[1], u[2]))

    def advance(self, x, u, h):
        """Exact when the load does not depend on speed (D_load = 0, the default): then
        ``2 H w dw/dt = Pm - Pe`` is constant over the step and ``w^2`` grows linearly;
        RK4 sub-steps otherwise."""
        if self.p.D_load != 0.0:
            return super().advance(x, u, h)
        mech_power, load_change, breaker = u
        accelerating = mech_power - breaker * (self.load_0 + load_change)
        squared = x[0] * x[0] + accelerating * h / self.p.H
        if squared <= 0.0:  # the unit stops within the step (below STALL_SPEED: an error)
            return (0.0,)
        return (math.sqrt(squared),)

    def max_step(self, u):
        return 0.2 * 2.0 * self.p.H / (1.0 + self.p.D_load)

    def step_bound(self, x, u):
        """The swing equation's rate grows as 1 / speed: sub-steps shrink with the speed
        below 1 pu, so that RK4 reaches STALL_SPEED rather than stepping past standstill."""
        return self.max_step(u) * min(1.0, max(x[0], STALL_SPEED))
