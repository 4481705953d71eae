"""Read the hydro records of a PSS/E dynamic data (``.dyr``) file.

A record is ``IBUS 'MODEL' ID CON(J) ... CON(J+n) /``, over one or more lines, ended by a
slash; ``//`` and text after the slash are comments. Records hydrofmu knows become parameter
sets of its models; every other record is skipped, with one warning per model naming its lines.
``hydrofmu dyr FILE.dyr`` builds the FMUs of every hydro record (named by :func:`fmu_names`) and
writes the records back as TOML (:func:`write_records`, read by :func:`read_records`: the CONs
exactly as read).

``HYGOV``: R, r, Tr, Tf, Tg, VELM, GMAX, GMIN, TW, At, Dturb, qNL -> ``hygov``, CON for CON
and with PSS/E's meaning (see :mod:`hydrofmu.models.utility.hygov`): VELM limits the rate of the
desired gate, the PI's output; At, Dturb and the power are on the machine MVA base (MBASE), so
a turbine rated otherwise has the ratio folded into At, as in PSS/E; ``load_ref_change`` is a
change of PSS/E's Pref. The record has no initial power: ``Pm_0`` keeps its default until set
from the power flow (``dataclasses.replace`` on the parameter set).

``IEEEG3``: TG, TP, UO, UC, PMAX, PMIN, SIGMA, DELTA, TR, TW, A11, A13, A21, A23 -> ``ieeeg3``,
CON for CON and with PSS/E's meaning (see :mod:`hydrofmu.models.utility.ieeeg3`): the pilot lag
``(1/TG)/(1 + TP s)`` held at the gate rates UO and UC (negative), the gate held in [PMIN,
PMAX] (gate units; the power limits are A23 PMAX and A23 PMIN), both without wind-up, the
permanent droop SIGMA, the transient droop DELTA with TR, and the turbine block
``(A23 + (A11 A23 - A13 A21) TW s)/(1 + A11 TW s)`` with all four coefficients as given;
``load_ref_change`` is a change of PSS/E's Pref. The record has no initial power either: its
``Pm_0`` is the default unit's gate brought within [PMIN, PMAX], times A23, until set from the
power flow (the unit sits at the gate ``Pm_0/A23``).

``IEEEG2``: K, T1, T2, T3, PMAX, PMIN, T4 -> ``ieeeg2``, CON for CON (see
:mod:`hydrofmu.models.utility.ieeeg2`); like HYGOV, the initial power ``Pm_0`` comes from the power
flow.

``HYGOV4``: Trate, Tg, Tp, Uo, Uc, Pmax, Pmin, Rperm, Rtemp, Tr, Tw, At, Dturb, Hdam, Qnl, db1,
Eps, db2, Gv0, Pgv0, ..., Gv5, Pgv5, Hdam1, Bgv0, ..., Bgv5, Bmax, Tblade -> ``hygov4``, CON for
CON and with PSLF's meaning (see :mod:`hydrofmu.models.utility.hygov4`). PSS/E has no HYGOV4
model: the CON order is PSLF's (``hygov4`` of a .dyd file), the one a PSS/E user-model record of
it carries. Like HYGOV, ``Pm_0`` comes from the power flow, and so does the machine base
``MBASE`` (the base of the power when Trate differs; Trate until it is set, when Trate > 0);
``fnom``, the base of db1 in Hz, keeps 60 Hz unless set. A record whose Kaplan blade (Bgv0..Bgv5,
Bmax, Tblade) or Eps is not 0 is refused, naming it.

``PIDGOV``: ICON M, then RPERM, TREG, KP, KI, KD, TA, TB, DTURB, G0, G1, P1, G2, P2, P3,
GMAX, GMIN, ATW, TW, VELMAX, VELMIN -> ``pidgov``, CON for CON (see
:mod:`hydrofmu.models.utility.pidgov`). M is an ICON, a whole number as PSS/E writes it (``1``, not
``1.0``; 0 feeds back the electrical power, 1 the gate), kept so in the records and written
back so. The initial power ``Pm_0`` comes from the power flow, as HYGOV's; until it is set, the
default is brought within the powers the curve gives on [GMIN, GMAX].

``WEHGOV``: ``IBUS 'WEHGOV' ID M CON(J) ... CON(J+48)``, the ICON M first (as PSS/E writes
ICONs before CONs), then R_PERM_GATE, R_PERM_PE, TPE, KP, KI, KD, TD, TP, TDV, TG, GTMXOP,
GTMXCL, GMAX, GMIN, DTURB, TW, DB, DPV, DICN and the two tables -> ``wehgov``, CON for CON (see
:mod:`hydrofmu.models.utility.wehgov`). **The tables are read interleaved**: GATE1, FLOWG1, GATE2,
FLOWG2, ..., GATE5, FLOWG5, then FLOWP1, PMECH1, ..., FLOWP10, PMECH10, the order in which
OPAL-RT's ePHASORsim (which reads PSS/E .dyr files, its other governors' parameters in PSS/E's
CON order) declares them. PowerWorld's WEHGOV page lists them blocked (GATE1..GATE5,
FLOWG1..FLOWG5, FLOWP1..FLOWP10, PMECH1..PMECH10), and no record written by PSS/E is public
to settle it; ``WEHGOV_TABLE_ORDER`` is the one switch. A record written blocked fails the
tables' order check (its gates would run 0, 0.5, 1, 0.25, ... read interleaved), with a
message that says which order was read. Like HYGOV, the initial power ``Pm_0`` comes from the
power flow; until it is set, it is the default, or the middle of the powers the gate limits
allow when they do not allow the default.

``WPIDHY``: TREG, REG, KP, KI, KD, TA, TB, VELMX, VELMN, GATMX, GATMN, TW, PMAX, PMIN, D, G0,
G1, P1, G2, P2, P3 -> ``wpidhy``, CON for CON (see :mod:`hydrofmu.models.utility.wpidhy`: the PID
output read as the gate position, as OpenIPSL reads PSS/E's diagram). Like HYGOV, the initial
power ``Pm_0`` comes from the power flow; until it is set it is the default brought within
what the record's limits allow (PMIN, PMAX and the curve's power at GATMN, GATMX).

``WSHYGP`` and ``WSHYDD`` (the WECC GP and G2 governors): PSS/E's 30 CONs, converted to PSLF's
units and built as ``gpwscc`` and ``g2wscc`` (see :mod:`hydrofmu.exchange.wecc`); a record
whose hysteresis ERR is not 0, or with a backlash DB2 on the machine base (TRATE 0), is listed,
not built. ``GPWSCC`` and ``G2WSCC`` records, which PSS/E has not, are hydrofmu's user-model
records of them in PSLF's order, as HYGOV4's, written where WSHYGP cannot hold a record.
"""
from __future__ import annotations

import json
import math
import shlex
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from .atomic import write_text
from .errors import NotModelled
from .parameter_files import ParameterSet
from .text import read_text
from .toml import read_toml, reject_unknown_keys, to_toml
from .wecc import (G2WSCC_CONS, GPWSCC_CONS, PSLF_FORM, WSHYDD_CONS, WSHYGP_CONS, pslf_cons,
                   psse_form)
from ..params import ParameterError
from ..registry import REGISTRY

HYGOV_CONS = ("R", "r", "Tr", "Tf", "Tg", "VELM", "GMAX", "GMIN", "TW", "At", "Dturb", "qNL")
IEEEG3_CONS = ("TG", "TP", "UO", "UC", "PMAX", "PMIN", "SIGMA", "DELTA", "TR", "TW", "A11",
               "A13", "A21", "A23")
"""named alike in ``ieeeg3``"""
IEEEG2_CONS = ("K", "T1", "T2", "T3", "PMAX", "PMIN", "T4")
"""named alike in ``ieeeg2``"""
HYGOV4_CONS = ("Trate", "Tg", "Tp", "Uo", "Uc", "Pmax", "Pmin", "Rperm", "Rtemp", "Tr", "Tw", "At",
               "Dturb", "Hdam", "Qnl", "db1", "Eps", "db2", "Gv0", "Pgv0", "Gv1", "Pgv1", "Gv2",
               "Pgv2", "Gv3", "Pgv3", "Gv4", "Pgv4", "Gv5", "Pgv5", "Hdam1", "Bgv0", "Bgv1",
               "Bgv2", "Bgv3", "Bgv4", "Bgv5", "Bmax", "Tblade")
"""PSLF's order, named alike in ``hygov4``"""
PIDGOV_CONS = ("M", "RPERM", "TREG", "KP", "KI", "KD", "TA", "TB", "DTURB", "G0", "G1", "P1",
               "G2", "P2", "P3", "GMAX", "GMIN", "ATW", "TW", "VELMAX", "VELMIN")
"""the ICON M, then the CONs; named alike in ``pidgov``"""
ICONS = {"PIDGOV": ("M",), "WEHGOV": ("M",)}
"""the integer values (ICONs) of a record, read and written as whole numbers"""
WEHGOV_SCALARS = ("M", "R_PERM_GATE", "R_PERM_PE", "TPE", "KP", "KI", "KD", "TD", "TP", "TDV",
                  "TG", "GTMXOP", "GTMXCL", "GMAX", "GMIN", "DTURB", "TW", "DB", "DPV", "DICN")
"""WEHGOV's ICON M and its 19 scalar CONs, named alike in ``wehgov``"""
WEHGOV_TABLES = {
    "interleaved": tuple(f"{name}{i}" for i in range(1, 6) for name in ("GATE", "FLOWG"))
    + tuple(f"{name}{i}" for i in range(1, 11) for name in ("FLOWP", "PMECH")),
    "blocked": tuple(f"{name}{i}" for name, n in (("GATE", 5), ("FLOWG", 5), ("FLOWP", 10),
                                                  ("PMECH", 10)) for i in range(1, n + 1)),
}
"""WEHGOV's 30 table CONs in the two orders the public sources give"""
WEHGOV_TABLE_ORDER = "interleaved"
"""the order the reader assumes (OPAL-RT's; PowerWorld lists them blocked)"""
WEHGOV_CONS = WEHGOV_SCALARS + WEHGOV_TABLES[WEHGOV_TABLE_ORDER]
WPIDHY_CONS = ("TREG", "REG", "KP", "KI", "KD", "TA", "TB", "VELMX", "VELMN", "GATMX", "GATMN",
               "TW", "PMAX", "PMIN", "D", "G0", "G1", "P1", "G2", "P2", "P3")
"""named alike in ``wpidhy``"""


class DyrWarning(UserWarning):
    """A record of the file that hydrofmu skips, or maps only in part."""


@dataclass(frozen=True)
class DyrRecord:
    bus: int
    model: str
    machine: str
    line: int
    """line where the record starts"""
    parameter_sets: tuple[ParameterSet, ...]
    cons: dict[str, float] = field(default_factory=dict)
    """the record's CONs as read, by PSS/E's names, in PSS/E's order"""
    mwbase: float | None = None
    """the MW base of its powers where its file gives one (CGMES's mwbase, PSLF's mwcap);
    a .dyr record's powers are on its machine's MBASE, which the .dyr does not carry (HYGOV4
    carries its base in Trate)"""
    bus_name: str = ""
    """the bus's name and base voltage [kV] where the file gives them (a PSLF record's header),
    written back to .dyd"""
    base_kv: float = 0.0

    @property
    def label(self) -> str:
        """``HYGOV record of machine 101 1``: how the writers' messages name the record."""
        return f"{self.model} record of machine {self.bus} {self.machine}"


@dataclass(frozen=True)
class DyrFile:
    records: list[DyrRecord]
    """the hydro records hydrofmu covers, in file order"""
    skipped: dict[str, list[tuple[int, int, str]]]
    """model -> (line, bus, machine) of each record skipped"""
    reasons: dict[str, str] = field(default_factory=dict)
    """a key of ``skipped`` -> why its records are not built, where the key is not a model's
    name (a record of a covered model with something hydrofmu does not model)"""


RECORD_CONS = {"HYGOV": HYGOV_CONS, "HYGOV4": HYGOV4_CONS, "IEEEG2": IEEEG2_CONS,
               "IEEEG3": IEEEG3_CONS, "PIDGOV": PIDGOV_CONS, "WEHGOV": WEHGOV_CONS,
               "WPIDHY": WPIDHY_CONS, "WSHYGP": WSHYGP_CONS, "WSHYDD": WSHYDD_CONS,
               "GPWSCC": GPWSCC_CONS, "G2WSCC": G2WSCC_CONS}
"""The hydro records hydrofmu covers and their CONs in PSS/E's order (HYGOV4, GPWSCC, G2WSCC:
PSLF's; PSS/E's WSHYGP and WSHYDD are built as GPWSCC and G2WSCC, :mod:`.wecc`; a .dyr
record named GPWSCC or G2WSCC, which PSS/E has not, is read in PSLF's order)."""


class _Malformed(Exception):
    def __init__(self, line: int, message: str):
        super().__init__(message)
        self.line = line


def _split(text: str) -> list[str]:
    """The fields of a record's text: separated by blanks or commas (PSS/E takes both),
    quoted names kept whole."""
    lexer = shlex.shlex(text, posix=True)
    lexer.whitespace += ","
    lexer.whitespace_split = True
    return list(lexer)


def _records(text: str):
    """(first line number, tokens) of each record."""
    tokens, start = [], None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("//", 1)[0]
        while line.strip():
            body, slash, rest = line.partition("/")
            if body.strip():
                if start is None:
                    start = number
                try:
                    tokens += _split(body)
                except ValueError as error:  # an unbalanced quote
                    raise _Malformed(number, f"cannot split {body.strip()!r}: {error}") \
                        from None
            if not slash:
                break
            if tokens:
                yield start, tokens
            tokens, start, line = [], None, ""  # text after the slash is a comment
    if tokens:
        yield start, tokens + ["<end of file>"]


def _numbers(path, line, model, values, names):
    if values and values[-1] == "<end of file>":
        raise ParameterError(f"{path}:{line}: {model} record is not ended by '/'")
    if len(values) != len(names):
        raise ParameterError(f"{path}:{line}: {model} record has {len(values)} CONs; expected "
                             f"{len(names)} ({', '.join(names)})")
    numbers = {}
    icons = ICONS.get(model, ())
    for name, value in zip(names, values):
        try:
            numbers[name] = int(value) if name in icons else float(value)
        except ValueError:
            expected = "ICON" if name in icons else "CON"
            raise ParameterError(f"{path}:{line}: {model} {expected} {name} = {value!r} is not "
                                 f"{'a whole number' if name in icons else 'a number'}") \
                from None
    return numbers


def _parameter_set(where: str, key, values) -> ParameterSet:
    try:
        return ParameterSet(key, REGISTRY[key].model.Parameters(**values))
    except ParameterError as error:
        raise ParameterError(f"{where}: {error}") from None


def _ieeeg3(cons: dict[str, float]) -> dict[str, float]:
    """The ``ieeeg3`` parameters of an IEEEG3 record: its CONs, and ``Pm_0``, which the record
    does not give, A23 times the default unit's gate brought within [PMIN, PMAX]."""
    default = REGISTRY["ieeeg3"].model.Parameters()
    values = dict(cons)
    if cons["PMIN"] < cons["PMAX"]:  # otherwise the unit's own check names the limits
        gate = min(max(default.Pm_0 / default.A23, cons["PMIN"]), cons["PMAX"])
        values["Pm_0"] = cons["A23"] * gate
    return values


def _pidgov(cons: dict[str, float]) -> dict[str, float]:
    """The ``pidgov`` parameters of a PIDGOV record; ``Pm_0``, which the record does not give,
    is the default brought within the powers of the curve on [GMIN, GMAX]."""
    from types import SimpleNamespace

    from ..models.utility.pidgov import PidgovParameters, gate_power

    values = {**cons, "M": float(cons["M"])}
    curve = SimpleNamespace(**values)
    if curve.G0 < curve.G1 < curve.G2 < 1.0 and 0.0 < curve.P1 < curve.P2 < curve.P3:
        low, high = (gate_power(curve, values[k]) for k in ("GMIN", "GMAX"))
        values["Pm_0"] = min(max(PidgovParameters.Pm_0, low), high)  # else the check says why
    return values
def _wehgov(where: str, cons: dict[str, float]) -> ParameterSet:
    """A WEHGOV record's parameter set; ``Pm_0``, which the record does not give, is the
    default if the gate limits allow it (at head 1), else the middle of the powers they allow.
    An error of the tables' order says which order was read."""
    from ..models.utility.wehgov import interpolate

    values = {**cons, "Pm_0": REGISTRY["wehgov"].model.Parameters().Pm_0}
    gates, flows = (tuple(cons[f"{n}{i}"] for i in range(1, 6)) for n in ("GATE", "FLOWG"))
    points, powers = (tuple(cons[f"{n}{i}"] for i in range(1, 11)) for n in ("FLOWP", "PMECH"))
    if all(a < b for a, b in zip(gates, gates[1:])) and \
            all(a < b for a, b in zip(points, points[1:])):  # else the check names the CON
        low, high = (interpolate(interpolate(cons[g], gates, flows), points, powers)
                     for g in ("GMIN", "GMAX"))
        if not low < values["Pm_0"] < high:
            values["Pm_0"] = 0.5 * (low + high)
    try:
        return _parameter_set(where, "wehgov", values)
    except ParameterError as error:
        if "table" not in str(error):
            raise
        raise ParameterError(
            f"{error}; hydrofmu reads WEHGOV's tables {WEHGOV_TABLE_ORDER} ("
            f"{', '.join(WEHGOV_TABLES[WEHGOV_TABLE_ORDER][:4])}, ...), as OPAL-RT declares "
            "them: a record written otherwise fails this check") from None


def _wpidhy(cons: dict[str, float]) -> dict[str, float]:
    """The ``wpidhy`` parameters of a WPIDHY record; ``Pm_0``, which the record does not give,
    is the default brought within [PMIN, PMAX] and the curve's power at [GATMN, GATMX]."""
    from types import SimpleNamespace

    from ..models.utility.wpidhy import curve_points, power_at_gate

    values = dict(cons)
    points = curve_points(SimpleNamespace(**cons))
    if all(a[0] < b[0] for a, b in zip(points, points[1:])):  # else the check names the curve
        low = max(cons["PMIN"], power_at_gate(points, cons["GATMN"]))
        high = min(cons["PMAX"], power_at_gate(points, cons["GATMX"]))
        if low <= high:
            default = REGISTRY["wpidhy"].model.Parameters().Pm_0
            values["Pm_0"] = min(max(default, low), high)
    return values


def _hygov4(cons: dict[str, float]) -> dict[str, float]:
    """The ``hygov4`` parameters of a HYGOV4 record; the machine base ``MBASE``, which the
    record does not give, is Trate (the turbine's MW) until the power flow sets it, so that the
    default ``Pm_0`` is a power the turbine can carry."""
    return {**cons, "MBASE": cons["Trate"]} if cons["Trate"] > 0 else dict(cons)


def _wecc(key: str, cons: dict[str, float]) -> dict[str, float]:
    """The ``gpwscc`` or ``g2wscc`` (``key``) parameters of a GPWSCC or G2WSCC record: MBASE
    Trate until the power flow sets it (as HYGOV4's), and ``Pm_0``, which the record does not
    give, the default brought within the powers the curve gives on [Pmin, Pmax]."""
    from types import SimpleNamespace

    from ..models.utility.pslf import interpolate
    from ..models.utility.wecc_servo import curve_points

    default = REGISTRY[key].model.Parameters
    values = _hygov4(cons)
    gates, powers = curve_points(SimpleNamespace(**values))
    if all(b > a for a, b in zip(gates, gates[1:])) and cons["Pmin"] < cons["Pmax"]:
        base = (cons["Trate"] if cons["Trate"] > 0 else default.MBASE) \
            / values.get("MBASE", default.MBASE)
        low, high = (interpolate(gates, powers, cons[g]) * base for g in ("Pmin", "Pmax"))
        if low < high:  # else the check says why
            values["Pm_0"] = min(max(default.Pm_0, low), high)
    return values


def parameter_sets(where: str, model: str, cons: dict[str, float]
                   ) -> tuple[ParameterSet, ...]:
    """The parameter sets of hydrofmu's models that a record of ``model`` (a PSS/E name, its
    CONs by PSS/E's names) becomes; an error starts with ``where``."""
    if model == "IEEEG3":
        return (_parameter_set(where, "ieeeg3", _ieeeg3(cons)),)
    if model == "PIDGOV":
        return (_parameter_set(where, "pidgov", _pidgov(cons)),)
    if model == "WEHGOV":
        return (_wehgov(where, cons),)
    if model == "WPIDHY":
        return (_parameter_set(where, "wpidhy", _wpidhy(cons)),)
    if model == "HYGOV4":
        return (_parameter_set(where, "hygov4", _hygov4(cons)),)
    if model in PSLF_FORM:  # WSHYGP, WSHYDD: may raise NotModelled
        model, cons = PSLF_FORM[model][0], pslf_cons(where, model, cons)
    if model in ("GPWSCC", "G2WSCC"):
        return (_parameter_set(where, model.lower(), _wecc(model.lower(), cons)),)
    return (_parameter_set(where, model.lower(), cons),)


def read_dyr_file(path: str | Path) -> DyrFile:
    """Every record of a .dyr file: the hydro records hydrofmu covers, as parameter sets,
    and the others by model (a covered record that uses what hydrofmu does not model with its
    reason). A malformed record is a ParameterError naming file and line."""
    path = Path(path)
    text = read_text(path, "dyr", "PSS/E .dyr")
    records, skipped, reasons = [], {}, {}
    try:
        parsed = list(_records(text))
    except _Malformed as error:
        raise ParameterError(f"{path}:{error.line}: {error}") from None
    for line, tokens in parsed:
        if len(tokens) < 3:
            raise ParameterError(f"{path}:{line}: a record needs IBUS 'MODEL' ID; got "
                                 f"{' '.join(tokens)!r}")
        bus_text, model, machine, values = tokens[0], tokens[1].upper(), tokens[2], tokens[3:]
        try:
            bus = int(bus_text)
        except ValueError:
            raise ParameterError(f"{path}:{line}: bus number {bus_text!r} is not an integer") \
                from None
        if model not in RECORD_CONS:
            skipped.setdefault(model, []).append((line, bus, machine))
            continue
        cons = _numbers(path, line, model, values, RECORD_CONS[model])
        try:
            sets = parameter_sets(f"{path}:{line}", model, cons)
        except NotModelled as reason:
            key = f"{model} {reason.name}"
            reasons.setdefault(key, f"read, not built: {reason}")
            skipped.setdefault(key, []).append((line, bus, machine))
            continue
        records.append(DyrRecord(bus, model, machine, line, sets, cons))
    return DyrFile(records, skipped, reasons)


def skipped_text(skipped: list[tuple[int, int, str]]) -> str:
    """``1 record (line 2)``, ``3 records (lines 2, 5, 9)``."""
    lines = ", ".join(str(line) for line, _, _ in skipped)
    return (f"{len(skipped)} record{'s' if len(skipped) > 1 else ''} "
            f"(line{'s' if len(skipped) > 1 else ''} {lines})")


def read_dyr(path: str | Path) -> list[DyrRecord]:
    """The hydro records hydrofmu covers, as parameter sets; the other records give one
    DyrWarning per model."""
    dyr = read_dyr_file(path)
    for model, where in dyr.skipped.items():
        why = dyr.reasons.get(model, "not a hydro model hydrofmu covers")
        warnings.warn(f"{path}: skipped {model}, {skipped_text(where)}: {why}", DyrWarning,
                      stacklevel=2)
    return dyr.records


# ------------------------------------------------------------------ FMU names, TOML and .dyr
def _safe(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text) or "_"


def fmu_names(record: DyrRecord) -> list[str]:
    """The FMU file of each of a record's parameter sets, after model, bus and machine id:
    ``HYGOV_101_1.fmu``, ``IEEEG3_102_G2.fmu`` (every record covered is one unit, one FMU)."""
    return [f"{record.model}_{record.bus}_{_safe(record.machine)}.fmu"]


def write_records(records: list[DyrRecord], path: str | Path, source: str = "") -> Path:
    """The records as TOML: one ``[[records]]`` table each (model, bus, machine, the line it
    came from, the power base ``mwbase`` and PSLF's ``bus_name`` and ``base_kv`` where it has
    them, its CONs by PSS/E's names), every value the shortest text that reads back
    exactly, an ICON a whole number."""

    lines = [f"# PSS/E hydro records{f' of {source}' if source else ''}, as hydrofmu read them"
             " (CONs by PSS/E's names; powers on mwbase MW where given, else the machine "
             "base)", ""]
    for record in records:
        lines += ["[[records]]", f"model = {json.dumps(record.model)}", f"bus = {record.bus}",
                  f"machine = {json.dumps(record.machine)}", f"line = {record.line}",
                  *(to_toml({k: v}).strip() for k, v in (("mwbase", record.mwbase),
                                                          ("bus_name", record.bus_name),
                                                          ("base_kv", record.base_kv)) if v),
                  "[records.cons]", *(f"{k} = {v}" if type(v) is int else to_toml({k: v})
                                      .strip() for k, v in record.cons.items()), ""]
    return write_text(path, "\n".join(lines))


def dyr_text(records: list[DyrRecord]) -> str:
    """The records as PSS/E .dyr text, each CON the shortest text that reads back exactly;
    GPWSCC and G2WSCC records as PSS/E's WSHYGP and WSHYDD where these hold them exactly
    (:func:`.wecc.psse_form`)."""
    lines = []
    for record in records:
        model, cons, _ = psse_form(record)
        lines.append(f"{record.bus} '{model}' '{record.machine}' "
                     + " ".join(repr(v) for v in cons.values()) + " /\n")
    return "".join(lines)


def write_dyr(records: list[DyrRecord], path: str | Path) -> Path:
    return write_text(path, dyr_text(records))


def read_records(path: str | Path) -> list[DyrRecord]:
    """Records written by :func:`write_records`, checked as a .dyr file's are."""
    table = read_toml(path, "records file")
    reject_unknown_keys(table, {"records"}, str(path))
    records = []
    for i, entry in enumerate(table.get("records", [])):
        where = f"{path}: records[{i}]"
        if not isinstance(entry, dict):
            raise ParameterError(f"{where}: expected a [[records]] table")
        reject_unknown_keys(entry, {"model", "bus", "machine", "line", "mwbase", "bus_name",
                                    "base_kv", "cons"}, where)
        model = str(entry.get("model", ""))
        if model not in RECORD_CONS:
            raise ParameterError(f"{where}: model = {model!r}: expected one of "
                                 f"{', '.join(RECORD_CONS)}")
        cons = entry.get("cons", {})
        if not isinstance(cons, dict) or list(cons) != list(RECORD_CONS[model]) or \
                not all(isinstance(entry.get(k), t) for k, t in
                        (("bus", int), ("machine", str), ("line", int))):
            raise ParameterError(f"{where}: expected bus and line (whole numbers), machine "
                                 f"(text) and cons: {', '.join(RECORD_CONS[model])}, in this "
                                 "order")
        mwbase = entry.get("mwbase")
        if mwbase is not None and (type(mwbase) not in (int, float)
                                   or not 0 < mwbase < math.inf):
            raise ParameterError(f"{where}: mwbase = {mwbase!r}: expected a number of MW "
                                 "above 0")
        bus_name, base_kv = entry.get("bus_name", ""), entry.get("base_kv", 0.0)
        if not isinstance(bus_name, str) or type(base_kv) not in (int, float) \
                or not 0 <= base_kv < math.inf:
            raise ParameterError(f"{where}: expected bus_name text and base_kv a number of kV")
        values = _numbers(where, entry["line"], model,
                          [repr(v) for v in cons.values()], RECORD_CONS[model])
        records.append(DyrRecord(entry["bus"], model, entry["machine"], entry["line"],
                                 parameter_sets(f"{where}:{entry['line']}", model, values),
                                 values, None if mwbase is None else float(mwbase),
                                 bus_name, float(base_kv)))
    return records
