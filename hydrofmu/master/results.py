"""Simulation results: named columns, written whole or not at all (by
:func:`~hydrofmu.exchange.atomic.atomic_path`)."""
from __future__ import annotations

import ctypes
import signal
import threading
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from ..exchange.atomic import atomic_path
from .library import EngineUnavailable, engine_library

ROWS_PER_WRITE = 4096
"""rows formatted per call into the compiled writer (a buffer of some MB for a wide result)"""


def shortest(value: float) -> str:
    """The shortest decimal text that reads back as exactly ``value`` (``repr``); whole
    numbers without ``.0`` (``0``, ``1``), as ``%g`` wrote them. The reference of the compiled
    writer of :func:`write_rows`."""
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def write_rows(stream, data: np.ndarray) -> None:
    """The rows of ``data`` as CSV lines on the binary ``stream``, each value as
    :func:`shortest` writes it: by the master's compiled writer (c/shortest.c, some 20 times
    faster), or by :func:`shortest` where the compiled library cannot be had (no compiler),
    to the same bytes."""
    try:
        library = engine_library()
    except EngineUnavailable:
        for row in data.tolist():
            stream.write((",".join(map(shortest, row)) + "\n").encode("ascii"))
        return
    data = np.ascontiguousarray(data, dtype=np.float64)
    rows, columns = data.shape
    buffer = ctypes.create_string_buffer(ROWS_PER_WRITE * columns * library.hf_shortest_max())
    text = memoryview(buffer)
    for first in range(0, rows, ROWS_PER_WRITE):
        chunk = data[first:first + ROWS_PER_WRITE]
        written = library.hf_shortest_rows(chunk.ctypes.data, len(chunk), columns, buffer)
        if written == 0 and columns:  # its tables not set: never loaded by library._load
            raise RuntimeError("the compiled CSV writer has no tables (load it with "
                               "hydrofmu.master.library.engine_library)")
        stream.write(text[:written])


@dataclass
class Result:
    """Columns ``names`` (the first is ``time``) of the rows of ``data``."""

    names: list[str]
    data: np.ndarray
    engine: str = ""
    """the master's engine that computed it (``native`` or ``fmpy``; empty if none)"""

    @property
    def time(self) -> np.ndarray:
        return self.data[:, 0]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.names)}") from None

    def to_csv(self, path: str | Path, digits: int | None = None) -> Path:
        """Write CSV atomically (no truncated file is ever left): each value as the shortest
        text that reads back to the same double (Python's ``repr``: ``0.2``, not
        ``0.20000000000000001``), or to ``digits`` significant digits if given."""
        with atomic_path(path) as temp:
            if digits is not None:
                np.savetxt(temp, self.data, delimiter=",", header=",".join(self.names),
                           comments="", fmt=f"%.{digits}g")
            else:
                with open(temp, "wb") as stream:
                    stream.write((",".join(self.names) + "\n").encode())
                    write_rows(stream, self.data)
        return Path(path)

    @classmethod
    def whole_rows(cls, names: list[str], data: np.ndarray, engine: str = "") -> "Result":
        """The rows of a run's preallocated ``data`` (NaN until written) up to the first
        whose time is not written: a stepping loop writes a row's time last, so those rows are
        whole (the ``partial`` of a failed or interrupted run)."""
        unwritten = np.isnan(data[:, 0])
        done = int(np.argmax(unwritten)) if unwritten.any() else len(data)
        return cls(names, data[:done].copy(), engine)

    @classmethod
    def from_csv(cls, path: str | Path) -> "Result":
        with open(path) as stream:
            names = stream.readline().strip().split(",")
        return cls(names, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2))


class Interrupts:
    """Within the block, a Ctrl-C is recorded, not raised: :meth:`check` raises it at a point
    where it is safe, and leaving the block raises one still pending, even as an error leaves
    it (a Ctrl-C and then an FMU's failure before the next check: the user stopped the run, and
    a sweep must not count it as a failed case and go on). For the stepping loops,
    whose FMUs may log through a Python callback, where a KeyboardInterrupt raised would be
    lost (ctypes prints it and goes on); and to finish writing a finished run's results. In the
    main thread only: elsewhere Python delivers no signal, and the block is plain. Plain too
    where the Ctrl-C handler is not Python's (a program embedding Python installed its own):
    Python could not put that one back."""

    def __enter__(self) -> "Interrupts":
        self._caught: list[bool] = []
        self._previous = None
        if threading.current_thread() is threading.main_thread() and \
                signal.getsignal(signal.SIGINT) is not None:
            self._previous = signal.signal(signal.SIGINT, lambda *_: self._caught.append(True))
        return self

    def check(self) -> None:
        if self._caught:
            self._caught.clear()
            raise KeyboardInterrupt

    def __exit__(self, kind, error, trace) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
        if kind is None or issubclass(kind, Exception):
            self.check()


@contextmanager
def partial_results_kept(path: str | Path) -> Iterator[None]:
    """Around a run: the rows a failed or interrupted run computed (the ``partial`` of its
    error, a Result) go to ``path`` (never to the name of a complete result), and the error
    says where (a KeyboardInterrupt carries it as its one line)."""
    try:
        yield
    except KeyboardInterrupt as interrupt:
        rows = getattr(interrupt, "partial", None)
        if rows is None or not len(rows.time):
            raise
        written = rows.to_csv(path)
        raise KeyboardInterrupt(f"partial results (up to t = {rows.time[-1]:.9g} s) in "
                                f"{written}") from None
    except Exception as error:
        rows = getattr(error, "partial", None)
        if rows is not None and len(rows.time):
            written = rows.to_csv(path)
            error.args = (f"{error.args[0]}\npartial results (up to t = "
                          f"{rows.time[-1]:.9g} s) in {written}",)
        raise
