"""A symbol index of a task file: every name token, what it names, where it is declared.

`build_index(text, path)` lexes the text (the tokens of grammar/primdsl.lark) and
classifies every name as a declaration, a use of a symbol (`Symbol`: kind, name, scope),
a setting key, a property, a keyword, a unit or a number. It works on any text, also one
that does not parse. Nothing here imports more than the check path does (no pygls); the
server (`primdsl.lsp.server`) turns these records into protocol messages. How names are
told apart: docs/editor.md, "The symbol index".
"""
from __future__ import annotations

import re
from dataclasses import field

from ..records import record

# the words of the grammar that are keywords (names may not use them, except as `name`)
KEYWORDS = frozenset("""
import task frame plane scene finger face normal param primitive set state transition failure initial
use spec sense at step move to by along touch on hold speed until when then timeout most for or and not
true false start end
""".split())
TOP_KEYWORDS = ("import", "task", "frame", "plane", "scene", "finger", "face", "param", "primitive", "set",
                "state", "transition", "failure", "initial")
ITEM_KEYWORDS = ("use", "set", "spec", "sense", "until", "when", "then", "timeout", "step", "move", "touch", "hold")
MOTION_KEYWORDS = ("move", "touch", "hold")
ACTORS_BUILTIN = ("env", "hand")
AXES = ("x", "y", "z")
MODES = ("p", "f", "i")

_UATOM = r"(?:mN|kN|N|mm|cm|um|min|ms|m|s|deg|rad|rev|kg|g|Hz)(?![A-Za-z0-9_(])"
_UEXP = r"(?:\^-?[0-9]+)?"
_UTERM = rf"(?:{_UATOM}{_UEXP}|\({_UATOM}{_UEXP}(?:[*/]{_UATOM}{_UEXP})*\))"
UNIT_RE = re.compile(rf"{_UTERM}(?:[*/]{_UTERM})*")
_TOKEN = re.compile(r'''(?P<STRING>"(?:[^"\\\n]|\\.)*"?)|(?P<COMMENT>\#[^\n]*)|(?P<NL>\r?\n)|(?P<WS>[ \t\f]+|\\[ \t]*\r?\n)
    |(?P<DIRECTION>[+-][xyz](?![A-Za-z0-9_]))|(?P<NUMBER>(?:[0-9]+\.[0-9]*|\.[0-9]+|[0-9]+)(?:[eE][+-]?[0-9]+)?)
    |(?P<NAME>[A-Za-z_][A-Za-z0-9_]*)|(?P<OP>->|>=|<=|==|!=|[-+*/=<>:;,.(){}\[\]^_])|(?P<OTHER>.)''', re.X)
_ACTION = re.compile(r"([A-Za-z_]*[A-Za-z_])([0-9]*)$")
_AFTER_NAME_BRACKET = re.compile(r"[ \t]*[\[(]")


@record(kw_only=False)
class Token:
    kind: str  # STRING COMMENT NUMBER UNIT DIRECTION NAME KEYWORD ACTION OP OTHER
    text: str
    start: int  # character offsets in the text
    end: int


@record(kw_only=False)
class Symbol:
    kind: str  # param state step failure finger face primitive sensed
    name: str
    scope: str = ""

    def __str__(self) -> str:
        return f"{self.kind} {self.name}"


@record(kw_only=False)
class Occurrence:
    """A name in the text: what it is and whether it is the declaration."""

    start: int
    end: int
    role: str  # "def", "ref", or one of: setting property keyword function builtin axis mode actor
    symbol: Symbol | None = None
    detail: str = ""  # settings: the set block's target; axis/mode: ''


def lex(text: str) -> list[Token]:
    """The tokens of a text: whitespace dropped, newlines kept (NL tokens), comments kept."""
    out: list[Token] = []
    prev_sig: Token | None = None
    pos = 0
    n = len(text)
    while pos < n:
        if prev_sig is not None and (prev_sig.kind == "NUMBER" or prev_sig.text == ")"):
            m = UNIT_RE.match(text, pos)
            if m and m.end() > pos:
                tok = Token("UNIT", m.group(0), pos, m.end())
                out.append(tok)
                prev_sig = tok
                pos = m.end()
                continue
        m = _TOKEN.match(text, pos)
        if m is None:  # pragma: no cover - the pattern matches any character
            break
        kind = m.lastgroup or "OTHER"
        s, e = m.start(), m.end()
        pos = e
        if kind == "WS":
            continue
        if kind == "NAME":
            word = m.group(0)
            if word[0].isupper() and _AFTER_NAME_BRACKET.match(text, e):
                kind = "ACTION"
            elif word in KEYWORDS:
                kind = "KEYWORD"
        tok = Token(kind, m.group(0), s, e)
        out.append(tok)
        if kind not in ("NL", "COMMENT"):
            prev_sig = tok
        else:
            prev_sig = None if kind == "NL" else prev_sig
    return out


def split_action(word: str) -> tuple[str, str]:
    """'Grasp12' -> ('Grasp', '12')."""
    m = _ACTION.match(word)
    return (m.group(1), m.group(2)) if m else (word, "")


@record(frozen=False, kw_only=False)
class Index:
    """The names of one text (see the module docstring), sorted by where they begin."""

    text: str
    path: str
    tokens: list[Token] = field(default_factory=list)
    occurrences: list[Occurrence] = field(default_factory=list)
    #: symbol -> its declarations' (start, end) in this text
    definitions: dict[Symbol, list[tuple[int, int]]] = field(default_factory=dict)
    #: (start, end) of each state's, transition's and step's block, with its scope name
    bodies: list[tuple[int, int, str]] = field(default_factory=list)
    _starts: list[int] = field(default_factory=list, repr=False)

    def at(self, offset: int) -> Occurrence | None:
        """The name at a character offset (or ending right at it)."""
        best = None
        for o in self.occurrences:
            if o.start <= offset < o.end:
                return o
            if o.end == offset:
                best = o
        return best

    def token_at(self, offset: int) -> Token | None:
        for t in self.tokens:
            if t.start <= offset < t.end or t.end == offset and t.kind not in ("NL", "OP"):
                return t
            if t.start > offset:
                break
        return None

    def references(self, sym: Symbol, *, declarations: bool = True) -> list[Occurrence]:
        return [o for o in self.occurrences if o.symbol == sym and (declarations or o.role != "def")]

    def scope_at(self, offset: int) -> str:
        """The innermost state or transition (not step) body around an offset: 'state:C', ''."""
        best = ""
        best_len = None
        for s, e, name in self.bodies:
            if s <= offset <= e and name.startswith(("state:", "transition:")) and (best_len is None or e - s < best_len):
                best, best_len = name, e - s
        return best

    def block_at(self, offset: int) -> tuple[str, str] | None:
        """('set', TARGET), ('primitive', NAME), ('spec', ''), ... of the innermost block around an offset."""
        best = None
        best_len = None
        for s, e, name in self.bodies:
            if s < offset < e and (best_len is None or e - s < best_len):
                best, best_len = name, e - s
        if best is None:
            return None
        kind, _, rest = best.partition(":")
        return kind, rest

    def position(self, offset: int) -> tuple[int, int]:
        """(line, character) of an offset, both 0-based, the character in code points."""
        if not self._starts:
            self._starts = [0] + [m.end() for m in re.finditer(r"\n", self.text)]
        from bisect import bisect_right

        k = bisect_right(self._starts, offset) - 1
        return k, offset - self._starts[k]

    def offset(self, line: int, character: int) -> int:
        if not self._starts:
            self.position(0)
        if line >= len(self._starts):
            return len(self.text)
        start = self._starts[line]
        end = self._starts[line + 1] - 1 if line + 1 < len(self._starts) else len(self.text)
        return min(start + character, end)


#: keywords a state, step or failure may be named with (the grammar's `name`)
NAME_WORDS = frozenset(("hold", "touch", "move", "sense", "spec", "step", "scene", "frame", "plane", "normal", "speed"))
_NAMING = ("state", "step", "failure", "->", "then", "initial", "transition")


class _Walker:
    """One pass over the tokens, keeping the statement and block context."""

    def __init__(self, text: str, path: str, known: "Known", tokens: list[Token]) -> None:
        self.idx = Index(text, path, tokens)
        self.known = known
        self.toks = [t for t in tokens if t.kind != "COMMENT"]
        self.stack: list[list] = []  # open blocks: [kind, name, offset of '{']
        self.stmt: list[Token] = []  # tokens of the current statement (or block item)
        self.paren: list[list] = []  # open brackets: [kind, argument index]
        self.last_closed = ""

    # ------------------------------------------------------------------ helpers
    def add(self, tok: Token, role: str, sym: Symbol | None = None, detail: str = "", start: int | None = None,
            end: int | None = None) -> None:
        s = tok.start if start is None else start
        e = tok.end if end is None else end
        self.idx.occurrences.append(Occurrence(s, e, role, sym, detail))
        if role == "def" and sym is not None:
            self.idx.definitions.setdefault(sym, []).append((s, e))

    def body_scope(self) -> str:
        for kind, name, _ in reversed(self.stack):
            if kind in ("state", "transition"):
                return f"{kind}:{name}"
        return ""

    def block(self) -> tuple[str, str] | None:
        return (self.stack[-1][0], self.stack[-1][1]) if self.stack else None

    def resolve(self, name: str, *, target: bool = False) -> Symbol | None:
        """What a bare name refers to here."""
        k = self.known
        if target:
            scope = self.body_scope()
            if name in k.steps.get(scope, ()):
                return Symbol("step", name, scope)
            if name in k.states:
                return Symbol("state", name)
            if name in k.failures:
                return Symbol("failure", name)
            return None
        for kind, table in (("param", k.params), ("sensed", k.sensed), ("finger", k.fingers), ("face", k.faces),
                            ("state", k.states), ("failure", k.failures), ("primitive", k.primitives)):
            if name in table:
                return Symbol(kind, name)
        return None

    def label(self, tok: Token) -> None:
        """`Grasp12`, `Press`, `Search3` (of `Search3.gap`): the primitive, and each digit a face."""
        name, digits = split_action(tok.text)
        if digits and name not in self.known.primitives and tok.text in self.known.primitives:
            name, digits = tok.text, ""  # a declared primitive whose name ends in digits
        cut = tok.start + len(name)
        self.add(tok, "ref", Symbol("primitive", name), end=cut)
        for i, d in enumerate(digits):
            self.add(tok, "ref", Symbol("face", d), start=cut + i, end=cut + i + 1)

    def _open_block(self, tok: Token) -> None:
        st = [t.text for t in self.stmt]
        kind, name = "block", ""
        if st:
            if st[0] in ("state", "step", "primitive", "set") and len(st) > 1:
                kind, name = st[0], st[1]
            elif st[0] == "spec":
                kind = "spec"
            elif st[0] == "transition" and len(st) > 3 and st[2] == "->":
                kind, name = "transition", f"{st[1]}->{st[3]}"
        self.stack.append([kind, name, tok.start])
        self.stmt = []

    # ------------------------------------------------------------------ the walk
    def run(self) -> Index:
        toks = self.toks
        n = len(toks)
        for i, tok in enumerate(toks):
            if tok.kind == "NL" or tok.text == ";":
                if not self.paren:
                    self.stmt = []
                continue
            if tok.text == "{":
                self._open_block(tok)
                self.paren.clear()
                continue
            if tok.text == "}":
                if self.stack:
                    kind, name, s = self.stack.pop()
                    self.idx.bodies.append((s, tok.end, f"{kind}:{name}"))
                self.stmt = []
                self.paren.clear()
                continue
            prev = self.stmt[-1] if self.stmt else None
            if tok.text in ("(", "["):
                if prev is not None and prev.kind == "ACTION":
                    kind = "faces" if tok.text == "[" else "action"
                elif tok.text == "(" and prev is not None and prev.text == "]" and self.last_closed == "faces":
                    kind = "action"
                elif tok.text == "(" and prev is not None and prev.kind == "NAME":
                    kind = "call:" + prev.text
                else:
                    kind = "group"
                self.paren.append([kind, 0])
                self.stmt.append(tok)
                continue
            if tok.text in (")", "]"):
                if self.paren:
                    self.last_closed = self.paren.pop()[0]
                self.stmt.append(tok)
                continue
            if tok.text == "," and self.paren:
                self.paren[-1][1] += 1
            nxt = toks[i + 1] if i + 1 < n else None
            self._token(tok, prev, nxt)
            self.stmt.append(tok)
        for kind, name, s in self.stack:  # blocks a half-typed file left open run past its end
            self.idx.bodies.append((s, len(self.idx.text) + 1, f"{kind}:{name}"))
        return self.idx

    def _token(self, tok: Token, prev: Token | None, nxt: Token | None) -> None:
        block = self.block()
        paren = self.paren[-1] if self.paren else None
        p = prev.text if prev is not None else None
        first = self.stmt[0].text if self.stmt else None
        if tok.kind == "ACTION":
            self.label(tok)
            return
        if tok.kind == "KEYWORD":
            if tok.text in NAME_WORDS and p in _NAMING:
                pass  # a name spelt like a keyword: `step hold`
            elif nxt is not None and nxt.text == "=" and block is not None and block[0] in ("set", "primitive"):
                self.add(tok, "setting" if block[0] == "set" else "property", detail=block[1])
                return
            else:
                self.add(tok, "keyword")
                return
        if tok.kind == "NUMBER":
            if p == "face" and len(self.stmt) == 1:
                self.add(tok, "def", Symbol("face", tok.text))
            elif p == "on" or paren is not None and (paren[0] == "faces" or paren == ["call:force", 1]):
                self.add(tok, "ref", Symbol("face", tok.text))
            return
        if tok.kind not in ("NAME", "KEYWORD"):
            return
        name = tok.text
        # declarations, after their keyword
        if p in ("param", "finger", "failure", "primitive", "state", "step", "sense", "face", "task") and len(self.stmt) == 1:
            if p == "task":
                self.add(tok, "task")
                return
            kind = "sensed" if p == "sense" else p
            self.add(tok, "def", Symbol(kind, name, self.body_scope() if p == "step" else ""))
            return
        if p in MOTION_KEYWORDS and len(self.stmt) == 1:
            if name in ACTORS_BUILTIN:
                self.add(tok, "actor")
            else:
                self.add(tok, "ref", Symbol("finger", name))
            return
        if p == "on":
            self.add(tok, "ref", Symbol("face", name))
            return
        if first == "transition" and (p == "transition" and len(self.stmt) == 1 or p == "->" and len(self.stmt) == 3):
            self.add(tok, "ref", Symbol("state", name))
            return
        if p in ("->", "then", "initial"):
            sym = self.resolve(name, target=True)
            self.add(tok, "ref", sym or Symbol("state" if p == "initial" else "failure", name))
            return
        if p == "set" and len(self.stmt) == 1:
            self.label(tok)
            return
        if paren is not None and paren[0] == "action":
            if name in ACTORS_BUILTIN:
                self.add(tok, "actor")
            else:
                self.add(tok, "ref", Symbol("finger", name))
            return
        if paren is not None and paren[0] == "faces":
            self.add(tok, "ref", Symbol("face", name))
            return
        if nxt is not None and nxt.text == "=":
            if block is not None and block[0] in ("set", "primitive") and paren is None:
                self.add(tok, "setting" if block[0] == "set" else "property", detail=block[1])
                return
            if paren is not None and paren[0] == "call:i":
                self.add(tok, "setting", detail="impedance")
                return
        if block is not None and block[0] == "spec" and paren is None:
            if nxt is not None and nxt.text == ":":
                self.add(tok, "ref", Symbol("finger", name))
                return
            if name in AXES and p in (":", ","):
                self.add(tok, "axis")
                return
            if name in MODES and p in AXES:
                self.add(tok, "mode")
                return
        if p == ".":
            self.add(tok, "property")
            return
        if nxt is not None and nxt.text == "(" and name in self.known.functions:
            self.add(tok, "function")
            return
        if nxt is not None and nxt.text == "." and name[:1].isupper() and split_action(name)[0] in self.known.primitives:
            self.label(tok)
            return
        if name in self.known.builtins or name in ACTORS_BUILTIN:
            self.add(tok, "builtin")
            return
        if first in ("plane", "scene") and len(self.stmt) == 1:
            return
        if block is not None and block[0] == "primitive" and p == "=":
            return  # motion = line, lowers = press
        sym = self.resolve(name)
        if sym is not None:
            self.add(tok, "ref", sym)


@record(frozen=False, kw_only=False)
class Known:
    """The names a file declares and imports (from its parse), for resolving uses."""

    params: set[str] = field(default_factory=set)
    sensed: set[str] = field(default_factory=set)
    fingers: set[str] = field(default_factory=set)
    faces: set[str] = field(default_factory=set)
    states: set[str] = field(default_factory=set)
    failures: set[str] = field(default_factory=set)
    primitives: set[str] = field(default_factory=set)
    steps: dict[str, set[str]] = field(default_factory=dict)
    functions: frozenset[str] = frozenset()
    builtins: frozenset[str] = frozenset()


_DECL = re.compile(r"^[ \t]*(param|finger|failure|primitive|state|face|sense)[ \t]+([A-Za-z_][A-Za-z0-9_]*|[0-9]+)", re.M)


def known_names(text: str, doc=None) -> Known:
    """The declared names: from the lexed declarations of the text (so a half-typed file
    has them) and, when given, the document's scope (the imports' primitives and params)."""
    from ..passes.exprs import BUILTIN_VALUES, FUNCTIONS
    from ..primitives import BUILTINS

    k = Known(functions=frozenset(FUNCTIONS), builtins=frozenset(BUILTIN_VALUES))
    k.primitives.update(BUILTINS)
    tables = {"param": k.params, "finger": k.fingers, "failure": k.failures, "primitive": k.primitives,
              "state": k.states, "face": k.faces, "sense": k.sensed}
    for m in _DECL.finditer(text):
        tables[m.group(1)].add(m.group(2))
    scope = getattr(doc, "scope", None)
    if scope is not None:
        k.params.update(scope.params)
        k.primitives.update(scope.primitives)
        k.fingers.update(scope.fingers)
        k.faces.update(scope.faces)
        k.states.update(scope.states)
        k.failures.update(scope.failures)
        k.sensed.update(scope.sensed)
    task = getattr(doc, "task", None)
    if task is not None:
        for body in (*task.states, *task.transitions):
            key = f"state:{body.name}" if hasattr(body, "name") else f"transition:{body.source}->{body.target}"
            k.steps.setdefault(key, set()).update(s.name for s in body.steps if s.name)
    return k


def build_index(text: str, path: str = "<string>", doc=None) -> Index:
    """The index of a text; `doc` (its loaded `Document`, if any) adds what it imports."""
    known = known_names(text, doc)
    tokens = lex(text)
    first = _Walker(text, path, known, tokens).run()
    # a second walk knows every step declared (a `-> found_x` may come before `step found_x`)
    for sym in first.definitions:
        if sym.kind == "step":
            known.steps.setdefault(sym.scope, set()).add(sym.name)
    idx = _Walker(text, path, known, tokens).run()
    idx.occurrences.sort(key=lambda o: o.start)
    return idx
