"""A plain-loop method of characteristics in SI units (the paper's sec. 4.4, Fig. 23).

IEEE Working Group 1992, sec. 4.4 (after Streeter and Wylie): each conduit of length L, area A,
wave speed a and loss coefficient f [m/(m3/s)^2] is cut into N segments of length L/N; with
the time step dt = L/(N a), along the characteristics dx/dt = +-a::

    C+:  H_P = H_A - B (Q_P - Q_A) - R Q_A |Q_A|      B = a / (g A),  R = f / N
    C-:  H_P = H_B + B (Q_P - Q_B) + R Q_B |Q_B|

(A the node upstream, B the node downstream, one step before). One time step serves every
conduit: it is set by the conduit with the shortest travel time at ``segments`` segments, and
every other conduit gets the nearest whole number of segments, its wave speed adjusted to fit
(length, area and so the water starting time kept; the adjusted speeds are in
:attr:`MocNetwork.wave_speeds`).

Boundaries, each solved here in closed form:

* reservoir: ``H = static_head`` at the upstream end (of the tunnel, or of the penstocks if
  there is none);
* junction at the tunnel's end: C+ of the tunnel and C- of every penstock meet at one head;
  with a surge chamber (area As, orifice f_o) ``As dz/dt = Q_s`` (trapezoidal rule over the
  step) and ``H_j = z + f_o Q_s |Q_s|``, ``Q_s = Q_tunnel - sum Q_penstock``; without one, the
  manifold continuity ``Q_tunnel = sum Q_penstock``;
* turbine: gate and relief valve discharge to the tailwater, ``Q = K (G + RV) sqrt(H)`` (the
  turbine law in SI, :class:`~independent.hydraulics.Turbine`); the turbine gets
  ``Q G / (G + RV)`` (eq. 22) and the runner ``min(1, DEF / G)`` of that (eq. 23).

Inputs are held over each time step (their values at its start). Nothing here comes from
``hydrofmu``; the steady state at the start is the lumped one (:mod:`.hydraulics`), which the
lattice keeps exactly (friction spread evenly along each conduit).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .hydraulics import GRAVITY, Bases, Conduit, LumpedPlant, Schedule, Turbine, runner_share


@dataclass
class Pipe:
    """One conduit's lattice: heads [m] and flows [m3/s] at its N + 1 nodes."""

    conduit: Conduit
    segments: int
    wave_speed: float  # as adjusted to the common time step
    heads: list
    flows: list

    @property
    def B(self) -> float:
        return self.wave_speed / (GRAVITY * self.conduit.area)

    @property
    def R(self) -> float:
        return self.conduit.loss / self.segments

    def c_plus(self, i: int) -> float:
        """C+ arriving at node i + 1 from node i: H_P = c_plus - B Q_P."""
        q = self.flows[i]
        return self.heads[i] + self.B * q - self.R * q * abs(q)

    def c_minus(self, i: int) -> float:
        """C- arriving at node i - 1 from node i: H_P = c_minus + B Q_P."""
        q = self.flows[i]
        return self.heads[i] - self.B * q + self.R * q * abs(q)

    def interior(self):
        """New heads and flows of the interior nodes (ends left to the boundaries)."""
        heads, flows = list(self.heads), list(self.flows)
        for i in range(1, self.segments):
            cp, cm = self.c_plus(i - 1), self.c_minus(i + 1)
            heads[i] = 0.5 * (cp + cm)
            flows[i] = (cp - cm) / (2.0 * self.B)
        return heads, flows


@dataclass
class MocNetwork:
    """Reservoir, optional tunnel, optional surge chamber, penstocks with turbines."""

    static_head: float
    penstocks: Sequence[Conduit]
    turbine: Turbine
    bases: Bases
    tunnel: Conduit | None = None
    chamber_area: float | None = None
    orifice_loss: float = 0.0
    segments: int = 10

    def __post_init__(self):
        conduits = [*self.penstocks, *([self.tunnel] if self.tunnel else [])]
        shortest = min(c.length / c.wave_speed for c in conduits)
        self.dt = shortest / self.segments
        self.counts = [max(self.segments, round(c.length / c.wave_speed / self.dt))
                       for c in conduits]
        self.wave_speeds = [c.length / (n * self.dt) for c, n in zip(conduits, self.counts)]

    def _lumped(self) -> LumpedPlant:
        return LumpedPlant(self.static_head, self.penstocks, self.turbine, self.bases,
                           self.tunnel, self.chamber_area, self.orifice_loss)

    def _pipes_at_rest(self, openings):
        """Lattices at the steady state: constant flow, heads falling with the friction."""
        lumped = self._lumped()
        y = lumped.steady_state(openings)
        flows = y[len(y) - len(self.penstocks):]
        junction = lumped.rates(y, openings)[1]
        pipes = []
        ends = [(junction, q, c) for q, c in zip(flows, self.penstocks)]
        if self.tunnel is not None:
            ends.append((self.static_head, float(np.sum(flows)), self.tunnel))
        for (start, q, conduit), n, a in zip(ends, self.counts, self.wave_speeds):
            heads = [start - conduit.loss * q * abs(q) * i / n for i in range(n + 1)]
            pipes.append(Pipe(conduit, n, a, heads, [float(q)] * (n + 1)))
        level = junction if self.chamber_area is not None else None
        return pipes, level

    def simulate(self, stop_time: float, gates: Sequence[Schedule], speeds=None, reliefs=None,
                 deflectors=None):
        """Run from rest to ``stop_time``; per-unit results at every lattice step.

        The inputs are held over each step from their values at its start: an opening that
        changes at a lattice time t first acts on the turbine node at t + dt, and the
        results at t + dt are what a master reads at the end of that step."""
        n_units = len(self.penstocks)
        speeds = speeds or [lambda t: 1.0] * n_units
        reliefs = reliefs or [lambda t: 0.0] * n_units
        deflectors = deflectors or [lambda t: 1.0] * n_units
        pipes, level = self._pipes_at_rest([g(0.0) + r(0.0) for g, r in zip(gates, reliefs)])
        penstocks, tunnel = pipes[:n_units], (pipes[n_units] if self.tunnel else None)
        inflow = 0.0
        steps = int(round(stop_time / self.dt))
        rows = []

        def record(t, openings, t_inputs):
            """The results at t, with the inputs held since t_inputs."""
            row = {"time": t, "junction_head": penstocks[0].heads[0],
                   "tank_level": level if level is not None else math.nan,
                   "tank_inflow": inflow,
                   "tunnel_flow": tunnel.flows[-1] if tunnel else math.nan}
            for i, pipe in enumerate(penstocks):
                gate, relief = openings[i]
                q = pipe.flows[-1]
                runner = q * runner_share(gate, relief, deflectors[i](t_inputs))
                row[f"power_{i + 1}"] = self.turbine.power_pu(pipe.heads[-1], runner, gate,
                                                              speeds[i](t_inputs))
                row[f"flow_{i + 1}"] = runner
                row[f"penstock_flow_{i + 1}"] = q
                row[f"relief_flow_{i + 1}"] = q * relief / (gate + relief) if gate + relief \
                    > 0 else 0.0
                row[f"head_{i + 1}"] = pipe.heads[-1]
                for percent in (25, 50, 75):
                    x = percent / 100 * pipe.segments
                    j = min(int(x), pipe.segments - 1)
                    w = x - j
                    row[f"head_{i + 1}_at_{percent}"] = (1 - w) * pipe.heads[j] \
                        + w * pipe.heads[j + 1]
            rows.append(row)

        record(0.0, [(g(0.0), r(0.0)) for g, r in zip(gates, reliefs)], 0.0)
        for k in range(steps):
            t_inputs = k * self.dt  # inputs held over the step from here
            openings = [(g(t_inputs), r(t_inputs)) for g, r in zip(gates, reliefs)]
            new = [pipe.interior() for pipe in pipes]
            # junction (or reservoir) at the penstocks' upstream ends
            cms = [pipe.c_minus(1) for pipe in penstocks]
            inv_b = [1.0 / pipe.B for pipe in penstocks]
            if tunnel is None:
                junction = self.static_head
            else:
                cp, b_t = tunnel.c_plus(tunnel.segments - 1), tunnel.B
                drive = cp / b_t + sum(c * y for c, y in zip(cms, inv_b))
                admittance = 1.0 / b_t + sum(inv_b)
                if level is None:  # manifold: the tunnel carries the penstocks' flows
                    junction = drive / admittance
                else:  # surge chamber: a Q|Q| + b Q = c for the inflow Q
                    k_tank = self.dt / (2.0 * self.chamber_area)
                    c = drive - admittance * (level + k_tank * inflow)
                    a, b = admittance * self.orifice_loss, 1.0 + admittance * k_tank
                    new_inflow = 2.0 * c / (b + math.sqrt(b * b + 4.0 * a * abs(c)))
                    level = level + k_tank * (inflow + new_inflow)
                    inflow = new_inflow
                    junction = level + self.orifice_loss * inflow * abs(inflow)
                heads, flows = new[n_units]
                heads[0], flows[0] = self.static_head, \
                    (self.static_head - tunnel.c_minus(1)) / b_t
                heads[-1], flows[-1] = junction, (cp - junction) / b_t
            for i, pipe in enumerate(penstocks):
                heads, flows = new[i]
                heads[0], flows[0] = junction, (junction - cms[i]) * inv_b[i]
                # turbine: Q = K G' sqrt(H) with H = C+ - B Q, a quadratic in Q
                heads[-1], flows[-1] = self._turbine_node(pipe.c_plus(pipe.segments - 1),
                                                          pipe.B, sum(openings[i]))
            for pipe, (heads, flows) in zip(pipes, new):
                pipe.heads, pipe.flows = heads, flows
            record((k + 1) * self.dt, openings, t_inputs)
        return self._per_unit(rows)

    def _turbine_node(self, cp: float, B: float, opening: float):
        """Head and flow at a turbine: Q = K G' sqrt(H) with H = C+ - B Q, a quadratic."""
        c = (self.turbine.K * max(opening, 0.0)) ** 2
        q = 2.0 * c * cp / (c * B + math.sqrt((c * B) ** 2 + 4.0 * c * cp)) \
            if c > 0 and cp > 0 else 0.0
        return cp - B * q, q

    def _per_unit(self, rows):
        h, q = self.bases.h_base, self.bases.q_base
        out = {}
        for name in rows[0]:
            values = np.array([row[name] for row in rows])
            if name.startswith(("head", "junction", "tank_level")):
                values = values / h
            elif "flow" in name or "inflow" in name:
                values = values / q
            out[name] = values
        return out
