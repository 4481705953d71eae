"""PSS/E records imported and run as FMUs, against PSS/E's block diagrams written afresh.

* IEEEG3's turbine: the FMU of an imported record, driven by a sinusoidal gate at gates 0.5,
  0.9 and 1.0, against IEEEG3's transfer function (A23 + (A11 A23 - A13 A21) TW s) /
  (1 + A11 TW s), written here with scipy.signal, ideal and non-ideal coefficients;
* IEEEG3's governor: the Fig. 13 governor FMU of an imported record against the transcription
  in tests/independent/pss_e.py, below and at the rate and gate limits;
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

from hydrofmu.dyr import DyrWarning, read_dyr
from hydrofmu.fmi.build import build_fmu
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
        governor, turbine_set = record.parameter_sets
        assert turbine_set.model == "turbine_ieeeg3"
        fmus[name] = build_fmu("turbine_ieeeg3", folder, turbine_set.parameters.as_dict())
    return fmus


@pytest.mark.parametrize("coefficients", ["ideal", "francis"])
@pytest.mark.parametrize("gate", [0.5, 0.9, 1.0])
@pytest.mark.parametrize("w", [0.1, 0.5, 2.0])
def test_imported_turbine_has_ieeeg3s_transfer_function_at_every_gate(turbine_fmus,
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


# ---------------------------------------------------------------- IEEEG3's governor

GOVERNOR_STEP = 0.002  # s, communication step of the governor FMU (one RK4 sub-step each)
EULER_STEP = 1e-4     # s, the transcription's forward-Euler step


def _governor_runs(tmp_path, speed_of_time, stop, pilot_windup, pilot_limited=1.0):
    """The gate of the imported governor's FMU (``pilot_limited`` as imported, 1, or as given)
    and of the transcription, every 2 ms."""
    record = _ieeeg3_record(tmp_path, IDEAL)
    governor = record.parameter_sets[0]
    assert governor.model == "governor_mechanical"
    assert governor.parameters.pilot_limited == 1.0  # PSS/E's non-windup pilot lag
    params = dataclasses.replace(governor.parameters, gate_0=0.9, pilot_limited=pilot_limited)
    driven = Driven(build_fmu("governor_mechanical", tmp_path, params.as_dict()),
                    {"speed": 1.0, "speed_ref": 1.0, "load_ref_change": 0.0})
    n_steps = round(stop / GOVERNOR_STEP)
    fmu = []
    try:
        for n in range(n_steps + 1):
            driven.set({"speed": speed_of_time(n * GOVERNOR_STEP)})
            fmu.append(driven.get("gate")[0])
            if n < n_steps:
                driven.step(GOVERNOR_STEP, n)
    finally:
        driven.close()
    reference = Ieeeg3Governor(**GOVERNOR, gate=0.9, pilot_windup=pilot_windup)
    per_step = round(GOVERNOR_STEP / EULER_STEP)
    transcribed = [reference.gate]
    for n in range(n_steps):
        # the speed held over each communication step, as the FMU sees it
        dw = speed_of_time(n * GOVERNOR_STEP) - 1.0
        for _ in range(per_step):
            reference.step(EULER_STEP, dw)
        transcribed.append(reference.gate)
    return np.array(fmu), np.array(transcribed)


def test_governor_below_its_limits_is_ieeeg3s(tmp_path):
    """A 0.002 pu speed drop: the pilot asks 0.01 pu/s, a tenth of UO, and the gate stays
    inside [PMIN, PMAX]: the FMU and PSS/E's diagram agree to 1e-6 pu of a 0.024 pu
    response (forward Euler's first-order error at 0.1 ms, measured 2.2e-7 pu, 1.1e-7 pu at
    0.05 ms)."""
    fmu, transcribed = _governor_runs(tmp_path, lambda t: 0.998 if t >= 1.0 else 1.0, 60.0,
                                      pilot_windup=False)
    assert transcribed[-1] - transcribed[0] > 0.02  # the gate did move
    assert np.max(np.abs(np.diff(transcribed))) < 0.1 * GOVERNOR["UO"] * GOVERNOR_STEP
    assert np.max(np.abs(fmu - transcribed)) < 1e-6


def _limits_case(t):
    """Speed 0.95 from 1 s (the gate opens at UO to PMAX), 1.05 from 4 s (it closes at UC to
    PMIN), 1 from 8 s (back to 0.9)."""
    return 0.95 if 1.0 <= t < 4.0 else 1.05 if 4.0 <= t < 8.0 else 1.0


def test_governor_at_its_rate_and_gate_limits(tmp_path):
    """Speed steps of 0.05 pu, the pilot asking 2.5 times UO and UC and the gate running into
    PMAX and PMIN.

    * The imported governor (``pilot_limited = 1``, the pilot lag held at UO and UC) against
      PSS/E's IEEEG3: 1e-5 pu, forward Euler's first-order error at 0.1 ms (measured 3.7e-6
      pu, 1.9e-6 pu at 0.05 ms). The FMU's own error, RK4 stepping over a limit's switch,
      falls with its step: 1.1e-4 pu at 10 ms steps, 2.2e-5 pu at 5 ms, below Euler's at 2 ms,
      hence the 2 ms steps here.
    * The Fig. 13 governor's default reading (``pilot_limited = 0``: the rate limits act on the
      gate's velocity after the lag, whose state runs on) against the same diagram with that
      reading (``pilot_windup=True``): the same 1e-5 pu. Against PSS/E's it leaves a rate
      limit later, by less than UO TP, the limit's rate over the pilot's time constant (4e-3
      pu; measured 5.7e-4 pu just after the speed reverses at 4 s), which then decays with
      the dashpot (TR = 8 s): the test that the import's ``pilot_limited`` matters."""
    fmu, pss_e = _governor_runs(tmp_path, _limits_case, 30.0, pilot_windup=False)
    t = np.arange(fmu.size) * GOVERNOR_STEP
    assert fmu.max() == pytest.approx(GOVERNOR["PMAX"], abs=1e-12)
    assert fmu.min() == pytest.approx(GOVERNOR["PMIN"], abs=1e-12)
    opening = (t > 1.1) & (t < 1.3)
    assert np.diff(fmu[opening]) == pytest.approx(GOVERNOR["UO"] * GOVERNOR_STEP, rel=1e-9)
    assert np.max(np.abs(fmu - pss_e)) < 1e-5
    fig13, windup = _governor_runs(tmp_path, _limits_case, 30.0, pilot_windup=True,
                                   pilot_limited=0.0)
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
