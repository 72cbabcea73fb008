"""An SVG drawing of a `Graph`, laid out here (no graphviz, no dependencies).

Layout, in the manner of the paper's Fig. 3 (top to bottom):

- states (and the start dot) are put in layers by the longest path from the start over the
  forward edges; the edges a depth-first search from the start finds going back (loops,
  self loops) are drawn as curves in lanes on the left, with their bounds;
- within a layer, nodes keep file order, then follow the mean position of their
  predecessors (one downward sweep);
- failures sit in a column on the right, each level with the first state that leads to it,
  and their edges are dashed; their labels are one line (shortened, the whole text in the
  tooltip).

Text is monospace, so its width is known without a font: `CHAR` pixels a character. What
holds: the output is deterministic and well-formed XML; every label is escaped; every node
and edge lies inside the view box.
"""
from __future__ import annotations

import textwrap
from xml.sax.saxutils import escape

from .model import Edge, Graph, Node, edge_text

CHAR = 7.2  # px per character at 12 px monospace
SMALL = 6.0  # px per character at 10 px monospace
LINE = 15.0  # px between node text lines
SMALL_LINE = 12.0
PAD = 12.0
H_GAP = 36.0
LABEL_CHARS = 40  # wrap width of edge labels
DETAIL_CHARS = 44  # wrap width of a state's isolation form
FAIL_LABEL_CHARS = 38
FAIL_ROW = 16.0
HALO = ' stroke="#fff" stroke-width="3" paint-order="stroke"'  # labels stay legible over lines


def _q(text: str) -> str:
    return escape(text, {'"': "&quot;"})


def _n(v: float) -> str:
    return f"{v:.1f}".rstrip("0").rstrip(".")


def _wrap(text: str, width: int) -> list[str]:
    lines: list[str] = []
    for part in text.split("\n"):
        lines += textwrap.wrap(part, width, break_on_hyphens=False) or [""]
    return lines


def _wrap_form(text: str) -> list[str]:
    """An isolation form broken after ',' or '/' so lines stay under DETAIL_CHARS."""
    if len(text) <= DETAIL_CHARS:
        return [text]
    pieces, cur = [], ""
    for token in text.replace("/", "/\n").replace("), ", "),\n").split("\n"):
        if cur and len(cur) + len(token) + 1 > DETAIL_CHARS:
            pieces.append(cur.rstrip())
            cur = ""
        cur += token + (" " if token.endswith(",") else "")
    return pieces + ([cur.rstrip()] if cur else [])


class _Box:
    def __init__(self, node: Node) -> None:
        self.node = node
        self.lines = [node.label] + (_wrap_form(node.detail) if node.detail else [])
        if node.kind == "start":
            self.w = self.h = 14.0
        else:
            self.w = max(len(line) for line in self.lines) * CHAR + 2 * PAD
            self.h = len(self.lines) * LINE + 10.0
        self.x = self.y = 0.0

    @property
    def cx(self) -> float:
        return self.x + self.w / 2


def _layers(g: Graph, main: list[str]) -> tuple[dict[str, int], set[tuple[str, str]]]:
    """Layer of every main node, and the back edges (source, target)."""
    succ: dict[str, list[str]] = {n: [] for n in main}
    for e in g.edges:
        if e.source in succ and e.target in succ and e.target not in succ[e.source]:
            succ[e.source].append(e.target)
    back: set[tuple[str, str]] = set()
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    order: list[str] = []
    for root in main:
        if root in state:
            continue
        stack = [(root, iter(succ[root]))]
        state[root] = 1
        while stack:
            v, it = stack[-1]
            for w in it:
                if state.get(w) == 1:
                    back.add((v, w))
                elif w not in state:
                    state[w] = 1
                    stack.append((w, iter(succ[w])))
                    break
            else:
                state[v] = 2
                order.append(v)
                stack.pop()
    layer = {n: 0 for n in main}
    for v in reversed(order):  # reverse post-order is a topological order of the forward edges
        for w in succ[v]:
            if (v, w) not in back:
                layer[w] = max(layer[w], layer[v] + 1)
    return layer, back


def to_svg(g: Graph) -> str:
    """The graph as a standalone SVG document."""
    boxes = {n.id: _Box(n) for n in g.nodes}
    main = [n.id for n in g.nodes if n.kind != "failure"]
    fails = [n.id for n in g.nodes if n.kind == "failure"]
    layer, back = _layers(g, main)
    depth = max(layer.values(), default=-1) + 1
    rows: list[list[str]] = [[n for n in main if layer[n] == i] for i in range(depth)]
    forward = [e for e in g.edges if e.source in layer and e.target in layer and (e.source, e.target) not in back]
    backs = [e for e in g.edges if (e.source, e.target) in back]
    failing = [e for e in g.edges if e.target in fails]
    # order within layers: mean index of predecessors
    for i in range(1, depth):
        pos = {n: k for k, n in enumerate(rows[i - 1])}
        def key(n: str) -> float:
            preds = [pos[e.source] for e in forward if e.target == n and e.source in pos]
            return sum(preds) / len(preds) if preds else float(rows[i].index(n))
        rows[i].sort(key=key)
    # vertical: layer heights and gaps sized for the labels of edges leaving the layer
    label_lines = {id(e): _wrap(edge_text(e), LABEL_CHARS) if edge_text(e) else [] for e in g.edges}
    lanes = {id(e): k for k, e in enumerate(sorted(backs, key=lambda e: abs(layer[e.source] - layer[e.target])))}
    back_label_w = max((max(len(s) for s in label_lines[id(e)]) * SMALL for e in backs if label_lines[id(e)]), default=0)
    left = 16.0 + back_label_w + 20.0 * len(backs) + (24.0 if backs else 0.0)
    widths = [sum(boxes[n].w for n in row) + H_GAP * (len(row) - 1) for row in rows]
    main_w = max(widths, default=0.0)
    y = 16.0 + (24.0 if g.title else 0.0)
    for i, row in enumerate(rows):
        h = max(boxes[n].h for n in row)
        x = left + (main_w - widths[i]) / 2
        for n in row:
            boxes[n].x, boxes[n].y = x, y + (h - boxes[n].h) / 2
            x += boxes[n].w + H_GAP
        lines = max((len(label_lines[id(e)]) for e in forward if e.source in row), default=0)
        y += h + 28.0 + SMALL_LINE * lines
    bottom = y
    # failures: a column on the right, each level with its first source
    fail_label_w = max((min(len(edge_text(e).replace("\n", " ")), FAIL_LABEL_CHARS) * SMALL for e in failing), default=0)
    fx = left + main_w + 40.0 + fail_label_w
    incoming = {f: [e for e in failing if e.target == f] for f in fails}
    fy = 16.0 + (24.0 if g.title else 0.0)
    for f in sorted(fails, key=lambda f: (min((boxes[e.source].y for e in incoming[f] if e.source in boxes), default=1e9),
                                          fails.index(f))):
        b = boxes[f]
        b.h = max(b.h, FAIL_ROW * len(incoming[f]) + 8.0)
        want = min((boxes[e.source].y for e in incoming[f] if e.source in boxes), default=fy)
        b.x, b.y = fx, max(want, fy)
        fy = b.y + b.h + 12.0
    width = max([fx + max((boxes[f].w for f in fails), default=0.0) + 16.0] if fails else [left + main_w + 16.0])
    height = max(bottom, fy) + 8.0
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {_n(width)} {_n(height)}" width="{_n(width)}" '
           f'height="{_n(height)}" font-family="DejaVu Sans Mono, Menlo, Consolas, monospace" font-size="12">',
           "<defs>",
           '<marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" '
           'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#333"/></marker>',
           '<marker id="arrow-fail" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" '
           'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#b22222"/></marker>',
           "</defs>",
           f"<title>{_q(g.title)}</title>"]
    if g.title:
        out.append(f'<text x="{_n(width / 2)}" y="22" text-anchor="middle" font-weight="bold">{_q(g.title)}</text>')
    out += _forward_edges(forward, boxes, label_lines)
    out += _back_edges(backs, boxes, label_lines, lanes, left)
    out += _failure_edges(failing, boxes, incoming)
    for n in g.nodes:
        out += _node(boxes[n.id])
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _forward_edges(edges: list[Edge], boxes: dict[str, _Box], label_lines: dict[int, list[str]]) -> list[str]:
    out = []
    outs: dict[str, list[Edge]] = {}
    ins: dict[str, list[Edge]] = {}
    for e in edges:
        outs.setdefault(e.source, []).append(e)
        ins.setdefault(e.target, []).append(e)
    for e in edges:
        s, t = boxes[e.source], boxes[e.target]
        k, n = outs[e.source].index(e), len(outs[e.source])
        x1 = s.x + s.w * (k + 1) / (n + 1)
        k, n = ins[e.target].index(e), len(ins[e.target])
        x2 = t.x + t.w * (k + 1) / (n + 1)
        y1, y2 = s.y + s.h, t.y
        dash = ' stroke-dasharray="5,3"' if e.kind == "guard" else ""
        mid = (y1 + y2) / 2
        out.append(f'<path d="M{_n(x1)},{_n(y1)} C{_n(x1)},{_n(mid)} {_n(x2)},{_n(mid)} {_n(x2)},{_n(y2)}" '
                   f'fill="none" stroke="#333"{dash} marker-end="url(#arrow)"><title>{_q(edge_text(e))}</title></path>')
        lines = label_lines[id(e)]
        if lines:
            out.append(_text_lines(x1 + 6, y1 + 14, lines, "start"))
    return out


def _back_edges(edges: list[Edge], boxes: dict[str, _Box], label_lines: dict[int, list[str]],
                lanes: dict[int, int], left: float) -> list[str]:
    out = []
    for e in edges:
        s, t = boxes[e.source], boxes[e.target]
        y1, y2 = s.y + s.h / 2, t.y + t.h / 2
        lo, hi = min(s.y, t.y), max(s.y + s.h, t.y + t.h)
        x_min = min([b.x for b in boxes.values() if b.node.kind != "failure" and b.y < hi and b.y + b.h > lo])
        lane = min(x_min, left) - 16.0 - 20.0 * lanes[id(e)]
        if e.source == e.target:
            y1, y2 = s.y + s.h * 0.3, s.y + s.h * 0.7
        x1, x2 = s.x, t.x
        ctrl = (lane - 0.125 * (x1 + x2)) / 0.75  # the curve's leftmost point is then at `lane`
        out.append(f'<path d="M{_n(x1)},{_n(y1)} C{_n(ctrl)},{_n(y1)} {_n(ctrl)},{_n(y2)} {_n(x2)},{_n(y2)}" '
                   f'fill="none" stroke="#333" marker-end="url(#arrow)"><title>{_q(edge_text(e))}</title></path>')
        lines = label_lines[id(e)]
        if lines:
            top = (y1 + y2) / 2 - SMALL_LINE * (len(lines) - 1) / 2 + 3
            out.append(_text_lines(lane - 4, top, lines, "end"))
    return out


def _failure_edges(edges: list[Edge], boxes: dict[str, _Box], incoming: dict[str, list[Edge]]) -> list[str]:
    out = []
    outs: dict[str, list[Edge]] = {}
    for e in edges:
        outs.setdefault(e.source, []).append(e)
    for e in edges:
        s, t = boxes[e.source], boxes[e.target]
        k, n = outs[e.source].index(e), len(outs[e.source])
        x1, y1 = s.x + s.w, s.y + s.h * (k + 1) / (n + 1)
        k = incoming[e.target].index(e)
        x2, y2 = t.x, t.y + 4.0 + FAIL_ROW * (k + 0.5)
        mid = (x1 + x2) / 2
        text = edge_text(e).replace("\n", " ")
        out.append(f'<path d="M{_n(x1)},{_n(y1)} C{_n(mid)},{_n(y1)} {_n(mid)},{_n(y2)} {_n(x2)},{_n(y2)}" '
                   f'fill="none" stroke="#b22222" stroke-dasharray="5,3" marker-end="url(#arrow-fail)">'
                   f"<title>{_q(text)}</title></path>")
        if text:
            short = text if len(text) <= FAIL_LABEL_CHARS else text[:FAIL_LABEL_CHARS - 1] + "\u2026"
            out.append(f'<text x="{_n(x2 - 6)}" y="{_n(y2 - 3)}" text-anchor="end" font-size="10" fill="#b22222"{HALO}>'
                       f"{_q(short)}<title>{_q(text)}</title></text>")
    return out


def _text_lines(x: float, y: float, lines: list[str], anchor: str) -> str:
    spans = "".join(f'<tspan x="{_n(x)}" dy="{0 if i == 0 else _n(SMALL_LINE)}">{_q(line)}</tspan>'
                    for i, line in enumerate(lines))
    return f'<text x="{_n(x)}" y="{_n(y)}" text-anchor="{anchor}" font-size="10" fill="#333"{HALO}>{spans}</text>'


def _node(b: _Box) -> list[str]:
    n = b.node
    tip = f"<title>{_q(n.tooltip or n.label)}</title>"
    if n.kind == "start":
        return [f'<circle cx="{_n(b.cx)}" cy="{_n(b.y + b.h / 2)}" r="6" fill="#333">{tip}</circle>']
    out = []
    if n.kind == "failure":
        c = 6.0
        x0, y0, x1, y1 = b.x, b.y, b.x + b.w, b.y + b.h
        pts = [(x0 + c, y0), (x1 - c, y0), (x1, y0 + c), (x1, y1 - c), (x1 - c, y1), (x0 + c, y1), (x0, y1 - c), (x0, y0 + c)]
        out.append(f'<polygon points="{" ".join(f"{_n(px)},{_n(py)}" for px, py in pts)}" fill="#fdecea" '
                   f'stroke="#b22222">{tip}</polygon>')
        color = "#b22222"
    else:
        out.append(f'<rect x="{_n(b.x)}" y="{_n(b.y)}" width="{_n(b.w)}" height="{_n(b.h)}" rx="8" fill="#fff8e7" '
                   f'stroke="#333">{tip}</rect>')
        if n.goal:
            out.append(f'<rect x="{_n(b.x + 3)}" y="{_n(b.y + 3)}" width="{_n(b.w - 6)}" height="{_n(b.h - 6)}" '
                       'rx="6" fill="none" stroke="#333"/>')
        color = "#222"
    top = b.y + (b.h - LINE * len(b.lines)) / 2 + 11.0
    for i, line in enumerate(b.lines):
        weight = ' font-weight="bold"' if i == 0 else ""
        out.append(f'<text x="{_n(b.cx)}" y="{_n(top + LINE * i)}" text-anchor="middle" fill="{color}"{weight}>'
                   f"{_q(line)}</text>")
    return out
