"""Graphs as data: nodes and edges, nothing task-specific; the task's action-state graph
(`primdsl.analysis.state_graph`) and a program's state machine (`primdsl.lower.printer`)
are built as one, and `primdsl.graphs.text` and `primdsl.graphs.svg` draw any of them.

What holds: every edge joins two nodes of the graph; node ids are unique.
"""
from __future__ import annotations

from typing import Literal

from ..records import record

NodeKind = Literal["state", "failure", "start"]
EdgeKind = Literal["transition", "guard", "failure", "start"]
START = "__start__"
TIMEOUT = "timeout"  # the failure of a 'timeout' without a target


@record
class Node:
    id: str
    label: str
    detail: str = ""  # second line: the isolation form of a state
    kind: NodeKind = "state"
    goal: bool = False
    tooltip: str = ""  # the description, for people


@record
class Edge:
    source: str
    target: str
    label: str = ""
    kind: EdgeKind = "transition"
    bound: int | None = None  # 'at most N'


@record
class Graph:
    name: str
    title: str
    nodes: tuple[Node, ...]
    edges: tuple[Edge, ...]

    def node(self, node_id: str) -> Node:
        return next(n for n in self.nodes if n.id == node_id)


def merge_edges(edges: list[Edge]) -> list[Edge]:
    """Edges between the same two nodes of the same kind merged into one, labels joined by '; '."""
    merged: dict[tuple[str, str, str], Edge] = {}
    for e in edges:
        key = (e.source, e.target, e.kind)
        old = merged.get(key)
        if old is None:
            merged[key] = e
            continue
        label = old.label if e.label in old.label.split("; ") else "; ".join(x for x in (old.label, e.label) if x)
        bound = old.bound if e.bound is None else e.bound if old.bound is None else min(old.bound, e.bound)
        merged[key] = Edge(source=old.source, target=old.target, label=label, kind=old.kind, bound=bound)
    return list(merged.values())


def edge_text(e: Edge) -> str:
    """An edge's label with its bound, as the writers show it."""
    bound = f"at most {e.bound}" if e.bound is not None else ""
    return "\n".join(x for x in (e.label, bound) if x)


def failures_per_source(g: Graph) -> Graph:
    """The graph as drawn: every failure edge ends in a copy of its failure of its own, so
    that each state's failures sit under it and the timeouts of many states into one
    failure can be told apart (failures grouped per source). A copy's id is
    ``failure@source``; its label, the failure's name. A failure no edge enters is kept."""
    fails = {n.id: n for n in g.nodes if n.kind == "failure"}
    nodes = [n for n in g.nodes if n.kind != "failure"]
    edges = []
    entered = set()
    for e in g.edges:
        f = fails.get(e.target)
        if f is None or e.kind != "failure":
            edges.append(e)
            continue
        entered.add(f.id)
        cid = f"{f.id}@{e.source}"
        nodes.append(Node(id=cid, label=f.label, detail=f.detail, kind="failure", tooltip=f.tooltip))
        edges.append(Edge(source=e.source, target=cid, label=e.label, kind=e.kind, bound=e.bound))
    nodes += [n for n in g.nodes if n.kind == "failure" and n.id not in entered]
    # a failure some edge enters that is not a failure edge (a guard into it) keeps its node
    nodes += [fails[e.target] for e in edges if e.target in fails and fails[e.target] not in nodes]
    return Graph(name=g.name, title=g.title, nodes=tuple(nodes), edges=tuple(edges))
