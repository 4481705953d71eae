"""Hydro turbine-governors of a GE PSLF dynamic data (``.dyd``) file, read and written.

A record is ``model bus "bus name" kv "id" : #9 mwcap=MW v1 v2 ...``: the model, the machine's
bus number, bus name, base kV and id, then after the colon its values, by position
(``0.05 0.5 7 ...``) or named (``"treg" 1.0 "rperm" 0.05 ...``, names matched without regard to
case). Values left out at the end of a record are 0, as PSLF reads them. ``mwcap=`` is the MW
base of the governor's per unit; without it (or 0) the per unit is on the machine's MVA base,
which is what a PSS/E record's is. A record goes on over the lines that follow it up to the next
record (a ``/`` at a line's end is allowed, as is a record on one line); a line whose first
character is ``#`` is a comment; ``#9`` and the other ``#n`` after the colon are PSLF's own and
not used; the section lines ``models``, ``lodrep``, ``netting`` are passed over, ``end`` ends the
file, and the records after ``list of out of service models`` are listed, not built.

GE's manual is not public. The parameter orders are PowerWorld's lists of PSLF's models, each
held to public WECC records (tests/data/pslf: every value in place, the counts right).

Covered, value for CON (the records hydrofmu builds, in the format of :mod:`.dyr`):

* ``hygov`` -> PSS/E's HYGOV: rperm, rtemp, tr, tf, tg, velm, gmax, gmin, tw, at, dturb, qnl are
  R, r, Tr, Tf, Tg, VELM, GMAX, GMIN, TW, At, Dturb, qNL. The 27 values PSLF adds (ttur, tn,
  tnp, db1, eps, db2, the curve gv0..pgv5, hdam, the Kaplan blade bgv0..bgv5, bmax, tblade) must
  leave PSS/E's model: all 0 but hdam, 1 (0, as a short record leaves it, is read as 1); written
  so.
* ``hygov4`` -> HYGOV4, whose CONs are PSLF's in PSLF's order: mwcap is Trate (absent: 0, the
  machine's base).
* ``gpwscc`` and ``g2wscc`` -> GPWSCC and G2WSCC (hydrofmu's models of them), whose parameters
  are PSLF's in PSLF's order: mwcap is Trate (absent: 0, the machine's base).
* ``ieeeg3`` -> PSS/E's IEEEG3 (PSLF's ieeeg3 has CGMES GovHydro2's parameters): rperm and rtemp
  are SIGMA and DELTA, the turbine Kturb (1 + Aturb Tw s)/(1 + Bturb Tw s) IEEEG3's A11 = bturb,
  A23 = kturb, A13 = 1, A21 = kturb (bturb - aturb) (:mod:`.ieeeg3_turbine`); spare, db1, eps,
  db2 and the curve gv1..pgv6 must be 0 (IEEEG3 has none of them).

A record of a covered model that uses what hydrofmu does not model (:data:`NEUTRAL`,
:data:`NOT_MODELLED`: hygov's dead bands, curve or blade, hygov4's blade, a hysteresis Eps, a
negative Gv1) is read and listed with the value that stops it, not built, and the rest of the
file is built. The other models are read and listed with where they stand
(:data:`NOT_COVERED`).
"""
from __future__ import annotations

import re
from pathlib import Path

from .atomic import write_text
from .dyr import (G2WSCC_CONS, GPWSCC_CONS, HYGOV4_CONS, HYGOV_CONS, IEEEG3_CONS, DyrFile,
                  DyrRecord, NotModelled, parameter_sets)
from .ieeeg3_turbine import ieeeg3_coefficients, turbine_coefficients
from .text import finite_number, read_text
from .wecc import as_pslf
from ..params import ParameterError

_CURVE0 = tuple(f"{k}{i}" for i in range(6) for k in ("gv", "pgv"))
_CURVE1 = tuple(f"{k}{i}" for i in range(1, 7) for k in ("gv", "pgv"))
_BLADE = (*(f"bgv{i}" for i in range(6)), "bmax", "tblade")

PARAMETERS = {
    "hygov": ("rperm", "rtemp", "tr", "tf", "tg", "velm", "gmax", "gmin", "tw", "at", "dturb",
              "qnl", "ttur", "tn", "tnp", "db1", "eps", "db2", *_CURVE0, "hdam", *_BLADE),
    "hygov4": tuple(c.lower() for c in HYGOV4_CONS[1:]),
    "ieeeg3": ("tg", "tp", "uo", "uc", "pmax", "pmin", "rperm", "rtemp", "tr", "tw", "kturb",
               "aturb", "bturb", "spare", "db1", "eps", "db2", *_CURVE1),
    "gpwscc": tuple(c.lower() for c in GPWSCC_CONS[1:]),
    "g2wscc": tuple(c.lower() for c in G2WSCC_CONS[1:]),
}
"""PSLF's parameters of each model covered, in PSLF's order (after mwcap)"""
assert len(PARAMETERS["hygov"]) == 39 and len(PARAMETERS["hygov4"]) == 38 \
    and len(PARAMETERS["ieeeg3"]) == 29 and len(PARAMETERS["gpwscc"]) == 31 \
    and len(PARAMETERS["g2wscc"]) == 31

MODELS = {"hygov": "HYGOV", "hygov4": "HYGOV4", "ieeeg3": "IEEEG3", "gpwscc": "GPWSCC",
          "g2wscc": "G2WSCC"}
RATED = {"hygov4": HYGOV4_CONS, "gpwscc": GPWSCC_CONS, "g2wscc": G2WSCC_CONS}
"""the models whose base is a parameter of their own, Trate (mwcap)"""
"""PSLF's model -> the PSS/E model hydrofmu builds it as"""
PSLF_MODEL = {model: name for name, model in MODELS.items()}

NEUTRAL = {
    "hygov": {**{p: 0.0 for p in PARAMETERS["hygov"][12:]}, "hdam": 1.0},
    "ieeeg3": {p: 0.0 for p in PARAMETERS["ieeeg3"][13:]},
}
_NEUTRAL_TEXT = {"hygov": "every value after qnl must be 0, hdam 1",
                 "ieeeg3": "spare, db1, eps, db2 and the curve gv1..pgv6 must be 0"}
"""the values PSLF adds to PSS/E's model, as PSS/E's model has them (hygov: no trip, lead-lag,
dead bands, curve or blade, the head 1); a record with another is refused, naming it"""

NOT_COVERED = {
    "pidgov": "read, not built: PSLF's pidgov adds power limits (pmax, pmin) to PSS/E's PIDGOV, "
              "and where they act is public nowhere",
    "hyg3": "read, not built: hydrofmu does not model it (CGMES GovHydro3)",
    "hygovr": "read, not built: hydrofmu does not model it (CGMES GovHydroR)",
    "hypid": "read, not built: hydrofmu does not model it",
    "w2301": "read, not built: hydrofmu does not model it",
}
"""PSLF's other hydro turbine-governors, and where each stands"""

NOT_MODELLED = {
    "hygov4": {**{name: "the Kaplan blade (bgv0..bgv5, bmax, tblade) is defined publicly "
                        "nowhere" for name in ("bgv0", "bgv1", "bgv2", "bgv3", "bgv4", "bgv5",
                                               "bmax", "tblade")},
               "eps": "the dead band's hysteresis, whose convention is public nowhere"},
    "gpwscc": {"eps": "the dead band's hysteresis, whose convention is public nowhere"},
    "g2wscc": {"eps": "the dead band's hysteresis, whose convention is public nowhere"},
}
"""values of a covered model that select what hydrofmu does not model: a record with one is
listed, not built"""


_SECTIONS = ("models", "lodrep", "netting")
_TOKEN = re.compile(r'"[^"]*"|[^\s",]+')


class _Malformed(Exception):
    def __init__(self, line: int, message: str):
        super().__init__(message)
        self.line = line


def _tokens(text: str) -> list[str]:
    return _TOKEN.findall(text)


def _colon(text: str) -> int:
    """Where the first colon outside quotes is, or -1."""
    quoted = False
    for i, char in enumerate(text):
        if char == '"':
            quoted = not quoted
        elif char == ":" and not quoted:
            return i
    return -1


def _records(text: str):
    """(first line, header fields, value tokens, out of service) of each record."""
    record, out_of_service = None, False
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        lowered = line.lower()
        if lowered in _SECTIONS or lowered == "end" or lowered.startswith("list of out of"):
            if record:
                yield record
            record = None
            if lowered == "end":
                return
            out_of_service = out_of_service or lowered.startswith("list of out of")
            continue
        if line.count('"') % 2:
            raise _Malformed(number, f"unbalanced quote in {line[:60]!r}")
        colon = _colon(line)
        header = _tokens(line[:colon]) if colon >= 0 else []
        if len(header) >= 5 and re.fullmatch(r"[A-Za-z]\w*", header[0]):
            if record:
                yield record
            record = (number, header, _tokens(line[colon + 1:]), out_of_service)
        elif record is not None:
            record[2].extend(_tokens(line))
        else:
            raise _Malformed(number, f"expected a record, model bus \"name\" kv \"id\" : "
                                     f"values; got {line[:60]!r}")
    if record:
        yield record


def _number(where: str, name: str, text: str) -> float:
    value = finite_number(text)
    if value is None:
        raise ParameterError(f"{where}: {name} = {text!r} is not a number")
    return value


def _values(where: str, model: str, tokens: list[str]) -> tuple[dict[str, float], float]:
    """The record's values by PSLF's names (0 where left out) and its mwcap (0 if none)."""
    names = PARAMETERS[model]
    mwcap, named, positional = 0.0, {}, []
    tokens = [t.rstrip("/") for t in tokens if t.rstrip("/") and not t.startswith("#")]
    i = 0
    while i < len(tokens):
        token = tokens[i]
        if token.startswith('"'):
            name = token.strip('"').strip().lower()
            if name not in names:
                raise ParameterError(f"{where}: unknown parameter \"{name}\"; {model} has "
                                     f"{', '.join(names)}")
            if name in named:
                raise ParameterError(f"{where}: \"{name}\" given twice")
            if i + 1 >= len(tokens) or tokens[i + 1].startswith('"'):
                raise ParameterError(f"{where}: \"{name}\" has no value")
            named[name] = _number(where, name, tokens[i + 1])
            i += 2
            continue
        key, equals, text = token.partition("=")
        if equals:
            if key.lower() != "mwcap":
                raise ParameterError(f"{where}: {token!r}: a governor record takes mwcap=MW, "
                                     f"not {key}=")
            mwcap = _number(where, "mwcap", text)
        else:
            positional.append(token)
        i += 1
    if named and positional:
        raise ParameterError(f"{where}: values both named and by position ({positional[0]!r} "
                             "has no name)")
    if len(positional) > len(names):
        raise ParameterError(f"{where}: {len(positional)} values; {model} has {len(names)} "
                             f"({', '.join(names)})")
    values = {name: 0.0 for name in names}
    values.update(named or {n: _number(where, n, t) for n, t in zip(names, positional)})
    if mwcap < 0:
        raise ParameterError(f"{where}: mwcap = {mwcap!r}: expected the turbine's MW (0: the "
                             "machine's base)")
    return values, mwcap


def _cons(where: str, model: str, values: dict[str, float], mwcap: float) -> dict[str, float]:
    """The CONs of the PSS/E model a covered record is built as."""
    if model == "hygov" and values["hdam"] == 0.0:
        values = {**values, "hdam": 1.0}  # not given
    for name, neutral in NEUTRAL.get(model, {}).items():
        if values[name] != neutral:
            raise NotModelled(name, f"{name} = {values[name]!r}: PSS/E's {MODELS[model]}, which "
                                    f"hydrofmu builds, has no {name} ({_NEUTRAL_TEXT[model]})")
    for name, what in NOT_MODELLED.get(model, {}).items():
        if values[name]:
            raise NotModelled(name, f"{name} = {values[name]!r}: {what}")
    if model in ("gpwscc", "g2wscc") and values["gv1"] < 0.0:
        raise NotModelled("gv1", f"gv1 = {values['gv1']!r}: a negative Gv1 selects CGMES's "
                                 "\"default hydro curve\", which no public text defines")
    if model == "hygov":
        return dict(zip(HYGOV_CONS, (values[p] for p in PARAMETERS["hygov"][:12])))
    if model in RATED:
        return {"Trate": mwcap, **{c: values[c.lower()] for c in RATED[model][1:]}}
    cons = {"TG": values["tg"], "TP": values["tp"], "UO": values["uo"], "UC": values["uc"],
            "PMAX": values["pmax"], "PMIN": values["pmin"], "SIGMA": values["rperm"],
            "DELTA": values["rtemp"], "TR": values["tr"], "TW": values["tw"],
            **ieeeg3_coefficients(values["kturb"], values["aturb"], values["bturb"])}
    return {c: cons[c] for c in IEEEG3_CONS}


def read_dyd_file(path: str | Path) -> DyrFile:
    """Every record of a .dyd file: the hydro records hydrofmu covers, as PSS/E records of the
    models it builds (their ``mwbase`` PSLF's mwcap, where given), and the others by model. A
    malformed record is a ParameterError naming file and line."""
    path = Path(path)
    text = read_text(path, "dyd", "PSLF .dyd")
    try:
        parsed = list(_records(text))
    except _Malformed as error:
        raise ParameterError(f"{path}:{error.line}: {error}") from None
    records, skipped, reasons = [], {}, {}
    for line, header, tokens, out_of_service in parsed:
        model, bus_text, bus_name, kv_text, machine = (h.strip('"') for h in header[:5])
        model, machine = model.lower(), machine.strip()
        try:
            bus = int(bus_text)
        except ValueError:
            raise ParameterError(f"{path}:{line}: bus number {bus_text!r} is not an integer") \
                from None
        if model not in MODELS or out_of_service:
            key = f"{model} (out of service)" if out_of_service else model
            if out_of_service:
                reasons[key] = "out of service: listed, not built"
            skipped.setdefault(key, []).append((line, bus, machine))
            continue
        where = f"{path}:{line}: {model} {bus} {machine}"
        if len(header) > 5:
            raise ParameterError(f"{where}: {len(header)} fields before the colon; a governor "
                                 "has 5 (model bus \"name\" kv \"id\")")
        base_kv = 0.0 if kv_text == "!" else _number(where, "base kV", kv_text)
        values, mwcap = _values(where, model, tokens)
        try:
            cons = _cons(where, model, values, mwcap)
        except NotModelled as reason:
            key = f"{model} {reason.name}"
            reasons.setdefault(key, f"read, not built: {reason}")
            skipped.setdefault(key, []).append((line, bus, machine))
            continue
        records.append(DyrRecord(bus, MODELS[model], machine, line,
                                 parameter_sets(where, MODELS[model], cons), cons,
                                 None if model in RATED or mwcap == 0 else mwcap,
                                 "" if bus_name == "!" else bus_name.strip(), base_kv))
    return DyrFile(records, skipped, reasons)


# ------------------------------------------------------------------ writing
def _pslf_values(where: str, record: DyrRecord) -> list[float]:
    cons = record.cons
    if record.model == "HYGOV":
        neutral = NEUTRAL["hygov"]
        return [cons[c] for c in HYGOV_CONS] + [neutral[p] for p in PARAMETERS["hygov"][12:]]
    if PSLF_MODEL[record.model] in RATED:
        return [cons[c] for c in RATED[PSLF_MODEL[record.model]][1:]]
    turbine = turbine_coefficients(where, cons, "PSLF's ieeeg3")
    return [cons[c] for c in ("TG", "TP", "UO", "UC", "PMAX", "PMIN", "SIGMA", "DELTA", "TR",
                              "TW")] + [turbine[k] for k in ("kturb", "aturb", "bturb")] \
        + [0.0] * 16


def dyd_text(records: list[DyrRecord], mwbase: float | None = None) -> str:
    """HYGOV, HYGOV4, IEEEG3, GPWSCC and G2WSCC records as PSLF .dyd text (hygov, hygov4,
    ieeeg3, gpwscc, g2wscc), one line each, every value by position and the shortest text that
    reads back exactly. ``mwcap`` is the record's ``mwbase``, else ``mwbase``, else left out
    (the machine's base, as a .dyr record's); HYGOV4's, GPWSCC's and G2WSCC's is their Trate.
    A record of another model, or a value PSLF cannot hold, is refused, naming it."""
    lines = []
    for record in map(as_pslf, records):
        where = record.label
        if record.model not in PSLF_MODEL:
            why = (NOT_COVERED["pidgov"].partition(": ")[2] if record.model == "PIDGOV"
                   else f"PSLF has no {record.model}")
            raise ParameterError(f"{where}: PSLF .dyd writing covers HYGOV, HYGOV4, IEEEG3, "
                                 f"GPWSCC and G2WSCC (PSLF's hygov, hygov4, ieeeg3, gpwscc, "
                                 f"g2wscc); {why}")
        values = _pslf_values(where, record)
        mwcap = record.cons["Trate"] if PSLF_MODEL[record.model] in RATED else \
            record.mwbase if record.mwbase is not None else mwbase or 0.0
        lines.append(f'{PSLF_MODEL[record.model]} {record.bus} "{record.bus_name}" '
                     f'{record.base_kv!r} "{record.machine}" : #9 '
                     + (f"mwcap={mwcap!r} " if mwcap else "")
                     + " ".join(repr(v) for v in values))
    return "\n".join(lines) + "\n"


def write_dyd(records: list[DyrRecord], path: str | Path, mwbase: float | None = None
              ) -> Path:
    return write_text(path, dyd_text(records, mwbase))  # refused before anything is written
