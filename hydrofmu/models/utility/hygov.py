"""HYGOV: the PSS/E hydro governor-turbine, with PSS/E's parameters and meaning.

The most used hydro model in power-system tools: the Fig. 2 turbine (no friction) driven by a
Fig. 13-type governor written as a filtered PI. PSS/E's CONs, in its order: R, r, Tr, Tf, Tg,
VELM, GMAX, GMIN, TW, At, Dturb, qNL::

    filter     Tf dx/dt = (Pref - dw - R c) - x              (dw = speed - 1)
    governor   c: desired gate, (1 + Tr s) / (r Tr s) of x:
               dc/dt = (x + Tr dx/dt) / (r Tr), limited to +-VELM, c within [GMIN, GMAX]
    servo      Tg dg/dt = c - g                              (g: gate opening)
    turbine    TW dq/dt = 1 - h,  h = (q / g)^2
               Pm = At h (q - qNL) - Dturb g dw

**Where the velocity limit acts.** As in PSS/E, VELM limits the rate of the *desired* gate c,
the output of the PI block (its integrator), together with the position limits GMAX and GMIN on
c, without wind-up; the gate servo Tg that follows is not limited. PSLF's HYGOV draws the same;
some tools apply VELM to the gate servo instead, which makes fast transients differ.

**At, qNL and the power base.** PSS/E defines At = 1 / (g_FL - g_NL): it turns the gate into an
"effective" gate so that Pm = 1 at full load, with qNL the no-load flow in per unit of the flow
at full gate and head 1, the head base being the static head and friction ignored. Pm is on the
machine MVA base (PSS/E's MBASE); when the turbine rating differs from it (PSLF's Trate) the
ratio must be folded into At. The defaults here are the Appendix plant's by that definition:
At = (P_turbine / MVA) / (g_FL - qNL) with g_FL the rated gate, which differs from eq. 6's At
(which counts the head at rated load). ``Pm_0`` is the power the unit carries at initialisation
(PSS/E takes it from the power flow); the governor's Pref is set to hold it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import ParameterError, Parameters, parameter
from ...plant import PlantDataSheet, appendix_plant, per_unit
from ..base import PLAUSIBLE_SPEED, Model, Port, State
from ..ranges import (DAMPING, DROOP, GATE_LIMIT, GATE_MAXIMUM, OPENING_RATE, PI_RESET_TIME,
                     SERVO_TIME, TEMPORARY_DROOP, TURBINE_GAIN, WATER_STARTING_TIME)
from ..governors.mechanical import MechanicalHydraulicGovernorParameters, check_gate_limits
from ..limits import GOVERNOR_FLAGS, GOVERNOR_FLAG_PORT, demand_flag, reversal_on_limit
from ..schematic import Diagram, Equation, function, summing, transfer
from ..conduits.turbine import TURBINE_OUTPUTS


def _plant_values(sheet: PlantDataSheet) -> dict[str, float]:
    """HYGOV constants of a plant (PSS/E definitions) from its data sheet and governor."""
    pu = per_unit(sheet)
    governor = MechanicalHydraulicGovernorParameters.from_plant(sheet)
    at = (sheet.turbine.rated_power / sheet.generator.rated_mva) / (pu.gate_rated - pu.q_nl)
    return {"R": governor.Rp, "r": governor.Rt, "Tr": governor.TR, "Tg": governor.Tg,
            "VELM": governor.MXGTOR, "GMAX": governor.GMAX, "GMIN": governor.GMIN,
            "TW": pu.penstock.Tw, "At": at, "Dturb": pu.D, "qNL": pu.q_nl,
            "Pm_0": at * (pu.gate_rated - pu.q_nl)}


_APPENDIX = _plant_values(appendix_plant())


@dataclass(frozen=True)
class HygovParameters(Parameters):
    """PSS/E HYGOV CONs (and the initial power); defaults: the Appendix plant."""

    label = "HYGOV"
    R: float = parameter(_APPENDIX["R"], unit="pu", **DROOP, description="permanent droop")
    r: float = parameter(_APPENDIX["r"], unit="pu", **TEMPORARY_DROOP,
                         description="temporary droop")
    Tr: float = parameter(_APPENDIX["Tr"], unit="s", **PI_RESET_TIME,
                          description="governor (dashpot) time constant")
    Tf: float = parameter(0.05, unit="s", **SERVO_TIME, description="filter time constant")
    Tg: float = parameter(_APPENDIX["Tg"], unit="s", **SERVO_TIME,
                          description="servo time constant")
    VELM: float = parameter(_APPENDIX["VELM"], unit="pu/s", **OPENING_RATE,
                            description="gate velocity limit (on the desired gate)")
    GMAX: float = parameter(_APPENDIX["GMAX"], unit="pu", **GATE_MAXIMUM,
                            description="maximum gate limit")
    GMIN: float = parameter(_APPENDIX["GMIN"], unit="pu", **GATE_LIMIT,
                            description="minimum gate limit")
    TW: float = parameter(_APPENDIX["TW"], unit="s", **WATER_STARTING_TIME,
                          description="water time constant")
    At: float = parameter(_APPENDIX["At"], unit="pu", **TURBINE_GAIN,
                          description="turbine gain, 1 / (g_FL - g_NL) on the machine base")
    Dturb: float = parameter(_APPENDIX["Dturb"], unit="pu", **DAMPING,
                             description="turbine damping")
    qNL: float = parameter(_APPENDIX["qNL"], unit="pu", ge=0, lt=1,
                           description="no-load flow")
    Pm_0: float = parameter(_APPENDIX["Pm_0"], unit="pu",
                            description="mechanical power at initialisation (machine base)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "HygovParameters":
        return cls(**_plant_values(sheet))

    def check_consistency(self) -> None:
        check_gate_limits(self, self.Pm_0 / self.At + self.qNL,
                          f"the gate that Pm_0 = {self.Pm_0} pu needs")


class Hygov(Model):
    """PSS/E HYGOV: filtered PI governor with droop, servo, and the Fig. 2 turbine."""

    Parameters = HygovParameters
    figure = "PSS/E HYGOV: Fig. 2 turbine with a Fig. 13-type governor in PI form"
    inputs = (
        Port("speed", "pu", "rotor speed (1 = rated)", start=1.0, plausible=PLAUSIBLE_SPEED),
        Port("load_ref_change", "pu", "change of the load reference Pref", start=0.0),
    )
    outputs = TURBINE_OUTPUTS + (Port("gate", "pu", "gate opening"), GOVERNOR_FLAG_PORT)
    limit_flags = GOVERNOR_FLAGS
    states = (
        State("filter", "pu", "filtered governor error"),
        State("desired_gate", "pu", "desired gate c (PI output)"),
        State("gate_position", "pu", "gate opening g"),
        State("q_penstock", "pu", "penstock flow"),
    )
    setpoints = (State("Pref", "pu", "load reference holding Pm_0 at rated speed"),)
    feedthrough = {"mech_power": ("speed",), "flow": (), "head": (), "gate": (),
                   "limit_flag": ("speed", "load_ref_change")}
    switches = ("desired gate rate demanded by the PI at the velocity limit VELM",
                "desired gate rate demanded by the PI at the velocity limit -VELM",
                "desired gate rate demanded by the PI reversing while the desired gate is on a "
                "limit (it leaves the limit)",
                "desired gate at GMAX", "desired gate at GMIN",
                "gate at the turbine's closed-gate guard 1e-6")
    native = "hygov"
    symbols = {"w": ("speed",), "dL": ("load_ref_change",), "x_f": ("filter",),
               "c": ("desired_gate",), "g": ("gate_position", "gate"),
               "q": ("q_penstock", "flow"), "h": ("head",), "Pm": ("mech_power",),
               "P_ref": ("Pref",)}
    equations = (
        Equation("dw = w - 1", "speed deviation"),
        Equation("Tf*der(x_f) = (P_ref + dL - dw - R*c) - x_f", "HYGOV: filter"),
        Equation("v_c = clip((x_f + Tr*der(x_f))/(r*Tr), -VELM, VELM)",
                 "HYGOV: PI (1 + Tr s)/(r Tr s), its rate limited to VELM"),
        Equation("der(c) = 0 if c >= GMAX and v_c > 0 or c <= GMIN and v_c < 0 else v_c",
                 "HYGOV: desired gate within [GMIN, GMAX], without wind-up"),
        Equation("GMIN <= c <= GMAX", "HYGOV: gate limits on the desired gate"),
        Equation("Tg*der(g) = c - g", "HYGOV: servo"),
        Equation("TW*der(q) = 1 - h", "eq. 2 without friction (Fig. 2)"),
        Equation("h = (q/max(g, 1e-6))**2", "eq. 4"),
        Equation("Pm = At*h*(q - qNL) - Dturb*g*dw", "eq. 5 with PSS/E's At"),
        Equation("g_0 = Pm_0/At + qNL", "at initialisation: h = 1, q = g"),
        Equation("P_ref = R*g_0 + dw - dL", "at initialisation: holds Pm_0"),
        Equation("limit_flag = 16 if c >= GMAX and (x_f + Tr*der(x_f))/(r*Tr) > 0 or c <= GMIN "
                 "and (x_f + Tr*der(x_f))/(r*Tr) < 0 else 0", "limits passed (not in the paper)"),
    )
    terms = {"error": "P_ref + dL - dw - R c", "R_c": "permanent droop feedback, R c",
             "h_a": "head accelerating the water column, 1 - h"}
    diagram = Diagram((
        function("w - 1", "speed", "dw", "speed deviation"),
        summing("+load_ref_change -dw -R_c", "error", bias="P_ref", caption="governor error"),
        transfer("1/(1 + Tf*s)", "error", "filter", "filter"),
        transfer("(1 + Tr*s)/(r*Tr*s)", "filter", "desired_gate", "PI, rate within ±VELM",
                 low="GMIN", high="GMAX"),
        transfer("R", "desired_gate", "R_c", "permanent droop"),
        transfer("1/(1 + Tg*s)", "desired_gate", "gate_position", "servo"),
        summing("-head", "h_a", bias="1", caption="net head"),
        transfer("1/(TW*s)", "h_a", "q_penstock", "water column (eq. 2)"),
        function("(q/max(g, 1e-6))**2", "q_penstock gate_position", "head", "turbine (eq. 4)"),
        function("At*h*(q - qNL) - Dturb*g*dw", "head q_penstock gate_position dw", "mech_power",
                 "power (eq. 5)"),
        function("", "desired_gate filter speed load_ref_change", "limit_flag", "limit flag"),
    ), outputs_from={"flow": "q_penstock", "gate": "gate_position"})

    def initialize(self, u):
        p = self.p
        gate = p.Pm_0 / p.At + p.qNL  # steady state: h = 1, q = g
        speed, load_ref_change = u
        if abs(speed - 1.0) > 1e-12 and p.R == 0.0:
            raise ParameterError("HYGOV: with R = 0 the initial speed must be 1 pu")
        self.Pref = p.R * gate + (speed - 1.0) - load_ref_change
        return (0.0, gate, gate, gate)

    def _demand(self, filtered, desired, u):
        """Filter rate and the PI's demanded rate of the desired gate, before its limits."""
        p = self.p
        error = self.Pref + u[1] - (u[0] - 1.0) - p.R * desired
        d_filter = (error - filtered) / p.Tf
        return d_filter, (filtered + p.Tr * d_filter) / (p.r * p.Tr)

    def _governor_rates(self, filtered, desired, gate, u):
        p = self.p
        d_filter, rate = self._demand(filtered, desired, u)
        rate = p.VELM if rate > p.VELM else -p.VELM if rate < -p.VELM else rate
        if (desired >= p.GMAX and rate > 0.0) or (desired <= p.GMIN and rate < 0.0):
            rate = 0.0
        return (d_filter, rate, (desired - gate) / p.Tg)

    def derivatives(self, x, u):
        filtered, desired, gate, q = x
        g = max(gate, 1e-6)
        return (*self._governor_rates(filtered, desired, gate, u),
                (1.0 - (q / g) ** 2) / self.p.TW)

    def limit(self, x, u):
        p = self.p
        return (x[0], min(max(x[1], p.GMIN), p.GMAX), x[2], x[3])

    def event_indicators(self, x, u):
        filtered, desired, gate, _ = x
        p = self.p
        rate = self._demand(filtered, desired, u)[1]
        return (rate - p.VELM, rate + p.VELM, reversal_on_limit(rate, desired, p.GMIN, p.GMAX),
                desired - p.GMAX, desired - p.GMIN, gate - 1e-6)

    def advance(self, x, u, h):
        """The governor states by RK4 (they do not depend on the flow), the flow by the exact
        Riccati solution of the turbine with the gate held at each sub-step's midpoint value,
        as the Fig. 2 turbine does: stable however far the gate closes."""
        p = self.p
        n = max(1, math.ceil(h / (0.5 * min(p.Tf, p.Tg)) - 1e-9))
        dt = h / n
        governor = lambda y: self._governor_rates(*y, u)  # noqa: E731
        y, q = tuple(x[:3]), x[3]
        for _ in range(n):
            k1 = governor(y)
            k2 = governor(tuple(a + 0.5 * dt * b for a, b in zip(y, k1)))
            k3 = governor(tuple(a + 0.5 * dt * b for a, b in zip(y, k2)))
            k4 = governor(tuple(a + dt * b for a, b in zip(y, k3)))
            new = tuple(a + dt / 6.0 * (b + 2.0 * (c + d) + e)
                        for a, b, c, d, e in zip(y, k1, k2, k3, k4))
            new = (new[0], min(max(new[1], p.GMIN), p.GMAX), new[2])
            g = max(0.5 * (y[2] + new[2]), 1e-6)
            s = 1.0 / g  # Riccati: TW dq/dt = 1 - (q/g)^2, u = q/g
            t = math.tanh(s * dt / p.TW)
            u0 = s * q
            q = (u0 + t) / (1.0 + u0 * t) / s
            y = new
        return (*y, q)

    def output(self, x, u):
        filtered, desired, gate, q = x
        p = self.p
        head = (q / max(gate, 1e-6)) ** 2
        power = p.At * head * (q - p.qNL) - p.Dturb * gate * (u[0] - 1.0)
        push = self._demand(filtered, desired, u)[1]
        return (power, q, head, gate, demand_flag(desired, push, p.GMIN, p.GMAX))
