"""Write an FMI 3.0 ``modelDescription.xml`` and ``sources/buildDescription.xml`` from a model's
variable table (``variable_table(..., fmi_version=3)``), the same table the FMI 2.0 writer
(:mod:`hydrofmu.fmu.model_description`) and the native FMU's C headers use.

What FMI 3.0 spells differently: typed variable elements (``Float64``, ``Int32``) carrying
their attributes directly; the independent variable ``time``; a derivative names its state by
value reference; event indicators are variables, listed in ``ModelStructure``; the model
structure lists value references (``Output``, ``ContinuousStateDerivative``,
``InitialUnknown``, ``EventIndicator``).
"""
from __future__ import annotations

import datetime
import uuid
from xml.etree.ElementTree import Element, SubElement

from .model_description import common_elements, number, xml_bytes
from .variables import Variable


def model_description_fmi3(*, identifier: str, description: str, version: str,
                           generation_tool: str, token: uuid.UUID, table: list[Variable],
                           step_size: float, stop_time: float,
                           model_exchange: bool = False) -> bytes:
    """The FMI 3.0 model description (UTF-8 bytes) of a native FMU: Co-Simulation, and Model
    Exchange too where ``model_exchange`` (``table`` then has the derivatives and the event
    indicators)."""
    now = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    root = Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": identifier,
        "instantiationToken": "{" + str(token) + "}", "description": description,
        "author": "hydrofmu", "version": version, "generationTool": generation_tool,
        "generationDateAndTime": now, "variableNamingConvention": "structured"})
    shared = {"modelIdentifier": identifier, "needsExecutionTool": "false",
              "canBeInstantiatedOnlyOncePerProcess": "false",
              "canGetAndSetFMUState": "true", "canSerializeFMUState": "true",
              "providesDirectionalDerivatives": "false",
              "providesAdjointDerivatives": "false"}
    if model_exchange:
        SubElement(root, "ModelExchange", {**shared, "needsCompletedIntegratorStep": "true"})
    SubElement(root, "CoSimulation", {
        **shared, "canHandleVariableCommunicationStepSize": "true",
        "maxOutputDerivativeOrder": "0", "providesIntermediateUpdate": "false",
        "canReturnEarlyAfterIntermediateUpdate": "false", "hasEventMode": "false"})
    common_elements(root, table, step_size=step_size, stop_time=stop_time)
    variables = SubElement(root, "ModelVariables")
    for v in table:
        SubElement(variables, "Int32" if v.integer else "Float64", _attributes(v))
    _model_structure(SubElement(root, "ModelStructure"), table, model_exchange)
    return xml_bytes(root)


def _attributes(v: Variable) -> dict[str, str]:
    attributes = {"name": v.name, "valueReference": str(v.vr), "description": v.description,
                  "causality": v.causality, "variability": v.variability}
    if v.initial is not None:
        attributes["initial"] = v.initial
    if v.integer:
        if v.initial != "calculated":
            attributes["start"] = str(int(v.start))
        return attributes
    attributes["unit"] = v.unit
    if v.derivative_of is not None:
        attributes["derivative"] = str(v.derivative_of)
    if v.minimum is not None:
        attributes["min"] = number(v.minimum)
    if v.maximum is not None:
        attributes["max"] = number(v.maximum)
    if v.start is not None and (v.initial in ("exact", "approx") or v.kind == "input"):
        attributes["start"] = number(v.start)
    return attributes


def _model_structure(structure: Element, table: list[Variable], model_exchange: bool) -> None:
    """Outputs with their dependencies (the inputs they feed through, and for Model Exchange
    the continuous states, which are knowns there), the derivatives, the initial unknowns and
    the event indicators."""
    states = [v.vr for v in table if v.kind == "state"] if model_exchange else []
    for v in table:
        if v.kind == "output":
            attributes = {"valueReference": str(v.vr)}
            if v.dependencies is not None:  # else: every known
                attributes["dependencies"] = " ".join(map(str, (*v.dependencies, *states)))
            SubElement(structure, "Output", attributes)
    for v in table:
        if v.kind == "derivative":
            SubElement(structure, "ContinuousStateDerivative", {"valueReference": str(v.vr)})
    for v in table:
        if v.kind in ("output", "setpoint") or (model_exchange and v.kind in ("state",
                                                                              "derivative")):
            SubElement(structure, "InitialUnknown", {"valueReference": str(v.vr)})
    for v in table:
        if v.kind == "event_indicator":
            SubElement(structure, "EventIndicator", {"valueReference": str(v.vr)})


def build_description(identifier: str, c_files: list[str]) -> bytes:
    """``sources/buildDescription.xml``: the C files of ``sources/`` that make the binary, in
    C99, with libm; the headers are in the same folder."""
    root = Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    configuration = SubElement(root, "BuildConfiguration", {
        "modelIdentifier": identifier,
        "description": "compile the C files into a shared library, e.g. "
                       f"cc -shared -fPIC -O2 -Isources sources/*.c -lm -o {identifier}.so"})
    files = SubElement(configuration, "SourceFileSet", {"language": "C99"})
    for name in c_files:
        SubElement(files, "SourceFile", {"name": name})
    SubElement(configuration, "Library", {"name": "m", "description": "the C maths library"})
    return xml_bytes(root)
