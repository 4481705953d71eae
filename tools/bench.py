"""Benchmark suite: every FMU kind against the pythonfmu floor, the method of characteristics'
cost against its segments, the long lattice study, and peak memory.

    python tools/bench.py [--seconds 60] [--repeats 5] [--json out/bench.json] [--quick]

Every run is at a 10 ms communication step; the closed loops run the 0.1 pu load increase at
t = 1 s with the governor at G0 = 0.762 pu (as the load_increase scenario). ``--quick`` is one
repeat of 5 s (a smoke run). Prints a table and writes the figures, the machine and the command
line as JSON (atomically; default ``out/bench.json``).

1. Every FMU kind: each turbine/conduit FMU with single-unit ports in the loop
   governor_mechanical + FMU + rotor_isolated; each governor in the loop governor +
   turbine_inelastic + rotor_isolated (governor_mechanical's loop is turbine_inelastic's,
   measured twice: the two rows show the run-to-run noise); hygov, at its default operating
   point, + rotor_isolated; each multi-unit penstock FMU alone (its gate_i/speed_i inputs do
   not wire by name to a single-unit governor), inputs held at their start values.
   Figures: simulated seconds per wall second and wall microseconds per communication step
   of ``simulation.run`` (after a warm-up run; loading and instantiation excluded),
   ``--seconds`` simulated. The floor: the same master stepping do-nothing pythonfmu FMUs with
   the same ports (same wiring) for the same steps, the cost of pythonfmu and fmpy themselves.
   The ratio to the floor: floor and FMU runs alternate within each repeat, so both see the
   same machine state; the figure is the median of the per-repeat ratios. Peak memory: in a
   separate untimed run with tracemalloc on, the peak of the Python memory allocated during
   ``simulation.run`` (the FMUs' Python code runs in this process and numpy arrays are
   traced), the result array the master returns included (its size is in the JSON), in MiB.
2. The method of characteristics (turbine_characteristics) in the same closed loop with 10,
   20, 50 and 100 segments on its shortest conduit (the tunnel gets ~7.6x as many): nodes,
   lattice time step, simulated s per wall s, wall time per communication step, and wall time
   per lattice node and lattice step (simulated time / lattice step of them): it includes the
   fixed cost of a communication step (the other FMUs, the master, the turbine node of the
   lattice step ahead that the outputs interpolate to), which dominates at coarse lattices, so
   it falls towards the marginal cost of a node as the segments grow.
3. The long lattice study: the whole Appendix plant (tunnel, surge chamber and penstock) by the
   method of characteristics at its default resolution, 400 simulated seconds of the closed
   loop: wall time and simulated seconds per wall second (target: at least 100x real time,
   under 4 s wall).
4. The process's peak resident set size at the end (ru_maxrss, KiB on Linux).

Times are medians of ``--repeats`` runs; every ratio is taken within one repeat.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import sys
import tempfile
import textwrap
import time
import tracemalloc
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import fmpy
import numpy
import pythonfmu
from pythonfmu import FmuBuilder

from hydrofmu import __version__
from hydrofmu.fmi.build import build, fmu_path
from hydrofmu.harness.cosim import CoSimulation
from hydrofmu.harness.results import atomic_path
from hydrofmu.harness.scenario import Event
from hydrofmu.models.characteristics import Characteristics, CharacteristicsParameters
from hydrofmu.registry import REGISTRY

STEP = 0.01
WARM_UP_STEPS = 10
LOAD_STEP = (Event(1.0, "rotor", "load_change", 0.1),)
GATE_0 = 0.762
SEGMENTS = (10, 20, 50, 100)
LONG_SECONDS = 400.0
LONG_TARGET_SPEED = 100.0
"""simulated seconds per wall second the long lattice study should reach at least"""
LONG_TARGET_WALL = 4.0
"""wall seconds it should stay under"""
MIB = 2 ** 20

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


@dataclass(frozen=True)
class Kind:
    """One benchmarked system: components (name -> registry key), start values, events."""

    label: str
    group: str
    """the heading it is printed under: how it is wired"""
    components: dict[str, str]
    start_values: dict[str, dict[str, float]] = field(default_factory=dict)
    events: tuple[Event, ...] = ()

    @property
    def alone(self) -> bool:
        return len(self.components) == 1


def closed_loop(label: str, group: str, governor: str, turbine: str,
                **turbine_values: float) -> Kind:
    """governor + turbine + rotor_isolated, wired by port name, with the load increase."""
    return Kind(label, group, {"governor": governor, "turbine": turbine, "rotor": "rotor_isolated"},
                {"governor": {"gate_0": GATE_0}, "turbine": turbine_values}, LOAD_STEP)


def kinds() -> list[Kind]:
    """Every FMU kind of the registry, in the system it is benchmarked in."""
    single_unit = [k for k, e in REGISTRY.items()
                   if {"gate", "speed"} <= {p.name for p in e.model.inputs}]
    governors = [k for k in REGISTRY if k.startswith("governor_")]
    penstocks = [k for k in REGISTRY if k.startswith("penstocks_")]
    turbines = "turbines and conduits: governor_mechanical + FMU + rotor_isolated"
    regulators = "governors: FMU + turbine_inelastic + rotor_isolated"
    return [*(closed_loop(k, turbines, "governor_mechanical", k) for k in single_unit),
            *(closed_loop(k, regulators, k, "turbine_inelastic") for k in governors),
            Kind("hygov", "governor-turbine: FMU + rotor_isolated",
                 {"hygov": "hygov", "rotor": "rotor_isolated"}, events=LOAD_STEP),
            *(Kind(k, "multi-unit penstocks: FMU alone, inputs at their start values",
                   {"penstocks": k}) for k in penstocks)]


class Floor:
    """Do-nothing pythonfmu FMUs with a model's ports, built once per port signature."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.built: dict[tuple[tuple[str, ...], tuple[str, ...]], Path] = {}

    def fmu(self, key: str) -> Path:
        model = REGISTRY[key].model
        signature = (tuple(p.name for p in model.inputs), tuple(p.name for p in model.outputs))
        if signature not in self.built:
            identifier = f"Trivial{len(self.built)}"
            script = self.folder / f"{identifier}.py"
            script.write_text(TRIVIAL.format(name=identifier, inputs=list(signature[0]),
                                             outputs=list(signature[1])))
            self.built[signature] = FmuBuilder.build_FMU(script, dest=self.folder)
        return self.built[signature]

    def fmus(self, kind: Kind) -> dict[str, Path]:
        return {name: self.fmu(key) for name, key in kind.components.items()}


def hydro_fmus(folder: Path, kind: Kind) -> dict[str, Path]:
    return {name: fmu_path(key, folder) for name, key in kind.components.items()}


def timed_run(fmus, start_values, seconds: float, events) -> float:
    """Wall time of ``simulation.run`` over ``seconds``, after a warm-up run."""
    with CoSimulation(fmus, start_values) as simulation:
        simulation.run(STEP * WARM_UP_STEPS, STEP)
    with CoSimulation(fmus, start_values) as simulation:
        begin = time.perf_counter()
        simulation.run(seconds, STEP, events)
        return time.perf_counter() - begin


def traced_peak(fmus, start_values, seconds: float, events) -> tuple[float, float]:
    """(peak Python memory allocated during ``simulation.run``, result array size), MiB."""
    with CoSimulation(fmus, start_values) as simulation:
        tracemalloc.start()
        try:
            result = simulation.run(seconds, STEP, events)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
    return peak / MIB, result.data.nbytes / MIB


def measure_kind(kind: Kind, hydro: Path, floor: Floor, seconds: float, repeats: int) -> dict:
    """Speed against the floor (alternating runs) and peak memory of one kind."""
    fmus, trivial = hydro_fmus(hydro, kind), floor.fmus(kind)
    floor_times, times = [], []
    for _ in range(repeats):
        floor_times.append(timed_run(trivial, {}, seconds, kind.events))
        times.append(timed_run(fmus, kind.start_values, seconds, kind.events))
    peak, result = traced_peak(fmus, kind.start_values, seconds, kind.events)
    wall, steps = statistics.median(times), seconds / STEP
    return {"wiring": "alone" if kind.alone else "closed loop", "components": kind.components,
            "simulated_s_per_wall_s": seconds / wall, "us_per_step": wall / steps * 1e6,
            "floor_us_per_step": statistics.median(floor_times) / steps * 1e6,
            "ratio_to_floor": statistics.median(t / f for t, f in zip(times, floor_times)),
            "peak_traced_mib": peak, "result_array_mib": result}


def characteristics_loop(segments: int) -> Kind:
    return closed_loop("turbine_characteristics", "", "governor_mechanical",
                       "turbine_characteristics", segments=float(segments))


def median_wall(hydro: Path, kind: Kind, seconds: float, repeats: int) -> float:
    return statistics.median(timed_run(hydro_fmus(hydro, kind), kind.start_values, seconds,
                                       kind.events) for _ in range(repeats))


def characteristics_cost(hydro: Path, segments: int, seconds: float, repeats: int) -> dict:
    """The closed loop's cost with ``segments`` on the shortest conduit."""
    lattice = Characteristics(CharacteristicsParameters(segments=segments)).lattice
    nodes = lattice.n_tunnel + lattice.n_penstock + 2
    wall = median_wall(hydro, characteristics_loop(segments), seconds, repeats)
    return {"nodes": nodes, "lattice_dt_s": lattice.dt,
            "simulated_s_per_wall_s": seconds / wall,
            "us_per_communication_step": wall / (seconds / STEP) * 1e6,
            "ns_per_node_and_lattice_step": wall / (seconds / lattice.dt * nodes) * 1e9}


def default_resolution() -> tuple[int, str]:
    """The default segments and why, from the parameter's own description."""
    info = {f.name: i for f, i in CharacteristicsParameters.fields()}["segments"]
    segments = int(CharacteristicsParameters().segments)
    return segments, (f"{segments} segments, the default: {info.description}; one time step "
                      "serves all conduits, the others get the nearest whole number of "
                      "segments (hydrofmu/models/characteristics.py)")


def long_lattice(hydro: Path, repeats: int) -> dict:
    """400 simulated seconds of the closed loop with the Appendix plant's lattices."""
    segments, why = default_resolution()
    lattice = Characteristics().lattice
    wall = median_wall(hydro, characteristics_loop(segments), LONG_SECONDS, repeats)
    return {"simulated_s": LONG_SECONDS, "segments": segments, "resolution": why,
            "tunnel_nodes": lattice.n_tunnel + 1, "penstock_nodes": lattice.n_penstock + 1,
            "lattice_dt_s": lattice.dt, "wall_s": wall,
            "simulated_s_per_wall_s": LONG_SECONDS / wall,
            "target": f"at least {LONG_TARGET_SPEED:g}x real time, under {LONG_TARGET_WALL:g} s",
            "target_met": LONG_SECONDS / wall >= LONG_TARGET_SPEED and wall < LONG_TARGET_WALL}


def machine() -> dict:
    return {"cpu_count": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(), "fmpy": fmpy.__version__,
            "pythonfmu": pythonfmu.__version__, "numpy": numpy.__version__,
            "hydrofmu": __version__}


def print_kind(label: str, row: dict) -> None:
    print(f"  {label:28s} {row['simulated_s_per_wall_s']:9.1f} {row['us_per_step']:9.1f} "
          f"{row['floor_us_per_step']:9.1f} {row['ratio_to_floor']:7.2f} "
          f"{row['peak_traced_mib']:9.2f}", flush=True)


def run_kinds(hydro: Path, floor: Floor, seconds: float, repeats: int) -> dict:
    print(f"every FMU kind, {STEP * 1e3:g} ms step, {seconds:g} simulated s, "
          f"median of {repeats}:")
    print(f"  {'':28s} {'sim s/s':>9s} {'us/step':>9s} {'floor us':>9s} {'ratio':>7s} "
          f"{'peak MiB':>9s}")
    figures, group = {}, None
    for kind in kinds():
        if kind.group != group:
            group = kind.group
            print(f" {group}")
        figures[kind.label] = measure_kind(kind, hydro, floor, seconds, repeats)
        print_kind(kind.label, figures[kind.label])
    return figures


def run_segments(hydro: Path, seconds: float, repeats: int) -> dict:
    print(f"method of characteristics in the closed loop, by segments, {seconds:g} simulated s, "
          f"median of {repeats}:")
    figures = {}
    for segments in SEGMENTS:
        row = figures[segments] = characteristics_cost(hydro, segments, seconds, repeats)
        print(f"  {segments:4d} segments ({row['nodes']:5d} nodes, dt "
              f"{row['lattice_dt_s'] * 1e3:6.2f} ms) {row['simulated_s_per_wall_s']:8.1f} "
              f"simulated s/s {row['us_per_communication_step']:9.1f} us/step "
              f"{row['ns_per_node_and_lattice_step']:7.1f} ns/node/lattice step", flush=True)
    return figures


def run_long(hydro: Path, repeats: int) -> dict:
    study = long_lattice(hydro, repeats)
    print(f"long lattice study: Appendix plant by the method of characteristics, closed loop, "
          f"{LONG_SECONDS:g} simulated s, median of {repeats}:")
    print(textwrap.fill(study["resolution"], 100, initial_indent="  resolution: ",
                        subsequent_indent="    "))
    print(f"  lattice: tunnel {study['tunnel_nodes']} nodes, penstock {study['penstock_nodes']} "
          f"nodes, dt {study['lattice_dt_s'] * 1e3:.2f} ms")
    print(f"  wall {study['wall_s']:.2f} s, {study['simulated_s_per_wall_s']:.1f}x real time "
          f"(target: {study['target']}): {'met' if study['target_met'] else 'NOT met'}")
    return study


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=60.0,
                        help="simulated seconds of the per-kind and per-segments runs")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path, default=Path("out/bench.json"))
    parser.add_argument("--quick", action="store_true",
                        help="smoke run: 1 repeat of 5 s (overrides --seconds and --repeats)")
    args = parser.parse_args()
    if args.quick:
        args.seconds, args.repeats = 5.0, 1
    figures = {"command": [sys.executable, *sys.argv], "machine": machine(),
               "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
               "communication_step_s": STEP, "seconds": args.seconds, "repeats": args.repeats}
    print("machine: {cpu_count} CPUs, {platform}, Python {python}; fmpy {fmpy}, pythonfmu "
          "{pythonfmu}, numpy {numpy}".format(**figures["machine"]))
    with tempfile.TemporaryDirectory() as temp:
        hydro, floor = Path(temp) / "hydrofmu", Floor(Path(temp))
        build(sorted({key for kind in kinds() for key in kind.components.values()}), hydro)
        figures["kinds"] = run_kinds(hydro, floor, args.seconds, args.repeats)
        figures["characteristics_by_segments"] = run_segments(hydro, args.seconds, args.repeats)
        figures["long_lattice"] = run_long(hydro, args.repeats)
    figures["peak_rss_kib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(f"peak resident set size of the process: {figures['peak_rss_kib']} KiB "
          f"({figures['peak_rss_kib'] / 1024:.1f} MiB)")
    with atomic_path(args.json) as temp:
        temp.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
