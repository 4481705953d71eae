"""Every FMI function of both flavours and both FMI versions, called at random in random states
with random value references and values (tests/call_fuzz.py, in a process of its own): the only
statuses are OK, Warning, Discard and Error, every message has a category and none is Fatal,
and nothing crashes.

What it found, each fixed with it: the pythonfmu flavour crashed the host in
fmi2GetBoolean with value references, in fmi2FreeInstance after fmi2DeSerializeFMUstate of
bytes that are no state (pythonfmu's fatal error left its instance unable to be freed), and
raised into the host (fmi2GetReal of an output before initialisation or after a failed one);
the native FMUs crashed in GetDerivatives/GetEventIndicators of an instance terminated before
its initialisation completed (a state the FMI state machine no longer lets an instance reach:
Terminate is refused before initialisation, tests/test_state_machine.py). The native FMUs are
fuzzed harder by tests/test_state_fuzz.py, statefully and under the sanitizers; its own test
shows it finds the crash it found, which these random calls did not.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from hydrofmu.backends.native.build import has_native
from hydrofmu.registry import REGISTRY

HERE = Path(__file__).parent
NATIVE = [key for key in REGISTRY if has_native(key)]
PYTHON = ["turbine_inelastic", "governor_mechanical", "turbine_characteristics",
          "penstocks_elastic_2", "rotor_isolated"]
SEEDS = (1, 2, 3)
NATIVE_SEEDS = (1,)
"""The native FMUs get one seed here: test_state_fuzz.py fuzzes them harder (statefully, with
the standard's table as oracle, under the sanitizers); the pythonfmu ones, which it does not
reach, all three."""
CALLS = 3000


def _in(folder: Path) -> dict[str, str]:
    """The environment of a fuzz process: its temporary files in ``folder`` (a process that
    crashes cannot remove them)."""
    return {**os.environ, "TMPDIR": str(folder)}


def _fuzz(path: Path, folder: Path, seeds=SEEDS) -> None:
    for seed in seeds:
        run = subprocess.run([sys.executable, str(HERE / "call_fuzz.py"), str(path), str(seed),
                              str(CALLS)], capture_output=True, text=True, timeout=600,
                             env=_in(folder))
        assert run.returncode == 0, (f"seed {seed}: exit {run.returncode} (a negative one is a "
                                     f"crash)\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}")


@pytest.mark.parametrize("key", NATIVE)
def test_random_calls_to_a_native_fmi2_fmu(fmu_paths, key, tmp_path):
    _fuzz(fmu_paths[key], tmp_path, NATIVE_SEEDS)


@pytest.mark.parametrize("key", NATIVE)
def test_random_calls_to_a_native_fmi3_fmu(fmu3_paths, key, tmp_path):
    _fuzz(fmu3_paths[key], tmp_path, NATIVE_SEEDS)


@pytest.mark.parametrize("key", PYTHON)
def test_random_calls_to_a_pythonfmu_fmu(python_fmu_paths, key, tmp_path):
    _fuzz(python_fmu_paths[key], tmp_path)


INSTANTIATE_ELSEWHERE = """
import ctypes, sys, tempfile
sys.path.insert(0, {tests!r})
import call_fuzz
from pathlib import Path
fuzz = call_fuzz.Fuzz(Path({fmu!r}), 0, Path(tempfile.mkdtemp(dir={folder!r})))
instantiate = fuzz.function("fmi2Instantiate", ctypes.c_void_p)
instance = instantiate(b"x", ctypes.c_int(1), fuzz.token, b"file:///nowhere/resources",
                       ctypes.byref(fuzz.callbacks), 0, 0)
print(instance is None, call_fuzz.PROBLEMS, call_fuzz.LOGGED)
"""


def test_a_failed_pythonfmu_instantiation_logs_an_error_with_its_category(python_fmu_paths,
                                                                          tmp_path):
    """A resources location without the FMU's module: fmi2Instantiate returns NULL and logs an
    error with a category (before: pythonfmu's failed constructor crashed the host)."""
    run = subprocess.run([sys.executable, "-c", INSTANTIATE_ELSEWHERE.format(
        tests=str(HERE), fmu=str(python_fmu_paths["turbine_inelastic"]),
        folder=str(tmp_path))],
        capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, (run.returncode, run.stderr[-2000:])
    assert run.stdout.split("\n")[0] == "True [] [(3, b'logStatusError')]", run.stdout
