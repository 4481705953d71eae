"""WEHGOV: PSS/E's "Woodward electric hydro governor" (CGMES GovHydroWEH), governor and
turbine with PSS/E's parameters and meaning.

PSS/E's record is ``IBUS 'WEHGOV' ID M CON(J) ... CON(J+48)``: the ICON M (feedback selector)
and 49 CONs, 19 scalars in the order R_PERM_GATE, R_PERM_PE, TPE, KP, KI, KD, TD, TP, TDV, TG,
GTMXOP, GTMXCL, GMAX, GMIN, DTURB, TW, DB, DPV, DICN, then the two tables: 5 points of the
steady-state flow against the gate (GATE1..5, FLOWG1..5) and 10 points of the steady-state
mechanical power against the flow (FLOWP1..10, PMECH1..10). The order of the table CONs in a
record is not public: hydrofmu's .dyr reader takes them interleaved, GATE1, FLOWG1, ...,
GATE5, FLOWG5, FLOWP1, PMECH1, ..., FLOWP10, PMECH10, as OPAL-RT declares them (PowerWorld
lists them blocked; see :mod:`hydrofmu.exchange.dyr`). All powers on the machine base::

    feedback   M = 0: F = R_PERM_PE Pe/(1 + s TPE) + R_PERM_GATE G     (gate or power)
               M = 1: F = R_PERM_GATE y_pid                            (PID output)
    error      e = Pref + dL - dw - F                                  (dw = speed - 1)
    dead band  e_d = e - DB above DB, e + DB below -DB, 0 between
    PID        y_pid = KP e_d + KD s/(1 + s TD) e_d + I,  dI/dt = KI e_d,
               I held in [GMIN - DICN, GMAX + DICN]
    pilot      TP dx_p/dt = y_pid - x_p,  x_p held in [GMIN - DPV, GMAX + DPV]
    valve      TDV dx_dv/dt = x_p - G - x_dv,  x_dv held in [GTMXCL TG, GTMXOP TG]
    gate       dG/dt = x_dv / TG,  G held in [GMIN, GMAX]
    turbine    q_ss = FLOWG(G),  h = (q / q_ss)^2,  TW dq/dt = 1 - h
               Pm = PMECH(q) h - DTURB dw G

Every limit is non-windup: the state stops on it and leaves it as soon as its input turns back.
The distribution valve's limits are the gate's velocity limits times TG, so the gate moves no
faster than GTMXOP and GTMXCL (pu/s, GTMXCL negative); DPV and DICN let the pilot valve and
the integrator run that far beyond the gate limits. With M = 1 the PID output is fed back
through the dead band and the PID's proportional and derivative paths at the same instant
(an algebraic loop); it is solved exactly: ``e_d = deadband(e_0)/(1 + R_PERM_GATE (KP +
KD/TD))`` with ``e_0`` the error at e_d = 0. ``limit_flag`` reports the PID output, the gate
the governor demands, beyond GMIN or GMAX. In co-simulation the governor is integrated by RK4
in sub-steps of at most half the shortest of TPE, TD, TP, TDV and TG/(1 + (KP + KD/TD)
R_PERM_GATE), the water column exactly (a Riccati equation) with the gate's flow held at each
sub-step's midpoint; a limit met inside a sub-step costs that sub-step's accuracy (at a 10 ms
step some 1e-4 pu against the model-exchange solution, which locates the limits as events).

**The tables.** FLOWG(G) and PMECH(q) interpolate linearly between the points; beyond the
first and last points they extend the end segments (as the inverse formulas of OpenIPSL and
Modelica's tables do). The gate points (GATE1 < ... < GATE5) and the flow points (FLOWP1 <
... < FLOWP10) must rise, the flows FLOWG and the powers PMECH must not fall: a point out of
order is refused, naming the CON. The flow at the gate is guarded at 1e-6 against a table
that gives no flow (the head would be infinite); the kinks of the tables are continuous and
no switch of the equations.

**Initialisation.** ``Pm_0`` is the power the unit carries (PSS/E takes it from the power
flow): the flow is PMECH's inverse at Pm_0 (on the first rising segment, so a no-load flat
part PMECH1 = PMECH2 = 0 gives the no-load flow for Pm_0 = 0), the gate FLOWG's inverse at
that flow, with the head 1; Pm_0 must lie within [PMECH1, PMECH10] and the gate within [GMIN,
GMAX]. The integrator and pilot valve sit at that gate, the distribution valve at 0, the
power transducer at the input elec_power, and Pref holds it all: ``Pref = R_PERM_GATE G_0 +
R_PERM_PE Pe_0 + dw - dL`` for M = 0, ``R_PERM_GATE G_0 + dw - dL`` for M = 1.

**Where the tools differ.** OpenIPSL (``PSSE/TG/WEHGOV``) and OPAL-RT's ePHASORsim WEHGOV
give this structure block for block, the dead band on the whole error after the droop
feedbacks (CGMES and PowerWorld call DB the speed dead band). OpenIPSL uses only 2 of the 5
flow-gate points and 6 of the 10 power points, and sets Pref = R_PERM_PE Pe_0 whatever M
(right only for power feedback); here all 15 points are used and Pref is OPAL-RT's, which
holds the initial state in the three feedback modes. OPAL-RT notes that only three
combinations are meaningful: power feedback (M = 0, R_PERM_GATE = 0, R_PERM_PE = droop), gate
feedback (M = 0, R_PERM_GATE = droop, R_PERM_PE = 0) and PID-output feedback (M = 1,
R_PERM_GATE = droop); the others are accepted as the diagram computes them. PowerWorld's
description of M (0 electrical power, 1 gate position) is PIDGOV's; CGMES's and OPAL-RT's (M
= 1 the PID output) is followed. PSS/E scales Pe by SBASE/MBASE: the input elec_power is on the
machine base already.

**Defaults.** The Appendix plant, as for every model here, with gate feedback (M = 0,
R_PERM_GATE its permanent droop, R_PERM_PE = 0). Its turbine (Fig. 2, h = (q/G)^2 and PSS/E
HYGOV's Pm = At h (q - qNL)) is exactly a WEHGOV turbine with the identity flow-gate table
(FLOWG = GATE, five points evenly over [GMIN, GMAX]) and a straight power table
PMECH = At (FLOWP - qNL), ten points evenly from the no-load flow qNL to the flow at GMAX;
Pm_0 the rated power. The governor is the PID governor of Fig. 15 for the same plant: KP and
KI ref. 11's PI tuning, no derivative (KD = 0, TD = 0.05 s), TP the plant's pilot Tp, TG its
servo Tg (the distribution valve with TDV = 0 is Fig. 13's rate-limited servo), GTMXOP and
GTMXCL its rate limits, TDV = 0.1 s Fig. 15's additional servo lag. Typed-in values where the
plant has none: TPE = 0.05 s (a transducer lag, unused with gate feedback), DB = 0 (no dead
band), DPV = DICN = 0 (pilot and integrator held at the gate limits; with DPV = 0 the gate
approaches GMAX as the distribution valve closes on the pilot held there, and reaches it only
with DPV > 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import Parameters, parameter
from ...plant import PlantDataSheet, appendix_plant
from ..base import PLAUSIBLE_SPEED, Model, Port, State
from ..governors.mechanical import MechanicalHydraulicGovernorParameters, check_gate_limits
from .hygov import HygovParameters
from ..limits import DEMAND_BEYOND, limit_flag_port, reversal_on_limit
from ..governors.pid import PIDGovernorParameters
from ..ranges import (CLOSING_RATE, DAMPING, DROOP, GAIN, GATE_LIMIT, GATE_MAXIMUM,
                     OPENING_RATE, SERVO_TIME, WATER_STARTING_TIME)
from ..schematic import Diagram, Equation, function, summing, transfer
from ..conduits.turbine import TURBINE_OUTPUTS

GATE_POINTS = 5
"""points of the flow-gate table (GATE1..5, FLOWG1..5)"""
POWER_POINTS = 10
"""points of the power-flow table (FLOWP1..10, PMECH1..10)"""
FLOW_GUARD = 1e-6
"""pu: the least steady-state flow the head divides by"""

GATES = tuple(f"GATE{i}" for i in range(1, GATE_POINTS + 1))
FLOWGS = tuple(f"FLOWG{i}" for i in range(1, GATE_POINTS + 1))
FLOWPS = tuple(f"FLOWP{i}" for i in range(1, POWER_POINTS + 1))
PMECHS = tuple(f"PMECH{i}" for i in range(1, POWER_POINTS + 1))

TABLE_VALUE = {"ge": 0.0, "le": 2.0}
"""pu: a gate or flow point of the tables (1 is the full gate, the flow at full gate and head
1; some units go beyond)."""
TABLE_POWER = {"ge": -1.0, "le": 5.0}
"""pu on the machine base: a power point (below 0 for a turbine driven at small flows)."""
DEAD_BAND = {"ge": 0.0, "le": 0.5}
"""pu: WEHGOV's dead band on the governor error (a few hundredths at most in practice)."""


def _plant_values(sheet: PlantDataSheet) -> dict[str, float]:
    """WEHGOV constants of a plant: the Fig. 2 turbine as tables, the Fig. 15 PID governor."""
    fig13 = MechanicalHydraulicGovernorParameters.from_plant(sheet)
    pid = PIDGovernorParameters.from_plant(sheet)
    hygov = HygovParameters.from_plant(sheet)
    values = {"R_PERM_GATE": fig13.Rp, "R_PERM_PE": 0.0, "TPE": 0.05, "KP": pid.KP,
              "KI": pid.KI, "KD": pid.KD, "TD": pid.Td, "TP": fig13.Tp, "TDV": pid.Ta,
              "TG": fig13.Tg, "GTMXOP": fig13.MXGTOR, "GTMXCL": fig13.MXGTCR,
              "GMAX": fig13.GMAX, "GMIN": fig13.GMIN, "DTURB": hygov.Dturb, "TW": hygov.TW,
              "DB": 0.0, "DPV": 0.0, "DICN": 0.0}
    for i in range(GATE_POINTS):
        gate = fig13.GMIN + (fig13.GMAX - fig13.GMIN) * i / (GATE_POINTS - 1)
        values[GATES[i]] = values[FLOWGS[i]] = gate  # Fig. 2: q = G at head 1
    for i in range(POWER_POINTS):
        flow = hygov.qNL + (fig13.GMAX - hygov.qNL) * i / (POWER_POINTS - 1)
        values[FLOWPS[i]] = flow
        values[PMECHS[i]] = hygov.At * (flow - hygov.qNL)
    return {**values, "M": 0.0, "Pm_0": hygov.Pm_0}


_APPENDIX = _plant_values(appendix_plant())


def _con(name: str, unit: str, valid: dict, description: str):
    """A parameter defaulting to the Appendix plant's value."""
    return parameter(_APPENDIX[name], unit=unit, **valid, description=description)


def interpolate(x: float, xs, ys) -> float:
    """The table (xs rising) at x: linear between its points, the end segments extended."""
    i = 0
    while i < len(xs) - 2 and x >= xs[i + 1]:
        i += 1
    return ys[i] + (ys[i + 1] - ys[i]) * (x - xs[i]) / (xs[i + 1] - xs[i])


def inverse(y: float, xs, ys) -> float | None:
    """The x at which the table (ys not falling) reaches y on its first rising segment; None
    outside [ys[0], ys[-1]]."""
    for i in range(len(xs) - 1):
        if ys[i + 1] > ys[i] and ys[i] <= y <= ys[i + 1]:
            return xs[i] + (xs[i + 1] - xs[i]) * (y - ys[i]) / (ys[i + 1] - ys[i])
    return None


@dataclass(frozen=True)
class WehgovParameters(Parameters):
    """PSS/E WEHGOV ICON M and CONs in PSS/E's order (the tables interleaved, as OPAL-RT
    declares them), and the initial power; defaults: the Appendix plant."""

    label = "WEHGOV"
    M: float = parameter(0.0, unit="1",
                         description="ICON M, the feedback: R_PERM_GATE on the gate and R_PERM_PE "
                                     "on the electrical power (0), R_PERM_GATE on the PID output "
                                     "(1)",
                         choices={0: "gate and power feedback", 1: "PID output feedback"})
    R_PERM_GATE: float = _con("R_PERM_GATE", "pu", DROOP,
                              "permanent droop on the gate (M = 0) or the PID output (M = 1)")
    R_PERM_PE: float = _con("R_PERM_PE", "pu", DROOP,
                            "permanent droop on the electrical power (M = 0)")
    TPE: float = _con("TPE", "s", SERVO_TIME, "electrical power transducer time constant")
    KP: float = _con("KP", "pu", GAIN, "proportional gain")
    KI: float = _con("KI", "1/s", GAIN, "integral gain")
    KD: float = _con("KD", "s", GAIN, "derivative gain")
    TD: float = _con("TD", "s", SERVO_TIME, "derivative time constant")
    TP: float = _con("TP", "s", SERVO_TIME, "pilot valve time constant")
    TDV: float = _con("TDV", "s", SERVO_TIME, "distribution valve time constant")
    TG: float = _con("TG", "s", SERVO_TIME,
                     "gate servo time constant (gate velocity = distribution valve / TG)")
    GTMXOP: float = _con("GTMXOP", "pu/s", OPENING_RATE, "maximum gate opening velocity")
    GTMXCL: float = _con("GTMXCL", "pu/s", CLOSING_RATE, "maximum gate closing velocity (negative)")
    GMAX: float = _con("GMAX", "pu", GATE_MAXIMUM, "maximum gate position")
    GMIN: float = _con("GMIN", "pu", GATE_LIMIT, "minimum gate position")
    DTURB: float = _con("DTURB", "pu", DAMPING, "turbine damping")
    TW: float = _con("TW", "s", WATER_STARTING_TIME, "water inertia time constant")
    DB: float = _con("DB", "pu", DEAD_BAND,
                     "dead band on the governor error (PSS/E's speed dead band)")
    DPV: float = _con("DPV", "pu", GATE_LIMIT,
                      "how far the pilot valve may run beyond the gate limits")
    DICN: float = _con("DICN", "pu", GATE_LIMIT,
                       "how far the integrator may run beyond the gate limits")
    GATE1: float = _con("GATE1", "pu", TABLE_VALUE, "flow-gate table: gate 1")
    FLOWG1: float = _con("FLOWG1", "pu", TABLE_VALUE,
                         "flow-gate table: steady-state flow at GATE1")
    GATE2: float = _con("GATE2", "pu", TABLE_VALUE, "flow-gate table: gate 2")
    FLOWG2: float = _con("FLOWG2", "pu", TABLE_VALUE,
                         "flow-gate table: steady-state flow at GATE2")
    GATE3: float = _con("GATE3", "pu", TABLE_VALUE, "flow-gate table: gate 3")
    FLOWG3: float = _con("FLOWG3", "pu", TABLE_VALUE,
                         "flow-gate table: steady-state flow at GATE3")
    GATE4: float = _con("GATE4", "pu", TABLE_VALUE, "flow-gate table: gate 4")
    FLOWG4: float = _con("FLOWG4", "pu", TABLE_VALUE,
                         "flow-gate table: steady-state flow at GATE4")
    GATE5: float = _con("GATE5", "pu", TABLE_VALUE, "flow-gate table: gate 5")
    FLOWG5: float = _con("FLOWG5", "pu", TABLE_VALUE,
                         "flow-gate table: steady-state flow at GATE5")
    FLOWP1: float = _con("FLOWP1", "pu", TABLE_VALUE, "power table: flow 1")
    PMECH1: float = _con("PMECH1", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP1 (machine base)")
    FLOWP2: float = _con("FLOWP2", "pu", TABLE_VALUE, "power table: flow 2")
    PMECH2: float = _con("PMECH2", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP2 (machine base)")
    FLOWP3: float = _con("FLOWP3", "pu", TABLE_VALUE, "power table: flow 3")
    PMECH3: float = _con("PMECH3", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP3 (machine base)")
    FLOWP4: float = _con("FLOWP4", "pu", TABLE_VALUE, "power table: flow 4")
    PMECH4: float = _con("PMECH4", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP4 (machine base)")
    FLOWP5: float = _con("FLOWP5", "pu", TABLE_VALUE, "power table: flow 5")
    PMECH5: float = _con("PMECH5", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP5 (machine base)")
    FLOWP6: float = _con("FLOWP6", "pu", TABLE_VALUE, "power table: flow 6")
    PMECH6: float = _con("PMECH6", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP6 (machine base)")
    FLOWP7: float = _con("FLOWP7", "pu", TABLE_VALUE, "power table: flow 7")
    PMECH7: float = _con("PMECH7", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP7 (machine base)")
    FLOWP8: float = _con("FLOWP8", "pu", TABLE_VALUE, "power table: flow 8")
    PMECH8: float = _con("PMECH8", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP8 (machine base)")
    FLOWP9: float = _con("FLOWP9", "pu", TABLE_VALUE, "power table: flow 9")
    PMECH9: float = _con("PMECH9", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP9 (machine base)")
    FLOWP10: float = _con("FLOWP10", "pu", TABLE_VALUE, "power table: flow 10")
    PMECH10: float = _con("PMECH10", "pu", TABLE_POWER,
                         "power table: steady-state power at FLOWP10 (machine base)")
    Pm_0: float = _con("Pm_0", "pu", {}, "mechanical power at initialisation (machine base)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "WehgovParameters":
        return cls(**_plant_values(sheet))

    def gates(self) -> tuple[float, ...]:
        return tuple(getattr(self, n) for n in GATES)

    def gate_flows(self) -> tuple[float, ...]:
        return tuple(getattr(self, n) for n in FLOWGS)

    def flows(self) -> tuple[float, ...]:
        return tuple(getattr(self, n) for n in FLOWPS)

    def powers(self) -> tuple[float, ...]:
        return tuple(getattr(self, n) for n in PMECHS)

    def _check_order(self, names: tuple[str, ...], strict: bool, what: str) -> None:
        for before, after in zip(names, names[1:]):
            a, b = getattr(self, before), getattr(self, after)
            if not (b > a if strict else b >= a):
                self.fail(f"{after} = {b} pu must be {'above' if strict else 'at least'} "
                          f"{before} = {a} pu ({what})")

    def initial_flow(self) -> float | None:
        """The flow that gives Pm_0 at head 1 (PMECH's inverse), None outside the table."""
        return inverse(self.Pm_0, self.flows(), self.powers())

    def initial_gate(self) -> float | None:
        """The gate whose steady-state flow is the initial flow (FLOWG's inverse)."""
        flow = self.initial_flow()
        return None if flow is None else inverse(flow, self.gates(), self.gate_flows())

    def check_consistency(self) -> None:
        self._check_order(GATES, True, "the gate points of the flow-gate table rise")
        self._check_order(FLOWGS, False, "the flows of the flow-gate table do not fall")
        self._check_order(FLOWPS, True, "the flow points of the power table rise")
        self._check_order(PMECHS, False, "the powers of the power table do not fall")
        flow = self.initial_flow()
        if flow is None:
            self.fail(f"Pm_0 = {self.Pm_0} pu must lie within [PMECH1, PMECH10] = "
                      f"[{self.PMECH1}, {self.PMECH10}] pu")
        gate = self.initial_gate()
        if gate is None or flow <= 0.0:
            self.fail(f"the flow that Pm_0 = {self.Pm_0} pu needs, {flow:.6g} pu, must be "
                      f"positive and lie within [FLOWG1, FLOWG5] = [{self.FLOWG1}, "
                      f"{self.FLOWG5}] pu")
        check_gate_limits(self, gate, f"the gate that Pm_0 = {self.Pm_0} pu needs")


DEMAND_FLAGS = {DEMAND_BEYOND: "the PID demands a gate beyond GMIN or GMAX (the valves and the "
                              "gate hold their limits, without wind-up)"}
"""WEHGOV's one limit flag: its demand, the PID output, beyond the gate limits (with DPV = 0
the gate nears GMAX only as fast as the pilot valve held there lets it)."""


def _dead_band(e: float, band: float) -> float:
    """PSS/E's dead band: 0 within +-band, the excess beyond (no step)."""
    return e - band if e > band else e + band if e < -band else 0.0


def _held(x: float, rate: float, low: float, high: float) -> float:
    """A non-windup limit's rate: 0 on a limit while the rate pushes further out."""
    return 0.0 if (x >= high and rate > 0.0) or (x <= low and rate < 0.0) else rate


class Wehgov(Model):
    """PSS/E WEHGOV: PID with dead band and selectable droop, pilot and distribution valves,
    gate servo, and a water column with tabulated flow and power."""

    Parameters = WehgovParameters
    figure = "PSS/E WEHGOV (Woodward electric hydro governor): governor and turbine models"
    inputs = (
        Port("speed", "pu", "rotor speed (1 = rated)", start=1.0, plausible=PLAUSIBLE_SPEED),
        Port("load_ref_change", "pu", "change of the load reference Pref", start=0.0),
        Port("elec_power", "pu", "electrical power, machine base (for R_PERM_PE, M = 0)",
             start=_APPENDIX["Pm_0"]),
    )
    outputs = TURBINE_OUTPUTS + (Port("gate", "pu", "gate position"),
                                 limit_flag_port(DEMAND_FLAGS))
    limit_flags = DEMAND_FLAGS
    states = (
        State("power_transducer", "pu", "electrical power through the transducer lag TPE"),
        State("derivative_filter", "pu", "governor error (after the dead band) through the "
                                         "derivative's lag TD"),
        State("integral", "pu", "PID integrator"),
        State("pilot_valve", "pu", "pilot valve"),
        State("distribution_valve", "pu", "distribution valve (TG times the gate velocity)"),
        State("gate_position", "pu", "gate position G"),
        State("q_penstock", "pu", "turbine flow"),
    )
    setpoints = (State("Pref", "pu", "load reference holding Pm_0 at the initial speed"),)
    feedthrough = {"mech_power": ("speed",), "flow": (), "head": (), "gate": (),
                   "limit_flag": ("speed", "load_ref_change")}
    switches = ("governor error at the dead band's upper edge DB (with a dead band)",
                "governor error at the dead band's lower edge -DB (with a dead band)",
                "integrator at GMAX + DICN", "integrator at GMIN - DICN",
                "pilot valve's input reversing while it is on a limit (it leaves the limit)",
                "pilot valve at GMAX + DPV", "pilot valve at GMIN - DPV",
                "distribution valve's input reversing while it is on a limit (it leaves the limit)",
                "distribution valve at GTMXOP TG", "distribution valve at GTMXCL TG",
                "distribution valve reversing while the gate is on a limit (it leaves the limit)",
                "gate at GMAX", "gate at GMIN",
                "steady-state flow at the guard 1e-6")
    native = "wehgov"
    symbols = {"w": ("speed",), "dL": ("load_ref_change",), "Pe": ("elec_power",),
               "x_pe": ("power_transducer",), "x_d": ("derivative_filter",),
               "I": ("integral",), "x_p": ("pilot_valve",), "x_dv": ("distribution_valve",),
               "G": ("gate_position", "gate"), "q": ("q_penstock", "flow"), "h": ("head",),
               "Pm": ("mech_power",), "P_ref": ("Pref",)}
    equations = (
        Equation("dw = w - 1", "speed deviation"),
        Equation("TPE*der(x_pe) = Pe - x_pe", "WEHGOV: electrical power transducer"),
        Equation("F = R_PERM_PE*x_pe + R_PERM_GATE*G if M == 0 else R_PERM_GATE*y_pid",
                 "WEHGOV: droop feedback selected by M"),
        Equation("e = P_ref + dL - dw - F", "WEHGOV: governor error"),
        Equation("e_d = e - DB if e > DB else e + DB if e < -DB else 0",
                 "WEHGOV: dead band on the error"),
        Equation("y_pid = KP*e_d + KD*(e_d - x_d)/TD + I",
                 "WEHGOV: PID, KD s/(1 + s TD) the derivative"),
        Equation("TD*der(x_d) = e_d - x_d", "WEHGOV: derivative's lag"),
        Equation("der(I) = 0 if I >= GMAX + DICN and e_d > 0 or I <= GMIN - DICN and e_d < 0 "
                 "else KI*e_d", "WEHGOV: integrator, non-windup"),
        Equation("v_p = (y_pid - x_p)/TP", "WEHGOV: pilot valve"),
        Equation("der(x_p) = 0 if x_p >= GMAX + DPV and v_p > 0 or x_p <= GMIN - DPV and "
                 "v_p < 0 else v_p", "WEHGOV: pilot valve, non-windup"),
        Equation("v_dv = (x_p - G - x_dv)/TDV", "WEHGOV: distribution valve"),
        Equation("der(x_dv) = 0 if x_dv >= GTMXOP*TG and v_dv > 0 or x_dv <= GTMXCL*TG and "
                 "v_dv < 0 else v_dv", "WEHGOV: distribution valve, non-windup"),
        Equation("der(G) = 0 if G >= GMAX and x_dv > 0 or G <= GMIN and x_dv < 0 else x_dv/TG",
                 "WEHGOV: gate servo, non-windup"),
        *(Equation(f"q_ss = FLOWG{i} + (FLOWG{i + 1} - FLOWG{i})*(G - GATE{i})/(GATE{i + 1} - "
                   f"GATE{i})", "WEHGOV: flow-gate table, linear (end segments extended)",
                   when=" and ".join(c for c in (f"G >= GATE{i}" if i > 1 else "",
                                                 f"G < GATE{i + 1}" if i < 4 else "") if c))
          for i in range(1, GATE_POINTS)),
        Equation("h = (q/max(q_ss, 1e-6))**2", "WEHGOV: turbine head"),
        Equation("TW*der(q) = 1 - h", "WEHGOV: water column, head 1 upstream"),
        *(Equation(f"P_ss = PMECH{i} + (PMECH{i + 1} - PMECH{i})*(q - FLOWP{i})/(FLOWP{i + 1} "
                   f"- FLOWP{i})", "WEHGOV: power table, linear (end segments extended)",
                   when=" and ".join(c for c in (f"q >= FLOWP{i}" if i > 1 else "",
                                                 f"q < FLOWP{i + 1}" if i < 9 else "") if c))
          for i in range(1, POWER_POINTS)),
        Equation("Pm = P_ss*h - DTURB*dw*G", "WEHGOV: mechanical power, damping"),
        Equation("P_ss = Pm_0", "at initialisation: the flow, on the power table's first "
                 "rising segment (head 1)", when="t == 0"),
        Equation("q_ss = q", "at initialisation: the gate", when="t == 0"),
        Equation("P_ref = R_PERM_GATE*G + (R_PERM_PE*Pe if M == 0 else 0) + dw - dL",
                 "at initialisation: holds the state (OPAL-RT's reference)", when="t == 0"),
        Equation("limit_flag = 16 if y_pid > GMAX or y_pid < GMIN else 0",
                 "limits passed (not in PSS/E)"),
    )
    terms = {"F": "droop feedback", "e": "governor error", "e_d": "error after the dead band",
             "y_pid": "PID output", "q_ss": "steady-state flow at the gate",
             "P_ss": "steady-state power at the flow",
             "valve_input": "pilot valve less the gate, x_p - G",
             "h_a": "head accelerating the water, 1 - h"}
    diagram = Diagram((
        function("w - 1", "speed", "dw", "speed deviation"),
        transfer("1/(1 + TPE*s)", "elec_power", "power_transducer", "power transducer"),
        function("R_PERM_PE*x_pe + R_PERM_GATE*G if M == 0 else R_PERM_GATE*y_pid",
                 "power_transducer gate_position y_pid", "F", "droop feedback"),
        summing("+load_ref_change -dw -F", "e", bias="P_ref", caption="governor error"),
        function("e - DB if e > DB else e + DB if e < -DB else 0", "e", "e_d", "dead band"),
        transfer("KP + KD*s/(1 + TD*s) + KI/s", "e_d", "y_pid",
                 "PID, integrator in [GMIN - DICN, GMAX + DICN]"),
        transfer("1/(1 + TP*s)", "y_pid", "pilot_valve", "pilot valve",
                 low="GMIN - DPV", high="GMAX + DPV"),
        summing("+pilot_valve -gate_position", "valve_input", caption="valve input"),
        transfer("1/(TDV*s)", "valve_input", "distribution_valve", "distribution valve "
                 "(fed back)", low="GTMXCL*TG", high="GTMXOP*TG"),
        transfer("1/(TG*s)", "distribution_valve", "gate_position", "gate servo",
                 low="GMIN", high="GMAX"),
        function("", "gate_position", "q_ss", "flow-gate table (GATE1..5, FLOWG1..5)"),
        summing("-head", "h_a", bias="1", caption="net head"),
        transfer("1/(TW*s)", "h_a", "q_penstock", "water column"),
        function("(q/max(q_ss, 1e-6))**2", "q_penstock q_ss", "head", "turbine head"),
        function("", "q_penstock", "P_ss", "power table (FLOWP1..10, PMECH1..10)"),
        function("P_ss*h - DTURB*dw*G", "P_ss head gate_position dw", "mech_power",
                 "power, damping"),
        function("", "y_pid", "limit_flag", "limit flag"),
    ), outputs_from={"flow": "q_penstock", "gate": "gate_position"})

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        self._gates, self._gate_flows = p.gates(), p.gate_flows()
        self._flows, self._powers = p.flows(), p.powers()
        self._gain = p.KP + p.KD / p.TD  # y_pid per unit of e_d at the same instant
        self._max_step = 0.5 * min(p.TPE, p.TD, p.TP, p.TDV,
                                   p.TG / (1.0 + self._gain * p.R_PERM_GATE))

    def initialize(self, u):
        p = self.p
        speed, load_ref_change, elec_power = u
        gate = p.initial_gate()
        power_droop = p.R_PERM_PE * elec_power if p.M == 0.0 else 0.0
        self.Pref = p.R_PERM_GATE * gate + power_droop + (speed - 1.0) - load_ref_change
        flow = p.initial_flow()
        return (elec_power, 0.0, gate, gate, 0.0, gate, flow)

    def _error(self, x, u):
        """The governor error e, after the dead band e_d, and the PID output."""
        p = self.p
        transducer, filtered, integral, gate = x[0], x[1], x[2], x[5]
        reference = self.Pref + u[1] - (u[0] - 1.0)
        derivative = p.KD / p.TD
        if p.M == 0.0:
            e = reference - p.R_PERM_PE * transducer - p.R_PERM_GATE * gate
            e_d = _dead_band(e, p.DB)
        else:  # the PID output fed back: e = e_0 - R_PERM_GATE gain e_d, solved for e_d
            e_0 = reference - p.R_PERM_GATE * (integral - derivative * filtered)
            e_d = _dead_band(e_0, p.DB) / (1.0 + p.R_PERM_GATE * self._gain)
            e = e_0 - p.R_PERM_GATE * self._gain * e_d
        return e, e_d, p.KP * e_d + derivative * (e_d - filtered) + integral

    def _governor_rates(self, x, u):
        p = self.p
        transducer, filtered, integral, pilot, valve, gate = x[:6]
        _, e_d, pid = self._error(x, u)
        return ((u[2] - transducer) / p.TPE, (e_d - filtered) / p.TD,
                _held(integral, p.KI * e_d, p.GMIN - p.DICN, p.GMAX + p.DICN),
                _held(pilot, (pid - pilot) / p.TP, p.GMIN - p.DPV, p.GMAX + p.DPV),
                _held(valve, (pilot - gate - valve) / p.TDV, p.GTMXCL * p.TG,
                      p.GTMXOP * p.TG),
                _held(gate, valve / p.TG, p.GMIN, p.GMAX))

    def _steady_flow(self, gate):
        return interpolate(gate, self._gates, self._gate_flows)

    def derivatives(self, x, u):
        q_ss = max(self._steady_flow(x[5]), FLOW_GUARD)
        return (*self._governor_rates(x, u), (1.0 - (x[6] / q_ss) ** 2) / self.p.TW)

    def _project(self, x):
        p = self.p
        return (x[0], x[1], min(max(x[2], p.GMIN - p.DICN), p.GMAX + p.DICN),
                min(max(x[3], p.GMIN - p.DPV), p.GMAX + p.DPV),
                min(max(x[4], p.GTMXCL * p.TG), p.GTMXOP * p.TG),
                min(max(x[5], p.GMIN), p.GMAX), *x[6:])

    def limit(self, x, u):
        return self._project(x)

    def event_indicators(self, x, u):
        p = self.p
        _, _, integral, pilot, valve, gate, _ = x
        e, _, pid = self._error(x, u)
        band = p.DB > 0.0  # without a dead band its edges switch nothing
        return (e - p.DB if band else 1.0, e + p.DB if band else 1.0,
                integral - (p.GMAX + p.DICN), integral - (p.GMIN - p.DICN),
                reversal_on_limit(pid - pilot, pilot, p.GMIN - p.DPV, p.GMAX + p.DPV),
                pilot - (p.GMAX + p.DPV), pilot - (p.GMIN - p.DPV),
                reversal_on_limit(pilot - gate - valve, valve, p.GTMXCL * p.TG,
                                  p.GTMXOP * p.TG),
                valve - p.GTMXOP * p.TG, valve - p.GTMXCL * p.TG,
                reversal_on_limit(valve, gate, p.GMIN, p.GMAX),
                gate - p.GMAX, gate - p.GMIN, self._steady_flow(gate) - FLOW_GUARD)

    def max_step(self, u):
        return self._max_step

    def advance(self, x, u, h):
        """The governor states by RK4 (they do not depend on the flow), projected onto their
        limits after each sub-step; the flow by the exact Riccati solution of the water
        column with the steady-state flow held at the sub-step's midpoint gate: stable
        however far the gate closes."""
        p = self.p
        n = max(1, math.ceil(h / self._max_step - 1e-9))
        dt = h / n
        rates, project = self._governor_rates, self._project
        y, q = tuple(x[:6]), x[6]
        for _ in range(n):
            k1 = rates(y, u)
            k2 = rates(tuple(a + 0.5 * dt * b for a, b in zip(y, k1)), u)
            k3 = rates(tuple(a + 0.5 * dt * b for a, b in zip(y, k2)), u)
            k4 = rates(tuple(a + dt * b for a, b in zip(y, k3)), u)
            new = project(tuple(a + dt / 6.0 * (b + 2.0 * (c + d) + e)
                                      for a, b, c, d, e in zip(y, k1, k2, k3, k4)))
            s = 1.0 / max(self._steady_flow(0.5 * (y[5] + new[5])), FLOW_GUARD)
            t = math.tanh(s * dt / p.TW)  # TW dq/dt = 1 - (s q)^2 with s held
            u0 = s * q
            q = (u0 + t) / (1.0 + u0 * t) / s
            y = new
        return (*y, q)

    def output(self, x, u):
        p = self.p
        gate, q = x[5], x[6]
        head = (q / max(self._steady_flow(gate), FLOW_GUARD)) ** 2
        power = (interpolate(q, self._flows, self._powers) * head
                 - p.DTURB * (u[0] - 1.0) * gate)
        pid = self._error(x, u)[2]  # the gate the governor demands
        flag = DEMAND_BEYOND if pid > p.GMAX or pid < p.GMIN else 0.0
        return (power, q, head, gate, flag)
