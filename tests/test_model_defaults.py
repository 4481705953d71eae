"""The C a model file does not write: model_defaults.h and the structs of config.h, generated
from the variable table (hydrofmu.backends.native.headers). A model file holds its equations;
what every model has (the size of ModelData, the parameters read by name, the setpoints saved
and restored, the defaults of the functions it leaves out) is written once, here.
"""
from __future__ import annotations

import re

import pytest

from hydrofmu.backends.native.build import MODELS_DIR, native_source
from hydrofmu.backends.native.headers import (defined_functions, member_access,
                                              model_defaults_header, struct_members)
from hydrofmu.fmu.variables import variable_table
from hydrofmu.registry import REGISTRY, entry

MODEL_FILES = sorted({native_source(entry(key)) for key in REGISTRY}, key=lambda p: p.name)
TEXT = """
static double helper(const ModelData *m);
int model_initialize(ModelData *m, const double *u, double *x,
                     HfInstance *instance) {
    return helper(m) > 0.0 ? model_step_bound(m, x, u) > 0.0 : 0;
}
void model_output(const ModelData *m, const double *x, const double *u, double *y) { }
double model_step_bound(const ModelData *m, const double *x, const double *u);
"""


def test_the_scan_finds_definitions_and_not_declarations_or_calls():
    assert defined_functions(TEXT) == {"model_initialize", "model_output"}


def _table(key="governor_mechanical"):
    model = REGISTRY[key].model
    return variable_table(model, model.Parameters(), model_exchange=model.has_ode)


def test_a_model_file_without_its_equations_is_refused_by_name():
    with pytest.raises(ValueError, match=r"x\.c does not define model_output, model_advance "
                                         r"or model_derivatives"):
        model_defaults_header(identifier="X", model_file="x.c", model_exchange=False,
                              model_text="int model_initialize(ModelData *m) {\n}\n",
                              table=_table())
    with pytest.raises(ValueError, match=r"model_derivatives \(the model has an ODE form\)"):
        model_defaults_header(identifier="X", model_file="x.c", model_exchange=True,
                              model_text=TEXT.replace("model_step_bound(m, x, u)", "1")
                              + "int model_advance(ModelData *m) {\n}\n", table=_table())


def test_a_model_file_that_writes_what_the_table_writes_is_refused():
    with pytest.raises(ValueError, match="defines model_data_size, which the variable table "
                                         "writes"):
        model_defaults_header(identifier="X", model_file="x.c", model_exchange=False,
                              model_text=TEXT + "size_t model_data_size(void) {\n}\n"
                              + "int model_advance(ModelData *m) {\n}\n", table=_table())


def test_the_parameters_of_n_units_are_arrays_and_nothing_else_is():
    names = ["Tw_t", "Tw_1", "f_1", "Tw_2", "f_2", "GATE1", "GATE2", "K_2", "At"]
    assert struct_members(names) == [("Tw_t", 0, ["Tw_t"]), ("Tw", 2, ["Tw_1", "Tw_2"]),
                                     ("f", 2, ["f_1", "f_2"]), ("GATE1", 0, ["GATE1"]),
                                     ("GATE2", 0, ["GATE2"]), ("K_2", 0, ["K_2"]),
                                     ("At", 0, ["At"])]
    assert member_access(names)["Tw_2"] == "Tw[1]"


def _functions(text: str) -> dict[str, str]:
    """model function -> its definition, whitespace and comments folded."""
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    found = {}
    for match in re.finditer(r"^[A-Za-z_][\w \t*]*?\b(model_\w+)\s*\([^;{]*\)\s*\{", text,
                             flags=re.M):
        end = text.index("\n}", match.end())
        found[match.group(1)] = " ".join(text[match.start():end + 2].split())
    return found


@pytest.mark.parametrize("path", MODEL_FILES, ids=lambda p: p.stem)
def test_a_model_file_holds_equations_only(path):
    """No model file reads a parameter by its index or types what the table writes: no
    parameter copied out of p[], no size, no default of a model function written again (each
    function it defines differs from the one model_defaults.h would give), and it ends by
    including model_defaults.h."""
    text = path.read_text()
    assert not re.search(r"\bp\[P_", text)
    assert not re.search(r"HF_NO_\w+|HF_NOTHING_TO_PROJECT", text)
    assert text.rstrip().endswith('#include "model_defaults.h"')
    key = next(k for k in REGISTRY if native_source(entry(k)) == path)
    model = REGISTRY[key].model
    # what model_defaults.h gives for each function when the model file leaves it out
    stub = "\n".join(f"void {name}(void) {{\n}}" for name in ("model_initialize",
                                                              "model_output",
                                                              "model_derivatives"))
    defaults = _functions(model_defaults_header(
        identifier="X", model_file=path.name, model_text=stub, table=_table(key),
        model_exchange=model.has_ode))
    own = _functions(text)
    retyped = [name for name, body in own.items() if defaults.get(name) == body]
    assert retyped == []


def test_every_model_file_is_registered():
    assert {p.name for p in MODELS_DIR.glob("*.c")} == {p.name for p in MODEL_FILES}
