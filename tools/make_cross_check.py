"""Regenerate the FMI cross-check files in tests/references/cross-check from the built FMUs.

    hydrofmu build && python tools/make_cross_check.py
"""
from __future__ import annotations

from pathlib import Path

from hydrofmu.master.cross_check import write_cross_check

ROOT = Path(__file__).resolve().parent.parent

if __name__ == "__main__":
    references = ROOT / "tests" / "references"
    for folder in write_cross_check(references / "cross-check", references / "regression",
                                    ROOT / "fmus"):
        print("wrote", folder)
