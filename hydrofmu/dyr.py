"""Read the hydro records of a PSS/E dynamic data (``.dyr``) file.

A record is ``IBUS 'MODEL' ID CON(J) ... CON(J+n) /``, over one or more lines, ended by a
slash; ``//`` and text after the slash are comments. Records hydrofmu knows become parameter
sets of its models; every other record is skipped with a warning naming it.

* ``HYGOV``: R, r, Tr, Tf, Tg, VELM, GMAX, GMIN, TW, At, Dturb, qNL -> ``hygov``;
* ``IEEEG3``: TG, TP, UO, UC, PMAX, PMIN, SIGMA, DELTA, TR, TW, A11, A13, A21, A23 -> the Fig. 13
  governor (``governor_mechanical``: Tg, Tp, MXGTOR, MXGTCR, GMAX, GMIN, Rp, Rt, TR) and, when
  the A coefficients are the ideal turbine's (A11 = 0.5, A13 = 1, A21 = 1.5, A23 = 1), the
  classical linear turbine of eq. 8 with TW; other A coefficients have no hydrofmu model and are
  reported;
* the HYGOV record has no initial power: ``Pm_0`` keeps its default until set from the
  power flow (``dataclasses.replace`` on the parameter set);
* ``PIDGOV`` is not covered: its gate-power curve (G0..P3) and its servo differ from Fig. 15,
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
IDEAL_TURBINE = {"A11": 0.5, "A13": 1.0, "A21": 1.5, "A23": 1.0}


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


def read_dyr(path: str | Path) -> list[DyrRecord]:
    """The hydro records hydrofmu covers, as parameter sets; others give a DyrWarning."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ParameterError(f"{path}: dyr file not found") from None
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
            governor = {IEEEG3_TO_FIG13[k]: cons[k] for k in IEEEG3_TO_FIG13}
            sets = [_parameter_set(path, line, "governor_mechanical", governor)]
            if all(abs(cons[k] - v) < 1e-9 for k, v in IDEAL_TURBINE.items()):
                # The ideal IEEEG3 turbine has unit gain: power equals gate at rest.
                sets.append(_parameter_set(path, line, "turbine_linear_classical",
                                           {"Tw": cons["TW"], "At": 1.0}))
            else:
                warnings.warn(f"{path}:{line}: IEEEG3 at bus {bus}: its turbine coefficients "
                              f"A11..A23 are not the ideal turbine's; only the governor is read",
                              DyrWarning, stacklevel=2)
            sets = tuple(sets)
        else:
            warnings.warn(f"{path}:{line}: skipped {model} at bus {bus} (machine {machine}): "
                          "not a hydro model hydrofmu covers", DyrWarning, stacklevel=2)
            continue
        records.append(DyrRecord(bus, model, machine, line, sets))
    return records
