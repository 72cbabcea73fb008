"""Can a hand realise a task? Map task fingers onto hand fingers and check every requirement.

`feasibility(requirements, profile)` looks for the assignment of task fingers to distinct
hand fingers (or the palm, `PALM`: a fixed surface for one task finger that may be fixed and
needs no sensor) that meets every requirement: DOF and the task axes the program drives the
finger along (`covers`), force sensing (``ft6``, ``tactile``, ``joint_torque``), the force
the program commands (``max_force``), fingers of independent pairs not coupled, enough
independent finger groups, and an ``[arm]`` where the program moves the hand or a fixed
finger must ride on it. docs/hands.md, "Feasibility", gives every rule and its words.

Guarantees: the answer is deterministic and the same as trying every permutation: the least
(unmet requirements, -fingers of the same name or alias, surplus DOF, palm used), the first
in profile order among equals (`_search`, a bounded depth-first search; a 1,000-finger hand
takes well under a second). `mapping` is set exactly when the hand is feasible; otherwise
`near_miss` (None only when the task has more fingers than the hand), `unmet` in words and
`suggestions`.

`feasibility_all(doc, profiles)` tries, per hand, the preferred set of fixed fingers, then
the other valid sets (`derivation.MAX_SETS` at most); the first the hand meets wins and
`notes` says which. `hand_mapping(doc, hand)` is the one-hand form `compile --hand` and
`run` use, with the requirements the mapping meets.
"""
from __future__ import annotations

from typing import Iterable, Mapping

from primdsl.records import record
from primdsl.analysis.model import Feasibility, FingerRequirement, HandRequirements
from primdsl.hands.profile import SENSING_WORDS, Finger, HandProfile, ProfileError
from primdsl.records import record

_PLANES = ("xy", "xz", "yz")

#: the palm of any hand: a surface fixed to the hand, without force sensing, for at most one
#: task finger that may be fixed and needs no force sensor (the lighter's power grasp)
PALM = Finger(name="palm", dof=0, motion="fixed", sensing="none",
              source="the palm of the hand: a fixed surface any hand offers")


@record(kw_only=False)
class _Shortfall:
    """One unmet requirement in words, and what would meet it.

    Missing sensors name their hand finger in `needs_sensor` instead of a suggestion, so
    that one suggestion can cover them all.
    """

    text: str
    suggestion: str = ""
    needs_sensor: str = ""


def feasibility(requirements: HandRequirements, profile: HandProfile, task_plane: str | None = None) -> Feasibility:
    """Whether `profile` meets `requirements`, with the mapping or what is missing.

    `task_plane` names the plane of the hand frame that the arm turns to carry the task's
    planar motions; None (the default) takes the hand frame as the task frame, so a planar
    requirement in x-z needs a finger moving in the hand's x-z plane.
    """
    if task_plane is not None and task_plane not in _PLANES:
        raise ValueError(f"task_plane must be one of {', '.join(_PLANES)} or None, got {task_plane!r}")
    task = list(requirements.fingers)
    for pair in requirements.independent_pairs:
        unknown = [name for name in pair if name not in requirements.fingers]
        if unknown:
            raise ValueError(f"independent pair {pair} names {unknown[0]!r}, which is not a task finger")
    candidates = list(profile.fingers)
    if any(need.fixed and not need.force_sensor for need in requirements.fingers.values()) and not any(
            f.name == PALM.name for f in profile.fingers):
        candidates.append(PALM)
    if len(task) > len(candidates):
        palm = " and its palm" if PALM in candidates else ""
        count = _Shortfall(
            f"the task uses {len(task)} fingers ({', '.join(task)}); {profile.name} has {len(profile.fingers)}{palm}",
            f"use a hand with at least {len(task) - len(candidates) + len(profile.fingers)} fingers",
        )
        shortfalls = [count, *_hand_wide(requirements, profile, 0)]
        return Feasibility(hand=profile.name, feasible=False, mapping=None, unmet=[s.text for s in shortfalls],
                           suggestions=_suggestions(shortfalls, profile), fixed=_fixed(requirements))
    mapping, shortfalls = _search(requirements, profile, task, candidates, task_plane)
    names = {name: finger.name for name, finger in mapping.items()}
    return Feasibility(
        hand=profile.name,
        feasible=not shortfalls,
        mapping=None if shortfalls else names,
        near_miss=names if shortfalls else None,
        unmet=[s.text for s in shortfalls],
        suggestions=_suggestions(shortfalls, profile),
        fixed=_fixed(requirements),
    )


def _search(requirements: HandRequirements, profile: HandProfile, task: list[str], candidates: list[Finger],
            task_plane: str | None) -> tuple[dict[str, Finger], list[_Shortfall]]:
    """The best assignment of task fingers to distinct candidates and its shortfalls.

    Best = least (unmet requirements, -fingers of the same name, surplus DOF, palm used),
    the first in the order of `permutations(candidates)` among equals. The key is a sum
    over task fingers of (shortfalls, -same, surplus) plus the couplings of independent
    pairs and the hand-wide count, so a depth-first search in that order that cuts a
    branch once its lower bound reaches the best key found gives the same answer as
    trying every permutation. For a large hand each task finger keeps only the candidates
    that can matter: per coupled group its len(task) best, from its len(task) best groups
    (any other candidate is beaten by one of those that no other task finger uses and that
    is coupled with none of them), and the palm.
    """
    n = len(task)
    group_of: dict[str, int] = {}
    for g, group in enumerate(profile.coupled):
        for name in group:
            group_of[name] = g
    gid = [group_of.get(c.name, len(profile.coupled) + j) for j, c in enumerate(candidates)]
    palm_index = candidates.index(PALM) if PALM in candidates else -1
    single: list[list[tuple[tuple[int, int, int], list[_Shortfall]]]] = []
    for name in task:
        need = requirements.fingers[name]
        row = []
        for finger in candidates:
            found = _finger_shortfalls(name, need, finger, profile, task_plane)
            row.append(((len(found), -int(_same_name(name, finger.name)), max(finger.dof - _needed(need), 0)), found))
        single.append(row)
    options: list[list[int]] = []
    for i in range(n):
        order = sorted(range(len(candidates)), key=lambda j: (single[i][j][0], j))
        if len(candidates) > 12:
            kept: list[int] = []
            per_group: dict[int, int] = {}
            for j in order:
                if len(per_group) >= n and gid[j] not in per_group:
                    continue
                if per_group.get(gid[j], 0) < n:
                    per_group[gid[j]] = per_group.get(gid[j], 0) + 1
                    kept.append(j)
            if palm_index >= 0 and palm_index not in kept:
                kept.append(palm_index)
            order = kept
        options.append(sorted(order))
    pairs = _pair_set(requirements)
    partners = [[k for k in range(i) if (task[k], task[i]) in pairs or (task[i], task[k]) in pairs]
                for i in range(n)]
    floor = [tuple(min(single[i][j][0][c] for j in options[i]) for c in range(3)) for i in range(n)]
    rest = [(0, 0, 0)] * (n + 1)
    for i in range(n - 1, -1, -1):
        rest[i] = tuple(a + b for a, b in zip(rest[i + 1], floor[i]))  # type: ignore[assignment]
    wide = [_hand_wide(requirements, profile, extra) for extra in (0, 1)]
    best: list = [None, None]  # key, assignment

    def visit(i: int, chosen: list[int], acc: tuple[int, int, int]) -> None:
        if i == n:
            palm = palm_index in chosen
            key = (acc[0] + len(wide[1 if palm else 0]), acc[1], acc[2], palm)
            if best[0] is None or key < best[0]:
                best[0], best[1] = key, list(chosen)
            return
        for j in options[i]:
            if j in chosen:
                continue
            here = single[i][j][0]
            ties = sum(1 for k in partners[i] if gid[chosen[k]] == gid[j])
            total = (acc[0] + here[0] + ties, acc[1] + here[1], acc[2] + here[2])
            if best[0] is not None:
                bound = (total[0] + rest[i + 1][0] + len(wide[1]), total[1] + rest[i + 1][1],
                         total[2] + rest[i + 1][2], False)
                if bound >= best[0]:
                    continue
            chosen.append(j)
            visit(i + 1, chosen, total)
            chosen.pop()

    visit(0, [], (0, 0, 0))
    chosen = best[1]
    mapping = {name: candidates[j] for name, j in zip(task, chosen)}
    shortfalls = list(wide[1 if palm_index in chosen else 0])
    for i, name in enumerate(task):
        shortfalls += single[i][chosen[i]][1]
    shortfalls += _pair_shortfalls(requirements, mapping, profile)
    return mapping, shortfalls


def _pair_set(requirements: HandRequirements) -> set[tuple[str, str]]:
    return {tuple(p) for p in requirements.independent_pairs}  # type: ignore[misc]


#: names hands give the fingers of a human-like hand (Shadow, Allegro, LEAP, Utah/MIT)
_ALIASES: dict[str, frozenset[str]] = {
    "thumb": frozenset({"th", "thumb"}),
    "index": frozenset({"ff", "index", "if"}),
    "middle": frozenset({"mf", "middle"}),
    "ring": frozenset({"rf", "ring"}),
    "little": frozenset({"lf", "little", "pinky"}),
    "pinky": frozenset({"lf", "little", "pinky"}),
}


def _same_name(task_finger: str, hand_finger: str) -> bool:
    """Whether a hand finger has the task finger's name (or a usual alias: thumb ~ th)."""
    a, b = task_finger.lower(), hand_finger.lower()
    return a == b or b in _ALIASES.get(a, ())


def _fixed(requirements: HandRequirements) -> list[str]:
    return [name for name, need in requirements.fingers.items() if need.fixed]


def _needed(requirement: FingerRequirement) -> int:
    return 0 if requirement.fixed else requirement.dof


def _hand_wide(requirements: HandRequirements, profile: HandProfile, extra: int) -> list[_Shortfall]:
    """The hand-wide shortfall in independent fingers; `extra` counts the palm when it is used."""
    wanted = requirements.independent_fingers
    groups = _group_count(profile)
    arm = []
    if requirements.arm and profile.arm is None:
        states = list(dict.fromkeys(r.state for r in requirements.reasons if r.requirement == "arm"))
        where = ", ".join(states[:3]) + (", ..." if len(states) > 3 else "")
        arm = [_Shortfall(f"the task moves the hand (in {where}); {profile.name} has no arm",
                          f"mount {profile.name} on an arm (an [arm] section in its profile)")]
    if wanted <= groups + extra:
        return arm
    coupled = "; ".join(f"{' and '.join(group)} are coupled" for group in profile.coupled)
    if groups == 1 and len(profile.fingers) > 1:
        coupled += ", none moves on its own"
    why = f" ({coupled})" if coupled else ""
    return arm + [_Shortfall(
        f"the task needs {wanted} independently moving fingers; {profile.name} has {groups + extra}{why}",
        f"use a hand with at least {wanted} independently moving fingers",
    )]


def _pair_shortfalls(requirements: HandRequirements, mapping: dict[str, Finger],
                     profile: HandProfile) -> list[_Shortfall]:
    shortfalls: list[_Shortfall] = []
    for a, b in requirements.independent_pairs:
        first, second = mapping[a].name, mapping[b].name
        if profile.are_coupled(first, second):
            alone = ", none moves on its own" if _group_count(profile) == 1 else ""
            shortfalls.append(_Shortfall(
                f"{a} and {b} must move independently; fingers {first} and {second} of {profile.name} are coupled "
                f"(they share an actuator){alone}",
                f"decouple fingers {first} and {second} of {profile.name} (an actuator for each)",
            ))
    return shortfalls


def _finger_shortfalls(name: str, requirement: FingerRequirement, finger: Finger, profile: HandProfile,
                       task_plane: str | None) -> list[_Shortfall]:
    shortfalls: list[_Shortfall] = []
    needed = _needed(requirement)
    plane = (task_plane or requirement.plane) if requirement.plane else None
    space = requirement.motion == "space" and not requirement.fixed
    axes = requirement.axes if (requirement.axes and task_plane is None and not requirement.fixed) else None
    if needed:
        want = f"{needed} DOF" + (f" in the {_plane_words(plane)} plane" if plane else " in space" if space
                                  else f" along {axes[0]}" if axes and len(axes) == 1 else "")
        where = f"finger {finger.name} of {profile.name}"
        lack = None
        if not finger.moves:
            lack = f"{where} is fixed to the palm (0 DOF)"
        elif finger.dof < needed:
            lack = f"{where} has {finger.dof} DOF, {_motion_words(finger)}\0"
        elif (axes and not set(axes) <= set(finger_axes(finger))) or (
                not axes and ((plane and not finger.spans(plane)) or (space and finger.motion != "3d"))):
            lack = f"{where} moves only {_motion_words(finger)}\0"
        if lack:
            coupled = [other for other in profile.group_of(finger.name) if other != finger.name]
            tie = f", coupled with {' and '.join(coupled)}" if coupled else ""
            lack = lack.replace("\0", tie)
            fix = f"give finger {finger.name} of {profile.name} {want}"
            if finger.motion in _PLANES and finger.dof >= needed and profile.arm:
                fix += (f", or turn the hand with its arm so that the finger's {_plane_words(finger.motion)} plane "
                        f"carries the task's motion (task_plane={finger.motion!r})")
            shortfalls.append(_Shortfall(f"{name} needs {want}; {lack}", fix))
    if (requirement.fixed and requirement.driven and profile.arm is None and not covers(finger, requirement.driven)
            and (requirement.carried is None or requirement.carried)):
        shortfalls.append(_Shortfall(
            f"{name} is fixed and carried by the arm {_axes_words(requirement.driven)}; {profile.name} has no arm "
            f"and finger {finger.name} moves only {_motion_words(finger)}",
            f"mount {profile.name} on an arm (an [arm] section in its profile)"))
    if requirement.max_force is not None and finger.max_force is not None and requirement.max_force > finger.max_force:
        shortfalls.append(_Shortfall(
            f"{name} needs a fingertip force of {requirement.max_force:g} N; finger {finger.name} of {profile.name} "
            f"exerts at most {finger.max_force:g} N",
            f"lower the forces the task commands on {name} to {finger.max_force:g} N, or use a stronger finger"))
    if requirement.force_sensor and not finger.force_sensing:
        anyone, kinds = _sensing_of(profile)
        if anyone:
            lack = f"finger {finger.name} of {profile.name} has {SENSING_WORDS[finger.sensing]}"
        else:
            lack = f"no finger of {profile.name} has force sensing" + (f" ({' / '.join(kinds)})" if kinds else "")
        shortfalls.append(_Shortfall(f"{name} needs a fingertip force sensor; {lack}", needs_sensor=finger.name))
    return shortfalls


def _group_count(profile: HandProfile) -> int:
    """len(profile.finger_groups()), in linear time."""
    in_groups = {name for group in profile.coupled for name in group}
    return len(profile.coupled) + sum(1 for f in profile.fingers if f.name not in in_groups)


def rigid(requirement: FingerRequirement | None, finger: Finger) -> bool:
    """Whether the hand holds a task finger rigid on its palm: a fixed task finger on a hand
    finger that cannot follow every axis the program drives it along (a 0-DOF finger, the
    palm). Such a finger rides on the arm, and a grasp's acquisition closes only the other
    side against it."""
    return bool(requirement is not None and requirement.fixed and not covers(finger, requirement.driven or ()))


_SENSING: dict[int, tuple[HandProfile, bool, list[str]]] = {}


def _sensing_of(profile: HandProfile) -> tuple[bool, list[str]]:
    """(whether some finger senses force, the words for the kinds of sensing it has), once per profile."""
    hit = _SENSING.get(id(profile))
    if hit is None or hit[0] is not profile:
        kinds = [SENSING_WORDS[k] for k in dict.fromkeys(f.sensing for f in profile.fingers) if k != "none"]
        if len(_SENSING) > 16:
            _SENSING.clear()
        hit = _SENSING[id(profile)] = (profile, any(f.force_sensing for f in profile.fingers), kinds)
    return hit[1], hit[2]


_MOTION_AXES = {"3d": ("x", "y", "z"), "xy": ("x", "y"), "xz": ("x", "z"), "yz": ("y", "z"), "fixed": ()}


def finger_axes(finger: Finger) -> tuple[str, ...]:
    """The task axes a hand finger's motion spans (hand frame = task frame)."""
    if finger.motion == "line":
        return (finger.axis,) if finger.axis else ()
    return _MOTION_AXES[finger.motion]


def covers(finger: Finger, axes: tuple[str, ...] | list[str]) -> bool:
    """Whether a hand finger can move along all of `axes` itself: its motion spans them and
    it has as many DOF."""
    return set(axes) <= set(finger_axes(finger)) and finger.dof >= len(set(axes))


def _suggestions(shortfalls: list[_Shortfall], profile: HandProfile) -> list[str]:
    suggestions = [s.suggestion for s in shortfalls if s.suggestion]
    sensors = list(dict.fromkeys(s.needs_sensor for s in shortfalls if s.needs_sensor))
    if sensors:
        which = "finger " + sensors[0] if len(sensors) == 1 else "fingers " + _and(sensors)
        suggestions.append(f"add fingertip force sensors (6-axis F/T, tactile or joint torque) to {which} "
                           f"of {profile.name}")
    return list(dict.fromkeys(suggestions))


def _motion_words(finger: Finger) -> str:
    if finger.motion == "fixed":
        return "fixed to the palm"
    if finger.motion == "3d":
        return "in 3-D"
    if finger.motion == "line":
        return f"along {finger.axis}"
    return f"in the {_plane_words(finger.motion)} plane"


def _axes_words(axes: tuple[str, ...]) -> str:
    return f"along {axes[0]}" if len(axes) == 1 else f"in the {_plane_words(''.join(axes))} plane" if len(
        axes) == 2 else "in space"


def _plane_words(plane: str) -> str:
    return f"{plane[0]}-{plane[1]}"


def _and(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


# ------------------------------------------------------------------ a task on several hands


def variants(table, program=None) -> list[tuple[frozenset[str], HandRequirements]]:
    """(fixed set, requirements) for every valid set of fixed fingers of a `TableOne`, preferred
    first, the requirements from the task's lowered `program` when given."""
    from primdsl.analysis.derivation import derive, fixed_sets

    sets = fixed_sets(table)
    return [(s, derive(table, s, sets[0], program=program)) for s in sets]


def fit(choices: list[tuple[frozenset[str], HandRequirements]], profile: HandProfile,
        fingers: tuple[str, ...] = ()) -> Feasibility:
    """The first of `choices` that `profile` meets, else the answer for the first choice."""
    first = feasibility(choices[0][1], profile)
    if first.feasible:
        return first
    for fixed, req in choices[1:]:
        answer = feasibility(req, profile)
        if answer.feasible:
            order = list(fingers) or sorted(fixed)
            used = _and(sorted(fixed, key=order.index)) if fixed else "no finger"
            preferred = _and(sorted(choices[0][0], key=order.index)) if choices[0][0] else "no finger"
            note = f"feasible with {used} fixed to the palm instead of {preferred}"
            return answer.model_copy(update={"notes": [*answer.notes, note]})
    return first


def feasibility_all(doc, profiles: Iterable[HandProfile] | Mapping[str, HandProfile],
                    program=None) -> list[Feasibility]:
    """Feasibility of a checked document on every profile, in the order given; the
    requirements come from its lowered `program` (default: the one loaded with it)."""
    from primdsl.analysis.derivation import program_of
    from primdsl.analysis.table import table_one

    table = table_one(doc)
    choices = variants(table, program_of(doc, program))
    hands = profiles.values() if isinstance(profiles, Mapping) else profiles
    return [fit(choices, p, table.fingers) for p in hands]


@record
class HandMapping:
    """A task on one hand, for the lowering: the mapping when feasible, or why not.

    `diagnostics` holds profile problems (H003, one per `file:line:` message); then
    `profile` is None.
    """

    hand: str | None
    profile: HandProfile | None
    mapping: dict[str, str] | None
    unmet: list[str]
    diagnostics: list = ()  # type: ignore[assignment]
    feasibility: Feasibility | None = None
    requirements: HandRequirements | None = None  # the requirements the mapping meets (its set of fixed fingers)

    @property
    def rigid(self) -> frozenset[str]:
        """Task fingers this hand holds rigid on its palm (`rigid`): their grasps close one-sided."""
        if self.mapping is None or self.requirements is None or self.profile is None:
            return frozenset()
        names = {f.name: f for f in self.profile.fingers}
        return frozenset(tf for tf, hf in self.mapping.items()
                         if rigid(self.requirements.fingers.get(tf), names.get(hf, PALM)))

    def profile_finger(self, name: str) -> Finger:
        assert self.profile is not None
        return self.profile.finger(name)


def resolve_hand(hand: str | HandProfile) -> HandProfile:
    """A profile from a `HandProfile`, a TOML path, an MJCF path or a shipped profile name."""
    from pathlib import Path

    from primdsl.hands import import_mjcf, load_profile, load_profiles

    if isinstance(hand, HandProfile):
        return hand
    text = str(hand)
    if text.lower().endswith((".xml", ".mjcf")):
        return import_mjcf(text)
    if text.lower().endswith(".toml") or Path(text).exists():
        return load_profile(text)
    shipped = load_profiles()
    if text in shipped:
        return shipped[text]
    raise ProfileError([f"{text}: no such hand profile (a .toml or MJCF .xml file, or one of: {', '.join(shipped)})"])


def hand_mapping(doc, hand: str | HandProfile, program=None) -> HandMapping:
    """The task of a checked document on one hand (profile, path or shipped name), with the
    requirements of its lowered `program` (default: the one loaded with it)."""
    from primdsl.diagnostics import error

    try:
        profile = resolve_hand(hand)
    except ProfileError as problem:
        return HandMapping(hand=str(hand), profile=None, mapping=None, unmet=[],
                           diagnostics=[error("H003", m, None) for m in problem.messages])
    from primdsl.analysis.derivation import program_of
    from primdsl.analysis.table import table_one

    table = table_one(doc)
    choices = variants(table, program_of(doc, program))
    answer = fit(choices, profile, table.fingers)
    met = next((req for fixed, req in choices if sorted(fixed) == sorted(answer.fixed)), choices[0][1])
    return HandMapping(hand=profile.name, profile=profile, mapping=answer.mapping, unmet=list(answer.unmet),
                       diagnostics=[], feasibility=answer, requirements=met)
