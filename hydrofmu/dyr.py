"""Read the hydro records of a PSS/E dynamic data (``.dyr``) file.

A record is ``IBUS 'MODEL' ID CON(J) ... CON(J+n) /``, over one or more lines, ended by a
slash; ``//`` and text after the slash are comments. Records hydrofmu knows become parameter
sets of its models; every other record is skipped, with one warning per model naming its lines.
``hydrofmu dyr FILE.dyr`` builds the FMUs of every hydro record (:func:`build_records`) and
writes the records back as TOML (:func:`write_records`, read by :func:`read_records`: the CONs
exactly as read).

``HYGOV``: R, r, Tr, Tf, Tg, VELM, GMAX, GMIN, TW, At, Dturb, qNL -> ``hygov``, CON for CON
and with PSS/E's meaning (see :mod:`hydrofmu.models.hygov`): VELM limits the rate of the
desired gate, the PI's output; At, Dturb and the power are on the machine MVA base (MBASE), so
a turbine rated otherwise has the ratio folded into At, as in PSS/E; ``load_ref_change`` is a
change of PSS/E's Pref. The record has no initial power: ``Pm_0`` keeps its default until set
from the power flow (``dataclasses.replace`` on the parameter set).

``IEEEG3``: TG, TP, UO, UC, PMAX, PMIN, SIGMA, DELTA, TR, TW, A11, A13, A21, A23 -> two sets:

* the turbine ``turbine_ieeeg3`` (TW, A11, A13, A21, A23): IEEEG3's turbine block
  ``(A23 + (A11 A23 - A13 A21) TW s)/(1 + A11 TW s)`` at every gate, all four coefficients
  as given;
* the Fig. 13 governor ``governor_mechanical``: TG -> Tg, TP -> Tp, UO -> MXGTOR, UC -> MXGTCR,
  PMAX -> GMAX, PMIN -> GMIN, SIGMA -> Rp, DELTA -> Rt, TR -> TR. IEEEG3's error
  ``Pref - dw - SIGMA G - DELTA TR s/(1 + TR s) G`` is Fig. 13's with the load reference
  ``Pref = SIGMA G_ref`` (so a change of Pref is ``SIGMA * load_ref_change``); its pilot
  ``(1/TG)/(1 + TP s)`` gives the gate velocity, UO and UC (negative) are gate rates in pu/s with
  the paper's sign convention, and PMAX, PMIN limit the gate (in gate units, whatever PSS/E's
  manual calls them; the power limits are A23 PMAX and A23 PMIN), held without wind-up in both.
  PSS/E holds the pilot lag itself at UO and UC (a non-windup lag), so the governor is set to
  ``pilot_limited = 1``, which does the same (by default Fig. 13 limits the gate's velocity
  after the lag, whose state can pass the limits; ``tests/test_ieeeg3.py`` shows the two
  readings differ by 5.7e-4 pu after speed steps of 0.05 pu, and the imported governor equal
  to PSS/E's diagram);
* the record has no initial power either: the governor's ``gate_0`` keeps its default, brought
  within [PMIN, PMAX]; set it from the power flow, ``gate_0 = Pm0 / A23`` (the turbine sits
  at the gate it is given).

``IEEEG2``: K, T1, T2, T3, PMAX, PMIN, T4 -> ``ieeeg2``, CON for CON (see
:mod:`hydrofmu.models.ieeeg2`); like HYGOV, the initial power ``Pm_0`` comes from the power flow.

``HYGOV4``: Trate, Tg, Tp, Uo, Uc, Pmax, Pmin, Rperm, Rtemp, Tr, Tw, At, Dturb, Hdam, Qnl, db1,
Eps, db2, Gv0, Pgv0, ..., Gv5, Pgv5, Hdam1, Bgv0, ..., Bgv5, Bmax, Tblade -> ``hygov4``, CON for
CON and with PSLF's meaning (see :mod:`hydrofmu.models.hygov4`). PSS/E has no HYGOV4 model: the
CON order is PSLF's (``hygov4`` of a .dyd file), the one a PSS/E user-model record of it carries.
Like HYGOV, ``Pm_0`` comes from the power flow, and so does the machine base ``MBASE`` (the base
of the power when Trate differs); ``fnom``, the base of db1 in Hz, keeps 60 Hz unless set. A
record whose Kaplan blade (Bgv0..Bgv5, Bmax, Tblade) or Eps is not 0 is refused, naming it.

``PIDGOV`` is not covered: its gate-power curve (G0..P3) and its servo differ from Fig. 15,
so it is skipped with a warning rather than mapped approximately.
"""
from __future__ import annotations

import json
import shlex
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from .files import ParameterSet
from .params import ParameterError
from .registry import REGISTRY

HYGOV_CONS = ("R", "r", "Tr", "Tf", "Tg", "VELM", "GMAX", "GMIN", "TW", "At", "Dturb", "qNL")
IEEEG3_CONS = ("TG", "TP", "UO", "UC", "PMAX", "PMIN", "SIGMA", "DELTA", "TR", "TW", "A11",
               "A13", "A21", "A23")
IEEEG3_TO_FIG13 = {"TG": "Tg", "TP": "Tp", "UO": "MXGTOR", "UC": "MXGTCR", "PMAX": "GMAX",
                   "PMIN": "GMIN", "SIGMA": "Rp", "DELTA": "Rt", "TR": "TR"}
IEEEG2_CONS = ("K", "T1", "T2", "T3", "PMAX", "PMIN", "T4")
"""named alike in ``ieeeg2``"""
HYGOV4_CONS = ("Trate", "Tg", "Tp", "Uo", "Uc", "Pmax", "Pmin", "Rperm", "Rtemp", "Tr", "Tw", "At",
               "Dturb", "Hdam", "Qnl", "db1", "Eps", "db2", "Gv0", "Pgv0", "Gv1", "Pgv1", "Gv2",
               "Pgv2", "Gv3", "Pgv3", "Gv4", "Pgv4", "Gv5", "Pgv5", "Hdam1", "Bgv0", "Bgv1",
               "Bgv2", "Bgv3", "Bgv4", "Bgv5", "Bmax", "Tblade")
"""PSLF's order, named alike in ``hygov4``"""
IEEEG3_TURBINE_CONS = ("TW", "A11", "A13", "A21", "A23")
"""named alike in ``turbine_ieeeg3``"""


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


@dataclass(frozen=True)
class DyrFile:
    records: list[DyrRecord]
    """the hydro records hydrofmu covers, in file order"""
    skipped: dict[str, list[tuple[int, int, str]]]
    """model -> (line, bus, machine) of each record skipped"""


RECORD_CONS = {"HYGOV": HYGOV_CONS, "HYGOV4": HYGOV4_CONS, "IEEEG2": IEEEG2_CONS,
               "IEEEG3": IEEEG3_CONS}
"""The hydro records hydrofmu covers and their CONs in PSS/E's order (HYGOV4: PSLF's)."""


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
    for name, value in zip(names, values):
        try:
            numbers[name] = float(value)
        except ValueError:
            raise ParameterError(f"{path}:{line}: {model} CON {name} = {value!r} is not a "
                                 "number") from None
    return numbers


def _parameter_set(path, line, key, values) -> ParameterSet:
    try:
        return ParameterSet(key, REGISTRY[key].model.Parameters(**values))
    except ParameterError as error:
        raise ParameterError(f"{path}:{line}: {error}") from None


def _ieeeg3_governor(cons: dict[str, float]) -> dict[str, float]:
    """The Fig. 13 governor's parameters of an IEEEG3 record; ``gate_0``, which the record does
    not give, is the default brought within [PMIN, PMAX]."""
    governor = {IEEEG3_TO_FIG13[k]: cons[k] for k in IEEEG3_TO_FIG13}
    governor["pilot_limited"] = 1.0  # PSS/E's non-windup pilot lag
    default = REGISTRY["governor_mechanical"].model.Parameters().gate_0
    if cons["PMIN"] < cons["PMAX"]:  # otherwise the governor's own check names the limits
        governor["gate_0"] = min(max(default, cons["PMIN"]), cons["PMAX"])
    return governor


def _parameter_sets(path, line, model: str, cons: dict[str, float]
                    ) -> tuple[ParameterSet, ...]:
    """The parameter sets of hydrofmu's models that a record of ``model`` becomes."""
    if model in ("HYGOV", "HYGOV4", "IEEEG2"):
        return (_parameter_set(path, line, model.lower(), cons),)
    return (_parameter_set(path, line, "governor_mechanical", _ieeeg3_governor(cons)),
            _parameter_set(path, line, "turbine_ieeeg3",
                           {k: cons[k] for k in IEEEG3_TURBINE_CONS}))


def read_dyr_file(path: str | Path) -> DyrFile:
    """Every record of a .dyr file: the hydro records hydrofmu covers, as parameter sets,
    and the others by model. A malformed record is a ParameterError naming file and line."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ParameterError(f"{path}: dyr file not found") from None
    except IsADirectoryError:
        raise ParameterError(f"{path}: is a folder; expected a PSS/E .dyr file") from None
    except UnicodeDecodeError as error:
        raise ParameterError(f"{path}: not a PSS/E .dyr text file (not UTF-8 at byte "
                             f"{error.start})") from None
    records, skipped = [], {}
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
        records.append(DyrRecord(bus, model, machine, line,
                                 _parameter_sets(path, line, model, cons), cons))
    return DyrFile(records, skipped)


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
        warnings.warn(f"{path}: skipped {model}, {skipped_text(where)}: not a hydro model "
                      "hydrofmu covers", DyrWarning, stacklevel=2)
    return dyr.records


# ------------------------------------------------------------------ FMUs and TOML
def _safe(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text) or "_"


def fmu_names(record: DyrRecord) -> list[str]:
    """The FMU file of each of a record's parameter sets, after model, bus and machine id:
    ``HYGOV_101_1.fmu``; an IEEEG3 record's two FMUs add their role (``_governor``,
    ``_turbine``)."""
    stem = f"{record.model}_{record.bus}_{_safe(record.machine)}"
    if len(record.parameter_sets) == 1:
        return [f"{stem}.fmu"]
    roles = {"governor_mechanical": "governor", "turbine_ieeeg3": "turbine"}
    return [f"{stem}_{roles[s.model]}.fmu" for s in record.parameter_sets]


def build_records(records: list[DyrRecord], dest: str | Path,
                  built: Callable[[DyrRecord, list[Path]], None] | None = None) -> list[Path]:
    """Build the FMUs of every record into ``dest`` (named by :func:`fmu_names`); ``built``
    is told of each record's FMUs once they are whole."""
    import shutil
    import tempfile

    from .fmi.build import build_fmu

    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    paths = []
    for record in records:
        done = []
        for parameter_set, name in zip(record.parameter_sets, fmu_names(record)):
            with tempfile.TemporaryDirectory(prefix="hydrofmu_dyr_") as scratch:
                fmu = build_fmu(parameter_set.model, scratch,
                                parameter_set.parameters.as_dict())
                target = dest / name
                shutil.move(str(fmu), str(target))  # a whole FMU, under its record's name
            done.append(target)
        paths += done
        if built is not None:
            built(record, done)
    return paths


def write_records(records: list[DyrRecord], path: str | Path, source: str = "") -> Path:
    """The records as TOML: one ``[[records]]`` table each (model, bus, machine, the line it
    came from, its CONs by PSS/E's names), every value the shortest text that reads back
    exactly."""
    from .files import to_toml
    from .harness.results import atomic_path

    lines = [f"# PSS/E hydro records{f' of {source}' if source else ''}, as hydrofmu read them"
             " (CONs by PSS/E's names, machine base)", ""]
    for record in records:
        lines += ["[[records]]", f"model = {json.dumps(record.model)}", f"bus = {record.bus}",
                  f"machine = {json.dumps(record.machine)}", f"line = {record.line}",
                  "[records.cons]", to_toml(record.cons)]
    with atomic_path(path) as temp:
        Path(temp).write_text("\n".join(lines))
    return Path(path)


def dyr_text(records: list[DyrRecord]) -> str:
    """The records as PSS/E .dyr text, each CON the shortest text that reads back exactly."""
    return "".join(f"{record.bus} '{record.model}' '{record.machine}' "
                   + " ".join(repr(v) for v in record.cons.values()) + " /\n"
                   for record in records)


def write_dyr(records: list[DyrRecord], path: str | Path) -> Path:
    from .harness.results import atomic_path

    with atomic_path(path) as temp:
        Path(temp).write_text(dyr_text(records))
    return Path(path)


def read_records(path: str | Path) -> list[DyrRecord]:
    """Records written by :func:`write_records`, checked as a .dyr file's are."""
    from .plant import read_toml, reject_unknown_keys

    table = read_toml(path, "records file")
    reject_unknown_keys(table, {"records"}, str(path))
    records = []
    for i, entry in enumerate(table.get("records", [])):
        where = f"{path}: records[{i}]"
        if not isinstance(entry, dict):
            raise ParameterError(f"{where}: expected a [[records]] table")
        reject_unknown_keys(entry, {"model", "bus", "machine", "line", "cons"}, where)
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
        values = _numbers(where, entry["line"], model,
                          [repr(v) for v in cons.values()], RECORD_CONS[model])
        records.append(DyrRecord(entry["bus"], model, entry["machine"], entry["line"],
                                 _parameter_sets(where, entry["line"], model, values), values))
    return records
