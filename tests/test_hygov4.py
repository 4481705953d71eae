"""PSLF's hygov4 (hydrofmu/models/utility/hygov4.py) as a native FMU, against its block diagram
written afresh here as a hybrid ODE with the water column in SI units (m3/s, m), integrated by
scipy's solve_ivp at tight tolerance with an event at every switch of a limit's mode:

* a run that makes every part count (Francis/Pelton curve, Trate other than MBASE, Hdam1,
  both dead bands, Qnl, Dturb): the gate servo opens at its velocity limit Uo onto Pmax and is
  held there without wind-up, leaves it closing at Uc with the backlash's play taken up on the
  way back, sees a speed step beyond the dead band db1 and one inside it, then is driven onto
  Pmin and off it; limit_flag says when a position limit holds the gate;
* the same as model exchange (CVode locating the switches), over the first 50 s;
* with the gate held at Pmax the flow is the exact solution of the water column,
  q = sqrt(H) Pgv tanh(...) (hygov4 has no surge tank: one column, no mass oscillation);
* the steady state at several initial powers (and at an initial speed away from 1 with a load
  reference change) is the one the diagram gives, with the curve inverted here by numpy;
* what the model refuses (the Kaplan blade, Eps, a falling curve, an initial gate beyond the
  limits), in Python and in the C FMU alike.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy.integrate import solve_ivp

from hydrofmu.backends.build import build_fmu
from hydrofmu.master.cosim import CoSimulation, SimulationError
from hydrofmu.models.utility.hygov4 import Hygov4Parameters
from hydrofmu.params import ParameterError
from test_ieeeg3 import Driven

FRANCIS = {"Gv0": 0.1, "Pgv0": 0.0, "Gv1": 0.4, "Pgv1": 0.42, "Gv2": 0.5, "Pgv2": 0.56,
           "Gv3": 0.7, "Pgv3": 0.8, "Gv4": 0.8, "Pgv4": 0.9, "Gv5": 0.9, "Pgv5": 0.97}
"""CGMES GovHydro4's Francis/Pelton curve"""
CONS = {"Trate": 80.0, "Tg": 0.4, "Tp": 0.05, "Uo": 0.1, "Uc": -0.08, "Pmax": 0.95,
        "Pmin": 0.15, "Rperm": 0.05, "Rtemp": 0.3, "Tr": 5.0, "Tw": 1.6, "At": 1.1,
        "Dturb": 0.5, "Hdam": 1.0, "Qnl": 0.05, "db1": 0.03, "db2": 0.8, **FRANCIS,
        "Hdam1": 1.05, "MBASE": 100.0, "fnom": 60.0, "Pm_0": 0.45}
"""every parameter away from its default and from the others; the dead bands 0.0005 pu of
speed and 0.01 pu of gate"""
H = 0.01  # s, the communication step


# ------------------------------------------------------------ the diagram, written afresh

L, AREA, GRAVITY, HEAD_BASE = 400.0, 10.0, 9.81, 120.0
"""an SI water column: length m, area m2, m/s2 and the head base m"""


class Diagram:
    """PSLF hygov4's diagram with the water column in SI units. Governor states: pilot x_p,
    servo G, gate after the backlash Gv, dashpot output y_d (dy_d/dt = Rtemp dGv/dt - y_d/Tr,
    the block Rtemp Tr s/(1 + Tr s) of Gv); the flow Q in m3/s. The non-windup servo limit and
    the backlash are modes switched by solve_ivp events."""

    def __init__(self, c):
        self.c = c
        self.base = c["Trate"] if c["Trate"] > 0 else c["MBASE"]
        self.head_m = (c["Hdam1"] if c["Hdam1"] > 0 else c["Hdam"]) * HEAD_BASE
        self.q_base = c["Tw"] * GRAVITY * AREA * HEAD_BASE / L  # Tw = L Qb / (g A hb)
        self.band = c["db1"] / c["fnom"]
        self.play = c["db2"] / self.base
        gates = [c[f"Gv{k}"] for k in range(6)]
        powers = [c[f"Pgv{k}"] for k in range(6)]
        if not any(gates + powers):
            gates, powers = [0.0, 1.0], [0.0, 1.0]
        elif gates[-1] < 1.0:
            gates, powers = gates + [1.0], powers + [1.0]
        self.gates, self.powers = np.array(gates), np.array(powers)

    def curve(self, gv):
        """Pgv of a gate, the end segments extended."""
        g, p = self.gates, self.powers
        if gv <= g[1]:
            return p[0] + (p[1] - p[0]) / (g[1] - g[0]) * (gv - g[0])
        if gv >= g[-2]:
            return p[-2] + (p[-1] - p[-2]) / (g[-1] - g[-2]) * (gv - g[-2])
        return float(np.interp(gv, g, p))

    def dead_band(self, speed):
        dw = speed - 1.0
        return math.copysign(max(abs(dw) - self.band, 0.0), dw)

    def start(self, speed, dl):
        """The rest state and Pref: flow from Pm_0 (head H at rated speed), the gate through
        the curve's inverse."""
        c = self.c
        h = self.head_m / HEAD_BASE
        q = c["Pm_0"] * c["MBASE"] / self.base / (c["At"] * h) + c["Qnl"]
        gate = float(np.interp(q / math.sqrt(h), self.powers, self.gates))
        self.pref = c["Rperm"] * gate + self.dead_band(speed) - dl
        return np.array([0.0, gate, gate, 0.0, q * self.q_base])

    def rhs(self, y, speed, dl, servo, lash):
        c = self.c
        pilot, g, gv, yd, flow = y
        error = self.pref + dl - self.dead_band(speed) - c["Rperm"] * gv - yd
        rate = min(max(pilot / c["Tg"], c["Uc"]), c["Uo"])
        dg = rate if servo == "free" else 0.0
        dgv = dg if lash != "free" or self.play == 0.0 else 0.0  # no play: Gv = G
        head = HEAD_BASE * (flow / (self.q_base * self.curve(gv))) ** 2
        return [(error - pilot) / c["Tp"], dg, dgv, c["Rtemp"] * dgv - yd / c["Tr"],
                GRAVITY * AREA / L * (self.head_m - head)]

    def outputs(self, y, speed):
        """mech_power (machine base), flow, head (pu), gate Gv."""
        c = self.c
        q = y[4] / self.q_base
        h = (q / self.curve(y[2])) ** 2
        mw = self.base * (c["At"] * h * (q - c["Qnl"]) - c["Dturb"] * (speed - 1.0) * y[2])
        return [mw / c["MBASE"], q, h, y[2]]

    def events(self, servo, lash):
        """(event, new servo mode, new lash mode) of each switch possible in these modes."""
        c = self.c
        found = []

        def add(function, direction, new_servo, new_lash):
            function.terminal, function.direction = True, direction
            found.append((function, new_servo, new_lash))

        if servo == "free":
            add(lambda t, y: y[1] - c["Pmax"], 1, "max", lash)
            add(lambda t, y: y[1] - c["Pmin"], -1, "min", lash)
        elif servo == "max":
            add(lambda t, y: y[0], -1, "free", "free")  # the servo leaves Pmax, closing
        else:
            add(lambda t, y: y[0], 1, "free", "free")
        if self.play == 0.0:
            pass
        elif lash == "free":
            add(lambda t, y: y[1] - y[2] - self.play, 1, servo, "up")
            add(lambda t, y: y[1] - y[2] + self.play, -1, servo, "down")
        elif servo == "free":  # taken up: the gate follows until the servo reverses
            add(lambda t, y: y[0], -1 if lash == "up" else 1, servo, "free")
        return found

    def run(self, times, speeds, dls):
        """Outputs and the servo mode at each time; speeds[n], dls[n] held from times[n]."""
        y = self.start(speeds[0], dls[0])
        servo, lash = "free", "free"  # at rest: the backlash centred, no limit held
        out, modes = [], []
        edges = np.flatnonzero(np.diff(speeds) != 0.0) + 1
        edges = np.union1d(edges, np.flatnonzero(np.diff(dls) != 0.0) + 1)
        for first, last in zip(np.r_[0, edges], np.r_[edges, len(times) - 1]):
            t0, t1, speed, dl = times[first], times[last], speeds[first], dls[first]
            grid = times[first:last + (last == len(times) - 1)]
            while True:
                found = self.events(servo, lash)
                sol = solve_ivp(lambda t, y: self.rhs(y, speed, dl, servo, lash), (t0, t1), y,
                                method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True,
                                events=[f for f, _, _ in found], max_step=0.05)
                fired = [k for k, te in enumerate(sol.t_events) if len(te)]
                t_end = sol.t[-1]
                for t in grid[(grid >= t0) & (grid <= t_end) if not fired else
                              (grid >= t0) & (grid < t_end)]:
                    out.append(self.outputs(sol.sol(t), speed))
                    modes.append(servo)
                y = sol.y[:, -1].copy()
                if not fired:
                    break
                _, servo, lash = found[fired[0]]
                if servo == "max":
                    y[1] = self.c["Pmax"]
                elif servo == "min":
                    y[1] = self.c["Pmin"]
                t0 = t_end
                grid = grid[grid >= t0]
        return np.array(out), np.array(modes)


# ------------------------------------------------------------------------------ the FMU

@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory):
    return build_fmu("hygov4", tmp_path_factory.mktemp("hygov4"), CONS)


def _run(path, speeds, dls, start=None):
    """mech_power, flow, head, gate and limit_flag of the FMU at every communication point,
    speeds[n] and dls[n] held over step n."""
    fmu = Driven(path, {**(start or {}), "speed": float(speeds[0]),
                        "load_ref_change": float(dls[0])})
    flag = fmu.refs["limit_flag"]
    out = []
    try:
        for n, (speed, dl) in enumerate(zip(speeds, dls)):
            fmu.set({"speed": float(speed), "load_ref_change": float(dl)})
            out.append([*fmu.get("mech_power", "flow", "head", "gate"),
                        *fmu.fmu.getInteger([flag])])
            fmu.step(H, n)
    finally:
        fmu.close()
    return np.array(out)


def _held(times, changes):
    """The input held at each time from a list of (time, value), the first at time 0."""
    values = np.empty_like(times)
    for t, value in changes:
        values[times >= t - 1e-9] = value
    return values


def limits_run_dls(times):
    """The load reference of the limits run: +0.3 pu at 1 s (onto Pmax), -0.01 at 15 s."""
    return _held(times, [(0.0, 0.0), (1.0, 0.3), (15.0, -0.01)])


@pytest.fixture(scope="module")
def limits_run(fmu_path):
    times = np.arange(0.0, 130.0 + H / 2, H)
    speeds = _held(times, [(0.0, 1.0), (40.0, 1.003), (60.0, 0.9997), (80.0, 1.05),
                           (100.0, 1.0)])
    dls = limits_run_dls(times)
    reference, modes = Diagram(CONS).run(times, speeds, dls)
    return times, speeds, _run(fmu_path, speeds, dls), reference, modes


def test_the_limits_hit_and_left_are_the_diagrams(limits_run):
    times, speeds, fmu, reference, modes = limits_run
    gate, pmax, pmin = reference[:, 3], CONS["Pmax"], CONS["Pmin"]
    play = CONS["db2"] / CONS["Trate"]
    # The run reaches what it is meant to: Pmax held from 5.8 s and left at 15.1 s, Pmin held
    # from 85.9 s and left at 100.1 s, the opening at Uo (over 4 s) and the closing at Uc
    # (over 1.3 s in all), the gate a play behind the servo.
    assert {"max", "min", "free"} <= set(modes) and modes[-1] == "free"
    rate = np.diff(gate) / H
    assert np.sum(np.isclose(rate, CONS["Uo"], rtol=1e-9)) > 400
    assert np.sum(np.isclose(rate, CONS["Uc"], rtol=1e-9)) > 100
    assert rate.max() < CONS["Uo"] * (1 + 1e-9) and rate.min() > CONS["Uc"] * (1 + 1e-9)
    assert np.allclose(gate[modes == "max"], pmax - play, atol=1e-12)
    assert np.allclose(gate[modes == "min"], pmin + play, atol=1e-12)
    paused = (times > 15.0) & (times < 15.0 + 2 * play / -CONS["Uc"] - 0.05)
    assert np.ptp(gate[paused]) == 0.0  # the play taken up on reversal: the gate waits
    # The FMU against the diagram. Tolerance: the FMU's RK4 (10 ms) steps over the switches
    # (velocity limits, position limits, backlash) inside a step, which the reference locates
    # exactly: measured 9.1e-6 pu on the gate, 3.1e-5 on the power (at the opening's velocity
    # limit, through the water column's inverse response), 1.2e-5 on the flow and 2.0e-4 on
    # the head (on Pmin, where the curve's gate is 0.07: h = (q/Pgv)^2 magnifies); with 2.5 ms
    # steps 1.1e-6, 5.0e-6, 1.5e-6 and 7.9e-6: the error is the stepping over the switches.
    for k, (name, bound) in enumerate((("mech_power", 6e-5), ("flow", 3e-5), ("head", 4e-4),
                                       ("gate", 2e-5))):
        error = np.max(np.abs(fmu[:, k] - reference[:, k]))
        assert error < bound, (name, error)
    # limit_flag: 16 while a position limit holds the servo (the pilot pushing beyond it),
    # switching within a step of the reference's mode.
    held = np.isin(modes, ("max", "min"))
    mismatch = np.flatnonzero((fmu[:, 4] == 16) != held)
    assert len(mismatch) <= 4, times[mismatch]
    # Both dead bands count: the diagram without either differs from the FMU by far more than
    # the tolerance (the gate by 4.4e-3 without db1, 1.0e-2 without db2).
    for name, until in (("db1", 80.0), ("db2", 40.0)):
        part = times < until
        without, _ = Diagram({**CONS, name: 0.0}).run(times[part], speeds[part],
                                                       limits_run_dls(times[part]))
        assert np.max(np.abs(without[:, 3] - fmu[part, 3])) > 1e-3, name


def test_model_exchange_locates_the_limits_and_the_backlash(fmu_path, limits_run):
    """The same FMU as model exchange (CVode, events at the switches) over the first 50 s of
    the limits run (onto Pmax at Uo, off it, the play taken up both ways): against the diagram
    within 1e-5 (measured 4.3e-6 pu on the power, 6.8e-8 on the gate; before the backlash
    counted as taken up within 1e-6 of its play, rounding made it chatter: over 10 minutes)."""
    times, speeds, _, reference, _ = limits_run
    part = times <= 50.0 + H / 2
    times, speeds, dls = times[part], speeds[part], limits_run_dls(times[part])
    rows = []
    for t in (0.0, 1.0, 15.0, 40.0):
        i = np.searchsorted(times, t - 1e-9)
        if i:
            rows.append((t, speeds[i - 1], dls[i - 1]))
        rows.append((t, speeds[i], dls[i]))
    rows.append((50.0, speeds[-1], dls[-1]))
    held = np.array(rows, dtype=[("time", float), ("speed", float), ("load_ref_change", float)])
    names = ["mech_power", "flow", "head", "gate"]
    me = simulate_fmu(str(fmu_path), fmi_type="ModelExchange", relative_tolerance=1e-10,
                      stop_time=50.0, output_interval=H, input=held, output=names)
    after = np.searchsorted(me["time"], times + 1e-9) - 1  # the side after an input step
    for k, name in enumerate(names):
        error = np.max(np.abs(me[name][after] - reference[part, k]))
        assert error < 1e-5, (name, error)


def test_with_the_gate_held_the_flow_is_the_water_columns_exact_solution(limits_run):
    """Servo at Pmax from about t = 5 s to 15 s: the curve's gate is constant, and
    Tw dq/dt = H - (q/Pgv)^2 has q = a Pgv tanh(atanh(q_0/(a Pgv)) + a (t - t_0)/(Pgv Tw)),
    a = sqrt(H) (from the FMU's own flow at the first held sample)."""
    times, _, fmu, reference, modes = limits_run
    held = np.flatnonzero(modes == "max")
    held = held[(times[held] < 15.0)][1:]
    gate = fmu[held[0], 3]
    assert np.ptp(fmu[held, 3]) == 0.0
    pgv = Diagram(CONS).curve(gate)
    a = math.sqrt(CONS["Hdam1"])
    t = times[held] - times[held[0]]
    exact = a * pgv * np.tanh(np.arctanh(fmu[held[0], 1] / (a * pgv)) + a * t / (pgv * CONS["Tw"]))
    # The FMU's flow is the Riccati solution with the gate held: rounding only.
    assert np.max(np.abs(fmu[held, 1] - exact)) < 1e-12
    assert exact[-1] - exact[0] > 1e-3  # the flow still moves: the check is not empty


@pytest.mark.parametrize("pm0", [0.15, 0.45, 0.7, 0.85])
def test_the_steady_state_is_the_diagrams_at_several_operating_points(fmu_path, pm0):
    """The FMU stays at the diagram's rest state: the flow from Pm_0 and the head, the gate
    through the curve's inverse, here at speed 1 and at 1.002 pu (beyond the dead band, with
    the load reference changed by 0.01 pu) where the damping lowers the power."""
    cons = {**CONS, "Pm_0": pm0}
    diagram = Diagram(cons)
    for speed, dl in ((1.0, 0.0), (1.002, 0.01)):
        times = np.arange(0.0, 20.0, H)
        speeds, dls = np.full_like(times, speed), np.full_like(times, dl)
        fmu = _run(fmu_path, speeds, dls, {"Pm_0": pm0})
        y = diagram.start(speed, dl)
        expected = diagram.outputs(y, speed)
        # Rest: nothing moves (rounding only), and the rest is the diagram's.
        assert np.max(np.ptp(fmu[:, :4], axis=0)) < 1e-12
        assert np.max(np.abs(fmu[0, :4] - expected)) < 1e-12
        if speed == 1.0:
            assert abs(fmu[0, 0] - pm0) < 1e-12
        assert np.all(fmu[:, 4] == 0)


@pytest.mark.parametrize("change, message", [
    ({"Bmax": 1.1276}, "Bmax = 1.1276: the Kaplan blade"),
    ({"Tblade": 0.5}, "Tblade = 0.5: the Kaplan blade"),
    ({"Bgv3": 0.667}, "Bgv3 = 0.667: the Kaplan blade"),
    ({"Eps": 0.01}, "Eps = 0.01 Hz: the intentional dead band's hysteresis"),
    ({"Pgv3": 0.5}, r"rise in gate and power from point 2 to point 3: \(0.5, 0.56\) to "
                    r"\(0.7, 0.5\)"),
    ({"Pgv5": 1.02}, r"from point 5 to point 6: \(0.9, 1.02\) to \(1.0, 1.0\)"),
    ({"Pm_0": 0.85, "Pmax": 0.8}, r"the gate that Pm_0 = 0.85 pu needs, 0.8\d+ pu, must lie "
                                  r"within \[Pmin, Pmax\] = \[0.15, 0.8\] pu"),
    ({"Pmin": 0.95}, "Pmin = 0.95 pu must be below Pmax = 0.95 pu"),
])
def test_what_the_model_refuses_python_and_c_alike(tmp_path, fmu_path, change, message):
    with pytest.raises(ParameterError, match=message):
        dataclasses.replace(Hygov4Parameters(**CONS), **change)
    # The C FMU refuses the same start values at initialisation with the same message.
    with CoSimulation({"hygov4": fmu_path}, {"hygov4": change}) as simulation:
        with pytest.raises(SimulationError, match=message):
            simulation.run(0.1, H)
