"""IEEEG2: PSS/E's "IEEE type 2 speed-governing model" (CGMES GovHydroIEEE0), a linear hydro
governor-turbine with PSS/E's parameters and meaning.

PSS/E's CONs, in its order: K, T1, T2, T3, PMAX, PMIN, T4 (all on the machine MVA base)::

    governor   y = K (1 + s T2) / ((1 + s T1)(1 + s T3)) dw        (dw = speed - 1)
    limit      G = clamp(Pref + dL - y, PMIN, PMAX)
    turbine    Pm = (1 - s T4) / (1 + s T4/2) G

K is the reciprocal of the permanent droop, the lead-lag (1 + s T2)/(1 + s T1) its transient
gain reduction, T3 the gate actuator, T4 the water starting time of the ideal lossless
turbine's water column (eq. 8). It is computed as three lags::

    T1 dx_1/dt = K dw - x_1,         y_1 = x_1 + T2 dx_1/dt       (lead-lag)
    T3 dy/dt = y_1 - y                                            (actuator)
    (T4/2) dx_w/dt = 3 G - x_w,      Pm = x_w - 2 G               (water column)

**The limit is a plain clamp on a signal.** PMAX and PMIN (gate or power, the same per unit in a
linear turbine) clamp the demand; no state is limited, so nothing winds up or is held: the
governor's states keep following the speed and the gate leaves its limit as soon as the demand
does. The water column follows the clamped G, so the clamp's switching is an event indicator
of the Model Exchange FMU. ``limit_flag`` reports a demand beyond PMIN or PMAX.

**Where the tools differ.** OpenIPSL (``PSSE/TG/IEEEG2``), Dynawo (``Standard/Steam/IEEEG2``,
the same chain with the lag first) and OPAL-RT's ePHASORsim IEEEG2 (one second-order block)
give the same equations and CON order. PowerWorld documents T2 and T3 with a steam turbine's
words (a copy-paste slip; the roles are the ones above), raises T3 and T4 to the
integration step when they are smaller, and widens PMAX or PMIN to the initial power when it
lies outside them. Here a zero T1, T3 or T4 is refused (each divides: give a small value for
no lag), and so is an initial power outside [PMIN, PMAX]: a widened limit is a different
record. OpenIPSL's CGMES ``GovHydroIEEE0`` writes the water column as (1 + s T4)/(1 + s T4/2),
a sign slip its PSS/E IEEEG2 has not. IEEEG2 has no head, flow or speed damping: its outputs
are the power, the gate and the limit flag.

**Defaults.** The Appendix plant, as for every model here. Fig. 13's governor without its pilot
lag Tp and its rate limits is exactly IEEEG2's governor: from
``Tg s G = -dw - Rp G - Rt TR s/(1 + TR s) G``, ``G/dw = -(1 + TR s)/(Rp (1 + T1 s)(1 + T3 s))``
with ``T1 T3 = Tg TR/Rp`` and ``T1 + T3 = (Tg + (Rp + Rt) TR)/Rp``, so T2 = TR, T1 and T3 the
two roots (89.1 s and 0.90 s). IEEEG2's gate is in power units, so the gate is turned into
power with PSS/E's HYGOV line ``Pm = At (G - qNL)``: K = At/Rp, PMAX = At (GMAX - qNL),
PMIN = max(0, At (GMIN - qNL)) (no power below 0), ``Pm_0`` the plant's rated power on its MVA
base and T4 its penstock's Tw. (OpenIPSL's defaults are a typical record instead: K = 20,
T1 = 50 s, T2 = 5 s, T3 = 1 s, PMAX = 1.043, PMIN = 0.09, T4 = 1.5 s.) ``Pm_0`` is the power
the unit carries at initialisation (PSS/E takes it from the power flow); Pref is set to hold it
at the initial speed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import Parameters, parameter
from ...plant import PlantDataSheet, appendix_plant, per_unit
from ..base import PLAUSIBLE_SPEED, Model, Port, State
from ..governors.mechanical import MechanicalHydraulicGovernorParameters
from ..limits import DEMAND_BEYOND, limit_flag_port
from ..ranges import (COMPENSATOR_TIME, GAIN, GATE_LIMIT, GATE_MAXIMUM, LEAD_TIME, SERVO_TIME,
                     WATER_STARTING_TIME)
from ..schematic import Diagram, Equation, function, limiter, summing, transfer


def _plant_values(sheet: PlantDataSheet) -> dict[str, float]:
    """IEEEG2 constants of a plant: its Fig. 13 governor without the pilot lag and the rate
    limits, its gate turned into power by PSS/E's At and qNL (as HYGOV's), its penstock."""
    pu = per_unit(sheet)
    g = MechanicalHydraulicGovernorParameters.from_plant(sheet)
    at = (sheet.turbine.rated_power / sheet.generator.rated_mva) / (pu.gate_rated - pu.q_nl)
    total = (g.Tg + (g.Rp + g.Rt) * g.TR) / g.Rp  # T1 + T3
    product = g.Tg * g.TR / g.Rp  # T1 T3
    root = math.sqrt(total * total - 4.0 * product)
    return {"K": at / g.Rp, "T1": 0.5 * (total + root), "T2": g.TR,
            "T3": product / (0.5 * (total + root)), "PMAX": at * (g.GMAX - pu.q_nl),
            "PMIN": max(0.0, at * (g.GMIN - pu.q_nl)), "T4": pu.penstock.Tw,
            "Pm_0": at * (pu.gate_rated - pu.q_nl)}


_APPENDIX = _plant_values(appendix_plant())



CLAMP_FLAGS = {DEMAND_BEYOND: "the demand is beyond PMIN or PMAX (the gate is clamped there; "
                              "no state is held, so it leaves the limit with the demand)"}
"""IEEEG2's one limit: a plain clamp, not the governors' limit held without wind-up."""

@dataclass(frozen=True)
class Ieeeg2Parameters(Parameters):
    """PSS/E IEEEG2 CONs (and the initial power); defaults: the Appendix plant."""

    label = "IEEEG2"
    K: float = parameter(_APPENDIX["K"], unit="pu", **GAIN,
                         description="governor gain, 1/R (reciprocal of the permanent droop)")
    T1: float = parameter(_APPENDIX["T1"], unit="s", **COMPENSATOR_TIME,
                          description="governor lag time constant")
    T2: float = parameter(_APPENDIX["T2"], unit="s", **LEAD_TIME,
                          description="governor lead time constant")
    T3: float = parameter(_APPENDIX["T3"], unit="s", **SERVO_TIME,
                          description="gate actuator time constant")
    PMAX: float = parameter(_APPENDIX["PMAX"], unit="pu", **GATE_MAXIMUM,
                            description="maximum gate (power) limit, machine base")
    PMIN: float = parameter(_APPENDIX["PMIN"], unit="pu", **GATE_LIMIT,
                            description="minimum gate (power) limit, machine base")
    T4: float = parameter(_APPENDIX["T4"], unit="s", **WATER_STARTING_TIME,
                          description="water starting time")
    Pm_0: float = parameter(_APPENDIX["Pm_0"], unit="pu",
                            description="mechanical power at initialisation (machine base)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "Ieeeg2Parameters":
        return cls(**_plant_values(sheet))

    def check_consistency(self) -> None:
        if not self.PMIN < self.PMAX:
            self.fail(f"PMIN = {self.PMIN} pu must be below PMAX = {self.PMAX} pu")
        if not self.PMIN <= self.Pm_0 <= self.PMAX:
            self.fail(f"Pm_0 = {self.Pm_0} pu must lie within [PMIN, PMAX] = "
                      f"[{self.PMIN}, {self.PMAX}] pu")


class Ieeeg2(Model):
    """PSS/E IEEEG2: lead-lag governor with droop K, actuator, clamp and ideal water column."""

    Parameters = Ieeeg2Parameters
    figure = "PSS/E IEEEG2 (IEEE type 2 speed governor); the water column of eq. 8"
    inputs = (
        Port("speed", "pu", "rotor speed (1 = rated)", start=1.0, plausible=PLAUSIBLE_SPEED),
        Port("load_ref_change", "pu", "change of the load reference Pref", start=0.0),
    )
    outputs = (Port("mech_power", "pu", "mechanical power (machine base)"),
               Port("gate", "pu", "gate G (the clamped demand)"), limit_flag_port(CLAMP_FLAGS))
    limit_flags = CLAMP_FLAGS
    states = (
        State("lead_lag", "pu", "lag state of the lead-lag K (1 + s T2)/(1 + s T1)"),
        State("actuator", "pu", "governor output y (gate actuator lag T3)"),
        State("water", "pu", "water column state (3 G at rest)"),
    )
    setpoints = (State("Pref", "pu", "load reference holding Pm_0 at the initial speed"),)
    feedthrough = {"mech_power": ("load_ref_change",), "gate": ("load_ref_change",),
                   "limit_flag": ("load_ref_change",)}
    switches = ("gate demand at PMAX", "gate demand at PMIN")
    native = "ieeeg2"
    symbols = {"w": ("speed",), "dL": ("load_ref_change",), "x_1": ("lead_lag",),
               "y": ("actuator",), "x_w": ("water",), "G": ("gate",), "Pm": ("mech_power",),
               "P_ref": ("Pref",)}
    equations = (
        Equation("dw = w - 1", "speed deviation"),
        Equation("T1*der(x_1) = K*dw - x_1", "IEEEG2: lead-lag K (1 + s T2)/(1 + s T1), its lag"),
        Equation("y_1 = x_1 + T2*der(x_1)", "IEEEG2: lead-lag, its output"),
        Equation("T3*der(y) = y_1 - y", "IEEEG2: gate actuator"),
        Equation("G_d = P_ref + dL - y", "IEEEG2: gate demand"),
        Equation("G = min(max(G_d, PMIN), PMAX)", "IEEEG2: plain clamp, no state limited"),
        Equation("(T4/2)*der(x_w) = 3*G - x_w", "IEEEG2: water column (1 - s T4)/(1 + s T4/2)"),
        Equation("Pm = x_w - 2*G", "IEEEG2: water column, its output (eq. 8)"),
        Equation("P_ref = Pm_0 + K*dw - dL", "at initialisation: holds Pm_0"),
        Equation("limit_flag = 16 if G_d > PMAX or G_d < PMIN else 0",
                 "limits passed (not in PSS/E)"),
    )
    diagram = Diagram((
        function("w - 1", "speed", "dw", "speed deviation"),
        transfer("K*(1 + T2*s)/(1 + T1*s)", "dw", "y_1", "lead-lag"),
        transfer("1/(1 + T3*s)", "y_1", "actuator", "gate actuator"),
        summing("+load_ref_change -actuator", "G_d", bias="P_ref", caption="gate demand"),
        limiter("PMIN", "PMAX", "G_d", "gate", "gate limits"),
        transfer("(1 - T4*s)/(1 + T4/2*s)", "gate", "mech_power", "water column (eq. 8)"),
        function("", "G_d", "limit_flag", "limit flag"),
    ))

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        self._max_step = 0.5 * min(p.T1, p.T3, 0.5 * p.T4)

    def initialize(self, u):
        p = self.p
        speed, load_ref_change = u
        lead_lag = p.K * (speed - 1.0)
        self.Pref = p.Pm_0 + lead_lag - load_ref_change
        return (lead_lag, lead_lag, 3.0 * p.Pm_0)

    def _demand(self, x, u):
        return self.Pref + u[1] - x[1]

    def _gate(self, demand):
        p = self.p
        return min(max(demand, p.PMIN), p.PMAX)

    def derivatives(self, x, u):
        p = self.p
        d_lead_lag = (p.K * (u[0] - 1.0) - x[0]) / p.T1
        governor = x[0] + p.T2 * d_lead_lag
        gate = self._gate(self._demand(x, u))
        return (d_lead_lag, (governor - x[1]) / p.T3, (3.0 * gate - x[2]) / (0.5 * p.T4))

    def event_indicators(self, x, u):
        demand = self._demand(x, u)
        return (demand - self.p.PMAX, demand - self.p.PMIN)

    def max_step(self, u):
        return self._max_step

    def output(self, x, u):
        p = self.p
        demand = self._demand(x, u)
        gate = self._gate(demand)
        flag = DEMAND_BEYOND if demand > p.PMAX or demand < p.PMIN else 0.0
        return (x[2] - 2.0 * gate, gate, flag)
