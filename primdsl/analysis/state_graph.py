"""The task's action-state graph (the papers' Fig. 3) as a `primdsl.graphs.Graph`: states
with their isolation form, transitions with their subsidiary actions and conditions, guards
into failures, loop bounds. Edges between the same two nodes of the same kind are merged
(a state with two timeouts into one failure gets one edge).
"""
from __future__ import annotations

from .. import ir
from ..graphs.structure import START, TIMEOUT, Edge, Graph, Node, merge_edges

# ------------------------------------------------------------------ the task's action-state graph


def task_graph(doc) -> Graph:
    """The action-state graph of a checked document (Fig. 3), with failures and loop bounds."""
    from .table import checked
    from ..passes.choice import choose_alternative

    task, _, _ = checked(doc)
    states = {s.name for s in task.states}
    failures = {f.name for f in task.failures}
    goal = (doc.scope.goal if getattr(doc, "scope", None) is not None else None) or _goal(task)
    nodes = [Node(id=START, label="", kind="start")]
    for s in task.states:
        form = ""
        if s.isolation is not None:
            form = str(s.isolation.alternatives[choose_alternative(s)[0]])
        nodes.append(Node(id=s.name, label=s.name, detail=form, goal=s.name == goal, tooltip=s.description or ""))
    for f in task.failures:
        nodes.append(Node(id=f.name, label=f.name, kind="failure", tooltip=f.description or ""))
    edges: list[Edge] = []
    if task.initial_state in states:
        edges.append(Edge(source=START, target=task.initial_state, kind="start"))
    for t in task.transitions:
        if t.source in states and t.target in states:
            edges.append(Edge(source=t.source, target=t.target, label=_transition_label(t), bound=t.bound))
        for where, g in _guards(t):
            _guard_edge(edges, t.source, where or f"during {t.source} -> {t.target}", g, states, failures)
    for s in task.states:
        steps = {st.name for st in s.steps if st.name}
        for where, g in _guards(s):
            if getattr(g, "target", None) not in steps:
                _guard_edge(edges, s.name, where, g, states, failures)
    if any(e.target == TIMEOUT for e in edges) and TIMEOUT not in failures | states:
        nodes.append(Node(id=TIMEOUT, label=TIMEOUT, kind="failure", tooltip="a timeout with no target"))
    return Graph(name=task.name, title=task.description or task.name, nodes=tuple(nodes), edges=tuple(merge_edges(edges)))


def _goal(task: ir.Task) -> str | None:
    sources = {t.source for t in task.transitions}
    return next((s.name for s in reversed(task.states) if s.name not in sources), None)


def _guards(body: ir.State | ir.Transition):
    """(step name or '', guard) for every guard of a state or transition."""
    for g in body.guards:
        yield "", g
    for st in body.steps:
        for g in st.guards:
            yield st.name or "", g
        for m in st.motions:
            for g in m.guards:
                yield st.name or "", g


def _guard_edge(edges: list[Edge], source: str, where: str, g, states: set[str], failures: set[str]) -> None:
    target = getattr(g, "target", None)
    if g.kind == "timeout" and target is None:
        target = TIMEOUT
    if target not in states and target not in failures and target != TIMEOUT:
        return
    text = _guard_text(g)
    edges.append(Edge(source=source, target=target, label=f"{where}: {text}" if where else text,
                      kind="guard" if target in states else "failure", bound=getattr(g, "bound", None)))


def _guard_text(g) -> str:
    from ..formatter import Unprintable, cond, expr

    try:
        if g.kind == "when":
            return f"when {cond(g.cond)}"
        if g.kind == "timeout":
            return f"timeout {expr(g.duration, 4)}"
    except Unprintable:
        return g.kind
    return g.kind


def _transition_label(t: ir.Transition) -> str:
    from ..formatter import Unprintable, cond, motion

    parts = []
    if t.description:
        parts.append(t.description)
    elif t.steps:
        try:
            parts.append("; ".join(st.name or "; ".join(motion(m) for m in st.motions) for st in t.steps))
        except Unprintable:
            pass
    if t.when is not None:
        try:
            parts.append(f"when {cond(t.when)}")
        except Unprintable:
            parts.append("when ...")
    return "\n".join(parts)
