"""Hand requirements derived from a task (Nagata & Yamanobe, Sec. V), in general.

Table I (the alternative `choose_alternative` picks in each state) and the primitive
library's properties (`arm`, `one_way`) decide which fingers may be fixed (`fixed_sets`);
the task's lowered program decides what each finger must do (`needs`); `requirements` and
`derive` give the `HandRequirements` with a reason for each. Nothing knows a task. The
rules (independent fingers, force sensing, fixed fingers, DOF and plane, reasons) and what
holds of them: docs/analysis.md, "Hand requirements".
"""
from __future__ import annotations

from itertools import combinations

from .results import FingerRequirement, HandRequirements, Reason
from .table import TableOne, Use, table_one

LEVELS = ("none", "line", "plane", "space")
SEARCH_BUDGET = 4096  # subsets of candidate fingers checked before the search turns greedy
MAX_SETS = 64  # valid fixed sets `fixed_sets` returns at most


# ------------------------------------------------------------------ fixed fingers


def _covered(use: Use, finger: str, fixed: frozenset[str]) -> str | None:
    """How a fixed `finger` realises `use`: "one_way", "arm", or None (it cannot)."""
    if (use.prim.one_way and use.fixed_side in (None, finger)
            and any(g not in fixed for g in use.fingers if g != finger)):
        return "one_way"
    if use.prim.arm and use.env_holds:
        return "arm"
    return None


def violation(table: TableOne, fixed: frozenset[str]) -> Reason | None:
    """Why `fixed` cannot all be fixed to the palm, or None when it can."""
    for use in table.uses:
        for f in use.fingers:
            if f in fixed and _covered(use, f, fixed) is None:
                return Reason(state=use.state, primitive=str(use.action), requirement="moving",
                              text=_cannot_fix(use, f, fixed))
    for row in table.rows:
        arm_groups = {u.group for u in row.uses if any(f in fixed and _covered(u, f, fixed) == "arm" for f in u.fingers)}
        if len(arm_groups) > 1:
            return Reason(state=row.state, primitive=None, requirement="moving",
                          text=f"with {_and(sorted(fixed, key=table.fingers.index))} fixed, "
                               f"{len(arm_groups)} groups of the state ({row.form}) would rely on the arm, "
                               "which moves the whole hand")
    return None


def _cannot_fix(use: Use, finger: str, fixed: frozenset[str]) -> str:
    p = use.prim
    if p.arm and not use.env_holds and not p.one_way:
        return (f"{p.name} could be arm motion, but only the fingers hold the target here (State C): "
                "moving the arm moves the target with the hand")
    if p.one_way and use.fixed_side not in (None, finger):
        return (f"the task names {use.fixed_side} the fixed side of {use.action.label}, so {finger} must move to "
                f"close{'' if p.arm else ', and the arm cannot realise it'}")
    if p.one_way:
        others = [g for g in use.fingers if g != finger]
        if not others:
            return f"{p.name} is one-way but has no other finger to move, and the arm cannot realise it"
        return f"{p.name} needs one of its fingers to move, and {_and(others)} would be fixed too"
    return f"{p.name} needs the finger itself to move: the arm cannot realise it and it is not one-way"


def fixed_sets(table: TableOne) -> list[frozenset[str]]:
    """The valid sets of fixed fingers, preferred first (rule 3); the empty set is always last."""
    candidates = [f for f in table.fingers if violation(table, frozenset({f})) is None]
    found: list[frozenset[str]] = []
    checked = 0
    for size in range(len(candidates), 0, -1):
        for combo in combinations(candidates, size):
            checked += 1
            if checked > SEARCH_BUDGET:
                break
            s = frozenset(combo)
            if violation(table, s) is None:
                found.append(s)
        if checked > SEARCH_BUDGET:
            break
    if checked > SEARCH_BUDGET and not found:
        greedy: frozenset[str] = frozenset()
        for f in candidates:
            if violation(table, greedy | {f}) is None:
                greedy |= {f}
        found = [greedy] if greedy else []
    order = table.fingers.index
    found.sort(key=lambda s: (-len(s), _total_dof(table, s), sorted(order(f) for f in s)))
    return found[:MAX_SETS - 1] + [frozenset()]


# ------------------------------------------------------------------ DOF


def _need(use: Use, finger: str, fixed: frozenset[str]) -> tuple[int, int, list[str]]:
    """(DOF, motion level, fixed partners) a moving `finger` needs for `use`."""
    p = use.prim
    partners = [g for g in use.fingers if g != finger and g in fixed]
    dof, level = p.dof, LEVELS.index(p.motion)
    if p.one_way and partners:
        return dof + 1, min(level + 1, len(LEVELS) - 1), partners
    return dof, level, []


def _state_needs(table: TableOne, finger: str, fixed: frozenset[str]) -> list[tuple[str, int, int, list[Use]]]:
    """Per state: (state, DOF, motion level, uses) a moving `finger` needs there.

    The actions a finger does at once (one state) add up: two lines make a plane, a plane
    and a line make space; the DOF add, up to 3 or the largest single need if that is more.
    """
    out = []
    for row in table.rows:
        uses = [u for u in row.uses if finger in u.fingers]
        if not uses:
            continue
        needs = [_need(u, finger, fixed)[:2] for u in uses]
        dof = sum(d for d, _ in needs)
        dof = min(dof, max(3, max(d for d, _ in needs)))
        level = min(sum(lv for _, lv in needs), len(LEVELS) - 1)
        out.append((row.state, dof, level, uses))
    return out


def _moving_need(table: TableOne, finger: str, fixed: frozenset[str]) -> tuple[int, int]:
    """(DOF, motion level) of a moving finger: the most any state needs, at least 1 DOF."""
    needs = _state_needs(table, finger, fixed)
    dof = max((d for _, d, _, _ in needs), default=0)
    level = max((lv for _, _, lv, _ in needs), default=0)
    return (1, max(level, 1)) if dof == 0 else (dof, level)


def _total_dof(table: TableOne, fixed: frozenset[str]) -> int:
    return sum(_moving_need(table, f, fixed)[0] for f in table.fingers if f not in fixed)


# ------------------------------------------------------------------ the derivation


def program_of(doc, program=None):
    """The lowered program the requirements come from: `program`, else the one the loader
    kept with the document (`Document.program`), else None (states checked without one)."""
    return program if program is not None else getattr(doc, "program", None)


def requirements(doc, program=None) -> HandRequirements:
    """The hand requirements of a checked document (rules 1-5), with the preferred fixed set.

    `program` is the document's lowered program (default: the one loaded with it); DOF,
    plane, force sensing and force come from it (`needs`)."""
    table = table_one(doc)
    best = fixed_sets(table)[0]
    return derive(table, best, best, program=program_of(doc, program))


def derive(table: TableOne, fixed: frozenset[str], preferred: frozenset[str] | None = None,
           program=None) -> HandRequirements:
    """The requirements of `table` with the fingers of `fixed` fixed to the palm.

    `fixed` must be valid (`violation(table, fixed) is None`); `fixed_sets` gives them, and
    `preferred` (default: the first of them) is the set the analysis itself takes. With
    the task's lowered `program`, each finger's axes, DOF, plane, force sensing and force
    are what the program asks (`needs.program_needs`); without one (states checked on the
    command line), they follow the primitives' declared properties (rules 2 and 4).
    """
    if preferred is None:
        preferred = fixed_sets(table)[0]
    arm_reasons: list[Reason] = []
    if program is not None:
        from .needs import hand_moves, program_needs

        needs = program_needs(program, fixed)
        moves: dict[tuple[str, str], list[str]] = {}
        for state, axis, source in hand_moves(program):
            moves.setdefault((state, source), []).append(axis)
        for (state, source), axes in moves.items():
            arm_reasons.append(Reason(state=state, primitive=source, requirement="arm",
                                      text=f"moves the hand along {_and(axes)}"))
        fingers = {f: _from_program(table, f, fixed, preferred, needs[f]) if f in needs
                   else _finger(table, f, fixed, preferred) for f in table.fingers}
    else:
        fingers = {f: _finger(table, f, fixed, preferred) for f in table.fingers}
    counts = [len(r.groups) for r in table.rows]
    independent = max(counts, default=0)
    reasons: list[Reason] = []
    for row in table.rows:
        if row.alternatives > 1:
            reasons.append(Reason(state=row.state, primitive=None, requirement="alternative",
                                  text=f"alternative {row.alternative + 1} of {row.alternatives} is used "  # type: ignore[operator]
                                       f"({row.form}): {row.why}"))
    for row in table.rows:
        if independent and len(row.groups) == independent:
            groups = " / ".join(", ".join(g) for g in row.groups)
            text = (f"{independent} groups with fingers move independently: {groups} ({row.form})"
                    if independent > 1 else f"the fingers act as one group: {groups} ({row.form})")
            reasons.append(Reason(state=row.state, primitive=None, requirement="independent", text=text))
    names = _and(sorted(fixed, key=table.fingers.index)) if fixed else "none"
    reasons.append(Reason(state=None, primitive=None, requirement="fixed_set",
                          text=f"fingers fixed to the palm: {names}"
                               + (" (the largest set that may be)" if fixed == preferred else
                                  " (another valid set; the largest is "
                                  f"{_and(sorted(preferred, key=table.fingers.index)) or 'none'})")))
    return HandRequirements(independent_fingers=independent, fingers=fingers,
                            independent_pairs=_pairs(table), reasons=reasons + arm_reasons, arm=bool(arm_reasons))


def _pairs(table: TableOne) -> list[tuple[str, str]]:
    order = table.fingers.index
    pairs: dict[tuple[str, str], None] = {}
    for row in table.rows:
        for i, first in enumerate(row.groups):
            for second in row.groups[i + 1:]:
                for a in first:
                    for b in second:
                        pairs.setdefault(tuple(sorted((a, b), key=order)))  # type: ignore[arg-type]
    return sorted(pairs, key=lambda p: (order(p[0]), order(p[1])))


def _fixed_reasons(f: str, uses: list, fixed: frozenset[str]) -> list[Reason]:
    """Why finger f may be fixed: each of its primitive actions is one-way or arm motion."""
    if not uses:
        return [Reason(state=None, primitive=None, requirement="fixed", text=f"{f} takes part in no primitive action")]
    reasons = []
    for u in uses:
        how = _covered(u, f, fixed)
        moving = [g for g in u.fingers if g != f and g not in fixed]
        pinned = " (the task names it so)" if u.fixed_side == f else ""
        text = (f"{u.prim.name} can be done one-way: {f} is the fixed side{pinned} and {_and(moving)} "
                f"move{'s' if len(moving) == 1 else ''}" if how == "one_way"
                else f"{u.prim.name} can be realised by arm motion without finger motion")
        reasons.append(Reason(state=u.state, primitive=str(u.action), requirement="fixed", text=text))
    return reasons


def _finger(table: TableOne, f: str, fixed: frozenset[str], preferred: frozenset[str]) -> FingerRequirement:
    uses = [u for u in table.uses if f in u.fingers]
    reasons: list[Reason] = []
    if f in fixed:
        reasons += _fixed_reasons(f, uses, fixed)
        dof, level = 0, 0
    else:
        why = violation(table, frozenset({f}))
        if why is None and f not in preferred:
            why = violation(table, fixed | {f})
        reasons.append(why or Reason(state=None, primitive=None, requirement="moving",
                                     text=f"{f} may be fixed, but this set of fixed fingers keeps it moving"))
        dof, level = _moving_need(table, f, fixed)
        for u in uses:
            d, lv, partners = _need(u, f, fixed)
            if d == 0:
                continue
            where = _motion_words(lv, table.plane)
            text = (f"{u.prim.name} against the fixed {_and(partners)}: {f} must approach and close, "
                    f"{d} DOF {where}" if partners else f"{u.prim.name} needs {d} DOF {where}")
            reasons.append(Reason(state=u.state, primitive=str(u.action), requirement="dof", text=text))
        for state, d, lv, together in _state_needs(table, f, fixed):
            parts = [_need(u, f, fixed)[0] for u in together]
            if sum(1 for x in parts if x) > 1:
                reasons.append(Reason(state=state, primitive=", ".join(str(u.action) for u in together), requirement="dof",
                                      text=f"{f} does these at once: {' + '.join(map(str, parts))} = {d} DOF "
                                           f"{_motion_words(lv, table.plane)}"))
        if not any(r.requirement == "dof" for r in reasons):
            reasons.append(Reason(state=None, primitive=None, requirement="dof",
                                  text=f"{f} cannot be fixed, so it moves: at least 1 DOF"))
    for u in uses:
        if u.prim.needs_force:
            reasons.append(Reason(state=u.state, primitive=str(u.action), requirement="force_sensor",
                                  text=f"{u.prim.name} needs force information"))
    plane = table.plane if LEVELS[level] == "plane" else None
    return FingerRequirement(fixed=f in fixed, dof=dof, plane=plane,  # type: ignore[arg-type]
                             force_sensor=any(u.prim.needs_force for u in uses), reasons=reasons,
                             motion=LEVELS[level])  # type: ignore[arg-type]


def _from_program(table: TableOne, f: str, fixed: frozenset[str], preferred: frozenset[str], need) -> FingerRequirement:
    """A finger's requirement from what the program asks of it (see `needs`)."""
    from .needs import axes_words

    uses = [u for u in table.uses if f in u.fingers]
    reasons: list[Reason] = []
    axes = need.driven
    if f in fixed:
        reasons += _fixed_reasons(f, uses, fixed)
        for a in axes:
            for u in need.axes[a]:
                reasons.append(_use_reason(f, u, "fixed", by_arm=True))
        axes = ()
    else:
        why = violation(table, frozenset({f}))
        if why is None and f not in preferred:
            why = violation(table, fixed | {f})
        reasons.append(why or Reason(state=None, primitive=None, requirement="moving",
                                     text=f"{f} may be fixed, but this set of fixed fingers keeps it moving"))
        for a in axes:
            for u in need.axes[a]:
                reasons.append(_use_reason(f, u, "dof"))
        if axes:
            reasons.append(Reason(state=None, primitive=None, requirement="dof",
                                  text=f"{f} needs {len(axes)} DOF {axes_words(axes)}, the axes the program drives it along"))
        else:
            reasons.append(Reason(state=None, primitive=None, requirement="dof",
                                  text=f"{f} cannot be fixed, so it moves: at least 1 DOF "
                                       "(the program drives no axis of it)"))
    for state, source, text in dict.fromkeys(need.sensing):
        reasons.append(Reason(state=state, primitive=source or None, requirement="force_sensor", text=text))
    if need.max_force is not None:
        reasons.append(Reason(state=need.max_force_at, primitive=None, requirement="force",
                              text=f"{f} is commanded up to {need.max_force:g} N"))
    moving = f not in fixed
    motion = LEVELS[min(max(len(axes), 1 if moving else 0), 3)]
    plane = "".join(axes) if len(axes) == 2 else None
    return FingerRequirement(fixed=not moving, dof=max(len(axes), 1 if moving else 0), plane=plane,  # type: ignore[arg-type]
                             force_sensor=bool(need.sensing), reasons=reasons, motion=motion,  # type: ignore[arg-type]
                             axes=axes, max_force=need.max_force, driven=need.driven,
                             carried=need.outside_acquisition if not moving else None)


_VERBS = {"moves": "moves {f} along {a}", "force": "force-controls {f} along {a}",
          "impedance": "controls {f} along {a} by impedance with a reference force"}


def _use_reason(f: str, u, requirement: str, by_arm: bool = False) -> Reason:
    """The reason one driven axis gives: the state, what drives it (as written) and how."""
    if u.how == "carried":
        return Reason(state=u.state, primitive=None, requirement=requirement,  # type: ignore[arg-type]
                      text=f"{f} keeps its place along {u.axis} while the arm carries "
                           f"{u.source.removeprefix('the arm carrying ')}")
    text = _VERBS[u.how].format(f=f, a=u.axis) + (": the arm does it" if by_arm else "")
    return Reason(state=u.state, primitive=u.source, requirement=requirement, text=text)  # type: ignore[arg-type]


def _motion_words(level: int, plane: str | None) -> str:
    if LEVELS[level] == "plane":
        return f"in the task plane ({plane[0]}-{plane[1]})" if plane else "in a plane"
    return {"none": "", "line": "along a line", "space": "in space"}[LEVELS[level]]


def _and(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1] if names else ""
