"""PIDGOV: PSS/E's "PID governor" (CGMES GovHydroPID2), a PID hydro governor with a
three-segment gate-power curve and an ideal water column, with PSS/E's ICON, CONs and meaning.

PSS/E's record: ICON M, then CONs RPERM, TREG, KP, KI, KD, TA, TB, DTURB, G0, G1, P1, G2, P2,
P3, GMAX, GMIN, ATW, TW, VELMAX, VELMIN (powers on the machine MVA base)::

    feedback   F = Pe (M = 0, electrical power)  or  F = G (M = 1, gate position)
    droop      x_1 = RPERM / (1 + s TREG) (Pref + dL - F)
    PID        u = x_1 - dw                                         (dw = speed - 1)
               x_5 = 1/(1 + s TA) [ (KP + KI/s) 1/(1 + s TA) + KD s/(1 + s TA) ] u
    gate       dG/dt = clip((x_5 - G)/TB, VELMIN, VELMAX),  G in [GMIN, GMAX] without wind-up
    curve      Pg = NGV(G): straight lines through (G0, 0), (G1, P1), (G2, P2), (1, P3)
    water      Pm = (1 - s Tz)/(1 + s Tz/2) Pg - DTURB dw,  Tz = ATW TW

computed as seven states, in PSID's order::

    TREG dx_1/dt = RPERM (Pref + dL - F) - x_1                      (droop filter)
    dI/dt = KI u,  pi = KP u + I                                    (PI; I is not limited)
    TA dx_3/dt = pi - x_3                                           (first controller lag)
    TA dx_4/dt = -(KD/TA u + x_4),  d = x_4 + KD/TA u               (derivative KD s/(1 + s TA))
    TA dx_5/dt = x_3 + d - x_5                                      (second controller lag)
    dG/dt = clip((x_5 - G)/TB, VELMIN, VELMAX), 0 while G >= GMAX and it is > 0, or
            G <= GMIN and it is < 0                                 (gate servo)
    (Tz/2) dx_w/dt = 3 Pg - x_w,  Pm = x_w - 2 Pg - DTURB dw        (water column)

The curve is 0 at and below G0 and continues its last segment beyond G = 1 (for a GMAX above
1). ``limit_flag`` reports the gate held on GMAX or GMIN by a servo pushing it further.

**Where the tools differ.** PSID (PowerSimulationsDynamics.jl, ``PIDGOV``) and OPAL-RT's
ePHASORsim PIDGOV implement the same blocks in the same order, as PSS/E's block diagram draws
them; this model follows them. The PI integrator is not limited: while the gate sits on a
limit it winds up, and the gate leaves the limit only when the integrator has come back. The PI
path passes both TA lags, the derivative path the high-pass pole and the second lag. PSS/E's
diagram multiplies PELEC by SBASE/MBASE, its PELEC being on the system base; ``elec_power``
here is on the machine base, so that factor is 1. PSID allows TREG = 0 (an algebraic droop);
here TREG, TA, TB and ATW TW must be positive (each divides: give a small value for no lag),
as PowerWorld raises TA, TB and TW to the time step. PSID only warns when the initial gate lies
outside [GMIN, GMAX] and PowerWorld widens the limit; here that is refused, a widened limit
being a different record. The gate for ``Pm_0`` is the curve's inverse, as PSID's (OPAL-RT
returns 1 above P3, which is no steady state); with KI = 0 the integrator state is a constant
set to the initial gate (OPAL-RT instead leaves a standing error u = G/KP and Pref to match:
the same trajectories). The curve needs 0 <= G0 < G1 < G2 < 1 and 0 < P1 < P2 < P3; a record
with zero intermediate points is refused, since no public source defines PSS/E's reading of it.
No public source compares PIDGOV with PSS/E's own results (PSID's comparison is still open).

**Defaults.** The Appendix plant. RPERM is its permanent droop, KP and KI the PI equivalent of
ref. 11's tuning (KP = 1/Rt, KI = 1/(Rt TR) with Rt = Tw/H, TR = 4 Tw), KD = 0; TA its pilot
time constant Tp, TB its gate servo Tg, VELMAX and VELMIN its gate rate limits, GMAX and GMIN
its gate limits, TW its penstock's Tw with ATW = 1. The curve is its Fig. 2 turbine at rest
(friction included), Pg = At h (q - qNL) with ``q = G/sqrt(1 + f_p G^2)``, h = (q/G)^2:
G0 where q = qNL (no-load gate), G1 and G2 at a third and two thirds of the way to G = 1.
DTURB is its damping D at the rated gate (eq. 5's D G dw there), ``Pm_0`` its power at the
rated gate, M = 1 (droop on the gate, as its Fig. 13 governor). TREG has no plant meaning
(the Appendix governor has no speed filter): 0.05 s, as HYGOV's Tf. ``Pm_0`` is the power the
unit carries at initialisation (PSS/E takes it from the power flow); Pref is set to hold it:
Pref = F + dw/RPERM - dL at the initial speed, F the initial gate (M = 1) or the initial
``elec_power`` (M = 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ...params import ParameterError, Parameters, parameter
from ...plant import PlantDataSheet, appendix_plant, per_unit
from ..base import PLAUSIBLE_SPEED, Model, Port, State
from ..governors.mechanical import MechanicalHydraulicGovernorParameters, check_gate_limits
from ..limits import DEMAND_BEYOND, demand_flag, limit_flag_port, reversal_on_limit
from ..ranges import (CLOSING_RATE, CURVE_POWER, DAMPING, DROOP, GAIN, GATE_LIMIT, GATE_MAXIMUM,
                     OPENING_RATE, SERVO_TIME, WATER_FACTOR, WATER_STARTING_TIME)
from ..schematic import Diagram, Equation, function, limiter, summing, transfer

GATE_FLAGS = {DEMAND_BEYOND: "the gate servo pushes the gate beyond GMIN or GMAX (the gate is "
                             "held at the limit; the PI integrator is not, and winds up)"}
"""PIDGOV's one limit: the gate held without wind-up, the controller before it not."""

FILTER_TIME = 0.05
"""s: TREG of the defaults, a speed filter the Appendix plant does not have (HYGOV's Tf)."""


def _plant_values(sheet: PlantDataSheet) -> dict[str, float]:
    """PIDGOV constants of a plant: its Fig. 13 governor's droop, servos and limits, ref. 11's
    PI gains, its Fig. 2 turbine at rest as the gate-power curve."""
    pu = per_unit(sheet)
    g = MechanicalHydraulicGovernorParameters.from_plant(sheet)
    f = pu.penstock.f

    def power(gate):  # the Fig. 2 turbine at rest: 1 = h + f q^2, q = G sqrt(h)
        flow = gate / math.sqrt(1.0 + f * gate * gate)
        return pu.At * (flow / gate) ** 2 * (flow - pu.q_nl)

    g0 = pu.q_nl / math.sqrt(1.0 - f * pu.q_nl ** 2)  # q = qNL: no power
    g1, g2 = g0 + (1.0 - g0) / 3.0, g0 + 2.0 * (1.0 - g0) / 3.0
    rt = pu.penstock.Tw / pu.H  # ref. 11: Rt = Tw/H, TR = 4 Tw
    return {"M": 1.0, "RPERM": g.Rp, "TREG": FILTER_TIME, "KP": 1.0 / rt,
            "KI": 1.0 / (rt * 4.0 * pu.penstock.Tw), "KD": 0.0, "TA": g.Tp, "TB": g.Tg,
            "DTURB": pu.D * pu.gate_rated, "G0": g0, "G1": g1, "P1": power(g1), "G2": g2,
            "P2": power(g2), "P3": power(1.0), "GMAX": g.GMAX, "GMIN": g.GMIN, "ATW": 1.0,
            "TW": pu.penstock.Tw, "VELMAX": g.MXGTOR, "VELMIN": g.MXGTCR,
            "Pm_0": power(pu.gate_rated)}


_APPENDIX = _plant_values(appendix_plant())


@dataclass(frozen=True)
class PidgovParameters(Parameters):
    """PSS/E PIDGOV ICON and CONs (and the initial power); defaults: the Appendix plant."""

    label = "PIDGOV"
    M: float = parameter(_APPENDIX["M"], unit="1",
                         description="ICON M, the droop's feedback: the electrical power (input "
                                     "elec_power) or the gate position",
                         choices={0: "feedback of the electrical power",
                                  1: "feedback of the gate"})
    RPERM: float = parameter(_APPENDIX["RPERM"], unit="pu", **DROOP,
                             description="permanent droop")
    TREG: float = parameter(_APPENDIX["TREG"], unit="s", **SERVO_TIME,
                            description="droop (speed detector) filter time constant")
    KP: float = parameter(_APPENDIX["KP"], unit="pu", **GAIN, description="proportional gain")
    KI: float = parameter(_APPENDIX["KI"], unit="1/s", **GAIN, description="integral gain")
    KD: float = parameter(_APPENDIX["KD"], unit="s", **GAIN, description="derivative gain")
    TA: float = parameter(_APPENDIX["TA"], unit="s", **SERVO_TIME,
                          description="controller time constant (two lags and the derivative "
                                      "filter)")
    TB: float = parameter(_APPENDIX["TB"], unit="s", **SERVO_TIME,
                          description="gate servo time constant")
    DTURB: float = parameter(_APPENDIX["DTURB"], unit="pu", **DAMPING,
                             description="turbine damping, power per speed deviation")
    G0: float = parameter(_APPENDIX["G0"], unit="pu", **GATE_LIMIT,
                          description="gate opening at speed no load (no power)")
    G1: float = parameter(_APPENDIX["G1"], unit="pu", **GATE_LIMIT,
                          description="first intermediate gate opening")
    P1: float = parameter(_APPENDIX["P1"], unit="pu", **CURVE_POWER,
                          description="power at gate G1 (machine base)")
    G2: float = parameter(_APPENDIX["G2"], unit="pu", **GATE_LIMIT,
                          description="second intermediate gate opening")
    P2: float = parameter(_APPENDIX["P2"], unit="pu", **CURVE_POWER,
                          description="power at gate G2 (machine base)")
    P3: float = parameter(_APPENDIX["P3"], unit="pu", **CURVE_POWER,
                          description="power at full gate, G = 1 (machine base)")
    GMAX: float = parameter(_APPENDIX["GMAX"], unit="pu", **GATE_MAXIMUM,
                            description="maximum gate opening")
    GMIN: float = parameter(_APPENDIX["GMIN"], unit="pu", **GATE_LIMIT,
                            description="minimum gate opening")
    ATW: float = parameter(_APPENDIX["ATW"], unit="1", **WATER_FACTOR,
                           description="factor multiplying TW (Tz = ATW TW)")
    TW: float = parameter(_APPENDIX["TW"], unit="s", **WATER_STARTING_TIME,
                          description="water inertia time constant")
    VELMAX: float = parameter(_APPENDIX["VELMAX"], unit="pu/s", **OPENING_RATE,
                              description="maximum gate opening velocity")
    VELMIN: float = parameter(_APPENDIX["VELMIN"], unit="pu/s", **CLOSING_RATE,
                              description="maximum gate closing velocity (negative)")
    Pm_0: float = parameter(_APPENDIX["Pm_0"], unit="pu",
                            description="mechanical power at initialisation (machine base)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "PidgovParameters":
        return cls(**_plant_values(sheet))

    def check_consistency(self) -> None:
        if not 0.0 <= self.G0 < self.G1 < self.G2 < 1.0:
            self.fail(f"the curve's gates must rise, 0 <= G0 < G1 < G2 < 1; got G0 = {self.G0}, "
                      f"G1 = {self.G1}, G2 = {self.G2} pu")
        if not 0.0 < self.P1 < self.P2 < self.P3:
            self.fail(f"the curve's powers must rise, 0 < P1 < P2 < P3; got P1 = {self.P1}, "
                      f"P2 = {self.P2}, P3 = {self.P3} pu")
        if not self.Pm_0 >= 0.0:
            self.fail(f"Pm_0 = {self.Pm_0} pu must be at least 0 (the curve gives no power "
                      "below G0)")
        check_gate_limits(self, initial_gate(self),
                          f"the gate that Pm_0 = {self.Pm_0} pu needs on the curve")


def gate_power(p: PidgovParameters, gate: float) -> float:
    """The curve NGV: straight lines through (G0, 0), (G1, P1), (G2, P2), (1, P3); 0 at and
    below G0, the last segment continued beyond 1."""
    if gate <= p.G0:
        return 0.0
    if gate <= p.G1:
        return p.P1 * (gate - p.G0) / (p.G1 - p.G0)
    if gate <= p.G2:
        return p.P1 + (p.P2 - p.P1) * (gate - p.G1) / (p.G2 - p.G1)
    return p.P2 + (p.P3 - p.P2) * (gate - p.G2) / (1.0 - p.G2)


def initial_gate(p: PidgovParameters) -> float:
    """The curve's inverse at ``Pm_0``: the gate that gives it at rest (G0 for 0)."""
    power = p.Pm_0
    if power <= p.P1:
        return p.G0 + (p.G1 - p.G0) * power / p.P1
    if power <= p.P2:
        return p.G1 + (p.G2 - p.G1) * (power - p.P1) / (p.P2 - p.P1)
    return p.G2 + (1.0 - p.G2) * (power - p.P2) / (p.P3 - p.P2)


class Pidgov(Model):
    """PSS/E PIDGOV: droop on power or gate, PID with two lags, rate-limited gate servo,
    three-segment gate-power curve and ideal water column."""

    Parameters = PidgovParameters
    figure = "PSS/E PIDGOV (PID governor); the water column of eq. 8"
    inputs = (
        Port("speed", "pu", "rotor speed (1 = rated)", start=1.0, plausible=PLAUSIBLE_SPEED),
        Port("load_ref_change", "pu", "change of the load reference Pref", start=0.0),
        Port("elec_power", "pu", "electrical power, machine base (the droop's feedback when "
                                 "M = 0)", start=_APPENDIX["Pm_0"]),
    )
    outputs = (Port("mech_power", "pu", "mechanical power (machine base)"),
               Port("gate", "pu", "gate opening G"), limit_flag_port(GATE_FLAGS))
    limit_flags = GATE_FLAGS
    states = (
        State("droop_filter", "pu", "droop signal RPERM (Pref + dL - F) through the TREG lag"),
        State("integral", "pu", "PI integrator, KI times the integral of the PID input"),
        State("pi_lag", "pu", "PI output through the first TA lag"),
        State("derivative", "pu", "state of the derivative block KD s/(1 + s TA)"),
        State("gate_demand", "pu", "controller output, the second TA lag (the servo's "
                                   "reference)"),
        State("gate_position", "pu", "gate opening G"),
        State("water", "pu", "water column state (3 Pg at rest)"),
    )
    setpoints = (State("Pref", "pu", "load reference holding Pm_0 at the initial speed"),)
    feedthrough = {"mech_power": ("speed",), "gate": (), "limit_flag": ()}
    switches = ("gate rate demanded by the servo at the opening limit VELMAX",
                "gate rate demanded by the servo at the closing limit VELMIN",
                "gate rate demanded by the servo reversing while the gate is on a limit (it "
                "leaves the limit)",
                "gate at GMAX", "gate at GMIN",
                "gate at the curve's point G0", "gate at the curve's point G1",
                "gate at the curve's point G2")
    native = "pidgov"
    symbols = {"w": ("speed",), "dL": ("load_ref_change",), "Pe": ("elec_power",),
               "x_1": ("droop_filter",), "I": ("integral",), "x_3": ("pi_lag",),
               "x_4": ("derivative",), "x_5": ("gate_demand",), "G": ("gate_position", "gate"),
               "x_w": ("water",), "Pm": ("mech_power",), "P_ref": ("Pref",)}
    equations = (
        Equation("dw = w - 1", "speed deviation"),
        Equation("F = Pe if M == 0 else G", "PIDGOV: ICON M, feedback of power or gate"),
        Equation("TREG*der(x_1) = RPERM*(P_ref + dL - F) - x_1", "PIDGOV: droop filter"),
        Equation("u = x_1 - dw", "PIDGOV: PID input"),
        Equation("der(I) = KI*u", "PIDGOV: PI integrator, not limited"),
        Equation("TA*der(x_3) = KP*u + I - x_3", "PIDGOV: first controller lag"),
        Equation("TA*der(x_4) = -(KD/TA*u + x_4)", "PIDGOV: derivative KD s/(1 + s TA)"),
        Equation("TA*der(x_5) = x_3 + x_4 + KD/TA*u - x_5", "PIDGOV: second controller lag"),
        Equation("v_G = clip((x_5 - G)/TB, VELMIN, VELMAX)", "PIDGOV: gate servo, velocity "
                                                             "limits"),
        Equation("der(G) = 0 if G >= GMAX and v_G > 0 or G <= GMIN and v_G < 0 else v_G",
                 "PIDGOV: gate limits without wind-up"),
        Equation("GMIN <= G <= GMAX", "PIDGOV: gate limits"),
        Equation("Pg = 0 if G <= G0 else P1*(G - G0)/(G1 - G0) if G <= G1 else "
                 "P1 + (P2 - P1)*(G - G1)/(G2 - G1) if G <= G2 else "
                 "P2 + (P3 - P2)*(G - G2)/(1 - G2)",
                 "PIDGOV: curve through (G0, 0), (G1, P1), (G2, P2), (1, P3)"),
        Equation("(ATW*TW/2)*der(x_w) = 3*Pg - x_w", "PIDGOV: water column (1 - s Tz)/(1 + s "
                                                     "Tz/2)"),
        Equation("Pm = x_w - 2*Pg - DTURB*dw", "PIDGOV: water column output, turbine damping"),
        Equation("G_0 = G0 + (G1 - G0)*Pm_0/P1 if Pm_0 <= P1 else "
                 "G1 + (G2 - G1)*(Pm_0 - P1)/(P2 - P1) if Pm_0 <= P2 else "
                 "G2 + (1 - G2)*(Pm_0 - P2)/(P3 - P2)",
                 "at initialisation: the curve's inverse, the gate that gives Pm_0"),
        Equation("P_ref = (G_0 if M == 1 else Pe) + dw/RPERM - dL",
                 "at initialisation: holds Pm_0 (no speed term when RPERM = 0)"),
        Equation("limit_flag = 16 if G >= GMAX and x_5 > G or G <= GMIN and x_5 < G else 0",
                 "limits passed (not in PSS/E)"),
    )
    terms = {"F": "the droop's feedback, Pe (M = 0) or G (M = 1)", "u": "PID input",
             "Pg": "power of the gate on the curve", "droop_error": "P_ref + dL - F",
             "d": "output of the derivative block, x_4 + KD/TA u",
             "controller": "PI lag and derivative, x_3 + d",
             "P_w": "the water column's output, x_w - 2 Pg", "damping": "DTURB dw",
             "servo_error": "controller output less the gate, x_5 - G",
             "gate_rate_demand": "gate rate before the velocity limits, (x_5 - G) / TB"}
    diagram = Diagram((
        function("w - 1", "speed", "dw", "speed deviation"),
        function("Pe if M == 0 else G", "elec_power gate_position", "F", "ICON M"),
        summing("+load_ref_change -F", "droop_error", bias="P_ref", caption="droop error"),
        transfer("RPERM/(1 + TREG*s)", "droop_error", "droop_filter", "droop filter"),
        summing("+droop_filter -dw", "u", caption="PID input"),
        transfer("(KP + KI/s)/(1 + TA*s)", "u", "pi_lag", "PI and first lag"),
        transfer("KD*s/(1 + TA*s)", "u", "d", "derivative"),
        summing("+pi_lag +d", "controller", caption="controller"),
        transfer("1/(1 + TA*s)", "controller", "gate_demand", "second lag"),
        summing("+gate_demand -gate_position", "servo_error"),
        transfer("1/TB", "servo_error", "gate_rate_demand", "gate servo"),
        limiter("VELMIN", "VELMAX", "gate_rate_demand", "v_G", "velocity limits"),
        transfer("1/s", "v_G", "gate_position", "gate", low="GMIN", high="GMAX"),
        function("", "gate_position", "Pg",
                 "gate-power curve through (G0, 0), (G1, P1), (G2, P2), (1, P3)"),
        transfer("(1 - ATW*TW*s)/(1 + ATW*TW/2*s)", "Pg", "P_w", "water column"),
        transfer("DTURB", "dw", "damping", "turbine damping"),
        summing("+P_w -damping", "mech_power", caption="mechanical power"),
        function("", "gate_position gate_demand", "limit_flag", "limit flag"),
    ), outputs_from={"gate": "gate_position"})

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        self._max_step = 0.5 * min(p.TREG, p.TA, p.TB, 0.5 * p.ATW * p.TW)

    def initialize(self, u):
        p = self.p
        speed, load_ref_change, elec_power = u
        dw = speed - 1.0
        gate = initial_gate(p)
        feedback = gate if p.M else elec_power
        if p.RPERM > 0.0:  # the droop filter carries dw, the PID input is 0
            self.Pref = feedback + dw / p.RPERM - load_ref_change
            return (dw, gate, gate, 0.0, gate, gate, 3.0 * p.Pm_0)
        if dw != 0.0 and p.KI > 0.0:
            raise ParameterError("PIDGOV: with RPERM = 0 and KI > 0 the initial speed must be "
                                 "1 pu")
        self.Pref = feedback - load_ref_change  # no droop: u = -dw, held by KP alone
        integral = gate + p.KP * dw
        return (0.0, integral, gate, p.KD / p.TA * dw, gate, gate, 3.0 * p.Pm_0)

    def _input(self, x, u):
        """The PID input u = x_1 - dw."""
        return x[0] - (u[0] - 1.0)

    def _rate_demand(self, x):
        """The gate rate the servo demands, before its velocity limits."""
        return (x[4] - x[5]) / self.p.TB

    def _gate(self, x):
        p = self.p
        return min(max(x[5], p.GMIN), p.GMAX)

    def derivatives(self, x, u):
        p = self.p
        droop, integral, pi_lag, derivative, demand, gate, water = x
        feedback = gate if p.M else u[2]
        error = p.RPERM * (self.Pref + u[1] - feedback)
        pid_input = self._input(x, u)
        kd = p.KD / p.TA * pid_input
        rate = self._rate_demand(x)
        rate = p.VELMAX if rate > p.VELMAX else p.VELMIN if rate < p.VELMIN else rate
        if (gate >= p.GMAX and rate > 0.0) or (gate <= p.GMIN and rate < 0.0):
            rate = 0.0
        power = gate_power(p, self._gate(x))
        return ((error - droop) / p.TREG, p.KI * pid_input,
                (p.KP * pid_input + integral - pi_lag) / p.TA, -(kd + derivative) / p.TA,
                (pi_lag + derivative + kd - demand) / p.TA, rate,
                (3.0 * power - water) / (0.5 * p.ATW * p.TW))

    def limit(self, x, u):
        return (*x[:5], self._gate(x), x[6])

    def event_indicators(self, x, u):
        p = self.p
        rate, gate = self._rate_demand(x), x[5]
        return (rate - p.VELMAX, rate - p.VELMIN, reversal_on_limit(rate, gate, p.GMIN, p.GMAX),
                gate - p.GMAX, gate - p.GMIN, gate - p.G0, gate - p.G1, gate - p.G2)

    def max_step(self, u):
        return self._max_step

    def output(self, x, u):
        p = self.p
        gate = self._gate(x)
        power = x[6] - 2.0 * gate_power(p, gate) - p.DTURB * (u[0] - 1.0)
        return (power, gate, demand_flag(x[5], self._rate_demand(x), p.GMIN, p.GMAX))
