"""Operating points of a turbine model: its steady power at a gate, and the gate for a power.

A turbine-conduit model initialises to its steady state at the gate it is given (``initialize``,
``output``: the state its FMU starts in), so a plant is started at a power by solving for the
gate (Fig. 22's two plants at one power; a grid unit at its generator's power-flow power).
"""
from __future__ import annotations

from typing import Mapping

import numpy as np
from scipy.optimize import brentq

from ..models.conduits.turbine import GATE_CLOSED

GATE_TOLERANCE = 1e-15
"""Of a gate solved for a power [pu]: the steady power then matches to ~1e-15 pu."""


def steady_power(turbine, gate: float, inputs: Mapping[str, float] | None = None) -> float:
    """Mechanical power [pu] of the model instance ``turbine`` at rest at ``gate`` and rated
    speed, its other inputs at ``inputs`` or their start values."""
    given = inputs or {}
    u = tuple(gate if port.name == "gate" else 1.0 if port.name == "speed"
              else given.get(port.name, port.start) for port in turbine.inputs)
    outputs = [port.name for port in turbine.outputs]
    return float(turbine.output(turbine.initialize(u), u)[outputs.index("mech_power")])


def gate_for_power(turbine, power: float, lowest: float, highest: float,
                   inputs: Mapping[str, float] | None = None) -> float:
    """The gate in [lowest, highest] at which ``turbine`` gives ``power`` in steady state; a
    ValueError saying the powers it can give if none does."""
    low = max(lowest, GATE_CLOSED)
    p_low, p_high = (steady_power(turbine, g, inputs) for g in (low, highest))
    if not p_low <= power <= p_high:
        raise ValueError(f"{power:.6g} pu is outside the {p_low:.6g} to {p_high:.6g} pu the "
                         f"turbine gives at gates {low:g} to {highest:g} pu")
    return brentq(lambda g: steady_power(turbine, g, inputs) - power, low, highest,
                  xtol=GATE_TOLERANCE, rtol=4 * np.finfo(float).eps)
