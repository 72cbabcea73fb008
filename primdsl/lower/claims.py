"""Primitive actions -> claims on finger axes, in the task frame and from the face geometry.

A claim says what one axis of one finger does and whether it is *strong* (the point of
the primitive) or *weak* (a default it does not care about); claims of one functional
finger group merge, and two strong claims that differ are M001. `lower_action` looks the
primitive's lowering up (`primdsl.lowerings.LOWERINGS`) and calls its function with a
`Context` (the `LowerContext` of `primdsl.lowerings`). How claims merge:
docs/language.md, "Hybrid specifications".
"""
from __future__ import annotations

from dataclasses import field

from ..records import record
from .. import ir
from ..diagnostics import Note, Sink
from ..lowerings import AXES, BOOL, DIRECTION, INT, NAME, VECTOR, GraspInfo, axis_of, direction_axis
from ..names import ENV
from ..passes.scope import Scope
from ..primitives import PrimitiveDef
from . import program as P
from .lowerer import Lowerer

__all__ = ["AXES", "Claim", "GraspInfo", "Lowered", "ParamValues", "Context", "axis_of", "direction_axis", "lower_action", "merge"]


@record(frozen=False, kw_only=False)
class Claim:
    prog: P.AxisProgram
    strong: bool
    action: str  # the primitive action, as written
    #: a trajectory that refines a hold: it takes the axis from a strong p hold of another
    #: action (the log-roll's arc on a fixed surface) and yields to any other strong claim
    refines: bool = False


@record(frozen=False, kw_only=False)
class Lowered:
    """What one primitive action lowers to."""

    claims: dict[tuple[str, str], Claim] = field(default_factory=dict)
    done: list[P.PCond] = field(default_factory=list)
    activities: list[P.Activity] = field(default_factory=list)
    grasp: GraspInfo | None = None


class ParamValues:
    """The parameters of one primitive action in one state, lowered, in override order:
    library default < declared default < task `set` < state `set`."""

    def __init__(self, prim: PrimitiveDef, action: ir.PrimitiveAction, state: ir.State | None, task: ir.Task, low: Lowerer,
                 sink: Sink | None = None) -> None:
        self.prim = prim
        self.low = low
        self.sink = sink
        self.action = action
        self._reported: set[str] = set()
        raw: dict[str, object] = {}
        for spec in prim.lowers.params:
            raw[spec.name] = ("si", spec.default)
        for name, value in prim.defaults.items():
            raw[name] = ("ir", value)
        for settings in (task.settings, state.settings if state else ()):
            for s in settings:
                if s.target in (prim.name, action.label):
                    for a in s.values:
                        raw[a.name] = ("ir", a.value)
        self.raw = raw

    def get(self, name: str):
        spec = self.prim.lowers.param(name)
        kind, value = self.raw.get(name, ("si", None))  # type: ignore[misc]
        if value is None:
            return None
        if kind == "si":
            if spec.kind == "quantity":
                return P.Const(value=float(value))  # type: ignore[arg-type]
            return value
        e: ir.Expr = value  # type: ignore[assignment]
        if spec.kind == "quantity":
            return self.low.expr(e)
        if spec.kind == VECTOR:
            v = self.low.folder.fold(e)
            if isinstance(v, float):
                return (v, v, v)
            return v
        if spec.kind == DIRECTION:
            return e.value if isinstance(e, ir.Direction) else None
        if spec.kind == BOOL:
            return e.value if isinstance(e, ir.Bool) else None
        if spec.kind == INT:
            return int(e.value) if isinstance(e, ir.Number) else None
        if spec.kind == NAME:
            return e.name if isinstance(e, ir.Ref) else None
        return None

    def const(self, name: str, default: float = 0.0) -> float:
        """A parameter the compiler needs as a number; one written in terms of a value
        sensed while running is an error (M010), reported once, and `default` stands in."""
        v = self.get(name)
        if isinstance(v, P.Const):
            return v.value
        if v is not None:
            self.unknown(name)
        return default

    def setting(self, name: str, default: float = 0.0) -> "float | P.PExpr":
        """A setting of a run-time activity: a number when the compiler knows it, else an
        expression of the hand's constants only (`radius(f)`, `round(f, axis)`), which the
        interpreter evaluates when the state is entered; one that depends on a value sensed
        while running is M010, as for `const`."""
        v = self.get(name)
        if isinstance(v, P.Const):
            return v.value
        if v is not None and _of_the_hand(v):
            return v
        if v is not None:
            self.unknown(name)
        return default

    def unknown(self, name: str) -> None:
        """Report (once) that `name` must be known when the program is compiled."""
        if self.sink is None or name in self._reported:
            return
        self._reported.add(name)
        self.sink.error("M010", f"{self.action}: '{name}' must be known when the program is compiled; "
                        "it depends on a value sensed while running", self.span(name) or self.action.span,
                        help="use numbers, parameters and arithmetic on them")

    def span(self, name: str):
        """Where the value of `name` was written (None: the library's default)."""
        kind, value = self.raw.get(name, ("si", None))  # type: ignore[misc]
        return getattr(value, "span", None) if kind == "ir" else None


#: measurements fixed once the hand is known: a setting may be written in terms of them
HAND_CONSTANTS = frozenset({"radius", "round"})


def _of_the_hand(e) -> bool:
    """The expression reads nothing but numbers and the hand's constants (`HAND_CONSTANTS`)."""
    k = e.kind
    if k == "const":
        return True
    if k == "op":
        return all(_of_the_hand(a) for a in e.args)
    return k == "measure" and e.func in HAND_CONSTANTS and e.threshold is None


def _face_of(a: ir.PrimitiveAction, i: int) -> str:
    if not a.faces:
        return ""
    return a.faces[i] if len(a.faces) > 1 else a.faces[0]


def _scaled(e: P.PExpr, k: float) -> P.PExpr:
    if isinstance(e, P.Const):
        return P.Const(value=e.value * k)
    if k == 1.0:
        return e
    if k == -1.0:
        return P.Op(op="neg", args=(e,))
    return P.Op(op="*", args=(P.Const(value=k), e))


class Context:
    """One primitive action in one state, as its lowering function sees it (the interface
    is `primdsl.lowerings.LowerContext`)."""

    program = P  # the program's nodes, for the lowering modules

    def __init__(self, a: ir.PrimitiveAction, pv: ParamValues, low: Lowerer, sink: Sink, last_face: dict[str, str],
                 out: Lowered) -> None:
        self.action = a
        self.text = str(a)
        self.label = a.label
        self.span = a.span
        self.with_env = ENV in a.actors
        self.fingers = [(i, x) for i, x in enumerate(a.actors) if x != ENV]
        self.done = out.done
        self.activities = out.activities
        self._pv, self._low, self._sink, self._last_face, self._out = pv, low, sink, last_face, out

    @property
    def grasp(self) -> GraspInfo | None:
        return self._out.grasp

    @grasp.setter
    def grasp(self, info: GraspInfo | None) -> None:
        self._out.grasp = info

    def param(self, name: str):
        return self._pv.get(name)

    @staticmethod
    def scaled(e: P.PExpr, k: float) -> P.PExpr:
        """`e * k`, folded where it can be."""
        return _scaled(e, k)

    def const(self, name: str, default: float = 0.0) -> float:
        return self._pv.const(name, default)

    def setting(self, name: str, default: float = 0.0):
        return self._pv.setting(name, default)

    def unknown(self, name: str) -> None:
        self._pv.unknown(name)

    def param_span(self, name: str):
        return self._pv.span(name)

    def face(self, i: int) -> str:
        return _face_of(self.action, i)

    def inward(self, face: str) -> tuple[float, float, float]:
        return self._low.inward(face)

    def normal(self, i: int) -> tuple[str, float] | None:
        fid = self.face(i)
        got = axis_of(self._low.inward(fid))
        if got is None:
            self.error("M002", f"{self.text}: the normal of face {fid} is not along a task axis; hybrid specifications are per axis")
        return got

    def last_face(self, finger: str) -> str | None:
        return self._last_face.get(finger)

    def touched(self, finger: str, i: int) -> None:
        self._last_face[finger] = self.face(i)

    def claim(self, finger: str, axis: str, prog: P.AxisProgram, strong: bool = True, refines: bool = False) -> None:
        self._out.claims[(finger, axis)] = Claim(prog, strong, self.text, refines)

    def hold_rest(self, finger: str, used: set[str]) -> None:
        for ax in AXES:
            if ax not in used:
                self.claim(finger, ax, P.AxisProgram(mode="p", source=self.text, span=self.span), strong=False)

    def error(self, code: str, message: str, span=None, help: str | None = None) -> None:
        self._sink.error(code, message, span or self.span, **({"help": help} if help else {}))

    def warning(self, code: str, message: str, span=None, help: str | None = None) -> None:
        self._sink.warning(code, message, span or self.span, **({"help": help} if help else {}))


def lower_action(a: ir.PrimitiveAction, state: ir.State | None, scope: Scope, low: Lowerer, sink: Sink,
                 last_face: dict[str, str]) -> Lowered:
    """The claims, completion and activities of one primitive action in one state."""
    prim = scope.primitives[a.primitive]
    out = Lowered()
    lowering = prim.lowers
    if lowering.lower is None:
        sink.error("M003", f"{a.primitive} has no lowering: it is declared for analysis only", a.span,
                   help="give it one with: lowers = press (or hold, pull, grasp, search, insert, roll, translate)")
        return out
    pv = ParamValues(prim, a, state, scope.task, low, sink)
    lowering.lower(Context(a, pv, low, sink, last_face, out))
    return out


def merge(parts: list[Lowered], sink: Sink, span) -> dict[tuple[str, str], Claim]:
    """Merge the claims of the primitive actions of one group (or of a whole alternative:
    groups have disjoint fingers, so they never meet)."""
    merged: dict[tuple[str, str], Claim] = {}
    for part in parts:
        for key, c in part.claims.items():
            old = merged.get(key)
            if old is None or (not old.strong and c.strong):
                merged[key] = c
            elif old.strong and c.strong and (old.refines or c.refines):
                # a refining trajectory takes a hold's place and yields to anything else
                ref, other = (old, c) if old.refines else (c, old)
                merged[key] = ref if other.refines or _is_hold(other.prog) else other
            elif c.strong and old.strong and _differs(old.prog, c.prog):
                f, ax = key
                sink.error(
                    "M001",
                    f"{old.action} and {c.action} claim axis {ax} of {f} differently: {_mode_words(old.prog)} and {_mode_words(c.prog)}",
                    c.prog.span or span,
                    notes=[Note(f"{old.action} is here", old.prog.span)] if old.prog.span else [],
                    help="give each axis one owner, or override it with a spec row",
                )
    return merged


def _is_hold(p: P.AxisProgram) -> bool:
    return p.mode == "p" and p.target is None and p.velocity is None


def _differs(a: P.AxisProgram, b: P.AxisProgram) -> bool:
    keys = ("mode", "target", "relative", "speed", "velocity", "force", "stiffness", "damping", "mass")
    return any(getattr(a, k) != getattr(b, k) for k in keys)


def _mode_words(p: P.AxisProgram) -> str:
    if p.mode == "f":
        return "force"
    if p.mode == "i":
        return "impedance"
    return "a trajectory" if p.target is not None or p.velocity is not None else "hold"
