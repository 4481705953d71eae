"""CGMES dynamics (DY) profiles: ``hydrofmu import`` builds the FMU of each GovHydro1 with its
attributes as HYGOV's CONs, reports the other hydro classes and disabled governors, reads
CGMES 2.4.15 and 3.0 and a .zip with the equipment profile; .dyr -> .xml -> .dyr and .xml ->
.xml are exact; every reader error is one line naming the file and the governor (exit 2)."""
from __future__ import annotations

import dataclasses
import zipfile

import pytest
from fmpy import read_model_description

from hydrofmu.cli import main
from hydrofmu.exchange.cgmes import (GOVHYDRO1_TO_HYGOV, GOVHYDRO4_TO_HYGOV4,
                                     GOVHYDROIEEE0_TO_IEEEG2, GOVHYDROPID2_TO_PIDGOV,
                                     GOVHYDROWEH_TO_WEHGOV, GOVHYDROWPID_TO_WPIDHY, read_dy)
from hydrofmu.exchange.dyr import (HYGOV4_CONS, WEHGOV_CONS, WPIDHY_CONS, DyrRecord, dyr_text,
                                   parameter_sets, read_dyr_file)
from hydrofmu.registry import REGISTRY

CIM3 = "http://iec.ch/TC57/CIM100#"
CIM16 = "http://iec.ch/TC57/2013/CIM-schema-cim16#"
RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"

HYDRO = {"at": 1.2, "dturb": 0.5, "gmax": 1.0, "gmin": 0.0, "hdam": 1.0, "mwbase": 250.0,
         "qnl": 0.08, "rperm": 0.04, "rtemp": 0.1 + 0.2, "tf": 0.05, "tg": 0.5, "tr": 5.0,
         "tw": 1.5, "velm": 0.2}
"""a GovHydro1's attributes; rtemp 0.30000000000000004, a value only its shortest repr holds"""


def governor(cls: str, ident: str, values: dict, enabled: str = "true", about: bool = True,
             machine: str = "_smd1") -> str:
    key = f'rdf:about="#{ident}"' if about else f'rdf:ID="{ident}"'
    lines = [f"  <cim:{cls} {key}>", f"    <cim:IdentifiedObject.name>{ident}"
             "</cim:IdentifiedObject.name>",
             f"    <cim:DynamicsFunctionBlock.enabled>{enabled}"
             "</cim:DynamicsFunctionBlock.enabled>",
             "    <cim:TurbineGovernorDynamics.SynchronousMachineDynamics "
             f'rdf:resource="#{machine}"/>']
    lines += [f"    <cim:{cls}.{k}>{v!r}</cim:{cls}.{k}>" for k, v in values.items()]
    return "\n".join(lines + [f"  </cim:{cls}>"])


def document(*elements: str, cim: str = CIM3) -> str:
    machine = ('  <cim:SynchronousMachineTimeConstantReactance rdf:about="#_smd1">\n'
               '    <cim:SynchronousMachineDynamics.SynchronousMachine rdf:resource="#_sm1"/>\n'
               "  </cim:SynchronousMachineTimeConstantReactance>")
    return (f'<?xml version="1.0" encoding="utf-8"?>\n<rdf:RDF xmlns:rdf="{RDF}" '
            f'xmlns:cim="{cim}">\n' + "\n".join([machine, *elements]) + "\n</rdf:RDF>\n")


EQUIPMENT = f"""<?xml version="1.0" encoding="utf-8"?>
<rdf:RDF xmlns:rdf="{RDF}" xmlns:cim="{CIM16}">
  <cim:SynchronousMachine rdf:ID="_sm1">
    <cim:IdentifiedObject.name>4131 1</cim:IdentifiedObject.name>
    <cim:RotatingMachine.ratedS>300</cim:RotatingMachine.ratedS>
  </cim:SynchronousMachine>
</rdf:RDF>
"""


@pytest.mark.parametrize("cim", [CIM3, CIM16])
def test_import_builds_each_govhydro1_with_its_attributes(tmp_path, capsys, cim):
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydro1", "_g1", HYDRO, about=cim == CIM3),
                             governor("GovHydro1", "_off", HYDRO, enabled="false"),
                             governor("GovHydroR", "_g2", {"kp": 1.0, "mwbase": 100.0}),
                             cim=cim))
    code = main(["import", str(path), "--dest", str(tmp_path / "fmus")])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "enabled = false: read, not built" in out, out
    assert "GovHydroR" in out and "hydrofmu does not model it" in out, out
    assert "built 1 FMU of 3 hydro governors" in out, out
    fmu, = (tmp_path / "fmus").glob("*.fmu")
    assert fmu.name == "HYGOV__sm1.fmu"
    starts = {v.name: v.start for v in read_model_description(str(fmu)).modelVariables}
    for attribute, con in GOVHYDRO1_TO_HYGOV.items():
        assert float(starts[con]) == HYDRO[attribute], con


def test_a_zip_with_the_equipment_profile_names_the_machine(tmp_path, capsys):
    path = tmp_path / "model.zip"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("model_DY.xml", document(governor("GovHydro1", "_g1", HYDRO)))
        archive.writestr("model_EQ.xml", EQUIPMENT)
    g, = read_dy(path).governors
    assert (g.machine, g.rated_s) == ("4131 1", 300.0)
    assert (g.record.bus, g.record.machine) == (4131, "1")
    assert main(["import", str(path), "--dest", str(tmp_path / "fmus")]) == 0
    assert "(on mwbase 250 MW, machine 300 MVA)" in capsys.readouterr().out
    assert (tmp_path / "fmus" / "HYGOV_4131_1.fmu").exists()


def test_dyr_to_cgmes_and_back_is_exact(tmp_path, capsys):
    """plant.dyr's HYGOV and IEEEG3 records (and its GENROU, not a governor) -> .xml -> .dyr:
    every CON to the last bit; .xml -> .xml the same text."""
    source = "tests/data/plant.dyr"
    records = read_dyr_file(source).records
    assert [r.model for r in records] == ["HYGOV", "IEEEG3"]
    first = tmp_path / "plant.xml"
    assert main(["import", source, "--write", str(first), "--mwbase", "150"]) == 0
    assert [g.cls for g in read_dy(first).governors] == ["GovHydro1", "GovHydroIEEE2"]
    back = tmp_path / "back.dyr"
    assert main(["import", str(first), "--write", str(back)]) == 0
    for record, again in zip(records, read_dyr_file(back).records, strict=True):
        assert (again.model, again.bus, again.machine) == (record.model, record.bus,
                                                           record.machine)
        assert [v.hex() for v in again.cons.values()] == [v.hex() for v in record.cons.values()]
    assert main(["import", str(back), "--write", str(tmp_path / "x.xml")]) == 2  # no base
    assert "give --mwbase" in capsys.readouterr().err
    second = tmp_path / "second.xml"  # a CGMES record carries its base: no --mwbase needed
    assert main(["import", str(first), "--write", str(second)]) == 0
    assert second.read_text() == first.read_text()
    assert {g.values["mwbase"] for g in read_dy(second).governors} == {150.0}


def _assert_listed_not_built(path, tmp_path, capsys, reason):
    """The governor of ``path`` is listed with ``reason``, and nothing is built."""
    assert main(["import", str(path), "--dest", str(tmp_path / "listed")]) == 0
    line, = (t for t in capsys.readouterr().out.splitlines() if "read, not built" in t)
    assert reason in line, line
    assert not list((tmp_path / "listed").glob("*.fmu"))


def test_a_governor_with_what_hydrofmu_does_not_model_is_listed_and_the_rest_built(tmp_path,
                                                                                    capsys):
    """hdam 1.1 (HYGOV has the head 1): the governor is listed with it, not built, and the
    file's other governor is."""
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydro1", "_g1", {**HYDRO, "hdam": 1.1}),
                             governor("GovHydro1", "_g2", HYDRO)))
    assert main(["import", str(path), "--dest", str(tmp_path / "fmus")]) == 0
    out = capsys.readouterr().out
    assert "read, not built: GovHydro1.hdam = 1.1: PSS/E's HYGOV" in out
    assert "built 1 FMU of 2 hydro governors" in out


def test_govhydroieee2_is_built_as_ieeeg3_and_what_it_cannot_hold_is_refused(tmp_path, capsys):
    ieee2 = {"tg": 0.5, "tp": 0.04, "uo": 0.1, "uc": 0.1, "pmax": 1.0, "pmin": 0.0,
             "rperm": 0.05, "rtemp": 0.4, "tr": 8.0, "tw": 2.0, "kturb": 1.0, "aturb": -1.0,
             "bturb": 0.5, "mwbase": 60.0, **{f"{k}{i}": 0.0 for i in range(1, 7)
                                             for k in ("gv", "pgv")}}
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydroIEEE2", "_e", ieee2)))
    g, = read_dy(path).governors
    assert g.record.cons == {"TG": 0.5, "TP": 0.04, "UO": 0.1, "UC": -0.1, "PMAX": 1.0,
                             "PMIN": 0.0, "SIGMA": 0.05, "DELTA": 0.4, "TR": 8.0, "TW": 2.0,
                             "A11": 0.5, "A13": 1.0, "A21": 1.5, "A23": 1.0}
    path.write_text(document(governor("GovHydroIEEE2", "_e", {**ieee2, "gv3": 0.5})))
    _assert_listed_not_built(path, tmp_path, capsys, "GovHydroIEEE2.gv3 = 0.5: PSS/E's IEEEG3")
    for change, expected in (
            ({"A13": 2.0, "A21": 0.75}, "A13 = 2.0: CGMES's GovHydroIEEE2"),
            ({"A21": 0.1, "A23": 0.7}, "A21 = 0.1: CGMES's GovHydroIEEE2's Aturb")):
        cons = {**g.record.cons, **change}
        record = DyrRecord(5, "IEEEG3", "1", 0, parameter_sets("test", "IEEEG3", cons), cons)
        (tmp_path / "e.dyr").write_text(dyr_text([record]))
        assert main(["import", str(tmp_path / "e.dyr"), "--write", str(tmp_path / "e.xml"),
                     "--mwbase", "60"]) == 2
        assert expected in capsys.readouterr().err


def test_govhydro2_is_govhydroieee2_with_dead_bands_built_as_ieeeg3_when_they_are_0(
        tmp_path, capsys):
    """GovHydro2 (PSLF ieeeg3's parameters: GovHydroIEEE2's and db1, eps, db2) gives the
    IEEEG3 record GovHydroIEEE2 gives; a dead band IEEEG3 lacks is refused, naming it."""
    ieee2 = {"tg": 0.5, "tp": 0.04, "uo": 0.1, "uc": -0.1, "pmax": 1.0, "pmin": 0.0,
             "rperm": 0.05, "rtemp": 0.4, "tr": 8.0, "tw": 2.0, "kturb": 1.0, "aturb": -1.0,
             "bturb": 0.5, "mwbase": 60.0}
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydroIEEE2", "_e", ieee2)))
    expected = read_dy(path).governors[0].record
    path.write_text(document(governor("GovHydro2", "_e",
                                      {**ieee2, "db1": 0.0, "eps": 0.0, "db2": 0.0})))
    g, = read_dy(path).governors
    assert (g.record.model, g.record.cons, g.record.mwbase) == ("IEEEG3", expected.cons, 60.0)
    path.write_text(document(governor("GovHydro2", "_e", {**ieee2, "db1": 0.02})))
    _assert_listed_not_built(path, tmp_path, capsys, "GovHydro2.db1 = 0.02: PSS/E's IEEEG3, "
                             "which hydrofmu builds, has no dead bands")


def test_govhydropid_is_built_as_gpwscc_its_input_signal_what_tt_says(tmp_path, capsys):
    """GovHydroPID (the WECC GP governor, PSLF's gpwscc) attribute for parameter, mwbase as
    Trate, velcl given as a positive magnitude (the standard's typical values) read as the
    signed lower limit; inputSignal must be true exactly when tt > 0."""
    pid = {"mwbase": 60.0, "pmax": 1.0, "pmin": 0.0, "r": 0.05, "td": 0.03, "tf": 0.1,
           "tp": 0.35, "velop": 0.09, "velcl": 0.14, "kp": 0.1, "kd": 1.11, "ki": 0.36,
           "kg": 2.5, "tturb": 0.8, "aturb": -1.0, "bturb": 0.5, "tt": 0.02, "db1": 0.0,
           "eps": 0.0, "db2": 0.0, **{f"{k}{i}": 0.0 for i in range(1, 7) for k in ("gv", "pgv")}}
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydroPID", "_p", {**pid, "inputSignal": "true"})
                             .replace("'true'", "true")))
    g, = read_dy(path).governors
    assert g.record.model == "GPWSCC" and g.record.mwbase is None
    assert (g.record.cons["Trate"], g.record.cons["Velclose"], g.record.cons["Tt"]) == \
        (60.0, -0.14, 0.02)
    assert g.record.parameter_sets[0].model == "gpwscc"
    path.write_text(document(governor("GovHydroPID", "_p", {**pid, "inputSignal": "false"})
                             .replace("'false'", "false")))
    assert main(["import", str(path)]) == 2
    assert "GovHydroPID.inputSignal = false with tt = 0.02" in capsys.readouterr().err


def test_govhydrodd_is_built_as_g2wscc_its_gmax_and_gmin_0(tmp_path, capsys):
    """GovHydroDD (the WECC G2 governor, PSLF's g2wscc) as GovHydroPID with k1, k2; gmax and
    gmin, which neither PSS/E's WSHYDD nor PSLF's g2wscc has, must be 0."""
    dd = {"mwbase": 62.0, "pmax": 1.0, "pmin": 0.0, "r": 0.05, "td": 0.1, "tf": 0.1,
          "tp": 0.2, "velop": 0.07, "velcl": -0.07, "k1": 6.0, "k2": 0.4, "ki": 0.25,
          "kg": 1.0, "tturb": 0.35, "aturb": -1.0, "bturb": 0.5, "tt": 1.0, "db1": 0.02,
          "eps": 0.0, "db2": 0.0, "gmax": 0.0, "gmin": 0.0,
          **{f"{k}{i}": 0.0 for i in range(1, 7) for k in ("gv", "pgv")}}
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydroDD", "_d", dd)))
    g, = read_dy(path).governors
    assert (g.record.model, g.record.cons["K1"], g.record.cons["K2"], g.record.cons["Trate"]) \
        == ("G2WSCC", 6.0, 0.4, 62.0)
    path.write_text(document(governor("GovHydroDD", "_d", {**dd, "gmax": 1.05})))
    _assert_listed_not_built(path, tmp_path, capsys,
                             "GovHydroDD.gmax = 1.05: PSS/E's WSHYDD and PSLF's g2wscc")


@pytest.mark.parametrize("text, expected", [
    ("<rdf:RDF", "not well-formed XML"),
    (document(governor("GovHydro1", "_g1", {k: v for k, v in HYDRO.items() if k != "tw"})),
     "_g1: missing GovHydro1.tw"),
    (document(governor("GovHydro1", "_g1", {**HYDRO, "tg": "fast"})),
     "_g1: GovHydro1.tg = 'fast': expected a finite number"),
    (document(governor("GovHydro1", "_g1", {**HYDRO, "tw": -1.0})),
     "_g1: HYGOV parameter TW = -1.0 s is out of range"),
    (document(), "no hydro turbine-governor"),
    (document(governor("GovHydro1", "_g1", HYDRO, enabled="maybe")), "enabled = 'maybe'"),
])
def test_reader_errors_are_one_line_naming_file_and_governor(tmp_path, capsys, text, expected):
    path = tmp_path / "dy.xml"
    path.write_text(text.replace("'fast'", "fast") if "'fast'" in text else text)
    code = main(["import", str(path), "--dest", str(tmp_path / "fmus")])
    err = capsys.readouterr().err
    assert code == 2 and expected in err and str(path) in err, err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "fmus").exists(), err


PID2 = {"feedbackSignal": "true", "rperm": 0.05, "treg": 0.01, "kp": 5.0, "ki": 1.0, "kd": 0.0,
        "ta": 0.2, "tb": 0.2, "d": 0.0, "g0": 0.0, "g1": 0.3, "p1": 0.28, "g2": 0.7,
        "p2": 0.72, "p3": 1.0, "gmax": 1.0, "gmin": 0.0, "atw": 1.0, "tw": 1.2, "velmax": 0.2,
        "velmin": 0.15, "mwbase": 120.0}
"""a GovHydroPID2 with the gate fed back and its closing rate written as a magnitude"""


def hygov4_cons() -> dict:
    defaults = REGISTRY["hygov4"].model.Parameters()
    return {c: float(getattr(defaults, c)) for c in HYGOV4_CONS}


def test_govhydropid2_and_govhydro4_are_built_as_pidgov_and_hygov4(tmp_path, capsys):
    hydro4 = {a: hygov4_cons()[c] for a, c in GOVHYDRO4_TO_HYGOV4.items()}
    hydro4["qn1"] = hydro4.pop("qnl")  # CGMES 2.4.15's spelling
    hydro4["uc"] = abs(hydro4["uc"])  # a magnitude, as the standard's typical value
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydroPID2", "_p", PID2).replace("'true'", "true"),
                             governor("GovHydro4", "_h4", hydro4), cim=CIM16))
    pid2, gov4 = read_dy(path).governors
    assert pid2.record.cons["M"] == 1 and type(pid2.record.cons["M"]) is int
    assert pid2.record.cons["VELMIN"] == -0.15  # the signed lower limit PSS/E has
    for attribute, con in GOVHYDROPID2_TO_PIDGOV.items():
        if attribute not in ("feedbackSignal", "velmin"):
            assert pid2.record.cons[con] == PID2[attribute], con
    assert gov4.record.cons == hygov4_cons()  # Uc signed again, Qnl from qn1, Hdam1 0
    assert main(["import", str(path), "--dest", str(tmp_path / "fmus")]) == 0
    assert "built 2 FMUs of 2 hydro governors" in capsys.readouterr().out
    assert {f.name for f in (tmp_path / "fmus").glob("*.fmu")} == {"PIDGOV__sm1.fmu",
                                                                   "HYGOV4__sm1.fmu"}


def test_pidgov_and_hygov4_records_round_trip_through_cgmes(tmp_path):
    source = tmp_path / "units.dyr"
    pidgov, = read_dyr_file("tests/data/psid/ThreeBus_PIDGOV_GateFlag.dyr").records
    cons = hygov4_cons()
    hygov4 = DyrRecord(103, "HYGOV4", "H4", 0, parameter_sets("test", "HYGOV4", cons), cons)
    source.write_text(dyr_text([pidgov, hygov4]))
    xml, back = tmp_path / "units.xml", tmp_path / "back.dyr"
    assert main(["import", str(source), "--write", str(xml), "--mwbase", "100"]) == 0
    assert main(["import", str(xml), "--write", str(back)]) == 0
    for before, after in zip((pidgov, hygov4), read_dyr_file(back).records):
        assert (after.model, after.bus, after.machine) == (before.model, before.bus,
                                                           before.machine)
        assert {k: float(v).hex() for k, v in after.cons.items()} == {
            k: float(v).hex() for k, v in before.cons.items()}
        assert type(after.cons.get("M", 0.0)) is type(before.cons.get("M", 0.0))


@pytest.mark.parametrize("change, expected", [({"Hdam1": 1.05}, "Hdam1 = 1.05: CGMES"),
                                              ({"Trate": 0.0}, "Trate = 0 (the machine's")])
def test_a_hygov4_value_cgmes_cannot_hold_is_refused(tmp_path, capsys, change, expected):
    cons = {**hygov4_cons(), **change}
    record = DyrRecord(103, "HYGOV4", "H4", 0, parameter_sets("test", "HYGOV4", cons), cons)
    source = tmp_path / "unit.dyr"
    source.write_text(dyr_text([record]))
    assert main(["import", str(source), "--write", str(tmp_path / "unit.xml")]) == 2
    err = capsys.readouterr().err
    assert expected in err and "HYGOV4 record of machine 103 H4" in err, err
    assert not (tmp_path / "unit.xml").exists()


def test_govhydroieee0_is_built_as_ieeeg2_and_round_trips(tmp_path):
    """Read as IEEEG2, given a bus number (the DY file alone has none), written and read
    back: every CON as read."""
    ieee0 = {"k": 20.0, "t1": 0.25, "t2": 2.0, "t3": 0.1, "pmax": 1.0, "pmin": 0.0, "t4": 1.2,
             "mwbase": 80.0}
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydroIEEE0", "_i", ieee0)))
    g, = read_dy(path).governors
    assert g.record.model == "IEEEG2"
    assert g.record.cons == {c: ieee0[a] for a, c in GOVHYDROIEEE0_TO_IEEEG2.items()}
    back, again = tmp_path / "back.dyr", tmp_path / "again.xml"
    g = dataclasses.replace(g, record=dataclasses.replace(g.record, bus=7))
    (tmp_path / "rec.dyr").write_text(dyr_text([g.record]))
    assert main(["import", str(tmp_path / "rec.dyr"), "--write", str(again), "--mwbase",
                 "80"]) == 0
    assert main(["import", str(again), "--write", str(back)]) == 0
    after, = read_dyr_file(back).records
    assert after.cons == g.record.cons and (after.bus, after.machine) == (7, g.record.machine)


def wehgov_cons() -> dict:
    defaults = REGISTRY["wehgov"].model.Parameters()
    return {c: (int(getattr(defaults, c)) if c == "M" else float(getattr(defaults, c)))
            for c in WEHGOV_CONS}


def test_govhydroweh_is_built_as_wehgov_by_name_and_round_trips(tmp_path):
    """The tables by name (no order to guess), the closing rate as a magnitude read signed;
    WEHGOV -> .xml -> .dyr exact, M a whole number again."""
    cons = wehgov_cons()
    weh = {a: cons[c] for a, c in GOVHYDROWEH_TO_WEHGOV.items()}
    weh["feedbackSignal"] = "true" if cons["M"] else "false"
    weh["gtmxcl"] = abs(cons["GTMXCL"])
    weh["mwbase"] = 90.0
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydroWEH", "_w", weh).replace("'true'", "true")
                             .replace("'false'", "false")))
    g, = read_dy(path).governors
    assert g.record.cons == cons and type(g.record.cons["M"]) is int
    record = dataclasses.replace(g.record, bus=9)
    (tmp_path / "w.dyr").write_text(dyr_text([record]))
    xml, back = tmp_path / "w.xml", tmp_path / "back.dyr"
    assert main(["import", str(tmp_path / "w.dyr"), "--write", str(xml), "--mwbase", "90"]) == 0
    assert main(["import", str(xml), "--write", str(back)]) == 0
    after, = read_dyr_file(back).records
    assert after.cons == cons and type(after.cons["M"]) is int


def test_writing_says_which_governors_it_leaves_out(tmp_path, capsys):
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydro1", "_g1", HYDRO),
                             governor("GovHydro1", "_off", HYDRO, enabled="false"),
                             governor("GovHydroR", "_g2", {"kp": 1.0})))
    out = tmp_path / "out.xml"
    assert main(["import", str(path), "--write", str(out), "--mwbase", "250"]) == 0
    assert "left out 2 governors hydrofmu does not build" in capsys.readouterr().err
    assert [g.cls for g in read_dy(out).governors] == ["GovHydro1"]


WPID = {"treg": 0.01, "reg": -0.05, "kp": 3.04, "ki": 0.28, "kd": 0.1 + 0.2, "ta": 0.02,
        "tb": 0.5, "velmax": 0.1, "velmin": 0.1, "gatmax": 0.95, "gatmin": 0.0, "tw": 1.5,
        "pmax": 1.1, "pmin": 0.0, "d": 0.5, "gv1": 0.3, "pgv1": 0.25, "gv2": 0.6, "pgv2": 0.62,
        "gv3": 1.0, "pgv3": 1.05, "mwbase": 120.0}
"""a GovHydroWPID's attributes (velmin the closing rate's magnitude, as CGMES's text has it;
kd 0.30000000000000004, a value only its shortest repr holds)"""


def test_govhydrowpid_is_built_as_wpidhy_its_curve_from_zero(tmp_path, capsys):
    """GovHydroWPID read as WPIDHY: gv1, pgv1, gv2, pgv2, pgv3 are G1, P1, G2, P2, P3, G0 is 0
    (the curve from (0, 0)), velmin the closing rate read signed; the FMU has them. A gv3
    other than 1 is listed with its value and the file's other governors built."""
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydroWPID", "_w", WPID),
                             governor("GovHydroWPID", "_w2", {**WPID, "gv3": 0.95}),
                             governor("GovHydro1", "_g1", HYDRO)))
    wpid, short, hygov = read_dy(path).governors
    expected = {c: WPID[a] for a, c in GOVHYDROWPID_TO_WPIDHY.items()}
    expected.update(G0=0.0, VELMN=-0.1)
    assert wpid.record.model == "WPIDHY" and wpid.record.mwbase == 120.0
    assert wpid.record.cons == {c: expected[c] for c in WPIDHY_CONS}
    assert list(wpid.record.cons) == list(WPIDHY_CONS)
    assert short.record is None and "gv3 = 0.95" in short.reason, short.reason
    assert hygov.record is not None
    assert main(["import", str(path), "--dest", str(tmp_path / "fmus")]) == 0
    out = capsys.readouterr().out
    assert "gv3 = 0.95" in out and "built 2 FMUs of 3 hydro governors" in out, out
    fmu = tmp_path / "fmus" / "WPIDHY__sm1.fmu"
    starts = {v.name: v.start for v in read_model_description(str(fmu)).modelVariables}
    for con, value in expected.items():
        assert float(starts[con]) == value, con


def test_wpidhy_round_trips_through_cgmes_and_a_g0_cgmes_cannot_hold_is_refused(tmp_path,
                                                                                   capsys):
    """.dyr -> .xml -> .dyr gives every CON to the bit (the power base with --mwbase, said
    again on writing the .dyr), and the .xml written again is the same text; a WPIDHY with
    G0 other than 0 is refused naming G0, and nothing is written."""
    path = tmp_path / "dy.xml"
    path.write_text(document(governor("GovHydroWPID", "_w", WPID)))
    record = dataclasses.replace(read_dy(path).governors[0].record, bus=7, machine="1")
    dyr, xml, back = tmp_path / "w.dyr", tmp_path / "w.xml", tmp_path / "back.dyr"
    dyr.write_text(dyr_text([record]))
    assert main(["import", str(dyr), "--write", str(xml), "--mwbase", "120"]) == 0
    assert main(["import", str(xml), "--write", str(back)]) == 0
    assert "MBASE must be 120" in capsys.readouterr().err
    after, = read_dyr_file(back).records
    assert (after.model, after.bus, after.machine) == ("WPIDHY", 7, "1")
    assert [v.hex() for v in after.cons.values()] == [v.hex() for v in record.cons.values()]
    again = tmp_path / "again.xml"
    assert main(["import", str(back), "--write", str(again), "--mwbase", "120"]) == 0
    assert again.read_text() == xml.read_text()
    cons = {**record.cons, "G0": 0.08}
    (tmp_path / "g0.dyr").write_text(dyr_text([DyrRecord(
        5, "WPIDHY", "1", 0, parameter_sets("test", "WPIDHY", cons), cons)]))
    assert main(["import", str(tmp_path / "g0.dyr"), "--write", str(tmp_path / "g0.xml"),
                 "--mwbase", "120"]) == 2
    err = capsys.readouterr().err
    assert "G0 = 0.08: CGMES's GovHydroWPID has no G0" in err and "WPIDHY record" in err, err
    assert not (tmp_path / "g0.xml").exists()
