"""`roll`: Michelman's log-roll. The object turns by `angle` about `axis`; each actor's
contact rolls L = `radius * angle` along its face, opposing fingers opposite ways. A tip
straight along the stroke (`round(f, axis)` 0: a pad) moves along the tangent by L; a
round one (radius r) on the arc about the axis at rho = radius + r, by the angle L / rho
from where it is about the actors' centroid (the arc's chord), its normal motion taking a
fixed surface's hold (docs/articulated.md)."""
from __future__ import annotations

from .. import units as U
from .base import AXIS_INDEX, DIRECTION, LowerContext, Lowering, ParamSpec, axis_of, direction_axis, quantity, register_lowering


#: what a p/f table says of the arc's part of a target (the expression is long)
ARC = "arc if round"

#: the two axes of the plane of rotation, in the order a rotation about +axis turns them
_PLANE = {"x": ("y", "z"), "y": ("z", "x"), "z": ("x", "y")}


def lower(ctx: LowerContext) -> None:
    P = ctx.program
    text = ctx.text
    radius, angle, speed = ctx.param("radius"), ctx.param("angle"), ctx.param("speed")
    if radius is None:
        ctx.error("M006", f"{text}: set its radius (e.g. radius = r, sensed after the grasp)")
        return
    axis_dir = ctx.param("axis") or "+z"
    rax, rsign = direction_axis(axis_dir)
    rvec = [0.0, 0.0, 0.0]
    rvec[AXIS_INDEX[rax]] = rsign
    dist = P.Op(op="*", args=(radius, angle)) if not (isinstance(radius, P.Const) and isinstance(angle, P.Const)) else P.Const(value=radius.value * angle.value)
    delay = ctx.const("delay")

    def op(o: str, *args):
        return P.Op(op=o, args=tuple(args))

    def pos(f: str, a: str):
        return P.Measure(func="position", args=(f,), component=a)

    # the object's axis: the centroid of the actors' tip centres (opposing tips: the middle)
    plane = _PLANE[rax]
    names = [f for _, f in ctx.fingers]
    mid = {}
    for a in plane:
        total = pos(names[0], a)
        for f in names[1:]:
            total = op("+", total, pos(f, a))
        mid[a] = ctx.scaled(total, 1.0 / len(names))
    for i, f in ctx.fingers:
        n_in = ctx.inward(ctx.face(i))
        n_out = (-n_in[0], -n_in[1], -n_in[2])
        t = (rvec[1] * n_out[2] - rvec[2] * n_out[1], rvec[2] * n_out[0] - rvec[0] * n_out[2], rvec[0] * n_out[1] - rvec[1] * n_out[0])
        got, normal = axis_of(t), axis_of(n_in)
        if got is None or normal is None:
            ctx.error("M002", f"{text}: the roll moves finger {f} off the task axes")
            continue
        (tax, tsign), (nax, _) = got, normal
        round_ = P.Measure(func="round", args=(f, tax))  # 1: round along the stroke, 0: flat
        # a round tip: its centre turned by beta = L / (radius + r) about the axis, from where it is
        beta = ctx.scaled(op("/", dist, op("+", radius, P.Measure(func="radius", args=(f,)))), rsign)
        half = op("sin", op("/", beta, P.Const(value=2.0)))
        c1 = ctx.scaled(op("*", half, half), -2.0)  # cos(beta) - 1
        sb = op("sin", beta)
        va, vb = (op("-", pos(f, a), mid[a]) for a in plane)
        move = {plane[0]: op("-", op("*", va, c1), op("*", vb, sb)),
                plane[1]: op("+", op("*", va, sb), op("*", vb, c1))}
        line = ctx.scaled(dist, tsign)  # a pad: L along the tangent
        along = op("+", line, op("*", round_, op("-", move[tax], line)))
        inward = op("*", round_, move[nax])
        ctx.claim(f, tax, P.AxisProgram(mode="p", target=along, relative=True, speed=speed,
                                         delay=delay, source=text, span=ctx.span, shown=line, note=ARC))
        # the normal speed: the tangent's times |inward / along|, so both arrive together
        nspeed = op("*", speed, op("abs", op("/", inward, along)))
        ctx.claim(f, nax, P.AxisProgram(mode="p", target=inward, relative=True, speed=nspeed,
                                         delay=delay, source=text, span=ctx.span, note=ARC), refines=True)
        ctx.hold_rest(f, {tax, nax})
        ctx.touched(f, i)
    ctx.done.append(P.Arrived(fingers=tuple(f for _, f in ctx.fingers)))


LOWERING = register_lowering(Lowering(
    "roll",
    "Michelman's log-roll: the object turns by `angle` about `axis`; a flat tip moves along the tangent "
    "(axis x outward normal of its face) by radius*angle, a round tip on the arc about the axis at radius "
    "radius + radius(f) (the arc's chord), so opposing fingers move opposite ways",
    (
        quantity("angle", U.ANGLE, 1.5707963267948966, "rotation angle"),
        quantity("radius", U.LENGTH, None, "radius of the rolled object (e.g. sensed after the grasp)"),
        ParamSpec("axis", DIRECTION, None, "+z", "rotation axis"),
        quantity("speed", U.VELOCITY, 0.01, "fingertip speed along the tangent"),
        quantity("delay", U.TIME, 0.0, "wait this long before rolling (e.g. until a press has built up)"),
    ),
    {"done": "bool"},
    lower,
))
