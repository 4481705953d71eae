"""Finding one's way (issue 15): ``--version``, the shipped scenarios, studies and figures listed,
``doc MODEL`` with help, tables whose columns align whatever the length of a key, counts that
read right in the singular."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from hydrofmu import __version__
from hydrofmu.cli import main
from hydrofmu.exchange.parameter_files import PLANT_DIR
from hydrofmu.grid.study import GRID_STUDY_DIR
from hydrofmu.master.figures import FIGURES
from hydrofmu.master.scenario import SCENARIO_DIR, load_scenario
from hydrofmu.registry import REGISTRY
from hydrofmu.sweep.study import STUDY_DIR, load_study


def output(capsys, *argv) -> list[str]:
    assert main(list(argv)) == 0
    return capsys.readouterr().out.splitlines()


def first_column(lines: list[str]) -> list[str]:
    return [line.split()[0] for line in lines[1:]]


def test_version_names_the_package_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.split()[:2] == ["hydrofmu", __version__]


def test_list_names_every_shipped_scenario_study_and_figure_by_the_name_the_commands_take(capsys):
    scenarios = first_column(output(capsys, "list", "scenarios"))
    assert scenarios == sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))
    for name in scenarios:  # each listed name is one `simulate` accepts
        assert load_scenario(name).name
    studies = first_column(output(capsys, "list", "studies"))
    assert studies == sorted(p.stem for p in STUDY_DIR.glob("*.toml"))
    from hydrofmu.grid.sweep import is_grid_sweep, load_grid_sweep

    def runs(name: str) -> str:  # a scenario study, or a grid study over many cases
        path = STUDY_DIR / f"{name}.toml"
        return str(len((load_grid_sweep(path) if is_grid_sweep(path) else
                        load_study(name)).cases))

    assert [runs(name) for name in studies] == [
        line.split()[1] for line in output(capsys, "list", "studies")[1:]]
    assert "kundur_trips" in studies
    assert first_column(output(capsys, "list", "figures")) == list(FIGURES)
    assert first_column(output(capsys, "list", "grids")) == sorted(
        p.stem for p in GRID_STUDY_DIR.glob("*.toml"))
    assert first_column(output(capsys, "list", "plants")) == sorted(
        p.stem for p in PLANT_DIR.glob("*.toml"))
    assert first_column(output(capsys, "list")) == list(REGISTRY)


@pytest.mark.parametrize("argv", [["list"], ["list", "scenarios"], ["list", "studies"],
                                  ["doc", "penstocks_inelastic_2"], ["doc", "governor_enhanced"]])
def test_table_columns_align_for_long_keys(capsys, argv):
    """Every line of a table starts its second column where its header does, including the
    longest key (turbine_surge_tank_elastic, G_quasi_steady)."""
    lines = output(capsys, *argv)
    tables, table = [], []
    for line in lines:  # doc prints a heading and several tables separated by blank lines
        if line.strip():
            table.append(line)
        elif table:
            tables.append(table)
            table = []
    tables.append(table)
    for table in (t for t in tables if len(t) > 1 and not t[0].split()[0].endswith(":")):
        header = table[0]
        second = re.search(r"\s(\S)", header).start(1)
        for line in table[1:]:
            assert line[second - 1] == " " and line[second] != " ", (header, line)


def test_counts_read_right_in_the_singular(capsys):
    models = "\n".join(output(capsys, "list"))
    assert not re.search(r"\b1 (in)?elastic penstocks", models)
    assert "1 inelastic penstock and turbine" in models
    assert REGISTRY["penstocks_elastic_1"].model.Parameters.label.endswith("(1 unit)")


def test_a_sweep_of_one_run_says_one_run(tmp_path, capsys):
    (tmp_path / "short.toml").write_text(
        (SCENARIO_DIR / "load_rejection.toml").read_text().replace("stop_time = 60.0",
                                                                   "stop_time = 2.0"))
    (tmp_path / "one.toml").write_text('name = "one"\nscenario = "short.toml"\n'
                                       'figures = ["peak_overspeed"]\n'
                                       '[grid]\n"governor.Rt" = [0.4]\n')
    lines = output(capsys, "sweep", str(tmp_path / "one.toml"), "--serial",
                   "--out", str(tmp_path / "out"))
    assert "(1 run, 0 failed)" in lines[-1]


def test_doc_has_help_naming_what_it_prints_and_the_model_keys(capsys):
    with pytest.raises(SystemExit):
        main(["doc", "--help"])
    text = capsys.readouterr().out
    assert "valid range" in text and "turbine_characteristics" in text


def test_doc_prints_every_parameter_port_and_state(capsys):
    model = REGISTRY["turbine_surge_tank"].model
    lines = output(capsys, "doc", "turbine_surge_tank")
    names = {line.split()[0] for line in lines if line.strip()}
    ports = {line.split()[1] for line in lines if line.startswith(("in ", "out "))}
    assert {f.name for f, _ in model.Parameters.fields()} <= names
    assert {p.name for p in (*model.inputs, *model.outputs)} == ports
    assert {s.name for s in model.states} <= names


def test_output_cut_short_by_the_reader_is_no_error(tmp_path):
    """``hydrofmu list | head -1``: the pipe closes early; no 'Broken pipe' error, exit 0."""
    listing = subprocess.Popen([sys.executable, "-m", "hydrofmu", "doc", "hygov"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               cwd=Path(__file__).parent.parent)
    listing.stdout.readline()
    listing.stdout.close()
    assert listing.wait(timeout=60) == 0
    assert listing.stderr.read() == b""


OUTSIDE = re.compile(r"shared/|MODELS\.md|STYLE\.md|\.\./")
"""How a text would cite the team's notes beside the project, which a user does not have."""


@pytest.mark.parametrize("key", list(REGISTRY))
def test_doc_cites_nothing_outside_the_project(capsys, key):
    assert not OUTSIDE.findall("\n".join(output(capsys, "doc", key)))


def test_readme_cites_nothing_outside_the_project():
    readme = (Path(__file__).parent.parent / "README.md").read_text()
    assert not OUTSIDE.findall(readme)


def test_build_takes_the_shipped_plant_by_name(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["build", "--params", "appendix"]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in (tmp_path / "fmus" / "appendix").glob("*.fmu")) == [
        "HydroGovernorMechanical.fmu", "HydroTurbineSurgeTank.fmu", "RotorIsolatedLoad.fmu"]
    assert first_column(output(capsys, "list", "plants")) == ["appendix"]
