"""Reading PSS/E .dyr records, and a HYGOV record built into an FMU."""
from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest

from hydrofmu.exchange.dyr import DyrWarning, dyr_text, read_dyr, read_dyr_file
from hydrofmu.backends.build import build_fmu
from hydrofmu.master.cosim import CoSimulation
from hydrofmu.master.scenario import Event
from hydrofmu.models.utility.hygov import Hygov
from hydrofmu.models.utility.wpidhy import WpidhyParameters
from hydrofmu.params import ParameterError

DYR = Path(__file__).parent / "data" / "plant.dyr"


def test_reads_hygov_and_ieeeg3_and_warns_about_the_rest():
    with pytest.warns(DyrWarning) as warned:
        records = read_dyr(DYR)
    assert [str(w.message) for w in warned] == [
        f"{DYR}: skipped GENROU, 1 record (line 2): not a hydro model hydrofmu covers"]
    hygov, ieeeg3 = records
    assert (hygov.bus, hygov.model, hygov.machine, hygov.line) == (101, "HYGOV", "1", 3)
    p = hygov.parameter_sets[0].parameters
    assert (p.R, p.r, p.Tr, p.Tf, p.Tg, p.VELM, p.GMAX, p.GMIN, p.TW, p.At, p.Dturb, p.qNL) == \
        (0.04, 0.4, 6.0, 0.05, 0.4, 0.12, 0.98, 0.0, 1.8, 1.15, 0.5, 0.06)
    (unit,) = ieeeg3.parameter_sets
    assert unit.model == "ieeeg3" and ieeeg3.machine == "G2"
    g = unit.parameters
    assert (g.TG, g.TP, g.UO, g.UC, g.PMAX, g.PMIN, g.SIGMA, g.DELTA, g.TR) == \
        (0.5, 0.04, 0.1, -0.1, 1.0, 0.0, 0.05, 0.4, 8.0)
    assert (g.TW, g.A11, g.A13, g.A21, g.A23) == (2.0, 0.5, 1.0, 1.5, 1.0)
    assert g.Pm_0 == 0.9  # the default gate, A23 = 1: the record has no power


def test_ieeeg3_takes_every_turbine_coefficient_and_keeps_the_gate_within_its_limits(tmp_path):
    """Non-ideal A coefficients are read as they are (no warning about them), and the unit's
    initial power, which the record does not give, puts its gate Pm_0/A23 within [PMIN, PMAX]
    (the default gate 0.9 brought down to PMAX = 0.85)."""
    path = tmp_path / "francis.dyr"
    path.write_text("7 'IEEEG3' 1 0.5 0.04 0.1 -0.1 0.85 0.1 0.05 0.4 8.0 1.5 0.58 1.1 1.4 "
                    "1.25 /\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error", DyrWarning)  # nothing of the record is left out
        (record,) = read_dyr(path)
    (unit,) = (s.parameters for s in record.parameter_sets)
    assert (unit.TW, unit.A11, unit.A13, unit.A21, unit.A23) == (1.5, 0.58, 1.1, 1.4, 1.25)
    assert (unit.PMAX, unit.PMIN, unit.Pm_0) == (0.85, 0.1, 1.25 * 0.85)


def test_ieeeg3_coefficient_out_of_range_names_it(tmp_path):
    path = tmp_path / "bad.dyr"
    path.write_text("7 'IEEEG3' 1 0.5 0.04 0.1 -0.1 1.0 0.0 0.05 0.4 8.0 2.0 0.0 1.0 1.5 1.0 /\n")
    with pytest.raises(ParameterError, match=r"bad.dyr:1: IEEEG3 parameter A11 = 0.0 "
                                             r"pu is out of range: expected >= 0.01 and <= 10"):
        read_dyr(path)


@pytest.mark.parametrize("record, message", [
    ("1 'HYGOV' 1 0.04 0.4 6.0 /", r"bad.dyr:1: HYGOV record has 3 CONs; expected 12"),
    ("1 'HYGOV' 1 0.04 0.4 6.0 0.05 0.4 x 0.98 0.0 1.8 1.15 0.5 0.06 /",
     r"bad.dyr:1: HYGOV CON VELM = 'x' is not a number"),
    ("1 'HYGOV' 1 0.04 0.4 6.0 0.05 0.4 0.12 0.98 0.0 1.8 1.15 0.5 0.06",
     r"bad.dyr:1: HYGOV record is not ended by '/'"),
    ("one 'HYGOV' 1 0.04 /", r"bad.dyr:1: bus number 'one' is not an integer"),
    ("\n\n1 'HYGOV' 1 0.04 0.4 -6.0 0.05 0.4 0.12 0.98 0.0 1.8 1.15 0.5 0.06 /",
     r"bad.dyr:3: HYGOV parameter Tr = -6.0 s is out of range: expected >= 0.01 and <= 1000"),
])
def test_malformed_records_name_file_line_and_expectation(tmp_path, record, message):
    path = tmp_path / "bad.dyr"
    path.write_text(record + "\n")
    with pytest.raises(ParameterError, match=message):
        read_dyr(path)


def test_hygov_record_builds_an_fmu_with_the_models_response(tmp_path):
    """The FMU built from the record steps exactly as the pure model does (same code, same
    parameters), through a speed step and back."""
    with pytest.warns(DyrWarning):
        record = read_dyr(DYR)[0]
    params = dataclasses.replace(record.parameter_sets[0].parameters, Pm_0=0.8)
    fmu = build_fmu("hygov", tmp_path, params.as_dict())
    events = (Event(1.0, "h", "speed", 1.01), Event(20.0, "h", "speed", 1.0))
    with CoSimulation({"h": fmu}) as simulation:
        result = simulation.run(40.0, 0.01, events)
    model = Hygov(params)
    x = model.initialize((1.0, 0.0))
    expected = [model.output(x, (1.0, 0.0))[0]]
    for n in range(4000):
        speed = 1.01 if 1.0 <= n * 0.01 + 1e-9 < 20.0 else 1.0
        x = model.advance(x, (speed, 0.0), 0.01)
        expected.append(model.output(x, (speed, 0.0))[0])
    assert result["h.mech_power"] == pytest.approx(np.array(expected), abs=1e-13)
    assert result["h.mech_power"][0] == pytest.approx(0.8, abs=1e-12)
    assert result["h.mech_power"].min() < 0.8 - 0.05  # the speed rise closed the gate


PSID = Path(__file__).parent / "data" / "psid"
WECC240 = Path(__file__).parent.parent / "hydrofmu" / "grid" / "cases" / "wecc240"
"""the reduced WECC case, shipped with its grid studies (the same licence as PSID's)"""
DEFAULT_WPIDHY_PM_0 = WpidhyParameters().Pm_0
"""PSS/E cases of PowerSimulationsDynamics.jl (see its README)."""


def test_other_models_are_skipped_once_per_model():
    """The 240-bus WECC case: hundreds of machine, exciter and stabiliser records, one warning
    per model naming the lines; its 25 HYGOV records read (comma-separated fields)."""
    with pytest.warns(DyrWarning) as warned:
        records = read_dyr(WECC240 / "240busWECC_2018_PSS.dyr")
    assert len(records) == 25 and {r.model for r in records} == {"HYGOV"}
    models = [str(w.message).split("skipped ")[1].split(",")[0] for w in warned]
    assert len(models) == len(set(models)) and "GENROU" in models and "IEEEST" in models
    assert records[0].parameter_sets[0].parameters.Tg == 20.5


IEEEG2_RECORD = "3, 'IEEEG2', 'H1', 20.0, 0.25, 1.05, 0.45, 0.98, 0.02, 1.6 /\n"
"""K T1 T2 T3 PMAX PMIN T4, comma-separated as PSS/E also writes them."""


def test_ieeeg2_maps_con_for_con(tmp_path):
    path = tmp_path / "ieeeg2.dyr"
    path.write_text(IEEEG2_RECORD)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DyrWarning)
        (record,) = read_dyr(path)
    (parameter_set,) = record.parameter_sets
    p = parameter_set.parameters
    assert parameter_set.model == "ieeeg2" and (record.bus, record.machine) == (3, "H1")
    assert (p.K, p.T1, p.T2, p.T3, p.PMAX, p.PMIN, p.T4) == (20.0, 0.25, 1.05, 0.45, 0.98,
                                                            0.02, 1.6)


HYGOV4_CONS = (90.0, 0.5, 0.1, 0.2, -0.2, 1.0, 0.0, 0.05, 0.3, 5.0, 1.0, 1.2, 1.1, 1.0, 0.0,
               0.036, 0.0, 0.5, 0.1, 0.0, 0.4, 0.42, 0.5, 0.56, 0.7, 0.8, 0.8, 0.9, 0.9, 0.97,
               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
"""A Francis/Pelton record in PSLF's order (Trate, Tg, Tp, Uo, Uc, Pmax, Pmin, Rperm, Rtemp, Tr,
Tw, At, Dturb, Hdam, Qnl, db1, Eps, db2, Gv0, Pgv0, ..., Gv5, Pgv5, Hdam1, Bgv0..Bgv5, Bmax,
Tblade): CGMES GovHydro4's typical values, its Francis/Pelton curve and no blade."""
HYGOV4_RECORD = ("4 'HYGOV4' 'H2' " + " ".join(map(repr, HYGOV4_CONS[:20])) + "\n    "
                 + " ".join(map(repr, HYGOV4_CONS[20:])) + " /\n")
"""over two lines, as a 39-CON user-model record is written"""


GPWSCC_RECORD = ("104 'GPWSCC' 'W1' 100.0 1.0 0.0 0.05 0.03 0.01 0.1 0.11 -0.15 1.65 0.0 "
                 "0.24 1.0 1.29 -1.0 0.5 0.0 0.0 0.0 0.0\n    0.45 0.0 0.55 0.3 0.65 0.62 0.75 "
                 "0.8 0.85 0.9 0.95 0.97 /\n")
"""the WECC record of tests/data/pslf as a PSS/E user-model record, mwcap 100 MW first"""


def test_gpwscc_maps_con_for_con_in_pslfs_order(tmp_path):
    """A GPWSCC record's 31 CONs land on gpwscc's parameters in PSLF's order; MBASE is Trate
    until the power flow sets it."""
    from hydrofmu.exchange.dyr import GPWSCC_CONS

    (tmp_path / "gpwscc.dyr").write_text(GPWSCC_RECORD)
    record, = read_dyr(tmp_path / "gpwscc.dyr")
    values = [100.0, 1.0, 0.0, 0.05, 0.03, 0.01, 0.1, 0.11, -0.15, 1.65, 0.0, 0.24, 1.0, 1.29,
              -1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.45, 0.0, 0.55, 0.3, 0.65, 0.62, 0.75, 0.8, 0.85,
              0.9, 0.95, 0.97]
    assert record.cons == dict(zip(GPWSCC_CONS, values))
    params = record.parameter_sets[0].parameters
    assert [getattr(params, c) for c in GPWSCC_CONS] == values and params.MBASE == 100.0


WSHYGP_RECORD = ("105 'WSHYGP' 'W2' 0.0006 0.0 0.03 0.24 0.01 0.0 1.65 0.05 0.0 1.0 0.1 0.11 "
                 "0.15 1.0 0.0 0.01\n    0.45 0.0 0.55 0.3 0.65 0.62 0.75 0.8 0.85 0.9 -1.0 0.5 "
                 "1.29 100.0 /\n")
"""PSS/E's WSHYGP in its order (DB1 ERR TD KI TF KD KP R TT KG TP VELOPEN VELCLOSE PMAX PMIN
DB2, five curve points, ATURB BTURB TTURB TRATE): GPWSCC_RECORD's governor with five points,
a dead band of 0.0006 pu (0.036 Hz at 60 Hz) and a backlash of 0.01 pu of TRATE (1 MW)"""
WSHYDD_RECORD = WSHYGP_RECORD.replace("'WSHYGP' 'W2' 0.0006 0.0 0.03 0.24 0.01 0.0 1.65",
                                      "'WSHYDD' 'W3' 0.0006 0.0 0.03 6.0 0.01 0.5 0.25")
"""the same as WSHYDD: K1 6, K2 0.5 and KI 0.25 in the places of KI, KD and KP"""
GPWSCC_OF_WSHYGP = [100.0, 1.0, 0.0, 0.05, 0.03, 0.01, 0.1, 0.11, -0.15, 1.65, 0.0, 0.24, 1.0,
                    1.29, -1.0, 0.5, 0.0, 0.036, 0.0, 1.0, 0.45, 0.0, 0.55, 0.3, 0.65, 0.62,
                    0.75, 0.8, 0.85, 0.9, 0.0, 0.0]
"""WSHYGP_RECORD as PSLF's gpwscc, written out by hand: mwcap = TRATE first, VELCLOSE signed,
db1 = 0.0006 x 60 Hz, Eps = ERR x 60 Hz, db2 = 0.01 x 100 MW, no sixth point"""


def test_wshygp_and_wshydd_are_built_as_gpwscc_and_g2wscc_in_pslfs_units(tmp_path, capsys):
    """PSS/E's records land on gpwscc's and g2wscc's parameters converted (the dead bands from
    pu to Hz and MW, the closing rate signed, the gains of WSHYDD in their places); one with
    a hysteresis ERR, or a backlash with TRATE 0 (MBASE, not in the file), is listed with the
    value that stops it (and read_dyr warns so) and the others are built."""
    from hydrofmu.cli import main
    from hydrofmu.exchange.dyr import G2WSCC_CONS, GPWSCC_CONS

    path = tmp_path / "wecc.dyr"
    path.write_text(WSHYGP_RECORD + WSHYDD_RECORD
                    + WSHYGP_RECORD.replace("'W2' 0.0006 0.0", "'W4' 0.0006 0.0001")
                    + WSHYGP_RECORD.replace("'W2'", "'W5'").replace("1.29 100.0", "1.29 0.0"))
    gp, dd = read_dyr_file(path).records
    assert gp.cons["DB1"] == 0.0006 and gp.parameter_sets[0].model == "gpwscc"
    params = gp.parameter_sets[0].parameters
    assert [getattr(params, c) for c in GPWSCC_CONS] == GPWSCC_OF_WSHYGP
    params = dd.parameter_sets[0].parameters
    expected = dict(zip(G2WSCC_CONS, GPWSCC_OF_WSHYGP)) | {"K1": 6.0, "K2": 0.5, "Ki": 0.25}
    assert dd.parameter_sets[0].model == "g2wscc"
    assert {c: getattr(params, c) for c in G2WSCC_CONS} == expected
    assert main(["import", str(path), "--dest", str(tmp_path / "fmus")]) == 0
    out = capsys.readouterr().out
    assert "ERR = 0.0001: the dead band's hysteresis" in out, out
    assert "DB2 = 0.01 pu with TRATE = 0" in out, out
    assert "built 2 FMUs of 2 hydro records" in out, out
    assert sorted(f.name for f in (tmp_path / "fmus").glob("*.fmu")) == [
        "WSHYDD_105_W3.fmu", "WSHYGP_105_W2.fmu"]
    with pytest.warns(DyrWarning) as caught:
        read_dyr(path)
    assert [str(w.message).partition(": skipped ")[2][:58] for w in caught] == [
        "WSHYGP ERR, 1 record (line 5): read, not built: ERR = 0.00",
        "WSHYGP DB2, 1 record (line 7): read, not built: DB2 = 0.01"]


def test_a_gpwscc_is_written_as_wshygp_where_wshygp_holds_it_exactly(tmp_path, capsys):
    """.dyr -> .dyd -> .dyr gives PSS/E's WSHYGP and WSHYDD text again; the public WECC
    gpwscc record (six curve points, which WSHYGP has not) is written as hydrofmu's GPWSCC
    user-model record in PSLF's order, said on stderr, and read back to the bit."""
    from hydrofmu.cli import main

    path = tmp_path / "wecc.dyr"
    path.write_text(WSHYGP_RECORD + WSHYDD_RECORD)
    dyd, back = tmp_path / "wecc.dyd", tmp_path / "back.dyr"
    assert main(["import", str(path), "--write", str(dyd)]) == 0
    assert main(["import", str(dyd), "--write", str(back)]) == 0
    assert [r.model for r in read_dyr_file(back).records] == ["WSHYGP", "WSHYDD"]
    assert back.read_text() == dyr_text(read_dyr_file(path).records)
    assert "mwcap=100.0" in dyd.read_text() and " 0.036 0.0 1.0 " in dyd.read_text()
    (tmp_path / "gpwscc.dyr").write_text(GPWSCC_RECORD)
    assert main(["import", str(tmp_path / "gpwscc.dyr"), "--write", str(back)]) == 0
    assert "written as hydrofmu's GPWSCC user-model record (PSLF's order): Gv6 = 0.95: " \
           "PSS/E's WSHYGP has five curve points" in capsys.readouterr().err
    record, = read_dyr_file(back).records
    assert record.model == "GPWSCC" and record.cons == read_dyr_file(
        tmp_path / "gpwscc.dyr").records[0].cons


def test_a_dead_band_a_format_cannot_hold_exactly_is_refused_or_kept_in_pslfs_form(tmp_path,
                                                                                    capsys):
    """Some pu dead bands have no Hz value that gives them back to the bit at 60 Hz, and some
    Hz none in pu: such a WSHYGP record is refused for .dyd, naming DB1, nothing written; such
    a GPWSCC record goes to a .dyr as hydrofmu's user-model record, said on stderr."""
    from hydrofmu.cli import main

    inexact = next(x / 1e5 for x in range(1, 1000) if (x / 1e5 * 60.0) / 60.0 != x / 1e5)
    path = tmp_path / "w.dyr"
    path.write_text(WSHYGP_RECORD.replace("'W2' 0.0006", f"'W2' {inexact!r}"))
    assert main(["import", str(path), "--write", str(tmp_path / "w.dyd")]) == 2
    err = capsys.readouterr().err
    assert f"DB1 = {inexact!r} is " in err and "does not give" in err, err
    assert not (tmp_path / "w.dyd").exists()
    hz = next(x / 1e4 for x in range(1, 1000) if (x / 1e4 / 60.0) * 60.0 != x / 1e4)
    five_points = GPWSCC_RECORD.replace("-1.0 0.5 0.0 0.0 0.0 0.0\n",
                                        f"-1.0 0.5 0.0 {hz!r} 0.0 0.0\n")
    five_points = five_points.replace("0.95 0.97 /", "0.0 0.0 /")
    (tmp_path / "g.dyr").write_text(five_points)
    assert main(["import", str(tmp_path / "g.dyr"), "--write", str(tmp_path / "back.dyr")]) == 0
    err = capsys.readouterr().err
    assert f"user-model record (PSLF's order): db1 = {hz!r} Hz is " in err, err
    assert read_dyr_file(tmp_path / "back.dyr").records[0].model == "GPWSCC"


def test_hygov4_maps_con_for_con_in_pslfs_order(tmp_path):
    from hydrofmu.exchange.dyr import HYGOV4_CONS as NAMES

    path = tmp_path / "hygov4.dyr"
    path.write_text(HYGOV4_RECORD)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DyrWarning)
        (record,) = read_dyr(path)
    (parameter_set,) = record.parameter_sets
    p = parameter_set.parameters
    assert parameter_set.model == "hygov4" and (record.bus, record.machine) == (4, "H2")
    assert NAMES[:3] == ("Trate", "Tg", "Tp") and NAMES[-1] == "Tblade"
    assert tuple(getattr(p, name) for name in NAMES) == HYGOV4_CONS
    assert (p.Trate, p.Uc, p.db1, p.db2, p.Gv3, p.Pgv5) == (90.0, -0.2, 0.036, 0.5, 0.7, 0.97)


def test_a_hygov4_record_with_a_kaplan_blade_is_refused_naming_file_and_line(tmp_path):
    path = tmp_path / "kaplan.dyr"
    kaplan = HYGOV4_CONS[:-2] + (1.1276, 100.0)  # Bmax, Tblade of CGMES's Kaplan record
    path.write_text("\n4 'HYGOV4' 'K' " + " ".join(map(repr, kaplan)) + " /\n")
    with pytest.raises(ParameterError, match=f"{path}:2: HYGOV4: Bmax = 1.1276: the Kaplan "
                                             "blade"):
        read_dyr(path)


PIDGOV_CASES = {"ThreeBus_PIDGOV_GateFlag.dyr": 1, "ThreeBus_PIDGOV_PowerFlag.dyr": 0}
"""PSID's two PIDGOV cases and their ICON M (1: gate feedback, 0: electrical power)"""


@pytest.mark.parametrize("name, icon", PIDGOV_CASES.items())
def test_pidgov_maps_icon_and_cons_as_pss_e_writes_them(name, icon):
    """PSID's PIDGOV records (PSS/E's number format, over four lines): the ICON M stays a
    whole number in the record, the CONs map one for one; the record has no power, so Pm_0
    is brought within what the curve gives on [GMIN, GMAX] (P3 = 0.9 at GMAX = 1)."""
    with pytest.warns(DyrWarning):  # GENCLS, GENROU, SEXS
        (record,) = read_dyr(PSID / name)
    (parameter_set,) = record.parameter_sets
    p = parameter_set.parameters
    assert parameter_set.model == "pidgov" and (record.bus, record.machine, record.line) == \
        (102, "1", 6)
    assert type(record.cons["M"]) is int and record.cons["M"] == icon and p.M == icon
    assert [getattr(p, k) for k in list(record.cons)[1:]] == [
        0.05, 0.01, 5.0, 1.0, 0.1, 0.5, 0.99, 0.001, 0.1, 0.7, 0.3, 0.9, 0.5, 0.9, 1.0, 0.05, 1.0,
        0.6, 0.04, -0.04]
    assert p.Pm_0 == 0.9


@pytest.mark.parametrize("icon, message", [
    ("1.0", r"bad.dyr:1: PIDGOV ICON M = '1.0' is not a whole number"),
    ("2", r"bad.dyr:1: PIDGOV: M = 2.0 must be 0 \(feedback of the electrical power\) or 1 "
          r"\(feedback of the gate\)"),
])
def test_pidgov_icon_must_be_0_or_1_written_whole(tmp_path, icon, message):
    path = tmp_path / "bad.dyr"
    path.write_text(f"102 'PIDGOV' 1 {icon} 0.05 0.01 5 1 0.1 0.5 0.99 0.001 0.1 0.7 0.3 0.9 "
                    "0.5 0.9 1 0.05 1 0.6 0.04 -0.04 /\n")
    with pytest.raises(ParameterError, match=message):
        read_dyr(path)


WEHGOV_RECORD = """7 'WEHGOV' 'W1' 1  0.04 0.0 0.3 3.0 1.5 0.4 0.15 0.05 0.12 0.3
   0.08 -0.12 0.95 0.05 0.4 1.3 0.0015 0.02 0.03
   0.0 0.0  0.2 0.18  0.45 0.47  0.75 0.8  1.0 1.0
   0.0 0.0  0.08 0.0  0.2 0.1  0.32 0.22  0.45 0.36  0.58 0.5  0.7 0.63  0.82 0.76
   0.92 0.86  1.05 0.95 /
"""
"""M, the 19 scalar CONs, then the tables interleaved (GATE1 FLOWG1 ... FLOWP10 PMECH10), over
several lines. No public .dyr file has a WEHGOV record: this one is written for the test."""
WEHGOV_BLOCKED = WEHGOV_RECORD.split("\n")[0] + """
   0.08 -0.12 0.95 0.05 0.4 1.3 0.0015 0.02 0.03
   0.0 0.2 0.45 0.75 1.0  0.0 0.18 0.47 0.8 1.0
   0.0 0.08 0.2 0.32 0.45 0.58 0.7 0.82 0.92 1.05  0.0 0.0 0.1 0.22 0.36 0.5 0.63 0.76 0.86 0.95 /
"""
"""the same record with its tables blocked, as PowerWorld lists the CONs"""


def test_wehgov_maps_con_for_con_with_its_tables_interleaved(tmp_path):
    from hydrofmu.models.utility.wehgov import FLOWGS, FLOWPS, GATES, PMECHS, interpolate

    path = tmp_path / "wehgov.dyr"
    path.write_text(WEHGOV_RECORD)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DyrWarning)
        (record,) = read_dyr(path)
    (parameter_set,) = record.parameter_sets
    p = parameter_set.parameters
    assert parameter_set.model == "wehgov" and (record.bus, record.machine) == (7, "W1")
    assert (p.M, p.R_PERM_GATE, p.R_PERM_PE, p.TPE, p.KP, p.KI, p.KD, p.TD, p.TP, p.TDV, p.TG,
            p.GTMXOP, p.GTMXCL, p.GMAX, p.GMIN, p.DTURB, p.TW, p.DB, p.DPV, p.DICN) == (
        1.0, 0.04, 0.0, 0.3, 3.0, 1.5, 0.4, 0.15, 0.05, 0.12, 0.3, 0.08, -0.12, 0.95, 0.05,
        0.4, 1.3, 0.0015, 0.02, 0.03)
    assert [getattr(p, n) for n in GATES] == [0.0, 0.2, 0.45, 0.75, 1.0]
    assert [getattr(p, n) for n in FLOWGS] == [0.0, 0.18, 0.47, 0.8, 1.0]
    assert [getattr(p, n) for n in FLOWPS] == [0.0, 0.08, 0.2, 0.32, 0.45, 0.58, 0.7, 0.82,
                                               0.92, 1.05]
    assert [getattr(p, n) for n in PMECHS] == [0.0, 0.0, 0.1, 0.22, 0.36, 0.5, 0.63, 0.76,
                                               0.86, 0.95]
    # the default Pm_0 (0.9094) needs a gate beyond this GMAX: until the power flow sets it,
    # it is the middle of the powers between GMIN and GMAX
    low, high = (interpolate(interpolate(g, p.gates(), p.gate_flows()), p.flows(), p.powers())
                 for g in (0.05, 0.95))
    assert p.Pm_0 == 0.5 * (low + high) and high < 0.9094
    assert record.cons["M"] == 1.0 and list(record.cons)[:2] == ["M", "R_PERM_GATE"]


def test_a_wehgov_record_with_its_tables_blocked_is_refused_saying_the_order_read(tmp_path):
    path = tmp_path / "blocked.dyr"
    path.write_text(WEHGOV_BLOCKED)
    with pytest.raises(ParameterError, match=r"blocked.dyr:1: WEHGOV: GATE4 = 0.18 pu must be "
                                             r"above GATE3 = 1.0 pu .*; hydrofmu reads "
                                             r"WEHGOV's tables interleaved \(GATE1, FLOWG1, "
                                             r"GATE2, FLOWG2, ...\)"):
        read_dyr(path)


def test_wpidhy_maps_con_for_con():
    """PSID's three-bus WPIDHY record, over five lines in PSS/E's number format; PMAX =
    52001 (no power limit) taken as it is; Pm_0, which the record does not give, is the
    default (within the record's limits)."""
    with pytest.warns(DyrWarning):
        (record,) = read_dyr(PSID / "ThreeBus_WPIDHY.dyr")
    (parameter_set,) = record.parameter_sets
    p = parameter_set.parameters
    assert parameter_set.model == "wpidhy" and (record.bus, record.machine) == (102, "1")
    assert tuple(getattr(p, name) for name in record.cons) == (
        0.01, -0.05, 3.0, 0.5, 3.0, 0.02, 0.01, 0.025, -0.025, 1.0, 0.2, 3.25, 52001.0, 0.0,
        0.0, 0.12, 0.545, 0.4, 0.827, 0.83, 1.0)
    assert p.Pm_0 == DEFAULT_WPIDHY_PM_0


def test_wpidhy_default_power_is_brought_within_the_records_limits(tmp_path):
    """A record whose PMAX (0.6) lies below the default initial power: Pm_0 becomes PMAX, so
    the record reads (the power flow sets it after)."""
    path = tmp_path / "wpidhy.dyr"
    path.write_text("5 'WPIDHY' 1 0.01 -0.05 3.0 0.5 3.0 0.02 0.01 0.025 -0.025 1.0 0.2 3.25 "
                    "0.6 0.0 0.0 0.12 0.545 0.4 0.827 0.83 1.0 /\n")
    (record,) = read_dyr(path)
    assert record.parameter_sets[0].parameters.Pm_0 == 0.6


def _round_trip_records(tmp_path):
    """Every model the reader covers: plant.dyr (HYGOV, IEEEG3), IEEEG2, WEHGOV, HYGOV4,
    GPWSCC and G2WSCC (the same values), WSHYGP and WSHYDD records, PSID's PIDGOV and WPIDHY
    cases, WECC."""
    (tmp_path / "ieeeg2.dyr").write_text(IEEEG2_RECORD)
    (tmp_path / "wehgov.dyr").write_text(WEHGOV_RECORD)
    (tmp_path / "hygov4.dyr").write_text(HYGOV4_RECORD)
    (tmp_path / "gpwscc.dyr").write_text(GPWSCC_RECORD)
    (tmp_path / "g2wscc.dyr").write_text(GPWSCC_RECORD.replace("GPWSCC", "G2WSCC"))
    (tmp_path / "wshygp.dyr").write_text(WSHYGP_RECORD + WSHYDD_RECORD)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DyrWarning)
        return read_dyr(DYR) + read_dyr(tmp_path / "ieeeg2.dyr") + read_dyr(
            tmp_path / "wehgov.dyr") + read_dyr(tmp_path / "hygov4.dyr") + read_dyr(
            tmp_path / "gpwscc.dyr") + read_dyr(tmp_path / "g2wscc.dyr") + read_dyr(
            tmp_path / "wshygp.dyr") + [
            r for name in PIDGOV_CASES for r in read_dyr(PSID / name)] + read_dyr(
            WECC240 / "240busWECC_2018_PSS.dyr") + read_dyr(PSID / "ThreeBus_WPIDHY.dyr")


def test_records_round_trip_through_toml_and_dyr_exactly(tmp_path):
    from hydrofmu.exchange.dyr import RECORD_CONS, read_records, write_dyr, write_records

    records = _round_trip_records(tmp_path)
    assert {r.model for r in records} == set(RECORD_CONS)  # every supported model
    again = read_records(write_records(records, tmp_path / "records.toml"))
    assert again == records  # bus, machine, line, CONs bit for bit, the same parameter sets
    back = read_dyr(write_dyr(records, tmp_path / "records.dyr"))
    assert [(r.bus, r.model, r.machine, r.cons) for r in back] == [
        (r.bus, r.model, r.machine, r.cons) for r in records]
    assert [r.parameter_sets for r in back] == [r.parameter_sets for r in records]
    assert "102 'PIDGOV' '1' 1 0.05 " in (tmp_path / "records.dyr").read_text()  # ICON whole
    assert "\nM = 1\nRPERM = 0.05\n" in (tmp_path / "records.toml").read_text()


def test_dyr_command_builds_an_fmu_per_record_named_after_it(tmp_path, capsys):
    from hydrofmu.cli import main

    assert main(["dyr", str(DYR), "--dest", str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["record", "line", "model", "FMU"]
    assert out[1].split() == ["HYGOV", "101", "1", "3", "hygov", "HYGOV_101_1.fmu"]
    assert out[2].split()[:4] == ["IEEEG3", "102", "G2", "5"]
    assert out[3].split()[:3] == ["GENROU", "2", "skipped"]
    assert out[2].split()[4:] == ["ieeeg3", "IEEEG3_102_G2.fmu"]
    assert out[-1] == f"built 2 FMUs of 2 hydro records in {tmp_path}"
    assert sorted(p.name for p in tmp_path.glob("*.fmu")) == [
        "HYGOV_101_1.fmu", "IEEEG3_102_G2.fmu"]


def _generator_power(raw: Path, bus: int) -> float:
    """PG / MBASE of the generator at ``bus`` in a PSS/E v33 .raw file: its power flow power
    on the machine base (a lossless armature: Pm = Pe)."""
    lines = raw.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if "Begin Generator data" in line) + 1
    for line in lines[start:]:
        fields = [f.strip() for f in line.split(",")]
        if fields[0].startswith("0 /"):
            break
        if int(fields[0]) == bus:
            return float(fields[2]) / float(fields[8])
    raise ValueError(f"no generator at bus {bus}")


def test_a_real_case_record_builds_an_fmu_that_holds_the_cases_operating_point(tmp_path):
    """PSID's three-bus HYGOV case: the FMU built from its record by ``hydrofmu dyr``, at
    the generator's power flow power (PG / MBASE from the .raw), stays there for 60 s in
    fmpy. Tolerance 1e-12 pu: initialisation solves the steady state, so the derivatives are
    zero to rounding."""
    from fmpy import simulate_fmu

    from hydrofmu.cli import main

    assert main(["dyr", str(PSID / "ThreeBus_HYGOV.dyr"), "--dest", str(tmp_path)]) == 0
    power = _generator_power(PSID / "ThreeBusMulti.raw", 102)
    assert power == 1.0
    result = simulate_fmu(str(tmp_path / "HYGOV_102_1.fmu"), stop_time=60.0,
                          output_interval=0.1, start_values={"Pm_0": power},
                          output=["mech_power", "gate"])
    assert np.abs(result["mech_power"] - power).max() < 1e-12
    assert np.ptp(result["gate"]) < 1e-12


PSID_PIDGOV_X0 = (0.0, 0.95, 0.95, 0.0, 0.95, 0.95, 2.1)
"""PSID's initial PIDGOV states of both cases (``test58_x0_init_PowerFlag``/``_GateFlag`` in
its test/results/results_initial_conditions.jl), x_g1..x_g7: droop filter, PI integrator
(PSID's x_g2 times KI = 1), first lag, derivative, second lag, gate, water (3 Pm_0)"""


@pytest.mark.parametrize("name", PIDGOV_CASES)
def test_psid_pidgov_cases_build_fmus_that_hold_their_operating_point(tmp_path, name):
    """PSID's two PIDGOV cases: the FMU built from each record by ``hydrofmu dyr``, at the
    generator's power flow power (PG / MBASE = 70/100 from the case's .raw; with M = 0 the
    electrical power fed back is that too), starts in PSID's initial state and stays there for
    60 s in fmpy. Tolerance 1e-12 pu: initialisation solves the steady state in closed form,
    so the derivatives are zero to rounding."""
    from fmpy import simulate_fmu

    from hydrofmu.cli import main

    assert main(["dyr", str(PSID / name), "--dest", str(tmp_path)]) == 0
    power = _generator_power(PSID / "ThreeBusMulti_PIDGOV.raw", 102)
    assert power == 0.7
    states = ["droop_filter", "integral", "pi_lag", "derivative", "gate_demand",
              "gate_position", "water"]
    result = simulate_fmu(str(tmp_path / "PIDGOV_102_1.fmu"), stop_time=60.0,
                          output_interval=0.1, start_values={"Pm_0": power, "elec_power": power},
                          output=["mech_power", "gate", "limit_flag", *states])
    assert np.abs(result["mech_power"] - power).max() < 1e-12
    assert np.ptp(result["gate"]) < 1e-12 and not result["limit_flag"].any()
    for state, expected in zip(states, PSID_PIDGOV_X0):
        assert np.abs(result[state] - expected).max() < 1e-12, state


def test_psids_wpidhy_case_builds_an_fmu_that_holds_the_cases_operating_point(tmp_path):
    """PSID's three-bus WPIDHY case: ``hydrofmu dyr`` builds its one hydro record's FMU; at the
    generator's power flow power (PG / MBASE = 0.7 from the .raw) as Pm_0 and as the electrical
    power fed back to its droop, it stays there for 60 s in fmpy. Tolerance 1e-12 pu:
    initialisation solves the steady state, so the derivatives are zero to rounding."""
    from fmpy import simulate_fmu

    from hydrofmu.cli import main

    assert main(["dyr", str(PSID / "ThreeBus_WPIDHY.dyr"), "--dest", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.glob("*.fmu")) == ["WPIDHY_102_1.fmu"]
    power = _generator_power(PSID / "ThreeBusMulti_WPIDHY.raw", 102)
    assert power == 0.7
    result = simulate_fmu(str(tmp_path / "WPIDHY_102_1.fmu"), stop_time=60.0,
                          output_interval=0.1,
                          start_values={"Pm_0": power, "elec_power": power},
                          output=["mech_power", "gate"])
    assert np.abs(result["mech_power"] - power).max() < 1e-12
    assert np.ptp(result["gate"]) < 1e-12
    assert result["gate"][0] == pytest.approx(0.741744186, abs=1e-9)  # PSID's initial x_g6


def test_a_malformed_record_exits_2_naming_file_and_line(tmp_path, capsys):
    from hydrofmu.cli import main

    path = tmp_path / "bad.dyr"
    path.write_text("1 'GENCLS' 1 0 0 /\n2 'HYGOV' 1 0.04 0.4 /\n")
    assert main(["dyr", str(path), "--dest", str(tmp_path / "fmus")]) == 2
    err = capsys.readouterr().err
    assert err == (f"hydrofmu: error: {path}:2: HYGOV record has 2 CONs; expected 12 (R, r, "
                   "Tr, Tf, Tg, VELM, GMAX, GMIN, TW, At, Dturb, qNL)\n")
    assert not (tmp_path / "fmus").exists()
