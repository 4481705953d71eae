"""A grid study as a HELICS federation (``hydrofmu grid STUDY --federation``): its CSV is the
in-process run's byte for byte, with the unit started by hydrofmu or by hand against a broker
on a port that is not HELICS's default; a unit that fails, a Ctrl-C and a lost broker end
every process with hydrofmu's exit codes, the rows kept, nothing left running; a port in use
is one line at once."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

helics = pytest.importorskip("helics")
pytest.importorskip("andes")

from hydrofmu.federation.link import free_port  # noqa: E402
from hydrofmu.grid.study import find_grid_study  # noqa: E402
from hydrofmu.master.results import Result  # noqa: E402

UNIT = "hygov3"
"""kundur_hygov_andes's unit"""


def broker_port() -> int:
    """A free broker port in each pytest-xdist worker's own range (not test_federate's)."""
    worker = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw") or 0)
    return free_port(start=26000 + 400 * worker)


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    """kundur_hygov_andes for 4 s (the trip at 1 s, the first swing)."""
    text = find_grid_study("kundur_hygov_andes").read_text()
    path = tmp_path_factory.mktemp("study") / "kundur_hygov_andes.toml"
    path.write_text(text.replace("stop_time = 20.0", "stop_time = 4.0"))
    return path


def hydrofmu(*arguments, **options) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "hydrofmu", *map(str, arguments)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            **options)


def finish(process: subprocess.Popen, timeout: float = 120) -> tuple[int, str]:
    _, err = process.communicate(timeout=timeout)
    return process.returncode, err


def units_running(out: Path) -> list[str]:
    """Command lines of hydrofmu processes still writing into ``out``."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            line = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if "hydrofmu" in line and str(out) in line:
            found.append(line)
    return found


@pytest.fixture(scope="module")
def in_process(study, fmu_dir, tmp_path_factory) -> bytes:
    out = tmp_path_factory.mktemp("in_process")
    code, err = finish(hydrofmu("grid", study, "--no-plot", "--fmu-dir", fmu_dir, "--out", out))
    assert code == 0, err
    return (out / "kundur_hygov_andes.csv").read_bytes()


def test_the_federation_writes_the_in_process_csv(study, fmu_dir, tmp_path, in_process):
    out = tmp_path / "out"
    code, err = finish(hydrofmu("grid", study, "--federation", "--no-plot", "--broker-port",
                                broker_port(), "--fmu-dir", fmu_dir, "--out", out))
    assert code == 0, err
    assert (out / "kundur_hygov_andes.csv").read_bytes() == in_process
    unit = Result.from_csv(out / f"kundur_hygov_andes.{UNIT}.csv")
    grid = Result.from_csv(out / "kundur_hygov_andes.csv")
    assert unit["hygov.mech_power"].tobytes() == grid[f"{UNIT}.hygov.mech_power"].tobytes()
    assert abs(grid["omega_1"] - 1).max() > 1e-3  # the trip went through the federation
    assert not units_running(out)


def outward_address() -> str:
    """This machine's address on its network (the loopback address if it has none)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.connect(("192.0.2.1", 9))  # a documentation address: nothing is sent
            return probe.getsockname()[0]
        except OSError:
            return "127.0.0.1"


def test_a_unit_started_by_hand_joins_the_broker_on_its_port(study, fmu_dir, tmp_path,
                                                             in_process):
    """As from another machine: the grid starts the broker on this machine's network address
    and a port that is not HELICS's default, and the unit is started apart, given them."""
    out, port, host = tmp_path / "out", broker_port(), outward_address()
    grid = hydrofmu("grid", study, "--federation", "--no-plot", "--broker-host", host,
                    "--broker-port", port, "--remote-units", UNIT, "--fmu-dir", fmu_dir,
                    "--out", out)
    time.sleep(2.0)  # the broker is up (a unit may also come first: it waits for it)
    unit = hydrofmu("federate", study, "--unit", UNIT, "--broker", f"{host}:{port}",
                    "--fmu-dir", fmu_dir, "--out", out)
    (code, err), (unit_code, unit_err) = finish(grid), finish(unit)
    assert code == unit_code == 0, err + unit_err
    assert (out / "kundur_hygov_andes.csv").read_bytes() == in_process


def test_ctrl_c_in_the_grid_ends_the_unit_and_keeps_both_rows(study, fmu_dir, tmp_path):
    out = tmp_path / "out"
    long = tmp_path / "long.toml"
    long.write_text(study.read_text().replace("stop_time = 4.0", "stop_time = 600.0"))
    grid = hydrofmu("grid", long, "--federation", "--no-plot", "--broker-port", broker_port(),
                    "--fmu-dir", fmu_dir, "--out", out)
    deadline = time.monotonic() + 60
    while not units_running(out) and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(4.0)  # stepping by now
    grid.send_signal(signal.SIGINT)  # the grid only (a terminal's Ctrl-C reaches all)
    code, err = finish(grid, 60)
    assert code == 130 and "Traceback" not in err, err
    assert not units_running(out)
    grid_rows = Result.from_csv(out / "kundur_hygov_andes.partial.csv")
    unit_rows = Result.from_csv(out / f"kundur_hygov_andes.{UNIT}.partial.csv")
    assert len(grid_rows.time) > 10 and len(unit_rows.time) > 10
    assert not (out / "kundur_hygov_andes.csv").exists()
    assert "federation stopped" in err, err  # the unit's own line, on the grid's stderr


def test_a_unit_that_fails_ends_the_federation(study, fmu_dir, tmp_path):
    broken = tmp_path / "fmus"
    broken.mkdir()
    for fmu in fmu_dir.glob("*.fmu"):
        (broken / fmu.name).symlink_to(fmu)
    (broken / "HydroHYGOV.fmu").unlink()
    (broken / "HydroHYGOV.fmu").write_text("not an FMU")
    out = tmp_path / "out"
    started = time.monotonic()
    code, err = finish(hydrofmu("grid", study, "--federation", "--no-plot", "--broker-port",
                                broker_port(), "--fmu-dir", broken, "--out", out), 60)
    assert code == 1 and "Traceback" not in err, err
    assert "HydroHYGOV.fmu is not an FMU that can be read" in err, err
    assert time.monotonic() - started < 30
    assert not units_running(out)


def test_a_port_in_use_is_one_line_at_once(study, fmu_dir, tmp_path):
    port = broker_port()
    with socket.socket() as taken:
        taken.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # past an earlier broker
        taken.bind(("127.0.0.1", port))
        taken.listen()
        started = time.monotonic()
        code, err = finish(hydrofmu("grid", study, "--federation", "--no-plot",
                                    "--broker-port", port, "--fmu-dir", fmu_dir, "--out",
                                    tmp_path), 60)
    assert code == 2 and f"127.0.0.1:{port} is in use" in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert time.monotonic() - started < 15  # ANDES's import and the case, no HELICS wait


LOST_BROKER = """import sys, time, helics
broker = helics.helicsCreateBroker("zmq", "", f"-f 2 --port={sys.argv[1]} --loglevel=no_print")
print("up", flush=True)
time.sleep(600)
"""


def test_a_lost_broker_ends_every_federate(fmu_dir, tmp_path):
    """Two federates of load_increase on a broker in a process of its own, killed mid-run:
    each exits 1 within seconds, naming the lost broker, its rows kept."""
    port, out = broker_port(), tmp_path / "out"
    broker = subprocess.Popen([sys.executable, "-c", LOST_BROKER, str(port)],
                              stdout=subprocess.PIPE, text=True)
    assert broker.stdout.readline().strip() == "up"
    federates = {
        "plant": hydrofmu("federate", "load_increase", "--name", "plant", "--components",
                          "governor,turbine", "--subscribe", "governor.speed=rotor/rotor.speed",
                          "--subscribe", "turbine.speed=rotor/rotor.speed", "--broker",
                          f"127.0.0.1:{port}", "--stop-time", 3000, "--fmu-dir", fmu_dir,
                          "--out", out),
        "rotor": hydrofmu("federate", "load_increase", "--name", "rotor", "--components",
                          "rotor", "--subscribe", "rotor.mech_power=plant/turbine.mech_power",
                          "--broker", f"127.0.0.1:{port}", "--stop-time", 3000, "--fmu-dir",
                          fmu_dir, "--out", out)}
    time.sleep(4.0)
    broker.kill()
    broker.wait()
    killed = time.monotonic()
    for name, process in federates.items():
        code, err = finish(process, 60)
        assert code == 1 and "Traceback" not in err, err
        assert "lost connection with broker" in err or "lost comms" in err, err
        assert len(Result.from_csv(out / f"{name}.partial.csv").time) > 10
    assert time.monotonic() - killed < 30
    assert not units_running(out)


def test_wrong_federation_options_are_one_line(study, fmu_dir, tmp_path, capsys):
    from hydrofmu.cli import main

    for arguments, expected in (
            (["grid", study, "--broker", "127.0.0.1:1"], "with --federation"),
            (["grid", study, "--federation", "--remote-units", "hygov9", "--broker-port",
              "24999"], "--remote-units: 'hygov9' is not a unit"),
            (["grid", study, "--federation", "--remote-units", UNIT],
             "the units on other machines need to know the broker"),
            (["grid", study, "--federation", "--broker", "127.0.0.1:port"],
             "expected HOST or HOST:PORT"),
            (["grid", study, "--federation", "--broker-port", "70000"],
             "broker port 70000: expected 1 to 65535"),
            (["grid", study, "--federation", "--core-type", "ipc", "--broker-port", "24999"],
             "--core-type ipc's federates meet"),
            (["federate", study, "--unit", "hygov9"], "has no such unit; its units: hygov3"),
            (["federate", study, "--unit", UNIT, "--components", "hygov"],
             "--unit: a grid study's unit is named")):
        code = main([str(a) for a in arguments] + ["--fmu-dir", str(fmu_dir), "--out",
                                                    str(tmp_path)])
        err = capsys.readouterr().err
        assert code == 2 and expected in err and len(err.strip().splitlines()) == 1, err


def test_without_helics_the_federation_says_what_to_install(study, tmp_path):
    script = ("import sys\nsys.modules['helics'] = None\nfrom hydrofmu.cli import main\n"
              f"sys.exit(main(['grid', {str(study)!r}, '--federation']))")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "pip install \"hydrofmu[helics]\"" in done.stderr and len(
        done.stderr.strip().splitlines()) == 1, done.stderr


def test_ctrl_c_while_the_grid_waits_for_a_unit_that_never_comes(study, fmu_dir, tmp_path):
    """HELICS's wait for the federation to gather does not return by itself: Ctrl-C must end
    it (exit 130), as anywhere else."""
    grid = hydrofmu("grid", study, "--federation", "--no-plot", "--broker-port", broker_port(),
                    "--remote-units", UNIT, "--fmu-dir", fmu_dir, "--out", tmp_path / "out")
    time.sleep(6.0)  # ANDES has loaded the case and the grid federate waits
    grid.send_signal(signal.SIGINT)
    code, err = finish(grid, 30)
    assert code == 130 and "Traceback" not in err, err
