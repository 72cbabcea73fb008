"""The embedding API behind the CLI: load, check, format, lower, report.

Everything here is re-exported from `primdsl` by name. Functions return results with
diagnostics instead of raising for a user's mistake; `Document.raise_for_errors()` and
`CheckError` are there for code that prefers exceptions.
"""
from __future__ import annotations

import os
from dataclasses import field
from .records import record
from pathlib import Path
from typing import Iterable, Mapping, Sequence

from . import ir
from .diagnostics import Diagnostic, error, render_all
from .loader import Document, load_file, load_text
from .source import Source

__all__ = [
    "load", "loads", "check", "document", "check_states", "format_task_text", "format_file", "FormatResult",
    "schema", "render",
]


def load(path: str | os.PathLike, *, overrides: Sequence[str] = ()) -> Document:
    """Parse, import and check a task file; the program is lowered once and kept in the
    document (`compile` returns it), so its own checks are among the diagnostics.
    `overrides`: ``NAME=VALUE`` values of its parameters (``--set``), parsed and
    unit-checked like the file."""
    return _lowered(load_file(path, overrides=overrides))


def loads(text: str, path: str = "<string>", *, overrides: Sequence[str] = ()) -> Document:
    """Parse, import and check a task given as text (and lower it once, as `load`)."""
    return _lowered(load_text(text, path, overrides=overrides))


def _lowered(doc: Document) -> Document:
    """Lower a document whose checks passed, once: the program goes into `doc.program`,
    the lowering's diagnostics (claims that conflict, the fixed surface, ...) into
    `doc.diagnostics`."""
    if doc.lowered or doc.task is None or doc.scope is None or any(d.is_error for d in doc.diagnostics):
        return doc
    from .diagnostics import sort_key
    from .lower import lower_task

    program, found = lower_task(doc.scope)
    if program is not None:
        from .runtime.activities import check_activities

        unknown = check_activities(program)  # K009: an activity no run-time activity runs
        if unknown:
            program, found = None, [*found, *unknown]
    doc.program = program
    doc.lowered = True
    if doc.program is not None:  # the declared task plane is a claim on the program (H010)
        from .analysis.needs import plane_claims

        found = list(found) + plane_claims(doc.program)
    doc.diagnostics.extend(found)
    doc.diagnostics.sort(key=sort_key)
    return doc


def check(task: ir.Task) -> list[Diagnostic]:
    """Check a task built in Python (or parsed): its diagnostics, as for a file."""
    return document(task).diagnostics


def document(task: ir.Task, path: str = "<python>") -> Document:
    """A checked `Document` for a task built in Python (for the analysis and lowering)."""
    from .loader import load_ir

    return _lowered(load_ir(task, path))


def render(diags: Iterable[Diagnostic], sources: Mapping[str, Source] | None = None) -> str:
    return render_all(diags, sources)


def check_states(states: Sequence[str]) -> Document:
    """Check action states given as 'NAME: EXPRESSION' with no file.

    The actors and faces they use are taken as declared; the built-in primitives are known.
    """
    from .syntax import parse_state_arg

    sources: dict[str, Source] = {}
    diags: list[Diagnostic] = []
    parsed: list[ir.State] = []
    for i, text in enumerate(states, 1):
        src = Source(f"<state {i}>", text)
        sources[src.path] = src
        state, found = parse_state_arg(src)
        diags.extend(found)
        if state is not None:
            parsed.append(state)
    fingers: dict[str, None] = {}
    faces: dict[str, None] = {}
    for s in parsed:
        for alt in s.isolation.alternatives if s.isolation else ():
            for a in alt.actions:
                for actor in a.actors:
                    if actor not in ("env", "hand"):
                        fingers.setdefault(actor)
                for f in a.faces:
                    faces.setdefault(f)
    task = ir.Task(
        name="command_line",
        fingers=tuple(ir.Finger(name=f) for f in fingers),
        faces=tuple(ir.Face(id=f, normal=ir.Vector(items=(ir.Number(value=0.0), ir.Number(value=0.0), ir.Number(value=1.0)))) for f in faces),
        states=tuple(parsed),
    )
    doc = Document(path="<command line>", task=task, sources=sources)
    doc.diagnostics.extend(diags)
    if parsed:
        from .passes import check_task

        doc.scope, found = check_task(task, (), whole_task=False)
        doc.diagnostics.extend(found)
    return doc


# ------------------------------------------------------------------ formatting


def format_task_text(task: ir.Task, comments=(), blank_lines=()) -> str:
    """The canonical `.prim` text of a task."""
    from .formatter import format_task

    return format_task(task, comments, blank_lines)


@record(frozen=False, kw_only=False)
class FormatResult:
    path: str
    changed: bool = False
    refused: str | None = None  # why the file was left as it is
    diagnostics: list[Diagnostic] = field(default_factory=list)
    sources: dict[str, Source] = field(default_factory=dict)

    def render(self) -> str:
        return render_all(self.diagnostics, self.sources)


def format_file(path: str | os.PathLike, *, check_only: bool = False) -> FormatResult:
    """Rewrite a file in the canonical layout; never damages it (see docs/language.md, "fmt").

    A file that does not parse is left byte for byte as it is (`refused` says why), and
    so is one whose formatted text would not parse back to the same IR. A path that is
    not a regular file (a FIFO, a device, a directory) is refused without being read; a
    symlink's target is formatted and the link kept. The new text replaces the file
    atomically (a temporary file renamed over it, with the file's mode and owner); a
    file with other hard links is rewritten in place so that they all see it. A file
    that changed between reading and writing, or that cannot be written (nor a
    temporary file beside it), is refused and left as it is.
    """
    from .formatter import Unprintable, canonical_order, format_task

    p = str(path)
    res = FormatResult(p)
    try:
        fd, before = _open_regular(p)
    except _Refused as exc:
        res.refused = str(exc)
        return res
    try:
        doc = load_file(path, check=False)
        res.sources = doc.sources
        if not doc.parsed or doc.task is None:
            res.diagnostics = [d for d in doc.diagnostics if d.is_error]
            res.refused = "it does not parse" if doc.sources else (doc.diagnostics[0].message if doc.diagnostics else "unreadable")
            if not doc.sources:
                res.diagnostics = []
            return res
        raw = _read_all(fd)
        after = os.fstat(fd)
    finally:
        os.close(fd)
    original = doc.sources[p].text
    if (after.st_size, after.st_mtime_ns) != (before.st_size, before.st_mtime_ns) or len(raw) != before.st_size:
        res.refused = "it changed while it was being read (is another program writing it?); run fmt again"
        return res
    try:
        text = format_task(doc.task, doc.comments, doc.blank_lines)
    except Unprintable as exc:
        res.refused = f"cannot print it: {exc}"
        return res
    again = load_text(text, p, check=False)
    if again.task != canonical_order(doc.task) or not again.parsed:
        res.refused = "internal error: the formatted text would not read back the same (please report it)"
        return res
    if text == original:
        return res
    res.changed = True
    if not check_only:
        try:
            _write_back(Path(p), text, raw, before)
        except _Refused as exc:
            res.changed = False
            res.refused = str(exc)
    return res


class _Refused(Exception):
    """Why fmt leaves a path as it is (one line, for `FormatResult.refused`)."""


_KINDS = (("S_ISDIR", "a directory"), ("S_ISFIFO", "a FIFO"), ("S_ISCHR", "a character device"),
          ("S_ISBLK", "a block device"), ("S_ISSOCK", "a socket"))


def _open_regular(p: str):
    """An open descriptor of the regular file at `p` (a symlink followed) and its stat.

    Opened non-blocking, so a FIFO never stalls fmt; anything but a regular file is refused."""
    import stat

    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError:
        raise _Refused(f"{p}: no such file") from None
    except IsADirectoryError:
        raise _Refused(f"{p}: is a directory") from None
    except OSError as exc:
        raise _Refused(f"{p}: {exc.strerror or exc}") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        kind = next((words for test, words in _KINDS if getattr(stat, test)(st.st_mode)), "not a regular file")
        raise _Refused(f"{p}: is {kind}, not a regular file")
    return fd, st


def _read_all(fd: int) -> bytes:
    chunks = []
    while True:
        chunk = os.read(fd, 1 << 20)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)


def _write_back(path: Path, text: str, before: bytes, st0) -> None:
    """Replace the file's text with `text`, if it still holds `before`; else `_Refused`."""
    import stat

    real = Path(os.path.realpath(path))  # a symlink's target: the link itself stays
    try:
        st = os.stat(real)
        with open(real, "rb") as fh:
            now = fh.read()
    except OSError as exc:
        raise _Refused(f"cannot read it again: {exc.strerror or exc}") from None
    if (st.st_dev, st.st_ino) != (st0.st_dev, st0.st_ino) or not stat.S_ISREG(st.st_mode):
        raise _Refused("it was replaced while it was being formatted; run fmt again")
    if now != before:
        raise _Refused("it changed while it was being formatted (is another program writing it?); run fmt again")
    if not os.access(real, os.W_OK):
        raise _Refused("cannot write it: permission denied")
    data = text.encode("utf-8")
    if st.st_nlink > 1:  # a rename would cut the other links off: rewrite in place
        try:
            with open(real, "r+b") as fh:
                fh.write(data)
                fh.truncate()
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:
            raise _Refused(f"cannot write it: {exc.strerror or exc}") from None
        return
    _write_atomic(real, data, st)


def _write_atomic(path: Path, data: bytes, st) -> None:
    """Write via a temporary file in the same directory, with the file's mode and owner,
    and rename it over the original."""
    import tempfile  # here: check and report never write, and it costs 3 ms to import

    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise _Refused(f"cannot write a temporary file in {path.parent}: {exc.strerror or exc}") from None
    try:
        try:
            os.fchmod(fd, st.st_mode & 0o7777)
            mine = os.fstat(fd)
            if (mine.st_uid, mine.st_gid) != (st.st_uid, st.st_gid):
                os.fchown(fd, st.st_uid, st.st_gid)
            os.fchmod(fd, st.st_mode & 0o7777)  # chown clears set-user and set-group bits
        except PermissionError:
            raise _Refused(f"cannot keep its owner ({st.st_uid}:{st.st_gid}): a rewrite would change it") from None
        with os.fdopen(fd, "wb") as fh:
            fd = -1
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        if fd >= 0:
            os.close(fd)
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError):
            raise _Refused(f"cannot write it: {exc.strerror or exc}") from None
        raise


# ------------------------------------------------------------------ lowering


def compile(doc: Document, hand: str | os.PathLike | None = None):  # noqa: A001 - primdsl.compile, like `primdsl compile`
    """The program of a checked document: (Program | None, diagnostics).

    With `hand` (a profile TOML or an MJCF model), the program is also checked against
    that hand: force control where it senses no force, forces above its limits.
    """
    return lower_document(doc, hand=hand)


def lower_document(doc: Document, hand=None):
    """(Program | None, diagnostics): the document's program, lowered once and cached
    (`load` has done it already), then checked against `hand` if one is given."""
    from .lower import check_hand

    _lowered(doc)
    if not doc.ok or doc.program is None:
        return None, [d for d in doc.diagnostics if d.is_error]
    if hand is None:
        return doc.program, []
    caps, name, diags, rigid = _hand_caps(doc, hand)
    if caps is None:
        return None, diags
    program = doc.program
    if rigid and any(st.role == "acquire" for st in program.states):
        # the hand holds these fingers rigid on its palm: their grasps close one-sided
        from .lower import lower_task

        program, found = lower_task(doc.scope, rigid=rigid)
        if program is None:
            return None, diags + found
    found = check_hand(program, caps, name)
    return (None if any(d.is_error for d in found) else program), diags + found


def _hand_caps(doc: Document, hand):
    """(task finger -> FingerCaps of the hand, hand name, diagnostics, task fingers the hand
    holds rigid), through the feasibility mapping the analysis gives for the document's program."""
    from .lower import FingerCaps

    try:
        from .analysis import hand_mapping
    except ImportError:  # pragma: no cover - the analysis layer ships with primdsl
        return None, None, [error("H001", "hand analysis is not available", None)], frozenset()
    result = hand_mapping(doc, hand, program=doc.program)
    if result.diagnostics:
        return None, None, result.diagnostics, frozenset()
    where = doc.task.span if doc.task is not None else None
    if result.mapping is None:
        return None, result.hand, [error("H002", f"{doc.task.name} is not feasible on {result.hand}: " + "; ".join(result.unmet), where)], frozenset()
    caps = {}
    for tf, hf in result.mapping.items():
        try:
            finger = result.profile_finger(hf)
            caps[tf] = FingerCaps(hf, finger.force_sensing, finger.max_force)
        except KeyError:  # the palm as a fixed surface: no sensing of its own
            caps[tf] = FingerCaps(hf, False, None)
    return caps, result.hand, [], result.rigid


def program_json(program) -> str:
    from .lower import to_json

    return to_json(program)


def program_text(program) -> str:
    from .lower import listing

    return listing(program)


def program_tables(program) -> str:
    from .lower import tables

    return tables(program)


# ------------------------------------------------------------------ dry runs


@record(frozen=False, kw_only=False)
class DryRun:
    """A program stepped on the scripted backend: no physics, forces from a story."""

    program: object
    story: object
    result: object  # runtime.RunResult
    entered: list[str]

    def text(self) -> str:
        from .lower.printer import table

        r = self.result
        lines = [f"dry run of {self.program.task} with story '{self.story.name}'" + (f": {self.story.description}" if self.story.description else ""), ""]
        times = {t.target: t.time for t in r.transitions}
        t_prev = 0.0
        states = self.program.names
        for name, tr in zip([self.program.initial, *[t.target for t in r.transitions]], [None, *r.transitions]):
            if name not in states:
                break
            st = states[name]
            t = tr.time if tr else 0.0
            touches = _touches(self.story, st, self.program)
            lines.append(f"{t:7.3f} s  {name}" + (f"  ({st.span})" if st.span else "") + (f"  [{touches}]" if touches else ""))
            if st.role == "state":
                lines += ["           " + x for x in table(st)[1:]]
            t_prev = t
        del times, t_prev
        outcome = "reached the goal" if r.success else f"ended in failure '{r.failure}' at {r.state}" + (f" ({r.span})" if r.span else "")
        lines += ["", f"{outcome} after {r.time:.3f} s, {len(r.transitions)} transitions" + (f": {r.message}" if r.message else "")]
        if r.values:
            from . import units as U
            from .lower.printer import value, value_dims

            dims = value_dims(self.program)
            lines.append("sensed: " + ", ".join(f"{k} = {value(v, dims.get(k, U.NONE))}" for k, v in r.values.items()))
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"task": self.program.task, "story": self.story.name, **self.result.to_dict(), "entered": self.entered}


def _touches(story, state, program) -> str:
    """'f1 on face' words for the readings a story gives in a state."""
    parts = []
    for r in story.readings:
        if r.state == state.name and any(abs(x) > 0 for x in r.force):
            from .lower.printer import number

            parts.append(f"{r.finger} feels ({', '.join(number(x, 6) for x in r.force)}) N")
    for s in story.searches:
        if s.state == state.name:
            parts.append(f"{s.finger} strokes a face with {len(s.gaps)} gaps")
    return "; ".join(parts)


def dry_run(doc: Document, story: str | os.PathLike | None = None, *, control_period: float = 0.001):
    """Step a task's program with no physics, following a story (the default one reaches
    the goal by the first way forward of every state). Returns (DryRun | None, diagnostics);
    a story file with problems raises `StoryError` (every problem located, docs/stories.md).

    The scripted backend follows ramps (see `primdsl.backend.AxisCommand`): a moving axis
    is sent when its course changes, not every period, so a long run costs little more
    than its periods; the episode is the one a holding backend gets (to rounding)."""
    from .runtime import ScriptedBackend, default_story, load_story, run_program

    program, diags = lower_document(doc)
    if program is None:
        return None, diags
    base = default_story(program)
    chosen = base
    if story is not None:
        path = _story_path(doc, story)
        chosen = load_story(path, base, program)
    backend = ScriptedBackend(program.fingers, chosen, control_period=control_period, ramps=True)
    result = run_program(program, backend, max_time=600.0)
    return DryRun(program, chosen, result, backend.entered), diags


def _story_path(doc: Document, story) -> Path:
    p = Path(story)
    if p.suffix == ".toml" or p.exists():
        return p
    return Path(doc.path).parent / "stories" / (doc.task.name if doc.task else "") / f"{story}.toml"


# ------------------------------------------------------------------ schema


def schema(of: str = "ir") -> dict:
    """JSON Schema of the IR (`of='ir'`) or of compiled programs (`of='program'`)."""
    if of == "ir":
        return ir.json_schema(ir.Task)
    if of == "program":
        from .lower import program

        return program.json_schema()
    raise ValueError(f"unknown schema {of!r}: 'ir' or 'program'")
