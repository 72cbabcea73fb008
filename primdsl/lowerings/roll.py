"""`roll`: Michelman's log-roll. The object turns by `angle` about `axis`; each actor's
contact rolls L = `radius * angle` along its face, opposing fingers opposite ways. A tip
straight along the stroke (`round(f, axis)` 0: a pad) moves along the tangent by L; a
round one (radius r) on the arc about the axis at rho = radius + r, by the angle L / rho
(the arc's chord), its normal motion taking a fixed surface's hold (docs/articulated.md)."""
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
    delay = ctx.const("delay")

    def op(o: str, *args):
        return P.Op(op=o, args=tuple(args))

    for i, f in ctx.fingers:
        n_in = ctx.inward(ctx.face(i))
        n_out = (-n_in[0], -n_in[1], -n_in[2])
        t = (rvec[1] * n_out[2] - rvec[2] * n_out[1], rvec[2] * n_out[0] - rvec[0] * n_out[2], rvec[0] * n_out[1] - rvec[1] * n_out[0])
        got, normal = axis_of(t), axis_of(n_in)
        if got is None or normal is None:
            ctx.error("M002", f"{text}: the roll moves finger {f} off the task axes")
            continue
        (tax, tsign), (nax, nsign) = got, normal
        round_ = P.Measure(func="round", args=(f, tax))  # 1: round along the stroke, 0: flat
        rho = op("+", radius, P.Measure(func="radius", args=(f,)))
        turn = op("/", dist, rho)  # the tip's angle about the object's axis
        # L + round * (rho sin(turn) - L); round * 2 rho sin(turn / 2)^2 (= rho (1 - cos(turn)))
        along = op("+", dist, op("*", round_, op("-", op("*", rho, op("sin", turn)), dist)))
        half = op("sin", op("/", turn, P.Const(value=2.0)))
        inward = op("*", round_, op("*", op("*", P.Const(value=2.0), rho), op("*", half, half)))
        ctx.claim(f, tax, P.AxisProgram(mode="p", target=ctx.scaled(along, tsign), relative=True, speed=speed,
                                         delay=delay, source=text, span=ctx.span))
        # the normal speed: the tangent's times inward / along, so both arrive together (a flat
        # tip: no normal motion, its hold kept)
        nspeed = op("*", speed, op("/", inward, along))
        ctx.claim(f, nax, P.AxisProgram(mode="p", target=ctx.scaled(inward, nsign), relative=True, speed=nspeed,
                                         delay=delay, source=text, span=ctx.span), refines=True)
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
