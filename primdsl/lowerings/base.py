"""The lowering interface: `Lowering` and its `ParamSpec`s, the `LowerContext` a lowering
function gets, and the one table `LOWERINGS` (see the package docstring)."""
from __future__ import annotations

import math
from dataclasses import field
from typing import TYPE_CHECKING, Any, Callable, Protocol

from .. import units as U
from ..names import AXES, AXIS_INDEX
from ..records import record
from ..registry import Registry

if TYPE_CHECKING:  # pragma: no cover
    from ..lower import program as P

__all__ = ["AXES", "AXIS_INDEX", "BOOL", "DIRECTION", "INT", "NAME", "VECTOR", "ParamSpec", "quantity", "GraspInfo",
           "LowerContext", "Lowering", "LOWERINGS", "register_lowering", "find_lowering", "axis_of", "direction_axis",
           "first_on_face"]

# parameter kinds besides a physical dimension
VECTOR = "vector"  # a 3-vector of a dimension, e.g. stiffness per axis
DIRECTION = "direction"  # +x, -z ...
BOOL = "bool"
INT = "int"
NAME = "name"  # an actor name


@record(kw_only=False)
class ParamSpec:
    """A parameter of a lowering: its kind, its unit's dimension, its default in SI."""

    name: str
    kind: str  # "quantity", VECTOR, DIRECTION, BOOL, INT, NAME
    dim: U.Dim | None = None  # for quantities and vectors
    default: object = None  # SI float, tuple of SI floats, str, bool, int, or None (required / derived)
    doc: str = ""

    def describe(self) -> str:
        if self.kind == "quantity":
            return U.describe(self.dim)  # type: ignore[arg-type]
        if self.kind == VECTOR:
            return f"a vector of {U.describe(self.dim)}"  # type: ignore[arg-type]
        return {DIRECTION: "a direction such as +z", BOOL: "true or false", INT: "a whole number", NAME: "an actor name"}[self.kind]


def quantity(name: str, dim: U.Dim, default: object, doc: str) -> ParamSpec:
    """A physical parameter: `default` in SI (None: required or derived)."""
    return ParamSpec(name, "quantity", dim, default, doc)


@record(frozen=False, kw_only=False)
class GraspInfo:
    """A grasp between fingers, for the acquisition states and the fixed-surface check."""

    action: str
    fixed: str | None  # the fixed finger (None when env is the fixed surface)
    movers: list[tuple[str, str, float]]  # (finger, axis, sign of its inward normal on it)
    axis: str
    force: P.PExpr
    acquire: bool
    speed: P.PExpr
    touch_force: P.PExpr
    close_force: P.PExpr
    travel: float
    all_fingers: list[tuple[str, str, float]] = field(default_factory=list)
    written: bool = False  # the task names the fixed finger (`fixed = f1`): the acquisition closes only the others


class LowerContext(Protocol):
    """What a lowering function gets: one primitive action in one state.

    `program` is the module of the program's nodes (`primdsl.lower.program`: AxisProgram,
    Const, PCompare, Measure, Arrived, Activity, ...), handed over so that a lowering
    module imports nothing of the lowering. Reading: `text` (the action as written),
    `label` (``Search3``), `span`, `fingers` (``[(index, finger)]`` of its actors, `env`
    left out), `with_env` (env is one of them), `param(name)` (the parameter lowered: a
    program expression for a quantity, a tuple for a vector, a str, bool or int; None if
    unset), `const(name, default)` (a quantity needed as a number: one known only at run
    time is reported, M010), `setting(name, default)` (a run-time activity's setting: a
    number, or an expression of the hand's constants such as `radius(f)` that the
    interpreter evaluates when the state is entered: `P.Activity.settings`), `unknown(name)`, `param_span(name)`, `face(i)` (the face of
    actor i), `inward(face)` (its inward normal), `normal(i)` (``(axis, sign)`` of actor
    i's inward normal, or None after reporting M002), `last_face(f)`, `scaled(e, k)`
    (``e * k``, folded). Producing: `claim(f, axis, prog, strong=True, refines=False)`
    (`refines`: a trajectory that takes a strong hold's place and yields to any other
    strong claim), `hold_rest(f, used)` (weak holds on the other axes), `touched(f, i)` (f
    now touches actor i's face),
    `done` and `activities` (lists to append to), `grasp` (a `GraspInfo`),
    `error(code, message, span=None, help=None)` and `warning(...)`.
    """

    program: Any
    text: str
    label: str
    span: object
    with_env: bool
    fingers: list[tuple[int, str]]
    done: list
    activities: list
    grasp: GraspInfo | None

    def param(self, name: str) -> object: ...
    def const(self, name: str, default: float = 0.0) -> float: ...
    def setting(self, name: str, default: float = 0.0) -> Any: ...
    def unknown(self, name: str) -> None: ...
    def param_span(self, name: str) -> object: ...
    def face(self, i: int) -> str: ...
    def inward(self, face: str) -> tuple[float, float, float]: ...
    def normal(self, i: int) -> tuple[str, float] | None: ...
    def last_face(self, finger: str) -> str | None: ...
    def scaled(self, e: Any, k: float) -> Any: ...
    def claim(self, finger: str, axis: str, prog: Any, strong: bool = True, refines: bool = False) -> None: ...
    def hold_rest(self, finger: str, used: set[str]) -> None: ...
    def touched(self, finger: str, i: int) -> None: ...
    def error(self, code: str, message: str, span: object = None, help: str | None = None) -> None: ...
    def warning(self, code: str, message: str, span: object = None, help: str | None = None) -> None: ...


@record(kw_only=False)
class Lowering:
    """A lowering: its name (``lowers = press``), what it does, its parameters (with
    units and defaults), the results it gives (name -> "length", "bool", "force" or
    "number") and its function (None: a primitive for analysis only)."""

    name: str
    doc: str
    params: tuple[ParamSpec, ...] = ()
    results: dict[str, str] = field(default_factory=dict)
    lower: Callable[[LowerContext], None] | None = None

    def param(self, name: str) -> ParamSpec | None:
        return next((p for p in self.params if p.name == name), None)


#: every lowering by name: the built-in ones and those of the entry-point group
#: `primdsl.lowerings`
LOWERINGS: Registry[Lowering] = Registry("primdsl.lowerings", "lowering", Lowering)


def register_lowering(lowering: Lowering, *, replace: bool = False) -> Lowering:
    """Add a lowering to `LOWERINGS` (a name taken already is an error unless `replace`)."""
    return LOWERINGS.add(getattr(lowering, "name", ""), lowering, source=getattr(lowering, "lower", None),
                         replace=replace)


def find_lowering(name: str) -> Lowering | str:
    """The lowering of `name`, or why there is none (unknown, or its entry point fails)."""
    return LOWERINGS.find(name)


def first_on_face(ctx: LowerContext) -> tuple[int, str, str, float] | None:
    """The action's first finger (its actor index and name) and the inward normal (axis,
    sign) of the face it acts on; None when it has no finger or the face no normal (the
    context has said why)."""
    if not ctx.fingers:
        return None
    i, f = ctx.fingers[0]
    got = ctx.normal(i)
    return None if got is None else (i, f, *got)


def axis_of(vec: tuple[float, float, float]) -> tuple[str, float] | None:
    """('z', -1.0) for (0, 0, -1); None when the vector is not along a task axis."""
    big = [i for i, v in enumerate(vec) if abs(v) > 1e-9]
    if len(big) != 1:
        return None
    i = big[0]
    return AXES[i], math.copysign(1.0, vec[i])


def direction_axis(d: str) -> tuple[str, float]:
    """('x', -1.0) for '-x'."""
    return d[1], (1.0 if d[0] == "+" else -1.0)
