"""CGMES dynamics (DY) profiles: ``hydrofmu import`` builds the FMU of each GovHydro1 with its
attributes as HYGOV's CONs, reports the other hydro classes and disabled governors, reads
CGMES 2.4.15 and 3.0 and a .zip with the equipment profile; .dyr -> .xml -> .dyr and .xml ->
.xml are exact; every reader error is one line naming the file and the governor (exit 2)."""
from __future__ import annotations

import zipfile

import pytest
from fmpy import read_model_description

from hydrofmu.cli import main
from hydrofmu.exchange.cgmes import GOVHYDRO1_TO_HYGOV, read_dy
from hydrofmu.exchange.dyr import read_dyr_file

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
                             governor("GovHydroIEEE0", "_g2", {"k": 20.0, "mwbase": 100.0}),
                             cim=cim))
    code = main(["import", str(path), "--dest", str(tmp_path / "fmus")])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "enabled = false: read, not built" in out and "hydrofmu models IEEEG2" in out, out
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
    """plant.dyr's HYGOV record -> .xml -> .dyr: every CON to the last bit; .xml -> .xml the
    same text."""
    source = "tests/data/plant.dyr"
    first = tmp_path / "plant.xml"
    assert main(["import", source, "--write", str(first), "--mwbase", "150"]) == 2  # IEEEG3
    assert "CGMES writing covers HYGOV (GovHydro1) only" in capsys.readouterr().err
    hygov_only = tmp_path / "hygov.dyr"
    record, = [r for r in read_dyr_file(source).records if r.model == "HYGOV"]
    hygov_only.write_text(f"{record.bus} 'HYGOV' '{record.machine}' "
                          + " ".join(repr(v) for v in record.cons.values()) + " /\n")
    assert main(["import", str(hygov_only), "--write", str(first), "--mwbase", "150"]) == 0
    back = tmp_path / "back.dyr"
    assert main(["import", str(first), "--write", str(back)]) == 0
    again, = read_dyr_file(back).records
    assert (again.bus, again.machine) == (record.bus, record.machine)
    assert [v.hex() for v in again.cons.values()] == [v.hex() for v in record.cons.values()]
    second = tmp_path / "second.xml"
    assert main(["import", str(first), "--write", str(second)]) == 2  # needs the base
    assert main(["import", str(first), "--write", str(second), "--mwbase", "150"]) == 0
    assert second.read_text() == first.read_text()
    g, = read_dy(second).governors
    assert g.values["mwbase"] == 150.0


@pytest.mark.parametrize("text, expected", [
    ("<rdf:RDF", "not well-formed XML"),
    (document(governor("GovHydro1", "_g1", {k: v for k, v in HYDRO.items() if k != "tw"})),
     "_g1: missing GovHydro1.tw"),
    (document(governor("GovHydro1", "_g1", {**HYDRO, "tg": "fast"})),
     "_g1: GovHydro1.tg = 'fast': expected a finite number"),
    (document(governor("GovHydro1", "_g1", {**HYDRO, "hdam": 1.1})),
     "GovHydro1.hdam = 1.1: PSS/E's HYGOV"),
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


def test_a_pslf_file_says_it_is_not_read_yet(tmp_path, capsys):
    path = tmp_path / "case.dyd"
    path.write_text("hygov 1 \"B\" 13.8 \"1\" : mwcap=100 0.05 /\n")
    assert main(["import", str(path)]) == 2
    assert "PSLF .dyd files are not read yet" in capsys.readouterr().err
