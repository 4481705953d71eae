"""The whole command against the engine alone: what a user waits for, side by side in one run.

    python tools/bench_command.py [--repeats 5] [--fmu-dir fmus] [--baseline DIR]
                                  [--json out/bench_command.json]

1. Start-up: ``hydrofmu --help``, wall time of the process.
2. ``hydrofmu simulate load_increase`` (Fig. 13 governor, Fig. 2 turbine, rotor; 10 ms steps)
   at 60 s and at 600 s of simulated time, without and with its plot, wall time of the
   process. Per step: (600 s run - 60 s run) / 54,000 steps; the fixed part: the 60 s run less
   its 6,000 steps at that rate (start-up, loading the FMUs, initialisation).
3. The engine alone: the same runs in this process (``CoSimulation.run``, after a warm-up,
   FMUs loaded once), per step the same way: what the command adds per step beyond it is
   the difference of the two per-step figures.
4. The CSV writer on the 600 s run's 60,001 rows: the Python writer (``shortest``, each value
   its ``repr``; what hydrofmu wrote with before the compiled writer) and the compiled one
   (c/shortest.c), each into a new file, and their ratio.

``--baseline DIR`` times a second checkout's command (its ``hydrofmu`` package ahead of any
installed one, e.g. a worktree of an earlier commit) in the same repeats, alternating with this
one's, so that before and after see the same machine. Figures are medians over
``--repeats``; the processes of one repeat run one after the other. Writes the figures as JSON
(atomically).
"""
from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import sys
import time
from contextlib import nullcontext
from pathlib import Path
from tempfile import TemporaryDirectory
from unittest import mock

from hydrofmu.exchange.atomic import atomic_path
from hydrofmu.master import results
from hydrofmu.master.cosim import CoSimulation
from hydrofmu.master.run import scenario_fmus
from hydrofmu.master.scenario import SCENARIO_DIR, load_scenario

SCENARIO = "load_increase"
SHORT, LONG = 60.0, 600.0


def scenario_file(folder: Path, stop_time: float) -> Path:
    """The shipped scenario with another stop time, under its own name."""
    text = (SCENARIO_DIR / f"{SCENARIO}.toml").read_text()
    name = f"{SCENARIO}_{stop_time:g}s"
    text = re.sub(r"^stop_time = .*$", f"stop_time = {stop_time!r}", text, flags=re.M)
    text = re.sub(r"^name = .*$", f'name = "{name}"', text, flags=re.M)
    path = folder / f"{name}.toml"
    path.write_text(text)
    return path


FROM_CHECKOUT = ("import sys\n"
                 "sys.meta_path = [f for f in sys.meta_path if 'editable' not in repr(f)]\n"
                 "sys.path.insert(0, sys.argv.pop(1))\n"
                 "from hydrofmu.cli import main\n"
                 "sys.exit(main(sys.argv[1:]))")
"""``python -c FROM_CHECKOUT DIR ARGUMENTS``: the command of the checkout DIR, not of the
installed hydrofmu (an editable install's finder would otherwise come first)"""


def wall(command: list[str], checkout: str | None = None) -> float:
    """The wall time of ``hydrofmu COMMAND``: the installed one, or the checkout's."""
    launcher = ([sys.executable, "-c", FROM_CHECKOUT, checkout] if checkout
                else [sys.executable, "-m", "hydrofmu"])
    start = time.perf_counter()
    subprocess.run(launcher + command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def per_step(short: float, long: float, step: float) -> tuple[float, float]:
    """(seconds per step, fixed seconds) from the two runs' times."""
    steps_short, steps_long = round(SHORT / step), round(LONG / step)
    rate = (long - short) / (steps_long - steps_short)
    return rate, short - steps_short * rate


def engine_runs(fmu_dir: Path, repeats: int) -> dict[str, float]:
    scenario = load_scenario(SCENARIO)
    times: dict[float, list[float]] = {SHORT: [], LONG: []}
    with CoSimulation(scenario_fmus(scenario, fmu_dir), scenario.start_values()) as simulation:
        simulation.run(SHORT, scenario.step, scenario.events)  # warm-up
        for _ in range(repeats):
            for stop in (SHORT, LONG):
                simulation.reset()
                start = time.perf_counter()
                result = simulation.run(stop, scenario.step, scenario.events)
                times[stop].append(time.perf_counter() - start)
        engine = simulation.engine
    rate, fixed = per_step(statistics.median(times[SHORT]), statistics.median(times[LONG]),
                           scenario.step)
    return {"engine": engine, "run_60_s": statistics.median(times[SHORT]),
            "run_600_s": statistics.median(times[LONG]), "us_per_step": rate * 1e6,
            "fixed_s": fixed, "result": result}


def writer_times(result, folder: Path, repeats: int) -> dict[str, float]:
    """The two writers on the same rows, each into a new file, alternating."""
    def python_writer(*_):
        raise results.EngineUnavailable("the Python writer, for the comparison")

    times: dict[str, list[float]] = {"python": [], "compiled": []}
    for k in range(repeats):
        for name in times:
            path = folder / f"writer_{name}_{k}.csv"
            with (mock.patch.object(results, "engine_library", python_writer)
                  if name == "python" else nullcontext()):
                start = time.perf_counter()
                result.to_csv(path)
                times[name].append(time.perf_counter() - start)
    same = all((folder / f"writer_python_{k}.csv").read_bytes() ==
               (folder / f"writer_compiled_{k}.csv").read_bytes() for k in range(repeats))
    python, compiled = (statistics.median(times[n]) for n in ("python", "compiled"))
    return {"python_s": python, "compiled_s": compiled, "ratio": python / compiled,
            "rows": len(result.time), "same_bytes": same}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--fmu-dir", default="fmus", type=Path)
    parser.add_argument("--baseline", help="another checkout whose command to time beside")
    parser.add_argument("--json", default="out/bench_command.json")
    args = parser.parse_args()
    step = load_scenario(SCENARIO).step
    checkouts = {"this": None} | ({"baseline": str(Path(args.baseline).resolve())}
                                  if args.baseline else {})
    figures: dict = {"command": " ".join(sys.argv), "python": sys.version.split()[0]}
    with TemporaryDirectory() as scratch:
        folder = Path(scratch)
        files = {stop: scenario_file(folder, stop) for stop in (SHORT, LONG)}
        cases = {"help": ["--help"]}
        for stop, path in files.items():
            for plot in (False, True):
                cases[f"simulate {stop:g} s" + ("" if plot else " --no-plot")] = \
                    ["simulate", str(path), "--fmu-dir", str(args.fmu_dir), "--out",
                     str(folder / "out")] + ([] if plot else ["--no-plot"])
        times = {(c, k): [] for c in checkouts for k in cases}
        for checkout, directory in checkouts.items():  # a first run of each: caches warm
            for command in cases.values():
                wall(command, directory)
        for _ in range(args.repeats):
            for case, command in cases.items():
                for checkout, directory in checkouts.items():
                    times[checkout, case].append(wall(command, directory))
        medians = {key: statistics.median(value) for key, value in times.items()}
        engine = engine_runs(args.fmu_dir, args.repeats)
        writer = writer_times(engine.pop("result"), folder, args.repeats)
    print(f"hydrofmu simulate {SCENARIO}, {step * 1e3:g} ms steps; medians of {args.repeats}")
    for checkout in checkouts:
        label = f" [{checkout}: {checkouts[checkout] or 'this checkout'}]"
        print(f"\n{'command' + label:<60} {'wall s':>8}")
        for case in cases:
            print(f"  hydrofmu {case:<48} {medians[checkout, case]:8.3f}")
        figures[checkout] = {case: medians[checkout, case] for case in cases}
        for plot in ("", " --no-plot"):
            rate, fixed = per_step(medians[checkout, f"simulate {SHORT:g} s{plot}"],
                                   medians[checkout, f"simulate {LONG:g} s{plot}"], step)
            beyond = rate * 1e6 - engine["us_per_step"]
            print(f"  per step{plot or ' (with plot)':<14} {rate * 1e6:7.2f} us, fixed part "
                  f"{fixed:.3f} s; beyond the engine: {beyond:.2f} us per step")
            figures[checkout][f"per_step{plot or '_plot'}"] = {
                "us_per_step": rate * 1e6, "fixed_s": fixed, "beyond_engine_us": beyond}
    print(f"\nengine alone ({engine['engine']}): {engine['us_per_step']:.2f} us per step, "
          f"fixed {engine['fixed_s'] * 1e3:.2f} ms (60 s run {engine['run_60_s']:.4f} s, "
          f"600 s run {engine['run_600_s']:.4f} s)")
    print(f"CSV writer, {writer['rows']} rows: Python {writer['python_s']:.3f} s, compiled "
          f"{writer['compiled_s']:.4f} s: {writer['ratio']:.1f}x; same bytes: "
          f"{writer['same_bytes']}")
    figures |= {"engine": engine, "writer": writer}
    with atomic_path(args.json) as temp:
        Path(temp).write_text(json.dumps(figures, indent=2) + "\n")
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
