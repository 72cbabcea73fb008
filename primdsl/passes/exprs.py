"""Names and units inside expressions and conditions.

`Typer.expr(e)` resolves every name in an expression (parameters, sensed values,
fingers, faces, action labels, measurement functions) and returns its type: a scalar
or vector quantity of a dimension, a boolean, a direction, or `UNKNOWN` once an error
has been reported (so one mistake is reported once). Unknown names get N005 with a
"did you mean"; unit mismatches U001; missing units U003.
"""
from __future__ import annotations

import math

from ..records import record

from .. import ir
from .. import units as U
from ..diagnostics import Note, Sink, did_you_mean
from .order import components, expr_refs, is_cycle
from .values import Folder
from .scope import ENV, HAND, Scope


@record(kw_only=False)
class Ty:
    kind: str  # "q" scalar quantity, "v" vector, "b" bool, "dir", "text", "?" unknown
    dim: U.Dim | None = None

    def describe(self) -> str:
        if self.kind == "q":
            return U.describe(self.dim)  # type: ignore[arg-type]
        if self.kind == "v":
            return f"a vector of {U.describe(self.dim)}"  # type: ignore[arg-type]
        return {"b": "a condition", "dir": "a direction", "text": "a string", "?": "unknown"}[self.kind]


UNKNOWN = Ty("?")
BOOL = Ty("b")
PLAIN = Ty("q", U.NONE)

#: measurement functions: name -> (argument kinds, result)
FUNCTIONS = {
    "position": "who -> vector length: fingertip (or hand) position",
    "force": "finger [, face] -> vector force, or the normal force into the face",
    "contact": "finger [, force] -> condition: the fingertip touches something (over 0.1 N, or the force given)",
    "distance": "who, who -> length between two fingertips",
    "width": "finger, finger -> free width between two fingertips (distance less the tip radii)",
    "moved": "who -> length moved since the step began",
    "radius": "finger -> the radius of its fingertip (position() is the tip's centre)",
    "abs": "x -> |x|",
    "min": "a, b -> the smaller",
    "max": "a, b -> the larger",
}
BUILTIN_VALUES = {"elapsed": Ty("q", U.TIME)}  # seconds since the step (or state) began


class Typer:
    def __init__(self, scope: Scope, sink: Sink) -> None:
        self.scope = scope
        self.sink = sink
        self._value_types: dict[str, Ty] = {}  # parameters and sensed values typed so far
        self._labels = _action_labels(scope)
        self._folder: Folder | None = None

    # ------------------------------------------------------------------ names
    def value_type(self, name: str) -> Ty | None:
        """Type of a parameter or sensed value, None if there is no such name."""
        if name in self._value_types:
            return self._value_types[name]
        if self._defining(name) is None:
            return BUILTIN_VALUES.get(name)
        self._resolve(name)
        return self._value_types[name]

    def _defining(self, name: str) -> ir.Expr | None:
        """The expression that defines a parameter (or else a sensed value) of this name."""
        p = self.scope.params.get(name)
        if p is not None:
            return p.value
        s = self.scope.sensed.get(name)
        return s.value if s is not None else None

    def _resolve(self, name: str) -> None:
        """Type `name` and every value it depends on, dependencies first (no recursion
        along a chain of definitions, however long). A parameter on a cycle is M008 and
        of unknown type; so is a sensed value on one (without a diagnostic)."""
        def succ(n: str) -> list[str]:
            e = self._defining(n)
            return [r for r in expr_refs(e) if r not in self._value_types and self._defining(r) is not None] if e is not None else []

        for comp in components([name], succ):
            if is_cycle(comp, succ):
                for n in comp:
                    self._value_types[n] = UNKNOWN
                self._report_cycle([n for n in comp if n in self.scope.params])
                continue
            n = comp[0]
            self._value_types[n] = UNKNOWN  # while typing itself (never read: not a cycle)
            self._value_types[n] = self.expr(self._defining(n))  # type: ignore[arg-type]

    def _report_cycle(self, names: list[str]) -> None:
        """One M008 for the parameters of one cycle, at the first of them in the file."""
        if not names:
            return
        spans = {n: self.scope.params[n].span for n in names}
        names.sort(key=lambda n: (spans[n].file, spans[n].line, spans[n].col) if spans[n] else ("", 0, 0))
        first, rest = names[0], names[1:]
        through = ""
        if rest:
            shown = ", ".join(f"'{n}'" for n in rest[:4])
            through = f" through {shown}" + (f" and {len(rest) - 4} more" if len(rest) > 4 else "")
        self.sink.error("M008", f"parameter '{first}' is defined in terms of itself{through}", spans[first],
                        notes=[Note(f"'{n}' is defined here", spans[n]) for n in rest[:3] if spans[n]],
                        help="give one parameter of the loop a value of its own")

    def _unknown(self, name: str, span, what: str = "name") -> Ty:
        cands = [*self.scope.params, *self.scope.sensed, *BUILTIN_VALUES, *self._labels]
        self.sink.error("N005", f"unknown {what} '{name}'{did_you_mean(name, cands)}", span)
        return UNKNOWN

    def who(self, e: ir.Expr, *, hand_ok: bool = True) -> str | None:
        """A finger (or the hand) given as an argument."""
        if isinstance(e, ir.Ref):
            if e.name in self.scope.fingers or (hand_ok and e.name == HAND):
                return e.name
            if e.name == ENV:
                self.sink.error("A005", "the environment has no fingertip to measure", e.span)
                return None
            cands = [*self.scope.fingers, HAND] if hand_ok else list(self.scope.fingers)
            self.sink.error("N002", f"unknown finger '{e.name}'{did_you_mean(e.name, cands)}", e.span)
            return None
        self.sink.error("V007", "expected a finger name here", e.span)
        return None

    def face(self, e: ir.Expr) -> str | None:
        fid = face_id(e)
        if fid is None:
            self.sink.error("V007", "expected a task face here", e.span)
            return None
        if fid not in self.scope.faces:
            self.sink.error("N003", f"unknown task face '{fid}'{did_you_mean(fid, self.scope.faces)}", e.span)
            return None
        return fid

    # ------------------------------------------------------------------ expressions
    def expr(self, e: ir.Expr) -> Ty:
        m = getattr(self, "_" + e.kind)
        return m(e)

    def _number(self, e: ir.Number) -> Ty:
        if e.unit is None:
            return PLAIN
        try:
            return Ty("q", U.parse_unit(e.unit).dim)
        except U.UnitError as exc:
            self.sink.error(exc.code, str(exc), e.span)
            return UNKNOWN

    def _vector(self, e: ir.Vector) -> Ty:
        dim = None
        if e.unit is not None:
            try:
                unit_dim = U.parse_unit(e.unit).dim
            except U.UnitError as exc:
                self.sink.error(exc.code, str(exc), e.span)
                return UNKNOWN
        for item in e.items:
            t = self.expr(item)
            if t.kind == "?":
                return UNKNOWN
            if t.kind != "q":
                self.sink.error("U001", f"a vector holds quantities, not {t.describe()}", item.span)
                return UNKNOWN
            d = t.dim
            if e.unit is not None:
                if d != U.NONE:
                    self.sink.error("U004", "give the unit once, after the vector, or on every item", item.span)
                    return UNKNOWN
                d = unit_dim
            if dim is None:
                dim = d
            elif d != dim:
                self.sink.error("U001", f"vector items differ: {U.describe(dim)} and {U.describe(d)}", item.span)
                return UNKNOWN
        return Ty("v", dim)

    def _ref(self, e: ir.Ref) -> Ty:
        t = self.value_type(e.name)
        if t is not None:
            return t
        if e.name in self.scope.fingers or e.name in (HAND, ENV):
            self.sink.error("V007", f"'{e.name}' is an actor; measure it, e.g. position({e.name}) or force({e.name})", e.span)
            return UNKNOWN
        return self._unknown(e.name, e.span)

    def _direction(self, e: ir.Direction) -> Ty:
        return Ty("dir")

    def _bool(self, e: ir.Bool) -> Ty:
        return BOOL

    def _text(self, e: ir.Text) -> Ty:
        return Ty("text")

    def _neg(self, e: ir.Neg) -> Ty:
        t = self.expr(e.operand)
        if t.kind not in ("q", "v", "?"):
            self.sink.error("U001", f"cannot negate {t.describe()}", e.span)
            return UNKNOWN
        return t

    def _binop(self, e: ir.BinOp) -> Ty:
        if _glued_unit(e) and self.value_type(e.right.name) is None:  # type: ignore[union-attr]
            unit = f"{e.left.unit}{e.op}{e.right.name}"  # type: ignore[union-attr]
            try:
                U.parse_unit(unit)
            except U.UnitError as exc:
                self.sink.error(exc.code, f"{exc} (in '{unit}')", e.right.span)
                return UNKNOWN
        a, b = self.expr(e.left), self.expr(e.right)
        if "?" in (a.kind, b.kind):
            return UNKNOWN
        if a.kind not in ("q", "v") or b.kind not in ("q", "v"):
            self.sink.error("U001", f"cannot compute with {(a if a.kind not in ('q', 'v') else b).describe()}", e.span)
            return UNKNOWN
        kind = "v" if "v" in (a.kind, b.kind) else "q"
        if e.op in ("+", "-"):
            if a.dim != b.dim:
                if U.NONE in (a.dim, b.dim):
                    plain = e.left if a.dim == U.NONE else e.right
                    other = b if a.dim == U.NONE else a
                    self.sink.error("U003", f"this number has no unit; expected {other.describe()}", plain.span,
                                    help=f"write it with a unit, e.g. {U.unit_of(other.dim) or 'mm'}")  # type: ignore[arg-type]
                else:
                    self.sink.error("U001", f"cannot {'add' if e.op == '+' else 'subtract'} {b.describe()} {'to' if e.op == '+' else 'from'} {a.describe()}", e.span)
                return UNKNOWN
            return Ty(kind, a.dim)
        if kind == "v" and a.kind == "v" and b.kind == "v":
            self.sink.error("U001", "cannot multiply or divide two vectors", e.span)
            return UNKNOWN
        dim = U.dim_mul(a.dim, b.dim) if e.op == "*" else U.dim_div(a.dim, b.dim)  # type: ignore[arg-type]
        return Ty(kind, dim)

    def _attr(self, e: ir.Attr) -> Ty:
        if isinstance(e.base, ir.Ref) and e.base.name in self._labels:
            results = self._labels[e.base.name]
            if e.name not in results:
                self.sink.error("N008", f"'{e.base.name}' has no result '{e.name}'{did_you_mean(e.name, results)}", e.span,
                                help="results: " + ", ".join(results) if results else None)
                return UNKNOWN
            r = results[e.name]
            return {"length": Ty("q", U.LENGTH), "force": Ty("q", U.FORCE), "bool": BOOL, "number": PLAIN}[r]
        t = self.expr(e.base)
        if t.kind == "?":
            return UNKNOWN
        if t.kind == "v" and e.name in ("x", "y", "z"):
            return Ty("q", t.dim)
        if t.kind == "v" and e.name == "norm":
            return Ty("q", t.dim)
        self.sink.error("N008", f"{t.describe()} has no attribute '{e.name}'", e.span,
                        help="vectors have x, y, z and norm" if t.kind == "v" else None)
        return UNKNOWN

    def _call(self, e: ir.Call) -> Ty:
        n = len(e.args)

        def arity(lo: int, hi: int) -> bool:
            if not lo <= n <= hi:
                want = str(lo) if lo == hi else f"{lo} or {hi}"
                self.sink.error("A002", f"{e.func}() takes {want} argument{'s' if hi > 1 else ''}, got {n}", e.span)
                return False
            return True

        f = e.func
        if f == "position":
            if arity(1, 1) and self.who(e.args[0]):
                return Ty("v", U.LENGTH)
            return UNKNOWN
        if f == "force":
            if not arity(1, 2) or not self.who(e.args[0], hand_ok=False):
                return UNKNOWN
            if n == 2:
                return Ty("q", U.FORCE) if self.face(e.args[1]) else UNKNOWN
            return Ty("v", U.FORCE)
        if f == "contact":
            if not arity(1, 2) or not self.who(e.args[0], hand_ok=False):
                return UNKNOWN
            if n == 2:  # the threshold: a force
                t = self.expr(e.args[1])
                if t.kind == "q" and t.dim == U.NONE:
                    self.sink.error("U003", "this number has no unit; expected a force", e.args[1].span,
                                    help="write the threshold with its unit, e.g. contact(f1, 0.3 N)")
                    return UNKNOWN
                if t.kind != "?" and (t.kind != "q" or t.dim != U.FORCE):
                    self.sink.error("U001", f"contact()'s threshold is a force, not {t.describe()}", e.args[1].span)
                    return UNKNOWN
            return BOOL
        if f in ("distance", "width"):
            if arity(2, 2) and self.who(e.args[0], hand_ok=f == "distance") and self.who(e.args[1], hand_ok=f == "distance"):
                return Ty("q", U.LENGTH)
            return UNKNOWN
        if f == "radius":
            if arity(1, 1) and self.who(e.args[0], hand_ok=False):
                return Ty("q", U.LENGTH)
            return UNKNOWN
        if f == "moved":
            if arity(1, 1) and self.who(e.args[0]):
                return Ty("q", U.LENGTH)
            return UNKNOWN
        if f in ("abs", "min", "max"):
            if not arity(1, 1) if f == "abs" else not arity(2, 2):
                return UNKNOWN
            ts = [self.expr(a) for a in e.args]
            if any(t.kind == "?" for t in ts):
                return UNKNOWN
            if any(t.kind != "q" for t in ts) or len({t.dim for t in ts}) > 1:
                self.sink.error("U001", f"{f}() takes quantities of one kind", e.span)
                return UNKNOWN
            return ts[0]
        self.sink.error("N009", f"unknown function '{f}'{did_you_mean(f, FUNCTIONS)}", e.span,
                        help="functions: " + ", ".join(FUNCTIONS))
        return UNKNOWN

    # ------------------------------------------------------------------ conditions
    def cond(self, c: ir.Cond) -> None:
        if isinstance(c, (ir.And, ir.Or)):
            for x in c.items:
                self.cond(x)
        elif isinstance(c, ir.Not):
            self.cond(c.item)
        elif isinstance(c, ir.Compare):
            a, b = self.expr(c.left), self.expr(c.right)
            if a.kind != "?" and b.kind != "?":
                if a.kind != "q" or b.kind != "q":
                    bad = a if a.kind != "q" else b
                    self.sink.error("U001", f"cannot compare {bad.describe()}", c.span,
                                    help="compare one component, e.g. force(f1).z" if bad.kind == "v" else None)
                elif a.dim != b.dim:
                    if U.NONE in (a.dim, b.dim):
                        plain = c.left if a.dim == U.NONE else c.right
                        other = b if a.dim == U.NONE else a
                        self.sink.error("U003", f"this number has no unit; expected {other.describe()}", plain.span)
                    else:
                        self.sink.error("U001", f"cannot compare {a.describe()} with {b.describe()}", c.span)
            self.expect_sign(c.hold, U.TIME, "a hold time", "V013", zero_ok=True)
        elif isinstance(c, ir.Truthy):
            t = self.expr(c.expr)
            if t.kind not in ("b", "?"):
                self.sink.error("U001", f"a condition is needed here, not {t.describe()}", c.span,
                                help="compare it, e.g. ... > 0.5 N")
            self.expect_sign(c.hold, U.TIME, "a hold time", "V013", zero_ok=True)

    def expect(self, e: ir.Expr | None, dim: U.Dim, what: str) -> bool:
        """Report when `e` (if given) is not a scalar of `dim`; True when it is one."""
        if e is None:
            return False
        t = self.expr(e)
        if t.kind == "?":
            return False
        if t.kind != "q" or t.dim != dim:
            if t.kind == "q" and t.dim == U.NONE:
                self.sink.error("U003", f"this number has no unit; {what} is {U.describe(dim)}", e.span,
                                help=f"write e.g. {_example(e)} {U.unit_of(dim)}")
            else:
                self.sink.error("U001", f"expected {U.describe(dim)} for {what}, got {t.describe()}", e.span)
            return False
        return True

    # ------------------------------------------------------------------ values
    def constant(self, e: ir.Expr) -> float | tuple[float, ...] | None:
        """The value of `e` in SI when it is known before the run (numbers, parameters and
        arithmetic on them), else None: the lowering's own folding."""
        if self._folder is None:
            self._folder = Folder(self.scope, Sink())  # its M008 are the Typer's already
        return self._folder.fold(e)

    def expect_sign(self, e: ir.Expr | None, dim: U.Dim, what: str, code: str, *, zero_ok: bool = False) -> None:
        """`e`, a scalar of `dim`, must be positive (or, `zero_ok`, not negative) when its
        value is known before the run: `code` if it is not, V011 if it is not finite."""
        if e is None or not self.expect(e, dim, what):
            return
        v = self.constant(e)
        if not isinstance(v, float):
            return
        if not math.isfinite(v):
            self.sink.error("V011", f"{what} is not a finite number ({v})", e.span)
        elif v < 0 or v == 0 and not zero_ok:
            unit = U.unit_of(dim)
            shown = f"{U.from_si(v, dim):g}" + (f" {unit}" if unit else "")
            self.sink.error(code, f"{what} must be {'zero or more' if zero_ok else 'positive'}, not {shown}", e.span)

    def finite(self, name: str, e: ir.Expr, span) -> None:
        """V011 when parameter `name`'s value is known and not finite (1e200 N * 1e200, 1 N / 0)."""
        v = self.constant(e)
        items = v if isinstance(v, tuple) else (v,) if isinstance(v, float) else ()
        bad = next((x for x in items if not math.isfinite(x)), None)
        if bad is not None:
            self.sink.error("V011", f"the value of parameter '{name}' is not a finite number ({bad})", span,
                            help="a quantity is a finite number: look for a division by zero or a product too large")


def _glued_unit(e: ir.BinOp) -> bool:
    """`0.02 N/mmm`: a number with a unit, '/' or '*', and a name right after: a unit typo."""
    left, right = e.left, e.right
    if e.op not in ("/", "*") or not isinstance(left, ir.Number) or left.unit is None or not isinstance(right, ir.Ref):
        return False
    if left.span is None or right.span is None:
        return False
    return left.span.end_line == right.span.line and right.span.col - left.span.end_col <= 1


def _example(e: ir.Expr) -> str:
    if isinstance(e, ir.Number):
        return f"{e.value:g}"
    return "1"


def face_id(e: ir.Expr) -> str | None:
    if isinstance(e, ir.Number) and e.unit is None and float(e.value).is_integer() and e.value >= 0:
        return str(int(e.value))
    if isinstance(e, ir.Ref):
        return e.name
    return None


def _action_labels(scope: Scope) -> dict[str, dict[str, str]]:
    """Action labels used in the task's states (Search3, Grasp12...) -> their results."""
    out: dict[str, dict[str, str]] = {}
    for s in scope.task.states:
        if not s.isolation:
            continue
        for alt in s.isolation.alternatives:
            for a in alt.actions:
                prim = scope.primitives.get(a.primitive)
                out[a.label] = dict(prim.lowers.results) if prim else {}
    return out
