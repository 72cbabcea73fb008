"""Table I: the primitive actions assigned to each finger in every action state.

`table_one(doc)` takes, for every action state in file order, the alternative that
`choose_alternative` picks and lists per task finger (declared order) the labels of the
primitive actions it takes part in; `uses` lists every (state, group, primitive action)
with the fixed side the task names for it, which is all the requirements derivation
reads. These are light records (no pydantic): the report builds them on every run.
docs/analysis.md, "Table I".
"""
from __future__ import annotations

from typing import Literal

from .. import ir
from ..diagnostics import CheckError
from ..primitives import BUILTINS, PrimitiveDef
from ..records import record
from ..passes.choice import ENV, choose_alternative
from .constraints import ConstraintState, constraint_of



@record
class Use:
    """One primitive action of the alternative used in a state."""

    state: str
    group: int  # index of its group ('/'-separated) in the alternative
    action: ir.PrimitiveAction
    prim: PrimitiveDef
    fixed_side: str | None = None  # the actor the task names as its fixed side (`fixed = f1`), if any
    env_holds: bool = False  # the environment constrains the target in this state (State A or B)

    @property
    def fingers(self) -> tuple[str, ...]:
        return tuple(a for a in self.action.actors if a != ENV)


@record
class Row:
    """One action state of Table I."""

    state: str
    description: str | None
    alternative: int | None  # 0-based index of the alternative used; None: no isolation form
    alternatives: int  # how many the state has
    why: str  # why that alternative
    form: str  # the alternative used, as written ('' when there is none)
    cells: dict[str, tuple[str, ...]]  # finger -> labels of its primitive actions
    groups: tuple[tuple[str, ...], ...]  # fingers of each group that has fingers
    uses: tuple[Use, ...]
    constraint: ConstraintState | None  # Sec. III.A, see `primdsl.analysis.constraints`
    constraint_why: str


@record
class TableOne:
    task: str
    description: str | None
    plane: str | None  # the task plane ('xz'), None when the task names none
    fingers: tuple[str, ...]
    rows: tuple[Row, ...]

    @property
    def uses(self) -> tuple[Use, ...]:
        return tuple(u for r in self.rows for u in r.uses)

    def row(self, state: str) -> Row:
        return next(r for r in self.rows if r.state == state)

    def as_dict(self) -> dict[str, dict[str, list[str]]]:
        """{STATE: {FINGER: [label, ...]}}, the report's JSON `table`."""
        return {r.state: {f: list(r.cells[f]) for f in self.fingers} for r in self.rows}

    def without(self, state: str) -> "TableOne":
        """The same table with one state left out (for comparing tasks that differ by a state)."""
        return TableOne(task=self.task, description=self.description, plane=self.plane, fingers=self.fingers,
                        rows=tuple(r for r in self.rows if r.state != state))


def checked(doc) -> tuple[ir.Task, dict[str, PrimitiveDef], tuple[str, ...]]:
    """(task, primitives by name, task fingers) of a loaded document without errors.

    Raises `CheckError` for a document with errors: the analysis is defined on clean tasks.
    """
    task = getattr(doc, "task", None)
    if task is None or any(d.is_error for d in getattr(doc, "diagnostics", ())):
        raise CheckError(getattr(doc, "diagnostics", ()), getattr(doc, "sources", {}))
    scope = getattr(doc, "scope", None)
    if scope is None:
        from ..diagnostics import Sink
        from ..passes import build_scope

        scope = build_scope(task, tuple(getattr(doc, "libraries", ())), Sink())
    prims = dict(BUILTINS)
    prims.update(scope.primitives)
    return task, prims, tuple(scope.fingers)


def _fixed_side(task: ir.Task, state: ir.State, action: ir.PrimitiveAction, prim: PrimitiveDef) -> str | None:
    """The `fixed` parameter of an action, when its lowering has one and the task sets it.

    Same override order as the lowering: declared default < task `set` < state `set`, each
    `set` naming the primitive or the action's label.
    """
    if prim.lowers.param("fixed") is None:
        return None
    value = prim.defaults.get("fixed")
    for settings in (task.settings, state.settings):
        for s in settings:
            if s.target in (prim.name, action.label):
                value = next((a.value for a in s.values if a.name == "fixed"), value)
    return value.name if isinstance(value, ir.Ref) else None


def table_one(doc) -> TableOne:
    """Table I of a checked document (see the module docstring)."""

    task, prims, fingers = checked(doc)
    rows = []
    for state in task.states:
        iso = state.isolation
        if iso is None:
            rows.append(Row(state=state.name, description=state.description, alternative=None, alternatives=0,
                            why="the state has no isolation form", form="", cells={f: () for f in fingers},
                            groups=(), uses=(), constraint=None,
                            constraint_why="the state gives no isolation form"))
            continue
        index, why = choose_alternative(state)
        alt = iso.alternatives[index]
        env_holds = any(ENV in a.actors for a in alt.actions)
        uses = tuple(Use(state=state.name, group=g, action=a, prim=prims[a.primitive],
                         fixed_side=_fixed_side(task, state, a, prims[a.primitive]), env_holds=env_holds)
                     for g, group in enumerate(alt.groups) for a in group.actions)
        cells = {f: tuple(dict.fromkeys(u.action.label for u in uses if f in u.action.actors)) for f in fingers}
        groups = tuple(fs for fs in (tuple(dict.fromkeys(f for u in uses if u.group == g for f in u.fingers))
                                     for g in range(len(alt.groups))) if fs)
        constraint, constraint_why = constraint_of(alt)
        rows.append(Row(state=state.name, description=state.description, alternative=index,
                        alternatives=len(iso.alternatives), why=why, form=str(alt), cells=cells, groups=groups,
                        uses=uses, constraint=constraint, constraint_why=constraint_why))
    plane = task.plane if task.plane in ("xy", "xz", "yz") else None
    return TableOne(task=task.name, description=task.description, plane=plane, fingers=fingers, rows=tuple(rows))


def constraint_states(doc) -> dict[str, ConstraintState | None]:
    """{STATE: "A" | "B" | "C"} for every action state of a checked document, in file order."""
    return {row.state: row.constraint for row in table_one(doc).rows}
