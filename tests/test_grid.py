"""hydrofmu plants in an ANDES grid (``hydrofmu grid``): validated against ANDES's own HYGOV, a
flat start that stays flat, first-order convergence of the coupling, errors that name the file
and key, and the shipped studies."""
from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("andes")

from hydrofmu.cli import main  # noqa: E402
from hydrofmu.grid.andes_hygov import pss_e_parameters  # noqa: E402
from hydrofmu.grid.coupling import run_grid  # noqa: E402
from hydrofmu.grid.study import GRID_STUDY_DIR, load_grid_study  # noqa: E402
from hydrofmu.master.results import Result  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def speeds(result: Result) -> np.ndarray:
    return np.column_stack([result[n] for n in result.names if n.startswith("omega_")])


@pytest.fixture(scope="module")
def grid_fmus(tmp_path_factory) -> Path:
    from hydrofmu.backends.build import build_fmu

    folder = tmp_path_factory.mktemp("grid_fmus")
    for key in ("hygov", "governor_mechanical", "turbine_inelastic", "turbine_surge_tank",
                "turbine_characteristics"):
        build_fmu(key, folder)
    return folder


def test_hydrofmu_hygov_in_the_loop_equals_andes_own_hygov(grid_fmus):
    """The shipped validation: Kundur's system, generator 3's TGOV1 replaced by a HYGOV,
    generator 2 tripped at 1 s, 20 s at 5 ms; once with ANDES's HYGOV inside ANDES, once with
    hydrofmu's HYGOV FMU (the mapped parameters) in the loop. Tolerance 1e-4 pu (the issue's):
    the two differ by the coupling's zero-order hold of one 5 ms step (about 5e-6 pu here) and
    by the two integrators (ANDES's trapezoid, the FMU's RK4 sub-steps)."""
    study = load_grid_study("kundur_hygov_andes")
    coupled = run_grid(study, grid_fmus)
    reference = run_grid(study, grid_fmus, andes_models=True)
    assert coupled.names[1:5] == reference.names[1:5] == [f"omega_{i}" for i in (1, 2, 3, 4)]
    assert np.abs(speeds(coupled) - speeds(reference)).max() < 1e-4
    dip = 1 - speeds(reference)[:, [0, 2, 3]].min()
    assert dip > 0.01  # the trip is a real disturbance: the agreement is not that of two flat lines
    assert np.all(coupled["hygov3.hygov.limit_flag"] == 0)  # no limit bound: the mapping holds


def test_the_units_step_together_on_the_native_engine_as_on_fmpy(grid_fmus, monkeypatch):
    """The units, stepped by the grid in one call into the native engine per step (a Batch),
    give the fmpy engine's run to the bit: the trip at 1 s and 2 s after it."""
    from hydrofmu.master.engine_names import ENGINE_VARIABLE

    study = dataclasses.replace(load_grid_study("kundur_hygov_andes"), stop_time=3.0)
    results = {}
    for engine in ("fmpy", "native"):
        monkeypatch.setenv(ENGINE_VARIABLE, engine)
        results[engine] = run_grid(study, grid_fmus)
    assert results["fmpy"].data.tobytes() == results["native"].data.tobytes()
    assert np.ptp(speeds(results["fmpy"])) > 1e-3


def test_the_mapping_matters_andes_parameters_taken_as_they_are_disagree(grid_fmus):
    """ANDES's HYGOV parameters given to PSS/E's HYGOV unchanged (Tr, Tw, Dt as ANDES reads
    them) give another response: the check above can fail."""
    study = dataclasses.replace(load_grid_study("kundur_hygov_andes"), stop_time=6.0)
    unit = study.units[0]
    naive = {**pss_e_parameters(unit.andes_hygov, 1.0), "Tr": unit.andes_hygov["Tr"]}
    plain = dataclasses.replace(unit, andes_hygov=None, parameters={"hygov": naive})
    coupled = run_grid(dataclasses.replace(study, units=(plain,)), grid_fmus)
    reference = run_grid(study, grid_fmus, andes_models=True)
    assert np.abs(speeds(coupled) - speeds(reference)).max() > 1e-3


def test_a_flat_start_stays_flat_for_60_s(grid_fmus):
    """No disturbance: every unit starts at its generator's power-flow power, in steady state;
    60 s of the coupled run keep every speed within 1e-6 pu of its initial value (two units:
    HYGOV on generator 3, the Fig. 13 governor and Fig. 2 turbine on generator 4)."""
    study = load_grid_study("kundur_hygov_andes")
    second = dataclasses.replace(
        study.units[0], name="hydro4", generator=4, andes_hygov=None,
        components={"governor": "governor_mechanical", "turbine": "turbine_inelastic"})
    flat = dataclasses.replace(study, events=(), stop_time=60.0, step=0.02,
                               units=(study.units[0], second))
    result = run_grid(flat, grid_fmus)
    omega = speeds(result)
    assert np.abs(omega - omega[0]).max() < 1e-6
    assert result["hydro4.turbine.mech_power"][0] == pytest.approx(7.0 / 9.0, abs=1e-12)


def test_the_coupling_error_is_of_first_order_in_the_step(grid_fmus):
    """ANDES at 2.5 ms throughout; the communication step 10, 5 and 2.5 ms. Against ANDES's
    own HYGOV at 2.5 ms (no coupling at all), the largest speed error halves with the step
    (ratio 2 for first order; accepted 1.6 to 2.4, the ratio of a first-order error whose
    second-order part is still visible)."""
    study = dataclasses.replace(load_grid_study("kundur_hygov_andes"), stop_time=3.0)
    reference = speeds(run_grid(dataclasses.replace(study, step=0.0025), grid_fmus,
                                andes_models=True))
    errors = []
    for step in (0.01, 0.005, 0.0025):
        result = run_grid(dataclasses.replace(study, step=step), grid_fmus, andes_step=0.0025)
        every = int(round(step / 0.0025))
        errors.append(np.abs(speeds(result) - reference[::every]).max())
    assert 1.6 < errors[0] / errors[1] < 2.4 and 1.6 < errors[1] / errors[2] < 2.4, errors


@pytest.mark.parametrize("name", sorted(p.stem for p in GRID_STUDY_DIR.glob("*.toml")))
def test_every_shipped_grid_study_starts_in_steady_state(grid_fmus, name):
    """The first second of each shipped study (before its event): speeds still at 1."""
    study = load_grid_study(name)
    short = dataclasses.replace(study, stop_time=0.5, events=())
    omega = speeds(run_grid(short, grid_fmus))
    omega = omega[:, omega[0] > 0]  # a generator out of service has no speed
    assert np.abs(omega - 1).max() < 1e-7


def test_grid_command_writes_csv_and_png(tmp_path, grid_fmus, capsys):
    study = (GRID_STUDY_DIR / "ieee14_hydro.toml").read_text().replace("stop_time = 30.0",
                                                                       "stop_time = 1.5")
    (tmp_path / "short.toml").write_text(study)
    assert main(["grid", str(tmp_path / "short.toml"), "--fmu-dir", str(grid_fmus),
                 "--out", str(tmp_path / "out")]) == 0
    result = Result.from_csv(tmp_path / "out" / "ieee14_hydro.csv")
    assert [n for n in result.names if n.startswith("omega_")] == [
        f"omega_GENROU_{i}" for i in range(1, 6)]
    assert "hydro2.turbine.mech_power" in result.names and "hydro2.governor.gate" in result.names
    assert result.time[-1] == pytest.approx(1.5)
    assert (tmp_path / "out" / "ieee14_hydro.png").stat().st_size > 10_000
    assert "t =    1.50 of 1.5 s" in capsys.readouterr().err  # the progress bar


@pytest.mark.parametrize("text, message", [
    ('case = "nowhere.xlsx"', "no such file, and no case of that name"),
    ('generator = 7', "generator 7: no synchronous generator of that idx"),
    ('dev = 2\nt = 50.0', "t = 50.0: expected a time in [0, 20) s"),
    ('device = "Toggle"\nmodl = "GENROU"', "Toggle has no field(s) modl"),
    ('components = { turbine = "turbine_inelastic", rotor = "rotor_isolated" }',
     "computes a speed"),
])
def test_a_bad_grid_study_is_one_line_naming_file_and_key(tmp_path, grid_fmus, capsys, text,
                                                          message):
    study = (GRID_STUDY_DIR / "kundur_hygov_andes.toml").read_text()
    replacements = {"case": ('case = "kundur/kundur_full.xlsx"', text),
                    "generator": ("generator = 3", text),
                    "device": ('device = "Toggle"\nmodel = "GENROU"', text),
                    "dev": ("dev = 2\nt = 1.0", text)}
    key = next((k for k in replacements if text.startswith(k)), None)
    if key is None:  # a unit of components instead of andes_hygov
        start = study.index("andes_hygov =")
        study = study[:start] + text + study[study.index("\n", start):]
    else:
        old, new = replacements[key]
        study = study.replace(old, new)
    path = tmp_path / "bad.toml"
    path.write_text(study)
    code = main(["grid", str(path), "--fmu-dir", str(grid_fmus), "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err, err
    assert str(path) in err or "case =" in err


def test_without_andes_the_command_says_what_to_install(tmp_path):
    """In an interpreter where ``import andes`` fails, one line naming the package."""
    blocker = tmp_path / "andes.py"
    blocker.write_text("raise ImportError('no andes here')\n")
    run = subprocess.run([sys.executable, "-m", "hydrofmu", "grid", "kundur_hygov_andes",
                          "--out", str(tmp_path)], capture_output=True, text=True, cwd=ROOT,
                         env={"PYTHONPATH": f"{tmp_path}:{ROOT}", "PATH": "/usr/bin:/bin"})
    assert run.returncode == 2, run.stderr
    assert 'pip install "hydrofmu[grid]"' in run.stderr and "Traceback" not in run.stderr


def test_a_unit_that_cannot_carry_its_generators_power_is_refused(tmp_path, grid_fmus, capsys):
    """ieee14's GENROU_2 carries 0.4 pu of its rating; a governor whose gate stops at
    GMAX = 0.3 pu cannot hold it with the Appendix turbine: said before anything runs."""
    study = (GRID_STUDY_DIR / "ieee14_hydro.toml").read_text() + (
        "[units.parameters.governor]\nGMAX = 0.3\n")
    (tmp_path / "small.toml").write_text(study)
    code = main(["grid", str(tmp_path / "small.toml"), "--fmu-dir", str(grid_fmus),
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and "cannot be held by turbine (turbine_inelastic)" in err
    assert "0.4 pu is outside" in err and "gates 1e-06 to 0.3 pu" in err, err
    assert not (tmp_path / "out").exists()


def test_a_unit_from_the_shipped_plant_file(tmp_path, grid_fmus):
    """``plant = "appendix"``: the plant's governor and conduit (its rotor is the grid's
    generator), started at the generator's power; steady for its first second."""
    study = (GRID_STUDY_DIR / "kundur_surge_tank.toml").read_text().replace(
        'components = { governor = "governor_mechanical", turbine = "turbine_surge_tank" }',
        'plant = "appendix"')
    (tmp_path / "plant.toml").write_text(study)
    loaded = load_grid_study(tmp_path / "plant.toml")
    assert loaded.units[0].components == {"turbine": "turbine_surge_tank",
                                          "governor": "governor_mechanical"}
    result = run_grid(dataclasses.replace(loaded, stop_time=1.0, events=()), grid_fmus)
    assert np.abs(speeds(result) - 1).max() < 1e-7
    assert result["hydro3.turbine.mech_power"][0] == pytest.approx(7.0 / 9.0, abs=1e-12)


def test_ctrl_c_keeps_the_rows_computed_in_a_partial_file(tmp_path, grid_fmus):
    """A terminal's Ctrl-C during a run: one line, exit 130, the rows up to then in
    ``<name>.partial.csv``, no ``<name>.csv``."""
    import signal

    process = subprocess.Popen(
        [sys.executable, "-m", "hydrofmu", "grid", "ieee14_hydro", "--fmu-dir", str(grid_fmus),
         "--out", str(tmp_path)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, start_new_session=True)
    first = process.stderr.readline()  # the progress bar's first tenth: 3 of 30 s
    assert first.startswith("[") and "of 30 s" in first, first + process.stderr.read()
    # (nothing before it: ANDES's own warnings are not shown to a user of hydrofmu grid)
    os.killpg(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=120)
    lines = [line for line in err.splitlines() if not line.startswith("[")]
    assert process.returncode == 130, err  # not killed by SIGINT (cli._interrupt_handled)
    assert len(lines) == 1 and "Traceback" not in err, err
    partial = tmp_path / "ieee14_hydro.partial.csv"
    assert lines[0].startswith("hydrofmu: interrupted; partial results (up to t = ")
    assert str(partial) in lines[0]
    rows = Result.from_csv(partial)
    assert rows.time[-1] >= 3.0 and not (tmp_path / "ieee14_hydro.csv").exists()


def test_a_grid_run_leaves_the_temporary_folder_as_it_was(tmp_path, grid_fmus):
    """ANDES made a log folder in the temporary directory at every logger set-up and left it."""
    study = (GRID_STUDY_DIR / "ieee14_hydro.toml").read_text().replace("stop_time = 30.0",
                                                                       "stop_time = 1.5")
    (tmp_path / "short.toml").write_text(study)
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    run = subprocess.run([sys.executable, "-m", "hydrofmu", "grid", str(tmp_path / "short.toml"),
                          "--fmu-dir", str(grid_fmus), "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, cwd=ROOT,
                         env={**os.environ, "TMPDIR": str(temporary)})
    assert run.returncode == 0, run.stderr
    assert list(temporary.iterdir()) == []
