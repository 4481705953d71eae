"""Monolithic reference: the same connected models solved as one ODE system with scipy.

The models are the pure model classes the FMUs wrap, connected by port name exactly as the
co-simulation master connects the FMUs, and initialised the same way (values propagated until
they settle). The whole system is integrated by ``solve_ivp`` with tight tolerances, restarting
at every scheduled input change, so the only difference to a co-simulation is the coupling
error of the communication step (inputs held over each step).
"""
from __future__ import annotations

from typing import Mapping

import numpy as np
from scipy.integrate import solve_ivp

from ..models.base import Model
from ..models.conduits.travelling_wave import TravellingWaveTurbine, turbine_flow
from ..models.conduits.turbine import GATE_CLOSED
from ..registry import REGISTRY
from .results import Result
from .scenario import Scenario
from .wiring import connect_by_name

_INIT_PASSES = 50


class ConnectedModels:
    """Models wired by port name, with external inputs for the ports nothing drives."""

    def __init__(self, models: Mapping[str, Model]):
        self.models = dict(models)
        for name, model in self.models.items():
            if not model.has_ode:
                raise ValueError(f"{name}: {type(model).__name__} keeps a delay history or "
                                 "lattice; it has no ODE form for a monolithic reference")
        self.connections = connect_by_name(
            {name: ([p.name for p in m.inputs], [p.name for p in m.outputs])
             for name, m in self.models.items()})
        self._feeds = {(c.target, c.port): c.source for c in self.connections}
        self.external = {(name, p.name): p.start for name, m in self.models.items()
                         for p in m.inputs if (name, p.name) not in self._feeds}
        self._slices, start = {}, 0
        for name, m in self.models.items():
            self._slices[name] = slice(start, start + len(m.states))
            start += len(m.states)
        self.n_states = start
        self.output_names = [f"{name}.{p.name}" for name, m in self.models.items()
                             for p in m.outputs]

    def _inputs(self, name: str, outputs: Mapping[str, dict[str, float]]) -> tuple[float, ...]:
        values = []
        for port in self.models[name].inputs:
            source = self._feeds.get((name, port.name))
            values.append(self.external[(name, port.name)] if source is None
                          else outputs[source][port.name])
        return tuple(values)

    def evaluate(self, states: Mapping[str, tuple]) -> tuple[dict, dict]:
        """Outputs and inputs of every model for given states (as many passes as models,
        enough to resolve direct feedthrough along any loop-free chain)."""
        outputs = {name: {p.name: 0.0 for p in m.outputs} for name, m in self.models.items()}
        inputs: dict[str, tuple] = {}
        for _ in range(len(self.models)):
            for name, m in self.models.items():
                inputs[name] = self._inputs(name, outputs)
                outputs[name] = dict(zip((p.name for p in m.outputs),
                                         m.output(states[name], inputs[name])))
        return outputs, inputs

    def initialize(self) -> np.ndarray:
        """Steady state of the whole system, found as the co-simulation master finds it."""
        outputs = {name: {p.name: p.start for p in m.outputs} for name, m in self.models.items()}
        for name, m in self.models.items():  # outputs at the external or default inputs
            u = tuple(self.external.get((name, p.name), p.start) for p in m.inputs)
            outputs[name] = dict(zip((p.name for p in m.outputs), m.output(m.initialize(u), u)))
        states = {}
        for _ in range(_INIT_PASSES):
            previous = {k: dict(v) for k, v in outputs.items()}
            for name, m in self.models.items():
                u = self._inputs(name, previous)
                states[name] = m.initialize(u)
                outputs[name] = dict(zip((p.name for p in m.outputs),
                                         m.output(states[name], u)))
            if outputs == previous:
                break
        else:
            raise RuntimeError(f"initialisation did not settle in {_INIT_PASSES} passes")
        return np.concatenate([np.asarray(states[n], dtype=float) for n in self.models])

    def split(self, x: np.ndarray) -> dict[str, tuple]:
        return {name: tuple(x[s]) for name, s in self._slices.items()}

    def derivatives(self, t: float, x: np.ndarray) -> np.ndarray:
        states = self.split(x)
        _, inputs = self.evaluate(states)
        dx = np.empty(self.n_states)
        for name, m in self.models.items():
            dx[self._slices[name]] = m.derivatives(states[name], inputs[name])
        return dx

    def limit(self, x: np.ndarray) -> np.ndarray:
        states = self.split(x)
        _, inputs = self.evaluate(states)
        return np.concatenate([np.asarray(m.limit(states[n], inputs[n]), dtype=float)
                               for n, m in self.models.items()])

    def output_row(self, x: np.ndarray) -> list[float]:
        outputs, _ = self.evaluate(self.split(x))
        return [outputs[name][p.name] for name, m in self.models.items() for p in m.outputs]


def models_of(scenario: Scenario) -> dict[str, Model]:
    """The pure models of a scenario's components, with the scenario's parameters."""
    models = {}
    for name, key in scenario.components.items():
        model = REGISTRY[key].model
        models[name] = model(model.Parameters(**scenario.parameters.get(name, {})))
    return models


def simulate_reference(scenario: Scenario, *, rtol: float = 1e-10, atol: float = 1e-12,
                       method: str = "DOP853") -> Result:
    """Solve the scenario monolithically; sampled at the scenario's communication points.

    Outputs at an event time are those just before the event, as a co-simulation master
    records them (it applies the change at that point, for the step that follows).
    """
    system = ConnectedModels(models_of(scenario))
    for name, values in scenario.inputs.items():
        for port, value in values.items():
            system.external[(name, port)] = value
    x = system.initialize()
    n_steps = int(round(scenario.stop_time / scenario.step))
    times = np.arange(n_steps + 1) * scenario.step
    rows = np.empty((n_steps + 1, 1 + len(system.output_names)))
    rows[0] = [0.0, *system.output_row(x)]
    breaks = sorted({e.time for e in scenario.events if 0.0 < e.time < scenario.stop_time})
    edges = [0.0, *breaks, scenario.stop_time]
    filled = 1
    for start, end in zip(edges[:-1], edges[1:]):
        for event in scenario.events:
            if event.time == start or (start == 0.0 and event.time <= 0.0):
                system.external[(event.component, event.input)] = event.value
        samples = times[(times > start) & (times <= end + 1e-12)]
        t_eval = np.unique(np.append(samples, end))
        solution = solve_ivp(system.derivatives, (start, end), x, method=method, rtol=rtol,
                             atol=atol, t_eval=t_eval)
        if not solution.success:
            raise RuntimeError(f"reference solution failed at t = {start} s: "
                               f"{solution.message}")
        for t, column in zip(solution.t, solution.y.T):
            if samples.size and np.min(np.abs(samples - t)) <= 1e-12:
                rows[filled] = [t, *system.output_row(column)]
                filled += 1
        x = system.limit(solution.y[:, -1])
    if filled != n_steps + 1:
        raise RuntimeError(f"reference has {filled} rows, expected {n_steps + 1}")
    return Result(["time", *system.output_names], rows)


def travelling_wave_reference(scenario: Scenario) -> Result:
    """Exact solution of the Fig. 4 model alone for piecewise-constant inputs.

    With a constant reservoir head the delay relation links each instant only to the one 2 Te
    before, so ``q(t)`` follows by recursion back to the steady state, in closed form at every
    level (``turbine_flow``). No history is sampled, so the fronts are exactly sharp; this is
    the independent reference of the sampled history in the model. Outputs at an event time
    are taken just before the event, as a master records them.
    """
    (name, key), = scenario.components.items()
    model = REGISTRY[key].model(REGISTRY[key].model.Parameters(**scenario.parameters.get(
        name, {})))
    if not isinstance(model, TravellingWaveTurbine):
        raise ValueError(f"{name}: not a travelling-wave turbine")
    p, zo = model.p, model.p.Zo
    start = {port.name: scenario.inputs.get(name, {}).get(port.name, port.start)
             for port in model.inputs}
    changes = [(e.time, e.input, e.value) for e in scenario.events if e.component == name]

    def inputs(t: float) -> dict[str, float]:
        values = dict(start)
        for time, port, value in changes:
            if time < t:
                values[port] = value
        return values

    q0, _, _, _ = model.initialize((start["gate"], start["speed"]))
    first_change = min((c[0] for c in changes if c[1] == "gate"), default=np.inf)

    def hydraulics(t: float) -> tuple[float, float]:
        """(q, h_wave) at time t."""
        if t <= first_change:
            return q0, 1.0
        q_back, h_back = hydraulics(t - 2.0 * p.Te)
        known = 2.0 - h_back + zo * q_back
        q = turbine_flow(known, zo, p.f_p, max(inputs(t)["gate"], GATE_CLOSED))
        return q, known - zo * q

    n_steps = int(round(scenario.stop_time / scenario.step))
    rows = []
    for t in np.arange(n_steps + 1) * scenario.step:
        q, h_wave = hydraulics(t)
        u = inputs(t)
        rows.append([t, *model.output((q, h_wave), (u["gate"], u["speed"]))])
    return Result(["time", *[f"{name}.{port.name}" for port in model.outputs]], np.array(rows))
