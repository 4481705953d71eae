"""PSLF .dyd files: ``hydrofmu import`` builds the FMU of each hygov, hygov4 and ieeeg3 record
of a public WECC-derived file with its values as PSS/E's CONs, lists the others with where
they stand; named and positional records read alike; every pair of .dyr, .dyd and CGMES .xml
round-trips exactly; every reader error is one line naming file and line (exit 2)."""
from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from hydrofmu.cli import main
from hydrofmu.exchange.cgmes import read_dy
from hydrofmu.exchange.dyd import read_dyd_file
from hydrofmu.exchange.dyr import (GPWSCC_CONS, HYGOV4_CONS, DyrRecord, dyr_text, parameter_sets,
                                   read_dyr_file, read_records)
from hydrofmu.exchange.wecc import psse_form

PSLF = Path(__file__).parent / "data" / "pslf" / "sixMachineGENERICmodels.dyd"
"""PSLTDSim's file of WECC records (MIT, see its README)"""


def test_a_wecc_file_builds_its_hygov_hygov4_ieeeg3_gpwscc_and_lists_the_others(tmp_path,
                                                                                  capsys):
    """The four records' values land on the CONs by PSLF's order, as transcribed here from
    the file's lines: hygov's twelve (the other 27 left out, 0: PSS/E's HYGOV), hygov4's mwcap
    and 38, ieeeg3's turbine Kturb 1, Aturb -1, Bturb 0.5 as A11 0.5, A13 1, A21 1.5, A23 1,
    gpwscc's 31 (no mwcap: Trate 0, the machine's base). The g2wscc record asks for CGMES's
    "default hydro curve" (Gv1 = -1), defined nowhere: listed with that, not built."""
    assert main(["import", str(PSLF), "--dest", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "built 4 FMUs of 4 hydro records" in out
    for model, stands in (("pidgov", "power limits (pmax, pmin)"),
                          ("hyg3", "GovHydro3"), ("hygovr", "GovHydroR"),
                          ("g2wscc gv1", "gv1 = -1.0: a negative Gv1 selects CGMES's \"default "
                                         "hydro curve\"")):
        line, = (t for t in out.splitlines() if t.startswith(model + " "))
        assert "skipped 1 record" in line and stands in line, line
    assert sorted(p.name for p in tmp_path.glob("*.fmu")) == [
        "GPWSCC_1_1.fmu", "HYGOV4_1_1.fmu", "HYGOV_1_1.fmu", "IEEEG3_1_1.fmu"]
    gpwscc, hygov, hygov4, ieeeg3 = read_dyd_file(PSLF).records
    assert gpwscc.cons == {"Trate": 0.0, "Pmax": 1.0, "Pmin": 0.0, "R": 0.05, "Td": 0.03,
                           "Tf": 0.01, "Tp": 0.1, "Velopen": 0.11, "Velclose": -0.15,
                           "Kp": 1.65, "Kd": 0.0, "Ki": 0.24, "Kg": 1.0, "Tturb": 1.29,
                           "Aturb": -1.0, "Bturb": 0.5, "Tt": 0.0, "db1": 0.0, "Eps": 0.0,
                           "db2": 0.0, "Gv1": 0.45, "Pgv1": 0.0, "Gv2": 0.55, "Pgv2": 0.3,
                           "Gv3": 0.65, "Pgv3": 0.62, "Gv4": 0.75, "Pgv4": 0.8, "Gv5": 0.85,
                           "Pgv5": 0.9, "Gv6": 0.95, "Pgv6": 0.97}
    assert (hygov.model, hygov.bus, hygov.machine, hygov.line) == ("HYGOV", 1, "1", 88)
    assert hygov.cons == {"R": 0.05, "r": 0.5, "Tr": 7.0, "Tf": 0.05, "Tg": 0.2, "VELM": 0.07,
                          "GMAX": 1.0, "GMIN": 0.0, "TW": 2.0, "At": 1.1, "Dturb": 0.5,
                          "qNL": 0.1}
    assert hygov.mwbase is None and hygov.bus_name == "1" and hygov.base_kv == 22.0
    assert hygov4.mwbase is None and hygov4.cons["Trate"] == 4.6
    assert [hygov4.cons[c] for c in ("Tg", "Tp", "Uo", "Uc", "Rtemp", "Tw", "Gv0", "Pgv5",
                                     "Hdam1", "Tblade")] == \
        [0.2, 0.5, 0.029, -0.029, 0.4, 5.93, 0.23, 0.95, 1.0, 0.0]
    assert hygov4.parameter_sets[0].parameters.MBASE == 4.6  # Trate until the power flow
    assert ieeeg3.mwbase == 30.0
    assert ieeeg3.cons == {"TG": 0.1, "TP": 0.2, "UO": 0.083, "UC": -0.083, "PMAX": 1.33,
                           "PMIN": 0.0, "SIGMA": 0.05, "DELTA": 0.71, "TR": 8.0, "TW": 1.6,
                           "A11": 0.5, "A13": 1.0, "A21": 1.5, "A23": 1.0}


def test_the_fmus_of_a_dyd_file_hold_their_initial_power_in_fmpy(tmp_path):
    """Each FMU built from the file, run by fmpy for 20 s at rated speed, stays at its initial
    power (1e-12 pu: initialisation solves the steady state)."""
    from fmpy import simulate_fmu

    assert main(["import", str(PSLF), "--dest", str(tmp_path)]) == 0
    for fmu in sorted(tmp_path.glob("*.fmu")):
        result = simulate_fmu(str(fmu), stop_time=20.0, output_interval=0.1,
                              output=["mech_power"])
        assert np.ptp(result["mech_power"]) < 1e-12, fmu.name
        assert result["mech_power"][0] > 0.1, fmu.name


HYGOV4_NAMED = ('hygov4 7 "SEVEN" 13.8 "G1" : #9 mwcap=4.6 "TG" 0.2 "tp" 0.5 "uo" 0.029 '
                '"uc" -0.029 "pmax" 1.0 "pmin" 0.0 "rperm" 0.05 "Rtemp" 0.4 "tr" 12.0 '
                '"tw" 5.93 "at" 1.0 "dturb" 1.0 "hdam" 1.0 "qnl" 0.0 "gv0" 0.23 "pgv0" 0.0 '
                '"gv1" 0.4 "pgv1" 0.27 "gv2" 0.6 "pgv2" 0.61 "gv3" 0.7 "pgv3" 0.76 "gv4" 0.8 '
                '"pgv4" 0.87 "gv5" 0.9 "pgv5" 0.95\n')


def test_named_positional_continued_and_short_records_read_alike(tmp_path):
    """The same hygov4 by name (any case, left-out values 0), by position on three lines
    (with and without PSLF's '/'), amid comments and section lines; 'end' ends the file."""
    positional = ("# a comment\nmodels\n"
                  'hygov4 7 "SEVEN" 13.8 "G1" : #9 mwcap=4.6 0.2 0.5 0.029 -0.029 1.0 0.0 /\n'
                  "  0.05 0.4 12.0 5.93 1.0 1.0 1.0 0.0 0.0 0.0 0.0\n"
                  "  0.23 0.0 0.4 0.27 0.6 0.61 0.7 0.76 0.8 0.87 0.9 0.95 /\n"
                  "end\nnot a record at all\n")
    (tmp_path / "named.dyd").write_text(HYGOV4_NAMED)
    (tmp_path / "positional.dyd").write_text(positional)
    named, = read_dyd_file(tmp_path / "named.dyd").records
    by_position, = read_dyd_file(tmp_path / "positional.dyd").records
    assert named.cons == by_position.cons
    assert named.cons["Rtemp"] == 0.4 and named.cons["Tblade"] == 0.0
    assert (named.bus, named.machine, named.bus_name, named.base_kv) == (7, "G1", "SEVEN", 13.8)


# ------------------------------------------------------------------ round trips
AWKWARD = 0.1 + 0.2
"""0.30000000000000004: a value only its shortest repr holds"""


def _records() -> list[DyrRecord]:
    """A HYGOV, a HYGOV4, an IEEEG3, a GPWSCC and a G2WSCC record with values that need every
    bit."""
    hygov = {"R": 0.04, "r": AWKWARD, "Tr": 5.0, "Tf": 0.05, "Tg": 0.5, "VELM": 0.2,
             "GMAX": 1.0, "GMIN": 0.0, "TW": 1.5, "At": 1.2, "Dturb": 0.5, "qNL": 0.08}
    hygov4 = {**dict.fromkeys(HYGOV4_CONS, 0.0), "Trate": 4.6, "Tg": 0.2, "Tp": 0.5,
              "Uo": 0.029, "Uc": -0.029, "Pmax": 1.0, "Rperm": 0.05, "Rtemp": AWKWARD,
              "Tr": 12.0, "Tw": 5.93, "At": 1.0,
              "Dturb": 1.0, "Hdam": 1.0, "Gv0": 0.23, "Gv1": 0.4, "Pgv1": 0.27, "Gv2": 0.6,
              "Pgv2": 0.61, "Gv3": 0.7, "Pgv3": 0.76, "Gv4": 0.8, "Pgv4": 0.87, "Gv5": 0.9,
              "Pgv5": 0.95}
    ieeeg3 = {"TG": 0.1, "TP": 0.2, "UO": 0.083, "UC": -0.083, "PMAX": 1.33, "PMIN": 0.0,
              "SIGMA": 0.05, "DELTA": AWKWARD, "TR": 8.0, "TW": 1.6, "A11": 0.5, "A13": 1.0,
              "A21": 1.5, "A23": 1.0}
    gpwscc = {**dict(zip(GPWSCC_CONS, [60.0, 1.0, 0.0, 0.05, 0.03, 0.01, 0.1, 0.11, -0.15,
                                       1.65, 0.2, 0.24, 1.0, 1.29, -1.0, 0.5, 0.4, 0.036, 0.0,
                                       1.5] + [0.0] * 12)),
              "Gv1": 0.45, "Gv2": 0.55, "Pgv2": AWKWARD, "Gv3": 0.65, "Pgv3": 0.62, "Gv4": 0.75,
              "Pgv4": 0.8, "Gv5": 0.85, "Pgv5": 0.9}
    g2wscc = {("K1" if k == "Kp" else "K2" if k == "Kd" else k): v for k, v in gpwscc.items()}
    g2wscc.update(K1=6.0, K2=AWKWARD, Ki=0.25)
    return [DyrRecord(bus, model, "G1", 0, parameter_sets("test", model, cons), cons)
            for bus, model, cons in ((101, "HYGOV", hygov), (102, "HYGOV4", hygov4),
                                     (103, "IEEEG3", ieeeg3), (104, "GPWSCC", gpwscc),
                                     (105, "G2WSCC", g2wscc))]


FORMATS = (".dyr", ".dyd", ".xml", ".toml")


def _read(path: Path) -> list[DyrRecord]:
    if path.suffix == ".xml":
        return [g.record for g in read_dy(path).governors]
    if path.suffix == ".toml":
        return read_records(path)
    return (read_dyd_file if path.suffix == ".dyd" else read_dyr_file)(path).records


@pytest.mark.parametrize("first, second", list(itertools.permutations(FORMATS, 2)))
def test_every_pair_of_formats_round_trips_exactly(tmp_path, first, second, capsys):
    """X -> Y -> X for every pair of .dyr, .dyd, CGMES .xml and hydrofmu's records .toml:
    every CON of HYGOV, HYGOV4, IEEEG3, GPWSCC and G2WSCC to the last bit (float.hex), bus and
    machine id alike; the WECC two in PSS/E's form (WSHYGP, WSHYDD: a .dyr holds them so, a
    .toml as read, and the PSLF form of a .dyd or CGMES record gives it back exactly). The
    power base travels with the record where both formats hold it
    (--mwbase gives it where X or Y is a .dyr), and X written again from Y's records is X's
    text (but a .toml's, which names the file and line it read)."""
    source = tmp_path / f"source{first}"
    (tmp_path / "records.dyr").write_text(dyr_text(_records()))
    assert main(["import", str(tmp_path / "records.dyr"), "--write", str(source),
                 "--mwbase", "250"]) == 0
    middle, back = tmp_path / f"middle{second}", tmp_path / f"back{first}"
    assert main(["import", str(source), "--write", str(middle), "--mwbase", "250"]) == 0
    assert main(["import", str(middle), "--write", str(back), "--mwbase", "250"]) == 0
    capsys.readouterr()
    for record, again in zip(_read(source), _read(back), strict=True):
        (model, cons, _), (model_again, cons_again, _) = psse_form(record), psse_form(again)
        assert (model_again, again.bus, again.machine) == (model, record.bus, record.machine)
        assert [v.hex() for v in cons_again.values()] == [v.hex() for v in cons.values()]
        assert again.mwbase == record.mwbase
        if first == ".dyd" and second == ".toml":  # PSLF's header, which only they hold
            assert (again.bus_name, again.base_kv) == (record.bus_name, record.base_kv)
    if ".toml" not in (first, second):
        assert back.read_text() == source.read_text()


def test_the_power_base_and_what_a_format_cannot_hold(tmp_path, capsys):
    """A .dyr record has no power base: to .dyd it is written without mwcap (the machine's
    base, as PSLF reads it), to .xml only with --mwbase; a base read from .dyd or .xml is
    kept, and said on writing a .dyr. A PIDGOV record is not written to .dyd (PSLF's pidgov
    is not PSS/E's), nor an IEEEG3 whose A13 is not 1."""
    dyr = tmp_path / "r.dyr"
    dyr.write_text(dyr_text(_records()))
    assert main(["import", str(dyr), "--write", str(tmp_path / "r.dyd")]) == 0
    text = (tmp_path / "r.dyd").read_text()
    assert "mwcap" not in text.split("\n")[0] and "mwcap=4.6" in text.split("\n")[1]
    assert [r.mwbase for r in read_dyd_file(tmp_path / "r.dyd").records] == [None] * 5
    assert main(["import", str(tmp_path / "r.dyd"), "--write", str(tmp_path / "r.xml")]) == 2
    assert "give --mwbase" in capsys.readouterr().err
    assert main(["import", str(tmp_path / "r.dyd"), "--write", str(tmp_path / "r.xml"),
                 "--mwbase", "-5"]) == 2
    assert "--mwbase -5: expected a number of MW above 0" in capsys.readouterr().err
    assert main(["import", str(PSLF), "--write", str(tmp_path / "w.dyr")]) == 0
    assert "MBASE must be 30 MW" in capsys.readouterr().err  # ieeeg3's mwcap
    pidgov = tmp_path / "p.dyr"
    pidgov.write_text("102 'PIDGOV' 1 1 0.05 1.0 0.55 0.02 0.0 0.1 2.0 0.0 0.06 0.54 0.5923 "
                      "0.77 0.789 0.882 1.0 0.0555 1.0 1.2 0.01 -0.01 /\n")
    assert main(["import", str(pidgov), "--write", str(tmp_path / "p.dyd")]) == 2
    assert "power limits" in capsys.readouterr().err
    cons = {**_records()[2].cons, "A13": 2.0, "A21": 0.75}
    (tmp_path / "a.dyr").write_text(dyr_text([DyrRecord(
        5, "IEEEG3", "1", 0, parameter_sets("test", "IEEEG3", cons), cons)]))
    assert main(["import", str(tmp_path / "a.dyr"), "--write", str(tmp_path / "a.dyd")]) == 2
    assert "A13 = 2.0: PSLF's ieeeg3 holds only the product" in capsys.readouterr().err
    assert not (tmp_path / "a.dyd").exists() and not (tmp_path / "p.dyd").exists()


def test_a_record_with_what_hydrofmu_does_not_model_is_listed_and_the_rest_built(tmp_path,
                                                                                  capsys):
    """hygov's dead band, ieeeg3's curve, hygov4's Kaplan blade and gpwscc's hysteresis Eps:
    each record is listed with the value that stops it; the hygov record beside them is
    built."""
    path = tmp_path / "mixed.dyd"
    path.write_text(
        'hygov 1 "A" 22 "1" : #9 .05 .5 7 .05 .2 .07 1 0 2 1.1 .5 .1 0 0 0 0.036\n'
        'ieeeg3 2 "B" 22 "1" : #9 0.1 0.2 0.083 -0.083 1.33 0 0.05 0.71 8 1.6 1 -1 0.5 0 0 0 0 '
        '0.2 0.3\n'
        + HYGOV4_NAMED.replace('"pgv5" 0.95', '"pgv5" 0.95 "bmax" 1.0')
        + 'gpwscc 8 "D" 22 "1" : #9 "eps" 0.01\n'
        'hygov 9 "E" 22 "1" : #9 .05 .5 7 .05 .2 .07 1 0 2 1.1 .5 .1\n')
    assert main(["import", str(path), "--dest", str(tmp_path / "fmus")]) == 0
    out = capsys.readouterr().out
    for key, reason in (("hygov db1", "db1 = 0.036: PSS/E's HYGOV, which hydrofmu builds, has "
                                      "no db1"),
                        ("ieeeg3 gv1", "gv1 = 0.2: PSS/E's IEEEG3"),
                        ("hygov4 bmax", "bmax = 1.0: the Kaplan blade"),
                        ("gpwscc eps", "eps = 0.01: the dead band's hysteresis")):
        line, = (t for t in out.splitlines() if t.startswith(key + " "))
        assert "read, not built" in line and reason in line, line
    assert [p.name for p in (tmp_path / "fmus").glob("*.fmu")] == ["HYGOV_9_1.fmu"]


@pytest.mark.parametrize("text, expected", [
    ('hygov 1 "A" 22 "1" : #9 .05 .5 7 .05 .2 .07 1 0 2 1.1 .5 fast\n',
     "qnl = 'fast' is not a number"),
    ('hygov 1 "A" 22 "1" : #9 ' + "0 " * 40 + "\n", "40 values; hygov has 39"),
    ('hygov4 1 "A" 22 "1" : #9 "tg" 0.2 "tq" 0.5\n', 'unknown parameter "tq"'),
    ('hygov4 1 "A" 22 "1" : #9 "tg" 0.2 0.5\n', "values both named and by position"),
    ('hygov4 1 "A" 22 "1" : #9 "tg" 0.2 "tg" 0.3\n', '"tg" given twice'),
    ('hygov4 1 "A" 22 "1" : #9 mva=100 0.2\n', "takes mwcap=MW, not mva="),
    ('hygov 1 "A 22 "1" : #9 0.05\n', "unbalanced quote"),
    ('hygov X "A" 22 "1" : #9 0.05\n', "bus number 'X' is not an integer"),
    ("0.05 0.5 7\n", "expected a record"),
    ('hygov 1 "A" 22 "1" : #9 .05 .5 7 .05 .2 .07 1 0 -2 1.1 .5 .1\n',
     "HYGOV parameter TW = -2.0 s is out of range"),
])
def test_reader_errors_are_one_line_naming_file_and_line(tmp_path, capsys, text, expected):
    path = tmp_path / "bad.dyd"
    path.write_text("# first line\n" + text)
    assert main(["import", str(path), "--dest", str(tmp_path / "fmus")]) == 2
    err = capsys.readouterr().err
    assert f"{path}:2" in err and expected in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "fmus").exists()


def test_a_missing_dyd_file_is_one_line(tmp_path, capsys):
    assert main(["import", str(tmp_path / "none.dyd")]) == 2
    assert "none.dyd: dyd file not found" in capsys.readouterr().err
