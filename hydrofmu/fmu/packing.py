"""An FMU file: where ``hydrofmu build`` puts it, and its zip written whole or not at all."""
from __future__ import annotations

import os
import zipfile
from pathlib import Path
from typing import Iterable

from ..registry import entry

DEFAULT_STEP = 0.01
"""The default experiment's communication step [s], in every model description."""
DEFAULT_STOP = 60.0
"""The default experiment's stop time [s]."""


def fmu_path(key: str, folder: str | Path) -> Path:
    """Where ``hydrofmu build`` puts the FMU of registry model ``key`` in ``folder``."""
    return Path(folder) / f"{entry(key).identifier}.fmu"


def write_fmu(target: Path, members: Iterable[tuple[str, str | bytes | Path]]) -> None:
    """Write the FMU zip ``target`` whole or not at all: each member is a name in the zip and
    its content (text, bytes, or a file to copy)."""
    partial = target.parent / f".{target.name}.partial"
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        stream = open(partial, "wb")
    except OSError as error:  # named by the FMU asked for, not the temporary file
        raise OSError(error.errno, f"cannot write here: {error.strerror}", str(target)) from None
    try:
        with stream, zipfile.ZipFile(stream, "w", zipfile.ZIP_DEFLATED) as fmu:
            for name, content in members:
                if isinstance(content, Path):
                    fmu.write(content, name)
                else:
                    fmu.writestr(name, content)
        os.replace(partial, target)
    finally:
        partial.unlink(missing_ok=True)
