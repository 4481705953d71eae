"""How long the PNG of a long run takes, drawn whole and through its envelope, side by side.

    python tools/bench_plot.py [--rows 60001] [--repeats 3]

A 600 s run at 10 ms steps has 60,001 rows; each of its series is drawn once as every sample
(what hydrofmu drew before the envelope) and once through hydrofmu.master.plot.envelope (what
it draws), the same figure otherwise; prints the best time of each and their ratio.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path
from tempfile import TemporaryDirectory
from unittest import mock

import numpy as np

from hydrofmu.master import plot
from hydrofmu.master.results import Result

SIGNALS = ["rotor.speed", "governor.gate", "turbine.mech_power", "turbine.head",
           "turbine.flow", "rotor.elec_power"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=60001)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    t = np.linspace(0.0, 600.0, args.rows)
    rng = np.random.default_rng(0)
    columns = [1.0 + 0.05 * np.sin(t / (3.0 + k)) + 1e-3 * rng.standard_normal(len(t))
               for k in range(len(SIGNALS))]
    result = Result(["time", *SIGNALS], np.column_stack([t, *columns]))
    timings = {}
    with TemporaryDirectory() as folder:
        plot.plot_result(result, SIGNALS, Path(folder) / "warm.png")  # matplotlib imported
        for name, drawn in (("every sample", lambda tt, vv, columns=0: (tt, vv)),
                            ("envelope", plot.envelope)):
            best = float("inf")
            for _ in range(args.repeats):
                with mock.patch.object(plot, "envelope", drawn):
                    start = time.perf_counter()
                    plot.plot_result(result, SIGNALS, Path(folder) / "run.png")
                    best = min(best, time.perf_counter() - start)
            timings[name] = best
            print(f"{name:>12}: {best:.3f} s for {len(SIGNALS)} series of {args.rows} rows")
    print(f"ratio: the envelope's PNG in {timings['envelope'] / timings['every sample']:.2f} "
          "of the time")


if __name__ == "__main__":
    main()
