"""Method of characteristics: tunnel, surge chamber, penstock and turbine (sec. 4.4, Fig. 23).

Each conduit is a space-time lattice of ``N`` segments (Streeter and Wylie, ref. 9). Along the
characteristics ``dx/dt = +-a`` continuity and momentum become, per unit, with ``B = Zo`` (the
surge impedance, ``a q_base / (g A h_base)``) and ``R = f / N`` (the conduit's loss spread over
its segments)::

    C+:  H_P = H_A - B (Q_P - Q_A) - R Q_A |Q_A|     (A: the node upstream, one step before)
    C-:  H_P = H_B + B (Q_P - Q_B) + R Q_B |Q_B|     (B: the node downstream, one step before)

so an interior node is ``Q_P = (C_P - C_M) / 2B``, ``H_P = (C_P + C_M) / 2``, all nodes at once
(numpy, no loop over segments). Boundaries, each solved in closed form:

* reservoir (tunnel inlet): ``H = 1``;
* surge chamber between tunnel and penstock: the tank level ``Cs dh_s/dt = q_s`` (trapezoidal
  over the step), orifice ``H_j = h_s + f_o q_s |q_s|``, ``q_s = Q_tunnel - Q_penstock``; the
  chamber is a lumped boundary, as the Appendix gives its area and orifice only;
* turbine: needle (gate G) and relief valve (RV) discharge the penstock flow,
  ``Q = (G + RV) sqrt(H)``; the turbine gets ``Q G / (G + RV)`` (eq. 22), of which the jet
  deflector lets ``min(1, DEF / G)`` reach the runner (eq. 23);
  ``Pm = At H (q_runner - q_nl) - D G dw``.

One time step serves all conduits, ``dt = Te / N`` of the conduit with the shortest travel time
at the requested segments; every other conduit gets the nearest whole number of segments (at
least as many), and its wave speed is adjusted to fit, keeping its water starting time (its
inertia): the paper adjusts lengths for the same reason, the wave speed being the uncertain
quantity. The lattice sizes and the adjusted travel times are reported as calculated
parameters. Horizontal conduits are assumed (sec. 4.4).

A communication step need not be a multiple of ``dt``: the lattice advances by whole steps up to
the communication point, and the outputs there interpolate linearly between the last lattice
state and the next one computed with the inputs held. Turbine: impulse (Pelton) type, or a
reaction turbine with a short draft tube (no downstream conduit).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...params import ParameterError, parameter
from ...plant import PlantDataSheet, appendix_per_unit, per_unit
from ..base import Model, Port, State
from ..ranges import WAVE_TRAVEL_TIME
from ..limits import CONDUIT_FLAGS, LIMIT_FLAG_PORT, limit_flag
from ..schematic import Diagram, Equation, component, function
from .surge_tank import SurgeChamberPlantParameters, surge_chamber_values
from .travelling_wave import turbine_flow
from .turbine import (DEVICE_INPUTS, GATE_CLOSED, TURBINE_INPUTS, TURBINE_OUTPUTS,
                      runner_flow)
from .waves import orifice_flow

STATIONS = (0.25, 0.5, 0.75)
"""Positions along the penstock (fraction of its length from the surge chamber) whose heads
are outputs."""


def _between(heads, node: int, fraction: float) -> float:
    """The head ``fraction`` of a segment beyond lattice node ``node``, linearly."""
    if fraction == 0.0:
        return float(heads[node])
    return float(heads[node] + fraction * (heads[node + 1] - heads[node]))


@dataclass(frozen=True)
class CharacteristicsParameters(SurgeChamberPlantParameters):
    """Fig. 23 plant; defaults: the Appendix plant (tunnel, surge chamber, penstock)."""

    label = "method of characteristics"
    Te_t: float = parameter(appendix_per_unit().tunnel.Te, unit="s", **WAVE_TRAVEL_TIME,
                            description="wave travel time of the tunnel")
    Te_p: float = parameter(appendix_per_unit().penstock.Te, unit="s", **WAVE_TRAVEL_TIME,
                            description="wave travel time of the penstock")
    segments: float = parameter(10.0, unit="1", ge=10, le=10000,
                                description="segments of the conduit with the shortest travel "
                                            "time (sec. 4.4: at least ten)")

    @classmethod
    def from_plant(cls, sheet: PlantDataSheet, segments: int = 10
                   ) -> "CharacteristicsParameters":
        """The Fig. 23 parameters of a plant (it needs a tunnel and a surge chamber)."""
        pu = per_unit(sheet)
        return cls(**surge_chamber_values(pu), Te_t=pu.tunnel.Te, Te_p=pu.penstock.Te,
                   segments=float(segments))

    def check_consistency(self) -> None:
        if self.segments != int(self.segments):
            self.fail(f"segments = {self.segments} must be a whole number")
        lattice = Lattice.of(self)
        work = (lattice.n_tunnel + lattice.n_penstock) / lattice.dt
        if work > MAX_LATTICE_WORK:
            self.fail(f"the lattice would update {lattice.n_tunnel} tunnel and "
                      f"{lattice.n_penstock} penstock segments every {lattice.dt:.3g} s, "
                      f"{work:.3g} segment updates per simulated second (segments = "
                      f"{self.segments:g} for the conduit of shorter travel time, Te_t = "
                      f"{self.Te_t!r} s, Te_p = {self.Te_p!r} s); at most {MAX_LATTICE_WORK:.3g}: "
                      "fewer segments, or travel times closer to each other")
        for name, Tw, f, n in (("tunnel", self.Tw_t, self.f_t, lattice.n_tunnel),
                               ("penstock", self.Tw_p, self.f_p, lattice.n_penstock)):
            impedance, friction = Tw / (n * lattice.dt), f / n
            if friction > 0.5 * impedance:
                self.fail(f"the {name} lattice is unstable: the friction of one of its {n} "
                          f"segments, {friction:.3g} pu, exceeds half its surge impedance "
                          f"Tw / Te = {impedance:.3g} pu (b - r |q| in the characteristics "
                          "must stay positive for flows up to 2 pu): more segments, or a "
                          "water starting time consistent with the travel time")


MAX_LATTICE_WORK = 2e7
"""Segment updates per simulated second, (segments of both lattices) / (lattice time step):
every segment is updated at every lattice step of Te / segments. The Appendix plant at the
default 10 segments needs 2,000, at 1,000 segments 2e7; beyond, a simulated second costs
seconds and the memory grows without use."""


@dataclass(frozen=True)
class Lattice:
    """The common time step and each conduit's segments and lattice travel time."""

    dt: float
    n_tunnel: int
    n_penstock: int

    @classmethod
    def of(cls, p: CharacteristicsParameters) -> "Lattice":
        n = int(p.segments)
        dt = min(p.Te_t, p.Te_p) / n
        return cls(dt=dt, n_tunnel=max(n, round(p.Te_t / dt)),
                   n_penstock=max(n, round(p.Te_p / dt)))


class Characteristics(Model):
    """Fig. 23: tunnel and penstock lattices, surge chamber, turbine with relief valve and
    jet deflector."""

    Parameters = CharacteristicsParameters
    figure = "sec. 4.4, Fig. 23, eqs. 22-23"
    has_ode = False
    inputs = TURBINE_INPUTS + DEVICE_INPUTS
    outputs = TURBINE_OUTPUTS + (
        Port("tank_level", "pu", "surge chamber level"),
        Port("tunnel_flow", "pu", "tunnel flow at the surge chamber"),
        Port("tank_inflow", "pu", "flow into the surge chamber"),
        Port("penstock_flow", "pu", "penstock flow at the turbine (gate and relief valve)"),
        Port("relief_flow", "pu", "flow through the relief valve"),
        *(Port(f"head_penstock_{round(100 * s)}", "pu",
               f"head in the penstock at {round(100 * s)} % of its length") for s in STATIONS),
        LIMIT_FLAG_PORT,
    )
    limit_flags = CONDUIT_FLAGS
    states = (State("h_surge", "pu", "surge chamber level"),
              State("q_surge", "pu", "flow into the surge chamber"))
    setpoints = (
        State("time_step", "s", "lattice time step"),
        State("tunnel_segments", "1", "segments of the tunnel lattice"),
        State("penstock_segments", "1", "segments of the penstock lattice"),
        State("tunnel_Te_lattice", "s", "tunnel travel time on the lattice (wave speed "
                                        "adjusted)"),
        State("penstock_Te_lattice", "s", "penstock travel time on the lattice (wave speed "
                                          "adjusted)"),
    )
    feedthrough = {"mech_power": ("gate", "speed", "relief_valve", "deflector"),
                   "flow": ("gate", "relief_valve", "deflector"),
                   "head": (), "tank_level": (), "tunnel_flow": (), "tank_inflow": (),
                   "penstock_flow": (), "relief_flow": ("gate", "relief_valve"),
                   **{f"head_penstock_{round(100 * s)}": () for s in STATIONS},
                   "limit_flag": ("gate",)}
    native = "turbine_characteristics"
    symbols = {"G": ("gate",), "w": ("speed",), "RV": ("relief_valve",), "DEF": ("deflector",),
               "h_s": ("h_surge", "tank_level"), "q_s": ("q_surge", "tank_inflow"),
               "Q": ("penstock_flow",), "H": ("head",), "q_r": ("flow",),
               "q_RV": ("relief_flow",), "Pm": ("mech_power",), "dt": ("time_step",),
               "N_t": ("tunnel_segments",), "N_p": ("penstock_segments",),
               "Te_t_lattice": ("tunnel_Te_lattice",), "Te_p_lattice": ("penstock_Te_lattice",)}
    terms = {"H_A": "head at the lattice node upstream, one step before",
             "Q_A": "flow at the lattice node upstream, one step before",
             "H_B": "head at the lattice node downstream, one step before",
             "Q_B": "flow at the lattice node downstream, one step before",
             "H_P": "head at a lattice node", "Q_P": "flow at a lattice node",
             "B": "surge impedance on the lattice: B_t in the tunnel, B_p in the penstock",
             "R": "loss per segment: R_t in the tunnel, R_p in the penstock",
             "C_P_t": "C_P of the tunnel's last segment (at the surge chamber)",
             "C_M_p": "C_M of the penstock's first segment (at the surge chamber)",
             "C_P_p": "C_P of the penstock's last segment (at the turbine)",
             "C_M_t": "C_M of the tunnel's first segment (at the reservoir)",
             "Q_t_0": "tunnel flow at the reservoir",
             "reservoir_head": "head at the tunnel inlet, 1 pu",
             "penstock_inflow": "flow into the penstock at the surge chamber"}
    equations = (
        Equation("dt = min(Te_t, Te_p)/segments", "sec. 4.4: one time step for both lattices"),
        Equation("N_t = max(segments, round(Te_t/dt))", "sec. 4.4"),
        Equation("N_p = max(segments, round(Te_p/dt))", "sec. 4.4"),
        Equation("Te_t_lattice = N_t*dt", "wave speed adjusted to the lattice"),
        Equation("Te_p_lattice = N_p*dt", "wave speed adjusted to the lattice"),
        Equation("B_t = Tw_t/Te_t_lattice", "eq. 10: Zo, the water starting time kept"),
        Equation("B_p = Tw_p/Te_p_lattice", "eq. 10"),
        Equation("R_t = f_t/N_t", "loss spread over the segments"),
        Equation("R_p = f_p/N_p", "loss spread over the segments"),
        Equation("C_P = H_A + Q_A*(B - R*abs(Q_A))", "C+ characteristic (ref. 9)"),
        Equation("C_M = H_B - Q_B*(B - R*abs(Q_B))", "C- characteristic (ref. 9)"),
        Equation("H_P = (C_P + C_M)/2", "interior node"),
        Equation("Q_P = (C_P - C_M)/(2*B)", "interior node"),
        Equation("Q_t_0 = (1 - C_M_t)/B_t", "reservoir: H = 1 at the tunnel inlet"),
        Equation("Cs*der(h_s) = q_s", "eq. 14, trapezoidal over dt"),
        Equation("h_j = h_s + f_o*q_s*abs(q_s)", "orifice of the surge chamber"),
        Equation("q_s = (C_P_t - h_j)/B_t - (h_j - C_M_p)/B_p",
                 "continuity: tunnel flow in, penstock flow out"),
        Equation("Q = max(G + RV, 1e-6)*sqrt(H)", "eq. 22: needle and relief valve"),
        Equation("H = C_P_p - B_p*Q", "C+ at the turbine (solved with Q in closed form)"),
        Equation("q_r = Q*G/(G + RV)*min(1, DEF/G)", "eqs. 22-23", when="G > 1e-6"),
        Equation("q_r = 0", "gate closed", when="G <= 1e-6"),
        Equation("q_RV = Q*RV/(G + RV)", "eq. 22: relief valve's share"),
        Equation("Pm = At*H*(q_r - q_nl) - D*G*(w - 1)", "eq. 5"),
        Equation("limit_flag = (1 if h_s < tank_bottom else 2 if h_s > tank_top else 0) + "
                 "(4 if min(H, H_P) < 0 else 0) + (8 if G < 0 or G > 1 else 0)",
                 "limits passed, anywhere in the penstock (not in the paper)"),
    )
    diagram = Diagram((
        component("reservoir", "", "reservoir_head", "H = 1"),
        component("tunnel lattice (C+, C-)", "reservoir_head h_j", "tunnel_flow",
                  "C_P = H_A + Q_A*(B_t - R_t*abs(Q_A)); C_M = H_B - Q_B*(B_t - R_t*abs(Q_B))"),
        component("surge chamber and orifice", "tunnel_flow penstock_inflow",
                  "h_j tank_level tank_inflow", "Cs*der(h_s) = q_s; h_j = h_s + f_o*q_s*abs(q_s)"),
        component("penstock lattice (C+, C-)", "h_j head penstock_flow",
                  "penstock_inflow C_P_p head_penstock_25 head_penstock_50 head_penstock_75",
                  "C_P = H_A + Q_A*(B_p - R_p*abs(Q_A)); C_M = H_B - Q_B*(B_p - R_p*abs(Q_B))"),
        function("C_P_p - B_p*Q", "C_P_p penstock_flow", "head", "C+ at the turbine"),
        function("max(G + RV, 1e-6)*sqrt(H)", "head gate relief_valve", "penstock_flow",
                 "needle and relief valve (eq. 22)"),
        function("Q*G/(G + RV)*min(1, DEF/G)", "penstock_flow gate relief_valve deflector",
                 "flow", "runner flow (eqs. 22-23)"),
        function("Q*RV/(G + RV)", "penstock_flow gate relief_valve", "relief_flow",
                 "relief valve flow (eq. 22)"),
        function("At*H*(q_r - q_nl) - D*G*(w - 1)", "head flow gate speed", "mech_power",
                 "power (eq. 5)"),
        function("", "tank_level head gate", "limit_flag", "limit flag"),
    ))
    native_constants = {**{f"HF_STATION_{round(100 * s)}": s for s in STATIONS},
                        "HF_MAX_LATTICE_WORK": MAX_LATTICE_WORK}

    def __init__(self, params=None):
        super().__init__(params)
        p = self.p
        self.lattice = Lattice.of(p)
        lat = self.lattice
        self.time_step = lat.dt
        self.tunnel_segments, self.penstock_segments = float(lat.n_tunnel), float(lat.n_penstock)
        self.tunnel_Te_lattice = lat.n_tunnel * lat.dt
        self.penstock_Te_lattice = lat.n_penstock * lat.dt
        # B = Zo on the lattice (travel time adjusted, inertia Tw kept); R per segment.
        self._b_t = p.Tw_t / self.tunnel_Te_lattice
        self._b_p = p.Tw_p / self.penstock_Te_lattice
        self._r_t, self._r_p = p.f_t / lat.n_tunnel, p.f_p / lat.n_penstock
        # Each station between two lattice nodes: the node below and the fraction to the next
        # (the head between nodes is interpolated linearly).
        self._stations = [(int(s * lat.n_penstock), s * lat.n_penstock - int(s * lat.n_penstock))
                          for s in STATIONS]
        self._conduit_step = None  # (lattice, its conduits' step, C+ at the turbine)

    def restore_setpoints(self, values):
        """The lattice follows from the parameters; nothing to restore."""

    # ------------------------------------------------------------------ the lattice
    def initialize(self, u):
        p, lat = self.p, self.lattice
        gate, _, relief, _ = u
        open_area = max(gate + relief, GATE_CLOSED)
        q0 = 1.0 / math.sqrt(1.0 / open_area ** 2 + p.f_t + p.f_p)
        h_s = 1.0 - p.f_t * q0 * q0
        h_t = 1.0 - p.f_t * q0 * q0 * np.arange(lat.n_tunnel + 1) / lat.n_tunnel
        h_p = h_s - p.f_p * q0 * q0 * np.arange(lat.n_penstock + 1) / lat.n_penstock
        q_t = np.full(lat.n_tunnel + 1, q0)
        q_p = np.full(lat.n_penstock + 1, q0)
        lattice = (h_t, q_t, h_p, q_p, h_s, 0.0)
        return self._state(lattice, lattice, 0.0)

    def _state(self, committed, view, lag):
        """x: named states from the (interpolated) view, then the committed lattice and lag."""
        return (view[4], view[5], committed, view, lag)

    def _conduits(self, lattice):
        """One lattice time step of the tunnel, the surge chamber and the penstock up to the
        turbine: everything but the turbine node, which alone depends on the inputs. Returns
        the new lattice (turbine node not set yet) and the penstock's C+ at the turbine."""
        h_t, q_t, h_p, q_p, h_s, q_s = lattice
        p, dt = self.p, self.lattice.dt
        b_t, b_p, r_t, r_p = self._b_t, self._b_p, self._r_t, self._r_p
        # C+ from the node upstream, C- from the node downstream, one step before.
        cp_t = h_t[:-1] + q_t[:-1] * (b_t - r_t * np.abs(q_t[:-1]))
        cm_t = h_t[1:] - q_t[1:] * (b_t - r_t * np.abs(q_t[1:]))
        cp_p = h_p[:-1] + q_p[:-1] * (b_p - r_p * np.abs(q_p[:-1]))
        cm_p = h_p[1:] - q_p[1:] * (b_p - r_p * np.abs(q_p[1:]))
        new_h_t, new_q_t = np.empty_like(h_t), np.empty_like(q_t)
        new_h_p, new_q_p = np.empty_like(h_p), np.empty_like(q_p)
        new_h_t[1:-1] = 0.5 * (cp_t[:-1] + cm_t[1:])
        new_q_t[1:-1] = (cp_t[:-1] - cm_t[1:]) / (2.0 * b_t)
        new_h_p[1:-1] = 0.5 * (cp_p[:-1] + cm_p[1:])
        new_q_p[1:-1] = (cp_p[:-1] - cm_p[1:]) / (2.0 * b_p)
        # Reservoir: H = 1 against C- of the tunnel's first segment.
        new_h_t[0] = 1.0
        new_q_t[0] = (1.0 - cm_t[0]) / b_t
        # Surge chamber: C+ of the tunnel, C- of the penstock, orifice and tank (trapezoidal).
        cp, cm = float(cp_t[-1]), float(cm_p[0])
        y = 1.0 / b_t + 1.0 / b_p
        k = dt / (2.0 * p.Cs)
        drive = cp / b_t + cm / b_p - y * (h_s + k * q_s)
        new_q_s = orifice_flow(drive / (1.0 + y * k), y * p.f_o / (1.0 + y * k))
        new_h_s = h_s + k * (q_s + new_q_s)
        h_j = new_h_s + p.f_o * new_q_s * abs(new_q_s)
        new_h_t[-1], new_q_t[-1] = h_j, (cp - h_j) / b_t
        new_h_p[0], new_q_p[0] = h_j, (h_j - cm) / b_p
        return (new_h_t, new_q_t, new_h_p, new_q_p, new_h_s, new_q_s), float(cp_p[-1])

    def _step(self, lattice, u):
        """One lattice time step with the inputs ``u``.

        The conduits' part of the step from a lattice is computed once (it does not depend
        on the inputs) and kept while that lattice is the last committed one: the look-ahead
        step that the outputs interpolate towards, taken at every communication point that
        falls between lattice steps, and the step finally committed from the same lattice
        differ only at the turbine node.
        """
        if self._conduit_step is None or self._conduit_step[0] is not lattice:
            self._conduit_step = (lattice, *self._conduits(lattice))
        _, (h_t, q_t, h_p, q_p, h_s, q_s), cp = self._conduit_step
        gate, _, relief, _ = u
        # Turbine: needle and relief valve discharge Q = (G + RV) sqrt(H) against C+.
        b_p = self._b_p
        q = turbine_flow(cp, b_p, 0.0, max(gate + relief, GATE_CLOSED))
        h_p, q_p = h_p.copy(), q_p.copy()
        h_p[-1], q_p[-1] = cp - b_p * q, q
        return (h_t, q_t, h_p, q_p, h_s, q_s)

    def advance(self, x, u, h):
        committed, lag = x[2], x[4] + h
        dt = self.lattice.dt
        while lag >= dt * (1.0 - 1e-9):
            committed = self._step(committed, u)
            lag -= dt
        if lag <= dt * 1e-9:
            return self._state(committed, committed, 0.0)
        ahead = self._step(committed, u)
        w = lag / dt
        view = tuple(a + w * (b - a) for a, b in zip(committed, ahead))
        return self._state(committed, view, lag)

    def derivatives(self, x, u):
        raise NotImplementedError("the method of characteristics advances a lattice; "
                                  "use advance()")

    def output(self, x, u):
        h_t, q_t, h_p, q_p, h_s, q_s = x[3]
        gate, speed, relief, deflector = u
        p = self.p
        head, q_pen = float(h_p[-1]), float(q_p[-1])
        runner = runner_flow(q_pen, gate, relief, deflector)
        through_gate = q_pen * gate / (gate + relief) if gate + relief > GATE_CLOSED else 0.0
        power = p.At * head * (runner - p.q_nl) - p.D * gate * (speed - 1.0)
        lowest = min(head, float(h_p.min()))  # column separation anywhere in the penstock
        return (power, runner, head, h_s, float(q_t[-1]), q_s, q_pen, q_pen - through_gate,
                *(_between(h_p, i, w) for i, w in self._stations),
                limit_flag(h_s, lowest, p.tank_bottom, p.tank_top, gate))

    # ------------------------------------------------------------------ FMU state
    def state_to_list(self, x):
        values = [x[4]]
        for lattice in (x[2], x[3]):
            h_t, q_t, h_p, q_p, h_s, q_s = lattice
            values += [*h_t.tolist(), *q_t.tolist(), *h_p.tolist(), *q_p.tolist(), h_s, q_s]
        return values

    def state_from_list(self, values):
        lat = self.lattice
        nt, np_ = lat.n_tunnel + 1, lat.n_penstock + 1
        size = 2 * nt + 2 * np_ + 2
        if len(values) != 1 + 2 * size:
            raise ParameterError(f"{self.p.label}: saved state has {len(values)} values, "
                                 f"expected {1 + 2 * size} for this lattice")
        lattices = []
        for start in (1, 1 + size):
            v = np.asarray(values[start:start + size], dtype=float)
            lattices.append((v[:nt].copy(), v[nt:2 * nt].copy(), v[2 * nt:2 * nt + np_].copy(),
                             v[2 * nt + np_:2 * nt + 2 * np_].copy(), float(v[-2]),
                             float(v[-1])))
        return self._state(lattices[0], lattices[1], values[0])
