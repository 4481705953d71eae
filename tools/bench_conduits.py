"""Benchmark: each conduit FMU in the closed loop, and the method of characteristics' cost
against its number of segments.

    python tools/bench_conduits.py [--seconds 60] [--repeats 3] [--json out.json]

For every turbine/conduit FMU with single-unit ports, the loop governor + FMU + rotor runs the
0.1 pu load increase at a 10 ms communication step; the figure is simulated seconds per wall
second (median of the repeats). The method of characteristics then runs the same loop with 10,
20, 50 and 100 segments on its shortest conduit (the tunnel gets ~7.6x as many): wall time per
communication step, and per lattice node and step, whose flatness shows linear growth.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from hydrofmu.fmi.build import build
from hydrofmu.harness.cosim import CoSimulation
from hydrofmu.harness.scenario import Event
from hydrofmu.models.characteristics import Characteristics, CharacteristicsParameters
from hydrofmu.registry import REGISTRY

STEP = 0.01
LOAD_STEP = (Event(1.0, "rotor", "load_change", 0.1),)


def closed_loop_time(folder: Path, key: str, seconds: float, parameters=None) -> float:
    fmus = {"governor": folder / "HydroGovernorMechanical.fmu",
            "turbine": folder / f"{REGISTRY[key].identifier}.fmu",
            "rotor": folder / "RotorIsolatedLoad.fmu"}
    start_values = {"governor": {"gate_0": 0.762}, "turbine": dict(parameters or {})}
    with CoSimulation(fmus, start_values) as simulation:
        begin = time.perf_counter()
        simulation.run(seconds, STEP, LOAD_STEP)
        return time.perf_counter() - begin


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    turbines = [k for k, e in REGISTRY.items()
                if {"gate", "speed"} <= {p.name for p in e.model.inputs}]
    figures: dict[str, dict] = {"closed_loop": {}, "characteristics": {}}
    with tempfile.TemporaryDirectory() as temp:
        folder = Path(temp)
        build(["governor_mechanical", "rotor_isolated", *turbines], folder)
        print(f"closed loop, {STEP * 1e3:g} ms step, {args.seconds:g} simulated s, "
              f"median of {args.repeats}:")
        for key in turbines:
            wall = statistics.median(closed_loop_time(folder, key, args.seconds)
                                     for _ in range(args.repeats))
            figures["closed_loop"][key] = {"simulated_s_per_wall_s": args.seconds / wall,
                                           "us_per_step": wall / args.seconds * STEP * 1e6}
            print(f"  {key:28s} {args.seconds / wall:8.1f} simulated s/s "
                  f"{wall / args.seconds * STEP * 1e6:8.1f} us/step")
        print("method of characteristics in the closed loop, by segments:")
        for segments in (10, 20, 50, 100):
            lattice = Characteristics(CharacteristicsParameters(segments=segments)).lattice
            nodes = lattice.n_tunnel + lattice.n_penstock + 2
            wall = statistics.median(
                closed_loop_time(folder, "turbine_characteristics", args.seconds,
                                 {"segments": float(segments)}) for _ in range(args.repeats))
            steps = args.seconds / STEP
            lattice_steps = args.seconds / lattice.dt
            per_node = wall / (lattice_steps * nodes) * 1e9
            figures["characteristics"][segments] = {
                "nodes": nodes, "lattice_dt_s": lattice.dt,
                "simulated_s_per_wall_s": args.seconds / wall,
                "us_per_communication_step": wall / steps * 1e6,
                "ns_per_node_and_lattice_step": per_node}
            print(f"  {segments:4d} segments ({nodes:5d} nodes, dt {lattice.dt * 1e3:6.2f} ms) "
                  f"{args.seconds / wall:8.1f} simulated s/s {wall / steps * 1e6:9.1f} us/step "
                  f"{per_node:7.1f} ns/node/lattice step")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
