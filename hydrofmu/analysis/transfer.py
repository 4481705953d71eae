"""Transfer functions of the report's blocks and of hydrofmu's models about an operating point.

**Turbine and conduits.** Linearising the turbine law ``q = G sqrt(h)`` at (G0, q0, h0) gives
``dq = sqrt(h0) dG + G0 / (2 sqrt(h0)) dh``; the conduits upstream of the turbine relate head
and flow by an impedance, ``dh = -Z(s) dq``; and ``dPm = At (h0 dq + (q0 - q_nl) dh)
- D G0 dw``. So every conduit model reduces to its impedance, built from three pieces:

* an inelastic conduit, ``Tw s + 2 f q0``;
* an elastic conduit of surge impedance Zo and travel time Te ending in an impedance Z_up at its
  upper end (``Z_up = 0`` for a reservoir): ``Zo (Z_up + Zo tanh(Te s)) / (Zo + Z_up tanh(Te s))``
  -- the exact, irrational line (eq. 9 when ``Z_up = 0``), friction lumped at its lower end;
* a surge tank between tunnel and penstock, ``1 / (Cs s + 1 / Z_tunnel)`` (orifice without flow
  at rest).

The turbine's gate-to-power function is then ``At sqrt(h0) (h0 - (q0 - q_nl) Z) /
(1 + G0 Z / (2 sqrt(h0)))``: eq. 7 for the inelastic penstock, eq. 8 for the ideal lossless
turbine at G0, and ``(1 - Zo tanh(Te s)) / (1 + Zo tanh(Te s) / 2)`` for the ideal travelling
wave at G0 = 1 (Fig. 19).

**Governors**, from the speed deviation (sign reversed) to the gate, unsaturated: the
proportional gain K (Fig. 10); the Fig. 13 governor
``1 / (Tg s (1 + Tp s) + Rp + Rt TR s / (1 + TR s))``; the PI/PID governor of Fig. 15,
``F / (1 + Rp F)`` with ``F = (KP + KI/s + KD s / (1 + Td s))`` through its servos.

**Rotor**: ``1 / (2 H s + D)``, D the damping of turbine and load together.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..models.conduits.characteristics import Characteristics
from ..models.governors.enhanced import EnhancedGovernor
from ..models.governors.mechanical import MechanicalHydraulicGovernor
from ..models.conduits.linear_turbine import ClassicalLinearTurbine, LinearTurbine
from ..models.conduits.penstocks import ElasticPenstocks, InelasticPenstocks
from ..models.governors.pid import PIDGovernor
from ..models.governors.proportional import ProportionalGovernor
from ..models.conduits.surge_tank import SurgeTankTurbine
from ..models.conduits.surge_tank_elastic import SurgeTankElasticTurbine
from ..models.conduits.travelling_wave import TravellingWaveTurbine
from ..models.conduits.turbine import InelasticTurbine

TransferFunction = Callable[[complex], complex]


# ------------------------------------------------------------------ the paper's ideal blocks
def classical_turbine(Tw: float, G0: float = 1.0, At: float = 1.0) -> TransferFunction:
    """Eq. 8: ``At (1 - G0 Tw s) / (1 + G0 Tw s / 2)``."""
    return lambda s: At * (1 - G0 * Tw * s) / (1 + G0 * Tw * s / 2)


def travelling_wave_turbine(Tw: float, Te: float) -> TransferFunction:
    """The ideal turbine on an elastic penstock at G0 = 1 (Fig. 19):
    ``(1 - Zo tanh(Te s)) / (1 + Zo tanh(Te s) / 2)``, exact (irrational)."""
    zo = Tw / Te
    return lambda s: (1 - zo * np.tanh(Te * s)) / (1 + zo * np.tanh(Te * s) / 2)


def rotor(H: float, damping: float = 0.0) -> TransferFunction:
    """Speed deviation per accelerating power: ``1 / (2 H s + D)``."""
    return lambda s: 1.0 / (2.0 * H * s + damping)


def pid(KP: float, KI: float, KD: float = 0.0, Td: float = 0.0) -> TransferFunction:
    """``KP + KI/s + KD s / (1 + Td s)``."""
    return lambda s: KP + KI / s + KD * s / (1 + Td * s)


def loop(*blocks: TransferFunction) -> TransferFunction:
    """The product of blocks in series."""
    def product(s):
        value = 1.0 + 0j
        for block in blocks:
            value *= block(s)
        return value
    return product


def closed_loop(open_loop: TransferFunction) -> TransferFunction:
    """``L / (1 + L)``: the response of the loop's output to its reference."""
    return lambda s: open_loop(s) / (1 + open_loop(s))


# ------------------------------------------------------------------ conduit impedances
def inelastic_impedance(Tw: float, friction: float) -> TransferFunction:
    """``Tw s + friction`` (friction = 2 f q0, the slope of the loss)."""
    return lambda s: Tw * s + friction


def elastic_impedance(Zo: float, Te: float, friction: float = 0.0,
                      upstream: TransferFunction | None = None) -> TransferFunction:
    """An elastic conduit seen from its lower end, ending in ``upstream`` (None: reservoir)."""
    def z(s):
        t = np.tanh(Te * s)
        up = upstream(s) if upstream is not None else 0.0
        return Zo * (up + Zo * t) / (Zo + up * t) + friction
    return z


def surge_tank_impedance(Cs: float, tunnel: TransferFunction) -> TransferFunction:
    """The junction of a surge tank and a tunnel, seen by the penstock."""
    return lambda s: 1.0 / (Cs * s + 1.0 / tunnel(s))


def conduit_impedance(model, q0: float) -> TransferFunction:
    """The impedance ``Z(s)`` of a turbine model's conduits at steady flow ``q0``."""
    p = model.p
    if isinstance(model, TravellingWaveTurbine):
        return elastic_impedance(p.Zo, p.Te, 2 * p.f_p * q0)
    if isinstance(model, ClassicalLinearTurbine):
        return inelastic_impedance(p.Tw, 0.0)
    if isinstance(model, InelasticTurbine):  # also the linearised turbine of eq. 7
        return inelastic_impedance(p.Tw, 2 * p.f_p * q0)
    if isinstance(model, SurgeTankElasticTurbine):
        junction = surge_tank_impedance(p.Cs, inelastic_impedance(p.Tw_t, 2 * p.f_t * q0))
        return elastic_impedance(p.Tw_p / p.Te_p, p.Te_p, 2 * p.f_p * q0, junction)
    if isinstance(model, SurgeTankTurbine):
        junction = surge_tank_impedance(p.Cs, inelastic_impedance(p.Tw_t, 2 * p.f_t * q0))
        return lambda s: junction(s) + p.Tw_p * s + 2 * p.f_p * q0
    if isinstance(model, Characteristics):
        tunnel = elastic_impedance(p.Tw_t / model.tunnel_Te_lattice, model.tunnel_Te_lattice,
                                   2 * p.f_t * q0)
        return elastic_impedance(p.Tw_p / model.penstock_Te_lattice, model.penstock_Te_lattice,
                                 2 * p.f_p * q0, surge_tank_impedance(p.Cs, tunnel))
    raise TypeError(f"no conduit impedance for {type(model).__name__}")


def turbine_gate_to_power(model, gate: float) -> TransferFunction:
    """dPm/dG of a turbine model about its steady state at ``gate`` (speed 1)."""
    u = model.default_inputs()
    u = (gate, 1.0, *u[2:])
    x = model.initialize(u)
    power, flow, head = model.output(x, u)[:3]
    if isinstance(model, ClassicalLinearTurbine):
        q0, h0, q_nl = gate, 1.0, 0.0
    elif isinstance(model, LinearTurbine):
        q0, h0, q_nl = model.flow_0, model.head_0, model.p.q_nl
    else:
        q0, h0, q_nl = flow, head, model.p.q_nl
    z = conduit_impedance(model, q0)
    a, b = math.sqrt(h0), gate / (2.0 * math.sqrt(h0))
    return lambda s: model.p.At * a * (h0 - (q0 - q_nl) * z(s)) / (1 + b * z(s))


def line_input_impedance(Zo: float, Te: float, load: TransferFunction) -> TransferFunction:
    """An elastic conduit seen from its upper end, ending in ``load`` at its lower end."""
    def z(s):
        t = np.tanh(Te * s)
        return Zo * (load(s) + Zo * t) / (Zo + load(s) * t)
    return z


def unit_gate_to_power(model, unit: int = 1) -> TransferFunction:
    """dPm_i/dG_i of one unit of a several-penstock model (Figs. 8-9) about its default
    operating point, the other gates held.

    Seen from the manifold, every other unit is its penstock ending in its turbine, whose
    linearised law at a fixed gate is the load ``dh/dq = 2 sqrt(h0)/G0 + 2 f q0``; they are
    in parallel with the tunnel, and unit ``i``'s penstock ends in that parallel impedance.
    """
    if not isinstance(model, (InelasticPenstocks, ElasticPenstocks)):
        raise TypeError(f"{type(model).__name__} is not a several-penstock model")
    p, n = model.p, model.n_units
    u = model.default_inputs()
    y = model.output(model.initialize(u), u)
    flows = [y[3 * j + 1] for j in range(n)]
    heads = [y[3 * j + 2] for j in range(n)]
    gates = u[0::2]
    elastic = isinstance(model, ElasticPenstocks)
    total = sum(flows)

    def conduit(j, upstream=None):
        tw, f = getattr(p, f"Tw_{j + 1}"), getattr(p, f"f_{j + 1}")
        if elastic:
            te = getattr(p, f"Te_{j + 1}")
            return elastic_impedance(tw / te, te, 2 * f * flows[j], upstream)
        return lambda s: tw * s + 2 * f * flows[j] + (upstream(s) if upstream else 0.0)

    def turbine_load(j):
        return lambda s: 2 * math.sqrt(heads[j]) / gates[j]

    def seen_from_manifold(j):
        if elastic:
            te = getattr(p, f"Te_{j + 1}")
            tw, f = getattr(p, f"Tw_{j + 1}"), getattr(p, f"f_{j + 1}")
            load = lambda s: turbine_load(j)(s) + 2 * f * flows[j]  # noqa: E731
            return line_input_impedance(tw / te, te, load)
        return lambda s: conduit(j)(s) + turbine_load(j)(s)

    tunnel = elastic_impedance(p.Tw_t / p.Te_t, p.Te_t, 2 * p.f_t * total) if elastic else \
        inelastic_impedance(p.Tw_t, 2 * p.f_t * total)
    others = [seen_from_manifold(j) for j in range(n) if j != unit - 1]

    def manifold(s):
        return 1.0 / (1.0 / tunnel(s) + sum(1.0 / z(s) for z in others))

    i = unit - 1
    z = conduit(i, manifold)
    q0, h0, gate = flows[i], heads[i], gates[i]
    a, b = math.sqrt(h0), gate / (2.0 * math.sqrt(h0))
    return lambda s: p.At * a * (h0 - (q0 - p.q_nl) * z(s)) / (1 + b * z(s))


# ------------------------------------------------------------------ governors
def governor_speed_to_gate(model) -> TransferFunction:
    """Gate per (negative) speed deviation of a governor model, unsaturated."""
    p = model.p
    if isinstance(model, ProportionalGovernor):
        return lambda s: p.K + 0j
    if isinstance(model, (MechanicalHydraulicGovernor, EnhancedGovernor)):
        return lambda s: 1.0 / (p.Tg * s * (1 + p.Tp * s) + p.Rp + p.Rt * p.TR * s
                                / (1 + p.TR * s))
    if isinstance(model, PIDGovernor):
        controller = pid(p.KP, p.KI, p.KD, p.Td)

        def forward(s):
            return controller(s) / ((1 + p.Tp * s) * (1 + p.Ta * s) * (1 + p.Tg * s))

        droop = 0.0 if p.droop_on_power else p.Rp  # power does not follow speed here
        return lambda s: forward(s) / (1 + droop * forward(s))
    raise TypeError(f"no governor transfer function for {type(model).__name__}")
