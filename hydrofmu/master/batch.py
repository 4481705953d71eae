"""Several independent co-simulations that another master steps together: the units of a grid
study, the plants of a federate. :meth:`Batch.step` is, for each in order,
:meth:`CoSimulation.step <hydrofmu.master.cosim.CoSimulation.step>` with its inputs; where
every one runs on the native engine, one call into C steps them all (no Python per FMU or per
plant), with the same calls in the same order, so the same outputs to the bit."""
from __future__ import annotations

from typing import Mapping, Sequence

from .cosim import CoSimulation, _raise_ctrl_c_from_log
from .engine import ExternalSteps, StepInputs


class Batch:
    """Co-simulations, each started (:meth:`CoSimulation.start`), stepped together."""

    def __init__(self, simulations: Sequence[CoSimulation]):
        self.simulations = list(simulations)
        self.engine = ("native" if self.simulations and all(
            s._external is not None for s in self.simulations) else "fmpy")
        """native where every co-simulation steps on the native engine (one call per step)"""
        self._prepared: dict[tuple[tuple[str, ...], ...],
                             tuple[list[StepInputs], ExternalSteps]] = {}

    def step(self, t: float, step: float, inputs: Sequence[Mapping[str, float]]) -> None:
        """One communication step from ``t`` of each co-simulation, ``inputs[k]`` the inputs
        of the k-th ({"component.input": value}); a failure raises the error that co-simulation
        would raise, and the ones after it are not stepped."""
        if len(inputs) != len(self.simulations):
            raise ValueError(f"{len(inputs)} sets of inputs for {len(self.simulations)} "
                             "co-simulations")
        if self.engine != "native":
            for simulation, values in zip(self.simulations, inputs):
                simulation.step(t, step, values)
            return
        key = tuple(tuple(values) for values in inputs)
        prepared = self._prepared.get(key)
        if prepared is None:
            each = [s._external_inputs(names)[0] for s, names in zip(self.simulations, key)]
            prepared = self._prepared[key] = (each, ExternalSteps(
                [s._external for s in self.simulations], each))
        each, steps = prepared
        for step_inputs, values in zip(each, inputs):
            step_inputs.set(values.values())
        failure = steps.step(t, step)
        if failure is not None:
            self.simulations[failure.step]._step_failure(failure, t, step, inputs[failure.step])
        _raise_ctrl_c_from_log()
