"""Connect components by port name: an input takes the one output of the same name elsewhere."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence


@dataclass(frozen=True)
class Connection:
    source: str
    """component whose output feeds the input"""
    port: str
    """port name, the same on both sides"""
    target: str


class WiringError(ValueError):
    """Two components offer the same output to one input (the message names them)."""


def connect_by_name(ports: Mapping[str, tuple[Sequence[str], Sequence[str]]]) -> list[Connection]:
    """Connections for components given as ``{name: (input names, output names)}``.

    Each input is connected to the output of the same name of another component; an input no
    other component provides stays at its start value (or is driven by scenario events).
    """
    providers: dict[str, list[str]] = {}
    for name, (_, outputs) in ports.items():
        for port in outputs:
            providers.setdefault(port, []).append(name)
    connections = []
    for name, (inputs, _) in ports.items():
        for port in inputs:
            sources = [s for s in providers.get(port, []) if s != name]
            if len(sources) > 1:
                raise WiringError(f"input {name}.{port} could be fed by "
                                  f"{', '.join(f'{s}.{port}' for s in sources)}: ambiguous")
            if sources:
                connections.append(Connection(sources[0], port, name))
    return connections
