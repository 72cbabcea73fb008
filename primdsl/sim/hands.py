"""From a hand profile and a task to the hand the simulation builds (`SimHand`).

* `sim_mapping(doc, profile)`: `primdsl.analysis.hand_mapping`'s answer (hand frame = task
  frame): task finger -> hand finger, or what is missing, and the requirements it meets.
* `hand_spec(profile, mapping, task_fingers, requirements)`: per task finger what the
  hand gives it (`MappedFinger`); the profile's other fingers are listed as unused.
* the scene kit's ``make_hand(spec)`` (`primdsl.sim.scenes`) returns the `SimHand`.

What holds for a `HandSpec` built here (it builds what the mapping promised):

* a finger mapped to a 0-DOF hand finger has no axes: rigid on the palm, moved by the arm;
* a moving finger gets the task axes its profile motion spans, at most its DOF of them, the
  axes the program drives it along first (``3d`` -> x, y, z; ``xz`` -> x, z; a 1-DOF
  finger in the y-z plane driven along z -> z; ``line`` -> its axis);
* a task finger the analysis fixes, on a hand finger that cannot follow every axis the
  program drives it along, has no axes (`primdsl.analysis.matching.rigid`): rigid on the
  palm, it rides on the arm (a hand without an arm is infeasible first where it would have
  to), and its grasps close one-sided (`primdsl.api.compile` lowers them so);
* ``force_sensing`` is the profile's; ``arm_axes`` is x, y, z with an ``[arm]``, else none.

This module imports neither mujoco nor numpy.
"""
from __future__ import annotations

from dataclasses import field
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from primdsl.records import record
from primdsl.hands.profile import Finger, HandProfile

if TYPE_CHECKING:  # pragma: no cover
    from primdsl.loader import Document

Axis = Literal["x", "y", "z"]


@record(kw_only=False)
class Mapping:
    """The answer of the hand analysis for one task and one hand.

    `mapping` (task finger -> hand finger) is set exactly when the hand is feasible;
    otherwise `unmet` says what is missing, in words, and `suggestions` what would help.
    """

    hand: str
    profile: HandProfile
    mapping: dict[str, str] | None
    unmet: list[str] = field(default_factory=list)
    suggestions: list[str] = field(default_factory=list)
    requirements: object = None  # the HandRequirements the mapping meets (None: not feasible)

    @property
    def feasible(self) -> bool:
        return self.mapping is not None

    def profile_finger(self, name: str) -> Finger:
        return self.profile.finger(name)


@record(kw_only=False)
class MappedFinger:
    """A task finger as the mapped hand finger realises it (what the scene builds on)."""

    task: str  # task finger name (F0, f1, ...)
    hand_finger: str  # the profile's finger name
    axes: tuple[Axis, ...]  # () = fixed to the palm
    force_sensing: bool = True
    max_force: float | None = None  # N, None when the profile gives none
    radius: float | None = None  # m, the profile's fingertip radius when given


@record(kw_only=False)
class HandSpec:
    """Everything a scene needs to build the hand: mapped task fingers in task order,
    the profile's unused fingers, the arm's axes and the profile's friction (or None)."""

    name: str  # profile name
    fingers: tuple[MappedFinger, ...]
    unused: tuple[MappedFinger, ...] = ()
    arm_axes: tuple[Axis, ...] = ("x", "y", "z")
    friction: float | None = None


def load_hand(path: str | Path) -> HandProfile:
    """A hand profile from a ``.toml`` profile, a MuJoCo MJCF model (``.xml``: imported
    with `primdsl.hands.import_mjcf`, which imports mujoco) or the name of a shipped
    profile (``utah_mit``), as everywhere else ``--hand`` is taken. Raises `ProfileError`."""
    from primdsl.analysis.matching import resolve_hand

    return resolve_hand(str(path))


def sim_mapping(doc: "Document", profile: HandProfile) -> Mapping:
    """Task finger -> hand finger for a checked document, or the unmet requirements and
    what would make the hand fit (`primdsl.analysis.hand_mapping`)."""
    from primdsl.analysis.matching import hand_mapping as analyse

    res = analyse(doc, profile)
    diags = list(res.diagnostics or ())
    unmet = list(res.unmet) + [d.message for d in diags if d.is_error]
    mapping = dict(res.mapping) if res.mapping and not diags else None
    suggestions = list(res.feasibility.suggestions) if res.feasibility is not None else []
    return Mapping(res.hand or profile.name, res.profile or profile, mapping, unmet, suggestions,
                   getattr(res, "requirements", None) if mapping else None)


def finger_axes(finger: Finger, driven: tuple[str, ...] = ()) -> tuple[Axis, ...]:
    """The task-frame axes a profile finger moves along (hand frame = task frame): those its
    motion spans, at most its DOF of them, the `driven` ones first."""
    from primdsl.analysis.matching import finger_axes as spanning

    if not finger.moves or finger.motion == "fixed":
        return ()
    spanned = spanning(finger)
    first = [a for a in spanned if a in driven] + [a for a in spanned if a not in driven]
    chosen = set(first[: finger.dof])
    return tuple(a for a in spanned if a in chosen)


def _mapped(task: str, finger: Finger, need=None) -> MappedFinger:
    from primdsl.analysis.matching import rigid

    driven = tuple(need.driven or ()) if need is not None else ()
    axes = finger_axes(finger, driven)
    if rigid(need, finger):
        axes = ()  # it cannot follow the program itself: rigid on the palm, it rides on the arm
    return MappedFinger(task, finger.name, axes, finger.force_sensing, finger.max_force,
                        finger.radius / 1000.0 if finger.radius else None)


def hand_spec(profile: HandProfile, mapping: dict[str, str], task_fingers: tuple[str, ...] | list[str],
              requirements=None) -> HandSpec:
    """The `HandSpec` of `profile` under `mapping`, task fingers in `task_fingers` order;
    `requirements` (the `HandRequirements` the mapping meets, `Mapping.requirements`)
    decide the axes of fingers that ride on the arm and of fingers with fewer DOF than
    their plane (see the module docstring).

    Raises ValueError when a task finger is not mapped or two share a hand finger."""
    missing = [f for f in task_fingers if f not in mapping]
    if missing:
        raise ValueError(f"task fingers {missing} are not mapped onto {profile.name}")
    used = [mapping[f] for f in task_fingers]
    if len(set(used)) != len(used):
        raise ValueError(f"two task fingers share a hand finger of {profile.name}: {mapping}")
    needs = getattr(requirements, "fingers", {}) or {}
    by_name = {hf.name: hf for hf in profile.fingers}
    fingers = tuple(_mapped(f, _hand_finger(profile, by_name, mapping[f]), needs.get(f))
                    for f in task_fingers)
    unused = tuple(_mapped(hf.name, hf) for hf in profile.fingers if hf.name not in used)
    arm: tuple[Axis, ...] = ("x", "y", "z") if profile.arm is not None else ()
    return HandSpec(profile.name, fingers, unused, arm, profile.friction)


def _hand_finger(profile: HandProfile, by_name: dict[str, Finger], name: str) -> Finger:
    """The profile's finger `name`, or the palm (a fixed surface) the analysis may map onto."""
    if name in by_name:
        return by_name[name]
    from primdsl.analysis.matching import PALM

    if name == PALM.name:
        return PALM
    return profile.finger(name)  # raises KeyError

