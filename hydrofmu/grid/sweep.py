"""Grid studies over many cases: a grid of the units' parameters and a list of contingencies,
each combination one run of a grid study (``hydrofmu sweep FILE``), on dask or one by one::

    name = "kundur_trips"
    grid_study = "kundur_surge_tank"     # a shipped grid study, or a file beside this one
    stop_time = 20.0                     # optional: the grid study's own otherwise
    figures = ["frequency_nadir", "nadir_time", "largest_power_swing", "lowest_tank_level"]

    [grid]                               # optional: UNIT.COMPONENT.PARAMETER = [values]
    "hydro3.governor.Rt" = [0.3, 0.4]

    [trips]                              # each generator tripped in turn, one run each
    model = "GENROU"
    devs = [1, 2, 4]                     # ANDES idx, or machines "BUS ID" of a PSS/E case
    t = 1.0

    [[contingencies]]                    # and/or any ANDES events, as a grid study's
    name = "line 8"
    events = [{ device = "Toggle", model = "Line", dev = "Line_8", t = 1.0 }]

Each run replaces the grid study's events by its contingency's and its units' parameters by
the grid's values. A run that fails gives a row with its error (ANDES's power flow, a unit
that cannot hold its generator's power); the study goes on. Each dask worker process runs its
cases one after the other, with its own ANDES; the FMUs travel to the workers as bytes.

The figures (:data:`GRID_MEASURES`): the frequency nadir (the lowest mean speed of the
generators in service) and its time, the largest swing of a unit's mechanical power, and the
lowest surge tank level of the units that have one.
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..exchange.atomic import atomic_path
from ..exchange.toml import read_toml, reject_unknown_keys
from ..fmu.packing import fmu_path
from ..master.results import Result
from ..params import ParameterError
from ..registry import REGISTRY
from ..sweep.measures import Measure
from ..sweep import SweepOutput, run_study
from .study import EVENT_DEVICES, GridStudy, _event, _number, load_grid_study


def _in_service(result: Result) -> np.ndarray:
    speeds = np.column_stack([result[n] for n in result.names if n.startswith("omega_")])
    return speeds[:, speeds[0] > 0]  # a generator out of service has speed 0


def _mean_speed(result: Result) -> np.ndarray:
    return _in_service(result).mean(axis=1)


def _units_columns(result: Result, port: str) -> list[np.ndarray]:
    return [result[n] for n in result.names if n.endswith(f".{port}")
            and not n.startswith("omega_")]


def _largest_swing(result: Result) -> float:
    powers = _units_columns(result, "mech_power")
    return float(max(np.ptp(p) for p in powers)) if powers else math.nan


def _lowest_tank_level(result: Result) -> float:
    levels = _units_columns(result, "tank_level")
    return float(min(level.min() for level in levels)) if levels else math.nan


GRID_MEASURES: dict[str, Measure] = {
    "frequency_nadir": Measure("pu", "lowest mean speed of the generators in service (the "
                               "system frequency, pu of nominal)",
                               lambda result: float(_mean_speed(result).min())),
    "nadir_time": Measure("s", "when the mean speed is lowest",
                          lambda result: float(result.time[np.argmin(_mean_speed(result))])),
    "largest_power_swing": Measure("pu", "largest peak-to-peak swing of a unit's mechanical "
                                   "power (machine base)", _largest_swing),
    "lowest_tank_level": Measure("pu", "lowest surge tank level of the units that have one "
                                 "(empty if none has)", _lowest_tank_level),
}
"""figure name -> how it is computed from a grid run's result, in the table's order"""


@dataclass(frozen=True)
class Contingency:
    name: str
    events: tuple[dict[str, Any], ...]


@dataclass(frozen=True)
class GridSweepCase:
    index: int
    values: dict[str, Any]
    """``unit.component.parameter`` -> value, and ``contingency`` -> its name"""
    contingency: Contingency


@dataclass(frozen=True)
class GridSweep:
    name: str
    description: str
    study: GridStudy
    parameters: tuple[str, ...]
    """the table's case columns: the swept keys, then ``contingency``"""
    cases: tuple[GridSweepCase, ...]
    figures: tuple[str, ...]

    def case_study(self, case: GridSweepCase) -> GridStudy:
        """The grid study of one run: the case's events and unit parameters in place."""
        units = []
        for unit in self.study.units:
            parameters = {c: dict(v) for c, v in unit.parameters.items()}
            for key, value in case.values.items():
                if key.count(".") == 2 and key.split(".")[0] == unit.name:
                    _, component, name = key.split(".")
                    parameters.setdefault(component, {})[name] = value
            units.append(dataclasses.replace(unit, parameters=parameters))
        return dataclasses.replace(self.study, units=tuple(units),
                                   events=case.contingency.events)


def _swept(path: Path, study: GridStudy, table: dict) -> tuple[tuple[str, ...], list[dict]]:
    units = {u.name: u for u in study.units}
    keys, axes = [], []
    for key, values in table.items():
        parts = key.split(".")
        where = f"{path}: [grid] {key!r}"
        if len(parts) != 3 or parts[0] not in units or parts[1] not in units[parts[0]].components:
            raise ParameterError(f"{where}: expected UNIT.COMPONENT.PARAMETER of a unit of "
                                 f"{study.name} with components ({', '.join(units)})")
        unit = units[parts[0]]
        if unit.andes_hygov is not None or unit.matched_record is not None:
            raise ParameterError(f"{where}: unit {unit.name} takes its parameters from ANDES's "
                                 "HYGOV; sweep a unit given by components or a plant")
        model = REGISTRY[unit.components[parts[1]]].model
        known = [f.name for f, _ in model.Parameters.fields()]
        if parts[2] not in known:
            raise ParameterError(f"{where}: {parts[2]!r} is not a parameter of "
                                 f"{model.__name__}; expected one of {', '.join(known)}")
        if not isinstance(values, list) or not values:
            raise ParameterError(f"{where} = {values!r}: expected a non-empty list of numbers")
        axis = [_number(f"{where}", v) for v in values]
        for v in axis:  # every value within its range, as a study's are checked
            try:
                model.Parameters(**{**unit.parameters.get(parts[1], {}), parts[2]: v})
            except (ParameterError, TypeError) as error:
                raise ParameterError(f"{where} = {v!r}: {error}") from None
        keys.append(key)
        axes.append(axis)
    return tuple(keys), [dict(zip(keys, combination)) for combination in
                         itertools.product(*axes)]


def _contingencies(path: Path, table: dict, stop_time: float) -> list[Contingency]:
    found = []
    trips = table.get("trips")
    if trips is not None:
        where = f"{path}: [trips]"
        if not isinstance(trips, dict):
            raise ParameterError(f"{where}: expected a table with model, devs and t")
        reject_unknown_keys(trips, {"model", "devs", "t"}, where)
        if not isinstance(trips.get("devs"), list) or not trips["devs"] or \
                "model" not in trips or "t" not in trips:
            raise ParameterError(f"{where}: expected model = \"GENROU\", devs = [...] (the "
                                 "generators tripped in turn) and t")
        for dev in trips["devs"]:
            event = _event(where, {"device": "Toggle", "model": str(trips["model"]),
                                   "dev": dev, "t": trips["t"]}, stop_time)
            found.append(Contingency(f"trip {trips['model']} {dev}", (event,)))
    for i, entry in enumerate(table.get("contingencies", [])):
        where = f"{path}: contingencies[{i}]"
        if not isinstance(entry, dict) or set(entry) != {"name", "events"} or \
                not isinstance(entry["events"], list):
            raise ParameterError(f"{where}: expected name = \"...\" and events = [{{ device = "
                                 f"one of {', '.join(EVENT_DEVICES)}, ... }}, ...]")
        found.append(Contingency(str(entry["name"]), tuple(
            _event(f"{where}: events[{k}]", e, stop_time)
            for k, e in enumerate(entry["events"]))))
    names = [c.name for c in found]
    if len(set(names)) != len(names):
        raise ParameterError(f"{path}: a contingency is named twice: {', '.join(names)}")
    return found


def is_grid_sweep(path: Path) -> bool:
    """A study file that sweeps a grid study (it names ``grid_study``)."""
    return "grid_study" in read_toml(path, "study file")


def load_grid_sweep(path: str | Path) -> GridSweep:
    """Read and check a grid sweep; errors name the file and the key."""
    path = Path(path)
    table = read_toml(path, "study file")
    reject_unknown_keys(table, {"name", "description", "grid_study", "stop_time", "figures",
                                "grid", "trips", "contingencies"}, str(path))
    reference = str(table["grid_study"])
    beside = path.parent / reference
    study = load_grid_study(beside if beside.is_file() else reference)
    if "stop_time" in table:
        stop_time = _number(f"{path}: stop_time", table["stop_time"], positive=True)
        if abs(round(stop_time / study.step) * study.step - stop_time) > 1e-9 * stop_time:
            raise ParameterError(f"{path}: stop_time = {stop_time:g} s is not a whole number "
                                 f"of the grid study's steps of {study.step:g} s")
        study = dataclasses.replace(study, stop_time=stop_time)
    grid = table.get("grid", {})
    if not isinstance(grid, dict):
        raise ParameterError(f"{path}: grid = {grid!r}: expected a table [grid]")
    keys, value_sets = _swept(path, study, grid)
    contingencies = _contingencies(path, table, study.stop_time) or \
        [Contingency("the study's own events", study.events)]
    figures = table.get("figures", list(GRID_MEASURES))
    if not isinstance(figures, list) or not figures or \
            any(f not in GRID_MEASURES for f in figures):
        raise ParameterError(f"{path}: figures = {figures!r}: expected a non-empty list of "
                             f"names among {', '.join(GRID_MEASURES)}")
    cases = [GridSweepCase(i, {**values, "contingency": contingency.name}, contingency)
             for i, (values, contingency) in enumerate(itertools.product(value_sets or [{}],
                                                                          contingencies))]
    return GridSweep(name=str(table.get("name", path.stem)),
                     description=str(table.get("description", "")), study=study,
                     parameters=(*keys, "contingency"), cases=tuple(cases),
                     figures=tuple(figures))


# ------------------------------------------------------------------ running
@dataclass(frozen=True)
class GridPackage:
    """What a worker needs: the sweep and its units' FMUs as bytes (file name -> bytes)."""

    study: GridSweep
    fmus: dict[str, bytes]


_FOLDER: tempfile.TemporaryDirectory | None = None
_LOCK = threading.Lock()


def _fmu_dir(pack: GridPackage) -> Path:
    """This process's copy of the sweep's FMUs, written on first use."""
    global _FOLDER
    with _LOCK:
        if _FOLDER is None:
            _FOLDER = tempfile.TemporaryDirectory(prefix="hydrofmu_grid_sweep_")
        folder = Path(_FOLDER.name)
        for name, data in pack.fmus.items():
            if not (folder / name).exists():
                (folder / name).write_bytes(data)
        return folder


def unload() -> None:
    """Remove this process's copy of the FMUs."""
    global _FOLDER
    with _LOCK:
        if _FOLDER is not None:
            _FOLDER.cleanup()
            _FOLDER = None


def run_case(case: GridSweepCase, pack: GridPackage) -> dict:
    """One row: the case's values, its figures, and its error if any."""
    from .coupling import run_grid

    sweep = pack.study
    row: dict = {"run": case.index, **case.values, "error": ""}
    row.update({figure: math.nan for figure in sweep.figures})
    try:
        result = run_grid(sweep.case_study(case), _fmu_dir(pack))
        for figure in sweep.figures:
            row[figure] = GRID_MEASURES[figure].compute(result)
    except Exception as error:  # any failure is the row's, never the study's
        row["error"] = f"{type(error).__name__}: {' '.join(str(error).split())}".strip()
    return row


def run_cases(cases: list[GridSweepCase], pack: GridPackage) -> list[dict]:
    return [run_case(case, pack) for case in cases]


def package(sweep: GridSweep, fmu_dir: str | Path) -> GridPackage:
    keys = {key for unit in sweep.study.units for key in unit.components.values()}
    return GridPackage(sweep, {fmu_path(key, fmu_dir).name: fmu_path(key, fmu_dir).read_bytes()
                               for key in sorted(keys)})


def grid_sweep(path: str | Path, fmu_dir: str | Path = "fmus", out_dir: str | Path = "out",
               scheduler: str | None = None, workers: int = 2, serial: bool = False,
               show_progress: bool = True) -> SweepOutput:
    """Run a grid sweep and write ``<out_dir>/<name>.csv`` and ``.png``; missing FMUs are
    built first. On Ctrl-C the completed runs go to ``<name>.partial.csv``."""
    from ..backends.build import build_missing
    from .andes_files import import_andes

    sweep = load_grid_sweep(path)
    import_andes()  # before anything runs: without ANDES, one line saying what to install
    build_missing([key for unit in sweep.study.units for key in unit.components.values()],
                  fmu_dir)
    # run_case by its name here when called: a test may stand in for it
    return run_study(sweep, package(sweep, fmu_dir), out_dir, plot_grid_sweep,
                     scheduler=scheduler, workers=workers, serial=serial,
                     show_progress=show_progress, run=lambda case, pack: run_case(case, pack),
                     run_batch=run_cases, unload=unload)


def plot_grid_sweep(sweep: GridSweep, rows: list[dict], path: str | Path,
                    figure_name: str | None = None) -> Path:
    """One panel per figure: its value for each contingency, a bar per combination of the
    swept parameters; failed runs marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(row["contingency"] for row in rows))
    keys = [k for k in sweep.parameters if k != "contingency"]
    combos = list(dict.fromkeys(tuple(row[k] for k in keys) for row in rows))
    shown = [figure_name] if figure_name else list(sweep.figures)
    figure, axes = plt.subplots(len(shown), 1, figsize=(max(6, 1.2 * len(names) + 2),
                                                        2.6 * len(shown)), squeeze=False)
    width = 0.8 / max(1, len(combos))
    for axis, name in zip(axes[:, 0], shown):
        for c, combo in enumerate(combos):
            label = ", ".join(f"{k} = {v:g}" for k, v in zip(keys, combo)) or None
            for j, contingency in enumerate(names):
                row = next(r for r in rows if r["contingency"] == contingency
                           and tuple(r[k] for k in keys) == combo)
                x = j + (c - (len(combos) - 1) / 2) * width
                if row["error"]:  # written at the panel's foot, whatever its scale
                    axis.text(x, 0.05, "failed", rotation=90, fontsize=7, ha="center",
                              va="bottom", transform=axis.get_xaxis_transform())
                elif not math.isnan(row[name]):
                    axis.bar(x, row[name], width, color=f"C{c}",
                             label=label if j == 0 else None)
        axis.set_xticks(range(len(names)), names, fontsize=8)
        axis.set_ylabel(f"{name} [{GRID_MEASURES[name].unit}]", fontsize=8)
        values = [r[name] for r in rows if not r["error"] and not math.isnan(r[name])]
        if values and min(values) > 0 and max(values) - min(values) < 0.1 * max(values):
            low, high = min(values), max(values)  # all near one value (a nadir near 1 pu):
            margin = 0.2 * (high - low) or 1e-3 * high  # show their differences
            axis.set_ylim(low - margin, high + margin)
        axis.grid(True, axis="y", alpha=0.3)
        if keys:
            axis.legend(fontsize=7)
    axes[0, 0].set_title(f"{sweep.name}: {len(rows)} runs", fontsize=10)
    figure.tight_layout()
    with atomic_path(path) as temp:
        figure.savefig(temp, dpi=110, format="png")
    plt.close(figure)
    return Path(path)
