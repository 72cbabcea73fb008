"""`search`: impedance on every axis (the paper's K, D, M), a reference force into the
face, a position stroke along `direction`; the `search` activity records the force and
finds the gap (results `gap`, `found`, `gaps`). Done when the stroke arrives or the
face has ended."""
from __future__ import annotations

from .. import units as U
from .base import (AXES, AXIS_INDEX, DIRECTION, VECTOR, LowerContext, Lowering, ParamSpec, direction_axis,
                    first_on_face, quantity, register_lowering)

#: the parameters the activity reads (`primdsl.runtime.activities.search`)
ACTIVITY_PARAMS = ("smooth", "prominence", "merge", "end_force", "end_distance", "min_rise", "climb")


def lower(ctx: LowerContext) -> None:
    P = ctx.program
    got = first_on_face(ctx)
    if got is None:
        return
    i, f, ax, sign = got
    text = ctx.text
    d = ctx.param("direction") or "+z"
    sax, ssign = direction_axis(d)
    if sax == ax:
        ctx.error("M004", f"{text}: the stroke direction {d} is the face's normal; a search strokes along the face")
        return
    k, damp, mass = ctx.param("stiffness"), ctx.param("damping"), ctx.param("mass")
    unknown = [n for n, v in (("stiffness", k), ("damping", damp), ("mass", mass)) if not isinstance(v, tuple)]
    for n in unknown:
        ctx.unknown(n)
    short = [(n, v) for n, v in (("stiffness", k), ("damping", damp), ("mass", mass)) if isinstance(v, tuple) and len(v) != 3]
    for n, v in short:  # a parameter's vector: a literal of the wrong length is caught where it is written
        ctx.error("U005", f"{text}: '{n}' has one value per axis: 3 items, not {len(v)}", ctx.param_span(n) or ctx.span)
    if unknown or short:
        return
    force = ctx.param("force")
    speed = ctx.param("speed")
    stroke = ctx.param("stroke")
    for axis in AXES:
        j = AXIS_INDEX[axis]
        prog = P.AxisProgram(
            mode="i",
            stiffness=k[j], damping=damp[j], mass=mass[j],
            force=ctx.scaled(force, sign) if axis == ax else P.Const(value=0.0),
            target=ctx.scaled(stroke, ssign) if axis == sax else None,
            relative=axis == sax,
            speed=speed if axis == sax else None,
            source=text, span=ctx.span,
        )
        ctx.claim(f, axis, prog, strong=axis in (ax, sax))
    params = {n: ctx.const(n) for n in ACTIVITY_PARAMS}
    ctx.activities.append(P.Activity(kind="search", action=ctx.label, finger=f, axis=ax, stroke_axis=sax, sign=ssign * sign, params=params))
    ctx.done.append(P.PAny(items=(P.Arrived(fingers=(f,)), P.PTruth(expr=P.Result(action=ctx.label, name="ended")))))
    ctx.touched(f, i)


LOWERING = register_lowering(Lowering(
    "search",
    "low-stiffness impedance along the face's inward normal with a reference force, and a "
    "position stroke along `direction`; the result is the last concave of the contact-force "
    "pattern (the gap)",
    (
        ParamSpec("stiffness", VECTOR, U.STIFFNESS, (20.0, 200.0, 200.0), "impedance stiffness per axis"),
        ParamSpec("damping", VECTOR, U.DAMPING, (50.0, 50.0, 50.0), "impedance damping per axis"),
        ParamSpec("mass", VECTOR, U.MASS, (2e-6, 2e-6, 2e-6), "impedance mass per axis"),
        quantity("force", U.FORCE, 0.5, "reference force into the face"),
        ParamSpec("direction", DIRECTION, None, "+z", "stroke direction along the face"),
        quantity("speed", U.VELOCITY, 0.01, "stroke speed"),
        quantity("stroke", U.LENGTH, 0.04, "stroke length"),
        quantity("smooth", U.LENGTH, 0.0008, "the force is smoothed over this much travel"),
        quantity("prominence", U.FORCE, 0.12, "a dip must be this much below its neighbouring crests"),
        quantity("merge", U.LENGTH, 0.005, "dips closer than this are one"),
        quantity("end_force", U.FORCE, 0.06, "the face has ended when the force stays below this ..."),
        quantity("end_distance", U.LENGTH, 0.004, "... over this much travel"),
        quantity("min_rise", U.FORCE, 0.35, "a dip is a gap only if the force climbs back this much"),
        ParamSpec("climb", "quantity", U.NONE, 0.3, "the gap is where the force has climbed this fraction back"),
    ),
    {"gap": "length", "found": "bool", "gaps": "number"},
    lower,
))
