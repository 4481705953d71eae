"""The built FMUs: valid, self-describing, steady, self-contained, and failing cleanly."""
from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from hydrofmu.master.cosim import CoSimulation, SimulationError
from hydrofmu.master.run import co_simulate
from hydrofmu.master.scenario import Event, Scenario
from hydrofmu.master.wiring import Connection
from hydrofmu.registry import REGISTRY
from hydrofmu.units import UNITS

HERE = Path(__file__).parent


@pytest.fixture(scope="module", params=["default", "python"])
def fmu_paths(request, fmu_paths, python_fmu_paths):
    """Every test here runs on the FMUs ``hydrofmu build`` makes (native where the model has
    a C implementation) and on the pythonfmu FMUs (``--backend python``)."""
    return fmu_paths if request.param == "default" else python_fmu_paths


@pytest.mark.parametrize("key", list(REGISTRY))
def test_fmu_passes_fmpy_validate(fmu_paths, key):
    assert validate_fmu(str(fmu_paths[key])) == []


@pytest.mark.parametrize("key", list(REGISTRY))
def test_every_variable_has_unit_and_description(fmu_paths, key):
    with zipfile.ZipFile(fmu_paths[key]) as fmu:
        root = ElementTree.fromstring(fmu.read("modelDescription.xml"))
    units = {u.get("name") for u in root.find("UnitDefinitions")}
    for scalar in root.find("ModelVariables"):
        assert scalar.get("description"), scalar.get("name")
        real = scalar.find("Real")
        if real is not None:
            assert real.get("unit") in units, scalar.get("name")
        if scalar.get("causality") == "output":
            assert scalar.get("initial") == "calculated"
    for unit in root.find("UnitDefinitions"):
        base = unit.find("BaseUnit")
        expected = {k: (repr(float(v)) if k == "factor" else str(int(v)))
                    for k, v in UNITS[unit.get("name")].items()}
        assert (base.attrib if base is not None else {}) == expected, unit.get("name")
    model = REGISTRY[key].model
    names = {s.get("name"): s for s in root.find("ModelVariables")}
    for port in model.inputs:
        assert names[port.name].get("causality") == "input"
    for port in model.outputs:
        assert names[port.name].get("causality") == "output"


def test_port_names_and_units_are_the_same_in_every_fmu(fmu_paths):
    seen = {}
    for path in fmu_paths.values():
        for v in read_model_description(str(path)).modelVariables:
            if v.causality in ("input", "output"):
                expected = ("Integer", None) if v.name == "limit_flag" else ("Real", "pu")
                assert seen.setdefault(v.name, (v.type, v.unit)) == (v.type, v.unit) \
                    == expected, v.name
    assert {"gate", "speed", "mech_power", "elec_power", "load_change"} <= set(seen)


def _default_loop(fmu_paths):
    return {"governor": fmu_paths["governor_mechanical"],
            "turbine": fmu_paths["turbine_inelastic"], "rotor": fmu_paths["rotor_isolated"]}


def test_defaults_wired_by_port_name_stay_in_steady_state_for_600_s(fmu_paths):
    with CoSimulation(_default_loop(fmu_paths)) as simulation:
        result = simulation.run(600.0, 0.01)
    for name in result.names[1:]:
        drift = np.max(np.abs(result[name] - result[name][0]))
        assert drift < 1e-9, (name, drift)
    assert result["rotor.speed"][0] == 1.0
    assert result["governor.gate"][0] == pytest.approx(0.9)


def test_fmus_run_from_the_code_they_carry_in_a_fresh_process(python_fmu_paths, tmp_path):
    """pythonfmu FMUs run the package they carry, never an installed hydrofmu."""
    out = tmp_path / "standalone.json"
    paths = [str(p) for p in _default_loop(python_fmu_paths).values()]
    subprocess.run([sys.executable, str(HERE / "standalone_cosim.py"), str(out), *paths],
                   check=True, timeout=300)
    report = json.loads(out.read_text())
    assert report["blocked_imports"] == [] and not report["hydrofmu_imported"]
    assert report["embedded_modules"], "the FMUs must run their embedded package"
    # The same closed loop in this process (by the harness) gives the same trajectory.
    scenario = Scenario(name="s", description="", stop_time=20.0, step=0.01,
                        components={"governor": "governor_mechanical",
                                    "turbine": "turbine_inelastic", "rotor": "rotor_isolated"},
                        events=(Event(1.0, "rotor", "load_change", 0.1),))
    here = co_simulate(scenario, Path(paths[0]).parent)["rotor.speed"][1:]
    assert np.max(np.abs(np.array(report["speed"]) - here)) < 1e-12
    assert min(report["speed"]) < 0.97  # the load increase did reach the rotor


def _memory_errors_of_fmus(valgrind_log: str) -> list[str]:
    """The memory errors valgrind reports with an FMU binary (shim or pythonfmu's) or the
    unloading of one on the stack. The interpreter's own reports (this Python is not built
    for valgrind) and the dynamic loader's reading of rpaths are left aside."""
    blocks = re.split(r"\n==\d+== \n", valgrind_log)
    return [block for block in blocks
            if re.search(r"== (Invalid|Use of uninitialised|Conditional jump|Mismatched)", block)
            and ("/binaries/linux64/" in block or "dlclose" in block)]


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="needs valgrind")
@pytest.mark.parametrize("mode", ["harness", "keep"])
def test_the_host_exits_with_its_heap_intact(fmu_paths, tmp_path, mode):
    """Closing an FMU, or exiting with it still loaded, must not touch freed memory. Two
    defects did, and corrupted the heap at random (seen as "corrupted double-linked list" as a
    co-simulation process exited): pythonfmu's library destructor clears a C++ global that
    the exit handlers already destroyed (the shim now releases that state first:
    hydrofmu/backends/pythonfmu/shim.c, release_inner); and the harness unloaded each FMU's
    binary twice (fmpy's freeInstance already unloads it)."""
    log = tmp_path / "valgrind.log"
    subprocess.run(["valgrind", f"--log-file={log}", "--num-callers=30", sys.executable,
                    str(HERE / "host_exit.py"), str(fmu_paths["rotor_isolated"]), mode],
                   check=True, timeout=600, env={**os.environ, "PYTHONMALLOC": "malloc"})
    assert _memory_errors_of_fmus(log.read_text()) == []


def _instance(path: Path, name: str = "x"):
    md = read_model_description(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), instanceName=name,
                    modelIdentifier=md.coSimulation.modelIdentifier)
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


def _initialise(fmu) -> None:
    """The calls that take an instantiated FMU to stepping mode."""
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()


def test_bad_parameter_gives_fmi2error_with_message_not_fatal(fmu_paths):
    with CoSimulation({"governor": fmu_paths["governor_mechanical"]},
                      {"governor": {"Tg": -0.5}}) as simulation:
        with pytest.raises(SimulationError) as failure:
            simulation.run(1.0, 0.01)
    text = str(failure.value)
    # The master reads outputs during initialisation mode, so the error shows there.
    assert "(initialisation) failed" in text and "status 3 (error)" in text
    assert "Tg = -0.5 s is out of range: expected >= 0.001 and <= 100" in text
    # Without reads in initialisation mode, fmi2ExitInitializationMode reports it.
    fmu, vrs = _instance(fmu_paths["governor_mechanical"])
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([vrs["Tg"]], [-0.5])
    fmu.enterInitializationMode()
    with pytest.raises(FMICallException, match=r"fmi2ExitInitializationMode .*status 3"):
        fmu.exitInitializationMode()
    fmu.freeInstance()
    # The process is fine and a new instance of the same FMU works.
    with CoSimulation({"governor": fmu_paths["governor_mechanical"]}) as simulation:
        assert simulation.run(1.0, 0.01)["governor.gate"][-1] == pytest.approx(0.9)


def test_gmin_above_gmax_in_the_fmu(fmu_paths):
    with CoSimulation({"g": fmu_paths["governor_mechanical"]},
                      {"g": {"GMIN": 0.8, "GMAX": 0.5, "gate_0": 0.6}}) as simulation:
        with pytest.raises(SimulationError, match=r"GMIN = 0.8 pu must be below GMAX = 0.5"):
            simulation.run(1.0, 0.01)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_gives_fmi2error_and_the_instance_stays_failed(fmu_paths, bad):
    fmu, vrs = _instance(fmu_paths["turbine_inelastic"])
    fmu.instantiate()
    _initialise(fmu)
    fmu.doStep(0.0, 0.01)
    with pytest.raises(FMICallException, match="status 3"):
        fmu.setReal([vrs["gate"]], [bad])
    with pytest.raises(FMICallException, match="status 3"):
        fmu.doStep(0.01, 0.01)  # does not pretend to be healthy
    assert fmu.getInteger([vrs["fmu_status"]]) == [3]
    fmu.reset()  # fmi2Reset brings it back
    _initialise(fmu)
    fmu.doStep(0.0, 0.01)
    fmu.freeInstance()


def test_error_messages_name_the_variable_and_value(fmu_paths):
    with CoSimulation({"turbine": fmu_paths["turbine_inelastic"]}) as simulation:
        events = (Event(0.5, "turbine", "speed", math.nan),)
        with pytest.raises(SimulationError, match=r"input speed = nan is not finite"):
            simulation.run(1.0, 0.01, events)


def test_step_checks_give_fmi2error(fmu_paths):
    fmu, vrs = _instance(fmu_paths["rotor_isolated"])
    fmu.instantiate()
    with pytest.raises(FMICallException, match="status 3"):
        fmu.doStep(0.0, 0.01)  # before initialisation
    fmu.reset()
    _initialise(fmu)
    with pytest.raises(FMICallException, match="status 3"):
        fmu.doStep(0.0, 0.0)  # step size must be > 0
    fmu.reset()
    _initialise(fmu)
    fmu.doStep(0.0, 0.01)
    with pytest.raises(FMICallException, match="status 3"):
        fmu.doStep(0.5, 0.01)  # current time does not match
    fmu.reset()
    _initialise(fmu)
    with pytest.raises(FMICallException, match="status 3"):
        fmu.setReal([vrs["H"]], [5.0])  # a fixed parameter after initialisation
    fmu.freeInstance()


def test_all_fmus_load_together_with_many_instances(fmu_paths):
    """Two closed loops side by side in one process keep separate states."""
    loop = _default_loop(fmu_paths)
    links = [Connection(f"{source}{i}", port, f"{target}{i}") for i in (1, 2)
             for source, port, target in (("governor", "gate", "turbine"),
                                          ("rotor", "speed", "turbine"),
                                          ("rotor", "speed", "governor"),
                                          ("turbine", "mech_power", "rotor"))]
    with CoSimulation({f"{n}{i}": p for i in (1, 2) for n, p in loop.items()},
                      connections=links) as simulation:
        result = simulation.run(10.0, 0.01, (Event(1.0, "rotor1", "load_change", 0.1),))
    assert result["rotor2.speed"] == pytest.approx(np.ones_like(result.time), abs=1e-12)
    assert result["rotor1.speed"].min() < 0.99


@pytest.mark.parametrize("key", list(REGISTRY))
def test_fmu_state_restores_and_serialises_bit_for_bit(fmu_paths, key):
    """Run to t1, save, run to t2, restore, run to t2 again: identical; likewise from the
    serialised state in a fresh instance."""
    model = REGISTRY[key].model
    outputs = [p.name for p in model.outputs if not p.integer] + [s.name for s in model.states]

    def start(name):
        fmu, vrs = _instance(fmu_paths[key], name)
        fmu.instantiate()
        _initialise(fmu)
        return fmu, vrs

    def run(fmu, vrs, first, last):
        for n in range(first, last):
            fmu.doStep(n * 0.01, 0.01)
        return fmu.getReal([vrs[o] for o in outputs])

    fmu, vrs = start("a")
    first_input = model.inputs[0]
    fmu.setReal([vrs[first_input.name]], [first_input.start * 0.98])
    run(fmu, vrs, 0, 100)
    state = fmu.getFMUstate()
    reference = run(fmu, vrs, 100, 250)
    fmu.setFMUstate(state)
    assert run(fmu, vrs, 100, 250) == reference
    other, other_vrs = start("b")
    other.setFMUstate(other.deSerializeFMUstate(fmu.serializeFMUstate(state)))
    assert run(other, other_vrs, 100, 250) == reference
    fmu.freeFMUstate(state)
    fmu.freeInstance()
    other.freeInstance()


@pytest.mark.parametrize("key", list(REGISTRY))
def test_every_fmu_alone_starts_and_stays_in_steady_state(fmu_paths, key):
    with CoSimulation({"m": fmu_paths[key]}) as simulation:
        result = simulation.run(60.0, 0.01)
    for name in result.names[1:]:
        assert np.max(np.abs(result[name] - result[name][0])) < 1e-9, name


TURBINES = [k for k, e in REGISTRY.items()
            if {"gate", "speed"} <= {p.name for p in e.model.inputs}]


@pytest.mark.parametrize("key", TURBINES)
def test_every_turbine_in_the_default_loop_stays_in_steady_state(fmu_paths, key):
    """Governor, this turbine and the rotor wired by port name with default parameters."""
    loop = {"governor": fmu_paths["governor_mechanical"], "turbine": fmu_paths[key],
            "rotor": fmu_paths["rotor_isolated"]}
    with CoSimulation(loop) as simulation:
        result = simulation.run(120.0, 0.01)
    for name in result.names[1:]:
        assert np.max(np.abs(result[name] - result[name][0])) < 1e-9, name


@pytest.mark.parametrize("key", list(REGISTRY))
def test_every_fmu_carries_its_documentation(fmu_paths, key):
    with zipfile.ZipFile(fmu_paths[key]) as fmu:
        page = fmu.read("documentation/index.html").decode()
    model = REGISTRY[key].model
    assert model.figure.split(",")[0] in page
    for f, info in model.Parameters.fields():
        assert f"<td>{f.name}</td><td>{info.unit}</td>" in page
    for port in (*model.inputs, *model.outputs):
        assert f"<td>{port.name}</td>" in page
    native = read_model_description(str(fmu_paths[key])).coSimulation.needsExecutionTool \
        is False
    assert ("needs nothing but this FMU" if native else "numpy and scipy") in page
