"""Hydro turbine-governors of a CGMES dynamics (DY) profile, read and written.

CGMES (IEC 61970-600, ENTSO-E's Common Grid Model Exchange Standard) exchanges dynamic models
as RDF/XML: each turbine-governor an element of its class (``cim:GovHydro1``) whose children
are its attributes (``cim:GovHydro1.rperm``), its ``DynamicsFunctionBlock.enabled`` flag and
its ``TurbineGovernorDynamics.SynchronousMachineDynamics`` (the machine's dynamics model, which
names its ``SynchronousMachine``). CGMES 2.4.15 (namespace ``CIM-schema-cim16``) and 3.0
(``CIM100``) name these alike; the reader matches local names, so both are read. A file, or a
``.zip`` of a model's profiles (then the equipment profile's ``SynchronousMachine`` gives each
machine's name and rated power ``RotatingMachine.ratedS``).

Reading is the standard library's XML parser. cimpy (1.2, the CIM library on PyPI checked)
has CGMES 2.4.15's classes only and imports whole models into its own objects; hydrofmu needs
a few dozen attributes of a few classes, in both versions.

Covered: ``GovHydro1`` -> hydrofmu's ``hygov`` (PSS/E's HYGOV), attribute for CON:

=========  ======  ==============================================================
CGMES      HYGOV   note
=========  ======  ==============================================================
rperm      R       permanent droop
rtemp      r       temporary droop
tr         Tr      washout (dashpot) time constant, s
tf         Tf      filter time constant, s
tg         Tg      gate servo time constant, s
velm       VELM    gate velocity limit, pu/s
gmax       GMAX    gate limits, pu
gmin       GMIN
tw         TW      water inertia time constant at rated flow, s
at         At      turbine gain, pu of mwbase
dturb      Dturb   turbine damping, pu of mwbase
qnl        qNL     no-load flow, pu
hdam       -       head at the dam, pu: PSS/E's HYGOV has it 1; another value is refused
mwbase     -       the base of the powers (At, Dturb, the mechanical power), MW
=========  ======  ==============================================================

``GovHydroPID2`` -> ``pidgov`` (PSS/E's PIDGOV), attribute for CON in PSS/E's order
(:data:`GOVHYDROPID2_TO_PIDGOV`): feedbackSignal is the ICON M (true: the gate fed back, 1;
false: the electrical power, 0), d is DTURB, the others are named alike; powers on mwbase.

``GovHydro4`` -> ``hygov4`` (PSLF's hygov4), :data:`GOVHYDRO4_TO_HYGOV4`: mwbase is Trate
(both the MW base of the governor's and turbine's per unit), gmax and gmin are Pmax and Pmin
(gate limits in both), qnl (2.4.15: qn1) is Qnl, the others are named alike; PSLF's Hdam1,
which CGMES lacks, is 0 ("not used"); db1 in Hz and db2 in MW in both. CGMES 3.0's ``model``
(simple, Francis/Pelton, Kaplan) is not read: the curve points say which.

``GovHydroWEH`` -> ``wehgov`` (PSS/E's WEHGOV), :data:`GOVHYDROWEH_TO_WEHGOV`: rpg and rpp
are R_PERM_GATE and R_PERM_PE, feedbackSignal the ICON M, gv1..gv5 and fl1..fl5 the gate-flow
table, fp1..fp10 and pmss1..pmss10 the flow-power table; powers on mwbase.

``GovHydroIEEE2`` -> ``ieeeg3`` (PSS/E's IEEEG3), :data:`GOVHYDROIEEE2_TO_IEEEG3`: the
turbine's Kturb, Aturb, Bturb as IEEEG3's A coefficients (one product fixed, A13 = 1); no gate
curve. ``GovHydro2`` (the same attributes with PSLF's dead bands db1, eps, db2: PSLF's ieeeg3)
likewise, when its dead bands are 0; IEEEG3 records are written as GovHydroIEEE2.

``GovHydroPID`` -> ``gpwscc`` (PSLF's gpwscc, the WECC GP governor; not PIDGOV, which is
GovHydroPID2), :data:`GOVHYDROPID_TO_GPWSCC`: mwbase is Trate, the others named alike; its
inputSignal must say what Tt says (true: the electrical power fed back, tt > 0).
``GovHydroDD`` -> ``g2wscc`` (PSLF's g2wscc, the WECC G2 governor) likewise,
:data:`GOVHYDRODD_TO_G2WSCC`, its gmax and gmin 0.

``GovHydroWPID`` -> ``wpidhy`` (PSS/E's WPIDHY), :data:`GOVHYDROWPID_TO_WPIDHY`: gv1, pgv1,
gv2, pgv2, pgv3 are G1, P1, G2, P2, P3, gv3 must be 1 and G0 is 0 (the curve from (0, 0)); the
others are named alike (velmax, velmin: VELMX, VELMN); powers on mwbase.

``GovHydroIEEE0`` -> ``ieeeg2`` (PSS/E's IEEEG2), :data:`GOVHYDROIEEE0_TO_IEEEG2`, named alike;
powers on mwbase.

The closing rate limits (GovHydroPID2.velmin, GovHydro4.uc) are read as :data:`CLOSING_RATES`
says. The other hydro classes of the standard are read and reported, not built (see
:data:`NOT_COVERED`); a governor with ``enabled`` false is read and reported, not built.
"""
from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

from .atomic import write_text
from .dyr import (G2WSCC_CONS, GPWSCC_CONS, HYGOV4_CONS, HYGOV_CONS, IEEEG2_CONS, IEEEG3_CONS,
                  PIDGOV_CONS, WEHGOV_CONS, WPIDHY_CONS, DyrRecord, NotModelled, parameter_sets)
from .ieeeg3_turbine import ieeeg3_coefficients, turbine_coefficients
from .text import finite_number
from .wecc import as_pslf
from ..params import ParameterError

RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
CIM16 = "http://iec.ch/TC57/2013/CIM-schema-cim16#"
"""CGMES 2.4.15's CIM namespace (written by :func:`write_dy`)"""

GOVHYDRO1_TO_HYGOV = {"rperm": "R", "rtemp": "r", "tr": "Tr", "tf": "Tf", "tg": "Tg",
                      "velm": "VELM", "gmax": "GMAX", "gmin": "GMIN", "tw": "TW", "at": "At",
                      "dturb": "Dturb", "qnl": "qNL"}
"""GovHydro1's attribute -> HYGOV's CON (the table above)"""
assert tuple(GOVHYDRO1_TO_HYGOV.values()) == HYGOV_CONS

GOVHYDROPID2_TO_PIDGOV = {"feedbackSignal": "M", "rperm": "RPERM", "treg": "TREG",
                          "kp": "KP", "ki": "KI", "kd": "KD", "ta": "TA", "tb": "TB",
                          "d": "DTURB", "g0": "G0", "g1": "G1", "p1": "P1", "g2": "G2",
                          "p2": "P2", "p3": "P3", "gmax": "GMAX", "gmin": "GMIN", "atw": "ATW",
                          "tw": "TW", "velmax": "VELMAX", "velmin": "VELMIN"}
"""GovHydroPID2's attribute -> PIDGOV's ICON or CON, in PSS/E's order"""
assert tuple(GOVHYDROPID2_TO_PIDGOV.values()) == PIDGOV_CONS

GOVHYDRO4_TO_HYGOV4 = {"mwbase": "Trate", "tg": "Tg", "tp": "Tp", "uo": "Uo", "uc": "Uc",
                       "gmax": "Pmax", "gmin": "Pmin", "rperm": "Rperm", "rtemp": "Rtemp",
                       "tr": "Tr", "tw": "Tw", "at": "At", "dturb": "Dturb", "hdam": "Hdam",
                       "qnl": "Qnl", "db1": "db1", "eps": "Eps", "db2": "db2",
                       **{f"{k}{i}": f"{k.capitalize()}{i}" for i in range(6)
                          for k in ("gv", "pgv")},
                       **{f"bgv{i}": f"Bgv{i}" for i in range(6)}, "bmax": "Bmax",
                       "tblade": "Tblade"}
"""GovHydro4's attribute -> HYGOV4's CON (PSLF's order but Hdam1, which CGMES lacks: read as
0, PSLF's "not used"); ``qnl`` is CGMES 3.0's name, 2.4.15 spells it ``qn1``"""
assert [c for c in HYGOV4_CONS if c != "Hdam1"] == sorted(
    GOVHYDRO4_TO_HYGOV4.values(), key=HYGOV4_CONS.index)

GOVHYDROIEEE0_TO_IEEEG2 = {"k": "K", "t1": "T1", "t2": "T2", "t3": "T3", "pmax": "PMAX",
                           "pmin": "PMIN", "t4": "T4"}
"""GovHydroIEEE0's attribute -> IEEEG2's CON: both the IEEE committee's 1973 simplified hydro
model, K (1 + s T2)/((1 + s T1)(1 + s T3)) on the speed error, the demand clamped to [Pmin,
Pmax], then (1 - s T4)/(1 + s T4/2) (VeraGrid's GovHydroIEEE0, MPL-2.0, and Dynawo's IEEEG2,
which its documentation gives as CGMES's GovHydroIEEE0, have these equations)"""
assert tuple(GOVHYDROIEEE0_TO_IEEEG2.values()) == IEEEG2_CONS

GOVHYDROWEH_TO_WEHGOV = {
    "feedbackSignal": "M", "rpg": "R_PERM_GATE", "rpp": "R_PERM_PE", "tpe": "TPE", "kp": "KP",
    "ki": "KI", "kd": "KD", "td": "TD", "tp": "TP", "tdv": "TDV", "tg": "TG",
    "gtmxop": "GTMXOP", "gtmxcl": "GTMXCL", "gmax": "GMAX", "gmin": "GMIN", "dturb": "DTURB",
    "tw": "TW", "db": "DB", "dpv": "DPV", "dicn": "DICN",
    **{f"{a}{i}": f"{c}{i}" for i in range(1, 6) for a, c in (("gv", "GATE"), ("fl", "FLOWG"))},
    **{f"{a}{i}": f"{c}{i}" for i in range(1, 11) for a, c in (("fp", "FLOWP"),
                                                                ("pmss", "PMECH"))}}
"""GovHydroWEH's attribute -> WEHGOV's ICON or CON: feedbackSignal true (the PID output fed
back) is M = 1, false (the gate or the electrical power) M = 0; the tables by name, so CGMES
settles nothing and needs nothing of the .dyr order question"""
assert sorted(GOVHYDROWEH_TO_WEHGOV.values()) == sorted(WEHGOV_CONS)

GOVHYDROIEEE2_TO_IEEEG3 = {"tg": "TG", "tp": "TP", "uo": "UO", "uc": "UC", "pmax": "PMAX",
                           "pmin": "PMIN", "rperm": "SIGMA", "rtemp": "DELTA", "tr": "TR",
                           "tw": "TW", "bturb": "A11", "aturb": "A21", "kturb": "A23"}
"""GovHydroIEEE2's attribute -> IEEEG3's CON. Both the IEEE committee's 1973 dashpot governor
(pilot lag, gate rate and position limits, permanent droop rperm = SIGMA, transient droop rtemp
= DELTA with the dashpot tr = TR: VeraGrid's GovHydroIEEE2, MPL-2.0, and hydrofmu's IEEEG3
write the same equations); the turbines, Kturb (1 + Aturb Tw s)/(1 + Bturb Tw s) and (A23 +
(A11 A23 - A13 A21) TW s)/(1 + A11 TW s), are the same for A11 = Bturb, A23 = Kturb and A13 A21
= Kturb (Bturb - Aturb): read with A13 = 1 and A21 = Kturb (Bturb - Aturb). IEEE2's gate curve
(gv1..gv6, pgv1..pgv6) must be all 0, the straight line IEEEG3 has. Written back, A13 must be 1
and Aturb = (A11 A23 - A21)/A23 must give A21 back exactly; else the record is refused, naming
what CGMES cannot hold (:mod:`hydrofmu.exchange.ieeeg3_turbine`)."""

GOVHYDROWPID_TO_WPIDHY = {"treg": "TREG", "reg": "REG", "kp": "KP", "ki": "KI", "kd": "KD",
                          "ta": "TA", "tb": "TB", "velmax": "VELMX", "velmin": "VELMN",
                          "gatmax": "GATMX", "gatmin": "GATMN", "tw": "TW", "pmax": "PMAX",
                          "pmin": "PMIN", "d": "D", "gv1": "G1", "pgv1": "P1", "gv2": "G2",
                          "pgv2": "P2", "pgv3": "P3"}
"""GovHydroWPID's attribute -> WPIDHY's CON, in PSS/E's order but G0. The gate-power curves:
WPIDHY's runs through (G0, 0), (G1, P1), (G2, P2), (1, P3); GovHydroWPID's through (gv1,
pgv1), (gv2, pgv2), (gv3, pgv3), each pgv the power at its gv, and gv3 = 1 (CGMES 3.0's text),
from (0, 0), where CGMES's text begins GovHydroPID's and GovHydroDD's. So G0 is 0 read, gv3
must be 1 (another value is listed, not built: WPIDHY's last point is at full gate), and a
WPIDHY with G0 other than 0 is refused for CGMES, naming G0. reg is REG with its sign (PSS/E's
REG multiplies Pe - Pref, so a 5 % droop is -0.05; CGMES names it "permanent drop" and takes
PSS/E's diagram), the powers are on mwbase."""
assert tuple(GOVHYDROWPID_TO_WPIDHY.values()) == tuple(c for c in WPIDHY_CONS if c != "G0")

GOVHYDROPID_TO_GPWSCC = {"mwbase": "Trate", "pmax": "Pmax", "pmin": "Pmin", "r": "R",
                         "td": "Td", "tf": "Tf", "tp": "Tp", "velop": "Velopen",
                         "velcl": "Velclose", "kp": "Kp", "kd": "Kd", "ki": "Ki", "kg": "Kg",
                         "tturb": "Tturb", "aturb": "Aturb", "bturb": "Bturb", "tt": "Tt",
                         "db1": "db1", "eps": "Eps", "db2": "db2",
                         **{f"{k}{i}": f"{k.capitalize()}{i}" for i in range(1, 7)
                            for k in ("gv", "pgv")}}
"""GovHydroPID's attribute -> GPWSCC's parameter (PSLF's gpwscc, the same WECC GP governor):
mwbase is Trate, the others named alike; its ``inputSignal`` (true: the electrical power fed
back) is PSLF's Tt > 0, and must agree with it"""
assert tuple(GOVHYDROPID_TO_GPWSCC.values()) == GPWSCC_CONS

GOVHYDRODD_TO_G2WSCC = {("k1" if a == "kp" else "k2" if a == "kd" else a):
                        ("K1" if c == "Kp" else "K2" if c == "Kd" else c)
                        for a, c in GOVHYDROPID_TO_GPWSCC.items()}
"""GovHydroDD's attribute -> G2WSCC's parameter (PSLF's g2wscc, the WECC G2 governor): as
GovHydroPID's, with k1, k2 for kp, kd; its gmax and gmin, which PSS/E's WSHYDD and PSLF's
g2wscc do not have, must be 0 (their typical values), and are written so"""
assert tuple(GOVHYDRODD_TO_G2WSCC.values()) == G2WSCC_CONS

GOVHYDRO2_DEAD_BANDS = ("db1", "eps", "db2")
"""GovHydro2 is GovHydroIEEE2 with PSLF's dead bands (GovHydro2's attributes are PSLF
ieeeg3's): built as IEEEG3 when all three are 0, which IEEEG3 has not"""

COVERED = {"GovHydro1": ("HYGOV", GOVHYDRO1_TO_HYGOV),
           "GovHydroIEEE0": ("IEEEG2", GOVHYDROIEEE0_TO_IEEEG2),
           "GovHydroPID2": ("PIDGOV", GOVHYDROPID2_TO_PIDGOV),
           "GovHydro4": ("HYGOV4", GOVHYDRO4_TO_HYGOV4),
           "GovHydroWEH": ("WEHGOV", GOVHYDROWEH_TO_WEHGOV),
           "GovHydroIEEE2": ("IEEEG3", GOVHYDROIEEE2_TO_IEEEG3),
           "GovHydro2": ("IEEEG3", GOVHYDROIEEE2_TO_IEEEG3),
           "GovHydroPID": ("GPWSCC", GOVHYDROPID_TO_GPWSCC),
           "GovHydroDD": ("G2WSCC", GOVHYDRODD_TO_G2WSCC),
           "GovHydroWPID": ("WPIDHY", GOVHYDROWPID_TO_WPIDHY)}
"""class -> (the PSS/E model hydrofmu builds it as, attribute -> CON)"""
MODEL_CLASS = {model: cls for cls, (model, _) in reversed(COVERED.items())}
RATED = ("HYGOV4", "GPWSCC", "G2WSCC")
"""the models whose power base is a CON of their own, Trate (CGMES's mwbase)"""
"""the class each model is written as (IEEEG3: GovHydroIEEE2, which has no dead bands)"""

CLOSING_RATES = {"GovHydroPID2": "velmin", "GovHydro4": "uc", "GovHydroWEH": "gtmxcl",
                 "GovHydroIEEE2": "uc", "GovHydro2": "uc", "GovHydroPID": "velcl",
                 "GovHydroDD": "velcl", "GovHydroWPID": "velmin"}
"""A closing rate limit: the standard's text calls it a "maximum closing velocity" and gives a
positive typical value (GovHydro4.uc 0.2), PSS/E and PSLF a signed lower limit (< 0). A positive
value is read as the magnitude (a lower rate limit above 0 would forbid closing the gate at
all), a negative one as the signed limit; written back signed, as PSS/E and PSLF have it."""

NOT_COVERED = {name: "read, not built: hydrofmu does not model it" for name in (
    "GovHydro3", "GovHydroFrancis", "GovHydroPelton", "GovHydroR")}
"""the standard's other hydro turbine-governors, and where each stands"""


@dataclass(frozen=True)
class Governor:
    """One hydro turbine-governor of a DY profile."""
    cls: str
    mrid: str
    name: str
    enabled: bool
    machine: str
    """the name of its synchronous machine (its mRID where the equipment profile is not
    given)"""
    rated_s: float | None
    """the machine's rated apparent power [MVA], where the equipment profile gives it"""
    values: dict[str, float]
    """its attributes as read (mwbase among them)"""
    record: DyrRecord | None
    """what hydrofmu builds (a covered class, enabled), as a PSS/E record of its model: bus
    and machine id from a machine named ``"BUS ID"`` (as :func:`dy_text` names them), else
    bus 0 and the machine's name"""
    reason: str = ""
    """why a governor of a covered class is not built: the value that uses what hydrofmu does
    not model (hdam other than 1, a gate curve or dead band IEEEG3 has not, gmax or gmin)"""


@dataclass(frozen=True)
class DyFile:
    governors: list[Governor]
    """every hydro turbine-governor, in file order"""


def _local(tag: str) -> str:
    return tag.rpartition("}")[2]


def _about(element) -> str:
    ident = element.get(f"{{{RDF}}}ID") or element.get(f"{{{RDF}}}about") or ""
    return ident.lstrip("#")


def _parse(path: Path, name: str, data: bytes):
    try:
        return ElementTree.fromstring(data)
    except ElementTree.ParseError as error:
        raise ParameterError(f"{path}{f' ({name})' if name else ''}: not well-formed XML "
                             f"({error})") from None


def _documents(path: Path) -> list[tuple[str, bytes]]:
    try:
        if path.suffix.lower() == ".zip":
            with zipfile.ZipFile(path) as archive:
                return [(n, archive.read(n)) for n in archive.namelist()
                        if n.lower().endswith(".xml")]
        return [("", path.read_bytes())]
    except FileNotFoundError:
        raise ParameterError(f"{path}: CGMES file not found") from None
    except IsADirectoryError:
        raise ParameterError(f"{path}: is a folder; expected a CGMES .xml or .zip") from None
    except zipfile.BadZipFile:
        raise ParameterError(f"{path}: not a zip archive of CGMES profiles") from None


def read_dy(path: str | Path) -> DyFile:
    """Every hydro turbine-governor of a DY profile (an .xml, or a .zip of profiles); a
    malformed file or governor is a ParameterError naming the file and the governor."""
    path = Path(path)
    roots = [(name, _parse(path, name, data)) for name, data in _documents(path)]
    elements = {}  # mRID -> element, over every document
    for _, root in roots:
        for element in root:
            if _about(element):
                elements.setdefault(_about(element), element)
    governors = []
    for name, root in roots:
        for element in root:
            cls = _local(element.tag)
            if cls in COVERED or cls in NOT_COVERED:
                governors.append(_governor(path, name, element, cls, elements))
    if not governors:
        raise ParameterError(f"{path}: no hydro turbine-governor (GovHydro...) in it")
    return DyFile(governors)


def _child(element, suffix: str):
    for child in element:
        if _local(child.tag).endswith(suffix):
            return child
    return None


def _reference(element, suffix: str) -> str:
    child = _child(element, suffix)
    return "" if child is None else (child.get(f"{{{RDF}}}resource") or "").lstrip("#")


def _text(element, suffix: str) -> str | None:
    child = _child(element, suffix)
    return None if child is None or child.text is None else child.text.strip()


def _governor(path: Path, document: str, element, cls: str, elements) -> Governor:
    mrid = _about(element)
    where = f"{path}{f' ({document})' if document else ''}: {cls} {mrid or '(no rdf:ID)'}"
    if not mrid:
        raise ParameterError(f"{where}: no rdf:ID or rdf:about")
    values = {}
    for child in element:
        attribute = _local(child.tag)
        if not attribute.startswith(f"{cls}."):
            continue
        key, text = attribute[len(cls) + 1:], (child.text or "").strip()
        if cls == "GovHydro4" and key == "qn1":  # CGMES 2.4.15's name of qnl
            key = "qnl"
        if text in ("true", "false"):  # a flag (GovHydroPID2.feedbackSignal)
            values[key] = float(text == "true")
            continue
        value = finite_number(text)
        if value is None:
            raise ParameterError(f"{where}: {cls}.{key} = {text!r}: expected a finite number")
        values[key] = value
    enabled_text = _text(element, "DynamicsFunctionBlock.enabled")
    if enabled_text not in (None, "true", "false"):
        raise ParameterError(f"{where}: DynamicsFunctionBlock.enabled = {enabled_text!r}: "
                             "expected true or false")
    enabled = enabled_text != "false"
    dynamics = _reference(element, "TurbineGovernorDynamics.SynchronousMachineDynamics")
    if not dynamics:
        raise ParameterError(f"{where}: no TurbineGovernorDynamics.SynchronousMachineDynamics"
                             " (the synchronous machine it governs)")
    machine_ref = _reference(elements[dynamics], "SynchronousMachineDynamics.SynchronousMachine"
                             ) if dynamics in elements else ""
    machine = elements.get(machine_ref)
    name = (_text(machine, "IdentifiedObject.name") if machine is not None else None) \
        or machine_ref or dynamics
    rated = _text(machine, "RotatingMachine.ratedS") if machine is not None else None
    record, reason = None, ""
    if cls in COVERED and enabled:
        try:
            record = _record(where, cls, values, name)
        except NotModelled as error:  # listed, not built
            reason = str(error)
    return Governor(cls, mrid, _text(element, "IdentifiedObject.name") or "", enabled, name,
                    float(rated) if rated else None, values, record, reason)


def _record(where: str, cls: str, values: dict[str, float], machine: str) -> DyrRecord:
    model, mapping = COVERED[cls]
    needed = (*mapping, "mwbase", *(("gv3",) if cls == "GovHydroWPID" else ()))
    missing = [a for a in dict.fromkeys(needed) if a not in values]
    if missing:
        raise ParameterError(f"{where}: missing {', '.join(f'{cls}.{a}' for a in missing)}")
    if cls == "GovHydro1" and values.get("hdam", 1.0) != 1.0:
        raise NotModelled("hdam", f"{cls}.hdam = {values['hdam']!r}: PSS/E's HYGOV, which "
                                  "hydrofmu builds, has the head at the dam 1 pu")
    cons = {con: values[attribute] for attribute, con in mapping.items()}
    if cls == "GovHydroDD":
        limits = [a for a in ("gmax", "gmin") if values.get(a)]
        if limits:
            raise NotModelled(limits[0], f"{cls}.{limits[0]} = {values[limits[0]]!r}: PSS/E's "
                                         "WSHYDD and PSLF's g2wscc, as hydrofmu's G2WSCC, have "
                                         "no governor output limits (gmax, gmin must be 0)")
    if cls in ("GovHydroPID", "GovHydroDD") and "inputSignal" in values \
            and values["inputSignal"] != float(values["tt"] > 0.0):
        raise ParameterError(f"{where}: {cls}.inputSignal = "
                             f"{'true' if values['inputSignal'] else 'false'} with tt = "
                             f"{values['tt']!r}: hydrofmu's {model}, as PSLF's {model.lower()}, "
                             "feeds the electrical power back exactly when tt > 0")
    if cls in CLOSING_RATES:
        con = mapping[CLOSING_RATES[cls]]
        cons[con] = -abs(cons[con])
    if model in ("PIDGOV", "WEHGOV"):
        cons["M"] = int(cons["M"])  # PSS/E's ICON
        cons = {c: cons[c] for c in (PIDGOV_CONS if model == "PIDGOV" else WEHGOV_CONS)}
    if model == "HYGOV4":
        cons = {c: cons.get(c, 0.0) for c in HYGOV4_CONS}  # Hdam1 0: not used
    if model == "WPIDHY":
        if values["gv3"] != 1.0:
            raise NotModelled("gv3", f"{cls}.gv3 = {values['gv3']!r}: PSS/E's WPIDHY, which "
                                     "hydrofmu builds, has its curve's last point at full gate"
                                     " (gv3 = 1)")
        cons = {c: cons.get(c, 0.0) for c in WPIDHY_CONS}  # G0 0: the curve from (0, 0)
    if model == "IEEEG3":
        curve = [f"{k}{i}" for i in range(1, 7) for k in ("gv", "pgv") if values.get(f"{k}{i}")]
        if curve:
            raise NotModelled(curve[0], f"{cls}.{curve[0]} = {values[curve[0]]!r}: PSS/E's "
                                        "IEEEG3, which hydrofmu builds, has no gate curve (all "
                                        "of gv1..gv6, pgv1..pgv6 0: the straight line)")
        bands = [a for a in GOVHYDRO2_DEAD_BANDS if values.get(a)] if cls == "GovHydro2" else []
        if bands:
            raise NotModelled(bands[0], f"{cls}.{bands[0]} = {values[bands[0]]!r}: PSS/E's "
                                        "IEEEG3, which hydrofmu builds, has no dead bands (db1, "
                                        "eps, db2 all 0)")
        cons.update(ieeeg3_coefficients(values["kturb"], values["aturb"], values["bturb"]))
        cons = {c: cons[c] for c in IEEEG3_CONS}
    bus, _, ident = machine.partition(" ")  # "BUS ID", as hydrofmu writes machines
    bus = int(bus) if bus.isdigit() and ident and " " not in ident else 0
    return DyrRecord(bus, model, ident if bus else machine, 0,
                     parameter_sets(where, model, cons), cons,
                     None if model in RATED else values["mwbase"])


def fmu_name(governor: Governor) -> str:
    """``HYGOV_G1.fmu``: the model hydrofmu builds and the machine's name."""
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in governor.machine) or "_"
    return f"{governor.record.model}_{safe}.fmu"


# ------------------------------------------------------------------ writing
def dy_text(records: list[DyrRecord], mwbase: float | None = None) -> str:
    """HYGOV, IEEEG2, IEEEG3, PIDGOV, WEHGOV, WPIDHY, HYGOV4, GPWSCC and G2WSCC records as a CGMES
    2.4.15 DY profile: per record its class (:data:`MODEL_CLASS`), the
    SynchronousMachineSimplified it governs and that machine, named ``"BUS ID"``; each value
    the shortest text that reads back exactly. A record read from a .dyr does not carry its
    power base: ``mwbase`` [MW] gives it to the records without one (HYGOV4's, GPWSCC's and
    G2WSCC's is their Trate). A value CGMES cannot hold is refused, naming it: HYGOV4's Hdam1
    other than 0, and Trate 0 ("the machine's base": mwbase must be a number of MW)."""
    lines = ['<?xml version="1.0" encoding="utf-8"?>',
             f'<rdf:RDF xmlns:rdf="{RDF}" xmlns:cim="{CIM16}">']
    for i, record in enumerate(map(as_pslf, records), 1):
        machine = _xml(f"{record.bus} {record.machine}")
        where = record.label
        if record.model not in MODEL_CLASS:
            raise ParameterError(f"{where}: CGMES writing covers "
                                 f"{', '.join(MODEL_CLASS)} ({', '.join(COVERED)})")
        cls = MODEL_CLASS[record.model]
        inverse = {con: attribute for attribute, con in COVERED[cls][1].items()}
        cons = dict(record.cons)
        if record.model in RATED and cons["Trate"] == 0:
            raise ParameterError(f"{where}: Trate = 0 (the machine's base): CGMES's mwbase "
                                 "is a number of MW; give Trate the turbine's MW")
        if record.model == "HYGOV4":
            if cons["Hdam1"] != 0:
                raise ParameterError(f"{where}: Hdam1 = {cons['Hdam1']!r}: CGMES's GovHydro4 "
                                     "has no Hdam1 (only hdam); set Hdam to it and Hdam1 to 0")
            del cons["Hdam1"]
        if record.model == "WPIDHY":
            if cons["G0"] != 0:
                raise ParameterError(f"{where}: G0 = {cons['G0']!r}: CGMES's {cls} has no G0 "
                                     "(its gate-power curve begins at (0, 0)); only a WPIDHY "
                                     "with G0 = 0 can be written")
            del cons["G0"]
        if record.model == "IEEEG3":
            turbine = turbine_coefficients(where, cons, f"CGMES's {cls}")
            cons = {c: v for c, v in cons.items() if c not in ("A11", "A13", "A21", "A23")}
        values = {inverse[con]: value for con, value in cons.items()}
        if record.model == "IEEEG3":
            values.update(turbine)
            values.update({f"{k}{i}": 0.0 for i in range(1, 7) for k in ("gv", "pgv")})
        if record.model in ("GPWSCC", "G2WSCC"):
            values["inputSignal"] = cons["Tt"] > 0.0
        if record.model == "WPIDHY":
            values["gv3"] = 1.0
        if record.model == "G2WSCC":
            values.update(gmax=0.0, gmin=0.0)
        if record.model not in RATED:  # HYGOV, IEEEG2, IEEEG3, PIDGOV, WEHGOV, WPIDHY
            base = record.mwbase if record.mwbase is not None else mwbase
            if base is None:
                raise ParameterError(f"{where}: CGMES needs its power base (mwbase), which "
                                     "this record does not carry (a .dyr record never does, a "
                                     ".dyd one without mwcap): give --mwbase MW (the machine's "
                                     "MVA base)")
            values["mwbase"] = base
        if record.model == "HYGOV":
            values["hdam"] = 1.0
        if record.model == "HYGOV4":
            values["qn1"] = values.pop("qnl")  # CGMES 2.4.15's name
        lines += [f'  <cim:SynchronousMachine rdf:ID="_sm{i}">',
                  f"    <cim:IdentifiedObject.name>{machine}</cim:IdentifiedObject.name>",
                  "  </cim:SynchronousMachine>",
                  f'  <cim:SynchronousMachineSimplified rdf:ID="_smd{i}">',
                  "    <cim:SynchronousMachineDynamics.SynchronousMachine "
                  f'rdf:resource="#_sm{i}"/>',
                  "  </cim:SynchronousMachineSimplified>",
                  f'  <cim:{cls} rdf:ID="_gov{i}">',
                  f"    <cim:IdentifiedObject.name>{record.model} {machine}"
                  "</cim:IdentifiedObject.name>",
                  "    <cim:DynamicsFunctionBlock.enabled>true"
                  "</cim:DynamicsFunctionBlock.enabled>",
                  "    <cim:TurbineGovernorDynamics.SynchronousMachineDynamics "
                  f'rdf:resource="#_smd{i}"/>']
        for key, value in sorted(values.items()):
            text = ("true" if value else "false") if key in ("feedbackSignal", "inputSignal") \
                else repr(value)
            lines.append(f"    <cim:{cls}.{key}>{text}</cim:{cls}.{key}>")
        lines.append(f"  </cim:{cls}>")
    lines.append("</rdf:RDF>")
    return "\n".join(lines) + "\n"


def _xml(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_dy(records: list[DyrRecord], path: str | Path, mwbase: float | None = None
             ) -> Path:
    return write_text(path, dy_text(records, mwbase))  # refused before anything is written
