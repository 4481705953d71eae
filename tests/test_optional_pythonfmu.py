"""pythonfmu is optional (``pip install "hydrofmu[pythonfmu]"``): without it, everything but
``--backend python`` works, and that says in one line what to install.

Each test runs in a Python where ``import pythonfmu`` fails as it does where the package is not
installed (a finder first on ``sys.meta_path`` refuses it), so the test environment, which
has pythonfmu for the tests of that backend, checks the environment of ``pip install .``.
"""
from __future__ import annotations

import subprocess
import sys
import textwrap

WITHOUT_PYTHONFMU = """
import sys

class NoPythonfmu:
    \"\"\"pythonfmu as if it were not installed.\"\"\"
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == "pythonfmu":
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)

sys.meta_path.insert(0, NoPythonfmu())
try:
    import pythonfmu  # noqa: F401
except ModuleNotFoundError:
    pass
else:
    raise SystemExit("the finder did not hide pythonfmu")
"""


def _run_without_pythonfmu(script: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", WITHOUT_PYTHONFMU + textwrap.dedent(script)],
                          capture_output=True, text=True, cwd=cwd, timeout=600)


def test_every_module_but_the_pythonfmu_backend_imports_without_pythonfmu(tmp_path):
    result = _run_without_pythonfmu("""
        import importlib
        from pathlib import Path
        import hydrofmu
        root = Path(hydrofmu.__file__).parent
        optional = ("hydrofmu.backends.pythonfmu.build", "hydrofmu.backends.pythonfmu.adapter",
                    "hydrofmu.__main__")
        names = [".".join(["hydrofmu", *path.relative_to(root).with_suffix("").parts])
                 .removesuffix(".__init__") for path in sorted(root.rglob("*.py"))]
        names = [name for name in names if name not in optional]
        for name in names:
            importlib.import_module(name)
        assert "pythonfmu" not in sys.modules
        print(len(names), "modules")
    """, tmp_path)
    assert result.returncode == 0, result.stderr
    assert int(result.stdout.split()[0]) > 80


def test_build_simulate_and_sweep_run_without_pythonfmu(tmp_path):
    (tmp_path / "study.toml").write_text(textwrap.dedent("""
        name = "droop"
        scenario = "load_increase"
        figures = ["speed_dip", "phase_margin"]
        [grid]
        "governor.Rp" = [0.04, 0.05]
    """))
    result = _run_without_pythonfmu("""
        from hydrofmu.cli import main
        for command in (["build", "governor_mechanical", "turbine_inelastic", "rotor_isolated",
                         "--dest", "fmus"],
                        ["simulate", "load_increase", "--fmu-dir", "fmus", "--out", "out",
                         "--no-plot"],
                        ["sweep", "study.toml", "--serial", "--fmu-dir", "fmus", "--out", "out"]):
            code = main(command)
            assert code == 0, (command, code)
        assert "pythonfmu" not in sys.modules
    """, tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    assert (tmp_path / "out" / "load_increase.csv").exists()
    assert len((tmp_path / "out" / "droop.csv").read_text().splitlines()) == 3  # header, 2 runs


def test_the_python_backend_without_pythonfmu_is_one_line_naming_the_extra(tmp_path):
    result = _run_without_pythonfmu("""
        from hydrofmu.cli import main
        sys.exit(main(["build", "turbine_inelastic", "--backend", "python", "--dest", "fmus"]))
    """, tmp_path)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [
        'hydrofmu: error: the python backend needs pythonfmu, which is not installed: '
        'pip install "hydrofmu[pythonfmu]"']
    assert not (tmp_path / "fmus").exists() or not any((tmp_path / "fmus").iterdir())
