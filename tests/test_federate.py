"""hydrofmu federates on HELICS: a scenario split into three federates (three processes, on a
broker started by another process, the test's) gives the run of the whole scenario in one
process to the bit; a Ctrl-C in one federate ends the federation, every process exits with
hydrofmu's codes and keeps its rows; without HELICS, or with a subscription that names no
input, one line (exit 2)."""
from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

helics = pytest.importorskip("helics")

from hydrofmu.federation.link import free_port, start_broker  # noqa: E402
import hydrofmu.master.scenario  # noqa: E402
from hydrofmu.master.results import Result  # noqa: E402
from hydrofmu.master.run import co_simulate  # noqa: E402
from hydrofmu.master.scenario import load_scenario  # noqa: E402

FEDERATES = {"governor": ["governor.speed=rotor/rotor.speed"],
             "turbine": ["turbine.gate=governor/governor.gate", "turbine.speed=rotor/rotor.speed"],
             "rotor": ["rotor.mech_power=turbine/turbine.mech_power"]}
"""load_increase's three components, each its own federate"""


def broker_port() -> int:
    """A free broker port in each pytest-xdist worker's own range."""
    worker = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw") or 0)
    return free_port(start=24000 + 400 * worker)


def start_federates(fmu_dir, out, port: int, stop_time: float, logs):
    processes = {}
    for name, subscriptions in FEDERATES.items():
        command = [sys.executable, "-m", "hydrofmu", "federate", "load_increase", "--name", name,
                   "--components", name, "--broker", f"127.0.0.1:{port}", "--stop-time",
                   str(stop_time), "--fmu-dir", str(fmu_dir), "--out", str(out)]
        for subscription in subscriptions:
            command += ["--subscribe", subscription]
        log = open(logs / f"{name}.log", "w")  # each its own: never a full shared pipe
        processes[name] = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
    return processes


@pytest.fixture
def broker(request):
    """A broker in this process (the federates' are others) for the test's number of
    federates (``@pytest.mark.federates(N)``; three by default)."""
    mark = request.node.get_closest_marker("federates")
    port = broker_port()
    handle = start_broker(helics, mark.args[0] if mark else len(FEDERATES), port=port)
    yield port
    deadline = time.monotonic() + 30
    while helics.helicsBrokerIsConnected(handle) and time.monotonic() < deadline:
        time.sleep(0.05)
    helics.helicsBrokerDisconnect(handle)
    helics.helicsBrokerFree(handle)


def test_three_federates_give_the_run_of_the_whole_scenario_to_the_bit(fmu_dir, tmp_path,
                                                                      broker):
    processes = start_federates(fmu_dir, tmp_path / "out", broker, 5.0, tmp_path)
    codes = {name: p.wait(120) for name, p in processes.items()}
    assert codes == {name: 0 for name in FEDERATES}, {
        name: (tmp_path / f"{name}.log").read_text() for name in FEDERATES}
    reference = co_simulate(dataclasses.replace(load_scenario("load_increase"), stop_time=5.0),
                            fmu_dir)
    for name in FEDERATES:
        result = Result.from_csv(tmp_path / "out" / f"{name}.csv")
        assert result.time.tobytes() == reference.time.tobytes()
        for column in result.names[1:]:
            assert result[column].tobytes() == reference[column].tobytes(), column
    speed = Result.from_csv(tmp_path / "out" / "rotor.csv")["rotor.speed"]
    assert 1 - speed.min() > 1e-3  # the load step at 1 s went through the federation


def test_ctrl_c_in_one_federate_ends_the_federation(fmu_dir, tmp_path, broker):
    processes = start_federates(fmu_dir, tmp_path / "out", broker, 3000.0, tmp_path)
    time.sleep(3.0)  # all stepping by now (300,000 steps take minutes)
    processes["turbine"].send_signal(signal.SIGINT)
    codes = {name: p.wait(60) for name, p in processes.items()}  # none is left running
    logs = {name: (tmp_path / f"{name}.log").read_text() for name in FEDERATES}
    assert codes["turbine"] == 130, logs
    assert codes["governor"] == codes["rotor"] == 1, logs
    for name in FEDERATES:
        assert "Traceback" not in logs[name], logs[name]
        partial = Result.from_csv(tmp_path / "out" / f"{name}.partial.csv")
        assert len(partial.time) > 10 and not (tmp_path / "out" / f"{name}.csv").exists()
    assert "federation stopped" in logs["rotor"], logs["rotor"]


def test_ipc_with_a_broker_address_is_one_line(fmu_dir, capsys):
    from hydrofmu.cli import main

    code = main(["federate", "load_increase", "--core-type", "ipc", "--broker",
                 "127.0.0.1:24999", "--fmu-dir", str(fmu_dir)])
    err = capsys.readouterr().err
    assert code == 2 and "--core-type ipc's federates meet" in err, err


def test_a_subscription_to_no_input_is_one_line(fmu_dir, tmp_path, capsys):
    from hydrofmu.cli import main

    code = main(["federate", "load_increase", "--components", "rotor", "--subscribe",
                 "rotor.sped=turbine/turbine.mech_power", "--fmu-dir", str(fmu_dir)])
    err = capsys.readouterr().err
    assert code == 2 and "rotor has no input 'sped'" in err and "Traceback" not in err, err


def test_without_helics_the_command_says_what_to_install(tmp_path):
    script = ("import sys\nsys.modules['helics'] = None\nfrom hydrofmu.cli import main\n"
              "sys.exit(main(['federate', 'load_increase']))")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "pip install \"hydrofmu[helics]\"" in done.stderr and len(
        done.stderr.strip().splitlines()) == 1, done.stderr


PLANT_FEDERATE = """
[federate]
name = "plant"
components = ["governor", "turbine"]
period = 0.01
subscriptions = { "governor.speed" = "rotor/rotor.speed", "turbine.speed" = "rotor/rotor.speed" }
"""


@pytest.mark.federates(2)
def test_a_scenario_s_federate_table_and_the_command_line_make_a_federation(fmu_dir, tmp_path,
                                                                           broker):
    """The plant (governor and turbine) from the scenario's [federate] table, the rotor from
    the command line: the run of the whole scenario to the bit."""
    scenario = tmp_path / "plant.toml"
    text = load_scenario("load_increase")
    source = (Path(hydrofmu.master.scenario.SCENARIO_DIR) / "load_increase.toml").read_text()
    scenario.write_text(source.replace("stop_time = 60.0", "stop_time = 5.0") + PLANT_FEDERATE)
    out = tmp_path / "out"
    common = ["--broker", f"127.0.0.1:{broker}", "--fmu-dir", str(fmu_dir), "--out", str(out)]
    processes = [subprocess.Popen([sys.executable, "-m", "hydrofmu", "federate", *arguments,
                                   *common], stderr=subprocess.PIPE, text=True)
                 for arguments in ([str(scenario)],
                                   ["load_increase", "--name", "rotor", "--components", "rotor",
                                    "--stop-time", "5", "--subscribe",
                                    "rotor.mech_power=plant/turbine.mech_power"])]
    errors = [p.communicate(timeout=120)[1] for p in processes]
    assert [p.returncode for p in processes] == [0, 0], errors
    reference = co_simulate(dataclasses.replace(text, stop_time=5.0), fmu_dir)
    for name in ("plant", "rotor"):
        result = Result.from_csv(out / f"{name}.csv")
        for column in result.names:
            assert result[column].tobytes() == reference[column].tobytes(), column


def test_a_wrong_federate_table_is_one_line(fmu_dir, tmp_path, capsys):
    from hydrofmu.cli import main

    source = (Path(hydrofmu.master.scenario.SCENARIO_DIR) / "load_increase.toml").read_text()
    for table, expected in (('[federate]\nbrokr = "x"\n', "[federate]"),
                            ('[federate]\ncomponents = "rotor"\n', "components = 'rotor'"),
                            ('[federate]\nperiod = "fast"\n', "period = 'fast'")):
        scenario = tmp_path / "bad.toml"
        scenario.write_text(source + table)
        code = main(["federate", str(scenario), "--fmu-dir", str(fmu_dir)])
        err = capsys.readouterr().err
        assert code == 2 and expected in err and len(err.strip().splitlines()) == 1, err
