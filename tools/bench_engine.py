"""Benchmark: the master's two engines side by side, and the models' arithmetic alone.

    python tools/bench_engine.py [--seconds 60] [--repeats 5] [--json out/bench_engine.json]

1. The closed loop (Fig. 13 governor, Fig. 2 turbine, isolated rotor; the 0.1 pu load
   increase at t = 1 s, 10 ms communication step), ``--seconds`` simulated, as native FMUs
   under hydrofmu's master on the fmpy engine and on the native engine (wall time of
   ``CoSimulation.run`` after a warm-up run; loading and instantiation excluded), and the
   models' arithmetic alone: each of the three FMUs' fmi2DoStep called the same number of times
   from a plain C loop (tools/floor/step_loop.c; no master, no exchange, no recording), their
   times summed. Figures: microseconds per communication step, the fmpy engine's time over the
   native engine's, the native engine's over the arithmetic (aims: within 10x of the
   arithmetic, under 1 us per step).
2. The long lattice study: the Appendix plant by the method of characteristics in the same
   closed loop, 400 simulated seconds at 10 ms, on both engines.
3. External stepping (``CoSimulation.start``/``step``, as the grid coupling and any Python
   master drive a plant): the closed loop stepped from Python, its load set at every step, on
   the fmpy engine and on the native engine, and :data:`BATCH` such plants in one
   ``Batch.step`` per communication step against the same plants each stepped alone on the
   fmpy engine: microseconds per communication step and plant, and their ratios.

The runs of one repeat alternate, so they see the same machine; each figure is the median over
``--repeats``, each ratio the median of the per-repeat ratios. Both engines' results are
compared to the bit. Prints a table; writes the figures, the machine and the command line as
JSON (atomically).
"""
from __future__ import annotations

import argparse
import ctypes
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

from hydrofmu import __version__
from hydrofmu.backends.build import build
from hydrofmu.fmu.toolchain import fmi_headers
from hydrofmu.fmu.packing import fmu_path
from hydrofmu.master.cosim import CoSimulation
from hydrofmu.exchange.atomic import atomic_path
from hydrofmu.master.scenario import Event

STEP = 0.01
WARM_UP_STEPS = 10
LOAD_STEP = (Event(1.0, "rotor", "load_change", 0.1),)
GATE_0 = 0.762
LONG_SECONDS = 400.0
STEP_LOOP = Path(__file__).parent / "floor" / "step_loop.c"
LOOPS = {"closed loop": {"governor": "governor_mechanical", "turbine": "turbine_inelastic",
                         "rotor": "rotor_isolated"},
         "long lattice": {"governor": "governor_mechanical", "turbine": "turbine_characteristics",
                          "rotor": "rotor_isolated"}}
START_VALUES = {"governor": {"gate_0": GATE_0}}
BATCH = 10
"""plants stepped together in part 3"""


def step_loop(folder: Path) -> ctypes.CDLL:
    """tools/floor/step_loop.c, compiled."""
    library = folder / "step_loop.so"
    subprocess.run(["cc", "-std=c99", "-O2", "-shared", "-fPIC", f"-I{fmi_headers()}",
                    str(STEP_LOOP), "-o", str(library)], check=True)
    loop = ctypes.CDLL(str(library))
    loop.hf_time_steps.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long,
                                   ctypes.c_double]
    loop.hf_time_steps.restype = ctypes.c_double
    return loop


def engine_run(fmus, seconds: float, engine: str):
    """(wall time of ``run``, the result), after a warm-up run."""
    with CoSimulation(fmus, START_VALUES, engine=engine) as simulation:
        simulation.run(STEP * WARM_UP_STEPS, STEP)
    with CoSimulation(fmus, START_VALUES, engine=engine) as simulation:
        begin = time.perf_counter()
        result = simulation.run(seconds, STEP, LOAD_STEP)
        return time.perf_counter() - begin, result


def arithmetic(fmus, seconds: float, loop: ctypes.CDLL) -> float:
    """The summed wall time of each FMU's fmi2DoStep, called seconds / STEP times in C."""
    steps = int(round(seconds / STEP))
    total = 0.0
    with CoSimulation(fmus, START_VALUES, engine="fmpy") as simulation:
        simulation.start(0.0, seconds)
        for component in simulation._components.values():  # the loaded instances
            do_step = ctypes.cast(component.fmu.dll.fmi2DoStep, ctypes.c_void_p).value
            wall = loop.hf_time_steps(component.fmu.component, do_step, steps, STEP)
            if wall < 0:
                raise RuntimeError(f"{component.name}: fmi2DoStep failed in the C loop")
            total += wall
    return total


def median_ratio(times: dict[str, list[float]], over: str, under: str) -> float:
    """The median of the per-repeat ratios times[over] / times[under]."""
    return statistics.median(a / b for a, b in zip(times[over], times[under]))


def closed_loop(fmus, seconds: float, repeats: int, loop: ctypes.CDLL) -> dict:
    times: dict[str, list[float]] = {"fmpy": [], "native": [], "arithmetic": []}
    identical = True
    for _ in range(repeats):
        wall_fmpy, by_fmpy = engine_run(fmus, seconds, "fmpy")
        wall_native, natively = engine_run(fmus, seconds, "native")
        times["fmpy"].append(wall_fmpy)
        times["native"].append(wall_native)
        times["arithmetic"].append(arithmetic(fmus, seconds, loop))
        identical &= by_fmpy.data.tobytes() == natively.data.tobytes()
    steps = seconds / STEP
    return {"simulated_s": seconds, "steps": steps,
            **{f"{name}_us_per_step": statistics.median(t) / steps * 1e6
               for name, t in times.items()},
            "fmpy_to_native": median_ratio(times, "fmpy", "native"),
            "native_to_arithmetic": median_ratio(times, "native", "arithmetic"),
            "identical": identical}


def long_lattice(fmus, repeats: int) -> dict:
    times: dict[str, list[float]] = {"fmpy": [], "native": []}
    identical = True
    for _ in range(repeats):
        wall_fmpy, by_fmpy = engine_run(fmus, LONG_SECONDS, "fmpy")
        wall_native, natively = engine_run(fmus, LONG_SECONDS, "native")
        times["fmpy"].append(wall_fmpy)
        times["native"].append(wall_native)
        identical &= by_fmpy.data.tobytes() == natively.data.tobytes()
    return {"simulated_s": LONG_SECONDS,
            **{f"{name}_wall_s": statistics.median(t) for name, t in times.items()},
            "native_simulated_s_per_wall_s": LONG_SECONDS / statistics.median(times["native"]),
            "fmpy_to_native": median_ratio(times, "fmpy", "native"),
            "identical": identical}


def stepped_from_outside(simulations, seconds: float, batch: bool) -> tuple[float, list]:
    """(wall seconds per step and plant, every plant's outputs at the end): each started and
    stepped ``seconds / STEP`` times from Python, its load set at every step."""
    from hydrofmu.master.batch import Batch

    for s in simulations:
        s.start(0.0, seconds)
    together = Batch(simulations)
    steps = int(round(seconds / STEP))
    begin = time.perf_counter()
    for n in range(steps):
        load = {"rotor.load_change": 0.1 if n * STEP >= 1.0 else 0.0}
        if batch:
            together.step(n * STEP, STEP, [load] * len(simulations))
        else:
            for s in simulations:
                s.step(n * STEP, STEP, load)
    wall = time.perf_counter() - begin
    return wall / steps / len(simulations), [s.outputs().tobytes() for s in simulations]


def external_stepping(fmus, seconds: float, repeats: int) -> dict:
    """Part 3: one plant on each engine, and BATCH plants together or one by one."""
    times: dict[str, list[float]] = {"fmpy": [], "native": [], "fmpy_each": [],
                                     "native_batch": []}
    identical = True
    runs = {"fmpy": ("fmpy", 1, False), "native": ("native", 1, False),
            "fmpy_each": ("fmpy", BATCH, False), "native_batch": ("native", BATCH, True)}
    for _ in range(repeats):
        outputs = {}
        for name, (engine, count, batch) in runs.items():
            simulations = [CoSimulation(fmus, START_VALUES, engine=engine)
                           for _ in range(count)]
            try:
                wall, outputs[name] = stepped_from_outside(simulations, seconds, batch)
            finally:
                for s in simulations:
                    s.close()
            times[name].append(wall)
        identical &= outputs["fmpy"] == outputs["native"] and \
            outputs["fmpy_each"] == outputs["native_batch"]
    return {"simulated_s": seconds, "plants_in_batch": BATCH,
            **{f"{name}_us_per_step_and_plant": statistics.median(t) * 1e6
               for name, t in times.items()},
            "fmpy_to_native": median_ratio(times, "fmpy", "native"),
            "fmpy_each_to_native_batch": median_ratio(times, "fmpy_each", "native_batch"),
            "identical": identical}


def measure(fmu_dir: Path, folder: Path, seconds: float, repeats: int) -> dict:
    """The three parts, with the native FMUs of ``fmu_dir`` (built by ``hydrofmu build``)."""
    fmus = {label: {name: fmu_path(key, fmu_dir) for name, key in loop.items()}
            for label, loop in LOOPS.items()}
    loop = step_loop(folder)
    return {"closed_loop": closed_loop(fmus["closed loop"], seconds, repeats, loop),
            "long_lattice": long_lattice(fmus["long lattice"], max(1, repeats // 2)),
            "external_stepping": external_stepping(fmus["closed loop"], seconds, repeats)}


def print_figures(figures: dict, repeats: int) -> None:
    closed, lattice = figures["closed_loop"], figures["long_lattice"]
    print(f"closed loop (Fig. 13 + Fig. 2 + rotor), {closed['simulated_s']:g} s at "
          f"{STEP * 1e3:g} ms, median of {repeats}:")
    print(f"  fmpy engine     {closed['fmpy_us_per_step']:8.2f} us per step")
    print(f"  native engine   {closed['native_us_per_step']:8.2f} us per step   "
          f"fmpy / native {closed['fmpy_to_native']:6.1f}x")
    print(f"  arithmetic      {closed['arithmetic_us_per_step']:8.2f} us per step   "
          f"native / arithmetic {closed['native_to_arithmetic']:5.2f}x (aim: within 10x, "
          "under 1 us)")
    print(f"  results identical to the bit: {closed['identical']}")
    print(f"long lattice (method of characteristics), {LONG_SECONDS:g} s:")
    print(f"  fmpy engine     {lattice['fmpy_wall_s']:8.3f} s")
    print(f"  native engine   {lattice['native_wall_s']:8.3f} s   fmpy / native "
          f"{lattice['fmpy_to_native']:6.1f}x, "
          f"{lattice['native_simulated_s_per_wall_s']:.0f} simulated s per wall s")
    print(f"  results identical to the bit: {lattice['identical']}")
    outside = figures["external_stepping"]
    print(f"closed loop stepped from outside (CoSimulation.step), {outside['simulated_s']:g} s, "
          "per step and plant:")
    print(f"  fmpy engine     {outside['fmpy_us_per_step_and_plant']:8.2f} us")
    print(f"  native engine   {outside['native_us_per_step_and_plant']:8.2f} us   fmpy / native "
          f"{outside['fmpy_to_native']:6.1f}x")
    print(f"  {BATCH} plants, fmpy one by one {outside['fmpy_each_us_per_step_and_plant']:8.2f} us,"
          f" native Batch {outside['native_batch_us_per_step_and_plant']:.2f} us   "
          f"{outside['fmpy_each_to_native_batch']:.1f}x")
    print(f"  results identical to the bit: {outside['identical']}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path, default=Path("out/bench_engine.json"))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as temp:
        folder = Path(temp)
        keys = sorted({key for loop in LOOPS.values() for key in loop.values()})
        build(keys, folder / "fmus")
        figures = measure(folder / "fmus", folder, args.seconds, args.repeats)
    print_figures(figures, args.repeats)
    figures.update({"machine": {"platform": platform.platform(),
                                "python": platform.python_version(),
                                "cpu_count": os.cpu_count(), "hydrofmu": __version__},
                    "command": " ".join(sys.argv),
                    "date": datetime.now(timezone.utc).isoformat(timespec="seconds")})
    with atomic_path(args.json) as temp_json:
        temp_json.write_text(json.dumps(figures, indent=2) + "\n")
    return 0 if figures["closed_loop"]["identical"] and figures["long_lattice"]["identical"] \
        else 1


if __name__ == "__main__":
    sys.exit(main())
