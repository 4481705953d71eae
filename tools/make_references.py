"""Regenerate the reference CSVs in tests/references/regression from the monolithic solutions.

    python tools/make_references.py

Run it only after a deliberate change to a model, and say why in the commit.
"""
from __future__ import annotations

from pathlib import Path

from hydrofmu.master.references import reference_cases, write_reference

REFERENCE_DIR = Path(__file__).resolve().parent.parent / "tests" / "references" / "regression"

if __name__ == "__main__":
    for name, scenario in reference_cases(REFERENCE_DIR).items():
        print("wrote", write_reference(scenario, REFERENCE_DIR / f"{name}.csv"))
