"""The lowering interface: `Lowering`, its parameters, the context a lowering function
gets, what it produces, and the one table `LOWERINGS` (see the package docstring)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Protocol

from ... import units as U
from ...records import record
from ...registry import Registry
from .. import program as P

AXES = ("x", "y", "z")
AXIS_INDEX = {"x": 0, "y": 1, "z": 2}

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


@dataclass
class Claim:
    prog: P.AxisProgram
    strong: bool
    action: str  # the primitive action, as written


@dataclass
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


@dataclass
class Lowered:
    """What one primitive action lowers to."""

    claims: dict[tuple[str, str], Claim] = field(default_factory=dict)
    done: list[P.PCond] = field(default_factory=list)
    activities: list[P.Activity] = field(default_factory=list)
    grasp: GraspInfo | None = None


class LowerContext(Protocol):
    """What a lowering function gets: one primitive action in one state.

    Reading: `text` (the action as written), `label` (``Search3``), `span`, `fingers`
    (``[(index, finger)]`` of its actors, `env` left out), `with_env` (env is one of
    them), `param(name)` (the
    parameter lowered: a `P.PExpr` for a quantity, a tuple for a vector, a str, bool or
    int; None if unset), `const(name, default)` (a quantity needed as a number: one known
    only at run time is reported, M010), `unknown(name)`, `param_span(name)`, `face(i)`
    (the face of actor i), `inward(face)` (its inward normal), `normal(i)` (``(axis,
    sign)`` of actor i's inward normal, or None after reporting M002), `last_face(f)`.
    Producing: `claim(f, axis, prog, strong=True)`, `hold_rest(f, used)` (weak holds on
    the other axes), `touched(f, i)` (f now touches actor i's face), `done` and
    `activities` (lists to append to), `grasp` (a `GraspInfo`), `error(code, message,
    span=None, help=None)` and `warning(...)`.
    """

    text: str
    label: str
    span: object
    with_env: bool
    fingers: list[tuple[int, str]]
    done: list[P.PCond]
    activities: list[P.Activity]
    grasp: GraspInfo | None

    def param(self, name: str) -> object: ...
    def const(self, name: str, default: float = 0.0) -> float: ...
    def unknown(self, name: str) -> None: ...
    def param_span(self, name: str) -> object: ...
    def face(self, i: int) -> str: ...
    def inward(self, face: str) -> tuple[float, float, float]: ...
    def normal(self, i: int) -> tuple[str, float] | None: ...
    def last_face(self, finger: str) -> str | None: ...
    def claim(self, finger: str, axis: str, prog: P.AxisProgram, strong: bool = True) -> None: ...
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
LOWERINGS: Registry[Lowering] = Registry("primdsl.lowerings", Lowering)


def register_lowering(lowering: Lowering, *, replace: bool = False) -> Lowering:
    """Add a lowering to `LOWERINGS` (a name taken already is an error unless `replace`)."""
    if not isinstance(lowering, Lowering):
        raise TypeError(f"register_lowering takes a Lowering, not {type(lowering).__name__}")
    return LOWERINGS.add(lowering, replace=replace)


# ------------------------------------------------------------------ helpers for lowerings


def hold_program(source: str, span) -> P.AxisProgram:
    """An axis that holds its position."""
    return P.AxisProgram(mode="p", source=source, span=span)


def scaled(e: P.PExpr, k: float) -> P.PExpr:
    """`e * k`, folded where it can be."""
    if isinstance(e, P.Const):
        return P.Const(value=e.value * k)
    if k == 1.0:
        return e
    if k == -1.0:
        return P.Op(op="neg", args=(e,))
    return P.Op(op="*", args=(P.Const(value=k), e))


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
