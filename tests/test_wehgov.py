"""PSS/E's WEHGOV (hydrofmu/models/utility/wehgov.py) as a native FMU, against its block diagram
transcribed afresh here (``diagram_rates``: PSS/E's Governor Model and Turbine Model drawings,
integrated with scipy's solve_ivp at tight tolerance, sharing no code with the model):

* the three feedback modes (gate, electrical power, PID output), each driven through its dead
  band, its distribution valve's velocity limits and its gate limit, hit and left;
* the tables at their points and between them, through the steady state they set;
* the steady state at several operating points in each mode, and away from rated speed;
* tables out of order, an M that is neither 0 nor 1 and an initial power off the table are
  refused, in Python and by the FMU, naming the CON.
"""
from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from hydrofmu.backends.build import build_fmu
from hydrofmu.models.utility.wehgov import Wehgov, WehgovParameters
from hydrofmu.params import ParameterError
from test_ieeeg3 import Driven

GATE = [0.0, 0.2, 0.45, 0.75, 1.0]
FLOWG = [0.0, 0.18, 0.47, 0.80, 1.0]
FLOWP = [0.0, 0.08, 0.2, 0.32, 0.45, 0.58, 0.7, 0.82, 0.92, 1.05]
PMECH = [0.0, 0.0, 0.1, 0.22, 0.36, 0.5, 0.63, 0.76, 0.86, 0.95]
"""curved tables, a flat no-load part in the power table"""
CONS = {"M": 0.0, "R_PERM_GATE": 0.04, "R_PERM_PE": 0.0, "TPE": 0.3, "KP": 3.0, "KI": 1.5,
        "KD": 0.4, "TD": 0.15, "TP": 0.05, "TDV": 0.12, "TG": 0.3, "GTMXOP": 0.08,
        "GTMXCL": -0.12, "GMAX": 0.95, "GMIN": 0.05, "DTURB": 0.4, "TW": 1.3, "DB": 0.0015,
        "DPV": 0.02, "DICN": 0.03,
        **{f"GATE{i + 1}": v for i, v in enumerate(GATE)},
        **{f"FLOWG{i + 1}": v for i, v in enumerate(FLOWG)},
        **{f"FLOWP{i + 1}": v for i, v in enumerate(FLOWP)},
        **{f"PMECH{i + 1}": v for i, v in enumerate(PMECH)}, "Pm_0": 0.6}
"""every CON away from the defaults and from each other"""
MODES = {"gate": {"M": 0.0},
         "power": {"M": 0.0, "R_PERM_GATE": 0.0, "R_PERM_PE": 0.05},
         "pid": {"M": 1.0}}
"""OPAL-RT's three meaningful feedback combinations"""
H = 0.01  # s, the communication step


# ------------------------------------------------------------ the diagram, afresh
def table(x, xs, ys):
    """Linear through the points, the end segments extended beyond them."""
    if x < xs[0]:
        return ys[0] + (x - xs[0]) * (ys[1] - ys[0]) / (xs[1] - xs[0])
    if x > xs[-1]:
        return ys[-1] + (x - xs[-1]) * (ys[-1] - ys[-2]) / (xs[-1] - xs[-2])
    return float(np.interp(x, xs, ys))


def dead_band(e, db):
    return float(np.sign(e) * max(abs(e) - db, 0.0))


def flow_gate(c):
    """The flow-gate table's points (``c["flow_gate"]``: others, for a test that must fail)."""
    return c.get("flow_gate", (GATE, FLOWG))


def initial_state(c, pe, speed=1.0, dl=0.0):
    """The rest state for Pm_0 (head 1): q0 from the power table, G0 from the flow table,
    each inverted by root finding; the reference VAR(L) that holds it."""
    q0 = brentq(lambda q: table(q, FLOWP[1:], PMECH[1:]) - c["Pm_0"], FLOWP[1], FLOWP[-1],
                xtol=1e-15) if c["Pm_0"] > 0 else FLOWP[1]
    g0 = brentq(lambda g: table(g, GATE, FLOWG) - q0, GATE[0], GATE[-1], xtol=1e-15)
    ref = c["R_PERM_GATE"] * g0 + (c["R_PERM_PE"] * pe if c["M"] == 0 else 0.0) \
        + (speed - 1.0) - dl
    return np.array([pe, 0.0, g0, g0, 0.0, g0, q0]), ref


def diagram_signals(c, ref, x, speed, dl):
    """ERR, the dead band's output EPP and the PID output VAR(L+2) of the Governor Model."""
    pe_f, lag, integ = x[0], x[1], x[2]
    gate = x[5]

    def pid(epp):
        return c["KP"] * epp + c["KD"] / c["TD"] * (epp - lag) + integ

    def err(feedback):
        return ref + dl - (speed - 1.0) - feedback

    if c["M"] == 0:
        e = err(c["R_PERM_PE"] * pe_f + c["R_PERM_GATE"] * gate)
    else:  # the loop through the PID output, solved by root finding on ERR
        e = brentq(lambda e: e - err(c["R_PERM_GATE"] * pid(dead_band(e, c["DB"]))),
                   -10.0, 10.0, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    return e, dead_band(e, c["DB"]), pid(dead_band(e, c["DB"]))


def nonwindup(value, rate, low, high):
    if value >= high and rate > 0 or value <= low and rate < 0:
        return 0.0
    return rate


def diagram_rates(c, ref, x, speed, dl, pe):
    """STATE(K) .. STATE(K+5), the transducer and the flow, as PSS/E's drawings show them."""
    pe_f, lag, integ, pilot, valve, gate, q = x
    _, epp, pid = diagram_signals(c, ref, x, speed, dl)
    qss = max(table(gate, *flow_gate(c)), 1e-6)
    return [(pe - pe_f) / c["TPE"],
            (epp - lag) / c["TD"],
            nonwindup(integ, c["KI"] * epp, c["GMIN"] - c["DICN"], c["GMAX"] + c["DICN"]),
            nonwindup(pilot, (pid - pilot) / c["TP"], c["GMIN"] - c["DPV"],
                      c["GMAX"] + c["DPV"]),
            nonwindup(valve, (pilot - gate - valve) / c["TDV"], c["GTMXCL"] * c["TG"],
                      c["GTMXOP"] * c["TG"]),
            nonwindup(gate, valve / c["TG"], c["GMIN"], c["GMAX"]),
            (1.0 - (q / qss) ** 2) / c["TW"]]


def diagram_outputs(c, x, speed):
    gate, q = x[5], x[6]
    head = (q / max(table(gate, *flow_gate(c)), 1e-6)) ** 2
    return table(q, FLOWP, PMECH) * head - c["DTURB"] * (speed - 1.0) * gate, q, head, gate


def diagram_run(c, inputs, pe0):
    """The diagram's outputs and states at every communication point, the inputs
    ``inputs[n] = (speed, dl, pe)`` held over step n; solve_ivp restarted at each change."""
    x, ref = initial_state(c, pe0, inputs[0][0], inputs[0][1])
    outputs, states = [], []
    n, total = 0, len(inputs)
    while n < total:
        m = n
        while m < total and tuple(inputs[m]) == tuple(inputs[n]):
            m += 1
        speed, dl, pe = inputs[n]
        times = H * np.arange(n, m + 1)
        sol = solve_ivp(lambda t, y: diagram_rates(c, ref, y, speed, dl, pe),
                        (times[0], times[-1]), x, t_eval=times, method="RK45",
                        rtol=1e-10, atol=1e-12, max_step=0.05)
        for k in range(m - n):
            outputs.append(diagram_outputs(c, sol.y[:, k], inputs[n + k][0]))
            states.append(sol.y[:, k])
        x = sol.y[:, -1]
        n = m
    return np.array(outputs), np.array(states), ref


# ------------------------------------------------------------------ the FMU
@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory):
    """The native FMU with CONS as its start values (each test sets its own mode)."""
    return build_fmu("wehgov", tmp_path_factory.mktemp("wehgov"), CONS)


RUN_CONS = ("M", "R_PERM_GATE", "R_PERM_PE", "GMIN", "GMAX", "Pm_0")
"""the CONs a test changes from CONS"""


def fmu_run(path, c, inputs, sub=1):
    """mech_power, flow, head, gate and limit_flag of the FMU at every communication point,
    the inputs ``inputs[n] = (speed, dl, pe)`` held over step n (in ``sub`` FMU steps)."""
    speed, dl, pe = inputs[0]
    fmu = Driven(path, {**{k: c[k] for k in RUN_CONS}, "speed": speed, "load_ref_change": dl,
                        "elec_power": pe})
    flag = fmu.refs["limit_flag"]
    out = []
    try:
        for n, (speed, dl, pe) in enumerate(inputs):
            fmu.set({"speed": speed, "load_ref_change": dl, "elec_power": pe})
            out.append([*fmu.get("mech_power", "flow", "head", "gate"),
                        *fmu.fmu.getInteger([flag])])
            for k in range(sub):
                fmu.step(H / sub, n * sub + k)
    finally:
        fmu.close()
    return np.array(out)


def schedule(events, stop, start=(1.0, 0.0, 0.6)):
    """Inputs (speed, dl, pe) at every step from ``events``: {time: {index: value}}."""
    inputs, now = [], list(start)
    for n in range(int(round(stop / H))):
        for time, change in events.items():
            if abs(n * H - time) < H / 2:
                for i, v in change.items():
                    now[i] = v
        inputs.append(tuple(now))
    return inputs


SPEED, DL, PE = 0, 1, 2
SCENARIOS = {
    # speed inside the dead band (1.001: |ERR| = 0.001 < DB), then beyond it, then a load
    # reference step that drives the distribution valve onto GTMXOP TG and the gate onto GMAX
    # (0.02 / R_PERM_GATE = 0.5 of gate demanded), then one down onto GTMXCL TG, off GMAX
    "gate": ({1.0: {SPEED: 1.001}, 5.0: {SPEED: 0.996}, 20.0: {DL: 0.03},
              45.0: {DL: -0.015}}, 75.0),
    # the same through the electrical power (held: the loop is open, the integrator runs on):
    # a step of Pe inside the dead band (0.02 R_PERM_PE = 0.001), then beyond it, the load
    # reference steps, and at 52 s one that brings the error back inside the band
    "power": ({1.0: {PE: 0.62}, 5.0: {PE: 0.5}, 20.0: {DL: 0.03}, 45.0: {DL: -0.04},
               52.0: {DL: -0.005}}, 75.0),
    "pid": ({1.0: {SPEED: 1.001}, 5.0: {SPEED: 0.996}, 20.0: {DL: 0.03},
             45.0: {DL: -0.015}}, 75.0),
}


@pytest.mark.parametrize("mode", MODES)
def test_each_feedback_mode_is_the_diagram_through_dead_band_and_limits(fmu_path, mode):
    c = {**CONS, **MODES[mode]}
    events, stop = SCENARIOS[mode]
    inputs = schedule(events, stop)
    fmu = fmu_run(fmu_path, c, inputs)
    diagram, states, ref = diagram_run(c, inputs, 0.6)
    t = H * np.arange(len(inputs))
    # inside the dead band nothing moves, to the last bits
    quiet = (t > 1.0) & (t < 4.995)  # the speed leaves the band at t = 5 s
    assert np.max(np.abs(fmu[quiet, 3] - fmu[0, 3])) < 1e-14
    # every limit is hit and left (in the diagram's solution): the distribution valve on
    # GTMXOP TG and on GTMXCL TG, the gate on GMAX, the error beyond and back within DB
    valve, gate = states[:, 4], states[:, 5]
    for on in (valve >= c["GTMXOP"] * c["TG"] - 1e-9, valve <= c["GTMXCL"] * c["TG"] + 1e-9,
               gate >= c["GMAX"] - 1e-9):
        edges = np.diff(on.astype(int))
        assert on.any() and (edges == 1).any() and (edges == -1).any() and not on[-1]
    signals = np.array([diagram_signals(c, ref, x, *u[:2]) for x, u in zip(states, inputs)])
    e, pid = signals[:, 0], signals[:, 2]
    assert (np.abs(e[quiet]) < c["DB"]).all() and (np.abs(e) > c["DB"]).any()
    # limit_flag exactly where the PID output (the gate demanded) is beyond GMIN or GMAX, away
    # from its crossings (where the FMU's PID output, some 1e-4 off, may fall either side)
    beyond = (pid > c["GMAX"]) | (pid < c["GMIN"])
    clear = np.minimum(np.abs(pid - c["GMAX"]), np.abs(pid - c["GMIN"])) > 1e-3
    assert beyond.any() and np.array_equal(fmu[clear, 4] == 16, beyond[clear])
    # The FMU against the diagram. solve_ivp at rtol 1e-10 is exact to ~1e-9 between the
    # switches, and its step control finds them. The FMU's RK4 steps over them: where a
    # non-windup limit or the dead band switches inside a step, that step is first-order
    # accurate (the valve meets its limit at up to 0.7 pu/s, the gate its limit at GTMXOP),
    # and the gate, an integrator, keeps the error. At the communication step H = 0.01 s
    # (gate, flow, head, power) are off by up to (1.0e-4, 5.1e-5, 2.1e-4, 5.7e-5) pu in the
    # power mode, (3.6e-5, 8.7e-6, 4.2e-5, 2.7e-5) with gate and (7.4e-5, 3.5e-5, 1.2e-4,
    # 4.0e-5) with PID-output feedback; the head, (q/q_ss)^2, doubles the gate's error. With
    # steps ten times shorter the errors fall 50 to 200 times (at most 2.4e-6 on the head):
    # the FMU converges to the diagram; what is left at H is the steps over the switches.
    coarse = np.max(np.abs(fmu[:, :4] - diagram), axis=0)
    fine = fmu_run(fmu_path, c, inputs, sub=10)
    fine = np.max(np.abs(fine[:, :4] - diagram), axis=0)
    assert np.all(coarse < 3e-4) and np.all(fine < 5e-6)


def test_the_comparison_can_fail(fmu_path):
    """The diagram without the dead band, or with OpenIPSL's flow-gate table cut to its first
    two points (FLOWG = 0.9 G), is far from the FMU: the gate settles DB/R_PERM_GATE = 0.0375
    pu apart, the flow at the curved table's points apart."""
    inputs = schedule(SCENARIOS["gate"][0], 30.0)
    fmu = fmu_run(fmu_path, CONS, inputs)
    no_band, _, _ = diagram_run({**CONS, "DB": 0.0}, inputs, 0.6)
    assert np.max(np.abs(fmu[:, 3] - no_band[:, 3])) > 1e-2
    cut, _, _ = diagram_run({**CONS, "flow_gate": ([0.0, 0.2], [0.0, 0.18])}, inputs, 0.6)
    assert np.max(np.abs(fmu[:, 1] - cut[:, 1])) > 1e-2


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("pm0", [0.0, PMECH[2], 0.3, PMECH[5], 0.6, PMECH[8], 0.9])
def test_steady_state_and_tables_at_operating_points(fmu_path, mode, pm0):
    """Initialised at Pm_0 (table points and between them, the no-load flat part included),
    nothing moves; the flow and gate are the tables' inverses at Pm_0 (found here by root
    finding on the tables as np.interp draws them: equal to 1e-12), the head 1 and the
    power Pm_0."""
    c = {**CONS, **MODES[mode], "Pm_0": pm0, "GMIN": 0.0, "GMAX": 1.0}  # every gate of them
    inputs = [(1.0, 0.0, pm0)] * 500
    fmu = fmu_run(fmu_path, c, inputs)
    x0, _ = initial_state(c, pm0)
    assert np.max(np.abs(fmu[:, 0] - pm0)) < 1e-12
    assert np.max(np.abs(fmu[:, 1] - x0[6])) < 1e-12
    assert np.max(np.abs(fmu[:, 3] - x0[5])) < 1e-12
    assert np.max(np.abs(fmu[:, 2] - 1.0)) < 1e-12
    assert np.max(np.abs(fmu[:, :4] - fmu[0, :4])) < 1e-14 and not fmu[:, 4].any()
    if pm0 in PMECH[2:]:  # on a table point the flow is the point's
        assert fmu[0, 1] == pytest.approx(FLOWP[PMECH.index(pm0)], abs=1e-15)


@pytest.mark.parametrize("mode", MODES)
def test_steady_state_away_from_rated_speed(fmu_path, mode):
    """At speed 1.004 with a load reference change of 0.02 pu and Pe = 0.58, Pref holds the
    state: nothing moves (the power is Pm_0 less the damping DTURB dw G)."""
    c = {**CONS, **MODES[mode]}
    inputs = [(1.004, 0.02, 0.58)] * 1000
    fmu = fmu_run(fmu_path, c, inputs)
    x0, _ = initial_state(c, 0.58)
    assert np.max(np.abs(fmu[:, :4] - fmu[0, :4])) < 1e-14
    assert fmu[0, 0] == pytest.approx(0.6 - c["DTURB"] * 0.004 * x0[5], abs=1e-12)


def test_the_tables_between_and_beyond_their_points():
    """The model's tables against np.interp between the points, and the end segments
    extended beyond them (a flow above FLOWP10 after a gate opening, below GMIN's flow)."""
    model = Wehgov(WehgovParameters(**CONS))
    model.initialize((1.0, 0.0, 0.6))
    for gate in np.linspace(-0.1, 1.1, 121):
        q = max(table(gate, GATE, FLOWG), 1e-6) * 0.97  # head (1/0.97)^2
        x = (0.0, 0.0, 0.6, 0.6, 0.0, gate, q)
        power, flow, head, _, _ = model.output(x, (1.0, 0.0, 0.6))
        assert head == pytest.approx((q / max(table(gate, GATE, FLOWG), 1e-6)) ** 2, rel=1e-14)
        assert power == pytest.approx(table(q, FLOWP, PMECH) * head, rel=1e-13, abs=1e-15)


def test_tables_out_of_order_and_bad_records_are_refused(fmu_path, capfd):
    for change, message in (
            ({"GATE3": 0.15}, r"WEHGOV: GATE3 = 0.15 pu must be above GATE2 = 0.2 pu \(the "
                              r"gate points of the flow-gate table rise\)"),
            ({"FLOWG4": 0.4}, r"FLOWG4 = 0.4 pu must be at least FLOWG3 = 0.47 pu"),
            ({"FLOWP10": 0.92}, r"FLOWP10 = 0.92 pu must be above FLOWP9 = 0.92 pu"),
            ({"PMECH2": -0.1}, r"PMECH2 = -0.1 pu must be at least PMECH1 = 0.0 pu"),
            ({"M": 0.5}, r"M = 0.5 must be 0 \(gate and power feedback\) or 1"),
            ({"Pm_0": 0.96}, r"Pm_0 = 0.96 pu must lie within \[PMECH1, PMECH10\] = "
                             r"\[0.0, 0.95\] pu"),
            ({"GMAX": 0.6}, r"the gate that Pm_0 = 0.6 pu needs = 0.633916 pu must lie "
                            r"within \[GMIN, GMAX\] = \[0.05, 0.6\] pu")):
        with pytest.raises(ParameterError, match=message):
            WehgovParameters(**{**CONS, **change})
        # the FMU says the same at initialisation (fmi2Error, its log), and does not crash
        capfd.readouterr()
        with pytest.raises(FMICallException):
            Driven(fmu_path, change).close()
        logged = capfd.readouterr()  # fmpy's logger prints to stdout; after a CoSimulation
        assert re.search(message, logged.out + logged.err)  # in this process, to stderr


def test_the_defaults_are_the_appendix_plants_hygov_turbine():
    """The default tables are HYGOV's turbine for the Appendix plant: the same power, flow and
    head at any gate and flow (the identity flow-gate table, the straight power line)."""
    from hydrofmu.models.utility.hygov import Hygov

    wehgov, hygov = Wehgov(), Hygov()
    wehgov.initialize(Wehgov.default_inputs())
    hygov.initialize(Hygov.default_inputs())
    for gate, q in ((0.9, 0.9), (0.5, 0.55), (0.3, 0.2), (1.0, 1.04)):
        ours = wehgov.output((0.0, 0.0, gate, gate, 0.0, gate, q), (1.0, 0.0, 0.9))
        theirs = hygov.output((0.0, gate, gate, q), (1.0, 0.0))
        assert ours[:3] == pytest.approx(theirs[:3], rel=1e-12)
    assert dataclasses.asdict(WehgovParameters())["Pm_0"] == Hygov().p.Pm_0
