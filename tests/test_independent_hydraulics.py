"""Every hydraulic FMU against references that share no code with hydrofmu (issue 14, item 1).

The references (:mod:`independent.hydraulics`, :mod:`independent.moc`) are the paper's plant
written afresh in SI units from the data sheet (IEEE WG 1992, Appendix): a lumped model
integrated by scipy (DOP853) for the inelastic families, a plain-loop method of characteristics
for the elastic ones, closed-form transfer functions (scipy.signal) for the linear ones. The
FMUs run through hydrofmu's co-simulation master only; their parameters are their defaults
(the Appendix plant as hydrofmu derives it), checked first against the constants computed
here from the data sheet.

Conventions of the comparison: a master reports at t what the FMU computed over the step that
ends there, with the inputs set at the step's start, and the references are sampled the same
way. Tolerances are written beside each comparison, with the measured difference and the
reason for the margin.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from fmpy import read_model_description
from scipy import signal

from hydrofmu.master.cosim import CoSimulation
from independent.hydraulics import (LumpedPlant, appendix, per_unit_constants, ramp,
                                    runner_share, step)
from independent.moc import MocNetwork

STATIC_HEAD, TUNNEL, (CHAMBER_AREA, ORIFICE), PENSTOCK, TURBINE, BASES = appendix()
PU = per_unit_constants()
G0 = PU["gate_rated"]  # every FMU's default initial gate


def run(fmu_paths, key, stop, step_size, signals, start=None):
    """Co-simulate one FMU from rest; ``signals`` maps its inputs to functions of time."""
    start_values = {name: f(0.0) for name, f in signals.items()}
    start_values.update(start or {})
    with CoSimulation({"u": fmu_paths[key]}, {"u": start_values}) as simulation:
        return simulation.run(stop, step_size, signals={f"u.{k}": f for k, f in signals.items()})


def sampled(times, fast_until):
    """Every sample up to ``fast_until``, every tenth after it: the slow part of a long run
    (the surge tank's mass oscillation) needs no 10 ms comparison, and the reference costs
    per sample."""
    return (times <= fast_until) | (np.arange(len(times)) % 10 == 0)


def worst(fmu, reference, mask=None):
    """Largest absolute difference (optionally where ``mask``)."""
    difference = np.abs(np.asarray(fmu) - np.asarray(reference))
    return float(difference[mask].max() if mask is not None else difference.max())


def beyond_neighbours(fmu, reference):
    """How far the FMU lies outside the range of the reference at the same and the adjacent
    lattice times: a sharp front that one model puts at t and the other at t +- dt (a step
    input's front, a tunnel travel time that is not a whole number of steps) costs nothing,
    any other difference counts in full."""
    r = np.asarray(reference)
    low = np.minimum(np.minimum(r[:-2], r[1:-1]), r[2:])
    high = np.maximum(np.maximum(r[:-2], r[1:-1]), r[2:])
    f = np.asarray(fmu)[1:-1]
    return float(np.max(np.maximum(low - f, f - high).clip(0.0)))


def held(schedule, h):
    """The value a master holds over the step that ends at t: ``schedule`` at t - h."""
    return lambda t: schedule(h * (round(t / h) - 1) if t > 0 else 0.0)


def as_the_master_holds_it(schedule, h, kinks, exact_from=0.0, exact_to=0.0):
    """A gate ramp as the lumped reference integrates it, and the times where it restarts.

    The master holds the ramp over each step of h (a staircase). Restarting the integration
    at every step would be slow, so the reference follows the ramp half a step late (the
    staircase's mean, an O(h^2) difference), except between ``exact_from`` and ``exact_to``
    (the end of a full closure, where the gate is as small as a step's change and a
    half-step shift is no approximation): there it follows the staircase itself. ``kinks``:
    where the ramp starts and ends."""
    def gate(t):
        if exact_from <= t < exact_to:
            return schedule(h * np.floor(t / h + 1e-9))
        return schedule(t - h / 2)
    steps = np.arange(np.ceil(exact_from / h), np.floor(exact_to / h) + 1) * h
    return gate, [*steps, exact_from, exact_to, *[k + h / 2 for k in kinks]]


# --------------------------------------------------------------------------- parameters
def _defaults(path):
    return {v.name: float(v.start) for v in read_model_description(str(path)).modelVariables
            if v.causality == "parameter"}


def _expected_defaults(key):
    """What the data sheet gives for each FMU parameter (sec. 2.1), computed here."""
    turbine = {"At": PU["At"], "q_nl": PU["q_nl"], "D": PU["D"]}
    chamber = {**turbine, "Tw_t": PU["Tw_t"], "f_t": PU["f_t"], "Cs": PU["Cs"],
               "f_o": PU["f_o"], "Tw_p": PU["Tw_p"], "f_p": PU["f_p"]}
    if key in ("turbine_inelastic", "turbine_linear"):
        return {**turbine, "Tw": PU["Tw_p"], "f_p": PU["f_p"]}
    if key == "turbine_linear_classical":
        return {"Tw": PU["Tw_p"], "At": PU["At"]}
    if key == "turbine_travelling_wave":
        return {**turbine, "Tw": PU["Tw_p"], "f_p": PU["f_p"], "Te": PU["Te_p"]}
    if key == "turbine_surge_tank":
        return chamber
    if key in ("turbine_surge_tank_elastic", "turbine_characteristics"):
        return {**chamber, "Te_p": PU["Te_p"],
                **({"Te_t": PU["Te_t"]} if key == "turbine_characteristics" else {})}
    n = int(key[-1])  # several units: the Appendix tunnel with n times its area
    values = {**turbine, "Tw_t": PU["Tw_t"] / n, "f_t": PU["f_t"] / n ** 2}
    for i in range(1, n + 1):
        values.update({f"Tw_{i}": PU["Tw_p"], f"f_{i}": PU["f_p"]})
        if "elastic_" in key and "inelastic" not in key:
            values[f"Te_{i}"] = PU["Te_p"]
    if "inelastic" not in key:
        values["Te_t"] = PU["Te_t"]
    return values


HYDRAULIC = ["turbine_inelastic", "turbine_linear", "turbine_linear_classical",
             "turbine_travelling_wave", "turbine_surge_tank", "turbine_surge_tank_elastic",
             *[f"penstocks_{kind}_{n}" for kind in ("inelastic", "elastic") for n in range(1, 5)],
             "turbine_characteristics"]


@pytest.mark.parametrize("key", HYDRAULIC)
def test_default_parameters_follow_from_the_data_sheet(fmu_paths, key):
    """Each FMU's default per-unit constants against those computed here from the Appendix
    data sheet (sec. 2.1: Tw eq. 3, Te eq. 11, Cs eq. 14, At eq. 6, f q_base^2 / h_base);
    the several-unit plants (Figs. 7-9) put n Appendix units on the Appendix tunnel with n
    times its area. Tolerance 1e-12 relative: the same arithmetic in another order."""
    defaults = _defaults(fmu_paths[key])
    for name, value in _expected_defaults(key).items():
        assert defaults[name] == pytest.approx(value, rel=1e-12), name
    start = {v.name: v.start for v in read_model_description(
        str(fmu_paths[key])).modelVariables if v.causality == "input"}
    assert float(start.get("gate", start.get("gate_1"))) == G0


# --------------------------------------------------------------------------- Fig. 2
def _single_unit(**changes):
    return LumpedPlant(STATIC_HEAD, [replace(PENSTOCK, **changes)], TURBINE, BASES)


@pytest.mark.parametrize("final", [G0 - 0.01, G0 - 0.2, G0 + 0.1])
def test_fig2_inelastic_turbine_gate_steps_against_si(fmu_paths, final):
    """Fig. 2 (eqs. 2-6): gate steps of 0.01 and 0.2 pu (Figs. 20-21) and an opening, with
    the rotor at 1.01 pu speed (the damping term D G dw). Reference: the SI plant by DOP853 at
    rtol 1e-10. Tolerance 1e-7 pu: the FMU's exact Riccati step against the integrator
    (measured 8.6e-10)."""
    h, stop = 0.01, 20.0
    gate, speed = step(G0, final, 1.0), (lambda t: 1.01)
    fmu = run(fmu_paths, "turbine_inelastic", stop, h, {"gate": gate, "speed": speed})
    ref = _single_unit().simulate(fmu.time, [gate], breaks=[1.0], speeds=[speed])
    for port, name in (("mech_power", "power_1"), ("flow", "flow_1"), ("head", "head_1")):
        assert worst(fmu[f"u.{port}"], ref[name]) < 1e-7, port


def test_fig2_full_closure_relief_valve_and_deflector_against_si(fmu_paths):
    """Fig. 2 with eqs. 22-23: the gate closes fully at 0.1 pu/s (the Appendix MXGTCR) while
    the relief valve opens to 0.3 pu and the deflector cuts in at 0.5 pu. The penstock
    discharges through gate and valve, the runner gets Q G/(G+RV) min(1, DEF/G). The ramp is
    held over each 2 ms step by the master; the reference follows it delayed by half a step
    (the held staircase's mean) and reports with the held value. Tolerance 5e-6 pu: that
    half-step approximation of a 0.1 pu/s staircase, O(h^2) (measured 7.1e-7 pu of head at
    2 ms; 2.4e-5 at 10 ms)."""
    h, stop = 0.002, 16.0
    gate = ramp(G0, 0.0, 1.0, G0 / 0.1)
    relief = step(0.0, 0.3, 2.0)
    deflector = step(1.0, 0.5, 3.0)
    fmu = run(fmu_paths, "turbine_inelastic", stop, h,
              {"gate": gate, "relief_valve": relief, "deflector": deflector})
    shut = 1.0 + G0 / 0.1
    reference_gate, breaks = as_the_master_holds_it(gate, h, [1.0, shut], shut - 0.5,
                                                    shut + 2 * h)
    ref = _single_unit().simulate(fmu.time, [reference_gate], breaks=[*breaks, 2.0, 3.0],
                                  reliefs=[relief], deflectors=[deflector],
                                  output_gates=[held(gate, h)])
    for port, name in (("mech_power", "power_1"), ("flow", "flow_1"), ("head", "head_1")):
        assert worst(fmu[f"u.{port}"], ref[name]) < 5e-6, port
    assert fmu["u.flow"][-1] == 0.0  # gate shut: the valve carries it all
    assert ref["penstock_flow_1"][-1] > 0.25


# --------------------------------------------------------------------------- eqs. 7-8
def _lsim(numerator, denominator, u, t):
    """State and input of a transfer function driven by u held over each sample."""
    system = signal.StateSpace(*signal.tf2ss(numerator, denominator))
    _, _, x = signal.lsim(system, u, t, interp=False)
    return system, np.atleast_2d(x.T).T


def _linear_response(numerator, denominator, u, t):
    """The response y(t_k) = C x(t_k) + D u(t_{k-1}), as a master reads it."""
    system, x = _lsim(numerator, denominator, u, t)
    u_held = np.concatenate([[u[0]], u[:-1]])
    return (x @ system.C.T).ravel() + system.D.ravel()[0] * u_held


@pytest.mark.parametrize("size", [0.01, 0.2])
def test_eq7_linear_turbine_against_its_transfer_function(fmu_paths, size):
    """Eq. 7 without friction, as the paper prints it: dPm = At (1 - T1 s)/(1 + T2 s) dG,
    T1 = (q0 - q_nl) Tw, T2 = G0 Tw / 2, q0 = G0, with flow dq = dG / (1 + T2 s) and head
    dh = -Tw s dq; constants from the data sheet. Gate steps of 0.01 and 0.2 pu (Figs. 20-21;
    a linear model scales). Tolerance 1e-9 pu: scipy's exact zero-order-hold discretisation
    against the FMU's exact lag (measured ~1e-14)."""
    h, stop, tw, q_nl, at = 0.01, 15.0, PU["Tw_p"], PU["q_nl"], PU["At"]
    gate = step(G0, G0 - size, 1.0)
    fmu = run(fmu_paths, "turbine_linear", stop, h, {"gate": gate}, {"f_p": 0.0})
    t = fmu.time
    dg = np.array([gate(x) for x in t]) - G0
    t1, t2 = (G0 - q_nl) * tw, G0 * tw / 2
    power = at * G0 * (1 - q_nl / G0) + _linear_response([-at * t1, at], [t2, 1.0], dg, t)
    flow = G0 + _linear_response([1.0], [t2, 1.0], dg, t)
    head = 1.0 + _linear_response([-tw, 0.0], [t2, 1.0], dg, t)
    assert worst(fmu["u.mech_power"], power) < 1e-9
    assert worst(fmu["u.flow"], flow) < 1e-9
    assert worst(fmu["u.head"], head) < 1e-9


def test_eq7_with_friction_against_the_linearised_si_plant(fmu_paths):
    """Eq. 7's model with the Appendix penstock friction: the reference linearises the SI
    plant numerically (central differences of its momentum equation and power at the
    operating point), then lsim. Tolerance 1e-6 pu: the finite-difference Jacobian
    (measured ~1e-9)."""
    h, stop = 0.01, 15.0
    gate = step(G0, G0 - 0.05, 1.0)
    fmu = run(fmu_paths, "turbine_linear", stop, h, {"gate": gate})
    plant = _single_unit()
    (q0,) = plant.steady_state([G0])
    eps_q, eps_g = 1e-4 * q0, 1e-6

    def rate(q, g):
        return plant.rates([q], [g])[0][0]

    def power(q, g):
        head = (q / (TURBINE.K * g)) ** 2
        return TURBINE.power_pu(head, q, g, 1.0)

    a = (rate(q0 + eps_q, G0) - rate(q0 - eps_q, G0)) / (2 * eps_q)
    b = (rate(q0, G0 + eps_g) - rate(q0, G0 - eps_g)) / (2 * eps_g)
    c = (power(q0 + eps_q, G0) - power(q0 - eps_q, G0)) / (2 * eps_q)
    d = (power(q0, G0 + eps_g) - power(q0, G0 - eps_g)) / (2 * eps_g)
    t = fmu.time
    dg = np.array([gate(x) for x in t]) - G0
    # dq/dG = b / (s - a); dPm = c dq + d dG
    response = _linear_response([d, c * b - d * a], [1.0, -a], dg, t)
    assert worst(fmu["u.mech_power"], power(q0, G0) + response) < 1e-6
    dq = _linear_response([b], [1.0, -a], dg, t)
    assert worst(fmu["u.flow"], (q0 + dq) / BASES.q_base) < 1e-6


@pytest.mark.parametrize("size, agrees", [(0.01, True), (0.2, False)])
def test_figs20_21_linear_against_the_nonlinear_si_plant(fmu_paths, size, agrees):
    """Figs. 20-21: the linear model follows the nonlinear plant for a 0.01 pu gate step
    (differences of second order, measured 3.3e-4 pu of power; tolerance 1e-3) and departs
    from it for a 0.2 pu step (measured 0.18 pu; the paper's point: at least 0.02)."""
    h, stop = 0.01, 15.0
    gate = step(G0, G0 - size, 1.0)
    fmu = run(fmu_paths, "turbine_linear", stop, h, {"gate": gate})
    ref = _single_unit().simulate(fmu.time, [gate], breaks=[1.0])
    difference = worst(fmu["u.mech_power"], ref["power_1"])
    assert (difference < 1e-3) if agrees else (difference > 0.02)


@pytest.mark.parametrize("at", [None, 1.0])
def test_eq8_classical_turbine_against_its_transfer_function(fmu_paths, at):
    """Eq. 8: dPm/dG = (1 - G0 Tw s)/(1 + G0 Tw s / 2) (lossless, no q_nl, h0 = 1). The paper
    prints it without a gain; the FMU multiplies by its At (the generator base), default
    from eq. 6, so the reference is At times eq. 8 (with At = 1: the paper's form). Flow
    dq = dG/(1 + G0 Tw s/2). Gate step 0.2 pu. Tolerance 1e-9 pu (measured ~1e-14)."""
    h, stop, tw = 0.01, 15.0, PU["Tw_p"]
    gain = PU["At"] if at is None else at
    gate = step(G0, G0 - 0.2, 1.0)
    fmu = run(fmu_paths, "turbine_linear_classical", stop, h, {"gate": gate},
              {} if at is None else {"At": at})
    t = fmu.time
    dg = np.array([gate(x) for x in t]) - G0
    power = gain * G0 + _linear_response([-gain * G0 * tw, gain], [G0 * tw / 2, 1.0], dg, t)
    flow = G0 + _linear_response([1.0], [G0 * tw / 2, 1.0], dg, t)
    assert worst(fmu["u.mech_power"], power) < 1e-9
    assert worst(fmu["u.flow"], flow) < 1e-9


# --------------------------------------------------------------------------- Fig. 4
def test_fig4_travelling_wave_frictionless_against_moc(fmu_paths):
    """Fig. 4 (eqs. 9-13) without friction against the method of characteristics on the
    penstock (10 segments, reservoir at the top): gate steps 0.9 -> 0.6 -> 0.8 pu. At the
    Courant number 1 the lattice is exact for a frictionless line, and the FMU is run at the
    lattice step so that its delays fall on samples. Tolerance 1e-9 pu (measured 1.1e-14)."""
    network = MocNetwork(STATIC_HEAD, [replace(PENSTOCK, loss=0.0)], TURBINE, BASES)
    dt = network.dt
    gate = lambda t: G0 if t < 24 * dt - 1e-9 else (0.6 if t < 124 * dt - 1e-9 else 0.8)  # noqa
    fmu = run(fmu_paths, "turbine_travelling_wave", 300 * dt, dt, {"gate": gate}, {"f_p": 0.0})
    ref = network.simulate(300 * dt, [gate])
    assert ref["head_1"].max() > 1.5  # a real water hammer (Joukowsky: Zo dq)
    for port, name in (("mech_power", "power_1"), ("flow", "flow_1"), ("head", "head_1")):
        assert worst(fmu[f"u.{port}"], ref[name]) < 1e-9, port


def test_fig4_travelling_wave_with_friction_closure_against_moc(fmu_paths):
    """Fig. 4 with the Appendix friction: a 0.3 pu step, then full closure at 0.1 pu/s
    (load rejection), on a 40-segment lattice. Fig. 4 lumps the friction at the turbine,
    the lattice spreads it over its segments (1.6e-3 pu of head after the step). A ramp,
    held by the master over each step, is a new opening at every step: the FMU sends it
    from the step's start, the lattice from its next node, an O(dt) difference that grows as
    the gate closes (measured 2.4e-2, 9.7e-3, 3.5e-3 pu at 10, 20, 40 segments).
    Tolerance 5e-3 pu outside the neighbouring lattice values; at rest, before the step,
    the friction's static head drop exactly: 1e-12."""
    network = MocNetwork(STATIC_HEAD, [PENSTOCK], TURBINE, BASES, segments=40)
    dt = network.dt
    gate = lambda t: G0 if t < 96 * dt else max(0.6 - 0.1 * max(t - 400 * dt, 0.0), 0.0)  # noqa
    stop = 2000 * dt
    fmu = run(fmu_paths, "turbine_travelling_wave", stop, dt, {"gate": gate})
    ref = network.simulate(stop, [gate])
    assert ref["head_1"].max() > 1.3 and ref["flow_1"][-1] == 0.0
    for port, name in (("mech_power", "power_1"), ("flow", "flow_1"), ("head", "head_1")):
        assert beyond_neighbours(fmu[f"u.{port}"], ref[name]) < 5e-3, port
    assert worst(fmu["u.head"][:96], ref["head_1"][:96]) < 1e-12


# --------------------------------------------------------------------------- Fig. 5
def _surge_plant(**penstock):
    return LumpedPlant(STATIC_HEAD, [replace(PENSTOCK, **penstock)], TURBINE, BASES,
                       tunnel=TUNNEL, chamber_area=CHAMBER_AREA, orifice_loss=ORIFICE)


def _stiff_tunnel_gate_step():
    """The lattice of Fig. 6 (the surge chamber as the penstock's boundary, the tunnel made
    nearly rigid: its wave speed raised so that its travel time is the penstock's), its time
    step, 300 s in whole steps and a 0.3 pu gate step after 24 steps."""
    stiff = replace(TUNNEL, wave_speed=TUNNEL.length / (PENSTOCK.length / PENSTOCK.wave_speed))
    network = MocNetwork(STATIC_HEAD, [PENSTOCK], TURBINE, BASES, tunnel=stiff,
                         chamber_area=CHAMBER_AREA, orifice_loss=ORIFICE)
    dt = network.dt
    return network, dt, round(300.0 / dt) * dt, step(G0, 0.6, 24 * dt)


SURGE_PORTS = (("mech_power", "power_1"), ("flow", "flow_1"), ("head", "head_1"),
               ("tank_level", "tank_level"), ("tunnel_flow", "tunnel_flow"),
               ("tank_inflow", "tank_inflow"))


def test_fig5_surge_tank_gate_step_against_si(fmu_paths):
    """Fig. 5 (eq. 14): a 0.3 pu gate step and 400 s, two periods of the ~3 min mass
    oscillation (eq. 25), against the SI plant (tunnel, chamber with orifice, penstock).
    Tolerance 1e-7 pu: the FMU's RK4 sub-steps against DOP853 at rtol 1e-10 (measured
    2.7e-8)."""
    h, stop = 0.01, 400.0
    gate = step(G0, 0.6, 1.0)
    fmu = run(fmu_paths, "turbine_surge_tank", stop, h, {"gate": gate})
    k = sampled(fmu.time, 20.0)
    ref = _surge_plant().simulate(fmu.time[k], [gate], breaks=[1.0])
    assert np.ptp(ref["tank_level"]) > 0.05  # a real mass oscillation
    for port, name in SURGE_PORTS:
        assert worst(fmu[f"u.{port}"][k], ref[name]) < 1e-7, port


def test_fig5_surge_tank_full_closure_against_si(fmu_paths):
    """Fig. 5, load rejection: full closure at 0.1 pu/s, then 200 s of the tank swinging
    above the lake level with the flow reversing. The FMU solves the penstock as steady
    state below G_quasi_steady = 0.02 pu (sec. 4.4), the reference keeps its momentum to the
    end; the ramp, held over 5 ms master steps, is followed by the reference half a step
    late but as the staircase itself over the last 0.5 s (see as_the_master_holds_it). The
    last 0.2 s of the closure (G < 0.02 pu) are left out: there the turbine's head is
    (q/G)^2 of a vanishing gate. Tolerances: 1e-3 pu for the turbine and the tank inflow
    (measured 2.4e-4 pu of head), 1e-5 pu for tank level and tunnel flow (measured 5e-7 and
    3.6e-6: the tank takes up the penstock momentum the quasi-steady switch drops, and the
    FMU's shut gate leaks 1e-6 pu)."""
    h, stop = 0.005, 200.0
    gate = ramp(G0, 0.0, 1.0, G0 / 0.1)
    fmu = run(fmu_paths, "turbine_surge_tank", stop, h, {"gate": gate})
    shut = 1.0 + G0 / 0.1
    reference_gate, breaks = as_the_master_holds_it(gate, h, [1.0, shut], shut - 0.5,
                                                    shut + 2 * h)
    k = sampled(fmu.time, shut + 5.0)
    ref = _surge_plant().simulate(fmu.time[k], [reference_gate], breaks=breaks,
                                  output_gates=[held(gate, h)])
    assert ref["tank_level"].max() > 1.05 and ref["tunnel_flow"].min() < -0.05
    away = np.abs(fmu.time[k] - shut) > 0.2
    for port, name in SURGE_PORTS:
        tolerance = 1e-5 if port in ("tank_level", "tunnel_flow") else 1e-3
        assert worst(fmu[f"u.{port}"][k], ref[name], away) < tolerance, port


# --------------------------------------------------------------------------- Fig. 6
def test_fig6_surge_tank_elastic_penstock_against_moc(fmu_paths):
    """Fig. 6: the elastic penstock by the lattice (10 segments), the chamber as its
    boundary, the tunnel by the lattice made nearly rigid (its wave speed raised so that its
    travel time is the penstock's: Fig. 6's tunnel is inelastic). 0.3 pu gate step, 300 s.
    Tolerances, outside the neighbouring lattice values: turbine 3e-3 pu (lumped vs spread
    penstock friction, measured 1.8e-3), tank level 5e-5 pu (measured 7.4e-6), tunnel flow
    and tank inflow 2e-3 pu (the residual elasticity of the stiffened tunnel, measured
    9.4e-4)."""
    network, dt, stop, gate = _stiff_tunnel_gate_step()
    fmu = run(fmu_paths, "turbine_surge_tank_elastic", stop, dt, {"gate": gate})
    ref = network.simulate(stop, [gate])
    tolerances = {"tank_level": 5e-5, "tunnel_flow": 2e-3, "tank_inflow": 2e-3}
    for port, name in SURGE_PORTS:
        assert beyond_neighbours(fmu[f"u.{port}"], ref[name]) < tolerances.get(port, 3e-3), \
            port


# --------------------------------------------------------------------------- Figs. 7-9
SHUT = 1.0 + G0 / 0.1  # the full closure of _unit_gates ends here


def _unit_gates(n):
    """Units moving differently: a 0.4 pu step, a full closure at 0.1 pu/s, an opening step,
    a 0.2 pu closing ramp."""
    return [step(G0, 0.5, 1.0), ramp(G0, 0.0, 1.0, G0 / 0.1), step(G0, 1.0, 3.0),
            ramp(G0, 0.7, 2.0, 5.0)][:n]


def _scaled_tunnel(n):
    """The Appendix tunnel with n times its area (n units' flow, the same velocity)."""
    return replace(TUNNEL, area=n * TUNNEL.area, loss=TUNNEL.loss / n ** 2)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_figs7_8_inelastic_penstocks_against_si(fmu_paths, n):
    """Figs. 7-8 (sec. 2.6): n penstocks off one tunnel, the units moving differently (a
    0.4 pu step, a full closure at 0.1 pu/s, an opening step, a slow ramp); reference: the
    SI momentum equations of tunnel and penstocks with the manifold head solved at each
    instant. G_quasi_steady at its lowest (1e-3 pu; the default's cost is the next test),
    5 ms master steps, the last 0.2 s of the full closure left out (as for Fig. 5).
    Tolerance 2e-3 pu (measured 1.3e-3 pu, the heads after the closure for n = 2: what is
    left of the quasi-steady switch at 1e-3, see the next test; ~1e-5 before the closure,
    6e-10 for n = 1, which has no closure)."""
    h, stop = 0.005, 20.0
    fmu_gates = _unit_gates(n)
    fmu = run(fmu_paths, f"penstocks_inelastic_{n}", stop, h,
              {f"gate_{i + 1}": g for i, g in enumerate(fmu_gates)}, {"G_quasi_steady": 1e-3})
    ref = _penstocks_reference(n, fmu.time, h, fmu_gates)
    away = np.abs(fmu.time - SHUT) > 0.2
    for port, name in _penstock_ports(n):
        assert worst(fmu[f"u.{port}"], ref[name], away) < 2e-3, port


def test_figs7_8_default_quasi_steady_closure_costs_the_tunnel(fmu_paths):
    """Figs. 7-8 at the default G_quasi_steady = 0.02 pu: the closing unit's last 0.2 s
    is solved as steady state, its penstock's momentum is dropped, and without a surge tank
    the tunnel keeps the difference: the manifold head after the closure differs from the
    reference by 3.2e-2 pu (1.3e-3 pu at G_quasi_steady = 1e-3: it scales with it).
    Tolerance 5e-2 pu: a bound on the approximation (a finding), not a check of the
    equations."""
    h, stop, n = 0.005, 20.0, 2
    fmu_gates = _unit_gates(n)
    fmu = run(fmu_paths, f"penstocks_inelastic_{n}", stop, h,
              {f"gate_{i + 1}": g for i, g in enumerate(fmu_gates)})
    ref = _penstocks_reference(n, fmu.time, h, fmu_gates)
    after = fmu.time > SHUT + 0.2
    assert worst(fmu["u.manifold_head"], ref["junction_head"], after) < 5e-2


def _penstocks_reference(n, times, h, fmu_gates):
    """The lumped SI plant of n units under the gates of :func:`_unit_gates`."""
    plant = LumpedPlant(STATIC_HEAD, [PENSTOCK] * n, TURBINE, BASES, tunnel=_scaled_tunnel(n))
    gates, breaks = list(fmu_gates), [1.0, 3.0]
    if n >= 2:
        gates[1], more = as_the_master_holds_it(fmu_gates[1], h, [1.0, SHUT], SHUT - 0.1,
                                                SHUT + 2 * h)
        breaks += more
    if n >= 4:
        gates[3], more = as_the_master_holds_it(fmu_gates[3], h, [2.0, 7.0])
        breaks += more
    return plant.simulate(times, gates, breaks=breaks,
                          output_gates=[held(g, h) for g in fmu_gates])


def _penstock_ports(n):
    return [(f"{p}_{i + 1}", f"{r}_{i + 1}") for i in range(n)
            for p, r in (("mech_power", "power"), ("flow", "flow"), ("head", "head"))] + [
        ("manifold_head", "junction_head"), ("tunnel_flow", "tunnel_flow")]


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_fig9_elastic_penstocks_frictionless_against_moc(fmu_paths, n):
    """Fig. 9 (sec. 2.7) without friction, gate steps only (unit 1 0.9 -> 0.5, unit 3 to
    1.0): the lattice with a manifold (10 segments per penstock, 76 in the tunnel) is exact,
    and the FMU's tunnel travel time is set to the lattice's 76 steps (the paper adjusts
    lengths to whole segments; the data sheet's 3.2083 s becomes 3.2127 s), so both solve the
    same conduits. Where a reflected front comes back exactly on a sample, the FMU's history
    lookup puts it on that sample or the next by rounding (the step input is a jump): so
    the comparison allows the neighbouring lattice values. Tolerance 1e-9 pu (measured
    1.0e-10; pointwise, 0.12 at those single samples)."""
    tunnel = replace(_scaled_tunnel(n), loss=0.0)
    network = MocNetwork(STATIC_HEAD, [replace(PENSTOCK, loss=0.0)] * n, TURBINE, BASES,
                         tunnel=tunnel)
    dt = network.dt
    stop = 400 * dt
    gates = [step(G0, 0.5, 24 * dt), lambda t: G0, step(G0, 1.0, 60 * dt), lambda t: G0][:n]
    friction_off = {"f_t": 0.0, **{f"f_{i + 1}": 0.0 for i in range(n)}}
    fmu = run(fmu_paths, f"penstocks_elastic_{n}", stop, dt,
              {f"gate_{i + 1}": g for i, g in enumerate(gates)},
              {"Te_t": network.counts[-1] * dt, **friction_off})
    ref = network.simulate(stop, gates)
    for port, name in _penstock_ports(n):
        assert beyond_neighbours(fmu[f"u.{port}"], ref[name]) < 1e-9, port


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_fig9_elastic_penstocks_with_friction_against_moc(fmu_paths, n):
    """Fig. 9 with the Appendix friction and the data sheet's tunnel travel time, the units
    moving differently (one closing fully at 0.1 pu/s), 10 segments per penstock.
    Differences: friction lumped at the conduits' ends (Fig. 9) or spread over the segments,
    which matters most in the tunnel (its loss, 0.037 pu at rest, follows a flow change at
    once in the one and as the wave travels in the other); the tunnel's travel time 0.14 %
    longer on the lattice; and a ramp, a new opening at every step, sent by the FMU from the
    step's start and by the lattice from its next node (an O(dt) difference, as for Fig. 4).
    Tolerance 4e-2 pu outside the neighbouring lattice values (measured 3.0e-2, the closing
    unit's head, n = 2; 1.4e-2 for n = 1); at rest, before the first movement, 1e-12 (the
    friction). The wave speeds and impedances are checked exactly by the frictionless test
    above."""
    network = MocNetwork(STATIC_HEAD, [PENSTOCK] * n, TURBINE, BASES,
                         tunnel=_scaled_tunnel(n))
    dt = network.dt
    stop = 700 * dt
    gates = _unit_gates(n)
    fmu = run(fmu_paths, f"penstocks_elastic_{n}", stop, dt,
              {f"gate_{i + 1}": g for i, g in enumerate(gates)})
    ref = network.simulate(stop, gates)
    for port, name in _penstock_ports(n):
        assert beyond_neighbours(fmu[f"u.{port}"], ref[name]) < 4e-2, port
        assert worst(fmu[f"u.{port}"][:20], ref[name][:20]) < 1e-12, port


# --------------------------------------------------------------------------- sec. 4.4
def _chamber_network(**changes):
    return MocNetwork(STATIC_HEAD, [PENSTOCK], TURBINE, BASES, tunnel=TUNNEL,
                      chamber_area=CHAMBER_AREA, orifice_loss=ORIFICE, **changes)


CHARACTERISTICS_PORTS = SURGE_PORTS + (("penstock_flow", "penstock_flow_1"),
                                       ("relief_flow", "relief_flow_1"),
                                       ("head_penstock_50", "head_1_at_50"))


def test_characteristics_load_rejection_against_moc(fmu_paths):
    """Sec. 4.4 (Fig. 23): a 0.4 pu gate step, then full closure at 0.1 pu/s, 170 s (most of
    a surge period). The reference lattice is written independently with the paper's
    prescription (at least ten segments on the shortest conduit, the tunnel's wave speed
    adjusted to a whole number, 76, of segments), run at the lattice step, inputs held from
    the step's start. The same scheme as the FMU's, written apart: the lattice itself is
    checked against the exact travelling-wave solution (the frictionless Fig. 4 test), its
    surge chamber against the lumped SI plant (the next test). Tolerance 1e-10 pu: two
    implementations of one scheme (measured ~3e-14); once the gate is shut 1e-5 pu, as the
    FMU's shut gate is 1e-6 pu open (its guard against dividing by zero) and passes 1.1e-6
    pu of flow, the lattice's none (measured 5.0e-6 pu of head, Zo times that flow)."""
    network = _chamber_network()
    dt = network.dt
    stop = 4000 * dt
    gate = lambda t: G0 if t < 24 * dt else max(0.5 - 0.1 * max(t - 200 * dt, 0.0), 0.0)  # noqa
    fmu = run(fmu_paths, "turbine_characteristics", stop, dt, {"gate": gate})
    ref = network.simulate(stop, [gate])
    assert ref["head_1"].max() > 1.3 and ref["tank_level"].max() > 1.05
    shut = np.array([gate(t - dt) == 0.0 for t in fmu.time])
    for port, name in CHARACTERISTICS_PORTS:
        assert worst(fmu[f"u.{port}"], ref[name], ~shut) < 1e-10, port
        assert worst(fmu[f"u.{port}"], ref[name], shut) < 1e-5, port


def test_the_two_references_agree_on_the_surge_tank():
    """The references checked against each other (no FMU): the lattice with its surge
    chamber boundary and a stiffened tunnel (as for Fig. 6) against the lumped SI plant of
    Fig. 5, 0.3 pu gate step, 300 s: tank level and tunnel flow, the slow mass oscillation
    (eqs. 14, 25), where the conduits' elasticity matters little. Tolerances 4e-4 pu for
    the level (measured 2.2e-4 during the water hammer, 1e-4 after 30 s), 2e-3 for the
    tunnel flow (the stiffened tunnel's residual waves; measured 8.3e-4)."""
    network, dt, stop, gate = _stiff_tunnel_gate_step()
    lattice = network.simulate(stop, [gate])
    k = slice(None, None, 10)
    lumped = _surge_plant().simulate(lattice["time"][k], [gate], breaks=[24 * dt])
    assert np.ptp(lumped["tank_level"]) > 0.05
    assert worst(lattice["tank_level"][k], lumped["tank_level"]) < 4e-4
    assert worst(lattice["tunnel_flow"][k], lumped["tunnel_flow"]) < 2e-3


def test_characteristics_relief_valve_and_deflector_against_moc(fmu_paths):
    """Eqs. 22-23 on the lattice: the gate closes 0.9 -> 0.5 while the relief valve opens
    0.4 and then closes over 20 s (eq. 22: the turbine gets Q G/(G + RV)); later the jet
    deflector cuts to 0.2 (eq. 23: the runner gets min(1, DEF/G) of it, the flow is
    unchanged). Tolerance 1e-10 pu (measured ~1e-14)."""
    network = _chamber_network()
    dt = network.dt
    stop = 1200 * dt
    gate = step(G0, 0.5, 24 * dt)
    relief = lambda t: 0.0 if t < 24 * dt else max(0.4 - 0.02 * max(t - 100 * dt, 0), 0)  # noqa
    deflector = step(1.0, 0.2, 800 * dt)
    fmu = run(fmu_paths, "turbine_characteristics", stop, dt,
              {"gate": gate, "relief_valve": relief, "deflector": deflector})
    ref = network.simulate(stop, [gate], reliefs=[relief], deflectors=[deflector])
    assert ref["relief_flow_1"].max() > 0.3
    k = 900  # deflected: the runner's share of the flow
    assert ref["flow_1"][k] == pytest.approx(
        ref["penstock_flow_1"][k] * runner_share(0.5, relief(k * dt), 0.2), rel=1e-12)
    for port, name in CHARACTERISTICS_PORTS:
        assert worst(fmu[f"u.{port}"], ref[name]) < 1e-10, port


def test_characteristics_station_heads_at_a_quarter_and_three_quarters(fmu_paths):
    """At rest the head falls linearly with the friction along the penstock: the stations
    at 25 % and 75 % against the lattice interpolated there. Tolerance 1e-9 pu (the static
    head drop between 20 % and 25 % is 5e-4 pu: with 10 segments the FMU gave the heads of
    the nodes at 20 % and 80 %, round(2.5) = 2 and round(7.5) = 8, until it interpolated)."""
    network = _chamber_network()
    dt = network.dt
    fmu = run(fmu_paths, "turbine_characteristics", 10 * dt, dt, {"gate": lambda t: G0})
    ref = network.simulate(10 * dt, [lambda t: G0])
    for percent in (25, 75):
        assert worst(fmu[f"u.head_penstock_{percent}"], ref[f"head_1_at_{percent}"]) < 1e-9
