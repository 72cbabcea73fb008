"""The primitive library as data: what each primitive needs and how it lowers.

A `PrimitiveDef` carries the properties the passes and the hand analysis read (force
information, the DOF and directions it needs, whether the arm can realise it, whether it
can be the fixed side of a one-way grasp, whether `env` can act, how many actors) and the
*lowering* that turns it into finger-axis claims. Its parameters belong to that lowering
(`LOWERINGS`, re-exported here): ``lowers = press`` takes exactly Press's parameters with
their defaults, which a task overrides with `set`. docs/language.md, "The primitive library".
"""
from __future__ import annotations

from dataclasses import field
from .records import record
from typing import Literal

from .lowerings import BOOL, DIRECTION, INT, LOWERINGS, NAME, VECTOR, Lowering, ParamSpec, find_lowering
from .source import Span

__all__ = ["PrimitiveDef", "BUILTINS", "DECL_PROPS", "LOWERINGS", "Lowering", "ParamSpec", "find_lowering", "Motion", "LoweringKind",
           "BOOL", "DIRECTION", "INT", "NAME", "VECTOR"]

Motion = Literal["none", "line", "plane", "space"]
LoweringKind = str  # a name in LOWERINGS: hold, press, pull, grasp, search, insert, roll, translate, none, ...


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
        return LOWERINGS.get(self.lowering)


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
