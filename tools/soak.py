"""Soak benchmark: one simulated hour of the default closed loop at a 10 ms step.

    python tools/soak.py [--seconds 3600]

Reports the largest drift of any output from its steady state (the loop starts in balance and
is not disturbed), the wall time, and the memory growth per communication step: Python memory
held after a short run and after the long one (tracemalloc; the FMUs' Python code runs in this
process), less the result arrays the master returns, divided by the extra steps.
"""
from __future__ import annotations

import argparse
import gc
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from hydrofmu.fmi.build import build
from hydrofmu.harness.cosim import CoSimulation

STEP = 0.01


def held_after(fmus, seconds: float) -> tuple[int, float, float]:
    """(Python bytes held besides the result, max drift, wall time) after a run."""
    with CoSimulation(fmus) as simulation:
        gc.collect()
        before = tracemalloc.get_traced_memory()[0]
        start = time.perf_counter()
        result = simulation.run(seconds, STEP)
        wall = time.perf_counter() - start
        gc.collect()
        held = tracemalloc.get_traced_memory()[0] - before - result.data.nbytes
        drift = float(np.max(np.abs(result.data[:, 1:] - result.data[0, 1:])))
    return held, drift, wall


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=3600.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as temp:
        folder = Path(temp)
        build(["governor_mechanical", "turbine_inelastic", "rotor_isolated"], folder)
        fmus = {"governor": folder / "HydroGovernorMechanical.fmu",
                "turbine": folder / "HydroTurbineInelastic.fmu",
                "rotor": folder / "RotorIsolatedLoad.fmu"}
        tracemalloc.start()
        short_seconds = 60.0
        short, _, _ = held_after(fmus, short_seconds)
        long, drift, wall = held_after(fmus, args.seconds)
        tracemalloc.stop()
    extra_steps = (args.seconds - short_seconds) / STEP
    print(f"closed loop, {args.seconds:g} simulated s at {STEP * 1e3:g} ms "
          f"({args.seconds / STEP:.0f} steps): wall {wall:.1f} s")
    print(f"  largest drift of any output from steady state: {drift:.3e} pu")
    print(f"  memory held besides the result: {short / 1e3:.1f} kB after {short_seconds:g} s, "
          f"{long / 1e3:.1f} kB after {args.seconds:g} s: "
          f"{(long - short) / extra_steps:.3f} bytes per step")
    return 0


if __name__ == "__main__":
    sys.exit(main())
