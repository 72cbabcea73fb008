"""`insert`: a force-limited push along `direction` (default: into the face the finger
touched last); along the face's normal an impedance with an up-and-down motion, lifting
opposite to the contact force once wedged. The `insert` activity runs it (A.9); the
build adds the back-off-and-retry state. Done when the push arrives."""
from __future__ import annotations

from .. import units as U
from .base import (AXIS_INDEX, DIRECTION, INT, LowerContext, Lowering, ParamSpec, axis_of, direction_axis,
                    first_on_face, quantity, register_lowering)


def lower(ctx: LowerContext) -> None:
    P = ctx.program
    got = first_on_face(ctx)
    if got is None:
        return
    i, f, nax, nsign = got
    text = ctx.text
    d = ctx.param("direction")
    if d is None:
        prev = ctx.last_face(f)
        pn = axis_of(ctx.inward(prev)) if prev else None
        if pn is None:
            ctx.error("M005", f"{text}: no insertion direction: set it (direction = +x) or let the finger touch a face first")
            return
        dax, dsign = pn
    else:
        dax, dsign = direction_axis(d)
    if dax == nax:
        ctx.error("M004", f"{text}: the insertion direction is the face's normal; a finger inserts along the face")
        return
    depth, speed = ctx.param("depth"), ctx.param("speed")
    ctx.claim(f, dax, P.AxisProgram(mode="p", target=ctx.scaled(depth, dsign), relative=True, speed=speed, source=text, span=ctx.span))
    ctx.claim(f, nax, P.AxisProgram(mode="i", stiffness=ctx.const("stiffness", 300.0), damping=ctx.const("damping", 5.0),
                                     force=P.Const(value=0.0), source=text, span=ctx.span))
    ctx.hold_rest(f, {dax, nax})
    # the activity's settings: numbers, or in terms of the hand (a lift that grows with the tip's radius)
    given = {n: ctx.setting(n) for n in ("push_limit", "wedge_force", "lift_force", "max_force", "stall_time",
                                         "stall_distance", "backoff")}
    given.update(amplitude=ctx.setting("dither"), frequency=ctx.setting("frequency"))
    params = {n: v for n, v in given.items() if isinstance(v, float)}
    params.update(retries=float(ctx.param("retries") or 0), push_axis=float(AXIS_INDEX[dax]), push_sign=dsign)
    ctx.activities.append(P.Activity(kind="insert", action=ctx.label, finger=f, axis=nax, sign=nsign, params=params,
                                     settings={n: v for n, v in given.items() if not isinstance(v, float)}))
    ctx.done.append(P.Arrived(fingers=(f,)))
    ctx.touched(f, i)


LOWERING = register_lowering(Lowering(
    "insert",
    "push along `direction` into the gap, advancing only while the push force stays "
    "under `push_limit`; along the face's normal an impedance with an up-and-down motion, "
    "and once wedged (push force over `wedge_force`) a `lift_force` opposite to the contact "
    "force the face exerts (A.9); stuck (over `max_force`, or no advance for `stall_time`): "
    "back off and retry",
    (
        ParamSpec("direction", DIRECTION, None, None, "insertion direction (default: into the face the finger touched last)"),
        quantity("depth", U.LENGTH, 0.02, "how far to insert"),
        quantity("speed", U.VELOCITY, 0.01, "insertion speed"),
        quantity("dither", U.LENGTH, 0.0015, "amplitude of the up-and-down motion"),
        quantity("frequency", U.FREQUENCY, 4.0, "frequency of the up-and-down motion"),
        quantity("stiffness", U.STIFFNESS, 300.0, "impedance stiffness along the face's normal"),
        quantity("damping", U.DAMPING, 5.0, "impedance damping along the face's normal"),
        quantity("push_limit", U.FORCE, 2.0, "the push pauses while its force is above this"),
        quantity("wedge_force", U.FORCE, 0.3, "push force that means the finger is wedged under the face"),
        quantity("lift_force", U.FORCE, 1.5, "force along the face's inward normal once wedged"),
        quantity("max_force", U.FORCE, 3.5, "push force that means the finger is stuck"),
        quantity("stall_time", U.TIME, 1.0, "held back this long in all without `stall_distance` of progress: stuck"),
        quantity("stall_distance", U.LENGTH, 0.001, "progress that restarts the stall count"),
        ParamSpec("retries", INT, None, 2, "how often to back off and try again"),
        quantity("backoff", U.LENGTH, 0.003, "how far to back off before a retry"),
    ),
    {"done": "bool", "failed": "bool", "stalled": "bool"},
    lower,
))
