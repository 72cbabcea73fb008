"""Loading: text or a path -> a checked `Document` (task, imports, diagnostics).

`load_text` and `load_file` parse the file, load what it imports (a name such as
`"michelman"` is a library shipped with primdsl, anything else a path relative to the
importing file), and run every check pass; they do not lower. They never raise for a
user's mistake: all of them are in `Document.diagnostics`. `primdsl.api.load` adds the
lowering's own checks and caches the program in `Document.program`.
"""
from __future__ import annotations

import gc
import re
from dataclasses import field, replace
from .records import record
from pathlib import Path
from typing import Sequence

from . import ir
from .diagnostics import CheckError, Diagnostic, Sink, did_you_mean, error, render_all, sort_key
from .passes import Scope, check_task
from .source import Source
from .syntax import Comment, parse

#: the largest task (or library) file read, in bytes: F003, found before parsing, and
#: before reading more than this (a device such as /dev/zero never ends)
MAX_FILE_BYTES = 1024 * 1024
_SURROGATE = re.compile("[\ud800-\udfff]")


class _TooLarge(Exception):
    pass


def _too_large(p: str) -> str:
    return f"{p}: larger than {MAX_FILE_BYTES // (1024 * 1024)} MB, the most a task file may hold"


def _read(path: str | Path) -> str:
    """A file's text as `Path.read_text` gives it (UTF-8, newlines as \\n), read only up to
    MAX_FILE_BYTES: raises _TooLarge beyond, and OSError or UnicodeDecodeError."""
    with open(path, "rb") as fh:
        data = fh.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise _TooLarge()
    return _newlines(data.decode("utf-8"))


def _newlines(text: str) -> str:
    """\\r\\n and \\r as \\n, as reading a file in text mode gives them."""
    return text.replace("\r\n", "\n").replace("\r", "\n") if "\r" in text else text


@record(frozen=False, kw_only=False)
class Document:
    """A loaded task file: its IR, what it imported, and everything the checks said."""

    path: str
    task: ir.Task | None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    sources: dict[str, Source] = field(default_factory=dict)
    libraries: tuple[ir.Task, ...] = ()
    comments: list[Comment] = field(default_factory=list)
    blank_lines: frozenset[int] = frozenset()
    scope: Scope | None = None
    parsed: bool = True  # False: the text did not parse (fmt refuses such files)
    #: the hand-free program, once `primdsl.api` has lowered the document (None: not lowered, or errors)
    program: object = None
    lowered: bool = False

    @property
    def ok(self) -> bool:
        """True when there is a task and no error (warnings allowed)."""
        return self.task is not None and not any(d.is_error for d in self.diagnostics)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.is_error]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if not d.is_error]

    def render(self) -> str:
        """Every diagnostic as the CLI prints it."""
        return render_all(self.diagnostics, self.sources)

    def raise_for_errors(self) -> "Document":
        if not self.ok:
            raise CheckError(self.diagnostics, self.sources)
        return self


def _stdlib(name: str) -> tuple[str, str] | None:
    try:
        path = Path(__file__).resolve().parent / "stdlib" / (name + ".prim")
        if path.is_file():
            return f"<primdsl>/{name}.prim", path.read_text(encoding="utf-8")
        from importlib import resources  # another loader (a zip)

        res = resources.files("primdsl.stdlib").joinpath(name + ".prim")
        if res.is_file():
            return f"<primdsl>/{name}.prim", res.read_text(encoding="utf-8")
    except (ModuleNotFoundError, OSError, ValueError):  # ValueError: a NUL in the name
        pass
    return None


def _resolve(imp: ir.Import, importer: str) -> tuple[str, str] | str:
    """(display path, text) of an import, or an error message."""
    name = imp.path
    if "/" not in name and not name.endswith(".prim"):
        found = _stdlib(name)
        if found:
            return found
    base = Path(importer).parent if not importer.startswith("<") else Path.cwd()
    path = base / (name if name.endswith(".prim") else name + ".prim")
    try:
        return str(path), _read(path)
    except FileNotFoundError:
        return f"cannot import '{name}': no library of that name and no file {path}"
    except _TooLarge:
        return f"cannot import {name!r}: {_too_large(str(path))}"
    except (OSError, UnicodeDecodeError, ValueError) as exc:  # ValueError: a NUL in the name
        return f"cannot import {name!r}: {exc}"


def _load_imports(task: ir.Task, path: str, doc: Document, chain: tuple[str, ...]) -> list[ir.Task]:
    libs: list[ir.Task] = []
    for imp in task.imports:
        got = _resolve(imp, path)
        if isinstance(got, str):
            doc.diagnostics.append(error("L001", got, imp.span))
            continue
        lib_path, text = got
        if lib_path in chain:
            doc.diagnostics.append(error("L002", f"import cycle: {' -> '.join(chain + (lib_path,))}", imp.span))
            continue
        if any(lib_path == s for s in doc.sources):
            continue  # imported already
        src = Source(lib_path, text)
        doc.sources[lib_path] = src
        result = parse(src)
        doc.diagnostics.extend(result.diagnostics)
        if result.task is None:
            continue
        lib = result.task
        for node in (*lib.states, *lib.transitions):
            doc.diagnostics.append(error("L003", "a library file declares primitives, parameters and settings, not states", node.span))
        libs.extend(_load_imports(lib, lib_path, doc, chain + (lib_path,)))
        libs.append(lib)
    return libs


def load_text(text: str, path: str = "<string>", *, check: bool = True, overrides: Sequence[str] = ()) -> Document:
    """Parse, import and check a task given as text. Never raises for bad input.
    `overrides`: ``NAME=VALUE`` strings that replace parameters' values (`--set`).

    Line endings are read as a file's are (\\r\\n and \\r as \\n). Text longer than
    MAX_FILE_BYTES characters is F003, and a lone surrogate (which no file can hold) F002,
    before anything is parsed."""
    # Parsing and checking allocate some hundred objects a statement and free few of them;
    # the cyclic collector would walk them all again and again (a third of the time of a
    # 10,000-state file). It is off meanwhile: the file's size bounds what is allocated.
    enabled = gc.isenabled()
    gc.disable()
    try:
        return _load_text(text, path, check=check, overrides=overrides)
    finally:
        if enabled:
            gc.enable()


def _load_text(text: str, path: str, *, check: bool, overrides: Sequence[str] = ()) -> Document:
    if len(text) > MAX_FILE_BYTES:
        return Document(path=path, task=None, diagnostics=[error("F003", _too_large(path), None)], parsed=False)
    text = _newlines(text)
    src = Source(path, text)
    doc = Document(path=path, task=None, sources={path: src})
    bad = [m.start() for m in _SURROGATE.finditer(text)]
    if bad:  # shown with U+FFFD in its place: the diagnostic itself must print
        src = Source(path, _SURROGATE.sub("\ufffd", text))
        doc.sources[path] = src
        for k in bad[:10]:
            doc.diagnostics.append(error("F002", f"not Unicode text: a lone surrogate U+{ord(text[k]):04X}", src.span(k, k + 1),
                                         help="a task file is UTF-8 text; a lone surrogate has no UTF-8 form"))
        doc.parsed = False
        doc.diagnostics.sort(key=sort_key)
        return doc
    result = parse(src)
    doc.task = result.task
    doc.comments = result.comments
    doc.blank_lines = result.blank_lines
    doc.parsed = result.task is not None and not any(d.is_error for d in result.diagnostics)
    doc.diagnostics.extend(result.diagnostics)
    if doc.task is not None and not doc.task.name and doc.parsed:
        doc.diagnostics.append(error("S001", "the file has no 'task NAME' statement", src.span(0, 0),
                                     help='begin the file with: task my_task "what it does"'))
    if doc.task is not None and check:
        # after a syntax error some statements are missing: structural checks would only echo it
        _check(doc, doc.task, path, whole_task=doc.parsed, overrides=overrides)
    doc.diagnostics.sort(key=sort_key)
    return doc


def _check(doc: Document, task: ir.Task, path: str, *, whole_task: bool = True, overrides: Sequence[str] = ()) -> None:
    """Imports, the ``--set`` overrides (`_override`) and the check passes, into `doc`."""
    doc.libraries = tuple(_load_imports(task, path, doc, (path,)))
    if overrides:
        scope, found = check_task(task, doc.libraries, whole_task=whole_task)
        if any(d.is_error for d in found):  # the file's own errors first
            doc.scope = scope
            doc.diagnostics.extend(found)
            return
        task = _override(doc, task, scope, overrides)
        if task is None:
            return
        doc.task = task
    doc.scope, found = check_task(task, doc.libraries, whole_task=whole_task)
    doc.diagnostics.extend(found)


def _override(doc: Document, task: ir.Task, scope: Scope, overrides: Sequence[str]) -> ir.Task | None:
    """The task with the ``NAME=VALUE`` overrides in place of its parameters' values (a
    library's parameter becomes the task's own); None after an error (in `doc`), located
    in the override's own source ``<--set N>``. A value has the kind of quantity the file
    gives the parameter."""
    from .passes.exprs import Typer
    from .syntax import parse_set_arg

    sink = Sink()
    typer = Typer(scope, sink)
    values: dict[str, ir.Param] = {}
    for i, text in enumerate(overrides, 1):
        src = Source(f"<--set {i}>", text)
        doc.sources[src.path] = src
        got, found = parse_set_arg(src)
        sink.items.extend(found)
        if got is None:
            continue
        name, value, where = got
        if name not in scope.params:
            sink.error("N005", f"no parameter '{name}' to set{did_you_mean(name, scope.params)}", where)
            continue
        old, new = typer.value_type(name), typer.expr(value)
        if new.kind == "?" or old is None or old.kind == "?":
            continue
        if (old.kind, old.dim) != (new.kind, new.dim):
            fix = f"; write it with a unit, e.g. {name}={_example(old)}" if new.kind in ("q", "v") and not any(new.dim or ()) else ""
            code = "U003" if fix else "U001"
            sink.error(code, f"'{name}' is {old.describe()} in {scope.params[name].span.file if scope.params[name].span else 'the task'}, "
                       f"not {new.describe()}{fix}", value.span)
            continue
        old_param = scope.params[name]
        values[name] = replace(old_param, value=value)
    if any(d.is_error for d in sink.items):
        doc.diagnostics.extend(sink.items)
        return None
    params = tuple(values.pop(p.name, p) for p in task.params) + tuple(values.values())
    return replace(task, params=params)


def _example(t) -> str:
    from . import units as U

    unit = U.unit_of(t.dim) if t.dim is not None else ""
    return f"1 {unit}" if t.kind == "q" else f"(1, 1, 1) {unit}"


def load_ir(task: ir.Task, path: str = "<python>") -> Document:
    """Import and check a task built in Python, exactly as a parsed one would be."""
    doc = Document(path=path, task=task)
    _check(doc, task, path)
    doc.diagnostics.sort(key=sort_key)
    return doc


def load_file(path: str | Path, *, check: bool = True, overrides: Sequence[str] = ()) -> Document:
    """Load a task file. An unreadable file becomes a diagnostic, not an exception."""
    p = str(path)
    try:
        text = _read(path)
    except _TooLarge:
        return Document(path=p, task=None, diagnostics=[error("F003", _too_large(p), None)], parsed=False)
    except FileNotFoundError:
        return Document(path=p, task=None, diagnostics=[error("F001", f"{p}: no such file", None)], parsed=False)
    except IsADirectoryError:
        return Document(path=p, task=None, diagnostics=[error("F001", f"{p}: is a directory", None)], parsed=False)
    except UnicodeDecodeError as exc:
        return Document(path=p, task=None, diagnostics=[error("F002", f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start})", None)], parsed=False)
    except OSError as exc:
        return Document(path=p, task=None, diagnostics=[error("F001", f"{p}: {exc.strerror}", None)], parsed=False)
    return load_text(text, p, check=check, overrides=overrides)
