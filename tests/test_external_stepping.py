"""A plant stepped by another master (``CoSimulation.start``/``step``/``outputs``, and
``Batch`` for several at once) runs on the native engine where every FMU is native, and gives
the fmpy engine's outputs to the last bit after every step: the same FMI calls with the same
arguments in the same order. Its failures are the fmpy engine's errors, word for word."""
from __future__ import annotations

import numpy as np
import pytest

from hydrofmu.master.batch import Batch
from hydrofmu.master.cosim import CoSimulation, SimulationError

STEP = 0.01
H = 3.0  # the outside master's rotor: inertia 2H [s], as the isolated rotor of the scenarios


def plant(fmu_paths, engine, gate_0=0.762):
    """Governor (Fig. 13) and turbine (Fig. 2), the rotor left to the outside master."""
    fmus = {"governor": fmu_paths["governor_mechanical"],
            "turbine": fmu_paths["turbine_inelastic"]}
    simulation = CoSimulation(fmus, {"governor": {"gate_0": gate_0}}, engine=engine)
    assert simulation.engine == engine, simulation.engine_reason
    return simulation


def swing(speed: float, mech_power: float, load: float) -> float:
    """The outside master's own rotor: one explicit Euler step of 2H dw/dt = Pm - Pe."""
    return speed + STEP * (mech_power - load) / (2 * H)


def drive(simulations, steps: int, step_all) -> list[np.ndarray]:
    """Steps the plants with an outside rotor each; a 0.1 pu load step at 1 s. The outputs
    of every plant after every step."""
    speeds = [1.0] * len(simulations)
    loads = [s.output("turbine.mech_power") for s in simulations]
    trace = []
    for n in range(steps):
        t = n * STEP
        step_all(t, [{"governor.speed": w, "turbine.speed": w} for w in speeds])
        trace.append(np.concatenate([s.outputs() for s in simulations]))
        for k, s in enumerate(simulations):
            load = loads[k] + (0.1 if t >= 1.0 else 0.0)
            speeds[k] = swing(speeds[k], s.output("turbine.mech_power"), load)
    return trace


def one_by_one(simulations):
    return lambda t, inputs: [s.step(t, STEP, i) for s, i in zip(simulations, inputs)]


def test_a_plant_stepped_from_outside_is_the_same_to_the_bit_on_both_engines(fmu_paths):
    traces = {}
    for engine in ("fmpy", "native"):
        with plant(fmu_paths, engine) as simulation:
            simulation.start(0.0, 20.0)
            assert (simulation._external is not None) == (engine == "native")
            traces[engine] = drive([simulation], 2000, one_by_one([simulation]))
    fmpy, native = np.array(traces["fmpy"]), np.array(traces["native"])
    assert fmpy.tobytes() == native.tobytes()
    assert np.ptp(fmpy, axis=0).max() > 0.01  # the load step moved the plant


def test_a_batch_of_plants_is_each_plant_stepped_alone(fmu_paths):
    """Three plants at three operating points, in one call per step, against each stepped by
    its own CoSimulation.step on the fmpy engine."""
    points = (0.5, 0.762, 0.9)
    traces = {}
    for engine in ("fmpy", "native"):
        simulations = [plant(fmu_paths, engine, gate) for gate in points]
        try:
            for s in simulations:
                s.start(0.0, 10.0)
            if engine == "native":
                batch = Batch(simulations)
                assert batch.engine == "native"
                step_all = lambda t, inputs: batch.step(t, STEP, inputs)  # noqa: E731
            else:
                step_all = one_by_one(simulations)
            traces[engine] = np.array(drive(simulations, 500, step_all))
        finally:
            for s in simulations:
                s.close()
    assert traces["fmpy"].tobytes() == traces["native"].tobytes()
    width = traces["fmpy"].shape[1] // len(points)
    assert not np.array_equal(traces["fmpy"][:, :width], traces["fmpy"][:, width:2 * width])


def test_a_batch_with_an_fmpy_plant_steps_each_in_turn(fmu_paths):
    with plant(fmu_paths, "fmpy") as a, plant(fmu_paths, "native") as b:
        a.start(0.0, 1.0)
        b.start(0.0, 1.0)
        batch = Batch([a, b])
        assert batch.engine == "fmpy"
        batch.step(0.0, STEP, [{"governor.speed": 1.001}, {"governor.speed": 1.001}])
        assert a.outputs().tobytes() == b.outputs().tobytes()
        with pytest.raises(ValueError, match="1 sets of inputs for 2 co-simulations"):
            batch.step(STEP, STEP, [{}])


def errors(fmu_paths, inputs) -> list[str]:
    """The error of a step with these inputs, on each engine."""
    messages = []
    for engine in ("fmpy", "native"):
        with plant(fmu_paths, engine) as simulation:
            simulation.start(0.0, 1.0)
            simulation.step(0.0, STEP, {"governor.speed": 1.0})
            with pytest.raises(SimulationError) as error:
                simulation.step(STEP, STEP, inputs)
            messages.append(str(error.value))
    return messages


@pytest.mark.parametrize("inputs, expected", [
    ({"governor.speed": float("nan")}, "governor: setting speed = nan failed at t = 0.01 s"),
    ({"governor.speed": 1.0, "turbine.speed": float("inf")},
     "turbine: setting speed = inf failed at t = 0.01 s"),
    ({"governor.sped": 1.0}, "governor: no input or parameter 'sped'"),
    ({"rotor.speed": 1.0}, "no component 'rotor'; components: governor, turbine"),
])
def test_a_failed_step_is_the_same_error_on_both_engines(fmu_paths, inputs, expected):
    fmpy, native = errors(fmu_paths, inputs)
    assert fmpy == native
    assert fmpy.startswith(expected), fmpy


def test_a_failure_in_a_batch_names_its_plant_and_stops_there(fmu_paths):
    simulations = [plant(fmu_paths, "native", gate) for gate in (0.5, 0.762, 0.9)]
    try:
        for s in simulations:
            s.start(0.0, 1.0)
        batch = Batch(simulations)
        batch.step(0.0, STEP, [{"governor.speed": 1.0}] * 3)
        first, last = simulations[0].outputs().copy(), simulations[2].outputs().copy()
        with pytest.raises(SimulationError, match=r"^governor: setting speed = nan failed at "
                                                  r"t = 0.01 s \(fmi2SetReal failed"):
            batch.step(STEP, STEP, [{"governor.speed": 1.001}, {"governor.speed": np.nan},
                                    {"governor.speed": 1.001}])
        assert simulations[2].outputs().tobytes() == last.tobytes()  # not stepped
        assert simulations[0].outputs().tobytes() != first.tobytes()  # stepped
    finally:
        for s in simulations:
            s.close()
