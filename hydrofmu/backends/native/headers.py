"""The generated C headers of a native FMU: the model's names and numbers, written once.

Everything but the equations comes from Python: the variable table (names, value references,
kinds, units, ranges and their wording, start values, plausible initial inputs), the model's
identity and token, and the constants the C model shares with the Python one (the closed-gate
guard, the limit-flag bits). Two headers:

* ``config.h``, for the model file: counts, index names (``P_Tw``, ``U_gate``, ``Y_head``,
  ``X_q_penstock``, ``S_gate_ref``) and constants;
* ``variables.h``, for the generic FMI layer: the variable table as C data;
* ``model_defaults.h``, included at the end of the model file: what every model has and the
  table writes (the size of ``ModelData``, the parameters read into its ``p``, the setpoints
  saved from and restored into its ``s``) and the default of each model function that the
  model file does not define (:func:`model_defaults_header`).

A model file defines ``struct ModelData`` with ``HfParameters p`` (the parameters by name,
``m->p.Tw``; a parameter of several units, ``Tw_1`` .. ``Tw_n``, is the array ``m->p.Tw[n]``)
and, if the model has setpoints, ``HfSetpoints s`` (``m->s.gate_ref``), then what derives from
the parameters; config.h declares both structs.
"""
from __future__ import annotations

import json
import re
from collections import defaultdict

from ...models import limits
from ...models.conduits import turbine
from ...models.base import Model
from ...params import ParamInfo
from ... import params as params_module
from ...fmu.variables import Variable

_PREFIX = {"parameter": "P", "input": "U", "output": "Y", "state": "X", "setpoint": "S"}
_KIND = {"status": "KIND_STATUS", "parameter": "KIND_PARAMETER", "input": "KIND_INPUT",
         "output": "KIND_OUTPUT", "state": "KIND_STATE", "setpoint": "KIND_SETPOINT",
         "derivative": "KIND_DERIVATIVE", "time": "KIND_TIME",
         "event_indicator": "KIND_EVENT_INDICATOR"}

SHARED_CONSTANTS = {
    "HF_GATE_CLOSED": turbine.GATE_CLOSED,
    "HF_TANK_EMPTY": limits.TANK_EMPTY,
    "HF_TANK_OVERFLOW": limits.TANK_OVERFLOW,
    "HF_NEGATIVE_HEAD": limits.NEGATIVE_HEAD,
    "HF_GATE_OUTSIDE": limits.GATE_OUTSIDE,
    "HF_DEMAND_BEYOND": limits.DEMAND_BEYOND,
}
"""Constants of the Python models that every C model may use."""


def c_string(text: str) -> str:
    """A C string literal (JSON's escapes are C's for this text)."""
    return json.dumps(text, ensure_ascii=True)


def c_double(value: float) -> str:
    """A C double literal that reads back as exactly ``value``."""
    text = repr(float(value))
    if text in ("inf", "-inf", "nan"):
        raise ValueError(f"no C literal for {value!r}")
    return text if any(c in text for c in ".eE") else text + ".0"


def _counts(table: list[Variable]) -> dict[str, int]:
    return {kind: sum(1 for v in table if v.kind == kind)
            for kind in ("parameter", "input", "output", "state", "setpoint", "derivative")}


def _index_names(table: list[Variable]) -> list[str]:
    """#defines of each variable's position in the array of its kind."""
    lines, position = [], {kind: 0 for kind in _PREFIX}
    for v in table:
        if v.kind in _PREFIX:
            lines.append(f"#define {_PREFIX[v.kind]}_{v.name} {position[v.kind]}")
            position[v.kind] += 1
    return lines


_UNIT_INDEXED = re.compile(r"^(?P<stem>[A-Za-z]\w*?)_(?P<unit>[1-9][0-9]*)$")


def struct_members(names: list[str]) -> list[tuple[str, int, list[str]]]:
    """(member, array length or 0, the variables it holds), in the order of ``names``: a name
    ``<stem>_<i>`` whose stem comes with every unit 1..n (and no other) is the member
    ``stem[n]``, element i - 1 (the parameters of a plant's n penstocks); any other name is a
    member of its own."""
    units = defaultdict(dict)
    for name in names:
        if match := _UNIT_INDEXED.match(name):
            units[match["stem"]][int(match["unit"])] = name
    arrays = {stem: [found[i] for i in sorted(found)] for stem, found in units.items()
              if sorted(found) == list(range(1, len(found) + 1)) and stem not in names}
    members, done = [], set()
    for name in names:
        match = _UNIT_INDEXED.match(name)
        stem = match["stem"] if match else None
        if stem in arrays:
            if stem not in done:
                members.append((stem, len(arrays[stem]), arrays[stem]))
                done.add(stem)
        else:
            members.append((name, 0, [name]))
    return members


def member_access(names: list[str]) -> dict[str, str]:
    """Variable name -> its place in the struct (``Tw_t``, ``Tw[0]``)."""
    return {name: f"{member}[{i}]" if length else member
            for member, length, held in struct_members(names)
            for i, name in enumerate(held)}


def _struct(type_name: str, what: str, names: list[str]) -> list[str]:
    """A typedef of one double per name (arrays for unit-indexed names), or nothing."""
    if not names:
        return []
    return [f"/* {what} */", f"typedef struct {type_name} {{",
            *(f"    double {member}[{length}]; /* {held[0]} .. {held[-1]} */" if length
              else f"    double {member};"
              for member, length, held in struct_members(names)),
            f"}} {type_name};", ""]


def config_header(*, identifier: str, token: str, model: type[Model], label: str,
                  table: list[Variable], model_exchange: bool) -> str:
    """``config.h``: the model's identity, counts, index names and constants."""
    counts = _counts(table)
    outputs = [v for v in table if v.kind == "output"]
    flag = next((i for i, v in enumerate(outputs) if v.name == "limit_flag"), -1)
    constants = {**SHARED_CONSTANTS, **getattr(model, "native_constants", {})}
    minima = [v for v in table if v.kind == "state" and v.minimum is not None]
    lines = [
        f"/* {identifier}: generated by hydrofmu from the model's variable table; do not edit. */",
        "#ifndef HYDROFMU_CONFIG_H",
        "#define HYDROFMU_CONFIG_H",
        "",
        f"#define HF_IDENTIFIER {c_string(identifier)}",
        f"#define HF_TOKEN {c_string(token)}",
        f"#define HF_LABEL {c_string(label)}",
        f"#define HF_HAS_ODE {int(model_exchange)}",
        f"#define HF_N_VARIABLES {len(table)}",
        f"#define HF_N_PARAMETERS {counts['parameter']}",
        f"#define HF_N_INPUTS {counts['input']}",
        f"#define HF_N_OUTPUTS {counts['output']}",
        f"#define HF_N_STATES {counts['state']}",
        f"#define HF_N_SETPOINTS {counts['setpoint']}",
        f"#define HF_N_EVENT_INDICATORS {len(model.switches) if model_exchange else 0}",
        f"#define HF_LIMIT_FLAG_OUTPUT {flag}",
        f"#define HF_N_STATE_MINIMA {len(minima)}",
        "",
        *_index_names(table),
        "",
        *(f"#define {name} {c_double(value)}" for name, value in constants.items()),
        "",
        *_struct("HfParameters", "the parameters by name (m->p.Tw)",
                 [v.name for v in table if v.kind == "parameter"]),
        *_struct("HfSetpoints", "the setpoints by name (m->s.gate_ref)",
                 [v.name for v in table if v.kind == "setpoint"]),
        "#endif",
        "",
    ]
    return "\n".join(lines)


def _bound(info: ParamInfo | None) -> tuple[str, str, str, str]:
    """(lower kind, lower, upper kind, upper) of a parameter's valid range."""
    if info is None:
        return "BOUND_NONE", "0.0", "BOUND_NONE", "0.0"
    lower = ("BOUND_STRICT", info.gt) if info.gt is not None else \
        ("BOUND_INCLUSIVE", info.ge) if info.ge is not None else ("BOUND_NONE", 0.0)
    upper = ("BOUND_STRICT", info.lt) if info.lt is not None else \
        ("BOUND_INCLUSIVE", info.le) if info.le is not None else ("BOUND_NONE", 0.0)
    return lower[0], c_double(lower[1]), upper[0], c_double(upper[1])


def variables_header(*, identifier: str, model: type[Model], table: list[Variable],
                     infos: dict[str, ParamInfo]) -> str:
    """``variables.h``: the variable table and the limit-flag bits as C data."""
    rows, choice_lists = [], []
    position = {kind: 0 for kind in _KIND}
    for v in table:
        choices = "NULL, 0"
        if v.kind == "parameter" and v.choices:
            choice_lists.append(f"static const double hf_choices_{v.name}[] = {{"
                                + ", ".join(map(c_double, v.choices)) + "};")
            choices = f"hf_choices_{v.name}, {len(v.choices)}"
        info = infos.get(v.name) if v.kind == "parameter" else None
        lower_kind, lower, upper_kind, upper = _bound(info)
        low, high = v.plausible if v.plausible is not None else (0.0, 0.0)
        hint = "" if v.plausible is None else (
            f"connect {v.name} to the output that drives it, set it at the operating point, or "
            f"leave it unset (its start value is {v.start:g} {v.unit})")
        rows.append(
            "    {" + ", ".join([
                c_string(v.name), c_string(v.unit), c_string(v.description), _KIND[v.kind],
                str(position[v.kind]), str(int(v.integer)),
                c_double(v.start if v.start is not None else 0.0),
                lower_kind, upper_kind, lower, upper,
                c_string(info.range_text() if info else ""), choices,
                str(int(v.plausible is not None)), c_double(low), c_double(high),
                c_string(hint),
            ]) + "},")
        position[v.kind] += 1
    bits = [f"    {{{int(bit)}, {c_string(text)}}}," for bit, text in model.limit_flags.items()]
    states = [c_string(v.name) for v in table if v.kind == "state"]
    minima = [f"    {{{i}, {c_double(v.minimum)}, {c_string(v.name)}, {c_string(v.unit)}, "
              f"{c_string(v.below)}}},"
              for i, v in enumerate(v for v in table if v.kind == "state")
              if v.minimum is not None]
    return "\n".join([
        f"/* {identifier}: generated by hydrofmu from the model's variable table; do not edit. */",
        "/* the values of each switch (a parameter with choices in place of a range) */",
        *choice_lists,
        "",
        f"static const HfVariable hf_variables[{len(table)}] = {{",
        *rows,
        "};",
        "",
        "static const HfLimitBit hf_limit_bits[] = {",
        *(bits or ["    {0, \"\"},"]),
        "};",
        "",
        "static const char *const hf_state_names[] = {",
        *(f"    {name}," for name in states or ['""']),
        "};",
        "",
        "/* the states with a minimum: index, minimum, name, unit, what a value below means */",
        "static const HfStateMinimum hf_state_minima[] = {",
        *(minima or ['    {0, 0.0, "", "", ""},']),
        "};",
        "",
    ])


def parameter_infos(params: params_module.Parameters) -> dict[str, ParamInfo]:
    """Parameter name -> its metadata (range and wording)."""
    return {f.name: info for f, info in params.fields()}


_DEFINITION = re.compile(r"^[A-Za-z_][\w \t*]*?\b(model_\w+)\s*\([^;{]*\)\s*\{", re.MULTILINE)


def defined_functions(model_text: str) -> set[str]:
    """The model functions (``model_...``) a model file defines (a definition starts at the
    beginning of a line and its parameter list is followed by a body)."""
    return set(_DEFINITION.findall(model_text))


def _defaults(table: list[Variable], changed: bool) -> dict[str, list[str]]:
    """The default of each model function that has one, as C lines (``changed``: the restore
    of the setpoints ends with the model's model_setpoints_changed)."""
    setpoints = [v.name for v in table if v.kind == "setpoint"]
    at = member_access(setpoints)
    return {
        "model_setup": [
            "/* nothing derives from the parameters, and no two of them constrain each other */",
            "int model_setup(ModelData *m, HfInstance *instance) {",
            "    (void)m;", "    (void)instance;", "    return 0;", "}"],
        "model_release": [
            "/* model_setup allocates nothing */",
            "void model_release(ModelData *m) { (void)m; }"],
        "model_setpoints": [
            "void model_setpoints(const ModelData *m, double *s) {",
            *(f"    s[S_{name}] = m->s.{at[name]};" for name in setpoints),
            *([] if setpoints else ["    (void)m;", "    (void)s;"]), "}"],
        "model_restore_setpoints": [
            "void model_restore_setpoints(ModelData *m, const double *s) {",
            *(f"    m->s.{at[name]} = s[S_{name}];" for name in setpoints),
            *([] if setpoints else ["    (void)m;", "    (void)s;"]),
            *(["    model_setpoints_changed(m);"] if changed else []), "}"],
        "model_memory_size": [
            "/* no memory beyond the named states */",
            "size_t model_memory_size(const ModelData *m) { (void)m; return 0; }"],
        "model_memory_save": [
            "void model_memory_save(const ModelData *m, double *buffer) {",
            "    (void)m;", "    (void)buffer;", "}"],
        "model_memory_load": [
            "int model_memory_load(ModelData *m, const double *buffer, size_t n, "
            "HfInstance *instance) {",
            "    (void)m;", "    (void)buffer;",
            "    if (n == 0) return 0;",
            "    return hf_error(instance, \"saved state holds %zu values of memory beyond the \"",
            "                              \"states; this model has none\", n);",
            "}"],
        "model_event_indicators": [
            "/* no switches in the derivatives */",
            "void model_event_indicators(const ModelData *m, const double *x, const double *u, "
            "double *z) {",
            "    (void)m;", "    (void)x;", "    (void)u;", "    (void)z;", "}"],
        "model_limit": [
            "/* the limits act on the outputs and derivatives only: nothing to project */",
            "int model_limit(const ModelData *m, double *x, const double *u) {",
            "    (void)m;", "    (void)x;", "    (void)u;", "    return 0;", "}"],
        "model_step_bound": [
            "/* RK4 is accurate in one step of any length */",
            "double model_step_bound(const ModelData *m, const double *x, const double *u) {",
            "    (void)m;", "    (void)x;", "    (void)u;", "    return INFINITY;", "}"],
        "model_advance": [
            "/* Model.advance: RK4 sub-steps no longer than model_step_bound, the state projected",
            " * by model_limit after each */",
            "int model_advance(ModelData *m, double *x, const double *u, double h, "
            "HfInstance *instance) {",
            "    return hf_rk4_advance(m, model_derivatives, model_limit, HF_N_STATES, x, u, h,",
            "                          model_step_bound(m, x, u), instance);", "}"],
    }


REQUIRED = ("model_initialize", "model_output")
"""What every model file defines: its steady state and its outputs (and model_advance or
model_derivatives, from which the default advance is made)."""


def model_defaults_header(*, identifier: str, model_file: str, model_text: str,
                          table: list[Variable], model_exchange: bool) -> str:
    """``model_defaults.h``: the functions of the model interface that the table writes, and
    the default of each that ``model_text`` (the model file, named ``model_file``) does not
    define."""
    defined = defined_functions(model_text)
    missing = [name for name in REQUIRED if name not in defined]
    if "model_advance" not in defined and "model_derivatives" not in defined:
        missing.append("model_advance or model_derivatives")
    if model_exchange and "model_derivatives" not in defined:
        missing.append("model_derivatives (the model has an ODE form)")
    if missing:
        raise ValueError(f"{model_file} does not define {', '.join(missing)}")
    written = [name for name in ("model_data_size", "model_read_parameters") if name in defined]
    if written:
        raise ValueError(f"{model_file} defines {', '.join(written)}, which the variable "
                         "table writes (model_defaults.h)")
    parameters = [v.name for v in table if v.kind == "parameter"]
    at = member_access(parameters)
    defaults = _defaults(table, "model_setpoints_changed" in defined)
    if "model_derivatives" not in defined:  # a model that only advances: no ODE, no RK4
        defaults = {name: lines for name, lines in defaults.items()
                    if name not in ("model_advance", "model_step_bound",
                                    "model_event_indicators", "model_limit")}
    if "model_advance" in defined:  # its own advance: no RK4 sub-steps to bound
        defaults.pop("model_step_bound", None)
    body = [lines for name, lines in defaults.items() if name not in defined]
    rk4 = "model_advance" not in defined or "hf_rk4_advance" in model_text
    guard = [f"#if HF_N_STATES > HF_RK4_MAX_STATES /* {model_file} steps by RK4 */",
             f"#error \"{model_file}: more states than RK4's work arrays hold\"",
             "#endif", ""] if rk4 else []
    return "\n".join([
        f"/* {identifier}: generated by hydrofmu from the model's variable table and what "
        f"{model_file} defines; do not edit. */",
        "#ifndef HYDROFMU_MODEL_DEFAULTS_H",
        "#define HYDROFMU_MODEL_DEFAULTS_H",
        "",
        "#include <math.h>",
        "",
        "#include \"base.h\"",
        "",
        *guard,
        "size_t model_data_size(void) { return sizeof(ModelData); }",
        "",
        "void model_read_parameters(ModelData *m, const double *p) {",
        *(f"    m->p.{at[name]} = p[P_{name}];" for name in parameters),
        *([] if parameters else ["    (void)m;", "    (void)p;"]),
        "}",
        *(line for lines in body for line in ["", *lines]),
        "",
        "#endif",
        "",
    ])
