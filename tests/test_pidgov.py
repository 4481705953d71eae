"""PSS/E's PIDGOV (hydrofmu/models/utility/pidgov.py) as a native FMU, against its block diagram
transcribed afresh here and integrated with scipy's solve_ivp at tight tolerance:

* both feedback flags (ICON M = 1, the gate; M = 0, the electrical power, driven here as an
  input), through speed and power steps that drive the gate onto its velocity limits, onto
  GMAX and GMIN and off again, across the curve's points G1 and G2;
* the PI integrator winding up while the gate is held (the diagram limits only the gate), which
  is what makes the gate leave a limit late;
* the steady state at several initial powers for both flags (on each segment of the curve and
  at the gate limits), and at a speed away from 1 with a load reference change;
* bad records refused with a message naming the value.

The transcription realises the blocks otherwise than the model does: the PI integrator as the
integral of its input (PSID's x_g2), the derivative KD s/(1 + s TA) as (KD/TA) (u - z) with
z a lag of u, the water column (1 - s Tz)/(1 + s Tz/2) as 3 v - 2 Pg with v a lag of Pg, and
the gate's limit by stopping the integration where the gate meets it and restarting it there.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydrofmu.backends.build import build_fmu
from hydrofmu.models.utility.pidgov import PidgovParameters
from hydrofmu.params import ParameterError
from test_ieeeg3 import Driven

CONS = {"RPERM": 0.04, "TREG": 0.05, "KP": 3.0, "KI": 2.0, "KD": 0.2, "TA": 0.2, "TB": 0.5,
        "DTURB": 0.3, "G0": 0.1, "G1": 0.4, "P1": 0.3, "G2": 0.8, "P2": 0.75, "P3": 1.0,
        "GMAX": 0.95, "GMIN": 0.15, "ATW": 1.2, "TW": 1.5, "VELMAX": 0.03, "VELMIN": -0.05,
        "Pm_0": 0.5}
"""every CON away from the defaults and from each other (the curve's slopes 1, 1.125 and 1.25;
closing faster than opening); each test sets its own M and Pm_0"""
H = 0.01  # s, the communication step


def curve(c, gate):
    """PSS/E's gate-power curve: (G0, 0), (G1, P1), (G2, P2), (1, P3), linear between, 0 below
    G0, the last segment beyond 1."""
    points_g = [c["G0"], c["G1"], c["G2"], 1.0]
    points_p = [0.0, c["P1"], c["P2"], c["P3"]]
    if gate <= points_g[0]:
        return 0.0
    for k in (1, 2, 3):
        if gate <= points_g[k] or k == 3:
            slope = (points_p[k] - points_p[k - 1]) / (points_g[k] - points_g[k - 1])
            return points_p[k - 1] + slope * (gate - points_g[k - 1])


def curve_inverse(c, power):
    lo, hi = c["G0"], 1.5
    for _ in range(200):  # bisection: the curve rises
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if curve(c, mid) < power else (lo, mid)
    return 0.5 * (lo + hi)


class Diagram:
    """PSS/E's PIDGOV diagram: Pref - (M ? gate : PELEC) -> RPERM/(1 + s TREG) -> - dw ->
    [(KP + KI/s) -> 1/(1 + s TA)] + [KD s/(1 + s TA)] -> 1/(1 + s TA) -> - gate -> 1/TB ->
    VELMIN..VELMAX -> 1/s within GMIN..GMAX -> curve -> (1 - s Tz)/(1 + s Tz/2) - DTURB dw.

    ``held_integrator`` stops the PI integrator while the gate is held on a limit (a reading
    the diagram does not draw), to show the test sees the difference."""

    def __init__(self, c, M, held_integrator=False):
        self.c, self.M, self.held = c, M, held_integrator
        gate = curve_inverse(c, c["Pm_0"])
        self.gate0 = gate
        # at rest (dw = 0, the PID input 0): the PI integral gives the gate
        self.x = np.array([0.0, gate / c["KI"], gate, 0.0, gate, gate, c["Pm_0"]])
        self.pref = gate if M else None  # for M = 0 set from the first elec_power

    def rhs(self, t, x, dw, dl, pe):
        c = self.c
        droop, integral, lag1, z, lag2, gate, v = x
        feedback = gate if self.M else pe
        u = droop - dw
        servo = (lag2 - gate) / c["TB"]
        velocity = min(max(servo, c["VELMIN"]), c["VELMAX"])
        on_limit = (gate >= c["GMAX"] and velocity > 0) or (gate <= c["GMIN"] and velocity < 0)
        pi = c["KP"] * u + c["KI"] * integral
        d = c["KD"] / c["TA"] * (u - z)
        tz = c["ATW"] * c["TW"]
        pg = curve(c, min(max(gate, c["GMIN"]), c["GMAX"]))
        return [(c["RPERM"] * (self.pref + dl - feedback) - droop) / c["TREG"],
                0.0 if (self.held and on_limit) else u,
                (pi - lag1) / c["TA"], (u - z) / c["TA"], (lag1 + d - lag2) / c["TA"],
                0.0 if on_limit else velocity, (pg - v) / (0.5 * tz)]

    def outputs(self, x, dw):
        c = self.c
        gate = min(max(x[5], c["GMIN"]), c["GMAX"])
        return 3.0 * x[6] - 2.0 * curve(c, gate) - c["DTURB"] * dw, gate

    def run(self, t, inputs):
        """Power and gate at the times ``t`` (a grid of H), inputs (dw, dl, pe) held from
        each grid point to the next (as the FMU's master holds them)."""
        c = self.c
        if self.pref is None:
            self.pref = inputs[0][2]
        states = [self.x]
        changes = [0] + [n for n in range(1, len(t)) if inputs[n] != inputs[n - 1]]
        for start, stop in zip(changes, changes[1:] + [len(t) - 1]):
            args = inputs[start]
            t0 = t[start]
            while t0 < t[stop] - 1e-12:
                # stop where the gate meets a limit, to restart on it exactly

                def hit(_, x, bound):
                    return x[5] - bound
                events = []
                for bound in (c["GMAX"], c["GMIN"]):
                    if abs(self.x[5] - bound) > 1e-13:
                        event = (lambda b: lambda s, x, *a: hit(s, x, b))(bound)
                        event.terminal = True
                        events.append(event)
                grid = t[(t > t0 + 1e-12) & (t <= t[stop] + 1e-12)]
                sol = solve_ivp(self.rhs, (t0, t[stop]), self.x, args=args, method="DOP853",
                                rtol=1e-11, atol=1e-13, t_eval=grid, events=events,
                                max_step=0.1)
                states += list(sol.y.T)
                self.x = sol.y[:, -1] if sol.status == 0 else sol.y_events[
                    [k for k, e in enumerate(sol.y_events) if len(e)][0]][0]
                self.x = self.x.copy()
                if sol.status == 1:  # on a limit: exactly there
                    self.x[5] = min(max(self.x[5], c["GMIN"]), c["GMAX"])
                    self.x[5] = c["GMAX"] if abs(self.x[5] - c["GMAX"]) < 1e-9 else c["GMIN"]
                    t0 = sol.t_events[[k for k, e in enumerate(sol.t_events) if len(e)][0]][0]
                else:
                    t0 = t[stop]
        # the outputs at each point from the inputs set there (the power feeds dw through)
        return np.array([self.outputs(x, u[0]) for x, u in zip(states, inputs)])


@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory):
    return build_fmu("pidgov", tmp_path_factory.mktemp("pidgov"), {**CONS, "M": 1.0})


def _run(path, M, inputs, pm0=CONS["Pm_0"]):
    """mech_power, gate, limit_flag at every step, inputs[n] = (dw, dl, pe) held over step n."""
    dw, dl, pe = inputs[0]
    fmu = Driven(path, {"M": float(M), "Pm_0": pm0, "speed": 1.0 + dw, "load_ref_change": dl,
                        "elec_power": pe})
    flag = fmu.refs["limit_flag"]
    out = []
    try:
        for n, (dw, dl, pe) in enumerate(inputs):
            fmu.set({"speed": 1.0 + dw, "load_ref_change": dl, "elec_power": pe})
            out.append([*fmu.get("mech_power", "gate"), *fmu.fmu.getInteger([flag])])
            fmu.step(H, n)
    finally:
        fmu.close()
    return np.array(out)


def _inputs(t, steps, pe=0.5):
    """(dw, dl, pe) at each time: ``steps`` is [(time, dw, dl, pe)], each held from its time."""
    value, out, k = (0.0, 0.0, pe), [], 0
    for time in t:
        while k < len(steps) and time >= steps[k][0] - 1e-9:
            value = steps[k][1:]
            k += 1
        out.append(value)
    return out


SCENARIOS = {
    # gate feedback: a speed fall of 0.02 pu asks 0.5 pu more gate (beyond GMAX), a rise of
    # 0.02 pu 0.5 pu less (beyond GMIN); each returns, and the gate comes off its limit; then
    # a load reference change of 0.1 pu
    1: [(1.0, -0.02, 0.0, 0.5), (40.0, 0.0, 0.0, 0.5), (60.0, 0.02, 0.0, 0.5),
        (95.0, 0.0, 0.0, 0.5), (115.0, 0.0, 0.1, 0.5)],
    # power feedback, the power an input (no loop through the gate): the PI integrates the
    # speed error until the gate meets GMAX, winds up there, is brought off by the opposite
    # error and on to GMIN; a fall of the electrical power and a load reference change bring
    # it off again
    0: [(1.0, -0.01, 0.0, 0.5), (30.0, 0.0, 0.0, 0.5), (40.0, 0.03, 0.0, 0.5),
        (60.0, 0.0, 0.0, 0.5), (80.0, 0.0, 0.0, 0.45), (95.0, 0.0, 0.25, 0.45),
        (110.0, 0.0, 0.0, 0.45)],
}


@pytest.mark.parametrize("M", [1, 0])
def test_limits_hit_and_left_as_the_diagram(fmu_path, M):
    t = np.arange(0.0, 140.0 + H / 2, H)
    inputs = _inputs(t, SCENARIOS[M])
    fmu = _run(fmu_path, M, inputs)
    diagram = Diagram(CONS, M).run(t, inputs)
    gate = fmu[:, 1]
    # the scenario does what it says: both gate limits hit and left, the velocity limits
    # reached, the curve's points G1 and G2 passed
    for bound in (CONS["GMAX"], CONS["GMIN"]):
        on = np.abs(gate - bound) < 1e-12
        assert on.any() and not on[-1]
    rates = np.diff(gate) / H
    assert rates.max() == pytest.approx(CONS["VELMAX"], abs=1e-9)
    assert rates.min() == pytest.approx(CONS["VELMIN"], abs=1e-9)
    assert gate.min() < CONS["G1"] < CONS["G2"] < gate.max()
    assert np.any(fmu[:, 2] == 16.0) and fmu[-1, 2] == 0.0
    # What is left is the FMU's RK4 (sub-steps of H = 0.01 s against TREG = 0.05 s and
    # TA = 0.2 s) against the diagram's solve_ivp at rtol 1e-11. Away from the limits that is
    # (H/T)^4-small (below 1e-6 pu). The largest error is at the step in which the gate meets
    # GMAX or GMIN: RK4's later stages, beyond the limit, see the gate held (rate 0), so that
    # step is first-order, the gate short of the diagram's by up to |rate| H/6 = 8e-5 pu at
    # VELMIN (measured 8.2e-6 pu for M = 1 at t = 87.89 s, where the gate meets GMIN at some
    # 0.03 pu/s; 5e-8 for M = 0), which the water column turns into up to 2.3 times that on
    # the power (3 v - 2 Pg, the curve's slope 1.125; measured 1.6e-5 and 2.0e-6 pu). It lasts
    # one step: the gate is on the limit after it.
    assert np.max(np.abs(fmu[:, 1] - diagram[:, 1])) < 2e-5
    assert np.max(np.abs(fmu[:, 0] - diagram[:, 0])) < 4e-5
    # the test can fail: the PI integrator held on the gate limits (not PSS/E's diagram)
    # leaves GMAX at once when the speed returns, seconds before the wound-up one (up to 60 s)
    first = t <= 60.0
    held = Diagram(CONS, M, held_integrator=True).run(t[first], inputs[:first.sum()])
    assert np.max(np.abs(fmu[first, 1] - held[:, 1])) > 1e-2


@pytest.mark.parametrize("M", [1, 0])
@pytest.mark.parametrize("pm0", [0.05, 0.3, 0.5, 0.75, 0.9375])
def test_steady_state_at_its_operating_points(fmu_path, M, pm0):
    """Initialised at rated speed at powers on each segment of the curve, at its points and at
    GMAX (0.9375 = the power at 0.95), nothing moves for 20 s: the power stays at Pm_0 to
    rounding (3 x_w - 2 Pg), the gate at the curve's inverse, and no flag is set."""
    inputs = [(0.0, 0.0, pm0)] * 2000
    fmu = _run(fmu_path, M, inputs, pm0)
    assert np.max(np.abs(fmu[:, 0] - pm0)) < 1e-14
    assert np.max(np.abs(fmu[:, 1] - curve_inverse(CONS, pm0))) < 1e-12
    assert np.ptp(fmu[:, 1]) == 0.0 and np.all(fmu[:, 2] == 0.0)


@pytest.mark.parametrize("M", [1, 0])
def test_steady_state_away_from_rated_speed(fmu_path, M):
    """At speed 1.003 with a load reference change of 0.05 pu, Pref is set to hold Pm_0 there
    (the droop filter carries the speed deviation): nothing moves; the power is Pm_0 less the
    turbine damping DTURB dw."""
    inputs = [(0.003, 0.05, 0.62)] * 2000
    fmu = _run(fmu_path, M, inputs, 0.6)
    assert np.max(np.abs(fmu[:, 0] - (0.6 - CONS["DTURB"] * 0.003))) < 1e-13
    assert np.ptp(fmu[:, 1]) < 1e-14


def test_bad_records_are_refused_naming_the_value():
    with pytest.raises(ParameterError, match=r"PIDGOV: M = 0.5 must be 0 .* or 1"):
        PidgovParameters(**{**CONS, "M": 0.5}).check_consistency()
    with pytest.raises(ParameterError, match=r"gates must rise, 0 <= G0 < G1 < G2 < 1; got "
                                             r"G0 = 0.1, G1 = 0.0, G2 = 0.0"):
        PidgovParameters(**{**CONS, "G1": 0.0, "P1": 0.0, "G2": 0.0}).check_consistency()
    with pytest.raises(ParameterError, match=r"powers must rise, 0 < P1 < P2 < P3; got "
                                             r"P1 = 0.3, P2 = 0.75, P3 = 0.7"):
        PidgovParameters(**{**CONS, "P3": 0.7}).check_consistency()
    with pytest.raises(ParameterError, match=r"the gate that Pm_0 = 0.99 pu needs on the curve "
                                             r"= 0.992 pu must lie within \[GMIN, GMAX\]"):
        PidgovParameters(**{**CONS, "Pm_0": 0.99}).check_consistency()
    with pytest.raises(ParameterError, match=r"Pm_0 = -0.1 pu must be at least 0"):
        PidgovParameters(**{**CONS, "Pm_0": -0.1}).check_consistency()
    for name in ("TREG", "TA", "TB"):
        with pytest.raises(ParameterError, match=name):
            PidgovParameters(**{**CONS, name: 0.0})
