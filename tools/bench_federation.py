"""What a HELICS federation costs per communication step, against the same run in one process.

    python tools/bench_federation.py [--repeats 3] [--fmu-dir fmus] [--core-types zmq,tcp,ipc]
                                     [--json out/bench_federation.json]

1. The closed loop (``load_increase``: Fig. 13 governor, Fig. 2 turbine, rotor; 10 ms steps)
   in one process (``hydrofmu simulate --no-plot``), as 3 federates (governor, turbine,
   rotor) and as 2 (the plant, governor and turbine, and the rotor: a plant and its grid),
   on a broker in this process, for each core type.
2. ``kundur_hygov_andes`` (5 ms steps): ``hydrofmu grid --no-plot`` against ``hydrofmu grid
   --federation --no-plot`` (the grid federate, one unit federate and their broker), for
   each core type.

Each figure is the wall time of the processes, run at two stop times: per step = (long run -
short run) / the steps between them, so that start-up (Python, the FMUs, ANDES and its case,
joining the federation) cancels. Medians over ``--repeats``; one configuration after another
within a repeat, so that all see the same machine. Writes the figures as JSON (atomically).
"""
from __future__ import annotations

import argparse
import itertools
import json
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path
from tempfile import TemporaryDirectory

import helics

from hydrofmu.exchange.atomic import atomic_path
from hydrofmu.federation.link import LOOPBACK, free_port, start_broker
from hydrofmu.grid.study import find_grid_study
from hydrofmu.master.scenario import SCENARIO_DIR

LOOP = {"short": 20.0, "long": 60.0, "step": 0.01}
GRID = {"short": 2.0, "long": 6.0, "step": 0.005}
THREE = {"governor": (["governor"], ["governor.speed=rotor/rotor.speed"]),
         "turbine": (["turbine"], ["turbine.gate=governor/governor.gate",
                                   "turbine.speed=rotor/rotor.speed"]),
         "rotor": (["rotor"], ["rotor.mech_power=turbine/turbine.mech_power"])}
TWO = {"plant": (["governor", "turbine"], ["governor.speed=rotor/rotor.speed",
                                           "turbine.speed=rotor/rotor.speed"]),
       "rotor": (["rotor"], ["rotor.mech_power=plant/turbine.mech_power"])}


_PORTS = itertools.cycle(range(27000, 29000, 20))


def next_port() -> int:
    """A free broker port, each run another (one just closed may linger)."""
    return free_port(LOOPBACK, next(_PORTS))


def hydrofmu(*arguments) -> list[str]:
    return [sys.executable, "-m", "hydrofmu", *map(str, arguments)]


def wall(commands: list[list[str]]) -> float:
    """Seconds from starting the processes together until the last has exited (each must
    succeed)."""
    start = time.perf_counter()
    processes = [subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                  text=True) for c in commands]
    errors = [p.communicate()[1] for p in processes]
    elapsed = time.perf_counter() - start
    for command, process, error in zip(commands, processes, errors):
        if process.returncode:
            raise SystemExit(f"{' '.join(command)}: exit {process.returncode}\n{error}")
    return elapsed


def scenario_command(stop: float, fmu_dir: Path, out: Path) -> list[str]:
    path = out / f"load_increase_{stop:g}.toml"
    text = (SCENARIO_DIR / "load_increase.toml").read_text()
    path.write_text(re.sub(r"^stop_time = .*$", f"stop_time = {stop!r}", text, flags=re.M))
    return hydrofmu("simulate", path, "--no-plot", "--fmu-dir", fmu_dir, "--out", out)


def federation_loop(split: dict, stop: float, core_type: str, fmu_dir: Path,
                    out: Path) -> float:
    port = next_port()
    broker = start_broker(helics, len(split), core_type, LOOPBACK, port)
    try:
        commands = []
        for name, (components, subscriptions) in split.items():
            command = hydrofmu("federate", "load_increase", "--name", name, "--components",
                               ",".join(components), "--broker", f"{LOOPBACK}:{port}",
                               "--core-type", core_type, "--stop-time", stop, "--fmu-dir",
                               fmu_dir, "--out", out)
            for subscription in subscriptions:
                command += ["--subscribe", subscription]
            commands.append(command)
        return wall(commands)
    finally:
        helics.helicsBrokerWaitForDisconnect(broker, 10_000)
        helics.helicsBrokerDisconnect(broker)
        helics.helicsBrokerFree(broker)


def grid_study(stop: float, out: Path) -> Path:
    path = out / f"kundur_{stop:g}.toml"
    text = find_grid_study("kundur_hygov_andes").read_text()
    path.write_text(re.sub(r"^stop_time = .*$", f"stop_time = {stop!r}", text, flags=re.M))
    return path


def grid_run(stop: float, core_type: str | None, fmu_dir: Path, out: Path) -> float:
    command = hydrofmu("grid", grid_study(stop, out), "--no-plot", "--fmu-dir", fmu_dir,
                       "--out", out)
    if core_type:
        command += ["--federation", "--core-type", core_type]
        if core_type != "ipc":  # ipc has no port
            command += ["--broker-port", str(next_port())]
    return wall([command])


def per_step(run, times: dict) -> float:
    """[us] (long run - short run) / the steps between them."""
    return (run(times["long"]) - run(times["short"])) / (
        (times["long"] - times["short"]) / times["step"]) * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--fmu-dir", default="fmus")
    parser.add_argument("--core-types", default="zmq,tcp,ipc")
    parser.add_argument("--json", default="out/bench_federation.json")
    args = parser.parse_args()
    fmu_dir = Path(args.fmu_dir).resolve()
    core_types = args.core_types.split(",")
    runs: dict[str, list[float]] = {}
    with TemporaryDirectory() as folder:
        out = Path(folder)
        configurations = {"closed loop, one process": lambda s: wall(
            [scenario_command(s, fmu_dir, out)])}
        for core in core_types:
            configurations[f"closed loop, 3 federates, {core}"] = (
                lambda s, c=core: federation_loop(THREE, s, c, fmu_dir, out))
            configurations[f"closed loop, 2 federates, {core}"] = (
                lambda s, c=core: federation_loop(TWO, s, c, fmu_dir, out))
        grid = {"kundur_hygov_andes, one process": lambda s: grid_run(s, None, fmu_dir, out)}
        for core in core_types:
            grid[f"kundur_hygov_andes, federation, {core}"] = (
                lambda s, c=core: grid_run(s, c, fmu_dir, out))
        for repeat in range(args.repeats):
            for name, run in configurations.items():
                runs.setdefault(name, []).append(per_step(run, LOOP))
            for name, run in grid.items():
                runs.setdefault(name, []).append(per_step(run, GRID))
            print(f"repeat {repeat + 1} of {args.repeats} done", file=sys.stderr)
    figures = {name: statistics.median(values) for name, values in runs.items()}
    loop, kundur = (figures["closed loop, one process"],
                    figures["kundur_hygov_andes, one process"])
    print(f"{'per communication step (median of ' + str(args.repeats) + ')':<44} "
          f"{'us':>9} {'added':>9}")
    for name, value in figures.items():
        base = kundur if name.startswith("kundur") else loop
        print(f"{name:<44} {value:9.1f} {value - base:9.1f}")
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(args.json) as temp:
        Path(temp).write_text(json.dumps({"per_step_us": figures,
                                          "repeats": args.repeats}, indent=2))


if __name__ == "__main__":
    main()
