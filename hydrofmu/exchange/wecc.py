"""The WECC GP and G2 governors' records: hydrofmu models them as GPWSCC and G2WSCC with PSLF's
parameters in PSLF's order (gpwscc, g2wscc); PSS/E's WSHYGP and WSHYDD records hold the same
in other units and order, converted here both ways.

PSS/E's CONs, in its order (GridPACK's WSHYGP parser, BSD-style, and OPAL-RT's ePHASORsim
Modelica library declare the same 30)::

    DB1 ERR TD KI TF KD KP R TT KG TP VELOPEN VELCLOSE PMAX PMIN DB2
    GV1 PGV1 GV2 PGV2 GV3 PGV3 GV4 PGV4 GV5 PGV5 ATURB BTURB TTURB TRATE

WSHYDD's are the same with K1, K2 and KI in the places of KI, KD and KP: OPAL-RT's WSHYDD
(the one public source of its order) names them K1, KD and KP and uses them as the
first-derivative gain, the second-derivative gain and the integral gain, PSLF's k1, k2, ki.

They hold what PSLF's records hold, in other units:

* DB1 and ERR, the intentional dead band and its hysteresis, are pu of speed (OPAL-RT applies
  them to the speed deviation), PSLF's db1 and Eps Hz: ``db1 = DB1 fnom``, at the models'
  nominal frequency (60 Hz, WECC's; the .dyr does not say); ERR, as Eps, must be 0 (a record
  with another is listed, not built, as one with a negative GV1);
* DB2, the backlash, is pu of the gate (on TRATE), PSLF's db2 MW: ``db2 = DB2 TRATE``; with
  TRATE 0 (the machine's MBASE, which a .dyr does not carry) a DB2 other than 0 is listed,
  not built;
* VELCLOSE is the closing velocity's magnitude (> 0: OPAL-RT limits at -VELCLOSE), PSLF's
  Velclose signed: ``Velclose = -VELCLOSE`` (a negative VELCLOSE is read as signed);
* five curve points where PSLF has six: Gv6 = Pgv6 = 0 (PSLF's "not used").

Reading converts; writing converts the other way and checks that reading it again gives the
value back to the bit. A WSHYGP value PSLF's form cannot hold exactly is refused for .dyd and
CGMES, naming it; a GPWSCC that WSHYGP cannot hold exactly (a sixth curve point, as the public
WECC records have, a dead band whose Hz has no exact pu) is written to a .dyr as hydrofmu's
user-model record of GPWSCC, in PSLF's order (as HYGOV4's), which the .dyr reader reads too.
"""
from __future__ import annotations

import dataclasses

from .errors import NotModelled
from ..params import ParameterError
from ..registry import REGISTRY

GPWSCC_CONS = ("Trate", "Pmax", "Pmin", "R", "Td", "Tf", "Tp", "Velopen", "Velclose", "Kp", "Kd",
               "Ki", "Kg", "Tturb", "Aturb", "Bturb", "Tt", "db1", "Eps", "db2",
               *(f"{k}{i}" for i in range(1, 7) for k in ("Gv", "Pgv")))
"""PSLF's order (gpwscc of a .dyd file, mwcap first), named alike in ``gpwscc``"""
G2WSCC_CONS = tuple("K1" if c == "Kp" else "K2" if c == "Kd" else c for c in GPWSCC_CONS)
"""PSLF's order (g2wscc), named alike in ``g2wscc``: GPWSCC's with K1, K2 for Kp, Kd"""
WSHYGP_CONS = ("DB1", "ERR", "TD", "KI", "TF", "KD", "KP", "R", "TT", "KG", "TP", "VELOPEN",
               "VELCLOSE", "PMAX", "PMIN", "DB2",
               *(f"{k}{i}" for i in range(1, 6) for k in ("GV", "PGV")),
               "ATURB", "BTURB", "TTURB", "TRATE")
"""PSS/E's WSHYGP CONs in its order"""
WSHYDD_CONS = tuple({"KI": "K1", "KD": "K2", "KP": "KI"}.get(c, c) for c in WSHYGP_CONS)
"""PSS/E's WSHYDD CONs in its order (OPAL-RT's K1, KD, KP named for what they are)"""

PSLF_FORM = {"WSHYGP": ("GPWSCC", WSHYGP_CONS, GPWSCC_CONS),
             "WSHYDD": ("G2WSCC", WSHYDD_CONS, G2WSCC_CONS)}
"""PSS/E's model -> (hydrofmu's, PSS/E's CONs, hydrofmu's parameters)"""
PSSE_FORM = {pslf: psse for psse, (pslf, _, _) in PSLF_FORM.items()}

_ALIKE = {"TD": "Td", "TF": "Tf", "R": "R", "TT": "Tt", "KG": "Kg", "TP": "Tp",
          "VELOPEN": "Velopen", "PMAX": "Pmax", "PMIN": "Pmin", "ATURB": "Aturb",
          "BTURB": "Bturb", "TTURB": "Tturb", "TRATE": "Trate",
          **{f"{k}{i}": f"{k.capitalize()}{i}" for i in range(1, 6) for k in ("GV", "PGV")}}
"""the CONs that are PSLF's parameters value for value"""
_GAINS = {"WSHYGP": {"KI": "Ki", "KD": "Kd", "KP": "Kp"},
          "WSHYDD": {"K1": "K1", "K2": "K2", "KI": "Ki"}}

FNOM = REGISTRY["gpwscc"].model.Parameters.fnom
"""Hz: the nominal frequency of DB1 and ERR (the models' default, 60 Hz)"""


def _scaled(where: str, name: str, value: float, factor: float, unit: str, pslf_name: str,
            check: bool) -> float:
    """``value * factor``; with ``check``, refused unless dividing gives ``value`` back."""
    scaled = value * factor
    if check and scaled / factor != value:
        raise ParameterError(f"{where}: {name} = {value!r} is {scaled!r} {unit} of PSLF's "
                             f"{pslf_name}, which does not give {value!r} back exactly: not "
                             "written")
    return scaled


def pslf_cons(where: str, model: str, cons: dict[str, float], check: bool = False
              ) -> dict[str, float]:
    """The GPWSCC or G2WSCC parameters (PSLF's, in PSLF's order) of a WSHYGP or WSHYDD
    record's CONs; ``check`` (writing) refuses a value whose conversion is not exact."""
    target, _, names = PSLF_FORM[model]
    if cons["ERR"]:
        raise NotModelled("ERR", f"ERR = {cons['ERR']!r}: the dead band's hysteresis, which "
                                 f"hydrofmu's {target} does not model (its convention is "
                                 "public nowhere)")
    if cons["GV1"] < 0.0:
        raise NotModelled("GV1", f"GV1 = {cons['GV1']!r}: a negative first gate selects a "
                                 "\"default hydro curve\", which no public text defines")
    if check and cons["VELCLOSE"] < 0.0:
        raise ParameterError(f"{where}: VELCLOSE = {cons['VELCLOSE']!r}: PSS/E's {model} "
                             "takes the closing velocity's magnitude (> 0); read as the signed "
                             "limit, it would be written back positive")
    values = {p: cons[c] for c, p in {**_ALIKE, **_GAINS[model]}.items()}
    values["Velclose"] = -abs(cons["VELCLOSE"])
    values["db1"] = _scaled(where, "DB1", cons["DB1"], FNOM, "Hz", "db1", check)
    values["Eps"] = 0.0
    if cons["DB2"] and not cons["TRATE"]:
        raise NotModelled("DB2", f"DB2 = {cons['DB2']!r} pu with TRATE = 0: hydrofmu's "
                                 f"{target} takes the backlash in MW, which needs the "
                                 "machine's MBASE, not in the .dyr (give TRATE)")
    values["db2"] = _scaled(where, "DB2", cons["DB2"], cons["TRATE"], "MW", "db2", check) \
        if cons["DB2"] else 0.0
    values.update(Gv6=0.0, Pgv6=0.0)
    return {p: values[p] for p in names}


def psse_cons(where: str, model: str, values: dict[str, float]) -> dict[str, float]:
    """The WSHYGP or WSHYDD CONs of a GPWSCC or G2WSCC record (``model``), each checked to
    read back exactly; what PSS/E's record cannot hold is refused, naming it."""
    psse = PSSE_FORM[model]
    _, names, _ = PSLF_FORM[psse]
    for point in ("Gv6", "Pgv6"):
        if values[point]:
            raise ParameterError(f"{where}: {point} = {values[point]!r}: PSS/E's {psse} has "
                                 "five curve points")
    cons = {c: values[p] for c, p in {**_ALIKE, **_GAINS[psse]}.items()}
    cons["VELCLOSE"] = -values["Velclose"]
    cons["ERR"] = 0.0  # the models' Eps is 0
    for con, name, factor, unit in (("DB1", "db1", FNOM, "Hz"),
                                    ("DB2", "db2", values["Trate"], "MW")):
        if not values[name]:
            cons[con] = 0.0
            continue
        if not factor:
            raise ParameterError(f"{where}: {name} = {values[name]!r} MW with Trate = 0: "
                                 f"PSS/E's {psse} takes {con} in pu of TRATE; give Trate")
        cons[con] = values[name] / factor
        if cons[con] * factor != values[name]:
            raise ParameterError(f"{where}: {name} = {values[name]!r} {unit} is "
                                 f"{cons[con]!r} pu in PSS/E's {psse} ({con}), which does not "
                                 f"give {values[name]!r} back exactly: not written")
    return {c: cons[c] for c in names}


def psse_form(record) -> tuple[str, dict[str, float], str]:
    """(model, CONs, why not) a record is written to a .dyr as: a GPWSCC or G2WSCC record as
    PSS/E's WSHYGP or WSHYDD where these hold it exactly, else (six curve points, a dead band
    without an exact pu value) as hydrofmu's user-model record in PSLF's order, as HYGOV4's,
    and why; another record as it is."""
    if record.model not in PSSE_FORM:
        return record.model, record.cons, ""
    where = record.label
    try:
        return PSSE_FORM[record.model], psse_cons(where, record.model, record.cons), ""
    except ParameterError as error:
        return record.model, record.cons, str(error).removeprefix(f"{where}: ")


def as_pslf(record):
    """A WSHYGP or WSHYDD record (a :class:`~.dyr.DyrRecord`) as the GPWSCC or G2WSCC record
    it is, for writing PSLF's or CGMES's form: each value checked to read back exactly.
    Another record as it is."""
    if record.model not in PSLF_FORM:
        return record
    where = record.label
    return dataclasses.replace(record, model=PSLF_FORM[record.model][0],
                               cons=pslf_cons(where, record.model, record.cons, check=True))
