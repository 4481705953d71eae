"""Benchmark: what coupling hydrofmu's FMUs to ANDES costs, per simulated second.

    python tools/bench_grid.py [--study kundur_hygov_andes] [--seconds 10] [--repeats 3]
                               [--json out/bench_grid.json]

A shipped validation study (``kundur_hygov_andes``: Kundur's system, one HYGOV, generator 2
tripped at 1 s; ``wecc240_hygov_andes``: the reduced WECC system, 25 HYGOVs, a 3.65 GW trip;
both at 5 ms), shortened to ``--seconds``, these ways in one run:

* ANDES alone: its own HYGOVs in the units' places, one ``TDS.run`` to the end (how ANDES
  users run it, ANDES's own fixed-step loop); and the same with the case's own governors
  there (the replaced TGOV1 of Kundur's; the WECC case's own HYGOV records as ANDES reads
  them);
* ANDES stepped: ANDES with its own HYGOVs advanced by hydrofmu's coupling loop one
  communication step at a time with no FMU (the cost of stepping ANDES from outside);
* ANDES stepped, powers held: the same loop with the units' generators held at their powers
  (no governor, no FMU): ANDES and the exchange alone;
* coupled: hydrofmu's HYGOV FMUs in the loop (``hydrofmu grid``), all units stepped in one
  call into the native engine per communication step.

Each is timed ``--repeats`` times (the best counts; set-up of the case and the power flow
excluded, as it is the same in all); it prints wall time per simulated second, each ratio to
ANDES alone, and the FMU side's cost per unit and step: (coupled - ANDES stepped with the
powers held) / (units x steps): the FMUs stepped, their outputs read and recorded; within it,
the time spent in ``Batch.step`` alone (measured inside the coupled runs).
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
from unittest import mock

from hydrofmu.backends.build import build_fmu
from hydrofmu.grid import coupling
from hydrofmu.master.batch import Batch
from hydrofmu.grid.andes_case import GridCase
from hydrofmu.grid.study import load_grid_study
from hydrofmu.exchange.atomic import atomic_path


def andes_alone(study, hygov: bool = True) -> float:
    """One TDS.run of ANDES with its own HYGOVs on the units' generators (or the case's own
    governors): seconds of wall time."""
    units = study.units
    case = (GridCase(study, [u.generator for u in units], governors=lambda machine_of: [
        coupling.andes_device(u, coupling.andes_of(u, *machine_of(u.generator)))
        for u in units]) if hygov else GridCase(study, []))
    start = time.perf_counter()
    case.advance(int(round(study.stop_time / study.step)))
    return time.perf_counter() - start


def andes_held(study) -> float:
    """ANDES stepped one communication step at a time with the units' generators' powers held
    (no governor there, no FMU): the coupled loop's exchange with ANDES (a speed read and a
    power set per unit and step), without the FMUs. Seconds of wall time."""
    case = GridCase(study, [u.generator for u in study.units])
    generators = [case.idx(u.generator) for u in study.units]
    powers = [case.mechanical_power(g) for g in generators]
    start = time.perf_counter()
    for _ in range(int(round(study.stop_time / study.step))):
        for generator, power in zip(generators, powers):
            case.speed(generator)
            case.set_mechanical_power(generator, power)
        case.advance(1)
    return time.perf_counter() - start


def timed_loop(study, fmu_dir, andes_models: bool, stepping: list | None = None) -> float:
    """hydrofmu's coupling loop, its stepping timed (set-up excluded through ``progress``);
    ``stepping`` gets the wall time spent in the units' ``Batch.step`` calls."""
    marks = []

    def progress(fraction):
        marks.append(time.perf_counter())

    real_step = Batch.step

    def timed_step(batch, *arguments):
        start = time.perf_counter()
        real_step(batch, *arguments)
        spent.append(time.perf_counter() - start)

    spent: list[float] = []
    with mock.patch.object(Batch, "step", timed_step):
        coupling.run_grid(study, fmu_dir, andes_models=andes_models, progress=progress)
    n = len(marks)  # from the end of the first step to the end of the last: n - 1 steps
    if stepping is not None:
        stepping.append(sum(spent[1:]))  # the same steps
    return (marks[-1] - marks[0]) * n / (n - 1)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--study", default="kundur_hygov_andes",
                        choices=("kundur_hygov_andes", "wecc240_hygov_andes"))
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", type=Path, default=Path("out/bench_grid.json"))
    args = parser.parse_args()
    study = dataclasses.replace(load_grid_study(args.study), stop_time=args.seconds)
    stepping: list[float] = []
    with tempfile.TemporaryDirectory(prefix="hydrofmu_bench_grid_") as fmu_dir:
        build_fmu("hygov", fmu_dir)
        best = {"ANDES alone (one TDS.run)": min(andes_alone(study)
                                                 for _ in range(args.repeats)),
                "ANDES alone, case's own": min(andes_alone(study, hygov=False)
                                               for _ in range(args.repeats)),
                "ANDES stepped by hydrofmu": min(timed_loop(study, fmu_dir, True)
                                                 for _ in range(args.repeats)),
                "ANDES stepped, powers held": min(andes_held(study)
                                                  for _ in range(args.repeats)),
                "coupled (HYGOV FMUs)": min(timed_loop(study, fmu_dir, False, stepping)
                                            for _ in range(args.repeats))}
    alone = best["ANDES alone (one TDS.run)"]
    steps = int(round(study.stop_time / study.step))
    units = len(study.units)
    per_unit = (best["coupled (HYGOV FMUs)"] - best["ANDES stepped, powers held"]) / (units * steps)
    in_batch = min(stepping) / (units * steps)
    print(f"{args.study}, {units} units, {args.seconds:g} s at {study.step * 1e3:g} ms "
          f"({steps} steps), best of {args.repeats}")
    print(f"{'run':28s} {'s per simulated s':>18s} {'ms per step':>12s} {'vs ANDES alone':>15s}")
    for name, seconds in best.items():
        print(f"{name:28s} {seconds / args.seconds:18.3f} {seconds / steps * 1e3:12.3f} "
              f"{seconds / alone:15.3f}")
    print(f"FMU side: {per_unit * 1e6:.1f} us per unit and step (coupled - ANDES stepped with "
          f"the powers held); of it the FMUs' stepping (Batch.step, one call into the native "
          f"engine a step for all units): {in_batch * 1e6:.2f} us per unit and step")
    record = {"study": args.study, "seconds": args.seconds, "step": study.step,
              "units": units, "repeats": args.repeats, "wall_seconds": best,
              "fmu_side_us_per_unit_and_step": per_unit * 1e6,
              "batch_step_us_per_unit_and_step": in_batch * 1e6,
              "machine": platform.platform(), "python": sys.version.split()[0],
              "command": " ".join(sys.argv)}
    with atomic_path(args.json) as temp:
        temp.write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
