"""Each FMU's documentation page: its equations as MathML, its block diagram as SVG, drawn from
the model's declarations, which name only the model's own parameters, ports and states."""
from __future__ import annotations

import re
import zipfile
from xml.etree import ElementTree

import pytest

from hydrofmu.backends.build import build_fmu
from hydrofmu.backends.native.build import RUNNING as NATIVE_RUNNING
from hydrofmu.backends.pythonfmu.python_runtime import running_text
from hydrofmu.fmu.diagram import DiagramError, layout
from hydrofmu.fmu.documentation import documentation_html
from hydrofmu.fmu.mathml import NotationError, defined_name, mathml, names, plain
from hydrofmu.fmu.prose import prose_html
from hydrofmu.models.schematic import Diagram, function, summing
from hydrofmu.registry import REGISTRY

MATHML = "{http://www.w3.org/1998/Math/MathML}"
SVG = "{http://www.w3.org/2000/svg}"
KEYS = list(REGISTRY)


def _page(key: str, native: bool = False) -> str:
    """The page as the flavour's build writes it (what the FMU needs where it runs; the native
    flavour's section on co-simulation and model exchange)."""
    entry = REGISTRY[key]
    if native:
        return documentation_html(entry, entry.model.Parameters(), running=NATIVE_RUNNING,
                                  interfaces=True)
    return documentation_html(entry, entry.model.Parameters(),
                              running=f"{running_text()} (a pythonfmu FMU).")


def _svg(page: str) -> ElementTree.Element:
    found = re.findall(r"<svg\b.*?</svg>", page, re.S)
    assert len(found) == 1
    return ElementTree.fromstring(found[0])


def _unit_index(name: str) -> str:
    """A name with its unit numbers written as i (``Tw_2`` and ``Tw_i`` alike)."""
    return re.sub(r"_(\d+|i|j|k)(?=_|$)", "_i", name)


def _variables(model) -> set[str]:
    return ({p.name for p in (*model.inputs, *model.outputs)}
            | {s.name for s in (*model.states, *model.setpoints)})


def _parameters(model) -> set[str]:
    return {f.name for f, _ in model.Parameters.fields()}


def _expressions(model) -> list[str]:
    """Every expression a model declares for its page: equations, conditions, blocks."""
    found = [text for eq in model.equations for text in (eq.text, eq.when) if text]
    for block in model.diagram.blocks:
        found += [text for text in (*block.expression.split(";"), block.low, block.high,
                                    block.bias) if text.strip()]
    return found


def _used_names(model) -> set[str]:
    used = set().union(*(names(text) for text in _expressions(model)))
    for block in model.diagram.blocks:
        used |= set(block.inputs) | set(block.outputs)
    return used | set(model.diagram.outputs_from.values())


@pytest.mark.parametrize("key", KEYS)
def test_the_equations_are_mathml_citing_the_paper(key):
    page = _page(key)
    model = REGISTRY[key].model
    formulas = re.findall(r"<math\b.*?</math>", page, re.S)
    assert len(formulas) >= len(model.equations) > 0
    for formula in formulas:
        element = ElementTree.fromstring(formula)  # well-formed
        assert element.tag == f"{MATHML}math"
        assert all(e.tag.startswith(MATHML) for e in element.iter())
    table = page[page.index('<table class="equations">'):]
    table = table[:table.index("</table>")]
    assert table.count("<math") == len(model.equations)
    for eq in model.equations:
        assert eq.cite.strip(), eq.text
    assert "<pre>" not in page and "::" not in page  # no RST text


@pytest.mark.parametrize("key", KEYS)
def test_the_diagram_is_svg_naming_every_port(key):
    model = REGISTRY[key].model
    for native in (False, True):
        drawing = _svg(_page(key, native))
        assert drawing.tag == f"{SVG}svg"
        texts = {t.text for t in drawing.iter(f"{SVG}text")}
        for port in (*model.inputs, *model.outputs):
            assert port.name in texts, port.name
        assert len(list(drawing.iter(f"{SVG}rect"))) == len(model.diagram.blocks)


@pytest.mark.parametrize("key", KEYS)
def test_no_box_or_name_of_the_diagram_overlaps_another(key):
    model = REGISTRY[key].model
    placed = layout(model.diagram, [p.name for p in model.inputs],
                    [p.name for p in model.outputs])
    boxes = placed.boxes()
    for i, (ax0, ay0, ax1, ay1, a) in enumerate(boxes):
        assert 0 <= ax0 < ax1 <= placed.width and 0 <= ay0 < ay1 <= placed.height, a
        for bx0, by0, bx1, by1, b in boxes[i + 1:]:
            assert ax1 <= bx0 or bx1 <= ax0 or ay1 <= by0 or by1 <= ay0, (a, b)


@pytest.mark.parametrize("key", KEYS)
def test_every_line_runs_from_a_box_to_a_box(key):
    """A line ends in an arrow at a box's input, or goes on where another line starts (through
    a column it crosses); it starts at a box's output or where another ends."""
    model = REGISTRY[key].model
    placed = layout(model.diagram, [p.name for p in model.inputs],
                    [p.name for p in model.outputs])

    def point(xy):
        return round(xy[0], 1), round(xy[1], 1)

    real = [n for n in placed.nodes if n.kind != "pass"]
    inputs = {point(n.slot("in", k)) for n in real for k in range(n.n_in)}
    outputs = {point(n.slot("out", k)) for n in real for k in range(n.n_out)}
    starts = {point(path[0]) for path, _ in placed.paths}
    ends = {point(path[-1]) for path, _ in placed.paths}
    for path, arrow in placed.paths:
        assert point(path[-1]) in (inputs if arrow else starts), path
        assert point(path[0]) in outputs | ends, path
    assert inputs <= ends  # every input of every block is connected


@pytest.mark.parametrize("key", KEYS)
def test_the_declarations_name_only_what_the_model_has(key):
    """Every symbol is a parameter, a port, a state or calculated parameter, a symbol for one
    of those, a declared term, or defined by an equation: a misspelt or stale name fails."""
    model = REGISTRY[key].model
    variables, parameters = _variables(model), _parameters(model)
    for symbol, targets in model.symbols.items():
        assert targets, symbol
        for target in targets:
            assert _unit_index(target) in {_unit_index(v) for v in variables}, (symbol, target)
        assert symbol not in parameters, f"symbol {symbol} hides a parameter"
    for term in model.terms:
        assert term not in parameters | variables | set(model.symbols), term
    defined = {defined_name(eq.text) for eq in model.equations} - {None}
    known = {_unit_index(n) for n in (variables | parameters | set(model.symbols)
                                      | set(model.terms) | defined)}
    unknown = sorted(n for n in _used_names(model) if _unit_index(n) not in known)
    assert not unknown


@pytest.mark.parametrize("key", KEYS)
def test_every_parameter_appears_in_the_equations(key):
    """The equations are the model's whole: each of its parameters takes part in them, in
    every model (Figs. 6 and 9 had Fig. 5's and Fig. 8's G_quasi_steady, which an elastic
    penstock has no use for: gone)."""
    model = REGISTRY[key].model
    used = {_unit_index(n) for eq in model.equations
            for n in names(eq.text) | (names(eq.when) if eq.when else set())}
    missing = {p for p in _parameters(model) if _unit_index(p) not in used}
    assert not missing


@pytest.mark.parametrize("key", KEYS)
def test_the_page_cites_nothing_outside_the_project(key):
    for native in (False, True):
        page = _page(key, native)
        for outside in ("shared/", "MODELS.md", "STYLE.md", "/work/", "../"):
            assert outside not in page, outside


def test_the_notation_renders_fractions_derivatives_and_cases():
    formula = mathml("Tw*der(q) = 1 - h - f_p*q**2")
    assert "<mfrac><mrow><mi>d</mi><mi>q</mi></mrow>" in formula
    assert "<msub><mi>f</mi><mi>p</mi></msub>" in formula
    assert "<msup><mi>q</mi><mn>2</mn></msup>" in formula
    cases = mathml("v = 0 if G >= GMAX else u")
    assert "<mtable>" in cases and "&lt;" not in cases and "\u2265" in cases
    assert "<mo>&lt;</mo>" in mathml("a < b")
    assert plain("1/(Tw*s)") == "1/(Tw s)"
    assert plain("(q/G)**2") == "(q/G)\u00b2"
    assert names("KP*e + I + KD*(e - d)/Td + sqrt(x)") == {"KP", "e", "I", "KD", "d", "Td", "x"}
    assert defined_name("h_j = h_s + f_o*q_s*abs(q_s)") == "h_j"
    assert defined_name("GMIN <= G <= GMAX") is None
    with pytest.raises(NotationError, match="unknown function"):
        names("log(x)")
    with pytest.raises(NotationError):
        mathml("x = = y")


def test_a_signal_no_block_produces_is_an_error():
    diagram = Diagram((summing("+gate -missing", "error"), function("e", "error", "out")))
    with pytest.raises(DiagramError, match="missing"):
        layout(diagram, ["gate"], ["out"])
    with pytest.raises(DiagramError, match="produced twice"):
        layout(Diagram((function("g", "gate", "gate"),)), ["gate"], [])


def test_a_feedback_returns_below_the_blocks():
    diagram = Diagram((summing("+u -y", "e"), function("K*e", "e", "y")))
    placed = layout(diagram, ["u"], ["y"])
    lowest_box = max(n.y + n.height for n in placed.nodes)
    loops = [path for path, _ in placed.paths if len(path) == 6]
    assert len(loops) == 1 and loops[0][2][1] > lowest_box


def test_the_description_is_paragraphs_without_the_literal_blocks():
    html = prose_html("Title (Fig. 2).\n\nThe model::\n\n    a = b\n\n* one ``x``\n* two\n  more"
                      "\n\nSee :mod:`hydrofmu.models.conduits.waves` and **this**.")
    assert html == ("<p>Title (Fig. 2).</p>\n<p>The model: see the equations.</p>\n"
                    "<ul><li>one <code>x</code></li><li>two more</li></ul>\n"
                    "<p>See <code>waves</code> and <b>this</b>.</p>")


@pytest.mark.parametrize("key,backend", [("turbine_inelastic", "python"),
                                         ("governor_mechanical", "native")])
def test_the_built_fmu_carries_the_page(tmp_path, key, backend):
    path = build_fmu(key, tmp_path, backend=backend)
    with zipfile.ZipFile(path) as fmu:
        page = fmu.read("documentation/index.html").decode()
    assert '<math xmlns="http://www.w3.org/1998/Math/MathML"' in page
    assert _svg(page).tag == f"{SVG}svg"
    assert page == _page(key, native=backend == "native")
