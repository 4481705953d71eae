"""Regenerate the shipped plant files in hydrofmu/plants from the data sheet.

    python tools/make_plants.py

Run it after a change to hydrofmu/data/appendix_plant.toml or to
hydrofmu.exchange.parameter_files.SHIPPED_PLANTS; tests/test_files.py fails until the files
are what this writes.
"""
from __future__ import annotations

from hydrofmu.exchange.parameter_files import write_shipped_plants

if __name__ == "__main__":
    for path in write_shipped_plants():
        print("wrote", path)
