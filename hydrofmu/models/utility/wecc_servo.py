"""What the WECC hydro governors share (PSLF's gpwscc and g2wscc, CGMES's GovHydroPID and
GovHydroDD, PSS/E's WSHYGP and WSHYDD): the droop's feedback, the gate servo, the backlash, the
gate-power curve and the turbine, after a governor that turns the speed into the gate demand
CV (a PID in gpwscc, a double derivative in g2wscc)::

    feedback   F = CV (Tt = 0)  or  F = Pe MBASE/Trate through 1/(1 + s Tt)  (Tt > 0)
    gate       v = Kg/(1 + s Tp) (CV - Gv) within [Velclose, Velopen] (without wind-up),
               dG/dt = v,  G in [Pmin, Pmax] without wind-up       (G: the gate demanded)
    backlash   Gv follows G with a play of +-db2/Trate              (db2 in MW)
    curve      Pgv = NGV(Gv): straight lines through (0, 0), (Gv1, Pgv1), ..., (1, 1)
    turbine    Pt = (1 + s Aturb Tturb)/(1 + s Bturb Tturb) Pgv,   Pm = Trate/MBASE Pt

The governor's states come first, then these four: the velocity v (its lag), the gate demand
G, the gate Gv after the backlash and the turbine's lag y. **The curve**: up to six points,
used up to the last one not (0, 0) (the rest are PSLF's padding); (0, 0) begins the curve when
Gv1 > 0 and (1, 1) closes it when the last gate is below 1, as CGMES's texts say (both
"assumed"); all twelve values 0 is the straight line Pgv = Gv. Gates must rise and powers must
not fall (a flat segment at no load is PSLF's own: WECC's records put the no-load gate at Gv1
with Pgv1 = 0). Beyond its ends the curve goes on with its first and last segments. CGMES's
"default hydro curve" for Gv1 < 0 is defined nowhere: the gates must be at least 0.

**Where the tools differ.** PSS/E's WSHYGP and WSHYDD diagrams are reproduced in OPAL-RT's
ePHASORsim library, which draws this back end alike in both; it is followed block for block:
the velocity lag and the gate integrator without wind-up, the backlash inside the servo's loop
(Gv fed back), the curve, the turbine lead-lag and Trate/MBASE, the power transducer on Pe
turned onto Trate. CGMES lets Tp = 0 bypass the servo's lag; here Tp must be above 0 (give a
small value for no lag, as PowerWorld raises it to the time step), so that no output depends
on an input at the same instant; Tt and Tturb may be 0. The backlash starts centred.
``limit_flag`` reports the gate demand held on Pmax or Pmin with the velocity pushing further.
"""
from __future__ import annotations

import math
from abc import abstractmethod

from ...plant import PlantDataSheet, per_unit
from ..base import PLAUSIBLE_SPEED, Model, Port, State
from ..governors.mechanical import MechanicalHydraulicGovernorParameters
from ..limits import DEMAND_BEYOND, demand_flag, limit_flag_port, reversal_on_limit
from ...params import parameter
from ..ranges import (CLOSING_RATE, DROOP, GATE_LIMIT, GATE_MAXIMUM, OPENING_RATE,
                      REGULATION_GAIN, SERVO_TIME, TRANSDUCER_TIME,
                      TURBINE_COEFFICIENT_POSITIVE)
from ..schematic import Equation, function, summing, transfer
from .pslf import PslfBase, PslfModel, curve_point, gate_follows, interpolate

CURVE = tuple(f"{k}{i}" for i in range(1, 7) for k in ("Gv", "Pgv"))
"""the curve's twelve parameters, in PSLF's order"""

ONTO_LIMIT = 1e-6
"""The fraction of the velocity range [Velclose, Velopen] within which the lag counts as on a
limit it pushes on to: held there (its rate 0), the limit's event indicator crossing at the
band's edge, and the state put on the limit by the projection at each event (and after each
co-simulation sub-step) from twice as far, since a root finder stops just short of the edge.
A limit tested on the state alone flips with a unit of rounding, and a model-exchange solver
moves a held state by that much (-0.09999999999999999 for -0.1) and by its Jacobian's
difference quotients (CVode's: 1.5e-8 of the state): the free lag, pulled back at once, met
the limit again and again (fmpy's CVode over the tests' 8 s, G2WSCC: 4,300 events at a
relative tolerance of 1e-5, 130,000 at 1e-10, 42 s; with the band, 89 and 8, 0.2 s, the
results at 1e-10 the same to 1.5e-9 pu). The band, 2e-7 pu/s for limits of +-0.1 pu/s, holds
those increments and is far below what a gate's rate is known to."""

SERVO_FLAGS = {DEMAND_BEYOND: "the governor demands a gate beyond Pmin or Pmax (the gate demand "
                              "is held at the limit, without wind-up; the governor's integrator "
                              "is not)"}
FILTER_TIME, DERIVATIVE_TIME = 0.05, 0.1
"""s: Td and Tf of the defaults, which the Appendix plant has no meaning for"""


def plant_values(sheet: PlantDataSheet) -> dict[str, float]:
    """The constants of the back end of a plant: its Fig. 13 governor's droop, servo and
    limits, its penstock as the turbine lead-lag (Tturb = Tw, Aturb = -1, Bturb = 0.5: the
    ideal water column), its Fig. 2 turbine at rest (friction included) as the curve on Trate:
    Gv1 the no-load gate with Pgv1 = 0, four gates evenly between it and 1, Gv6 = 1; Td and Tf,
    which the plant has no meaning for; Pm_0 its power at the rated gate (machine base)."""
    pu = per_unit(sheet)
    g = MechanicalHydraulicGovernorParameters.from_plant(sheet)
    f = pu.penstock.f
    trate, mbase = sheet.turbine.rated_power, sheet.generator.rated_mva

    def power(gate):  # machine base; the Fig. 2 turbine at rest: 1 = h + f q^2, q = G sqrt(h)
        flow = gate / math.sqrt(1.0 + f * gate * gate)
        return pu.At * (flow / gate) ** 2 * (flow - pu.q_nl)

    g1 = pu.q_nl / math.sqrt(1.0 - f * pu.q_nl ** 2)  # q = qNL: no power
    gates = [g1 + k * (1.0 - g1) / 5.0 for k in range(5)] + [1.0]
    curve = {}
    for i, gate in enumerate(gates, start=1):
        curve[f"Gv{i}"] = gate
        curve[f"Pgv{i}"] = 0.0 if i == 1 else power(gate) * mbase / trate
    return {"Trate": trate, "Pmax": g.GMAX, "Pmin": g.GMIN, "R": g.Rp, "Td": FILTER_TIME,
            "Tf": DERIVATIVE_TIME, "Tp": g.Tp, "Velopen": g.MXGTOR, "Velclose": g.MXGTCR,
            "Kg": 1.0 / g.Tg, "Tturb": pu.penstock.Tw, "Aturb": -1.0, "Bturb": 0.5, "Tt": 0.0,
            **curve, "Pm_0": power(pu.gate_rated), "MBASE": mbase}


_SPECS = {
    "Pmax": dict(unit="pu", **GATE_MAXIMUM, description="maximum gate opening"),
    "Pmin": dict(unit="pu", **GATE_LIMIT, description="minimum gate opening"),
    "R": dict(unit="pu", **DROOP, description="permanent droop"),
    "Tf": dict(unit="s", **SERVO_TIME, description="derivative filter time constant"),
    "Tp": dict(unit="s", **SERVO_TIME, description="gate servo (pilot) time constant"),
    "Velopen": dict(unit="pu/s", **OPENING_RATE, description="maximum gate opening velocity"),
    "Velclose": dict(unit="pu/s", **CLOSING_RATE,
                     description="maximum gate closing velocity (negative)"),
    "Kg": dict(unit="1/s", ge=0.001, le=1000.0, description="gate servo gain"),
    "Tturb": dict(unit="s", **TRANSDUCER_TIME, description="turbine time constant (0: none)"),
    "Aturb": dict(unit="1", **REGULATION_GAIN, description="turbine numerator multiplier"),
    "Bturb": dict(unit="1", **TURBINE_COEFFICIENT_POSITIVE,
                  description="turbine denominator multiplier"),
    "Tt": dict(unit="s", **TRANSDUCER_TIME,
               description="power transducer time constant (0: the droop feeds back the "
                           "governor output CV; above 0 the electrical power)"),
}
"""unit, range and meaning of the back end's parameters (and the derivative filter's Tf)"""


def servo_parameter(name: str, defaults: dict[str, float]) -> float:
    """A parameter of the back end (or the curve's ``Gv<i>``, ``Pgv<i>``), its default from
    ``defaults``."""
    if name in CURVE:
        return curve_point(name, defaults[name], "on Trate")
    return parameter(defaults[name], **_SPECS[name])


def curve_points(p) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The curve's points (gates, powers) of ``p`` (anything with Gv1..Pgv6): the points given,
    up to the last one not (0, 0), with (0, 0) before them when Gv1 > 0 and (1, 1) after them
    when the last gate is below 1; (0, 0), (1, 1) when all twelve values are 0."""
    values = [getattr(p, name) for name in CURVE]
    used = max((k + 1 for k in range(6) if values[2 * k] or values[2 * k + 1]), default=0)
    gates, powers = list(values[0:2 * used:2]), list(values[1:2 * used:2])
    if not used or gates[0] > 0.0:
        gates.insert(0, 0.0)
        powers.insert(0, 0.0)
    if gates[-1] < 1.0:
        gates.append(1.0)
        powers.append(1.0)
    return tuple(gates), tuple(powers)


class WeccServoParameters(PslfBase):
    """The curve and the checks of the back end, for a PSLF parameter set with its fields."""

    def curve(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return curve_points(self)

    def initial_gate(self) -> float:
        """The gate at rest with Pm_0: the curve's inverse at Pm_0 MBASE/Trate, on the first
        segment whose power rises through it (the last one continued above its end)."""
        gates, powers = self.curve()
        power = self.Pm_0 * self.MBASE / self.turbine_base
        for k in range(1, len(gates)):
            if powers[k] > powers[k - 1] and (power <= powers[k] or k == len(gates) - 1):
                return gates[k - 1] + (gates[k] - gates[k - 1]) * (power - powers[k - 1]) \
                    / (powers[k] - powers[k - 1])
        return math.nan  # the curve does not rise: check_servo says so

    def check_servo(self) -> None:
        self.check_dead_bands_and_gate_limits()
        gates, powers = self.curve()
        for k in range(1, len(gates)):
            if not (gates[k] > gates[k - 1] and powers[k] >= powers[k - 1]):
                self.fail(f"the gate-power curve must rise in gate and not fall in power from "
                          f"({gates[k - 1]}, {powers[k - 1]}) to ({gates[k]}, {powers[k]}) pu "
                          "((0, 0) begins it, (1, 1) closes it)")
        if not powers[-1] > powers[0]:
            self.fail("the gate-power curve gives one power at every gate: expected it to rise")
        power = self.Pm_0 * self.MBASE / self.turbine_base
        if not powers[0] <= power:
            self.fail(f"Pm_0 = {self.Pm_0} pu is below the curve's lowest power "
                      f"{powers[0]} pu (on Trate)")

    def check_initial_gate(self) -> None:
        gate = self.initial_gate()
        if math.isnan(gate):
            self.fail(f"Pm_0 = {self.Pm_0} pu is above the curve's highest power "
                      f"{self.curve()[1][-1]} pu (on Trate), where it no longer rises")
        if not self.Pmin <= gate <= self.Pmax:
            self.fail(f"the gate that Pm_0 = {self.Pm_0} pu needs, {gate:.6g} pu, must lie "
                      f"within [Pmin, Pmax] = [{self.Pmin}, {self.Pmax}] pu")


def servo_ports(pm_0: float):
    """(inputs, outputs) of a WECC governor."""
    inputs = (
        Port("speed", "pu", "rotor speed (1 = rated)", start=1.0, plausible=PLAUSIBLE_SPEED),
        Port("load_ref_change", "pu", "change of the load reference Pref", start=0.0),
        Port("elec_power", "pu", "electrical power, machine base (the droop's feedback when "
                                 "Tt > 0)", start=pm_0),
    )
    outputs = (Port("mech_power", "pu", "mechanical power (machine base)"),
               Port("gate", "pu", "gate opening Gv seen by the turbine (after the backlash)"),
               limit_flag_port(SERVO_FLAGS))
    return inputs, outputs


SERVO_FEEDTHROUGH = {"mech_power": (), "gate": (), "limit_flag": ()}
"""no output moves with an input at the same instant (each model declares it as its own)"""
SERVO_STATES = (
    State("gate_velocity", "pu/s", "gate velocity v of the servo's lag"),
    State("gate_servo", "pu", "gate demand G, within [Pmin, Pmax]"),
    State("gate_position", "pu", "gate Gv after the backlash"),
    State("turbine", "pu", "turbine lead-lag state (Pgv at rest; held when Tturb = 0)"),
)
SERVO_SWITCHES = ("gate velocity reaching Velopen, or its lag's input turning back there",
                  "gate velocity reaching Velclose, or its lag's input turning back there",
                  "gate velocity reversing while the gate demand is on a limit",
                  "gate demand at Pmax", "gate demand at Pmin",
                  "backlash taken up on the opening side",
                  "backlash taken up on the closing side",
                  "speed deviation at the dead band's upper edge",
                  "speed deviation at the dead band's lower edge",
                  *(f"gate at the curve's point {k}" for k in range(1, 7)))
SERVO_SYMBOLS = {"w": ("speed",), "dL": ("load_ref_change",), "Pe": ("elec_power",),
                 "v": ("gate_velocity",), "G": ("gate_servo",),
                 "G_v": ("gate_position", "gate"), "y": ("turbine",), "Pm": ("mech_power",),
                 "P_ref": ("Pref",)}
SERVO_HEAD_EQUATIONS = (
    Equation("dw = w - 1", "speed deviation"),
    Equation("d_1 = db1/fnom", "PSLF: db1 in Hz"),
    Equation("dw_d = dw - d_1 if dw > d_1 else dw + d_1 if dw < -d_1 else 0",
             "PSLF: intentional dead band (without a jump, Eps = 0)"),
    Equation("k = Trate/MBASE if Trate > 0 else 1", "PSLF: turbine base"),
)
SERVO_EQUATIONS = (
    Equation("Tp*der(v) = Kg*(CV - G_v) - v", "WECC servo: gate servo lag, within "
             "[Velclose, Velopen] without wind-up"),
    Equation("Velclose <= v <= Velopen", "WECC servo: velocity limits"),
    Equation("der(G) = 0 if G >= Pmax and v > 0 or G <= Pmin and v < 0 else v",
             "WECC servo: gate demand within [Pmin, Pmax], without wind-up"),
    Equation("b = db2/(Trate if Trate > 0 else MBASE)", "PSLF: db2 in MW"),
    Equation("der(G_v) = der(G) if G - G_v >= b and der(G) > 0 or G - G_v <= -b and "
             "der(G) < 0 else 0", "WECC servo: backlash, |G - G_v| <= b", when="b > 0"),
    Equation("G_v = G", "no unintentional dead band", when="b == 0"),
    Equation("P_gv = P_a + (P_b - P_a)*(G_v - G_a)/(G_b - G_a)", "WECC servo: gate-power "
             "curve, straight between its points (0, 0), (Gv1, Pgv1), ..., (Gv6, Pgv6), (1, 1)",
             when="Gv1 + Pgv1 + Gv2 + Pgv2 + Gv3 + Pgv3 + Gv4 + Pgv4 + Gv5 + Pgv5 + Gv6 + Pgv6 "
                  "> 0"),
    Equation("P_gv = G_v", "WECC servo: the straight curve",
             when="Gv1 == Pgv1 == Gv2 == Pgv2 == Gv3 == Pgv3 == Gv4 == Pgv4 == Gv5 == Pgv5 "
                  "== Gv6 == Pgv6 == 0"),
    Equation("Bturb*Tturb*der(y) = P_gv - y", "WECC servo: turbine lag", when="Tturb > 0"),
    Equation("P_t = y + Aturb/Bturb*(P_gv - y)", "WECC servo: turbine (1 + s Aturb Tturb)/(1 "
             "+ s Bturb Tturb)", when="Tturb > 0"),
    Equation("P_t = P_gv", "no turbine lead-lag", when="Tturb == 0"),
    Equation("Pm = k*P_t", "WECC servo: Trate/MBASE"),
    Equation("Eps = 0", "the dead band's hysteresis: not modelled (refused unless 0)"),
    Equation("G_v = G_a + (G_b - G_a)*(Pm_0/k - P_a)/(P_b - P_a)",
             "at initialisation: the curve's inverse on the first segment rising through "
             "Pm_0/k"),
    Equation("limit_flag = 16 if G >= Pmax and v > 0 or G <= Pmin and v < 0 else 0",
             "limits passed (not in PSLF)"),
)
SERVO_TERMS = {"F": "the droop's feedback, CV (Tt = 0) or the power (Tt > 0)",
               "servo_error": "CV - G_v",
               "P_gv": "power of the gate on the curve", "P_t": "turbine power on Trate",
               "droop": "R F",
               "G_a": "gate of the curve's point at or below G_v (the first one below the "
                      "curve)",
               "P_a": "power of that point", "G_b": "gate of the next point",
               "P_b": "power of the next point"}
SERVO_HEAD_BLOCKS = (
    function("w - 1", "speed", "dw", "speed deviation"),
    function("dw - d_1 if dw > d_1 else dw + d_1 if dw < -d_1 else 0", "dw", "dw_d",
             "dead band db1"),
    transfer("1/(k*(1 + Tt*s))", "elec_power", "power_filter", "power transducer"),
    function("CV if Tt == 0 else x_t", "CV power_filter", "F", "droop's feedback"),
    transfer("R", "F", "droop", "permanent droop"),
)
SERVO_BLOCKS = (
    summing("+CV -gate_position", "servo_error", caption="servo error"),
    transfer("Kg/(1 + Tp*s)", "servo_error", "gate_velocity", "gate servo, velocity "
             "within [Velclose, Velopen]", low="Velclose", high="Velopen"),
    transfer("1/s", "gate_velocity", "gate_servo", "gate demand", low="Pmin", high="Pmax"),
    function("", "gate_servo", "gate_position", "backlash, |G - Gv| <= b"),
    function("", "gate_position", "P_gv", "gate-power curve"),
    transfer("(1 + Aturb*Tturb*s)/(1 + Bturb*Tturb*s)", "P_gv", "P_t", "turbine"),
    transfer("k", "P_t", "mech_power", "Trate/MBASE"),
    function("", "gate_servo gate_velocity", "limit_flag", "limit flag"),
)


class WeccGovernor(PslfModel, Model):
    """The back end of a WECC governor; a subclass gives the governor: ``_governor(x, u)``
    (its states' rates and CV), ``_governor_initial(u, gate)`` (its states at rest, setting
    Pref) and ``_governor_times()`` (its time constants for the sub-step)."""

    limit_flags = SERVO_FLAGS
    setpoints = (State("Pref", "pu", "load reference holding Pm_0 at the initial speed"),)
    switches = SERVO_SWITCHES
    native_constants = {"HF_ONTO_LIMIT": ONTO_LIMIT}

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        self._set_pslf_constants()
        self._v = len(self.states) - len(SERVO_STATES)  # the index of the velocity
        self._near = ONTO_LIMIT * (p.Velopen - p.Velclose)  # the band on a velocity limit
        interior = set(self._curve[0][1:-1])
        self._breaks = tuple(getattr(p, f"Gv{k}") if getattr(p, f"Gv{k}") in interior
                             else None for k in range(1, 7))
        times = [t for t in (*self._governor_times(), p.Tp, p.Bturb * p.Tturb, 1.0 / p.Kg)
                 if t > 0.0]
        self._max_step = 0.5 * min(times)

    @abstractmethod
    def _governor(self, x, u):
        """(the governor's states' rates, CV) at the state x."""

    @abstractmethod
    def _governor_initial(self, u, gate):
        """The governor's states at rest holding ``gate`` (sets Pref)."""

    @abstractmethod
    def _governor_times(self):
        """The governor's time constants (those above 0 bound the sub-step)."""

    def _curve_power(self, gate):
        return interpolate(*self._curve, gate)

    def initialize(self, u):
        gate = self.p.initial_gate()
        return (*self._governor_initial(u, gate), 0.0, gate, gate, self._curve_power(gate))

    def _velocity(self, x):
        """The gate velocity v, the lag's state within the velocity limits (an RK4 stage may
        carry the state past them)."""
        p, v = self.p, x[self._v]
        return p.Velopen if v > p.Velopen else p.Velclose if v < p.Velclose else v

    def derivatives(self, x, u):
        p, i = self.p, self._v
        rates, output = self._governor(x, u)
        velocity = self._velocity(x)
        d_velocity = (p.Kg * (output - x[i + 2]) - x[i]) / p.Tp
        if (x[i] >= p.Velopen - self._near and d_velocity > 0.0) \
                or (x[i] <= p.Velclose + self._near and d_velocity < 0.0):
            d_velocity = 0.0
        servo, gate = x[i + 1], x[i + 2]
        rate = velocity
        if (servo >= p.Pmax and rate > 0.0) or (servo <= p.Pmin and rate < 0.0):
            rate = 0.0
        follows = gate_follows(servo, gate, rate, self._play, self._taken_up)
        turbine = 0.0
        if p.Tturb > 0.0:
            turbine = (self._curve_power(gate) - x[i + 3]) / (p.Bturb * p.Tturb)
        return (*rates, d_velocity, rate, rate if follows else 0.0, turbine)

    def limit(self, x, u):
        """The velocity within its limits (and on one it is within twice the band of
        :data:`ONTO_LIMIT` of while the lag's input pushes it on: a root finder stops short of
        the band's edge), the gate demand within [Pmin, Pmax] and the gate within
        the backlash's play of it."""
        p, i = self.p, self._v
        _, output = self._governor(x, u)
        demand, v, near = p.Kg * (output - x[i + 2]), x[i], 2.0 * self._near  # from short
        velocity = p.Velopen if v > p.Velopen or (v >= p.Velopen - near and demand > v) else \
            p.Velclose if v < p.Velclose or (v <= p.Velclose + near and demand < v) else v
        servo = min(max(x[i + 1], p.Pmin), p.Pmax)
        gate = min(max(x[i + 2], servo - self._play), servo + self._play)
        return (*x[:i], velocity, servo, gate, x[i + 3])

    def event_indicators(self, x, u):
        p, i = self.p, self._v
        _, output = self._governor(x, u)
        demand = p.Kg * (output - x[i + 2])
        velocity = self._velocity(x)
        servo, gate = x[i + 1], x[i + 2]
        play, band, dw = self._taken_up, self._band, u[0] - 1.0
        # each velocity limit one indicator, never 0 while the lag is held on it (an importer's
        # root finder sees no sign change of an indicator that sits at 0): the distance to
        # the band on the limit off it, the lag's input less the velocity (pushing further:
        # < 0) in it
        near = self._near
        return (p.Velopen - near - x[i] if x[i] < p.Velopen - near else x[i] - demand,
                x[i] - p.Velclose - near if x[i] > p.Velclose + near else demand - x[i],
                reversal_on_limit(velocity, servo, p.Pmin, p.Pmax),
                servo - p.Pmax, servo - p.Pmin,
                servo - gate - play if play > 0.0 else 1.0,
                servo - gate + play if play > 0.0 else 1.0,
                dw - band if band > 0.0 else 1.0, dw + band if band > 0.0 else 1.0,
                *(1.0 if b is None else gate - b for b in self._breaks))

    def max_step(self, u):
        return self._max_step

    def output(self, x, u):
        p, i = self.p, self._v
        power = self._curve_power(x[i + 2])
        if p.Tturb > 0.0:
            power = x[i + 3] + p.Aturb / p.Bturb * (power - x[i + 3])
        return (self._power_base * power, x[i + 2],
                demand_flag(x[i + 1], self._velocity(x), p.Pmin, p.Pmax))
