"""The Appendix data sheet and its conversion to per unit (MODELS.md section 1).

Independent references: the formulas of sec. 2.1 evaluated by hand on the Appendix numbers,
and the per-unit values the paper itself quotes (Te = 0.42 s, surge period about 3 minutes,
Tw = 1.83 s, At = 1.004), which the Appendix numbers do not reproduce exactly.
"""
from __future__ import annotations

import math
import shutil

import pytest

from hydrofmu.params import ParameterError
from hydrofmu.exchange.parameter_files import load_data_sheet
from hydrofmu.plant import APPENDIX_PLANT_FILE, appendix_per_unit, per_unit


def test_per_unit_constants_follow_the_formulas_of_section_2_1():
    pu = appendix_per_unit()
    h_base = 307.0 - 166.4
    q_base = 71.43 / (0.90 * math.sqrt(138.9 / h_base))  # q = G sqrt(h) through rated point
    assert pu.h_base == pytest.approx(140.6, rel=1e-12)
    assert pu.q_base == pytest.approx(q_base, rel=1e-12)
    assert pu.penstock.Tw == pytest.approx(465 * q_base / (9.81 * 15.2 * h_base), rel=1e-12)
    assert pu.tunnel.Tw == pytest.approx(3850 * q_base / (9.81 * 38.5 * h_base), rel=1e-12)
    assert pu.penstock.Zo == pytest.approx(pu.penstock.Tw / (465 / 1100), rel=1e-12)
    assert pu.penstock.f == pytest.approx(0.0003042 * q_base ** 2 / h_base, rel=1e-12)
    assert pu.f_orifice == pytest.approx(0.0040751 * q_base ** 2 / h_base, rel=1e-12)
    assert pu.Cs == pytest.approx(78.5 * h_base / q_base, rel=1e-12)
    q_r, q_nl, h_r = 71.43 / q_base, 4.3 / q_base, 138.9 / h_base
    assert pu.At == pytest.approx(0.9094 / (h_r * (q_r - q_nl)), rel=1e-12)


def test_per_unit_constants_against_the_papers_quoted_values():
    pu = appendix_per_unit()
    assert pu.penstock.Te == pytest.approx(0.42, abs=0.005)  # Fig. 24: Te = 0.42 s
    period = 2 * math.pi * math.sqrt(pu.Cs * pu.tunnel.Tw)  # eq. 25
    assert period == pytest.approx(180.0, rel=0.02)  # sec. 4.3: "3 minutes"
    # The paper's Tw = 1.83 s and At = 1.004 (sec. 4.2) are not reproduced by its own
    # Appendix data; the derivation from the data stays within 4 % and 10 % of them.
    assert pu.penstock.Tw == pytest.approx(1.83, rel=0.04)
    assert pu.At == pytest.approx(1.004, rel=0.10)


def _write_variant(tmp_path, old: str, new: str):
    text = APPENDIX_PLANT_FILE.read_text()
    assert old in text
    path = tmp_path / "plant.toml"
    path.write_text(text.replace(old, new))
    return path


def test_tail_level_above_lake_level_is_refused(tmp_path):
    path = _write_variant(tmp_path, 'tail_level = { value = 166.4', 'tail_level = { value = 310.0')
    with pytest.raises(ParameterError, match=r"plant.toml \[reservoir\].*tail_level = 310.0 m "
                                             r"must be below lake_level = 307.0 m"):
        load_data_sheet(path)


def test_negative_head_is_refused(tmp_path):
    path = _write_variant(tmp_path, 'rated_head = { value = 138.9', 'rated_head = { value = -5.0')
    with pytest.raises(ParameterError, match=r"\[turbine\].*rated_head = -5.0 m is out of range"):
        load_data_sheet(path)


def test_rated_head_above_static_head_is_refused(tmp_path):
    path = _write_variant(tmp_path, 'rated_head = { value = 138.9', 'rated_head = { value = 150.0')
    with pytest.raises(ParameterError, match=r"rated_head = 150.0 m exceeds the static head"):
        load_data_sheet(path)


def test_wrong_unit_missing_value_unknown_key_name_file_and_key(tmp_path):
    path = _write_variant(tmp_path, 'length = { value = 465.0, unit = "m" }',
                          'length = { value = 465.0, unit = "m2" }')
    with pytest.raises(ParameterError, match=r"plant.toml \[penstock\]: length = 465.0 m2: "
                                             r"'m2' is an area; expected a length in 'm'"):
        load_data_sheet(path)
    path = _write_variant(tmp_path, 'area = { value = 15.2, unit = "m2" }\n', '')
    with pytest.raises(ParameterError, match=r"\[penstock\]: missing value\(s\) area"):
        load_data_sheet(path)
    path = _write_variant(tmp_path, '[penstock]',
                          '[penstock]\ndiameter = { value = 4.4, unit = "m" }')
    with pytest.raises(ParameterError, match=r"\[penstock\]: unknown key 'diameter'"):
        load_data_sheet(path)


def test_plant_without_tunnel_and_surge_chamber(tmp_path):
    text = APPENDIX_PLANT_FILE.read_text()
    start, end = text.index("[tunnel]"), text.index("# Governor settings")
    path = tmp_path / "simple.toml"
    path.write_text(text[:start] + text[end:])
    pu = per_unit(load_data_sheet(path))
    assert pu.tunnel is None and pu.Cs is None
    assert pu.penstock == appendix_per_unit().penstock


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(ParameterError, match="not found"):
        load_data_sheet(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    shutil.copy(APPENDIX_PLANT_FILE, bad)
    bad.write_text(bad.read_text() + "\n[[[")
    with pytest.raises(ParameterError, match=r"bad.toml: not valid TOML"):
        load_data_sheet(bad)
