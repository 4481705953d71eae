"""With CI set, a test that skips for a missing host or tool fails (tests/conftest.py): the
wine, mingw and valgrind tests cannot vanish from CI unnoticed."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

pytest_plugins = ["pytester"]
CONFTEST = (Path(__file__).parent / "conftest.py").read_text()
SKIPPING = """
import pytest

def test_needs_a_tool():
    pytest.skip("needs wine")

def test_a_case_that_does_not_exist():
    pytest.skip("the pythonfmu FMUs are co-simulation only")

def test_runs():
    pass
"""


@pytest.mark.parametrize("ci, failed, skipped", [("", 0, 2), ("1", 1, 1)])
def test_a_skip_for_a_missing_tool_fails_only_when_ci_is_set(pytester, monkeypatch, ci, failed,
                                                           skipped):
    pytester.makeconftest(CONFTEST)
    pytester.makepyfile(SKIPPING)
    monkeypatch.setenv("CI", ci)
    result = pytester.runpytest_inprocess("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=failed, skipped=skipped)
    if ci:
        result.stdout.fnmatch_lines(["*skipped while CI is set:*needs wine*"])


def test_ci_does_not_start_without_the_tools(pytester, monkeypatch):
    pytester.makeconftest(CONFTEST)
    pytester.makepyfile("def test_runs():\n    pass\n")
    monkeypatch.setenv("CI", "1")
    monkeypatch.setattr(shutil, "which", lambda tool: None)
    result = pytester.runpytest_inprocess("-p", "no:cacheprovider")
    assert result.ret != 0
    result.stderr.fnmatch_lines(["*CI is set and the tests' tools are missing: "
                                 "x86_64-w64-mingw32-gcc (apt-get install "
                                 "gcc-mingw-w64-x86-64)*"])
