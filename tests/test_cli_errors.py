"""What a user meets when something is wrong (issue 15): one line naming the file, key or path
and what was expected, exit 2 for every input or environment error, 1 for a failure while
running, 130 for Ctrl-C with what was finished kept; nothing left in the temporary folder."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hydrofmu.cli import main
from hydrofmu.exchange.dyr import read_dyr
from hydrofmu.backends.build import build_fmu
from hydrofmu.master.results import Result
from hydrofmu.master.run import co_simulate
from hydrofmu.master.scenario import load_scenario
from hydrofmu.params import ParameterError

SCENARIO = """
name = "{name}"
stop_time = {stop}
step = 0.01
[components]
governor = "governor_mechanical"
turbine = "turbine_inelastic"
rotor = "rotor_isolated"
{extra}
[[events]]
time = {time}
input = "rotor.load_change"
value = {value}
[plot]
signals = [{signals}]
"""


def scenario_text(name="short", stop=5.0, time=1.0, value="-0.2", extra="",
                  signals='"rotor.speed"') -> str:
    return SCENARIO.format(name=name, stop=stop, time=time, value=value, extra=extra,
                           signals=signals)


@pytest.fixture(scope="module")
def plant_fmus(tmp_path_factory) -> Path:
    """The isolated plant's three FMUs."""
    folder = tmp_path_factory.mktemp("plant_fmus")
    for key in ("governor_mechanical", "turbine_inelastic", "rotor_isolated"):
        build_fmu(key, folder)
    return folder


def run(capsys, *argv) -> tuple[int, str]:
    """The exit code and standard error of ``hydrofmu argv``."""
    code = main([str(a) for a in argv])
    return code, capsys.readouterr().err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


# ---------------------------------------------------------------- environment errors
def test_an_output_folder_that_cannot_be_written_is_one_line_naming_it(tmp_path, capsys,
                                                                       plant_fmus):
    (tmp_path / "scenario.toml").write_text(scenario_text())
    blocker = tmp_path / "a_file"  # a folder inside a file: an OSError even for root
    blocker.write_text("")
    code, err = run(capsys, "simulate", tmp_path / "scenario.toml", "--fmu-dir", plant_fmus,
                    "--out", blocker / "out")
    line = one_line(err)
    assert code == 2 and f"{blocker / 'out' / 'short.csv'}: cannot write here" in line
    assert "Errno" not in line and ".partial" not in line


def test_a_build_folder_that_cannot_be_written_is_one_line_naming_it(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    code, err = run(capsys, "build", "rotor_isolated", "--dest", blocker / "fmus")
    assert code == 2
    assert f"{blocker / 'fmus' / 'RotorIsolatedLoad.fmu'}: cannot write here" in one_line(err)


# ---------------------------------------------------------------- input errors
@pytest.mark.parametrize("text, message", [
    (scenario_text(value='"big"'), "events[0]: value = 'big': expected a finite number"),
    (scenario_text(time='"soon"'), "events[0]: time = 'soon': expected a finite number"),
    (scenario_text(extra="[parameters]\ngovernor = 5\n"),
     "[parameters] governor = 5: expected a table [parameters.governor]"),
    (scenario_text(extra="[inputs]\nrotor = 5\n"),
     "[inputs] rotor = 5: expected a table [inputs.rotor]"),
    (scenario_text(time=100.0), "events[0]: time = 100.0: expected a time in [0, 5) s"),
    (scenario_text(time=-1.0), "events[0]: time = -1.0: expected a time in [0, 5) s"),
    (scenario_text(signals='"rotor.sped"'),
     "[plot] signals: 'rotor.sped': rotor has no output 'sped'"),
    (scenario_text(signals='"pump.speed"'), "[plot] signals: 'pump.speed': no component"),
    (scenario_text(name="../../escape"), "name = '../../escape': expected a plain file name"),
    (scenario_text(name=".."), "name = '..': expected a plain file name"),
    (scenario_text(stop=5.005).replace("step = 0.01", "step = 0.02"),
     "step = 0.02: stop time 5.005 s is not a whole number of steps of 0.02 s"),
    (scenario_text().replace("step = 0.01", "step = 0"), "step = 0: expected a number > 0"),
])
def test_a_bad_scenario_is_one_line_naming_the_file_and_key_and_exits_2(
        tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = tmp_path / "out"
    code, err = run(capsys, "simulate", path, "--out", out, "--fmu-dir", tmp_path)
    line = one_line(err)
    assert code == 2 and str(path) in line and message in line, line
    assert not out.exists()  # refused before anything ran or was written


def test_a_binary_file_is_an_error_naming_it(tmp_path, capsys):
    binary = tmp_path / "plant.dyr"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00" * 20)
    with pytest.raises(ParameterError, match="plant.dyr: not a PSS/E .dyr text file"):
        read_dyr(binary)
    scenario = tmp_path / "scenario.toml"
    scenario.write_bytes(binary.read_bytes())
    code, err = run(capsys, "simulate", scenario)
    assert code == 2 and f"{scenario}: not a TOML text file" in one_line(err)
    code, err = run(capsys, "build", "--params", scenario, "--dest", tmp_path / "fmus")
    assert code == 2 and f"{scenario}: not a TOML text file" in one_line(err)


@pytest.mark.parametrize("step, message", [
    ("-0.01", "--step = -0.01: expected a number > 0 (s), the communication step"),
    ("0", "--step = 0.0: expected a number > 0 (s), the communication step"),
    ("0.03", "--step = 0.03: stop time 5 s is not a whole number of steps of 0.03 s"),
])
def test_a_bad_step_exits_2_before_running(tmp_path, capsys, step, message):
    path = tmp_path / "scenario.toml"
    path.write_text(scenario_text())
    code, err = run(capsys, "simulate", path, "--step", step, "--out", tmp_path / "out")
    assert code == 2 and message in one_line(err)
    assert not (tmp_path / "out").exists()


def test_a_failure_while_running_exits_1(tmp_path, capsys, plant_fmus):
    path = tmp_path / "scenario.toml"
    path.write_text(scenario_text(extra="[inputs.governor]\nspeed_ref = 0.2\n"))
    code, err = run(capsys, "simulate", path, "--fmu-dir", plant_fmus, "--out", tmp_path)
    assert code == 1 and "governor: fmi2ExitInitializationMode failed" in err


def test_help_documents_the_exit_codes(capsys):
    for argv in (["--help"], ["simulate", "--help"], ["sweep", "--help"]):
        with pytest.raises(SystemExit):
            main(argv)
        text = capsys.readouterr().out
        assert "exit codes:" in text and "130  interrupted" in text, argv
        assert "2    an input or environment error" in text and "1    a failure while" in text


# ---------------------------------------------------------------- files
def test_csv_values_are_the_shortest_text_that_reads_back_exactly(tmp_path, capsys,
                                                                  plant_fmus):
    path = tmp_path / "scenario.toml"
    path.write_text(scenario_text())
    assert main(["simulate", str(path), "--fmu-dir", str(plant_fmus), "--out", str(tmp_path),
                 "--no-plot"]) == 0
    text = (tmp_path / "short.csv").read_text()
    assert "\n0.01,0.9," in text and "0.20000000000000001" not in text
    assert "0.010000000000000000208" not in text and "0.029999999999999999" not in text
    written = Result.from_csv(tmp_path / "short.csv")
    computed = co_simulate(load_scenario(path), plant_fmus)
    assert written.names == computed.names
    assert np.array_equal(written.data, computed.data)  # bit for bit


# ---------------------------------------------------------------- Ctrl-C, temporary files
STUDY = """
name = "long"
scenario = "scenario.toml"
figures = ["peak_overspeed"]
[grid]
"governor.Rt" = [{rt}]
"governor.TR" = [2.0, 5.0]
"""


def _study(folder: Path, cases: int) -> Path:
    """A study of 2 x ``cases`` runs of 200 s (some 20 ms each on the native engine: 400 of
    them take seconds, so a Ctrl-C one second after the first tenth lands among them)."""
    (folder / "scenario.toml").write_text(scenario_text(stop=200.0))
    rt = ", ".join(f"{0.2 + 0.3 * i / cases:.6f}" for i in range(cases))
    path = folder / "study.toml"
    path.write_text(STUDY.format(rt=rt))
    return path


def _hydrofmu(argv, temporary: Path, cwd: Path) -> subprocess.Popen:
    """``python -m hydrofmu argv`` in its own process group (a terminal's Ctrl-C reaches the
    whole group: dask's workers too), with its own temporary folder."""
    temporary.mkdir(exist_ok=True)
    environment = {**os.environ, "TMPDIR": str(temporary)}
    return subprocess.Popen([sys.executable, "-m", "hydrofmu", *map(str, argv)], cwd=cwd,
                            env=environment, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def _ctrl_c_after(process: subprocess.Popen, seconds: float = 0.0,
                  stderr_lines: int = 0) -> tuple[int, str]:
    """Wait for ``stderr_lines`` lines of standard error (or ``seconds``), then Ctrl-C."""
    lines = [process.stderr.readline() for _ in range(stderr_lines)]
    time.sleep(seconds)
    assert process.poll() is None, "finished before it could be interrupted"
    os.killpg(process.pid, signal.SIGINT)
    _, rest = process.communicate(timeout=120)
    return process.returncode, "".join(lines) + rest


def _interrupt_line(err: str) -> str:
    assert "Traceback" not in err and "FATAL" not in err and "Error" not in err, err
    lines = [line for line in err.splitlines() if not line.startswith("[")]  # progress bar
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize("serial", [True, False], ids=["serial", "dask"])
def test_ctrl_c_during_a_sweep_keeps_the_completed_runs_and_leaves_no_temporary_files(
        tmp_path, plant_fmus, serial):
    study = _study(tmp_path, 200)
    temporary = tmp_path / "tmp"
    process = _hydrofmu(["sweep", study, "--fmu-dir", plant_fmus, "--out", tmp_path / "out",
                         *(["--serial"] if serial else [])], temporary, tmp_path)
    code, err = _ctrl_c_after(process, seconds=1.0, stderr_lines=1)  # a tenth was done
    line = _interrupt_line(err)
    partial = tmp_path / "out" / "long.partial.csv"
    assert code == 130 and line.startswith("hydrofmu: interrupted; ")
    assert f"of 400 runs kept in {partial}" in line, line
    rows = partial.read_text().splitlines()
    kept = int(line.split("; ")[1].split()[0])
    assert len(rows) == 1 + kept and kept >= 40
    assert all(row.endswith(",") for row in rows[1:])  # no run failed: the error column empty
    assert not (tmp_path / "out" / "long.csv").exists()
    assert os.listdir(temporary) == []


def test_ctrl_c_during_simulate_keeps_the_rows_computed_in_a_partial_file(tmp_path,
                                                                          plant_fmus):
    path = tmp_path / "scenario.toml"
    path.write_text(scenario_text(name="long", stop=20000.0))
    temporary = tmp_path / "tmp"
    process = _hydrofmu(["simulate", path, "--fmu-dir", plant_fmus, "--out", "out",
                         "--engine", "fmpy"],  # the native engine is over in 2 s: see
                        temporary, tmp_path)   # test_engine.py for its Ctrl-C
    deadline = time.monotonic() + 120
    while len(os.listdir(temporary)) < 3 and time.monotonic() < deadline:
        time.sleep(0.05)  # until the three FMUs are extracted: the run is about to start
    code, err = _ctrl_c_after(process, seconds=1.5)
    line = _interrupt_line(err)
    assert code == 130 and line.startswith("hydrofmu: interrupted; partial results (up to t")
    assert line.endswith("s) in out/long.partial.csv")
    kept = Result.from_csv(tmp_path / "out" / "long.partial.csv")
    assert len(kept.time) > 10 and not np.isnan(kept.data).any()
    assert not (tmp_path / "out" / "long.csv").exists()
    assert os.listdir(temporary) == []


def test_a_sweep_and_a_simulation_leave_the_temporary_folder_as_it_was(tmp_path, plant_fmus):
    study = _study(tmp_path, 2)
    for argv in (["sweep", study, "--serial"], ["sweep", study, "--workers", "1"],
                 ["simulate", tmp_path / "scenario.toml"]):
        temporary = tmp_path / "tmp"
        process = _hydrofmu([*argv, "--fmu-dir", plant_fmus, "--out", tmp_path / "out"],
                            temporary, tmp_path)
        _, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
        assert os.listdir(temporary) == [], (argv, os.listdir(temporary))


# ---------------------------------------------------------------- baked-in FMUs
def test_fmus_with_baked_in_values_go_to_a_folder_named_after_the_file(tmp_path, monkeypatch,
                                                                        capsys):
    """``build --params`` and ``ssp`` never replace the default FMUs that ``simulate`` runs:
    without a folder given they build into fmus/<file stem>/."""
    from fmpy import read_model_description

    from hydrofmu.exchange.parameter_files import plant_from_sheet, save_plant
    from hydrofmu.plant import appendix_plant

    monkeypatch.chdir(tmp_path)
    build_fmu("governor_mechanical", "fmus")
    default = (tmp_path / "fmus" / "HydroGovernorMechanical.fmu").read_bytes()
    plant = save_plant(tmp_path / "my_plant.toml",
                       plant_from_sheet(appendix_plant(), "turbine_inelastic", gate=0.75))
    assert main(["build", "--params", str(plant)]) == 0
    assert "built fmus/my_plant/HydroGovernorMechanical.fmu" in capsys.readouterr().out
    assert main(["ssp", str(plant), "--out", str(tmp_path / "plant.ssp")]) == 0
    assert (tmp_path / "fmus" / "HydroGovernorMechanical.fmu").read_bytes() == default
    assert sorted(p.name for p in (tmp_path / "fmus").glob("*.fmu")) == [
        "HydroGovernorMechanical.fmu"]
    baked = {v.name: v for v in read_model_description(
        "fmus/my_plant/HydroGovernorMechanical.fmu").modelVariables}
    assert float(baked["gate_0"].start) == 0.75
    assert sorted(p.name for p in (tmp_path / "fmus" / "my_plant").glob("*.fmu")) == [
        "HydroGovernorMechanical.fmu", "HydroTurbineInelastic.fmu", "RotorIsolatedLoad.fmu"]


def test_ctrl_c_during_figures_keeps_the_figures_already_written(tmp_path, plant_fmus):
    for key in ("turbine_linear", "turbine_surge_tank"):
        build_fmu(key, plant_fmus)
    temporary = tmp_path / "tmp"
    process = _hydrofmu(["figures", "fig20", "fig22", "--fmu-dir", plant_fmus, "--out", "out"],
                        temporary, tmp_path)
    first = process.stdout.readline()  # fig20 written, fig22 (2 x 400 s) running
    assert first == "wrote out/fig20.csv and out/fig20.png\n", first + process.stderr.read()
    code, err = _ctrl_c_after(process)
    assert code == 130
    assert _interrupt_line(err) == "hydrofmu: interrupted; 1 of 2 figures written in out (fig20)"
    assert Result.from_csv(tmp_path / "out" / "fig20.csv").names[0] == "time"
    assert (tmp_path / "out" / "fig20.png").read_bytes()[:4] == b"\x89PNG"
    assert sorted(os.listdir(tmp_path / "out")) == ["fig20.csv", "fig20.png"]  # nothing partial
    assert os.listdir(temporary) == []


def test_ctrl_c_while_loading_fmus_is_no_model_failure_and_leaves_no_folder(
        tmp_path, plant_fmus, monkeypatch):
    from fmpy.fmi2 import FMU2Slave

    from hydrofmu.master.cosim import CoSimulation
    from hydrofmu.master.run import scenario_fmus

    temporary = tmp_path / "tmp"
    temporary.mkdir()
    monkeypatch.setattr("tempfile.tempdir", str(temporary))
    loaded = []

    def interrupted(self, *args, **kwargs):
        if loaded:  # the second FMU: Ctrl-C arrives while it is instantiated
            raise KeyboardInterrupt
        loaded.append(self)
        return original(self, *args, **kwargs)

    original = FMU2Slave.instantiate
    monkeypatch.setattr(FMU2Slave, "instantiate", interrupted)
    (tmp_path / "scenario.toml").write_text(scenario_text())
    with pytest.raises(KeyboardInterrupt):  # not a SimulationError naming an FMU
        CoSimulation(scenario_fmus(load_scenario(tmp_path / "scenario.toml"), plant_fmus))
    assert loaded and os.listdir(temporary) == []


def test_ctrl_c_during_build_keeps_the_fmus_built_whole(tmp_path):
    from hydrofmu.fmu.contents import fmu_contents
    from hydrofmu.registry import REGISTRY

    temporary = tmp_path / "tmp"
    process = _hydrofmu(["build", "--dest", "fmus"], temporary, tmp_path)
    first = process.stdout.readline()
    assert first.startswith("built fmus/"), first + process.stderr.read()
    code, err = _ctrl_c_after(process, seconds=0.3)
    line = _interrupt_line(err)
    assert code == 130 and line.startswith("hydrofmu: interrupted; ")
    assert line.endswith(f" of {len(REGISTRY)} FMUs built in fmus")
    built = sorted((tmp_path / "fmus").iterdir())
    assert len(built) >= int(line.split("; ")[1].split()[0]) >= 1  # an FMU may land just as
    # Ctrl-C comes, before it is counted
    for path in built:  # every file an FMU, whole: no partial zip left
        assert path.suffix == ".fmu" and fmu_contents(path).flavour == "native"
    assert os.listdir(temporary) == []


# ---------------------------------------------------------------- units and plant files
@pytest.mark.parametrize("step, message", [
    ('{ value = 1, unit = "m" }',
     "step = 1 m: 'm' is a length; expected a time in 's' (or 'ms', 'min')"),
    ('{ value = 10, unit = "fortnight" }',
     "step: unknown unit 'fortnight'; known units: pu, pu/pu, pu/s, pu/s2, 1, s, ms, min,"),
    ('{ value = 10 }', "step = {'value': 10}: expected a number (in s) or { value = <number>, "
                       "unit = \"s\" }"),
])
def test_a_value_in_a_wrong_unit_is_one_line_and_exits_2(tmp_path, capsys, step, message):
    path = tmp_path / "bad.toml"
    path.write_text(scenario_text().replace("step = 0.01", f"step = {step}"))
    out = tmp_path / "out"
    code, err = run(capsys, "simulate", path, "--out", out, "--fmu-dir", tmp_path)
    line = one_line(err)
    assert code == 2 and f"{path}: {message}" in line, line
    assert not out.exists()


def test_a_scenario_with_units_runs_as_the_one_in_plain_numbers(tmp_path, capsys, plant_fmus):
    plain, units = tmp_path / "plain.toml", tmp_path / "units.toml"
    plain.write_text(scenario_text(name="plain", extra="[parameters.governor]\nTR = 6.0\n"))
    units.write_text(scenario_text(name="units", stop='{ value = 5000, unit = "ms" }',
                                   time='{ value = 1000, unit = "ms" }',
                                   extra='[parameters.governor]\n'
                                         'TR = { value = 0.1, unit = "min" }\n')
                     .replace("step = 0.01", 'step = { value = 10, unit = "ms" }'))
    for path in (plain, units):
        assert main(["simulate", str(path), "--fmu-dir", str(plant_fmus), "--out",
                     str(tmp_path / "out"), "--no-plot"]) == 0
    assert (tmp_path / "out" / "units.csv").read_text() == \
        (tmp_path / "out" / "plain.csv").read_text()


def test_a_data_sheet_given_for_a_plant_file_says_what_to_do(tmp_path, capsys):
    from hydrofmu.plant import APPENDIX_PLANT_FILE

    for argv in (["ssp", APPENDIX_PLANT_FILE, "--out", tmp_path / "p.ssp",
                  "--fmu-dir", tmp_path / "fmus"],
                 ["build", "--params", APPENDIX_PLANT_FILE, "--dest", tmp_path / "fmus"]):
        code, err = run(capsys, *argv)
        line = one_line(err)
        assert code == 2 and line.startswith(f"hydrofmu: error: {APPENDIX_PLANT_FILE}: a plant "
                                             "data sheet, not a plant file: "), line
        assert "give the shipped plant 'appendix'" in line
    assert not (tmp_path / "fmus").exists() and not (tmp_path / "p.ssp").exists()


def test_ctrl_c_during_paper_keeps_the_figures_written_and_writes_no_report(tmp_path,
                                                                           plant_fmus):
    """``hydrofmu paper``: the frequency-domain figures and Fig. 20 are written, Fig. 21's
    co-simulation runs; Ctrl-C keeps those PNGs whole and says so in one line; no report.md
    (it needs every figure), nothing partial. (paper builds the FMUs it lacks first.)"""
    temporary = tmp_path / "tmp"
    process = _hydrofmu(["paper", "--fmu-dir", plant_fmus, "--out", "out"], temporary, tmp_path)
    lines = []
    while not lines or lines[-1] != "wrote out/fig20.png\n":
        lines.append(process.stdout.readline())
        assert lines[-1], "".join(lines) + process.stderr.read()
    code, err = _ctrl_c_after(process)
    assert code == 130
    written = ["fig11", "fig12", "fig14", "fig16", "fig17", "fig19", "fig20"]
    assert _interrupt_line(err) == (
        f"hydrofmu: interrupted; 7 figures written in out ({', '.join(written)}); report.md "
        "and figures.json not written")
    for name in written:
        assert (tmp_path / "out" / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    assert not (tmp_path / "out" / "report.md").exists()
    assert sorted(os.listdir(tmp_path / "out")) == sorted(
        [f"{n}.png" for n in written] + ["fig20.csv"])
    assert os.listdir(temporary) == []


def test_ctrl_c_after_the_run_waits_for_its_csv(tmp_path, plant_fmus, monkeypatch):
    """A Ctrl-C while the finished run's CSV is written: the CSV is finished first, whole, and
    the interruption says so (the plot, not drawn, is all that is lost)."""
    import signal

    from hydrofmu.master.results import Result
    from hydrofmu.master.run import run_scenario
    from hydrofmu.master.scenario import load_scenario

    path = tmp_path / "scenario.toml"
    path.write_text(scenario_text(name="short"))
    writing = Result.to_csv

    def interrupted_while_writing(self, *args, **kwargs):
        signal.raise_signal(signal.SIGINT)  # as a Ctrl-C from the terminal would
        return writing(self, *args, **kwargs)

    monkeypatch.setattr(Result, "to_csv", interrupted_while_writing)
    with pytest.raises(KeyboardInterrupt) as caught:
        run_scenario(load_scenario(path), plant_fmus, tmp_path / "out")
    csv = tmp_path / "out" / "short.csv"
    assert str(caught.value) == f"the run is whole in {csv}; the plot not written"
    assert len(Result.from_csv(csv).time) == 501 and not (tmp_path / "out" / "short.png").exists()


def test_ctrl_c_that_left_an_eval_still_exits_130(tmp_path):
    """``python -m hydrofmu`` after a Ctrl-C that left an eval of a string (as ANDES's lazy
    imports make it during a grid run): exit 130, not killed by SIGINT, which CPython does to
    a ``-m`` program when such a KeyboardInterrupt was not marked handled."""
    package = tmp_path / "interrupted_in_eval"
    package.mkdir()
    (package / "__main__.py").write_text(
        "import sys\n"
        "from hydrofmu import cli\n"
        "def listing(args):\n"
        "    eval('(_ for _ in ()).throw(KeyboardInterrupt)')\n"
        "cli._list = listing\n"
        "sys.exit(cli.main(['list']))\n")
    process = subprocess.run([sys.executable, "-m", "interrupted_in_eval"], cwd=tmp_path,
                             capture_output=True, text=True, timeout=60)
    assert process.returncode == 130, process.stderr
    assert process.stderr == "hydrofmu: interrupted\n"
