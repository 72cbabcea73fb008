"""`translate`: a position trajectory of `distance` along `direction` (default: the
face's outward normal). Done when every finger arrives."""
from __future__ import annotations

from .. import units as U
from .base import DIRECTION, LowerContext, Lowering, ParamSpec, direction_axis, quantity, register_lowering


def lower(ctx: LowerContext) -> None:
    P = ctx.program
    dist, speed = ctx.param("distance"), ctx.param("speed")
    for i, f in ctx.fingers:
        d = ctx.param("direction")
        if d is None:
            got = ctx.normal(i)
            if got is None:
                continue
            dax, dsign = got[0], -got[1]  # outward
        else:
            dax, dsign = direction_axis(d)
        ctx.claim(f, dax, P.AxisProgram(mode="p", target=ctx.scaled(dist, dsign), relative=True, speed=speed, source=ctx.text, span=ctx.span))
        ctx.hold_rest(f, {dax})
    ctx.done.append(P.Arrived(fingers=tuple(f for _, f in ctx.fingers)))


LOWERING = register_lowering(Lowering(
    "translate",
    "translation: position trajectory of `distance` along `direction` (default: the face's "
    "outward normal)",
    (
        quantity("distance", U.LENGTH, 0.001, "how far"),
        ParamSpec("direction", DIRECTION, None, None, "direction (default: the face's outward normal)"),
        quantity("speed", U.VELOCITY, 0.005, "speed"),
    ),
    {"done": "bool"},
    lower,
))
