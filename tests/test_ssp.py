"""SSP 1.0 packages: written by hydrofmu, run by hydrofmu's master, by libcosim (libcosimpy)
and by fmpy's."""
from __future__ import annotations

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd, read_ssv

from hydrofmu.cli import main
from hydrofmu.exchange.parameter_files import plant_from_sheet, save_plant
from hydrofmu.master.scenario import Scenario
from hydrofmu.master.ssp import run_ssp, write_ssp
from hydrofmu.plant import appendix_plant


def _load_step(t):
    return 0.1 if t >= 1.0 - 1e-9 else 0.0


def _components():
    plant = plant_from_sheet(appendix_plant(), gate=0.762)
    return {name: (s.model, s.parameters) for name, s in plant.components().items()}


@pytest.fixture(scope="module")
def package(fmu_dir, tmp_path_factory):
    """A package with the system input load_change, as fmpy's simulate_ssp drives it."""
    return write_ssp(tmp_path_factory.mktemp("ssp") / "plant.ssp", _components(), fmu_dir,
                     system_inputs=["rotor.load_change"])


@pytest.fixture(scope="module")
def plain_package(fmu_dir, tmp_path_factory):
    """A package as ``hydrofmu ssp`` writes it by default: no connectors of the system."""
    return write_ssp(tmp_path_factory.mktemp("ssp") / "plain.ssp", _components(), fmu_dir)


def _run_in_libcosim(package, stop_time: float, step: float, load_step_at: float | None):
    """libcosim runs the package file itself (components, connections and parameter set from
    the SSD and SSV); the rotor's load_change is overridden from ``load_step_at`` on, as a
    libcosim scenario does. The rotor speed after each step."""
    libcosim = pytest.importorskip("libcosimpy.CosimExecution")
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = libcosim.CosimExecution.from_ssp_file(str(package.resolve()),
                                                      step_size=int(round(step * 1e9)))
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    assert set(index) == {"turbine", "governor", "rotor"}
    variables = {name: {v.name.decode(): v.reference for v in execution.slave_variables(i)}
                 for name, i in index.items()}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator)
    speeds = []
    for n in range(int(round(stop_time / step))):
        if load_step_at is not None and n == int(round(load_step_at / step)):
            manipulator.slave_real_values(index["rotor"], [variables["rotor"]["load_change"]],
                                          [0.1])
        assert execution.step()
        speeds.append(observer.last_real_values(index["rotor"],
                                                [variables["rotor"]["speed"]])[0])
    gate_0 = observer.last_real_values(index["governor"], [variables["governor"]["gate_0"]])
    return np.array(speeds), gate_0[0]


def test_libcosim_runs_the_package_as_hydrofmus_master_does(plain_package):
    """The default package loads in libcosim (before: refused, "No such node
    (<xmlattr>.startElement)", for the connection from the system's own connector), which
    applies its parameter set and runs it as hydrofmu's master does: the load step at 1 s, the
    same rotor speed to 1e-12 pu (both settle the connections during initialisation and
    exchange once per step; rounding only)."""
    speeds, gate_0 = _run_in_libcosim(plain_package, 30.0, 0.01, load_step_at=1.0)
    ours = run_ssp(plain_package, 30.0, 0.01, {"rotor.load_change": _load_step})
    assert gate_0 == 0.762  # from the package's parameter set, not the FMU's default
    np.testing.assert_allclose(speeds, ours["rotor.speed"][1:], rtol=0, atol=1e-12)
    assert speeds.min() < 0.96  # the load step did reach the rotor


def test_libcosim_holds_the_steady_state_of_a_package_with_no_disturbance(plain_package):
    speeds, _ = _run_in_libcosim(plain_package, 60.0, 0.01, load_step_at=None)
    assert np.max(np.abs(speeds - 1.0)) < 1e-9


@pytest.mark.xfail(strict=True, reason="fmpy 0.3.32's simulate_ssp gives every connection "
                   "0.0 in its first step (a closed gate, no speed, no power), whatever the "
                   "package says; no FMU can tell that from a real input of 0")
def test_fmpy_ssp_simulator_holds_the_steady_state_of_a_package_with_no_disturbance(
        plain_package):
    """The issue's requirement, which fmpy's SSP master cannot meet today (the speed falls to
    0.84 pu with the package's parameter set, 0.78 without it); strict, so that an fmpy that
    starts its connections from the components' outputs turns this test red and the note in
    README gets revised."""
    parameters = read_ssv(str(plain_package), resource="resources/parameters.ssv")
    result = simulate_ssp(str(plain_package), stop_time=60.0, step_size=0.01,
                          parameter_set=parameters)
    assert np.max(np.abs(result["rotor.speed"] - 1.0)) < 1e-6


def test_the_harness_runs_the_package_as_it_runs_the_fmus(package, fmu_dir):
    """The package holds the same FMUs, parameters and connections as the scenario: the same
    trajectory to rounding."""
    from_package = run_ssp(package, 30.0, 0.01, {"load_change": _load_step})
    scenario = Scenario(name="s", description="", stop_time=30.0, step=0.01,
                        components={"turbine": "turbine_inelastic",
                                    "governor": "governor_mechanical",
                                    "rotor": "rotor_isolated"},
                        parameters={"governor": {"gate_0": 0.762}})
    from hydrofmu.master.cosim import CoSimulation
    from hydrofmu.master.run import scenario_fmus

    with CoSimulation(scenario_fmus(scenario, fmu_dir), scenario.start_values()) as simulation:
        direct = simulation.run(30.0, 0.01, signals={"rotor.load_change": _load_step})
    assert from_package["rotor.speed"] == pytest.approx(direct["rotor.speed"], abs=1e-14)
    assert from_package["rotor.speed"].min() < 0.96


def test_fmpy_reads_and_runs_the_package(package):
    """fmpy validates the SSD against the SSP 1.0 schema, applies the parameter set (the
    governor holds its gate_0 of 0.762 at t = 0), and routes the connections by port name."""
    ssd = read_ssd(str(package))  # schema validation
    assert ssd.system.name == "plant"
    parameters = read_ssv(str(package), resource="resources/parameters.ssv")
    result = simulate_ssp(str(package), stop_time=5.0, step_size=0.01,
                          parameter_set=parameters, input={"load_change": _load_step})
    assert result["governor.gate"][0] == pytest.approx(0.762, abs=2e-3)
    assert np.all(result["rotor.mech_power"][1:] == result["turbine.mech_power"][1:])
    assert result["rotor.load_change"][-1] == 0.1


def test_fmpy_ssp_simulator_and_ours_agree_when_they_start_alike(package):
    """The package means the same to both tools: same FMUs, parameters and connections give
    the same trajectories, to the last bit, once both masters start alike. fmpy's SSP master
    (0.3.32) differs from ours in two ways, reproduced here: every connection carries 0 in its
    first step (no exchange during initialisation: our initial_connections="zero"), and a
    system input reaches its component one step late (fmpy copies connector values after the
    step: the load step is given to ours delayed by h). Both are Jacobi schemes otherwise, so
    the agreement is exact (tolerance: 1e-12 pu, rounding only)."""
    h = 0.01
    parameters = read_ssv(str(package), resource="resources/parameters.ssv")
    theirs = simulate_ssp(str(package), stop_time=30.0, step_size=h,
                          parameter_set=parameters, input={"load_change": _load_step})
    ours = run_ssp(package, 30.0, h, {"load_change": lambda t: _load_step(t - h)},
                   initial_connections="zero")
    n = len(theirs)  # fmpy's row k holds the values after step k: ours is row k + 1
    for name in ("rotor.speed", "rotor.elec_power", "turbine.mech_power", "governor.gate"):
        assert np.max(np.abs(theirs[name] - ours[name][1:n + 1])) <= 1e-12, name
    assert ours["rotor.speed"].min() < 0.96  # the load step did reach the rotor


def test_fmpy_ssp_simulators_zero_start_is_a_large_disturbance(package):
    """Why the harness settles the connections during initialisation by default: with fmpy's
    start the turbine sees a closed gate for the first 10 ms (no flow, negative power) and the
    plant takes a transient that a settled start does not have (over 1e-2 pu of speed)."""
    settled = run_ssp(package, 30.0, 0.01)
    zero = run_ssp(package, 30.0, 0.01, initial_connections="zero")
    assert zero["turbine.mech_power"][1] < 0.0
    assert np.max(np.abs(zero["rotor.speed"] - settled["rotor.speed"])) > 1e-2
    assert np.max(np.abs(settled["rotor.speed"] - 1.0)) < 1e-9  # settled: steady state


def test_ssp_command_writes_a_package_that_libcosim_loads(tmp_path):
    plant = save_plant(tmp_path / "plant.toml", plant_from_sheet(appendix_plant()))
    out = tmp_path / "plant.ssp"
    assert main(["ssp", str(plant), "--out", str(out), "--fmu-dir", str(tmp_path / "fmus")]) == 0
    ssd = read_ssd(str(out))
    assert ssd.system.name == "plant" and ssd.system.connectors == []
    speeds, _ = _run_in_libcosim(out, 1.0, 0.01, load_step_at=None)
    assert np.max(np.abs(speeds - 1.0)) < 1e-9


def test_ssp_command_makes_the_system_inputs_it_is_asked_for(tmp_path):
    plant = save_plant(tmp_path / "plant.toml", plant_from_sheet(appendix_plant()))
    out = tmp_path / "plant.ssp"
    assert main(["ssp", str(plant), "--out", str(out), "--fmu-dir", str(tmp_path / "fmus"),
                 "--system-input", "rotor.load_change"]) == 0
    assert [c.name for c in read_ssd(str(out)).system.connectors] == ["load_change"]
    result = run_ssp(out, 2.0, 0.01, {"load_change": _load_step})
    assert result["rotor.speed"][-1] < 0.999


def test_ssp_command_names_a_system_input_that_is_no_components_input(tmp_path, capsys):
    plant = save_plant(tmp_path / "plant.toml", plant_from_sheet(appendix_plant()))
    code = main(["ssp", str(plant), "--out", str(tmp_path / "p.ssp"),
                 "--fmu-dir", str(tmp_path / "fmus"), "--system-input", "rotor.load"])
    error = capsys.readouterr().err
    assert code == 2 and "'rotor.load'" in error and "rotor.load_change" in error
    assert not (tmp_path / "p.ssp").exists() and not (tmp_path / "fmus").exists()


def test_ssp_command_takes_the_shipped_plant_by_name(tmp_path, monkeypatch):
    """``hydrofmu ssp appendix``: the shipped Appendix plant (Fig. 5 conduit, Fig. 13
    governor, rotor), its FMUs in fmus/appendix/. Wired together they sit in steady state at
    the rated gate: the speed stays 1 to 1e-12 pu over 60 s (initialisation solves the steady
    state, so every derivative is zero to rounding; measured: exactly 0), while a load step
    does move it, so the FMUs are live and wired."""
    monkeypatch.chdir(tmp_path)
    assert main(["ssp", "appendix", "--out", "appendix.ssp"]) == 0
    assert sorted(p.name for p in (tmp_path / "fmus" / "appendix").glob("*.fmu")) == [
        "HydroGovernorMechanical.fmu", "HydroTurbineSurgeTank.fmu", "RotorIsolatedLoad.fmu"]
    steady = run_ssp(tmp_path / "appendix.ssp", 60.0, 0.01)
    assert np.max(np.abs(steady["rotor.speed"] - 1.0)) < 1e-12
    assert steady["governor.gate"][-1] == pytest.approx(0.9, abs=1e-12)
    stepped = run_ssp(tmp_path / "appendix.ssp", 5.0, 0.01, {"rotor.load_change": _load_step})
    assert stepped["rotor.speed"][-1] < 0.999
