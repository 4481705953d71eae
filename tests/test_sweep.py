"""Parameter studies: study files, figures, and runs on dask equal to runs one by one."""
from __future__ import annotations

import io
import math

import numpy as np
import pytest

from hydrofmu.analysis.linearize import loop_state_space
from hydrofmu.master.cosim import CoSimulation, SimulationError
from hydrofmu.master.results import Result
from hydrofmu.master.run import scenario_fmus
from hydrofmu.master.scenario import Event, Scenario, load_scenario
from hydrofmu.models.governors.mechanical import MechanicalHydraulicGovernor
from hydrofmu.models.machines.rotor import RotorIsolatedLoad
from hydrofmu.models.conduits.turbine import InelasticTurbine
from hydrofmu.params import ParameterError
from hydrofmu.sweep import runner, sweep
from hydrofmu.sweep.measures import MEASURES, Run, phase_margin, settling_time
from hydrofmu.sweep.study import load_study
from hydrofmu.sweep.table import read_table, write_table

SCENARIO = """
name = "short_rejection"
stop_time = 12.0
step = 0.01
[components]
governor = "governor_mechanical"
turbine = "turbine_inelastic"
rotor = "rotor_isolated"
[[events]]
time = 1.0
input = "rotor.load_change"
value = -0.2
"""

STUDY = """
name = "small"
scenario = "short_rejection.toml"
figures = ["peak_overspeed", "peak_head", "settling_time", "phase_margin"]
[grid]
"governor.Rt" = [0.3, 0.5]
"governor.speed_ref" = [1.0, -1.0]
[plot]
x = "governor.Rt"
y = "governor.speed_ref"
"""


@pytest.fixture
def study_file(tmp_path):
    (tmp_path / "short_rejection.toml").write_text(SCENARIO)
    path = tmp_path / "small.toml"
    path.write_text(STUDY)
    return path


def _one_by_one(study, fmu_dir) -> list[dict]:
    """Each case as its own co-simulation from scratch: new FMU instances, the scenario's
    start values with the case's in place."""
    rows = []
    for case in study.cases:
        row = {"run": case.index, **case.values, "error": "", "engine": ""}
        start_values = study.start_values(case)
        try:
            with CoSimulation(scenario_fmus(study.scenario, fmu_dir), start_values) as sim:
                result = sim.run(study.scenario.stop_time, study.scenario.step,
                                 study.scenario.events)
            row["engine"] = result.engine
            run = Run(result, study.scenario, start_values)
            row.update({f: MEASURES[f].compute(run) for f in study.figures})
        except SimulationError as error:
            row.update({f: math.nan for f in study.figures})
            row["error"] = f"SimulationError: {error}"
        rows.append(row)
    return rows


def _same(rows_a, rows_b) -> None:
    assert len(rows_a) == len(rows_b)
    for a, b in zip(rows_a, rows_b):
        assert a.keys() == b.keys()
        for key in a:
            if isinstance(a[key], float) and math.isnan(a[key]):
                assert math.isnan(b[key]), (key, a, b)
            else:
                assert a[key] == b[key], (key, a[key], b[key])


def test_a_sweep_on_local_dask_gives_the_rows_of_the_cases_run_one_by_one(study_file,
                                                                          fmu_dir):
    study = load_study(study_file)
    assert [c.values for c in study.cases] == [
        {"governor.Rt": 0.3, "governor.speed_ref": 1.0},
        {"governor.Rt": 0.3, "governor.speed_ref": -1.0},
        {"governor.Rt": 0.5, "governor.speed_ref": 1.0},
        {"governor.Rt": 0.5, "governor.speed_ref": -1.0}]
    on_dask = runner.run_dask(runner.package(study, fmu_dir), workers=2)
    _same(on_dask, _one_by_one(study, fmu_dir))
    good, bad = on_dask[0], on_dask[1]
    assert good["error"] == "" and 0.05 < good["peak_overspeed"] < 0.2
    assert good["engine"] == "native"  # each worker steps the native FMUs in C
    assert good["phase_margin"] > 0
    # the failed runs are in the table, with the FMU's message, not dropped
    assert "input speed_ref = -1.0 pu is not a plausible operating point" in bad["error"]
    assert all(math.isnan(bad[f]) for f in study.figures)


def test_workers_load_the_fmus_once_and_reset_them_between_runs(study_file, fmu_dir):
    """Against a running scheduler (the path of a remote cluster): each worker extracted and
    loaded the study's FMUs once, whatever number of runs it made, failed ones included, and
    unloaded them (and removed their files) when the study ended."""
    from distributed import Client, LocalCluster

    study = load_study(study_file)
    pack = runner.package(study, fmu_dir)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        rows = runner.run_dask(pack, scheduler=cluster.scheduler_address)
        loads = client.run(lambda: (runner.load_count, len(runner._LOADED)))
    assert all(count <= 1 and loaded == 0 for count, loaded in loads.values())
    assert sum(count for count, _ in loads.values()) >= 1
    _same(rows, runner.run_serial(pack))


def test_the_sweep_command_writes_the_table_and_its_plot(study_file, fmu_dir, tmp_path,
                                                         capsys):
    from hydrofmu.cli import main

    out = tmp_path / "out"
    assert main(["sweep", str(study_file), "--serial", "--fmu-dir", str(fmu_dir),
                 "--out", str(out)]) == 0
    assert "(4 runs, 2 failed)" in capsys.readouterr().out
    rows = read_table(out / "small.csv")
    assert [row["run"] for row in rows] == [0, 1, 2, 3]
    assert rows[1]["error"].startswith("SimulationError") and math.isnan(rows[1]["peak_head"])
    assert (out / "small.png").read_bytes()[:4] == b"\x89PNG"


def test_the_sweep_command_refuses_zero_workers(study_file, capsys):
    from hydrofmu.cli import main

    with pytest.raises(SystemExit):
        main(["sweep", str(study_file), "--workers", "0"])
    assert "'0': expected a whole number >= 1" in capsys.readouterr().err


def test_the_table_reads_back_exactly(study_file, tmp_path):
    study = load_study(study_file)
    rows = [{"run": 0, "governor.Rt": 0.1 + 0.2, "governor.speed_ref": 0.5, "peak_overspeed": 1 / 3,
             "peak_head": math.nan, "settling_time": 2.5e-17, "phase_margin": -4.0,
             "error": ""},
            {"run": 1, "governor.Rt": 0.3, "governor.speed_ref": -1.0, "peak_overspeed": math.nan,
             "peak_head": math.nan, "settling_time": math.nan, "phase_margin": math.nan,
             "error": "SimulationError: governor: Tg = -1 s, with a comma"}]
    _same(read_table(write_table(study, rows, tmp_path / "t.csv")), rows)


def test_the_progress_bar_counts_runs_and_failures():
    """Not a terminal: a line at every tenth of the study (here 3 runs: every run)."""
    stream = io.StringIO()
    progress = runner.Progress(3, stream=stream, width=6)
    for error in ("", "SimulationError: x", ""):
        progress.update({"error": error})
    lines = stream.getvalue().splitlines()
    assert [line.split(" s")[0].rsplit(",", 1)[0] for line in lines] == [
        "[##....] 1/3 runs, 0 failed", "[####..] 2/3 runs, 1 failed",
        "[######] 3/3 runs, 1 failed"]
    many = io.StringIO()
    progress = runner.Progress(200, stream=many)
    for _ in range(200):
        progress.update({"error": ""})
    assert len(many.getvalue().splitlines()) == 10


# ------------------------------------------------------------------ study files
def test_a_random_sample_is_reproducible_and_inside_its_bounds(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text('scenario = "load_rejection"\n[random]\nsamples = 50\nseed = 7\n'
                    '"governor.Rt" = [0.2, 0.6]\n"turbine.f_p" = [0.0, 0.03]\n')
    first, again = load_study(path), load_study(path)
    assert [c.values for c in first.cases] == [c.values for c in again.cases]
    rt = np.array([c.values["governor.Rt"] for c in first.cases])
    assert len(rt) == 50 and rt.min() >= 0.2 and rt.max() < 0.6 and rt.std() > 0.05


def test_study_values_with_their_units_are_converted_to_the_parameters(tmp_path):
    """A list with one unit, or a unit per value, as a scenario takes them: TR in minutes, Tg
    in s and ms, a random sample's bounds in minutes; all read in seconds, the sample the same
    as from its bounds in seconds."""
    path = tmp_path / "units.toml"
    path.write_text('scenario = "load_rejection"\n[grid]\n'
                    '"governor.TR" = { values = [0.05, 0.1], unit = "min" }\n'
                    '"governor.Tg" = [0.5, { value = 200, unit = "ms" }]\n')
    study = load_study(path)
    assert [c.values for c in study.cases] == [
        {"governor.TR": 3.0, "governor.Tg": 0.5}, {"governor.TR": 3.0, "governor.Tg": 0.2},
        {"governor.TR": 6.0, "governor.Tg": 0.5}, {"governor.TR": 6.0, "governor.Tg": 0.2}]
    path.write_text('scenario = "load_rejection"\n[random]\nsamples = 20\nseed = 3\n'
                    '"governor.TR" = { values = [1, 10], unit = "min" }\n')
    in_minutes = load_study(path)
    path.write_text('scenario = "load_rejection"\n[random]\nsamples = 20\nseed = 3\n'
                    '"governor.TR" = [60.0, 600.0]\n')
    assert [c.values for c in in_minutes.cases] == [c.values for c in load_study(path).cases]


def test_a_shipped_study_loads_by_name():
    study = load_study("rt_tr_rejection")
    assert len(study.cases) == 25 and study.parameters == ("governor.Rt", "governor.TR")


@pytest.mark.parametrize("text, message", [
    ('scenario = "load_rejection"\ncolour = 1\n[grid]\n"governor.Rt" = [0.3]\n',
     "unknown key(s) colour"),
    ('scenario = "load_rejection"\n[grid]\n"governor.Rx" = [0.3]\n',
     "'governor.Rx': 'Rx' is not a parameter or input of MechanicalHydraulicGovernor"),
    ('scenario = "load_rejection"\n[grid]\n"pump.Rt" = [0.3]\n',
     "the scenario has no component 'pump'"),
    ('scenario = "load_rejection"\n[grid]\n"governor.Rt" = []\n',
     "expected a non-empty list of values"),
    ('scenario = "load_rejection"\n[grid]\n"governor.Rt" = ["a"]\n',
     "[grid] governor.Rt = 'a': expected a finite number (in pu)"),
    ('scenario = "load_rejection"\n[grid]\n"governor.TR" = { values = [2.0], unit = "m" }\n',
     "[grid] governor.TR = 2.0 m: 'm' is a length; expected a time in 's'"),
    ('scenario = "load_rejection"\n[grid]\n"governor.Rt" = [{ value = 30, unit = "%" }]\n',
     "[grid] governor.Rt: unknown unit '%'"),
    ('scenario = "load_rejection"\n[grid]\n"governor.TR" = { value = [2.0], unit = "s" }\n',
     "expected a list of values (in s) or { values = [...], unit = \"s\" }"),
    ('scenario = "load_rejection"\n[random]\nsamples = 3\n'
     '"governor.TR" = { values = [2.0, 3.0, 4.0], unit = "s" }\n', "expected [low, high]"),
    ('scenario = "load_rejection"\ngrid = 3\n', "grid = 3: expected a table [grid]"),
    ('scenario = "load_rejection"\n[grid]\n"governor.Rt" = [0.3]\n[random]\nsamples = 2\n',
     "give exactly one of [grid] and [random]"),
    ('scenario = "load_rejection"\n[random]\nsamples = 0\n"governor.Rt" = [0.2, 0.3]\n',
     "samples = 0: expected a whole number >= 1"),
    ('scenario = "load_rejection"\n[random]\nsamples = 3\n"governor.Rt" = [0.3, 0.2]\n',
     "expected low < high"),
    ('scenario = "load_rejection"\nfigures = ["overshoot"]\n[grid]\n"governor.Rt" = [0.3]\n',
     "unknown figure 'overshoot'"),
    ('scenario = "load_rejection"\n[grid]\n"governor.Rt" = [0.3]\n[plot]\nx = "governor.TR"\n',
     "[plot] x = 'governor.TR': not a swept parameter"),
    ('[grid]\n"governor.Rt" = [0.3]\n', "missing key 'scenario'"),
    ('scenario = "load_rejection"\nfigures = "peak_head"\n[grid]\n"governor.Rt" = [0.3]\n',
     "figures = 'peak_head': expected a non-empty list of names"),
    # out of a parameter's range: refused with the study, as in a scenario, not run and failed
    ('scenario = "load_rejection"\n[grid]\n"governor.Tg" = [0.5, -1.0]\n',
     "[grid] governor.Tg = -1.0: mechanical-hydraulic governor parameter Tg = -1.0 s is out "
     "of range"),
    ('scenario = "load_rejection"\n[random]\nsamples = 3\n"governor.Rt" = [-0.2, -0.1]\n',
     "[random] governor.Rt = -0."),
])
def test_bad_study_files_name_the_file_and_the_key(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as error:
        load_study(path)
    assert str(path) in str(error.value) and message in str(error.value)


def test_an_unknown_study_name_lists_the_shipped_ones():
    with pytest.raises(ParameterError, match="rt_tr_rejection"):
        load_study("no_such_study")


# ------------------------------------------------------------------ figures
def _speed_run(time, speed, events=(Event(1.0, "rotor", "load_change", -0.2),)) -> Run:
    scenario = Scenario(name="s", description="", components={"rotor": "rotor_isolated"},
                        stop_time=float(time[-1]), step=float(time[1] - time[0]),
                        events=events)
    return Run(Result(["time", "rotor.speed"], np.column_stack([time, speed])), scenario, {})


def test_settling_time_of_an_exponential_is_tau_ln50():
    """Deviation 0.1 exp(-(t - 1)/tau) from the final speed after the change at t = 1 s:
    inside 2 % of 0.1 from t = 1 + tau ln 50 on (to the sampling step)."""
    tau, step = 3.0, 1e-3
    time = np.arange(0.0, 60.0 + step / 2, step)
    speed = 1.02 + np.where(time < 1.0, 0.0, 0.1 * np.exp(-(time - 1.0) / tau))
    assert settling_time(_speed_run(time, speed)) == pytest.approx(tau * math.log(50.0),
                                                                   abs=1.5 * step)


def test_a_run_that_has_not_settled_has_no_settling_time():
    time = np.arange(0.0, 20.0, 0.01)
    speed = 1.0 + 0.05 * np.sin(time) * (time > 1.0)  # a sustained oscillation
    assert math.isnan(settling_time(_speed_run(time, speed)))


@pytest.mark.parametrize("Rt, TR", [(0.2, 2.0), (0.3, 4.0), (0.45, 8.0), (0.6, 10.0),
                                    (0.1, 8.0)])
def test_the_sign_of_the_phase_margin_is_the_stability_of_the_linearised_loop(Rt, TR):
    """Independent of the transfer functions: the eigenvalues of the governor, turbine and
    rotor state equations linearised numerically (hydrofmu.analysis.linearize)."""
    governor = MechanicalHydraulicGovernor(MechanicalHydraulicGovernor.Parameters(
        Rt=Rt, TR=TR, gate_0=0.762))
    turbine, unit = InelasticTurbine(), RotorIsolatedLoad()
    A, _ = loop_state_space({"governor": governor, "turbine": turbine, "rotor": unit})
    stable = bool(np.all(np.linalg.eigvals(A).real < 0))
    scenario = load_scenario("load_rejection")
    u = (0.762, 1.0, *turbine.default_inputs()[2:])
    power = turbine.output(turbine.initialize(u), u)[0]
    result = Result(["time", "governor.gate", "rotor.elec_power"],
                    np.array([[0.0, 0.762, power]]))
    margin = phase_margin(Run(result, scenario, {"governor": {"Rt": Rt, "TR": TR,
                                                              "gate_0": 0.762}}))
    assert (margin > 0) == stable, (margin, stable)


def test_figures_that_do_not_apply_are_nan_not_failures():
    time = np.arange(0.0, 5.0, 0.01)
    run = _speed_run(time, np.ones_like(time))
    assert math.isnan(MEASURES["peak_head"].compute(run))
    assert math.isnan(phase_margin(run))
    assert MEASURES["peak_overspeed"].compute(run) == 0.0


def test_a_reset_simulation_repeats_its_run_bit_for_bit_and_recovers_from_an_error(fmu_dir):
    scenario = load_scenario("load_rejection")
    with CoSimulation(scenario_fmus(scenario, fmu_dir), scenario.start_values()) as sim:
        first = sim.run(5.0, 0.01, scenario.events)
        sim.reset({"governor": {"Tg": -1.0}})
        with pytest.raises(SimulationError, match="Tg = -1.0 s is out of range"):
            sim.run(5.0, 0.01, scenario.events)
        sim.reset(scenario.start_values())
        again = sim.run(5.0, 0.01, scenario.events)
    assert np.array_equal(first.data, again.data)


def test_sweep_builds_missing_fmus(study_file, tmp_path):
    output = sweep(study_file, tmp_path / "fmus", tmp_path / "out", serial=True,
                   show_progress=False)
    assert len(output.rows) == 4 and sorted((tmp_path / "fmus").glob("*.fmu"))


def test_the_rt_tr_study_quotes_what_the_tuning_rules_give_for_the_appendix_plant():
    """The study's description: eqs. 19-20, and refs. 11 and 12, for the Appendix plant's
    penstock Tw (derived from its data sheet) and H = 4 s, to the digits printed."""
    from hydrofmu.plant import appendix_plant, per_unit
    from hydrofmu.tuning import (transient_droop_hovey, transient_droop_ref7,
                                 transient_droop_schleif_wilbor)

    text = " ".join(load_study("rt_tr_rejection").description.split())
    sheet = appendix_plant()
    Tw, H = per_unit(sheet).penstock.Tw, sheet.generator.inertia_constant
    eq19_20, hovey, schleif = (rule(Tw, H) for rule in (
        transient_droop_ref7, transient_droop_hovey, transient_droop_schleif_wilbor))
    assert f"Tw = {Tw:.2f} s and H = {H:g} s" in text
    assert f"eq. 19-20 give Rt = {eq19_20.Rt:.2f} with TR = {eq19_20.TR:.1f} s" in text
    assert hovey.Rt == schleif.Rt
    assert (f"Rt = Tw/H = {hovey.Rt:.2f} with TR = 4 Tw = {hovey.TR:.1f} s or "
            f"5 Tw = {schleif.TR:.1f} s") in text


# ------------------------------------------------------------------ the study's plot
def _rt_tr_rows(study) -> list[dict]:
    """Made-up figures over the rt_tr_rejection grid: the smallest overspeed at Rt = 0.2,
    where the loop is unstable; Rt = 0.3 with TR = 4 s has not settled; Rt = 0.6 with
    TR = 10 s failed."""
    rows = []
    for case in study.cases:
        rt, tr = case.values["governor.Rt"], case.values["governor.TR"]
        failed = (rt, tr) == (0.6, 10.0)
        rows.append({"run": case.index, **case.values,
                     "peak_overspeed": math.nan if failed else rt / 10,
                     "peak_head": math.nan if failed else 1.1,
                     "settling_time": math.nan if failed or (rt, tr) == (0.3, 4.0) else 30.0,
                     "phase_margin": math.nan if failed else (-5.0 if rt == 0.2 else 20.0),
                     "error": "SimulationError: x" if failed else ""})
    return rows


def test_the_heat_map_marks_unstable_unsettled_and_failed_cells_and_leaves_them_uncoloured():
    from hydrofmu.sweep.table import heat_map_cells, run_status, study_figure

    study = load_study("rt_tr_rejection")
    rows = _rt_tr_rows(study)
    figure = study_figure(study, rows)
    axis = figure.axes[0]
    assert (axis.get_xlabel(), axis.get_ylabel()) == ("governor.Rt [pu]", "governor.TR [s]")
    assert figure.axes[1].get_ylabel() == "peak_overspeed [pu]"  # the colour bar
    xs, ys = (np.array([row[k] for row in rows]) for k in ("governor.Rt", "governor.TR"))
    values = np.array([row["peak_overspeed"] for row in rows])
    statuses = np.array([run_status(row) for row in rows], dtype=object)
    x_values, y_values, grid, status = heat_map_cells(xs, ys, values, statuses)
    assert list(x_values) == [0.2, 0.3, 0.4, 0.5, 0.6] and list(y_values) == [2, 4, 6, 8, 10]
    assert list(status[:, 0]) == ["unstable"] * 5  # Rt = 0.2: the lowest overspeed
    assert status[1, 1] == "not settled" and status[4, 4] == "failed"
    assert np.sum(status != "") == 7
    colours = axis.get_images()[0].get_array()
    assert np.array_equal(np.ma.getmaskarray(colours), status != "")
    assert colours.min() == pytest.approx(0.03)  # the smallest overspeed in the colour scale
    assert len([p for p in axis.patches if p.get_hatch()]) == 7
    texts = [t.get_text() for t in axis.texts]
    assert texts.count("unstable\n0.02") == 5 and "not settled\n0.03" in texts
    assert "failed" in texts
    assert axis.get_title() == "rt_tr_rejection: peak_overspeed (1 run failed)"
    legend = [t.get_text() for t in axis.get_legend().get_texts()]
    assert legend == ["unstable (phase margin < 0)",
                      "not settled (no settling time by the end of the run)",
                      "failed (see the table's error)"]


def test_the_scatter_of_a_random_sample_marks_its_failed_runs(tmp_path):
    """A random study without phase_margin or settling_time: failures marked, stability
    said not to be judged; axes with the parameters' units."""
    from hydrofmu.sweep.table import study_figure

    study = load_study("waves_losses_rejection")
    rows = [{"run": c.index, **c.values, "peak_overspeed": 0.4, "peak_head": 1.3,
             "minimum_head": 0.9, "error": "SimulationError: x" if c.index < 3 else ""}
            for c in study.cases]
    figure = study_figure(study, rows)
    axis = figure.axes[0]
    assert (axis.get_xlabel(), axis.get_ylabel()) == ("turbine.Te_p [s]", "turbine.f_p [pu]")
    coloured, failed = axis.collections
    assert len(coloured.get_offsets()) == len(rows) - 3 and len(failed.get_offsets()) == 3
    assert failed.get_hatch() == ".."
    assert "(3 runs failed)" in axis.get_title() and "stability not judged" in axis.get_title()


def test_ctrl_c_while_plotting_says_the_table_is_whole(study_file, fmu_dir, tmp_path,
                                                       monkeypatch):
    """Every run done and the table written when Ctrl-C comes (while matplotlib draws): the
    interruption says so, rather than a bare 'interrupted'."""
    import hydrofmu.sweep as sweeps

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweeps, "plot_study", interrupted)
    with pytest.raises(KeyboardInterrupt) as caught:
        sweep(study_file, fmu_dir, tmp_path / "out", serial=True, show_progress=False)
    table = tmp_path / "out" / "small.csv"
    assert str(caught.value) == f"all 4 runs written to {table}; the plot not written"
    assert len(read_table(table)) == 4
