"""The program: a state machine of hybrid position/force/impedance setpoints with guards.

This is what `primdsl compile --emit program` prints and what the interpreter runs.
Every value is SI (m, N, s, rad, kg). Each `PState` gives every finger axis exactly one
mode (`p`, `f` or `i`), the hand's motion, the runtime activities, what to sense at entry
and exit, the guards watched every tick, the completion condition and the exits tried in
order, and keeps the span of its source so a failure can point at it. Expressions are
evaluated by the interpreter when a state is entered (setpoints) or every tick (conditions).
"""
from __future__ import annotations

from dataclasses import field
from typing import Literal, Union

from ..records import record
from ..source import Span

_CONFIG = {"extra": "forbid"}


def _node(cls):
    cls.__pydantic_config__ = _CONFIG
    return record(cls)


# ------------------------------------------------------------------ runtime expressions


@_node
class Const:
    kind: Literal["const"] = "const"
    value: float


@_node
class Sensed:
    """A value sensed earlier in the run (`sense x0 = ...`)."""

    kind: Literal["sensed"] = "sensed"
    name: str


@_node
class Result:
    """A result of a primitive action: `Search3.gap`, `Insert2.failed`."""

    kind: Literal["result"] = "result"
    action: str
    name: str


@_node
class Measure:
    """position(who), force(f), force(f, face), contact(f), distance(a, b), width(a, b),
    moved(who), elapsed, radius(f), round(f, axis) (0 when f's tip is straight along the
    axis, a pad; 1 when it is round there); `component` picks x, y, z or norm of a vector."""

    kind: Literal["measure"] = "measure"
    func: str
    args: tuple[str, ...] = ()
    normal: tuple[float, float, float] | None = None  # force(f, face): the face's inward normal
    component: str | None = None
    threshold: "PExpr | None" = None  # contact(f, force): over this force (N); None: CONTACT_FORCE


@_node
class Op:
    kind: Literal["op"] = "op"
    op: Literal["+", "-", "*", "/", "neg", "abs", "min", "max", "sin", "cos"]  # sin, cos of radians
    args: tuple["PExpr", ...]


PExpr = Union[Const, Sensed, Result, Measure, Op]


@_node
class PCompare:
    kind: Literal["compare"] = "compare"
    op: Literal[">", ">=", "<", "<=", "==", "!="]
    left: PExpr
    right: PExpr
    hold: float = 0.0  # seconds it must hold


@_node
class PTruth:
    kind: Literal["truth"] = "truth"
    expr: PExpr
    hold: float = 0.0


@_node
class PAll:
    kind: Literal["all"] = "all"
    items: tuple["PCond", ...]


@_node
class PAny:
    kind: Literal["any"] = "any"
    items: tuple["PCond", ...]


@_node
class PNot:
    kind: Literal["not"] = "not"
    item: "PCond"


@_node
class PTrue:
    kind: Literal["true"] = "true"


@_node
class Arrived:
    """True once every trajectory of the state (or of the named fingers) has arrived."""

    kind: Literal["arrived"] = "arrived"
    fingers: tuple[str, ...] = ()  # () = all


PCond = Union[PCompare, PTruth, PAll, PAny, PNot, PTrue, Arrived]

# ------------------------------------------------------------------ setpoints


@_node
class AxisProgram:
    """What one finger axis does in a state.

    p: hold (`target` None) or go to `target` (absolute, or an offset when `relative`)
       at `speed` (None: at once), or keep moving at `velocity` (a guarded move).
    f: apply `force` along the axis.
    i: impedance around the p-target with `stiffness`, `damping`, `mass`, reference `force`.
    """

    mode: Literal["p", "f", "i"]
    target: PExpr | None = None
    relative: bool = False
    speed: PExpr | None = None
    velocity: PExpr | None = None
    delay: float = 0.0  # s before a trajectory starts
    force: PExpr | None = None
    stiffness: float | None = None
    damping: float | None = None
    mass: float | None = None
    source: str = "hold"  # what claimed it: 'Press1(f1)', 'move f2 to ...', 'spec', 'hold'
    override: bool = False  # set by an explicit spec row
    span: Span | None = None
    #: how a p/f table shows a target too long to read: `shown` in its place (None: no
    #: expression) and `note` after it, e.g. the log-roll's "+radius*1.571; arc if round"
    shown: PExpr | None = None
    note: str | None = None


@_node
class Activity:
    """A runtime behaviour beyond fixed setpoints.

    search: record (stroke position, normal force) of `finger` and find the gaps at exit;
    insert: pause the push while its force is high, move `axis` (the face's normal) up and
    down, and push along the face's inward normal (`sign`) once wedged. Each kind is run
    by its module of `primdsl.runtime.activities`.
    """

    kind: str  # a kind of primdsl.runtime.activities.ACTIVITIES: search, insert, ...
    action: str  # the action label it belongs to, e.g. 'Search3'
    finger: str
    axis: str  # search: the pushing (normal) axis; dither: the dithered axis
    stroke_axis: str | None = None
    sign: float = 1.0  # search: sign of the stroke; dither: sign of the inward normal
    params: dict[str, float] = field(default_factory=dict)
    #: settings written in terms of the hand (``1.5 N + k * (radius(f2) - r2)``): known when
    #: the trial starts, not when compiling; the interpreter evaluates them when the state is
    #: entered, and each takes the place of the `params` value of its name
    settings: dict[str, "PExpr"] = field(default_factory=dict)


@_node
class PSense:
    name: str
    value: PExpr
    at: Literal["start", "end"] = "end"
    span: Span | None = None


@_node
class SetResult:
    """Set a primitive's result when the state is left this way (e.g. Insert2.failed)."""

    action: str
    name: str
    value: float


@_node
class PGuard:
    """watch: checked every tick; exit: tried in order once the state is done."""

    kind: Literal["watch", "exit"]
    cond: PCond
    target: str  # a program state or a failure
    bound: int | None = None  # at most N times
    counter: str | None = None  # name of the loop counter (shared by the edges of one loop)
    on_exceed: str | None = None  # where to go when the bound is exceeded
    results: tuple[SetResult, ...] = ()
    span: Span | None = None


@_node
class PState:
    name: str
    origin: str  # the action state or transition ('B', 'B->C')
    role: Literal["state", "step", "acquire", "transition", "retry"]
    description: str | None = None
    fingers: dict[str, dict[str, AxisProgram]] = field(default_factory=dict)
    hand: dict[str, AxisProgram] | None = None
    activities: tuple[Activity, ...] = ()
    senses: tuple[PSense, ...] = ()
    guards: tuple[PGuard, ...] = ()
    done: PCond = PTrue()
    timeout: float | None = None  # None: derived at entry from the trajectories (2x + 2 s), else 10 s
    timeout_target: str = "timeout"
    alternative: int | None = None  # which alternative of the action state runs (1-based)
    span: Span | None = None


@_node
class PFailure:
    name: str
    description: str | None = None
    span: Span | None = None


@_node
class Program:
    task: str
    fingers: tuple[str, ...]
    plane: str | None
    scene: str | None
    params: dict[str, float | tuple[float, ...]]
    initial: str
    states: tuple[PState, ...]
    failures: tuple[PFailure, ...]
    goal: str = "done"
    source: str | None = None  # path of the task file

    def state(self, name: str) -> PState:
        for s in self.states:
            if s.name == name:
                return s
        raise KeyError(name)

    @property
    def names(self) -> dict[str, PState]:
        return {s.name: s for s in self.states}


# ------------------------------------------------------------------ JSON


def _adapter():
    from ..ir import _adapter as adapter
    from ..ir import discriminate

    discriminate(globals(), ("PExpr", "PCond"))
    return adapter(Program)


def to_json(program: Program, indent: int | None = 2) -> str:
    return _adapter().dump_json(program, indent=indent).decode()


def from_json(text: str | bytes) -> Program:
    return _adapter().validate_json(text)


def json_schema() -> dict:
    return _adapter().json_schema()
