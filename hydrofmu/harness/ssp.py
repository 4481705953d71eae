"""SSP 1.0 packages: a plant's FMUs, their connections by port name, and its parameter set.

``write_ssp`` writes ``SystemStructure.ssd`` (components, connectors, connections, a system
ParameterBinding to ``resources/parameters.ssv`` with every parameter and the steady-state
values of the connected inputs) and the FMUs under ``resources/``. Inputs named
in ``system_inputs`` ("component.input") become connectors of the system named after the input
("load_change"), connected to it, so a master can drive them. ``run_ssp`` runs a package
with hydrofmu's master; fmpy's ``simulate_ssp`` runs the same package (see the tests for how
the two masters differ).
"""
from __future__ import annotations

import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping, Sequence
from xml.etree.ElementTree import Element, SubElement, fromstring, indent, tostring

from ..params import Parameters
from ..registry import REGISTRY
from .cosim import CoSimulation
from .results import Result, atomic_path
from .wiring import Connection, connect_by_name

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
NS = {"ssd": SSD, "ssc": SSC, "ssv": SSV}


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _xml(root: Element) -> bytes:
    indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8")


def _steady_inputs(components, driven) -> dict[tuple[str, str], float]:
    """The connected inputs' values at the plant's steady state, so that a master that sets
    start values but propagates nothing during initialisation still starts in balance."""
    from .reference import ConnectedModels

    models = {name: REGISTRY[key].model(params) for name, (key, params) in components.items()}
    system = ConnectedModels(models)
    outputs, _ = system.evaluate(system.split(system.initialize()))
    return {(target, port): outputs[link.source][port] for link in system.connections
            for target, port in [(link.target, link.port)] if (target, port) in driven}


def write_ssp(path: str | Path, components: Mapping[str, tuple[str, Parameters]],
              fmu_dir: str | Path, system_inputs: Sequence[str] = (), name: str = "plant",
              stop_time: float = 60.0) -> Path:
    """An SSP package of ``components`` ({name: (model key, parameters)}) with their FMUs."""
    from xml.etree.ElementTree import register_namespace

    for prefix, uri in NS.items():
        register_namespace(prefix, uri)
    fmu_dir = Path(fmu_dir)
    ports = {n: ([p.name for p in REGISTRY[k].model.inputs],
                 [p.name for p in REGISTRY[k].model.outputs]) for n, (k, _) in components.items()}
    root = Element(_q("ssd", "SystemStructureDescription"), {"version": "1.0", "name": name})
    system = SubElement(root, _q("ssd", "System"), {"name": name})
    if system_inputs:
        connectors = SubElement(system, _q("ssd", "Connectors"))
        for signal in system_inputs:
            connector = SubElement(connectors, _q("ssd", "Connector"),
                                   {"name": signal.partition(".")[2], "kind": "input"})
            SubElement(connector, _q("ssc", "Real"))
    bindings = SubElement(system, _q("ssd", "ParameterBindings"))
    SubElement(bindings, _q("ssd", "ParameterBinding"), {"source": "resources/parameters.ssv"})
    links = connect_by_name(ports)
    driven = {(link.target, link.port) for link in links} | {
        tuple(signal.split(".", 1)) for signal in system_inputs}
    elements = SubElement(system, _q("ssd", "Elements"))
    for component, (key, _) in components.items():
        element = SubElement(elements, _q("ssd", "Component"), {
            "name": component, "type": "application/x-fmu-sharedlibrary",
            "source": f"resources/{REGISTRY[key].identifier}.fmu"})
        connectors = SubElement(element, _q("ssd", "Connectors"))
        inputs, outputs = ports[component]
        # Only driven inputs are connectors: a master sets every input connector at every
        # step (fmpy from 0.0), so an undriven input keeps its start value only if absent.
        inputs = [port for port in inputs if (component, port) in driven]
        for kind, names in (("input", inputs), ("output", outputs)):
            for port in names:
                connector = SubElement(connectors, _q("ssd", "Connector"),
                                       {"name": port, "kind": kind})
                SubElement(connector, _q("ssc", "Real"))
    connections = SubElement(system, _q("ssd", "Connections"))
    for link in links:
        SubElement(connections, _q("ssd", "Connection"), {
            "startElement": link.source, "startConnector": link.port,
            "endElement": link.target, "endConnector": link.port})
    for signal in system_inputs:
        component, _, port = signal.partition(".")
        SubElement(connections, _q("ssd", "Connection"), {
            "startConnector": port, "endElement": component, "endConnector": port})
    SubElement(root, _q("ssd", "DefaultExperiment"), {"startTime": "0.0",
                                                      "stopTime": repr(float(stop_time))})
    values = Element(_q("ssv", "ParameterSet"), {"version": "1.0", "name": "parameters"})
    parameters = SubElement(values, _q("ssv", "Parameters"))
    start = {**{(c, n): v for c, (_, p) in components.items() for n, v in p.as_dict().items()},
             **_steady_inputs(components, driven)}
    for (component, variable), value in start.items():
        entry = SubElement(parameters, _q("ssv", "Parameter"),
                           {"name": f"{component}.{variable}"})
        SubElement(entry, _q("ssv", "Real"), {"value": repr(float(value))})
    with atomic_path(path) as temp:
        with zipfile.ZipFile(temp, "w", zipfile.ZIP_DEFLATED) as package:
            package.writestr("SystemStructure.ssd", _xml(root))
            package.writestr("resources/parameters.ssv", _xml(values))
            for key in {k for k, _ in components.values()}:
                identifier = REGISTRY[key].identifier
                package.write(fmu_dir / f"{identifier}.fmu", f"resources/{identifier}.fmu")
    return Path(path)


@dataclass(frozen=True)
class SspSystem:
    fmus: dict[str, Path]
    parameters: dict[str, dict[str, float]]
    connections: list[Connection]
    system_inputs: dict[str, tuple[str, str]]
    """system connector -> (component, input)"""


def read_ssp(path: str | Path, folder: str | Path) -> SspSystem:
    """Unpack an SSP package into ``folder``; its components, parameters and connections."""
    folder = Path(folder)
    with zipfile.ZipFile(path) as package:
        package.extractall(folder)
    root = fromstring((folder / "SystemStructure.ssd").read_bytes())
    system = root.find("ssd:System", NS)
    fmus = {c.get("name"): folder / c.get("source")
            for c in system.findall("ssd:Elements/ssd:Component", NS)}
    parameters: dict[str, dict[str, float]] = {name: {} for name in fmus}
    for binding in system.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        values = fromstring((folder / binding.get("source")).read_bytes())
        for parameter in values.findall("ssv:Parameters/ssv:Parameter", NS):
            component, _, variable = parameter.get("name").partition(".")
            parameters[component][variable] = float(parameter.find("ssv:Real", NS).get("value"))
    connections, system_inputs = [], {}
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        if c.get("startElement") is None:
            system_inputs[c.get("startConnector")] = (c.get("endElement"), c.get("endConnector"))
        else:
            connections.append(Connection(c.get("startElement"), c.get("startConnector"),
                                          c.get("endElement")))
    return SspSystem(fmus, parameters, connections, system_inputs)


def run_ssp(path: str | Path, stop_time: float, step: float,
            inputs: Mapping[str, Callable[[float], float]] | None = None,
            initial_connections: str = "settled") -> Result:
    """Co-simulate an SSP package with hydrofmu's master; ``inputs`` drive its system inputs
    (``initial_connections``: see :meth:`CoSimulation.run`)."""
    with tempfile.TemporaryDirectory(prefix="hydrofmu_ssp_") as temp:
        system = read_ssp(path, temp)
        signals = {}
        for name, function in (inputs or {}).items():
            if name not in system.system_inputs:
                raise ValueError(f"{path}: no system input {name!r}; inputs: "
                                 f"{', '.join(system.system_inputs)}")
            component, port = system.system_inputs[name]
            signals[f"{component}.{port}"] = function
        with CoSimulation(system.fmus, system.parameters,
                          connections=system.connections) as simulation:
            return simulation.run(stop_time, step, signals=signals,
                                  initial_connections=initial_connections)
