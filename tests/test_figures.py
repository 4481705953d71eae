"""The paper's time-domain figures through the FMUs, and what the paper says of them."""
from __future__ import annotations

import numpy as np
import pytest

from hydrofmu.cli import main
from hydrofmu.harness.results import Result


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
