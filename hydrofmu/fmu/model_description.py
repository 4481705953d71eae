"""Write an FMI 2.0 ``modelDescription.xml`` from a model's variable table.

Written here rather than by pythonfmu, so that units (``UnitDefinitions``), ranges, ``initial``
attributes, ``InitialUnknowns`` and the capability flags all come from the one variable table
that the slave uses at run time.
"""
from __future__ import annotations

import datetime
import uuid
from xml.etree.ElementTree import Element, SubElement, indent, tostring

from ..units import UNITS
from .variables import Variable

LOG_CATEGORIES = {
    "logStatusWarning": "Messages with Warning status (always logged).",
    "logStatusError": "Messages with Error status (always logged).",
    "logStatusFatal": "Messages with Fatal status (always logged; never sent by hydrofmu).",
    "logAll": "Every message, including informative ones (with debug logging on).",
}


def number(value: float) -> str:
    """A number as the model description writes it (the shortest text that reads back)."""
    return repr(float(value))


def common_elements(root: Element, table: list[Variable], *, step_size: float,
                    stop_time: float) -> None:
    """What FMI 2.0 and 3.0 write alike: ``UnitDefinitions``, ``LogCategories`` and
    ``DefaultExperiment``."""
    units = SubElement(root, "UnitDefinitions")
    for name in sorted({v.unit for v in table}):
        unit = SubElement(units, "Unit", {"name": name})
        base = UNITS[name]
        if base:
            SubElement(unit, "BaseUnit", {k: (number(v) if k == "factor" else str(int(v)))
                                          for k, v in base.items()})
    categories = SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES.items():
        SubElement(categories, "Category", {"name": name, "description": text})
    SubElement(root, "DefaultExperiment", {"startTime": "0.0", "stopTime": number(stop_time),
                                           "stepSize": number(step_size)})


def xml_bytes(root: Element) -> bytes:
    """The document as UTF-8 bytes, indented, with its XML declaration."""
    indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="utf-8") + b"\n"


def model_description(*, identifier: str, description: str, version: str, generation_tool: str,
                      guid: uuid.UUID, table: list[Variable], step_size: float,
                      stop_time: float, native: bool = False, model_exchange: bool = False,
                      event_indicators: int = 0, source_files: list[str] = ()) -> bytes:
    """The model description XML (UTF-8 bytes) of one FMU.

    ``native``: the FMU carries its model as compiled code (no execution tool needed);
    ``model_exchange``: it is a Model Exchange FMU too (``table`` then has the states'
    derivatives), with ``event_indicators`` switching surfaces; ``source_files``: the C files
    the FMU carries in ``sources/``, listed for each interface.
    """
    now = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    root = Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": identifier, "guid": "{" + str(guid) + "}",
        "description": description, "author": "hydrofmu", "version": version,
        "generationTool": generation_tool, "generationDateAndTime": now,
        "variableNamingConvention": "structured" if model_exchange else "flat",
        "numberOfEventIndicators": str(event_indicators)})
    interfaces = []
    if model_exchange:
        interfaces.append(SubElement(root, "ModelExchange", {
            "modelIdentifier": identifier,
            "needsExecutionTool": "false",
            "completedIntegratorStepNotNeeded": "false",
            "canBeInstantiatedOnlyOncePerProcess": "false",
            "canNotUseMemoryManagementFunctions": "true",
            "canGetAndSetFMUstate": "true",
            "canSerializeFMUstate": "true",
            "providesDirectionalDerivative": "false"}))
    interfaces.append(SubElement(root, "CoSimulation", {
        "modelIdentifier": identifier,
        "needsExecutionTool": "false" if native else "true",  # else: Python with numpy, scipy
        "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "false",
        "maxOutputDerivativeOrder": "0",
        "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false",
        "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true",
        "canSerializeFMUstate": "true",
        "providesDirectionalDerivative": "false"}))
    for interface in interfaces if source_files else ():
        files = SubElement(interface, "SourceFiles")
        for name in source_files:
            SubElement(files, "File", {"name": name})
    common_elements(root, table, step_size=step_size, stop_time=stop_time)
    variables = SubElement(root, "ModelVariables")
    index = {v.vr: i + 1 for i, v in enumerate(table)}  # 1-based ScalarVariable index
    for v in table:
        attributes = {"name": v.name, "valueReference": str(v.vr),
                      "description": v.description, "causality": v.causality,
                      "variability": v.variability}
        if v.initial is not None:
            attributes["initial"] = v.initial
        scalar = SubElement(variables, "ScalarVariable", attributes)
        if v.integer:
            typed = {} if v.kind == "output" else {"start": str(int(v.start))}
            SubElement(scalar, "Integer", typed)
            continue
        typed = {"unit": v.unit}
        if v.derivative_of is not None:
            typed["derivative"] = str(index[v.derivative_of])
        if v.minimum is not None:
            typed["min"] = number(v.minimum)
        if v.maximum is not None:
            typed["max"] = number(v.maximum)
        if v.start is not None and v.initial != "calculated":
            typed["start"] = number(v.start)
        SubElement(scalar, "Real", typed)
    structure = SubElement(root, "ModelStructure")
    outputs = SubElement(structure, "Outputs")
    for v in table:
        if v.kind == "output":
            SubElement(outputs, "Unknown", _unknown(index, v))
    if any(v.kind == "derivative" for v in table):  # none for a model without states
        derivatives = SubElement(structure, "Derivatives")
        for v in table:
            if v.kind == "derivative":
                SubElement(derivatives, "Unknown", {"index": str(index[v.vr])})
    initial = SubElement(structure, "InitialUnknowns")
    for v in table:
        if v.kind in ("output", "setpoint") or (model_exchange and v.kind in ("state",
                                                                              "derivative")):
            SubElement(initial, "Unknown", {"index": str(index[v.vr])})
    return xml_bytes(root)


def _unknown(index: dict[int, int], v: Variable) -> dict[str, str]:
    """An output's Unknown element: its direct dependencies where they are known (none: it
    depends only on states), else the attribute is left out (it depends on every input)."""
    attributes = {"index": str(index[v.vr])}
    if v.dependencies is not None:
        attributes["dependencies"] = " ".join(str(index[vr]) for vr in v.dependencies)
    return attributes
