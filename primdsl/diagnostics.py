"""Diagnostics: what the compiler says about a file, gathered, never raised mid-pass.

A `Diagnostic` has a stable code (documented in docs/language.md and listed in `CODES`),
a severity, a message, a primary span, and optional notes pointing at related places.
`render` prints the form every primdsl tool uses (``file:line:col: error[CODE]: message``,
then the source line and a caret); `CheckError` carries diagnostics for callers that
prefer an exception.
"""
from __future__ import annotations

from dataclasses import field
from .records import record
from enum import Enum
from typing import Iterable, Mapping, Sequence

from .source import Source, Span


class Severity(str, Enum):
    """How bad it is. Only errors make a file fail `check` (exit code 1)."""

    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


@record(kw_only=False)
class Note:
    message: str
    span: Span | None = None


@record(kw_only=False)
class Diagnostic:
    code: str
    severity: Severity
    message: str
    span: Span | None
    notes: tuple[Note, ...] = ()
    help: str | None = None

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def to_dict(self) -> dict:
        d: dict = {
            "code": self.code,
            "severity": self.severity.value,
            "message": self.message,
            "file": self.span.file if self.span else None,
            "line": self.span.line if self.span else None,
            "col": self.span.col if self.span else None,
            "end_line": self.span.end_line if self.span else None,
            "end_col": self.span.end_col if self.span else None,
        }
        if self.notes:
            d["notes"] = [
                {"message": n.message, **({"file": n.span.file, "line": n.span.line, "col": n.span.col} if n.span else {})}
                for n in self.notes
            ]
        if self.help:
            d["help"] = self.help
        return d


def error(code: str, message: str, span: Span | None, *, notes: Sequence[Note] = (), help: str | None = None) -> Diagnostic:
    return Diagnostic(code, Severity.ERROR, message, span, tuple(notes), help)


def warning(code: str, message: str, span: Span | None, *, notes: Sequence[Note] = (), help: str | None = None) -> Diagnostic:
    return Diagnostic(code, Severity.WARNING, message, span, tuple(notes), help)


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """' did you mean 'X'?' for the closest candidate, or ''."""
    cands = list(dict.fromkeys(candidates))
    lowered = {c.lower(): c for c in cands}
    if name.lower() in lowered and lowered[name.lower()] != name:
        return f"; did you mean '{lowered[name.lower()]}'?"
    import difflib  # here: only a name that is not found pays for it

    close = difflib.get_close_matches(name, cands, n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


def sort_key(d: Diagnostic) -> tuple:
    s = d.span
    return (s.file, s.line, s.col, d.code) if s else ("", 0, 0, d.code)


#: columns of a source line shown under a diagnostic; a longer line is cut around the caret
SNIPPET_WIDTH = 120


def _snippet(span: Span, source: Source | None) -> list[str]:
    if source is None:
        return []
    text = source.line(span.line)
    if not text and span.line > len(source.line_starts()):
        return []
    width = len(str(span.line))
    start = max(span.col - 1, 0)
    if span.end_line == span.line and span.end_col > span.col:
        length = span.end_col - span.col
    else:
        length = max(1, len(text.rstrip()) - start) if span.end_line > span.line else 1
    length = max(1, min(length, max(1, len(text) - start)))
    if len(text) > SNIPPET_WIDTH:  # a very long line: the part around the caret
        lo = max(0, min(start - SNIPPET_WIDTH // 3, len(text) - SNIPPET_WIDTH))
        hi = min(len(text), lo + SNIPPET_WIDTH)
        head, tail = ("..." if lo else ""), ("..." if hi < len(text) else "")
        length = max(1, min(length, hi - start))
        text = head + text[lo:hi] + tail
        start += len(head) - lo
    # keep tabs so the caret lines up under the source
    pad = "".join("\t" if ch == "\t" else " " for ch in text[:start])
    return [f" {span.line:>{width}} | {text}", f" {'':>{width}} | {pad}{'^' * length}"]


def render(diag: Diagnostic, sources: Mapping[str, Source] | None = None) -> str:
    """One diagnostic as `file:line:col: severity[CODE]: message`, the line, a caret."""
    sources = sources or {}
    head = f"{diag.severity.value}[{diag.code}]: {diag.message}"
    lines = [f"{diag.span}: {head}" if diag.span else head]
    if diag.span:
        lines += _snippet(diag.span, sources.get(diag.span.file))
    for note in diag.notes:
        if note.span:
            lines.append(f"{note.span}: note: {note.message}")
            lines += _snippet(note.span, sources.get(note.span.file))
        else:
            lines.append(f"  note: {note.message}")
    if diag.help:
        lines.append(f"  help: {diag.help}")
    return "\n".join(lines)


def render_all(diags: Iterable[Diagnostic], sources: Mapping[str, Source] | None = None) -> str:
    return "\n".join(render(d, sources) for d in diags)


class CheckError(Exception):
    """Raised by `primdsl.load(..., strict=True)` and friends when a file has errors."""

    def __init__(self, diagnostics: Sequence[Diagnostic], sources: Mapping[str, Source] | None = None) -> None:
        self.diagnostics = list(diagnostics)
        self.sources = dict(sources or {})
        errors = [d for d in self.diagnostics if d.is_error]
        super().__init__(render_all(errors or self.diagnostics, self.sources))


@record(frozen=False, kw_only=False)
class Sink:
    """Collects diagnostics during a pass."""

    items: list[Diagnostic] = field(default_factory=list)

    def add(self, d: Diagnostic) -> None:
        self.items.append(d)

    def error(self, code: str, message: str, span: Span | None, **kw) -> None:
        self.items.append(error(code, message, span, **kw))

    def warning(self, code: str, message: str, span: Span | None, **kw) -> None:
        self.items.append(warning(code, message, span, **kw))
