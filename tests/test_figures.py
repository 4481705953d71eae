"""The paper's time-domain figures through the FMUs, and what the paper says of them."""
from __future__ import annotations

import csv

import numpy as np
import pytest

from hydrofmu.cli import main
from hydrofmu.master.results import Result


@pytest.fixture(scope="module")
def figures(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    assert main(["figures", "fig22", "fig24", "fig25", "--fmu-dir", str(fmu_dir),
                 "--out", str(out)]) == 0
    for name in ("fig22", "fig24", "fig25"):
        assert (out / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    return {name: Result.from_csv(out / f"{name}.csv") for name in ("fig22", "fig24", "fig25")}


def test_fig22_surge_tank_matters_only_after_the_first_seconds(figures):
    """'For the normal 3 to 5 sec transient stability range simulation results are almost
    identical. For longer simulation intervals, surge tank level starts falling, and
    mechanical power recovery lags behind that of the short-term model.' (sec. 4.3)"""
    r = figures["fig22"]
    t = r.time
    with_tank, without = r["surge tank: rotor.speed"], r["no surge tank: rotor.speed"]
    early = t < 5.0
    assert np.max(np.abs(with_tank[early] - without[early])) < 2e-3
    late = (t > 5) & (t < 60)
    assert np.max(np.abs(with_tank[late] - without[late])) > 3e-3
    level = r["surge tank: turbine.tank_level"]
    assert level[(t > 20) & (t < 100)].min() < level[0] - 0.01  # the tank level falls


def test_fig24_elastic_and_inelastic_differ_negligibly(figures):
    """'Except for some transient high frequency effects, the difference between the elastic
    and inelastic solutions is negligible.' (sec. 4.4)"""
    r = figures["fig24"]
    assert np.max(np.abs(r["elastic: rotor.speed"] - r["inelastic: rotor.speed"])) < 2e-3
    assert np.max(np.abs(r["elastic: turbine.mech_power"]
                         - r["inelastic: turbine.mech_power"])) < 0.02


def test_fig25_closed_gate_leaves_poorly_damped_pressure_waves(figures):
    """'A closed or almost closed gate gives rise to poorly attenuated traveling waves of
    pressure'; the inelastic model replaces them by a steady-state penstock; speed is not
    affected (sec. 4.4)."""
    r = figures["fig25"]
    t = r.time
    closed = t > 12.0
    waves, lumped = r["travelling waves: turbine.head"], r["inelastic: turbine.head"]
    assert np.ptp(waves[closed]) > 0.1
    assert np.ptp(lumped[closed]) < 0.02
    assert np.max(np.abs(r["travelling waves: rotor.speed"] - r["inelastic: rotor.speed"])) \
        < 5e-3
    assert r["travelling waves: rotor.speed"].max() > 1.2  # a real overspeed
    assert r["travelling waves: governor.gate"][-1] == 0.0


def test_fig22_both_runs_start_at_the_same_mechanical_power(figures):
    """The short-term model has no tunnel losses: at the same gate it started 0.03 pu above
    the plant with the surge tank. Its gate is now solved for the plant's power, which is
    checked here against the Fig. 5 steady state written out: q = 1/sqrt(1/G^2 + f_t + f_p),
    h = (q/G)^2, Pm = At h (q - q_nl) at G0 = 0.762 pu. Tolerance 1e-9 pu: the gate is
    solved to rounding and the FMUs initialise to the models' steady state to rounding."""
    from hydrofmu.master.figures import figure_scenarios
    from hydrofmu.models.conduits.surge_tank import SurgeTankTurbineParameters

    r = figures["fig22"]
    with_tank, without = r["surge tank: turbine.mech_power"], r["no surge tank: turbine.mech_power"]
    p, gate = SurgeTankTurbineParameters(), 0.762
    q = 1 / np.sqrt(1 / gate ** 2 + p.f_t + p.f_p)
    assert with_tank[0] == pytest.approx(p.At * (q / gate) ** 2 * (q - p.q_nl), abs=1e-9)
    assert without[0] == pytest.approx(with_tank[0], abs=1e-9)
    assert r["no surge tank: rotor.elec_power"][0] == pytest.approx(with_tank[0], abs=1e-9)
    gates = {label: s.parameters["governor"]["gate_0"]
             for label, s in figure_scenarios("fig22").items()}
    assert gates["surge tank"] == gate and gates["no surge tank"] < gate - 0.02


@pytest.fixture(scope="module")
def rejections(fmu_dir, tmp_path_factory):
    from hydrofmu.master.figures import simulate_rejections, write_rejection_table

    out = tmp_path_factory.mktemp("rejections")
    found = simulate_rejections(fmu_dir, out)
    write_rejection_table(found, out)
    return found, out


def test_a_peak_in_the_last_sample_is_not_reached():
    from hydrofmu.master.figures import rejection_figures

    t = np.arange(0.0, 20.005, 0.01)
    rising = Result(["time", "rotor.speed", "turbine.head"],
                    np.column_stack([t, 1 + 0.01 * t, 1 + np.sin(t / 5)]))
    values = rejection_figures(rising)
    assert np.isnan(values["time_of_peak_speed"])
    assert values["peak_overspeed"] == pytest.approx(0.2)
    assert values["time_of_peak_head"] == pytest.approx(2.5 * np.pi, abs=0.01)


def test_rejection_peaks_at_the_end_of_the_run_are_reported_as_not_reached(rejections):
    """The paper's Figs. 25-28 run 20 s, and so do the scenarios. The head of Figs. 27 and
    28 is still rising at 20 s (the relief valve closes at -0.01 pu/s, the needle of Fig. 28
    at a tenth of the Appendix rate): their peak head is a bound, not a peak at 20.00 s."""
    found, out = rejections
    table = (out / "rejections.md").read_text()
    by_figure = {r.figure: r for r in found}
    for figure in ("fig25", "fig26"):
        values = by_figure[figure].figures
        assert 5.0 < values["time_of_peak_speed"] < 15.0
        assert 5.0 < values["time_of_peak_head"] < 15.0
    for figure in ("fig27", "fig28"):
        r = by_figure[figure]
        assert r.stop_time == 20.0 and np.isnan(r.figures["time_of_peak_head"])
        assert 5.0 < r.figures["time_of_peak_speed"] < 15.0  # speed peaks well inside
        row = next(line for line in table.splitlines() if line.startswith(f"| {figure} |"))
        assert f"| >= {r.figures['peak_head']:.4f} | not reached by t = 20 s |" in row
    assert "20.00" not in table
    with open(out / "rejections.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))  # the devices of fig28 hold a comma
    assert [row["devices"] for row in rows] == [r.devices for r in found]
    assert [row["time_of_peak_head"] == "" for row in rows] == [False, False, True, True]


def test_the_report_puts_the_papers_statements_beside_our_rejection_figures(rejections):
    """Sec. 4.4 on Figs. 26-28 against Fig. 25: buffering lowers the overpressure at the
    expense of a larger overspeed; the relief valve lowers both; the deflector controls
    speed with a gate closing ten times slower, and lowers the overpressure."""
    from hydrofmu.analysis.report import PAPER_REJECTIONS, rejection_lines

    found, _ = rejections
    lines = rejection_lines(found)
    figures = {r.figure: r.figures for r in found}
    rise = {f: (v["peak_overspeed"] - figures["fig25"]["peak_overspeed"],
                v["peak_head"] - figures["fig25"]["peak_head"]) for f, v in figures.items()}
    assert rise["fig26"][0] > 0 > rise["fig26"][1]
    assert rise["fig27"][0] < 0 and rise["fig27"][1] < 0
    assert rise["fig28"][0] < 0 and rise["fig28"][1] < 0
    for figure, values in figures.items():
        row = next(line for line in lines if line.startswith(f"| {figure} |"))
        assert row.endswith(f"| {PAPER_REJECTIONS[figure]} |")
        assert f"| {values['peak_overspeed']:.4f} |" in row
        if figure != "fig25":
            assert f"overspeed {rise[figure][0]:+.4f} pu, peak head " in row
