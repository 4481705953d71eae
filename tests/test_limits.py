"""Physical limits are reported, not hidden: a warning in the log and the limit_flag output."""
from __future__ import annotations

import numpy as np

from hydrofmu.master.cosim import CoSimulation
from hydrofmu.master.scenario import Event


def test_surge_tank_that_empties_is_flagged_and_logged(fmu_paths):
    """Opening the gate fully from a low load drains the tank below a (raised) bottom."""
    with CoSimulation({"t": fmu_paths["turbine_surge_tank"]},
                      {"t": {"tank_bottom": 0.93, "gate": 0.4}}) as simulation:
        result = simulation.run(120.0, 0.01, (Event(1.0, "t", "gate", 1.0),))
        messages = "\n".join(simulation.messages)
    flag = result["t.limit_flag"]
    level = result["t.tank_level"]
    assert np.all((flag == 1.0) == (level < 0.93))
    assert flag.max() == 1.0 and flag[0] == 0.0
    assert "[WARNING]" in messages and "the surge tank is empty" in messages


def test_overflow_and_negative_head_in_the_method_of_characteristics(fmu_paths):
    """An instantaneous full closure: the water hammer's reflection drives the head at the
    turbine below zero (column separation), and the tank rises above a (lowered) top."""
    with CoSimulation({"t": fmu_paths["turbine_characteristics"]},
                      {"t": {"tank_top": 1.02}}) as simulation:
        result = simulation.run(120.0, 0.01, (Event(1.0, "t", "gate", 0.0),))
        messages = "\n".join(simulation.messages)
    flag = result["t.limit_flag"].astype(int)
    assert np.any(flag & 4) and np.any(flag & 2)
    assert "column separation" in messages and "overflows" in messages
    assert np.all((flag & 2 > 0) == (result["t.tank_level"] > 1.02))


def test_gate_outside_its_range_and_negative_head_of_the_turbines(fmu_paths):
    """The Fig. 2 turbine flags a gate input above 1 and below 0; the travelling-wave
    turbine flags the negative head of the wave reflected after an instantaneous closure."""
    with CoSimulation({"t": fmu_paths["turbine_inelastic"]}) as simulation:
        result = simulation.run(3.0, 0.01, (Event(1.0, "t", "gate", 1.2),
                                            Event(2.0, "t", "gate", -0.1)))
        messages = "\n".join(simulation.messages)
    assert set(result["t.limit_flag"]) == {0.0, 8.0}
    assert "gate input is outside [0, 1]" in messages
    with CoSimulation({"t": fmu_paths["turbine_travelling_wave"]},
                      {"t": {"f_p": 0.0}}) as simulation:
        result = simulation.run(3.0, 0.01, (Event(1.0, "t", "gate", 0.0),))
    assert np.any(result["t.limit_flag"].astype(int) & 4)
    assert np.all((result["t.limit_flag"].astype(int) & 4 > 0) == (result["t.head"] < 0))


def test_governor_demanding_beyond_its_gate_limit_is_flagged(fmu_paths):
    """In a total load rejection the Fig. 13 governor closes the gate to GMIN and keeps
    demanding more: the flag rises once the gate sits on the limit, with one warning."""
    loop = {"governor": fmu_paths["governor_mechanical"],
            "turbine": fmu_paths["turbine_inelastic"], "rotor": fmu_paths["rotor_isolated"]}
    with CoSimulation(loop) as simulation:
        result = simulation.run(20.0, 0.01, (Event(1.0, "rotor", "breaker", 0.0),))
        messages = [m for m in simulation.messages if "demands a gate beyond" in m]
    flag, gate = result["governor.limit_flag"], result["governor.gate"]
    assert flag[0] == 0.0 and flag[-1] == 16.0
    assert np.all(gate[flag == 16.0] == 0.0)
    assert len(messages) == 1


def test_several_penstocks_flag_any_unit():
    from hydrofmu.models.conduits.penstocks import penstock_family

    model = penstock_family(3, True)()
    u = model.default_inputs()
    assert model._limit_flag([0.9, -0.1, 0.8], u) == 4.0
    assert model._limit_flag([-0.2, -0.1, 0.8], (1.2, 1.0, 0.9, 1.0, 0.9, 1.0)) == 12.0
    assert model._limit_flag([0.9, 0.9, 0.8], u) == 0.0
