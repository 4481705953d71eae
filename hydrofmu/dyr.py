"""Read the hydro records of a PSS/E dynamic data (``.dyr``) file.

A record is ``IBUS 'MODEL' ID CON(J) ... CON(J+n) /``, over one or more lines, ended by a
slash; ``//`` and text after the slash are comments. Records hydrofmu knows become parameter
sets of its models; every other record is skipped with a warning naming it.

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

``PIDGOV`` is not covered: its gate-power curve (G0..P3) and its servo differ from Fig. 15,
so it is skipped with a warning rather than mapped approximately.
"""
from __future__ import annotations

import shlex
import warnings
from dataclasses import dataclass
from pathlib import Path

from .files import ParameterSet
from .params import ParameterError
from .registry import REGISTRY

HYGOV_CONS = ("R", "r", "Tr", "Tf", "Tg", "VELM", "GMAX", "GMIN", "TW", "At", "Dturb", "qNL")
IEEEG3_CONS = ("TG", "TP", "UO", "UC", "PMAX", "PMIN", "SIGMA", "DELTA", "TR", "TW", "A11",
               "A13", "A21", "A23")
IEEEG3_TO_FIG13 = {"TG": "Tg", "TP": "Tp", "UO": "MXGTOR", "UC": "MXGTCR", "PMAX": "GMAX",
                   "PMIN": "GMIN", "SIGMA": "Rp", "DELTA": "Rt", "TR": "TR"}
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


class _Malformed(Exception):
    def __init__(self, line: int, message: str):
        super().__init__(message)
        self.line = line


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
                    tokens += shlex.split(body, posix=True)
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


def read_dyr(path: str | Path) -> list[DyrRecord]:
    """The hydro records hydrofmu covers, as parameter sets; others give a DyrWarning."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ParameterError(f"{path}: dyr file not found") from None
    except UnicodeDecodeError as error:
        raise ParameterError(f"{path}: not a PSS/E .dyr text file (not UTF-8 at byte "
                             f"{error.start})") from None
    records = []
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
        if model == "HYGOV":
            cons = _numbers(path, line, model, values, HYGOV_CONS)
            sets = (_parameter_set(path, line, "hygov", cons),)
        elif model == "IEEEG3":
            cons = _numbers(path, line, model, values, IEEEG3_CONS)
            sets = (_parameter_set(path, line, "governor_mechanical", _ieeeg3_governor(cons)),
                    _parameter_set(path, line, "turbine_ieeeg3",
                                   {k: cons[k] for k in IEEEG3_TURBINE_CONS}))
        else:
            warnings.warn(f"{path}:{line}: skipped {model} at bus {bus} (machine {machine}): "
                          "not a hydro model hydrofmu covers", DyrWarning, stacklevel=2)
            continue
        records.append(DyrRecord(bus, model, machine, line, sets))
    return records
