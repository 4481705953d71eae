"""Governors (sec. 3): steady states, droop, limits on the traces, and the total load
rejection studies of Figs. 25-28."""
from __future__ import annotations

import numpy as np
import pytest

from hydrofmu.cli import main
from hydrofmu.master.results import Result
from hydrofmu.master.scenario import load_scenario
from hydrofmu.models.governors.enhanced import EnhancedGovernor, EnhancedGovernorParameters
from hydrofmu.models.governors.mechanical import MechanicalHydraulicGovernor


def _trace(model, speeds, step=0.01):
    """States of a governor driven by a speed sequence (reference and load held)."""
    x = model.initialize((1.0, 1.0, 0.0))
    rows = [x]
    for speed in speeds:
        x = model.advance(x, (speed, 1.0, 0.0), step)
        rows.append(x)
    return np.array(rows)


def test_enhanced_without_devices_is_the_fig13_governor():
    speeds = 1.0 + 0.05 * np.sin(np.linspace(0, 20, 3000)) + np.linspace(0, 0.02, 3000)
    enhanced = _trace(EnhancedGovernor(), speeds)
    fig13 = _trace(MechanicalHydraulicGovernor(), speeds)
    assert enhanced[:, :3] == pytest.approx(fig13, abs=1e-14)
    assert np.all(enhanced[:, 3] == 0.0)  # no relief valve
    assert np.all(enhanced[:, 4] == EnhancedGovernorParameters().GMAX)  # no deflector


@pytest.mark.parametrize("gate_0", [0.0, 0.1, 0.5, 1.0])
@pytest.mark.parametrize("devices", [{}, {"JDEF": 1.0, "RVLMAX": 0.5, "MXBGCR": -0.02}])
def test_enhanced_is_steady_at_any_gate_inside_its_limits(gate_0, devices):
    model = EnhancedGovernor(EnhancedGovernorParameters(gate_0=gate_0, **devices))
    trace = _trace(model, [1.0] * 5000)
    assert np.max(np.abs(trace - trace[0])) < 1e-14


def test_enhanced_speed_regulation_is_the_permanent_droop():
    model = EnhancedGovernor(EnhancedGovernorParameters(JDEF=1.0, RVLMAX=0.5))
    final = _trace(model, [1.002] * 20000, step=0.1)[-1]
    assert final[1] == pytest.approx(model.p.gate_0 - 0.002 / model.p.Rp, abs=1e-6)


@pytest.fixture(scope="module")
def rejections(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("rejections")
    assert main(["rejections", "--fmu-dir", str(fmu_dir), "--out", str(out)]) == 0
    table = (out / "rejections.md").read_text()
    assert table.count("| fig2") == 4
    return {f: Result.from_csv(out / f"{f}.csv") for f in ("fig25", "fig26", "fig27", "fig28")}


def _peaks(result):
    head, t = result["turbine.head"], result.time
    return result["rotor.speed"].max() - 1, head.max(), np.ptp(head[t > 12.0])


def test_buffering_lowers_overpressure_and_pulsation_and_raises_overspeed(rejections):
    """Fig. 26 against Fig. 25 (sec. 4.4)."""
    speed_25, head_25, pulsation_25 = _peaks(rejections["fig25"])
    speed_26, head_26, pulsation_26 = _peaks(rejections["fig26"])
    assert head_26 < head_25 - 0.03 and pulsation_26 < 0.7 * pulsation_25
    assert speed_26 > speed_25


def test_relief_valve_lowers_overpressure_and_overspeed(rejections):
    """Fig. 27 against Fig. 25."""
    speed_25, head_25, _ = _peaks(rejections["fig25"])
    speed_27, head_27, _ = _peaks(rejections["fig27"])
    assert head_27 < head_25 - 0.2 and speed_27 < speed_25 - 0.05
    r = rejections["fig27"]
    assert r["turbine.relief_flow"].max() > 0.3  # the valve did take the flow


def test_deflector_controls_speed_with_the_gate_ten_times_slower(rejections):
    """Fig. 28: overspeed no worse than Fig. 25's although the gate closes at a tenth of the
    rate, and no overpressure."""
    speed_25, head_25, _ = _peaks(rejections["fig25"])
    speed_28, head_28, _ = _peaks(rejections["fig28"])
    r = rejections["fig28"]
    assert speed_28 <= speed_25 and head_28 < head_25 - 0.2
    assert r["governor.gate"][-1] > 0.6  # the needle is still far from closed
    assert r["turbine.flow"][-1] < 0.01  # the jet is deflected from the runner


@pytest.mark.parametrize("figure, scenario", [("fig25", "fig25_characteristics"),
                                              ("fig26", "fig26_buffering"),
                                              ("fig27", "fig27_relief_valve"),
                                              ("fig28", "fig28_deflector")])
def test_rate_and_position_limits_hold_on_the_traces(rejections, figure, scenario):
    r = rejections[figure]
    s = load_scenario(scenario)
    p = (EnhancedGovernorParameters if s.components["governor"] == "governor_enhanced"
         else MechanicalHydraulicGovernor.Parameters)(**s.parameters.get("governor", {}))
    gate = r["governor.gate"]
    rate = np.diff(gate) / np.diff(r.time)
    slack = 1e-9
    assert gate.min() >= p.GMIN - slack and gate.max() <= p.GMAX + slack
    assert rate.max() <= p.MXGTOR + slack
    buffered = gate[1:] < getattr(p, "GBUF", 0.0) - 0.01
    assert rate[~buffered].min() >= p.MXGTCR - slack
    if buffered.any():
        assert rate[buffered].min() >= p.MXBGCR - slack
    if "governor.relief_valve" in r.names:
        relief = r["governor.relief_valve"]
        assert relief.min() >= -slack and relief.max() <= p.RVLMAX + slack
        deflector = r["governor.deflector"]
        deflector_rate = np.diff(deflector) / np.diff(r.time)
        assert deflector_rate.min() >= p.MXJDCR - slack
        assert deflector_rate.max() <= p.MXJDOR + slack


# ---------------------------------------------------------------- tuning rules (secs. 3.1-3.2)
def test_tuning_rules_give_the_papers_pi_and_pid_gains():
    """Table 1's controllers for Tw = 2 s, H = 4 s: PI KP 2, KI 0.25; PID KP 3.2, KI 0.48,
    KD 2.13."""
    from hydrofmu.tuning import pi_gains, pid_hagihara, transient_droop_hovey

    pi = pi_gains(transient_droop_hovey(2.0, 4.0))
    assert (pi.KP, pi.KI, pi.KD) == pytest.approx((2.0, 0.25, 0.0), rel=1e-12)
    pid = pid_hagihara(2.0, 4.0)
    assert (pid.KP, pid.KI) == pytest.approx((3.2, 0.48), rel=1e-12)
    assert round(pid.KD, 2) == 2.13


def test_tuning_rules_eq19_20_refs_11_12():
    from hydrofmu.tuning import (crossover_estimate, max_transient_gain, transient_droop_ref7,
                                 transient_droop_schleif_wilbor)

    droop = transient_droop_ref7(2.0, 4.0)
    assert (droop.Rt, droop.TR) == pytest.approx((0.5 * (1.15 - 0.075), 2.0 * 4.5), rel=1e-12)
    assert transient_droop_schleif_wilbor(2.0, 4.0).TR == 10.0
    assert max_transient_gain(2.0, 4.0) == 3.0  # 1/Rt <= 1.5 H/Tw
    assert crossover_estimate(4.0, 0.5) == 0.25  # 1/(2 H Rt), near 1/(2 Tw)


def test_tuning_rule_refuses_bad_input():
    from hydrofmu.params import ParameterError
    from hydrofmu.tuning import pid_hagihara

    with pytest.raises(ParameterError, match=r"Tw = -2.0 s: expected a number > 0"):
        pid_hagihara(-2.0, 4.0)


# ---------------------------------------------------------------- PI/PID and proportional
from hydrofmu.models.governors.pid import PIDGovernor, PIDGovernorParameters  # noqa: E402
from hydrofmu.models.governors.proportional import (ProportionalGovernor,  # noqa: E402
                                                   ProportionalGovernorParameters)


def _pid_trace(model, speeds, step=0.01, elec_power=0.9):
    x = model.initialize((1.0, 1.0, 0.0, elec_power))
    rows = [x]
    for speed in speeds:
        x = model.advance(x, (speed, 1.0, 0.0, elec_power), step)
        rows.append(x)
    return np.array(rows)


@pytest.mark.parametrize("gate_0", [0.0, 0.3, 0.9, 1.0])
@pytest.mark.parametrize("droop_on_power", [0.0, 1.0])
def test_pid_is_steady_at_any_gate(gate_0, droop_on_power):
    model = PIDGovernor(PIDGovernorParameters(gate_0=gate_0, droop_on_power=droop_on_power,
                                              KD=2.0))
    trace = _pid_trace(model, [1.0] * 3000)
    assert np.max(np.abs(trace - trace[0])) < 1e-14


def test_pid_speed_regulation_is_the_permanent_droop():
    model = PIDGovernor(PIDGovernorParameters(KD=1.0))
    # The droop loop settles with the time constant 1 / (KI Rp), about 63 s.
    final = _pid_trace(model, [1.002] * 20000, step=0.1)[-1]
    assert final[4] == pytest.approx(model.p.gate_0 - 0.002 / model.p.Rp, abs=1e-6)


def test_pid_respects_rate_and_gate_limits():
    model = PIDGovernor(PIDGovernorParameters(KD=2.0))
    p = model.p
    trace = _pid_trace(model, [0.8] * 2000 + [1.2] * 4000)
    gate = trace[:, 4]
    rates = np.diff(gate) / 0.01
    assert rates.max() <= p.MXGTOR + 1e-12 and rates.min() >= p.MXGTCR - 1e-12
    assert gate.min() >= p.GMIN and gate.max() <= p.GMAX
    assert gate.max() == p.GMAX and gate[-1] == p.GMIN
    # no wind-up: right after the speed reverses the gate leaves GMAX within a second
    assert gate[2000 + 100] < p.GMAX


def test_proportional_governor_is_a_limited_gain():
    model = ProportionalGovernor(ProportionalGovernorParameters(K=3.0, gate_0=0.8))
    model.initialize((1.0, 1.0, 0.0))
    assert model.output((), (0.99, 1.0, 0.0))[0] == pytest.approx(0.8 + 3.0 * 0.01)
    assert model.output((), (0.9, 1.0, 0.0))[0] == 1.0  # GMAX
    assert model.output((), (1.5, 1.0, 0.0))[0] == 0.0  # GMIN


GOVERNORS = ["governor_mechanical", "governor_enhanced", "governor_pid",
             "governor_proportional"]


@pytest.mark.parametrize("key", GOVERNORS)
def test_every_governor_in_the_default_loop_stays_in_steady_state(fmu_paths, key):
    from hydrofmu.master.cosim import CoSimulation

    loop = {"governor": fmu_paths[key], "turbine": fmu_paths["turbine_inelastic"],
            "rotor": fmu_paths["rotor_isolated"]}
    with CoSimulation(loop) as simulation:
        result = simulation.run(120.0, 0.01)
    for name in result.names[1:]:
        assert np.max(np.abs(result[name] - result[name][0])) < 1e-9, name


def test_pid_droop_on_power_regulates_speed_by_rp_times_power(fmu_paths):
    """Droop from the electrical power: after a 0.1 pu load increase the speed settles
    Rp x 0.1 below rated."""
    from hydrofmu.master.cosim import CoSimulation
    from hydrofmu.master.scenario import Event

    loop = {"governor": fmu_paths["governor_pid"], "turbine": fmu_paths["turbine_inelastic"],
            "rotor": fmu_paths["rotor_isolated"]}
    with CoSimulation(loop, {"governor": {"droop_on_power": 1.0, "gate_0": 0.762}}) as sim:
        result = sim.run(300.0, 0.01, (Event(1.0, "rotor", "load_change", 0.1),))
    assert result["rotor.speed"][-1] == pytest.approx(1.0 - 0.05 * 0.1, abs=2e-5)
    assert result["rotor.elec_power"][-1] - result["rotor.elec_power"][0] == pytest.approx(
        0.1, abs=1e-3)


@pytest.mark.parametrize("key", GOVERNORS)
@pytest.mark.parametrize("gate_0", [0.0, 0.45, 1.0])
def test_every_governor_fmu_starts_steady_at_any_gate(fmu_paths, key, gate_0):
    from hydrofmu.master.cosim import CoSimulation

    with CoSimulation({"g": fmu_paths[key]}, {"g": {"gate_0": gate_0}}) as simulation:
        result = simulation.run(30.0, 0.01)
    assert np.all(result["g.gate"] == gate_0)


def _governed_scenarios():
    from hydrofmu.master.scenario import SCENARIO_DIR

    for path in sorted(SCENARIO_DIR.glob("*.toml")):
        scenario = load_scenario(path)
        if "governor" in scenario.components:
            yield scenario.name


@pytest.mark.parametrize("name", list(_governed_scenarios()))
def test_governor_limits_hold_in_every_shipped_scenario(fmu_dir, name):
    from hydrofmu.master.run import co_simulate
    from hydrofmu.registry import REGISTRY

    scenario = load_scenario(name)
    model = REGISTRY[scenario.components["governor"]].model
    p = model.Parameters(**scenario.parameters.get("governor", {}))
    result = co_simulate(scenario, fmu_dir)
    gate = result["governor.gate"]
    rate = np.diff(gate) / scenario.step
    slack = 1e-9
    assert p.GMIN - slack <= gate.min() and gate.max() <= p.GMAX + slack
    if hasattr(p, "MXGTOR"):
        low = min(p.MXGTCR, getattr(p, "MXBGCR", p.MXGTCR))
        assert low - slack <= rate.min() and rate.max() <= p.MXGTOR + slack
