"""`press`: force along the face's inward normal; the tangential axes hold position.
Done when the force on the face has reached 80 % of `force` for `settle`."""
from __future__ import annotations

from .. import units as U
from .base import LowerContext, Lowering, quantity, register_lowering

SETTLE = quantity("settle", U.TIME, 0.2, "the force must hold this long before the action is done")


def push(ctx: LowerContext, outward: bool) -> None:
    """Press (into the face) or, `outward`, pull (out of it)."""
    P = ctx.program
    force = ctx.param("force")
    for i, f in ctx.fingers:
        got = ctx.normal(i)
        if got is None:
            continue
        ax, sign = got
        s = -sign if outward else sign
        ctx.claim(f, ax, P.AxisProgram(mode="f", force=ctx.scaled(force, s), source=ctx.text, span=ctx.span))
        ctx.hold_rest(f, {ax})
        settle = ctx.const("settle", 0.2)
        if not outward:
            ctx.done.append(P.PCompare(op=">=", left=P.Measure(func="force_on", args=(f,), normal=ctx.inward(ctx.face(i))),
                                       right=ctx.scaled(force, 0.8), hold=settle))
        else:
            ctx.done.append(P.PCompare(op=">=", left=P.Measure(func="elapsed"), right=P.Const(value=settle)))
        ctx.touched(f, i)


def lower(ctx: LowerContext) -> None:
    push(ctx, outward=False)


LOWERING = register_lowering(Lowering(
    "press",
    "force along the face's inward normal; tangential axes hold position",
    (quantity("force", U.FORCE, 1.0, "pressing force"), SETTLE),
    {"done": "bool"},
    lower,
))
