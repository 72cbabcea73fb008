"""The typed IR of a task file.

Every node is a frozen record (`primdsl.records.record`, a dataclass) with keyword-only
fields and a `span` (None for nodes built in Python) that takes no part in equality: two
tasks that differ only in where their text was are equal, so ``parse(format(task)) ==
task``. Sequences are tuples.

Validation, JSON and JSON Schema go through pydantic (`to_json`, `from_json`,
`json_schema`, `validate`): each class carries ``__pydantic_config__`` with
``extra="forbid"``, and unions are discriminated by each node's ``kind``. The nodes are
records rather than ``pydantic.BaseModel`` subclasses because defining forty BaseModels
costs ~60 ms at import, which alone would break the `primdsl check` latency target;
pydantic builds its validators lazily, only when JSON or validation is asked for.
"""
from __future__ import annotations

from dataclasses import field, fields, is_dataclass, replace
from functools import lru_cache
from typing import Any, Literal, Union

from .records import record
from .source import Span

_CONFIG = {"extra": "forbid"}  # pydantic ConfigDict, without importing pydantic


def node(cls):
    """Decorator: a frozen keyword-only IR record with pydantic's extra='forbid'."""
    cls.__pydantic_config__ = _CONFIG
    return record(cls)


def _span() -> Any:
    return field(default=None, compare=False, repr=False)


# ------------------------------------------------------------------ expressions


@node
class Number:
    kind: Literal["number"] = "number"
    value: float
    unit: str | None = None
    span: Span | None = _span()


@node
class Vector:
    kind: Literal["vector"] = "vector"
    items: tuple["Expr", ...]
    unit: str | None = None  # applies to every item
    span: Span | None = _span()


@node
class Ref:
    """A parameter, a sensed value, or a finger/face/primitive name used as an argument."""

    kind: Literal["ref"] = "ref"
    name: str
    span: Span | None = _span()


@node
class Call:
    """A measurement: position(f), force(f), force(f, face), distance(a, b), contact(f)."""

    kind: Literal["call"] = "call"
    func: str
    args: tuple["Expr", ...] = ()
    span: Span | None = _span()


@node
class Attr:
    """`position(f2).x`, `Search3.gap`."""

    kind: Literal["attr"] = "attr"
    base: "Expr"
    name: str
    span: Span | None = _span()


@node
class BinOp:
    kind: Literal["binop"] = "binop"
    op: Literal["+", "-", "*", "/"]
    left: "Expr"
    right: "Expr"
    span: Span | None = _span()


@node
class Neg:
    kind: Literal["neg"] = "neg"
    operand: "Expr"
    span: Span | None = _span()


@node
class Bool:
    kind: Literal["bool"] = "bool"
    value: bool
    span: Span | None = _span()


@node
class Text:
    kind: Literal["text"] = "text"
    value: str
    span: Span | None = _span()


@node
class Direction:
    """`+z`, `-x`: a direction along a task axis (a parameter value)."""

    kind: Literal["direction"] = "direction"
    value: Literal["+x", "-x", "+y", "-y", "+z", "-z"]
    span: Span | None = _span()


Expr = Union[Number, Vector, Ref, Call, Attr, BinOp, Neg, Bool, Text, Direction]

# ------------------------------------------------------------------ conditions


@node
class Compare:
    """`force(f1, 1) > 0.25 N [for 5 ms]`: true once it has held for `hold`."""

    kind: Literal["compare"] = "compare"
    op: Literal[">", ">=", "<", "<=", "==", "!="]
    left: Expr
    right: Expr
    hold: Expr | None = None
    span: Span | None = _span()


@node
class Truthy:
    """A condition that is a measurement or flag: `contact(f2)`, `Search3.found`."""

    kind: Literal["truthy"] = "truthy"
    expr: Expr
    hold: Expr | None = None
    span: Span | None = _span()


@node
class And:
    kind: Literal["and"] = "and"
    items: tuple["Cond", ...]
    span: Span | None = _span()


@node
class Or:
    kind: Literal["or"] = "or"
    items: tuple["Cond", ...]
    span: Span | None = _span()


@node
class Not:
    kind: Literal["not"] = "not"
    item: "Cond"
    span: Span | None = _span()


Cond = Union[Compare, Truthy, And, Or, Not]

# ------------------------------------------------------------------ the notation


@node
class PrimitiveAction:
    """`Pn(a)`: a primitive, the task faces it acts on, its actors (fingers or env)."""

    kind: Literal["action"] = "action"
    primitive: str
    faces: tuple[str, ...] = ()
    actors: tuple[str, ...]
    span: Span | None = _span()

    @property
    def label(self) -> str:
        """How the paper writes it without actors: `Grasp12`, `Press[lid]`."""
        if all(len(f) == 1 and f.isdigit() for f in self.faces):
            return self.primitive + "".join(self.faces)
        return f"{self.primitive}[{', '.join(self.faces)}]"

    def __str__(self) -> str:
        return f"{self.label}({', '.join(self.actors)})"


@node
class Group:
    """Primitive actions joined by ',': one functional finger group."""

    kind: Literal["group"] = "group"
    actions: tuple[PrimitiveAction, ...]
    span: Span | None = _span()

    def __str__(self) -> str:
        return ", ".join(map(str, self.actions))


@node
class Alternative:
    """Groups separated by '/': one functional finger isolation form."""

    kind: Literal["alternative"] = "alternative"
    groups: tuple[Group, ...]
    span: Span | None = _span()

    def __str__(self) -> str:
        return "/".join(map(str, self.groups))

    @property
    def actions(self) -> tuple[PrimitiveAction, ...]:
        return tuple(a for g in self.groups for a in g.actions)


@node
class Isolation:
    """Alternatives separated by 'or': descriptions of the same action state."""

    kind: Literal["isolation"] = "isolation"
    alternatives: tuple[Alternative, ...]
    span: Span | None = _span()

    def __str__(self) -> str:
        return " or ".join(map(str, self.alternatives))


# ------------------------------------------------------------------ declarations


@node
class Import:
    kind: Literal["import"] = "import"
    path: str
    span: Span | None = _span()


@node
class Finger:
    kind: Literal["finger"] = "finger"
    name: str
    description: str | None = None
    span: Span | None = _span()


@node
class Face:
    kind: Literal["face"] = "face"
    id: str
    description: str | None = None
    normal: Vector
    span: Span | None = _span()


@node
class Assign:
    kind: Literal["assign"] = "assign"
    name: str
    value: Expr
    span: Span | None = _span()


@node
class Param:
    kind: Literal["param"] = "param"
    name: str
    value: Expr
    description: str | None = None
    span: Span | None = _span()


@node
class PrimitiveDecl:
    """A primitive the file declares, with the properties later passes need.

    `props` holds the library properties (force, dof, motion, arm, env, actors,
    min_actors, max_actors, lowers) and default values of its parameters.
    """

    kind: Literal["primitive"] = "primitive"
    name: str
    description: str | None = None
    props: tuple[Assign, ...] = ()
    span: Span | None = _span()


@node
class Setting:
    """`set TARGET { name = value ... }`: TARGET is a primitive (every use) or an action label."""

    kind: Literal["set"] = "set"
    target: str
    values: tuple[Assign, ...]
    span: Span | None = _span()


@node
class AxisSpec:
    """One cell of Michelman's table: `y f(-f_grasp)`, `x p`, `z i(stiffness = k)`."""

    kind: Literal["axis"] = "axis"
    axis: Literal["x", "y", "z"]
    mode: Literal["p", "f", "i"]
    value: Expr | None = None  # p: target (None = hold), f: force
    params: tuple[Assign, ...] = ()  # i: stiffness, damping, mass, force, target
    span: Span | None = _span()


@node
class SpecRow:
    kind: Literal["spec_row"] = "spec_row"
    finger: str
    axes: tuple[AxisSpec, ...]
    span: Span | None = _span()


@node
class Sense:
    """`sense gap_z = Search3.gap [at start]`: a value sensed while running."""

    kind: Literal["sense"] = "sense"
    name: str
    value: Expr
    at: Literal["start", "end"] = "end"
    span: Span | None = _span()


# ------------------------------------------------------------------ guards and motions


@node
class Until:
    """The step (or state) is done when `cond` holds."""

    kind: Literal["until"] = "until"
    cond: Cond
    span: Span | None = _span()


@node
class When:
    """Leave for `target` (a step, a state or a failure) when `cond` holds."""

    kind: Literal["when"] = "when"
    cond: Cond
    target: str
    bound: int | None = None  # 'at most N' times
    span: Span | None = _span()


@node
class Then:
    """When the step is done, go to `target` (a step, state or failure) instead of the next step."""

    kind: Literal["then"] = "then"
    target: str
    bound: int | None = None
    span: Span | None = _span()


@node
class Timeout:
    kind: Literal["timeout"] = "timeout"
    duration: Expr
    target: str | None = None  # None: the failure 'timeout'
    span: Span | None = _span()


Guard = Union[Until, When, Then, Timeout]


@node
class Point:
    """`(x, y, z)` with `_` (None) for a coordinate left as it is."""

    kind: Literal["point"] = "point"
    coords: tuple[Expr | None, Expr | None, Expr | None]
    unit: str | None = None
    span: Span | None = _span()


@node
class Move:
    """`move WHO to POINT`, `move WHO by POINT`, `move WHO along +x`; WHO may be `hand`."""

    kind: Literal["move"] = "move"
    who: str
    how: Literal["to", "by", "along"]
    point: Point | None = None
    direction: str | None = None  # '+x' ... for 'along'
    speed: Expr | None = None
    guards: tuple[Guard, ...] = ()
    span: Span | None = _span()


@node
class Touch:
    """`touch f1 on 1`: a guarded move along the face's inward normal until contact."""

    kind: Literal["touch"] = "touch"
    who: str
    face: str
    speed: Expr | None = None
    guards: tuple[Guard, ...] = ()
    span: Span | None = _span()


@node
class Hold:
    """`hold f1 until ...`: keep position (e.g. wait for a condition)."""

    kind: Literal["hold"] = "hold"
    who: str
    guards: tuple[Guard, ...] = ()
    span: Span | None = _span()


Motion = Union[Move, Touch, Hold]


@node
class Step:
    """A step of a state or transition: motions run together until done or a guard fires.

    A step without a name is a single motion written directly in the body.
    """

    kind: Literal["step"] = "step"
    name: str | None = None
    description: str | None = None
    motions: tuple[Motion, ...] = ()
    senses: tuple[Sense, ...] = ()
    guards: tuple[Guard, ...] = ()
    span: Span | None = _span()


@node
class State:
    """An action state: its functional finger isolation form, settings, steps and guards."""

    kind: Literal["state"] = "state"
    name: str
    description: str | None = None
    isolation: Isolation | None = None
    use: int | None = None  # which alternative runs (1-based); None: chosen by analysis
    settings: tuple[Setting, ...] = ()
    spec: tuple[SpecRow, ...] = ()
    steps: tuple[Step, ...] = ()
    senses: tuple[Sense, ...] = ()
    guards: tuple[Guard, ...] = ()
    span: Span | None = _span()


@node
class Transition:
    """`transition A -> B`: the subsidiary action between two action states."""

    kind: Literal["transition"] = "transition"
    source: str
    target: str
    description: str | None = None
    when: Cond | None = None
    bound: int | None = None
    steps: tuple[Step, ...] = ()
    senses: tuple[Sense, ...] = ()
    guards: tuple[Guard, ...] = ()
    span: Span | None = _span()


@node
class Failure:
    """A failure state: the program ends there, classified by its name."""

    kind: Literal["failure"] = "failure"
    name: str
    description: str | None = None
    span: Span | None = _span()


@node
class Task:
    kind: Literal["task"] = "task"
    name: str
    description: str | None = None
    frame: str | None = None
    plane: str | None = None
    scene: str | None = None
    initial: str | None = None  # None: the first state
    imports: tuple[Import, ...] = ()
    fingers: tuple[Finger, ...] = ()
    faces: tuple[Face, ...] = ()
    params: tuple[Param, ...] = ()
    primitives: tuple[PrimitiveDecl, ...] = ()
    settings: tuple[Setting, ...] = ()
    states: tuple[State, ...] = ()
    transitions: tuple[Transition, ...] = ()
    failures: tuple[Failure, ...] = ()
    span: Span | None = _span()

    def state(self, name: str) -> State | None:
        return next((s for s in self.states if s.name == name), None)

    @property
    def initial_state(self) -> str | None:
        return self.initial or (self.states[0].name if self.states else None)


# ------------------------------------------------------------------ JSON, schema, validation


def discriminate(namespace: dict, names: tuple[str, ...]) -> None:
    """Rebind the unions `names` of a module to pydantic discriminated unions (on `kind`).

    Annotations here are strings, resolved when pydantic first builds a validator; a
    discriminated union validates in one step where a plain one tries every member at
    every level (exponential in the nesting depth of expressions and conditions).
    """
    from typing import Annotated, get_origin

    from pydantic import Field

    for name in names:
        u = namespace[name]
        if get_origin(u) is Union:
            namespace[name] = Annotated[u, Field(discriminator="kind")]


@lru_cache(maxsize=None)
def _adapter(cls: type) -> Any:
    from pydantic import TypeAdapter

    discriminate(globals(), ("Expr", "Cond", "Guard", "Motion"))
    return TypeAdapter(cls)


def to_json(node_: Any, *, indent: int | None = 2) -> str:
    """The node as JSON (spans included)."""
    return _adapter(type(node_)).dump_json(node_, indent=indent).decode()


def to_dict(node_: Any) -> dict:
    return _adapter(type(node_)).dump_python(node_, mode="json")


def from_json(text: str | bytes, cls: type = Task) -> Any:
    """Validate JSON into IR nodes; raises pydantic.ValidationError on bad input."""
    return _adapter(cls).validate_json(text)


def validate(data: Any, cls: type = Task) -> Any:
    """Validate Python data (dicts or nodes) into IR nodes of class `cls`."""
    return _adapter(cls).validate_python(data)


def json_schema(cls: type = Task) -> dict:
    return _adapter(cls).json_schema()


def strip_spans(obj: Any) -> Any:
    """A copy with every span set to None (for comparing JSON of equal IRs)."""
    if is_dataclass(obj) and not isinstance(obj, type):
        changes = {}
        for f in fields(obj):
            v = getattr(obj, f.name)
            if f.name == "span":
                if v is not None:
                    changes["span"] = None
            else:
                nv = strip_spans(v)
                if nv is not v:
                    changes[f.name] = nv
        return replace(obj, **changes) if changes else obj
    if isinstance(obj, tuple):
        items = tuple(strip_spans(x) for x in obj)
        return items if any(a is not b for a, b in zip(items, obj)) else obj
    return obj
