"""Enhanced governor for load rejection studies (the paper's Fig. 18, sec. 3.3).

The Fig. 13 governor (pilot Tp, servo Tg, permanent droop Rp, transient droop Rt with dashpot
TR) with the devices that decide overpressure and overspeed after a load rejection, each with
the paper's parameter names:

* gate rate limits MXGTOR / MXGTCR, and **buffered** rates MXBGOR / MXBGCR that apply once the
  gate is inside the buffer region near closure (opening below GBUF): a slower final closure
  lowers overpressure and pressure pulsation, at the expense of overspeed;
* a **relief valve** that opens as fast as the gate closes, up to RVLMAX, and otherwise closes
  slowly at RVLVCR: the penstock keeps discharging while the turbine's share falls (eq. 22);
* a **jet deflector** (JDEF = 1) that the governor moves fast (MXJDOR / MXJDCR) into the jet
  while the needle (the gate) moves slowly: it cuts the runner's flow at once (eq. 23) without
  the water hammer of a fast needle closure. It rests at the edge of the jet (at the gate).

Gate, relief valve and deflector are integrators of the pilot's velocity demand, each with its
own rate and position limits, without wind-up::

    e      = (speed_ref - speed) - Rp (F - G_ref) - Rt (F - z),  F = min(G, DEF) with a
             deflector (the opening the runner sees), G without
    pilot    Tp dv/dt = e / Tg - v
    gate     dG/dt = clip(v, MXBGCR, MXBGOR) if G < GBUF else clip(v, MXGTCR, MXGTOR)
    dashpot  TR dz/dt = F - z
    valve    dRV/dt = -dG/dt while the gate closes, else RVLVCR (closing), 0 <= RV <= RVLMAX
    deflector dDEF/dt = clip(v, MXJDCR, MXJDOR), GMIN <= DEF <= GMAX

Outputs ``gate``, ``relief_valve`` and ``deflector`` feed the turbine boundary of the method of
characteristics (or the Fig. 2 turbine) through the ports of the same names. Closing rates
are negative, as the paper writes them.
"""
from __future__ import annotations

from dataclasses import dataclass

from ...params import Parameters, parameter
from ...plant import PlantDataSheet
from ..base import Model, Port, State
from ..ranges import (CLOSING_RATE, DROOP, GATE_LIMIT, GATE_MAXIMUM, OPENING_RATE, RESET_TIME,
                     SERVO_TIME)
from ..limits import GOVERNOR_FLAG_PORT, GOVERNOR_FLAGS, demand_flag
from ..schematic import Diagram, Equation, function, summing, transfer
from .mechanical import (MechanicalHydraulicGovernor, MechanicalHydraulicGovernorParameters,
                       check_gate_limits, gate_reference)

_FIG13 = MechanicalHydraulicGovernorParameters()


@dataclass(frozen=True)
class EnhancedGovernorParameters(Parameters):
    """Fig. 18; defaults: the Appendix governor, no buffering, no relief valve, no deflector."""

    label = "enhanced governor"
    Rp: float = parameter(_FIG13.Rp, unit="pu", **DROOP, description="permanent droop")
    Rt: float = parameter(_FIG13.Rt, unit="pu", **DROOP, description="transient droop")
    TR: float = parameter(_FIG13.TR, unit="s", **RESET_TIME, description="dashpot time constant")
    Tp: float = parameter(_FIG13.Tp, unit="s", **SERVO_TIME,
                          description="pilot valve time constant")
    Tg: float = parameter(_FIG13.Tg, unit="s", **SERVO_TIME, description="gate servo time constant")
    MXGTOR: float = parameter(_FIG13.MXGTOR, unit="pu/s", **OPENING_RATE,
                              description="maximum gate opening rate")
    MXGTCR: float = parameter(_FIG13.MXGTCR, unit="pu/s", **CLOSING_RATE,
                              description="maximum gate closing rate (negative)")
    MXBGOR: float = parameter(_FIG13.MXGTOR, unit="pu/s", **OPENING_RATE,
                              description="maximum buffered gate opening rate")
    MXBGCR: float = parameter(_FIG13.MXGTCR, unit="pu/s", **CLOSING_RATE,
                              description="maximum buffered gate closing rate (negative)")
    GBUF: float = parameter(0.15, unit="pu", **GATE_LIMIT,
                            description="gate opening below which the buffered rates apply")
    GMAX: float = parameter(_FIG13.GMAX, unit="pu", **GATE_MAXIMUM,
                            description="maximum gate limit")
    GMIN: float = parameter(_FIG13.GMIN, unit="pu", **GATE_LIMIT, description="minimum gate limit")
    RVLVCR: float = parameter(-0.01, unit="pu/s", le=0,
                              description="relief valve closing rate (negative)")
    RVLMAX: float = parameter(0.0, unit="pu", **GATE_LIMIT,
                              description="maximum relief valve opening (0: no relief valve)")
    MXJDOR: float = parameter(0.5, unit="pu/s", **OPENING_RATE,
                              description="maximum jet deflector opening rate")
    MXJDCR: float = parameter(-0.5, unit="pu/s", **CLOSING_RATE,
                              description="maximum jet deflector closing rate (negative)")
    JDEF: float = parameter(0.0, unit="1", description="whether the unit has a jet deflector",
                            choices={0: "no jet deflector", 1: "a jet deflector"})
    gate_0: float = parameter(_FIG13.gate_0, unit="pu", **GATE_LIMIT,
                              description="gate opening held at initialisation")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "EnhancedGovernorParameters":
        """The plant's Fig. 13 governor data; the devices stay off (they are not in the data
        sheet's governor section unless given there)."""
        fig13 = MechanicalHydraulicGovernorParameters.from_plant(sheet).as_dict()
        del fig13["pilot_limited"]  # Fig. 18's pilot drives servos of different rates
        return cls(**fig13, MXBGOR=fig13["MXGTOR"], MXBGCR=fig13["MXGTCR"])

    def check_consistency(self) -> None:
        check_gate_limits(self)


class EnhancedGovernor(Model):
    """Fig. 18: Fig. 13 with gate buffering, relief valve and jet deflector."""

    Parameters = EnhancedGovernorParameters
    figure = "Fig. 18, sec. 3.3"
    inputs = MechanicalHydraulicGovernor.inputs
    outputs = (
        Port("gate", "pu", "gate (needle) opening"),
        Port("relief_valve", "pu", "relief valve opening, in gate units"),
        Port("deflector", "pu", "jet deflector position in gate units (at or above the gate "
                                "it deflects nothing)"),
        GOVERNOR_FLAG_PORT,
    )
    limit_flags = GOVERNOR_FLAGS
    states = MechanicalHydraulicGovernor.states + (
        State("relief_opening", "pu", "relief valve opening"),
        State("deflector_position", "pu", "jet deflector position"),
    )
    setpoints = MechanicalHydraulicGovernor.setpoints
    feedthrough = {"gate": (), "relief_valve": (), "deflector": (), "limit_flag": ()}
    switches = ("pilot velocity at the opening rate limit MXGTOR",
                "pilot velocity at the closing rate limit MXGTCR",
                "pilot velocity at the buffered opening rate limit MXBGOR",
                "pilot velocity at the buffered closing rate limit MXBGCR",
                "pilot velocity reversing while the gate or the deflector is on a limit (it leaves "
                "it) or the relief valve is open (it stops following the closing gate)",
                "gate at the buffer opening GBUF", "gate at GMAX", "gate at GMIN",
                "relief valve at RVLMAX (with a relief valve)",
                "relief valve closed (with a relief valve)",
                "pilot velocity at the deflector opening rate limit MXJDOR (with a deflector)",
                "pilot velocity at the deflector closing rate limit MXJDCR (with a deflector)",
                "deflector at GMAX (with a deflector)", "deflector at GMIN (with a deflector)",
                "deflector at the gate: the runner's opening switches between them (with a "
                "deflector)")
    native = "governor_enhanced"
    symbols = {**MechanicalHydraulicGovernor.symbols, "RV": ("relief_opening", "relief_valve"),
               "DEF": ("deflector_position", "deflector")}
    equations = (
        Equation("F = min(G, DEF) if JDEF == 1 else G", "Fig. 18: the opening the runner sees"),
        Equation("e = (w_ref - w) - Rp*(F - G_ref - dL) - Rt*(F - z)",
                 "Fig. 18: permanent and transient droop"),
        Equation("Tp*der(v) = e/Tg - v", "Fig. 18: pilot valve"),
        Equation("v_G = clip(v, MXBGCR, MXBGOR) if G < GBUF else clip(v, MXGTCR, MXGTOR)",
                 "Fig. 18: gate rates, buffered near closure"),
        Equation("der(G) = 0 if G >= GMAX and v_G > 0 or G <= GMIN and v_G < 0 else v_G",
                 "Fig. 18: gate servo, limits without wind-up"),
        Equation("GMIN <= G <= GMAX", "Fig. 18: gate limits"),
        Equation("TR*der(z) = F - z", "Fig. 18: dashpot"),
        Equation("v_RV = -der(G) if der(G) < 0 else RVLVCR",
                 "Fig. 18: relief valve opens as the gate closes, else closes slowly"),
        Equation("der(RV) = 0 if RV >= RVLMAX and v_RV > 0 or RV <= 0 and v_RV < 0 else v_RV",
                 "Fig. 18: relief valve within [0, RVLMAX]", when="RVLMAX > 0"),
        Equation("RV = 0", "no relief valve", when="RVLMAX == 0"),
        Equation("v_DEF = clip(v, MXJDCR, MXJDOR)", "Fig. 18: jet deflector rates"),
        Equation("der(DEF) = 0 if DEF >= GMAX and v_DEF > 0 or DEF <= GMIN and v_DEF < 0 "
                 "else v_DEF", "Fig. 18: jet deflector within [GMIN, GMAX]", when="JDEF == 1"),
        Equation("DEF = GMAX", "no jet deflector: it deflects nothing", when="JDEF == 0"),
        Equation("G_ref = gate_0 - (w_ref - w)/Rp - dL",
                 "at initialisation: holds gate_0 (no speed term when Rp = 0)"),
        Equation("limit_flag = 16 if G >= GMAX and v > 0 or G <= GMIN and v < 0 else 0",
                 "limits passed (not in the paper)"),
    )
    diagram = Diagram((
        summing("+speed_ref -speed -droop_p -droop_t", "e", caption="speed error"),
        transfer("1/(Tg*(1 + Tp*s))", "e", "pilot_velocity", "pilot valve"),
        function("clip(v, MXBGCR, MXBGOR) if G < GBUF else clip(v, MXGTCR, MXGTOR)",
                 "pilot_velocity gate_position", "v_G", "gate rate limits, buffered"),
        transfer("1/s", "v_G", "gate_position", "gate servo", low="GMIN", high="GMAX"),
        function("-der(G) if der(G) < 0 else RVLVCR", "gate_position", "v_RV",
                 "relief valve rate"),
        transfer("1/s", "v_RV", "relief_opening", "relief valve", low="0", high="RVLMAX"),
        function("clip(v, MXJDCR, MXJDOR) if JDEF == 1 else 0", "pilot_velocity", "v_DEF",
                 "deflector rate limits"),
        transfer("1/s", "v_DEF", "deflector_position", "jet deflector", low="GMIN",
                 high="GMAX"),
        function("min(G, DEF) if JDEF == 1 else G", "gate_position deflector_position", "F",
                 "opening the runner sees"),
        function("Rp*(F - G_ref - dL)", "F load_ref_change", "droop_p", "permanent droop"),
        transfer("Rt*TR*s/(1 + TR*s)", "F", "droop_t", "transient droop"),
        function("", "gate_position pilot_velocity", "limit_flag", "limit flag"),
    ), outputs_from={"gate": "gate_position", "relief_valve": "relief_opening",
                     "deflector": "deflector_position"})
    terms = {"droop_p": "permanent droop feedback, Rp (F - G_ref - dL)",
             "droop_t": "transient droop feedback, Rt (F - z)"}

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        self._max_step = 0.5 * min(p.Tp, p.TR, p.Tg / max(p.Rp + p.Rt, 1e-12))

    def initialize(self, u):
        p = self.p
        self.gate_ref = gate_reference(p, *u)
        return (0.0, p.gate_0, p.gate_0, 0.0, p.gate_0 if p.JDEF else p.GMAX)

    def _feedback(self, gate: float, deflector: float) -> float:
        return min(gate, deflector) if self.p.JDEF else gate

    def _gate_rate(self, v: float, gate: float) -> float:
        p = self.p
        low, high = (p.MXBGCR, p.MXBGOR) if gate < p.GBUF else (p.MXGTCR, p.MXGTOR)
        rate = high if v > high else low if v < low else v
        if (gate >= p.GMAX and rate > 0.0) or (gate <= p.GMIN and rate < 0.0):
            return 0.0
        return rate

    def derivatives(self, x, u):
        v, gate, z, relief, deflector = x
        speed, speed_ref, load_ref_change = u
        p = self.p
        opening = self._feedback(gate, deflector)
        error = (speed_ref - speed) - p.Rp * (opening - self.gate_ref - load_ref_change) \
            - p.Rt * (opening - z)
        gate_rate = self._gate_rate(v, gate)
        if p.RVLMAX > 0.0:
            relief_rate = -gate_rate if gate_rate < 0.0 else p.RVLVCR
            if (relief >= p.RVLMAX and relief_rate > 0.0) or (relief <= 0.0 and relief_rate < 0.0):
                relief_rate = 0.0
        else:
            relief_rate = 0.0
        deflector_rate = 0.0
        if p.JDEF:
            deflector_rate = p.MXJDOR if v > p.MXJDOR else p.MXJDCR if v < p.MXJDCR else v
            if (deflector >= p.GMAX and deflector_rate > 0.0) or \
                    (deflector <= p.GMIN and deflector_rate < 0.0):
                deflector_rate = 0.0
        return ((error / p.Tg - v) / p.Tp, gate_rate, (opening - z) / p.TR, relief_rate,
                deflector_rate)

    def limit(self, x, u):
        v, gate, z, relief, deflector = x
        p = self.p
        return (v, min(max(gate, p.GMIN), p.GMAX), z, min(max(relief, 0.0), p.RVLMAX),
                min(max(deflector, p.GMIN), p.GMAX))

    def _pilot_reversal(self, v: float, gate: float, relief: float, deflector: float) -> float:
        """The indicator of the pilot velocity's sign where it switches a rate: the gate or
        the deflector on a limit (held there while v pushes out), the relief valve open (it
        follows the closing gate, v < 0, or closes at RVLVCR); positive while they hold, as
        :func:`reversal_on_limit`, v itself where both senses act, 1.0 where none does."""
        p = self.p
        up = gate >= p.GMAX or (p.JDEF and deflector >= p.GMAX)
        down = gate <= p.GMIN or (p.RVLMAX > 0.0 and relief > 0.0) or \
            (p.JDEF and deflector <= p.GMIN)
        if up and down:
            return v
        return v if up else -v if down else 1.0

    def event_indicators(self, x, u):
        """One value per switch; a device's switches are 1.0 (never zero) without it."""
        v, gate, _, relief, deflector = x
        p = self.p
        valve = (relief - p.RVLMAX, relief) if p.RVLMAX > 0.0 else (1.0, 1.0)
        jet = (v - p.MXJDOR, v - p.MXJDCR, deflector - p.GMAX, deflector - p.GMIN,
               gate - deflector) if p.JDEF else (1.0, 1.0, 1.0, 1.0, 1.0)
        return (v - p.MXGTOR, v - p.MXGTCR, v - p.MXBGOR, v - p.MXBGCR,
                self._pilot_reversal(v, gate, relief, deflector), gate - p.GBUF,
                gate - p.GMAX, gate - p.GMIN, *valve, *jet)

    def output(self, x, u):
        return (x[1], x[3], x[4], demand_flag(x[1], x[0], self.p.GMIN, self.p.GMAX))

    def max_step(self, u):
        return self._max_step
