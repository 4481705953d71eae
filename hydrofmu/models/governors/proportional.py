"""Proportional governor (the paper's Fig. 10, sec. 3.0): ``dG = -K dw``.

The gate follows the speed error with a pure gain and no dynamics, within the gate limits:
``G = G_ref + K (speed_ref - speed) + load_ref_change``. The paper uses it only to show (Figs.
11-12) why a hydro governor needs transient droop: a gain high enough for acceptable
regulation is unstable with the water column's inverse response.
"""
from __future__ import annotations

from dataclasses import dataclass

from ...params import Parameters, parameter
from ...plant import PlantDataSheet
from ..base import Model
from ..ranges import GAIN, GATE_LIMIT, GATE_MAXIMUM
from ..limits import demand_flag
from ..schematic import Diagram, Equation, function, limiter, summing, transfer
from .mechanical import (MechanicalHydraulicGovernor, MechanicalHydraulicGovernorParameters,
                       check_gate_limits)

_FIG13 = MechanicalHydraulicGovernorParameters()


@dataclass(frozen=True)
class ProportionalGovernorParameters(Parameters):
    """Fig. 10; K = 2 (the smallest of the paper's Figs. 11-12), Appendix gate limits."""

    label = "proportional governor"
    K: float = parameter(2.0, unit="pu", **GAIN, description="gain from speed error to gate")
    GMAX: float = parameter(_FIG13.GMAX, unit="pu", **GATE_MAXIMUM,
                            description="maximum gate limit")
    GMIN: float = parameter(_FIG13.GMIN, unit="pu", **GATE_LIMIT, description="minimum gate limit")
    gate_0: float = parameter(_FIG13.gate_0, unit="pu", **GATE_LIMIT,
                              description="gate opening held at initialisation")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet) -> "ProportionalGovernorParameters":
        """The plant's gate limits and rated gate; the gain is a study choice."""
        fig13 = MechanicalHydraulicGovernorParameters.from_plant(sheet)
        return cls(GMAX=fig13.GMAX, GMIN=fig13.GMIN, gate_0=fig13.gate_0)

    def check_consistency(self) -> None:
        check_gate_limits(self)


class ProportionalGovernor(Model):
    """Fig. 10: gate = reference + K x speed error, limited."""

    Parameters = ProportionalGovernorParameters
    figure = "Fig. 10, sec. 3.0"
    inputs = MechanicalHydraulicGovernor.inputs
    outputs = MechanicalHydraulicGovernor.outputs
    limit_flags = MechanicalHydraulicGovernor.limit_flags
    states = ()
    setpoints = MechanicalHydraulicGovernor.setpoints
    feedthrough = {"gate": ("speed", "speed_ref", "load_ref_change"),
                   "limit_flag": ("speed", "speed_ref", "load_ref_change")}
    switches = ("gate demand at GMAX (the gate stops following it; limit_flag changes)",
                "gate demand at GMIN (the gate stops following it; limit_flag changes)")
    native = "governor_proportional"
    symbols = {"w": ("speed",), "w_ref": ("speed_ref",), "dL": ("load_ref_change",),
               "G": ("gate",), "G_ref": ("gate_ref",)}
    equations = (
        Equation("G_d = G_ref + K*(w_ref - w) + dL", "Fig. 10: dG = -K dw"),
        Equation("G = clip(G_d, GMIN, GMAX)", "gate limits"),
        Equation("G_ref = gate_0 - K*(w_ref - w) - dL", "at initialisation: holds gate_0"),
        Equation("limit_flag = 16 if G >= GMAX and G_d > G or G <= GMIN and G_d < G else 0",
                 "limits passed (not in the paper)"),
    )
    terms = {"speed_error": "w_ref - w", "K_error": "K (w_ref - w)"}
    diagram = Diagram((
        summing("+speed_ref -speed", "speed_error", caption="speed error"),
        transfer("K", "speed_error", "K_error", "gain (Fig. 10)"),
        summing("+K_error +load_ref_change", "G_d", bias="G_ref", caption="gate demand"),
        limiter("GMIN", "GMAX", "G_d", "gate", "gate limits"),
        function("", "gate G_d", "limit_flag", "limit flag"),
    ))

    def initialize(self, u):
        speed, speed_ref, load_ref_change = u
        self.gate_ref = self.p.gate_0 - self.p.K * (speed_ref - speed) - load_ref_change
        return ()

    def derivatives(self, x, u):
        return ()

    def output(self, x, u):
        speed, speed_ref, load_ref_change = u
        p = self.p
        demand = self.gate_ref + p.K * (speed_ref - speed) + load_ref_change
        gate = min(max(demand, p.GMIN), p.GMAX)
        return (gate, demand_flag(gate, demand - gate, p.GMIN, p.GMAX))

    def event_indicators(self, x, u):
        speed, speed_ref, load_ref_change = u
        p = self.p
        demand = self.gate_ref + p.K * (speed_ref - speed) + load_ref_change
        return (demand - p.GMAX, demand - p.GMIN)
