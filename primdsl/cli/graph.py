"""`primdsl graph FILE [--program] [--format dot|mermaid|svg]`: the action-state graph of a
task (the papers' Fig. 3) or the state machine of its program (Michelman's Fig. 5)."""
from __future__ import annotations

from typing import Callable

from .common import emit, load_task

FORMATS = ("dot", "mermaid", "svg")


def configure(g) -> None:
    g.add_argument("file", metavar="FILE")
    g.add_argument("--format", choices=FORMATS, default="dot")
    g.add_argument("--program", action="store_true", help="the compiled program's state machine (Michelman's Fig. 5) "
                   "instead of the task's action states (Fig. 3)")
    g.add_argument("-o", "--output", metavar="PATH", help="write the graph here instead of to stdout")
    g.set_defaults(func=run)


def _task_graph(doc):
    from primdsl.analysis.state_graph import task_graph

    return task_graph(doc)


def _program_graph(doc):
    from primdsl import api
    from primdsl.lower.printer import program_graph

    program, _ = api.lower_document(doc)
    return program_graph(program)


#: where a graph comes from: name -> function of a checked document returning a `Graph`
GRAPH_SOURCES: dict[str, Callable] = {"task": _task_graph, "program": _program_graph}


def render_graph(graph, fmt: str) -> str:
    from primdsl.graphs.text import to_dot, to_mermaid

    if fmt == "svg":
        from primdsl.graphs.svg import to_svg

        return to_svg(graph)
    return to_dot(graph) if fmt == "dot" else to_mermaid(graph)


def run(args, source: str | None = None) -> int:
    doc, status = load_task(args)
    if doc is None:
        return status
    source = source or ("program" if getattr(args, "program", False) else "task")
    return emit(render_graph(GRAPH_SOURCES[source](doc), args.format), args.output)
