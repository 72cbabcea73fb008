"""Collisions in an SVG drawing of a `Graph` (either layout of `primdsl.graphs.svg`).

`problems(svg, graph)` parses the drawing and lists, in words, every: two text boxes that
overlap; text cut by the canvas; two node boxes that overlap; edge label on a node; edge
(its path sampled) through a node box other than its own ends, or through a label of
another edge; failure edge whose label is not right under its source (nearer it than its target).

A node is the ``<g class="node" id="nK">`` of `graph.nodes[K]`; an edge the
``<g class="edge" id="eK">`` of `graph.edges[K]`; Graphviz's drawing may split a failure
edge at its label (ids ``eKa``, ``eKl`` (a node: the label), ``eKb``). Text is monospace:
a character is 0.6 of the font size wide; a line spans 0.8 of it above its baseline and 0.25 below.
"""
from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET

SVG = "{http://www.w3.org/2000/svg}"
Box = tuple[float, float, float, float]  # x0, y0, x1, y1


def _num(s: str | None, default: float = 0.0) -> float:
    if s is None:
        return default
    m = re.match(r"\s*(-?[\d.]+(?:e-?\d+)?)", s)
    return float(m.group(1)) if m else default


def _tag(el: ET.Element) -> str:
    return el.tag.replace(SVG, "")


def _overlap(a: Box, b: Box, tol: float = 0.5) -> bool:
    return a[0] + tol < b[2] and b[0] + tol < a[2] and a[1] + tol < b[3] and b[1] + tol < a[3]


def _inside(p: tuple[float, float], b: Box, tol: float = 1.0) -> bool:
    return b[0] + tol < p[0] < b[2] - tol and b[1] + tol < p[1] < b[3] - tol


def _dist(b: Box, c: Box) -> float:
    dx = max(b[0] - c[2], c[0] - b[2], 0.0)
    dy = max(b[1] - c[3], c[1] - b[3], 0.0)
    return math.hypot(dx, dy)


class Drawing:
    def __init__(self, svg: str) -> None:
        root = ET.fromstring(svg)
        vb = [float(v) for v in root.get("viewBox", "0 0 0 0").replace(",", " ").split()]
        self.canvas: Box = (vb[0], vb[1], vb[0] + vb[2], vb[1] + vb[3])
        self.font = _num(root.get("font-size"), 14.0)
        self.nodes: dict[str, Box] = {}  # id -> shape box
        self.texts: list[tuple[str, Box, str]] = []  # (owner id, box, text)
        self.paths: list[tuple[str, list[tuple[float, float]]]] = []  # (owner id, sampled points)
        self._walk(root, (0.0, 0.0), None, self.font)

    def _walk(self, el: ET.Element, off: tuple[float, float], owner: str | None, font: float) -> None:
        tr = el.get("transform")
        if tr:
            m = re.search(r"translate\(\s*(-?[\d.]+)[ ,]+(-?[\d.]+)\s*\)", tr)
            if m:
                off = (off[0] + float(m.group(1)), off[1] + float(m.group(2)))
        cls = el.get("class")
        if _tag(el) == "g" and cls in ("node", "edge"):
            owner = el.get("id")
        font = _num(el.get("font-size"), font)
        t = _tag(el)
        if t == "text":
            self._text(el, off, owner, font)
            return
        if owner is not None and t in ("rect", "polygon", "circle", "ellipse", "path", "polyline"):
            pts = self._points(el, off)
            if t == "path" and owner.startswith("e") and el.get("fill", "") in ("none", ""):
                self.paths.append((owner, pts))
            elif owner.startswith("n") and pts:
                xs, ys = [p[0] for p in pts], [p[1] for p in pts]
                box = (min(xs), min(ys), max(xs), max(ys))
                old = self.nodes.get(owner)
                self.nodes[owner] = box if old is None else (min(old[0], box[0]), min(old[1], box[1]),
                                                             max(old[2], box[2]), max(old[3], box[3]))
        for child in el:
            if _tag(child) != "title":
                self._walk(child, off, owner, font)

    def _text(self, el: ET.Element, off: tuple[float, float], owner: str | None, font: float) -> None:
        anchor = el.get("text-anchor", "start")
        x, y = _num(el.get("x")), _num(el.get("y"))
        lines: list[tuple[float, float, str]] = []
        if el.text and el.text.strip():
            lines.append((x, y, el.text))
        for sp in el:
            if _tag(sp) != "tspan":
                continue
            x = _num(sp.get("x"), x)
            y = _num(sp.get("y"), y) + _num(sp.get("dy"), 0.0)
            if sp.text:
                lines.append((x, y, sp.text))
        for x, y, s in lines:
            w = len(s) * 0.6 * font
            x0 = x - {"start": 0.0, "middle": w / 2, "end": w}[anchor]
            self.texts.append((owner or "", (x0 + off[0], y - 0.8 * font + off[1], x0 + w + off[0], y + 0.25 * font + off[1]), s))

    @staticmethod
    def _points(el: ET.Element, off: tuple[float, float]) -> list[tuple[float, float]]:
        t = _tag(el)
        ox, oy = off
        if t == "rect":
            x, y, w, h = (_num(el.get(k)) for k in ("x", "y", "width", "height"))
            return [(x + ox, y + oy), (x + w + ox, y + h + oy)]
        if t in ("circle", "ellipse"):
            cx, cy = _num(el.get("cx")), _num(el.get("cy"))
            rx = _num(el.get("r")) or _num(el.get("rx"))
            ry = _num(el.get("r")) or _num(el.get("ry"))
            return [(cx - rx + ox, cy - ry + oy), (cx + rx + ox, cy + ry + oy)]
        if t in ("polygon", "polyline"):
            v = [float(s) for s in re.split(r"[ ,]+", el.get("points", "").strip()) if s]
            return [(v[i] + ox, v[i + 1] + oy) for i in range(0, len(v) - 1, 2)]
        return [(x + ox, y + oy) for x, y in _sample_path(el.get("d", ""))]


def _sample_path(d: str, per: int = 24) -> list[tuple[float, float]]:
    """Points along an absolute M/L/C path."""
    toks = re.findall(r"[MLCmlc]|-?[\d.]+(?:e-?\d+)?", d)
    out: list[tuple[float, float]] = []
    cmd, nums = "M", []
    cur = (0.0, 0.0)

    def flush() -> None:
        nonlocal cur
        vals = [float(v) for v in nums]
        if cmd == "M":
            for i in range(0, len(vals) - 1, 2):
                cur = (vals[i], vals[i + 1])
                out.append(cur)
        elif cmd == "L":
            for i in range(0, len(vals) - 1, 2):
                nxt = (vals[i], vals[i + 1])
                out.extend((cur[0] + (nxt[0] - cur[0]) * s / per, cur[1] + (nxt[1] - cur[1]) * s / per)
                           for s in range(1, per + 1))
                cur = nxt
        elif cmd == "C":
            for i in range(0, len(vals) - 5, 6):
                p0, p1, p2, p3 = cur, (vals[i], vals[i + 1]), (vals[i + 2], vals[i + 3]), (vals[i + 4], vals[i + 5])
                for s in range(1, per + 1):
                    t = s / per
                    a, b, c, e = (1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t * t * (1 - t), t ** 3
                    out.append((a * p0[0] + b * p1[0] + c * p2[0] + e * p3[0], a * p0[1] + b * p1[1] + c * p2[1] + e * p3[1]))
                cur = p3
        nums.clear()

    for tok in toks:
        if tok.isalpha():
            flush()
            assert tok.isupper(), f"relative path command {tok!r}"
            cmd = tok
        else:
            nums.append(tok)
    flush()
    return out


def _edge_of(owner: str) -> int | None:
    m = re.fullmatch(r"e(\d+)[abl]?", owner)
    return int(m.group(1)) if m else None


def problems(svg: str, graph) -> list[str]:
    d = Drawing(svg)
    out: list[str] = []
    index = {n.id: k for k, n in enumerate(graph.nodes)}
    names = {f"n{k}": n.id for k, n in enumerate(graph.nodes)}
    label_nodes = {k for k in d.nodes if _edge_of(k) is not None}  # Graphviz: a failure edge's label as a node
    real = {k: b for k, b in d.nodes.items() if k not in label_nodes}
    for k in range(len(graph.nodes)):
        if f"n{k}" not in real:
            out.append(f"node {graph.nodes[k].id} is not drawn")
    # texts: edge labels (and a split edge's label node) belong to their edge
    texts = [(str(_edge_of(o)) if _edge_of(o) is not None else o, b, s) for o, b, s in d.texts]
    c = d.canvas
    for o, b, s in texts:
        if b[0] < c[0] - 0.5 or b[1] < c[1] - 0.5 or b[2] > c[2] + 0.5 or b[3] > c[3] + 0.5:
            out.append(f"text {s!r} is cut by the canvas {c}: {b}")
    for i in range(len(texts)):
        for j in range(i + 1, len(texts)):
            (oa, ba, sa), (ob, bb, sb) = texts[i], texts[j]
            if _overlap(ba, bb):
                out.append(f"texts {sa!r} and {sb!r} overlap")
    ids = sorted(real)
    for i in range(len(ids)):
        for j in range(i + 1, len(ids)):
            if _overlap(real[ids[i]], real[ids[j]]):
                out.append(f"nodes {names.get(ids[i])} and {names.get(ids[j])} overlap")
    edge_texts = [(o, b, s) for o, b, s in texts if o.isdigit()]
    for o, b, s in edge_texts:
        for k, nb in real.items():
            if _overlap(b, nb):
                out.append(f"label {s!r} lies on node {names.get(k)}")
    for owner, pts in d.paths:
        e = graph.edges[_edge_of(owner)]
        ends = {f"n{index[e.source]}", f"n{index[e.target]}"}
        own = _edge_of(owner)
        for k, nb in real.items():
            if k not in ends and any(_inside(p, nb) for p in pts):
                out.append(f"edge {e.source} -> {e.target} runs through node {names.get(k)}")
        for o, b, s in edge_texts:
            if int(o) != own and any(_inside(p, b) for p in pts):
                out.append(f"edge {e.source} -> {e.target} runs through the label {s!r}")
    # a failure edge's label at its source: both drawings run top to bottom, and the label
    # is right under its source, nearer it (vertically) than the failure it leads to
    for k, e in enumerate(graph.edges):
        if e.kind != "failure" or e.source == e.target:
            continue
        boxes = [b for o, b, _ in edge_texts if o == str(k)]
        src, tgt = real.get(f"n{index[e.source]}"), real.get(f"n{index[e.target]}")
        if not boxes or src is None or tgt is None:
            continue
        cy = (min(b[1] for b in boxes) + max(b[3] for b in boxes)) / 2
        if not src[3] <= cy <= tgt[1] or cy - src[3] > tgt[1] - cy:
            out.append(f"the label of {e.source} -> {e.target} is not at its source")
    return out
