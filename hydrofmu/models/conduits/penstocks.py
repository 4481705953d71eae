"""Several penstocks and turbines supplied from one tunnel (the paper's Figs. 7-9, secs. 2.6-2.7).

A tunnel from the reservoir (head 1 pu) ends in a manifold from which N penstocks fan out, each
to its own turbine with its own gate, speed and power. N is structural: it fixes the number of
ports, so each N is its own model class (:func:`penstock_family`), ``N = 1`` to any number.

Per unit, every flow is in the flow base of one unit (all units alike), so the tunnel carries
``Q = sum q_i``. The defaults describe the Appendix plant scaled to N units: each penstock and
turbine is the Appendix one, and the tunnel is the Appendix tunnel with N times its area (its
water starting time and loss coefficient, in one unit's base, divided by N and N^2), so that
every unit sits at the Appendix operating point; N = 1 is the Appendix plant without its surge
tank.

**Fig. 8, inelastic.** ``Tw_t dQ/dt = 1 - h_m - f_t Q|Q|`` and
``Tw_i dq_i/dt = h_m - h_i - f_i q_i|q_i|``, ``h_i = (q_i / G_i)^2``. Eliminating the manifold
head gives ``M dq/dt = r`` with ``M_ii = Tw_t + Tw_i``, ``M_ij = Tw_t``; ``M^-1`` holds the self
and mutual starting times (:meth:`InelasticPenstocks.starting_times`). ``M = diag(Tw_i) +
Tw_t 1 1^T`` is solved in O(N) (Sherman-Morrison).

**Fig. 9, elastic.** Tunnel and penstocks each obey the travelling-wave relation of Fig. 4
(:mod:`hydrofmu.models.conduits.waves`), friction lumped at their lower ends. At each instant the
turbines follow from the penstocks' histories alone, and the manifold from continuity,
``Q_t = sum Q_u,i``; with the lumped tunnel friction the manifold equation is an orifice-type
quadratic, solved in closed form rather than by the iteration the paper suggests.

Turbines: upstream conduits only (impulse turbines, or reaction turbines with short draft
tubes). In Fig. 8, below ``G_quasi_steady`` a unit's penstock flow is solved as steady state at
the current manifold head (sec. 4.4), as in Fig. 5.
"""
from __future__ import annotations

import math
from dataclasses import make_dataclass
from functools import lru_cache

from ...params import Parameters, parameter
from ...plant import PerUnitPlant, appendix_per_unit, per_unit
from ..base import Model, Port, State
from ..limits import PENSTOCK_FLAGS, limit_flag, limit_flag_port
from ..ranges import (DAMPING, LOSS_COEFFICIENT, TURBINE_GAIN, WATER_STARTING_TIME,
                     WAVE_TRAVEL_TIME)
from ..schematic import Diagram, Equation, function, summing, transfer
from .travelling_wave import turbine_flow
from .turbine import GATE_CLOSED, MIN_QUASI_STEADY_GATE
from .waves import WaveLine, orifice_flow

_APPENDIX = appendix_per_unit()
MAX_UNITS = 8
"""The largest N with a model class (created at import, so FMU scripts import them by name)."""


def _unit_ports(n: int) -> tuple[tuple[Port, ...], tuple[Port, ...]]:
    inputs, outputs = [], []
    for i in range(1, n + 1):
        inputs += [Port(f"gate_{i}", "pu", f"gate opening of unit {i}", start=_APPENDIX.gate_rated),
                   Port(f"speed_{i}", "pu", f"rotor speed of unit {i}", start=1.0)]
        outputs += [Port(f"mech_power_{i}", "pu", f"mechanical power of unit {i}"),
                    Port(f"flow_{i}", "pu", f"turbine flow of unit {i}"),
                    Port(f"head_{i}", "pu", f"head at turbine {i}")]
    outputs += [Port("manifold_head", "pu", "head at the manifold"),
                Port("tunnel_flow", "pu", "tunnel flow (sum of the units' flows at rest)"),
                limit_flag_port(PENSTOCK_FLAGS)]
    return tuple(inputs), tuple(outputs)


def _plant_values(pu: PerUnitPlant, n: int, elastic: bool) -> dict[str, float]:
    """N units of a plant's penstock and turbine on its tunnel scaled to N (area x N)."""
    values = {"Tw_t": pu.tunnel.Tw / n, "f_t": pu.tunnel.f / n ** 2}
    if elastic:
        values["Te_t"] = pu.tunnel.Te
    for i in range(1, n + 1):
        values[f"Tw_{i}"], values[f"f_{i}"] = pu.penstock.Tw, pu.penstock.f
        if elastic:
            values[f"Te_{i}"] = pu.penstock.Te
    values.update(At=pu.At, q_nl=pu.q_nl, D=pu.D)
    return values


_DESCRIPTIONS = {
    "Tw_t": ("s", WATER_STARTING_TIME, "water starting time of the tunnel, in one unit's flow "
                                       "base"),
    "f_t": ("pu", LOSS_COEFFICIENT, "tunnel loss coefficient, loss = f_t Q|Q|"),
    "Te_t": ("s", WAVE_TRAVEL_TIME, "wave travel time of the tunnel"),
    "Tw": ("s", WATER_STARTING_TIME, "water starting time of penstock {i}"),
    "f": ("pu", LOSS_COEFFICIENT, "loss coefficient of penstock {i}"),
    "Te": ("s", WAVE_TRAVEL_TIME, "wave travel time of penstock {i}"),
    "At": ("pu", TURBINE_GAIN, "turbine gain of every unit (eq. 6)"),
    "q_nl": ("pu", {"ge": 0, "lt": 1}, "no-load flow of every unit"),
    "D": ("pu", DAMPING, "speed damping of every unit (eq. 5)"),
}
"""Each parameter's unit, valid range and meaning."""


def _parameters_class(n: int, elastic: bool) -> type[Parameters]:
    """The parameter dataclass for N units (fields generated, metadata as everywhere)."""
    fields = []
    for name, default in _plant_values(_APPENDIX, n, elastic).items():
        stem, _, unit_index = name.partition("_")
        key = stem if unit_index.isdigit() else name
        unit, bounds, text = _DESCRIPTIONS[key]
        fields.append((name, float, parameter(default, unit=unit, **bounds,
                                              description=text.format(i=unit_index))))
    if not elastic:  # an elastic penstock has no quasi-steady form
        fields.append(("G_quasi_steady", float, parameter(
            0.02, unit="pu", ge=MIN_QUASI_STEADY_GATE, lt=1,
            description="gate below which a penstock flow is solved as steady state")))
    kind = "Elastic" if elastic else "Inelastic"
    cls = make_dataclass(f"{kind}Penstocks{n}Parameters", fields, bases=(Parameters,),
                         frozen=True)
    cls.label = f"{kind.lower()} penstocks ({n} unit{'s' if n > 1 else ''})"
    cls.__module__ = __name__
    cls.from_plant = classmethod(
        lambda c, sheet: c(**_plant_values(per_unit(sheet), n, elastic)))
    return cls


class _Penstocks(Model):
    """What the inelastic and elastic several-penstock models share: N units' bookkeeping."""

    n_units: int
    limit_flags = PENSTOCK_FLAGS

    def __init__(self, params=None):
        super().__init__(params)
        p, n = self.p, self.n_units
        self._tw = [getattr(p, f"Tw_{i}") for i in range(1, n + 1)]
        self._f = [getattr(p, f"f_{i}") for i in range(1, n + 1)]

    def _gates(self, u):
        return u[0::2]

    def _steady_flows(self, u):
        """Steady flows: h_m = 1 - f_t Q^2 = q_i^2 (1/G_i^2 + f_i), solved for h_m."""
        p = self.p
        scales = [1.0 / math.sqrt(1.0 / max(g, GATE_CLOSED) ** 2 + f)
                  for g, f in zip(self._gates(u), self._f)]
        s = sum(scales)  # Q = s sqrt(h_m), so h_m (1 + f_t s^2) = 1
        h_m = 1.0 / (1.0 + p.f_t * s * s)
        return [c * math.sqrt(h_m) for c in scales], h_m

    def _unit_outputs(self, flows, heads, u):
        p = self.p
        out = []
        for q, h, gate, speed in zip(flows, heads, u[0::2], u[1::2]):
            out += [p.At * h * (q - p.q_nl) - p.D * gate * (speed - 1.0), q, h]
        return out

    @staticmethod
    def _unit_blocks(i: int, flow: str) -> tuple:
        """Each unit's power and the limit flag's inputs (the diagram's last blocks)."""
        return (function(f"At*h_{i}*(q_{i} - q_nl) - D*G_{i}*(w_{i} - 1)",
                         f"head_{i} {flow} gate_{i} speed_{i}", f"mech_power_{i}",
                         f"power {i} (eq. 5)"),)

    def _limit_flag(self, heads, u) -> float:
        """Any unit's negative head or gate outside [0, 1] (no tank in Figs. 7-9)."""
        flag = 0
        for h, g in zip(heads, u[0::2]):
            flag |= int(limit_flag(None, h, gate=g))
        return float(flag)


UNIT_EQUATIONS = (
    Equation("Pm_i = At*h_i*(q_i - q_nl) - D*G_i*(w_i - 1)", "eq. 5, each unit"),
    Equation("limit_flag = (4 if min(h_i) < 0 else 0) + (8 if min(G_i) < 0 or max(G_i) > 1 "
             "else 0)", "limits passed, any unit (not in the paper)"),
)
"""What every unit of Figs. 8 and 9 computes alike."""
UNIT_SYMBOLS = {"G_i": ("gate_i",), "w_i": ("speed_i",), "Pm_i": ("mech_power_i",),
                "h_i": ("head_i",), "h_m": ("manifold_head",), "Q": ("tunnel_flow",)}


def _flag_block(n: int) -> tuple:
    units = range(1, n + 1)
    inputs = " ".join([f"head_{i}" for i in units] + [f"gate_{i}" for i in units])
    return (function("", inputs, "limit_flag", "limit flag"),)


class InelasticPenstocks(_Penstocks):
    """Fig. 8: N inelastic penstocks from one inelastic tunnel."""

    figure = "Figs. 7-8, sec. 2.6"
    symbols = {**UNIT_SYMBOLS, "q_i": ("q_penstock_i", "flow_i")}
    terms = {"h_a_i": "head accelerating penstock i's water"}
    equations = (
        Equation("Q = sum(q_i)", "Fig. 8: continuity at the manifold"),
        Equation("Tw_t*der(Q) = 1 - h_m - f_t*Q*abs(Q)", "Fig. 8: tunnel (eq. 2)"),
        Equation("Tw_i*der(q_i) = h_m - h_i - f_i*q_i*abs(q_i)", "Fig. 8: penstock i (eq. 2)",
                 when="G_i >= G_quasi_steady"),
        Equation("h_i = (q_i/G_i)**2", "eq. 4", when="G_i >= G_quasi_steady"),
        Equation("q_i = max(G_i, 1e-6)*sqrt(max(h_m, 0)/(1 + f_i*G_i**2))",
                 "sec. 4.4: penstock i at steady state", when="G_i < G_quasi_steady"),
        Equation("h_i = h_m/(1 + f_i*max(G_i, 1e-6)**2)", "eq. 4 at steady state",
                 when="G_i < G_quasi_steady"),
        Equation("M_inverse_i_j = (1/Tw_i if i == j else 0) "
                 "- Tw_t/(Tw_i*Tw_j*(1 + Tw_t*sum(1/Tw_k)))",
                 "Fig. 8: self and mutual starting time terms, the inverse of M with "
                 "M_ii = Tw_t + Tw_i and M_ij = Tw_t"),
        *UNIT_EQUATIONS,
    )

    def __init_subclass__(cls, **kwargs):
        """Each N's class (:func:`penstock_family`) gets, as its own attributes, its C file, its
        direct feedthrough and its switches, one per unit."""
        super().__init_subclass__(**kwargs)
        units = range(1, cls.n_units + 1)
        gates = tuple(f"gate_{i}" for i in units)
        # Every gate moves the manifold head, and so a unit's head below G_quasi_steady (the
        # manifold head's share); above it the head is (q_i / G_i)^2.
        feedthrough = {}
        for i in units:
            feedthrough.update({f"mech_power_{i}": (*gates, f"speed_{i}"), f"flow_{i}": (),
                                f"head_{i}": gates})
        cls.feedthrough = {**feedthrough, "manifold_head": gates, "tunnel_flow": (),
                           "limit_flag": gates}
        cls.switches = tuple(f"gate_{i} at G_quasi_steady (below it penstock {i}'s flow is "
                             "solved as steady state)" for i in units)
        cls.native = "penstocks_inelastic"
        blocks = [summing(" ".join(f"+q_penstock_{i}" for i in units), "tunnel_flow",
                          caption="manifold continuity"),
                  function("1 - f_t*Q*abs(Q) - Tw_t*der(Q)", "tunnel_flow", "manifold_head",
                           "tunnel (eq. 2), solved with the penstocks")]
        for i in units:
            blocks += [
                function(f"h_m - h_{i} - f_{i}*q_{i}*abs(q_{i})",
                         f"manifold_head head_{i} q_penstock_{i}", f"h_a_{i}",
                         f"penstock {i} net head"),
                transfer(f"1/(Tw_{i}*s)", f"h_a_{i}", f"q_penstock_{i}",
                         f"penstock {i} (eq. 2); below G_quasi_steady: steady state"),
                function(f"(q_{i}/G_{i})**2", f"q_penstock_{i} gate_{i}", f"head_{i}",
                         f"turbine {i} (eq. 4)"),
                *cls._unit_blocks(i, f"q_penstock_{i}")]
        cls.diagram = Diagram((*blocks, *_flag_block(cls.n_units)),
                              outputs_from={f"flow_{i}": f"q_penstock_{i}" for i in units})

    def __init__(self, params=None):
        super().__init__(params)
        for i, row in enumerate(self.starting_times(), start=1):
            for j, value in enumerate(row, start=1):
                setattr(self, f"M_inverse_{i}_{j}", value)

    def restore_setpoints(self, values):
        """The starting times follow from the parameters; nothing to restore."""

    def initialize(self, u):
        flows, _ = self._steady_flows(u)
        return tuple(flows)

    def starting_times(self) -> list[list[float]]:
        """The self and mutual starting times: the inverse of M (Fig. 8) [1/s]."""
        n, tw_t = self.n_units, self.p.Tw_t
        y = 1.0 + tw_t * sum(1.0 / t for t in self._tw)
        return [[(1.0 / self._tw[i] if i == j else 0.0) - tw_t / (self._tw[i] * self._tw[j] * y)
                 for j in range(n)] for i in range(n)]

    def _accelerations(self, x, u):
        """dq/dt and the manifold head, from M dq/dt = r (Sherman-Morrison, O(N))."""
        p = self.p
        total = sum(x)
        base = 1.0 - p.f_t * total * abs(total)
        r = []
        for q, gate, f in zip(x, self._gates(u), self._f):
            g = max(gate, GATE_CLOSED)
            r.append(base - (q / g) ** 2 - f * q * abs(q))
        quasi = [gate < p.G_quasi_steady for gate in self._gates(u)]
        s = sum(ri / tw for ri, tw, qs in zip(r, self._tw, quasi) if not qs)
        y = 1.0 + p.Tw_t * sum(1.0 / tw for tw, qs in zip(self._tw, quasi) if not qs)
        total_rate = s / y
        rates = [0.0 if qs else (ri - p.Tw_t * total_rate) / tw
                 for ri, tw, qs in zip(r, self._tw, quasi)]
        return rates, base - p.Tw_t * total_rate

    def derivatives(self, x, u):
        return tuple(self._accelerations(x, u)[0])

    def event_indicators(self, x, u):
        return tuple(gate - self.p.G_quasi_steady for gate in self._gates(u))

    def limit(self, x, u):
        p = self.p
        if min(self._gates(u)) >= p.G_quasi_steady:
            return x
        _, h_m = self._accelerations(x, u)
        return tuple(max(g, GATE_CLOSED) * math.sqrt(max(h_m, 0.0) / (1.0 + f * g * g))
                     if g < p.G_quasi_steady else q
                     for q, g, f in zip(x, self._gates(u), self._f))

    def step_bound(self, x, u):
        # Each penstock's mode, -2 |q_i| / (G_i^2 Tw_i), follows the state (fast after a
        # sudden closure), and the tunnel's, -2 f_t |Q| / Tw_t (fast only for a short
        # tunnel); the fastest is resolved at half its time constant.
        tunnel = 2.0 * self.p.f_t * abs(sum(x)) / self.p.Tw_t
        rates = [(2.0 * abs(q) / (g * g) + 2.0 * f * abs(q)) / tw
                 for q, g, f, tw in zip(x, self._gates(u), self._f, self._tw)
                 if g >= self.p.G_quasi_steady]
        rate = max([tunnel, *rates])
        return min(0.1, 0.5 / rate) if rate > 0.0 else 0.1

    def output(self, x, u):
        rates, h_m = self._accelerations(x, u)
        heads = []
        for q, gate, f in zip(x, self._gates(u), self._f):
            g = max(gate, GATE_CLOSED)
            heads.append(h_m / (1.0 + f * g * g) if gate < self.p.G_quasi_steady else (q / g) ** 2)
        return (*self._unit_outputs(x, heads, u), h_m, sum(x), self._limit_flag(heads, u))


class ElasticPenstocks(_Penstocks):
    """Fig. 9: N elastic penstocks from one elastic tunnel (travelling waves in all)."""

    figure = "Fig. 9, sec. 2.7"
    has_ode = False
    symbols = {**UNIT_SYMBOLS, "q_i": ("q_i", "flow_i"), "h_i": ("h_i", "head_i"),
               "h_m": ("h_manifold", "manifold_head"), "Q": ("q_tunnel", "tunnel_flow")}
    terms = {"h_w_i": "head at penstock i's lower end before friction",
             "h_w_t": "head at the tunnel's lower end before friction",
             "Q_u_i": "flow into penstock i at the manifold"}
    equations = (
        Equation("Zo_i = Tw_i/Te_i", "eq. 10, penstock i"),
        Equation("K_d_i = 2*delay(h_m, Te_i) - delay(h_w_i, 2*Te_i) + Zo_i*delay(q_i, 2*Te_i)",
                 "eqs. 9-13 (Fig. 4), penstock i from the manifold"),
        Equation("h_w_i = K_d_i - Zo_i*q_i", "Fig. 4"),
        Equation("h_i = h_w_i - f_i*q_i**2", "Fig. 4: friction lumped at the turbine"),
        Equation("q_i = max(G_i, 1e-6)*sqrt(h_i)",
                 "eq. 4, solved with the two above in closed form", when="K_d_i > 0"),
        Equation("q_i = 0", "column separation", when="K_d_i <= 0"),
        Equation("Q_u_i = delay(q_i, Te_i) - delay(h_w_i, Te_i)/Zo_i + h_m/Zo_i",
                 "eqs. 9-13 at penstock i's upper end"),
        Equation("Zo_t = Tw_t/Te_t", "eq. 10, tunnel"),
        Equation("K_t = 2 - delay(h_w_t, 2*Te_t) + Zo_t*delay(Q, 2*Te_t)",
                 "eqs. 9-13, tunnel from the reservoir"),
        Equation("h_w_t = K_t - Zo_t*Q", "Fig. 9"),
        Equation("h_m = h_w_t - f_t*Q*abs(Q)", "Fig. 9: tunnel friction lumped at the manifold"),
        Equation("Q = sum(Q_u_i)", "Fig. 9: continuity at the manifold (solved with h_m in "
                 "closed form)"),
        *UNIT_EQUATIONS,
    )

    def __init_subclass__(cls, **kwargs):
        """Each N's class (:func:`penstock_family`) gets, as its own attributes, its C file (one
        for every N) and its direct feedthrough."""
        super().__init_subclass__(**kwargs)
        units = range(1, cls.n_units + 1)
        # The outputs come from the state, but for a unit's gate and speed in its power (the
        # damping term) and every gate in the flag.
        feedthrough = {}
        for i in units:
            feedthrough.update({f"mech_power_{i}": (f"gate_{i}", f"speed_{i}"), f"flow_{i}": (),
                                f"head_{i}": ()})
        cls.feedthrough = {**feedthrough, "manifold_head": (), "tunnel_flow": (),
                           "limit_flag": tuple(f"gate_{i}" for i in units)}
        cls.native = "penstocks_elastic"
        blocks = [function("2 - delay(h_w_t, 2*Te_t) + Zo_t*delay(Q, 2*Te_t)",
                           "h_w_t tunnel_flow", "K_t", "tunnel waves (eqs. 9-13)"),
                  function("K_t - Zo_t*Q - f_t*Q*abs(Q)", "K_t tunnel_flow", "manifold_head",
                           "tunnel end (Fig. 9)"),
                  summing(" ".join(f"+Q_u_{i}" for i in units), "tunnel_flow",
                          caption="manifold continuity"),
                  function("K_t - Zo_t*Q", "K_t tunnel_flow", "h_w_t", "tunnel wave head")]
        for i in units:
            blocks += [
                function(f"2*delay(h_m, Te_{i}) - delay(h_w_{i}, 2*Te_{i}) + "
                         f"Zo_{i}*delay(q_{i}, 2*Te_{i})",
                         f"manifold_head h_w_{i} q_{i}", f"K_d_{i}",
                         f"penstock {i} waves to the turbine"),
                function(f"max(G_{i}, 1e-6)*sqrt(K_d_{i} - Zo_{i}*q_{i} - f_{i}*q_{i}**2)",
                         f"K_d_{i} gate_{i}", f"q_{i}", f"gate {i} (eq. 4), solved for q"),
                function(f"K_d_{i} - Zo_{i}*q_{i}", f"K_d_{i} q_{i}", f"h_w_{i}",
                         f"wave head {i}"),
                function(f"h_w_{i} - f_{i}*q_{i}**2", f"h_w_{i} q_{i}", f"head_{i}",
                         f"friction {i}"),
                function(f"delay(q_{i}, Te_{i}) - delay(h_w_{i}, Te_{i})/Zo_{i} + h_m/Zo_{i}",
                         f"q_{i} h_w_{i} manifold_head", f"Q_u_{i}",
                         f"penstock {i} waves to the manifold"),
                *cls._unit_blocks(i, f"q_{i}")]
        cls.diagram = Diagram((*blocks, *_flag_block(cls.n_units)),
                              outputs_from={f"flow_{i}": f"q_{i}" for i in units})

    def __init__(self, params=None):
        super().__init__(params)
        p, n = self.p, self.n_units
        self._te = [getattr(p, f"Te_{i}") for i in range(1, n + 1)]
        self._zo = [tw / te for tw, te in zip(self._tw, self._te)]
        self._zo_t = p.Tw_t / p.Te_t
        self._max_step = min(self._te + [p.Te_t]) / 10.0

    def initialize(self, u):
        flows, h_m = self._steady_flows(u)
        tunnel = WaveLine(self.p.Te_t, self._zo_t)
        tunnel.fill_steady(1.0, 1.0, sum(flows))  # frictionless: head 1 along the tunnel
        lines = []
        for q, te, zo in zip(flows, self._te, self._zo):
            line = WaveLine(te, zo)
            line.fill_steady(h_m, h_m, q)
            lines.append(line)
        heads = [h_m - f * q * q for q, f in zip(flows, self._f)]
        return (*flows, *heads, h_m, sum(flows), tunnel, lines, tuple(self._gates(u)))

    def derivatives(self, x, u):
        raise NotImplementedError("the elastic penstocks are a delay-algebraic system; "
                                  "use advance()")

    def _solve(self, t, tunnel, lines, gates):
        """Turbine flows and heads, manifold head and tunnel flow at time t (closed form)."""
        p = self.p
        flows, waves = [], []
        for line, gate, f in zip(lines, gates, self._f):
            known = line.downstream_known(t)
            q = turbine_flow(known, line.Zo, f, max(gate, GATE_CLOSED))
            flows.append(q)
            waves.append(known - line.Zo * q)
        # Manifold: Q_t = sum(K_u,i) + h_m Y and h_m = K_t - Zo_t Q_t - f_t Q_t|Q_t|.
        y = sum(1.0 / zo for zo in self._zo)
        known_t = tunnel.downstream_known(t)
        drive = sum(line.upstream_known(t) for line in lines) + y * known_t
        scale = 1.0 + y * self._zo_t
        q_t = orifice_flow(drive / scale, y * p.f_t / scale)
        wave_t = known_t - self._zo_t * q_t
        h_m = wave_t - p.f_t * q_t * abs(q_t)
        return flows, waves, h_m, q_t, wave_t

    def advance(self, x, u, h):
        n = self.n_units
        tunnel, lines, last_gates = x[2 * n + 2], x[2 * n + 3], x[2 * n + 4]
        gates = tuple(self._gates(u))
        t = tunnel.now
        steps = max(1, math.ceil(h / self._max_step - 1e-9))
        times = [t + h * k / steps for k in range(1, steps + 1)]
        if gates != last_gates:
            times.insert(0, t)  # sharp fronts: the right limit at the jump
        for tk in times:
            flows, waves, h_m, q_t, wave_t = self._solve(tk, tunnel, lines, gates)
            tunnel.record(tk, 1.0, wave_t, q_t)
            for line, q, w in zip(lines, flows, waves):
                line.record(tk, h_m, w, q)
        heads = [w - f * q * q for q, w, f in zip(flows, waves, self._f)]
        return (*flows, *heads, h_m, q_t, tunnel, lines, gates)

    def output(self, x, u):
        n = self.n_units
        flows, heads = x[:n], x[n:2 * n]
        return (*self._unit_outputs(flows, heads, u), x[2 * n], x[2 * n + 1],
                self._limit_flag(heads, u))

    def state_to_list(self, x):
        n = self.n_units
        values = [*x[:2 * n + 2], *x[2 * n + 4], *x[2 * n + 2].to_list()]
        for line in x[2 * n + 3]:
            values += line.to_list()
        return values

    def state_from_list(self, values):
        n = self.n_units
        head, gates = list(values[:2 * n + 2]), tuple(values[2 * n + 2:3 * n + 2])
        rest = list(values[3 * n + 2:])
        lines = []
        for te, zo in [(self.p.Te_t, self._zo_t), *zip(self._te, self._zo)]:
            size = 1 + 4 * int(rest[0])
            lines.append(WaveLine.from_list(te, zo, rest[:size]))
            rest = rest[size:]
        return (*head, lines[0], lines[1:], gates)


@lru_cache(maxsize=None)
def penstock_family(n: int, elastic: bool) -> type[Model]:
    """The model class for ``n`` units (one class per N: N fixes the ports)."""
    if not 1 <= n <= MAX_UNITS:
        raise ValueError(f"number of units {n} must be between 1 and {MAX_UNITS}")
    base = ElasticPenstocks if elastic else InelasticPenstocks
    inputs, outputs = _unit_ports(n)
    if elastic:
        states = tuple([State(f"q_{i}", "pu", f"flow through turbine {i}")
                        for i in range(1, n + 1)]
                       + [State(f"h_{i}", "pu", f"head at turbine {i}") for i in range(1, n + 1)]
                       + [State("h_manifold", "pu", "manifold head"),
                          State("q_tunnel", "pu", "tunnel flow at the manifold")])
        setpoints = ()
    else:
        states = tuple(State(f"q_penstock_{i}", "pu", f"flow in penstock {i}")
                       for i in range(1, n + 1))
        setpoints = tuple(State(f"M_inverse_{i}_{j}", "1/s",
                                f"{'self' if i == j else 'mutual'} starting time term "
                                f"({i}, {j}) of Fig. 8: the inverse of M")
                          for i in range(1, n + 1) for j in range(1, n + 1))
    name = f"{'Elastic' if elastic else 'Inelastic'}Penstocks{n}"
    cls = type(name, (base,), {"n_units": n, "Parameters": _parameters_class(n, elastic),
                               "inputs": inputs, "outputs": outputs, "states": states,
                               "setpoints": setpoints,
                               "__module__": __name__,
                               "__doc__": f"{base.__doc__} N = {n}."})
    globals()[name] = cls  # importable by name: the generated FMU script imports it
    globals()[cls.Parameters.__name__] = cls.Parameters
    return cls


for _n in range(1, MAX_UNITS + 1):
    for _elastic in (False, True):
        penstock_family(_n, _elastic)
