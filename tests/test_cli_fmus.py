"""What `hydrofmu build` and `hydrofmu list --fmus` say about each FMU: FMI version, interfaces,
platforms, flavour, read from the FMU itself."""
from __future__ import annotations

import shutil

from hydrofmu.cli import main
from hydrofmu.fmu.toolchain import WINDOWS_COMPILER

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


def test_build_fmi3_goes_beside_the_fmi2_fmus_and_says_so(tmp_path, capsys, monkeypatch):
    """--fmi 3 builds into fmus/fmi3 by default (the FMI 2.0 FMUs in fmus/ stay what
    hydrofmu simulate runs); a pythonfmu FMU cannot be FMI 3.0, and says why."""
    monkeypatch.chdir(tmp_path)
    assert main(["build", "--fmi", "3", "governor_mechanical"]) == 0
    built = capsys.readouterr().out
    platforms = PLATFORMS.replace("linux64", "x86_64-linux").replace("win64", "x86_64-windows")
    assert (f"fmus/fmi3/HydroGovernorMechanical.fmu (FMI 3.0, CS+ME, {platforms}, native, "
            "sources)") in built
    assert not (tmp_path / "fmus" / "HydroGovernorMechanical.fmu").exists()
    assert main(["list", "--fmus", "fmus/fmi3"]) == 0
    row = next(r for r in capsys.readouterr().out.splitlines()
               if r.startswith("HydroGovernorMechanical.fmu"))
    assert row.split()[1:3] == ["3.0", "CS+ME"]
    assert main(["build", "--fmi", "3", "--backend", "python", "rotor_isolated"]) == 1
    assert "a pythonfmu FMU is FMI 2.0 only" in capsys.readouterr().err
