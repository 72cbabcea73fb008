"""`grasp`: the principle of the fixed surface. The fixed actor holds position along the
grasp line, the others push along their face's inward normal with `force`; with
`acquire`, the build adds the two-threshold acquisition states (from `GraspInfo`), one-sided
against a fixed finger the task names (`written`) or the hand holds rigid."""
from __future__ import annotations

from .. import units as U
from .base import NAME, BOOL, GraspInfo, LowerContext, Lowering, ParamSpec, quantity, register_lowering
from .press import SETTLE


def lower(ctx: LowerContext) -> None:
    P = ctx.program
    text = ctx.text
    force = ctx.param("force")
    fingers = ctx.fingers
    if not fingers:
        return  # the environment holds it alone (Grasp2(env))
    fixed = None
    written = False
    if not ctx.with_env:
        written = ctx.param("fixed") is not None
        fixed = ctx.param("fixed") or fingers[0][1]
        if fixed not in [f for _, f in fingers]:
            ctx.error("M007", f"{text}: the fixed surface '{fixed}' is not one of its fingers")
            fixed = fingers[0][1]
    movers: list[tuple[str, str, float]] = []
    everyone: list[tuple[str, str, float]] = []
    axes_used: set[str] = set()
    for i, f in fingers:
        got = ctx.normal(i)
        if got is None:
            continue
        ax, sign = got
        axes_used.add(ax)
        everyone.append((f, ax, sign))
        ctx.touched(f, i)
        if f == fixed:
            ctx.claim(f, ax, P.AxisProgram(mode="p", source=text + " (fixed surface)", span=ctx.span))
        else:
            ctx.claim(f, ax, P.AxisProgram(mode="f", force=ctx.scaled(force, sign), source=text, span=ctx.span))
            movers.append((f, ax, sign))
            ctx.done.append(P.PCompare(op=">=", left=P.Measure(func="force_on", args=(f,), normal=ctx.inward(ctx.face(i))),
                                       right=ctx.scaled(force, 0.8), hold=ctx.const("settle", 0.2)))
        ctx.hold_rest(f, {ax})
    if len(axes_used) > 1:
        ctx.warning("W010", f"{text}: its faces' normals are not opposite; the grasp line is taken along {sorted(axes_used)[0]}")
    acquire = bool(ctx.param("acquire")) and len(fingers) >= 2
    if acquire and len(everyone) != 2:  # the acquisition closes two fingers; no entry may lead to one
        ctx.warning("W011", f"{text}: the grasp acquisition closes two fingers; it is skipped")
        acquire = False
    ctx.grasp = GraspInfo(
        action=text, fixed=fixed, movers=movers, axis=sorted(axes_used)[0] if axes_used else "y", force=force,
        acquire=acquire, speed=ctx.param("speed"), touch_force=ctx.param("touch_force"),
        close_force=ctx.param("close_force"), travel=ctx.const("travel", 0.03), all_fingers=everyone,
        written=written and fixed is not None,
    )


LOWERING = register_lowering(Lowering(
    "grasp",
    "the principle of the fixed surface: the fixed actor holds position, the others push "
    "along their face's inward normal with `force`; with `acquire`, the two-threshold "
    "grasp acquisition closes the fingers first",
    (
        quantity("force", U.FORCE, 2.0, "grasping force (f_thresh2 of the acquisition)"),
        ParamSpec("fixed", NAME, None, None, "the actor that is the fixed surface (default: the first)"),
        ParamSpec("acquire", BOOL, None, True, "close the fingers until contact first (Michelman's grasping strategy)"),
        quantity("touch_force", U.FORCE, 0.3, "contact threshold of the finger that touches first (f_thresh1)"),
        quantity("close_force", U.FORCE, 1.0, "contact threshold of the second finger (f_thresh2)"),
        quantity("speed", U.VELOCITY, 0.005, "closing speed"),
        quantity("travel", U.LENGTH, 0.03, "how far a finger closes before the acquisition fails"),
        SETTLE,
    ),
    {"done": "bool", "failed": "bool", "width": "length"},
    lower,
))
