"""A grid study as a HELICS federation: ANDES's grid in one federate, each unit in its own.

**The grid federate** (named ``grid``) runs the study's ANDES case (the units paired with an
ANDES model inside it with ``--andes-models``, as ``hydrofmu grid`` runs them). It publishes
every generator's speed as ``grid/omega_<idx>`` and, for each unit, its generator's speed
and operating point: ``grid/<unit>.speed`` [pu], ``grid/<unit>.power_0`` (the power-flow
power, pu on the machine base), ``grid/<unit>.rating`` [MVA] and
``grid/<unit>.machine_to_system`` (Sn / Sb). It subscribes to every output of every unit
(``<unit>/<component>.<output>``): each unit's ``mech_power`` times Sn / Sb becomes its
generator's mechanical power over the next step, and the outputs are the unit columns of the
study's CSV, which the grid federate writes.

**A unit federate** (named as the unit) needs only the study file and the FMUs, not ANDES: it
builds its FMUs once the grid's first values arrive (its operating point comes from the grid's
power flow), in steady state at that power, as ``hydrofmu grid`` builds them.

Both sides exchange by :mod:`hydrofmu.federation.link`'s protocol, in the order of
:mod:`hydrofmu.grid.coupling`'s in-process run (Jacobi, from the same instant), so the
federation's CSV is the in-process run's, value for value.
"""
from __future__ import annotations

import subprocess
import sys
import threading
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..grid.coupling import (coupled_units, grid_case, power_output, speed_inputs,
                             unit_output_names, unit_simulation)
from ..grid.study import GridStudy, HydroUnit
from ..master.cosim import CoSimulation
from ..master.results import Interrupts, Result, partial_results_kept
from ..params import ParameterError
from .federate import stopped
from .link import (LOOPBACK, FederationError, Link, check_options, free_port, import_helics,
                   parse_address, start_broker)
from .options import INIT_ITERATIONS

GRID = "grid"
"""the grid federate's name"""

OPERATING_POINT = ("power_0", "rating", "machine_to_system")
"""what the grid tells each unit besides its speed"""


@dataclass(frozen=True)
class FederationOptions:
    """How a grid study runs as a federation."""
    broker: str = ""
    """``HOST[:PORT]`` of a running broker to join; empty: hydrofmu starts one on the
    loopback address"""
    broker_port: int | None = None
    """the port of the broker hydrofmu starts (default: a free one from HELICS's 23404)"""
    broker_host: str = LOOPBACK
    """the address of this machine the broker hydrofmu starts listens on (the loopback
    address: units on this machine only)"""
    remote_units: tuple[str, ...] = ()
    """units that others start (on other machines): hydrofmu starts the rest"""
    core_type: str = "zmq"
    init_iterations: int = INIT_ITERATIONS


def check_remote_units(study: GridStudy, options: FederationOptions, coupled) -> None:
    names = {u.name for u in coupled}
    for name in options.remote_units:
        if name not in names:
            raise ParameterError(f"--remote-units: {name!r} is not a unit of grid study "
                                 f"{study.name} that runs as FMUs; those: "
                                 f"{', '.join(sorted(names)) or 'none'}")
    if options.remote_units and not options.broker and options.broker_port is None:
        raise ParameterError("--remote-units: the units on other machines need to know the "
                             "broker: give --broker HOST:PORT (a broker others reach) or "
                             "--broker-port (and --broker-host)")


# ------------------------------------------------------------------ the grid federate
def run_grid_federation(study: GridStudy, fmu_dir: str | Path = "fmus",
                        andes_models: bool = False,
                        progress: Callable[[float], None] | None = None,
                        report: Callable[[str], None] | None = None,
                        options: FederationOptions = FederationOptions(),
                        out_dir: str | Path = "out") -> Result:
    """Run the study as a federation, the grid federate in this process and each unit (but
    ``remote_units``) in a ``hydrofmu federate STUDY --unit NAME`` process; the CSV's
    columns are :func:`~hydrofmu.grid.coupling.run_grid`'s. An error anywhere, and Ctrl-C,
    end every federate (each unit keeps its rows in ``<study>.<unit>.partial.csv``) and raise
    with ``partial``: the grid's rows so far."""
    helics = import_helics()
    check_options(GRID, options.core_type, options.init_iterations, study.step,  # before ANDES
                  options.broker)
    check_remote_units(study, options, coupled_units(study, andes_models))
    if options.broker:
        parse_address(options.broker)
    if options.core_type == "ipc" and options.broker_port is not None:
        raise ParameterError(f"--broker-port {options.broker_port}: --core-type ipc's "
                             "federates meet in this machine's interprocess queues, without a "
                             "broker port")
    case, coupled = grid_case(study, andes_models, report=report)
    generators = [case.idx(u.generator) for u in coupled]
    with ExitStack() as stack:
        broker = options.broker
        if not broker:
            host = options.broker_host
            port = options.broker_port or free_port(host)
            handle = start_broker(helics, 1 + len(coupled), options.core_type, host, port)
            stack.callback(_close_broker, helics, handle)
            broker = f"{host}:{port}"
        local = [u for u in coupled if u.name not in options.remote_units]
        processes = stack.enter_context(_UnitProcesses(study, local, broker, fmu_dir, out_dir,
                                                       options))
        names = [f"omega_{idx}" for idx in case.generators]
        published = names + [f"{u.name}.{what}" for u in coupled
                             for what in ("speed", *OPERATING_POINT)]
        columns = [f"{u.name}.{name}" for u in coupled for name in unit_output_names(u)]
        link = Link(helics, GRID, published, {c: c.replace(".", "/", 1) for c in columns},
                    broker, options.core_type)
        stack.callback(link.close)
        stack.enter_context(processes.watched(link))
        return _grid_steps(link, study, case, coupled, generators, columns, options, progress)


def _grid_steps(link: Link, study: GridStudy, case, coupled: list[HydroUnit], generators,
                columns: list[str], options: FederationOptions,
                progress: Callable[[float], None] | None) -> Result:
    names = ["time", *(f"omega_{idx}" for idx in case.generators), *columns]
    n_steps = int(round(study.stop_time / study.step))
    per_step = int(round(study.step / case.step))
    data = np.full((n_steps + 1, len(names)), np.nan)
    k = [case.machine_to_system(g) for g in generators]
    operating = [[case.mechanical_power(g) / kg, case.rating(g), kg]
                 for g, kg in zip(generators, k)]
    power_columns = [f"{u.name}.{power_output(u)}" for u in coupled]

    at = [list(case.generators).index(g) for g in generators]  # each unit's generator

    def values(speeds: np.ndarray) -> list[float]:  # every speed, then each unit's own and
        every = speeds.tolist()                       # its operating point
        return every + [x for i, point in zip(at, operating) for x in (every[i], *point)]

    def record(row: int, t: float, speeds: np.ndarray, inputs: dict[str, float]) -> None:
        data[row, 1:] = np.concatenate([speeds, [inputs[c] for c in columns]])
        data[row, 0] = t  # last: a row with its time is whole

    try:
        speeds = case.speeds()
        inputs = link.initial_exchange(lambda: values(speeds), lambda _: values(speeds),
                                       options.init_iterations)
        record(0, 0.0, speeds, inputs)
        with Interrupts() as interrupts:
            for n in range(n_steps):
                for g, kg, column in zip(generators, k, power_columns):
                    case.set_mechanical_power(g, inputs[column] * kg)
                case.advance(per_step)
                speeds = case.speeds()
                link.publish(values(speeds))
                link.request((n + 1) * study.step)
                inputs = link.received()
                record(n + 1, (n + 1) * study.step, speeds, inputs)
                if progress is not None:
                    progress((n + 1) / n_steps)
                interrupts.check()
        link.disconnect()
        return Result(names, data)
    except BaseException as error:
        raise stopped(link, error, names, data) from None


def _close_broker(helics, handle) -> None:
    helics.helicsBrokerWaitForDisconnect(handle, 10_000)  # [ms] the federates have left
    helics.helicsBrokerDisconnect(handle)
    helics.helicsBrokerFree(handle)


class _UnitProcesses:
    """The unit federates as processes of this one. While :meth:`watched`, a unit that exits
    with an error before the grid has finished (before joining, say, where the broker would
    wait for it for ever) stops the grid's HELICS call under way; leaving the block waits
    for them (and ends any still running after ``grace`` seconds: none is left behind)."""

    grace = 30.0
    """[s] for the units to finish after the grid"""
    notice = 2.0
    """[s] for the federation's own error to reach the grid first (it says more)"""

    def __init__(self, study: GridStudy, units: list[HydroUnit], broker: str, fmu_dir,
                 out_dir, options: FederationOptions):
        self.names = [u.name for u in units]
        self.commands = [
            [sys.executable, "-m", "hydrofmu", "federate", study.source, "--unit", u.name,
             "--broker", broker, "--core-type", options.core_type, "--init-iterations",
             str(options.init_iterations), "--fmu-dir", str(fmu_dir), "--out", str(out_dir)]
            for u in units]
        self.processes: list[subprocess.Popen] = []

    def __enter__(self) -> "_UnitProcesses":
        for command in self.commands:  # their errors on this one's standard error
            self.processes.append(subprocess.Popen(command, stdout=subprocess.DEVNULL))
        return self

    @contextmanager
    def watched(self, link: Link):
        done = threading.Event()

        def watch() -> None:
            while not done.wait(0.1):
                failed = [(name, p.returncode) for name, p in zip(self.names, self.processes)
                          if p.poll() not in (None, 0)]
                if failed:
                    if not done.wait(self.notice):
                        link.interrupt(f"unit federate {failed[0][0]} exited with code "
                                       f"{failed[0][1]}")
                    return

        watcher = threading.Thread(target=watch, daemon=True)
        watcher.start()
        try:
            yield
        finally:
            done.set()
            watcher.join()

    def __exit__(self, kind, error, trace) -> None:
        for process in self.processes:
            try:
                process.wait(self.grace)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        failed = [(name, process.returncode)
                  for name, process in zip(self.names, self.processes)
                  if process.returncode != 0]
        if failed and kind is None:  # the grid finished, a unit did not
            raise FederationError("unit federates failed: " + ", ".join(
                f"{name} (exit {code})" for name, code in failed))


# ------------------------------------------------------------------ a unit federate
def run_unit_federate(study: GridStudy, unit_name: str, broker: str = "",
                      core_type: str = "zmq", init_iterations: int = INIT_ITERATIONS,
                      fmu_dir: str | Path = "fmus", out_dir: str | Path = "out") -> Path:
    """One unit of a grid study as a federate of the study's federation (its grid federate
    run by ``hydrofmu grid STUDY --federation``); writes ``<out_dir>/<study>.<unit>.csv``,
    its FMUs' outputs."""
    units = {u.name: u for u in study.units}
    if unit_name not in units:
        raise ParameterError(f"--unit {unit_name!r}: grid study {study.name} has no such unit; "
                             f"its units: {', '.join(units)}")
    unit = units[unit_name]
    check_options(unit.name, core_type, init_iterations, study.step, broker)
    helics = import_helics()
    outputs = unit_output_names(unit)
    from_grid = {f"{GRID}.{what}": f"{GRID}/{unit.name}.{what}"
                 for what in ("speed", *OPERATING_POINT)}
    out = f"{Path(out_dir) / study.name}.{unit.name}"
    with ExitStack() as stack:
        stack.enter_context(partial_results_kept(f"{out}.partial.csv"))
        link = Link(helics, unit.name, outputs, from_grid, broker, core_type)
        stack.callback(link.close)
        result = _unit_steps(link, stack, study, unit, outputs, init_iterations, fmu_dir)
        return result.to_csv(f"{out}.csv")


def _unit_steps(link: Link, stack: ExitStack, study: GridStudy, unit: HydroUnit,
                outputs: list[str], init_iterations: int, fmu_dir) -> Result:
    names = ["time", *outputs]
    n_steps = int(round(study.stop_time / study.step))
    data = np.full((n_steps + 1, len(names)), np.nan)
    speeds = speed_inputs(unit)
    built: list[CoSimulation] = []

    def settle(inputs: dict[str, float]) -> list[float]:
        if not built:  # the grid's operating point has arrived: the FMUs, in steady state
            simulation = stack.enter_context(unit_simulation(
                unit, *(inputs[f"{GRID}.{what}"] for what in OPERATING_POINT), fmu_dir,
                study.source or study.name))
            if simulation.output_names != outputs:
                raise FederationError(f"unit {unit.name}: its FMUs' outputs "
                                      f"{simulation.output_names} are not the models' {outputs}")
            simulation.initialize(0.0, study.stop_time)
            built.append(simulation)
        built[0].set_initial_inputs({name: inputs[f"{GRID}.speed"] for name in speeds})
        return built[0].outputs().tolist()

    try:
        link.initial_exchange(None, settle, init_iterations)
        simulation, = built
        simulation.finish_initialization()
        data[0, 1:] = simulation.outputs()
        data[0, 0] = 0.0
        with Interrupts() as interrupts:
            for n in range(n_steps):
                speed = link.received()[f"{GRID}.speed"]
                simulation.step(n * study.step, study.step, {name: speed for name in speeds})
                link.publish(simulation.outputs().tolist())
                link.request((n + 1) * study.step)
                data[n + 1, 1:] = simulation.outputs()
                data[n + 1, 0] = (n + 1) * study.step
                interrupts.check()
        link.disconnect()
        return Result(names, data, simulation.engine)
    except BaseException as error:
        raise stopped(link, error, names, data) from None
