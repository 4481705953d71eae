"""ANDES, imported on demand (an optional dependency), and the case files it ships."""
from __future__ import annotations

import logging
import sys
import tempfile
import warnings

from ..params import ParameterError

ANDES_MISSING = ("hydrofmu grid needs ANDES, the power-system simulator: pip install "
                 "\"hydrofmu[grid]\" (or pip install andes)")


def import_andes():
    """The andes module, or a ParameterError saying what to install."""
    try:
        import andes
    except ImportError:
        raise ParameterError(ANDES_MISSING) from None
    # ANDES's own deprecation notices (pandas 3 warns about its case reader) are for ANDES's
    # developers, not for a user of hydrofmu grid
    warnings.filterwarnings("ignore", module=r"andes(\.|$)")
    # ANDES reports every step otherwise; no log file, and a log folder named, so that it makes
    # none in the temporary directory (one per call, left there)
    andes.config_logger(stream_level=logging.ERROR, file=False, log_path=tempfile.gettempdir())
    logger = logging.getLogger("andes")
    logger.setLevel(logging.ERROR)  # and formats each debug message
    for handler in logger.handlers:  # ANDES configures its handler once: on today's stderr
        if isinstance(handler, logging.StreamHandler) and \
                not isinstance(handler, logging.FileHandler):
            handler.stream = sys.stderr  # (setStream would flush a closed one)
    return andes


def shipped_file(name: str, where: str) -> str:
    """A case file: a path, or a file shipped with ANDES (``kundur/kundur_full.xlsx``,
    ``ieee14/ieee14.raw``); ANDES is imported only for the latter."""
    from pathlib import Path

    if Path(name).is_file():
        return name
    andes = import_andes()
    try:
        path = andes.get_case(name)
    except (FileNotFoundError, ValueError):
        path = None
    if path is None or not Path(path).is_file():
        raise ParameterError(f"{where} = {name!r}: no such file, and no case of that name "
                             f"shipped with ANDES (e.g. kundur/kundur_full.xlsx, "
                             f"ieee14/ieee14.raw)")
    return str(path)
