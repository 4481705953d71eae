"""Hydro turbine-governors of a CGMES dynamics (DY) profile, read and written.

CGMES (IEC 61970-600, ENTSO-E's Common Grid Model Exchange Standard) exchanges dynamic models
as RDF/XML: each turbine-governor an element of its class (``cim:GovHydro1``) whose children
are its attributes (``cim:GovHydro1.rperm``), its ``DynamicsFunctionBlock.enabled`` flag and
its ``TurbineGovernorDynamics.SynchronousMachineDynamics`` (the machine's dynamics model, which
names its ``SynchronousMachine``). CGMES 2.4.15 (namespace ``CIM-schema-cim16``) and 3.0
(``CIM100``) name these alike; the reader matches local names, so both are read. A file, or a
``.zip`` of a model's profiles (then the equipment profile's ``SynchronousMachine`` gives each
machine's name and rated power ``RotatingMachine.ratedS``).

Reading is the standard library's XML parser: no maintained CIM library on PyPI reads DY for
both versions (``cimpy`` 1.2 has 2.4.15 classes only and imports whole models into its own
objects; hydrofmu needs a few dozen attributes of a dozen classes).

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

The other hydro classes of the standard are read and reported, not built (see
:data:`NOT_COVERED`); a governor with ``enabled`` false is read and reported, not built.
"""
from __future__ import annotations

import math
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

from .atomic import atomic_path
from .dyr import HYGOV_CONS, DyrRecord, parameter_sets
from ..params import ParameterError

RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
CIM16 = "http://iec.ch/TC57/2013/CIM-schema-cim16#"
"""CGMES 2.4.15's CIM namespace (written by :func:`write_dy`)"""

GOVHYDRO1_TO_HYGOV = {"rperm": "R", "rtemp": "r", "tr": "Tr", "tf": "Tf", "tg": "Tg",
                      "velm": "VELM", "gmax": "GMAX", "gmin": "GMIN", "tw": "TW", "at": "At",
                      "dturb": "Dturb", "qnl": "qNL"}
"""GovHydro1's attribute -> HYGOV's CON (the table above)"""
assert tuple(GOVHYDRO1_TO_HYGOV.values()) == HYGOV_CONS

COVERED = {"GovHydro1": ("HYGOV", GOVHYDRO1_TO_HYGOV)}
"""class -> (the PSS/E model hydrofmu builds it as, attribute -> CON)"""

NOT_COVERED = {
    "GovHydro4": "read, not built: its correspondence with PSLF's hygov4 is not yet mapped",
    "GovHydroPID2": "read, not built: its correspondence with PSS/E's PIDGOV is not yet mapped",
    "GovHydroWPID": "read, not built: its correspondence with PSS/E's WPIDHY is not yet mapped",
    "GovHydroWEH": "read, not built: its correspondence with PSS/E's WEHGOV is not yet mapped",
    "GovHydroIEEE0": "read, not built: hydrofmu models IEEEG2, not yet compared with it",
    "GovHydroIEEE2": "read, not built: hydrofmu models IEEEG3, not yet compared with it",
    **{name: "read, not built: hydrofmu does not model it" for name in (
        "GovHydro2", "GovHydro3", "GovHydroDD", "GovHydroFrancis", "GovHydroPelton",
        "GovHydroPID", "GovHydroR")},
}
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
        if text in ("true", "false"):  # a flag (GovHydroPID2.feedbackSignal)
            values[key] = float(text == "true")
            continue
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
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
    record = None
    if cls in COVERED and enabled:
        record = _record(where, cls, values, name)
    return Governor(cls, mrid, _text(element, "IdentifiedObject.name") or "", enabled, name,
                    float(rated) if rated else None, values, record)


def _record(where: str, cls: str, values: dict[str, float], machine: str) -> DyrRecord:
    model, mapping = COVERED[cls]
    missing = [a for a in (*mapping, "mwbase") if a not in values]
    if missing:
        raise ParameterError(f"{where}: missing {', '.join(f'{cls}.{a}' for a in missing)}")
    if cls == "GovHydro1" and values.get("hdam", 1.0) != 1.0:
        raise ParameterError(f"{where}: {cls}.hdam = {values['hdam']!r}: PSS/E's HYGOV, "
                             "which hydrofmu builds, has the head at the dam 1 pu")
    cons = {con: values[attribute] for attribute, con in mapping.items()}
    bus, _, ident = machine.partition(" ")  # "BUS ID", as hydrofmu writes machines
    bus = int(bus) if bus.isdigit() and ident and " " not in ident else 0
    return DyrRecord(bus, model, ident if bus else machine, 0,
                     parameter_sets(where, model, cons), cons)


def fmu_name(governor: Governor) -> str:
    """``HYGOV_G1.fmu``: the model hydrofmu builds and the machine's name."""
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in governor.machine) or "_"
    return f"{governor.record.model}_{safe}.fmu"


# ------------------------------------------------------------------ writing
def dy_text(records: list[tuple[DyrRecord, float]]) -> str:
    """HYGOV records (each with its machine's MVA base, written as ``mwbase``: a .dyr record
    does not carry it) as a CGMES 2.4.15 DY profile: per record a GovHydro1, the
    SynchronousMachineSimplified it governs and that machine, named ``"BUS ID"``; each value
    the shortest text that reads back exactly."""
    inverse = {con: attribute for attribute, con in GOVHYDRO1_TO_HYGOV.items()}
    lines = ['<?xml version="1.0" encoding="utf-8"?>',
             f'<rdf:RDF xmlns:rdf="{RDF}" xmlns:cim="{CIM16}">']
    for i, (record, base) in enumerate(records, 1):
        if record.model != "HYGOV":
            raise ParameterError(f"{record.model} record of machine {record.machine}: CGMES "
                                 "writing covers HYGOV (GovHydro1) only")
        machine = _xml(f"{record.bus} {record.machine}")
        lines += [f'  <cim:SynchronousMachine rdf:ID="_sm{i}">',
                  f"    <cim:IdentifiedObject.name>{machine}</cim:IdentifiedObject.name>",
                  "  </cim:SynchronousMachine>",
                  f'  <cim:SynchronousMachineSimplified rdf:ID="_smd{i}">',
                  "    <cim:SynchronousMachineDynamics.SynchronousMachine "
                  f'rdf:resource="#_sm{i}"/>',
                  "  </cim:SynchronousMachineSimplified>",
                  f'  <cim:GovHydro1 rdf:ID="_gov{i}">',
                  f"    <cim:IdentifiedObject.name>HYGOV {machine}</cim:IdentifiedObject.name>",
                  "    <cim:DynamicsFunctionBlock.enabled>true"
                  "</cim:DynamicsFunctionBlock.enabled>",
                  "    <cim:TurbineGovernorDynamics.SynchronousMachineDynamics "
                  f'rdf:resource="#_smd{i}"/>']
        values = {inverse[con]: value for con, value in record.cons.items()}
        values.update(hdam=1.0, mwbase=base)
        lines += [f"    <cim:GovHydro1.{k}>{v!r}</cim:GovHydro1.{k}>"
                  for k, v in sorted(values.items())]
        lines.append("  </cim:GovHydro1>")
    lines.append("</rdf:RDF>")
    return "\n".join(lines) + "\n"


def _xml(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_dy(records: list[tuple[DyrRecord, float]], path: str | Path) -> Path:
    with atomic_path(path) as temp:
        Path(temp).write_text(dy_text(records))
    return Path(path)
