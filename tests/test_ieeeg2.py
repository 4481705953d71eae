"""PSS/E's IEEEG2 (hydrofmu/models/utility/ieeeg2.py) as a native FMU, against its block diagram
written afresh here with scipy.signal:

* the transfer function from speed to mechanical power while no limit binds,
  -K (1 + s T2) / ((1 + s T1)(1 + s T3)) (1 - s T4) / (1 + s T4/2), on a speed step and on a
  sinusoid, with parameters that make every CON count;
* the clamp hit and left: the gate is the unlimited governor's demand held in [PMIN, PMAX],
  the states go on unlimited (a plain clamp, no wind-up), limit_flag says so, and the power is
  the water column driven by that gate;
* the steady state at several initial powers Pm_0 (the limits included), and at an initial
  speed away from 1 with a load reference change;
* a zero time constant and an initial power outside the limits are refused.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from hydrofmu.backends.build import build_fmu
from hydrofmu.params import ParameterError
from hydrofmu.models.utility.ieeeg2 import Ieeeg2Parameters
from test_ieeeg3 import Driven

CONS = {"K": 25.0, "T1": 8.0, "T2": 2.0, "T3": 0.5, "PMAX": 0.9, "PMIN": 0.1, "T4": 1.2,
        "Pm_0": 0.5}
"""every CON away from the defaults and from each other (T2/T1 = 0.25: a transient gain of
6.25, a steady one of 25); each test sets its own Pm_0 at initialisation"""
H = 0.01  # s, the communication step


def _governor(cons=CONS):
    """Speed deviation -> governor output y = K (1 + s T2)/((1 + s T1)(1 + s T3))."""
    return ([cons["K"] * cons["T2"], cons["K"]],
            np.polymul([cons["T1"], 1.0], [cons["T3"], 1.0]))


def _water(t4, sign=-1.0):
    """Gate -> power, (1 - s T4)/(1 + s T4/2) (sign +1: the CGMES sign slip)."""
    return [sign * t4, 1.0], [0.5 * t4, 1.0]


def _speed_to_power(cons=CONS, sign=-1.0):
    num_g, den_g = _governor(cons)
    num_w, den_w = _water(cons["T4"], sign)
    return signal.lti(np.polymul(-np.asarray(num_g), num_w), np.polymul(den_g, den_w))


@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory):
    """The native FMU with CONS as its start values (Pm_0 is set at initialisation)."""
    return build_fmu("ieeeg2", tmp_path_factory.mktemp("ieeeg2"), CONS)


def _run(path, speeds, pm0, dl=0.0):
    """mech_power, gate and limit_flag of the FMU at every communication point, the speed
    ``speeds[n]`` held over step n (initialised at speeds[0])."""
    fmu = Driven(path, {"Pm_0": pm0, "speed": float(speeds[0]), "load_ref_change": dl})
    flag = fmu.refs["limit_flag"]
    out = []
    try:
        for n, speed in enumerate(speeds):
            fmu.set({"speed": float(speed)})
            out.append([*fmu.get("mech_power", "gate"), *fmu.fmu.getInteger([flag])])
            fmu.step(H, n)
    finally:
        fmu.close()
    return np.array(out)


def test_speed_to_power_is_ieeeg2s_transfer_function(fmu_path):
    """A 0.002 pu speed step at t = 1 s and a 0.001 pu sinusoid of 0.2 Hz, both well inside
    the limits from Pm_0 = 0.5 (the largest swing, 6.25 * 0.002 + 25 * 0.002 < 0.4)."""
    t = np.arange(0.0, 60.0, H)
    system = _speed_to_power()
    step = np.where(t >= 1.0, 0.002, 0.0)
    wave = 0.001 * np.sin(2 * np.pi * 0.2 * t)
    for dw in (step, wave):
        fmu = _run(fmu_path, 1.0 + dw, 0.5)
        # The speed is held over each step (zero-order hold), as scipy's lsim with interp=False
        # holds it: both see the same input, and the state-space solution is exact, so what is
        # left is the FMU's RK4 error with sub-steps of H = 0.01 s against time constants of
        # 0.5 s and more, (H/T)^4 ~ 1e-7 of the swing (some 0.05 pu) per unit time: 1e-7 pu.
        _, expected, _ = signal.lsim(system, dw, t, interp=False)
        assert np.all(fmu[:, 2] == 0.0)  # no limit binds
        assert np.max(np.abs(fmu[:, 0] - (0.5 + expected))) < 1e-7
        # the test can fail: the CGMES sign slip (1 + s T4) and a lead-lag without T2 are far
        for wrong in (_speed_to_power(sign=1.0), _speed_to_power({**CONS, "T2": 0.0})):
            _, other, _ = signal.lsim(wrong, dw, t, interp=False)
            assert np.max(np.abs(fmu[:, 0] - (0.5 + other))) > 1e-4


def test_the_clamp_is_hit_and_left_without_wind_up(fmu_path):
    """From Pm_0 = 0.7, the speed falls by 0.01 pu at t = 1 s (a demand of 0.7 + 0.25 in the
    end, beyond PMAX = 0.9) and returns at t = 40 s (the demand falls back below PMAX)."""
    t = np.arange(0.0, 100.0, H)
    dw = np.where((t >= 1.0) & (t < 40.0), -0.01, 0.0)
    fmu = _run(fmu_path, 1.0 + dw, 0.7)
    _, y, _ = signal.lsim(signal.lti(*_governor()), dw, t, interp=False)
    demand = 0.7 - y
    gate = np.clip(demand, CONS["PMIN"], CONS["PMAX"])
    beyond = (demand > CONS["PMAX"]) | (demand < CONS["PMIN"])
    assert beyond.any() and not beyond[-1000:].any()  # the limit is hit, and left
    assert np.any(np.diff(beyond.astype(int)) == 1) and np.any(np.diff(beyond.astype(int)) == -1)
    # The governor's states are not limited, so the gate is the unlimited demand clamped: the
    # RK4 error alone (as above, 1e-7 pu of a 0.25 pu swing).
    assert np.max(np.abs(fmu[:, 1] - gate)) < 1e-7
    # limit_flag is set exactly where the demand is beyond the limit (away from the crossings,
    # where the two demands, 1e-7 apart, may fall either side of PMAX).
    clear = np.abs(demand - CONS["PMAX"]) > 1e-6
    assert np.array_equal(fmu[clear, 2] == 16.0, beyond[clear])
    # The power is the water column driven by that gate. Here the gate is not held over a step
    # (it moves with the state inside it), so lsim interpolates it linearly, on a grid ten
    # times finer than the FMU's: at the speed steps the gate's slope jumps by K T2/T1 dw/T3
    # = 0.125 pu/s, which linear interpolation misses by some 0.125 H/40 inside one fine
    # interval, integrated by the water state at 3/(T4/2) 1/s: 5e-8 pu (on the FMU's own grid
    # 4e-6 pu, which is why the grid is finer). What is left is the FMU's: co-simulation does
    # not locate the clamp's switch, so the RK4 step in which the gate leaves PMAX (its slope
    # jumping from 0 to some 0.2 pu/s) is first-order accurate there, an error of the order of
    # jump * H^2 * 3/(T4/2) ~ 1e-6 pu (measured: 1.06e-6 at t = 40.59 s), decaying after.
    fine = np.arange(0.0, 100.0, H / 10)
    _, y_fine, _ = signal.lsim(signal.lti(*_governor()), np.repeat(dw, 10), fine, interp=False)
    gate_fine = np.clip(0.7 - y_fine, CONS["PMIN"], CONS["PMAX"])
    _, power, _ = signal.lsim(signal.lti(*_water(CONS["T4"])), gate_fine - 0.7, fine,
                              interp=True)
    assert np.max(np.abs(fmu[:, 0] - (0.7 + power[::10]))) < 3e-6
    # the states went on beyond the limit: on return the demand needs time to come back below
    # PMAX (0.59 s here), where states held at the limit would leave it at once; the FMU's
    # gate stays on PMAX until then
    leave = t[np.argmax((t > 40.0) & ~beyond)]
    assert leave > 40.3 and np.all(fmu[(t > 40.0) & (t < leave - 0.02), 1] == CONS["PMAX"])

@pytest.mark.parametrize("pm0", [CONS["PMIN"], 0.3, 0.65, CONS["PMAX"]])
def test_steady_state_at_its_operating_points(fmu_path, pm0):
    """Initialised at rated speed, nothing moves: the power and the gate stay at Pm_0 to the
    last bits (the states are at rest; a rounding of 3 Pm_0 - 2 Pm_0 is all that is left), and
    at a limit the demand sits on it, not beyond (no flag)."""
    fmu = _run(fmu_path, np.ones(2000), pm0)
    assert np.max(np.abs(fmu[:, :2] - pm0)) < 1e-14
    assert np.all(fmu[:, 2] == 0.0)


def test_steady_state_away_from_rated_speed(fmu_path):
    """Initialised at speed 1.004 with a load reference change of 0.05 pu: Pref is set to hold
    Pm_0 there, so nothing moves either."""
    fmu = _run(fmu_path, np.full(2000, 1.004), 0.5, dl=0.05)
    assert np.max(np.abs(fmu[:, :2] - 0.5)) < 1e-14


def test_zero_time_constants_and_an_initial_power_outside_the_limits_are_refused():
    for name in ("T1", "T3", "T4"):
        with pytest.raises(ParameterError, match=name):
            Ieeeg2Parameters(**{**CONS, name: 0.0})
    Ieeeg2Parameters(**{**CONS, "T2": 0.0})  # no lead: accepted
    with pytest.raises(ParameterError, match=r"Pm_0 = 0.95 pu must lie within \[PMIN, PMAX\]"):
        Ieeeg2Parameters(**{**CONS, "Pm_0": 0.95}).check_consistency()
    with pytest.raises(ParameterError, match="PMIN"):
        Ieeeg2Parameters(**{**CONS, "PMIN": 0.9, "Pm_0": 0.9}).check_consistency()
