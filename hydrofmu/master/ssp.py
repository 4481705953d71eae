"""SSP 1.0 packages: a plant's FMUs, their connections by port name, and its parameter set.

``write_ssp`` writes ``SystemStructure.ssd`` (components, connectors, connections, a system
ParameterBinding to ``resources/parameters.ssv`` with every parameter and the steady-state
values of the connected inputs, by their qualified names "component.variable") and the FMUs
under ``resources/``. Each component also binds its own share of those values,
``resources/<component>.ssv``, by the variables' own names: libcosim reads only bindings of
components, fmpy and hydrofmu the system's (both hold the same values, written from one table).

By default a package has no connectors of its own: libcosim (the Open Simulation Platform's
engine) reads only connections between components, and refuses a package with any other, so
disturbances are applied to a component's input (``rotor.load_change``) by the host. Inputs
named in ``system_inputs`` ("component.input") become connectors of the system named after the
input ("load_change"), connected to it, for masters that drive system inputs (fmpy's
``simulate_ssp``). ``run_ssp`` runs a package with hydrofmu's master; libcosim and fmpy's
``simulate_ssp`` run the same package (see the tests for how the masters differ).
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
from ..exchange.atomic import atomic_path
from .results import Result
from .wiring import Connection, WiringError, connect_by_name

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


def _bind(element: Element, source: str) -> None:
    """Bind the parameter set in file ``source`` (relative to the package) to ``element``."""
    bindings = SubElement(element, _q("ssd", "ParameterBindings"))
    SubElement(bindings, _q("ssd", "ParameterBinding"), {"source": source})


def _parameter_set(values: Mapping[str, float]) -> bytes:
    """An SSV file of Real values by name."""
    root = Element(_q("ssv", "ParameterSet"), {"version": "1.0", "name": "parameters"})
    parameters = SubElement(root, _q("ssv", "Parameters"))
    for name, value in values.items():
        entry = SubElement(parameters, _q("ssv", "Parameter"), {"name": name})
        SubElement(entry, _q("ssv", "Real"), {"value": repr(float(value))})
    return _xml(root)


def _ports(components) -> dict[str, tuple[list[str], list[str]]]:
    """Component -> (input names, output names)."""
    return {n: ([p.name for p in REGISTRY[k].model.inputs],
                [p.name for p in REGISTRY[k].model.outputs]) for n, (k, _) in components.items()}


def check_system_inputs(components: Mapping[str, tuple[str, Parameters]],
                        system_inputs: Sequence[str]) -> None:
    """Raise WiringError unless every system input names an input of a component."""
    ports = _ports(components)
    for signal in system_inputs:
        component, _, port = signal.partition(".")
        if component not in ports or port not in ports[component][0]:
            choices = ", ".join(f"{c}.{p}" for c, (inputs, _) in ports.items() for p in inputs)
            raise WiringError(f"system input {signal!r}: expected COMPONENT.INPUT, one of "
                              f"{choices}")


def write_ssp(path: str | Path, components: Mapping[str, tuple[str, Parameters]],
              fmu_dir: str | Path, system_inputs: Sequence[str] = (), name: str = "plant",
              stop_time: float = 60.0) -> Path:
    """An SSP package of ``components`` ({name: (model key, parameters)}) with their FMUs."""
    from xml.etree.ElementTree import register_namespace

    for prefix, uri in NS.items():
        register_namespace(prefix, uri)
    fmu_dir = Path(fmu_dir)
    ports = _ports(components)
    check_system_inputs(components, system_inputs)
    root = Element(_q("ssd", "SystemStructureDescription"), {"version": "1.0", "name": name})
    system = SubElement(root, _q("ssd", "System"), {"name": name})
    if system_inputs:
        connectors = SubElement(system, _q("ssd", "Connectors"))
        for signal in system_inputs:
            connector = SubElement(connectors, _q("ssd", "Connector"),
                                   {"name": signal.partition(".")[2], "kind": "input"})
            SubElement(connector, _q("ssc", "Real"))
    _bind(system, "resources/parameters.ssv")
    links = connect_by_name(ports)
    driven = {(link.target, link.port) for link in links} | {
        tuple(signal.split(".", 1)) for signal in system_inputs}
    start = {**{(c, n): v for c, (_, p) in components.items() for n, v in p.as_dict().items()},
             **_steady_inputs(components, driven)}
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
        _bind(element, f"resources/{component}.ssv")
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
    with atomic_path(path) as temp:
        with zipfile.ZipFile(temp, "w", zipfile.ZIP_DEFLATED) as package:
            package.writestr("SystemStructure.ssd", _xml(root))
            package.writestr("resources/parameters.ssv", _parameter_set(
                {f"{c}.{v}": value for (c, v), value in start.items()}))
            for component in components:
                package.writestr(f"resources/{component}.ssv", _parameter_set(
                    {v: value for (c, v), value in start.items() if c == component}))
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
    """Unpack an SSP package into ``folder``; its components, parameters and connections.
    Parameter bindings of the system (qualified names) apply first, then each component's
    (the component's own names)."""
    folder = Path(folder)
    with zipfile.ZipFile(path) as package:
        package.extractall(folder)
    root = fromstring((folder / "SystemStructure.ssd").read_bytes())
    system = root.find("ssd:System", NS)
    elements = system.findall("ssd:Elements/ssd:Component", NS)
    fmus = {c.get("name"): folder / c.get("source") for c in elements}
    parameters: dict[str, dict[str, float]] = {name: {} for name in fmus}

    def bound_values(element: Element) -> list[tuple[str, float]]:
        return [(parameter.get("name"), float(parameter.find("ssv:Real", NS).get("value")))
                for binding in element.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS)
                for parameter in fromstring((folder / binding.get("source")).read_bytes())
                .findall("ssv:Parameters/ssv:Parameter", NS)]

    for name, value in bound_values(system):
        component, _, variable = name.partition(".")
        parameters[component][variable] = value
    for element in elements:
        parameters[element.get("name")].update(bound_values(element))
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
    ("load_change") or its components' inputs ("rotor.load_change")
    (``initial_connections``: see :meth:`CoSimulation.run`)."""
    with tempfile.TemporaryDirectory(prefix="hydrofmu_ssp_") as temp:
        system = read_ssp(path, temp)
        signals = {}
        for name, function in (inputs or {}).items():
            if name in system.system_inputs:
                component, port = system.system_inputs[name]
            elif name.partition(".")[0] in system.fmus:
                component, _, port = name.partition(".")
            else:
                raise ValueError(f"{path}: no system input or component {name!r}; system "
                                 f"inputs: {', '.join(system.system_inputs) or 'none'}; "
                                 f"components: {', '.join(system.fmus)}")
            signals[f"{component}.{port}"] = function
        with CoSimulation(system.fmus, system.parameters,
                          connections=system.connections) as simulation:
            return simulation.run(stop_time, step, signals=signals,
                                  initial_connections=initial_connections)
