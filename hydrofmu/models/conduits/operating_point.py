"""The operating point every model's defaults describe: the Appendix plant at rated gate."""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from .turbine import InelasticTurbine


@dataclass(frozen=True)
class OperatingPoint:
    gate: float
    flow: float
    head: float
    mech_power: float


@lru_cache(maxsize=1)
def appendix_operating_point() -> OperatingPoint:
    """Steady state of the Fig. 2 turbine of the Appendix plant at its rated gate, speed 1."""
    turbine = InelasticTurbine()
    u = turbine.default_inputs()
    power, flow, head = turbine.output(turbine.initialize(u), u)[:3]
    return OperatingPoint(gate=u[0], flow=flow, head=head, mech_power=power)
