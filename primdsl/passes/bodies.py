"""Inside states and transitions: settings, hybrid specs, motions, senses and guards.

After this pass, every `set` names a primitive or an action of its state and only
parameters of that primitive's lowering, with values of the right unit; every spec row
names a finger and gives each axis at most once; every motion moves a finger or the
hand with lengths and speeds; every guard's target is a step, a state or a failure;
every transition joins two states; and every parameter value has a unit it can have.
"""
from __future__ import annotations

from .. import ir
from .. import units as U
from ..diagnostics import Note, Sink, did_you_mean
from ..primitives import BOOL, DIRECTION, INT, NAME, VECTOR, ParamSpec
from .exprs import Typer
from .scope import ENV, HAND, Scope


#: settings of these dimensions must be positive (or not negative): code, zero allowed.
#: A primitive's forces are magnitudes (the lowering gives them their direction).
_SIGNS: dict[U.Dim, tuple[str, bool]] = {U.VELOCITY: ("V012", False), U.FORCE: ("V014", False), U.TIME: ("V013", True)}


def _check_value(spec: ParamSpec, value: ir.Expr, typer: Typer, sink: Sink, where: str) -> None:
    if spec.kind == "quantity":
        sign = _SIGNS.get(spec.dim)  # type: ignore[arg-type]
        if sign is None:
            typer.expect(value, spec.dim, f"'{spec.name}'")  # type: ignore[arg-type]
        else:
            typer.expect_sign(value, spec.dim, f"'{spec.name}'", sign[0], zero_ok=sign[1])  # type: ignore[arg-type]
    elif spec.kind == VECTOR:
        t = typer.expr(value)
        if t.kind == "?":
            return
        if t.kind not in ("q", "v") or t.dim != spec.dim:
            got = t.describe()
            if t.kind in ("q", "v") and t.dim == U.NONE:
                sink.error("U003", f"'{spec.name}' needs a unit: it is {spec.describe()}", value.span,
                           help=f"e.g. (1, 1, 1) {U.unit_of(spec.dim)}")  # type: ignore[arg-type]
            else:
                sink.error("U001", f"expected {spec.describe()} for '{spec.name}', got {got}", value.span)
        elif isinstance(value, ir.Vector) and len(value.items) != 3:
            sink.error("U005", f"'{spec.name}' has one value per axis: 3 items, not {len(value.items)}", value.span)
    elif spec.kind == DIRECTION:
        if not isinstance(value, ir.Direction):
            sink.error("U001", f"'{spec.name}' is a direction such as +z", value.span)
    elif spec.kind == BOOL:
        if not isinstance(value, ir.Bool):
            sink.error("U001", f"'{spec.name}' is true or false", value.span)
    elif spec.kind == INT:
        if not (isinstance(value, ir.Number) and value.unit is None and float(value.value).is_integer() and value.value >= 0):
            sink.error("U001", f"'{spec.name}' is a whole number", value.span)
    elif spec.kind == NAME:
        if not isinstance(value, ir.Ref):
            sink.error("U001", f"'{spec.name}' is an actor name", value.span)
        elif value.name not in typer.scope.fingers and value.name != ENV:
            sink.error("N002", f"unknown actor '{value.name}'{did_you_mean(value.name, typer.scope.actors)}", value.span)


def _labels_in(state: ir.State | None) -> dict[str, ir.PrimitiveAction]:
    if state is None or state.isolation is None:
        return {}
    return {a.label: a for alt in state.isolation.alternatives for a in alt.actions}


def check_setting(s: ir.Setting, scope: Scope, typer: Typer, sink: Sink, state: ir.State | None) -> None:
    labels = _labels_in(state)
    if state is None:
        for st in scope.task.states:
            labels.update({k: v for k, v in _labels_in(st).items() if k not in labels})
    prim_name = None
    if s.target in labels:
        prim_name = labels[s.target].primitive
    elif s.target in scope.primitives:
        prim_name = s.target
        if state is not None and not any(a.primitive == s.target for a in labels.values()):
            sink.warning("W001", f"state '{state.name}' has no {s.target} action; this setting does nothing", s.span)
    else:
        cands = [*labels, *scope.primitives]
        where = f" of state '{state.name}'" if state else ""
        sink.error("N006", f"'{s.target}' is neither a primitive nor an action{where}{did_you_mean(s.target, cands)}", s.span)
        return
    prim = scope.primitives.get(prim_name) if prim_name else None
    if prim is None:
        return  # the unknown primitive is reported where it is used
    low = prim.lowers
    seen: dict[str, ir.Assign] = {}
    for a in s.values:
        if a.name in seen:
            sink.error("D001", f"'{a.name}' is set twice", a.span, notes=[Note("first set here", seen[a.name].span)])
            continue
        seen[a.name] = a
        spec = low.param(a.name)
        if spec is None:
            names = [p.name for p in low.params]
            sink.error("N007", f"{prim.name} has no parameter '{a.name}'{did_you_mean(a.name, names)}", a.span,
                       help=("its parameters: " + ", ".join(names)) if names else f"{prim.name} takes no parameters")
            continue
        _check_value(spec, a.value, typer, sink, s.target)


_IMPEDANCE = {"stiffness": U.STIFFNESS, "damping": U.DAMPING, "mass": U.MASS, "force": U.FORCE, "target": U.LENGTH}


def check_spec(state: ir.State, scope: Scope, typer: Typer, sink: Sink) -> None:
    rows: dict[str, ir.SpecRow] = {}
    for row in state.spec:
        if row.finger not in scope.fingers:
            sink.error("N002", f"unknown finger '{row.finger}'{did_you_mean(row.finger, scope.fingers)}", row.span)
        if row.finger in rows:
            sink.error("D001", f"finger '{row.finger}' has two spec rows", row.span, notes=[Note("first row", rows[row.finger].span)])
        rows[row.finger] = row
        axes: dict[str, ir.AxisSpec] = {}
        for ax in row.axes:
            if ax.axis in axes:
                sink.error("D001", f"axis {ax.axis} of '{row.finger}' is specified twice", ax.span, notes=[Note("first here", axes[ax.axis].span)])
            axes[ax.axis] = ax
            if ax.mode == "f":
                typer.expect(ax.value, U.FORCE, "a force command")
            elif ax.mode == "p":
                typer.expect(ax.value, U.LENGTH, "a position target")
            else:
                for a in ax.params:
                    dim = _IMPEDANCE.get(a.name)
                    if dim is None:
                        sink.error("N007", f"impedance has no parameter '{a.name}'{did_you_mean(a.name, _IMPEDANCE)}", a.span,
                                   help="its parameters: " + ", ".join(_IMPEDANCE))
                    else:
                        typer.expect(a.value, dim, f"'{a.name}'")


def _who(name: str, scope: Scope, sink: Sink, span) -> None:
    if name == ENV:
        sink.error("A005", "the environment does not move: move a finger or the hand", span)
    elif name != HAND and name not in scope.fingers:
        sink.error("N002", f"unknown finger '{name}'{did_you_mean(name, [*scope.fingers, HAND])}", span)


def check_guard(g, scope: Scope, typer: Typer, sink: Sink, steps: dict[str, ir.Step]) -> None:
    if isinstance(g, ir.Until):
        typer.cond(g.cond)
        return
    if isinstance(g, ir.When):
        typer.cond(g.cond)
        target = g.target
    elif isinstance(g, ir.Then):
        target = g.target
    else:
        typer.expect_sign(g.duration, U.TIME, "a timeout", "V013")
        target = g.target
        if target is None:
            return
    if target not in steps and target not in scope.states and target not in scope.failures:
        cands = [*steps, *scope.states, *scope.failures]
        sink.error("N004", f"unknown step, state or failure '{target}'{did_you_mean(target, cands)}", g.span,
                   help=f"declare it with: failure {target} \"what went wrong\"" if not did_you_mean(target, cands) else None)


def check_motion(m, scope: Scope, typer: Typer, sink: Sink, steps: dict[str, ir.Step]) -> None:
    _who(m.who, scope, sink, m.span)
    if isinstance(m, ir.Move):
        if m.point is not None:
            unit_dim = None
            if m.point.unit:
                try:
                    unit_dim = U.parse_unit(m.point.unit).dim
                except U.UnitError as exc:
                    sink.error(exc.code, str(exc), m.point.span)
                if unit_dim is not None and unit_dim != U.LENGTH:
                    sink.error("U001", f"a point is in lengths, not {U.describe(unit_dim)}", m.point.span)
            for c in m.point.coords:
                if c is None:
                    continue
                if unit_dim is not None:
                    t = typer.expr(c)
                    if t.kind == "q" and t.dim not in (U.NONE, U.LENGTH):
                        sink.error("U001", f"expected a length, got {t.describe()}", c.span)
                else:
                    typer.expect(c, U.LENGTH, "a coordinate")
        typer.expect_sign(m.speed, U.VELOCITY, "a speed", "V012")
    elif isinstance(m, ir.Touch):
        if m.face not in scope.faces:
            sink.error("N003", f"unknown task face '{m.face}'{did_you_mean(m.face, scope.faces)}", m.span)
        if m.who == HAND:
            sink.error("A005", "touch moves a finger onto a face; the hand has no fingertip", m.span)
        typer.expect_sign(m.speed, U.VELOCITY, "a speed", "V012")
    for g in m.guards:
        check_guard(g, scope, typer, sink, steps)


def check_body(body: ir.State | ir.Transition, scope: Scope, typer: Typer, sink: Sink) -> None:
    steps = scope.steps_of(body)
    for st in body.steps:
        for m in st.motions:
            check_motion(m, scope, typer, sink, steps)
        for s in st.senses:
            typer.expr(s.value)
        for g in st.guards:
            check_guard(g, scope, typer, sink, steps)
    for s in body.senses:
        typer.expr(s.value)
    for g in body.guards:
        check_guard(g, scope, typer, sink, steps)


def check_transition(t: ir.Transition, scope: Scope, typer: Typer, sink: Sink) -> None:
    for end in (t.source, t.target):
        if end not in scope.states:
            hint = did_you_mean(end, scope.states)
            extra = " (a failure is reached by a guard, e.g. 'timeout 5 s -> " + end + "')" if end in scope.failures else ""
            sink.error("N004", f"unknown state '{end}'{hint}{extra}", t.span)
    if t.when is not None:
        typer.cond(t.when)
    check_body(t, scope, typer, sink)


def run(scope: Scope, sink: Sink, typer: Typer) -> None:
    task = scope.task
    for p in task.params:
        t = typer.expr(p.value)
        if t.kind not in ("q", "v", "b", "dir", "?"):
            sink.error("U001", f"parameter '{p.name}' must be a quantity, not {t.describe()}", p.value.span)
        elif t.kind in ("q", "v"):
            typer.finite(p.name, p.value, p.span)
    for face in task.faces:
        n = face.normal
        vals = [x.value for x in n.items if isinstance(x, ir.Number)]
        if len(n.items) != 3 or len(vals) != 3:
            sink.error("V009", f"face {face.id}: a normal has three numbers (x, y, z)", n.span)
        elif all(v == 0 for v in vals):
            sink.error("V009", f"face {face.id}: the normal is zero", n.span)
    if task.plane is not None and task.plane not in ("xy", "xz", "yz"):
        sink.error("V010", f"plane '{task.plane}' must be xy, xz or yz", task.span)
    if task.initial is not None and task.initial not in scope.states:
        sink.error("N004", f"initial state '{task.initial}' is not a state{did_you_mean(task.initial, scope.states)}", task.span)
    for lib in (*scope.libraries, task):  # a declared primitive's defaults, as its settings
        for decl in lib.primitives:
            prim = scope.primitives.get(decl.name)
            if prim is None or prim.span is not decl.span:
                continue  # not the one in force (declared twice, or a built-in's name)
            for a in decl.props:
                spec = prim.lowers.param(a.name)
                if spec is not None and a.name in prim.defaults:
                    _check_value(spec, a.value, typer, sink, decl.name)
    for s in task.settings:
        check_setting(s, scope, typer, sink, None)
    for st in task.states:
        for s in st.settings:
            check_setting(s, scope, typer, sink, st)
        check_spec(st, scope, typer, sink)
        check_body(st, scope, typer, sink)
    for t in task.transitions:
        check_transition(t, scope, typer, sink)
