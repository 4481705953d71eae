"""The governor and rotor FMUs against independent references (issue 14, item 1, control).

The references (:mod:`tests.independent.control`) share no code with ``hydrofmu.models``,
``hydrofmu.plant`` or the harness: the paper's block diagrams (Figs. 10, 13, 15, 18) and the
swing equation written afresh, stepped by their own fixed-step loops, with closed forms
(``scipy.signal`` transfer functions, the swing equation's exact solution) where they exist.
hydrofmu is used here only to build and run the native FMUs under test.

How the two sides are made comparable: the FMUs run in hydrofmu's co-simulation master at a
communication step of 0.01 s (the scenarios' step), exchanging values once per step; the
references sample and hold their inputs the same way (``run_loop``, ``run_governor``,
``held_response``), so what remains is the error of the FMU's own sub-steps (RK4 at up to
0.01 s), of the reference's (RK4 at 1 ms) and of where each places a limit's switching inside
a step. Each tolerance below says which of them it covers.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fmpy import read_model_description

from hydrofmu.master.cosim import CoSimulation
from hydrofmu.master.scenario import Event
from hydrofmu.backends.native.build import build_native_fmu
from independent import control as ref

STEP = 0.01
"""s: the communication step of the shipped scenarios (hydrofmu/scenarios/*.toml)."""
KEYS = ("governor_proportional", "governor_mechanical", "governor_pid", "governor_enhanced",
        "turbine_inelastic", "rotor_isolated")
TURBINE = ref.appendix_turbine()
H = ref.appendix_inertia()


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> dict:
    """The native FMUs these tests run (only these: building all would double the time)."""
    folder = tmp_path_factory.mktemp("independent_control")
    return {key: build_native_fmu(key, folder) for key in KEYS}


def _max_difference(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


def _run_governor_fmu(path, speeds, parameters=None):
    """A governor FMU alone, its speed input set to ``speeds[n]`` at the n-th communication
    point (held over the step, as the reference does)."""
    n = len(speeds)
    with CoSimulation({"g": path}, {"g": dict(parameters or {})}) as simulation:
        return simulation.run(n * STEP, STEP, signals={"g.speed": lambda t: float(
            speeds[min(int(round(t / STEP)), n - 1)])})


def _loop(fmus, governor_key, governor_parameters, reference_governor, events, stop,
          D_load=0.0, inertia=H):
    """Governor + Fig. 2 turbine + rotor, as FMUs in hydrofmu's master and as the reference
    loop. The turbine FMU gets the per-unit constants the reference derived from the data
    sheet (their agreement with its defaults is checked apart), so the loops differ only in
    the blocks' equations and numerics."""
    components = {"governor": fmus[governor_key], "turbine": fmus["turbine_inelastic"],
                  "rotor": fmus["rotor_isolated"]}
    parameters = {"governor": governor_parameters, "turbine": dataclasses.asdict(TURBINE),
                  "rotor": {"H": inertia, "D_load": D_load}}
    with CoSimulation(components, parameters) as simulation:
        result = simulation.run(stop, STEP, [Event(*e) for e in events])
    reference = ref.run_loop({"governor": reference_governor, "turbine": ref.Turbine(TURBINE),
                              "rotor": ref.Rotor(inertia, D_load)}, stop, STEP, events)
    return result, reference


def _speeds(duration, pieces):
    """Speed samples at the communication points: ``pieces`` = [(from time, speed), ...]."""
    times = np.arange(int(round(duration / STEP))) * STEP
    speeds = np.ones_like(times)
    for start, value in pieces:
        speeds[times >= start - 1e-9] = value
    return times, speeds


# ------------------------------------------------------------------ the data sheet
def test_per_unit_constants_derived_afresh_match_the_fmu_defaults(fmus):
    """Sec. 2.1, eqs. 3 and 6, from the Appendix's physical data: Tw, f_p, At, q_nl, D of the
    Fig. 2 turbine FMU, H of the rotor FMU and the governor data of the Fig. 13 FMU."""
    def defaults(key):
        description = read_model_description(str(fmus[key]))
        return {v.name: float(v.start) for v in description.modelVariables
                if v.causality == "parameter"}

    turbine = defaults("turbine_inelastic")
    for name, value in dataclasses.asdict(TURBINE).items():
        # the same formulas from the same numbers: only the order of float operations differs
        assert turbine[name] == pytest.approx(value, rel=1e-12), name
    assert defaults("rotor_isolated")["H"] == H
    governor = defaults("governor_mechanical")
    for name, value in dataclasses.asdict(ref.appendix_governor()).items():
        if name in governor:
            assert governor[name] == value, name


# ------------------------------------------------------------------ small signals: closed forms
def _small_signal_speeds():
    """A 0.001 pu speed drop at 1 s, a 0.0005 pu sinusoid at 3 rad/s from 10 s and a ramp back
    from 20 s: the response spans 1/TR (0.125 rad/s), the servo loop (Rt/Tg = 0.9 rad/s) and
    the pilot valve's phase lag; the servo velocity stays below 0.005 pu/s, far inside the
    0.1 pu/s rate limits, and the gate far from its limits."""
    times = np.arange(int(round(40.0 / STEP))) * STEP
    speeds = 1.0 - 1e-3 * (times >= 1.0 - 1e-9) \
        + 5e-4 * np.sin(3.0 * (times - 10.0)) * (times >= 10.0 - 1e-9) \
        + 1e-4 * np.clip(times - 20.0, 0.0, 10.0)
    return times, speeds


@pytest.mark.parametrize("key, devices", [
    ("governor_mechanical", {}),
    ("governor_enhanced", {}),
    # devices on but idle for small signals: the deflector follows the gate (its rate limits
    # are not reached) and the buffer region is far below
    ("governor_enhanced", {"JDEF": 1.0, "MXBGCR": -0.05, "GBUF": 0.15}),
])
def test_fig13_gate_follows_the_closed_form_for_small_speed_signals(fmus, key, devices):
    """Fig. 13 (sec. 3.1) without limits: dG/dw = -(1 + TR s) / ((Tg s (1 + Tp s) + Rp)
    (1 + TR s) + Rt TR s), the exact response to the held speed samples (scipy.signal.lsim,
    zero-order hold). The Fig. 18 governor reduces to it while no device acts."""
    times, speeds = _small_signal_speeds()
    settings = ref.appendix_governor(**devices)
    result = _run_governor_fmu(fmus[key], speeds, devices)
    all_times = np.append(times, times[-1] + STEP)
    closed = settings.gate_0 + ref.held_response(ref.fig13_gate_per_speed(settings), all_times,
                                                 np.append(speeds, speeds[-1]) - 1.0)
    gate = result["g.gate"]
    assert np.ptp(gate) > 5e-3  # the signal moves the gate
    # The FMU's RK4 sub-step is 0.01 s = Tp / 2: its error on the pilot mode (-1/Tp) is
    # (h/Tp)^5/120 = 3e-4 of the pilot velocity (< 5e-6 pu/s) per step; on the gate, its
    # integral, it stays near 1e-8 pu (measured 1.1e-8). 1e-7 pu is 1e-5 of the gate's swing;
    # a 50 % change of Tp moves the gate by v dTp = 5e-6 pu, of Tg, Rt, TR or Rp by 1e-4 or more.
    assert _max_difference(gate, closed) < 1e-7
    # The reference's own time stepping (RK4 at 1 ms) against its closed form: 1e-10 pu.
    stepped = ref.run_governor(ref.TransientDroopGovernor(settings), speeds, STEP)[:, 0]
    assert _max_difference(stepped, closed) < 1e-10


@pytest.mark.parametrize("gains", [
    {"KP": 3.2, "KI": 0.48, "KD": 2.13},  # Table 1's PID (eq. 21 for Tw = 2 s, H = 4 s)
    {"KP": 2.0, "KI": 0.25, "KD": 0.0},   # Table 1's PI
])
def test_fig15_gate_follows_the_closed_form_for_small_speed_signals(fmus, gains):
    """Fig. 15 (sec. 3.2) without limits, droop from the gate: dG/dw = -L / (1 + Rp L), L the
    PID (KP + KI/s + KD s/(1 + Td s)) times the pilot, additional and gate servos
    1/((1 + Tp s)(1 + Ta s)(1 + Tg s)); held speed samples, exact response (lsim)."""
    times, speeds = _small_signal_speeds()
    speeds = 1.0 + 0.5 * (speeds - 1.0)  # the derivative's kick stays inside the rate limits
    settings = ref.PIDSettings(Rp=0.05, **gains)
    result = _run_governor_fmu(fmus["governor_pid"], speeds, gains)
    all_times = np.append(times, times[-1] + STEP)
    closed = settings.gate_0 + ref.held_response(ref.fig15_gate_per_speed(settings), all_times,
                                                 np.append(speeds, speeds[-1]) - 1.0)
    gate = result["g.gate"]
    rates = np.diff(gate) / STEP
    assert np.max(np.abs(rates)) < 0.5 * settings.MXGTOR  # linear: no rate limit reached
    # The FMU's RK4 at 0.01 s = Td / 5 on the derivative filter (-1/Td = -20/s) and Tp / 2 on
    # the pilot: relative error per step (h/T)^5/120 <= 3e-4 on those fast modes, which carry
    # the derivative kick (measured 2e-7 pu with KD, 3e-8 without). 2e-6 pu is 1e-4 of the swing;
    # a 10 % change of KP, KI or KD moves the gate by 1e-4 pu or more.
    assert _max_difference(gate, closed) < 2e-6
    stepped = ref.run_governor(ref.PIDGovernor(settings), speeds, STEP)[:, 0]
    assert _max_difference(stepped, closed) < 1e-9  # the reference's RK4 at 1 ms


@pytest.mark.parametrize("key", ["governor_mechanical", "governor_enhanced", "governor_pid",
                                 "governor_proportional"])
def test_speed_and_load_references_enter_as_the_block_diagrams_say(fmus, key):
    """Figs. 10, 13, 15, 18: the speed reference enters the summing junction opposite to the
    speed, the load reference (in gate units, the gate held at reference speed) through the
    permanent droop: e = dw_ref - dw - Rp (G - G_set - dL_ref), so the gate answers a load
    reference step dL as it answers a speed drop of Rp dL; the proportional governor adds
    K dw_ref + dL_ref to its gate. Steps of 0.001 pu (speed reference) at 1 s and 0.02 pu (load
    reference) at 15 s, against the closed forms."""
    times = np.arange(int(round(30.0 / STEP)) + 1) * STEP
    speed_ref = 1.0 + 1e-3 * (times >= 1.0 - 1e-9)
    load_ref = 0.02 * (times >= 15.0 - 1e-9)
    events = [Event(1.0, "g", "speed_ref", 1.001), Event(15.0, "g", "load_ref_change", 0.02)]
    parameters = {"governor_proportional": {"K": 3.0},
                  "governor_pid": {"KP": 2.0, "KI": 0.25}}.get(key, {})
    with CoSimulation({"g": fmus[key]}, {"g": parameters}) as simulation:
        gate = simulation.run(30.0, STEP, events)["g.gate"]
    if key == "governor_proportional":
        # the output at the end of a step from the inputs held over it: shifted by one step
        closed = 0.9 + 3.0 * (speed_ref[:-1] - 1.0) + load_ref[:-1]
        assert _max_difference(gate[1:], closed) < 1e-14  # one multiplication and a sum
        return
    if key == "governor_pid":
        settings = ref.PIDSettings(Rp=0.05, **parameters)
        system = ref.fig15_gate_per_speed(settings)
    else:
        settings = ref.appendix_governor()
        system = ref.fig13_gate_per_speed(settings)
    # the equivalent speed drop: -(dw_ref + Rp dL_ref)
    closed = settings.gate_0 + ref.held_response(
        system, times, -((speed_ref - 1.0) + settings.Rp * load_ref))
    assert np.ptp(gate) > 1e-3
    # as for the small speed signals above (the FMUs' RK4 at 0.01 s, measured 1e-8 pu)
    assert _max_difference(gate, closed) < 1e-7


def test_fig10_gate_is_the_limited_gain_of_the_held_speed(fmus):
    """Fig. 10 (sec. 3.0): dG = -K dw, inside [GMIN, GMAX]. The FMU's gate at the end of a
    step is computed from the speed held over it (direct feedthrough, read after the step)."""
    K, gate_0 = 3.0, 0.8
    times, speeds = _speeds(20.0, [(1.0, 0.99), (5.0, 0.9), (10.0, 1.3), (15.0, 1.01)])
    speeds = speeds + 0.002 * np.sin(times)
    result = _run_governor_fmu(fmus["governor_proportional"], speeds,
                               {"K": K, "gate_0": gate_0})
    closed = np.clip(gate_0 + K * (1.0 - speeds), 0.0, 1.0)
    gate = result["g.gate"]
    assert gate[1:].max() == 1.0 and gate[1:].min() == 0.0  # both limits reached
    assert _max_difference(gate[1:], closed) < 1e-14  # one multiplication and a clip


# ------------------------------------------------------------------ large signals: limits
def test_fig13_large_speed_steps_hit_rate_and_gate_limits(fmus):
    """Fig. 13: a 0.2 pu speed drop opens the gate at MXGTOR to GMAX; a rise to 1.5 pu (a total
    load rejection's overspeed) closes it at MXGTCR to GMIN, leaving GMAX at once (no
    wind-up); back at rated speed it reopens. The saturated segments are ramps of exactly the
    rate limits (closed form); the rest against the fixed-step reference."""
    settings = ref.appendix_governor()
    times, speeds = _speeds(30.0, [(1.0, 0.8), (5.0, 1.5), (16.0, 1.0)])
    result = _run_governor_fmu(fmus["governor_mechanical"], speeds)
    gate = result["g.gate"]
    t = result.time
    # closed form of the ramps: opening from 0.9 at 0.1 pu/s (1 s to GMAX), closing from GMAX
    opening = (t > 1.1) & (t < 1.9)
    assert gate[opening] == pytest.approx(settings.gate_0 + settings.MXGTOR * (t[opening] - 1.0),
                                          abs=2e-3)  # the servo's lag (Tp, 0.1 s to saturate)
    assert gate[(t > 2.5) & (t < 5.0)].min() == settings.GMAX
    closing = (t > 5.3) & (t < 14.5)
    slope = np.polyfit(t[closing], gate[closing], 1)[0]
    assert slope == pytest.approx(settings.MXGTCR, rel=1e-9)  # a saturated ramp is exact
    assert gate[(t > 15.5) & (t < 16.0)].max() == settings.GMIN
    stepped = ref.run_governor(ref.TransientDroopGovernor(settings), speeds, STEP)[:, 0]
    # The FMU's co-simulation step does not locate a switch inside its 0.01 s RK4 sub-step: when
    # the servo velocity runs into a rate limit within a few ms (here at once: e/Tg = 1 pu/s
    # against 0.1 pu/s), its stages straddle the kink, an error of up to |rate limit| h / 2 =
    # 5e-4 pu of gate per switch (measured 3.6e-4 pu, the reference converged to 5e-6 pu: RK4
    # at 1 ms against 0.1 ms). Two switches: 1e-3 pu. A 10 % error of a rate limit is 0.01 pu
    # after a second of ramp, 0.09 pu after the full closure.
    assert _max_difference(gate, stepped) < 1e-3


def test_fig15_large_speed_steps_hit_rate_and_gate_limits_without_windup(fmus):
    """Fig. 15 with Table 1's PID: speed 0.8 pu opens to GMAX at MXGTOR, 1.2 pu closes to GMIN at
    MXGTCR; the integrator holds on the limits, so the gate leaves GMAX as soon as the error
    reverses."""
    gains = {"KP": 3.2, "KI": 0.48, "KD": 2.13}
    settings = ref.PIDSettings(Rp=0.05, **gains)
    times, speeds = _speeds(30.0, [(1.0, 0.8), (6.0, 1.2), (20.0, 1.0)])
    result = _run_governor_fmu(fmus["governor_pid"], speeds, gains)
    gate, t = result["g.gate"], result.time
    assert gate.max() == settings.GMAX and gate.min() == settings.GMIN
    leaving = np.argmax((t > 6.0) & (gate < settings.GMAX))
    assert t[leaving] < 6.5  # no wind-up
    closing = (t > 8.0) & (t < 16.0) & (gate > 0.1) & (gate < 0.9)
    assert np.polyfit(t[closing], gate[closing], 1)[0] == pytest.approx(settings.MXGTCR,
                                                                       rel=1e-9)
    stepped = ref.run_governor(ref.PIDGovernor(settings), speeds, STEP)[:, 0]
    # as for Fig. 13: the kinks at the rate and position limits inside a 0.01 s sub-step
    # (measured 2.2e-4 pu)
    assert _max_difference(gate, stepped) < 1e-3


@pytest.mark.parametrize("devices, checks", [
    ({"MXBGCR": -0.05, "GBUF": 0.15}, "buffer"),          # Fig. 26's buffering
    ({"RVLMAX": 0.9, "RVLVCR": -0.01}, "relief"),         # Fig. 27's relief valve
    ({"JDEF": 1.0, "MXJDCR": -0.5, "MXJDOR": 0.5,         # Fig. 28's deflector, the gate at
      "MXGTCR": -0.01, "MXBGCR": -0.01}, "deflector"),    # a tenth of its closing rate
])
def test_fig18_devices_on_a_large_speed_rise(fmus, devices, checks):
    """Fig. 18 (sec. 3.3) on a 0.5 pu speed rise for 25 s (the servo velocity saturates): the
    gate's closing ramps, the relief valve and the deflector against closed forms of their
    ramps (sec. 4.4's rates; eq. 22's constant discharge: G + RV held while the gate closes),
    and the whole traces against the fixed-step reference. For the relief valve and the
    deflector that trace part is a regression check: how they follow the servo is not legible
    in the figure, and the reference takes hydrofmu's documented reading (see the module
    docstring of tests/independent/control.py)."""
    settings = ref.appendix_governor(**devices)
    times, speeds = _speeds(40.0, [(1.0, 1.5), (26.0, 1.0)])
    result = _run_governor_fmu(fmus["governor_enhanced"], speeds, devices)
    t, gate = result.time, result["g.gate"]
    relief, deflector = result["g.relief_valve"], result["g.deflector"]
    if checks == "buffer":
        fast = (gate > 0.2) & (gate < 0.85) & (t < 26.0)
        slow = (gate > 0.02) & (gate < 0.13) & (t < 26.0)
        assert np.polyfit(t[fast], gate[fast], 1)[0] == pytest.approx(settings.MXGTCR, rel=1e-9)
        assert np.polyfit(t[slow], gate[slow], 1)[0] == pytest.approx(settings.MXBGCR, rel=1e-9)
    if checks == "relief":
        # while the gate closes the valve takes over its opening: G + RV stays at gate_0
        closing = (t > 1.5) & (t < 26.0) & (gate > 0.01)
        assert gate[closing] + relief[closing] == pytest.approx(settings.gate_0, abs=1e-9)
        after = (t > 10.5) & (t < 26.0) & (relief > 0.05)
        assert np.polyfit(t[after], relief[after], 1)[0] == pytest.approx(settings.RVLVCR,
                                                                         rel=1e-9)
    if checks == "deflector":
        into_jet = (deflector > 0.45) & (deflector < 0.85) & (t < 26.0)
        assert np.polyfit(t[into_jet], deflector[into_jet], 1)[0] == pytest.approx(
            settings.MXJDCR, rel=1e-9)
        needle = (t > 2.0) & (t < 26.0)
        assert np.polyfit(t[needle], gate[needle], 1)[0] == pytest.approx(settings.MXGTCR,
                                                                         rel=1e-9)
    stepped = ref.run_governor(ref.TransientDroopGovernor(settings), speeds, STEP)
    # the kinks at the rate, buffer and position limits inside a 0.01 s sub-step (see Fig. 13;
    # measured 9e-5 pu)
    for column, fmu in enumerate((gate, relief, deflector)):
        assert _max_difference(fmu, stepped[:, column]) < 1e-3, column


# ------------------------------------------------------------------ the rotor: closed forms
@pytest.mark.parametrize("D_load", [0.0, 1.5])
@pytest.mark.parametrize("mech_power, load_change", [(0.8, 0.1), (0.9, -0.3)])
def test_rotor_load_step_is_the_closed_form(fmus, D_load, mech_power, load_change):
    """Swing equation 2 H dw/dt = (Pm - Pe)/w with Pe = (L0 + dL)(1 + D_load (w - 1)), Pm held:
    with D_load = 0, w^2 = 1 + (Pm - L) t / H; with D_load > 0 the exact implicit solution
    t(w) = 2H [(1 - w)/b - (a/b^2) ln((a - b w)/(a - b))] (``rotor_speed_after_load_step``)."""
    inertia = 4.0
    parameters = {"H": inertia, "D_load": D_load, "mech_power": mech_power}
    with CoSimulation({"rotor": fmus["rotor_isolated"]}, {"rotor": parameters}) as simulation:
        result = simulation.run(20.0, STEP, [Event(0.0, "rotor", "load_change", load_change)])
    load = mech_power + load_change
    closed = ref.rotor_speed_after_load_step(result.time, inertia, mech_power, load, D_load)
    speed = result["rotor.speed"]
    assert abs(speed[-1] - 1.0) > 0.05  # the step moved the speed
    # D_load = 0: the FMU's step is exact, only rounding remains (1e-12). D_load > 0: its RK4
    # sub-steps (0.01 s against the load's time constant 2H/(L D_load) > 5 s) err by 1e-14 per
    # step. A 1 % change of H or D_load moves the speed by 1e-4 pu or more.
    assert _max_difference(speed, closed) < 1e-10
    expected_power = load * (1.0 + D_load * (closed - 1.0))
    assert _max_difference(result["rotor.elec_power"][1:], expected_power[1:]) < 1e-10


def test_rotor_total_load_rejection_is_the_closed_form(fmus):
    """Breaker open (sec. 4.4's total load rejection): Pe = 0, so w^2 = 1 + Pm t / H."""
    with CoSimulation({"rotor": fmus["rotor_isolated"]},
                      {"rotor": {"mech_power": 0.9, "D_load": 1.0}}) as simulation:
        result = simulation.run(10.0, STEP, [Event(2.0, "rotor", "breaker", 0.0)])
    t = result.time
    closed = np.sqrt(1.0 + 0.9 * np.clip(t - 2.0, 0.0, None) / H)
    # the FMU's RK4 (D_load > 0 takes it) on w' = Pm/(2 H w): relative error far below 1e-12
    assert _max_difference(result["rotor.speed"], closed) < 1e-10
    assert np.all(result["rotor.elec_power"][t > 2.005] == 0.0)


# ------------------------------------------------------------------ closed loops
def _assert_loop(result, reference, tolerances):
    for name, tolerance in tolerances.items():
        difference = _max_difference(result[name], reference[name])
        assert difference < tolerance, f"{name}: {difference:.3g} >= {tolerance:.3g}"


# Tolerance of the smooth closed loops: the FMU governor's RK4 at 0.01 s (about 1e-8 pu on the
# gate, as in the open loop), fed back through turbine and rotor; both sides exchange once per
# step, so the one-step delay of the Jacobi scheme is in both. Measured below 2e-8 pu (PID with
# KD: 2e-7, its derivative filter's fast mode). 1e-6 pu is below 1e-4 of each signal's swing;
# a 10 % error of Rt, TR, Tg, Rp, H or D_load changes speed or power by 1e-3 pu or more.
SMOOTH = 1e-6
# Where a rate limit is reached (a kink inside the FMU's 0.01 s sub-step, see the open-loop
# large steps), and the stiff column as the gate closes: measured below 1e-5 pu on gate, power
# and speed, 2.5e-4 pu on the head (dh ~ Tw dq/dt magnifies the kink of the gate's rate).
KINKED = {"governor.gate": 1e-4, "turbine.mech_power": 2e-4, "rotor.speed": 1e-4,
          "turbine.head": 1e-3}


@pytest.mark.parametrize("events, stop, gate_0, D_load, tolerance", [
    # Fig. 22 (short-term model): 0.1 pu load increase at G0 = 0.762
    pytest.param([(1.0, "rotor", "load_change", 0.1)], 60.0, 0.762, 0.0, SMOOTH,
                 id="fig22_load_increase"),
    # Fig. 24: 0.2 pu load increase; the gate reaches its opening rate limit
    pytest.param([(1.0, "rotor", "load_change", 0.2)], 30.0, 0.762, 0.0, KINKED,
                 id="fig24_load_increase"),
    # 0.2 pu load rejection at the rated gate, with a frequency-sensitive load
    pytest.param([(1.0, "rotor", "load_change", -0.2)], 60.0, 0.9, 1.5, SMOOTH,
                 id="load_rejection_damped_load"),
    # total load rejection (the breaker opens): closing at MXGTCR to GMIN, Fig. 25's event
    pytest.param([(1.0, "rotor", "breaker", 0.0)], 20.0, 0.9, 0.0, KINKED,
                 id="fig25_total_rejection"),
])
def test_fig13_closed_loop_against_the_reference_loop(fmus, events, stop, gate_0, D_load,
                                                      tolerance):
    """Isolated plant of sec. 4 (Figs. 22, 24, 25): Fig. 13 governor, Fig. 2 turbine, rotor."""
    settings = ref.appendix_governor(gate_0=gate_0)
    result, reference = _loop(fmus, "governor_mechanical", {"gate_0": gate_0},
                              ref.TransientDroopGovernor(settings), events, stop, D_load)
    if not isinstance(tolerance, dict):
        tolerance = dict.fromkeys(("governor.gate", "turbine.mech_power", "rotor.speed",
                                   "turbine.head", "rotor.elec_power"), tolerance)
    _assert_loop(result, reference, tolerance)
    assert np.ptp(result["rotor.speed"]) > 0.02  # the event did disturb the loop


@pytest.mark.parametrize("gains", [
    {"KP": 3.2, "KI": 0.48, "KD": 2.13, "droop_on_power": 0.0},  # Table 1's PID
    {"KP": 2.0, "KI": 0.25, "KD": 0.0, "droop_on_power": 1.0},   # Table 1's PI, droop on Pe
])
def test_fig15_closed_loop_load_step_against_the_reference_loop(fmus, gains):
    """Fig. 15 governor in the isolated plant, 0.1 pu load increase at G0 = 0.762 (Fig. 22's
    event), droop from the gate or from the electrical power."""
    parameters = {**gains, "gate_0": 0.762}
    settings = ref.PIDSettings(Rp=0.05, **parameters)
    result, reference = _loop(fmus, "governor_pid", parameters, ref.PIDGovernor(settings),
                              [(1.0, "rotor", "load_change", 0.1)], 30.0)
    # SMOOTH, with room for the derivative filter's fast mode (measured 2e-7 pu on the gate)
    _assert_loop(result, reference, dict.fromkeys(
        ("governor.gate", "turbine.mech_power", "rotor.speed", "turbine.head"), 2e-6))


def test_fig10_closed_loop_load_step_against_the_reference_loop(fmus):
    """Figs. 10-12: proportional governor K = 2 (45.8 deg phase margin with Tw = 2 s, H = 4 s),
    a load step of 0.05 pu: both loops are the same arithmetic per step but for the turbine's
    (exact in the FMU, RK4 at 1 ms in the reference) and the rotor's integration."""
    turbine = {**dataclasses.asdict(TURBINE), "Tw": 2.0}
    components = {"governor": fmus["governor_proportional"],
                  "turbine": fmus["turbine_inelastic"], "rotor": fmus["rotor_isolated"]}
    events = [(1.0, "rotor", "load_change", 0.05)]
    with CoSimulation(components, {"governor": {"K": 2.0, "gate_0": 0.762}, "turbine": turbine,
                                   "rotor": {"H": 4.0}}) as simulation:
        result = simulation.run(30.0, STEP, [Event(*e) for e in events])
    reference = ref.run_loop({"governor": ref.ProportionalGovernor(2.0, gate_0=0.762),
                              "turbine": ref.Turbine(ref.TurbineSettings(**turbine)),
                              "rotor": ref.Rotor(4.0)}, 30.0, STEP, events)
    # RK4 at 1 ms against the exact Riccati step of the column: 1e-12 (measured 1e-14)
    _assert_loop(result, reference, dict.fromkeys(
        ("governor.gate", "turbine.mech_power", "rotor.speed"), 1e-10))
    # Fig. 12: the power settles at the new load (measured 1e-6 pu from it after 30 s)
    assert result["turbine.mech_power"][-1] == pytest.approx(
        result["rotor.elec_power"][-1], abs=1e-4)


def test_fig18_buffered_total_load_rejection_against_the_reference_loop(fmus):
    """Fig. 26's event and governor (buffered closing rate -0.05 pu/s below 0.15 pu, sec. 4.4)
    with the Fig. 2 turbine in the loop: slower final closure, higher overspeed than Fig. 25's
    unbuffered closure."""
    devices = {"MXBGCR": -0.05, "GBUF": 0.15}
    events = [(1.0, "rotor", "breaker", 0.0)]
    result, reference = _loop(fmus, "governor_enhanced", devices,
                              ref.TransientDroopGovernor(ref.appendix_governor(**devices)),
                              events, 20.0)
    _assert_loop(result, reference, KINKED)
    components = {"governor": fmus["governor_enhanced"], "turbine": fmus["turbine_inelastic"],
                  "rotor": fmus["rotor_isolated"]}
    with CoSimulation(components, {"turbine": dataclasses.asdict(TURBINE)}) as simulation:
        unbuffered = simulation.run(20.0, STEP, [Event(*e) for e in events])
    assert result["rotor.speed"].max() > unbuffered["rotor.speed"].max() + 1e-3
    assert result["rotor.speed"].max() > 1.4  # overspeed of the total rejection


@pytest.mark.parametrize("devices", [
    {"RVLMAX": 0.9, "RVLVCR": -0.01},                       # Fig. 27
    {"JDEF": 1.0, "MXJDCR": -0.5, "MXJDOR": 0.5, "MXGTCR": -0.01, "MXBGCR": -0.01},  # Fig. 28
])
def test_fig18_relief_valve_and_deflector_rejection_regression(fmus, devices):
    """Regression, not independent: Figs. 27-28's total load rejections with the Fig. 2 turbine
    (eqs. 22-23 in the loop). The figure does not show how the relief valve follows the gate
    nor which opening the droop feeds back with a deflector; the reference takes hydrofmu's
    documented choices (the valve opens as fast as the gate closes, then closes at RVLVCR;
    the droop sees min(G, DEF)), so it checks their implementation, not the reading."""
    events = [(1.0, "rotor", "breaker", 0.0)]
    result, reference = _loop(fmus, "governor_enhanced", devices,
                              ref.TransientDroopGovernor(ref.appendix_governor(**devices)),
                              events, 20.0)
    _assert_loop(result, reference, {**KINKED, "governor.relief_valve": 1e-3,
                                     "governor.deflector": 1e-4})
    if "RVLMAX" in devices:  # Fig. 27: the penstock keeps discharging, the head barely rises
        assert result["turbine.head"].max() < 1.03
    else:  # Fig. 28: the deflector cuts the runner's flow while the needle hardly moves
        assert result["governor.gate"][-1] > 0.7 and result["turbine.flow"].min() < 0.01
