"""The stateful fuzzer (state_fuzz.py) on every native FMU, FMI 2.0 and 3.0, co-simulation and
model exchange, each compiled from its own sources (the FMU's sources/ folder) with
AddressSanitizer and UndefinedBehaviorSanitizer and run in a process of its own: first the
sequence an importing tool crashed the FMUs with and its variants, on each interface, then
the search. Any sanitizer report, crash, Fatal status, Error without a message, or call the
standard's table does not allow that is not refused (or the reverse) fails the test.

What it found: a failed restore of an FMU state (a parameter out of range in it) left the
instance marked initialised without a model, and the next derivative read went through a NULL
model (test_the_fuzzer_finds_the_crash_it_found rebuilds that and sees it).
"""
from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from hydrofmu.backends.native.build import has_native
from hydrofmu.fmu.toolchain import compiler
from hydrofmu.registry import REGISTRY

HERE = Path(__file__).parent
NATIVE = [key for key in REGISTRY if has_native(key)]
EXAMPLES = 60
"""Examples a fuzz run draws for each FMU (hypothesis's stateful examples of up to 60 calls
each), after the reported sequences: about 2 s a run under the sanitizers here."""
FINDING = 500
"""The budget the fuzzer is given to find the crash it found: it stops at the first failure
(the search alone meets it within its first 100 examples, in 4 s)."""
SANITIZE = ["-fsanitize=address,undefined", "-fno-sanitize-recover=undefined",
            "-fno-omit-frame-pointer", "-g", "-O0"]
"""Unoptimised: the sanitizers see every access, and the binary compiles in half the time."""


def _runtime() -> str:
    """AddressSanitizer's runtime, preloaded into the Python that loads the binary."""
    path = subprocess.run([compiler(), "-print-file-name=libasan.so"], capture_output=True,
                          text=True, check=True).stdout.strip()
    if not Path(path).is_file():
        pytest.fail(f"no AddressSanitizer runtime ({path}): install the compiler's libasan")
    return path


def sanitized(fmu: Path, folder: Path, change=None) -> Path:
    """``fmu`` unzipped into ``folder`` with its binary recompiled from its sources under the
    sanitizers (``change``: a function that edits the sources' text first)."""
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(folder)
    sources = folder / "sources"
    if change:
        for path in sources.glob("*.c"):
            path.write_text(change(path.name, path.read_text()))
    binary = next((folder / "binaries").glob("*linux*/*.so"))
    subprocess.run([compiler(), "-shared", "-fPIC", "-std=c99", *SANITIZE, f"-I{sources}",
                    *map(str, sorted(sources.glob("*.c"))), "-o", str(binary), "-lm"],
                   check=True, capture_output=True)
    return folder


def fuzz(folder: Path, examples: int = EXAMPLES, *options: str) -> subprocess.CompletedProcess:
    environment = {**os.environ, "LD_PRELOAD": _runtime(), "TMPDIR": str(folder.parent),
                   "ASAN_OPTIONS": "detect_leaks=0:abort_on_error=0:exitcode=86",
                   "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1:exitcode=87"}
    return subprocess.run([sys.executable, str(HERE / "state_fuzz.py"), str(folder),
                           str(examples), *options], capture_output=True, text=True, timeout=900,
                          env=environment, cwd=HERE)


def _clean(run: subprocess.CompletedProcess) -> None:
    report = "AddressSanitizer" in run.stderr or "runtime error:" in run.stderr
    assert run.returncode == 0 and not report, (
        f"exit {run.returncode} (negative: a signal; 86/87: a sanitizer report)\n"
        f"{run.stdout[-4000:]}\n{run.stderr[-6000:]}")


@pytest.mark.parametrize("key", NATIVE)
def test_the_stateful_fuzzer_finds_nothing_in_a_native_fmi2_fmu(fmu_paths, key, tmp_path):
    _clean(fuzz(sanitized(fmu_paths[key], tmp_path / "fmu")))


@pytest.mark.parametrize("key", NATIVE)
def test_the_stateful_fuzzer_finds_nothing_in_a_native_fmi3_fmu(fmu3_paths, key, tmp_path):
    _clean(fuzz(sanitized(fmu3_paths[key], tmp_path / "fmu")))


FIXES = [  # the fix of the crash, each line as it was before
    ("    release_model(in);\n    in->v.initialised = 0;\n    in->v.failed = 1;\n",
     "    release_model(in);\n    in->v.failed = 1;\n"),
    ("    if (in->model) model_derivatives(in->model, in->v.x, in->v.u, dx);",
     "    model_derivatives(in->model, in->v.x, in->v.u, dx);"),
    ("        return in->v.initialised && in->model;", "        return in->v.initialised;"),
]


def _unfixed(name: str, text: str) -> str:
    if name != "instance.c":
        return text
    for fixed, before in FIXES:
        assert fixed in text, fixed
        text = text.replace(fixed, before)
    return text


@pytest.mark.parametrize("options", [(), ("--search-only",)], ids=["reported", "search"])
def test_the_fuzzer_finds_the_crash_it_found(fmu_paths, tmp_path, options):
    """The fuzzer can fail: the governor with the fix of the failed restore taken out again
    (FIXES) crashes under it, where a sanitizer sees the NULL model: at once in the reported
    sequence, and by the search alone, with no sequence given."""
    run = fuzz(sanitized(fmu_paths["governor_mechanical"], tmp_path / "fmu", _unfixed),
               FINDING, *options)
    assert run.returncode != 0
    assert "runtime error: member access within null pointer" in run.stderr \
        or "AddressSanitizer: SEGV" in run.stderr, run.stderr[-4000:]
