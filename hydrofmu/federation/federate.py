"""A scenario's components (all, or those named) as one HELICS value federate.

Each output of the federate's components is published as ``<federate>/<component>.<port>``
(a double); each input named by a subscription (``component.input`` = the key of another
federate's publication) takes that publication's value. The federate steps its components with
hydrofmu's master (the native engine where every FMU is native) every ``step`` seconds:

* **initialisation**: the FMUs enter initialisation mode (parameters set, the federate's own
  connections settled) and publish their initial outputs; then, in HELICS's iterative
  initialisation, each iteration sets the subscribed inputs to the values the other federates
  published, settles again and publishes the outputs, until no federate's values change (the
  first iteration forced, so that every federate sees every other's initial values; then as
  HELICS finds needed, at most :data:`INIT_ITERATIONS`); the FMUs leave initialisation mode
  with those inputs;
* **stepping**, at each granted time t_n = t0 + n h: the subscribed inputs (the values the
  others published after their step to t_n) and the scenario's events due, then the step to
  t_n + h, the outputs published, and the request for t_n + h. HELICS delivers at t_n what was
  published at t_(n-1): the exchange of hydrofmu's master (Jacobi), so a scenario split into
  federates gives the run of the whole scenario in one process, to the bit.

A failure (an FMU's error, Ctrl-C) ends the whole federation (``helicsFederateGlobalError``):
every federate stops with the error, and each keeps the rows it computed in
``<federate>.partial.csv``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from ..master.cosim import CoSimulation, SimulationError
from ..master.results import Interrupts, Result, partial_results_kept
from ..master.run import scenario_fmus
from ..master.scenario import Scenario
from ..params import ParameterError

CORE_TYPES = ("zmq", "tcp", "ipc")
INIT_ITERATIONS = 50
HELICS_MISSING = ("hydrofmu federate needs HELICS: pip install \"hydrofmu[helics]\" (or pip "
                  "install helics)")


class FederationError(RuntimeError):
    """The federation failed: another federate's error, a lost broker."""


def import_helics():
    """The helics module, or a ParameterError saying what to install."""
    try:
        import helics
    except ImportError:
        raise ParameterError(HELICS_MISSING) from None
    return helics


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


def check_federate(scenario: Scenario, federate: Federate) -> None:
    """The federate's components and subscriptions exist in the scenario; errors name them."""
    from ..registry import REGISTRY

    if not federate.name or "/" in federate.name:
        raise ParameterError(f"--name {federate.name!r}: expected a federate name without '/'")
    if federate.core_type not in CORE_TYPES:
        raise ParameterError(f"--core-type {federate.core_type!r}: expected one of "
                             f"{', '.join(CORE_TYPES)}")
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


def _core_init(federate: Federate) -> str:
    options = ["--federates=1"]
    if federate.broker:
        host, _, port = federate.broker.partition(":")
        options.append(f"--brokeraddress={host}")
        if port:
            if not port.isdigit():
                raise ParameterError(f"--broker {federate.broker!r}: expected HOST or "
                                     "HOST:PORT")
            options.append(f"--brokerport={port}")
    return " ".join(options)


def run_federate(scenario: Scenario, federate: Federate, fmu_dir: str | Path = "fmus",
                 out_dir: str | Path = "out") -> Path:
    """Run the federate to the end and write ``<out_dir>/<federate>.csv``: ``time`` and its
    components' outputs, as the scenario's CSV names them."""
    check_federate(scenario, federate)
    helics = import_helics()
    stop_time = federate.stop_time if federate.stop_time is not None else scenario.stop_time
    step = federate.step if federate.step is not None else scenario.step
    n_steps = int(round(stop_time / step))
    if n_steps < 1 or abs(n_steps * step - stop_time) > 1e-9 * stop_time:
        raise ParameterError(f"stop time {stop_time:g} s is not a whole number of steps of "
                             f"{step:g} s")
    fmus = {name: path for name, path in scenario_fmus(scenario, fmu_dir).items()
            if name in federate.components}
    start_values = {name: values for name, values in scenario.start_values().items()
                    if name in federate.components}
    out_dir = Path(out_dir)
    with CoSimulation(fmus, start_values) as simulation, \
            partial_results_kept(out_dir / f"{federate.name}.partial.csv"):
        driven = set(federate.subscriptions)
        wired = {f"{c.target}.{c.port}" for c in simulation.connections} & driven
        if wired:
            raise ParameterError(f"--subscribe {sorted(wired)[0]}: that input is already "
                                 "connected within this federate")
        result = _federation(helics, simulation, scenario, federate, n_steps, step)
        return result.to_csv(out_dir / f"{federate.name}.csv")


def _federation(helics, simulation: CoSimulation, scenario: Scenario, federate: Federate,
                n_steps: int, step: float) -> Result:
    info = helics.helicsCreateFederateInfo()
    helics.helicsFederateInfoSetCoreTypeFromString(info, federate.core_type)
    helics.helicsFederateInfoSetCoreInitString(info, _core_init(federate))
    helics.helicsFederateInfoSetTimeProperty(info, helics.HELICS_PROPERTY_TIME_PERIOD, step)
    try:
        fed = helics.helicsCreateValueFederate(federate.name, info)
    except helics.HelicsException as error:
        raise FederationError(f"federate {federate.name}: cannot join the broker at "
                              f"{federate.broker or 'the local default'} ({federate.core_type}"
                              f"): {error}") from None
    names = list(simulation.output_names)
    data = np.full((n_steps + 1, 1 + len(names)), np.nan)
    try:
        publications = [helics.helicsFederateRegisterGlobalPublication(
            fed, f"{federate.name}/{name}", helics.HELICS_DATA_TYPE_DOUBLE, "")
            for name in names]
        subscriptions = {target: helics.helicsFederateRegisterSubscription(fed, key, "")
                         for target, key in federate.subscriptions.items()}

        sent: list[float | None] = [None] * len(publications)

        def publish() -> None:  # the values that changed (HELICS holds the others)
            for i, value in enumerate(simulation.outputs().tolist()):
                if value != sent[i]:
                    helics.helicsPublicationPublishDouble(publications[i], value)
                    sent[i] = value

        def received() -> dict[str, float]:
            return {target: helics.helicsInputGetDouble(s) for target, s in
                    subscriptions.items()}

        simulation.initialize(0.0, n_steps * step)
        helics.helicsFederateEnterInitializingMode(fed)
        publish()
        request = helics.HELICS_ITERATION_REQUEST_FORCE_ITERATION
        for _ in range(INIT_ITERATIONS):
            state = helics.helicsFederateEnterExecutingModeIterative(fed, request)
            if state != helics.HELICS_ITERATION_RESULT_ITERATING:
                break
            simulation.set_initial_inputs(received())
            publish()
            request = helics.HELICS_ITERATION_REQUEST_ITERATE_IF_NEEDED
        else:
            raise FederationError(f"federate {federate.name}: the initial values did not "
                                  f"settle in {INIT_ITERATIONS} iterations")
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
                simulation.step(t, step, {**received(), **held})
                publish()
                helics.helicsFederateRequestTime(fed, (n + 1) * step)
                data[n + 1, 1:] = simulation.outputs()
                data[n + 1, 0] = (n + 1) * step  # last: a row with its time is whole
                interrupts.check()
        helics.helicsFederateDisconnect(fed)
        return Result(["time", *names], data, simulation.engine)
    except BaseException as error:  # the whole federation stops, each keeping its rows
        try:
            helics.helicsFederateGlobalError(fed, -1, f"federate {federate.name}: "
                                             f"{type(error).__name__}: {error}"[:500])
        except Exception:  # the federation has already gone
            pass
        done = int(np.argmax(np.isnan(data[:, 0]))) if np.isnan(data[:, 0]).any() \
            else len(data)
        if isinstance(error, helics.HelicsException):
            error = FederationError(f"federate {federate.name}: the federation stopped at "
                                    f"t = {data[done - 1, 0] if done else math.nan:.9g} s: "
                                    f"{error}")
        if isinstance(error, (SimulationError, FederationError, KeyboardInterrupt)):
            error.partial = Result(["time", *names], data[:done].copy())
        raise error from None
    finally:
        helics.helicsFederateFree(fed)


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


def federate_from(scenario: Scenario, name: str | None, components: str | None,
                  subscriptions: Mapping[str, str], **options) -> Federate:
    chosen = tuple(c.strip() for c in components.split(",")) if components else \
        tuple(scenario.components)
    return Federate(name=name or scenario.name, components=chosen,
                    subscriptions=dict(subscriptions), **options)
