"""Several penstocks from one tunnel (Figs. 8 and 9): continuity at the manifold, starting
times, symmetry with a single unit, the series limit, Joukowsky, hydraulic coupling."""
from __future__ import annotations

import numpy as np
import pytest

from hydrofmu.models.conduits.penstocks import penstock_family
from hydrofmu.models.conduits.turbine import InelasticTurbine, InelasticTurbineParameters


def _run(model, u, seconds, step=0.01, x=None):
    x = model.initialize(model.default_inputs()) if x is None else x
    outputs = []
    for _ in range(int(round(seconds / step))):
        x = model.advance(x, u, step)
        outputs.append(model.output(x, u))
    return x, np.array(outputs)


def _gates(n, gates, speeds=None):
    speeds = speeds or [1.0] * n
    return tuple(v for pair in zip(gates, speeds) for v in pair)


def test_starting_times_are_the_inverse_of_m():
    model = penstock_family(3, False)(penstock_family(3, False).Parameters(
        Tw_1=1.5, Tw_2=2.0, Tw_3=2.5, Tw_t=3.0))
    m = np.full((3, 3), 3.0) + np.diag([1.5, 2.0, 2.5])
    assert np.array(model.starting_times()) == pytest.approx(np.linalg.inv(m), rel=1e-13)


def test_starting_times_are_calculated_parameters_of_the_fmu(fmu_paths):
    from fmpy import read_model_description

    variables = {v.name: v for v in read_model_description(
        str(fmu_paths["penstocks_inelastic_2"])).modelVariables}
    for name in ("M_inverse_1_1", "M_inverse_1_2", "M_inverse_2_1", "M_inverse_2_2"):
        assert variables[name].causality == "calculatedParameter"
        assert variables[name].unit == "1/s"


def test_one_inelastic_unit_is_tunnel_and_penstock_in_series():
    """N = 1: tunnel and penstock in series are one water column, Tw_t + Tw_1 and f_t + f_1:
    the Fig. 2 model with those (its exact solution against RK4 here: 1e-8)."""
    plant = penstock_family(1, False)()
    p = plant.p
    single = InelasticTurbine(InelasticTurbineParameters(Tw=p.Tw_t + p.Tw_1, f_p=p.f_t + p.f_1))
    _, a = _run(plant, (0.6, 1.0), 10.0)
    x = single.initialize((0.9, 1.0, 0.0, 1.0))
    b = []
    for _ in range(1000):
        x = single.advance(x, (0.6, 1.0, 0.0, 1.0), 0.01)
        b.append(single.output(x, (0.6, 1.0, 0.0, 1.0))[:3])
    assert a[:, :3] == pytest.approx(np.array(b), abs=1e-8)


@pytest.mark.parametrize("elastic", [False, True])
def test_identical_units_moving_together_behave_like_one(elastic):
    """With the tunnel scaled to N, N equal units with equal gates each see one unit's plant."""
    one = penstock_family(1, elastic)()
    four = penstock_family(4, elastic)()
    _, a = _run(one, (0.7, 1.0), 8.0)
    _, b = _run(four, _gates(4, [0.7] * 4), 8.0)
    for i in range(4):
        assert b[:, 3 * i:3 * i + 3] == pytest.approx(a[:, :3], abs=1e-9)
    assert b[:, -2] == pytest.approx(4 * a[:, -2], abs=1e-9)  # tunnel flows


def test_inelastic_continuity_at_the_manifold():
    """Fig. 8 eliminates the manifold head through continuity (the tunnel carries the sum of
    the penstock flows); the outputs must then obey each conduit's own momentum equation
    with the manifold head the model reports: Tw_t dQ/dt = 1 - h_m - f_t Q|Q| for the tunnel
    and Tw_i dq_i/dt = h_m - h_i - f_i q_i^2 for each penstock, rates by central differences
    of the 10 ms samples, constants from the data sheet (tests/independent). Tolerances:
    tunnel 2e-4 pu, penstocks 1e-3 pu (the O(h^2) central differences in the first
    seconds' fast transient; measured 7.0e-5 and 2.8e-4)."""
    from independent.hydraulics import per_unit_constants

    pu, n, h = per_unit_constants(), 3, 0.01
    model = penstock_family(n, False)()
    _, out = _run(model, _gates(n, [0.5, 0.9, 0.7]), 20.0, step=h)
    manifold, tunnel = out[:, -3], out[:, -2]
    tw_t, f_t = pu["Tw_t"] / n, pu["f_t"] / n ** 2  # the Appendix tunnel with n times its area
    mid = slice(1, -1)

    def rate(x):
        return (x[2:] - x[:-2]) / (2 * h)

    residual = tw_t * rate(tunnel) - (1 - manifold[mid] - f_t * tunnel[mid] * abs(tunnel[mid]))
    assert np.max(np.abs(residual)) < 2e-4
    for i in range(n):
        flow, head = out[:, 3 * i + 1], out[:, 3 * i + 2]
        residual = pu["Tw_p"] * rate(flow) - (manifold[mid] - head[mid]
                                               - pu["f_p"] * flow[mid] * abs(flow[mid]))
        assert np.max(np.abs(residual)) < 1e-3, i
    assert np.ptp(tunnel) > 0.3  # a real transient


def test_elastic_continuity_at_the_manifold():
    """Fig. 9, three units without friction, against an independent method of
    characteristics (tests/independent/moc.py, SI units, manifold continuity as its
    junction boundary), the tunnel's travel time set to the lattice's whole number of steps:
    tunnel flow and manifold head at every lattice step. Tolerance 1e-9 pu outside the
    neighbouring lattice values (a front that comes back exactly on a sample may be put on
    it or the next by rounding); measured ~1e-10."""
    from dataclasses import replace

    from independent.hydraulics import appendix, step
    from independent.moc import MocNetwork

    static_head, tunnel, _, penstock, turbine, bases = appendix()
    n = 3
    network = MocNetwork(static_head, [replace(penstock, loss=0.0)] * n, turbine, bases,
                         tunnel=replace(tunnel, area=n * tunnel.area, loss=0.0))
    dt = network.dt
    gates = [step(0.9, 0.5, 24 * dt), lambda t: 0.9, step(0.9, 0.7, 60 * dt)]
    ref = network.simulate(300 * dt, gates)
    cls = penstock_family(n, True)
    model = cls(cls.Parameters(f_t=0.0, f_1=0.0, f_2=0.0, f_3=0.0,
                               Te_t=network.counts[-1] * dt))
    x = model.initialize(model.default_inputs())
    rows = [model.output(x, model.default_inputs())]
    for k in range(300):
        u = _gates(n, [g(k * dt) for g in gates])
        x = model.advance(x, u, dt)
        rows.append(model.output(x, u))
    rows = np.array(rows)
    for column, name in ((-2, "tunnel_flow"), (-3, "junction_head")):
        r, f = ref[name], rows[:, column]
        low = np.minimum(np.minimum(r[:-2], r[1:-1]), r[2:])
        high = np.maximum(np.maximum(r[:-2], r[1:-1]), r[2:])
        assert np.max(np.maximum(low - f[1:-1], f[1:-1] - high).clip(0)) < 1e-9, name
    assert np.ptp(ref["tunnel_flow"]) > 0.2


def test_elastic_joukowsky_at_one_turbine():
    model = penstock_family(2, True)(penstock_family(2, True).Parameters(f_1=0.0, f_2=0.0,
                                                                        f_t=0.0))
    zo = model.p.Tw_1 / model.p.Te_1
    _, out = _run(model, _gates(2, [0.6, 0.9]), 0.8)
    x0 = model.initialize(model.default_inputs())
    q0, h0 = model.output(x0, model.default_inputs())[1:3]
    before = out[: int(2 * model.p.Te_1 / 0.01) - 1]
    assert before[:, 2] - h0 == pytest.approx(zo * (q0 - before[:, 1]), rel=1e-12)


@pytest.mark.parametrize("elastic", [False, True])
def test_closing_one_unit_raises_the_head_at_the_other(elastic):
    model = penstock_family(2, elastic)()
    _, out = _run(model, _gates(2, [0.5, 0.9]), 3.0)
    head_2 = out[:, 5]
    assert head_2.max() > model.output(model.initialize(model.default_inputs()),
                                       model.default_inputs())[5] + 0.01


def _ramp_difference(duration: float) -> float:
    """Largest power difference, elastic vs inelastic, for a 0.2 pu ramp on unit 1 of 2."""
    results = []
    for elastic in (False, True):
        model = penstock_family(2, elastic)()
        x = model.initialize(model.default_inputs())
        out = []
        for k in range(int((duration + 20.0) / 0.01)):
            u = _gates(2, [0.9 - 0.2 * min(k * 0.01 / duration, 1.0), 0.9])
            x = model.advance(x, u, 0.01)
            out.append(model.output(x, u))
        results.append(np.array(out))
    return float(np.max(np.abs(results[0][:, [0, 3]] - results[1][:, [0, 3]])))


def test_slow_movements_approach_the_inelastic_model():
    """The difference falls with the gate speed (measured 4.0e-3 and 1.0e-3 pu for ramps of
    40 and 160 s; the long tunnel, Te_t = 3.2 s, dominates)."""
    fast, slow = _ramp_difference(40.0), _ramp_difference(160.0)
    assert slow < fast / 3
    assert slow < 1.5e-3
