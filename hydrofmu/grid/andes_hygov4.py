"""ANDES's HYGOV4 and PSLF's (hydrofmu's ``hygov4``): the parameters under which they have the
same equations.

ANDES (2.0, ``andes/models/governor/hygov4.py``) implements HYGOV4 on the *system* power base:
it converts Rperm and Rtemp by Sb/Sn and UO, UC, PMAX, PMIN, Dturb, Hdam and qNL by Sn/Sb (Sn
the generator's MVA, Sb the system's), so that its gate G, flow q and power are per unit of Sb.
Written in the machine base (each divided by k = Sn/Sb), the droops, the dashpot, the pilot
servo, the limits and the turbine law ``h = (q/G)^2`` are PSLF's, but four terms keep a factor
k: the gate servo ``dG/dt = clip(x/(k Tg), Uc, Uo)``, the flow equation ``k Tw dq/dt = k Hdam
- h``, and the damping ``k Dturb``. So ANDES's HYGOV4 with (Tg, Tw, Hdam, Dturb) has the
equations of PSLF's with ``k Tg, k Tw, k Hdam, k Dturb``; the other way round (what a
hydrofmu HYGOV4 is given here), ANDES takes Tg/k, Tw/k, Hdam/k and Dturb/k.

ANDES's HYGOV4 has no gate-power curve, no dead bands, no backlash and no turbine rating: a
record that gives any of them (or a Kaplan blade) has no ANDES twin, and is refused for that.
PSLF's power ``(Trate/MBASE)(At h (q - Qnl) - Dturb dw G)`` on a turbine rated otherwise than
its machine has the ratio folded into At and Dturb.
"""
from __future__ import annotations

from ..params import ParameterError

WITHOUT_TWIN = ("db1", "Eps", "db2", "Gv0", "Pgv0", "Gv1", "Pgv1", "Gv2", "Pgv2", "Gv3", "Pgv3",
                "Gv4", "Pgv4", "Gv5", "Pgv5", "Bgv0", "Bgv1", "Bgv2", "Bgv3", "Bgv4", "Bgv5",
                "Bmax", "Tblade")
"""hygov4 parameters ANDES's HYGOV4 has nothing for: each must be 0"""


def andes_hygov4_parameters(pslf: dict[str, float], machine_to_system: float,
                            rating: float, where: str) -> dict[str, float]:
    """ANDES HYGOV4 parameters under which ANDES's HYGOV4, on a generator of
    ``machine_to_system`` = Sn / Sb rated ``rating`` MVA, has the equations of hydrofmu's
    HYGOV4 with the parameters ``pslf``; a ParameterError naming what ANDES cannot take."""
    given = [name for name in WITHOUT_TWIN if pslf.get(name, 0.0)]
    if given:
        raise ParameterError(f"{where}: ANDES's HYGOV4 has no {given[0]} (nor a gate curve, "
                             f"dead bands or a blade): {given[0]} = {pslf[given[0]]!r} has no "
                             "twin in ANDES to validate against")
    k = machine_to_system
    rated = pslf.get("Trate", 0.0)
    ratio = rated / rating if rated else 1.0  # Trate/MBASE, folded into At and Dturb
    head = pslf["Hdam1"] if pslf.get("Hdam1", 0.0) > 0 else pslf["Hdam"]
    return {"Rperm": pslf["Rperm"], "Rtemp": pslf["Rtemp"], "UO": pslf["Uo"],
            "UC": pslf["Uc"], "PMAX": pslf["Pmax"], "PMIN": pslf["Pmin"], "Tp": pslf["Tp"],
            "Tg": pslf["Tg"] / k, "Tr": pslf["Tr"], "Tw": pslf["Tw"] / k,
            "At": pslf["At"] * ratio, "Dturb": pslf["Dturb"] * ratio / k, "Hdam": head / k,
            "qNL": pslf["Qnl"]}
