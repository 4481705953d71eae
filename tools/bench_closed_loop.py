"""Benchmark: wall time per communication step of the closed loop, against the floor.

    python tools/bench_closed_loop.py [--steps 6000] [--repeats 5] [--json out.json]

The closed loop is the Fig. 13 governor, the Fig. 2 turbine and the rotor/load FMUs at a
10 ms communication step (the load increase scenario). The floor is the same master stepping
three trivial pythonfmu FMUs with the same ports, whose do_step does nothing: the cost of
pythonfmu and fmpy themselves. Figures are medians of repeated runs; the ratio is taken
between runs made in the same process, alternating, so both see the same machine state.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from pythonfmu import FmuBuilder

from hydrofmu.fmi.build import build
from hydrofmu.harness.cosim import CoSimulation
from hydrofmu.harness.run import scenario_fmus
from hydrofmu.harness.scenario import load_scenario
from hydrofmu.registry import REGISTRY

TRIVIAL = '''
from pythonfmu import Fmi2Slave, Real
from pythonfmu.enums import Fmi2Causality, Fmi2Initial


class {name}(Fmi2Slave):
    """Does nothing: the floor of a pythonfmu co-simulation."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for port in {inputs!r}:
            setattr(self, port, 1.0)
            self.register_variable(Real(port, causality=Fmi2Causality.input))
        for port in {outputs!r}:
            setattr(self, port, 1.0)
            self.register_variable(Real(port, causality=Fmi2Causality.output,
                                        initial=Fmi2Initial.calculated))

    def do_step(self, current_time, step_size):
        return True
'''


def build_trivial(folder: Path, scenario) -> dict[str, Path]:
    """A do-nothing pythonfmu FMU with the ports of each component of the scenario."""
    fmus = {}
    for name, key in scenario.components.items():
        model = REGISTRY[key].model
        identifier = f"Trivial{name.capitalize()}"
        script = folder / f"{identifier}.py"
        script.write_text(TRIVIAL.format(name=identifier,
                                         inputs=[p.name for p in model.inputs],
                                         outputs=[p.name for p in model.outputs]))
        fmus[name] = FmuBuilder.build_FMU(script, dest=folder)
    return fmus


def time_run(fmus, scenario, steps: int, parameters) -> float:
    """Wall time of ``steps`` communication steps (initialisation excluded)."""
    with CoSimulation(fmus, parameters) as simulation:
        simulation.run(scenario.step * 10, scenario.step)  # warm up: load, first calls
    with CoSimulation(fmus, parameters) as simulation:
        start = time.perf_counter()
        simulation.run(scenario.step * steps, scenario.step, scenario.events)
        return time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    scenario = load_scenario("load_increase")
    with tempfile.TemporaryDirectory() as temp:
        folder = Path(temp)
        build(dest=folder / "hydrofmu")
        loop = scenario_fmus(scenario, folder / "hydrofmu")
        trivial = build_trivial(folder, scenario)
        loop_times, floor_times = [], []
        for _ in range(args.repeats):
            floor_times.append(time_run(trivial, scenario, args.steps, {}))
            loop_times.append(time_run(loop, scenario, args.steps, scenario.start_values()))
    per_step = statistics.median(loop_times) / args.steps
    floor = statistics.median(floor_times) / args.steps
    ratios = [a / b for a, b in zip(loop_times, floor_times)]
    figures = {
        "communication_step_s": scenario.step, "steps": args.steps, "repeats": args.repeats,
        "closed_loop_us_per_step": per_step * 1e6, "floor_us_per_step": floor * 1e6,
        "ratio_to_floor": statistics.median(ratios),
        "simulated_s_per_wall_s": scenario.step / per_step,
    }
    print(f"closed loop (governor + turbine + rotor), {scenario.step * 1e3:g} ms step, "
          f"{args.steps} steps, median of {args.repeats}:")
    print(f"  hydrofmu FMUs     {figures['closed_loop_us_per_step']:8.1f} us/step   "
          f"{figures['simulated_s_per_wall_s']:7.1f} simulated s per wall s")
    print(f"  trivial FMUs      {figures['floor_us_per_step']:8.1f} us/step   (floor)")
    print(f"  ratio to floor    {figures['ratio_to_floor']:8.2f}")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
