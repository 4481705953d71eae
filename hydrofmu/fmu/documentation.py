"""The ``documentation/index.html`` every FMU carries: what it implements and how to drive it.

Generated from the same sources as everything else: the model's module docstring (its
description, as paragraphs), its declared equations (as MathML, each citing the paper's figure
or equation) and block diagram (as inline SVG), its ports and states, and its parameter table
with the values baked into this FMU. The page is self-contained: no script, no network.
"""
from __future__ import annotations

import inspect
from html import escape

from .. import __version__
from ..params import Parameters, parameter_table
from ..registry import Entry
from .diagram import svg
from .mathml import mathml, symbol_mathml
from .prose import prose_html


def _table(header: list[str], rows: list[list[str]]) -> str:
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{escape(str(c))}</td>" for c in row) + "</tr>"
                   for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _interfaces(model, fmi_version: int) -> str:
    """What a native FMU offers: co-simulation, and model exchange with its state events."""
    if not model.has_ode:
        return ("<h2>Interfaces</h2><p>Co-simulation only: the model keeps a history or a "
                "lattice, not states a host's integrator could advance.</p>")
    first = 1 if fmi_version == 3 else 0  # FMI 3.0: the variables event_indicator[1], ...
    events = (_table(["event indicator", "switch of the derivatives"],
                     [[str(i), text] for i, text in enumerate(model.switches, start=first)])
              if model.switches else "<p>The derivatives have no switches.</p>")
    return ("<h2>Interfaces</h2><p>Co-simulation (the model's own stepping: exact solutions "
            "or RK4 sub-steps) and model exchange (the states and their derivatives; each "
            "switch of the derivatives is an event indicator, and at every event the state "
            "is projected onto its limits, as co-simulation does after each sub-step).</p>"
            + events)


def _equations(model) -> str:
    rows = "".join(f"<tr><td>{mathml(eq.text, when=eq.when)}</td><td>{escape(eq.cite)}</td></tr>"
                   for eq in model.equations)
    return f'<table class="equations"><tr><th>equation</th><th>source</th></tr>{rows}</table>'


def _symbols(model) -> str:
    """The symbols of the equations: the model variables each stands for, or its meaning."""
    rows = [(name, ", ".join(f"<code>{escape(v)}</code>" for v in variables))
            for name, variables in model.symbols.items()]
    rows += [(name, escape(meaning)) for name, meaning in model.terms.items()]
    body = "".join(f"<tr><td>{symbol_mathml(name)}</td><td>{text}</td></tr>"
                   for name, text in rows)
    return (f"<table><tr><th>symbol</th><th>model variable (port, state, calculated "
            f"parameter) or meaning</th></tr>{body}</table><p>Every other symbol is a "
            "parameter (table below) or is defined by an equation above; a subscript i "
            "stands for each unit.</p>")


def documentation_html(entry: Entry, params: Parameters, *, running: str,
                       interfaces: bool = False, fmi_version: int = 2) -> str:
    """The FMU's documentation page. ``running`` (text) says what the FMU needs where it runs,
    as its flavour has it; ``interfaces``: with the section on co-simulation and model
    exchange (the native flavour's)."""
    model = entry.model
    fmi = f"fmi{fmi_version}"
    description = prose_html(inspect.getdoc(inspect.getmodule(model)) or "")
    diagram = "<p>none: the model declares no blocks.</p>" if model.diagram is None else \
        svg(model.diagram, [p.name for p in model.inputs], [p.name for p in model.outputs],
            f"block diagram of {entry.identifier}")
    parameters = [[row["name"], row["unit"], f"{getattr(params, row['name']):.10g}",
                   row["default"], row["range"], row["description"]]
                  for row in parameter_table(type(params))]
    ports = [["input", p.name, p.unit, f"{p.start:g}", p.description] for p in model.inputs]
    ports += [["output", p.name, p.unit, "", p.description] for p in model.outputs]
    states = [[s.name, s.unit, s.description] for s in model.states]
    setpoints = [[s.name, s.unit, s.description] for s in model.setpoints]
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{escape(entry.identifier)}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}
table{{border-collapse:collapse}}td,th{{border:1px solid #aaa;padding:2px 6px}}
table.equations td{{border:none;border-bottom:1px solid #ddd;padding:4px 10px}}
.diagram{{overflow-x:auto}}</style></head><body>
<h1>{escape(entry.identifier)}</h1>
<p>{escape(entry.summary)}. Paper: IEEE Working Group, "Hydraulic Turbine and Turbine Control
Models for System Dynamic Studies", IEEE Trans. Power Systems 7(1), 1992, {escape(model.figure)}.
Built by hydrofmu {escape(__version__)} (model key <code>{escape(entry.key)}</code>).</p>
<p><b>Running it</b> {escape(running)}
All quantities are per unit on the plant's bases (head: static head;
flow: flow at full gate and base head; power: generator MVA) unless a unit says otherwise.</p>
<p>FMI {fmi_version}.0.</p>
{_interfaces(model, fmi_version) if interfaces else ""}
<h2>Description</h2>
{description}
<h2>Equations</h2>{_equations(model)}
<h2>Symbols</h2>{_symbols(model)}
<h2>Block diagram</h2><p>Drawn from the model's declared blocks: each input (in bold) just before
the first block it feeds, the outputs on the right; a signal is named where it leaves its block,
feedbacks return below.</p>
<div class="diagram">{diagram}</div>
<h2>Ports</h2>{_table(["causality", "name", "unit", "start", "meaning"], ports)}
<h2>Parameters</h2>{_table(["name", "unit", "value in this FMU", "default", "valid range",
                             "meaning"], parameters)}
<h2>States</h2>{_table(["name", "unit", "meaning"], states) if states else "<p>none</p>"}
<h2>Calculated parameters</h2>{_table(["name", "unit", "meaning"], setpoints)
                               if setpoints else "<p>none</p>"}
<p>An FMI call that cannot be honoured returns {fmi}Error with a logged message naming the
variable and value; the integer variable <code>fmu_status</code> shows the status.</p>
<p><b>Initialisation.</b> In initialisation mode the outputs follow the inputs through the
steady state, so a master can pass values along its connections until they settle. An input
that must describe an operating point (a speed between 0.5 and 1.5 pu) and lies outside it at
the end of initialisation, as when a master gives every input 0, makes
{fmi}ExitInitializationMode return {fmi}Error with a message naming it: connect it, set it at the
operating point, or leave it unset (its start value). Outputs are computed from the current
inputs; the model structure declares which input each output depends on directly.</p>
</body></html>
"""
