"""Scope: the symbol tables of a task, built once and read by every later pass.

After `build_scope` runs, `Scope` knows every finger, face, parameter, primitive
(built-in, imported, declared), state, failure, step and sensed value by name, and has
reported duplicates (D001) and malformed primitive declarations (V0xx). Nothing here
looks inside expressions; `exprs.Typer` does that.
"""
from __future__ import annotations

from dataclasses import field
from ..records import record

from .. import ir
from ..diagnostics import Note, Sink
from ..primitives import BUILTINS, DECL_PROPS, LOWERINGS, PrimitiveDef, find_lowering
from ..names import ENV, HAND


@record(frozen=False, kw_only=False)
class Scope:
    task: ir.Task
    libraries: tuple[ir.Task, ...] = ()
    fingers: dict[str, ir.Finger] = field(default_factory=dict)
    faces: dict[str, ir.Face] = field(default_factory=dict)
    params: dict[str, ir.Param] = field(default_factory=dict)
    primitives: dict[str, PrimitiveDef] = field(default_factory=dict)
    states: dict[str, ir.State] = field(default_factory=dict)
    failures: dict[str, ir.Failure] = field(default_factory=dict)
    sensed: dict[str, ir.Sense] = field(default_factory=dict)
    goal: str | None = None

    @property
    def actors(self) -> list[str]:
        return [*self.fingers, ENV]

    def steps_of(self, body: ir.State | ir.Transition) -> dict[str, ir.Step]:
        return {s.name: s for s in body.steps if s.name}


def _first(table: dict, name: str, node, sink: Sink, what: str) -> None:
    if name in table:
        sink.error("D001", f"{what} '{name}' is declared twice", node.span, notes=[Note("first declared here", table[name].span)])
    else:
        table[name] = node


def _bool(v: ir.Expr) -> bool | None:
    return v.value if isinstance(v, ir.Bool) else None


def _int(v: ir.Expr) -> int | None:
    if isinstance(v, ir.Number) and v.unit is None and float(v.value).is_integer():
        return int(v.value)
    return None


def primitive_from_decl(decl: ir.PrimitiveDecl, sink: Sink) -> PrimitiveDef:
    """A declared primitive as library data; bad properties are reported."""
    props: dict[str, object] = {}
    defaults: dict[str, object] = {}
    lowering = "none"
    seen: dict[str, ir.Assign] = {}
    for a in decl.props:
        if a.name in seen:
            sink.error("D001", f"property '{a.name}' of primitive '{decl.name}' is given twice", a.span)
            continue
        seen[a.name] = a
        kind = DECL_PROPS.get(a.name)
        if kind is None:
            continue  # a parameter default, checked once the lowering is known
        if kind == "bool":
            val = _bool(a.value)
        elif kind == "int":
            val = _int(a.value)
        else:
            val = a.value.name if isinstance(a.value, ir.Ref) else None
        if val is None:
            sink.error("V002", f"property '{a.name}' of a primitive takes {'true or false' if kind == 'bool' else 'a whole number' if kind == 'int' else 'a name'}", a.value.span)
            continue
        props[a.name] = val
    if "lowers" in props:
        lowering = str(props["lowers"])
        if lowering not in LOWERINGS:
            from ..diagnostics import did_you_mean

            sink.error("V003", f"unknown lowering '{lowering}'{did_you_mean(lowering, LOWERINGS)}", seen["lowers"].value.span,
                       help="one of: " + ", ".join(LOWERINGS))
            lowering = "none"
    motion = str(props.get("motion", "none"))
    if motion not in ("none", "line", "plane", "space"):
        sink.error("V004", f"motion '{motion}' must be none, line, plane or space", seen["motion"].value.span)
        motion = "none"
    low = find_lowering(lowering)
    if isinstance(low, str):  # announced by a package, and its entry point cannot be loaded
        sink.error("V003", low, seen["lowers"].value.span)
        lowering, low = "none", LOWERINGS.get("none")
    for a in decl.props:
        if a.name not in DECL_PROPS and low.param(a.name) is None:
            from ..diagnostics import did_you_mean

            known = list(DECL_PROPS) + [p.name for p in low.params]
            sink.error("N007", f"'{a.name}' is neither a primitive property nor a parameter of the '{lowering}' lowering{did_you_mean(a.name, known)}", a.span)
        elif a.name not in DECL_PROPS:
            defaults[a.name] = a.value
    exact = props.get("actors")
    min_a = int(props.get("min_actors", exact if exact is not None else 1))  # type: ignore[arg-type]
    max_a = props.get("max_actors", exact)
    return PrimitiveDef(
        name=decl.name,
        description=decl.description or "",
        needs_force=bool(props.get("force", False)),
        dof=int(props.get("dof", 0)),  # type: ignore[arg-type]
        motion=motion,  # type: ignore[arg-type]
        arm=bool(props.get("arm", False)),
        env=bool(props.get("env", False)),
        min_actors=min_a,
        max_actors=int(max_a) if max_a is not None else None,  # type: ignore[arg-type]
        lowering=lowering,  # type: ignore[arg-type]
        one_way=bool(props.get("one_way", False)),
        defaults=defaults,
        span=decl.span,
    )


def _declare_primitives(task: ir.Task, scope: Scope, sink: Sink, origin: dict[str, ir.PrimitiveDecl]) -> None:
    for decl in task.primitives:
        if decl.name in BUILTINS:
            sink.error("D001", f"'{decl.name}' is a built-in primitive and cannot be declared again", decl.span)
            continue
        if decl.name in origin:
            sink.error("D001", f"primitive '{decl.name}' is declared twice", decl.span, notes=[Note("first declared here", origin[decl.name].span)])
            continue
        if decl.name[:1].islower() or decl.name[-1:].isdigit():
            sink.error("V005", f"primitive name '{decl.name}' must start with a capital letter and not end in a digit", decl.span,
                       help="the digits after a primitive's name are the task faces it acts on")
        origin[decl.name] = decl
        scope.primitives[decl.name] = primitive_from_decl(decl, sink)


def build_scope(task: ir.Task, libraries: tuple[ir.Task, ...], sink: Sink) -> Scope:
    scope = Scope(task=task, libraries=libraries)
    scope.primitives.update(BUILTINS)
    origin: dict[str, ir.PrimitiveDecl] = {}
    for lib in libraries:
        _declare_primitives(lib, scope, sink, origin)
        for p in lib.params:
            scope.params.setdefault(p.name, p)
    _declare_primitives(task, scope, sink, origin)
    for f in task.fingers:
        if f.name in (ENV, HAND):
            sink.error("V006", f"'{f.name}' is reserved and cannot name a finger", f.span)
            continue
        _first(scope.fingers, f.name, f, sink, "finger")
    for face in task.faces:
        _first(scope.faces, face.id, face, sink, "face")
    for p in task.params:
        if p.name in scope.params and scope.params[p.name] not in task.params:
            scope.params[p.name] = p  # the task's own value wins over a library's
            continue
        _first(scope.params, p.name, p, sink, "parameter")
    for s in task.states:
        _first(scope.states, s.name, s, sink, "state")
        steps: dict[str, ir.Step] = {}
        for st in s.steps:
            if st.name:
                _first(steps, st.name, st, sink, f"step of state '{s.name}'")
    for t in task.transitions:
        steps = {}
        for st in t.steps:
            if st.name:
                _first(steps, st.name, st, sink, "step of the transition")
    for fl in task.failures:
        if fl.name in scope.states:
            sink.error("D001", f"'{fl.name}' names both a state and a failure", fl.span, notes=[Note("the state", scope.states[fl.name].span)])
            continue
        _first(scope.failures, fl.name, fl, sink, "failure")
    for sense in _all_senses(task):
        if sense.name in scope.params:
            sink.error("D001", f"sensed value '{sense.name}' has the name of a parameter", sense.span, notes=[Note("the parameter", scope.params[sense.name].span)])
        scope.sensed.setdefault(sense.name, sense)
    scope.goal = _goal(task)
    return scope


def _all_senses(task: ir.Task):
    for body in (*task.states, *task.transitions):
        yield from body.senses
        for st in body.steps:
            yield from st.senses


def _goal(task: ir.Task) -> str | None:
    """The goal state: the last state that no transition leaves."""
    sources = {t.source for t in task.transitions}
    for s in reversed(task.states):
        if s.name not in sources:
            return s.name
    return None
