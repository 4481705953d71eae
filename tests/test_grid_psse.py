"""PSS/E cases in grid studies: a .raw and a .dyr read by ANDES, every hydro record of the .dyr
as its hydrofmu FMU (``dyr_units``), a detailed plant in the place of one, and the shipped
reduced 240-bus WECC study validated against ANDES's own HYGOVs on the same case; errors of
each kind as one line naming the file and key (exit 2)."""
from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("andes")

from hydrofmu.cli import main  # noqa: E402
from hydrofmu.exchange.dyr import read_dyr_file  # noqa: E402
from hydrofmu.grid.coupling import run_grid  # noqa: E402
from hydrofmu.grid.study import Machine, load_grid_study  # noqa: E402
from hydrofmu.master.results import Result  # noqa: E402
from hydrofmu.params import ParameterError  # noqa: E402

PSID = Path(__file__).parent / "data" / "psid"
THREE_BUS = """name = "three_bus_hygov"
description = "ThreeBusMulti, its HYGOV record as hydrofmu's HYGOV FMU"
raw = "ThreeBusMulti.raw"
dyr = "ThreeBus_HYGOV.dyr"
dyr_units = "all-hydro"
stop_time = 2.0
step = 0.01
"""


def speeds(result: Result) -> np.ndarray:
    return np.column_stack([result[n] for n in result.names if n.startswith("omega_")])


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> Path:
    from hydrofmu.backends.build import build_fmu

    folder = tmp_path_factory.mktemp("psse_fmus")
    for key in ("hygov", "governor_mechanical", "turbine_surge_tank"):
        build_fmu(key, folder)
    return folder


def three_bus(folder: Path, extra: str = "", replace: tuple[str, str] = ("", "")) -> Path:
    for name in ("ThreeBusMulti.raw", "ThreeBus_HYGOV.dyr"):
        shutil.copy(PSID / name, folder / name)
    path = folder / "three_bus.toml"
    path.write_text(THREE_BUS.replace(*replace) + extra)
    return path


def test_the_wecc_study_has_every_hygov_record_as_its_unit():
    study = load_grid_study("wecc240_hygov_andes")
    records = [r for r in read_dyr_file(study.dyr).records if r.model == "HYGOV"]
    assert len(study.units) == len(records) == 25
    for unit, record in zip(study.units, records):
        assert unit.name == f"HYGOV_{record.bus}_{record.machine}"
        assert unit.generator == Machine(record.bus, record.machine)
        assert unit.components == {"hygov": "hygov"}
        cons = record.parameter_sets[0].parameters.as_dict()
        assert unit.matched_model == "HYGOV"
        assert unit.matched_record == {k: v for k, v in cons.items() if k != "Pm_0"}
        assert unit.record == f"HYGOV at line {record.line}"


def test_wecc240_hydrofmu_hygovs_equal_andes_own_hygovs(fmus):
    """The shipped validation: 20 s at 5 ms, the 3.65 GW steam unit at bus 5032 tripped at
    1 s; once with the 25 HYGOV FMUs in the loop, once with ANDES's own HYGOVs given the same
    equations. Tolerance 1e-4 pu (the issue's): the runs differ by the coupling's zero-order
    hold of one 5 ms step and by the two integrators (ANDES's trapezoid, the FMU's RK4
    sub-steps); 1.5e-5 pu here."""
    study = load_grid_study("wecc240_hygov_andes")
    coupled = run_grid(study, fmus)
    reference = run_grid(study, fmus, andes_models=True)
    assert coupled.names[:110] == reference.names[:110]
    online = reference.data[0, 1:110] > 0.5  # 6 of the 109 machines are out of service
    omega, omega_ref = speeds(coupled)[:, online], speeds(reference)[:, online]
    assert np.abs(omega - omega_ref).max() < 1e-4
    assert 1 - omega_ref.min() > 0.005  # a real dip (0.0084 pu): not two flat lines
    powers = [n for n in coupled.names if n.endswith(".hygov.mech_power")]
    assert len(powers) == 25
    assert max(np.ptp(coupled[n]) for n in powers) > 1e-3  # the hydro units took up the loss


def test_wecc240_starts_flat(fmus):
    """20 s without the trip: every generator's speed within 1e-6 of rated."""
    study = dataclasses.replace(load_grid_study("wecc240_hygov_andes"), events=())
    result = run_grid(study, fmus)
    online = result.data[0, 1:110] > 0.5
    assert np.abs(speeds(result)[:, online] - 1).max() < 1e-6


def test_a_three_bus_case_with_its_hygov_record_runs_flat(fmus, tmp_path):
    """The record's CONs, as they are, in the FMU (PSS/E's meaning), started at the
    generator's power-flow power (100 MW on its 100 MVA)."""
    study = load_grid_study(three_bus(tmp_path))
    unit, = study.units
    record, = read_dyr_file(PSID / "ThreeBus_HYGOV.dyr").records
    assert unit.parameters["hygov"] == {k: v for k, v in record.cons.items()}
    assert unit.andes_hygov["Tw"] == record.cons["TW"] and unit.matched_record is None
    assert main(["grid", str(tmp_path / "three_bus.toml"), "--fmu-dir", str(fmus), "--out",
                 str(tmp_path / "out"), "--no-plot"]) == 0
    result = Result.from_csv(tmp_path / "out" / "three_bus_hygov.csv")
    assert result["HYGOV_102_1.hygov.mech_power"][0] == pytest.approx(1.0, abs=1e-9)
    assert np.abs(speeds(result) - 1).max() < 1e-9


@pytest.mark.parametrize("selection", ['["102 1"]', '{ models = ["HYGOV"] }'])
def test_the_records_are_chosen_by_machine_or_by_model(tmp_path, selection):
    study = load_grid_study(three_bus(tmp_path, replace=('"all-hydro"', selection)))
    assert [u.name for u in study.units] == ["HYGOV_102_1"]
    none = three_bus(tmp_path, replace=('"all-hydro"', '{ models = ["PIDGOV"] }'))
    with pytest.raises(ParameterError, match="no hydro record of .* is chosen"):
        load_grid_study(none)


def test_a_detailed_plant_takes_the_place_of_a_record(fmus, tmp_path):
    """A [[units]] table on the record's machine: Fig. 13's governor and Fig. 5's surge tank
    turbine instead of the HYGOV, at the generator's power (1 pu: the Appendix turbine, which
    gives at most 0.95 pu, with a larger At)."""
    plant = ('\n[[units]]\nname = "surge102"\ngenerator = "102 1"\ncomponents = { governor = '
             '"governor_mechanical", turbine = "turbine_surge_tank" }\n'
             '[units.parameters.turbine]\nAt = 1.3\n')
    study = load_grid_study(three_bus(tmp_path, plant))
    unit, = study.units
    assert unit.name == "surge102" and unit.generator == Machine(102, "1")
    result = run_grid(study, fmus)
    assert result["surge102.turbine.mech_power"][0] == pytest.approx(1.0, abs=1e-6)
    assert np.abs(speeds(result) - 1).max() < 1e-6


def hygov4_record(bus: int, machine: str, **changes: float) -> str:
    """A HYGOV4 record (PSLF's CON order) with hydrofmu's defaults: the simple curve, no dead
    band, Trate 0 (the machine's base); ``changes`` in place."""
    from hydrofmu.exchange.dyr import HYGOV4_CONS
    from hydrofmu.registry import REGISTRY

    cons = REGISTRY["hygov4"].model.Parameters().as_dict() | {"Trate": 0.0, **changes}
    return f"{bus} 'HYGOV4' {machine} " + " ".join(repr(cons[c]) for c in HYGOV4_CONS) + " /\n"


def test_a_hygov4_record_against_andes_own_hygov4(fmus, tmp_path, capsys):
    """A HYGOV4 record (which ANDES's .dyr reader does not take) on the 3-bus case's
    generator, made a 250 MVA machine on the 100 MVA base (k = 2.5): its FMU against ANDES's
    HYGOV4 with Tg, Tw, Hdam and Dturb divided by k, through a 50 ms fault at bus 103. Tolerance
    1e-4 pu, as for HYGOV: the coupling's zero-order hold and the two integrators."""
    from hydrofmu.backends.build import build_fmu

    build_fmu("hygov4", fmus)
    raw = (PSID / "ThreeBusMulti.raw").read_text().replace(
        "   102,'1 ',   100.000,    -3.247,   100.000,  -100.000,1.02000,     0,   100.000,",
        "   102,'1 ',   100.000,    -3.247,   100.000,  -100.000,1.02000,     0,   250.000,")
    assert "250.000" in raw
    (tmp_path / "ThreeBusMulti.raw").write_text(raw)
    dyr = (PSID / "ThreeBus_HYGOV.dyr").read_text()
    machines = dyr[:dyr.index("    102 'HYGOV'")]  # the GENCLS, GENROU and SEXS records
    (tmp_path / "ThreeBus_HYGOV.dyr").write_text(machines + hygov4_record(102, "1"))
    path = tmp_path / "hygov4.toml"
    path.write_text(THREE_BUS.replace("stop_time = 2.0", "stop_time = 10.0")
                    + 'hygov_as = "andes"\n\n[[events]]\ndevice = "Fault"\nbus = 103\n'
                      'tf = 1.0\ntc = 1.05\nxf = 0.1\n')
    study = load_grid_study(path)
    unit, = study.units
    assert unit.matched_model == "HYGOV4"
    coupled = run_grid(study, fmus, report=print)
    assert "ANDES does not read HYGOV4" in capsys.readouterr().out
    reference = run_grid(study, fmus, andes_models=True)
    assert "HYGOV4_102_1.hygov4.mech_power" in coupled.names
    assert "HYGOV4_102_1.hygov4.mech_power" not in reference.names  # ANDES's own ran there
    omega, omega_ref = speeds(coupled), speeds(reference)
    assert np.abs(omega - omega_ref).max() < 1e-4
    assert np.ptp(omega_ref) > 1e-3  # the fault moved the speeds
    (tmp_path / "ThreeBus_HYGOV.dyr").write_text(machines + hygov4_record(102, "1", db1=0.02))
    with pytest.raises(ParameterError, match="ANDES's HYGOV4 has no db1"):  # no twin
        run_grid(load_grid_study(path), fmus, andes_models=True)


def test_a_record_andes_does_not_read_is_named_and_its_fmu_runs(fmus, tmp_path, capsys):
    """ANDES reads no PIDGOV: the command says so, once, and the record's PIDGOV FMU drives
    the generator, started at its power-flow power (70 MW on 100 MVA)."""
    from hydrofmu.backends.build import build_fmu

    build_fmu("pidgov", fmus)
    for name in ("ThreeBusMulti_PIDGOV.raw", "ThreeBus_PIDGOV_GateFlag.dyr"):
        shutil.copy(PSID / name, tmp_path / name)
    path = tmp_path / "pidgov.toml"
    path.write_text(THREE_BUS.replace("ThreeBusMulti.raw", "ThreeBusMulti_PIDGOV.raw")
                    .replace("ThreeBus_HYGOV.dyr", "ThreeBus_PIDGOV_GateFlag.dyr"))
    assert main(["grid", str(path), "--fmu-dir", str(fmus), "--out", str(tmp_path / "out"),
                 "--no-plot"]) == 0
    err = capsys.readouterr().err
    assert err.count("ANDES does not read PIDGOV, 1 record (line ") == 1, err
    result = Result.from_csv(tmp_path / "out" / "three_bus_hygov.csv")
    assert result["PIDGOV_102_1.pidgov.mech_power"][0] == pytest.approx(0.7, abs=1e-9)
    assert np.abs(speeds(result) - 1).max() < 1e-6


@pytest.mark.parametrize("extra, replace, message", [
    ('case = "x.xlsx"\n', ("", ""), "expected case = \"FILE\""),
    ("", ('raw = "ThreeBusMulti.raw"\n', 'case = "ThreeBusMulti.raw"\n'),
     "dyr goes with raw"),
    ("", ('dyr_units = "all-hydro"', 'dyr_units = ["102 9"]'),
     "dyr_units[0] = '102 9': no hydro record of that machine"),
    ("", ('dyr_units = "all-hydro"', 'dyr_units = { models = ["HYGOVX"] }'),
     "'HYGOVX' is not a hydro model hydrofmu reads"),
    ('hygov_as = "psse"\n', ("", ""), "hygov_as = 'psse': expected one of pss/e, andes"),
    ('\n[[units]]\nname = "u"\ngenerator = 102\ncomponents = { hygov = "hygov" }\n', ("", ""),
     "expected a machine of the .dyr as \"BUS ID\""),
    ('\n[[units]]\nname = "u"\ngenerator = "103 1"\ncomponents = { hygov = "hygov" }\n',
     ("", ""), "generator '103 1': no synchronous generator of that bus and machine id"),
    ('remove_models = ["REGCA1"]\n', ("", ""), "remove_models: 'REGCA1': no device of that "
     "model"),
])
def test_a_bad_pss_e_study_is_one_line_naming_file_and_key(fmus, tmp_path, capsys, extra,
                                                           replace, message):
    path = three_bus(tmp_path, extra, replace)
    code = main(["grid", str(path), "--fmu-dir", str(fmus), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err, err
    assert str(path) in err, err
    assert not (tmp_path / "out" / "three_bus_hygov.csv").exists()


def test_a_record_hydrofmu_cannot_map_and_a_raw_andes_cannot_read(fmus, tmp_path, capsys):
    path = three_bus(tmp_path)
    dyr = tmp_path / "ThreeBus_HYGOV.dyr"
    dyr.write_text(dyr.read_text().replace("15.000", "500.00"))  # TW = 500 s
    assert main(["grid", str(path), "--fmu-dir", str(fmus), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"{dyr}:6" in err and "TW" in err and "Traceback" not in err, err
    three_bus(tmp_path)
    (tmp_path / "ThreeBusMulti.raw").write_text("not a raw file\n")
    assert main(["grid", str(path), "--fmu-dir", str(fmus), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "ThreeBusMulti.raw" in err and "Traceback" not in err, err
