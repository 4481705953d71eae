"""TOML in and out: a file read as a table, its keys checked, and tables written back.

Every reader of hydrofmu's files (data sheets, parameter files, plants, scenarios, studies, grid
studies, ``.dyr`` records as TOML) reads through :func:`read_toml` and checks its keys with
:func:`reject_unknown_keys`, so that a missing, malformed or misspelt file is one error naming
it; shipped inputs are found by name with :func:`find_shipped`. :func:`to_toml` writes every
number in full precision (Python's ``repr``), so what is written reads back exactly.
"""
from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Any, Mapping

from ..params import ParameterError


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """A TOML file as a table; a missing or malformed file is an error naming it."""
    path = Path(path)
    try:
        with path.open("rb") as stream:
            return tomllib.load(stream)
    except FileNotFoundError:
        raise ParameterError(f"{path}: {what} not found") from None
    except tomllib.TOMLDecodeError as error:
        raise ParameterError(f"{path}: not valid TOML: {error}") from None
    except UnicodeDecodeError as error:
        raise ParameterError(f"{path}: not a TOML text file (not UTF-8 at byte "
                             f"{error.start})") from None
    except IsADirectoryError:
        raise ParameterError(f"{path}: is a folder; expected a {what}") from None


def find_shipped(name_or_path: str | Path, folder: Path, kind: str, plural: str) -> Path:
    """A shipped input by name (a bare word: ``appendix``, ``load_increase``), looked up as
    ``folder/NAME.toml``, or a file by path (a ``.toml`` name, a path with a folder, or an
    existing file: whether it reads is for the reader to say). An unknown name is an error
    listing the shipped ``plural``."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists() or len(path.parts) != 1:
        return path
    shipped = folder / f"{name_or_path}.toml"
    if not shipped.exists():
        known = ", ".join(sorted(p.stem for p in folder.glob("*.toml")))
        raise ParameterError(f"{name_or_path}: no such file, nor a shipped {kind} of that name: "
                             f"give a .toml file or one of the shipped {plural}: {known}")
    return shipped


def reject_unknown_keys(table: Mapping[str, Any], known, where: str) -> None:
    """An error naming ``where`` and the keys of ``table`` that are not ``known``."""
    unknown = set(table) - set(known)
    if unknown:
        raise ParameterError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}; expected "
                             f"{', '.join(sorted(known))}")



def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"cannot write the non-finite value {value!r}")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{k} = {_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot write {value!r} to TOML")


def to_toml(table: Mapping[str, Any], prefix: str = "") -> str:
    """A TOML document of nested tables whose leaves are numbers, strings or inline tables of
    those (enough for parameter files; inline tables hold values with their units)."""
    lines, tables = [], []
    for key, value in table.items():
        if isinstance(value, Mapping) and not (set(value) <= {"value", "unit"} and value):
            tables.append((key, value))
        else:
            lines.append(f"{key} = {_value(value)}")
    text = "\n".join(lines) + ("\n" if lines else "")
    for key, value in tables:
        name = f"{prefix}{key}"
        body = to_toml(value, f"{name}.")
        simple = {k: v for k, v in value.items()
                  if not (isinstance(v, Mapping) and not set(v) <= {"value", "unit"})}
        header = f"\n[{name}]\n" if simple or not value else ""
        text += header + body
    return text
