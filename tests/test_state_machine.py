"""The FMI state machines of the native FMUs, row by row.

Which functions may be called in which state is transcribed below from the standards: the
tables of FMI 2.0.5 (sec. 4.2.4 for co-simulation, 3.2.3 for model exchange; "x" or a
condition number is allowed, "7"/"8" are "for debugging only", also allowed) and the
"allowed function calls" of each state of FMI 3.0 (sec. 2.3, 3.2, 4.2). For every row:

* the FMI layer's own table (``CS_<function>`` and ``ME_<function>`` in fmi2Functions.c and
  fmi3Functions.c) says the same;
* an FMU does it: in each state an instance can reach (instantiated, initialization mode,
  step mode or event and continuous-time mode, terminated, error) the function is called
  once; where the row allows it, the call is not refused for its state (it may fail for
  other reasons: "not provided by this FMU"); where not, it is an error whose message names
  the state, and never a crash.

States are letters (tests/fmi_calls.py): I instantiated, N initialization mode, S step mode,
V event mode, C continuous-time mode, T terminated, E error; P, F, X and K are never entered.
"""
from __future__ import annotations

import re

import pytest

from fmi_calls import FMI3_TYPES, MESSAGES, REFUSED, STANDARD, STATE, Binary, arguments
from hydrofmu.backends.native.build import SOURCE_DIR

# ------------------------------------------------------------- the layers' tables, parsed
_LETTER = {"HF_S_INSTANTIATED": "I", "HF_S_INITIALIZATION": "N", "HF_S_STEP": "S",
           "HF_S_EVENT": "V", "HF_S_CONTINUOUS": "C", "HF_S_TERMINATED": "T",
           "HF_S_ERROR": "E", "HF_S_STEP_IN_PROGRESS": "P", "HF_S_STEP_FAILED": "F",
           "HF_S_STEP_CANCELED": "X", "HF_S_CONFIGURATION": "K"}


def layer_table(version: int) -> dict[tuple[str, str], str]:
    """(interface "CS" or "ME", row) -> the states the layer allows, as letters."""
    text = re.sub(r"/\*.*?\*/", "", (SOURCE_DIR / f"fmi{version}Functions.c").read_text(),
                  flags=re.S)
    macros = dict(re.findall(r"^#define (\w+)[ \t]+([^\n\\]+)$", text, flags=re.M))

    def letters(expression: str) -> set[str]:
        found = set()
        for word in re.findall(r"\w+", expression):
            if word == "0":
                continue
            if word in _LETTER:
                found.add(_LETTER[word])
            elif word in macros:
                found |= letters(macros[word])
            else:
                raise AssertionError(f"fmi{version}Functions.c: {word} in a table row")
        return found

    return {(name[:2], name[3:]): "".join(sorted(letters(value)))
            for name, value in macros.items() if re.match(r"(CS|ME)_fmi\d", name)}


def _row(version: int, function: str) -> str:
    """The layer's row a function is checked by (the types share rows in FMI 3.0)."""
    rows = {f"fmi3Get{t}": "fmi3GetVariable" for t in FMI3_TYPES}
    rows.update({f"fmi3Set{t}": "fmi3SetVariable" for t in FMI3_TYPES if t != "Float32"})
    rows.update({f"fmi3{verb}{what}{kind}": f"fmi3{verb}{what}" for verb in ("Get", "Set")
                 for what in ("Interval", "Shift") for kind in ("Decimal", "Fraction")})
    return rows.get(function, function) if version == 3 else function


ROWS = [(version, function) for version in (2, 3) for function in STANDARD[version]]


@pytest.mark.parametrize("version, function", ROWS, ids=[f for _, f in ROWS])
def test_the_layers_table_is_the_standards(version, function):
    table = layer_table(version)
    row = _row(version, function)
    for interface, expected in zip(("CS", "ME"), STANDARD[version][function]):
        assert table[interface, row] == "".join(sorted(expected)), (interface, row)


def test_the_layers_table_has_no_row_the_standard_has_not():
    for version in (2, 3):
        rows = {_row(version, f) for f in STANDARD[version]}
        assert {row for _, row in layer_table(version)} == rows


@pytest.fixture(scope="module")
def binaries(fmu_paths, fmu3_paths, tmp_path_factory):
    """The FMI 2.0 and 3.0 binaries of a model with model exchange and event indicators."""
    folder = tmp_path_factory.mktemp("state_machine")
    return {2: Binary(fmu_paths["governor_mechanical"], folder / "fmi2"),
            3: Binary(fmu3_paths["governor_mechanical"], folder / "fmi3")}


@pytest.mark.parametrize("version, function", ROWS, ids=[f for _, f in ROWS])
def test_each_function_is_allowed_where_its_row_says_and_refused_elsewhere(binaries, version,
                                                                          function):
    b = binaries[version]
    if not hasattr(b.dll, function):
        pytest.fail(f"{function} is not exported")
    outcomes = []
    for me, allowed in zip((False, True), STANDARD[version][function]):
        for state in STATE:
            if state in ("VC" if not me else "S"):
                continue  # a state of the other interface
            instance = b.instantiate(me)
            try:
                b.reach(instance, state, me)
                args = arguments(b, function, me, instance)
                MESSAGES.clear()
                status = b.call(instance, function, *args)
                refused = [text for _, _, text in MESSAGES if REFUSED.search(text)]
                expected = state in allowed
                outcomes.append((me, state, status, refused[:1]))
                assert status != 4 and all(s != 4 for s, _, _ in MESSAGES)  # never Fatal
                if expected:
                    assert not refused, (function, "ME" if me else "CS", state, refused)
                else:
                    assert status == 3 and refused, (function, "ME" if me else "CS", state,
                                                     status, MESSAGES)
                    if state != "E" and allowed:
                        assert f"'{_NAMES[state]}'" in refused[0]
            finally:
                b.free(instance)
    assert outcomes


_NAMES = {"I": "instantiated", "N": "initialization mode", "S": "step mode",
          "V": "event mode", "C": "continuous-time mode", "T": "terminated"}
