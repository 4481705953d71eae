"""A model's block diagram as SVG, laid out from its declared :class:`Diagram`.

Layout, left to right: every block one column after the latest block that feeds it (blocks are
declared in signal-flow order: a signal from a later block is a feedback), each model input in
the column before the first block it feeds, the model's outputs in the last column. A
connection that skips columns passes through a reserved place in each one it crosses, so no line
runs through a box. Between two columns each signal changes height on its own vertical track,
right of the signal names written at the block outputs; feedbacks run back below all blocks,
each on its own lane. Text is monospace, so the size of every box and name is known and nothing
overlaps.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from html import escape

from ..models.schematic import Block, Diagram
from .mathml import fraction, plain

CHAR = 7.3
"""px: the advance of one character of the 12 px monospace font (DejaVu Sans Mono: 7.22)."""
SMALL_CHAR = 6.1
"""px: the same for the 10 px captions."""
LINE = 15.0
PAD = 6.0
SLOT = 18.0
"""px: the least vertical distance between two connections of a box."""
GAP = 22.0
TRACK = 9.0
MARGIN = 12.0
NEAR = 8.0
"""px: two horizontal lines closer than this must not run along the same stretch."""
WRAP = 44
"""characters: a box's expression is wrapped at spaces beyond this width."""


class DiagramError(ValueError):
    """A diagram whose signals do not connect (a name no block produces)."""


@dataclass(eq=False)
class Node:
    kind: str
    """input, output, block or pass (the place a connection takes in a column it crosses)"""
    name: str
    n_in: int
    n_out: int
    lines: list[tuple[str, str]] = field(default_factory=list)
    """(style, text) of the box's lines: caption, text, numerator, denominator"""
    block: Block | None = None
    layer: int = 0
    width: float = 0.0
    height: float = 0.0
    x: float = 0.0
    y: float = 0.0

    def slot(self, side: str, k: int) -> tuple[float, float]:
        count = self.n_in if side == "in" else self.n_out
        y = self.y + self.height * (k + 0.5) / count
        return (self.x if side == "in" else self.x + self.width), y


def _wrap(text: str) -> list[str]:
    lines, current = [], ""
    for word in text.split(" "):
        if current and len(current) + 1 + len(word) > WRAP:
            lines.append(current)
            current = word
        else:
            current = f"{current} {word}" if current else word
    return lines + [current]


def _block_lines(block: Block) -> list[tuple[str, str]]:
    lines = [("caption", block.caption)] if block.caption else []
    if block.kind == "sum":
        lines.append(("text", "\u03a3"))
        if block.bias:
            lines.append(("text", "+ " + plain(block.bias)))
    elif block.kind == "transfer":
        parts = fraction(block.expression)
        if parts:
            lines += [("numerator", parts[0]), ("denominator", parts[1])]
        else:
            lines.append(("text", plain(block.expression)))
        if block.low or block.high:
            lines.append(("text", f"[{plain(block.low)}, {plain(block.high)}]"))
    elif block.kind == "limit":
        lines += [("text", "\u2264 " + plain(block.high)), ("text", "\u2265 " + plain(block.low))]
    elif block.expression:
        for relation in block.expression.split(";"):
            lines += [("text", line) for line in _wrap(plain(relation))]
    return lines


def _size(node: Node) -> None:
    if node.kind == "pass":
        node.width, node.height = 0.0, 6.0
        return
    if node.kind in ("input", "output"):
        node.width, node.height = len(node.name) * CHAR + 2 * PAD, SLOT
        return
    widths = [len(text) * (SMALL_CHAR if style == "caption" else CHAR)
              for style, text in node.lines]
    side = 12.0 if node.block.kind == "sum" else 0.0  # room for the signs
    node.width = max(40.0, max(widths) + 2 * (PAD + side))
    node.height = max(len(node.lines) * LINE + 2 * PAD + (4.0 if any(
        style == "denominator" for style, _ in node.lines) else 0.0),
                      max(node.n_in, node.n_out) * SLOT)


@dataclass
class Layout:
    """The placed diagram: nodes, the signal names (x, y, width, text), the lines."""

    nodes: list[Node]
    labels: list[tuple[float, float, float, str]]
    paths: list[tuple[list[tuple[float, float]], bool]]
    """each line's points, and whether it ends in an arrow (at a box)"""
    dots: list[tuple[float, float]]
    width: float
    height: float

    def boxes(self) -> list[tuple[float, float, float, float, str]]:
        """(x0, y0, x1, y1, what) of every box and name: none may overlap another."""
        found = [(n.x, n.y, n.x + n.width, n.y + n.height, n.name) for n in self.nodes
                 if n.kind != "pass"]
        return found + [(x, y - 12.0, x + w, y - 1.0, text) for x, y, w, text in self.labels]


def _nodes(diagram: Diagram, inputs, outputs) -> tuple[list[Node], list[tuple]]:
    """The nodes and the connections (source node, slot, target node, slot)."""
    nodes = [Node("input", name, 0, 1) for name in inputs]
    producer = {name: (node, 0) for name, node in zip(inputs, nodes)}
    blocks = []
    for block in diagram.blocks:
        node = Node("block", block.caption or block.expression, len(block.inputs),
                    len(block.outputs), _block_lines(block), block)
        for k, signal in enumerate(block.outputs):
            if signal in producer:
                raise DiagramError(f"signal {signal!r} is produced twice")
            producer[signal] = (node, k)
        blocks.append(node)
    terminals = [Node("output", name, 1, 0) for name in outputs]
    wanted = [(node, k, signal) for node in blocks for k, signal in enumerate(node.block.inputs)]
    wanted += [(node, 0, diagram.outputs_from.get(node.name, node.name)) for node in terminals]
    edges = []
    for target, k, signal in wanted:
        if signal not in producer:
            raise DiagramError(f"{target.name}: no block produces the signal {signal!r}")
        source, slot = producer[signal]
        edges.append((source, slot, target, k))
    return nodes + blocks + terminals, edges


def _back_edges(nodes, edges) -> set[int]:
    """Indices of the connections that close a loop against the declared order."""
    after = {id(n): [] for n in nodes}
    for i, (source, _, target, _) in enumerate(edges):
        after[id(source)].append((i, target))
    state, back = {}, set()

    def visit(node):
        state[id(node)] = "open"
        for i, target in after[id(node)]:
            mark = state.get(id(target))
            if mark == "open":
                back.add(i)
            elif mark is None:
                visit(target)
        state[id(node)] = "done"

    for node in sorted(nodes, key=lambda n: n.kind != "block"):  # in the declared order
        if id(node) not in state:
            visit(node)
    return back


def _layers(nodes, edges, back) -> None:
    before = {id(n): [] for n in nodes}
    for i, (source, _, target, _) in enumerate(edges):
        if i not in back:
            before[id(target)].append(source)
    done: dict[int, int] = {}

    def layer(node):
        if id(node) not in done:
            if node.kind == "input":
                done[id(node)] = 0
            else:
                done[id(node)] = max([1] + [layer(s) + 1 for s in before[id(node)]])
        return done[id(node)]

    for node in nodes:
        node.layer = layer(node)
    last = max([n.layer for n in nodes if n.kind == "block"] + [0]) + 1
    for node in nodes:
        if node.kind == "output":
            node.layer = last
    for i, (source, _, target, _) in enumerate(edges):  # an input just before its first use
        if source.kind == "input" and i not in back:
            first = min(t.layer for s, _, t, _ in edges if s is source)
            source.layer = first - 1


def layout(diagram: Diagram, inputs: list[str], outputs: list[str]) -> Layout:
    """Place the diagram of a model with these input and output ports."""
    nodes, edges = _nodes(diagram, inputs, outputs)
    back = _back_edges(nodes, edges)
    _layers(nodes, edges, back)
    # Connections between adjacent columns, through a place in every column crossed.
    # A signal takes one place in a column, however many blocks beyond it uses it.
    hops, loops, places = [], [], {}
    for i, (source, slot, target, k) in enumerate(edges):
        if i in back:
            loops.append((source, slot, target, k))
            continue
        origin = (id(source), slot)
        for layer in range(source.layer + 1, target.layer):
            place = places.get((origin, layer))
            if place is None:
                place = places[(origin, layer)] = Node("pass", "", 1, 1, layer=layer)
                nodes.append(place)
                hops.append((source, slot, place, 0))
            source, slot = place, 0
        hops.append((source, slot, target, k))
    for node in nodes:
        _size(node)
    columns = max(n.layer for n in nodes) + 1
    order = [[n for n in nodes if n.layer == c] for c in range(columns)]
    _place_vertically(order, hops)
    labelled = {(id(s), slot): s for s, slot, _, _ in hops + loops if s.kind == "block"}
    x = MARGIN
    tracks: dict[tuple, float] = {}
    for c, column in enumerate(order):
        width = max([n.width for n in column] + [0.0])
        for node in column:
            if node.kind == "pass":
                node.width = width
            node.x = x + (width - node.width if node.kind == "input" else 0.0)
        x += width
        names = [len(_signal(s, slot)) * CHAR for (_, slot), s in labelled.items()
                 if s.layer == c]
        x += PAD + max(names + [0.0]) + PAD
        for key in _channel_tracks(c, hops, loops):
            tracks[key] = x
            x += TRACK
        x += 2 * PAD
    bottom = max(n.y + n.height for n in nodes)
    lanes = {}
    for source, slot, _, _ in loops:
        lanes.setdefault((id(source), slot), bottom + GAP + len(lanes) * TRACK)
    paths, dots = _route(hops, loops, tracks, lanes)
    paths += [([place.slot("in", 0), place.slot("out", 0)], False)  # through the column
              for place in nodes if place.kind == "pass"]
    labels = []
    for (_, slot), node in labelled.items():
        sx, sy = node.slot("out", slot)
        text = _signal(node, slot)
        labels.append((sx + 3.0, sy - 3.0, len(text) * CHAR, text))
    width = max(x, max(n.x + n.width for n in nodes) + MARGIN)
    height = max([bottom] + list(lanes.values())) + MARGIN
    return Layout(nodes, labels, paths, dots, width, height)


def _signal(node: Node, slot: int) -> str:
    return node.name if node.kind == "input" else node.block.outputs[slot]


def _place_vertically(order, hops) -> None:
    """Each column's nodes at the height of what feeds them, in that order, none overlapping."""
    feeds = {}
    for source, slot, target, k in hops:
        feeds.setdefault(id(target), []).append((source, slot, target, k))
    for c, column in enumerate(order):
        wanted = {}
        for index, node in enumerate(column):
            sources = feeds.get(id(node), [])
            if sources and c > 0:
                ys = [s.slot("out", slot)[1] - node.height * (k + 0.5) / node.n_in
                      for s, slot, _, k in sources]
                wanted[id(node)] = sum(ys) / len(ys)
            else:
                wanted[id(node)] = None
        column.sort(key=lambda n: (wanted[id(n)] is not None, wanted[id(n)] or 0.0))
        y = MARGIN
        for node in column:
            node.y = max(y, wanted[id(node)] or y)
            y = node.y + node.height + GAP


def _channel_tracks(c: int, hops, loops) -> list[tuple]:
    """The vertical tracks the channel after column ``c`` needs, left to right.

    A track's line arrives from the left at its source's height and leaves to the right at
    its targets' heights. Where one track's source height is (near) another's target height,
    the first lies left of the second, so that the two never run along the same stretch."""
    sources: dict[tuple, set] = {}
    targets: dict[tuple, set] = {}

    def add(key, source_y=None, target_y=None):
        sources.setdefault(key, set())
        targets.setdefault(key, set())
        if source_y is not None:
            sources[key].add(source_y)
        if target_y is not None:
            targets[key].add(target_y)

    for source, slot, target, k in hops:
        sy, ty = source.slot("out", slot)[1], target.slot("in", k)[1]
        if source.layer == c and abs(sy - ty) > 0.5:
            add(("hop", id(source), slot), sy, ty)
    for source, slot, target, k in loops:
        if source.layer == c:
            add(("exit", id(source), slot), source.slot("out", slot)[1])
        if target.layer == c + 1:
            add(("entry", id(source), slot, c), target_y=target.slot("in", k)[1])
    keys, ordered = list(sources), []
    while keys:  # each next the first one no remaining track must precede
        ready = [key for key in keys if not any(
            abs(a - b) < NEAR for other in keys if other != key
            for a in sources[other] for b in targets[key])]
        key = ready[0] if ready else keys[0]
        ordered.append(key)
        keys.remove(key)
    return ordered


def _route(hops, loops, tracks, lanes):
    paths, dots, forks = [], [], {}
    for source, slot, target, k in hops:
        (sx, sy), (tx, ty) = source.slot("out", slot), target.slot("in", k)
        key = ("hop", id(source), slot)
        arrow = target.kind != "pass"
        if key in tracks:
            xt = tracks[key]
            paths.append(([(sx, sy), (xt, sy), (xt, ty), (tx, ty)], arrow))
            forks[key] = forks.get(key, 0) + 1
            if forks[key] == 2:
                dots.append((xt, sy))
        else:
            paths.append(([(sx, sy), (tx, ty)], arrow))
    for source, slot, target, k in loops:
        (sx, sy), (tx, ty) = source.slot("out", slot), target.slot("in", k)
        exit_x = tracks[("exit", id(source), slot)]
        entry_x = tracks[("entry", id(source), slot, target.layer - 1)]
        lane = lanes[(id(source), slot)]
        paths.append(([(sx, sy), (exit_x, sy), (exit_x, lane), (entry_x, lane), (entry_x, ty),
                       (tx, ty)], True))
    return paths, dots


def svg(diagram: Diagram, inputs: list[str], outputs: list[str], title: str) -> str:
    """The diagram as an ``<svg>`` element (inline in the documentation page)."""
    placed = layout(diagram, inputs, outputs)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{placed.width:.0f}" '
             f'height="{placed.height:.0f}" viewBox="0 0 {placed.width:.0f} '
             f'{placed.height:.0f}" font-family="DejaVu Sans Mono, monospace" font-size="12" '
             f'role="img" aria-label="{escape(title)}"><title>{escape(title)}</title>'
             '<defs><marker id="arrow" viewBox="0 0 8 8" refX="8" refY="4" markerWidth="7" '
             'markerHeight="7" orient="auto"><path d="M0,0 L8,4 L0,8 z"/></marker></defs>']
    for path, arrow in placed.paths:
        points = " ".join(f"{x:.1f},{y:.1f}" for x, y in path)
        end = ' marker-end="url(#arrow)"' if arrow else ""
        parts.append(f'<polyline points="{points}" fill="none" stroke="#333"{end}/>')
    for x, y in placed.dots:
        parts.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="2.5"/>')
    for node in placed.nodes:
        parts.append(_draw(node))
    for x, y, _, text in placed.labels:
        parts.append(f'<text x="{x:.1f}" y="{y:.1f}" fill="#05a">{escape(text)}</text>')
    parts.append("</svg>")
    return "".join(parts)


def _draw(node: Node) -> str:
    x, y, w, h = node.x, node.y, node.width, node.height
    if node.kind == "pass":
        return ""
    if node.kind == "input":
        return (f'<text x="{x + w - PAD:.1f}" y="{y + h / 2 + 4:.1f}" text-anchor="end" '
                f'font-weight="bold">{escape(node.name)}</text>')
    if node.kind == "output":
        return (f'<text x="{x + PAD:.1f}" y="{y + h / 2 + 4:.1f}" font-weight="bold">'
                f'{escape(node.name)}</text>')
    block = node.block
    radius = 14 if block.kind == "sum" else 3 if block.kind == "component" else 0
    fill = "#eef4ff" if block.kind == "component" else "#fff"
    out = [f'<g><rect x="{x:.1f}" y="{y:.1f}" width="{w:.1f}" height="{h:.1f}" rx="{radius}" '
           f'fill="{fill}" stroke="#333"/>']
    ruled = any(style == "denominator" for style, _ in node.lines)
    top = y + (h - len(node.lines) * LINE - (4.0 if ruled else 0.0)) / 2
    for i, (style, text) in enumerate(node.lines):
        if style == "denominator":  # the fraction's rule, and 4 px more below it
            rule = top + i * LINE + 1
            out.append(f'<line x1="{x + PAD:.1f}" y1="{rule:.1f}" x2="{x + w - PAD:.1f}" '
                       f'y2="{rule:.1f}" stroke="#333"/>')
            top += 4.0
        base = top + (i + 1) * LINE - 4
        attributes = ' font-size="10" fill="#555"' if style == "caption" else ""
        out.append(f'<text x="{x + w / 2:.1f}" y="{base:.1f}" text-anchor="middle"'
                   f'{attributes}>{escape(text)}</text>')
    if block.kind == "sum":
        for k, sign in enumerate(block.signs):
            _, sy = node.slot("in", k)
            out.append(f'<text x="{x + 4:.1f}" y="{sy + 4:.1f}">'
                       f'{"+" if sign == "+" else chr(0x2212)}</text>')
    out.append("</g>")
    return "".join(out)
