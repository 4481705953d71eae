"""Frequency analysis of a loop transfer function: response, crossovers, margins.

A transfer function is any callable ``L(s)`` of a complex ``s``: rational (from a state-space
linearisation) or irrational (the exact ``tanh`` of a travelling wave). Phases are unwrapped
along a dense logarithmic grid from the lowest frequency, so they are continuous as a Bode
plot shows them.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import brentq

TransferFunction = Callable[[complex], complex]

W_MIN, W_MAX, POINTS = 1e-3, 1e2, 20000
"""The grid the margins are searched on [rad/s]."""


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


def margins(loop: TransferFunction, w_min: float = W_MIN, w_max: float = W_MAX,
            points: int = POINTS) -> Margins:
    """Gain crossovers with their phase margins, and the gain margin, of an open loop."""
    w = np.logspace(np.log10(w_min), np.log10(w_max), points)
    mag, phase = magnitude_phase(loop, w)
    log_mag = np.log(mag)
    crossings, phases = [], []
    for i in np.where(np.diff(np.sign(log_mag)) != 0)[0]:
        wc = brentq(lambda x: np.log(abs(loop(1j * x))), w[i], w[i + 1], xtol=1e-12)
        crossings.append(wc)
        phases.append(180.0 + float(np.interp(wc, w, phase)))
    phase_crossover = gain_margin = None
    below = np.where(phase <= -180.0)[0]
    if below.size and below[0] > 0:
        i = below[0] - 1
        phase_crossover = float(np.interp(-180.0, [phase[i + 1], phase[i]], [w[i + 1], w[i]]))
        gain_margin = float(-20.0 * np.log10(abs(loop(1j * phase_crossover))))
    return Margins(tuple(crossings), tuple(phases), phase_crossover, gain_margin)
