"""SSP 1.0 packages: written by hydrofmu, run by hydrofmu's master and by fmpy's."""
from __future__ import annotations

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd, read_ssv

from hydrofmu.cli import main
from hydrofmu.files import plant_from_sheet, save_plant
from hydrofmu.harness.scenario import Scenario
from hydrofmu.harness.ssp import run_ssp, write_ssp
from hydrofmu.plant import appendix_plant


def _load_step(t):
    return 0.1 if t >= 1.0 - 1e-9 else 0.0


@pytest.fixture(scope="module")
def package(fmu_dir, tmp_path_factory):
    plant = plant_from_sheet(appendix_plant(), gate=0.762)
    components = {name: (s.model, s.parameters) for name, s in plant.components().items()}
    return write_ssp(tmp_path_factory.mktemp("ssp") / "plant.ssp", components, fmu_dir,
                     system_inputs=["rotor.load_change"])


def test_the_harness_runs_the_package_as_it_runs_the_fmus(package, fmu_dir):
    """The package holds the same FMUs, parameters and connections as the scenario: the same
    trajectory to rounding."""
    from_package = run_ssp(package, 30.0, 0.01, {"load_change": _load_step})
    scenario = Scenario(name="s", description="", stop_time=30.0, step=0.01,
                        components={"turbine": "turbine_inelastic",
                                    "governor": "governor_mechanical",
                                    "rotor": "rotor_isolated"},
                        parameters={"governor": {"gate_0": 0.762}})
    from hydrofmu.harness.cosim import CoSimulation
    from hydrofmu.harness.run import scenario_fmus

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


def test_ssp_command_writes_a_package(tmp_path):
    plant = save_plant(tmp_path / "plant.toml", plant_from_sheet(appendix_plant()))
    out = tmp_path / "plant.ssp"
    assert main(["ssp", str(plant), "--out", str(out), "--fmu-dir", str(tmp_path / "fmus")]) == 0
    assert read_ssd(str(out)).system.name == "plant"
