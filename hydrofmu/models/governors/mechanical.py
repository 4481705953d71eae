"""Mechanical-hydraulic governor with transient droop (the paper's Fig. 13, sec. 3.1).

A two-stage hydraulic position servo moves the gate. In the standard reading of Fig. 13 (as in
PSS/E IEEEG3 and PSLF HYGOV4)::

    error  e  = (speed_ref - speed) - Rp (G - G_ref) - Rt (G - z)
    pilot     Tp dv/dt = e / Tg - v                 (pilot valve and servomotor, Tp; servo Tg)
    rate      v_lim = min(max(v, MXGTCR), MXGTOR)   (gate closing / opening rate limits)
              with pilot_limited = 1, v itself is held inside [MXGTCR, MXGTOR]
    gate      dG/dt = v_lim, held inside [GMIN, GMAX] without wind-up
    dashpot   TR dz/dt = G - z                      (so Rt (G - z) = Rt TR s/(1 + TR s) G)

``G_ref`` is the load reference expressed as the gate opening at reference speed; it is set at
initialisation so that the governor holds ``gate_0`` at the initial speed, and shifted by the
input ``load_ref_change``. In steady state ``speed_ref - speed = Rp (G - G_ref)``: the speed
regulation is the permanent droop Rp. Gate rates are fractions of full stroke per second; the
closing rate is negative, as the paper writes it.

The non-windup gate limit: the gate velocity is zero while the gate sits on a limit and the
demand pushes further out, so the gate leaves the limit as soon as the demand reverses.

Where the rate limits act is a reading of the figure. By default (``pilot_limited = 0``) they
limit the gate's velocity after the pilot lag, whose state runs on beyond them (as Fig. 18,
whose pilot drives servos of different rates, needs). With ``pilot_limited = 1`` the pilot lag
itself is held at MXGTOR and MXGTCR (a non-windup lag: its state stops at a limit and leaves it
as soon as its input turns back), as PSS/E's IEEEG3 draws it; after a rate-limited movement
the gate then leaves the limit up to MXGTOR Tp earlier. Below the rate limits the two agree.
PSS/E's whole IEEEG3, the unit ``ieeeg3``, shares this servo (:func:`servo_rates`).
"""
from __future__ import annotations

from dataclasses import dataclass

from ...params import Parameters, parameter
from ...plant import PlantDataSheet, appendix_plant
from ..base import PLAUSIBLE_SPEED, Model, Port, State
from ..ranges import (CLOSING_RATE, DROOP, GATE_LIMIT, GATE_MAXIMUM, OPENING_RATE, RESET_TIME,
                     SERVO_TIME)
from ..limits import GOVERNOR_FLAG_PORT, GOVERNOR_FLAGS, demand_flag, reversal_on_limit
from ..schematic import Diagram, Equation, function, limiter, summing, transfer

_SHEET = appendix_plant()
_GOV = _SHEET.governor


def _appendix(name: str) -> float:
    """A governor setting of the Appendix plant (validated with the rest by the dataclass)."""
    return _GOV[name]["value"]


def check_gate_limits(p: Parameters, gate: float | None = None, what: str = "gate_0") -> None:
    """GMIN < GMAX, and the initial gate between them: every governor's constraint.

    ``gate`` is the initial gate when it is not the parameter ``gate_0`` (``what`` says where
    it comes from)."""
    if not p.GMIN < p.GMAX:
        p.fail(f"GMIN = {p.GMIN} pu must be below GMAX = {p.GMAX} pu")
    gate = p.gate_0 if gate is None else gate
    if not p.GMIN <= gate <= p.GMAX:
        p.fail(f"{what} = {gate:.6g} pu must lie within [GMIN, GMAX] = [{p.GMIN}, {p.GMAX}] pu")


def gate_reference(p: Parameters, speed: float, speed_ref: float,
                   load_ref_change: float) -> float:
    """The load reference (gate at reference speed) that holds ``gate_0`` at this speed."""
    offset = (speed_ref - speed) / p.Rp if p.Rp > 0 else 0.0
    return p.gate_0 - offset - load_ref_change


def servo_rates(servo: tuple, error: float, v: float, gate: float, z: float) -> tuple:
    """Fig. 13 from the speed error ``e`` on: the rates of the pilot velocity v, the gate G and
    the dashpot state z, for ``servo = (Tp, Tg, TR, rate_open, rate_close, gate_max, gate_min,
    pilot_limited)``::

        Tp dv/dt = e / Tg - v        (with pilot_limited, held inside [rate_close, rate_open])
        dG/dt = clip(v, rate_close, rate_open), 0 while on a gate limit pushing out
        TR dz/dt = G - z

    The Fig. 13 governor (MXGTOR, MXGTCR, GMAX, GMIN) and PSS/E's IEEEG3 (UO, UC, PMAX, PMIN)
    share it; each forms its own error."""
    Tp, Tg, TR, rate_open, rate_close, gate_max, gate_min, pilot_limited = servo
    rate = rate_open if v > rate_open else rate_close if v < rate_close else v
    if (gate >= gate_max and rate > 0.0) or (gate <= gate_min and rate < 0.0):
        rate = 0.0
    pilot = (error / Tg - v) / Tp
    if pilot_limited and ((v >= rate_open and pilot > 0.0) or (v <= rate_close and pilot < 0.0)):
        pilot = 0.0
    return (pilot, rate, (gate - z) / TR)


def servo_limit(servo: tuple, v: float, gate: float) -> tuple[float, float]:
    """The pilot velocity (with pilot_limited) and the gate projected onto their limits."""
    _, _, _, rate_open, rate_close, gate_max, gate_min, pilot_limited = servo
    if pilot_limited:
        v = rate_open if v > rate_open else rate_close if v < rate_close else v
    return v, gate_max if gate > gate_max else gate_min if gate < gate_min else gate


def servo_event_indicators(servo: tuple, v: float, gate: float) -> tuple:
    """Where :func:`servo_rates` switches: the pilot velocity at each rate limit, its reversal
    while the gate is on a limit (the gate leaves it), the gate at each limit."""
    _, _, _, rate_open, rate_close, gate_max, gate_min, _ = servo
    return (v - rate_open, v - rate_close, reversal_on_limit(v, gate, gate_min, gate_max),
            gate - gate_max, gate - gate_min)


@dataclass(frozen=True)
class MechanicalHydraulicGovernorParameters(Parameters):
    """Fig. 13 governor; defaults: the Appendix plant's governor data."""

    label = "mechanical-hydraulic governor"
    Rp: float = parameter(_appendix("Rp"), unit="pu", **DROOP, description="permanent droop")
    Rt: float = parameter(_appendix("Rt"), unit="pu", **DROOP, description="transient droop")
    TR: float = parameter(_appendix("TR"), unit="s", **RESET_TIME,
                          description="dashpot (reset) time constant")
    Tp: float = parameter(_appendix("Tp"), unit="s", **SERVO_TIME,
                          description="pilot valve and servomotor time constant")
    Tg: float = parameter(_appendix("Tg"), unit="s", **SERVO_TIME,
                          description="main servo time constant (servo gain Q = 1/Tg)")
    MXGTOR: float = parameter(_appendix("MXGTOR"), unit="pu/s", **OPENING_RATE,
                              description="maximum gate opening rate")
    MXGTCR: float = parameter(_appendix("MXGTCR"), unit="pu/s", **CLOSING_RATE,
                              description="maximum gate closing rate (negative)")
    GMAX: float = parameter(_appendix("GMAX"), unit="pu", **GATE_MAXIMUM,
                            description="maximum gate limit")
    GMIN: float = parameter(_appendix("GMIN"), unit="pu", **GATE_LIMIT,
                            description="minimum gate limit")
    gate_0: float = parameter(_SHEET.turbine.rated_gate, unit="pu", **GATE_LIMIT,
                              description="gate opening held at initialisation")
    pilot_limited: float = parameter(0.0, unit="1",
                                     description="where the rate limits act (1: the pilot lag "
                                                 "itself is held at them, as in PSS/E's IEEEG3)",
                                     choices={0: "rate limits on the gate's velocity",
                                              1: "on the pilot lag"})

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "MechanicalHydraulicGovernorParameters":
        """The governor section of a data sheet (units checked), holding the rated gate."""
        settings = dict(sheet.governor)
        settings.setdefault("gate_0", {"value": sheet.turbine.rated_gate, "unit": "pu"})
        return cls.from_mapping(settings, source=f"{sheet.source} [governor]")

    def check_consistency(self) -> None:
        check_gate_limits(self)


class MechanicalHydraulicGovernor(Model):
    """Fig. 13: pilot and main servo, rate and gate limits, permanent and transient droop."""

    Parameters = MechanicalHydraulicGovernorParameters
    figure = "Fig. 13, sec. 3.1"
    inputs = (
        Port("speed", "pu", "rotor speed (1 = rated)", start=1.0, plausible=PLAUSIBLE_SPEED),
        Port("speed_ref", "pu", "speed reference", start=1.0, plausible=PLAUSIBLE_SPEED),
        Port("load_ref_change", "pu", "change of the load reference (gate at reference speed)",
             start=0.0),
    )
    outputs = (Port("gate", "pu", "gate opening (1 = fully open)"), GOVERNOR_FLAG_PORT)
    limit_flags = GOVERNOR_FLAGS
    states = (
        State("pilot_velocity", "pu/s", "gate velocity demanded by the pilot servo"),
        State("gate_position", "pu", "gate position"),
        State("dashpot_gate", "pu", "gate position through the dashpot lag TR"),
    )
    setpoints = (State("gate_ref", "pu", "load reference: gate opening at reference speed"),)
    feedthrough = {"gate": (), "limit_flag": ()}
    switches = ("pilot velocity at the opening rate limit MXGTOR",
                "pilot velocity at the closing rate limit MXGTCR",
                "pilot velocity reversing while the gate is on a limit (it leaves the limit)",
                "gate at GMAX", "gate at GMIN")
    native = "governor_mechanical"
    symbols = {"w": ("speed",), "w_ref": ("speed_ref",), "dL": ("load_ref_change",),
               "v": ("pilot_velocity",), "G": ("gate_position", "gate"), "z": ("dashpot_gate",),
               "G_ref": ("gate_ref",)}
    equations = (
        Equation("e = (w_ref - w) - Rp*(G - G_ref - dL) - Rt*(G - z)",
                 "Fig. 13: permanent and transient droop"),
        Equation("Tp*der(v) = e/Tg - v", "Fig. 13: pilot valve and servomotor"),
        Equation("MXGTCR <= v <= MXGTOR",
                 "pilot lag held at the rate limits, without wind-up (PSS/E IEEEG3's reading)",
                 when="pilot_limited == 1"),
        Equation("v_G = clip(v, MXGTCR, MXGTOR)", "Fig. 13: gate rate limits"),
        Equation("der(G) = 0 if G >= GMAX and v_G > 0 or G <= GMIN and v_G < 0 else v_G",
                 "Fig. 13: main servo, gate limits without wind-up"),
        Equation("GMIN <= G <= GMAX", "Fig. 13: gate limits"),
        Equation("TR*der(z) = G - z", "Fig. 13: dashpot, Rt (G - z) = Rt TR s/(1 + TR s) G"),
        Equation("G_ref = gate_0 - (w_ref - w)/Rp - dL",
                 "at initialisation: holds gate_0 (no speed term when Rp = 0)"),
        Equation("limit_flag = 16 if G >= GMAX and v > 0 or G <= GMIN and v < 0 else 0",
                 "limits passed (not in the paper)"),
    )
    diagram = Diagram((
        summing("+speed_ref -speed -droop_p -droop_t", "e", caption="speed error"),
        transfer("1/(Tg*(1 + Tp*s))", "e", "pilot_velocity",
                 "pilot valve and servomotor"),
        limiter("MXGTCR", "MXGTOR", "pilot_velocity", "v_G", "rate limit"),
        transfer("1/s", "v_G", "gate_position", "gate servo", low="GMIN", high="GMAX"),
        function("Rp*(G - G_ref - dL)", "gate_position load_ref_change", "droop_p",
                 "permanent droop"),
        transfer("Rt*TR*s/(1 + TR*s)", "gate_position", "droop_t", "transient droop"),
        function("", "gate_position pilot_velocity", "limit_flag", "limit flag"),
    ), outputs_from={"gate": "gate_position"})
    terms = {"droop_p": "permanent droop feedback, Rp (G - G_ref - dL)",
             "droop_t": "transient droop feedback, Rt (G - z)"}

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        # Unpacked once: derivatives() runs four times per RK4 sub-step.
        self._servo = (p.Tp, p.Tg, p.TR, p.MXGTOR, p.MXGTCR, p.GMAX, p.GMIN,
                       bool(p.pilot_limited))
        # RK4 resolves the pilot mode (-1/Tp) and the servo loop (-(Rp + Rt)/Tg) at half their
        # time constants.
        self._max_step = 0.5 * min(p.Tp, p.TR, p.Tg / max(p.Rp + p.Rt, 1e-12))

    def initialize(self, u):
        p = self.p
        # Steady state: v = 0, z = G = gate_0 and zero error.
        self.gate_ref = gate_reference(p, *u)
        return (0.0, p.gate_0, p.gate_0)

    def derivatives(self, x, u):
        v, gate, z = x
        speed, speed_ref, load_ref_change = u
        p = self.p
        error = (speed_ref - speed) - p.Rp * (gate - self.gate_ref - load_ref_change) \
            - p.Rt * (gate - z)
        return servo_rates(self._servo, error, v, gate, z)

    def limit(self, x, u):
        return (*servo_limit(self._servo, x[0], x[1]), x[2])

    def event_indicators(self, x, u):
        return servo_event_indicators(self._servo, x[0], x[1])

    def output(self, x, u):
        return (x[1], demand_flag(x[1], x[0], self.p.GMIN, self.p.GMAX))

    def max_step(self, u):
        return self._max_step
