"""The state graph: reachability, ways out, bounded loops.

Nodes are action states and failures; edges are transitions and guards (`when ... ->`,
`timeout ... ->`) that name a state or failure. After this pass: every state is
reachable from the initial state (G001, a warning), every state but the goal has a way
out (G002), and every cycle, among states or among the steps of one state, passes an
edge with a bound (`at most N`), so no loop runs forever (G003).
"""
from __future__ import annotations

from ..records import record

from .. import ir
from ..diagnostics import Note, Sink
from .order import components, is_cycle
from .scope import Scope


@record(kw_only=False)
class Edge:
    source: str
    target: str
    bounded: bool
    span: object
    kind: str  # "transition" | "guard"


def _guards(body: ir.State | ir.Transition):
    yield from body.guards
    for st in body.steps:
        yield from st.guards
        for m in st.motions:
            yield from m.guards


def state_edges(scope: Scope) -> list[Edge]:
    """Edges between states (and into failures) of the task."""
    edges: list[Edge] = []
    task = scope.task
    for t in task.transitions:
        edges.append(Edge(t.source, t.target, t.bound is not None, t.span, "transition"))
        for g in _guards(t):
            target = getattr(g, "target", None)
            if target and (target in scope.states or target in scope.failures):
                edges.append(Edge(t.source, target, getattr(g, "bound", None) is not None, g.span, "guard"))
    for s in task.states:
        steps = scope.steps_of(s)
        for g in _guards(s):
            target = getattr(g, "target", None)
            if target and target not in steps and (target in scope.states or target in scope.failures):
                edges.append(Edge(s.name, target, getattr(g, "bound", None) is not None, g.span, "guard"))
    return edges


def _report_unbounded(nodes: list[str], edges: list[Edge], sink: Sink, what: str) -> None:
    """G003 for each cycle of unbounded edges (linear in nodes and edges)."""
    order = {n: k for k, n in enumerate(nodes)}
    succ: dict[str, list[str]] = {}
    for e in edges:
        if not e.bounded and e.target in order:
            succ.setdefault(e.source, []).append(e.target)
    comps = [c for c in components(nodes, lambda n: succ.get(n, ())) if is_cycle(c, lambda n: succ.get(n, ()))]
    if not comps:
        return
    comp_of = {n: k for k, c in enumerate(comps) for n in c}
    inside: dict[int, list[Edge]] = {}
    for e in edges:
        k = comp_of.get(e.source)
        if not e.bounded and k is not None and comp_of.get(e.target) == k:
            inside.setdefault(k, []).append(e)
    for k, comp in enumerate(comps):
        comp = sorted(comp, key=order.__getitem__)
        here = inside[k]
        first = here[0]
        loop = " -> ".join(comp + [comp[0]])
        sink.error(
            "G003",
            f"unbounded loop through {what} {loop}: no edge of it has 'at most N'",
            first.span,  # type: ignore[arg-type]
            notes=[Note(f"{e.source} -> {e.target}", e.span) for e in here[1:4]],  # type: ignore[arg-type]
            help="bound one edge of the loop, e.g. '... -> regrasp at most 5' or 'transition a -> b at most 5'",
        )


def _step_edges(body: ir.State | ir.Transition, scope: Scope) -> tuple[list[str], list[Edge]]:
    steps = scope.steps_of(body)
    names = [st.name for st in body.steps if st.name]
    edges = []
    for k, st in enumerate(body.steps):
        if not st.name:
            continue
        guards = [*st.guards, *(g for m in st.motions for g in m.guards)]
        for g in guards:
            target = getattr(g, "target", None)
            if target in steps:
                edges.append(Edge(st.name, target, getattr(g, "bound", None) is not None, g.span, "guard"))
        nxt = body.steps[k + 1] if k + 1 < len(body.steps) else None
        if nxt is not None and nxt.name and not any(isinstance(g, ir.Then) for g in guards):
            edges.append(Edge(st.name, nxt.name, False, st.span, "next"))
    return names, edges


def run(scope: Scope, sink: Sink) -> None:
    task = scope.task
    if not task.states:
        if not task.name:
            return  # S001 already says the file is not a task
        sink.error("G004", "the task has no action states", task.span, help='add one: state A "what holds" { Grasp2(env) }')
        return
    edges = state_edges(scope)
    names = [s.name for s in task.states]
    initial = task.initial_state
    succ: dict[str, list[str]] = {}
    for e in edges:
        succ.setdefault(e.source, []).append(e.target)
    seen = {initial}
    todo = [initial]
    while todo:
        for w in succ.get(todo.pop(), ()):
            if w not in seen:
                seen.add(w)
                todo.append(w)
    out_edges: dict[str, list[Edge]] = {}
    for e in edges:
        out_edges.setdefault(e.source, []).append(e)
    out_transitions: dict[str, list[ir.Transition]] = {}
    for t in task.transitions:
        out_transitions.setdefault(t.source, []).append(t)
    for s in task.states:
        if s.name not in seen:
            sink.warning("G001", f"state '{s.name}' is never reached from the initial state '{initial}'", s.span,
                         help=f"add a transition into it: transition ... -> {s.name}")
        # an edge to an unknown name is reported as N004; it still counts as a way out here
        leaves = [e for e in out_edges.get(s.name, ()) if e.target != s.name and e.target not in scope.failures]
        leaves += [t for t in out_transitions.get(s.name, ()) if t.target not in scope.states]
        if not leaves and s.name != scope.goal:
            goal = f"the goal state '{scope.goal}'" if scope.goal else "a goal (every state has a transition out, so none is)"
            sink.error("G002", f"state '{s.name}' leads to no other state and is not {goal}", s.span,
                       help=f"add a transition out of it: transition {s.name} -> ...")
    _report_unbounded(names, edges, sink, "states")
    for body in (*task.states, *task.transitions):
        if len(body.steps) < 1:
            continue  # no steps, no loop among them
        nodes, step_edges = _step_edges(body, scope)
        if step_edges:
            _report_unbounded(nodes, step_edges, sink, "steps")
