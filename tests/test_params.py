"""Parameter validation: every bad value names the parameter, the value and the valid range."""
from __future__ import annotations

import dataclasses
import math

import pytest

from hydrofmu.models.governors.mechanical import (
    MechanicalHydraulicGovernorParameters as GovernorParams)
from hydrofmu.models.machines.rotor import RotorIsolatedLoadParameters
from hydrofmu.models.conduits.turbine import InelasticTurbineParameters
from hydrofmu.params import ParameterError, parameter_table
from hydrofmu.plant import appendix_plant
from hydrofmu.registry import REGISTRY


@pytest.mark.parametrize("cls, name, value, expected", [
    (GovernorParams, "Tg", -0.5, r"Tg = -0.5 s is out of range: expected >= 0.001 and <= 100"),
    (GovernorParams, "TR", 0.0, r"TR = 0.0 s is out of range: expected >= 0.01 and <= 1000"),
    (GovernorParams, "Tp", math.nan, r"Tp = nan s is out of range"),
    (GovernorParams, "MXGTCR", 0.1, r"MXGTCR = 0.1 pu/s is out of range: expected >= -100 and < 0"),
    (InelasticTurbineParameters, "Tw", 0.0,
     r"Tw = 0.0 s is out of range: expected >= 0.01 and <= 100"),
    (InelasticTurbineParameters, "q_nl", 1.5, r"q_nl = 1.5 pu .*expected >= 0 and < 1"),
    (InelasticTurbineParameters, "At", math.inf, r"At = inf pu is out of range"),
    (RotorIsolatedLoadParameters, "H", -4.0,
     r"H = -4.0 s is out of range: expected >= 0.1 and <= 100"),
])
def test_out_of_range_parameter_is_named_with_value_and_range(cls, name, value, expected):
    with pytest.raises(ParameterError, match=expected):
        cls(**{name: value})


def test_gmin_above_gmax_is_refused():
    with pytest.raises(ParameterError, match=r"GMIN = 0.8 pu must be below GMAX = 0.5 pu"):
        GovernorParams(GMIN=0.8, GMAX=0.5, gate_0=0.6)


def test_initial_gate_outside_limits_is_refused():
    with pytest.raises(ParameterError, match=r"gate_0 = 0.95 pu must lie within"):
        GovernorParams(GMAX=0.9, gate_0=0.95)


def test_replace_validates_again():
    with pytest.raises(ParameterError, match="Rt"):
        dataclasses.replace(GovernorParams(), Rt=-1.0)


def test_non_number_is_refused():
    with pytest.raises(ParameterError, match=r"H = '4': expected a number"):
        RotorIsolatedLoadParameters(H="4")


def test_every_parameter_has_unit_description_and_valid_default():
    for e in REGISTRY.values():
        params = e.model.Parameters()  # defaults validate
        for row in parameter_table(type(params)):
            assert row["unit"] and row["description"], (e.key, row)


def test_governor_defaults_are_the_appendix_governor_section():
    assert GovernorParams.from_plant(appendix_plant()) == GovernorParams()


def test_from_mapping_checks_keys_and_units():
    with pytest.raises(ParameterError, match=r"plant.toml \[governor\]: unknown key 'Rx'"):
        GovernorParams.from_mapping({"Rx": {"value": 1, "unit": "pu"}}, "plant.toml [governor]")
    with pytest.raises(ParameterError, match=r"f \[governor\]: TR = 8 m: 'm' is a length; "
                                             r"expected a time in 's' \(or 'ms', 'min'\)"):
        GovernorParams.from_mapping({"TR": {"value": 8, "unit": "m"}}, "f [governor]")
    with pytest.raises(ParameterError, match=r"f \[governor\]: Rp = 0.05 1: '1' is a plain "
                                             r"number; expected 'pu' \(a per-unit value"):
        GovernorParams.from_mapping({"Rp": {"value": 0.05, "unit": "1"}}, "f [governor]")
    with pytest.raises(ParameterError, match=r"TR = 8: expected \{ value = <number>"):
        GovernorParams.from_mapping({"TR": 8}, "f [governor]")


@pytest.mark.parametrize("key", list(REGISTRY))
def test_defaults_are_the_appendix_data_sheet_through_from_plant(key):
    """One mapping from a data sheet to each model's parameters: the defaults are it, applied
    to the Appendix plant."""
    cls = REGISTRY[key].model.Parameters
    assert cls.from_plant(appendix_plant()) == cls()


def test_a_different_data_sheet_gives_different_parameters(tmp_path):
    """Doubling the penstock length doubles its water starting time and travel time."""
    from hydrofmu.exchange.parameter_files import load_data_sheet
    from hydrofmu.plant import APPENDIX_PLANT_FILE

    path = tmp_path / "long.toml"
    path.write_text(APPENDIX_PLANT_FILE.read_text().replace(
        'length = { value = 465.0', 'length = { value = 930.0'))
    sheet = load_data_sheet(path)
    for key in ("turbine_inelastic", "turbine_travelling_wave"):
        cls = REGISTRY[key].model.Parameters
        assert cls.from_plant(sheet).Tw == pytest.approx(2 * cls().Tw, rel=1e-12)
    assert REGISTRY["turbine_travelling_wave"].model.Parameters.from_plant(sheet).Te == \
        pytest.approx(2 * REGISTRY["turbine_travelling_wave"].model.Parameters().Te)
