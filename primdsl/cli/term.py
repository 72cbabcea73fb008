"""The terminal side of run, sweep and tune: one progress bar and the tables, drawn with
rich (extra ``[term]``). Without rich, or when stderr is not a terminal, there is no bar;
without rich a table is plain lines, one a row."""
from __future__ import annotations

import io
import sys
from typing import Any, Sequence


def _rich() -> bool:
    try:
        import rich  # noqa: F401
    except ImportError:
        return False
    return True


def isatty(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def table(headers: Sequence[str], rows: Sequence[Sequence[str]], *, right: Sequence[int] = ()) -> str:
    """The rows under their headers, columns aligned (`right`: indexes of right-aligned
    columns); plain lines without rich."""
    if not _rich():
        return "\n".join("  " + "  ".join(str(c) for c in row).rstrip() for row in [headers, *rows])
    from rich.console import Console
    from rich.table import Table

    t = Table(box=None, show_edge=False, pad_edge=False, padding=(0, 1))
    for i, h in enumerate(headers):
        t.add_column(h, justify="right" if i in right else "left", no_wrap=True, overflow="fold")
    for row in rows:
        t.add_row(*(str(c) for c in row))
    buf = io.StringIO()
    Console(file=buf, width=240, color_system=None, force_terminal=False, legacy_windows=False).print(t)
    return "\n".join("  " + line.rstrip() for line in buf.getvalue().rstrip("\n").split("\n"))


class Bar:
    """A progress bar on stderr while trials run (done/total, failed, rate, time left);
    `say` prints a line above it. Nothing is drawn when `enabled` is false, stderr is not
    a terminal or rich is missing: then `say` is a plain print to stdout."""

    def __init__(self, total: int, label: str = "trials", *, enabled: bool = True) -> None:
        self.total, self.failed = total, 0
        self._p: Any = None
        self._task: Any = None
        if enabled and total > 0 and isatty(sys.stderr) and _rich():
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                                       TimeRemainingColumn)

            self._p = Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(),
                               TextColumn("failed {task.fields[failed]}"), TimeElapsedColumn(),
                               TextColumn("left"), TimeRemainingColumn(),
                               console=Console(file=sys.stderr), transient=True,
                               redirect_stdout=False, redirect_stderr=False)
            self._task = self._p.add_task(label, total=total, failed=0)

    @property
    def drawn(self) -> bool:
        return self._p is not None

    def __enter__(self) -> "Bar":
        if self._p is not None:
            self._p.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def advance(self, ok: bool, n: int = 1) -> None:
        self.failed += 0 if ok else n
        if self._p is not None:
            self._p.update(self._task, advance=n, failed=self.failed)

    def say(self, line: str) -> None:
        """A line of output: above the bar when stdout is the bar's terminal too."""
        if self._p is not None and isatty(sys.stdout):
            self._p.console.print(line, markup=False, highlight=False, soft_wrap=True)
        else:
            print(line, flush=True)

    def close(self) -> None:
        if self._p is not None:
            self._p.stop()
            self._p = None
