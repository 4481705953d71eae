"""No event indicator is identically zero at a steady state.

An importer that locates events with a root finder (CVODE, in fmusim, fmpy and most others)
cannot tell which side of a switch an indicator that starts at exactly 0 is on; CVODE warns
"at the end of the first step, there are still some root functions identically 0". The
indicators of a rate's sign that matters only on a limit (the pilot velocity, the PI's
demand) were exactly 0 at every steady state off the limits, and WEHGOV's dead-band edges were
0 without a dead band; now each is the switch's own surface (models.limits.reversal_on_limit:
the push while on the limit, 1.0 between the limits). Checked at the defaults and at other
operating points, in the Python models and in the native FMUs after initialisation, where a
CVODE host reads them first (fmpy's CVODE turns that warning off: CVodeSetNoInactiveRootWarn).
"""
from __future__ import annotations

import ctypes

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model

from hydrofmu.backends.native.build import has_native
from hydrofmu.params import ParameterError
from hydrofmu.registry import REGISTRY

SWITCHED = [key for key, e in REGISTRY.items() if e.model.has_ode and e.model.switches]
NATIVE = [key for key in SWITCHED if has_native(key)]
LEVELS = (0.3, 0.6, 0.9)


def operating_points(key):
    """(parameter values, inputs) at the defaults and with the operating gate or power (a
    parameter gate_0 or Pm_0, or the input gate) at each of LEVELS."""
    model = REGISTRY[key].model
    defaults = model.Parameters()
    inputs = {p.name: p.start for p in model.inputs}
    points = [({}, inputs)]
    for level in LEVELS:
        if hasattr(defaults, "gate_0"):
            points.append(({"gate_0": level}, inputs))
        elif hasattr(defaults, "Pm_0"):
            points.append(({"Pm_0": level}, inputs))
        elif gates := [name for name in inputs if name == "gate" or name.startswith("gate_")]:
            points.append(({}, {**inputs, **dict.fromkeys(gates, level)}))
    return points


def _steady(key, parameters, inputs):
    model_class = REGISTRY[key].model
    try:
        model = model_class(model_class.Parameters(**parameters))
        u = tuple(inputs.values())
        return model, model.initialize(u), u
    except ParameterError:  # an operating point this model has no steady state at
        return None


@pytest.mark.parametrize("key", SWITCHED)
def test_no_indicator_of_a_python_model_is_zero_at_its_steady_states(key):
    checked = 0
    for parameters, inputs in operating_points(key):
        if (steady := _steady(key, parameters, inputs)) is None:
            continue
        model, x, u = steady
        z = model.event_indicators(x, u)
        zero = [model.switches[i] for i, value in enumerate(z) if value == 0.0]
        assert not zero, (parameters, inputs, zero)
        checked += 1
    assert checked >= 2


@pytest.mark.parametrize("key", NATIVE)
def test_no_indicator_of_a_native_fmu_is_zero_after_initialisation(fmu_paths, key):
    path = fmu_paths[key]
    md = read_model_description(str(path))
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(str(path)), instanceName="z",
                    modelIdentifier=md.modelExchange.modelIdentifier)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    n = md.numberOfEventIndicators
    fmu.instantiate()
    try:
        for parameters, inputs in operating_points(key):
            if _steady(key, parameters, inputs) is None:
                continue
            fmu.reset()
            if parameters:
                fmu.setReal([vr[name] for name in parameters], list(parameters.values()))
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.setReal([vr[name] for name in inputs], list(inputs.values()))
            fmu.exitInitializationMode()
            z = (ctypes.c_double * n)()
            fmu.getEventIndicators(z, n)
            assert 0.0 not in list(z), (parameters, inputs, list(z))
    finally:
        fmu.freeInstance()
