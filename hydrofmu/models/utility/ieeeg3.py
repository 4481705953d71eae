"""IEEEG3: PSS/E's "IEEE type 3 speed-governing model", a hydro governor and its linearised
turbine as one unit, with PSS/E's parameters and meaning.

PSS/E's CONs, in its order: TG, TP, UO, UC, PMAX, PMIN, SIGMA, DELTA, TR, TW, A11, A13, A21,
A23 (after the IEEE committee report "Dynamic Models for Steam and Hydro Turbines in Power
System Studies", IEEE Trans. PAS-92, 1973)::

    error      e = Pref + dL - dw - SIGMA G - DELTA TR s/(1 + TR s) G      (dw = speed - 1)
    pilot      (1/TG)/(1 + TP s) of e: the gate velocity v, held in [UC, UO] (non-windup lag)
    gate       dG/dt = v, G held in [PMIN, PMAX] without wind-up
    turbine    Pm/G = (A23 + (A11 A23 - A13 A21) TW s)/(1 + A11 TW s)

It is computed as the paper's Fig. 13 governor (pilot and main servo, rate and gate limits,
permanent droop SIGMA, transient droop DELTA with the dashpot TR) and the turbine
``turbine_ieeeg3``, whose equations it shares (``governor.servo_rates``,
``ieeeg3_turbine.flow_rate``)::

    pilot      TP dv/dt = e/TG - v, v held in [UC, UO]
    gate       dG/dt = v, zero while G sits on PMAX or PMIN and v pushes out
    dashpot    TR dz/dt = G - z                   (DELTA TR s/(1 + TR s) G = DELTA (G - z))
    flow       A11 TW dq/dt = A13 G - q           (dq = A11 dh + A13 dG, dh = -TW s dq)
    power      Pm = A23 G + A21 dh,  dh = -(A13 G - q)/A11

All four A coefficients count as given (the ideal lossless turbine at full gate is A11 = 0.5,
A13 = 1, A21 = 1.5, A23 = 1, where the turbine is ``(1 - TW s)/(1 + TW s/2)``); they are fixed,
so the response is the same at every gate. UO and UC (negative) are gate rates in pu/s; PMAX
and PMIN limit the gate G, in gate units (the power limits are A23 PMAX and A23 PMIN).

**Operating point.** ``Pm_0`` is the power the unit carries at initialisation (PSS/E takes it
from the power flow). The turbine is linear through the origin, as PSS/E initialises it: the
unit sits at the gate ``G0 = Pm_0/A23`` with ``q0 = A13 G0``, and Pref is set to hold it at the
initial speed, ``Pref = SIGMA G0 + dw - dL``. A change of Pref (``load_ref_change``) moves the
gate by dL/SIGMA in steady state. There is no speed damping and no friction; the power is on
the machine MVA base.

**Where the tools differ.** OPAL-RT's ePHASORsim IEEEG3 (a non-windup pilot lag held at UO
and UC, a non-windup gate integrator in [PMIN, PMAX], the turbine block with all four
coefficients) draws and computes what is computed here. InterPSS
(``Ieee1981Type3HydroGovernor``) limits only the pilot lag's output (its state runs on past UO
and UC), so it leaves a rate limit later, by up to UO TP; a GridDyn fork's IEEEG3 limits the
gate's output but not its integrator (wind-up). InterPSS also widens PMAX and PMIN to contain
the initial gate; here an initial power whose gate ``Pm_0/A23`` lies outside [PMIN, PMAX] is
refused (a widened limit is a different record). TP = 0 (InterPSS bypasses the lag) is refused
as every zero time constant here is: give a small value for no lag. PSLF's ``ieeeg3``
(PowerWorld "IEEEG3_GE") has other parameters and is not this model.

**Defaults.** The Appendix plant, as for every model here: its Fig. 13 governor (TG = Tg,
TP = Tp, UO = MXGTOR, UC = MXGTCR, PMAX = GMAX, PMIN = GMIN, SIGMA = Rp, DELTA = Rt, TR = TR),
its turbine linearised at the rated gate as ``turbine_ieeeg3``'s defaults, and ``Pm_0`` the
power of that turbine at the rated gate, A23 G_r.
"""
from __future__ import annotations

from dataclasses import dataclass

from ...params import Parameters, parameter, same_parameter
from ...plant import PlantDataSheet, appendix_plant
from ..base import PLAUSIBLE_SPEED, Model, Port, State
from ..governors.mechanical import (MechanicalHydraulicGovernorParameters, servo_event_indicators,
                       servo_limit, servo_rates)
from .ieeeg3_turbine import Ieeeg3TurbineParameters, flow_rate, power_and_head
from ..limits import DEMAND_BEYOND, demand_flag, limit_flag_port
from ..ranges import (CLOSING_RATE, DROOP, GATE_LIMIT, GATE_MAXIMUM, OPENING_RATE, RESET_TIME,
                     SERVO_TIME)
from ..schematic import Diagram, Equation, function, summing, transfer

FIG13_NAMES = {"TG": "Tg", "TP": "Tp", "UO": "MXGTOR", "UC": "MXGTCR", "PMAX": "GMAX",
               "PMIN": "GMIN", "SIGMA": "Rp", "DELTA": "Rt", "TR": "TR"}
"""IEEEG3's governor CONs and the Fig. 13 governor's parameters of the same meaning."""
TURBINE_NAMES = ("TW", "A11", "A13", "A21", "A23")
"""IEEEG3's turbine CONs, named alike in ``turbine_ieeeg3``."""


def _plant_values(sheet: PlantDataSheet) -> dict[str, float]:
    """IEEEG3 constants of a plant: its Fig. 13 governor, its turbine linearised at the rated
    gate (``turbine_ieeeg3``'s), and that turbine's power at the rated gate."""
    governor = MechanicalHydraulicGovernorParameters.from_plant(sheet)
    turbine = Ieeeg3TurbineParameters.from_plant(sheet)
    values = {con: getattr(governor, name) for con, name in FIG13_NAMES.items()}
    values.update({name: getattr(turbine, name) for name in TURBINE_NAMES})
    values["Pm_0"] = turbine.A23 * sheet.turbine.rated_gate
    return values


_APPENDIX = _plant_values(appendix_plant())

PSS_E_FLAGS = {DEMAND_BEYOND: "the governor demands a gate beyond PMIN or PMAX (the gate is "
                              "held at the limit, without wind-up)"}
"""IEEEG3's gate limits, named as PSS/E names them."""


@dataclass(frozen=True)
class Ieeeg3Parameters(Parameters):
    """PSS/E IEEEG3 CONs (and the initial power); defaults: the Appendix plant."""

    label = "IEEEG3"
    TG: float = parameter(_APPENDIX["TG"], unit="s", **SERVO_TIME,
                          description="main servo time constant (gate speed = error/TG)")
    TP: float = parameter(_APPENDIX["TP"], unit="s", **SERVO_TIME,
                          description="pilot valve time constant")
    UO: float = parameter(_APPENDIX["UO"], unit="pu/s", **OPENING_RATE,
                          description="maximum gate opening rate")
    UC: float = parameter(_APPENDIX["UC"], unit="pu/s", **CLOSING_RATE,
                          description="maximum gate closing rate (negative)")
    PMAX: float = parameter(_APPENDIX["PMAX"], unit="pu", **GATE_MAXIMUM,
                            description="maximum gate opening")
    PMIN: float = parameter(_APPENDIX["PMIN"], unit="pu", **GATE_LIMIT,
                            description="minimum gate opening")
    SIGMA: float = parameter(_APPENDIX["SIGMA"], unit="pu", **DROOP,
                             description="permanent droop")
    DELTA: float = parameter(_APPENDIX["DELTA"], unit="pu", **DROOP,
                             description="transient droop")
    TR: float = parameter(_APPENDIX["TR"], unit="s", **RESET_TIME,
                          description="dashpot (reset) time constant of the transient droop")
    TW: float = same_parameter(Ieeeg3TurbineParameters, "TW")
    A11: float = same_parameter(Ieeeg3TurbineParameters, "A11")
    A13: float = same_parameter(Ieeeg3TurbineParameters, "A13")
    A21: float = same_parameter(Ieeeg3TurbineParameters, "A21")
    A23: float = same_parameter(Ieeeg3TurbineParameters, "A23")
    Pm_0: float = parameter(_APPENDIX["Pm_0"], unit="pu",
                            description="mechanical power at initialisation (machine base)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "Ieeeg3Parameters":
        return cls(**_plant_values(sheet))

    def check_consistency(self) -> None:
        if not self.PMIN < self.PMAX:
            self.fail(f"PMIN = {self.PMIN} pu must be below PMAX = {self.PMAX} pu")
        gate = self.Pm_0 / self.A23
        if not self.PMIN <= gate <= self.PMAX:
            self.fail(f"the gate that Pm_0 = {self.Pm_0} pu needs, Pm_0/A23 = {gate:.6g} pu, "
                      f"must lie within [PMIN, PMAX] = [{self.PMIN}, {self.PMAX}] pu")


class Ieeeg3(Model):
    """PSS/E IEEEG3: Fig. 13 governor (pilot held at UO/UC, gate in [PMIN, PMAX], droops
    SIGMA and DELTA) and the turbine block with coefficients A11..A23."""

    Parameters = Ieeeg3Parameters
    figure = "PSS/E IEEEG3 (IEEE type 3 speed governor): Fig. 13 governor, eq. 7 turbine " \
             "with coefficients fixed"
    inputs = (
        Port("speed", "pu", "rotor speed (1 = rated)", start=1.0, plausible=PLAUSIBLE_SPEED),
        Port("load_ref_change", "pu", "change of the load reference Pref", start=0.0),
    )
    limit_flags = PSS_E_FLAGS
    outputs = (Port("mech_power", "pu", "mechanical power (machine base)"),
               Port("gate", "pu", "gate opening G"), limit_flag_port(PSS_E_FLAGS),
               Port("flow", "pu", "turbine flow"))
    states = (
        State("pilot_velocity", "pu/s", "gate velocity demanded by the pilot valve"),
        State("gate_position", "pu", "gate position G"),
        State("dashpot_gate", "pu", "gate position through the dashpot lag TR"),
        State("q_penstock", "pu", "flow in the penstock"),
    )
    setpoints = (State("Pref", "pu", "load reference holding Pm_0 at the initial speed"),)
    feedthrough = {"mech_power": (), "gate": (), "limit_flag": (), "flow": ()}
    switches = ("pilot velocity at the opening rate limit UO",
                "pilot velocity at the closing rate limit UC",
                "pilot velocity reversing while the gate is on a limit (it leaves the limit)",
                "gate at PMAX", "gate at PMIN")
    native = "ieeeg3"
    symbols = {"w": ("speed",), "dL": ("load_ref_change",), "v": ("pilot_velocity",),
               "G": ("gate_position", "gate"), "z": ("dashpot_gate",),
               "q": ("q_penstock", "flow"), "Pm": ("mech_power",), "P_ref": ("Pref",)}
    equations = (
        Equation("dw = w - 1", "speed deviation"),
        Equation("e = P_ref + dL - dw - SIGMA*G - DELTA*(G - z)",
                 "IEEEG3: permanent and transient droop"),
        Equation("TP*der(v) = e/TG - v", "IEEEG3: pilot valve (1/TG)/(1 + TP s)"),
        Equation("UC <= v <= UO", "IEEEG3: the pilot lag held at the rate limits, without "
                                  "wind-up"),
        Equation("der(G) = 0 if G >= PMAX and v > 0 or G <= PMIN and v < 0 else v",
                 "IEEEG3: gate servo, limits without wind-up"),
        Equation("PMIN <= G <= PMAX", "IEEEG3: gate limits"),
        Equation("TR*der(z) = G - z", "IEEEG3: dashpot, DELTA TR s/(1 + TR s) G = DELTA (G - z)"),
        Equation("A11*TW*der(q) = A13*G - q",
                 "IEEEG3: dq = A11 dh + A13 dG with eq. 3, dh = -TW s dq"),
        Equation("dh = -(A13*G - q)/A11", "eq. 3"),
        Equation("Pm = A23*G + A21*dh", "IEEEG3: dPm = A21 dh + A23 dG"),
        Equation("Pm/G = (A23 + (A11*A23 - A13*A21)*TW*s)/(1 + A11*TW*s)",
                 "IEEEG3 turbine block; eq. 7 with coefficients fixed"),
        Equation("P_ref = SIGMA*Pm_0/A23 + dw - dL",
                 "at initialisation: holds the gate Pm_0/A23 (q = A13 G, dh = 0)"),
        Equation("limit_flag = 16 if G >= PMAX and v > 0 or G <= PMIN and v < 0 else 0",
                 "limits passed (not in PSS/E)"),
    )
    diagram = Diagram((
        function("w - 1", "speed", "dw", "speed deviation"),
        summing("+load_ref_change -dw -droop_p -droop_t", "e", bias="P_ref",
                caption="speed error"),
        transfer("1/(TG*(1 + TP*s))", "e", "pilot_velocity", "pilot valve", low="UC",
                 high="UO"),
        transfer("1/s", "pilot_velocity", "gate_position", "gate servo", low="PMIN",
                 high="PMAX"),
        transfer("SIGMA", "gate_position", "droop_p", "permanent droop"),
        transfer("DELTA*TR*s/(1 + TR*s)", "gate_position", "droop_t", "transient droop"),
        transfer("(A23 + (A11*A23 - A13*A21)*TW*s)/(1 + A11*TW*s)", "gate_position",
                 "mech_power", "turbine"),
        transfer("A13/(1 + A11*TW*s)", "gate_position", "q_penstock", "flow"),
        function("", "gate_position pilot_velocity", "limit_flag", "limit flag"),
    ), outputs_from={"gate": "gate_position", "flow": "q_penstock"})
    terms = {"e": "speed error", "droop_p": "permanent droop feedback, SIGMA G",
             "droop_t": "transient droop feedback, DELTA (G - z)"}

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        # Unpacked once: derivatives() runs four times per RK4 sub-step.
        self._servo = (p.TP, p.TG, p.TR, p.UO, p.UC, p.PMAX, p.PMIN, True)
        # RK4 resolves the pilot mode (-1/TP), the servo loop (-(SIGMA + DELTA)/TG) and the
        # flow lag (-1/(A11 TW)) at half their time constants.
        self._max_step = 0.5 * min(p.TP, p.TR, p.TG / max(p.SIGMA + p.DELTA, 1e-12),
                                   p.A11 * p.TW)

    def initialize(self, u):
        p = self.p
        speed, load_ref_change = u
        gate = p.Pm_0 / p.A23
        self.Pref = p.SIGMA * gate + (speed - 1.0) - load_ref_change
        return (0.0, gate, gate, p.A13 * gate)

    def derivatives(self, x, u):
        v, gate, z, q = x
        p = self.p
        error = self.Pref + u[1] - (u[0] - 1.0) - p.SIGMA * gate - p.DELTA * (gate - z)
        return (*servo_rates(self._servo, error, v, gate, z), flow_rate(p, gate, q))

    def limit(self, x, u):
        return (*servo_limit(self._servo, x[0], x[1]), x[2], x[3])

    def event_indicators(self, x, u):
        return servo_event_indicators(self._servo, x[0], x[1])

    def max_step(self, u):
        return self._max_step

    def output(self, x, u):
        v, gate, _, q = x
        power, _ = power_and_head(self.p, gate, q)
        return (power, gate, demand_flag(gate, v, self.p.PMIN, self.p.PMAX), q)
