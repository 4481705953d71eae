"""What `hydrofmu build` and `hydrofmu list --fmus` say about each FMU: FMI version, interfaces,
platforms, flavour, read from the FMU itself."""
from __future__ import annotations

import shutil

from hydrofmu.cli import main
from hydrofmu.native.build import WINDOWS_COMPILER

PLATFORMS = "linux64 win64" if shutil.which(WINDOWS_COMPILER) else "linux64"


def test_build_and_list_say_what_each_fmu_carries(tmp_path, capsys):
    assert main(["build", "governor_mechanical", "turbine_characteristics", "--dest",
                 str(tmp_path)]) == 0
    assert main(["build", "rotor_isolated", "--backend", "python", "--dest",
                 str(tmp_path)]) == 0
    built = capsys.readouterr().out
    assert f"HydroGovernorMechanical.fmu (FMI 2.0, CS+ME, {PLATFORMS}, native, sources)" in built
    assert f"HydroTurbineCharacteristics.fmu (FMI 2.0, CS, {PLATFORMS}, native, sources)" in built
    assert "RotorIsolatedLoad.fmu (FMI 2.0, CS, linux64, pythonfmu)" in built
    (tmp_path / "broken.fmu").write_text("not a zip")
    assert main(["list", "--fmus", str(tmp_path)]) == 0
    rows = capsys.readouterr().out.splitlines()
    assert rows[0].split() == ["FMU", "FMI", "interfaces", "platforms", "flavour"]
    row = next(r for r in rows if r.startswith("HydroGovernorMechanical.fmu"))
    assert row.split()[1:3] == ["2.0", "CS+ME"] and row.endswith("native, sources")
    assert any(r.startswith("broken.fmu") and "not a readable FMU" in r for r in rows)
    assert main(["list", "--fmus", str(tmp_path / "nowhere")]) == 2
