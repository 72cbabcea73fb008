"""`roll`: Michelman's log-roll. Each actor moves along (axis x outward normal of its
face) by radius*angle, so opposing fingers move opposite ways and the object turns
about `axis`. Done when every finger arrives."""
from __future__ import annotations

from .. import units as U
from .base import AXIS_INDEX, DIRECTION, LowerContext, Lowering, ParamSpec, axis_of, direction_axis, quantity, register_lowering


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
    for i, f in ctx.fingers:
        n_in = ctx.inward(ctx.face(i))
        n_out = (-n_in[0], -n_in[1], -n_in[2])
        t = (rvec[1] * n_out[2] - rvec[2] * n_out[1], rvec[2] * n_out[0] - rvec[0] * n_out[2], rvec[0] * n_out[1] - rvec[1] * n_out[0])
        got = axis_of(t)
        if got is None:
            ctx.error("M002", f"{text}: the roll moves finger {f} off the task axes")
            continue
        tax, tsign = got
        ctx.claim(f, tax, P.AxisProgram(mode="p", target=ctx.scaled(dist, tsign), relative=True, speed=speed,
                                         delay=ctx.const("delay"), source=text, span=ctx.span))
        ctx.hold_rest(f, {tax})
        ctx.touched(f, i)
    ctx.done.append(P.Arrived(fingers=tuple(f for _, f in ctx.fingers)))


LOWERING = register_lowering(Lowering(
    "roll",
    "Michelman's log-roll: each actor moves along the tangent axis x normal of its face by "
    "radius*angle, so opposing fingers move opposite ways and the object turns about `axis`",
    (
        quantity("angle", U.ANGLE, 1.5707963267948966, "rotation angle"),
        quantity("radius", U.LENGTH, None, "radius of the rolled object (e.g. sensed after the grasp)"),
        ParamSpec("axis", DIRECTION, None, "+z", "rotation axis"),
        quantity("speed", U.VELOCITY, 0.01, "fingertip speed"),
        quantity("delay", U.TIME, 0.0, "wait this long before rolling (e.g. until a press has built up)"),
    ),
    {"done": "bool"},
    lower,
))
