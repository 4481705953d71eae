"""WPIDHY: PSS/E's "Woodward PID hydro governor" (CGMES GovHydroWPID), with PSS/E's
parameters and meaning.

PSS/E's CONs, in its order: TREG, REG, KP, KI, KD, TA, TB, VELMX, VELMN, GATMX, GATMN, TW,
PMAX, PMIN, D, G0, G1, P1, G2, P2, P3 (powers on the machine MVA base)::

    regulator  r = REG/(1 + s TREG) (Pe - Pref - dL)          (droop on electrical power)
    PID        a = (KP + KI/s + KD s)/(1 + s TA)^2 (r - dw)   (dw = speed - 1)
    gate servo dG/dt = clamp((a - G)/TB, VELMN, VELMX),  gate = clamp(G, GATMN, GATMX)
    turbine    Pg = NGV(gate): straight lines through (G0, 0), (G1, P1), (G2, P2), (1, P3)
    water      Pw = (1 - s TW)/(1 + s TW/2) Pg
    power      Pm = clamp(Pw, PMIN, PMAX) - D dw

REG is negative in PSS/E records: REG (Pe - Pref) = 0.05 (Pref - Pe) is a 5 % droop on the
electrical power. The PID output ``a`` is the gate position the governor demands; the servo
follows it with time constant TB at a speed held within [VELMN, VELMX]. The PID with its two
TA filters is computed exactly (no hidden derivative filter), as the partial fractions
``(KP + KI/s + KD s)/(1 + s TA) = KP' + KI/s + KD' s/(1 + s TA)`` with ``KP' = KP - TA KI``,
``KD' = KD - TA KP + TA^2 KI``, followed by the second TA lag::

    TREG dx_r/dt = REG (Pe - Pref - dL) - x_r,   e = x_r - dw    (TREG = 0: x_r = REG (...))
    dI/dt = KI e,   TA dx_d/dt = -(KD'/TA) e - x_d,   c = KP' e + I + x_d + (KD'/TA) e
    TA da/dt = c - a
    (TW/2) dx_w/dt = 3 Pg - x_w,   Pw = x_w - 2 Pg

At rest the integral I holds the gate (``a = I``), e = 0, so ``x_r = dw``: Pref is set at
initialisation so that the regulator's output equals the initial speed deviation, and the
gate is the one whose power is ``Pm_0 + D dw`` (the inverse of NGV).

**The limits.** The gate limits GATMX and GATMN clamp the servo's output; its state runs on
beyond them (wind-up), and so does the PID's integral: leaving a limit takes the time the
state needs to come back. PMAX and PMIN clamp the water column's output. ``limit_flag`` is set
while the servo's state is beyond GATMN or GATMX, or the water column's power beyond PMIN or
PMAX. The gate-power curve goes on as its first segment below G0 (negative power: the
turbine is motored) and as its last above full gate.

**Where the tools differ.** PSS/E's WPIDHY block diagram is not public; two open
implementations read it, and differ by a whole integrator between the PID and the gate.
OpenIPSL (``PSSE/TG/WPIDHY``) makes the PID output the gate position: a derivative-lag
s/(1 + s TB), the velocity limit and an integrator, which is 1/(1 + s TB) while no limit acts.
PSID (PowerSimulationsDynamics.jl) puts a lag 1/(1 + s TB), the velocity limit and the
integrator after the PID, so that the PID output is the gate *speed* (KP acts as an integral
gain, KI as a double integral). hydrofmu follows OpenIPSL's reading, which marks its model as
verified, where PSID has not compared its WPIDHY with PSS/E; and PSID's own benchmark record
(KP = 3, KI = 0.5, KD = 3 with TW = 3.25 s, H = 6.175 s) is a gate-position tuning: eq. 21's
PID for that unit is KP = 3.04, KI = 0.28, KD = 3.29, and read as a gate speed the record makes
the unit's speed loop on an isolated load (damping 1 pu) unstable, a pole at +0.47 1/s, where
read as a position it is stable. The servo is the usual rate-limited position servo: equal to
OpenIPSL's when the velocity limit does not act; after it acts, OpenIPSL's gate keeps the
offset it took (its integrator has no feedback from the gate), a servo does not. Both tools
clamp the gate and the power as here (wind-up), and agree on the rest. OpenIPSL filters KD s
with a hidden 0.01 s lag (Modelica's default), PSID not, nor hydrofmu. Below G0, PSID takes
the power as 0, OpenIPSL extends the first segment, as hydrofmu. A record with
G1 = P1 = G2 = P2 = 0 (seen in public .dyr files) is read as the straight line from (G0, 0)
to (1, P3). TREG = 0 bypasses the regulator's lag, as PSID, PowerWorld and CGMES have it (its
state is then held); TA, TB and TW divide, so 0 is refused (give a small value).

**Defaults.** The Appendix plant, as for every model here: REG = -Rp of its Fig. 13
governor, KP and KI the PI equivalent of ref. 11's tuning for its Tw and H (KD = 0), TB its
gate servo Tg, VELMX/VELMN and GATMX/GATMN its rate and gate limits, TW its penstock's Tw, D
its turbine damping, and the gate-power line of PSS/E's HYGOV, ``Pg = At (G - qNL)`` (G0 =
qNL, G1 and G2 at a third and two thirds of the way to full gate), PMAX its power at GATMX,
PMIN 0 and ``Pm_0`` the rated power. TREG = 0.01 s and TA = 0.02 s, the power transducer's
and the controller's filters, have no plant data: they are PSID's benchmark record's values.
``Pm_0`` is the power the unit carries at initialisation (PSS/E takes it from the power flow).
"""
from __future__ import annotations

from dataclasses import dataclass

from ...params import ParameterError, Parameters, parameter
from ...plant import PlantDataSheet, appendix_plant, per_unit
from ...tuning import pi_gains, transient_droop_hovey
from ..base import PLAUSIBLE_SPEED, Model, Port, State
from ..governors.mechanical import MechanicalHydraulicGovernorParameters
from ..limits import DEMAND_BEYOND, limit_flag_port
from ..ranges import (CLOSING_RATE, DAMPING, GAIN, GATE_LIMIT, GATE_MAXIMUM, GATE_POWER,
                     OPENING_RATE, POWER_LIMIT, REGULATION_GAIN, SERVO_TIME, TRANSDUCER_TIME,
                     WATER_STARTING_TIME)
from ..schematic import Diagram, Equation, function, limiter, summing, transfer


def _plant_values(sheet: PlantDataSheet) -> dict[str, float]:
    """WPIDHY constants of a plant: its Fig. 13 governor's droop, servo and limits, ref. 11's
    PI gains, its penstock, and the gate turned into power by PSS/E's At and qNL."""
    pu = per_unit(sheet)
    g = MechanicalHydraulicGovernorParameters.from_plant(sheet)
    gains = pi_gains(transient_droop_hovey(pu.penstock.Tw, pu.H))
    at = (sheet.turbine.rated_power / sheet.generator.rated_mva) / (pu.gate_rated - pu.q_nl)
    g1, g2 = pu.q_nl + (1.0 - pu.q_nl) / 3.0, pu.q_nl + 2.0 * (1.0 - pu.q_nl) / 3.0
    return {"TREG": 0.01, "REG": -g.Rp, "KP": gains.KP, "KI": gains.KI, "KD": 0.0, "TA": 0.02,
            "TB": g.Tg, "VELMX": g.MXGTOR, "VELMN": g.MXGTCR, "GATMX": g.GMAX, "GATMN": g.GMIN,
            "TW": pu.penstock.Tw, "PMAX": at * (g.GMAX - pu.q_nl), "PMIN": 0.0, "D": pu.D,
            "G0": pu.q_nl, "G1": g1, "P1": at * (g1 - pu.q_nl), "G2": g2,
            "P2": at * (g2 - pu.q_nl), "P3": at * (1.0 - pu.q_nl),
            "Pm_0": at * (pu.gate_rated - pu.q_nl)}


_APPENDIX = _plant_values(appendix_plant())

FLAGS = {DEMAND_BEYOND: "the gate servo's state is beyond GATMN or GATMX (the gate is clamped "
                        "there, the state winds up), or the water column's power beyond PMIN "
                        "or PMAX (clamped there)"}
"""WPIDHY's limits: clamps with wind-up, as the public readings of PSS/E's diagram have them."""


def curve_points(p) -> tuple[tuple[float, float], ...]:
    """The (gate, power) points of the gate-power curve NGV: (G0, 0), (G1, P1), (G2, P2),
    (1, P3); only the ends when G1 = P1 = G2 = P2 = 0."""
    if p.G1 == 0.0 and p.P1 == 0.0 and p.G2 == 0.0 and p.P2 == 0.0:
        return ((p.G0, 0.0), (1.0, p.P3))
    return ((p.G0, 0.0), (p.G1, p.P1), (p.G2, p.P2), (1.0, p.P3))


def _segment(points, value: float, axis: int) -> float:
    """Linear interpolation through ``points`` from coordinate ``axis`` (0: gate, 1: power)
    to the other; the first and last segments go on beyond the ends."""
    i = 1
    while i < len(points) - 1 and value > points[i][axis]:
        i += 1
    a, b = points[i - 1], points[i]
    return a[1 - axis] + (b[1 - axis] - a[1 - axis]) * (value - a[axis]) / (b[axis] - a[axis])


def power_at_gate(points, gate: float) -> float:
    """NGV: the turbine's power at a gate opening."""
    return _segment(points, gate, 0)


def gate_at_power(points, power: float) -> float:
    """The inverse of NGV: the gate that gives a power."""
    return _segment(points, power, 1)


@dataclass(frozen=True)
class WpidhyParameters(Parameters):
    """PSS/E WPIDHY CONs (and the initial power); defaults: the Appendix plant."""

    label = "WPIDHY"
    TREG: float = parameter(_APPENDIX["TREG"], unit="s", **TRANSDUCER_TIME,
                            description="regulator (power transducer) time constant (0: none)")
    REG: float = parameter(_APPENDIX["REG"], unit="pu", **REGULATION_GAIN,
                           description="gain on (Pe - Pref): the droop on electrical power, "
                                       "negative")
    KP: float = parameter(_APPENDIX["KP"], unit="pu", **GAIN, description="proportional gain")
    KI: float = parameter(_APPENDIX["KI"], unit="1/s", **GAIN,
                          description="integral (reset) gain")
    KD: float = parameter(_APPENDIX["KD"], unit="s", **GAIN, description="derivative gain")
    TA: float = parameter(_APPENDIX["TA"], unit="s", **SERVO_TIME,
                          description="controller (high-frequency cut-off) time constant, "
                                      "twice")
    TB: float = parameter(_APPENDIX["TB"], unit="s", **SERVO_TIME,
                          description="gate servo time constant")
    VELMX: float = parameter(_APPENDIX["VELMX"], unit="pu/s", **OPENING_RATE,
                             description="maximum gate opening velocity")
    VELMN: float = parameter(_APPENDIX["VELMN"], unit="pu/s", **CLOSING_RATE,
                             description="maximum gate closing velocity (negative)")
    GATMX: float = parameter(_APPENDIX["GATMX"], unit="pu", **GATE_MAXIMUM,
                             description="maximum gate opening")
    GATMN: float = parameter(_APPENDIX["GATMN"], unit="pu", **GATE_LIMIT,
                             description="minimum gate opening")
    TW: float = parameter(_APPENDIX["TW"], unit="s", **WATER_STARTING_TIME,
                          description="water inertia time constant")
    PMAX: float = parameter(_APPENDIX["PMAX"], unit="pu", **POWER_LIMIT,
                            description="maximum power, machine base")
    PMIN: float = parameter(_APPENDIX["PMIN"], unit="pu", **POWER_LIMIT,
                            description="minimum power, machine base")
    D: float = parameter(_APPENDIX["D"], unit="pu", **DAMPING, description="turbine damping")
    G0: float = parameter(_APPENDIX["G0"], unit="pu", **GATE_LIMIT,
                          description="gate opening at speed no load")
    G1: float = parameter(_APPENDIX["G1"], unit="pu", **GATE_LIMIT,
                          description="intermediate gate opening")
    P1: float = parameter(_APPENDIX["P1"], unit="pu", **GATE_POWER,
                          description="power at gate opening G1, machine base")
    G2: float = parameter(_APPENDIX["G2"], unit="pu", **GATE_LIMIT,
                          description="intermediate gate opening")
    P2: float = parameter(_APPENDIX["P2"], unit="pu", **GATE_POWER,
                          description="power at gate opening G2, machine base")
    P3: float = parameter(_APPENDIX["P3"], unit="pu", **GATE_POWER,
                          description="power at full gate opening (1 pu), machine base")
    Pm_0: float = parameter(_APPENDIX["Pm_0"], unit="pu",
                            description="mechanical power at initialisation (machine base)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "WpidhyParameters":
        return cls(**_plant_values(sheet))

    def check_consistency(self) -> None:
        if 0.0 < self.TREG < 0.001:
            self.fail(f"TREG = {self.TREG} s must be 0 (no lag) or at least 0.001 s")
        if not self.GATMN < self.GATMX:
            self.fail(f"GATMN = {self.GATMN} pu must be below GATMX = {self.GATMX} pu")
        if not self.PMIN < self.PMAX:
            self.fail(f"PMIN = {self.PMIN} pu must be below PMAX = {self.PMAX} pu")
        points = curve_points(self)
        if not all(a[0] < b[0] and a[1] < b[1] for a, b in zip(points, points[1:])):
            self.fail(f"the gate-power curve must rise: G0 < G1 < G2 < 1 and 0 < P1 < P2 < P3 "
                      f"(or G1 = P1 = G2 = P2 = 0 for a straight line); got G0 = {self.G0}, "
                      f"G1 = {self.G1}, P1 = {self.P1}, G2 = {self.G2}, P2 = {self.P2}, "
                      f"P3 = {self.P3}")
        check_operating_point(self, points, self.Pm_0, "at rated speed")


def check_operating_point(p, points, power: float, where: str) -> float:
    """The gate that holds ``power`` out of the water column; a ParameterError unless that
    power lies within [PMIN, PMAX] and the gate within [GATMN, GATMX]."""
    if not p.PMIN <= power <= p.PMAX:
        p.fail(f"Pm_0 = {p.Pm_0} pu needs a turbine power of {power} pu {where}, outside "
               f"[PMIN, PMAX] = [{p.PMIN}, {p.PMAX}] pu")
    gate = gate_at_power(points, power)
    if not p.GATMN <= gate <= p.GATMX:
        p.fail(f"Pm_0 = {p.Pm_0} pu needs a gate of {gate} pu {where}, outside [GATMN, GATMX] "
               f"= [{p.GATMN}, {p.GATMX}] pu")
    return gate


class Wpidhy(Model):
    """PSS/E WPIDHY: droop on power, PID, rate-limited gate servo, gate-power curve, water
    column."""

    Parameters = WpidhyParameters
    figure = "PSS/E WPIDHY (Woodward PID hydro governor); the water column of eq. 8"
    inputs = (
        Port("speed", "pu", "rotor speed (1 = rated)", start=1.0, plausible=PLAUSIBLE_SPEED),
        Port("load_ref_change", "pu", "change of the load reference Pref", start=0.0),
        Port("elec_power", "pu", "electrical power (machine base), for the droop",
             start=_APPENDIX["Pm_0"]),
    )
    outputs = (Port("mech_power", "pu", "mechanical power (machine base)"),
               Port("gate", "pu", "gate opening (the servo's state clamped to "
                                  "[GATMN, GATMX])"),
               limit_flag_port(FLAGS))
    limit_flags = FLAGS
    states = (
        State("regulator", "pu", "REG (Pe - Pref - dL) through the lag TREG (held when "
                                 "TREG = 0)"),
        State("integral", "pu", "the PID's integral term (the gate demand at rest)"),
        State("derivative", "pu", "state of the PID's derivative term KD' s/(1 + s TA)"),
        State("gate_demand", "pu", "PID output after both TA lags: the gate demand"),
        State("gate_servo", "pu", "gate servo's state (the gate before its clamp)"),
        State("water", "pu", "water column state (3 Pg at rest)"),
    )
    setpoints = (State("Pref", "pu", "power reference holding the initial speed deviation"),)
    feedthrough = {"mech_power": ("speed",), "gate": (), "limit_flag": ()}
    switches = ("gate servo speed at VELMX", "gate servo speed at VELMN",
                "gate servo's state at GATMX", "gate servo's state at GATMN",
                "gate at G0", "gate at G1", "gate at G2")
    native = "wpidhy"
    symbols = {"w": ("speed",), "dL": ("load_ref_change",), "Pe": ("elec_power",),
               "x_r": ("regulator",), "I": ("integral",), "x_d": ("derivative",),
               "a": ("gate_demand",), "G": ("gate_servo",), "G_c": ("gate",),
               "x_w": ("water",), "Pm": ("mech_power",), "P_ref": ("Pref",)}
    terms = {"e": "PID input, the regulator's output less the speed deviation",
             "c": "PID output after the first TA lag",
             "P_g": "turbine power at the gate (the gate-power curve)",
             "P_w": "power out of the water column, before PMAX and PMIN",
             "P_e_ref": "power error, Pe - Pref - dL",
             "servo_error": "gate demand less the servo's state, a - G",
             "servo_speed": "servo speed before its limits, (a - G)/TB",
             "v_G": "servo speed within [VELMN, VELMX]",
             "P_lim": "the water column's power within [PMIN, PMAX]"}
    equations = (
        Equation("dw = w - 1", "speed deviation"),
        Equation("TREG*der(x_r) = REG*(Pe - P_ref - dL) - x_r",
                 "WPIDHY: regulator, droop on electrical power", when="TREG > 0"),
        Equation("e = x_r - dw", "WPIDHY: PID input", when="TREG > 0"),
        Equation("e = REG*(Pe - P_ref - dL) - dw", "WPIDHY: PID input, no lag",
                 when="TREG == 0"),
        Equation("der(I) = KI*e", "WPIDHY: PID, integral"),
        Equation("TA*der(x_d) = -((KD - TA*KP + TA**2*KI)/TA)*e - x_d",
                 "WPIDHY: PID, derivative KD' s/(1 + s TA)"),
        Equation("c = (KP - TA*KI)*e + I + x_d + ((KD - TA*KP + TA**2*KI)/TA)*e",
                 "WPIDHY: (KP + KI/s + KD s)/(1 + s TA) in partial fractions"),
        Equation("TA*der(a) = c - a", "WPIDHY: second TA lag, the gate demand"),
        Equation("der(G) = clip((a - G)/TB, VELMN, VELMX)", "WPIDHY: gate servo, velocity limits"),
        Equation("G_c = clip(G, GATMN, GATMX)", "WPIDHY: gate limits (wind-up)"),
        Equation("P_g = P1*(G_c - G0)/(G1 - G0) if G_c <= G1 else (P1 + (P2 - P1)*(G_c - G1)"
                 "/(G2 - G1) if G_c <= G2 else P2 + (P3 - P2)*(G_c - G2)/(1 - G2))",
                 "WPIDHY: gate-power curve through (G0, 0), (G1, P1), (G2, P2), (1, P3)"),
        Equation("(TW/2)*der(x_w) = 3*P_g - x_w", "WPIDHY: water column (1 - s TW)/(1 + s TW/2)"),
        Equation("P_w = x_w - 2*P_g", "WPIDHY: water column, its output (eq. 8)"),
        Equation("Pm = clip(P_w, PMIN, PMAX) - D*dw", "WPIDHY: power limits, turbine damping"),
        Equation("P_ref = Pe - dL - dw/REG", "at initialisation: x_r = dw (REG = 0: dw = 0)"),
        Equation("x_w = 3*(Pm_0 + D*dw)", "at initialisation: G = a = I, the curve's inverse of "
                                          "Pm_0 + D dw, holds Pm_0"),
        Equation("limit_flag = 16 if G > GATMX or G < GATMN or P_w > PMAX or P_w < PMIN else 0",
                 "limits passed (not in PSS/E)"),
    )
    diagram = Diagram((
        function("w - 1", "speed", "dw", "speed deviation"),
        function("Pe - P_ref - dL", "elec_power load_ref_change", "P_e_ref", "power error"),
        transfer("REG/(1 + TREG*s)", "P_e_ref", "regulator", "regulator (droop)"),
        summing("+regulator -dw", "e", caption="PID input"),
        transfer("(KP + KI/s + KD*s)/(1 + TA*s)**2", "e", "gate_demand", "PID"),
        summing("+gate_demand -gate_servo", "servo_error"),
        transfer("1/TB", "servo_error", "servo_speed", "gate servo"),
        limiter("VELMN", "VELMX", "servo_speed", "v_G", "velocity limits"),
        transfer("1/s", "v_G", "gate_servo", "gate servo"),
        limiter("GATMN", "GATMX", "gate_servo", "gate", "gate limits"),
        function("", "gate", "P_g", "gate-power curve NGV"),
        transfer("(1 - TW*s)/(1 + TW/2*s)", "P_g", "P_w", "water column (eq. 8)"),
        limiter("PMIN", "PMAX", "P_w", "P_lim", "power limits"),
        function("P_lim - D*dw", "P_lim dw", "mech_power", "turbine damping"),
        function("", "gate_servo P_w", "limit_flag", "limit flag"),
    ))

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        self._points = curve_points(p)
        self._kp = p.KP - p.TA * p.KI  # KP' of the partial fractions
        self._kd = (p.KD - p.TA * p.KP + p.TA * p.TA * p.KI) / p.TA  # KD' / TA
        lags = min(p.TA, p.TB, 0.5 * p.TW)
        self._max_step = 0.5 * (min(p.TREG, lags) if p.TREG > 0.0 else lags)

    def initialize(self, u):
        p = self.p
        speed, load_ref_change, elec_power = u
        dw = speed - 1.0
        if p.REG == 0.0:
            if abs(dw) > 1e-12:
                raise ParameterError("WPIDHY: with REG = 0 the initial speed must be 1 pu")
            self.Pref = elec_power - load_ref_change
        else:
            self.Pref = elec_power - load_ref_change - dw / p.REG
        power = p.Pm_0 + p.D * dw
        gate = check_operating_point(p, self._points, power, f"at speed {speed} pu")
        return (dw, gate, 0.0, gate, gate, 3.0 * power_at_gate(self._points, gate))

    def _servo_speed(self, x):
        return (x[3] - x[4]) / self.p.TB

    def _gate(self, servo):
        p = self.p
        return min(max(servo, p.GATMN), p.GATMX)

    def derivatives(self, x, u):
        p = self.p
        speed, load_ref_change, elec_power = u
        regulator, integral, derivative, demand, servo, water = x
        droop = p.REG * (elec_power - self.Pref - load_ref_change)
        e = (regulator if p.TREG > 0.0 else droop) - (speed - 1.0)
        command = self._kp * e + integral + derivative + self._kd * e
        rate = min(max(self._servo_speed(x), p.VELMN), p.VELMX)
        turbine = power_at_gate(self._points, self._gate(servo))
        return ((droop - regulator) / p.TREG if p.TREG > 0.0 else 0.0,
                p.KI * e, (-self._kd * e - derivative) / p.TA, (command - demand) / p.TA, rate,
                (3.0 * turbine - water) / (0.5 * p.TW))

    def event_indicators(self, x, u):
        p = self.p
        rate = self._servo_speed(x)
        gate = self._gate(x[4])
        return (rate - p.VELMX, rate - p.VELMN, x[4] - p.GATMX, x[4] - p.GATMN,
                gate - p.G0, gate - p.G1, gate - p.G2)

    def max_step(self, u):
        return self._max_step

    def output(self, x, u):
        p = self.p
        servo = x[4]
        gate = self._gate(servo)
        water = x[5] - 2.0 * power_at_gate(self._points, gate)
        power = min(max(water, p.PMIN), p.PMAX) - p.D * (u[0] - 1.0)
        beyond = servo > p.GATMX or servo < p.GATMN or water > p.PMAX or water < p.PMIN
        return (power, gate, DEMAND_BEYOND if beyond else 0.0)
