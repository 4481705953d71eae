"""Benchmark: a 200-run parameter study, serial against a 2-worker local dask cluster.

    python tools/bench_sweep.py [--rt 20] [--tr 10] [--workers 2] [--json out/bench_sweep.json]

The study is the Rt x TR grid of the shipped rt_tr_rejection study, refined to 20 x 10 = 200
runs of the 60 s load rejection (Fig. 13 governor, Fig. 2 turbine, 10 ms step). Serial: the
runs one by one in this process (FMUs loaded once, reset between runs, as a worker does), on
the master's fmpy engine and on its native engine (``HYDROFMU_ENGINE``); the dask runs are on
the native engine.
Dask: the same runs on a local cluster of single-threaded worker processes, timed twice: on a
cluster already running (the work itself: shipping the FMUs, loading them once per worker,
the runs), and with the cluster's start-up included (what ``hydrofmu sweep`` costs). The rows
of all must be equal; each speed-up is the fmpy engine's serial wall time over the run's.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from hydrofmu.backends.build import build
from hydrofmu.master.engine_names import ENGINE_VARIABLE
from hydrofmu.exchange.atomic import atomic_path
from hydrofmu.sweep import runner
from hydrofmu.sweep.study import load_study

STUDY = """
name = "bench_rt_tr"
scenario = "load_rejection"
figures = ["peak_overspeed", "peak_head", "settling_time", "phase_margin"]
[grid]
"governor.Rt" = {rt}
"governor.TR" = {tr}
"""


def timed(function, *args, **kwargs):
    start = time.perf_counter()
    value = function(*args, **kwargs)
    return value, time.perf_counter() - start


def same_rows(a: list[dict], b: list[dict]) -> bool:
    def key(row):
        return [("nan" if isinstance(v, float) and v != v else v) for v in row.values()]
    return [key(r) for r in a] == [key(r) for r in b]


def without_engine(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in row.items() if k != "engine"} for row in rows]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rt", type=int, default=20, help="values of Rt in [0.2, 0.6]")
    parser.add_argument("--tr", type=int, default=10, help="values of TR in [2, 10] s")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", type=Path, default=Path("out/bench_sweep.json"))
    args = parser.parse_args()
    from distributed import LocalCluster

    with tempfile.TemporaryDirectory() as temp:
        folder = Path(temp)
        rt = [round(float(v), 6) for v in np.linspace(0.2, 0.6, args.rt)]
        tr = [round(float(v), 6) for v in np.linspace(2.0, 10.0, args.tr)]
        (folder / "study.toml").write_text(STUDY.format(rt=rt, tr=tr))
        study = load_study(folder / "study.toml")
        build(sorted(set(study.scenario.components.values())), folder / "fmus")
        pack = runner.package(study, folder / "fmus")
        os.environ[ENGINE_VARIABLE] = "fmpy"
        by_fmpy, fmpy_wall = timed(runner.run_serial, pack)
        os.environ[ENGINE_VARIABLE] = "native"  # here, and in the workers started from here
        serial, serial_wall = timed(runner.run_serial, pack)
        with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=40) as cluster:
            running, running_wall = timed(runner.run_dask, pack, cluster.scheduler_address)
        started, started_wall = timed(runner.run_dask, pack, workers=args.workers)
    runs = len(study.cases)
    figures = {
        "runs": runs, "workers": args.workers, "cpu_count": os.cpu_count(),
        "simulated_s_per_run": study.scenario.stop_time, "step_s": study.scenario.step,
        "serial_fmpy_engine_wall_s": fmpy_wall, "serial_wall_s": serial_wall,
        "dask_wall_s": running_wall, "dask_with_cluster_start_wall_s": started_wall,
        "speed_up_serial": fmpy_wall / serial_wall, "speed_up": fmpy_wall / running_wall,
        "speed_up_with_cluster_start": fmpy_wall / started_wall,
        "failed_runs": sum(bool(row["error"]) for row in serial),
        "engines": sorted({row["engine"] for row in serial + running + started} - {""}),
        "rows_equal": same_rows(without_engine(by_fmpy), without_engine(serial))
        and same_rows(serial, running) and same_rows(serial, started),
    }
    print(f"{runs}-run study ({study.scenario.stop_time:g} s load rejection each, "
          f"{study.scenario.step * 1e3:g} ms step), {args.workers} workers, "
          f"{os.cpu_count()} cores:")
    print(f"  serial, fmpy engine           {fmpy_wall:7.1f} s  "
          f"({fmpy_wall / runs * 1e3:6.1f} ms per run)")
    print(f"  serial, native engine         {serial_wall:7.1f} s  "
          f"({serial_wall / runs * 1e3:6.1f} ms per run)  speed-up "
          f"{figures['speed_up_serial']:.1f}")
    print(f"  dask, cluster running         {running_wall:7.1f} s  speed-up "
          f"{figures['speed_up']:.1f}")
    print(f"  dask, with cluster start-up   {started_wall:7.1f} s  speed-up "
          f"{figures['speed_up_with_cluster_start']:.1f}")
    print(f"  rows equal: {figures['rows_equal']}, failed runs: {figures['failed_runs']}")
    with atomic_path(args.json) as temp_json:
        temp_json.write_text(json.dumps(figures, indent=2) + "\n")
    return 0 if figures["rows_equal"] else 1


if __name__ == "__main__":
    sys.exit(main())
