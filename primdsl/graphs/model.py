"""Graphs as data: nodes and edges, nothing task-specific; the task's action-state graph
(`primdsl.analysis.state_graph`) and a program's state machine (`primdsl.lower.render`)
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
