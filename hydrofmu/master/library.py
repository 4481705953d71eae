"""The master's compiled C, one shared library loaded with ctypes: the native stepping engine
(``c/engine.c``, driven by :mod:`~hydrofmu.master.engine`) and the writer of a result's numbers
(``c/shortest.c``, used by :meth:`Result.to_csv <hydrofmu.master.results.Result.to_csv>`).

The C is compiled when hydrofmu is installed (``setup.py``: the library ``_engine`` beside this
module). Where that was not done (no compiler at install, or the sources have changed since, as
in an editable install being worked on), it is compiled on first use with the system's C
compiler (``CC``, else ``cc``) into hydrofmu's cache folder (``HYDROFMU_CACHE``, else
``$XDG_CACHE_HOME/hydrofmu``, else ``~/.cache/hydrofmu``). Either library carries the hash of
the sources it was compiled from, and only one compiled from these sources is loaded. Without
either, :func:`engine_library` raises :class:`EngineUnavailable`: the master uses the fmpy
engine and says why, and a CSV is written by the Python writer, to the same bytes.
"""
from __future__ import annotations

import ctypes
import hashlib
import importlib.machinery
import importlib.metadata
import os
import subprocess
import tempfile
from functools import lru_cache
from pathlib import Path

from ..fmu.compile_cache import cache_folder

FOLDER = Path(__file__).resolve().parent / "c"
SOURCES = (FOLDER / "engine.c", FOLDER / "shortest.c")
INSTALLED = "_engine"
"""the name of the library compiled at install, beside this module, without its platform's
suffix (setup.py)"""


class EngineUnavailable(RuntimeError):
    """The master's compiled C cannot be used here; the message says why."""


def source_hash() -> str:
    """The hash of the C sources that a library compiled from them carries (setup.py computes
    it the same way: each file's name and bytes, in the order of :data:`SOURCES`)."""
    digest = hashlib.sha256()
    for source in SOURCES:
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    return digest.hexdigest()[:16]


def installed_library() -> Path | None:
    """The library compiled at install, if the install compiled it: beside this module, else
    in an installed distribution of hydrofmu (this module run from a source tree, as the tests
    are)."""
    folders = [Path(__file__).resolve().parent]
    for distribution in importlib.metadata.distributions(name="hydrofmu"):
        folders.append(Path(distribution.locate_file("hydrofmu/master")).resolve())
    for folder in dict.fromkeys(folders):
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            if (path := folder / f"{INSTALLED}{suffix}").exists():
                return path
    return None


def _compile(library: Path) -> None:
    """Compile the sources into ``library`` (whole or not at all, for parallel workers too)."""
    from ..fmu.toolchain import BuildError, compiler, fmi_headers

    try:
        cc = compiler()
    except BuildError:
        raise EngineUnavailable("no C compiler to compile the native engine (set CC, or "
                                "install gcc)") from None
    try:
        library.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=library.parent) as scratch:
            built = Path(scratch) / library.name
            result = subprocess.run(
                [cc, "-std=c99", "-O2", "-ffp-contract=off", "-shared", "-fPIC", "-Wall",
                 "-Wextra", "-Werror",  # no fused multiply-add: t0 + n h as Python rounds it
                 f"-I{fmi_headers()}", f'-DHF_ENGINE_SOURCE="{source_hash()}"',
                 *map(str, SOURCES), "-o", str(built)], capture_output=True, text=True)
            if result.returncode != 0:
                raise EngineUnavailable(f"compiling the native engine failed: "
                                        f"{result.stderr.strip()[:500]}")
            os.replace(built, library)
    except OSError as error:
        raise EngineUnavailable(f"cannot compile the native engine into "
                                f"{library.parent}: {error}") from None


def shortest_tables(bits: int, n_powers: int, n_inverses: int):
    """The powers of five of c/shortest.c's digit search, exactly, as (low, high) 64-bit words:
    5^i cut to its ``bits`` leading bits (i < n_powers), and 2^(len(5^q) - 1 + bits) / 5^q
    rounded up (q < n_inverses), len the length in bits."""
    mask = (1 << 64) - 1

    def words(value: int) -> list[int]:
        assert value.bit_length() <= 2 * 64
        return [value & mask, value >> 64]

    powers, inverses = [], []
    for i in range(n_powers):
        power = 5 ** i
        shift = power.bit_length() - bits
        powers += words(power >> shift if shift >= 0 else power << -shift)
    for q in range(n_inverses):
        power = 5 ** q
        inverses += words((1 << (power.bit_length() - 1 + bits)) // power + 1)
    return powers, inverses


def _load(path: Path) -> ctypes.CDLL | None:
    """The library at ``path`` if it was compiled from these sources, else None."""
    try:
        library = ctypes.CDLL(str(path))
        library.hf_engine_source.restype = ctypes.c_char_p
        if library.hf_engine_source() != source_hash().encode():
            return None
    except (OSError, AttributeError):  # not a library of this platform, or an older engine
        return None
    library.hf_shortest_rows.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t,
                                         ctypes.c_void_p]
    library.hf_shortest_rows.restype = ctypes.c_size_t
    library.hf_shortest_max.restype = ctypes.c_size_t
    n_powers, n_inverses, bits = ctypes.c_size_t(), ctypes.c_size_t(), ctypes.c_uint()
    library.hf_shortest_counts(ctypes.byref(n_powers), ctypes.byref(n_inverses),
                               ctypes.byref(bits))
    powers, inverses = shortest_tables(bits.value, n_powers.value, n_inverses.value)
    if not library.hf_shortest_tables((ctypes.c_uint64 * len(powers))(*powers),
                                      ctypes.c_size_t(n_powers.value),
                                      (ctypes.c_uint64 * len(inverses))(*inverses),
                                      ctypes.c_size_t(n_inverses.value)):
        return None
    return library


@lru_cache(maxsize=None)
def engine_library() -> ctypes.CDLL:
    """The compiled library: the one compiled at install if it is of these sources, else the
    cache's, compiled on first use (:class:`EngineUnavailable` if it cannot be)."""
    installed = installed_library()
    if installed is not None and (library := _load(installed)) is not None:
        return library
    cached = cache_folder() / f"hydrofmu_engine_{source_hash()}.so"
    if not cached.exists():
        _compile(cached)
    library = _load(cached)
    if library is None:
        raise EngineUnavailable(f"{cached}: not a native engine of this hydrofmu (remove it)")
    return library
