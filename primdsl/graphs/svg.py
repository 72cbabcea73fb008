"""An SVG drawing of a `Graph` (`to_svg`): Graphviz's `dot` lays it out where it is installed,
else the layered layout here (no dependencies); both follow the same rules.

Every node is a ``<g class="node" id="nK">`` and every edge a ``<g class="edge" id="eK">``
(K its index in `Graph.nodes` / `Graph.edges`). The rules both drawings keep (checked by
tests/graphs on every shipped task) and the built-in layout: docs/analysis.md, "`primdsl graph`".
"""
from __future__ import annotations

import shutil
import subprocess
import textwrap
from xml.sax.saxutils import escape

from .structure import Edge, Graph, Node, edge_text, failures_per_source

CHAR = 7.2  # px per character at 12 px monospace (DejaVu Sans Mono: 0.602 em)
SMALL = 6.0  # px per character at 10 px monospace
LINE = 15.0  # px between node text lines
SMALL_LINE = 12.0
PAD = 12.0
H_GAP = 24.0  # between boxes of a layer
LANE = 10.0  # width of a lane an edge runs through
V_GAP = 34.0  # between layers: the edges' curves
MARGIN = 16.0
LABEL_CHARS = 40  # wrap width of edge labels
DETAIL_CHARS = 44  # wrap width of a state's isolation form
LOOP = 18.0  # how far a self loop reaches right of its node
FONT = "DejaVu Sans Mono, Menlo, Consolas, monospace"
HALO = ' stroke="#fff" stroke-width="3" paint-order="stroke"'  # labels stay legible over lines


def to_svg(g: Graph, layout: str = "auto") -> str:
    """The graph as a standalone SVG document. `layout`: "dot" (Graphviz), "builtin", or
    "auto" (dot where it is installed and works, else the built-in layout)."""
    if layout not in ("auto", "dot", "builtin"):
        raise ValueError(f"layout must be auto, dot or builtin, not {layout!r}")
    g = failures_per_source(g)
    if layout != "builtin" and shutil.which("dot"):
        out = dot_svg(g)
        if out is not None:
            return out
    if layout == "dot":
        raise RuntimeError("Graphviz's dot is not installed or failed")
    return builtin_svg(g)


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


def label_lines(e: Edge) -> list[str]:
    """An edge's label as drawn: wrapped at LABEL_CHARS, its bound on a line of its own."""
    text = edge_text(e)
    return _wrap(text, LABEL_CHARS) if text else []


# ------------------------------------------------------------------ Graphviz


def to_layout_dot(g: Graph) -> str:
    """DOT for `dot -Tsvg`: ids the checks can find, monospace text (its width known), and
    every failure edge's label a box of its own right after the edge's source, so that it
    sits at its source and dot keeps every other box and edge off it."""
    def q(text: str) -> str:
        return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\l") + '"'

    def lines(ls: list[str]) -> str:
        return q("\n".join(ls) + "\n")  # \l: left-justified lines

    index = {n.id: k for k, n in enumerate(g.nodes)}
    out = [f"digraph {q(g.name)} {{", f"  label={q(g.title)}; labelloc=t; rankdir=TB; nodesep=0.25; ranksep=0.35;",
           f'  fontname="DejaVu Sans Mono"; fontsize=12;',
           '  node [shape=box, style="rounded,filled", fillcolor="#fff8e7", fontname="DejaVu Sans Mono", fontsize=12];',
           '  edge [fontname="DejaVu Sans Mono", fontsize=10, arrowsize=0.7];']
    for k, n in enumerate(g.nodes):
        tip = f", tooltip={q(n.tooltip)}" if n.tooltip else ""
        if n.kind == "start":
            out.append(f'  n{k} [id="n{k}", shape=point, width=0.15, label=""{tip}];')
            continue
        text = "\n".join([n.label] + (_wrap_form(n.detail) if n.detail else []))
        attrs = f'id="n{k}", label={q(text).replace(chr(92) + "l", chr(92) + "n")}{tip}'
        if n.kind == "failure":
            attrs += ', shape=octagon, style=filled, fillcolor="#fdecea", color=firebrick, fontcolor=firebrick'
        elif n.goal:
            attrs += ", peripheries=2"
        out.append(f"  n{k} [{attrs}];")
    for k, e in enumerate(g.edges):
        a, b = f"n{index[e.source]}", f"n{index[e.target]}"
        ls = label_lines(e)
        style = {"failure": ', style=dashed, color=firebrick, fontcolor=firebrick',
                 "guard": ", style=dashed"}.get(e.kind, "")
        tip = f", tooltip={q(edge_text(e))}" if ls else ""
        if e.kind == "failure" and ls and e.source != e.target:
            out.append(f'  e{k}l [id="e{k}l", shape=plaintext, style="", label={lines(ls)}, fontsize=10, '
                       f"fontcolor=firebrick, margin=0.02, height=0, width=0];")
            out.append(f'  {a} -> e{k}l [id="e{k}a", arrowhead=none{style}];')
            out.append(f'  e{k}l -> {b} [id="e{k}b", minlen=2{style}{tip}];')
        else:
            lab = f", label={lines(ls)}" if ls else ""
            out.append(f'  {a} -> {b} [id="e{k}"{lab}{style}{tip}];')
    out.append("}")
    return "\n".join(out) + "\n"


def dot_svg(g: Graph) -> str | None:
    """The graph laid out and drawn by Graphviz's dot, or None when dot fails."""
    try:
        p = subprocess.run(["dot", "-Tsvg"], input=to_layout_dot(g), capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if p.returncode != 0 or "<svg" not in p.stdout:
        return None
    return p.stdout[p.stdout.index("<svg"):]


# ------------------------------------------------------------------ the built-in layout


class _Item:
    """A box in a layer: a node, an edge's label, or a lane an edge runs through."""

    def __init__(self, kind: str, w: float, h: float, node: Node | None = None, edge: int | None = None,
                 lines: list[str] | None = None) -> None:
        self.kind, self.w, self.h, self.node, self.edge = kind, w, h, node, edge
        self.lines = lines or []
        self.slot = w  # width reserved in the layer (a self loop and its label widen a node's)
        self.loop_lines: list[str] = []
        self.x = self.y = 0.0
        self.layer = 0

    @property
    def cx(self) -> float:
        return self.x + self.w / 2


def _node_item(n: Node) -> _Item:
    if n.kind == "start":
        return _Item("node", 14.0, 14.0, node=n)
    lines = [n.label] + (_wrap_form(n.detail) if n.detail else [])
    return _Item("node", max(len(x) for x in lines) * CHAR + 2 * PAD, len(lines) * LINE + 10.0, node=n, lines=lines)


def _back_edges(g: Graph) -> set[int]:
    """Indices of the edges a depth-first search from the start (then from every node not
    reached, in file order) finds going back."""
    succ: dict[str, list[int]] = {n.id: [] for n in g.nodes}
    for k, e in enumerate(g.edges):
        if e.source != e.target:
            succ[e.source].append(k)
    state: dict[str, int] = {}
    back: set[int] = set()
    for root in [n.id for n in g.nodes]:
        if root in state:
            continue
        state[root] = 1
        stack = [(root, iter(succ[root]))]
        while stack:
            v, it = stack[-1]
            for k in it:
                w = g.edges[k].target
                if state.get(w) == 1:
                    back.add(k)
                elif w not in state:
                    state[w] = 1
                    stack.append((w, iter(succ[w])))
                    break
            else:
                state[v] = 2
                stack.pop()
    return back


def builtin_svg(g: Graph) -> str:
    items: list[_Item] = [_node_item(n) for n in g.nodes]
    of_node = {n.id: k for k, n in enumerate(g.nodes)}
    back = _back_edges(g)
    chains: dict[int, list[int]] = {}  # edge -> item indices from its upper end to its lower end
    for k, e in enumerate(g.edges):
        if e.source == e.target:
            it = items[of_node[e.source]]
            it.loop_lines = label_lines(e)
            extra = LOOP + 6.0 + (max(map(len, it.loop_lines)) * SMALL if it.loop_lines else 0.0)
            it.slot = max(it.slot, it.w + extra)
            continue
        up, down = (e.target, e.source) if k in back else (e.source, e.target)
        chain = [of_node[up]]
        ls = label_lines(e)
        if ls:
            items.append(_Item("label", LANE + 4.0 + max(map(len, ls)) * SMALL, len(ls) * SMALL_LINE + 6.0,
                               edge=k, lines=ls))
            chain.append(len(items) - 1)
            if e.kind == "failure":  # a layer between the label and the failure: the label is at its source
                items.append(_Item("lane", LANE, 0.0, edge=k))
                chain.append(len(items) - 1)
        chain.append(of_node[down])
        chains[k] = chain
    # layers: the longest path over the chains' links
    preds: dict[int, list[int]] = {i: [] for i in range(len(items))}
    for chain in chains.values():
        for a, b in zip(chain, chain[1:]):
            preds[b].append(a)
    layer: dict[int, int] = {}

    def depth(i: int) -> int:
        stack = [i]
        while stack:
            v = stack[-1]
            todo = [p for p in preds[v] if p not in layer]
            if todo:
                stack.extend(todo)
                continue
            stack.pop()
            layer[v] = max((layer[p] + 1 for p in preds[v]), default=0)
        return layer[i]

    for i in range(len(items)):
        depth(i)
    # lanes: a chain link across more than one layer runs through one per layer crossed
    for k, chain in list(chains.items()):
        full = [chain[0]]
        for a, b in zip(chain, chain[1:]):
            for L in range(layer[a] + 1, layer[b]):
                items.append(_Item("lane", LANE, 0.0, edge=k))
                layer[len(items) - 1] = L
                full.append(len(items) - 1)
            full.append(b)
        chains[k] = full
    for i, it in enumerate(items):
        it.layer = layer[i]
    depth_n = max(layer.values(), default=-1) + 1
    rows: list[list[int]] = [[i for i in range(len(items)) if layer[i] == L] for L in range(depth_n)]
    ups: dict[int, list[int]] = {i: [] for i in range(len(items))}
    downs: dict[int, list[int]] = {i: [] for i in range(len(items))}
    for chain in chains.values():
        for a, b in zip(chain, chain[1:]):
            ups[b].append(a)
            downs[a].append(b)
    # order within layers: barycentres, down and up
    for sweep in range(4):
        seq = range(1, depth_n) if sweep % 2 == 0 else range(depth_n - 2, -1, -1)
        for L in seq:
            nb = ups if sweep % 2 == 0 else downs
            other = {i: k for k, i in enumerate(rows[L - 1 if sweep % 2 == 0 else L + 1])}
            row = rows[L]

            def key(i: int, row=row, nb=nb, other=other) -> float:
                ps = [other[p] for p in nb[i] if p in other]
                return sum(ps) / len(ps) if ps else float(row.index(i))
            rows[L] = sorted(row, key=key)
    # x: left to right, each box towards the mean centre of its neighbours above (then below)
    def gap(a: _Item, b: _Item) -> float:
        return 8.0 if a.kind == "lane" and b.kind == "lane" else H_GAP

    def place(row: list[int], want: dict[int, float]) -> None:
        """Boxes of a row as near their wanted centres as their order allows: the mean of
        packing them from the left and from the right (both keep every gap)."""
        goal = [want[i] - items[i].w / 2 if i in want else items[i].x for i in row]
        left, right = list(goal), list(goal)
        for k in range(1, len(row)):
            a, b = items[row[k - 1]], items[row[k]]
            left[k] = max(left[k], left[k - 1] + a.slot + gap(a, b))
        for k in range(len(row) - 2, -1, -1):
            a, b = items[row[k]], items[row[k + 1]]
            right[k] = min(right[k], right[k + 1] - a.slot - gap(a, b))
        for k, i in enumerate(row):
            items[i].x = (left[k] + right[k]) / 2

    for row in rows:
        x = 0.0
        for k, i in enumerate(row):
            items[i].x = x
            x += items[i].slot + (gap(items[i], items[row[k + 1]]) if k + 1 < len(row) else 0.0)
    for sweep in range(4):
        seq = range(1, depth_n) if sweep % 2 == 0 else range(depth_n - 2, -1, -1)
        nb = ups if sweep % 2 == 0 else downs
        for L in seq:
            want = {}
            for i in rows[L]:
                cs = [items[p].cx for p in nb[i]]
                if cs:
                    want[i] = sum(cs) / len(cs)
            place(rows[L], want)
    x_min = min((it.x for it in items), default=0.0)
    title_h = 28.0 if g.title else 0.0
    for it in items:
        it.x += MARGIN - x_min
    # y: rows of their tallest box, the curves between them
    row_top: list[float] = []
    row_bottom: list[float] = []
    y = MARGIN + title_h
    for row in rows:
        h = max((items[i].h for i in row), default=0.0)
        for i in row:
            items[i].y = y + (h - items[i].h) / 2
        row_top.append(y)
        row_bottom.append(y + h)
        y += h + V_GAP
    width = max([it.x + it.slot for it in items] + [len(g.title) * CHAR + MARGIN]) + MARGIN
    height = (row_bottom[-1] if row_bottom else y) + MARGIN
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {_n(width)} {_n(height)}" width="{_n(width)}" '
           f'height="{_n(height)}" font-family="{FONT}" font-size="12">',
           "<defs>",
           '<marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" '
           'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#333"/></marker>',
           '<marker id="arrow-fail" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" '
           'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#b22222"/></marker>',
           "</defs>",
           f"<title>{_q(g.title)}</title>"]
    if g.title:
        out.append(f'<text x="{_n(width / 2)}" y="{_n(MARGIN + 14)}" text-anchor="middle" font-weight="bold">'
                   f"{_q(g.title)}</text>")
    # ports: the edges leaving a node's bottom (entering its top) spread along it, in the
    # order of where they go (come from)
    bottoms: dict[int, list[int]] = {}
    tops: dict[int, list[int]] = {}
    for k, chain in chains.items():
        bottoms.setdefault(chain[0], []).append(k)
        tops.setdefault(chain[-1], []).append(k)
    for i, ks in bottoms.items():
        ks.sort(key=lambda k: items[chains[k][1]].cx)
    for i, ks in tops.items():
        ks.sort(key=lambda k: items[chains[k][-2]].cx)

    def port(i: int, k: int, ports: dict[int, list[int]]) -> float:
        it, ks = items[i], ports[i]
        return it.x + it.w * (ks.index(k) + 1) / (len(ks) + 1)

    for k, e in enumerate(g.edges):
        fail = e.kind == "failure"
        color = "#b22222" if fail else "#333"
        dash = ' stroke-dasharray="5,3"' if e.kind in ("failure", "guard") else ""
        marker = "url(#arrow-fail)" if fail else "url(#arrow)"
        out.append(f'<g class="edge" id="e{k}"><title>{_q(e.source)} -&gt; {_q(e.target)}</title>')
        if e.source == e.target:
            it = items[of_node[e.source]]
            x0, ya, yb = it.x + it.w, it.y + it.h * 0.3, it.y + it.h * 0.7
            xr = x0 + LOOP
            out.append(f'<path d="M{_n(x0)},{_n(ya)} C{_n(xr + 4)},{_n(ya)} {_n(xr + 4)},{_n(yb)} {_n(x0)},{_n(yb)}" '
                       f'fill="none" stroke="{color}"{dash} marker-end="{marker}"/>')
            if it.loop_lines:
                top = it.y + it.h / 2 - SMALL_LINE * len(it.loop_lines) / 2 + 9.0
                out.append(_text_lines(xr + 6.0, top, it.loop_lines, color))
            out.append("</g>")
            continue
        chain = chains[k]
        pts: list[tuple[float, float, str]] = []  # (x, y, how to get there: M, L or C)
        a = items[chain[0]]
        xa = port(chain[0], k, bottoms)
        pts += [(xa, a.y + a.h, "M"), (xa, row_bottom[a.layer], "L")]
        for i in chain[1:-1]:
            it = items[i]
            lx = it.x + LANE / 2
            pts += [(lx, row_top[it.layer], "C"), (lx, row_bottom[it.layer], "L")]
        b = items[chain[-1]]
        xb = port(chain[-1], k, tops)
        pts += [(xb, row_top[b.layer], "C"), (xb, b.y, "L")]
        if k in back:
            pts = [(x, y, "M" if j == 0 else pts[len(pts) - j][2]) for j, (x, y, _) in enumerate(reversed(pts))]
        d = []
        for j, (x, y, how) in enumerate(pts):
            if how == "M":
                d.append(f"M{_n(x)},{_n(y)}")
            elif how == "L" or abs(pts[j - 1][1] - y) < 0.5:
                d.append(f"L{_n(x)},{_n(y)}")
            else:
                px, py = pts[j - 1][0], pts[j - 1][1]
                m = (py + y) / 2
                d.append(f"C{_n(px)},{_n(m)} {_n(x)},{_n(m)} {_n(x)},{_n(y)}")
        out.append(f'<path d="{" ".join(d)}" fill="none" stroke="{color}"{dash} marker-end="{marker}">'
                   f"<title>{_q(edge_text(e))}</title></path>")
        lab = next((items[i] for i in chain if items[i].kind == "label"), None)
        if lab is not None:
            out.append(_text_lines(lab.x + LANE + 2.0, lab.y + 3.0 + 9.0, lab.lines, color))
        out.append("</g>")
    for k, n in enumerate(g.nodes):
        out += _node(items[k], k)
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _text_lines(x: float, y: float, lines: list[str], color: str) -> str:
    spans = "".join(f'<tspan x="{_n(x)}" dy="{0 if i == 0 else _n(SMALL_LINE)}">{_q(line)}</tspan>'
                    for i, line in enumerate(lines))
    return f'<text x="{_n(x)}" y="{_n(y)}" text-anchor="start" font-size="10" fill="{color}"{HALO}>{spans}</text>'


def _node(b: _Item, k: int) -> list[str]:
    n = b.node
    assert n is not None
    tip = f"<title>{_q(n.tooltip or n.label)}</title>"
    out = [f'<g class="node" id="n{k}">{tip}']
    if n.kind == "start":
        out.append(f'<circle cx="{_n(b.cx)}" cy="{_n(b.y + b.h / 2)}" r="6" fill="#333"/></g>')
        return out
    if n.kind == "failure":
        c = 6.0
        x0, y0, x1, y1 = b.x, b.y, b.x + b.w, b.y + b.h
        pts = [(x0 + c, y0), (x1 - c, y0), (x1, y0 + c), (x1, y1 - c), (x1 - c, y1), (x0 + c, y1), (x0, y1 - c), (x0, y0 + c)]
        out.append(f'<polygon points="{" ".join(f"{_n(px)},{_n(py)}" for px, py in pts)}" fill="#fdecea" '
                   'stroke="#b22222"/>')
        color = "#b22222"
    else:
        out.append(f'<rect x="{_n(b.x)}" y="{_n(b.y)}" width="{_n(b.w)}" height="{_n(b.h)}" rx="8" fill="#fff8e7" '
                   'stroke="#333"/>')
        if n.goal:
            out.append(f'<rect x="{_n(b.x + 3)}" y="{_n(b.y + 3)}" width="{_n(b.w - 6)}" height="{_n(b.h - 6)}" '
                       'rx="6" fill="none" stroke="#333"/>')
        color = "#222"
    top = b.y + (b.h - LINE * len(b.lines)) / 2 + 11.0
    for i, line in enumerate(b.lines):
        weight = ' font-weight="bold"' if i == 0 else ""
        out.append(f'<text x="{_n(b.cx)}" y="{_n(top + LINE * i)}" text-anchor="middle" fill="{color}"{weight}>'
                   f"{_q(line)}</text>")
    out.append("</g>")
    return out
