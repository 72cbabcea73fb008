"""IR -> `.prim` text in the one canonical layout.

`format_task(task, comments)` prints the header, fingers, faces, parameters, declared
primitives, settings, failures, then each state followed by the transitions that leave
it. Inside a state: its expression, `use`, settings, spec, steps, senses, guards. It is
idempotent and `parse(format_task(t)) == t` for every task whose conditions it can print
(conditions have no parentheses: `not` binds tighter than `and`, `and` than `or`).
Comments of a parsed file travel with the statement or item they precede, or that
ends on their line.
"""
from __future__ import annotations

import math
import re
from dataclasses import field
from typing import Iterable, Sequence

from .records import record
from . import ir
from .syntax import Comment

INDENT = "    "
WIDTH = 88


class Unprintable(ValueError):
    """The IR has a shape the language cannot write (e.g. 'not (a or b)')."""


# ------------------------------------------------------------------ values


def number(v: float) -> str:
    if v != v or v in (float("inf"), float("-inf")):
        raise Unprintable(f"{v} is not a number the language can write")
    s = repr(float(v))
    if s.endswith(".0"):
        s = s[:-2]
    return s


def string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t") + '"'


_PREC = {"+": 1, "-": 1, "*": 2, "/": 2}


def expr(e: ir.Expr, prec: int = 0) -> str:
    k = e.kind
    if k == "number":
        s = number(e.value) + (f" {e.unit}" if e.unit else "")
        return f"({s})" if math.copysign(1.0, e.value) < 0 and prec > 3 else s
    if k == "vector":
        if len(e.items) < 2:
            raise Unprintable("a vector has at least two items")
        return "(" + ", ".join(expr(x) for x in e.items) + ")" + (f" {e.unit}" if e.unit else "")
    if k == "ref":
        return e.name
    if k == "direction":
        return e.value
    if k == "bool":
        return "true" if e.value else "false"
    if k == "text":
        return string(e.value)
    if k == "call":
        return f"{e.func}({', '.join(expr(a) for a in e.args)})"
    if k == "attr":
        base = expr(e.base, 4)
        if e.base.kind == "number":  # '0.x' would read as 0 with the unit x
            base = f"({base})"
        return f"{base}.{e.name}"
    if k == "neg":
        inner = expr(e.operand, 3)
        # '-z' would read as the direction -z
        s = f"- {inner}" if re.match(r"[xyz](?![A-Za-z0-9_])", inner) else f"-{inner}"
        return f"({s})" if prec > 3 else s
    if k == "binop":
        p = _PREC[e.op]
        left = expr(e.left, p)
        right = expr(e.right, p + 1)
        s = f"{left} {e.op} {right}"
        return f"({s})" if p < prec else s
    raise Unprintable(f"cannot print {k}")


def cond(c: ir.Cond, level: int = 0) -> str:
    """level: 0 any, 1 inside 'or' (and/not/atoms ok), 2 inside 'and', 3 after 'not'."""
    k = c.kind
    if k == "or":
        if level > 0:
            raise Unprintable("a condition cannot hold 'or' inside 'and' or 'not' (the language has no parentheses for conditions)")
        return " or ".join(cond(x, 1) for x in c.items)
    if k == "and":
        if level > 1:
            raise Unprintable("a condition cannot hold 'and' inside 'not'")
        return " and ".join(cond(x, 2) for x in c.items)
    if k == "not":
        return "not " + cond(c.item, 3)
    hold = f" for {expr(c.hold, 4)}" if c.hold is not None else ""
    if k == "compare":
        return f"{expr(c.left)} {c.op} {expr(c.right)}{hold}"
    return f"{expr(c.expr)}{hold}"


def _desc(d: str | None) -> str:
    return f" {string(d)}" if d is not None else ""


def point(p: ir.Point) -> str:
    return "(" + ", ".join("_" if c is None else expr(c) for c in p.coords) + ")" + (f" {p.unit}" if p.unit else "")


def guard(g: ir.Guard) -> str:
    if g.kind == "until":
        return f"until {cond(g.cond)}"
    if g.kind == "then":
        return f"then {g.target}" + (f" at most {g.bound}" if g.bound is not None else "")
    if g.kind == "when":
        return f"when {cond(g.cond)} -> {g.target}" + (f" at most {g.bound}" if g.bound is not None else "")
    return f"timeout {expr(g.duration)}" + (f" -> {g.target}" if g.target else "")


def motion(m: ir.Motion) -> str:
    speed = f" speed {expr(m.speed)}" if getattr(m, "speed", None) is not None else ""
    if m.kind == "move":
        if m.how == "along":
            head = f"move {m.who} along {m.direction}"
        else:
            if m.point is None:
                raise Unprintable(f"'move {m.who} {m.how}' needs a point")
            head = f"move {m.who} {m.how} {point(m.point)}"
    elif m.kind == "touch":
        head = f"touch {m.who} on {m.face}"
    else:
        head = f"hold {m.who}"
    return head + speed + "".join(" " + guard(g) for g in m.guards)


def action(a: ir.PrimitiveAction) -> str:
    return str(a)


def isolation(iso: ir.Isolation) -> list[str]:
    """One line, or (as the paper sets them) one alternative per line when the state has
    more than two primitive actions in all or the line is too long."""
    alts = [str(a) for a in iso.alternatives]
    one = " or ".join(alts)
    n_actions = sum(len(a.actions) for a in iso.alternatives)
    if len(alts) == 1 or (n_actions <= 2 and len(INDENT + one) <= WIDTH):
        return [one]
    return [alts[0]] + [f"or {a}" for a in alts[1:]]


def axis_spec(a: ir.AxisSpec) -> str:
    if a.mode == "p":
        return f"{a.axis} p" + (f"({expr(a.value)})" if a.value is not None else "")
    if a.mode == "f":
        return f"{a.axis} f({expr(a.value)})"
    return f"{a.axis} i(" + ", ".join(f"{p.name} = {expr(p.value)}" for p in a.params) + ")"


# ------------------------------------------------------------------ layout with comments


@record(frozen=False, kw_only=False)
class _Comments:
    leading: dict[int, list[Comment]] = field(default_factory=dict)  # id(node) -> comments before it
    trailing: dict[int, str] = field(default_factory=dict)
    closing: dict[int, list[str]] = field(default_factory=dict)  # before a block's '}'
    tail: list[str] = field(default_factory=list)  # after everything

    def lead(self, node) -> list[Comment]:
        return self.leading.get(id(node), [])

    def first_line(self, node) -> int | None:
        """The first source line of a node, its leading comments included."""
        lead = self.leading.get(id(node))
        if lead:
            return lead[0].line
        span = getattr(node, "span", None)
        return span.line if span else None

    def trail(self, node) -> str:
        t = self.trailing.get(id(node))
        return f"  {t}" if t else ""


def _items_of(node) -> list:
    """The formattable children of a block node, in source order."""
    if isinstance(node, ir.PrimitiveDecl):
        return list(node.props)
    if isinstance(node, ir.Setting):
        return list(node.values)
    if isinstance(node, ir.State):
        out: list = []
        if node.isolation is not None:
            out.append(node.isolation)
        out += [*node.settings, *node.spec, *node.steps, *node.senses, *node.guards]
        return out
    if isinstance(node, ir.Transition):
        return [*node.steps, *node.senses, *node.guards]
    if isinstance(node, ir.Step):
        return [*node.motions, *node.senses, *node.guards]
    return []


def _top_nodes(task: ir.Task) -> list:
    return [*task.imports, *task.fingers, *task.faces, *task.params, *task.primitives, *task.settings,
            *task.states, *task.transitions, *task.failures]


def _attach(task: ir.Task, comments: Sequence[Comment]) -> _Comments:
    out = _Comments()
    if not comments:
        return out
    # every node with a span that a comment can belong to, with its enclosing block
    nodes: list[tuple[ir.Span, object, object | None]] = []

    def walk(n, parent):
        if getattr(n, "span", None) is not None:
            nodes.append((n.span, n, parent))
        for c in _items_of(n):
            walk(c, n)

    for n in _top_nodes(task):
        walk(n, None)
    nodes.sort(key=lambda t: (t[0].line, t[0].col))
    header_line = task.span.line if task.span else 0

    def contains(block, line: int) -> bool:
        return block.span is not None and block.span.line < line < block.span.end_line

    for c in comments:
        if c.line < header_line:
            out.leading.setdefault(id(task), []).append(c)
            continue
        if not c.own_line:
            # trailing: the innermost node starting on that line, else one ending on it
            cand = [t for t in nodes if t[0].line == c.line] or [t for t in nodes if t[0].end_line == c.line]
            if cand:
                out.trailing[id(cand[-1][1] if cand[0][0].line != c.line else cand[0][1])] = c.text
                continue
            if c.line == header_line:
                out.trailing[id(task)] = c.text
                continue
        nxt = next((t for t in nodes if (t[0].line, t[0].col) > (c.line, c.col)), None)
        # the innermost block holding the comment
        blocks = [t[1] for t in nodes if _items_of(t[1]) or isinstance(t[1], (ir.State, ir.Transition, ir.Step, ir.Setting, ir.PrimitiveDecl))]
        inner = None
        for b in blocks:
            if contains(b, c.line) and (inner is None or b.span.line >= inner.span.line):
                inner = b
        if nxt is not None and (inner is None or contains(inner, nxt[0].line)):
            out.leading.setdefault(id(nxt[1]), []).append(c)
        elif inner is not None:
            out.closing.setdefault(id(inner), []).append(c.text)
        else:
            out.tail.append(c.text)
    return out


class _Printer:
    def __init__(self, cm: _Comments, blank_lines: frozenset[int]) -> None:
        self.cm = cm
        self.blank_lines = blank_lines
        self.lines: list[str] = []

    def emit(self, depth: int, text: str, node=None) -> None:
        pad = INDENT * depth
        if node is not None:
            first = self.cm.first_line(node)
            # keep one blank line where the source had one before this node
            if first is not None and (first - 1) in self.blank_lines and self.lines and not self.lines[-1].endswith("{"):
                self.blank()
            prev_line = None
            for c in self.cm.lead(node):
                if prev_line is not None and (c.line - 1) in self.blank_lines:
                    self.blank()
                self.lines.append(pad + c.text)
                prev_line = c.line
            if prev_line is not None and node.span is not None and (node.span.line - 1) in self.blank_lines:
                self.blank()
            text += self.cm.trail(node)
        self.lines.append(pad + text)

    def blank(self) -> None:
        if self.lines and self.lines[-1] != "":
            self.lines.append("")

    def block(self, depth: int, head: str, node, body) -> None:
        """`head {` ... `}` with body() printing the items at depth+1."""
        self.emit(depth, head + " {", node)
        body()
        for c in self.cm.closing.get(id(node), []):
            self.lines.append(INDENT * (depth + 1) + c)
        self.lines.append(INDENT * depth + "}")

    def assigns(self, depth: int, items: Iterable[ir.Assign]) -> None:
        for a in items:
            self.emit(depth, f"{a.name} = {expr(a.value)}", a)

    def step(self, depth: int, st: ir.Step) -> None:
        if st.name is None and len(st.motions) == 1 and not st.senses and not st.guards:
            self.emit(depth, motion(st.motions[0]), st.motions[0])
            return
        name = st.name or "_"

        def body():
            for m in st.motions:
                self.emit(depth + 1, motion(m), m)
            for s in st.senses:
                self.emit(depth + 1, sense(s), s)
            for g in st.guards:
                self.emit(depth + 1, guard(g), g)

        self.block(depth, f"step {name}{_desc(st.description)}", st, body)

    def state(self, s: ir.State) -> None:
        def body():
            if s.isolation is not None:
                lines = isolation(s.isolation)
                self.emit(1, lines[0], s.isolation)
                for extra in lines[1:]:
                    self.emit(1, extra)
            if s.use is not None:
                self.emit(1, f"use {s.use}")
            for st in s.settings:
                self.block(1, f"set {st.target}", st, lambda st=st: self.assigns(2, st.values))
            if s.spec:
                self.emit(1, "spec {")
                for row in s.spec:
                    self.emit(2, f"{row.finger}: " + ", ".join(axis_spec(a) for a in row.axes), row)
                self.emit(1, "}")
            for st in s.steps:
                self.step(1, st)
            for x in s.senses:
                self.emit(1, sense(x), x)
            for g in s.guards:
                self.emit(1, guard(g), g)

        self.block(0, f"state {s.name}{_desc(s.description)}", s, body)

    def transition(self, t: ir.Transition) -> None:
        head = f"transition {t.source} -> {t.target}{_desc(t.description)}"
        if t.bound is not None:
            head += f" at most {t.bound}"
        if t.when is None and not t.steps and not t.senses and not t.guards and id(t) not in self.cm.closing:
            self.emit(0, head, t)
            return

        def body():
            if t.when is not None:
                self.emit(1, f"when {cond(t.when)}")
            for st in t.steps:
                self.step(1, st)
            for x in t.senses:
                self.emit(1, sense(x), x)
            for g in t.guards:
                self.emit(1, guard(g), g)

        self.block(0, head, t, body)


def sense(s: ir.Sense) -> str:
    return f"sense {s.name} = {expr(s.value)}" + (" at start" if s.at == "start" else "")


def canonical_order(task: ir.Task) -> ir.Task:
    """The task with its transitions in the order `format_task` prints them: after the
    state they leave, keeping their order among themselves (the order exits are tried)."""
    from dataclasses import replace

    names = [s.name for s in task.states]
    rank: dict[str, int] = {}
    for i, n in enumerate(names):
        rank.setdefault(n, i)  # a state declared twice: its transitions follow the first
    ordered = sorted(task.transitions, key=lambda t: rank.get(t.source, len(names)))
    return replace(task, transitions=tuple(ordered)) if tuple(ordered) != task.transitions else task


def format_task(task: ir.Task, comments: Sequence[Comment] = (), blank_lines: Iterable[int] = ()) -> str:
    """The canonical text of a task (raises `Unprintable` for IR the language cannot write).

    `comments` and `blank_lines` (1-based numbers of empty source lines) come from the
    parse; single blank lines between statements of a section are kept.
    """
    cm = _attach(task, comments)
    p = _Printer(cm, frozenset(blank_lines))
    prev_line = None
    for c in cm.lead(task):
        if prev_line is not None and (c.line - 1) in p.blank_lines:
            p.blank()
        p.lines.append(c.text)
        prev_line = c.line
    if prev_line is not None and task.span is not None and (task.span.line - 1) in p.blank_lines:
        p.blank()
    if task.name:
        p.emit(0, f"task {task.name}{_desc(task.description)}" + cm.trail(task))
    if task.frame is not None:
        p.emit(0, f"frame {string(task.frame)}")
    if task.plane is not None:
        p.emit(0, f"plane {task.plane}")
    if task.scene is not None:
        p.emit(0, f"scene {task.scene}" if task.scene.isidentifier() else f"scene {string(task.scene)}")
    if task.initial is not None:
        p.emit(0, f"initial {task.initial}")

    def section(nodes, render) -> None:
        if nodes:
            p.blank()
            for n in nodes:
                render(n)

    section(task.imports, lambda n: p.emit(0, f"import {string(n.path)}", n))
    section(task.fingers, lambda n: p.emit(0, f"finger {n.name}{_desc(n.description)}", n))
    section(task.faces, lambda n: p.emit(0, f"face {n.id}{_desc(n.description)} normal {expr(n.normal)}", n))
    section(task.params, lambda n: p.emit(0, f"param {n.name} = {expr(n.value)}{_desc(n.description)}", n))
    for d in task.primitives:
        p.blank()
        p.block(0, f"primitive {d.name}{_desc(d.description)}", d, lambda d=d: p.assigns(1, d.props))
    for s in task.settings:
        p.blank()
        p.block(0, f"set {s.target}", s, lambda s=s: p.assigns(1, s.values))
    leaving: dict[str, list[ir.Transition]] = {}
    for t in task.transitions:
        leaving.setdefault(t.source, []).append(t)
    state_names = {s.name for s in task.states}
    for s in task.states:
        p.blank()
        p.state(s)
        for t in leaving.pop(s.name, []):  # a state declared twice: after the first
            p.blank()
            p.transition(t)
    for t in task.transitions:
        if t.source not in state_names:
            p.blank()
            p.transition(t)
    section(task.failures, lambda n: p.emit(0, f"failure {n.name}{_desc(n.description)}", n))
    if cm.tail:
        p.blank()
        p.lines.extend(cm.tail)
    while p.lines and p.lines[0] == "":
        p.lines.pop(0)
    return "\n".join(p.lines).rstrip("\n") + "\n"
