"""Soak benchmark: one simulated hour of the default closed loop at a 10 ms step.

    python tools/soak.py [--seconds 3600] [--backend native|python|both]

For each flavour of FMU (native, pythonfmu; both by default), reports the largest drift of any
output from its steady state (the loop starts in balance and is not disturbed), the wall time,
and the memory growth per communication step between a short run and the long one, less the
result arrays the master returns, divided by the extra steps: Python memory held (tracemalloc;
a pythonfmu FMU's Python code runs in this process) and the process's resident memory (which
also sees what a native FMU's C code allocates).
"""
from __future__ import annotations

import argparse
import gc
import os
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from hydrofmu.backends.build import build
from hydrofmu.master.cosim import CoSimulation

STEP = 0.01


def resident_bytes() -> int:
    """The process's resident memory (Linux)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE")


def held_after(fmus, seconds: float) -> tuple[int, int, float, float]:
    """(Python bytes held, resident bytes grown, both besides the result; max drift; wall
    time) after a run."""
    with CoSimulation(fmus) as simulation:
        gc.collect()
        before, resident = tracemalloc.get_traced_memory()[0], resident_bytes()
        start = time.perf_counter()
        result = simulation.run(seconds, STEP)
        wall = time.perf_counter() - start
        gc.collect()
        held = tracemalloc.get_traced_memory()[0] - before - result.data.nbytes
        grown = resident_bytes() - resident - result.data.nbytes
        drift = float(np.max(np.abs(result.data[:, 1:] - result.data[0, 1:])))
    return held, grown, drift, wall


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=3600.0)
    parser.add_argument("--backend", choices=("native", "python", "both"), default="both")
    args = parser.parse_args()
    backends = ("native", "python") if args.backend == "both" else (args.backend,)
    for backend in backends:
        soak(backend, args.seconds)
    return 0


def soak(backend: str, seconds: float) -> None:
    with tempfile.TemporaryDirectory() as temp:
        folder = Path(temp)
        build(["governor_mechanical", "turbine_inelastic", "rotor_isolated"], folder,
              backend=backend)
        fmus = {"governor": folder / "HydroGovernorMechanical.fmu",
                "turbine": folder / "HydroTurbineInelastic.fmu",
                "rotor": folder / "RotorIsolatedLoad.fmu"}
        tracemalloc.start()
        short_seconds = 60.0
        short, short_grown, _, _ = held_after(fmus, short_seconds)
        long, long_grown, drift, wall = held_after(fmus, seconds)
        tracemalloc.stop()
    extra_steps = (seconds - short_seconds) / STEP
    print(f"{backend} FMUs, closed loop, {seconds:g} simulated s at {STEP * 1e3:g} ms "
          f"({seconds / STEP:.0f} steps): wall {wall:.1f} s")
    print(f"  largest drift of any output from steady state: {drift:.3e} pu")
    print(f"  Python memory held besides the result: {short / 1e3:.1f} kB after "
          f"{short_seconds:g} s, {long / 1e3:.1f} kB after {seconds:g} s: "
          f"{(long - short) / extra_steps:.3f} bytes per step")
    print(f"  resident memory grown besides the result: {short_grown / 1e6:.1f} MB after "
          f"{short_seconds:g} s, {long_grown / 1e6:.1f} MB after {seconds:g} s: "
          f"{(long_grown - short_grown) / extra_steps:.3f} bytes per step")


if __name__ == "__main__":
    sys.exit(main())
