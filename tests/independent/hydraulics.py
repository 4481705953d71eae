"""The paper's lumped (inelastic) hydraulics written afresh in SI units, from the data sheet.

IEEE Working Group, "Hydraulic Turbine and Turbine Control Models for System Dynamic Studies",
IEEE Trans. Power Systems 7(1), 1992: Figs. 2, 5, 7-8 and eqs. 2-6, 14. Nothing here comes
from ``hydrofmu``: the data sheet (``hydrofmu/data/appendix_plant.toml``) is read as plain
TOML, and every quantity is in metres, m3/s and seconds until :meth:`LumpedPlant.simulate`
converts its results to the paper's per unit at the very end.

The plant: a reservoir (head ``static_head`` above the tailwater) feeds an optional tunnel,
which ends in an optional surge chamber (area, orifice loss) or a manifold, from which one or
several penstocks lead to turbines. Momentum of a rigid water column of length L, area A and
loss coefficient f [m/(m3/s)^2] (eq. 2 in SI)::

    (L / (g A)) dQ/dt = H_upstream - H_downstream - f Q |Q|

Surge chamber (Fig. 5): ``As dz/dt = Q_s``, ``H_j = z + f_o Q_s |Q_s|``, ``Q_s`` the flow into
the chamber (tunnel flow minus penstock flows). Without a chamber the tunnel flow is the sum of
the penstock flows (the manifold of Figs. 7-8) and the manifold head is solved from the linear
system of the momentum equations at each instant.

Turbine, in SI: ``Q = K G sqrt(H)`` with ``K = Q_r / (G_r sqrt(H_r))`` from the rated point
(eq. 4); power from head and flow above the no-load flow, normalised at the rated point
(eq. 6 stated physically): ``P = P_r H (Q - Q_nl) / (H_r (Q_r - Q_nl))`` [MW], then per unit of
the generator rating, minus the damping ``D G (w - 1)`` (eq. 5). The relief valve discharges
beside the gate at the same head (eq. 22: the turbine gets ``Q G / (G + RV)``); the jet deflector
lets ``min(1, DEF / G)`` of that reach the runner (eq. 23).
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

GRAVITY = 9.81  # m/s2, as the paper uses
DATA_SHEET = Path(__file__).resolve().parents[2] / "hydrofmu" / "data" / "appendix_plant.toml"


def read_data_sheet(path: Path = DATA_SHEET) -> dict[str, dict[str, float]]:
    """The data sheet's values by section and key, units dropped (they are SI as written)."""
    with open(path, "rb") as stream:
        table = tomllib.load(stream)
    return {section: {key: entry["value"] for key, entry in values.items()}
            for section, values in table.items() if isinstance(values, dict)}


@dataclass(frozen=True)
class Conduit:
    """One conduit in SI: length [m], area [m2], loss coefficient [m/(m3/s)^2], wave speed."""

    length: float
    area: float
    loss: float
    wave_speed: float = math.inf

    @property
    def inertance(self) -> float:
        """L / (g A) [s2/m2]: head difference per rate of change of flow."""
        return self.length / (GRAVITY * self.area)


@dataclass(frozen=True)
class Turbine:
    """The data sheet's turbine in SI."""

    rated_power: float  # MW
    rated_flow: float  # m3/s
    rated_head: float  # m
    rated_gate: float  # pu
    no_load_flow: float  # m3/s
    damping: float  # pu
    mva: float  # generator rating, the power base

    @property
    def K(self) -> float:
        """Discharge coefficient of the turbine law Q = K G sqrt(H) [m2.5/s], rated point."""
        return self.rated_flow / (self.rated_gate * math.sqrt(self.rated_head))

    def power_pu(self, head, runner_flow, gate, speed):
        """Mechanical power on the generator base: eq. 6 physically, and eq. 5's damping."""
        megawatts = (self.rated_power * head * (runner_flow - self.no_load_flow)
                     / (self.rated_head * (self.rated_flow - self.no_load_flow)))
        return megawatts / self.mva - self.damping * gate * (speed - 1.0)


def runner_share(gate, relief, deflector):
    """Fraction of the discharged flow that drives the runner (eqs. 22-23)."""
    if gate <= 0.0:
        return 0.0
    return gate / (gate + relief) * min(1.0, deflector / gate)


@dataclass(frozen=True)
class Bases:
    """The per-unit bases of sec. 2.1, from the data sheet."""

    h_base: float  # static head, lake - tail [m]
    q_base: float  # turbine flow at G = 1 and H = h_base [m3/s]


def appendix(sheet: dict | None = None):
    """The Appendix plant in SI: static head, tunnel, surge chamber, penstock, turbine, bases."""
    s = sheet or read_data_sheet()
    static_head = s["reservoir"]["lake_level"] - s["reservoir"]["tail_level"]
    t = s["turbine"]
    turbine = Turbine(t["rated_power"], t["rated_flow"], t["rated_head"], t["rated_gate"],
                      t["no_load_flow"], t["damping"], s["generator"]["rated_mva"])
    bases = Bases(static_head, turbine.K * math.sqrt(static_head))

    def conduit(name):
        c = s[name]
        return Conduit(c["length"], c["area"], c["loss_coefficient"], c["wave_speed"])

    chamber = (s["surge_chamber"]["area"], s["surge_chamber"]["orifice_loss_coefficient"])
    return static_head, conduit("tunnel"), chamber, conduit("penstock"), turbine, bases


def per_unit_constants(sheet: dict | None = None) -> dict[str, float]:
    """The paper's per-unit constants of the Appendix plant, computed here from the data sheet:
    Tw = L q_base / (g A h_base) (eq. 3), Te = L / a (eq. 11), f_pu = f q_base^2 / h_base,
    Cs = As h_base / q_base (eq. 14), At by eq. 6, q_nl = Q_nl / q_base."""
    static_head, tunnel, (chamber_area, orifice), penstock, turbine, b = appendix(sheet)
    h_r = turbine.rated_head / b.h_base
    q_r, q_nl = turbine.rated_flow / b.q_base, turbine.no_load_flow / b.q_base

    def tw(c: Conduit) -> float:
        return c.length * b.q_base / (GRAVITY * c.area * b.h_base)

    def f_pu(loss: float) -> float:
        return loss * b.q_base ** 2 / b.h_base

    return {"Tw_p": tw(penstock), "Te_p": penstock.length / penstock.wave_speed,
            "f_p": f_pu(penstock.loss), "Tw_t": tw(tunnel),
            "Te_t": tunnel.length / tunnel.wave_speed, "f_t": f_pu(tunnel.loss),
            "Cs": chamber_area * b.h_base / b.q_base, "f_o": f_pu(orifice),
            "At": (turbine.rated_power / turbine.mva) / (h_r * (q_r - q_nl)), "q_nl": q_nl,
            "D": turbine.damping, "gate_rated": turbine.rated_gate}


Schedule = Callable[[float], float]


@dataclass
class LumpedPlant:
    """Reservoir, optional tunnel, optional surge chamber, penstocks and turbines, in SI."""

    static_head: float
    penstocks: Sequence[Conduit]
    turbine: Turbine
    bases: Bases
    tunnel: Conduit | None = None
    chamber_area: float | None = None
    orifice_loss: float = 0.0
    closed_below: float = field(default=1e-9)
    """gate [pu] taken as shut: its penstock flow is then zero (the turbine law's limit)."""

    # -- the equations ------------------------------------------------------------------
    def _unpack(self, y):
        n = len(self.penstocks)
        k = 0
        q_tunnel = level = None
        if self.tunnel is not None:
            q_tunnel, k = y[0], 1
            if self.chamber_area is not None:
                level, k = y[1], 2
        return q_tunnel, level, np.asarray(y[k:k + n])

    def _turbine_heads(self, flows, openings):
        return np.array([(q / (self.turbine.K * g)) ** 2 if g > self.closed_below else 0.0
                         for q, g in zip(flows, openings)])

    def rates(self, y, openings):
        """dy/dt, and the junction head, at the discharge openings (gate + relief valve)."""
        q_tunnel, level, flows = self._unpack(y)
        open_ = np.array([g > self.closed_below for g in openings])
        drop = self._turbine_heads(flows, openings) + np.array(
            [c.loss * q * abs(q) for c, q in zip(self.penstocks, flows)])
        inertances = np.array([c.inertance for c in self.penstocks])
        if self.tunnel is None:  # Fig. 2: the penstock starts at the reservoir
            junction = self.static_head
            dflows = np.where(open_, (junction - drop) / inertances, 0.0)
            return list(dflows), junction
        tunnel_drop = self.tunnel.loss * q_tunnel * abs(q_tunnel)
        if self.chamber_area is not None:  # Fig. 5: the chamber fixes the junction head
            inflow = q_tunnel - flows.sum()
            junction = level + self.orifice_loss * inflow * abs(inflow)
            dq_tunnel = (self.static_head - junction - tunnel_drop) / self.tunnel.inertance
            dflows = np.where(open_, (junction - drop) / inertances, 0.0)
            return [dq_tunnel, inflow / self.chamber_area, *dflows], junction
        # Figs. 7-8: unknowns dq_i/dt (open units) and the manifold head h_m;
        #   I_i dq_i/dt - h_m = -drop_i          (each open penstock)
        #   I_t sum(dq_i/dt) + h_m = H0 - f_t Q|Q| (the tunnel carries the sum)
        units = [i for i in range(len(flows)) if open_[i]]
        size = len(units) + 1
        matrix, right = np.zeros((size, size)), np.zeros(size)
        for row, i in enumerate(units):
            matrix[row, row], matrix[row, -1], right[row] = inertances[i], -1.0, -drop[i]
        matrix[-1, :-1], matrix[-1, -1] = self.tunnel.inertance, 1.0
        right[-1] = self.static_head - tunnel_drop
        solution = np.linalg.solve(matrix, right)
        dflows = np.zeros(len(flows))
        dflows[units] = solution[:-1]
        return [dflows.sum(), *dflows], solution[-1]

    def steady_state(self, openings) -> np.ndarray:
        """The state at rest for the given openings (solved numerically, fsolve)."""
        n = len(self.penstocks)
        guess = np.array([self.turbine.K * g * math.sqrt(self.static_head) for g in openings])

        def residual(flows):
            y = self._state(flows, openings)
            return self.rates(y, openings)[0][-n:]

        flows = fsolve(residual, guess, xtol=1e-13)
        return self._state(flows, openings)

    def _state(self, flows, openings):
        if self.tunnel is None:
            return np.array(flows)
        total = float(np.sum(flows))
        if self.chamber_area is None:
            return np.array([total, *flows])
        level = self.static_head - self.tunnel.loss * total * abs(total)
        return np.array([total, level, *flows])

    # -- integration and per-unit results -----------------------------------------------
    def simulate(self, times, gates: Sequence[Schedule], breaks=(), speeds=None,
                 reliefs=None, deflectors=None, output_gates=None, rtol=1e-10, atol=1e-9,
                 method="DOP853"):
        """Integrate from rest at the initial openings and return per-unit results at
        ``times``. ``gates`` etc. are functions of time (one per unit); ``breaks`` are the
        times where they have kinks or jumps (the integration restarts there).

        The outputs at ``t`` use the inputs just before ``t`` (their left limits): a
        co-simulation master reports at ``t`` what the FMU computed over the step that ends
        there, with the inputs it was given at the step's start. ``output_gates`` (default
        ``gates``) are the gate values the outputs use, for a ramp that the integration
        follows smoothly but the master holds over each step."""
        n = len(self.penstocks)
        speeds = speeds or [lambda t: 1.0] * n
        reliefs = reliefs or [lambda t: 0.0] * n
        deflectors = deflectors or [lambda t: 1.0] * n

        def openings(t):
            return [max(g(t) + r(t), 0.0) for g, r in zip(gates, reliefs)]

        times = np.asarray(times, dtype=float)
        y = self.steady_state(openings(times[0]))
        edges = sorted({times[0], times[-1], *[b for b in breaks if times[0] < b < times[-1]]})
        states = np.zeros((len(times), len(y)))
        for start, stop in zip(edges[:-1], edges[1:]):
            middle = 0.5 * (start + stop)  # the side of a jump this piece belongs to
            shut = [o <= self.closed_below for o in openings(middle)]
            y = np.array(y, dtype=float)
            y[len(y) - n:][shut] = 0.0
            if self.tunnel is not None and self.chamber_area is None:
                y[0] = y[1:].sum()  # the tunnel carries the penstocks' flows

            def rhs(t, state):
                return self.rates(state, openings(t))[0]

            inside = (times >= start) & (times <= stop)
            t_eval = np.union1d(times[inside], [stop])
            solution = solve_ivp(rhs, (start, stop), y, method=method, rtol=rtol, atol=atol,
                                 t_eval=t_eval)
            if not solution.success:
                raise RuntimeError(solution.message)
            states[inside] = solution.y.T[np.isin(t_eval, times[inside])]
            y = solution.y[:, -1]
        def left(schedules):
            return [lambda t, f=f: f(t - 1e-9) for f in schedules]

        held, held_reliefs = left(output_gates or gates), left(reliefs)

        def held_openings(t):
            return [max(g(t) + r(t), 0.0) for g, r in zip(held, held_reliefs)]

        return self._per_unit(times, states, held, left(speeds), held_reliefs,
                              left(deflectors), held_openings)

    def _per_unit(self, times, states, gates, speeds, reliefs, deflectors, openings):
        b, n = self.bases, len(self.penstocks)
        out = {f"{name}_{i + 1}": np.zeros(len(times)) for i in range(n)
               for name in ("power", "flow", "head", "penstock_flow")}
        out.update(junction_head=np.zeros(len(times)), tunnel_flow=np.zeros(len(times)),
                   tank_level=np.zeros(len(times)), tank_inflow=np.zeros(len(times)))
        for k, (t, y) in enumerate(zip(times, states)):
            q_tunnel, level, flows = self._unpack(y)
            junction = self.rates(y, openings(t))[1]
            heads = self._turbine_heads(flows, openings(t))
            shut = np.array([o <= self.closed_below for o in openings(t)])
            heads[shut] = junction  # a shut gate: no flow, the junction's head at rest
            out["junction_head"][k] = junction / b.h_base
            if q_tunnel is not None:
                out["tunnel_flow"][k] = q_tunnel / b.q_base
            if level is not None:
                out["tank_level"][k] = level / b.h_base
                out["tank_inflow"][k] = (q_tunnel - flows.sum()) / b.q_base
            for i in range(n):
                gate = gates[i](t)
                runner = flows[i] * runner_share(gate, reliefs[i](t), deflectors[i](t))
                out[f"power_{i + 1}"][k] = self.turbine.power_pu(heads[i], runner, gate,
                                                                 speeds[i](t))
                out[f"flow_{i + 1}"][k] = runner / b.q_base
                out[f"head_{i + 1}"][k] = heads[i] / b.h_base
                out[f"penstock_flow_{i + 1}"][k] = flows[i] / b.q_base
        return out


def step(before: float, after: float, at: float) -> Schedule:
    """A gate step at ``at`` (the new value from ``at`` on)."""
    return lambda t: before if t < at - 1e-12 else after


def ramp(start: float, end: float, begin: float, duration: float) -> Schedule:
    """A gate ramp from ``start`` to ``end`` over ``duration`` s from ``begin``."""
    def gate(t):
        fraction = min(max((t - begin) / duration, 0.0), 1.0)
        return start + (end - start) * fraction
    return gate
