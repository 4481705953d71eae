"""Benchmark suite: every FMU kind, native and pythonfmu, against do-nothing floors of both
flavours; the method of characteristics' cost against its segments; its lattice alone; the
long lattice study; peak memory.

    python tools/bench.py [--seconds 60] [--repeats 5] [--json out/bench.json] [--quick]

The master runs each system on the engine it picks for it, as for a user: native FMUs (and the
native floor) on its native engine, pythonfmu FMUs on the fmpy engine (the engines side by side
are tools/bench_engine.py's). Every run is at a 10 ms communication step; the closed loops
run the 0.1 pu load increase at t = 1 s with the governor at G0 = 0.762 pu (as the
load_increase scenario). ``--quick`` is one repeat of 5 s (a smoke run). Prints a table and
writes the figures, the machine and the command line as JSON (atomically; default
``out/bench.json``).

1. Every FMU kind, as native FMUs (``hydrofmu build``, C) and as pythonfmu FMUs (``--backend
   python``) under the same master: each turbine/conduit FMU with single-unit ports in the loop
   governor_mechanical + FMU + rotor_isolated; each governor in the loop governor +
   turbine_inelastic + rotor_isolated (governor_mechanical's loop is turbine_inelastic's,
   measured twice: the two rows show the run-to-run noise); hygov, at its default operating
   point, + rotor_isolated; each multi-unit penstock FMU alone (its gate_i/speed_i inputs do
   not wire by name to a single-unit governor), inputs held at their start values.
   Figures: simulated seconds per wall second and wall microseconds per communication step
   of ``simulation.run`` (after a warm-up run; loading and instantiation excluded),
   ``--seconds`` simulated. The floors: the same master stepping do-nothing FMUs with the same
   ports (same wiring) for the same steps: native ones (tools/floor/do_nothing.c behind the
   generic FMI layer: the cost of the FMI calls and the master) and pythonfmu ones (the cost of
   pythonfmu and fmpy). Ratios: the pythonfmu FMU's time over the native one's (the speed-up),
   and each flavour's time over its own floor; all four runs alternate within each repeat, so
   they see the same machine state; each figure is the median of the per-repeat ratios.
   Peak memory (native FMUs): in a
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
3. The lattice alone: the native method-of-characteristics FMU at its default resolution,
   400 simulated seconds in one fmi2DoStep (no master, no exchange: the target, at least
   10,000x real time, is judged on it), and at 10 ms steps in the plain C host of the tests
   (tests/hosts/fmi_host.c, built for FMI 2.0), beside the native do-nothing FMU with the
   same ports in the same host (the host's own cost: process start, 40,000 calls, the CSV it
   writes).
4. The long lattice study: the whole Appendix plant (tunnel, surge chamber and penstock) by the
   method of characteristics at its default resolution, 400 simulated seconds of the closed
   loop under hydrofmu's master, native and pythonfmu: wall time, simulated seconds per wall
   second, and the native loop's time over the native floor's (target: within 1.5x).
5. The master's two engines (``tools/bench_engine.py``, which runs this part alone): the
   closed loop's cost per step on the fmpy and the native engine against the models'
   arithmetic alone, and the long lattice study on both engines, their results compared to the
   bit.
6. The process's peak resident set size at the end (ru_maxrss, KiB on Linux).

Times are medians of ``--repeats`` runs; every ratio is taken within one repeat.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
import tracemalloc
import zipfile
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import fmpy
import numpy
import pythonfmu
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from pythonfmu import FmuBuilder

import bench_engine as engines  # tools/, beside this file
from hydrofmu import __version__
from hydrofmu.backends.build import build
from hydrofmu.fmu.toolchain import fmi_headers
from hydrofmu.fmu.packing import fmu_path
from hydrofmu.master.cosim import CoSimulation
from hydrofmu.exchange.atomic import atomic_path
from hydrofmu.master.scenario import Event
from hydrofmu.models.base import Model
from hydrofmu.models.conduits.characteristics import Characteristics, CharacteristicsParameters
from hydrofmu.backends.native.build import write_native_fmu
from hydrofmu.params import Parameters
from hydrofmu.registry import REGISTRY, Entry

STEP = 0.01
WARM_UP_STEPS = 10
LOAD_STEP = (Event(1.0, "rotor", "load_change", 0.1),)
GATE_0 = 0.762
SEGMENTS = (10, 20, 50, 100)
LONG_SECONDS = 400.0
LONG_TARGET_RATIO = 1.5
"""the native long study's time over its do-nothing floor's should stay under this"""
LATTICE_TARGET = 10_000.0
"""simulated seconds per wall second the native lattice alone should reach at least"""
MIB = 2 ** 20
FLOOR_SOURCE = Path(__file__).parent / "floor" / "do_nothing.c"
HOST_SOURCE = Path(__file__).parent.parent / "tests" / "hosts" / "fmi_host.c"
FLAVOURS = ("native", "python")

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


@dataclass(frozen=True)
class FloorParameters(Parameters):
    label = "do-nothing floor"


def floor_entry(key: str, identifier: str) -> Entry:
    """A made-up model with the ports of ``key`` that computes nothing (C: do_nothing.c)."""
    model = REGISTRY[key].model
    namespace = {"Parameters": FloorParameters, "inputs": model.inputs,
                 "outputs": model.outputs, "states": (), "has_ode": False,
                 "figure": "none (a benchmark floor)",
                 "feedthrough": {port.name: () for port in model.outputs},
                 "initialize": lambda self, u: (), "derivatives": lambda self, x, u: (),
                 "output": lambda self, x, u: tuple(1.0 for _ in model.outputs)}
    return Entry(f"floor_{key}", type(identifier, (Model,), namespace), identifier,
                 f"Does nothing, with the ports of {key}")


class Floor:
    """Do-nothing FMUs with a model's ports, native and pythonfmu, built once per port
    signature and flavour."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.built: dict[tuple, Path] = {}

    def fmu(self, key: str, flavour: str) -> Path:
        model = REGISTRY[key].model
        signature = (tuple(p.name for p in model.inputs), tuple(p.name for p in model.outputs))
        if (signature, flavour) not in self.built:
            identifier = f"Floor{flavour.title()}{len(self.built)}"
            if flavour == "native":
                target = self.folder / f"{identifier}.fmu"
                write_native_fmu(floor_entry(key, identifier), FloorParameters(), FLOOR_SOURCE,
                                 target)
            else:
                script = self.folder / f"{identifier}.py"
                script.write_text(TRIVIAL.format(name=identifier, inputs=list(signature[0]),
                                                 outputs=list(signature[1])))
                target = FmuBuilder.build_FMU(script, dest=self.folder)
            self.built[(signature, flavour)] = target
        return self.built[(signature, flavour)]

    def fmus(self, kind: Kind, flavour: str) -> dict[str, Path]:
        return {name: self.fmu(key, flavour) for name, key in kind.components.items()}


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


def _ratio(numerators: list[float], denominators: list[float]) -> float:
    """The median of the per-repeat ratios (each taken within one repeat)."""
    return statistics.median(a / b for a, b in zip(numerators, denominators))


def measure_kind(kind: Kind, hydro: dict[str, Path], floor: Floor, seconds: float,
                 repeats: int) -> dict:
    """Both flavours and both floors (alternating runs), and peak memory, of one kind."""
    runs = {**{flavour: (hydro_fmus(hydro[flavour], kind), kind.start_values)
               for flavour in FLAVOURS},
            **{f"{flavour}_floor": (floor.fmus(kind, flavour), {}) for flavour in FLAVOURS}}
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, (fmus, start_values) in runs.items():
            times[name].append(timed_run(fmus, start_values, seconds, kind.events))
    peak, result = traced_peak(runs["native"][0], kind.start_values, seconds, kind.events)
    wall, steps = statistics.median(times["native"]), seconds / STEP
    return {"wiring": "alone" if kind.alone else "closed loop", "components": kind.components,
            "simulated_s_per_wall_s": seconds / wall,
            **{f"{name}_us_per_step": statistics.median(t) / steps * 1e6
               for name, t in times.items()},
            "speed_up": _ratio(times["python"], times["native"]),
            "native_to_floor": _ratio(times["native"], times["native_floor"]),
            "python_to_floor": _ratio(times["python"], times["python_floor"]),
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
                      "segments (hydrofmu/models/conduits/characteristics.py)")


def long_lattice(hydro: dict[str, Path], floor: Floor, repeats: int) -> dict:
    """400 simulated seconds of the closed loop with the Appendix plant's lattices, both
    flavours and the native floor, alternating."""
    segments, why = default_resolution()
    lattice = Characteristics().lattice
    kind = characteristics_loop(segments)
    runs = {"native": hydro_fmus(hydro["native"], kind),
            "python": hydro_fmus(hydro["python"], kind),
            "native_floor": floor.fmus(kind, "native")}
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, fmus in runs.items():
            values = {} if name.endswith("floor") else kind.start_values
            times[name].append(timed_run(fmus, values, LONG_SECONDS, kind.events))
    wall = statistics.median(times["native"])
    ratio = _ratio(times["native"], times["native_floor"])
    return {"simulated_s": LONG_SECONDS, "segments": segments, "resolution": why,
            "tunnel_nodes": lattice.n_tunnel + 1, "penstock_nodes": lattice.n_penstock + 1,
            "lattice_dt_s": lattice.dt, "wall_s": wall,
            "simulated_s_per_wall_s": LONG_SECONDS / wall,
            "python_wall_s": statistics.median(times["python"]),
            "native_floor_wall_s": statistics.median(times["native_floor"]),
            "native_to_floor": ratio,
            "target": f"within {LONG_TARGET_RATIO:g}x of the native floor",
            "target_met": ratio <= LONG_TARGET_RATIO}


def _c_host_wall(host: Path, path: Path, folder: Path, repeats: int) -> float:
    """Median wall time of 400 s at 10 ms steps of one FMU in the plain C host."""
    md = read_model_description(str(path))
    unzipped = folder / path.stem
    zipfile.ZipFile(path).extractall(unzipped)
    plan = folder / f"{path.stem}_plan.txt"
    plan.write_text(f"fmu m {unzipped} {md.coSimulation.modelIdentifier} {md.guid}\n"
                    f"stop {LONG_SECONDS!r} {STEP!r}\n")
    walls = []
    for _ in range(repeats):
        begin = time.perf_counter()
        subprocess.run([str(host), str(plan), str(folder / f"{path.stem}.csv")], check=True,
                       env={})
        walls.append(time.perf_counter() - begin)
    return statistics.median(walls)


def lattice_alone(hydro: Path, floor: Floor, folder: Path, repeats: int) -> dict:
    """The native lattice at its default resolution without a master: 400 s in one fmi2DoStep,
    and at 10 ms steps in the plain C host beside the do-nothing floor there."""
    path = fmu_path("turbine_characteristics", hydro)
    md = read_model_description(str(path))
    one_step = []
    for _ in range(repeats):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), instanceName="lattice",
                        modelIdentifier=md.coSimulation.modelIdentifier)
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        begin = time.perf_counter()
        fmu.doStep(0.0, LONG_SECONDS)
        one_step.append(time.perf_counter() - begin)
        fmu.terminate()
        fmu.freeInstance()
    host = folder / "fmi2_host"
    subprocess.run([shutil.which("cc") or "gcc", "-std=c99", "-O2", f"-I{fmi_headers()}",
                    str(HOST_SOURCE), "-o", str(host), "-ldl", "-lpthread"], check=True)
    stepped = _c_host_wall(host, path, folder, repeats)
    host_floor = _c_host_wall(host, floor.fmu("turbine_characteristics", "native"), folder,
                              repeats)
    one = statistics.median(one_step)
    return {"simulated_s": LONG_SECONDS, "one_step_wall_s": one,
            "one_step_simulated_s_per_wall_s": LONG_SECONDS / one,
            "c_host_10ms_wall_s": stepped, "c_host_10ms_floor_wall_s": host_floor,
            "c_host_10ms_simulated_s_per_wall_s": LONG_SECONDS / stepped,
            "target": f"at least {LATTICE_TARGET:g}x real time in one fmi2DoStep",
            "target_met": LONG_SECONDS / one >= LATTICE_TARGET}


def machine() -> dict:
    return {"cpu_count": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(), "fmpy": fmpy.__version__,
            "pythonfmu": pythonfmu.__version__, "numpy": numpy.__version__,
            "hydrofmu": __version__}


def print_kind(label: str, row: dict) -> None:
    print(f"  {label:28s} {row['native_us_per_step']:8.1f} {row['python_us_per_step']:8.1f} "
          f"{row['native_floor_us_per_step']:8.1f} {row['python_floor_us_per_step']:8.1f} "
          f"{row['speed_up']:7.2f} {row['native_to_floor']:7.2f} {row['python_to_floor']:7.2f} "
          f"{row['peak_traced_mib']:8.2f}", flush=True)


def run_kinds(hydro: dict[str, Path], floor: Floor, seconds: float, repeats: int) -> dict:
    print(f"every FMU kind, {STEP * 1e3:g} ms step, {seconds:g} simulated s, "
          f"median of {repeats}: microseconds per step, native (C) and pythonfmu FMUs and "
          "their do-nothing floors, the speed-up, each flavour over its floor, peak MiB:")
    print(f"  {'':28s} {'native':>8s} {'python':>8s} {'floor C':>8s} {'floor py':>8s} "
          f"{'speedup':>7s} {'C/floor':>7s} {'py/flr':>7s} {'peak':>8s}")
    figures, group = {}, None
    for kind in kinds():
        if kind.group != group:
            group = kind.group
            print(f" {group}")
        figures[kind.label] = measure_kind(kind, hydro, floor, seconds, repeats)
        print_kind(kind.label, figures[kind.label])
    return figures


def run_segments(hydro: Path, seconds: float, repeats: int) -> dict:
    print(f"method of characteristics (native) in the closed loop, by segments, {seconds:g} "
          f"simulated s, median of {repeats}:")
    figures = {}
    for segments in SEGMENTS:
        row = figures[segments] = characteristics_cost(hydro, segments, seconds, repeats)
        print(f"  {segments:4d} segments ({row['nodes']:5d} nodes, dt "
              f"{row['lattice_dt_s'] * 1e3:6.2f} ms) {row['simulated_s_per_wall_s']:8.1f} "
              f"simulated s/s {row['us_per_communication_step']:9.1f} us/step "
              f"{row['ns_per_node_and_lattice_step']:7.1f} ns/node/lattice step", flush=True)
    return figures


def run_long(hydro: dict[str, Path], floor: Floor, repeats: int) -> dict:
    study = long_lattice(hydro, floor, repeats)
    print(f"long lattice study: Appendix plant by the method of characteristics, closed loop, "
          f"{LONG_SECONDS:g} simulated s, median of {repeats}:")
    print(textwrap.fill(study["resolution"], 100, initial_indent="  resolution: ",
                        subsequent_indent="    "))
    print(f"  lattice: tunnel {study['tunnel_nodes']} nodes, penstock {study['penstock_nodes']} "
          f"nodes, dt {study['lattice_dt_s'] * 1e3:.2f} ms")
    print(f"  native: wall {study['wall_s']:.3f} s, {study['simulated_s_per_wall_s']:.0f}x real "
          f"time; native floor {study['native_floor_wall_s']:.3f} s; ratio "
          f"{study['native_to_floor']:.2f} (target: {study['target']}): "
          f"{'met' if study['target_met'] else 'NOT met'}; pythonfmu: wall "
          f"{study['python_wall_s']:.2f} s")
    return study


def run_lattice_alone(hydro: Path, floor: Floor, folder: Path, repeats: int) -> dict:
    alone = lattice_alone(hydro, floor, folder, repeats)
    print(f"the native lattice alone, {LONG_SECONDS:g} simulated s, median of {repeats}: one "
          f"fmi2DoStep {alone['one_step_wall_s'] * 1e3:.2f} ms "
          f"({alone['one_step_simulated_s_per_wall_s']:.0f}x real time; target: "
          f"{alone['target']}: {'met' if alone['target_met'] else 'NOT met'}); 10 ms steps in "
          f"the C host {alone['c_host_10ms_wall_s'] * 1e3:.1f} ms "
          f"({alone['c_host_10ms_simulated_s_per_wall_s']:.0f}x real time), the do-nothing "
          f"FMU there {alone['c_host_10ms_floor_wall_s'] * 1e3:.1f} ms")
    return alone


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
        hydro = {flavour: Path(temp) / flavour for flavour in FLAVOURS}
        floor = Floor(Path(temp))
        keys = sorted({key for kind in kinds() for key in kind.components.values()})
        for flavour in FLAVOURS:
            build(keys, hydro[flavour], backend=flavour)
        figures["kinds"] = run_kinds(hydro, floor, args.seconds, args.repeats)
        figures["characteristics_by_segments"] = run_segments(hydro["native"], args.seconds,
                                                              args.repeats)
        figures["lattice_alone"] = run_lattice_alone(hydro["native"], floor, Path(temp),
                                                     args.repeats)
        figures["long_lattice"] = run_long(hydro, floor, args.repeats)
        print("the master's engines:")
        figures["engines"] = engines.measure(hydro["native"], Path(temp), args.seconds,
                                             args.repeats)
        engines.print_figures(figures["engines"], args.repeats)
    figures["peak_rss_kib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(f"peak resident set size of the process: {figures['peak_rss_kib']} KiB "
          f"({figures['peak_rss_kib'] / 1024:.1f} MiB)")
    with atomic_path(args.json) as temp:
        temp.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
