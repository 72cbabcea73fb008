"""Text -> IR: the Lark parser of grammar/primdsl.lark, its error messages and recovery.

`parse(source)` returns a `ParseResult`: the `ir.Task` (None only when nothing could be
read), every syntax diagnostic of the file, and the comments (for the formatter). When
the file does not parse, the statement holding the error is blanked out and the file
parsed again, so every error is reported in one run, within `RECOVERY_BUDGET`; how:
docs/language.md, "Diagnostic codes".
"""
from __future__ import annotations

import math
import re
from dataclasses import field
from .records import record
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterator

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from . import ir
from .diagnostics import Diagnostic, Note, did_you_mean, error
from .source import Source, Span

TOP_KEYWORDS = (
    "import", "task", "frame", "plane", "scene", "finger", "face", "param",
    "primitive", "set", "state", "transition", "failure", "initial",
)
ITEM_KEYWORDS = ("use", "set", "spec", "sense", "until", "when", "timeout", "step", "move", "touch", "hold", "at")
# a line that ends in one of these continues on the next line
_CONTINUE_AFTER = frozenset({"or", "and", "not", "/", ",", "->", "+", "-", "*", "=", "(", "["})  # token values
# whitespace and comments up to the next token (possessive: one way to match, so linear)
_SKIP_BLANK = re.compile(r"(?:[ \t\r\n]++|#[^\n]*+)*+")
_OR_WORD = re.compile(r"or\b")
MAX_RECOVERIES = 40
#: characters parsed again in all while recovering from syntax errors (40 times a 25 kB
#: file): a large file broken in many places reports its first errors in bounded time
RECOVERY_BUDGET = 1_000_000
#: parse-tree levels (an operator of an expression is one): deeper is P012, not a crash of
#: the recursive walks of the builder and the passes
MAX_DEPTH = 120


@record(kw_only=False)
class Comment:
    line: int
    col: int
    text: str  # including the '#'
    own_line: bool  # nothing but whitespace before it on its line


@record(frozen=False, kw_only=False)
class ParseResult:
    source: Source
    task: ir.Task | None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    comments: list[Comment] = field(default_factory=list)

    @property
    def blank_lines(self) -> frozenset[int]:
        """1-based numbers of the lines that hold only whitespace."""
        return frozenset(i for i, line in enumerate(self.source.text.split("\n"), 1) if not line.strip())

    @property
    def ok(self) -> bool:
        return not any(d.is_error for d in self.diagnostics)


def grammar_text() -> str:
    """The language reference, as shipped in the package (grammar/ in a checkout)."""
    here = Path(__file__).resolve().parent
    for path in (here / "grammar" / "primdsl.lark", here.parent / "grammar" / "primdsl.lark"):
        if path.is_file():  # a wheel has the first, a checkout the second
            return path.read_text(encoding="utf-8")
    from importlib import resources  # another loader (a zip): 3 ms of imports, so only here

    return resources.files("primdsl.grammar").joinpath("primdsl.lark").read_text(encoding="utf-8")


class _Continuation:
    """Post-lexer: drops newlines inside brackets, after a trailing operator, and before
    a line that begins with 'or' (the paper writes alternatives on their own lines)."""

    always_accept = ("_NL",)

    def __init__(self) -> None:
        self.text = ""

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        depth = 0
        prev: Token | None = None
        text = self.text
        # the blank run (whitespace, comments) scanned last: [.., scanned) and whether 'or'
        # follows it; every newline inside one run has the same answer (linear in the file)
        scanned, or_next = -1, False
        for tok in stream:
            if tok.type == "_NL":
                if depth > 0:
                    continue
                if prev is not None and prev.type != "STRING" and prev.value in _CONTINUE_AFTER:
                    continue
                pos = tok.end_pos or 0
                if pos > scanned:
                    scanned = _SKIP_BLANK.match(text, pos).end()  # type: ignore[union-attr]
                    or_next = _OR_WORD.match(text, scanned) is not None
                if or_next:
                    continue
                yield tok
                continue
            v = tok.value
            if v in ("(", "["):
                depth += 1
            elif v in (")", "]") and depth:
                depth -= 1
            prev = tok
            yield tok


@lru_cache(maxsize=1)
def _parser() -> tuple[Lark, _Continuation]:
    post = _Continuation()
    parser = Lark(
        grammar_text(),
        parser="lalr",
        lexer="basic",
        postlex=post,
        propagate_positions=True,
        maybe_placeholders=False,
        start=["start", "state_arg", "set_arg"],
        cache=True,
    )
    return parser, post


def _lark_parse(text: str, start: str = "start") -> Tree:
    parser, post = _parser()
    post.text = text
    return parser.parse(text, start=start)


# ------------------------------------------------------------------ error messages

_TERMINAL_WORDS = {
    "NAME": "a name",
    "ACTION_NAME": "a primitive action such as Press1(f1)",
    "NUMBER": "a number",
    "STRING": 'a "string"',
    "UNIT": "a unit",
    "DIRECTION": "a direction such as +x or -z",
    "COMPARE": "a comparison (>, >=, <, <=, ==, !=)",
    "_NL": "the end of the line",
    "$END": "the end of the file",
}


@lru_cache(maxsize=1)
def _literal_names() -> dict[str, str]:
    parser, _ = _parser()
    out = {}
    for t in parser.terminals:
        if t.pattern.type == "str":
            out[t.name] = t.pattern.value
    return out


def _describe_terminal(name: str) -> str:
    if name in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[name]
    lit = _literal_names().get(name)
    return f"'{lit}'" if lit is not None else name.lower()


def _describe_token(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    if tok.type == "_NL":
        return "end of line"
    if tok.type in ("NAME", "ACTION_NAME"):
        return f"name '{tok.value}'"
    if tok.type in ("NUMBER", "INT"):
        return f"number {tok.value}"
    if tok.type == "STRING":
        return f"string {tok.value}"
    return f"'{tok.value}'"


def _expected_words(expected: set[str]) -> tuple[str, list[str]]:
    names = sorted(expected, key=lambda n: (n not in _literal_names(), n))
    keywords = [_literal_names()[n] for n in names if n in _literal_names() and _literal_names()[n].isalpha()]
    words = [_describe_terminal(n) for n in names]
    # prefer the meaningful ones
    words = [w for w in words if w not in ("'_'",)]
    if len(words) > 7:
        words = words[:6] + ["..."]
    return ", ".join(words), keywords


def _token_span(src: Source, tok: Token) -> Span:
    if tok.type == "$END" or tok.line is None:
        # point at the last non-blank character of the file
        text = src.text.rstrip()
        return src.span(max(len(text) - 1, 0), max(len(text), 1))
    end_line = tok.end_line or tok.line
    end_col = tok.end_column or (tok.column + max(len(tok.value), 1))
    if tok.type == "_NL":
        end_line, end_col = tok.line, tok.column + 1
    return Span(src.path, tok.line, tok.column, end_line, end_col)


def _syntax_diagnostic(src: Source, exc: UnexpectedInput) -> Diagnostic:
    if isinstance(exc, UnexpectedCharacters):
        ch = src.text[exc.pos_in_stream] if exc.pos_in_stream < len(src.text) else ""
        span = src.span(exc.pos_in_stream, exc.pos_in_stream + 1)
        if ch == '"':
            return error("P003", "unterminated string", span, help='close the string with " on the same line')
        if ch == "\t" or ch == " ":
            return error("P002", "unexpected whitespace", span)
        return error("P002", f"unexpected character {ch!r}", span)
    assert isinstance(exc, UnexpectedToken)
    tok = exc.token
    span = _token_span(src, tok)
    expected = set(exc.expected or ())
    words, keywords = _expected_words(expected)
    opened = _unclosed(src, tok)
    if tok.type == "$END":
        return error("P004", f"unexpected end of file; expected {words}", span,
                     notes=[Note(f"'{opened[0]}' opened here is not closed", opened[1])] if opened else [])
    if tok.value == ")" and expected <= {"COMMA"} and re.search(r"\b(to|by)\s*\([^()]*$", src.line(tok.line)[: tok.column - 1]):
        return error("P010", "a point has three coordinates (x, y, z)", span, help="write _ for a coordinate left as it is: (10 mm, _, _)")
    if opened and opened[0] in "([" and tok.value in ("}", "{") or (opened and tok.type == "_NL" and opened[0] == "{"):
        return error("P011", f"'{opened[0]}' is not closed before {_describe_token(tok)}", opened[1],
                     notes=[Note(f"found {_describe_token(tok)} here; expected {words}", span)])
    prev = _previous_token_text(src, tok)
    if tok.type == "NAME" and prev is not None and re.fullmatch(r"[0-9.]+([eE][+-]?[0-9]+)?|\)", prev) and "UNIT" in expected:
        from .units import _ATOMS

        return error("U002", f"unknown unit '{tok.value}'" + did_you_mean(tok.value, _ATOMS), span)
    if tok.type == "NAME" and "ACTION_NAME" in expected and tok.value[:1].islower() and re.match(r"\s*[\[(]", src.text[tok.end_pos or 0:]):
        return error(
            "P005",
            f"'{tok.value}' is not a primitive action: primitive names start with a capital letter",
            span,
            help=f"write {tok.value[:1].upper() + tok.value[1:]}(...)",
        )
    lit = _literal_names().get(tok.type)
    if lit is not None and lit.isalpha() and "NAME" in expected:
        return error("P009", f"'{lit}' is a reserved word of the language and cannot be used as a name here", span,
                     help=f"choose another name, e.g. {lit}_1 or my_{lit}")
    if tok.type == "UNIT" and "NAME" in expected:
        return error("P009", f"'{tok.value}' is a unit and cannot be used as a name here", span,
                     help=f"choose another name, e.g. {tok.value}_1 or my_{tok.value}")
    if tok.type == "NAME" and keywords:
        hint = did_you_mean(tok.value, keywords)
        if hint:
            return error("P001", f"unexpected {_describe_token(tok)}{hint}", span, notes=[Note(f"expected {words}")])
    return error("P001", f"unexpected {_describe_token(tok)}; expected {words}", span)


def _unclosed(src: Source, tok: Token) -> tuple[str, Span] | None:
    """The innermost bracket still open where `tok` is (strings and comments skipped)."""
    end = tok.start_pos if tok.type != "$END" and tok.start_pos is not None else len(src.text)
    stack: list[tuple[str, int]] = []
    text = src.text
    i = 0
    pairs = {")": "(", "]": "[", "}": "{"}
    while i < end:
        c = text[i]
        if c == '"':
            j = text.find('"', i + 1)
            nl = text.find("\n", i + 1)
            i = (j if j >= 0 and (nl < 0 or j < nl) else (nl if nl >= 0 else end)) + 1
            continue
        if c == "#":
            nl = text.find("\n", i)
            i = nl if nl >= 0 else end
            continue
        if c in "([{":
            stack.append((c, i))
        elif c in pairs and stack and stack[-1][0] == pairs[c]:
            stack.pop()
        i += 1
    if not stack:
        return None
    c, pos = stack[-1]
    return c, src.span(pos, pos + 1)


def _previous_token_text(src: Source, tok: Token) -> str | None:
    pos = tok.start_pos or 0
    before = src.text[:pos].rstrip(" \t")
    m = re.search(r"([0-9.]+([eE][+-]?[0-9]+)?|\))$", before)
    return m.group(1) if m else None


# ------------------------------------------------------------------ recovery


def _line_depths(text: str) -> list[int]:
    """Brace depth at the start of each line (strings and comments skipped)."""
    depths = []
    depth = 0
    for line in text.split("\n"):
        depths.append(depth)
        in_str = False
        i = 0
        while i < len(line):
            c = line[i]
            if in_str:
                if c == "\\":
                    i += 1
                elif c == '"':
                    in_str = False
            elif c == '"':
                in_str = True
            elif c == "#":
                break
            elif c == "{":
                depth += 1
            elif c == "}":
                depth = max(0, depth - 1)
            i += 1
    return depths


def _first_word(line: str) -> str:
    m = re.match(r"\s*([A-Za-z_][A-Za-z0-9_]*)", line)
    return m.group(1) if m else ""


def _region_to_blank(lines: list[str], depths: list[int], err_line: int) -> tuple[int, int]:
    """Lines [a, b) (0-based) to blank out for an error on 1-based line `err_line`."""
    n = len(lines)
    i = min(max(err_line - 1, 0), n - 1)
    # the top-level statement: starts at a line that begins in column 1 (not '}'),
    # at brace depth 0 or with a top-level keyword (an unclosed block ends there)
    def starts_statement(k: int) -> bool:
        line = lines[k]
        if not line[:1].strip() or line.startswith(("#", "}")):
            return False
        return depths[k] == 0 or _first_word(line) in TOP_KEYWORDS

    start = i
    while start > 0 and not starts_statement(start):
        start -= 1
    end = start + 1
    while end < n and not starts_statement(end):
        end += 1
    # inside a block: blank only the item holding the error
    if i > start and depths[i] >= 1 and not lines[i].strip().startswith("}"):
        a = i
        while a > start + 1 and not _starts_item(lines, depths, a):
            a -= 1
        b = a + 1
        while b < end and not _starts_item(lines, depths, b) and not (depths[b] == 1 and lines[b].strip().startswith("}") and depths[a] == 1):
            b += 1
        if depths[a] >= 1:
            return a, b
    return start, end


def _statement_of(lines: list[str], depths: list[int], k: int) -> tuple[int, int]:
    """Lines [a, b) of the top-level statement holding line k (0-based)."""
    def starts(j: int) -> bool:
        line = lines[j]
        return bool(line[:1].strip()) and not line.startswith(("#", "}")) and (depths[j] == 0 or _first_word(line) in TOP_KEYWORDS)

    a = k
    while a > 0 and not starts(a):
        a -= 1
    b = a + 1
    while b < len(lines) and not starts(b):
        b += 1
    return a, b


def _starts_item(lines: list[str], depths: list[int], k: int) -> bool:
    if depths[k] != 1:
        return False
    s = lines[k].strip()
    if not s or s.startswith("#") or s.startswith("}") or s.startswith("or ") or s == "or":
        return False
    prev = k - 1
    while prev >= 0 and (not lines[prev].strip() or lines[prev].strip().startswith("#")):
        prev -= 1
    if prev >= 0:
        p = re.sub(r"#.*$", "", lines[prev]).rstrip()
        if p and (p.endswith((",", "/", "->", "+", "-", "*", "=", "(")) or re.search(r"\b(or|and|not)$", p)):
            return False
    return True


def _blank(lines: list[str], a: int, b: int) -> None:
    for k in range(a, b):
        lines[k] = ""


def parse(source: Source) -> ParseResult:
    """Parse a whole file; never raises for any text."""
    comments = _comments(source.text)
    text = source.text
    diags: list[Diagnostic] = []
    tree = None
    try:
        tree = _lark_parse(text)
    except UnexpectedInput as exc:
        lines = text.split("\n")
        seen: set[tuple[int, int]] = set()
        per_statement: dict[int, int] = {}
        budget = RECOVERY_BUDGET
        for _ in range(MAX_RECOVERIES):
            d = _syntax_diagnostic(source, exc)
            key = (d.span.line, d.span.col) if d.span else (0, 0)
            if key not in seen:
                diags.append(d)
                seen.add(key)
            depths = _line_depths("\n".join(lines))
            a, b = _region_to_blank(lines, depths, d.span.line if d.span else 1)
            top, end = _statement_of(lines, depths, a)
            per_statement[top] = per_statement.get(top, 0) + 1
            if per_statement[top] > 3:
                a, b = top, end  # a badly broken statement: drop all of it
            if all(not lines[k].strip() for k in range(a, b)):
                # nothing left to blank there: give up on the rest of the file
                _blank(lines, a, len(lines))
            _blank(lines, a, b)
            budget -= len(text)
            if budget < 0:  # a large file broken in many places: a few errors, in bounded time
                last = diags[-1]
                diags[-1] = Diagnostic(last.code, last.severity, last.message, last.span,
                                       last.notes + (Note("the file is large: errors after this one are not reported"),), last.help)
                break
            try:
                tree = _lark_parse("\n".join(lines))
                break
            except UnexpectedInput as exc2:
                exc = exc2
    if tree is None:
        return ParseResult(source, None, diags, comments)
    builder = _IRBuilder(source)
    task = builder.transform(tree)
    for deep in builder.too_deep:  # each such statement is left out; the rest is read as it is
        diags.append(error("P012", f"this expression is nested more than {MAX_DEPTH} levels deep",
                           builder._span(deep.meta), help="split it: give parts of it names with 'param'"))
    diags.extend(builder.diagnostics)
    return ParseResult(source, task, diags, comments)


class _TooDeep(Exception):
    def __init__(self, tree: Tree) -> None:
        super().__init__("too deep")
        self.tree = tree


def parse_state_arg(source: Source) -> tuple[ir.State | None, list[Diagnostic]]:
    """`NAME: EXPRESSION` (the --state argument of check and report) -> a State."""
    try:
        tree = _lark_parse(source.text, start="state_arg")
    except UnexpectedInput as exc:
        return None, [_syntax_diagnostic(source, exc)]
    builder = _IRBuilder(source)
    state = builder.transform(tree)
    return state, builder.diagnostics


def parse_set_arg(source: Source) -> tuple[tuple[str, ir.Expr, Span] | None, list[Diagnostic]]:
    """`NAME=VALUE` (the --set argument of run, compile, dryrun, report) -> (name, value,
    the name's span)."""
    try:
        tree = _lark_parse(source.text, start="set_arg")
    except UnexpectedInput as exc:
        return None, [_syntax_diagnostic(source, exc)]
    builder = _IRBuilder(source)
    got = builder.transform(tree)
    return got, builder.diagnostics


def _comments(text: str) -> list[Comment]:
    out = []
    for lineno, line in enumerate(text.split("\n"), 1):
        if "#" not in line:
            continue
        in_str = False
        escaped = False
        for i, c in enumerate(line):
            if in_str:
                if escaped:
                    escaped = False
                elif c == "\\":
                    escaped = True
                elif c == '"':
                    in_str = False
            elif c == '"':
                in_str = True
            elif c == "#":
                out.append(Comment(lineno, i + 1, line[i:].rstrip(), not line[:i].strip()))
                break
    return out


# ------------------------------------------------------------------ tree -> IR


def _unquote(tok: Token) -> str:
    s = tok.value[1:-1]
    return re.sub(r"\\(.)", lambda m: {"n": "\n", "t": "\t"}.get(m.group(1), m.group(1)), s)


_ACTION_RE = re.compile(r"([A-Za-z_]*[A-Za-z_])([0-9]*)$")


class _IRBuilder:
    """Maps the parse tree to IR nodes, bottom up: a method per rule (or alias) takes the
    rule's meta (positions) and its transformed children. Semantic slips found here
    become diagnostics. (A plain walk: Lark's Transformer with v_args costs more to set
    up than the whole walk takes.)"""

    def __init__(self, source: Source) -> None:
        self.src = source
        self.file = source.path
        self.diagnostics: list[Diagnostic] = []
        self.too_deep: list[Tree] = []  # subtrees past MAX_DEPTH, one per statement left out

    def transform(self, tree: Tree, depth: int = 0):
        if depth > MAX_DEPTH:
            raise _TooDeep(tree)
        depth += 1
        if tree.data == "start":  # a statement nested too deeply is P012 and left out
            children = []
            for c in tree.children:
                mark = len(self.diagnostics)
                try:
                    children.append(self.transform(c, depth) if isinstance(c, Tree) else c)
                except _TooDeep as exc:
                    del self.diagnostics[mark:]
                    self.too_deep.append(exc.tree)
        else:
            children = [self.transform(c, depth) if isinstance(c, Tree) else c for c in tree.children]
        return getattr(self, tree.data)(tree.meta, children)

    # helpers
    def _span(self, meta: Any) -> Span | None:
        if getattr(meta, "empty", True):
            return None
        return Span(self.file, meta.line, meta.column, meta.end_line, meta.end_column)

    def _tspan(self, tok: Token) -> Span:
        return Span(self.file, tok.line, tok.column, tok.end_line or tok.line, tok.end_column or tok.column + len(tok.value))

    def _err(self, code: str, msg: str, span: Span | None, **kw: Any) -> None:
        self.diagnostics.append(error(code, msg, span, **kw))

    @staticmethod
    def _split(children: list, *types: type) -> tuple[list, ...]:
        out: tuple[list, ...] = tuple([] for _ in types)
        for c in children:
            for i, t in enumerate(types):
                if isinstance(c, t):
                    out[i].append(c)
                    break
        return out

    # ---------------------------------------------------------------- statements
    def start(self, meta, children):
        fields: dict[str, list] = {k: [] for k in ("imports", "fingers", "faces", "params", "primitives", "settings", "states", "transitions", "failures")}
        header: dict[str, Any] = {}
        header_spans: dict[str, Span | None] = {}
        kinds = {
            ir.Import: "imports", ir.Finger: "fingers", ir.Face: "faces", ir.Param: "params",
            ir.PrimitiveDecl: "primitives", ir.Setting: "settings", ir.State: "states",
            ir.Transition: "transitions", ir.Failure: "failures",
        }
        task_span = None
        for c in children:
            if isinstance(c, tuple):  # header statement: (key, value(s), span)
                key, value, span = c
                if key in header:
                    self._err("D001", f"'{key}' given twice", span, notes=[Note("first given here", header_spans[key])])
                    continue
                header[key] = value
                header_spans[key] = span
                if key == "task":
                    task_span = span
            else:
                fields[kinds[type(c)]].append(c)
        # a library file has no task statement; the loader requires one of a task file
        name, description = header.pop("task", ("", None))
        return ir.Task(
            name=name,
            description=description,
            frame=header.get("frame"),
            plane=header.get("plane"),
            scene=header.get("scene"),
            initial=header.get("initial"),
            span=task_span or self._span(meta),
            **{k: tuple(v) for k, v in fields.items()},
        )

    def state_arg(self, meta, c):
        return ir.State(name=str(c[0]), isolation=c[1], span=self._span(meta))

    def set_arg(self, meta, c):
        return (str(c[0]), c[1], self._tspan(c[0]))

    def import_stmt(self, meta, c):
        return ir.Import(path=_unquote(c[0]), span=self._span(meta))

    def task_stmt(self, meta, c):
        return ("task", (str(c[0]), _unquote(c[1]) if len(c) > 1 else None), self._span(meta))

    def frame_stmt(self, meta, c):
        return ("frame", _unquote(c[0]), self._span(meta))

    def plane_stmt(self, meta, c):
        return ("plane", str(c[0]), self._span(meta))

    def scene_stmt(self, meta, c):
        tok = c[0]
        return ("scene", _unquote(tok) if getattr(tok, "type", "") == "STRING" else str(tok), self._span(meta))

    def initial_stmt(self, meta, c):
        return ("initial", str(c[0]), self._span(meta))

    def finger_stmt(self, meta, c):
        return ir.Finger(name=str(c[0]), description=_unquote(c[1]) if len(c) > 1 else None, span=self._span(meta))

    def failure_decl(self, meta, c):
        return ir.Failure(name=str(c[0]), description=_unquote(c[1]) if len(c) > 1 else None, span=self._span(meta))

    def face_stmt(self, meta, c):
        fid = self._face_id(c[0])
        desc = _unquote(c[1]) if len(c) == 3 else None
        normal = c[-1]
        return ir.Face(id=fid, description=desc, normal=normal, span=self._span(meta))

    def param_stmt(self, meta, c):
        desc = _unquote(c[2]) if len(c) > 2 else None
        return ir.Param(name=str(c[0]), value=c[1], description=desc, span=self._span(meta))

    def primitive_decl(self, meta, c):
        name = str(c[0])
        desc = _unquote(c[1]) if len(c) > 1 and isinstance(c[1], Token) else None
        props = tuple(x for x in c if isinstance(x, ir.Assign))
        return ir.PrimitiveDecl(name=name, description=desc, props=props, span=self._span(meta))

    def assign(self, meta, c):
        return ir.Assign(name=str(c[0]), value=c[1], span=self._span(meta))

    def set_stmt(self, meta, c):
        target = str(c[0])
        return ir.Setting(target=target, values=tuple(c[1:]), span=self._span(meta))

    def action_label(self, meta, c):
        name, faces = self._action_name(c[0], c[1])
        return ir.PrimitiveAction(primitive=name, faces=faces, actors=(), span=None).label

    # ---------------------------------------------------------------- states
    def state_decl(self, meta, c):
        name = str(c[0])
        rest = c[1:]
        desc = None
        if rest and isinstance(rest[0], Token) and rest[0].type == "STRING":
            desc = _unquote(rest[0])
            rest = rest[1:]
        iso = [x for x in rest if isinstance(x, ir.Isolation)]
        if len(iso) > 1:
            self._err("D002", f"state '{name}' has more than one primitive-action expression", iso[1].span,
                      notes=[Note("the first one is here", iso[0].span)], help="join alternatives with 'or'")
        uses = [x for x in rest if isinstance(x, _Use)]
        specs = [x for x in rest if isinstance(x, _Spec)]
        return ir.State(
            name=name,
            description=desc,
            isolation=iso[0] if iso else None,
            use=uses[-1].n if uses else None,
            settings=tuple(x for x in rest if isinstance(x, ir.Setting)),
            spec=tuple(r for s in specs for r in s.rows),
            steps=tuple(
                ir.Step(motions=(x.motion,), span=x.motion.span) if isinstance(x, _Motion) else x
                for x in rest
                if isinstance(x, (ir.Step, _Motion))
            ),
            senses=tuple(x for x in rest if isinstance(x, ir.Sense)),
            guards=tuple(x for x in rest if isinstance(x, (ir.Until, ir.When, ir.Then, ir.Timeout))),
            span=self._span(meta),
        )

    def _whole(self, tok: Token, what: str) -> int:
        try:
            n = float(tok)
        except ValueError:
            n = -1.0
        if not n.is_integer() or n < 0:
            self._err("P008", f"{what} is a whole number, not {tok}", self._tspan(tok))
            return 1
        return int(n)

    def use_stmt(self, meta, c):
        return _Use(self._whole(c[0], "the alternative to use"))

    def alternatives(self, meta, c):
        return ir.Isolation(alternatives=tuple(c), span=self._span(meta))

    def alternative(self, meta, c):
        return ir.Alternative(groups=tuple(c), span=self._span(meta))

    def group(self, meta, c):
        return ir.Group(actions=tuple(c), span=self._span(meta))

    def _face_id(self, tok: Token) -> str:
        if tok.type == "NUMBER":
            return str(self._whole(tok, "a task face id"))
        return str(tok)

    def faces(self, meta, c):
        return _Faces(tuple(self._face_id(t) for t in c), self._span(meta))

    def _action_name(self, tok: Token, faces: "_Faces | None") -> tuple[str, tuple[str, ...]]:
        m = _ACTION_RE.match(tok.value)
        name, digits = (m.group(1), m.group(2)) if m else (tok.value, "")
        written = tuple(digits)
        if faces is not None:
            if written:
                self._err("P006", f"faces of '{tok.value}' written twice: as digits and in brackets", faces.span,
                          help=f"write {name}[{', '.join(written + faces.ids)}]")
            written = written + faces.ids
        return name, written

    def action(self, meta, c):
        tok = c[0]
        faces = c[1] if len(c) > 1 and isinstance(c[1], _Faces) else None
        actors = tuple(str(t) for t in c[1:] if isinstance(t, Token))
        name, face_ids = self._action_name(tok, faces)
        return ir.PrimitiveAction(primitive=name, faces=face_ids, actors=actors, span=self._span(meta))

    def spec_block(self, meta, c):
        return _Spec(tuple(c))

    def spec_row(self, meta, c):
        return ir.SpecRow(finger=str(c[0]), axes=tuple(c[1:]), span=self._span(meta))

    def _axis(self, meta, c, value, params):
        axis, mode = str(c[0]), str(c[1])
        span = self._span(meta)
        if axis not in ("x", "y", "z"):
            self._err("P007", f"'{axis}' is not an axis: a spec gives x, y or z", self._tspan(c[0]))
            axis = "x"
        if mode not in ("p", "f", "i"):
            self._err("P007", f"'{mode}' is not a control mode: p (position), f (force) or i (impedance)", self._tspan(c[1]))
            mode = "p"
        if mode == "f" and value is None:
            self._err("P007", f"force control needs its force: {axis} f(2 N)", span)
            value = ir.Number(value=0.0, unit="N")
        if mode == "i" and value is not None:
            self._err("P007", f"impedance takes named values: {axis} i(stiffness = 0.2 N/mm, force = 0.5 N)", span)
            value = None
        if mode != "i" and params:
            self._err("P007", f"only impedance (i) takes named values", span)
            params = ()
        return ir.AxisSpec(axis=axis, mode=mode, value=value, params=params, span=span)

    def axis_bare(self, meta, c):
        return self._axis(meta, c, None, ())

    def axis_value(self, meta, c):
        return self._axis(meta, c, c[2], ())

    def axis_params(self, meta, c):
        return self._axis(meta, c, None, tuple(c[2:]))

    def sense_stmt(self, meta, c):
        at = str(c[2]) if len(c) > 2 else "end"
        if at not in ("start", "end"):
            self._err("P007", f"'at {at}': a value is sensed 'at start' or 'at end' (the default)", self._tspan(c[2]))
            at = "end"
        return ir.Sense(name=str(c[0]), value=c[1], at=at, span=self._span(meta))

    def step_decl(self, meta, c):
        name = str(c[0])
        rest = c[1:]
        desc = None
        if rest and isinstance(rest[0], Token) and rest[0].type == "STRING":
            desc = _unquote(rest[0])
            rest = rest[1:]
        motions = tuple(x.motion if isinstance(x, _Motion) else x for x in rest if isinstance(x, _Motion))
        return ir.Step(
            name=name,
            description=desc,
            motions=motions,
            senses=tuple(x for x in rest if isinstance(x, ir.Sense)),
            guards=tuple(x for x in rest if isinstance(x, (ir.Until, ir.When, ir.Then, ir.Timeout))),
            span=self._span(meta),
        )

    # ---------------------------------------------------------------- motions
    def _motion_parts(self, rest: list) -> tuple[Any, tuple]:
        speed = None
        guards = []
        for x in rest:
            if isinstance(x, _Speed):
                if speed is not None:
                    self._err("D003", "speed given twice", x.span)
                speed = x.value
            else:
                guards.append(x)
        return speed, tuple(guards)

    def move_to(self, meta, c):
        speed, guards = self._motion_parts(c[2:])
        return _Motion(ir.Move(who=str(c[0]), how="to", point=c[1], speed=speed, guards=guards, span=self._span(meta)))

    def move_by(self, meta, c):
        speed, guards = self._motion_parts(c[2:])
        return _Motion(ir.Move(who=str(c[0]), how="by", point=c[1], speed=speed, guards=guards, span=self._span(meta)))

    def move_along(self, meta, c):
        speed, guards = self._motion_parts(c[2:])
        return _Motion(ir.Move(who=str(c[0]), how="along", direction=str(c[1]), speed=speed, guards=guards, span=self._span(meta)))

    def touch(self, meta, c):
        speed, guards = self._motion_parts(c[2:])
        return _Motion(ir.Touch(who=str(c[0]), face=self._face_id(c[1]), speed=speed, guards=guards, span=self._span(meta)))

    def hold(self, meta, c):
        return _Motion(ir.Hold(who=str(c[0]), guards=tuple(c[1:]), span=self._span(meta)))

    def motion_opt(self, meta, c):
        return _Speed(c[0], self._span(meta))

    def point(self, meta, c):
        coords = [None if isinstance(x, _Keep) else x for x in c[:3]]
        unit = str(c[3]).strip() if len(c) > 3 else None
        return ir.Point(coords=tuple(coords), unit=unit, span=self._span(meta))

    def keep(self, meta, c):
        return _Keep()

    # ---------------------------------------------------------------- guards
    def until(self, meta, c):
        return ir.Until(cond=c[0], span=self._span(meta))

    def when(self, meta, c):
        bound = c[2] if len(c) > 2 else None
        return ir.When(cond=c[0], target=str(c[1]), bound=bound.n if bound else None, span=self._span(meta))

    def then(self, meta, c):
        bound = c[1] if len(c) > 1 else None
        return ir.Then(target=str(c[0]), bound=bound.n if bound else None, span=self._span(meta))

    def timeout(self, meta, c):
        return ir.Timeout(duration=c[0], target=str(c[1]) if len(c) > 1 else None, span=self._span(meta))

    def bound(self, meta, c):
        n = self._whole(c[0], "a loop bound")
        if n < 1:
            self._err("V001", "a loop bound must be at least 1", self._span(meta))
        return _Bound(n, self._span(meta))

    # ---------------------------------------------------------------- transitions
    def transition_decl(self, meta, c):
        source, target = str(c[0]), str(c[1])
        rest = c[2:]
        desc = None
        if rest and isinstance(rest[0], Token) and rest[0].type == "STRING":
            desc = _unquote(rest[0])
            rest = rest[1:]
        whens = [x for x in rest if isinstance(x, _TransWhen)]
        bounds = [x for x in rest if isinstance(x, _Bound)]
        for extra in whens[1:]:
            self._err("D003", "the transition's condition is given twice", extra.span, help="join conditions with 'and' / 'or'")
        for extra in bounds[1:]:
            self._err("D003", "the transition's loop bound is given twice", extra.span)
        steps = []
        for x in rest:
            if isinstance(x, _Motion):
                steps.append(ir.Step(motions=(x.motion,), span=x.motion.span))
            elif isinstance(x, ir.Step):
                steps.append(x)
        return ir.Transition(
            source=source,
            target=target,
            description=desc,
            when=whens[0].cond if whens else None,
            bound=bounds[0].n if bounds else None,
            steps=tuple(steps),
            senses=tuple(x for x in rest if isinstance(x, ir.Sense)),
            guards=tuple(x for x in rest if isinstance(x, (ir.Until, ir.When, ir.Then, ir.Timeout))),
            span=self._span(meta),
        )

    def trans_when(self, meta, c):
        return _TransWhen(c[0], self._span(meta))

    # ---------------------------------------------------------------- conditions
    def cond_or_(self, meta, c):
        items = []
        for x in c:
            items.extend(x.items if isinstance(x, ir.Or) else [x])
        return ir.Or(items=tuple(items), span=self._span(meta))

    def cond_and_(self, meta, c):
        items = []
        for x in c:
            items.extend(x.items if isinstance(x, ir.And) else [x])
        return ir.And(items=tuple(items), span=self._span(meta))

    def cond_not_(self, meta, c):
        return ir.Not(item=c[0], span=self._span(meta))

    def compare(self, meta, c):
        return ir.Compare(op=str(c[1]), left=c[0], right=c[2], hold=c[3] if len(c) > 3 else None, span=self._span(meta))

    def truthy(self, meta, c):
        return ir.Truthy(expr=c[0], hold=c[1] if len(c) > 1 else None, span=self._span(meta))

    # ---------------------------------------------------------------- expressions
    def _binop(self, op, meta, c):
        return ir.BinOp(op=op, left=c[0], right=c[1], span=self._span(meta))

    def add(self, meta, c):
        return self._binop("+", meta, c)

    def sub(self, meta, c):
        return self._binop("-", meta, c)

    def mul(self, meta, c):
        return self._binop("*", meta, c)

    def div(self, meta, c):
        return self._binop("/", meta, c)

    def key(self, meta, c):
        return c[0]

    def name(self, meta, c):
        return str(c[0])

    def neg(self, meta, c):
        x = c[0]
        if isinstance(x, ir.Number):
            return ir.Number(value=-x.value, unit=x.unit, span=self._span(meta))
        return ir.Neg(operand=x, span=self._span(meta))

    def number(self, meta, c):
        value = float(c[0])
        if not math.isfinite(value):
            self._err("V011", f"{c[0]} is too large: the number is not finite", self._span(meta),
                      help="a quantity is a finite number; write it in a larger unit")
            value = 0.0
        return ir.Number(value=value, unit=str(c[1]).strip() if len(c) > 1 else None, span=self._span(meta))

    def vector(self, meta, c):
        unit = None
        if c and isinstance(c[-1], Token) and c[-1].type == "UNIT":
            unit = str(c[-1]).strip()
            c = c[:-1]
        return ir.Vector(items=tuple(c), unit=unit, span=self._span(meta))

    def plane_ref(self, meta, c):
        return ir.Ref(name="plane", span=self._span(meta))

    def hold_ref(self, meta, c):
        return ir.Ref(name="hold", span=self._span(meta))

    def ref(self, meta, c):
        return ir.Ref(name=str(c[0]), span=self._span(meta))

    def call(self, meta, c):
        return ir.Call(func=str(c[0]), args=tuple(c[1]) if len(c) > 1 else (), span=self._span(meta))

    def args(self, meta, c):
        return list(c)

    def attr(self, meta, c):
        return ir.Attr(base=c[0], name=str(c[1]), span=self._span(meta))

    def true(self, meta, c):
        return ir.Bool(value=True, span=self._span(meta))

    def false(self, meta, c):
        return ir.Bool(value=False, span=self._span(meta))

    def direction(self, meta, c):
        return ir.Direction(value=str(c[0]), span=self._span(meta))

    def string(self, meta, c):
        return ir.Text(value=_unquote(c[0]), span=self._span(meta))


@record(kw_only=False)
class _Use:
    n: int


@record(kw_only=False)
class _Spec:
    rows: tuple


@record(kw_only=False)
class _Faces:
    ids: tuple[str, ...]
    span: Span | None


@record(kw_only=False)
class _Motion:
    motion: Any


@record(kw_only=False)
class _Speed:
    value: Any
    span: Span | None


@record(kw_only=False)
class _Keep:
    pass


@record(kw_only=False)
class _Bound:
    n: int
    span: Span | None


@record(kw_only=False)
class _TransWhen:
    cond: Any
    span: Span | None
