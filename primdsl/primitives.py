"""The primitive library as data: what each primitive needs and how it lowers.

A `PrimitiveDef` carries the properties the passes and the hand analysis read: whether
the primitive needs force information, the DOF and directions it needs from a moving
finger, whether the arm can realise it (so the finger may be fixed to the palm),
whether it can be the fixed side of a one-way grasp, whether `env` can be its actor,
how many actors it takes, and which *lowering* turns it into finger-axis claims.

The parameters a primitive takes belong to its lowering (`LOWERINGS`): a declared
primitive `lowers = press` takes exactly Press's parameters. Defaults here are the
library's; a task overrides them with `set`.
"""
from __future__ import annotations

from dataclasses import field
from .records import record
from typing import Literal

from . import units as U
from .source import Span

Motion = Literal["none", "line", "plane", "space"]
LoweringKind = Literal["hold", "press", "pull", "grasp", "search", "insert", "roll", "translate", "none"]

# parameter kinds besides a physical dimension
VECTOR = "vector"  # a 3-vector of a dimension, e.g. stiffness per axis
DIRECTION = "direction"  # +x, -z ...
BOOL = "bool"
INT = "int"
NAME = "name"  # an actor name


@record(kw_only=False)
class ParamSpec:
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


def _q(name: str, dim: U.Dim, default: object, doc: str) -> ParamSpec:
    return ParamSpec(name, "quantity", dim, default, doc)


@record(kw_only=False)
class Lowering:
    kind: LoweringKind
    doc: str
    params: tuple[ParamSpec, ...] = ()
    results: dict[str, str] = field(default_factory=dict)  # name -> "length" | "bool" | "force"

    def param(self, name: str) -> ParamSpec | None:
        return next((p for p in self.params if p.name == name), None)


_SETTLE = _q("settle", U.TIME, 0.2, "the force must hold this long before the action is done")

LOWERINGS: dict[str, Lowering] = {
    "hold": Lowering("hold", "hold position on every axis (Support)"),
    "press": Lowering(
        "press",
        "force along the face's inward normal; tangential axes hold position",
        (_q("force", U.FORCE, 1.0, "pressing force"), _SETTLE),
        {"done": "bool"},
    ),
    "pull": Lowering(
        "pull",
        "force along the face's outward normal; tangential axes hold position",
        (_q("force", U.FORCE, 1.0, "pulling force"), _SETTLE),
        {"done": "bool"},
    ),
    "grasp": Lowering(
        "grasp",
        "the principle of the fixed surface: the fixed actor holds position, the others push "
        "along their face's inward normal with `force`; with `acquire`, the two-threshold "
        "grasp acquisition closes the fingers first",
        (
            _q("force", U.FORCE, 2.0, "grasping force (f_thresh2 of the acquisition)"),
            ParamSpec("fixed", NAME, None, None, "the actor that is the fixed surface (default: the first)"),
            ParamSpec("acquire", BOOL, None, True, "close the fingers until contact first (Michelman's grasping strategy)"),
            _q("touch_force", U.FORCE, 0.3, "contact threshold of the finger that touches first (f_thresh1)"),
            _q("close_force", U.FORCE, 1.0, "contact threshold of the second finger (f_thresh2)"),
            _q("speed", U.VELOCITY, 0.005, "closing speed"),
            _q("travel", U.LENGTH, 0.03, "how far a finger closes before the acquisition fails"),
            _SETTLE,
        ),
        {"done": "bool", "failed": "bool", "width": "length"},
    ),
    "search": Lowering(
        "search",
        "low-stiffness impedance along the face's inward normal with a reference force, and a "
        "position stroke along `direction`; the result is the last concave of the contact-force "
        "pattern (the gap)",
        (
            ParamSpec("stiffness", VECTOR, U.STIFFNESS, (20.0, 200.0, 200.0), "impedance stiffness per axis"),
            ParamSpec("damping", VECTOR, U.DAMPING, (50.0, 50.0, 50.0), "impedance damping per axis"),
            ParamSpec("mass", VECTOR, U.MASS, (2e-6, 2e-6, 2e-6), "impedance mass per axis"),
            _q("force", U.FORCE, 0.5, "reference force into the face"),
            ParamSpec("direction", DIRECTION, None, "+z", "stroke direction along the face"),
            _q("speed", U.VELOCITY, 0.01, "stroke speed"),
            _q("stroke", U.LENGTH, 0.04, "stroke length"),
            _q("smooth", U.LENGTH, 0.0008, "the force is smoothed over this much travel"),
            _q("prominence", U.FORCE, 0.12, "a dip must be this much below its neighbouring crests"),
            _q("merge", U.LENGTH, 0.005, "dips closer than this are one"),
            _q("end_force", U.FORCE, 0.06, "the face has ended when the force stays below this ..."),
            _q("end_distance", U.LENGTH, 0.004, "... over this much travel"),
            _q("min_rise", U.FORCE, 0.35, "a dip is a gap only if the force climbs back this much"),
            ParamSpec("climb", "quantity", U.NONE, 0.3, "the gap is where the force has climbed this fraction back"),
        ),
        {"gap": "length", "found": "bool", "gaps": "number"},
    ),
    "insert": Lowering(
        "insert",
        "push along `direction` into the gap, advancing only while the push force stays "
        "under `push_limit`; along the face's normal an impedance with an up-and-down motion, "
        "and once wedged (push force over `wedge_force`) a `lift_force` opposite to the contact "
        "force the face exerts (A.9); stuck (over `max_force`, or no advance for `stall_time`): "
        "back off and retry",
        (
            ParamSpec("direction", DIRECTION, None, None, "insertion direction (default: into the face the finger touched last)"),
            _q("depth", U.LENGTH, 0.02, "how far to insert"),
            _q("speed", U.VELOCITY, 0.01, "insertion speed"),
            _q("dither", U.LENGTH, 0.0015, "amplitude of the up-and-down motion"),
            _q("frequency", U.FREQUENCY, 4.0, "frequency of the up-and-down motion"),
            _q("stiffness", U.STIFFNESS, 300.0, "impedance stiffness along the face's normal"),
            _q("damping", U.DAMPING, 5.0, "impedance damping along the face's normal"),
            _q("push_limit", U.FORCE, 2.0, "the push pauses while its force is above this"),
            _q("wedge_force", U.FORCE, 0.3, "push force that means the finger is wedged under the face"),
            _q("lift_force", U.FORCE, 1.5, "force along the face's inward normal once wedged"),
            _q("max_force", U.FORCE, 3.5, "push force that means the finger is stuck"),
            _q("stall_time", U.TIME, 1.0, "held back this long in all without `stall_distance` of progress: stuck"),
            _q("stall_distance", U.LENGTH, 0.001, "progress that restarts the stall count"),
            ParamSpec("retries", INT, None, 2, "how often to back off and try again"),
            _q("backoff", U.LENGTH, 0.003, "how far to back off before a retry"),
        ),
        {"done": "bool", "failed": "bool", "stalled": "bool"},
    ),
    "roll": Lowering(
        "roll",
        "Michelman's log-roll: each actor moves along the tangent axis x normal of its face by "
        "radius*angle, so opposing fingers move opposite ways and the object turns about `axis`",
        (
            _q("angle", U.ANGLE, 1.5707963267948966, "rotation angle"),
            _q("radius", U.LENGTH, None, "radius of the rolled object (e.g. sensed after the grasp)"),
            ParamSpec("axis", DIRECTION, None, "+z", "rotation axis"),
            _q("speed", U.VELOCITY, 0.01, "fingertip speed"),
            _q("delay", U.TIME, 0.0, "wait this long before rolling (e.g. until a press has built up)"),
        ),
        {"done": "bool"},
    ),
    "translate": Lowering(
        "translate",
        "translation: position trajectory of `distance` along `direction` (default: the face's "
        "outward normal)",
        (
            _q("distance", U.LENGTH, 0.001, "how far"),
            ParamSpec("direction", DIRECTION, None, None, "direction (default: the face's outward normal)"),
            _q("speed", U.VELOCITY, 0.005, "speed"),
        ),
        {"done": "bool"},
    ),
    "none": Lowering("none", "not executable: a primitive for analysis only"),
}


@record(kw_only=False)
class PrimitiveDef:
    name: str
    description: str
    needs_force: bool
    dof: int
    motion: Motion
    arm: bool
    env: bool
    min_actors: int
    max_actors: int | None
    lowering: LoweringKind
    one_way: bool = False  # can be done with one fixed finger and one moving finger
    defaults: dict[str, object] = field(default_factory=dict)  # declared default values (IR exprs)
    builtin: bool = False
    span: Span | None = None

    @property
    def lowers(self) -> Lowering:
        return LOWERINGS[self.lowering]


BUILTINS: dict[str, PrimitiveDef] = {
    p.name: p
    for p in (
        PrimitiveDef(
            "Support", "support an object with a position-controlled finger (or the environment)",
            needs_force=False, dof=0, motion="none", arm=True, env=True, min_actors=1, max_actors=None,
            lowering="hold", builtin=True,
        ),
        PrimitiveDef(
            "Press", "press an object with a force-controlled finger",
            needs_force=True, dof=1, motion="line", arm=True, env=False, min_actors=1, max_actors=None,
            lowering="press", builtin=True,
        ),
        PrimitiveDef(
            "Grasp", "grasp an object between actors",
            needs_force=True, dof=1, motion="line", arm=False, env=True, min_actors=1, max_actors=None,
            lowering="grasp", one_way=True, builtin=True,
        ),
        PrimitiveDef(
            "Search", "search for a gap by force sensing while stroking a face",
            needs_force=True, dof=2, motion="plane", arm=False, env=False, min_actors=1, max_actors=1,
            lowering="search", builtin=True,
        ),
        PrimitiveDef(
            "Insert", "insert a finger into a gap",
            needs_force=True, dof=2, motion="plane", arm=False, env=False, min_actors=1, max_actors=1,
            lowering="insert", builtin=True,
        ),
    )
}

#: the properties a `primitive` declaration may give, with their kinds
DECL_PROPS: dict[str, str] = {
    "force": BOOL,
    "dof": INT,
    "motion": NAME,
    "arm": BOOL,
    "env": BOOL,
    "one_way": BOOL,
    "actors": INT,
    "min_actors": INT,
    "max_actors": INT,
    "lowers": NAME,
}
