"""The pythonfmu FMUs (``hydrofmu build --backend python``) outside a Python process, and in
Python processes that cannot run them.

In a host without Python the FMU's binary starts the interpreter the FMU was built with
(``hydrofmu/backends/pythonfmu/python_start.c``); the hosts here run with an empty environment,
so nothing (LD_PRELOAD, PYTHONHOME, PYTHONPATH) helps them. The life-cycle host
(``tests/hosts/lifecycle_host.c``) frees and unloads FMUs in the orders real hosts use; each of
its scenarios crashed before the shim counted its instances and before Python was started
outside pythonfmu (which finalised it when the first FMU was unloaded).
"""
from __future__ import annotations

import glob
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from hydrofmu.fmu.toolchain import fmi_headers
from hydrofmu.backends.pythonfmu.python_runtime import minimum_python
from hydrofmu.master.run import co_simulate
from test_hosts import LOOP, _run_c_host

HERE = Path(__file__).parent
TURBINE, GOVERNOR = "turbine_inelastic", "governor_mechanical"


@pytest.fixture(scope="module")
def lifecycle_host(tmp_path_factory) -> Path:
    host = tmp_path_factory.mktemp("host") / "lifecycle"
    subprocess.run([shutil.which("cc") or "gcc", "-std=c99", "-O2", "-Wall", "-Wextra",
                    "-Werror", f"-I{fmi_headers()}", str(HERE / "hosts" / "lifecycle_host.c"),
                    "-o", str(host), "-ldl", "-lpthread"], check=True, capture_output=True)
    return host


def _unzip(path: Path, folder: Path) -> tuple[Path, str, str]:
    """Unzip an FMU; its folder, model identifier and GUID."""
    zipfile.ZipFile(path).extractall(folder)
    md = read_model_description(str(path))
    return folder, md.coSimulation.modelIdentifier, md.guid


def _variable(path: Path, name: str) -> int:
    md = read_model_description(str(path))
    return next(v.valueReference for v in md.modelVariables if v.name == name)


@pytest.fixture
def pair(python_fmu_paths, tmp_path) -> list[str]:
    """The life-cycle host's arguments after the scenario: FMU A the turbine, B the governor
    (one build), B's speed input set to 0.99 pu and its gate output printed."""
    governor = python_fmu_paths[GOVERNOR]
    arguments = []
    for key in (TURBINE, GOVERNOR):
        arguments += map(str, _unzip(python_fmu_paths[key], tmp_path / key))
    return arguments + [str(_variable(governor, "speed")), "0.99",
                        str(_variable(governor, "gate"))]


def _run(host: Path, scenario: str, arguments: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run([str(host), scenario, *arguments], env={}, capture_output=True,
                          text=True, timeout=300)


def test_the_closed_loop_of_pythonfmu_fmus_runs_in_a_plain_c_host(c_hosts, python_fmu_paths,
                                                                  tmp_path):
    """Governor, turbine and rotor as pythonfmu FMUs in the C master with an empty
    environment: hydrofmu's master's run of the same FMUs, to 1e-12 (the same Python code
    makes the same calls; in practice bit for bit)."""
    folder = python_fmu_paths[TURBINE].parent
    data, columns = _run_c_host(c_hosts[2], folder, tmp_path)
    ours = co_simulate(LOOP, folder)
    for i, column in enumerate(columns):
        np.testing.assert_allclose(data[:, 1 + i], ours[column], rtol=1e-12, atol=1e-12,
                                   err_msg=column)


def _b_output(run: subprocess.CompletedProcess) -> float:
    assert run.returncode == 0, run.stderr[-3000:]
    return float(next(line.split()[1] for line in run.stdout.splitlines()
                      if line.startswith("B_OUTPUT")))


def test_unloading_one_fmu_leaves_python_running_for_another_of_the_same_build(lifecycle_host,
                                                                               pair):
    """A freed and unloaded after 0.1 s, B steps on to 1 s: B's gate equals the run in which
    A stays (before: B's next fmi2DoStep segfaulted, Python having been finalised)."""
    assert _b_output(_run(lifecycle_host, "unload", pair)) == \
        _b_output(_run(lifecycle_host, "both", pair))


def test_a_host_that_frees_its_instances_from_its_exit_handler_exits_cleanly(lifecycle_host,
                                                                            pair):
    """The host's exit handler, registered before the FMUs were loaded, runs after theirs
    and frees both instances (before: exit status 139)."""
    run = _run(lifecycle_host, "atexit", pair)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "freed at exit" in run.stderr


@pytest.mark.parametrize("attempt", range(3))
def test_four_threads_instantiating_two_fmus_at_once_do_not_race(lifecycle_host, pair,
                                                                 attempt):
    """Two threads on A and two on B start together, in a fresh process each time, so the
    first instantiation (Python's start, pythonfmu's load) is raced every time (before:
    "double free or corruption")."""
    run = _run(lifecycle_host, "threads", pair)
    assert run.returncode == 0, run.stderr[-3000:]


def _instantiate_in_c_host(lifecycle_host, pair) -> str:
    """What the C host logs when A cannot be instantiated."""
    run = _run(lifecycle_host, "both", pair)
    assert run.returncode == 1 and "fmi2Instantiate of" in run.stderr, run.stderr[-3000:]
    return run.stderr


def _edit_requirements(pair: list[str], key: str, value: str) -> None:
    path = Path(pair[0]) / "resources" / "python.txt"
    lines = [f"{key} {value}" if line.startswith(f"{key} ") else line
             for line in path.read_text().splitlines()]
    path.write_text("\n".join(lines) + "\n")


def test_a_missing_python_library_is_named_in_the_instantiation_error(lifecycle_host, pair):
    _edit_requirements(pair, "library", "/nonexistent/libpython3.11.so.1.0")
    log = _instantiate_in_c_host(lifecycle_host, pair)
    assert "(logStatusError)" in log and "/nonexistent/libpython3.11.so.1.0" in log
    assert "cannot load its library" in log


def test_a_missing_interpreter_is_named_in_the_instantiation_error(lifecycle_host, pair):
    _edit_requirements(pair, "executable", "/nonexistent/bin/python")
    log = _instantiate_in_c_host(lifecycle_host, pair)
    assert "/nonexistent/bin/python" in log and "not there" in log


def _ctypes_host(python: str, unzipped: tuple[Path, str, str]) -> str:
    run = subprocess.run([python, str(HERE / "ctypes_host.py"), *map(str, unzipped)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    return run.stdout


def test_a_python_host_without_numpy_is_told_what_to_install(python_fmu_paths, tmp_path):
    """A Python host of a supported version whose environment lacks numpy (a fresh virtual
    environment of this interpreter): fmi2Instantiate fails with a logged error naming the
    interpreter, the module and what to install (before: pythonfmu's fatal
    ModuleNotFoundError)."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(tmp_path / "bare")],
                   check=True)
    out = _ctypes_host(str(tmp_path / "bare" / "bin" / "python"),
                       _unzip(python_fmu_paths[TURBINE], tmp_path / "fmu"))
    assert "FAILED fmi2Instantiate" in out
    assert "LOG 3 logStatusError" in out and "cannot import numpy" in out
    assert str(tmp_path / "bare" / "bin" / "python") in out and "pip install numpy scipy" in out


def _older_python() -> str | None:
    """A Python on this machine older than the FMUs' minimum (on the path, or installed by
    pyenv), if there is one."""
    major, minor = map(int, minimum_python().split("."))
    pyenv = os.environ.get("PYENV_ROOT", os.path.expanduser("~/.pyenv"))
    candidates = [shutil.which(f"python{major}.{m}") for m in range(minor - 1, 5, -1)]
    candidates += sorted(glob.glob(f"{pyenv}/versions/*/bin/python{major}.*"), reverse=True)
    for candidate in filter(None, candidates):
        if not re.fullmatch(rf"python{major}\.\d+", Path(candidate).name):
            continue
        run = subprocess.run([candidate, "-c", "import sys; print(sys.version_info[1])"],
                             capture_output=True, text=True)
        if run.returncode == 0 and int(run.stdout) < minor:
            return candidate
    return None


def test_a_python_host_older_than_the_fmus_minimum_gets_the_required_version(python_fmu_paths,
                                                                             tmp_path):
    """(before: ``No module named 'tomllib'`` or 'numpy', as a fatal pythonfmu error)"""
    older = _older_python()
    if older is None:
        pytest.skip(f"no Python older than {minimum_python()} on this machine")
    out = _ctypes_host(older, _unzip(python_fmu_paths[TURBINE], tmp_path / "fmu"))
    assert "FAILED fmi2Instantiate" in out and "LOG 3 logStatusError" in out
    assert f"needs Python {minimum_python()} or newer" in out


@pytest.mark.parametrize("key", [TURBINE, GOVERNOR])
def test_the_model_description_and_documentation_state_the_python_needed(python_fmu_paths, key):
    needed = f"Python {minimum_python()} or newer with numpy and scipy"
    assert needed in read_model_description(str(python_fmu_paths[key])).description
    with zipfile.ZipFile(python_fmu_paths[key]) as fmu:
        assert needed in fmu.read("documentation/index.html").decode()
