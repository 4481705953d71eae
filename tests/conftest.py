"""Shared fixtures: the FMUs are built once per test session, into a temporary folder. With
the environment variable CI set (.ci/run sets it), a test that skips for a missing host or
tool fails instead, and the session does not start without them: the wine, mingw and
valgrind tests cannot vanish from a machine where the system packages were not installed."""
from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from hydrofmu.backends.build import build
from hydrofmu.registry import REGISTRY

HERE = Path(__file__).parent

REQUIRED_TOOLS = {"x86_64-w64-mingw32-gcc": "gcc-mingw-w64-x86-64", "wine": "wine",
                  "valgrind": "valgrind"}
"""What the tests need on the machine, and the Debian package that brings each."""
NOT_A_MISSING_TOOL = ("the pythonfmu FMUs are co-simulation only", "no Python older than")
"""Skips that CI keeps: a case that does not exist, a Python this machine need not have."""


def pytest_sessionstart(session):
    if os.environ.get("CI"):
        missing = [f"{tool} (apt-get install {package})"
                   for tool, package in REQUIRED_TOOLS.items() if not shutil.which(tool)]
        if missing:
            raise pytest.UsageError(f"CI is set and the tests' tools are missing: "
                                    f"{', '.join(missing)}")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """With CI set, a skip is a failure unless it is one of NOT_A_MISSING_TOOL."""
    report = (yield).get_result()
    if os.environ.get("CI") and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[-1] if isinstance(report.longrepr, tuple) \
            else str(report.longrepr)
        if not any(allowed in reason for allowed in NOT_A_MISSING_TOOL):
            report.outcome = "failed"
            report.longrepr = (f"skipped while CI is set: {reason} (a host or tool the tests "
                               "need is missing on this machine)")


@pytest.fixture(scope="session", autouse=True)
def temporary_files_in_pytests_folder(tmp_path_factory):
    """Temporary files of the session (fmpy's extract() unzips every FMU a test opens into a
    new temporary folder and leaves it) go into pytest's own folder, which pytest rotates,
    not into the system's, and are removed when the session ends (pytest keeps the folders of
    the last sessions: without this, some 250 extracted FMUs)."""
    previous = tempfile.tempdir
    folder = tmp_path_factory.mktemp("temporary")
    tempfile.tempdir = str(folder)
    yield
    tempfile.tempdir = previous
    shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    """A folder with every registered model's FMU, freshly built."""
    folder = tmp_path_factory.mktemp("fmus")
    build(dest=folder)
    return folder


@pytest.fixture(scope="session")
def fmu_paths(fmu_dir) -> dict[str, Path]:
    """Registry key -> built FMU."""
    return {key: fmu_dir / f"{e.identifier}.fmu" for key, e in REGISTRY.items()}


@pytest.fixture(scope="session")
def python_fmu_paths(tmp_path_factory) -> dict[str, Path]:
    """Registry key -> the model's pythonfmu FMU (``hydrofmu build --backend python``)."""
    folder = tmp_path_factory.mktemp("python_fmus")
    build(dest=folder, backend="python")
    return {key: folder / f"{e.identifier}.fmu" for key, e in REGISTRY.items()}


@pytest.fixture(scope="session")
def fmu3_dir(tmp_path_factory) -> Path:
    """A folder with every native model's FMI 3.0 FMU (``hydrofmu build --fmi 3``)."""
    from hydrofmu.backends.native.build import build_native_fmu, has_native

    folder = tmp_path_factory.mktemp("fmus3")
    for key in REGISTRY:
        if has_native(key):
            build_native_fmu(key, folder, fmi_version=3)
    return folder


@pytest.fixture(scope="session")
def fmu3_paths(fmu3_dir) -> dict[str, Path]:
    """Registry key -> its FMI 3.0 FMU (native models only)."""
    return {key: fmu3_dir / f"{e.identifier}.fmu" for key, e in REGISTRY.items()
            if (fmu3_dir / f"{e.identifier}.fmu").exists()}


@pytest.fixture(scope="session")
def c_hosts(tmp_path_factory) -> dict[int, Path]:
    """The plain C master of the tests (tests/hosts/fmi_host.c) for each FMI version,
    compiled with the system compiler."""
    from hydrofmu.fmu.toolchain import fmi_headers

    folder = tmp_path_factory.mktemp("host")
    for version in (2, 3):
        subprocess.run([shutil.which("cc") or "gcc", "-std=c99", "-O2", "-Wall", "-Wextra",
                        "-Werror", f"-DFMI_VERSION={version}", f"-I{fmi_headers()}",
                        str(HERE / "hosts" / "fmi_host.c"), "-o", str(folder / f"fmi{version}"),
                        "-ldl", "-lpthread"], check=True, capture_output=True)
    return {version: folder / f"fmi{version}" for version in (2, 3)}
