"""Units in files (issue 15): values in compatible units are converted exactly, in parameter
files, data sheets and scenario files alike; other units are refused naming the file, key,
value, the unit given and the unit expected."""
from __future__ import annotations

import dataclasses

import pytest

from hydrofmu.exchange.toml import to_toml
from hydrofmu.master.scenario import SCENARIO_DIR, load_scenario
from hydrofmu.params import ParameterError
from hydrofmu.exchange.parameter_files import load_data_sheet
from hydrofmu.plant import appendix_plant, data_sheet_table, per_unit
from hydrofmu.registry import REGISTRY
from hydrofmu.units import DEFINITIONS, UNITS, UnitError, convert, same_quantity
from hydrofmu.sweep.study import load_study


@pytest.mark.parametrize("value, given, wanted, expected", [
    (50, "ms", "s", 0.05),
    (1000, "ft", "m", 304.8),
    (0.1, "min", "s", 6.0),
    (3.85, "km", "m", 3850.0),
    (1, "ft2", "m2", 0.09290304),
    (1, "ft3/s", "m3/s", 0.028316846592),
    (10, "ft/s", "m/s", 3.048),
    (90940, "kW", "MW", 90.94),
    (100000, "kVA", "MVA", 100.0),
    (304.8, "m", "ft", 1000.0),
    (0.05, "s", "ms", 50.0),
    (0.9, "pu", "pu", 0.9),
])
def test_conversions_are_exact(value, given, wanted, expected):
    """Correctly rounded from the exact factors (1 ft = 0.3048 m exactly): the same float as
    the decimal number written in the other unit, to the last bit."""
    assert convert(value, given, wanted, "f") == expected


def test_a_head_loss_coefficient_in_feet():
    """h = f Q^2 in feet and ft3/s is the same head loss as in metres and m3/s."""
    f_ft = 2.0  # ft per (ft3/s)^2
    q_m3 = 10.0
    head_m = f_ft * (q_m3 / 0.3048 ** 3) ** 2 * 0.3048
    assert convert(f_ft, "ft/(ft3/s)2", "m/(m3/s)2", "f") * q_m3 ** 2 == \
        pytest.approx(head_m, rel=1e-14)


@pytest.mark.parametrize("given, wanted, message", [
    ("m", "s", r"f.toml: step = 1 m: 'm' is a length; expected a time in 's' \(or 'ms', "
               r"'min'\)"),
    ("ft3/s", "m", r"'ft3/s' is a flow; expected a length in 'm' \(or 'km', 'ft'\)"),
    ("1", "pu", r"'1' is a plain number; expected 'pu' \(a per-unit value takes only its own"),
    ("pu/pu", "pu", r"'pu/pu' is a per-unit value; expected 'pu'"),
    ("pu/s", "1/s", r"'pu/s' is a per-unit value; expected a rate in '1/s'$"),
    ("MW", "MVA", r"'MW' is an active power; expected an apparent power in 'MVA' \(or 'kVA'\)"),
])
def test_a_unit_of_another_quantity_is_refused_naming_both(given, wanted, message):
    with pytest.raises(UnitError, match=message):
        convert(1, given, wanted, "f.toml: step")


def test_an_unknown_unit_is_refused_naming_the_known_ones():
    with pytest.raises(UnitError, match=r"f.toml: TR: unknown unit 'sec'; known units: pu, "
                                        r"pu/pu, .*, s, ms, min, .*, ft, .*, kVA$"):
        convert(8, "sec", "s", "f.toml: TR")
    with pytest.raises(UnitError, match=r"f.toml: TR = 'x': expected a finite number \(in s\)"):
        convert("x", "s", "s", "f.toml: TR")


def test_compatibility_is_computed_from_the_exponents():
    """Every pair of units converts iff the exponents agree (and per-unit names and apparent
    power stay apart): no pair is listed by hand."""
    for name, unit in DEFINITIONS.items():
        for other in same_quantity(name):
            assert DEFINITIONS[other].exponents == unit.exponents
            assert convert(1.0, other, name, "f") > 0
    assert same_quantity("pu") == ["pu"] and same_quantity("1") == ["1"]
    assert same_quantity("s") == ["s", "ms", "min"]


def test_the_fmi_unit_definitions_of_the_models_units_are_unchanged():
    assert UNITS["s"] == {"s": 1} and UNITS["pu"] == {} and UNITS["m3/s"] == {"m": 3, "s": -1}
    assert UNITS["MW"] == {"kg": 1, "m": 2, "s": -3, "factor": 1e6}
    assert UNITS["ft"] == {"m": 1, "factor": 0.3048}


# ---------------------------------------------------------------- data sheets
_IMPERIAL = {  # metric unit -> (imperial unit, value in it), by plain float arithmetic
    "m": ("ft", lambda v: v / 0.3048),
    "m2": ("ft2", lambda v: v / 0.3048 ** 2),
    "m/s": ("ft/s", lambda v: v / 0.3048),
    "m3/s": ("ft3/s", lambda v: v / 0.3048 ** 3),
    "m/(m3/s)2": ("ft/(ft3/s)2", lambda v: v * 0.3048 ** 5),
    "MW": ("kW", lambda v: v * 1000),
    "MVA": ("kVA", lambda v: v * 1000),
}


def test_a_data_sheet_in_feet_gives_the_per_unit_constants_of_the_metric_one(tmp_path):
    """The Appendix data sheet written in ft, ft2, ft/s, ft3/s, ft/(ft3/s)2, kW and kVA (and
    its governor times in ms and min) is the same plant: every per-unit constant and every
    model parameter agree to 1e-12 relative (the feet values are rounded once each)."""
    table = data_sheet_table(appendix_plant())
    converted = 0
    for section in ("generator", "turbine", "reservoir", "penstock", "tunnel",
                    "surge_chamber"):
        for key, entry in table[section].items():
            if entry["unit"] in _IMPERIAL:
                unit, to_imperial = _IMPERIAL[entry["unit"]]
                table[section][key] = {"value": to_imperial(entry["value"]), "unit": unit}
                converted += 1
    table["governor"]["Tp"] = {"value": 20.0, "unit": "ms"}
    table["governor"]["TR"] = {"value": 8.0 / 60, "unit": "min"}
    assert converted == 17
    path = tmp_path / "imperial.toml"
    path.write_text(to_toml(table))
    assert 'unit = "ft3/s"' in path.read_text()
    imperial, metric = per_unit(load_data_sheet(path)), per_unit(appendix_plant())
    for name, value in dataclasses.asdict(metric).items():
        if isinstance(value, dict):  # a conduit
            for key, v in value.items():
                assert dataclasses.asdict(imperial)[name][key] == pytest.approx(v, rel=1e-12)
        elif value is not None:
            assert getattr(imperial, name) == pytest.approx(value, rel=1e-12), name
    sheet = load_data_sheet(path)
    for key in ("turbine_surge_tank", "governor_mechanical", "rotor_isolated"):
        cls = REGISTRY[key].model.Parameters
        ours, reference = cls.from_plant(sheet).as_dict(), cls.from_plant(appendix_plant())
        assert ours == pytest.approx(reference.as_dict(), rel=1e-12), key
    assert REGISTRY["governor_mechanical"].model.Parameters.from_plant(sheet).Tp == 0.02


# ---------------------------------------------------------------- scenario files
WITH_UNITS = """
name = "load_rejection"
stop_time = { value = 1, unit = "min" }
step = { value = 10, unit = "ms" }
[components]
governor = "governor_mechanical"
turbine = "turbine_inelastic"
rotor = "rotor_isolated"
[parameters.governor]
TR = { value = 0.1, unit = "min" }
Tp = { value = 20, unit = "ms" }
Rp = { value = 0.04, unit = "pu" }
Tg = 0.5
[inputs.turbine]
gate = { value = 0.9, unit = "pu" }
[[events]]
time = { value = 1000, unit = "ms" }
input = "rotor.load_change"
value = { value = -0.2, unit = "pu" }
"""


def test_a_scenario_with_units_is_the_scenario_in_plain_numbers(tmp_path):
    path = tmp_path / "units.toml"
    path.write_text(WITH_UNITS)
    plain = load_scenario(SCENARIO_DIR / "load_rejection.toml")
    scenario = load_scenario(path)
    assert (scenario.stop_time, scenario.step) == (60.0, 0.01) == (plain.stop_time, plain.step)
    assert scenario.events == plain.events
    assert scenario.parameters == {"governor": {"TR": 6.0, "Tp": 0.02, "Rp": 0.04, "Tg": 0.5}}
    assert scenario.inputs == {"turbine": {"gate": 0.9}}
    assert all(type(v) is float for values in scenario.start_values().values()
               for v in values.values())


def test_a_study_reads_a_scenario_with_units(tmp_path):
    (tmp_path / "units.toml").write_text(WITH_UNITS)
    (tmp_path / "study.toml").write_text('scenario = "units.toml"\n[grid]\n'
                                         '"governor.Rt" = [0.3, 0.4]\n')
    study = load_study(tmp_path / "study.toml")
    assert study.scenario.parameters["governor"]["TR"] == 6.0
    assert study.start_values(study.cases[1])["governor"] == {
        "TR": 6.0, "Tp": 0.02, "Rp": 0.04, "Tg": 0.5, "Rt": 0.4}


@pytest.mark.parametrize("old, new, message", [
    ('step = { value = 10, unit = "ms" }', 'step = { value = 1, unit = "m" }',
     r"units.toml: step = 1 m: 'm' is a length; expected a time in 's'"),
    ('step = { value = 10, unit = "ms" }', 'step = { value = 7, unit = "ms" }',
     r"units.toml: step \(7 ms\) = 0.007: stop time 60 s is not a whole number of steps"),
    ('stop_time = { value = 1, unit = "min" }', 'stop_time = { value = 1, unit = "furlong" }',
     r"units.toml: stop_time: unknown unit 'furlong'; known units: pu, "),
    ('stop_time = { value = 1, unit = "min" }', 'stop_time = { value = -1, unit = "min" }',
     r"units.toml: stop_time \(-1 min\) = -60.0: expected a number > 0 \(s\)"),
    ('Rp = { value = 0.04, unit = "pu" }', 'Rp = { value = 4, unit = "1" }',
     r"\[parameters.governor\] Rp = 4 1: '1' is a plain number; expected 'pu'"),
    ('TR = { value = 0.1, unit = "min" }', 'TR = { value = -0.1, unit = "min" }',
     r"\[parameters.governor\]: .*TR = -6.0 s is out of range"),
    ('TR = { value = 0.1, unit = "min" }', 'TR = { value = 0.1 }',
     r"\[parameters.governor\] TR = \{'value': 0.1\}: expected a number \(in s\) or "
     r"\{ value = <number>, unit = \"s\" \}"),
    ('gate = { value = 0.9, unit = "pu" }', 'gate = { value = 0.9, unit = "m" }',
     r"\[inputs.turbine\] gate = 0.9 m: 'm' is a length; expected 'pu'"),
    ('time = { value = 1000, unit = "ms" }', 'time = { value = 2, unit = "min" }',
     r"events\[0\]: time \(2 min\) = 120.0: expected a time in \[0, 60\) s"),
    ('time = { value = 1000, unit = "ms" }', 'time = { value = 1, unit = "pu" }',
     r"events\[0\]: time = 1 pu: 'pu' is a per-unit value; expected a time in 's'"),
    ('value = { value = -0.2, unit = "pu" }', 'value = { value = -0.2, unit = "MW" }',
     r"events\[0\]: value = -0.2 MW: 'MW' is an active power; expected 'pu'"),
])
def test_a_bad_value_with_a_unit_names_the_file_key_value_and_units(tmp_path, old, new,
                                                                     message):
    assert old in WITH_UNITS
    path = tmp_path / "units.toml"
    path.write_text(WITH_UNITS.replace(old, new))
    with pytest.raises(ParameterError, match=message):
        load_scenario(path)
