"""Grid studies over many cases (``hydrofmu sweep`` of a file naming ``grid_study``): a grid of
a unit's parameters times a list of contingencies, on a local dask cluster as one by one, the
same table; a failing case is its row's error; Ctrl-C keeps the finished runs; errors as one
line naming the file and key."""
from __future__ import annotations

import pytest

pytest.importorskip("andes")

from hydrofmu.cli import main  # noqa: E402
from hydrofmu.grid import sweep as grid_sweep_module  # noqa: E402
from hydrofmu.grid.sweep import grid_sweep, load_grid_sweep  # noqa: E402
from hydrofmu.sweep.table import read_table  # noqa: E402

SMALL = """name = "small_trips"
grid_study = "kundur_surge_tank"
stop_time = 3.0

[grid]
"hydro3.governor.Rt" = [0.3, 0.45]

[trips]
model = "GENROU"
devs = [1, 2]
t = 1.0
"""


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    from hydrofmu.backends.build import build_fmu

    folder = tmp_path_factory.mktemp("grid_sweep_fmus")
    for key in ("governor_mechanical", "turbine_surge_tank"):
        build_fmu(key, folder)
    return folder


def small(folder, text=SMALL):
    path = folder / "small.toml"
    path.write_text(text)
    return path


def test_the_shipped_contingency_sweep_has_a_run_per_droop_and_trip():
    sweep = load_grid_sweep("hydrofmu/studies/kundur_trips.toml")
    assert len(sweep.cases) == 6
    assert [c.values["contingency"] for c in sweep.cases[:3]] == [
        "trip GENROU 1", "trip GENROU 2", "trip GENROU 4"]
    assert sweep.case_study(sweep.cases[4]).units[0].parameters["governor"]["Rt"] == 0.45
    assert sweep.case_study(sweep.cases[4]).events[0]["dev"] == 2


def test_on_dask_as_one_by_one_the_same_table(fmus, tmp_path):
    path = small(tmp_path)
    serial = grid_sweep(path, fmus, tmp_path / "serial", serial=True, show_progress=False)
    dask = grid_sweep(path, fmus, tmp_path / "dask", workers=2, show_progress=False)
    assert read_table(serial.table) == read_table(dask.table)
    rows = read_table(dask.table)
    assert [row["contingency"] for row in rows] == ["trip GENROU 1", "trip GENROU 2"] * 2
    for row in rows:
        assert row["error"] == "" and 0.97 < row["frequency_nadir"] < 0.999
        assert 0 < row["largest_power_swing"] < 0.1 and 0.9 < row["lowest_tank_level"] < 1
    # the trip of the larger generator 1 (and its greater loss) goes deeper
    assert rows[0]["frequency_nadir"] < rows[1]["frequency_nadir"]
    assert rows[0]["largest_power_swing"] != rows[2]["largest_power_swing"]  # Rt matters
    assert dask.png.stat().st_size > 10_000


def test_a_failing_case_is_its_rows_error(fmus, tmp_path):
    path = small(tmp_path, SMALL.replace("devs = [1, 2]", "devs = [1, 99]")
                 .replace('[0.3, 0.45]', '[0.3]'))
    output = grid_sweep(path, fmus, tmp_path, serial=True, show_progress=False)
    first, second = output.rows
    assert first["error"] == "" and "99" in second["error"]


def test_ctrl_c_keeps_the_finished_runs(fmus, tmp_path, monkeypatch):
    path = small(tmp_path)
    real = grid_sweep_module.run_case

    def interrupted_at_the_third(case, pack):
        if case.index == 2:
            raise KeyboardInterrupt
        return real(case, pack)

    monkeypatch.setattr(grid_sweep_module, "run_case", interrupted_at_the_third)
    with pytest.raises(KeyboardInterrupt, match="2 of 4 runs kept in"):
        grid_sweep(path, fmus, tmp_path / "out", serial=True, show_progress=False)
    assert len(read_table(tmp_path / "out" / "small_trips.partial.csv")) == 2
    assert not (tmp_path / "out" / "small_trips.csv").exists()


@pytest.mark.parametrize("old, new, message", [
    ('"hydro3.governor.Rt"', '"hydro3.governor.Rx"', "'Rx' is not a parameter of"),
    ('"hydro3.governor.Rt"', '"hydro9.governor.Rt"', "expected UNIT.COMPONENT.PARAMETER"),
    ("[0.3, 0.45]", "[0.3, -1.0]", "= -1.0:"),
    ("devs = [1, 2]\n", "", "expected model = \"GENROU\", devs = [...]"),
    ("t = 1.0", "t = 9.0", "t = 9.0: expected a time in [0, 3) s"),
    ('grid_study = "kundur_surge_tank"', 'grid_study = "kundur_hygov_andes"',
     "'hydro3.governor.Rt': expected UNIT.COMPONENT.PARAMETER"),
])
def test_a_bad_grid_sweep_is_one_line_naming_file_and_key(fmus, tmp_path, capsys, old, new,
                                                          message):
    path = small(tmp_path, SMALL.replace(old, new))
    code = main(["sweep", str(path), "--fmu-dir", str(fmus), "--out", str(tmp_path / "out"),
                 "--serial"])
    err = capsys.readouterr().err
    assert code == 2 and message in err and str(path) in err and "Traceback" not in err, err
    assert not (tmp_path / "out").exists()
