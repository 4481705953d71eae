"""The co-simulated closed loop against the monolithic reference, scenarios, CLI, results."""
from __future__ import annotations

import numpy as np
import pytest

from hydrofmu.cli import main
from hydrofmu.master.cosim import CoSimulation, SimulationError
from hydrofmu.master.reference import simulate_reference
from hydrofmu.master.results import Result
from hydrofmu.master.run import co_simulate, run_scenario, scenario_fmus
from hydrofmu.master.scenario import load_scenario
from hydrofmu.params import ParameterError

SIGNALS = ("rotor.speed", "governor.gate", "turbine.mech_power", "turbine.head")


def _max_errors(result: Result, reference: Result, every: int) -> dict[str, float]:
    """Largest difference per signal at the reference times (every ``every``-th row)."""
    rows = result.data[::every]
    assert rows[:, 0] == pytest.approx(reference.time, abs=1e-9)
    return {s: float(np.max(np.abs(rows[:, result.names.index(s)] - reference[s])))
            for s in SIGNALS}


def test_load_increase_matches_monolithic_reference_and_converges_first_order(fmu_dir):
    """The 0.1 pu load increase (Fig. 22 short term), co-simulated at 40, 20, 10 and 5 ms.

    The reference is the same closed loop solved monolithically (DOP853, rtol 1e-10) at 5 ms
    points. The co-simulation error is the coupling error of holding inputs over a step: first
    order, so it halves with the step. At the default 10 ms it measured 1.3e-4 pu on speed and
    4.7e-4 pu on head; the bound is 3e-4 pu on speed and 1e-3 pu on the other signals.
    """
    scenario = load_scenario("load_increase").with_step(0.005)
    scenario = type(scenario)(**{**scenario.__dict__, "stop_time": 30.0})
    reference = simulate_reference(scenario)
    errors = {}
    for step in (0.04, 0.02, 0.01, 0.005):
        result = co_simulate(scenario.with_step(step), fmu_dir)
        every = int(round(step / 0.005))
        errors[step] = _max_errors(result, Result(reference.names, reference.data[::every]),
                                   1)
    at_default = errors[0.01]
    assert at_default["rotor.speed"] < 3e-4
    assert max(at_default.values()) < 1e-3
    for coarse, fine in ((0.04, 0.02), (0.02, 0.01), (0.01, 0.005)):
        for signal in SIGNALS:
            ratio = errors[coarse][signal] / errors[fine][signal]
            assert 1.7 < ratio < 2.3, (signal, coarse, fine, ratio)


def test_load_increase_physics(fmu_dir):
    """Speed dips, the governor opens the gate, and the speed settles at the droop line."""
    scenario = load_scenario("load_increase")
    result = co_simulate(scenario, fmu_dir)
    speed, gate = result["rotor.speed"], result["governor.gate"]
    assert speed.min() < 0.96 and gate[-1] > gate[0] + 0.05
    p = scenario.parameters["governor"]
    rp = 0.05  # Appendix permanent droop
    assert 1 - speed[-1] == pytest.approx(rp * (gate[-1] - p["gate_0"]), rel=2e-3)
    assert result["turbine.mech_power"][-1] == pytest.approx(result["rotor.elec_power"][-1],
                                                             abs=1e-3)


def test_load_rejection_raises_speed_and_closes_gate(fmu_dir):
    result = co_simulate(load_scenario("load_rejection"), fmu_dir)
    assert result["rotor.speed"].max() > 1.01
    assert result["governor.gate"][-1] < 0.9 - 0.1


def test_simulate_command_writes_csv_and_png(fmu_dir, tmp_path, capsys):
    assert main(["simulate", "load_increase", "--fmu-dir", str(fmu_dir),
                 "--out", str(tmp_path)]) == 0
    csv, png = tmp_path / "load_increase.csv", tmp_path / "load_increase.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    result = Result.from_csv(csv)
    assert result.names[0] == "time" and "rotor.speed" in result.names
    assert len(result.time) == 6001 and result.time[-1] == 60.0
    assert "wrote" in capsys.readouterr().out


def test_failed_run_writes_no_result(fmu_dir, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    # a valid scenario whose run fails: a load of 3 pu more than the turbine's power stalls the
    # rotor (a nan in a scenario is refused with the file, before anything runs)
    bad.write_text('stop_time = 5.0\nstep = 0.01\n[components]\nrotor = "rotor_isolated"\n'
                   '[[events]]\ntime = 2.0\ninput = "rotor.load_change"\nvalue = 3.0\n')
    assert main(["simulate", str(bad), "--fmu-dir", str(fmu_dir), "--out", str(tmp_path)]) == 1
    error = capsys.readouterr().err
    assert "rotor: fmi2DoStep failed at t = 3.33 s" in error
    assert "the unit has stalled" in error
    assert not (tmp_path / "bad.csv").exists() and not list(tmp_path.glob("*.png"))
    partial = Result.from_csv(tmp_path / "bad.partial.csv")  # what was computed, marked
    assert partial.time[-1] == pytest.approx(3.33) and len(partial.time) == 334
    assert "partial results (up to t = 3.33 s)" in error


def test_missing_fmu_names_the_file(tmp_path):
    scenario = load_scenario("load_increase")
    with pytest.raises(SimulationError, match=r"HydroGovernorMechanical.fmu not found"):
        co_simulate(scenario, tmp_path)


@pytest.mark.parametrize("text, message", [
    ("stop_time = 1\nstep = 0.01\n[components]\ng = 'nope'\n", r"unknown model"),
    ("stop_time = 1\nstep = -0.01\n[components]\ng = 'governor_mechanical'\n",
     r"step = -0.01: expected a number > 0"),
    ("stop_time = 1\nstep = 0.01\n[components]\ng = 'governor_mechanical'\n"
     "[parameters.g]\nTx = 1\n", r"\[parameters.g\] Tx: not a parameter"),
    ("stop_time = 1\nstep = 0.01\n[components]\ng = 'governor_mechanical'\n"
     "[parameters.g]\nTR = -1.0\n", r"TR = -1.0 s is out of range"),
    ("stop_time = 1\nstep = 0.01\n[components]\ng = 'governor_mechanical'\n"
     "[[events]]\ntime = 1\ninput = 'g.torque'\nvalue = 1\n", r"g has no input 'torque'"),
    ("stop_time = 1\nstep = 0.01\n", r"missing key 'components'"),
    ("stop = 1\n", r"unknown key\(s\) stop"),
])
def test_bad_scenario_files_name_file_and_key(tmp_path, text, message):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ParameterError, match=rf"s.toml: .*{message}"):
        load_scenario(path)


def test_unknown_scenario_lists_the_shipped_ones():
    with pytest.raises(ParameterError, match=r"load_increase, load_rejection"):
        load_scenario("nonexistent")


def test_stop_time_must_be_whole_steps(fmu_dir):
    scenario = load_scenario("load_increase")
    with CoSimulation(scenario_fmus(scenario, fmu_dir)) as simulation:
        with pytest.raises(SimulationError, match="whole number of steps"):
            simulation.run(1.005, 0.01)
        with pytest.raises(SimulationError, match="initial_connections = 'none': expected "
                                                  "'settled' or 'zero'"):
            simulation.run(1.0, 0.01, initial_connections="none")


def test_run_scenario_returns_paths(fmu_dir, tmp_path):
    output = run_scenario(load_scenario("load_rejection"), fmu_dir, tmp_path, plot=False)
    assert output.csv.exists() and output.png is None
