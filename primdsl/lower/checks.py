"""Static checks on programs, before anything moves (`check_program`, `check_hand`).

Codes K001-K008: a grasp's fixed surface and regulated grip force (Michelman), one mode per
finger axis, force control the hand can sense and bear, Coulomb friction, force guards
that can fire, guarded moves with their own timeout. Each code's rule: docs/language.md,
"What runs: the program" and "Diagnostic codes". Loops without a bound are G003 of the
task checks.
"""
from __future__ import annotations


from ..records import record
from ..diagnostics import Diagnostic, Note, Sink, sort_key
from . import program as P
from .claims import GraspInfo
from primdsl.names import AXES


@record(kw_only=False)
class FingerCaps:
    """What a hand finger mapped to a task finger can do (for K004/K005)."""

    hand_finger: str
    force_sensing: bool
    max_force: float | None


def _const(e: P.PExpr | None) -> float | None:
    return e.value if isinstance(e, P.Const) else None


def check_program(program: P.Program, grasps: dict[str, list[GraspInfo]], *, mu: float | None = None,
                  caps: dict[str, FingerCaps] | None = None, hand_name: str | None = None) -> list[Diagnostic]:
    sink = Sink()
    for st in program.states:
        _modes(st, program, sink)
        if st.role in ("state", "step", "transition"):
            for g in grasps.get(st.origin, []) if st.role == "state" else []:
                _fixed_surface(st, g, sink)
        _friction(st, grasps.get(st.origin, []) if st.role == "state" else [], mu, sink)
        _never_fires(st, sink)
        if st.timeout is None and _open_ended(st):
            sink.warning("K008", f"'{st.name}' is a guarded move with no timeout of its own; it gets {10:g} s",
                         st.span, help="add e.g. 'timeout 10 s -> touch_failed' to the step")
        if caps:
            _hand(st, caps, hand_name or "the hand", sink)
    return sorted(sink.items, key=sort_key)


def check_hand(program: P.Program, caps: dict[str, FingerCaps], hand_name: str | None = None) -> list[Diagnostic]:
    """The hand-specific checks of a program (K004, K005) against a hand's `caps`."""
    sink = Sink()
    for st in program.states:
        _hand(st, caps, hand_name or "the hand", sink)
    return sorted(sink.items, key=sort_key)


def _modes(st: P.PState, program: P.Program, sink: Sink) -> None:
    for f in program.fingers:
        row = st.fingers.get(f, {})
        for a in AXES:
            if a not in row or row[a].mode not in ("p", "f", "i"):
                sink.error("K003", f"'{st.name}': axis {a} of {f} has no mode", st.span)


def _fixed_surface(st: P.PState, g: GraspInfo, sink: Sink) -> None:
    if len(g.all_fingers) < 2:
        return
    modes = {f: st.fingers[f][ax].mode for f, ax, _ in g.all_fingers}
    forced = [f for f, m in modes.items() if m == "f"]
    held = [f for f, m in modes.items() if m == "p"]
    ax = g.all_fingers[0][1]
    if len(forced) >= 2 and not held and g.fixed is not None:
        notes = [Note(f"{f}: {st.fingers[f][ax].source}", st.fingers[f][ax].span) for f in forced]
        sink.error("K001", f"'{st.name}': {', '.join(forced)} are all force-controlled along the grasp line ({ax}) of {g.action}; "
                   "the object's position is not stable", st.span, notes=[n for n in notes if n.span],
                   help="keep one finger position-controlled: the fixed surface (Michelman & Allen)")
    elif not forced:
        sink.warning("K002", f"'{st.name}': no finger of {g.action} is force-controlled along the grasp line ({ax}); "
                     "the grip force is not regulated", st.span)


def _normal_force(st: P.PState, f: str, graspers: list[GraspInfo]) -> tuple[str, float] | None:
    """(axis, normal force magnitude) pressing finger f onto the object, if known."""
    for g in graspers:
        for gf, ax, _ in g.all_fingers:
            if gf == f:
                v = _const(g.force)
                if v is not None:
                    return ax, abs(v)
    return None


def _friction(st: P.PState, graspers: list[GraspInfo], mu: float | None, sink: Sink) -> None:
    if mu is None:
        return
    for f, row in st.fingers.items():
        normal = _normal_force(st, f, graspers)
        if normal is None:
            continue
        nax, fn = normal
        if fn <= 0:
            continue
        for a in AXES:
            if a == nax or row[a].mode != "f":
                continue
            ft = _const(row[a].force)
            if ft is not None and abs(ft) / fn >= mu:
                sink.error("K006", f"'{st.name}': {f} pushes {abs(ft):g} N along {a} on a {fn:g} N grip: "
                           f"{abs(ft) / fn:.2f} reaches the friction coefficient {mu:g}; the finger slips",
                           row[a].span or st.span, help="raise the grasp force or lower the tangential force")


def _force_guards(c: P.PCond):
    if c.kind in ("all", "any"):
        for x in c.items:
            yield from _force_guards(x)
    elif c.kind == "compare" and c.left.kind == "measure" and c.left.func == "force_on" and c.op in (">", ">="):
        yield c


def _never_fires(st: P.PState, sink: Sink) -> None:
    conds = [st.done] + [g.cond for g in st.guards if g.kind == "watch"]
    for c in conds:
        for cmp in _force_guards(c):
            f = cmp.left.args[0]
            n = cmp.left.normal or (0.0, 0.0, 0.0)
            big = max(range(3), key=lambda i: abs(n[i]))
            ax = st.fingers.get(f, {}).get(AXES[big])
            thr = _const(cmp.right)
            if ax is None or ax.mode != "f" or thr is None:
                continue
            cmd = _const(ax.force)
            if cmd is None:
                continue
            into = cmd * (1 if n[big] > 0 else -1)
            if into < thr:
                sink.warning("K007", f"'{st.name}': the guard force on {f} > {thr:g} N can never fire: "
                             f"the state commands {into:g} N into that face", st.span)


def _open_ended(st: P.PState) -> bool:
    progs = [p for row in st.fingers.values() for p in row.values()] + list((st.hand or {}).values())
    return any(p.velocity is not None for p in progs)


def _hand(st: P.PState, caps: dict[str, FingerCaps], hand: str, sink: Sink) -> None:
    for f, row in st.fingers.items():
        cap = caps.get(f)
        if cap is None:
            continue
        for a in AXES:
            ax = row[a]
            uses_force = ax.mode == "f" or (ax.mode == "i" and ax.force is not None and _const(ax.force) != 0.0)
            if uses_force and not cap.force_sensing:
                sink.error("K004", f"'{st.name}': {f} is force-controlled along {a}, but {hand}'s finger {cap.hand_finger} "
                           "has no force sensing", ax.span or st.span)
            v = _const(ax.force)
            if uses_force and v is not None and cap.max_force is not None and abs(v) > cap.max_force:
                sink.error("K005", f"'{st.name}': {f} is commanded {abs(v):g} N along {a}, above the {cap.max_force:g} N "
                           f"that {hand}'s finger {cap.hand_finger} can exert", ax.span or st.span)
