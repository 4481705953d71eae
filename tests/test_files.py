"""Parameter files: exact round trips, clear errors, and parameters baked into FMUs."""
from __future__ import annotations

import pytest
from fmpy import read_model_description

from hydrofmu.cli import main
from hydrofmu.exchange.parameter_files import (PLANT_DIR, ParameterSet, appendix_unit, find_plant,
                            load_parameter_set, load_plant_file, plant_from_sheet,
                            save_parameter_set, save_plant, write_shipped_plants)
from hydrofmu.params import ParameterError
from hydrofmu.plant import APPENDIX_PLANT_FILE, appendix_plant
from hydrofmu.registry import REGISTRY


@pytest.mark.parametrize("key", list(REGISTRY))
def test_parameter_set_round_trip_is_exact(tmp_path, key):
    cls = REGISTRY[key].model.Parameters
    # not only the defaults: every value nudged by an awkward binary fraction
    nudged = {}
    for f, info in cls.fields():
        value = getattr(cls(), f.name)
        candidate = value * (1 + 1e-7) + 1e-13 if value else value
        nudged[f.name] = candidate if info.accepts(candidate) else value
    try:
        params = cls(**nudged)
    except ParameterError:
        params = cls()
    original = ParameterSet(key, params)
    path = save_parameter_set(tmp_path / "set.toml", original)
    assert load_parameter_set(path) == original


@pytest.mark.parametrize("models", [
    ("turbine_inelastic", "governor_mechanical", "rotor_isolated"),
    ("turbine_characteristics", "governor_enhanced", "rotor_isolated"),
    ("turbine_surge_tank", "governor_pid", "rotor_isolated")])
def test_plant_round_trip_is_exact(tmp_path, models):
    plant = plant_from_sheet(appendix_plant(), *models, gate=0.8123456789)
    path = save_plant(tmp_path / "plant.toml", plant)
    assert load_plant_file(path) == plant


def test_plant_file_fills_from_the_data_sheet_and_takes_overrides(tmp_path):
    path = tmp_path / "plant.toml"
    save_plant(path, plant_from_sheet(appendix_plant(), "turbine_surge_tank"))
    text = path.read_text()
    assert "[conduit.parameters]" not in text  # every parameter follows from the data sheet
    path.write_text(text.replace('[conduit]\nmodel = "turbine_surge_tank"\n',
                                 '[conduit]\nmodel = "turbine_surge_tank"\n\n'
                                 '[conduit.parameters]\nCs = { value = 2.5, unit = "min" }\n'))
    plant = load_plant_file(path)
    assert plant.conduit.parameters.Cs == 150.0
    reference = REGISTRY["turbine_surge_tank"].model.Parameters.from_plant(appendix_plant())
    assert plant.conduit.parameters.Tw_t == reference.Tw_t
    save_plant(path, plant)  # the value set apart from the data sheet, and only it, is written
    assert '[conduit.parameters]\nCs = { value = 150.0, unit = "s" }\n\n[governor]' in \
        path.read_text()
    assert load_plant_file(path) == plant


def test_a_plant_files_parameters_follow_its_data_sheet(tmp_path):
    """Each number once: a longer penstock in the data sheet is a longer water starting time
    and travel time of the model, with nothing else to edit."""
    path = tmp_path / "plant.toml"
    save_plant(path, plant_from_sheet(appendix_plant(), "turbine_travelling_wave"))
    path.write_text(path.read_text().replace("length = { value = 465.0, unit = \"m\" }",
                                             "length = { value = 3051.1811023622045, "
                                             "unit = \"ft\" }"))
    long, short = load_plant_file(path).conduit.parameters, \
        REGISTRY["turbine_travelling_wave"].model.Parameters()
    assert long.Tw == pytest.approx(2 * short.Tw, rel=1e-12)
    assert long.Te == pytest.approx(2 * short.Te, rel=1e-12)


# ---------------------------------------------------------------- the shipped plant
def test_the_shipped_plant_file_is_what_the_data_sheet_gives(tmp_path):
    """hydrofmu/plants/appendix.toml is what tools/make_plants.py writes from the data sheet
    today, to the byte (run the tool after changing the data sheet), and reads back as the
    Appendix plant with the Fig. 5 conduit, the Fig. 13 governor and the rotor, every
    parameter from the data sheet, at the rated gate."""
    (written,) = write_shipped_plants(tmp_path)
    assert (PLANT_DIR / "appendix.toml").read_text() == written.read_text()
    plant = load_plant_file("appendix")
    assert plant == appendix_unit() and plant.data_sheet == appendix_plant()
    assert [s.model for s in plant.components().values()] == [
        "turbine_surge_tank", "governor_mechanical", "rotor_isolated"]
    for parameter_set in plant.components().values():
        cls = REGISTRY[parameter_set.model].model.Parameters
        assert parameter_set.parameters == cls.from_plant(appendix_plant()) == cls()
    assert plant.governor.parameters.gate_0 == appendix_plant().turbine.rated_gate == 0.9


def test_a_shipped_plant_is_found_by_name_and_an_unknown_name_lists_them(tmp_path):
    assert find_plant("appendix") == PLANT_DIR / "appendix.toml"
    assert find_plant(tmp_path / "mine.toml") == tmp_path / "mine.toml"
    with pytest.raises(ParameterError, match=r"appendix: plant file not found"):
        load_plant_file(tmp_path / "appendix")  # a path, not the shipped plant's name
    with pytest.raises(ParameterError, match=r"nowhere: no such file, nor a shipped plant of "
                                             r"that name: .* shipped plants: appendix$"):
        load_plant_file("nowhere")


def test_a_data_sheet_given_for_a_plant_file_says_what_to_do():
    """The data sheet itself is no plant (it names no conduit model): the error says how to
    get one, where the file was refused with "unknown key(s) generator, ..." before."""
    message = (rf"{APPENDIX_PLANT_FILE}: a plant data sheet, not a plant file: .* \[conduit\], "
               rf"\[governor\] and \[rotor\] .* give the shipped plant 'appendix' "
               rf"\({PLANT_DIR / 'appendix.toml'}\), or copy it")
    with pytest.raises(ParameterError, match=message):
        load_plant_file(APPENDIX_PLANT_FILE)
    with pytest.raises(ParameterError, match=message):
        load_parameter_set(APPENDIX_PLANT_FILE)


@pytest.mark.parametrize("body, message", [
    ('model = "governor_mechanical"\n[parameters]\nRx = { value = 1.0, unit = "pu" }\n',
     r"set.toml \[parameters\]: unknown key 'Rx'"),
    ('model = "governor_mechanical"\n[parameters]\nTR = { unit = "s" }\n',
     r"set.toml \[parameters\]: TR = \{'unit': 's'\}: expected \{ value = <number>"),
    ('model = "governor_mechanical"\n[parameters]\nTR = { value = 8.0, unit = "m" }\n',
     r"set.toml \[parameters\]: TR = 8.0 m: 'm' is a length; expected a time in 's'"),
    ('model = "governor_mechanical"\n[parameters]\nTR = { value = 8.0, unit = "sec" }\n',
     r"set.toml \[parameters\]: TR: unknown unit 'sec'; known units: pu, .*, s, ms, min,"),
    ('model = "governor_mechanical"\n[parameters]\nTR = { value = -8.0, unit = "s" }\n',
     r"set.toml \[parameters\]: .*TR = -8.0 s is out of range"),
    ('model = "governor_nope"\n', r"set.toml: model = 'governor_nope': unknown model"),
    ('[parameters]\n', r"set.toml: missing key 'model'"),
    ('model = "governor_mechanical"\nextra = 1\n', r"set.toml: unknown key\(s\) extra"),
    ('model = "governor_mechanical\n', r"set.toml: not valid TOML"),
])
def test_bad_parameter_files_name_file_key_and_expectation(tmp_path, body, message):
    path = tmp_path / "set.toml"
    path.write_text(body)
    with pytest.raises(ParameterError, match=message):
        load_parameter_set(path)


def test_bad_plant_files(tmp_path):
    path = tmp_path / "plant.toml"
    save_plant(path, plant_from_sheet(appendix_plant()))
    good = path.read_text()
    path.write_text(good.replace('[governor]\nmodel = "governor_mechanical"',
                                 '[governor]\nmodel = "governor_x"'))
    with pytest.raises(ParameterError, match=r"plant.toml \[governor\]: model = 'governor_x'"):
        load_plant_file(path)
    path.write_text(good.replace("lake_level = { value = 307.0", "lake_level = { value = 100.0"))
    with pytest.raises(ParameterError, match=r"plant.toml \[data_sheet\] \[reservoir\].*"
                                             r"tail_level = 166.4 m must be below"):
        load_plant_file(path)
    path.write_text(good.replace('[operating_point]\ngate = { value = 0.9, unit = "pu" }',
                                 '[operating_point]\ngate = 0.9'))
    with pytest.raises(ParameterError, match=r"\[operating_point\]: expected gate = "):
        load_plant_file(path)


def test_build_with_params_bakes_the_start_values(tmp_path):
    params = REGISTRY["governor_mechanical"].model.Parameters(Rp=0.04, TR=6.5, gate_0=0.7)
    path = save_parameter_set(tmp_path / "set.toml", ParameterSet("governor_mechanical", params))
    assert main(["build", "--params", str(path), "--dest", str(tmp_path)]) == 0
    variables = {v.name: v for v in read_model_description(
        str(tmp_path / "HydroGovernorMechanical.fmu")).modelVariables}
    assert float(variables["Rp"].start) == 0.04 and float(variables["TR"].start) == 6.5
    assert float(variables["gate_0"].start) == 0.7


def test_build_with_a_plant_file_builds_its_three_fmus(tmp_path):
    plant = plant_from_sheet(appendix_plant(), "turbine_surge_tank", gate=0.75)
    path = save_plant(tmp_path / "plant.toml", plant)
    assert main(["build", "--params", str(path), "--dest", str(tmp_path / "fmus")]) == 0
    built = sorted(p.name for p in (tmp_path / "fmus").glob("*.fmu"))
    assert built == ["HydroGovernorMechanical.fmu", "HydroTurbineSurgeTank.fmu",
                     "RotorIsolatedLoad.fmu"]
    variables = {v.name: v for v in read_model_description(
        str(tmp_path / "fmus" / "HydroGovernorMechanical.fmu")).modelVariables}
    assert float(variables["gate_0"].start) == 0.75


def test_build_with_the_shipped_plant_builds_fmus_that_sit_in_steady_state(tmp_path):
    """``hydrofmu build --params`` with the shipped plant file: its three FMUs carry the
    plant's parameters, and wired together hold speed 1 to 1e-12 pu over 60 s with no
    disturbance (the initialisation solves the steady state: every derivative is zero to
    rounding; measured: exactly 0)."""
    from hydrofmu.master.run import co_simulate
    from hydrofmu.master.scenario import Scenario

    plant = appendix_unit()
    assert main(["build", "--params", str(PLANT_DIR / "appendix.toml"),
                 "--dest", str(tmp_path)]) == 0
    turbine = {v.name: v for v in read_model_description(
        str(tmp_path / "HydroTurbineSurgeTank.fmu")).modelVariables}
    assert float(turbine["Cs"].start) == plant.conduit.parameters.Cs
    assert float(turbine["Tw_t"].start) == plant.conduit.parameters.Tw_t
    components = {name: s.model for name, s in plant.components().items()}
    result = co_simulate(Scenario(name="appendix", description="", components=components,
                                  stop_time=60.0, step=0.01), tmp_path)
    assert result["rotor.speed"].max() - 1.0 < 1e-12 and 1.0 - result["rotor.speed"].min() < 1e-12
    assert result["governor.gate"][-1] == pytest.approx(0.9, abs=1e-12)
    assert result["turbine.mech_power"][-1] == pytest.approx(result["rotor.elec_power"][-1])
