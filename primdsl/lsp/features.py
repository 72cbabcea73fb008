"""What the language server answers, as plain data (character offsets, Markdown, names).

`Analysis(text, path)` loads a text as `primdsl check` does (`primdsl.loads`: parse,
imports, every check pass) and answers every request the server serves from it: the
diagnostics, hover, completion, definition, references, highlights, rename, formatting,
symbols, folding, semantic tokens and code actions. Positions here are character
offsets into the text; `primdsl.lsp.server` converts them to the protocol's lines and
UTF-16 columns. Nothing here imports pygls, numpy, mujoco or matplotlib.
"""
from __future__ import annotations

import re
from pathlib import Path

from .. import ir
from ..diagnostics import Diagnostic
from ..primitives import BUILTINS, DECL_PROPS, PrimitiveDef
from ..records import record
from .index import (ACTORS_BUILTIN, ITEM_KEYWORDS, KEYWORDS, TOP_KEYWORDS, Index, Occurrence, Symbol, build_index,
                    split_action)

#: what a keyword means, for hover (docs/language.md has the whole story)
KEYWORD_DOCS = {
    "import": "`import \"michelman\"`: primitives and parameters of a library (shipped, or a file relative to this one)",
    "task": "`task NAME \"what it does\"`: the task's name; every file begins with it",
    "frame": "`frame \"...\"`: where the task frame's origin and axes are",
    "plane": "`plane xz`: the plane the task moves in",
    "scene": "`scene NAME`: the simulation scene `primdsl run` uses",
    "initial": "`initial STATE`: the state the program starts in (default: the first)",
    "finger": "`finger NAME \"...\"`: a task finger (mapped to a real hand's finger by the analysis)",
    "face": "`face ID \"...\" normal (x, y, z)`: a task face of the object, with its outward normal",
    "param": "`param NAME = VALUE \"...\"`: a named value with its unit",
    "primitive": "`primitive NAME { ... }`: a new primitive: its properties and the lowering it uses",
    "set": "`set TARGET { name = value }`: settings of a primitive (top level: every use) or of an action of the state",
    "state": "`state NAME \"...\" { ... }`: an action state: its functional finger isolation form, settings, steps, guards",
    "transition": "`transition A -> B { ... }`: the subsidiary action between two action states",
    "failure": "`failure NAME \"...\"`: a failure state: the program ends there",
    "use": "`use N`: which alternative ('or') of the isolation form runs",
    "spec": "`spec { FINGER: x p, y f(...), z i(...) }`: Michelman's hybrid position/force table, per finger and axis",
    "sense": "`sense NAME = EXPR [at start]`: a value sensed while running, usable later",
    "step": "`step NAME \"...\" { ... }`: motions that run together until done or a guard fires",
    "move": "`move WHO to|by POINT` or `along DIRECTION`: a position-controlled motion of a finger or the hand",
    "touch": "`touch FINGER on FACE`: a guarded move along the face's inward normal until contact",
    "hold": "`hold FINGER until ...`: keep position",
    "until": "`until COND`: the step (or state) is done when it holds",
    "when": "`when COND -> TARGET`: leave for a step, state or failure when it holds",
    "then": "`then TARGET`: where to go when the step is done, instead of the next step",
    "timeout": "`timeout DURATION [-> TARGET]`: give up after this long (default target: the failure timeout)",
    "or": "`or`: separates alternative descriptions of one action state (in a condition: either holds)",
    "and": "`and`: both conditions hold",
    "not": "`not`: the condition does not hold",
    "for": "`COND for DURATION`: true once it has held this long",
    "speed": "`speed VALUE`: the speed of a motion",
}

RENAMABLE = ("param", "state", "failure", "step", "sensed", "finger")
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")


@record(kw_only=False)
class Range:
    """A range of a file: 0-based (line, character) at both ends, characters in code points."""

    path: str
    line: int
    col: int
    end_line: int
    end_col: int


@record(kw_only=False)
class Location:
    path: str
    start: int  # offsets in that file's text
    end: int
    text: str  # that file's text (for converting the offsets)


@record(kw_only=False)
class Completion:
    label: str
    kind: str  # keyword primitive finger face param state step failure setting unit function value property
    detail: str = ""
    doc: str = ""
    insert: str | None = None  # a snippet when it has $1
    sort: str = ""


@record(kw_only=False)
class Edit:
    start: int
    end: int
    new_text: str


@record(kw_only=False)
class CodeAction:
    title: str
    diagnostic: Diagnostic
    edits: tuple[Edit, ...]


@record(kw_only=False)
class DocSymbol:
    name: str
    kind: str  # state transition step param failure finger face primitive
    detail: str
    start: int
    end: int
    sel_start: int
    sel_end: int
    children: tuple["DocSymbol", ...] = ()


def span_range(span) -> Range:
    """A diagnostic's `Span` (1-based, end exclusive) as a 0-based `Range`."""
    return Range(span.file, span.line - 1, span.col - 1, span.end_line - 1, span.end_col - 1)


def real_path(display: str) -> str:
    """The file behind a path diagnostics print: `<primdsl>/michelman.prim` is shipped with primdsl."""
    if display.startswith("<primdsl>/"):
        return str(Path(__file__).resolve().parents[1] / "stdlib" / display[len("<primdsl>/"):])
    return display


def _fmt_number(v: float) -> str:
    return f"{v:.6g}"


def default_text(spec) -> str:
    """A lowering parameter's default in the language's units: '1 N', '(20, 200, 200) N/m'."""
    from .. import units as U

    d = spec.default
    if d is None:
        return "none (required or derived)"
    if isinstance(d, bool):
        return "true" if d else "false"
    if isinstance(d, (int, float)) and spec.dim is not None and spec.kind == "quantity":
        unit = U.unit_of(spec.dim)
        return f"{_fmt_number(U.from_si(float(d), spec.dim))} {unit}".strip()
    if isinstance(d, tuple) and spec.dim is not None:
        unit = U.unit_of(spec.dim)
        return "(" + ", ".join(_fmt_number(U.from_si(float(x), spec.dim)) for x in d) + f") {unit}".rstrip()
    return str(d)


class Analysis:
    """One version of one open file, loaded and checked; the index is built on first use."""

    def __init__(self, text: str, path: str, previous: "Analysis | None" = None) -> None:
        from ..api import loads

        self.text = text
        self.path = path
        self.doc = loads(text, path)
        self._index: Index | None = None
        self._lib_index: dict[str, Index] = {}
        # the last version that checked clean: Table I and the finger columns come from it
        self.last_ok = self.doc if self.doc.ok else (previous.last_ok if previous is not None else None)
        self._table = None

    # ------------------------------------------------------------------ basics
    @property
    def index(self) -> Index:
        if self._index is None:
            self._index = build_index(self.text, self.path, self.doc)
        return self._index

    @property
    def scope(self):
        return self.doc.scope

    def primitive(self, name: str) -> PrimitiveDef | None:
        if self.scope is not None and name in self.scope.primitives:
            return self.scope.primitives[name]
        return BUILTINS.get(name)

    def table(self):
        if self._table is None and self.last_ok is not None:
            from ..analysis import table_one

            try:
                self._table = table_one(self.last_ok)
            except Exception:  # the analysis refuses a task it cannot tabulate: no row to show
                self._table = False
        return self._table or None

    def slice(self, span) -> str:
        """The text of a span of this file ('' for another file's span)."""
        if span is None or span.file != self.path:
            return ""
        return self.text[self.index.offset(span.line - 1, span.col - 1):self.index.offset(span.end_line - 1, span.end_col - 1)]

    def line_of(self, offset: int) -> int:
        return self.index.position(offset)[0] + 1

    # ------------------------------------------------------------------ diagnostics
    def diagnostics(self) -> list[tuple[Diagnostic, Range, list[tuple[Range, str]]]]:
        """Every diagnostic of the file with its range here and its notes' ranges.

        A diagnostic in an imported file is shown at the import statement (the note
        points at the library's line)."""
        out = []
        imports = [i for i in (self.doc.task.imports if self.doc.task else ()) if i.span is not None]
        for d in self.doc.diagnostics:
            notes = [(span_range(n.span), n.message) for n in d.notes if n.span is not None]
            if d.span is None:
                rng = Range(self.path, 0, 0, 0, 0)
            elif d.span.file == self.path:
                rng = span_range(d.span)
            else:
                notes.insert(0, (span_range(d.span), d.message))
                rng = span_range(imports[0].span) if imports else Range(self.path, 0, 0, 0, 0)
            out.append((d, rng, notes))
        return out

    # ------------------------------------------------------------------ hover
    def hover(self, offset: int) -> tuple[str, int, int] | None:
        occ = self.index.at(offset)
        if occ is None:
            tok = self.index.token_at(offset)
            if tok is not None and tok.kind == "UNIT":
                return self._hover_unit(tok.text), tok.start, tok.end
            return None
        text = None
        if occ.symbol is not None:
            text = self._hover_symbol(occ.symbol, occ)
        elif occ.role == "keyword":
            text = KEYWORD_DOCS.get(self.text[occ.start:occ.end])
        elif occ.role == "setting":
            text = self._hover_setting(occ)
        elif occ.role == "property":
            name = self.text[occ.start:occ.end]
            base = re.search(r"([A-Za-z_][A-Za-z0-9_]*)\s*(\))?\s*\.\s*$", self.text[max(0, occ.start - 80):occ.start])
            if base is not None and base.group(2) is None and self.primitive(split_action(base.group(1))[0]):
                prim = self.primitive(split_action(base.group(1))[0])
                kind = prim.lowers.results.get(name)
                what = {"bool": "a condition (true or false)", "number": "a number"}.get(kind or "", f"a {kind}")
                text = (f"**{base.group(1)}.{name}**: {what}, a result of {prim.name}" if kind else
                        f"**{base.group(1)}.{name}**: not a result of {prim.name} (its results: "
                        f"{', '.join(prim.lowers.results) or 'none'})")
            elif base is not None and name in ("x", "y", "z", "norm"):
                text = f"**.{name}**: " + ("the length of the vector" if name == "norm" else f"its {name} component")
            elif name in DECL_PROPS:
                text = f"**{name}**: a property of a primitive declaration ({DECL_PROPS[name]})"
        elif occ.role == "function":
            from ..passes.exprs import FUNCTIONS

            name = self.text[occ.start:occ.end]
            text = f"**{name}**({FUNCTIONS[name].split(' -> ')[0]}) → {FUNCTIONS[name].split(' -> ', 1)[-1]}"
        elif occ.role == "builtin":
            name = self.text[occ.start:occ.end]
            text = {"elapsed": "**elapsed**: seconds since the step (or state) began",
                    "env": "**env**: the environment as an actor (a table, a wall)",
                    "hand": "**hand**: the whole hand, moved by the arm"}.get(name)
        elif occ.role == "actor":
            name = self.text[occ.start:occ.end]
            text = {"env": "**env**: the environment as an actor (a table, a wall)",
                    "hand": "**hand**: the whole hand, moved by the arm"}.get(name)
        if not text:
            return None
        return text, occ.start, occ.end

    def _hover_unit(self, unit: str) -> str:
        from .. import units as U

        try:
            u = U.parse_unit(unit)
        except Exception:
            return f"unit `{unit}`"
        return f"unit `{unit}`: {U.describe(u.dim)}, 1 {unit} = {u.scale:g} SI"

    def _uses(self, sym: Symbol) -> str:
        refs = self.index.references(sym, declarations=False)
        if not refs:
            return "not used in this file"
        where = []
        for o in refs:
            body = self.index.scope_at(o.start)
            line = self.line_of(o.start)
            where.append(f"line {line}" + (f" ({body.replace(':', ' ', 1)})" if body else ""))
        uniq = list(dict.fromkeys(where))
        more = f", and {len(uniq) - 8} more" if len(uniq) > 8 else ""
        return f"used {len(refs)} time{'s' if len(refs) != 1 else ''}: " + ", ".join(uniq[:8]) + more

    def _hover_symbol(self, sym: Symbol, occ: Occurrence) -> str | None:
        task = self.doc.task
        scope = self.scope
        if sym.kind == "primitive":
            prim = self.primitive(sym.name)
            if prim is None:
                return None
            return self.primitive_markdown(prim) + self._settings_of(prim.name)
        if sym.kind == "param":
            p = scope.params.get(sym.name) if scope is not None else None
            if p is None and task is not None:
                p = next((x for x in task.params if x.name == sym.name), None)
            if p is None:
                return None
            value = self.slice(p.value.span) if p.value.span and p.value.span.file == self.path else _expr_text(p.value)
            head = f"**param {p.name}** = `{value}`"
            if p.span is not None and p.span.file != self.path:
                head += f" (from {Path(p.span.file).name})"
            parts = [head]
            if p.description:
                parts.append(p.description)
            parts.append(self._uses(sym))
            return "\n\n".join(parts)
        if sym.kind == "face":
            f = scope.faces.get(sym.name) if scope is not None else None
            if f is None and task is not None:
                f = next((x for x in task.faces if x.id == sym.name), None)
            if f is None:
                return f"**face {sym.name}**: not declared"
            normal = self.slice(f.normal.span) or _expr_text(f.normal)
            return f"**face {f.id}**" + (f": {f.description}" if f.description else "") + f"\n\nnormal `{normal}`"
        if sym.kind == "finger":
            f = scope.fingers.get(sym.name) if scope is not None else None
            if f is None and task is not None:
                f = next((x for x in task.fingers if x.name == sym.name), None)
            if f is None:
                return f"**finger {sym.name}**: not declared"
            parts = [f"**finger {f.name}**" + (f": {f.description}" if f.description else "")]
            table = self.table()
            if table is not None and f.name in table.fingers:
                acts = [f"{r.state}: {', '.join(r.cells.get(f.name, ()))}" for r in table.rows if r.cells.get(f.name)]
                parts.append("Table I: " + ("; ".join(acts) if acts else "no primitive action"))
            return "\n\n".join(parts)
        if sym.kind == "state":
            s = task.state(sym.name) if task is not None else None
            if s is None:
                return f"**state {sym.name}**: not declared"
            parts = [f"**state {s.name}**" + (f": {s.description}" if s.description else "")]
            if s.isolation is not None:
                parts.append(f"`{s.isolation}`")
            table = self.table()
            row = next((r for r in table.rows if r.state == s.name), None) if table is not None else None
            if row is not None:
                cells = " | ".join(f"{f}: {', '.join(row.cells.get(f, ())) or 'none'}" for f in table.fingers)
                lines = [f"Table I row: {cells}"]
                if row.form and row.alternatives > 1:
                    lines.append(f"uses `{row.form}` ({row.why})")
                if row.constraint:
                    lines.append(f"constraint state {row.constraint}: {row.constraint_why}")
                parts.append("\n\n".join(lines))
            return "\n\n".join(parts)
        if sym.kind == "failure":
            f = scope.failures.get(sym.name) if scope is not None else None
            if f is None and task is not None:
                f = next((x for x in task.failures if x.name == sym.name), None)
            if f is None:
                return f"**failure {sym.name}**: not declared" if sym.name != "timeout" else "**timeout**: the failure a timeout leads to"
            return f"**failure {f.name}**" + (f": {f.description}" if f.description else "") + "\n\n" + self._uses(sym)
        if sym.kind == "step":
            kind, _, owner = sym.scope.partition(":")
            body = None
            if task is not None:
                if kind == "state":
                    body = task.state(owner)
                else:
                    body = next((t for t in task.transitions if f"{t.source}->{t.target}" == owner), None)
            st = next((x for x in body.steps if x.name == sym.name), None) if body is not None else None
            desc = f": {st.description}" if st is not None and st.description else ""
            return f"**step {sym.name}** of {kind} {owner}{desc}"
        if sym.kind == "sensed":
            s = scope.sensed.get(sym.name) if scope is not None else None
            if s is None:
                return None
            return f"**sensed {s.name}** = `{self.slice(s.value.span) or _expr_text(s.value)}` (at {s.at} of its step or state)\n\n" + self._uses(sym)
        return None

    def _settings_of(self, prim: str) -> str:
        """What the file's `set` blocks give a primitive: the task's and each state's."""
        task = self.doc.task
        if task is None:
            return ""
        found = []
        bodies = [("", task.settings)] + [(f" in state {st.name}", st.settings) for st in task.states]
        for where, settings in bodies:
            for st in settings:
                if split_action(st.target.split("[")[0])[0] != prim or not st.values:
                    continue
                values = ", ".join(f"`{a.name} = {self.slice(a.value.span) or _expr_text(a.value)}`" for a in st.values)
                line = f" (line {st.span.line})" if st.span is not None and st.span.file == self.path else ""
                found.append(f"- `set {st.target}`{where}{line}: {values}")
        return ("\n\nThis file sets:\n" + "\n".join(found)) if found else ""

    def primitive_markdown(self, p: PrimitiveDef) -> str:
        low = p.lowers
        actors = (f"{p.min_actors}" if p.max_actors == p.min_actors else
                  f"{p.min_actors} or more" if p.max_actors is None else f"{p.min_actors} to {p.max_actors}")
        origin = "built-in primitive" if p.builtin else (
            f"declared in {Path(p.span.file).name} line {p.span.line}" if p.span is not None else "declared primitive")
        lines = [f"**{p.name}**: {origin}", p.description or "", "",
                 "| property | |", "|---|---|",
                 f"| needs force information (a force sensor) | {'yes' if p.needs_force else 'no'} |",
                 f"| DOF of a moving finger | {p.dof} ({p.motion}) |",
                 f"| the arm can do it (the finger may be fixed) | {'yes' if p.arm else 'no'} |",
                 f"| `env` may be its actor | {'yes' if p.env else 'no'} |",
                 f"| one fixed and one moving finger suffice | {'yes' if p.one_way else 'no'} |",
                 f"| actors | {actors} |",
                 "", f"Lowering **{low.name}**: {low.doc}"]
        if low.params:
            lines += ["", "| parameter | default | |", "|---|---|---|"]
            for spec in low.params:
                d = p.defaults.get(spec.name)
                dtext = _expr_text(d) if d is not None else default_text(spec)
                lines.append(f"| `{spec.name}` | {dtext} | {spec.doc} |")
        if low.results:
            lines += ["", f"Results (e.g. `{p.name}1.{next(iter(low.results))}`): "
                      + ", ".join(f"`{k}` ({v})" for k, v in low.results.items())]
        return "\n".join(lines)

    def _set_target_prim(self, target: str) -> PrimitiveDef | None:
        name, _ = split_action(target.split("[")[0])
        return self.primitive(name) or self.primitive(target)

    def _hover_setting(self, occ: Occurrence) -> str | None:
        name = self.text[occ.start:occ.end]
        if occ.detail == "impedance":
            return f"**{name}**: an impedance parameter of this axis"
        prim = self._set_target_prim(occ.detail)
        if prim is None:
            return None
        spec = prim.lowers.param(name)
        if spec is None:
            return f"`{name}` is not a parameter of {prim.name} (lowering {prim.lowering})"
        return (f"**{name}** of {prim.name} ({spec.describe()})\n\n{spec.doc}\n\ndefault: {default_text(spec)}")

    # ------------------------------------------------------------------ completion
    def completions(self, offset: int) -> list[Completion]:
        text = self.text
        line_start = text.rfind("\n", 0, offset) + 1
        before = text[line_start:offset]
        m = re.search(r"[A-Za-z_][A-Za-z0-9_]*$", before)
        word = m.group(0) if m else ""
        head = before[: len(before) - len(word)]
        block = self.index.block_at(offset)
        stripped = head.strip()
        words = head.split()
        last = words[-1] if words else ""
        scope = self.index.scope_at(offset)
        if re.search(r"[0-9.]\s+$", head) and re.search(r"(?<![A-Za-z_])[0-9]+\.?[0-9]*\s+$", head):
            return self._units()
        if re.search(r"\)\s+$", head) and re.search(r"\([^()]*,[^()]*\)\s+$", head):
            return self._units() + self._keywords(("speed",))
        if re.search(r"[A-Z][A-Za-z_]*[0-9]*\.$", head):  # Search3.<cursor>
            prim = self.primitive(split_action(head.rstrip(".").split()[-1].split("(")[-1])[0])
            if prim is not None:
                return [Completion(k, "property", v, f"a result of {prim.name}") for k, v in prim.lowers.results.items()]
            return []
        if last in ("move", "touch", "hold") and len(words) == 1:
            return self._fingers(hand=True)
        if last == "on":
            return self._faces()
        if last in ("->", "then", "initial") or stripped.startswith("transition") and len(words) in (1, 3):
            if stripped.startswith("transition"):
                return self._states()
            return self._targets(scope)
        if re.search(r"[A-Z][A-Za-z_]*[0-9]*(\[[^\]]*\])?\([^)]*$", head):  # inside Press1( ... )
            return self._fingers(env=True)
        if last == "set" and len(words) == 1:
            return self._primitive_labels(snippet=False, for_set=True)
        if block is not None and block[0] in ("set", "primitive") and not stripped:
            return self._settings(block)
        if block is not None and block[0] in ("state", "transition", "step") and not stripped:
            items = self._keywords(ITEM_KEYWORDS)
            if block[0] == "state":
                items += self._primitive_labels(snippet=True)
            return items
        if block is None and not stripped:
            return self._keywords(TOP_KEYWORDS)
        # an expression
        return self._values() + self._functions() + self._fingers()

    def _keywords(self, words) -> list[Completion]:
        return [Completion(w, "keyword", sort="2" + w) for w in words]

    def _units(self) -> list[Completion]:
        from .. import units as U

        out = []
        for dim, (what, unit) in U.DIMENSION_NAMES.items():
            if unit:
                out.append(Completion(unit, "unit", what, sort="0" + unit))
        for atom in ("mN", "kN", "m", "cm", "um", "ms", "min", "rad", "rev", "kg", "N/m", "N/(m/s)"):
            if not any(c.label == atom for c in out):
                out.append(Completion(atom, "unit", U.describe(U.parse_unit(atom).dim), sort="1" + atom))
        return out

    def _fingers(self, *, hand: bool = False, env: bool = False) -> list[Completion]:
        out = []
        if self.scope is not None:
            for f in self.scope.fingers.values():
                out.append(Completion(f.name, "finger", "finger", f.description or ""))
        if hand:
            out.append(Completion("hand", "finger", "the whole hand (the arm moves it)"))
        if env:
            out.append(Completion("env", "finger", "the environment"))
        return out

    def _faces(self) -> list[Completion]:
        if self.scope is None:
            return []
        return [Completion(f.id, "face", "face", f.description or "") for f in self.scope.faces.values()]

    def _declared(self, kind: str) -> list[Completion]:
        """The states (or failures) the text declares: from the index, so that a statement the
        parser dropped still counts; descriptions from the parse."""
        task = self.doc.task
        nodes = {n.name: n for n in ((task.states if kind == "state" else task.failures) if task else ())}
        names = dict.fromkeys([*nodes, *(s.name for s in self.index.definitions if s.kind == kind)])
        return [Completion(n, kind, kind, (nodes[n].description or "") if n in nodes else "") for n in names]

    def _states(self) -> list[Completion]:
        return self._declared("state")

    def _targets(self, scope: str) -> list[Completion]:
        out = []
        for sym in self.index.definitions:
            if sym.kind == "step" and sym.scope == scope:
                out.append(Completion(sym.name, "step", f"step of {scope.replace(':', ' ', 1)}", sort="0" + sym.name))
        return out + self._states() + self._declared("failure")

    def _primitive_labels(self, *, snippet: bool, for_set: bool = False) -> list[Completion]:
        faces = [f for f in (self.scope.faces if self.scope is not None else {}) if f.isdigit() and len(f) == 1]
        prims = self.scope.primitives if self.scope is not None else BUILTINS
        out = []
        for p in prims.values():
            doc = self.primitive_markdown(p)
            if for_set:
                out.append(Completion(p.name, "primitive", "every " + p.name, doc, sort="0" + p.name))
            labels = [p.name + f for f in faces]
            if p.min_actors >= 2 or p.lowering == "grasp":
                labels += [p.name + a + b for a in faces for b in faces if a < b]
            for lab in labels:
                ins = f"{lab}($1)" if snippet else lab
                out.append(Completion(lab, "primitive", p.description, doc, insert=ins, sort="1" + lab))
        return out

    def _settings(self, block: tuple[str, str]) -> list[Completion]:
        kind, target = block
        out = []
        if kind == "primitive":
            for name, k in DECL_PROPS.items():
                out.append(Completion(name, "property", k, insert=f"{name} = ", sort="0" + name))
            decl = self.primitive(target)
            low = decl.lowers if decl is not None else None
        else:
            prim = self._set_target_prim(target)
            low = prim.lowers if prim is not None else None
        for spec in (low.params if low is not None else ()):
            out.append(Completion(spec.name, "setting", f"= {default_text(spec)}", f"{spec.doc} ({spec.describe()})",
                                  insert=f"{spec.name} = ", sort="1" + spec.name))
        return out

    def _values(self) -> list[Completion]:
        out = []
        if self.scope is not None:
            for p in self.scope.params.values():
                out.append(Completion(p.name, "param", self.slice(p.value.span) or _expr_text(p.value), p.description or "",
                                      sort="0" + p.name))
            for s in self.scope.sensed.values():
                out.append(Completion(s.name, "value", "sensed", sort="0" + s.name))
        out.append(Completion("elapsed", "value", "seconds since the step began", sort="1elapsed"))
        return out

    def _functions(self) -> list[Completion]:
        from ..passes.exprs import FUNCTIONS

        return [Completion(f, "function", doc, insert=f"{f}($1)", sort="1" + f) for f, doc in FUNCTIONS.items()]

    # ------------------------------------------------------------------ navigation
    def symbol_at(self, offset: int) -> tuple[Symbol, Occurrence] | None:
        occ = self.index.at(offset)
        if occ is None or occ.symbol is None:
            return None
        return occ.symbol, occ

    def definition(self, offset: int) -> list[Location]:
        found = self.symbol_at(offset)
        if found is None:
            return []
        sym, _ = found
        here = self.index.definitions.get(sym, [])
        if here:
            return [Location(self.path, s, e, self.text) for s, e in here]
        # an imported primitive or parameter: its declaration in the library
        for path, src in self.doc.sources.items():
            if path == self.path:
                continue
            idx = self._lib_index.get(path)
            if idx is None:
                idx = self._lib_index[path] = build_index(src.text, path)
            for s, e in idx.definitions.get(sym, []):
                return [Location(real_path(path), s, e, src.text)]
        return []

    def references(self, offset: int, include_declaration: bool = True) -> list[Location]:
        found = self.symbol_at(offset)
        if found is None:
            return []
        return [Location(self.path, o.start, o.end, self.text)
                for o in self.index.references(found[0], declarations=include_declaration)]

    def prepare_rename(self, offset: int) -> tuple[int, int] | str:
        found = self.symbol_at(offset)
        if found is None:
            return "nothing to rename here"
        sym, occ = found
        if sym.kind not in RENAMABLE:
            return f"a {sym.kind} cannot be renamed"
        if sym not in self.index.definitions:
            return f"{sym} is not declared in this file"
        return occ.start, occ.end

    def rename(self, offset: int, new_name: str) -> list[Edit] | str:
        """The edits of a rename, or why it cannot be done."""
        got = self.prepare_rename(offset)
        if isinstance(got, str):
            return got
        sym, _ = self.symbol_at(offset)  # type: ignore[misc]
        if not _IDENT.match(new_name) or new_name in KEYWORDS or new_name in ACTORS_BUILTIN:
            return f"'{new_name}' is not a name the language allows here"
        clash = [s for s in self.index.definitions if s.name == new_name and (s.kind != "step" or s.scope == sym.scope)]
        if clash and clash[0] != sym:
            return f"'{new_name}' is already the name of {clash[0]}"
        return [Edit(o.start, o.end, new_name) for o in self.index.references(sym)]

    def highlights(self, offset: int) -> list[tuple[int, int, bool]]:
        """(start, end, is the declaration) of every occurrence of the symbol at an offset."""
        found = self.symbol_at(offset)
        if found is None:
            return []
        return [(o.start, o.end, o.role == "def") for o in self.index.references(found[0])]

    def folding_ranges(self) -> list[tuple[int, int, str]]:
        """(first line, last line, kind) of every block over more than one line, and of runs of
        comment lines; 0-based lines, the block's closing brace left visible."""
        idx = self.index
        out = []
        for s, e, _ in idx.bodies:
            a, b = idx.position(s)[0], idx.position(max(s, e - 1))[0]
            if b - 1 > a:
                out.append((a, b - 1, "region"))
        run: list[int] = []
        for t in idx.tokens:
            if t.kind != "COMMENT":
                continue
            line = idx.position(t.start)[0]
            if not idx.text[idx.offset(line, 0):t.start].strip():
                if run and line == run[-1] + 1:
                    run.append(line)
                else:
                    if len(run) > 1:
                        out.append((run[0], run[-1], "comment"))
                    run = [line]
        if len(run) > 1:
            out.append((run[0], run[-1], "comment"))
        return sorted(out)

    # ------------------------------------------------------------------ formatting
    def formatted(self) -> tuple[str | None, str]:
        """(the text as `primdsl fmt` would write it, '') or (None, why fmt refuses the file)."""
        from ..formatter import Unprintable, canonical_order, format_task
        from ..loader import load_text

        doc = load_text(self.text, self.path, check=False)
        if not doc.parsed or doc.task is None:
            return None, "it does not parse"
        try:
            out = format_task(doc.task, doc.comments, doc.blank_lines)
        except Unprintable as exc:
            return None, f"cannot print it: {exc}"
        again = load_text(out, self.path, check=False)
        if not again.parsed or again.task != canonical_order(doc.task):
            return None, "internal error: the formatted text would not read back the same (please report it)"
        return out, ""

    # ------------------------------------------------------------------ symbols
    def symbols(self) -> list[DocSymbol]:
        task = self.doc.task
        if task is None:
            return []
        idx = self.index
        out: list[DocSymbol] = []

        def node_range(node) -> tuple[int, int] | None:
            sp = node.span
            if sp is None or sp.file != self.path:
                return None
            return idx.offset(sp.line - 1, sp.col - 1), idx.offset(sp.end_line - 1, sp.end_col - 1)

        def sel(sym: Symbol, rng: tuple[int, int]) -> tuple[int, int]:
            for s, e in idx.definitions.get(sym, []):
                if rng[0] <= s <= rng[1]:
                    return s, e
            return rng[0], rng[0]

        def steps_of(body, scope: str) -> tuple[DocSymbol, ...]:
            kids = []
            for st in body.steps:
                r = node_range(st)
                if st.name and r:
                    s, e = sel(Symbol("step", st.name, scope), r)
                    kids.append(DocSymbol(st.name, "step", st.description or "", *r, s, e))
            return tuple(kids)

        for kind, nodes in (("finger", task.fingers), ("face", task.faces), ("param", task.params),
                            ("primitive", task.primitives)):
            for n in nodes:
                r = node_range(n)
                if r is None:
                    continue
                name = n.id if kind == "face" else n.name
                s, e = sel(Symbol(kind, name), r)
                detail = n.description or ""
                if kind == "param":
                    detail = self.slice(n.value.span) + (f": {n.description}" if n.description else "")
                out.append(DocSymbol(name, kind, detail, *r, s, e))
        for st in task.states:
            r = node_range(st)
            if r is None:
                continue
            s, e = sel(Symbol("state", st.name), r)
            out.append(DocSymbol(st.name, "state", st.description or "", *r, s, e, steps_of(st, f"state:{st.name}")))
        for t in task.transitions:
            r = node_range(t)
            if r is None:
                continue
            out.append(DocSymbol(f"{t.source} -> {t.target}", "transition", t.description or "", *r, r[0], r[0],
                                 steps_of(t, f"transition:{t.source}->{t.target}")))
        for f in task.failures:
            r = node_range(f)
            if r is None:
                continue
            s, e = sel(Symbol("failure", f.name), r)
            out.append(DocSymbol(f.name, "failure", f.description or "", *r, s, e))
        out.sort(key=lambda d: d.start)
        return out

    # ------------------------------------------------------------------ semantic tokens
    def semantic_tokens(self) -> list[tuple[int, int, str, tuple[str, ...]]]:
        """(start, end, type, modifiers) of every token worth a colour, in order."""
        idx = self.index
        by_start = {}
        for o in idx.occurrences:
            by_start.setdefault(o.start, o)
        out = []
        done_until = -1
        kinds = {"param": "variable", "sensed": "variable", "finger": "parameter", "face": "enumMember",
                 "state": "class", "step": "method", "failure": "event", "primitive": "function"}
        roles = {"keyword": "keyword", "setting": "property", "property": "property", "function": "function",
                 "builtin": "variable", "actor": "parameter", "axis": "enumMember", "mode": "keyword", "task": "namespace"}
        occ_list = idx.occurrences
        j = 0
        for t in idx.tokens:
            # every occurrence inside this token (Grasp12: the primitive and two faces)
            inside = []
            while j < len(occ_list) and occ_list[j].start < t.end:
                if occ_list[j].start >= t.start:
                    inside.append(occ_list[j])
                j += 1
            if inside:
                for o in inside:
                    if o.start < done_until:
                        continue
                    if o.symbol is not None:
                        typ = kinds.get(o.symbol.kind)
                        mods = ["declaration"] if o.role == "def" else []
                        if o.symbol.kind == "param":
                            mods.append("readonly")
                        if o.symbol.kind == "primitive" and o.symbol.name in BUILTINS:
                            mods.append("defaultLibrary")
                    else:
                        typ, mods = roles.get(o.role), []
                    if typ:
                        out.append((o.start, o.end, typ, tuple(mods)))
                        done_until = o.end
                continue
            typ = {"COMMENT": "comment", "STRING": "string", "NUMBER": "number", "UNIT": "type",
                   "DIRECTION": "enumMember", "KEYWORD": "keyword"}.get(t.kind)
            if typ:
                out.append((t.start, t.end, typ, ()))
        return out

    # ------------------------------------------------------------------ code actions
    def code_actions(self, start: int, end: int) -> list[CodeAction]:
        """Fixes a diagnostic's `help` or message names: a did-you-mean, a missing unit, a join with ','."""
        out = []
        idx = self.index
        for d in self.doc.diagnostics:
            if d.span is None or d.span.file != self.path:
                continue
            s = idx.offset(d.span.line - 1, d.span.col - 1)
            e = idx.offset(d.span.end_line - 1, d.span.end_col - 1)
            if e < start or s > end:
                continue
            out += self._fixes(d, s, e)
        return out

    def _unit_fix(self, d: Diagnostic, s: int, e: int) -> list[CodeAction]:
        """A number without a unit: write the unit after it (after the parameter's value when the
        number is a parameter's)."""
        unit = _unit_wanted(d)
        if not unit:
            return []
        written = self.text[s:e].strip()
        if re.fullmatch(r"[0-9.eE+-]+", written or "x"):
            return [CodeAction(f"write it in {unit}", d, (Edit(e, e, f" {unit}"),))]
        scope = self.scope
        p = scope.params.get(written) if scope is not None and _IDENT.match(written or "") else None
        if p is not None and isinstance(p.value, ir.Number) and p.value.unit is None and p.value.span is not None \
                and p.value.span.file == self.path:
            at = self.index.offset(p.value.span.end_line - 1, p.value.span.end_col - 1)
            return [CodeAction(f"write {written} in {unit}", d, (Edit(at, at, f" {unit}"),))]
        return []

    def _fixes(self, d: Diagnostic, s: int, e: int) -> list[CodeAction]:
        text = self.text
        fixes = []
        m = re.search(r"; did you mean '([^']+)'\?", d.message)
        if m:
            new = m.group(1)
            region = text[s:e]
            for old in re.findall(r"'([^']+)'", d.message[: m.start()]):
                w = re.search(rf"(?<![A-Za-z0-9_]){re.escape(old)}(?![A-Za-z0-9_])", region)
                if w is None:  # a primitive written with its faces: Serch3
                    w = re.search(rf"(?<![A-Za-z0-9_]){re.escape(old)}(?=[0-9]*[\[(.])", region)
                if w is not None:
                    fixes.append(CodeAction(f"change '{old}' to '{new}'", d, (Edit(s + w.start(), s + w.end(), new),)))
                    break
        if d.code == "U003":
            fixes += self._unit_fix(d, s, e)
        if d.code == "P005":  # press1(f1): a primitive starts with a capital letter
            word = re.match(r"[A-Za-z_][A-Za-z0-9_]*", text[s:e])
            if word is not None:
                fixes.append(CodeAction(f"write {word.group(0)[:1].upper() + word.group(0)[1:]}", d,
                                        (Edit(s, s + 1, word.group(0)[:1].upper()),)))
        if d.code == "I001" and d.help and "join the two with ','" in d.help and d.notes and d.notes[0].span is not None:
            ns = d.notes[0].span
            n_end = self.index.offset(ns.end_line - 1, ns.end_col - 1)
            between = text[n_end:s]
            if between.strip() == "/":
                fixes.append(CodeAction("join the two groups with ','", d, (Edit(n_end, s, ", "),)))
        return fixes


def _unit_wanted(d: Diagnostic) -> str | None:
    """The unit a U003 asks for: its help's, or the one its message's dimension is written in."""
    from .. import units as U

    if d.help and re.search(r"e\.g\. ", d.help):
        return d.help.split()[-1]
    for dim, (name, unit) in U.DIMENSION_NAMES.items():
        if unit and d.message.endswith(f"{name} ({unit})"):
            return unit
    return None


def _expr_text(e) -> str:
    """An IR expression as the formatter writes it (for values from another file)."""
    from ..formatter import expr

    try:
        return expr(e)
    except Exception:  # noqa: BLE001 - an expression the formatter cannot print: its repr
        return str(e)
