"""Benchmark: what coupling hydrofmu's FMUs to ANDES costs, per simulated second.

    python tools/bench_grid.py [--seconds 10] [--repeats 3] [--json out/bench_grid.json]

The shipped validation study kundur_hygov_andes (Kundur's system, generator 2 tripped at 1 s,
5 ms), shortened to ``--seconds``, three ways in one run:

* ANDES alone: its own HYGOV on generator 3, one ``TDS.run`` to the end (how ANDES users run
  it, ANDES's own fixed-step loop); and the same with the case's own TGOV1 there;
* ANDES stepped: the same, advanced by hydrofmu's coupling loop one communication step at a
  time with no FMU (the cost of stepping ANDES from outside);
* coupled: hydrofmu's HYGOV FMU in the loop (``hydrofmu grid``).

Each is timed ``--repeats`` times (the best counts; set-up of the case and the power flow
excluded, as it is the same in all three); it prints wall time per simulated second and each
ratio to ANDES alone.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import sys
import tempfile
import time
from pathlib import Path

from hydrofmu.backends.build import build_fmu
from hydrofmu.grid import coupling
from hydrofmu.grid.andes_case import GridCase
from hydrofmu.grid.study import load_grid_study
from hydrofmu.exchange.atomic import atomic_path


def andes_alone(study, hygov: bool = True) -> float:
    """One TDS.run of ANDES with its own HYGOV on the unit's generator (or the case's own
    TGOV1): seconds of wall time."""
    unit = study.units[0]
    case = (GridCase(study, [unit.generator], governors=lambda k_of: [
        coupling.andes_hygov_device(unit, coupling.andes_of(unit, k_of(unit.generator)))])
            if hygov else GridCase(study, []))
    start = time.perf_counter()
    case.advance(int(round(study.stop_time / study.step)))
    return time.perf_counter() - start


def timed_loop(study, fmu_dir, andes_models: bool) -> float:
    """hydrofmu's coupling loop, its stepping timed (set-up excluded through ``progress``)."""
    marks = []

    def progress(fraction):
        marks.append(time.perf_counter())

    coupling.run_grid(study, fmu_dir, andes_models=andes_models, progress=progress)
    n = len(marks)  # from the end of the first step to the end of the last: n - 1 steps
    return (marks[-1] - marks[0]) * n / (n - 1)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", type=Path, default=Path("out/bench_grid.json"))
    args = parser.parse_args()
    study = dataclasses.replace(load_grid_study("kundur_hygov_andes"), stop_time=args.seconds)
    with tempfile.TemporaryDirectory(prefix="hydrofmu_bench_grid_") as fmu_dir:
        build_fmu("hygov", fmu_dir)
        best = {"ANDES alone (one TDS.run)": min(andes_alone(study)
                                                 for _ in range(args.repeats)),
                "ANDES alone, case's TGOV1": min(andes_alone(study, hygov=False)
                                                 for _ in range(args.repeats)),
                "ANDES stepped by hydrofmu": min(timed_loop(study, fmu_dir, True)
                                                 for _ in range(args.repeats)),
                "coupled (HYGOV FMU)": min(timed_loop(study, fmu_dir, False)
                                           for _ in range(args.repeats))}
    alone = best["ANDES alone (one TDS.run)"]
    steps = int(round(study.stop_time / study.step))
    print(f"kundur_hygov_andes, {args.seconds:g} s at {study.step * 1e3:g} ms ({steps} steps), "
          f"best of {args.repeats}")
    print(f"{'run':28s} {'s per simulated s':>18s} {'ms per step':>12s} {'vs ANDES alone':>15s}")
    for name, seconds in best.items():
        print(f"{name:28s} {seconds / args.seconds:18.3f} {seconds / steps * 1e3:12.3f} "
              f"{seconds / alone:15.3f}")
    record = {"study": "kundur_hygov_andes", "seconds": args.seconds, "step": study.step,
              "repeats": args.repeats, "wall_seconds": best,
              "machine": platform.platform(), "python": sys.version.split()[0],
              "command": " ".join(sys.argv)}
    with atomic_path(args.json) as temp:
        temp.write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
