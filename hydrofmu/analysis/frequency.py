"""Frequency analysis of a loop transfer function: response, crossovers, margins.

A transfer function is any callable ``L(s)`` of a complex ``s``: rational (from a state-space
linearisation) or irrational (the exact ``tanh`` of a travelling wave). Phases are unwrapped
along a dense logarithmic grid from the lowest frequency, so they are continuous as a Bode
plot shows them.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
from scipy.optimize import brentq

TransferFunction = Callable[[complex], complex]

W_MIN, W_MAX, POINTS = 1e-3, 1e2, 20000
"""The margins are searched from W_MIN to W_MAX [rad/s] at the resolution of POINTS
logarithmically spaced frequencies."""
REFINE = 10
"""The search grid has POINTS / REFINE frequencies, each interval subdivided REFINE-fold
where the response turns fast (:func:`search_grid`)."""
FAST_TURN, FAST_SWING = np.radians(5.0), 0.05
"""A turn of the phase [rad], or a change of log |L|, between neighbours above which the
response is sampled finer."""


def response(tf: TransferFunction, w: np.ndarray) -> np.ndarray:
    """Complex frequency response at the angular frequencies ``w`` [rad/s]: the transfer
    function evaluated on the whole array at once (the blocks of
    :mod:`hydrofmu.analysis.transfer` are numpy arithmetic), else point by point."""
    w = np.asarray(w, dtype=float)
    try:
        values = np.broadcast_to(np.asarray(tf(1j * w), dtype=complex), w.shape)
    except (TypeError, ValueError):  # a function of one complex number only
        values = np.array([complex(tf(1j * x)) for x in w])
    return np.array(values, dtype=complex)


def magnitude_phase(tf: TransferFunction, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Magnitude and unwrapped phase [deg] on an increasing grid ``w``."""
    values = response(tf, w)
    return np.abs(values), np.degrees(np.unwrap(np.angle(values)))


@dataclass(frozen=True)
class Margins:
    crossovers: tuple[float, ...]
    """gain crossover frequencies, |L(jw)| = 1 [rad/s]"""
    phase_margins: tuple[float, ...]
    """180 deg + phase at each crossover [deg]"""
    phase_crossover: float | None
    """first frequency where the phase reaches -180 deg [rad/s]"""
    gain_margin_db: float | None
    """-20 log10 |L| at the phase crossover [dB]"""

    @property
    def crossover(self) -> float:
        """The first gain crossover [rad/s]."""
        return self.crossovers[0]

    @property
    def phase_margin(self) -> float:
        """Phase margin at the first crossover [deg]."""
        return self.phase_margins[0]


@lru_cache(maxsize=16)
def _logspace(w_min: float, w_max: float, points: int) -> np.ndarray:
    w = np.logspace(np.log10(w_min), np.log10(w_max), points)
    w.flags.writeable = False  # shared by every call
    return w


def search_grid(loop: TransferFunction, w_min: float = W_MIN, w_max: float = W_MAX,
                points: int = POINTS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frequencies, response and unwrapped phase [rad] the margins are searched on.

    ``points / REFINE`` logarithmically spaced frequencies, and ``REFINE`` times as many in
    each interval where the phase turns by more than FAST_TURN or log |L| changes by more
    than FAST_SWING (resonances of the water column): the resolution of ``points`` where the
    response needs it, at a tenth of the evaluations where it is smooth. The phase is
    unwrapped by its turns between neighbours, each under 180 deg on that grid.
    """
    w = _logspace(w_min, w_max, max(2, points // REFINE))
    values = response(loop, w)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = values[1:] / values[:-1]  # NaN or inf beside a zero or pole: fast too
        fast = ~(np.abs(np.angle(ratio)) <= FAST_TURN) | ~(np.abs(np.log(np.abs(ratio)))
                                                            <= FAST_SWING)
    where = np.flatnonzero(fast)
    if where.size:
        fractions = np.arange(1, REFINE) / REFINE
        inner = (w[where, None] * (w[where + 1] / w[where])[:, None] ** fractions).ravel()
        at = np.repeat(where + 1, REFINE - 1)
        w, values = np.insert(w, at, inner), np.insert(values, at, response(loop, inner))
    with np.errstate(divide="ignore", invalid="ignore"):
        turns = np.angle(values[1:] / values[:-1])
    phase = np.angle(values[0]) + np.concatenate(([0.0], np.cumsum(turns)))
    return w, values, phase


def margins(loop: TransferFunction, w_min: float = W_MIN, w_max: float = W_MAX,
            points: int = POINTS) -> Margins:
    """Gain crossovers with their phase margins, and the gain margin, of an open loop.

    Each crossover is the root of log |L(jw)| between two frequencies of :func:`search_grid`
    (to 1e-12 rad/s), its phase that of L there, continued from the grid; the phase
    crossover is the first root of phase + 180 deg, likewise."""
    w, values, phase = search_grid(loop, w_min, w_max, points)

    def phase_at(x: float, i: int) -> float:  # [rad], continued from grid point i
        return float(phase[i] + np.angle(complex(loop(1j * x)) / values[i]))

    above = np.abs(values) > 1.0
    crossings, phases = [], []
    for i in np.flatnonzero(above[1:] != above[:-1]):
        wc = brentq(lambda x: np.log(abs(loop(1j * x))), w[i], w[i + 1], xtol=1e-12)
        crossings.append(wc)
        phases.append(180.0 + np.degrees(phase_at(wc, i)))
    phase_crossover = gain_margin = None
    below = np.flatnonzero(phase <= -np.pi)
    if below.size and below[0] > 0:
        i = below[0] - 1
        phase_crossover = brentq(lambda x: phase_at(x, i) + np.pi, w[i], w[i + 1], xtol=1e-12)
        gain_margin = float(-20.0 * np.log10(abs(loop(1j * phase_crossover))))
    return Margins(tuple(crossings), tuple(phases), phase_crossover, gain_margin)
