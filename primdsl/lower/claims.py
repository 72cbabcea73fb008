"""Primitive actions -> claims on finger axes, in the task frame and from the face geometry.

A claim says what one axis of one finger does and whether it is *strong* (the point of
the primitive: Press's force along the normal) or *weak* (a default the primitive does
not care about: Press holds the tangential axes). Claims of one functional finger group
(joined by ',') merge: weak yields to strong, equal strong claims agree, and two strong
claims that differ are an error naming both primitive actions (M001).

Lowerings (Nagata & Yamanobe, Michelman & Allen):
  hold      Support: hold position
  press     force along the face's inward normal
  pull      force along the face's outward normal
  grasp     the principle of the fixed surface: the fixed actor holds position along the
            grasp line, the others push along their face's inward normal
  search    impedance on every axis (the paper's K, D, M), reference force into the
            face, a position stroke along `direction`
  insert    force-limited push along `direction`; along the face's normal an impedance with
            an up-and-down motion, lifting opposite to the contact force once wedged
  roll      Michelman's log-roll: along (axis x outward normal) by radius*angle
  translate position trajectory of `distance` along `direction`
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .. import ir
from ..diagnostics import Note, Sink
from ..primitives import BOOL, DIRECTION, INT, NAME, VECTOR, PrimitiveDef
from ..passes.scope import ENV, Scope
from . import program as P
from .exprs import AXIS_INDEX, Lowerer

AXES = ("x", "y", "z")


@dataclass
class Claim:
    prog: P.AxisProgram
    strong: bool
    action: str  # the primitive action, as written


@dataclass
class Lowered:
    """What one primitive action lowers to."""

    claims: dict[tuple[str, str], Claim] = field(default_factory=dict)
    done: list[P.PCond] = field(default_factory=list)
    activities: list[P.Activity] = field(default_factory=list)
    grasp: "GraspInfo | None" = None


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


def axis_of(vec: tuple[float, float, float]) -> tuple[str, float] | None:
    """('z', -1.0) for (0, 0, -1); None when the vector is not along a task axis."""
    big = [i for i, v in enumerate(vec) if abs(v) > 1e-9]
    if len(big) != 1:
        return None
    i = big[0]
    return AXES[i], math.copysign(1.0, vec[i])


def direction_axis(d: str) -> tuple[str, float]:
    return d[1], (1.0 if d[0] == "+" else -1.0)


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


def _hold(source: str, span) -> P.AxisProgram:
    return P.AxisProgram(mode="p", source=source, span=span)


def _scaled(e: P.PExpr, k: float) -> P.PExpr:
    if isinstance(e, P.Const):
        return P.Const(value=e.value * k)
    if k == 1.0:
        return e
    if k == -1.0:
        return P.Op(op="neg", args=(e,))
    return P.Op(op="*", args=(P.Const(value=k), e))


def _face_of(a: ir.PrimitiveAction, i: int) -> str:
    if not a.faces:
        return ""
    return a.faces[i] if len(a.faces) > 1 else a.faces[0]


def lower_action(a: ir.PrimitiveAction, state: ir.State | None, scope: Scope, low: Lowerer, sink: Sink,
                 last_face: dict[str, str]) -> Lowered:
    prim = scope.primitives[a.primitive]
    pv = ParamValues(prim, a, state, scope.task, low, sink)
    out = Lowered()
    label, text = a.label, str(a)
    fingers = [(i, x) for i, x in enumerate(a.actors) if x != ENV]

    def claim(f: str, axis: str, prog: P.AxisProgram, strong: bool = True) -> None:
        out.claims[(f, axis)] = Claim(prog, strong, text)

    def hold_rest(f: str, used: set[str]) -> None:
        for ax in AXES:
            if ax not in used:
                claim(f, ax, _hold(text, a.span), strong=False)

    def normal(i: int) -> tuple[str, float] | None:
        fid = _face_of(a, i)
        n = low.inward(fid)
        got = axis_of(n)
        if got is None:
            sink.error("M002", f"{text}: the normal of face {fid} is not along a task axis; hybrid specifications are per axis", a.span)
        return got

    kind = prim.lowering
    if kind == "none":
        sink.error("M003", f"{a.primitive} has no lowering: it is declared for analysis only", a.span,
                   help="give it one with: lowers = press (or hold, pull, grasp, search, insert, roll, translate)")
        return out
    if kind == "hold":
        for _, f in fingers:
            hold_rest(f, set())
        return out
    if kind in ("press", "pull"):
        force = pv.get("force")
        for i, f in fingers:
            got = normal(i)
            if got is None:
                continue
            ax, sign = got
            s = sign if kind == "press" else -sign
            claim(f, ax, P.AxisProgram(mode="f", force=_scaled(force, s), source=text, span=a.span))
            hold_rest(f, {ax})
            settle = pv.const("settle", 0.2)
            if kind == "press":
                fid = _face_of(a, i)
                out.done.append(P.PCompare(op=">=", left=P.Measure(func="force_on", args=(f,), normal=low.inward(fid)),
                                           right=_scaled(force, 0.8), hold=settle))
            else:
                out.done.append(P.PCompare(op=">=", left=P.Measure(func="elapsed"), right=P.Const(value=settle)))
            last_face[f] = _face_of(a, i)
        return out
    if kind == "grasp":
        return _grasp(a, prim, pv, scope, low, sink, out, claim, hold_rest, normal, last_face)
    if kind == "search":
        if not fingers:
            return out
        i, f = fingers[0]
        got = normal(i)
        if got is None:
            return out
        ax, sign = got
        d = pv.get("direction") or "+z"
        sax, ssign = direction_axis(d)
        if sax == ax:
            sink.error("M004", f"{text}: the stroke direction {d} is the face's normal; a search strokes along the face", a.span)
            return out
        k, damp, mass = pv.get("stiffness"), pv.get("damping"), pv.get("mass")
        unknown = [n for n, v in (("stiffness", k), ("damping", damp), ("mass", mass)) if not isinstance(v, tuple)]
        for n in unknown:
            pv.unknown(n)
        short = [(n, v) for n, v in (("stiffness", k), ("damping", damp), ("mass", mass)) if isinstance(v, tuple) and len(v) != 3]
        for n, v in short:  # a parameter's vector: a literal of the wrong length is caught where it is written
            sink.error("U005", f"{text}: '{n}' has one value per axis: 3 items, not {len(v)}", pv.span(n) or a.span)
        if unknown or short:
            return out
        force = pv.get("force")
        speed = pv.get("speed")
        stroke = pv.get("stroke")
        for axis in AXES:
            j = AXIS_INDEX[axis]
            prog = P.AxisProgram(
                mode="i",
                stiffness=k[j], damping=damp[j], mass=mass[j],
                force=_scaled(force, sign) if axis == ax else P.Const(value=0.0),
                target=_scaled(stroke, ssign) if axis == sax else None,
                relative=axis == sax,
                speed=speed if axis == sax else None,
                source=text, span=a.span,
            )
            claim(f, axis, prog, strong=axis in (ax, sax))
        params = {n: pv.const(n) for n in ("smooth", "prominence", "merge", "end_force", "end_distance", "min_rise", "climb")}
        out.activities.append(P.Activity(kind="search", action=label, finger=f, axis=ax, stroke_axis=sax, sign=ssign * sign, params=params))
        out.done.append(P.PAny(items=(P.Arrived(fingers=(f,)), P.PTruth(expr=P.Result(action=label, name="ended")))))
        last_face[f] = _face_of(a, i)
        return out
    if kind == "insert":
        if not fingers:
            return out
        i, f = fingers[0]
        got = normal(i)
        if got is None:
            return out
        nax, nsign = got
        d = pv.get("direction")
        if d is None:
            prev = last_face.get(f)
            pn = axis_of(low.inward(prev)) if prev else None
            if pn is None:
                sink.error("M005", f"{text}: no insertion direction: set it (direction = +x) or let the finger touch a face first", a.span)
                return out
            dax, dsign = pn
        else:
            dax, dsign = direction_axis(d)
        if dax == nax:
            sink.error("M004", f"{text}: the insertion direction is the face's normal; a finger inserts along the face", a.span)
            return out
        depth, speed = pv.get("depth"), pv.get("speed")
        claim(f, dax, P.AxisProgram(mode="p", target=_scaled(depth, dsign), relative=True, speed=speed, source=text, span=a.span))
        claim(f, nax, P.AxisProgram(mode="i", stiffness=pv.const("stiffness", 300.0), damping=pv.const("damping", 5.0),
                                     force=P.Const(value=0.0), source=text, span=a.span))
        hold_rest(f, {dax, nax})
        params = {n: pv.const(n) for n in ("push_limit", "wedge_force", "lift_force", "max_force", "stall_time", "stall_distance", "backoff")}
        params.update(amplitude=pv.const("dither"), frequency=pv.const("frequency"), retries=float(pv.get("retries") or 0),
                      push_axis=float(AXIS_INDEX[dax]), push_sign=dsign)
        out.activities.append(P.Activity(kind="insert", action=label, finger=f, axis=nax, sign=nsign, params=params))
        out.done.append(P.Arrived(fingers=(f,)))
        last_face[f] = _face_of(a, i)
        return out
    if kind == "roll":
        radius, angle, speed = pv.get("radius"), pv.get("angle"), pv.get("speed")
        if radius is None:
            sink.error("M006", f"{text}: set its radius (e.g. radius = r, sensed after the grasp)", a.span)
            return out
        axis_dir = pv.get("axis") or "+z"
        rax, rsign = direction_axis(axis_dir)
        rvec = [0.0, 0.0, 0.0]
        rvec[AXIS_INDEX[rax]] = rsign
        dist = P.Op(op="*", args=(radius, angle)) if not (isinstance(radius, P.Const) and isinstance(angle, P.Const)) else P.Const(value=radius.value * angle.value)
        for i, f in fingers:
            n_in = low.inward(_face_of(a, i))
            n_out = (-n_in[0], -n_in[1], -n_in[2])
            t = (rvec[1] * n_out[2] - rvec[2] * n_out[1], rvec[2] * n_out[0] - rvec[0] * n_out[2], rvec[0] * n_out[1] - rvec[1] * n_out[0])
            got = axis_of(t)
            if got is None:
                sink.error("M002", f"{text}: the roll moves finger {f} off the task axes", a.span)
                continue
            tax, tsign = got
            claim(f, tax, P.AxisProgram(mode="p", target=_scaled(dist, tsign), relative=True, speed=speed,
                                         delay=pv.const("delay"), source=text, span=a.span))
            hold_rest(f, {tax})
            last_face[f] = _face_of(a, i)
        out.done.append(P.Arrived(fingers=tuple(f for _, f in fingers)))
        return out
    if kind == "translate":
        dist, speed = pv.get("distance"), pv.get("speed")
        for i, f in fingers:
            d = pv.get("direction")
            if d is None:
                got = normal(i)
                if got is None:
                    continue
                dax, dsign = got[0], -got[1]  # outward
            else:
                dax, dsign = direction_axis(d)
            claim(f, dax, P.AxisProgram(mode="p", target=_scaled(dist, dsign), relative=True, speed=speed, source=text, span=a.span))
            hold_rest(f, {dax})
        out.done.append(P.Arrived(fingers=tuple(f for _, f in fingers)))
        return out
    return out


def _grasp(a, prim, pv: ParamValues, scope: Scope, low: Lowerer, sink: Sink, out: Lowered, claim, hold_rest, normal, last_face) -> Lowered:
    text = str(a)
    force = pv.get("force")
    actors = list(a.actors)
    fingers = [(i, x) for i, x in enumerate(actors) if x != ENV]
    if not fingers:
        return out  # the environment holds it alone (Grasp2(env))
    fixed = None
    if ENV not in actors:
        fixed = pv.get("fixed") or fingers[0][1]
        if fixed not in [f for _, f in fingers]:
            sink.error("M007", f"{text}: the fixed surface '{fixed}' is not one of its fingers", a.span)
            fixed = fingers[0][1]
    movers: list[tuple[str, str, float]] = []
    everyone: list[tuple[str, str, float]] = []
    axes_used: set[str] = set()
    for i, f in fingers:
        got = normal(i)
        if got is None:
            continue
        ax, sign = got
        axes_used.add(ax)
        everyone.append((f, ax, sign))
        last_face[f] = _face_of(a, i)
        if f == fixed:
            claim(f, ax, P.AxisProgram(mode="p", source=text + " (fixed surface)", span=a.span))
        else:
            claim(f, ax, P.AxisProgram(mode="f", force=_scaled(force, sign), source=text, span=a.span))
            movers.append((f, ax, sign))
            out.done.append(P.PCompare(op=">=", left=P.Measure(func="force_on", args=(f,), normal=low.inward(_face_of(a, i))),
                                       right=_scaled(force, 0.8), hold=pv.const("settle", 0.2)))
        hold_rest(f, {ax})
    if len(axes_used) > 1:
        sink.warning("W010", f"{text}: its faces' normals are not opposite; the grasp line is taken along {sorted(axes_used)[0]}", a.span)
    acquire = bool(pv.get("acquire")) and len(fingers) >= 2
    if acquire and len(everyone) != 2:  # the acquisition closes two fingers; no entry may lead to one
        sink.warning("W011", f"{text}: the grasp acquisition closes two fingers; it is skipped", a.span)
        acquire = False
    out.grasp = GraspInfo(
        action=text, fixed=fixed, movers=movers, axis=sorted(axes_used)[0] if axes_used else "y", force=force,
        acquire=acquire, speed=pv.get("speed"), touch_force=pv.get("touch_force"), close_force=pv.get("close_force"),
        travel=pv.const("travel", 0.03), all_fingers=everyone,
    )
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


def _differs(a: P.AxisProgram, b: P.AxisProgram) -> bool:
    keys = ("mode", "target", "relative", "speed", "velocity", "force", "stiffness", "damping", "mass")
    return any(getattr(a, k) != getattr(b, k) for k in keys)


def _mode_words(p: P.AxisProgram) -> str:
    if p.mode == "f":
        return "force"
    if p.mode == "i":
        return "impedance"
    return "a trajectory" if p.target is not None or p.velocity is not None else "hold"
