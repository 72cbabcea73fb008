"""Source text and positions.

`Source` holds one file's text; `Span` is a range in it (1-based lines and columns, the
end exclusive). Spans name their file so that nodes imported from a library file point
at that file. A `Span` is part of every IR node and compares equal to nothing: two IRs
that differ only in positions are equal.
"""
from __future__ import annotations

from bisect import bisect_right
from dataclasses import field
from .records import record


@record(kw_only=False)
class Span:
    file: str
    line: int
    col: int
    end_line: int
    end_col: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


def _span_init(self: Span, file: str, line: int, col: int, end_line: int, end_col: int) -> None:
    # the parser makes one a node (some 100,000 for a large file): the record's general
    # __init__ costs several times this; the fields are the same (frozen: set past __setattr__)
    self.__dict__.update(file=file, line=line, col=col, end_line=end_line, end_col=end_col)


Span.__init__ = _span_init  # type: ignore[method-assign]


@record(kw_only=False)
class Source:
    """One file's text. `path` is what diagnostics print (as the user named it)."""

    path: str
    text: str
    _line_starts: list[int] = field(default_factory=list, repr=False, compare=False)

    def line_starts(self) -> list[int]:
        if not self._line_starts:
            starts = [0]
            text = self.text
            i = text.find("\n")
            while i >= 0:
                starts.append(i + 1)
                i = text.find("\n", i + 1)
            self._line_starts.extend(starts)
        return self._line_starts

    def line(self, n: int) -> str:
        """The text of line `n` (1-based) without its newline; '' past the end."""
        starts = self.line_starts()
        if n < 1 or n > len(starts):
            return ""
        end = self.text.find("\n", starts[n - 1])
        return self.text[starts[n - 1] : end if end >= 0 else len(self.text)].rstrip("\r")

    def position(self, offset: int) -> tuple[int, int]:
        """(line, col) of a character offset."""
        starts = self.line_starts()
        n = bisect_right(starts, offset)
        return n, offset - starts[n - 1] + 1

    def span(self, start: int, end: int) -> Span:
        line, col = self.position(start)
        end_line, end_col = self.position(max(start, end))
        return Span(self.path, line, col, end_line, end_col)

    def end_span(self) -> Span:
        line, col = self.position(len(self.text))
        return Span(self.path, line, col, line, col)
