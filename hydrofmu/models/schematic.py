"""How a model states its equations and draws its block diagram, for its documentation page.

Each model declares, next to the code that computes them:

* ``equations``: :class:`Equation` rows, each ``"lhs = rhs"`` in Python expression syntax
  (``*``, ``/``, ``**``, comparisons, ``a if c else b``) with the functions ``der(x)`` (the time
  derivative), ``sqrt``, ``abs``, ``min``, ``max``, ``clip(x, low, high)``, ``round``,
  ``exp``, ``tanh``, ``sum(x_i)`` (over the units) and ``delay(x, T)`` (``x(t - T)``); ``s`` is
  the Laplace variable. Each cites the paper (figure or equation) or says where it comes from.
* ``symbols``: the short symbols of the equations and the model variables (ports, states,
  calculated parameters) they stand for, ``{"G": ("gate",)}``; and ``terms``, local quantities
  that are no model variable (a lattice node's head), with their meaning. Any other name in an
  equation is a parameter of the model or is defined by an equation (its left-hand side).
* ``diagram``: a :class:`Diagram` of :class:`Block` s connected by signal name: a block's
  inputs are the names of signals some block (or a model input) produces. The model's inputs
  feed it, its outputs are taken from signals of the same name (or as ``outputs_from`` says).

A name ending in ``_i`` (``Tw_i``; ``_j``, ``_k`` for a second and third unit) stands for every
unit's ``Tw_1``, ``Tw_2``, ...; ``i == j`` compares unit numbers.

This module is data only: :mod:`hydrofmu.fmu.mathml` and :mod:`hydrofmu.fmu.diagram` render it.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Equation:
    """One equation of a model: ``text`` is ``"lhs = rhs"``; ``when`` a condition under which
    it holds (an expression, "" for always); ``cite`` where it comes from."""

    text: str
    cite: str
    when: str = ""


@dataclass(frozen=True)
class Block:
    """One block of a diagram. ``kind`` sets its shape: ``sum`` (signs in ``signs``, one per
    input, and an optional constant ``bias``), ``function`` (``expression`` of its inputs),
    ``transfer`` (``expression`` in ``s``), ``limit`` (``low``, ``high``), ``component`` (a
    named part of a plant). ``caption`` names what the block is."""

    kind: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    expression: str = ""
    caption: str = ""
    signs: str = ""
    bias: str = ""
    low: str = ""
    high: str = ""


def summing(inputs: str, output: str, bias: str = "", caption: str = "") -> Block:
    """A summing junction: ``inputs`` is a space-separated list of ``+name`` / ``-name``."""
    terms = inputs.split()
    return Block("sum", tuple(t[1:] for t in terms), (output,), caption=caption,
                 signs="".join(t[0] for t in terms), bias=bias)


def function(expression: str, inputs: str, output: str, caption: str = "") -> Block:
    """A static function of the space-separated ``inputs``."""
    return Block("function", tuple(inputs.split()), tuple(output.split()), expression, caption)


def transfer(expression: str, inputs: str, output: str, caption: str = "",
             low: str = "", high: str = "") -> Block:
    """A transfer function in ``s`` (a gain, lag, integrator), its output held in
    [``low``, ``high``] when given."""
    return Block("transfer", tuple(inputs.split()), (output,), expression, caption,
                 low=low, high=high)


def limiter(low: str, high: str, inputs: str, output: str, caption: str = "") -> Block:
    """A limit: the output is the input held in [``low``, ``high``]."""
    return Block("limit", tuple(inputs.split()), (output,), caption=caption, low=low,
                 high=high)


def component(caption: str, inputs: str, outputs: str, expression: str = "") -> Block:
    """A part of a plant (a conduit, a chamber), with the relations it imposes (``;`` between
    them)."""
    return Block("component", tuple(inputs.split()), tuple(outputs.split()), expression,
                 caption)


@dataclass(frozen=True)
class Diagram:
    """The blocks of a model's diagram, in signal-flow order (an input of a block that comes
    later is drawn as a feedback)."""

    blocks: tuple[Block, ...]
    outputs_from: dict[str, str] = field(default_factory=dict)
    """Output port -> the signal it is taken from, where their names differ."""
