"""Units used by hydrofmu, as FMI 2.0 ``UnitDefinitions`` (SI base-unit exponents and factor).

Per-unit quantities are dimensionless; they keep their own unit name so that a tool shows "pu".
"""
from __future__ import annotations

UNITS: dict[str, dict[str, float]] = {
    "pu": {},
    "pu/pu": {},
    "1": {},
    "s": {"s": 1},
    "pu/s": {"s": -1},
    "pu/s2": {"s": -2},
    "1/s": {"s": -1},
    "m": {"m": 1},
    "m2": {"m": 2},
    "m/s": {"m": 1, "s": -1},
    "m3/s": {"m": 3, "s": -1},
    "m/(m3/s)2": {"m": -5, "s": 2},
    "MW": {"kg": 1, "m": 2, "s": -3, "factor": 1e6},
    "MVA": {"kg": 1, "m": 2, "s": -3, "factor": 1e6},
}
"""Unit name -> FMI BaseUnit attributes (exponents of kg, m, s, A, K, mol, cd, rad; factor)."""


def check_unit(unit: str, where: str) -> str:
    """Return ``unit`` if hydrofmu knows it; otherwise raise naming where it was used."""
    if unit not in UNITS:
        raise ValueError(f"{where}: unknown unit {unit!r}; known units: {', '.join(UNITS)}")
    return unit
