"""PI/PID governor with pilot and servo dynamics (the paper's Fig. 15, sec. 3.2).

Electro-hydraulic governors compute the gate demand with a PID controller on the speed error,
with permanent droop fed back from the gate position or, selectably, from the electrical power
(``droop_on_power = 1``, input ``elec_power``)::

    error     e = (speed_ref - speed) - Rp (F - F_ref - load_ref_change),  F = G or Pe
    PID       c = KP e + I + KD (e - d) / Td,  dI/dt = KI e,  Td dd/dt = e - d
    pilot     Tp dp/dt = c - p                       (pilot servo)
    servo     Ta da/dt = p - a                       (additional servo dynamics)
    gate      dG/dt = clip((a - G) / Tg, MXGTCR, MXGTOR),  GMIN <= G <= GMAX

``KD (e - d) / Td`` is the derivative ``KD s / (1 + Td s)`` with its small filter Td. The
integrator stops while the gate sits on a limit and the error pushes it further (no wind-up).
``F_ref`` is set at initialisation so that the governor holds ``gate_0``. With pilot and servo
neglected, the PI governor is the transient droop governor with ``Rt = 1/KP``, ``TR = KP/KI``
(sec. 3.2.1). Defaults: the PI equivalent of ref. 11's tuning for the Appendix plant
(:mod:`hydrofmu.tuning`), no derivative.
"""
from __future__ import annotations

from dataclasses import dataclass

from ...params import Parameters, parameter
from ...plant import PlantDataSheet, appendix_per_unit, per_unit
from ...tuning import pi_gains, transient_droop_hovey
from ..base import Model, Port, State
from ..ranges import CLOSING_RATE, DROOP, GAIN, GATE_LIMIT, GATE_MAXIMUM, OPENING_RATE, SERVO_TIME
from ..limits import demand_flag, reversal_on_limit
from .mechanical import (MechanicalHydraulicGovernor, MechanicalHydraulicGovernorParameters,
                       check_gate_limits)
from ..conduits.operating_point import appendix_operating_point
from ..schematic import Diagram, Equation, function, limiter, summing, transfer

_FIG13 = MechanicalHydraulicGovernorParameters()


def _plant_gains(sheet_pu) -> dict[str, float]:
    gains = pi_gains(transient_droop_hovey(sheet_pu.penstock.Tw, sheet_pu.H))
    return {"KP": gains.KP, "KI": gains.KI}


_GAINS = _plant_gains(appendix_per_unit())


@dataclass(frozen=True)
class PIDGovernorParameters(Parameters):
    """Fig. 15; defaults: ref. 11's PI tuning of the Appendix plant, its gate data."""

    label = "PID governor"
    Rp: float = parameter(_FIG13.Rp, unit="pu", **DROOP, description="permanent droop")
    droop_on_power: float = parameter(0.0, unit="1",
                                      description="what the droop feeds back: the gate position "
                                                  "or the electrical power (input elec_power)",
                                      choices={0: "droop from the gate position",
                                               1: "from the electrical power"})
    KP: float = parameter(_GAINS["KP"], unit="pu", **GAIN, description="proportional gain")
    KI: float = parameter(_GAINS["KI"], unit="1/s", **GAIN, description="integral gain")
    KD: float = parameter(0.0, unit="s", **GAIN, description="derivative gain")
    Td: float = parameter(0.05, unit="s", **SERVO_TIME,
                          description="derivative filter time constant")
    Tp: float = parameter(_FIG13.Tp, unit="s", **SERVO_TIME,
                          description="pilot servo time constant")
    Ta: float = parameter(0.1, unit="s", **SERVO_TIME,
                          description="additional servo time constant")
    Tg: float = parameter(_FIG13.Tg, unit="s", **SERVO_TIME, description="gate servo time constant")
    MXGTOR: float = parameter(_FIG13.MXGTOR, unit="pu/s", **OPENING_RATE,
                              description="maximum gate opening rate")
    MXGTCR: float = parameter(_FIG13.MXGTCR, unit="pu/s", **CLOSING_RATE,
                              description="maximum gate closing rate (negative)")
    GMAX: float = parameter(_FIG13.GMAX, unit="pu", **GATE_MAXIMUM,
                            description="maximum gate limit")
    GMIN: float = parameter(_FIG13.GMIN, unit="pu", **GATE_LIMIT, description="minimum gate limit")
    gate_0: float = parameter(_FIG13.gate_0, unit="pu", **GATE_LIMIT,
                              description="gate opening held at initialisation")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "PIDGovernorParameters":
        """The plant's gate data and ref. 11's PI tuning for its Tw and H."""
        fig13 = MechanicalHydraulicGovernorParameters.from_plant(sheet)
        return cls(Rp=fig13.Rp, Tp=fig13.Tp, Tg=fig13.Tg, MXGTOR=fig13.MXGTOR,
                   MXGTCR=fig13.MXGTCR, GMAX=fig13.GMAX, GMIN=fig13.GMIN, gate_0=fig13.gate_0,
                   **_plant_gains(per_unit(sheet)))

    def check_consistency(self) -> None:
        check_gate_limits(self)


class PIDGovernor(Model):
    """Fig. 15: PID on the speed error with droop, pilot and servo dynamics, limits."""

    Parameters = PIDGovernorParameters
    figure = "Fig. 15, sec. 3.2"
    inputs = MechanicalHydraulicGovernor.inputs + (
        Port("elec_power", "pu", "electrical power (for droop on power)",
             start=appendix_operating_point().mech_power),
    )
    outputs = MechanicalHydraulicGovernor.outputs
    limit_flags = MechanicalHydraulicGovernor.limit_flags
    states = (
        State("integral", "pu", "integral of the speed error, times KI"),
        State("derivative_filter", "pu", "speed error through the derivative filter Td"),
        State("pilot", "pu", "pilot servo output"),
        State("servo", "pu", "additional servo output (gate demand)"),
        State("gate_position", "pu", "gate position"),
    )
    setpoints = (State("droop_ref", "pu", "droop reference: gate, or power, at reference "
                                          "speed"),)
    feedthrough = {"gate": (), "limit_flag": ()}
    switches = ("gate rate demand at the opening rate limit MXGTOR",
                "gate rate demand at the closing rate limit MXGTCR",
                "gate rate demand reversing while the gate is on a limit (it leaves the limit)",
                "gate at GMAX", "gate at GMIN",
                "speed error reversing while the gate is on a limit (the integrator resumes)")
    native = "governor_pid"
    symbols = {"w": ("speed",), "w_ref": ("speed_ref",), "dL": ("load_ref_change",),
               "Pe": ("elec_power",), "I": ("integral",), "d": ("derivative_filter",),
               "x_p": ("pilot",), "x_a": ("servo",), "G": ("gate_position", "gate"),
               "F_ref": ("droop_ref",)}
    equations = (
        Equation("F = Pe if droop_on_power == 1 else G", "Fig. 15: droop on power or gate"),
        Equation("e = (w_ref - w) - Rp*(F - F_ref - dL)", "Fig. 15"),
        Equation("c = KP*e + I + KD*(e - d)/Td", "Fig. 15: PID, KD s/(1 + Td s) filtered"),
        Equation("der(I) = 0 if G >= GMAX and e > 0 or G <= GMIN and e < 0 else KI*e",
                 "Fig. 15: integrator without wind-up on the gate limits"),
        Equation("Td*der(d) = e - d", "Fig. 15: derivative filter"),
        Equation("Tp*der(x_p) = c - x_p", "Fig. 15: pilot servo"),
        Equation("Ta*der(x_a) = x_p - x_a", "Fig. 15: additional servo dynamics"),
        Equation("v_G = clip((x_a - G)/Tg, MXGTCR, MXGTOR)", "Fig. 15: gate servo, rate limits"),
        Equation("der(G) = 0 if G >= GMAX and v_G > 0 or G <= GMIN and v_G < 0 else v_G",
                 "Fig. 15: gate limits without wind-up"),
        Equation("GMIN <= G <= GMAX", "Fig. 15: gate limits"),
        Equation("F_ref = (Pe if droop_on_power == 1 else gate_0) - (w_ref - w)/Rp - dL",
                 "at initialisation: holds gate_0 (no speed term when Rp = 0)"),
        Equation("limit_flag = 16 if G >= GMAX and x_a > G or G <= GMIN and x_a < G else 0",
                 "limits passed (not in the paper)"),
    )
    terms = {"droop": "droop feedback, Rp (F - F_ref - dL)",
             "servo_error": "servo output less the gate, x_a - G",
             "gate_rate_demand": "gate rate before the rate limits, (x_a - G) / Tg"}
    diagram = Diagram((
        summing("+speed_ref -speed -droop", "e", caption="speed error"),
        transfer("KP + KI/s + KD*s/(1 + Td*s)", "e", "c",
                 "PID (integrator held on the gate limits)"),
        transfer("1/(1 + Tp*s)", "c", "pilot", "pilot servo"),
        transfer("1/(1 + Ta*s)", "pilot", "servo", "additional servo"),
        summing("+servo -gate_position", "servo_error"),
        transfer("1/Tg", "servo_error", "gate_rate_demand", "gate servo"),
        limiter("MXGTCR", "MXGTOR", "gate_rate_demand", "v_G", "rate limit"),
        transfer("1/s", "v_G", "gate_position", "gate", low="GMIN", high="GMAX"),
        function("Rp*((Pe if droop_on_power == 1 else G) - F_ref - dL)",
                 "gate_position elec_power load_ref_change", "droop", "permanent droop"),
        function("", "gate_position servo", "limit_flag", "limit flag"),
    ), outputs_from={"gate": "gate_position"})

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        self._max_step = 0.5 * min(p.Tp, p.Ta, p.Td, p.Tg)

    def _feedback(self, gate, elec_power):
        return elec_power if self.p.droop_on_power else gate

    def initialize(self, u):
        speed, speed_ref, load_ref_change, elec_power = u
        p = self.p
        offset = (speed_ref - speed) / p.Rp if p.Rp > 0 else 0.0
        self.droop_ref = self._feedback(p.gate_0, elec_power) - offset - load_ref_change
        g = p.gate_0
        return (g, 0.0, g, g, g)

    def _error(self, gate, u):
        speed, speed_ref, load_ref_change, elec_power = u
        return (speed_ref - speed) - self.p.Rp * (self._feedback(gate, elec_power)
                                                  - self.droop_ref - load_ref_change)

    def derivatives(self, x, u):
        integral, filtered, pilot, servo, gate = x
        p = self.p
        e = self._error(gate, u)
        command = p.KP * e + integral + p.KD * (e - filtered) / p.Td
        rate = (servo - gate) / p.Tg
        rate = p.MXGTOR if rate > p.MXGTOR else p.MXGTCR if rate < p.MXGTCR else rate
        if (gate >= p.GMAX and rate > 0.0) or (gate <= p.GMIN and rate < 0.0):
            rate = 0.0
        wind = (gate >= p.GMAX and e > 0.0) or (gate <= p.GMIN and e < 0.0)
        return (0.0 if wind else p.KI * e, (e - filtered) / p.Td, (command - pilot) / p.Tp,
                (pilot - servo) / p.Ta, rate)

    def limit(self, x, u):
        p = self.p
        return (*x[:4], min(max(x[4], p.GMIN), p.GMAX))

    def event_indicators(self, x, u):
        _, _, _, servo, gate = x
        p = self.p
        rate = (servo - gate) / p.Tg
        return (rate - p.MXGTOR, rate - p.MXGTCR, reversal_on_limit(rate, gate, p.GMIN, p.GMAX),
                gate - p.GMAX, gate - p.GMIN,
                reversal_on_limit(self._error(gate, u), gate, p.GMIN, p.GMAX))

    def output(self, x, u):
        return (x[4], demand_flag(x[4], x[3] - x[4], self.p.GMIN, self.p.GMAX))

    def max_step(self, u):
        return self._max_step
