"""A model module's docstring as HTML paragraphs, for its documentation page.

The docstrings are reStructuredText. Their paragraphs and bullet lists become ``<p>`` and
``<ul>``; inline markup (````code````, ``**bold**``, ``:mod:`name``` and the like) becomes
``<code>`` and ``<b>``. Indented literal blocks, the equations written out in the docstring,
are left out: the page shows the model's declared equations as formulas instead.
"""
from __future__ import annotations

import re
from html import escape

_ROLE = re.compile(r":(?:mod|class|meth|func|attr):`~?([^`]+)`")
_CODE = re.compile(r"``(.+?)``")
_BOLD = re.compile(r"\*\*(.+?)\*\*")
_EMPHASIS = re.compile(r"`([^`]+)`")


def _inline(text: str) -> str:
    text = escape(" ".join(text.split()), quote=False)
    text = _ROLE.sub(lambda m: f"<code>{m.group(1).rsplit('.', 1)[-1]}</code>", text)
    text = _CODE.sub(r"<code>\1</code>", text)
    text = _BOLD.sub(r"<b>\1</b>", text)
    return _EMPHASIS.sub(r"<i>\1</i>", text)


def _blocks(docstring: str) -> list[list[str]]:
    blocks, current = [], []
    for line in docstring.splitlines():
        if line.strip():
            current.append(line)
        elif current:
            blocks.append(current)
            current = []
    return blocks + ([current] if current else [])


def prose_html(docstring: str) -> str:
    """The docstring's paragraphs and lists as HTML, without its literal blocks."""
    parts = []
    for block in _blocks(docstring):
        if all(line.startswith(" ") for line in block):
            continue  # a literal block: the equations, shown as formulas
        text = "\n".join(block)
        literal = text.rstrip().endswith("::")
        if literal:
            text = text.rstrip()[:-2].rstrip()
        if block[0].startswith("* "):
            items, item = [], []
            for line in block:
                if line.startswith("* ") and item:
                    items.append(item)
                    item = []
                item.append(line[2:] if line.startswith("* ") else line)
            items.append(item)
            parts.append("<ul>" + "".join(f"<li>{_inline(' '.join(i))}</li>" for i in items)
                         + "</ul>")
        else:
            ending = ": see the equations." if literal else ""
            parts.append(f"<p>{_inline(text)}{ending}</p>")
    return "\n".join(parts)
