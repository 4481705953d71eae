"""The command line parses its arguments before it imports what a command needs: ``--help``
imports neither numpy nor fmpy nor a model; ``simulate --no-plot`` imports the models its
scenario names and neither matplotlib nor scipy. (What the modules cost is measured by
tools/bench_command.py, not here: the tests do not time things.)"""
from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ("numpy", "scipy", "matplotlib", "fmpy", "pythonfmu", "andes", "dask", "helics")


def imported_by(*arguments: str) -> set[str]:
    """The modules a fresh interpreter has imported after ``hydrofmu ARGUMENTS``."""
    script = ("import json, sys\nfrom hydrofmu.cli import main\ntry:\n"
              f"    main({list(arguments)!r})\nexcept SystemExit:\n    pass\n"
              "print(json.dumps(sorted(sys.modules)), file=sys.stderr)")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          check=True)
    return set(json.loads(done.stderr.strip().splitlines()[-1]))


def top_level(modules: set[str]) -> set[str]:
    return {m.split(".")[0] for m in modules}


def test_help_imports_nothing_heavy():
    for arguments in (["--help"], ["simulate", "--help"], ["--version"]):
        modules = imported_by(*arguments)
        assert not top_level(modules) & set(HEAVY), (arguments, top_level(modules) & set(HEAVY))
        assert not any(m.startswith("hydrofmu.models.") for m in modules), arguments


def test_simulate_without_a_plot_imports_its_models_and_no_plotting(fmu_dir, tmp_path):
    modules = imported_by("simulate", "load_increase", "--no-plot", "--fmu-dir",
                          str(fmu_dir), "--out", str(tmp_path))
    assert (tmp_path / "load_increase.csv").exists()
    assert not top_level(modules) & {"matplotlib", "scipy", "pythonfmu", "andes", "dask"}
    models = {m for m in modules if m.startswith("hydrofmu.models.") and m.count(".") == 3}
    # the scenario's three components (Fig. 13 governor, Fig. 2 turbine and the operating
    # point it starts from, the rotor), no other model
    assert models == {"hydrofmu.models.governors.mechanical", "hydrofmu.models.conduits.turbine",
                      "hydrofmu.models.conduits.operating_point",
                      "hydrofmu.models.machines.rotor"}, models


def test_a_plot_is_what_imports_matplotlib(fmu_dir, tmp_path):
    """The counter-check: the same command with its plot does import it."""
    modules = imported_by("simulate", "load_increase", "--fmu-dir", str(fmu_dir), "--out",
                          str(tmp_path))
    assert "matplotlib" in top_level(modules)
