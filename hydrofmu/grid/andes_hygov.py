"""ANDES's HYGOV written as PSS/E's: the parameters under which hydrofmu's HYGOV has its equations.

ANDES (2.0, ``andes/models/governor/hygov.py``) implements HYGOV on the *system* power base:
it converts R and r by Sb/Sn and GMAX, GMIN, VELM, qNL and Dt by Sn/Sb (Sn the generator's
MVA, Sb the system's), and keeps Tf, Tr, Tg, Tw, At. Its equations, in those bases::

    pd  = -(speed - 1) + R q0 - R c                  (q0: the initial flow)
    Tf dx/dt = pd - x
    dz/dt = x                                        (integrator gain 1; Tr is not used)
    c   = z + x / r                                  (desired gate)
    Tg dg/dt = c - g,   h = (q / g)^2,   Tw dq/dt = 1 - h
    Pm  = At h (q - qNL) - Dt (speed - 1) g

Written in the machine base (every gate, flow and power divided by k = Sn / Sb), R, r, the
filter, the servo and the turbine law are PSS/E's, but three terms keep a factor k: the
integrator's gain becomes 1/k, the flow equation ``k Tw dq/dt = 1 - h`` and the damping
``k Dt``. PSS/E's PI block ``(1 + Tr s) / (r Tr s)`` has the integral gain ``1 / (r Tr)``. So
while no limit binds, ANDES's HYGOV with (R, r, Tr, Tf, Tg, Tw, At, Dt, qNL) is PSS/E's (and
hydrofmu's) HYGOV with::

    R, r, Tf, Tg, At, qNL as they are,   Tr = k / r,   TW = k Tw,   Dturb = k Dt

(for a generator rated at the system base, k = 1, only ``Tr = 1 / r`` differs). The limits do
not map: ANDES holds the integrator state z within GMIN..GMAX and limits its rate by VELM minus
x / r, where PSS/E limits the desired gate c and its rate; they are carried over as they are.

The other way round (:func:`andes_parameters`), a PSS/E HYGOV record is ANDES's HYGOV with
``Tw = TW / k`` and ``Dt = Dturb / k`` if its Tr is k / r; ANDES has no Tr to take any other. A
PSS/E case's large aggregated machines make k large (12,613 MVA on a 100 MVA base in the
reduced WECC case): read as they are, ANDES's HYGOVs act with water time constants of 15 k s
(1,900 s), outside any conduit; given TW / k, they act as the records' own, with only Tr set.
"""
from __future__ import annotations

ANDES_HYGOV_PARAMETERS = ("R", "r", "Tr", "Tf", "Tg", "VELM", "GMAX", "GMIN", "Tw", "At", "Dt",
                          "qNL")
"""ANDES's HYGOV parameters (its names, on the machine base, as in a case file)."""

ANDES_DEFAULTS = {"R": 0.05, "r": 1.0, "Tr": 1.0, "Tf": 0.05, "Tg": 0.05, "VELM": 0.3,
                  "GMAX": 1.0, "GMIN": 0.0, "Tw": 1.0, "At": 1.0, "Dt": 0.0, "qNL": 0.1}
"""ANDES 2.0's defaults of its HYGOV, for parameters a study leaves out."""


def pss_e_parameters(andes: dict[str, float], machine_to_system: float) -> dict[str, float]:
    """hydrofmu HYGOV parameters (PSS/E form, machine base) equal to ANDES's HYGOV with the
    parameters ``andes`` on a generator of ``machine_to_system`` = Sn / Sb."""
    p = {**ANDES_DEFAULTS, **andes}
    k = machine_to_system
    return {"R": p["R"], "r": p["r"], "Tr": k / p["r"], "Tf": p["Tf"], "Tg": p["Tg"],
            "VELM": p["VELM"], "GMAX": p["GMAX"], "GMIN": p["GMIN"], "TW": k * p["Tw"],
            "At": p["At"], "Dturb": k * p["Dt"], "qNL": p["qNL"]}


def andes_parameters(pss_e: dict[str, float], machine_to_system: float) -> dict[str, float]:
    """ANDES HYGOV parameters under which ANDES's HYGOV, on a generator of
    ``machine_to_system`` = Sn / Sb, has the equations of PSS/E's HYGOV with the parameters
    ``pss_e`` but for Tr, which is then k / r (:func:`pss_e_parameters` of them gives those
    parameters back, with that Tr)."""
    k = machine_to_system
    p = pss_e
    return {"R": p["R"], "r": p["r"], "Tr": k / p["r"], "Tf": p["Tf"], "Tg": p["Tg"],
            "VELM": p["VELM"], "GMAX": p["GMAX"], "GMIN": p["GMIN"], "Tw": p["TW"] / k,
            "At": p["At"], "Dt": p["Dturb"] / k, "qNL": p["qNL"]}
