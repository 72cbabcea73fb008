"""Programs for people: Michelman's p/f tables and a state-machine listing.

`tables(program)` prints, for every program state, a table with a row per finger and a
column per axis, as in Michelman & Allen's Figs. 3 and 6: `p` (hold), `p(+15.7 mm)`
(a trajectory), `f(-6 N)`, `i(K 0.02 N/mm, F 0.5 N)`; a `*` marks an explicit spec
override. `listing(program)` prints states, setpoints, guards and exits.
"""
from __future__ import annotations

from .. import units as U
from . import program as P
from primdsl.names import AXES


def number(x: float, digits: int = 4) -> str:
    """`x` with `digits` significant digits, never `-0` (a negative value that rounds to
    zero is shown as 0)."""
    s = f"{x:.{digits}g}"
    return s[1:] if s.startswith("-") and float(s) == 0 else s


def _num(v: float, dim) -> str:
    x = U.from_si(v, dim)
    unit = U.unit_of(dim)
    s = number(x)
    return f"{s} {unit}" if unit else s


_RESULT_DIMS = {"length": U.LENGTH, "force": U.FORCE}


def value_dims(program: P.Program) -> dict[str, U.Dim]:
    """The dimension of every value a program senses (`sense x0 = position(f2).x`), from its
    expression; a primitive's result (`Search3.gap`) has the one the primitive library gives."""
    from ..primitives import LOWERINGS

    kinds = {a.action: a.kind for st in program.states for a in st.activities}
    known: dict[str, U.Dim] = {}

    def dim(e: P.PExpr) -> U.Dim:
        if e.kind == "sensed":
            return known.get(e.name, U.NONE)
        if e.kind == "result":
            low = LOWERINGS.get(kinds.get(e.action, ""))
            return _RESULT_DIMS.get(low.results.get(e.name, "") if low else "", U.NONE)
        if e.kind == "op" and e.op in ("+", "-", "neg", "abs", "min", "max"):
            return next((d for d in map(dim, e.args) if d != U.NONE), U.NONE)
        if e.kind == "op" and e.op in ("*", "/") and len(e.args) == 2:
            a, b = e.args
            if b.kind == "const":
                return dim(a)
            if a.kind == "const" and e.op == "*":
                return dim(b)
            return U.NONE
        return _dim_of(e)

    for _ in range(2):  # a sensed value may be made of one sensed later in the file
        for st in program.states:
            for s in st.senses:
                known[s.name] = dim(s.value)
    return known


def value(v: float, dim) -> str:
    """An SI value in the task's units with its unit (`-0.49 mm`), never `-0`."""
    return _num(v, dim)


def expr(e: P.PExpr | None, dim=U.NONE, signed: bool = False) -> str:
    if e is None:
        return ""
    k = e.kind
    if k == "const":
        s = _num(e.value, dim)
        return ("+" + s) if signed and e.value >= 0 else s
    if k == "sensed":
        return ("+" if signed else "") + e.name
    if k == "result":
        return ("+" if signed else "") + f"{e.action}.{e.name}"
    if k == "measure":
        args = ", ".join(e.args) + (f", {expr(e.threshold, U.FORCE)}" if e.threshold is not None else "")
        base = f"{e.func}({args})" if e.func != "elapsed" else "elapsed"
        return ("+" if signed else "") + (f"{base}.{e.component}" if e.component else base)
    if e.op == "neg":
        inner = expr(e.args[0], dim)
        return f"-{inner}" if " " not in inner or inner.endswith(U.unit_of(dim)) else f"-({inner})"
    if e.op in ("abs", "min", "max"):
        return f"{e.op}(" + ", ".join(expr(a, dim) for a in e.args) + ")"
    if e.op in ("sin", "cos"):
        return ("+" if signed else "") + f"{e.op}(" + expr(e.args[0]) + ")"
    a, b = e.args
    if e.op in ("*", "/"):
        # one factor carries the unit; show constants plainly
        sa = expr(a, U.NONE if a.kind == "const" else dim)
        sb = expr(b, U.NONE if b.kind == "const" else dim)
        sa, sb = (f"({x})" if y.kind == "op" and y.op in ("+", "-") else x for x, y in ((sa, a), (sb, b)))
        s = f"{sa}{e.op}{sb}"
    else:
        s = f"{expr(a, dim)} {e.op} {expr(b, dim)}"
    return ("+" if signed else "") + s


def cell(ax: P.AxisProgram) -> str:
    mark = "*" if ax.override else ""
    if ax.mode == "f":
        return f"f({expr(ax.force, U.FORCE, signed=True)}){mark}"
    if ax.mode == "i":
        parts = []
        if ax.stiffness:
            parts.append(f"K {_num(ax.stiffness, U.STIFFNESS)}")
        if ax.force is not None and not (ax.force.kind == "const" and ax.force.value == 0):
            parts.append(f"F {expr(ax.force, U.FORCE)}")
        if ax.target is not None:
            parts.append(("by " if ax.relative else "to ") + expr(ax.target, U.LENGTH, signed=ax.relative))
        return "i(" + ", ".join(parts) + ")" + mark
    if ax.note is not None:
        shown = "" if ax.shown is None else expr(ax.shown, U.LENGTH, signed=ax.relative) + "; "
        return f"p({'' if ax.relative else 'to '}{shown}{ax.note}){mark}"
    if ax.target is not None:
        return f"p({expr(ax.target, U.LENGTH, signed=ax.relative)}){mark}" if ax.relative else f"p(to {expr(ax.target, U.LENGTH)}){mark}"
    if ax.velocity is not None:
        return f"p(at {expr(ax.velocity, U.VELOCITY, signed=True)}){mark}"
    return "p" + mark


def table(state: P.PState) -> list[str]:
    rows = [[f, *(cell(state.fingers[f][a]) for a in AXES)] for f in state.fingers]
    if state.hand:
        rows.append(["hand", *(cell(state.hand[a]) if a in state.hand else "" for a in AXES)])
    head = ["", *AXES]
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(4)]
    widths = [max(w, 4) for w in widths]
    line = lambda r: "  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip()  # noqa: E731
    return [line(head), *(line(r) for r in rows)]


def _where(state: P.PState) -> str:
    return f"  ({state.span})" if state.span else ""


def tables(program: P.Program, *, only_action_states: bool = False) -> str:
    out = [f"task {program.task}: hybrid position/force specifications (rows fingers, columns axes)", ""]
    for st in program.states:
        if only_action_states and st.role != "state":
            continue
        title = f"{st.name}" + (f" - {st.description}" if st.description else "")
        out.append(title + _where(st))
        out += table(st)
        out.append("")
    out.append("p hold position, p(+d) move by d, p(to x) move to x, f(F) force, i(...) impedance; * spec override")
    return "\n".join(out)


def cond(c: P.PCond) -> str:
    k = c.kind
    if k == "true":
        return "always"
    if k == "arrived":
        return "arrived" + (f"({', '.join(c.fingers)})" if c.fingers else "")
    if k == "not":
        return f"not {cond(c.item)}"
    if k in ("all", "any"):
        return (" and " if k == "all" else " or ").join(cond(x) for x in c.items)
    hold = f" for {c.hold:g} s" if c.hold else ""
    if k == "compare":
        dim = _dim_of(c.left)
        return f"{expr(c.left, dim)} {c.op} {expr(c.right, dim)}{hold}"
    return f"{expr(c.expr)}{hold}"


def _dim_of(e: P.PExpr):
    if e.kind == "measure":
        if e.func in ("force", "force_on"):
            return U.FORCE
        if e.func in ("position", "distance", "width", "moved"):
            return U.LENGTH
        if e.func == "elapsed":
            return U.TIME
    if e.kind == "op" and e.args:
        return _dim_of(e.args[0])
    return U.NONE


def listing(program: P.Program) -> str:
    out = [f"program {program.task}: {len(program.states)} states, initial {program.initial}, goal {program.goal}", ""]
    for st in program.states:
        out.append(f"state {st.name} [{st.role}]" + _where(st) + (f"  alternative {st.alternative}" if st.alternative else ""))
        if st.description:
            out.append(f"  {st.description}")
        out += table(st)
        for a in st.activities:
            out.append(f"  activity {a.kind} {a.action} on {a.finger} ({a.axis})")
        for s in st.senses:
            out.append(f"  sense {s.name} = {expr(s.value)} at {s.at}")
        out.append(f"  done when {cond(st.done)}")
        for g in st.guards:
            bound = f" at most {g.bound} (else {g.on_exceed})" if g.bound is not None else ""
            out.append(f"  {g.kind} {cond(g.cond)} -> {g.target}{bound}")
        out.append(f"  timeout {st.timeout:g} s -> {st.timeout_target}" if st.timeout is not None else f"  timeout derived at entry -> {st.timeout_target}")
        out.append("")
    out.append("failures: " + ", ".join(f.name for f in program.failures))
    return "\n".join(out)


def program_graph(program: P.Program):
    """The program's state machine (Michelman & Allen's Fig. 5) as a `primdsl.graphs.Graph`:
    program states (with their role), failures, and every guard as an edge."""
    from ..graphs.structure import START, Edge, Graph, Node

    failures = {f.name for f in program.failures}
    used: set[str] = set()
    edges: dict[tuple[str, str, str], Edge] = {}

    def add(a: str, b: str, label: str, kind: str, bound: int | None = None) -> None:
        key = (a, b, kind)
        if key in edges:
            old = edges[key]
            edges[key] = Edge(source=a, target=b, label="; ".join(x for x in (old.label, label) if x), kind=kind, bound=old.bound or bound)
        else:
            edges[key] = Edge(source=a, target=b, label=label, kind=kind, bound=bound)
        used.add(b)

    add(START, program.initial, "", "start")
    for st in program.states:
        for g in st.guards:
            label = "" if g.cond.kind == "true" else cond(g.cond)
            kind = "failure" if g.target in failures else ("guard" if g.kind == "watch" else "transition")
            add(st.name, g.target, label, kind, g.bound)
            if g.on_exceed:
                add(st.name, g.on_exceed, f"more than {g.bound} times", "failure")
        if st.timeout_target in failures or st.timeout_target in program.names:
            add(st.name, st.timeout_target, f"timeout {st.timeout:g} s" if st.timeout is not None else "timeout", "failure")
    nodes = [Node(id=START, label="", kind="start")]
    for st in program.states:
        nodes.append(Node(id=st.name, label=st.name, detail=st.role if st.role != "state" else "", tooltip=st.description or ""))
    nodes.append(Node(id=program.goal, label=program.goal, goal=True))
    for f in program.failures:
        if f.name in used:
            nodes.append(Node(id=f.name, label=f.name, kind="failure", tooltip=f.description or ""))
    known = {n.id for n in nodes}
    return Graph(name=program.task, title=f"{program.task}: program state machine", nodes=tuple(nodes),
                 edges=tuple(e for e in edges.values() if e.source in known and e.target in known))
