"""The check passes, in order. Each reads the scope and adds diagnostics; none raises.

`check_task` builds the scope (`scope.build_scope`), then runs `notation`, `bodies`
(with the `exprs.Typer` of names and units) and `graph`; `graph` is skipped for action
states given on the command line (`primdsl check --state ...`), which have no transitions.
"""
from __future__ import annotations

from .. import ir
from ..diagnostics import Diagnostic, Sink, sort_key
from . import bodies, graph, notation
from .exprs import Typer
from .scope import Scope, build_scope

__all__ = ["check_task", "Scope", "build_scope"]


def check_task(task: ir.Task, libraries: tuple[ir.Task, ...] = (), *, whole_task: bool = True) -> tuple[Scope, list[Diagnostic]]:
    """Run every check on a task; returns its scope and the diagnostics, sorted.

    `whole_task=False` skips the state-graph checks (for states given on the command
    line, or a file whose syntax errors blanked some of its statements).
    """
    sink = Sink()
    scope = build_scope(task, libraries, sink)
    typer = Typer(scope, sink)
    notation.run(scope, sink)
    bodies.run(scope, sink, typer)
    if whole_task:
        graph.run(scope, sink)
    return scope, sorted(_dedupe(sink.items), key=sort_key)


def _dedupe(items: list[Diagnostic]) -> list[Diagnostic]:
    seen = set()
    out = []
    for d in items:
        key = (d.code, d.message, d.span)
        if key not in seen:
            seen.add(key)
            out.append(d)
    return out
