"""Story files: TOML that says what the fingertips feel in a dry run (docs/stories.md).

`load_story` reads one and checks it the way hand profiles are checked: every key and
value for its type, shape and range, numbers finite, state and finger names against
the program. Guarantees: it returns a `Story` or raises `StoryError` holding every
problem of the file as a located diagnostic (`file:line:col: error[CODE]: ...`); a path
that is not a regular file, or is over `MAX_STORY_BYTES`, is refused without being read;
never another exception for a bad file.
"""
from __future__ import annotations

import math
import os
import re
import stat
import tomllib
from pathlib import Path

from ..lower import program as P
from ..names import AXIS_INDEX
from .scripted import Reading, SearchProfile, Story


class StoryError(ValueError):
    """A story file that cannot be used: every problem as a located diagnostic.

    `str()` is the rendered diagnostics (`file:line:col: error[CODE]: message`, the line,
    a caret); `diagnostics` and `sources` are there to render them otherwise."""

    def __init__(self, diagnostics: list, sources: dict | None = None) -> None:
        from ..diagnostics import render_all

        self.diagnostics = list(diagnostics)
        self.sources = dict(sources or {})
        super().__init__(render_all(self.diagnostics, self.sources))


#: the keys of a story file, of its [[reading]] and of its [[search]] tables
STORY_KEYS = ("name", "description", "reading", "search")
READING_KEYS = ("state", "finger", "force", "after", "visits")
SEARCH_KEYS = ("state", "finger", "axis", "stroke_axis", "sign", "gaps_mm", "top_mm")
MAX_FORCE = 1e6  # N: the largest force component a story may give
MAX_STROKE_MM = 10_000.0  # mm: the largest |gap| or |top| of a search profile (10 m)
MAX_GAPS = 1000  # gaps of one search profile (each costs a term every period)
MAX_STORY_BYTES = 1_000_000  # a story is a few readings: a larger file is refused unread


def load_story(path: str | Path, base: Story | None = None, program: P.Program | None = None) -> Story:
    """A story from TOML, over `base` (e.g. the default story). Raises `StoryError` with
    every problem located (`file:line:col`): unreadable (F001) or not UTF-8 (F002), not
    TOML or nested too deeply (F090), an unknown key or a value of the wrong type, shape
    or choice (V090), a number that is inf or nan (V091), a negative or zero one where it
    must be positive (V092), one past its limit (V093), and with `program` a state (N004)
    or finger (N002) the program does not have."""
    from ..diagnostics import error
    from ..source import Source, Span

    p = Path(path)
    name = str(path)
    try:  # opened non-blocking and looked at before reading: a FIFO or a device never stalls the load
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError:
        raise StoryError([error("F001", f"{name}: no such file", None)]) from None
    except IsADirectoryError:
        raise StoryError([error("F001", f"{name}: is a directory", None)]) from None
    except OSError as exc:
        raise StoryError([error("F001", f"{name}: {exc.strerror or exc}", None)]) from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise StoryError([error("F001", f"{name}: is a directory", None)])
        if not stat.S_ISREG(info.st_mode):
            raise StoryError([error("F001", f"{name}: not a regular file", None)])
        if info.st_size > MAX_STORY_BYTES:
            raise StoryError([error("F001", f"{name}: {info.st_size:,} bytes; a story file may have {MAX_STORY_BYTES:,}", None)])
        with os.fdopen(os.dup(fd), "rb") as fh:
            raw = fh.read(MAX_STORY_BYTES + 1)
    except OSError as exc:
        raise StoryError([error("F001", f"{name}: {exc.strerror or exc}", None)]) from None
    finally:
        os.close(fd)
    if len(raw) > MAX_STORY_BYTES:  # it grew while being read
        raise StoryError([error("F001", f"{name}: over {MAX_STORY_BYTES:,} bytes, the most a story file may have", None)])

    def span_at(line: int, col: int, length: int = 1) -> Span:
        return Span(name, line, col, line, col + max(length, 1))

    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:  # located at the first bad byte, shown as the replacement character
        head = raw[: exc.start]
        line = head.count(b"\n") + 1
        col = len(head[head.rfind(b"\n") + 1:].decode("utf-8", errors="replace")) + 1
        shown = Source(name, raw.decode("utf-8", errors="replace").translate(_CONTROLS))
        raise StoryError([error("F002", f"not UTF-8 text ({exc.reason} at byte {exc.start})", span_at(line, col),
                                help="save the story as UTF-8")], {name: shown}) from None
    src = Source(name, text)
    sources = {name: src}

    from ..hands.load import MAX_TOML_DEPTH, key_lines, line_of, toml_nesting

    deep = toml_nesting(text)
    if deep is not None:
        raise StoryError([error("F090", f"the story is nested more than {MAX_TOML_DEPTH} levels deep", span_at(*deep))], sources)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        line, col = getattr(exc, "lineno", None), getattr(exc, "colno", None)
        message = str(exc)
        if line is None:
            m = re.search(r"\(at line (\d+), column (\d+)\)", message)
            line, col = (int(m[1]), int(m[2])) if m else (max(text.count("\n"), 1), 1)
        message = message.split(" (at ")[0]
        raise StoryError([error("F090", f"not TOML: {message}", span_at(line, col))], sources) from None
    except RecursionError:  # pragma: no cover - toml_nesting refuses such a file first
        raise StoryError([error("F090", "the story is nested too deeply", span_at(1, 1))], sources) from None
    lines = key_lines(text)
    checker = _StoryChecker(src, lines, line_of, program)
    story = checker.story(data, p.stem)
    if checker.diagnostics:
        from ..diagnostics import sort_key

        raise StoryError(sorted(checker.diagnostics, key=sort_key), sources)
    return base.merged(story) if base is not None else story


class _StoryChecker:
    """Checks the values of a parsed story, gathering every problem with its place."""

    def __init__(self, src, lines, line_of, program: P.Program | None) -> None:
        self.src, self.lines, self.line_of = src, lines, line_of
        self.program = program
        self.diagnostics: list = []

    # -- places
    def span(self, path: tuple):
        from ..source import Span

        line = self.line_of(self.lines, path)
        text = self.src.line(line)
        key = path[-1] if path and isinstance(path[-1], str) else None
        col = len(text) - len(text.lstrip()) + 1
        if key is not None:
            i = text.find(key)
            eq = text.find("=", i) if i >= 0 else -1
            if eq >= 0:  # the value, after 'key ='
                col = eq + 2 + (len(text[eq + 1:]) - len(text[eq + 1:].lstrip()))
        end = len(text.rstrip()) + 1
        return Span(self.src.path, line, col, line, max(end, col + 1))

    def error(self, code: str, path: tuple, message: str, help: str | None = None) -> None:
        from ..diagnostics import error

        where = _where(path)
        self.diagnostics.append(error(code, f"{where}: {message}" if where else message, self.span(path), help=help))

    # -- values
    def string(self, value, path: tuple, default: str | None = None) -> str | None:
        if value is None:
            return default
        if not isinstance(value, str):
            self.error("V090", path, f"a string expected, got {_shown(value)}")
            return None
        return value

    def number(self, value, path: tuple, *, default: float | None = None, minimum: float | None = None,
               above: float | None = None, limit: float | None = None, unit: str = "") -> float | None:
        if value is None:
            return default
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.error("V090", path, f"a number expected, got {_shown(value)}")
            return None
        x = float(value)
        if not math.isfinite(x):
            self.error("V091", path, f"a finite number expected, got {_shown(value)}")
            return None
        if minimum is not None and x < minimum:
            self.error("V092", path, f"must not be negative, got {_shown(value)}{unit}")
            return None
        if above is not None and x <= above:
            self.error("V092", path, f"must be positive, got {_shown(value)}{unit}")
            return None
        if limit is not None and abs(x) > limit:
            self.error("V093", path, f"{_shown(value)}{unit} is past the limit of {limit:g}{unit}")
            return None
        return x

    def table_keys(self, table: dict, keys: tuple, path: tuple, required: tuple = ()) -> bool:
        from ..diagnostics import did_you_mean

        ok = True
        for k in table:
            if k not in keys:
                hint = did_you_mean(str(k), keys)
                self.error("V090", path + (k,), f"unknown key '{k}'" + (hint or f" (keys: {', '.join(keys)})"))
                ok = False
        for k in required:
            if k not in table:
                self.error("V090", path, f"missing key '{k}'")
                ok = False
        return ok

    def name_of(self, value, path: tuple, kind: str) -> str | None:
        from ..diagnostics import did_you_mean

        got = self.string(value, path)
        if got is None or self.program is None:
            return got
        if kind == "state":
            known = [s.name for s in self.program.states]
            if got not in self.program.names:
                failures = {f.name for f in self.program.failures}
                why = " (a failure: nothing is sensed there)" if got in failures else ""
                self.error("N004", path, f"the program has no state '{got}'{why}{did_you_mean(got, known)}",
                             help=f"states: {', '.join(known[:12])}{', ...' if len(known) > 12 else ''}")
                return None
        else:
            known = list(self.program.fingers)
            if got not in known:
                self.error("N002", path, f"the program has no finger '{got}'{did_you_mean(got, known)}",
                             help=f"fingers: {', '.join(known)}")
                return None
        return got

    def tables(self, data: dict, key: str) -> list[tuple[tuple, dict]]:
        items = data.get(key, [])
        if not isinstance(items, list) or not all(isinstance(x, dict) for x in items):
            self.error("V090", (key,), f"[[{key}]] tables expected, got {_shown(items)}")
            return []
        return [((key, i), x) for i, x in enumerate(items)]

    # -- the story
    def story(self, data: dict, stem: str) -> Story:
        self.table_keys(data, STORY_KEYS, ())
        name = self.string(data.get("name"), ("name",), stem) or stem
        description = self.string(data.get("description"), ("description",), "") or ""
        readings = [r for r in (self.reading(path, t) for path, t in self.tables(data, "reading")) if r is not None]
        searches = [s for s in (self.search(path, t) for path, t in self.tables(data, "search")) if s is not None]
        return Story(name=name, description=description, readings=readings, searches=searches)

    def reading(self, path: tuple, t: dict) -> Reading | None:
        ok = self.table_keys(t, READING_KEYS, path, required=("state", "finger", "force"))
        state = self.name_of(t.get("state"), path + ("state",), "state") if "state" in t else None
        finger = self.name_of(t.get("finger"), path + ("finger",), "finger") if "finger" in t else None
        force = self.force(t["force"], path + ("force",)) if "force" in t else None
        after = self.number(t.get("after"), path + ("after",), default=0.0, minimum=0.0, unit=" s")
        visits = self.visits(t.get("visits", []), path + ("visits",))
        if not ok or None in (state, finger, force, after, visits):
            return None
        return Reading(state=state, finger=finger, force=force, after=after, visits=visits)  # type: ignore[arg-type]

    def force(self, value, path: tuple) -> tuple[float, float, float] | None:
        if not isinstance(value, list) or len(value) != 3:
            self.error("V090", path, f"three numbers (x, y, z) in N expected, got {_shown(value)}",
                         help="e.g. force = [0.0, 0.0, 1.5]")
            return None
        items = [self.number(x, path, limit=MAX_FORCE, unit=" N") for x in value]
        return None if None in items else (items[0], items[1], items[2])  # type: ignore[return-value]

    def visits(self, value, path: tuple) -> tuple[int, ...] | None:
        if not isinstance(value, list):
            self.error("V090", path, f"a list of visit numbers (1 = the first) expected, got {_shown(value)}")
            return None
        out = []
        for v in value:
            if isinstance(v, bool) or not isinstance(v, int):
                self.error("V090", path, f"visits are whole numbers (1 = the first visit), got {_shown(v)}")
                return None
            if v < 1:
                self.error("V092", path, f"visits count from 1 (the first visit), got {v}")
                return None
            out.append(v)
        return tuple(out)

    def axis(self, value, path: tuple, default: str) -> str | None:
        got = self.string(value, path, default)
        if got is not None and got not in AXIS_INDEX:
            self.error("V090", path, f"an axis is x, y or z, not {_shown(got)}")
            return None
        return got

    def search(self, path: tuple, t: dict) -> SearchProfile | None:
        ok = self.table_keys(t, SEARCH_KEYS, path, required=("state", "finger"))
        state = self.name_of(t.get("state"), path + ("state",), "state") if "state" in t else None
        finger = self.name_of(t.get("finger"), path + ("finger",), "finger") if "finger" in t else None
        axis = self.axis(t.get("axis"), path + ("axis",), "x")
        stroke = self.axis(t.get("stroke_axis"), path + ("stroke_axis",), "z")
        if axis is not None and axis == stroke:
            self.error("V090", path + ("stroke_axis",), f"the stroke runs along the face, not along the pushing axis {axis}")
            ok = False
        sign = self.number(t.get("sign"), path + ("sign",), default=1.0)
        if sign is not None and sign not in (1.0, -1.0):
            self.error("V090", path + ("sign",), f"the sign is 1 or -1, not {_shown(t.get('sign'))}")
            sign = None
        gaps_raw = t.get("gaps_mm", [])
        gaps: list[float | None] | None = None
        if not isinstance(gaps_raw, list):
            self.error("V090", path + ("gaps_mm",), f"a list of stroke positions in mm expected, got {_shown(gaps_raw)}")
        elif len(gaps_raw) > MAX_GAPS:
            self.error("V093", path + ("gaps_mm",), f"{len(gaps_raw)} gaps; a search profile may have {MAX_GAPS}")
        else:
            gaps = [self.number(g, path + ("gaps_mm",), limit=MAX_STROKE_MM, unit=" mm") for g in gaps_raw]
        top = self.number(t.get("top_mm"), path + ("top_mm",), limit=MAX_STROKE_MM, unit=" mm")
        if not ok or None in (state, finger, axis, stroke, sign) or gaps is None or None in gaps \
                or ("top_mm" in t and top is None):
            return None
        return SearchProfile(state=state, finger=finger, axis=axis, stroke_axis=stroke, sign=sign,  # type: ignore[arg-type]
                             gaps=tuple(g / 1000 for g in gaps), top=top / 1000 if top is not None else None)  # type: ignore[operator]


_CONTROLS = {c: "\ufffd" for c in [*range(0x20), 0x7F] if chr(c) not in "\t\n"}  # not sent to a terminal


def _where(path: tuple) -> str:
    """("reading", 1, "force") -> "reading[1].force" (tables counted from 0, as in the file order)."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _shown(value) -> str:
    """A value as TOML would write it, cut short."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, str):
        text = '"' + value.replace('"', '\\"') + '"'
    elif isinstance(value, dict):
        text = "a table"
    else:
        try:
            text = repr(value)
        except RecursionError:  # pragma: no cover - the nesting limit comes first
            text = "a deeply nested value"
    return text if len(text) <= 40 else text[:37] + "..."
