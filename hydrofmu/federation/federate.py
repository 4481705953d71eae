"""A scenario's components (all, or those named) as one HELICS value federate.

Each output of the federate's components is published as ``<federate>/<component>.<port>``;
each input named by a subscription (``component.input`` = the key of another federate's
publication) takes that publication's value. The federate steps its components with
hydrofmu's master (the native engine where every FMU is native) every ``step`` seconds, and
exchanges values by :mod:`hydrofmu.federation.link`'s protocol: the FMUs stay in
initialisation mode through the initial exchanges (each settling its connections on the
inputs received) and leave it with the values the other federates settled on; from then on
the exchange is the master's own (Jacobi), so a scenario split into federates gives the run
of the whole scenario in one process, to the bit.

A failure (an FMU's error, Ctrl-C) ends the whole federation: every federate stops with the
error, and each keeps the rows it computed in ``<federate>.partial.csv``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from ..master.cosim import CoSimulation
from ..master.results import Interrupts, Result, partial_results_kept
from ..master.run import scenario_fmus
from ..master.scenario import Scenario, check_step
from ..params import ParameterError
from .link import FederationError, Link, check_options, import_helics
from .options import INIT_ITERATIONS


@dataclass(frozen=True)
class Federate:
    """One federate of a scenario: its name, which components, what it subscribes to, and
    where its broker is."""
    name: str
    components: tuple[str, ...]
    subscriptions: dict[str, str]
    """``component.input`` -> the key of the publication that drives it"""
    broker: str = ""
    """the broker's address, ``host`` or ``host:port`` (empty: the local default)"""
    core_type: str = "zmq"
    stop_time: float | None = None
    step: float | None = None
    init_iterations: int = INIT_ITERATIONS
    """initial-value exchanges; every federate of a federation the same"""


def check_federate(scenario: Scenario, federate: Federate) -> None:
    """The federate's components and subscriptions exist in the scenario; errors name them."""
    from ..registry import REGISTRY

    check_options(federate.name, federate.core_type, federate.init_iterations,
                  federate.step if federate.step is not None else scenario.step,
                  federate.broker)
    for name in federate.components:
        if name not in scenario.components:
            raise ParameterError(f"--components: {name!r} is not a component of scenario "
                                 f"{scenario.name}; its components: "
                                 f"{', '.join(scenario.components)}")
    for target, key in federate.subscriptions.items():
        component, _, port = target.partition(".")
        if component not in federate.components:
            raise ParameterError(f"--subscribe {target}={key}: {component!r} is not one of "
                                 f"this federate's components ({', '.join(federate.components)})")
        inputs = [p.name for p in REGISTRY[scenario.components[component]].model.inputs]
        if port not in inputs:
            raise ParameterError(f"--subscribe {target}={key}: {component} has no input "
                                 f"{port!r}; its inputs: {', '.join(inputs)}")
        if not key or key.count("/") != 1:
            raise ParameterError(f"--subscribe {target}={key!r}: expected the key of another "
                                 "federate's publication, FEDERATE/COMPONENT.OUTPUT")


def run_federate(scenario: Scenario, federate: Federate, fmu_dir: str | Path = "fmus",
                 out_dir: str | Path = "out") -> Path:
    """Run the federate to the end and write ``<out_dir>/<federate>.csv``: ``time`` and its
    components' outputs, as the scenario's CSV names them."""
    check_federate(scenario, federate)
    helics = import_helics()
    stop_time = federate.stop_time if federate.stop_time is not None else scenario.stop_time
    step = federate.step if federate.step is not None else scenario.step
    check_step(step, stop_time, "--step" if federate.step is not None else "step")
    n_steps = int(round(stop_time / step))
    fmus = {name: path for name, path in scenario_fmus(scenario, fmu_dir).items()
            if name in federate.components}
    start_values = {name: values for name, values in scenario.start_values().items()
                    if name in federate.components}
    out_dir = Path(out_dir)
    with CoSimulation(fmus, start_values) as simulation, \
            partial_results_kept(out_dir / f"{federate.name}.partial.csv"):
        wired = {f"{c.target}.{c.port}" for c in simulation.connections} & \
            set(federate.subscriptions)
        if wired:
            raise ParameterError(f"--subscribe {sorted(wired)[0]}: that input is already "
                                 "connected within this federate")
        link = Link(helics, federate.name, simulation.output_names, federate.subscriptions,
                    federate.broker, federate.core_type)
        try:
            result = _run(link, simulation, scenario, federate, n_steps, step)
        finally:
            link.close()
        return result.to_csv(out_dir / f"{federate.name}.csv")


def _run(link: Link, simulation: CoSimulation, scenario: Scenario, federate: Federate,
         n_steps: int, step: float) -> Result:
    names = ["time", *simulation.output_names]
    data = np.full((n_steps + 1, len(names)), np.nan)

    def settle(inputs: dict[str, float]) -> list[float]:
        simulation.set_initial_inputs(inputs)
        return simulation.outputs().tolist()

    try:
        simulation.initialize(0.0, n_steps * step)
        link.initial_exchange(lambda: simulation.outputs().tolist(), settle,
                              federate.init_iterations)
        simulation.finish_initialization()
        events = sorted((e for e in scenario.events if e.component in federate.components),
                        key=lambda e: e.time)
        tolerance = 1e-9 * max(1.0, n_steps * step)
        held: dict[str, float] = {}
        data[0, 1:] = simulation.outputs()
        data[0, 0] = 0.0
        with Interrupts() as interrupts:
            for n in range(n_steps):
                t = n * step
                while events and events[0].time <= t + tolerance:
                    event = events.pop(0)
                    held[f"{event.component}.{event.input}"] = event.value
                simulation.step(t, step, {**link.received(), **held})
                link.publish(simulation.outputs().tolist())
                link.request((n + 1) * step)
                data[n + 1, 1:] = simulation.outputs()
                data[n + 1, 0] = (n + 1) * step  # last: a row with its time is whole
                interrupts.check()
        link.disconnect()
        return Result(names, data, simulation.engine)
    except BaseException as error:  # the whole federation stops, each keeping its rows
        raise stopped(link, error, names, data) from None


def stopped(link: Link, error: BaseException, names: list[str], data: np.ndarray
            ) -> BaseException:
    """The error to raise when a federate stops: the federation ended with it (a global
    error), and the rows computed so far as its ``partial``."""
    link.fail(f"federate {link.name}: {type(error).__name__}: {error}")
    if isinstance(error, link.helics.HelicsException):
        error = FederationError(f"federate {link.name}: the federation stopped at t = "
                                f"{link.time:.9g} s: {error}")
    if isinstance(error, (RuntimeError, KeyboardInterrupt)):  # an FMU's, ANDES's, HELICS's
        error.partial = Result.whole_rows(names, data)
    return error


def parse_subscriptions(texts: list[str]) -> dict[str, str]:
    """``component.input=FEDERATE/COMPONENT.OUTPUT`` each."""
    found = {}
    for text in texts:
        target, sep, key = text.partition("=")
        if not sep or "." not in target:
            raise ParameterError(f"--subscribe {text!r}: expected COMPONENT.INPUT="
                                 "FEDERATE/COMPONENT.OUTPUT")
        found[target] = key
    return found


def federate_from(scenario: Scenario, name: str | None = None, components: str | None = None,
                  subscriptions: Mapping[str, str] | None = None, broker: str | None = None,
                  core_type: str | None = None, stop_time: float | None = None,
                  step: float | None = None, init_iterations: int | None = None) -> Federate:
    """The federate the scenario's ``[federate]`` table describes, with what the command line
    gives in place of its values (its subscriptions added to the table's)."""
    table, where = scenario.federate, f"scenario {scenario.name}: [federate]"

    def text(key: str, given: str | None, default: str) -> str:
        value = given if given is not None else table.get(key, default)
        if not isinstance(value, str):
            raise ParameterError(f"{where} {key} = {value!r}: expected a string")
        return value

    listed = table.get("components", list(scenario.components))
    if components is not None:
        listed = [c.strip() for c in components.split(",")]
    if not isinstance(listed, list) or not all(isinstance(c, str) for c in listed):
        raise ParameterError(f"{where} components = {listed!r}: expected a list of the "
                             "scenario's component names")
    subscribed = table.get("subscriptions", {})
    if not isinstance(subscribed, dict) or not all(isinstance(v, str) for v in
                                                   subscribed.values()):
        raise ParameterError(f"{where} subscriptions = {subscribed!r}: expected a table of "
                             '"COMPONENT.INPUT" = "FEDERATE/COMPONENT.OUTPUT"')
    period = step if step is not None else table.get("period")
    if period is not None and (isinstance(period, bool) or
                               not isinstance(period, (int, float))):
        raise ParameterError(f"{where} period = {period!r}: expected a number of seconds")
    iterations = init_iterations if init_iterations is not None else \
        table.get("init_iterations", INIT_ITERATIONS)
    if isinstance(iterations, bool) or not isinstance(iterations, int):
        raise ParameterError(f"{where} init_iterations = {iterations!r}: expected a whole "
                             "number")
    return Federate(name=text("name", name, scenario.name), components=tuple(listed),
                    subscriptions={**subscribed, **(subscriptions or {})},
                    broker=text("broker", broker, ""), core_type=text("core_type", core_type,
                                                                      "zmq"),
                    stop_time=stop_time, step=None if period is None else float(period),
                    init_iterations=iterations)
