"""Parse a small task and run passes on it by hand, for the tests of tests/passes."""
from __future__ import annotations

from primdsl.diagnostics import Sink
from primdsl.passes.scope import build_scope
from primdsl.source import Source
from primdsl.syntax import parse

HEAD = 'task t\nfinger f1\nfinger f2\nface 1 normal (0, 0, 1)\nface 2 normal (0, 0, -1)\nface 3 normal (-1, 0, 0)\n'


def scoped(body: str):
    """(scope, sink) of HEAD + `body` after `scope.build_scope` alone."""
    result = parse(Source("t.prim", HEAD + body))
    assert result.ok, [d.message for d in result.diagnostics]
    sink = Sink()
    return build_scope(result.task, (), sink), sink


def codes(sink: Sink) -> list[tuple[str, int]]:
    """(code, line) of every diagnostic, in order of lines."""
    return sorted((d.code, d.span.line) for d in sink.items)
