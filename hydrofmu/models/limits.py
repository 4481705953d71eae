"""Physical limits a model reports, not hides: the ``limit_flag`` output and its bits.

The equations go on as they are when a limit is passed (the paper's reason to model a surge
tank, sec. 4.3, is to see it empty); past a flag the results describe no real plant. The FMU
logs a warning when a bit is newly set.
"""
from __future__ import annotations

from .base import Port

TANK_EMPTY, TANK_OVERFLOW, NEGATIVE_HEAD, GATE_OUTSIDE, DEMAND_BEYOND = 1.0, 2.0, 4.0, 8.0, 16.0
LIMIT_FLAGS = {TANK_EMPTY: "the surge tank is empty (level below tank_bottom)",
               TANK_OVERFLOW: "the surge tank overflows (level above tank_top)",
               NEGATIVE_HEAD: "the head at the turbine is negative (column separation)",
               GATE_OUTSIDE: "the gate input is outside [0, 1] (below 0 it counts as closed)",
               DEMAND_BEYOND: "the governor demands a gate beyond GMIN or GMAX (the gate is "
                              "held at the limit, without wind-up)"}


def flags(*bits: float) -> dict[float, str]:
    """The limits a model can reach, of LIMIT_FLAGS: what its ``limit_flags`` declares and its
    ``limit_flag`` port describes (a bit a model's equations cannot set is not claimed)."""
    return {bit: LIMIT_FLAGS[bit] for bit in bits}


def limit_flag_port(reachable: dict[float, str]) -> Port:
    """The ``limit_flag`` output of a model whose reachable limits are ``reachable``."""
    terms = ", ".join(f"{int(bit)} {text}" for bit, text in reachable.items())
    return Port("limit_flag", "1", f"physical limits passed, a sum of: {terms}", integer=True)


CONDUIT_FLAGS = flags(TANK_EMPTY, TANK_OVERFLOW, NEGATIVE_HEAD, GATE_OUTSIDE)
"""A conduit with a surge tank whose head at the turbine can fall below 0."""
PENSTOCK_FLAGS = flags(NEGATIVE_HEAD, GATE_OUTSIDE)
"""A penstock without a tank whose head at the turbine can fall below 0 (a travelling wave,
the manifold of several penstocks)."""
GOVERNOR_FLAGS = flags(DEMAND_BEYOND)
LIMIT_FLAG_PORT = limit_flag_port(CONDUIT_FLAGS)
GOVERNOR_FLAG_PORT = limit_flag_port(GOVERNOR_FLAGS)


def reversal_on_limit(push: float, value: float, low: float, high: float) -> float:
    """The event indicator of a switch that acts only while ``value`` sits on a limit and
    ``push`` drives it further out (a rate held at zero, an integrator stopped): ``push`` on
    the upper limit, ``-push`` on the lower one, so that it is positive while the limit holds
    and crosses zero when the push turns back; 1.0 between the limits, where the push's sign
    switches nothing. A steady state off the limits (push 0) thus has no indicator at zero,
    where an importer's root finder could not tell which side it starts on."""
    if value >= high:
        return push
    if value <= low:
        return -push
    return 1.0


def demand_flag(gate: float, push: float, low: float, high: float) -> float:
    """DEMAND_BEYOND when the gate sits on a limit and the demand (``push``, its sign the
    direction the governor wants) pushes it further out."""
    return DEMAND_BEYOND if (gate >= high and push > 0.0) or (gate <= low and push < 0.0) \
        else 0.0


def limit_flag(level: float | None, head: float, bottom: float = 0.0, top: float = 0.0,
               gate: float = 0.5) -> float:
    """The ``limit_flag`` value for a tank level (None: no tank), a head and a gate."""
    flag = NEGATIVE_HEAD if head < 0.0 else 0.0
    if not 0.0 <= gate <= 1.0:
        flag += GATE_OUTSIDE
    if level is not None:
        flag += TANK_EMPTY if level < bottom else TANK_OVERFLOW if level > top else 0.0
    return flag
