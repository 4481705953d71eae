"""The exact delay form of the travelling-wave equations of one elastic conduit (sec. 2.3).

A frictionless elastic conduit of surge impedance Zo and wave travel time Te relates the head
H and flow Q at its upstream (u) and downstream (d) ends along the characteristics
``dx/dt = +-a`` (the time-domain form of eq. 9, ``dh = -Zo tanh(Te s) dq``)::

    C+ (upstream at t - Te to downstream at t):   H_d(t) = H_u(t - Te) - Zo (Q_d(t) - Q_u(t - Te))
    C- (downstream at t - Te to upstream at t):   H_u(t) = H_d(t - Te) + Zo (Q_u(t) - Q_d(t - Te))

Eliminating the upstream flow gives, with everything before ``t`` known from the history,

    H_d(t) = K_d(t) - Zo Q_d(t),  K_d(t) = 2 H_u(t - Te) - H_d(t - 2 Te) + Zo Q_d(t - 2 Te)
    Q_u(t) = K_u(t) + H_u(t) / Zo, K_u(t) = Q_d(t - Te) - H_d(t - Te) / Zo

so each end's boundary condition closes an algebraic equation at each instant. With a constant
upstream head 1 the first is ``dh(t) + dh(t - 2Te) = -Zo (dq(t) - dq(t - 2Te))``, the delay
form of ``tanh(Te s) = (1 - exp(-2 Te s)) / (1 + exp(-2 Te s))`` (Fig. 4).

:class:`WaveLine` keeps the history of ``H_u``, ``H_d`` and ``Q_d`` as samples at the times the
model was evaluated and interpolates linearly between them. A boundary value that jumps (an
instantaneous gate change) is recorded twice at the same time, before and after, so the wave
front it sends stays sharp.
"""
from __future__ import annotations

import math
from bisect import bisect_right


class WaveLine:
    """Sampled head and flow history of one elastic conduit."""

    def __init__(self, Te: float, Zo: float):
        self.Te, self.Zo = Te, Zo
        self.times: list[float] = []
        self.head_up: list[float] = []
        self.head_down: list[float] = []
        self.flow_down: list[float] = []

    @property
    def now(self) -> float:
        """Time of the newest sample (the line's own clock, 0 at initialisation)."""
        return self.times[-1]

    def fill_steady(self, head_up: float, head_down: float, flow_down: float) -> None:
        """A history that has been at this steady state for ever."""
        self.times = [-2.0 * self.Te - 1.0, 0.0]
        self.head_up = [head_up, head_up]
        self.head_down = [head_down, head_down]
        self.flow_down = [flow_down, flow_down]

    def _at(self, t: float) -> tuple[float, float, float]:
        """(H_u, H_d, Q_d) at time ``t`` (not after the newest sample), interpolated."""
        times = self.times
        i = bisect_right(times, t) - 1
        if i >= len(times) - 1:
            return self.head_up[-1], self.head_down[-1], self.flow_down[-1]
        if i < 0:
            i = 0
        t0, t1 = times[i], times[i + 1]
        w = (t - t0) / (t1 - t0) if t1 > t0 else 1.0
        return (self.head_up[i] + w * (self.head_up[i + 1] - self.head_up[i]),
                self.head_down[i] + w * (self.head_down[i + 1] - self.head_down[i]),
                self.flow_down[i] + w * (self.flow_down[i + 1] - self.flow_down[i]))

    def downstream_known(self, t: float) -> float:
        """K_d(t): the downstream head is ``K_d - Zo Q_d`` (C+ and C- from the history)."""
        head_up, _, _ = self._at(t - self.Te)
        _, head_down, flow_down = self._at(t - 2.0 * self.Te)
        return 2.0 * head_up - head_down + self.Zo * flow_down

    def upstream_known(self, t: float) -> float:
        """K_u(t): the upstream flow is ``K_u + H_u / Zo``."""
        _, head_down, flow_down = self._at(t - self.Te)
        return flow_down - head_down / self.Zo

    def record(self, t: float, head_up: float, head_down: float, flow_down: float) -> None:
        """Append a sample; forget what lies more than 2 Te behind."""
        self.times.append(t)
        self.head_up.append(head_up)
        self.head_down.append(head_down)
        self.flow_down.append(flow_down)
        if len(self.times) > 64 and self.times[len(self.times) // 2] < t - 2.0 * self.Te:
            keep = bisect_right(self.times, t - 2.0 * self.Te) - 1
            for samples in (self.times, self.head_up, self.head_down, self.flow_down):
                del samples[:keep]

    def to_list(self) -> list[float]:
        """The history as plain floats (FMU state)."""
        return [float(len(self.times)), *self.times, *self.head_up, *self.head_down,
                *self.flow_down]

    @classmethod
    def from_list(cls, Te: float, Zo: float, values) -> "WaveLine":
        line = cls(Te, Zo)
        n = int(values[0])
        columns = [list(values[1 + k * n:1 + (k + 1) * n]) for k in range(4)]
        line.times, line.head_up, line.head_down, line.flow_down = columns
        return line

    def copy(self) -> "WaveLine":
        return WaveLine.from_list(self.Te, self.Zo, self.to_list())


def orifice_flow(drive: float, ratio: float) -> float:
    """Flow ``q`` with ``q + ratio q|q| = drive`` (an orifice loss against an elastic line).

    The root with the sign of ``drive``, written without cancellation; ``ratio >= 0``.
    """
    magnitude = 2.0 * abs(drive) / (1.0 + math.sqrt(1.0 + 4.0 * ratio * abs(drive)))
    return math.copysign(magnitude, drive)
