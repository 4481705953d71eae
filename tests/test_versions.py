"""FMUs from two builds of different hydrofmu code in one process run their own code."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import hydrofmu
from hydrofmu.master.cosim import CoSimulation


def test_two_builds_side_by_side_each_run_their_own_code(tmp_path, python_fmu_paths):
    """A copy of the package whose turbine reports 0.001 pu more power is built (as pythonfmu
    FMU, which runs the Python code) in another process; both turbines load in this one and
    each shows its own code's result."""
    source = Path(hydrofmu.__file__).parent
    copy = tmp_path / "src" / "hydrofmu"
    shutil.copytree(source, copy, ignore=shutil.ignore_patterns("__pycache__"))
    turbine = copy / "models" / "conduits" / "turbine.py"
    text = turbine.read_text()
    marker = "return (p.At * h * (runner - p.q_nl) - p.D * gate * (speed - 1.0), runner, h,"
    assert marker in text
    turbine.write_text(text.replace(marker, marker.replace("return (p.At", "return (0.001 + p.At")))
    (copy / "__init__.py").write_text((copy / "__init__.py").read_text().replace(
        '__version__ = "', '__version__ = "9.9.9+patched-'))
    env = {**os.environ, "PYTHONPATH": str(copy.parent)}
    subprocess.run([sys.executable, "-c", "from hydrofmu.backends.build import build_fmu; "
                    f"build_fmu('turbine_inelastic', {str(tmp_path / 'other')!r}, "
                    "backend='python')"],
                   check=True, env=env, cwd=tmp_path, timeout=300)
    other = tmp_path / "other" / "HydroTurbineInelastic.fmu"
    with CoSimulation({"ours": python_fmu_paths["turbine_inelastic"],
                       "theirs": other}) as simulation:
        result = simulation.run(1.0, 0.01)
    assert result["theirs.mech_power"][-1] == pytest.approx(result["ours.mech_power"][-1] + 0.001,
                                                            abs=1e-12)


@pytest.mark.parametrize("flavour", ["native", "python"])
def test_twenty_instances_of_several_kinds_keep_separate_states(flavour, request):
    """Twenty FMU instances in one master, each driven differently: each ends where the same
    FMU alone ends with the same input; with the native FMUs and with the pythonfmu ones."""
    fmu_paths = request.getfixturevalue("fmu_paths" if flavour == "native"
                                        else "python_fmu_paths")
    kinds = ["turbine_inelastic", "turbine_travelling_wave", "turbine_characteristics",
             "governor_mechanical", "turbine_surge_tank"]
    fmus = {f"{kind}_{i}": fmu_paths[kind] for i in range(4) for kind in kinds}
    first_input = {"turbine": "gate", "governor": "speed"}

    def signal(name):
        i = int(name.rsplit("_", 1)[1])
        base = 0.9 if name.startswith("turbine") else 1.0
        return lambda t, i=i, base=base: base * (1 - 0.01 * (i + 1)) if t >= 0.5 else base

    signals = {f"{name}.{first_input[name.split('_')[0]]}": signal(name) for name in fmus}
    with CoSimulation(fmus, connections=[]) as simulation:  # independent instances
        together = simulation.run(3.0, 0.01, signals=signals)
    for name, path in fmus.items():
        port = f"{name}.{first_input[name.split('_')[0]]}"
        with CoSimulation({name: path}) as alone:
            single = alone.run(3.0, 0.01, signals={port: signals[port]})
        for column in single.names[1:]:
            assert together[column][-1] == single[column][-1], column
