"""Equations of :mod:`hydrofmu.models.schematic` as presentation MathML, and as plain text.

The notation is Python's expression syntax, parsed with :mod:`ast` (nothing is evaluated):
``a / b`` is a fraction, ``a ** b`` a power, ``der(x)`` the time derivative, ``x if c else y``
a case distinction. A name ``base_sub`` is written with ``sub`` as subscript when ``base`` is a
short symbol (``f_p``, ``Tw_t``, ``K_d_i``); longer names stay whole (``tank_bottom``). The
MathML is MathML Core: it renders in current browsers with no script and no network.
"""
from __future__ import annotations

import ast
from html import escape

FUNCTIONS = frozenset({"der", "sqrt", "abs", "min", "max", "clip", "exp", "tanh", "sum",
                       "round", "delay"})
"""The functions of the notation."""
CONSTANTS = frozenset({"s", "t", "pi", "i", "j"})
"""Names that are no model quantity: the Laplace variable, time, pi, unit numbers."""

_OPERATORS = {ast.Add: "+", ast.Sub: "\u2212", ast.Mult: "\u22c5", ast.Div: "/", ast.Pow: "^"}
_COMPARE = {ast.Eq: "=", ast.NotEq: "\u2260", ast.Lt: "<", ast.LtE: "\u2264", ast.Gt: ">",
            ast.GtE: "\u2265"}
_PRECEDENCE = {ast.Add: 1, ast.Sub: 1, ast.Mult: 2, ast.Div: 2, ast.Pow: 4}
_SUPERSCRIPT = str.maketrans("0123456789-", "\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076"
                                            "\u2077\u2078\u2079\u207b")


class NotationError(ValueError):
    """An equation or diagram expression that the notation does not read."""


def parse(text: str) -> ast.expr:
    """The expression tree of ``text`` (an expression, or ``lhs = rhs`` read as equality)."""
    parts = _split_equation(text)
    try:
        sides = [ast.parse(part.strip(), mode="eval").body for part in parts]
    except SyntaxError as error:
        raise NotationError(f"cannot read {text!r}: {error.msg}") from None
    if len(sides) == 1:
        return sides[0]
    return ast.Compare(left=sides[0], ops=[ast.Eq()] * (len(sides) - 1),
                       comparators=sides[1:])


def _split_equation(text: str) -> list[str]:
    """``text`` cut at each ``=`` that is no part of ``==``, ``<=``, ``>=``, ``!=``."""
    parts, start, i = [], 0, 0
    while i < len(text):
        if text[i] == "=" and text[i + 1:i + 2] != "=" and text[i - 1:i] not in ("=", "<", ">",
                                                                                 "!"):
            parts.append(text[start:i])
            start = i + 1
        elif text[i] == "=":
            i += 1 if text[i + 1:i + 2] == "=" else 0
        i += 1
    return parts + [text[start:]]


def names(text: str) -> set[str]:
    """The quantities an expression names (not its functions nor the CONSTANTS)."""
    tree = parse(text)
    called = {id(node.func) for node in ast.walk(tree) if isinstance(node, ast.Call)}
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            if id(node) in called:
                if node.id not in FUNCTIONS:
                    raise NotationError(f"{text!r}: unknown function {node.id!r}")
            elif node.id not in CONSTANTS:
                found.add(node.id)
        elif isinstance(node, ast.Call) and not isinstance(node.func, ast.Name):
            raise NotationError(f"{text!r}: only named functions")
    return found


def defined_name(text: str) -> str | None:
    """The quantity an equation defines: its left-hand side when that is a plain name."""
    tree = parse(text)
    if isinstance(tree, ast.Compare) and isinstance(tree.ops[0], ast.Eq) \
            and isinstance(tree.left, ast.Name):
        return tree.left.id
    return None


# ---------------------------------------------------------------- names as symbols
def _split_name(name: str) -> tuple[str, str]:
    """(base, subscript) of a name; subscript "" when the name stays whole."""
    base, _, rest = name.partition("_")
    if not rest or len(base) > 2 or not base:
        return name, ""
    parts = rest.split("_")
    return base, ",".join(parts) if all(len(p) <= 2 for p in parts) else rest


def _mi(text: str) -> str:
    variant = ' mathvariant="normal"' if len(text) > 1 else ""
    return f"<mi{variant}>{escape(text)}</mi>"


def _symbol(name: str) -> str:
    if name == "pi":
        return "<mi>\u03c0</mi>"
    base, sub = _split_name(name)
    if not sub:
        return _mi(base)
    return f"<msub>{_mi(base)}<mi>{escape(sub)}</mi></msub>"


def _number(value) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise NotationError(f"only numbers are constants, not {value!r}")
    text = repr(value)
    if "e" in text:
        mantissa, exponent = text.split("e")
        exponent = int(exponent)
        shown = f"<mrow><mo>\u2212</mo><mn>{-exponent}</mn></mrow>" if exponent < 0 \
            else f"<mn>{exponent}</mn>"
        power = f"<msup><mn>10</mn>{shown}</msup>"
        return power if mantissa in ("1", "1.0") else \
            f"<mrow><mn>{mantissa}</mn><mo>\u22c5</mo>{power}</mrow>"
    return f"<mn>{text}</mn>"


# ---------------------------------------------------------------- MathML
def _sum_index(node: ast.expr) -> str:
    """The unit number a sum runs over: k where its terms are written with it, else i."""
    inside = {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}
    return "k" if any(n.endswith("_k") for n in inside) else "i"


def _fenced(inner: str) -> str:
    return f"<mrow><mo>(</mo>{inner}<mo>)</mo></mrow>"


def _needs_parentheses(node: ast.expr, parent: int, right: bool = False) -> bool:
    if isinstance(node, (ast.IfExp, ast.Compare, ast.BoolOp)):
        return True
    if isinstance(node, ast.BinOp):
        own = _PRECEDENCE[type(node.op)]
        return own < parent or (right and own == parent)
    if isinstance(node, ast.UnaryOp):
        return parent >= 2
    return False


def _operand(node: ast.expr, parent: int, right: bool = False) -> str:
    inner = _ml(node)
    return _fenced(inner) if _needs_parentheses(node, parent, right) else inner


def _call(node: ast.Call) -> str:
    name, args = node.func.id, node.args
    if name == "der":
        return (f"<mfrac><mrow><mi>d</mi>{_ml(args[0])}</mrow><mrow><mi>d</mi><mi>t</mi>"
                "</mrow></mfrac>")
    if name == "sqrt":
        return f"<msqrt>{_ml(args[0])}</msqrt>"
    if name == "abs":
        return f'<mrow><mo fence="true">|</mo>{_ml(args[0])}<mo fence="true">|</mo></mrow>'
    if name == "delay":
        return (f"<mrow>{_ml(args[0])}<mo>(</mo><mi>t</mi><mo>\u2212</mo>{_operand(args[1], 2)}"
                "<mo>)</mo></mrow>")
    if name == "sum":
        index = _sum_index(args[0])
        return (f"<mrow><munder><mo>\u2211</mo><mi>{index}</mi></munder>{_operand(args[0], 2)}"
                "</mrow>")
    joined = "<mo>,</mo>".join(_ml(a) for a in args)
    return f"<mrow><mi>{name}</mi>{_fenced(joined)}</mrow>"


def _cases(node: ast.IfExp) -> str:
    rows = []
    while isinstance(node, ast.IfExp):
        rows.append((_ml(node.body), f"<mtext>if\u00a0</mtext>{_ml(node.test)}"))
        node = node.orelse
    rows.append((_ml(node), "<mtext>otherwise</mtext>"))
    table = "".join(f'<mtr><mtd style="text-align:left">{value}</mtd>'
                    f'<mtd style="text-align:left;padding-left:1em">{condition}</mtd></mtr>'
                    for value, condition in rows)
    return f"<mrow><mo>{{</mo><mtable>{table}</mtable></mrow>"


def _ml(node: ast.expr) -> str:
    if isinstance(node, ast.Name):
        return _symbol(node.id)
    if isinstance(node, ast.Constant):
        return _number(node.value)
    if isinstance(node, ast.BinOp):
        op = type(node.op)
        if op is ast.Div:
            return f"<mfrac>{_ml(node.left)}{_ml(node.right)}</mfrac>"
        if op is ast.Pow:
            return f"<msup>{_operand(node.left, 5)}{_ml(node.right)}</msup>"
        if op not in _OPERATORS:
            raise NotationError(f"operator {op.__name__} is not in the notation")
        left = _operand(node.left, _PRECEDENCE[op])
        right = _operand(node.right, _PRECEDENCE[op], right=True)
        if op is ast.Mult and isinstance(node.left, ast.Constant):
            return f"<mrow>{left}<mo>&#x2062;</mo>{right}</mrow>"  # 2 Te: invisible times
        return f"<mrow>{left}<mo>{_OPERATORS[op]}</mo>{right}</mrow>"
    if isinstance(node, ast.UnaryOp):
        if isinstance(node.op, ast.USub):
            return f"<mrow><mo>\u2212</mo>{_operand(node.operand, 2)}</mrow>"
        if isinstance(node.op, ast.Not):
            return f"<mrow><mtext>not\u00a0</mtext>{_fenced(_ml(node.operand))}</mrow>"
        raise NotationError("only unary minus and not")
    if isinstance(node, ast.Compare):
        parts = [_ml(node.left)]
        for op, right in zip(node.ops, node.comparators):
            if type(op) not in _COMPARE:
                raise NotationError(f"comparison {type(op).__name__} is not in the notation")
            parts.append(f"<mo>{escape(_COMPARE[type(op)])}</mo>{_ml(right)}")
        return f"<mrow>{''.join(parts)}</mrow>"
    if isinstance(node, ast.BoolOp):
        word = "\u00a0and\u00a0" if isinstance(node.op, ast.And) else "\u00a0or\u00a0"
        terms = [_fenced(_ml(v)) if isinstance(v, ast.BoolOp) else _ml(v) for v in node.values]
        return f"<mrow>{f'<mtext>{word}</mtext>'.join(terms)}</mrow>"
    if isinstance(node, ast.IfExp):
        return _cases(node)
    if isinstance(node, ast.Call):
        return _call(node)
    raise NotationError(f"{type(node).__name__} is not in the notation")


def mathml(text: str, display: bool = True, when: str = "") -> str:
    """A ``<math>`` element of the expression or equation ``text``; ``when``: the condition
    under which it holds, shown after it."""
    body = _ml(parse(text))
    if when:
        body += f"<mtext>,\u2003if\u00a0</mtext>{_ml(parse(when))}"
    mode = ' display="block"' if display else ""
    return f'<math xmlns="http://www.w3.org/1998/Math/MathML"{mode}><mrow>{body}</mrow></math>'


def symbol_mathml(name: str) -> str:
    """A ``<math>`` element of one symbol (for a table of symbols)."""
    return f'<math xmlns="http://www.w3.org/1998/Math/MathML">{_symbol(name)}</math>'


# ---------------------------------------------------------------- plain text (for SVG)
def _text_operand(node: ast.expr, parent: int, right: bool = False) -> str:
    inner = _text(node)
    return f"({inner})" if _needs_parentheses(node, parent, right) else inner


def _text(node: ast.expr) -> str:
    if isinstance(node, ast.Name):
        return "\u03c0" if node.id == "pi" else node.id
    if isinstance(node, ast.Constant):
        return repr(node.value)
    if isinstance(node, ast.BinOp):
        op = type(node.op)
        if op is ast.Pow and isinstance(node.right, ast.Constant) \
                and isinstance(node.right.value, int):
            return _text_operand(node.left, 5) + str(node.right.value).translate(_SUPERSCRIPT)
        if op is ast.Pow:
            return f"{_text_operand(node.left, 5)}^{_text_operand(node.right, 5)}"
        left = _text_operand(node.left, _PRECEDENCE[op])
        right = _text_operand(node.right, _PRECEDENCE[op], right=op in (ast.Sub, ast.Div))
        if op is ast.Mult:
            return f"{left} {right}"
        return f"{left}{_OPERATORS[op]}{right}" if op is ast.Div else \
            f"{left} {_OPERATORS[op]} {right}"
    if isinstance(node, ast.UnaryOp):
        if isinstance(node.op, ast.Not):
            return f"not ({_text(node.operand)})"
        return "\u2212" + _text_operand(node.operand, 2)
    if isinstance(node, ast.Compare):
        parts = [_text(node.left)]
        for op, right in zip(node.ops, node.comparators):
            parts.append(f"{_COMPARE[type(op)]} {_text(right)}")
        return " ".join(parts)
    if isinstance(node, ast.BoolOp):
        word = " and " if isinstance(node.op, ast.And) else " or "
        return word.join(f"({_text(v)})" if isinstance(v, ast.BoolOp) else _text(v)
                         for v in node.values)
    if isinstance(node, ast.IfExp):
        return f"{_text(node.body)} if {_text(node.test)}, else {_text(node.orelse)}"
    if isinstance(node, ast.Call):
        name, args = node.func.id, node.args
        if name == "der":
            return f"d{_text_operand(args[0], 5)}/dt"
        if name == "sqrt":
            return "\u221a" + _text_operand(args[0], 5) if isinstance(args[0], ast.Name) \
                else f"\u221a({_text(args[0])})"
        if name == "abs":
            return f"|{_text(args[0])}|"
        if name == "delay":
            return f"{_text(args[0])}(t \u2212 {_text_operand(args[1], 2)})"
        if name == "sum":
            return f"\u03a3{_sum_index(args[0])} {_text_operand(args[0], 2)}"
        return f"{name}({', '.join(_text(a) for a in args)})"
    raise NotationError(f"{type(node).__name__} is not in the notation")


def plain(text: str) -> str:
    """The expression ``text`` as one line of text (a diagram block's label)."""
    return _text(parse(text))


def fraction(text: str) -> tuple[str, str] | None:
    """(numerator, denominator) as text when the expression is a quotient, else None."""
    tree = parse(text)
    if isinstance(tree, ast.BinOp) and isinstance(tree.op, ast.Div):
        return _text(tree.left), _text(tree.right)
    return None
