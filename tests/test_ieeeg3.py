"""PSS/E records imported and run as FMUs, against PSS/E's block diagrams written afresh.

* IEEEG3, the unit ``ieeeg3`` an imported record becomes: its gate against the transcription
  of PSS/E's governor in tests/independent/pss_e.py, its power and flow against IEEEG3's
  turbine block (A23 + (A11 A23 - A13 A21) TW s)/(1 + A11 TW s) and flow lag
  A13/(1 + A11 TW s), written here with scipy.signal and driven by the transcription's gate,
  with ideal and non-ideal coefficients: below the limits, and through the pilot's rate limits
  and the gate limits, hit and left; its steady state at several initial powers; and the unit
  against the two FMUs it replaces (the Fig. 13 governor and ``turbine_ieeeg3``) run together;
* IEEEG3's turbine alone (``turbine_ieeeg3``, kept as a model of its own), driven by a
  sinusoidal gate at gates 0.5, 0.9 and 1.0, against the same transfer functions;
* the Fig. 13 governor with the rate limits after the pilot lag (its default reading) against
  the transcription with that reading: how far it is from PSS/E's;
* HYGOV: the hygov FMU of an imported record with a rotor written here, 2H d(dw)/dt = Pm - Pe,
  against the transcription of PSS/E's HYGOV, on a load step and through its limits.
"""
from __future__ import annotations

import dataclasses
import math
import shutil
import warnings

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from scipy import signal

from hydrofmu.exchange.dyr import DyrWarning, read_dyr
from hydrofmu.backends.build import build_fmu
from hydrofmu.models.utility.ieeeg3 import FIG13_NAMES, TURBINE_NAMES, Ieeeg3Parameters
from hydrofmu.params import ParameterError
from independent.pss_e import Hygov, Ieeeg3Governor

IDEAL = {"TW": 2.0, "A11": 0.5, "A13": 1.0, "A21": 1.5, "A23": 1.0}
FRANCIS = {"TW": 1.5, "A11": 0.58, "A13": 1.1, "A21": 1.4, "A23": 1.25}
"""coefficients of a real (non-ideal) turbine, every one away from the ideal one"""

GOVERNOR = {"TG": 0.2, "TP": 0.04, "UO": 0.1, "UC": -0.1, "PMAX": 0.95, "PMIN": 0.8,
            "SIGMA": 0.05, "DELTA": 0.4, "TR": 8.0}
"""an IEEEG3 governor whose gate limits a 0.05 pu speed step reaches from gate 0.9"""

HYGOV = "101 'HYGOV' 1  0.04 0.4 6.0 0.05 0.4 0.12 0.98 0.0 1.8 1.15 0.5 0.06 /"
H = 4.0  # s, the rotor's inertia constant (the paper's examples)


def _ieeeg3_record(tmp_path, turbine, governor=GOVERNOR):
    cons = {**governor, **turbine}
    names = ("TG", "TP", "UO", "UC", "PMAX", "PMIN", "SIGMA", "DELTA", "TR", "TW", "A11",
             "A13", "A21", "A23")
    path = tmp_path / "ieeeg3.dyr"
    path.write_text(f"102 'IEEEG3' 'G2' {' '.join(repr(cons[k]) for k in names)} /\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error", DyrWarning)  # an IEEEG3 record maps whole: no warning
        (record,) = read_dyr(path)
    return record


class Driven:
    """One FMU stepped by the test: inputs set, outputs read (at the same instant, as the
    FMU computes them from its state and the current inputs), then one step."""

    def __init__(self, path, inputs: dict[str, float]):
        md = read_model_description(path)
        self.refs = {v.name: v.valueReference for v in md.modelVariables}
        self.folder = extract(path)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.folder,
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName="test")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(inputs)
        self.fmu.exitInitializationMode()

    def set(self, values: dict[str, float]) -> None:
        self.fmu.setReal([self.refs[k] for k in values], list(values.values()))

    def get(self, *names: str) -> list[float]:
        return self.fmu.getReal([self.refs[k] for k in names])

    def step(self, h: float, n: int) -> None:
        """The n-th step of length h (time n h, never accumulated)."""
        self.fmu.doStep(n * h, h)

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.folder, ignore_errors=True)


# ---------------------------------------------------------------- IEEEG3's turbine

def ieeeg3_turbine(TW, A11, A13, A21, A23):
    """IEEEG3's turbine block Pm/G, and the flow and head of its water column (dq = A11 dh +
    A13 dG, dh = -TW s dq), as scipy transfer functions."""
    power = signal.TransferFunction([(A11 * A23 - A13 * A21) * TW, A23], [A11 * TW, 1.0])
    flow = signal.TransferFunction([A13], [A11 * TW, 1.0])
    head = signal.TransferFunction([-A13 * TW, 0.0], [A11 * TW, 1.0])
    return power, flow, head


STEP = 0.01  # s, the communication step of the frequency-response runs


def measured_responses(path, gate, w):
    """Complex gains from the gate to power, flow and head: the FMU driven with the gate
    G0 + a sin(w t_n), held over each step, fitted by least squares over two whole periods
    after 30 s (the flow lag, A11 TW <= 1 s here, has then decayed to e^-30)."""
    amplitude = 0.01
    settle = 30.0
    n_settle = round(settle / STEP)
    n_fit = round(2 * (2 * math.pi / w) / STEP)
    driven = Driven(path, {"gate": gate, "speed": 1.0})
    rows = []
    try:
        for n in range(n_settle + n_fit):
            t = n * STEP
            driven.set({"gate": gate + amplitude * math.sin(w * t)})
            if n >= n_settle:
                rows.append((t, *driven.get("mech_power", "flow", "head")))
            driven.step(STEP, n)
    finally:
        driven.close()
    t, *outputs = np.array(rows).T
    basis = np.column_stack([np.ones(t.size), np.sin(w * t), np.cos(w * t)])
    gains = []
    for y in outputs:
        _, a, b = np.linalg.lstsq(basis, y, rcond=None)[0]
        gains.append(complex(a, b) / amplitude)
    return gains


@pytest.fixture(scope="module")
def turbine_fmus(tmp_path_factory):
    """The turbine FMU of an IEEEG3 record, for each set of coefficients."""
    fmus = {}
    for name, turbine in (("ideal", IDEAL), ("francis", FRANCIS)):
        folder = tmp_path_factory.mktemp(name)
        record = _ieeeg3_record(folder, turbine)
        fmus[name] = build_fmu("turbine_ieeeg3", folder,
                               {k: record.cons[k] for k in TURBINE_NAMES})
    return fmus


@pytest.mark.parametrize("coefficients", ["ideal", "francis"])
@pytest.mark.parametrize("gate", [0.5, 0.9, 1.0])
@pytest.mark.parametrize("w", [0.1, 0.5, 2.0])
def test_ieeeg3_turbine_has_ieeeg3s_transfer_function_at_every_gate(turbine_fmus,
                                                                      coefficients, gate, w):
    """Two comparisons with the transfer functions written above:

    * with the zero-order-hold equivalent of each (scipy's cont2discrete, the exact sampled
      response to a gate held over each step), to 1e-9 relative: the FMU advances its flow lag
      exactly, so only the fit's leftovers remain (the transient, decayed to e^-30, and
      rounding; measured at most 1e-13);
    * with the continuous H(jw): holding the gate over each step delays what the flow lag
      sees by half a step, so the lag's part of the response, H(jw) - H(inf), is off by
      w STEP / 2 of itself (measured 1.002 times that; the 2 % margin is the hold's
      second-order amplitude loss, (w STEP)^2 / 24).

    The eq. 8 turbine the import used before was 14 %, 51 % and 51 % off at gate 0.5 and 0.1,
    0.5 and 2 rad/s (0.822-0.713j against IEEEG3's 0.4-1.2j at 0.5 rad/s), 2.8 %, 9.2 % and
    6.7 % at gate 0.9, and right only at gate 1.0.
    """
    coefficients_ = IDEAL if coefficients == "ideal" else FRANCIS
    measured = measured_responses(turbine_fmus[coefficients], gate, w)
    for gain, transfer in zip(measured, ieeeg3_turbine(**coefficients_)):
        numerator, denominator, _ = signal.cont2discrete((transfer.num, transfer.den), STEP,
                                                         method="zoh")
        z = np.exp(1j * w * STEP)
        sampled = np.polyval(np.ravel(numerator), z) / np.polyval(denominator, z)
        assert abs(gain - sampled) <= 1e-9 * abs(sampled)
        continuous = np.polyval(transfer.num, 1j * w) / np.polyval(transfer.den, 1j * w)
        at_infinity = transfer.num[0] / transfer.den[0] \
            if len(transfer.num) == len(transfer.den) else 0.0
        assert abs(gain - continuous) <= 1.02 * w * STEP / 2 * abs(continuous - at_infinity)


def test_the_response_is_the_gates_whatever_the_operating_gate(turbine_fmus):
    """IEEEG3's coefficients do not move with the operating point: a 0.02 pu gate step from
    0.5 and from 1.0 gives the same power deviation at every instant (to rounding), where the
    eq. 8 turbine's would be twice as fast from 0.5."""
    deviations = []
    for gate in (0.5, 1.0):
        driven = Driven(turbine_fmus["francis"], {"gate": gate, "speed": 1.0})
        try:
            start = driven.get("mech_power")[0]
            assert start == pytest.approx(FRANCIS["A23"] * gate, rel=1e-15)  # Pm0 = A23 G0
            trace = []
            for n in range(500):
                driven.set({"gate": gate + 0.02})
                trace.append(driven.get("mech_power")[0] - start)
                driven.step(STEP, n)
        finally:
            driven.close()
        deviations.append(np.array(trace))
    assert deviations[0][0] == pytest.approx(0.02 * (FRANCIS["A23"] - FRANCIS["A13"] *
                                                     FRANCIS["A21"] / FRANCIS["A11"]), rel=1e-9)
    assert np.max(np.abs(deviations[0] - deviations[1])) < 1e-12


# ---------------------------------------------------------------- IEEEG3, the unit

UNIT_STEP = 0.002   # s, communication step of the unit's FMU (one RK4 sub-step each)
SMALL_STEP = 0.01   # s, the same below the limits, where no switch is stepped over
EULER_STEP = 1e-4   # s, the transcription's forward-Euler step
GATE_0 = 0.9        # pu, the gate the imported record starts at (Pm_0 = A23 GATE_0)


@pytest.fixture(scope="module")
def unit_fmus(tmp_path_factory):
    """The unit FMU of an IEEEG3 record, for each set of turbine coefficients."""
    fmus = {}
    for name, turbine in (("ideal", IDEAL), ("francis", FRANCIS)):
        folder = tmp_path_factory.mktemp(f"unit_{name}")
        (parameter_set,) = _ieeeg3_record(folder, turbine).parameter_sets
        assert parameter_set.model == "ieeeg3"
        assert parameter_set.parameters.Pm_0 == pytest.approx(turbine["A23"] * GATE_0)
        fmus[name] = build_fmu("ieeeg3", folder, parameter_set.parameters.as_dict())
    return fmus


def _unit_run(path, speed_of_time, stop, step=UNIT_STEP, inputs=None):
    """(mech_power, gate, limit_flag, flow) of the unit's FMU at every communication point,
    the speed held over each step; ``inputs`` are set at initialisation."""
    driven = Driven(path, {"speed": speed_of_time(0.0), "load_ref_change": 0.0,
                           **(inputs or {})})
    flag = driven.refs["limit_flag"]
    n_steps = round(stop / step)
    rows = []
    try:
        for n in range(n_steps + 1):
            driven.set({"speed": speed_of_time(n * step)})
            power, gate, flow = driven.get("mech_power", "gate", "flow")
            rows.append((power, gate, driven.fmu.getInteger([flag])[0], flow))
            if n < n_steps:
                driven.step(step, n)
    finally:
        driven.close()
    return np.array(rows)


def _sampled(transfer, u, dt, method):
    """The response of a scipy transfer function, at rest at first, to the samples ``u`` every
    ``dt``: exact for an input held over each interval (``method="zoh"``) or linear between the
    samples (``"foh"``), by the discretised system run through lfilter."""
    num, den, _ = signal.cont2discrete((transfer.num, transfer.den), dt, method=method)
    return signal.lfilter(np.ravel(num), den, u)


def _limits_case(t):
    """Speed 0.95 from 1 s (the gate opens at UO to PMAX), 1.05 from 4 s (it closes at UC to
    PMIN), 1 from 8 s (back to 0.9)."""
    return 0.95 if 1.0 <= t < 4.0 else 1.05 if 4.0 <= t < 8.0 else 1.0


LIMITS_STOP = 30.0  # s


@pytest.fixture(scope="module")
def transcribed_gates():
    """The gate of PSS/E's IEEEG3 governor in the limits case, every 0.1 ms, transcribed in
    tests/independent/pss_e.py (forward Euler at 0.1 ms, the speed held over each 2 ms
    communication step as the FMU sees it): as PSS/E draws it (``"pss_e"``, the pilot lag held
    at UO and UC) and with the pilot's state running on past them (``"windup"``)."""
    per_step = round(UNIT_STEP / EULER_STEP)
    gates = {}
    for name, windup in (("pss_e", False), ("windup", True)):
        reference = Ieeeg3Governor(**GOVERNOR, gate=GATE_0, pilot_windup=windup)
        trace = [reference.gate]
        for n in range(round(LIMITS_STOP / UNIT_STEP)):
            dw = _limits_case(n * UNIT_STEP) - 1.0
            for _ in range(per_step):
                reference.step(EULER_STEP, dw)
                trace.append(reference.gate)
        gates[name] = np.array(trace)
    return gates


def _turbine_driven_by(turbine, gates):
    """The gate every 2 ms, and the power and flow of IEEEG3's turbine block driven by the
    0.1 ms gate (linear between its points), every 2 ms."""
    per_step = round(UNIT_STEP / EULER_STEP)
    power, flow, _ = ieeeg3_turbine(**turbine)
    deviation = gates - GATE_0
    return (gates[::per_step],
            turbine["A23"] * GATE_0 + _sampled(power, deviation, EULER_STEP, "foh")[::per_step],
            turbine["A13"] * GATE_0 + _sampled(flow, deviation, EULER_STEP, "foh")[::per_step])


def _speed_to_gate():
    """IEEEG3's governor while no limit binds, from its diagram: the gate G = -dw/(TG s (1 +
    TP s)) - (SIGMA + DELTA TR s/(1 + TR s)) G/(TG s (1 + TP s)), so
    G/dw = -(1 + TR s)/(TG s (1 + TP s)(1 + TR s) + SIGMA (1 + TR s) + DELTA TR s)."""
    g = GOVERNOR
    servo = np.polymul([g["TG"], 0.0], np.polymul([g["TP"], 1.0], [g["TR"], 1.0]))
    droop = np.polyadd(g["SIGMA"] * np.array([g["TR"], 1.0]), [g["DELTA"] * g["TR"], 0.0])
    return signal.TransferFunction([-g["TR"], -1.0], np.polyadd(servo, droop))


def _small_step(t):
    """A 0.002 pu speed drop at 1 s: the pilot asks 0.01 pu/s, a tenth of UO, and the gate
    (0.9 -> 0.94 in the end) stays inside [PMIN, PMAX] = [0.8, 0.95]."""
    return 0.998 if t >= 1.0 else 1.0


@pytest.mark.parametrize("coefficients", ["ideal", "francis"])
def test_unit_below_its_limits_is_ieeeg3s_transfer_function(unit_fmus, coefficients):
    """Below the limits the unit is linear: its gate, power and flow against the transfer
    functions of PSS/E's diagram from the speed (the governor's above times the turbine's),
    exact for the speed held over each 10 ms step, on a 0.002 pu speed drop (a 0.024 pu move
    of the gate). What is left is the FMU's RK4 error at 10 ms steps (one sub-step, against
    TP = 0.04 s), measured 5.2e-9 pu on the gate, 1.1e-8 pu on the power (ideal; 8.1e-9
    non-ideal) and 3.1e-10 pu on the flow, hence 3e-8 pu. The turbine with the other set of
    coefficients is 6.0e-3 pu off."""
    turbine = IDEAL if coefficients == "ideal" else FRANCIS
    stop = 60.0
    fmu = _unit_run(unit_fmus[coefficients], _small_step, stop, step=SMALL_STEP)
    dw = np.array([_small_step(n * SMALL_STEP) - 1.0 for n in range(len(fmu))])
    governor = _speed_to_gate()
    gate = GATE_0 + _sampled(governor, dw, SMALL_STEP, "zoh")
    assert gate[-1] - gate[0] > 0.02  # the gate did move
    assert np.max(np.abs(np.diff(gate))) < 0.1 * GOVERNOR["UO"] * SMALL_STEP  # far from UO
    assert np.all(fmu[:, 2] == 0.0)  # no limit
    assert np.max(np.abs(fmu[:, 1] - gate)) < 3e-8

    def through(transfer):
        chain = signal.TransferFunction(np.polymul(governor.num, transfer.num),
                                        np.polymul(governor.den, transfer.den))
        return _sampled(chain, dw, SMALL_STEP, "zoh")

    power, flow, _ = ieeeg3_turbine(**turbine)
    assert np.max(np.abs(fmu[:, 0] - turbine["A23"] * GATE_0 - through(power))) < 3e-8
    assert np.max(np.abs(fmu[:, 3] - turbine["A13"] * GATE_0 - through(flow))) < 3e-8
    # the test can fail: the turbine with the ideal coefficients in place of the non-ideal
    # ones, or the other way round, is 1e-3 pu off and more
    other = FRANCIS if coefficients == "ideal" else IDEAL
    wrong = through(ieeeg3_turbine(**other)[0])
    assert np.max(np.abs(fmu[:, 0] - turbine["A23"] * GATE_0 - wrong)) > 1e-3


@pytest.mark.parametrize("coefficients", ["ideal", "francis"])
def test_unit_at_its_rate_and_gate_limits_is_pss_es_ieeeg3(unit_fmus, transcribed_gates,
                                                          coefficients):
    """Speed steps of 0.05 pu: the pilot asks 2.5 times UO and UC, the gate opens at UO onto
    PMAX, closes at UC onto PMIN, and leaves each limit when the speed comes back.

    The gate agrees with PSS/E's diagram (the pilot lag held at UO and UC, the gate integrator
    at PMAX and PMIN, both non-windup) to 1e-5 pu, forward Euler's first-order error at 0.1 ms
    (measured 3.7e-6 pu, 1.9e-6 pu at 0.05 ms); the FMU's own error, RK4 stepping over a
    limit's switch, is below it at 2 ms steps (1.1e-4 pu at 10 ms, 2.2e-5 pu at 5 ms). The
    power, the turbine block driven by the transcription's gate, agrees to 2.5e-5 pu: that
    gate error through the turbine's gains (at most 2; measured 7.4e-6 pu ideal, 5.1e-6 pu
    non-ideal, both halving with the Euler step). The flow, through the lag alone, to 5e-6 pu
    (measured 1.2e-6 pu, the FMU's RK4 over the kinks: the same at 0.05 ms). limit_flag is set
    exactly while the gate sits on PMAX or PMIN (the pilot then pushes further out). The other
    reading of the rate limit is 5.7e-4 pu off in gate.
    """
    turbine = IDEAL if coefficients == "ideal" else FRANCIS
    fmu = _unit_run(unit_fmus[coefficients], _limits_case, LIMITS_STOP)
    gate, power, flow = _turbine_driven_by(turbine, transcribed_gates["pss_e"])
    t = np.arange(gate.size) * UNIT_STEP
    assert fmu[:, 1].max() == pytest.approx(GOVERNOR["PMAX"], abs=1e-12)
    assert fmu[:, 1].min() == pytest.approx(GOVERNOR["PMIN"], abs=1e-12)
    opening, closing = (t > 1.1) & (t < 1.3), (t > 4.1) & (t < 4.3)
    assert np.diff(fmu[opening, 1]) == pytest.approx(GOVERNOR["UO"] * UNIT_STEP, rel=1e-9)
    assert np.diff(fmu[closing, 1]) == pytest.approx(GOVERNOR["UC"] * UNIT_STEP, rel=1e-9)
    on_limit = (fmu[:, 1] >= GOVERNOR["PMAX"]) | (fmu[:, 1] <= GOVERNOR["PMIN"])
    assert on_limit[(t > 2.0) & (t < 4.0)].all() and on_limit[(t > 6.0) & (t < 8.0)].all()
    assert not on_limit[t > 9.0].any()  # both limits left
    assert np.array_equal(fmu[:, 2] == 16.0, on_limit)
    assert GOVERNOR["PMIN"] < fmu[-1, 1] < GATE_0  # on its way back (slowest mode 75.6 s)
    assert np.max(np.abs(fmu[:, 1] - gate)) < 1e-5
    assert np.max(np.abs(fmu[:, 0] - power)) < 2.5e-5
    assert np.max(np.abs(fmu[:, 3] - flow)) < 5e-6
    # the test can fail: the other reading of the rate limit (the pilot lag's state running
    # on past UO and UC) leaves each rate limit later, 5.7e-4 pu off in gate
    windup = transcribed_gates["windup"][::round(UNIT_STEP / EULER_STEP)]
    assert np.max(np.abs(fmu[:, 1] - windup)) > 1e-4


@pytest.mark.parametrize("coefficients", ["ideal", "francis"])
@pytest.mark.parametrize("gate", [GOVERNOR["PMIN"], 0.83, GATE_0, GOVERNOR["PMAX"]])
def test_steady_state_at_its_operating_points(unit_fmus, coefficients, gate):
    """Initialised at rated speed with Pm_0 = A23 G for gates across [PMIN, PMAX] (the limits
    included), nothing moves for 20 s: power, gate and flow stay at A23 G, G and A13 G to
    rounding (the states are at rest; 1e-14 pu), and on a limit no flag (nothing pushes)."""
    turbine = IDEAL if coefficients == "ideal" else FRANCIS
    fmu = _unit_run(unit_fmus[coefficients], lambda t: 1.0, 20.0, step=0.01,
                    inputs={"Pm_0": turbine["A23"] * gate})
    assert np.max(np.abs(fmu[:, 0] - turbine["A23"] * gate)) < 1e-14
    assert np.max(np.abs(fmu[:, 1] - gate)) < 1e-14
    assert np.max(np.abs(fmu[:, 3] - turbine["A13"] * gate)) < 1e-14
    assert np.all(fmu[:, 2] == 0.0)


def test_steady_state_away_from_rated_speed_and_the_load_reference(unit_fmus):
    """Initialised at speed 1.001 with a load reference change of 0.002 pu, nothing moves
    (Pref = SIGMA G0 + dw - dL holds the gate); a further change of Pref by 0.002 pu at 1 s
    moves the gate by dL/SIGMA = 0.04 pu and the power by A23 dL/SIGMA in the end: the
    permanent droop SIGMA. The slowest mode, the dashpot's, is the root of
    TG TR s^2 + (TG + (SIGMA + DELTA) TR) s + SIGMA = 0, -1/75.6 s; after 1200 s it is
    e^-15.9 = 1.3e-7 of the 0.04 pu move, hence 1e-8 pu."""
    turbine = FRANCIS
    slowest = np.roots([GOVERNOR["TG"] * GOVERNOR["TR"],
                        GOVERNOR["TG"] + (GOVERNOR["SIGMA"] + GOVERNOR["DELTA"]) * GOVERNOR["TR"],
                        GOVERNOR["SIGMA"]]).max()
    assert -1.0 / slowest == pytest.approx(75.6, abs=0.1)
    driven = Driven(unit_fmus["francis"], {"speed": 1.001, "load_ref_change": 0.002})
    try:
        for n in range(10):
            driven.step(0.1, n)
        power, gate = driven.get("mech_power", "gate")
        assert abs(gate - GATE_0) < 1e-14 and abs(power - turbine["A23"] * GATE_0) < 1e-14
        driven.set({"load_ref_change": 0.004})
        for n in range(10, 12010):
            driven.step(0.1, n)
        power, gate = driven.get("mech_power", "gate")
    finally:
        driven.close()
    moved = GATE_0 + 0.002 / GOVERNOR["SIGMA"]
    assert gate == pytest.approx(moved, abs=1e-8)
    assert power == pytest.approx(turbine["A23"] * moved, abs=1e-8)


@pytest.fixture(scope="module")
def pair_and_unit_fmus(tmp_path_factory, unit_fmus, turbine_fmus):
    """The unit's FMU of the record with the FRANCIS coefficients and the two FMUs it
    replaces, the Fig. 13 governor (the governor CONs by their meaning, pilot_limited = 1) and
    ``turbine_ieeeg3`` (the same record's)."""
    governor = {name: GOVERNOR[con] for con, name in FIG13_NAMES.items()}
    return {"unit": unit_fmus["francis"],
            "governor": build_fmu("governor_mechanical", tmp_path_factory.mktemp("pair"),
                                  {**governor, "pilot_limited": 1.0, "gate_0": GATE_0}),
            "turbine": turbine_fmus["francis"]}


def _pair_and_unit(fmus, step, stop=12.0):
    """The unit and the pair coupled at ``step`` (the governor's gate passed to the turbine at
    each communication point and held over the step; the governor's load reference in gate
    units, dL/SIGMA): speed 0.95 at 1 s, 1.05 at 4 s, 1 at 8 s, Pref + 0.002 pu at 9 s. The
    gate, power and flow of each at every communication point."""
    runs = {"unit": Driven(fmus["unit"], {"speed": 1.0, "load_ref_change": 0.0}),
            "governor": Driven(fmus["governor"], {"speed": 1.0, "speed_ref": 1.0,
                                                  "load_ref_change": 0.0}),
            "turbine": Driven(fmus["turbine"], {"gate": GATE_0, "speed": 1.0})}
    unit_rows, pair_rows = [], []
    n_steps = round(stop / step)
    try:
        for n in range(n_steps + 1):
            speed = _limits_case(n * step)
            load_ref_change = 0.002 if n * step >= 9.0 else 0.0
            runs["unit"].set({"speed": speed, "load_ref_change": load_ref_change})
            runs["governor"].set({"speed": speed,
                                  "load_ref_change": load_ref_change / GOVERNOR["SIGMA"]})
            (gate,) = runs["governor"].get("gate")
            runs["turbine"].set({"gate": gate})
            unit_rows.append(runs["unit"].get("gate", "mech_power", "flow"))
            pair_rows.append([gate, *runs["turbine"].get("mech_power", "flow")])
            if n < n_steps:
                for driven in runs.values():
                    driven.step(step, n)
    finally:
        for driven in runs.values():
            driven.close()
    return np.array(unit_rows), np.array(pair_rows)


def test_the_unit_is_the_former_governor_and_turbine_pair(pair_and_unit_fmus):
    """The unit against the Fig. 13 governor and ``turbine_ieeeg3`` coupled at 2 ms and at
    1 ms, through both rate limits, both gate limits and a change of Pref.

    * The gate: the same equations and the same RK4 sub-steps, so to rounding (1e-12 pu;
      measured 1.1e-16 pu).
    * Power and flow: the pair's turbine holds the gate over each step, so its flow lags the
      unit's by half a step of the gate's movement, at most A13 max|dG/dt| h/2 in flow
      (1.1e-4 pu at 2 ms), A21/A11 of that in power (2.7e-4 pu); measured 8.0e-5 and
      1.9e-4 pu. At 1 ms both halve (to 2 %; measured 0.4999): the pair converges to the unit,
      to first order in the step.
    """
    differences = {}
    for step in (2e-3, 1e-3):
        unit, pair = _pair_and_unit(pair_and_unit_fmus, step)
        differences[step] = np.max(np.abs(unit - pair), axis=0)
    rate = max(GOVERNOR["UO"], -GOVERNOR["UC"])
    assert differences[2e-3][0] < 1e-12
    assert differences[2e-3][2] < FRANCIS["A13"] * rate * 2e-3 / 2
    assert differences[2e-3][1] < FRANCIS["A21"] / FRANCIS["A11"] * FRANCIS["A13"] * rate \
        * 2e-3 / 2
    assert differences[1e-3][1:] / differences[2e-3][1:] == pytest.approx(0.5, rel=0.02)


def test_an_initial_power_outside_the_gate_limits_is_refused(unit_fmus):
    """In Python and in the FMU: the gate Pm_0/A23 must lie within [PMIN, PMAX]."""
    from hydrofmu.master.cosim import CoSimulation, SimulationError

    cons = {**GOVERNOR, **IDEAL}
    message = (r"IEEEG3: the gate that Pm_0 = 0.99 pu needs, Pm_0/A23 = 0.99 pu, must lie "
               r"within \[PMIN, PMAX\] = \[0.8, 0.95\] pu")
    with pytest.raises(ParameterError, match=message):
        Ieeeg3Parameters(**cons, Pm_0=0.99)
    with pytest.raises(ParameterError, match=r"IEEEG3: PMIN = 0.95 pu must be below PMAX"):
        Ieeeg3Parameters(**{**cons, "PMIN": 0.95}, Pm_0=0.95)
    with CoSimulation({"unit": unit_fmus["ideal"]}, {"unit": {"Pm_0": 0.99}}) as simulation:
        with pytest.raises(SimulationError, match=message):
            simulation.run(1.0, 0.01)


# ------------------------------------------- the Fig. 13 governor's default reading

def test_fig13_governors_default_rate_limit_reading_against_pss_es(pair_and_unit_fmus,
                                                                   transcribed_gates):
    """The Fig. 13 governor with IEEEG3's CONs and its default reading (``pilot_limited = 0``:
    the rate limits act on the gate's velocity after the lag, whose state runs on) against the
    transcription with that reading (``pilot_windup=True``): 1e-5 pu, as the unit's against
    PSS/E's. Against PSS/E's (the unit) it leaves a rate limit later, by less than UO TP, the
    limit's rate over the pilot's time constant (4e-3 pu; measured 5.7e-4 pu just after the
    speed reverses at 4 s), which then decays with the dashpot (TR = 8 s): why the unit holds
    the pilot lag itself at UO and UC."""
    driven = Driven(pair_and_unit_fmus["governor"], {"pilot_limited": 0.0, "speed": 1.0,
                                                     "speed_ref": 1.0, "load_ref_change": 0.0})
    n_steps = round(LIMITS_STOP / UNIT_STEP)
    fig13 = []
    try:
        for n in range(n_steps + 1):
            driven.set({"speed": _limits_case(n * UNIT_STEP)})
            fig13.append(driven.get("gate")[0])
            if n < n_steps:
                driven.step(UNIT_STEP, n)
    finally:
        driven.close()
    fig13 = np.array(fig13)
    t = np.arange(fig13.size) * UNIT_STEP
    windup, pss_e = (transcribed_gates[k][::round(UNIT_STEP / EULER_STEP)]
                     for k in ("windup", "pss_e"))
    assert np.max(np.abs(fig13 - windup)) < 1e-5
    difference = np.abs(fig13 - pss_e)
    assert 1e-4 < difference.max() < GOVERNOR["UO"] * GOVERNOR["TP"]
    assert np.max(difference[t > 20.0]) < 1e-4


# ---------------------------------------------------------------- HYGOV

ROTOR_STEP = 5e-4   # s, the FMU loop's communication step (speed held over it)


def _hygov_runs(tmp_path, load, stop):
    """Speed deviation and gate, every 10 ms, of the hygov FMU of the record in the loop with
    the rotor 2H d(dw)/dt = Pm - Pe, and of the transcription in the same loop."""
    path = tmp_path / "hygov.dyr"
    path.write_text(HYGOV + "\n")
    (record,) = read_dyr(path)
    params = dataclasses.replace(record.parameter_sets[0].parameters, Pm_0=0.8)
    driven = Driven(build_fmu("hygov", tmp_path, params.as_dict()),
                    {"speed": 1.0, "load_ref_change": 0.0})
    n_steps, every = round(stop / ROTOR_STEP), round(0.01 / ROTOR_STEP)
    fmu, dw = [], 0.0
    try:
        for n in range(n_steps + 1):
            driven.set({"speed": 1.0 + dw})
            power, gate = driven.get("mech_power", "gate")
            if n % every == 0:
                fmu.append((dw, gate))
            if n < n_steps:
                driven.step(ROTOR_STEP, n)
                dw += ROTOR_STEP * (power - load(n * ROTOR_STEP)) / (2 * H)
    finally:
        driven.close()
    cons = dict(zip(("R", "r", "Tr", "Tf", "Tg", "VELM", "GMAX", "GMIN", "TW", "At", "Dturb",
                     "qNL"), (float(v) for v in HYGOV.split("'")[2].split()[1:13])))
    reference, dt = Hygov(**cons, Pm0=0.8), 1e-4
    transcribed, dw = [], 0.0
    for n in range(round(stop / dt) + 1):
        if n % round(0.01 / dt) == 0:
            transcribed.append((dw, reference.gate))
        power = reference.mech_power(dw)
        reference.step(dt, dw)
        dw += dt * (power - load(n * dt)) / (2 * H)
    return np.array(fmu), np.array(transcribed)


def test_hygov_load_step_is_pss_es_hygov(tmp_path):
    """A 0.1 pu load step, no limit reached: the speed falls to a minimum and settles at the
    droop's offset. The FMU agrees with PSS/E's diagram to 5e-5 pu in speed (of a 0.043 pu
    dip) and 1.2e-4 pu in gate (of a 0.085 pu move), the tolerances of the limits case below
    (measured here 1.2e-5 pu and 2.8e-5 pu)."""
    fmu, transcribed = _hygov_runs(tmp_path, lambda t: 0.8 if t < 1.0 else 0.9, 40.0)
    assert transcribed[:, 0].min() < -0.04  # the load step did pull the speed down
    assert np.max(np.abs(fmu[:, 0] - transcribed[:, 0])) < 5e-5
    assert np.max(np.abs(fmu[:, 1] - transcribed[:, 1])) < 1.2e-4


def test_hygov_at_its_velocity_and_gate_limits_is_pss_es_hygov(tmp_path):
    """The load rises from 0.8 to 1.2 pu for 7 s, more than the gate can meet, then falls to
    0.5 pu: the desired gate runs into GMAX and stays there while the speed falls (to 0.81 pu,
    the turbine's damping Dturb g dw helping), then closes at -VELM, the servo following at
    that rate. The FMU agrees with PSS/E's diagram to 5e-5 pu in speed and 1.2e-4 pu in gate:
    the first-order error of holding the speed over the FMU loop's 0.5 ms steps (measured
    2.5e-5 pu and 6.0e-5 pu; 5.6e-5 and 1.3e-4 pu at 1 ms steps), the transcription's forward
    Euler at 0.1 ms adding a fraction of that."""
    fmu, transcribed = _hygov_runs(tmp_path,
                                   lambda t: 0.8 if t < 1.0 else 1.2 if t < 8.0 else 0.5, 40.0)
    gate = transcribed[:, 1]
    assert gate.max() == pytest.approx(0.98, abs=1e-5)  # the servo follows GMAX
    assert np.min(np.diff(gate)) / 0.01 == pytest.approx(-0.12, rel=0.01)  # at -VELM
    assert np.max(np.abs(fmu[:, 0] - transcribed[:, 0])) < 5e-5
    assert np.max(np.abs(fmu[:, 1] - transcribed[:, 1])) < 1.2e-4


def test_no_warning_for_hygov(tmp_path):
    """HYGOV maps CON for CON with its meaning: read_dyr says nothing about it."""
    path = tmp_path / "hygov.dyr"
    path.write_text(HYGOV + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (record,) = read_dyr(path)
    assert record.parameter_sets[0].model == "hygov"
