"""Numerical linearisation of a model with an ODE form about its steady state.

``state_space(model, u0)`` returns ``A = df/dx``, ``B = df/du``, ``C = dy/dx``, ``D = dy/du``
by central differences of the model's own ``derivatives`` and ``output`` (relative step
1e-6, so the truncation error, O(step^2), is far below the 1e-6 agreement the tests ask).
Rate and position limits are inactive at an interior steady state, so the Jacobian is that of
the unsaturated model. Models with a delay history or a lattice have no such matrices; their
exact irrational responses are in :mod:`hydrofmu.analysis.transfer`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

STEP = 1e-6


@dataclass(frozen=True)
class StateSpace:
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]

    def transfer(self, input: str, output: str):
        """The transfer function from one input to one output, ``C (sI - A)^-1 B + D``."""
        j, i = self.inputs.index(input), self.outputs.index(output)
        A, b, c, d = self.A, self.B[:, j], self.C[i, :], self.D[i, j]
        identity = np.eye(A.shape[0])
        if A.shape[0] == 0:
            return lambda s: complex(d)
        return lambda s: complex(c @ np.linalg.solve(s * identity - A, b) + d)

    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A) if self.A.size else np.array([])


def _jacobian(function, point: np.ndarray) -> np.ndarray:
    columns = []
    for k in range(point.size):
        h = STEP * max(1.0, abs(point[k]))
        up, down = point.copy(), point.copy()
        up[k] += h
        down[k] -= h
        columns.append((np.asarray(function(up)) - np.asarray(function(down))) / (2 * h))
    return np.array(columns).T if columns else np.zeros((len(function(point)), 0))


def state_space(model, u0: Sequence[float] | None = None) -> StateSpace:
    """Linearise ``model`` about its steady state at inputs ``u0`` (its defaults if None)."""
    if not model.has_ode:
        raise ValueError(f"{type(model).__name__} has no ODE form; use its transfer function")
    u0 = np.asarray(model.default_inputs() if u0 is None else u0, dtype=float)
    x0 = np.asarray(model.initialize(tuple(u0)), dtype=float)
    f_x = lambda x: model.derivatives(tuple(x), tuple(u0))  # noqa: E731
    f_u = lambda u: model.derivatives(tuple(x0), tuple(u))  # noqa: E731
    y_x = lambda x: model.output(tuple(x), tuple(u0))  # noqa: E731
    y_u = lambda u: model.output(tuple(x0), tuple(u))  # noqa: E731
    n, m, p = x0.size, u0.size, len(model.outputs)
    A = _jacobian(f_x, x0).reshape(n, n)
    B = _jacobian(f_u, u0).reshape(n, m)
    C = _jacobian(y_x, x0).reshape(p, n)
    D = _jacobian(y_u, u0).reshape(p, m)
    return StateSpace(A, B, C, D, x0, u0, tuple(q.name for q in model.inputs),
                      tuple(q.name for q in model.outputs))


def loop_state_space(models) -> tuple[np.ndarray, np.ndarray]:
    """State matrix and steady state of models wired by port name (the closed loop), by the
    numerical Jacobian of the connected equations; its eigenvalues are the loop's modes."""
    from ..master.reference import ConnectedModels

    system = ConnectedModels(models)
    x0 = system.initialize()
    A = _jacobian(lambda x: system.derivatives(0.0, x), x0).reshape(x0.size, x0.size)
    return A, x0
