"""What the model description promises, the FMU does: direct feedthrough, and an initialisation
that never starts silently at an impossible operating point.

Feedthrough: every output declares the inputs it depends on at the same instant
(``ModelStructure/Outputs/Unknown/@dependencies``), and the FMU computes outputs from the
current inputs. Checked both ways for every FMU of both flavours: at several operating points,
each input is moved to probe values (the ends of its range, and a gate outside [0, 1]) and the
outputs are read back without a step; every output that moves must declare that input, and
every declared input must move its output at one of the points at least.
"""
from __future__ import annotations

import math
import random

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from hydrofmu.master.cosim import CoSimulation, SimulationError
from hydrofmu.registry import REGISTRY
from test_native_equivalence import INPUT_RANGES, _stem


@pytest.fixture(scope="module", params=["default", "python"])
def flavour_paths(request, fmu_paths, python_fmu_paths):
    return fmu_paths if request.param == "default" else python_fmu_paths


def _probes(name: str) -> list[float]:
    if _stem(name) == "breaker":
        return [0.0, 1.0]
    low, high = INPUT_RANGES[_stem(name)]
    return [low, high, 0.5 * (low + high)] + ([-0.05, 1.1] if _stem(name) == "gate" else [])


SETTLE_FIRST = 30.0
"""Seconds a point with a load reference change is held before probing: governors reach their
gate limit, where limit_flag depends on the demand."""


def _operating_points(model, count: int = 4) -> list[dict[str, float]]:
    """The defaults, points drawn (seeded) from the inputs' ranges, the defaults with each
    gate in turn nearly closed (below which some models solve a unit's flow as steady state,
    and other units' gates then move its head), and a governor driven onto its gate limit."""
    rng = random.Random(1992)
    defaults = {p.name: p.start for p in model.inputs}
    points = [defaults]
    for _ in range(count - 1):
        points.append({p.name: rng.choice(_probes(p.name)[:2]) if _stem(p.name) == "breaker"
                       else rng.uniform(*INPUT_RANGES[_stem(p.name)]) for p in model.inputs})
    points += [{**defaults, name: 0.01} for name in defaults if _stem(name) == "gate"]
    if "load_ref_change" in defaults:
        points.append({**defaults, "load_ref_change": INPUT_RANGES["load_ref_change"][1]})
    return points


@pytest.mark.parametrize("key", list(REGISTRY))
def test_declared_direct_dependencies_are_the_fmus_behaviour(flavour_paths, key):
    path = flavour_paths[key]
    md = read_model_description(str(path))
    by_index = {i + 1: v for i, v in enumerate(md.modelVariables)}
    inputs = [v for v in md.modelVariables if v.causality == "input"]
    declared = {}
    for unknown in md.outputs:
        dependencies = unknown.dependencies if unknown.dependencies is not None else inputs
        declared[unknown.variable.name] = {v.name for v in dependencies}
    assert all(v.causality == "input" for v in by_index.values() if v.name in
               {d for deps in declared.values() for d in deps})
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), instanceName="probe",
                    modelIdentifier=md.coSimulation.modelIdentifier)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    integer = {v.name for v in md.modelVariables if v.type == "Integer"}

    def outputs():
        return {name: (fmu.getInteger([vr[name]])[0] if name in integer
                       else fmu.getReal([vr[name]])[0]) for name in declared}

    observed = {name: set() for name in declared}
    fmu.instantiate()
    for point in _operating_points(REGISTRY[key].model):
        fmu.reset()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.doStep(0.0, 0.01)
        fmu.setReal([vr[n] for n in point], list(point.values()))
        if point.get("load_ref_change"):
            for n in range(int(SETTLE_FIRST)):
                fmu.doStep(0.01 + n, 1.0)
        before = outputs()
        for v in inputs:
            for probe in _probes(v.name):
                fmu.setReal([vr[v.name]], [probe])
                for name, value in outputs().items():
                    if not (value == before[name] or (math.isnan(value)
                                                      and math.isnan(before[name]))):
                        observed[name].add(v.name)
            fmu.setReal([vr[v.name]], [point[v.name]])
        assert outputs() == before, "setting the inputs back must give the same outputs"
    fmu.terminate()
    fmu.freeInstance()
    for name in declared:
        assert observed[name] <= declared[name], \
            f"{name} moves with {sorted(observed[name] - declared[name])}, not declared"
        assert declared[name] <= observed[name], \
            f"{name} declares {sorted(declared[name] - observed[name])}, but never moves with them"


LOOP = {"governor": "governor_mechanical", "turbine": "turbine_inelastic",
        "rotor": "rotor_isolated"}


def _implausible_at_zero(model) -> list:
    return [p for p in model.inputs if p.plausible and not p.plausible[0] <= 0.0 <= p.plausible[1]]


@pytest.mark.parametrize("key", [k for k, e in REGISTRY.items() if _implausible_at_zero(e.model)])
def test_zero_inputs_in_initialisation_are_refused_with_the_input_named(flavour_paths, key):
    """A master that gives every input 0 during initialisation (fmu-manipulation-toolbox's
    container, cofmupy's default, fmpy's SSP simulator were seen doing so) gets fmi2Error from
    fmi2ExitInitializationMode, and the log names the input and what to connect (or, for a
    linear model, the gate it cannot be linearised at). A rotor may start with no power and
    the breaker open: zeros are an operating point for it."""
    model = REGISTRY[key].model
    zeros = {port.name: 0.0 for port in model.inputs}
    with CoSimulation({"m": flavour_paths[key]}, {"m": zeros}) as simulation:
        with pytest.raises(SimulationError) as failure:
            simulation.run(1.0, 0.01)
    text = str(failure.value)
    assert "status 3 (error)" in text and ("(initialisation) failed" in text
                                           or "fmi2ExitInitializationMode failed" in text)
    if "cannot linearise at gate = 0.0 pu" not in text:
        name = _implausible_at_zero(model)[0].name
        assert f"input {name} = 0.0 pu is not a plausible operating point" in text
        assert "connect" in text and "start value" in text


def test_a_loop_started_from_zeros_fails_at_initialisation_not_later(fmu_dir):
    """The governor, turbine and rotor with every connection 0 during initialisation: the run
    stops at initialisation with the reason, instead of running away with status OK."""
    with CoSimulation({n: fmu_dir / f"{REGISTRY[k].identifier}.fmu" for n, k in LOOP.items()},
                      {"turbine": {"speed": 0.0, "gate": 0.0},
                       "governor": {"speed": 0.0}, "rotor": {"mech_power": 0.0}},
                      connections=[]) as simulation:
        with pytest.raises(SimulationError, match="speed = 0.0 pu is not a plausible"):
            simulation.run(10.0, 0.01)
