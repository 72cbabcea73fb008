"""What the compiled program asks of each task finger: axes, force sensing, force.

`program_needs(program, fixed)` reads, over every program state, the axes each finger
drives (by itself or through the arm), where it needs a force sensor and the largest force
commanded on it; the requirements (`derivation`) take a finger's DOF, plane and force
sensing from here, so the report says what `compile --hand` and `run` will ask of the
hand. `hand_moves` lists the arm's own motions; `plane_claims` checks a declared task
plane (H010). Only the program's data model is read (by fields and `kind` tags). What
drives an axis: docs/analysis.md, "Hand requirements", rule 4.
"""
from __future__ import annotations

from dataclasses import field
from typing import TYPE_CHECKING, Iterable

if TYPE_CHECKING:  # pragma: no cover
    from ..lower.program import AxisProgram, PCond, Program

# The program's records are read by their fields and `kind` tags only: nothing here imports
# the lowering (the data model is `Program` of the lowering's `program` module).

from ..names import AXES
from ..records import record


@record(kw_only=False)
class AxisUse:
    """One reason a finger axis is driven: the program state, the axis and how."""

    state: str  # program state name ('C', 'B->C.1', 'grasp.close')
    axis: str
    how: str  # 'moves', 'force', 'impedance', 'carried'
    source: str  # what claimed it ('Search3(f2)', 'move f2 to ...', 'the arm carrying f1')
    span: object = None


@record(frozen=False, kw_only=False)
class FingerNeeds:
    """What the program asks of one task finger (see the module docstring)."""

    axes: dict[str, list[AxisUse]] = field(default_factory=dict)  # driven axes, x-y-z order
    # of a fixed finger: the axes driven outside a grasp's acquisition (what the arm must carry
    # when the hand holds the finger rigid: its acquisition then closes only the other side)
    outside_acquisition: tuple[str, ...] = ()
    sensing: list[tuple[str, str, str]] = field(default_factory=list)  # (state, source, why a force sensor)
    max_force: float | None = None  # N, the largest constant commanded force
    max_force_at: str | None = None  # the state that commands it

    @property
    def driven(self) -> tuple[str, ...]:
        return tuple(a for a in AXES if a in self.axes)


def _kind(e) -> str | None:
    return getattr(e, "kind", None)


def _const(e) -> float | None:
    return e.value if _kind(e) == "const" else None


def _stays(ap: "AxisProgram") -> bool:
    """True when a p/i axis program asks for no motion (hold, zero offset, zero velocity)."""
    if ap.velocity is not None and _const(ap.velocity) != 0.0:
        return False
    if ap.target is None:
        return True
    return ap.relative and _const(ap.target) == 0.0


def _placements(program: "Program") -> set[tuple[str, str]]:
    """(finger, axis) that the program only ever sets to one constant position, never moving it otherwise."""
    values: dict[tuple[str, str], set[float]] = {}
    moved: set[tuple[str, str]] = set()
    for st in program.states:
        for f, row in st.fingers.items():
            for a, ap in row.items():
                if ap.mode == "f" or _stays(ap):
                    continue
                v = _const(ap.target)
                if not ap.relative and v is not None and (ap.velocity is None or _const(ap.velocity) == 0.0):
                    values.setdefault((f, a), set()).add(round(v, 9))
                else:
                    moved.add((f, a))
        for act in st.activities:
            moved.update({(act.finger, act.axis)} | ({(act.finger, act.stroke_axis)} if act.stroke_axis else set()))
    return {key for key, vs in values.items() if len(vs) == 1 and key not in moved}


def _how(ap: "AxisProgram", placed: bool) -> str | None:
    """How an axis program drives its axis, or None when it drives nothing."""
    if ap.mode == "f":
        return "force"
    if ap.mode == "i" and ap.force is not None and _const(ap.force) != 0.0:
        return "impedance"
    if _stays(ap) or placed:
        return None
    return "moves"


def _force_readers(c: "PCond") -> Iterable[str]:
    """Fingers whose force a condition reads."""
    k = _kind(c)
    if k in ("all", "any"):
        for x in c.items:
            yield from _force_readers(x)
    elif k == "not":
        yield from _force_readers(c.item)
    elif k == "compare":
        yield from _expr_readers(c.left)
        yield from _expr_readers(c.right)
    elif k == "truth":
        yield from _expr_readers(c.expr)


def _expr_readers(e) -> Iterable[str]:
    k = _kind(e)
    if k == "measure":
        if e.func in ("force", "force_on", "contact") and e.args:
            yield e.args[0]
        if e.threshold is not None:
            yield from _expr_readers(e.threshold)
    elif k == "op":
        for a in e.args:
            yield from _expr_readers(a)


def _where(st) -> str:
    return st.name


def program_needs(program: "Program", fixed: frozenset[str] = frozenset()) -> dict[str, FingerNeeds]:
    """What `program` asks of each of its fingers, with the fingers of `fixed` on the palm."""
    out = {f: FingerNeeds() for f in program.fingers}
    placed = _placements(program)
    outside: dict[str, set[str]] = {}
    for st in program.states:
        carried: dict[str, list[str]] = {}  # axis -> fixed fingers the arm carries along it here
        uses: dict[str, list[AxisUse]] = {f: [] for f in program.fingers}
        for f, row in st.fingers.items():
            if f not in out:
                continue
            for a in AXES:
                ap = row.get(a)
                if ap is None:
                    continue
                how = _how(ap, (f, a) in placed)
                if how is not None:
                    uses[f].append(AxisUse(st.name, a, how, ap.source, ap.span))
                if ap.mode in ("f", "i"):
                    mode = "force-controlled" if ap.mode == "f" else "impedance-controlled"
                    out[f].sensing.append((st.name, ap.source, f"{a} is {mode}"))
                    v = _const(ap.force)
                    if v is not None and v != 0.0 and (out[f].max_force is None or abs(v) > out[f].max_force):
                        out[f].max_force, out[f].max_force_at = abs(v), st.name
        for act in st.activities:
            if act.finger in uses:
                for a in (act.axis, act.stroke_axis):
                    if a and not any(u.axis == a for u in uses[act.finger]):
                        uses[act.finger].append(AxisUse(st.name, a, "moves", act.action))
        conds = [st.done] + [g.cond for g in st.guards]
        for c in conds:
            for f in dict.fromkeys(_force_readers(c)):
                if f in out:
                    out[f].sensing.append((st.name, "", f"a condition of the state reads the force of {f}"))
        for f in fixed:
            if st.role == "acquire":
                continue  # the fixed side closes by itself or not at all (one-sided acquisition)
            for u in uses.get(f, ()):
                carried.setdefault(u.axis, []).append(f)
        for f, found in uses.items():
            if f in fixed:
                continue
            for a, by in carried.items():
                if not any(u.axis == a for u in found):
                    found.append(AxisUse(st.name, a, "carried", f"the arm carrying {', '.join(by)}"))
        for f, found in uses.items():
            for u in found:
                out[f].axes.setdefault(u.axis, []).append(u)
            if st.role != "acquire":
                outside.setdefault(f, set()).update(u.axis for u in found)
    for f, need in out.items():
        need.axes = {a: need.axes[a] for a in AXES if a in need.axes}
        need.outside_acquisition = tuple(a for a in AXES if a in outside.get(f, set()))
    return out


def hand_moves(program: "Program") -> list[tuple[str, str, str]]:
    """(state, axis, source) where the program moves the hand itself (`move hand`): an arm's work."""
    out = []
    for st in program.states:
        for a, ap in (st.hand or {}).items():
            if _how(ap, False) is not None:
                out.append((st.name, a, ap.source))
    return out


def axes_words(axes: tuple[str, ...]) -> str:
    """'along z', 'in the x-z plane', 'in space', '' for none."""
    if not axes:
        return ""
    if len(axes) == 1:
        return f"along {axes[0]}"
    if len(axes) == 2:
        return f"in the {axes[0]}-{axes[1]} plane"
    return "in space"


# ------------------------------------------------------------------ the declared plane


def plane_claims(program: "Program") -> list:
    """Errors for motions that leave the task's declared plane (code H010), one per finger and state."""
    from ..diagnostics import Sink

    sink = Sink()
    plane = program.plane
    if plane not in ("xy", "xz", "yz"):
        return []
    normal = next(a for a in AXES if a not in plane)
    needs = program_needs(program)
    seen: set[str] = set()
    for f, need in needs.items():
        for u in need.axes.get(normal, ()):
            if u.how == "carried" or (f, u.source) in seen:
                continue
            seen.add((f, u.source))
            what = {"moves": "moves", "force": "is force-controlled", "impedance": "is impedance-controlled"}[u.how]
            span = u.span or program.state(u.state).span
            sink.error("H010", f"'{u.state}': {f} {what} along {normal} ({u.source}), outside the task plane "
                       f"{plane[0]}-{plane[1]} the task declares", span,
                       help=f"declare the plane the motions lie in, or none, or keep {f} in the {plane} plane")
    return sink.items
