"""From a hand profile and a task to the hand the simulation builds (`SimHand`).

Three steps, each one function:

* `hand_mapping(doc, profile)`: which hand finger realises which task finger, or why the
  hand cannot do the task: `primdsl.analysis.hand_mapping`'s answer (the hand frame is
  taken as the task frame), in the form the simulation needs.
* `hand_spec(profile, mapping)`: per task finger what the profile gives it (`MappedFinger`:
  axes, force sensing, force limit, friction); the profile's other fingers are listed
  as unused.
* the scene kit's ``make_hand(spec)`` (`primdsl.sim.scenes`): the scene decides the tip
  geometry and where each tip waits; it returns the `SimHand`.

What holds for a `HandSpec` built here:

* a task finger mapped to a hand finger with 0 DOF (``motion = "fixed"``) has no axes: it
  is rigid on the palm and moves only with the arm;
* a moving finger gets the task-frame axes its profile motion spans, at most its DOF of
  them: ``3d`` -> x, y, z; a plane such as ``xz`` -> x, z; ``line`` -> its axis (the hand
  frame is taken as the task frame, as the arm would align it);
* ``force_sensing`` is the profile's (``ft6``, ``tactile``, ``joint_torque`` sense force;
  see `primdsl.hands.profile.FORCE_SENSING`); a finger without it reads zero force;
* ``arm_axes`` is x, y, z when the profile has an ``[arm]``, else empty (the palm is fixed).

This module imports neither mujoco nor numpy: the feasibility report of ``primdsl run``
for a hand that cannot do the task goes through here without them.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from primdsl.hands.profile import Finger, HandProfile

if TYPE_CHECKING:  # pragma: no cover
    from primdsl.loader import Document

Axis = Literal["x", "y", "z"]
_PLANE_AXES: dict[str, tuple[Axis, ...]] = {
    "3d": ("x", "y", "z"), "xy": ("x", "y"), "xz": ("x", "z"), "yz": ("y", "z"),
}


@dataclass(frozen=True)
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

    @property
    def feasible(self) -> bool:
        return self.mapping is not None

    def profile_finger(self, name: str) -> Finger:
        return self.profile.finger(name)


@dataclass(frozen=True)
class MappedFinger:
    """A task finger as the mapped hand finger realises it (what the scene builds on)."""

    task: str  # task finger name (F0, f1, ...)
    hand_finger: str  # the profile's finger name
    axes: tuple[Axis, ...]  # () = fixed to the palm
    force_sensing: bool = True
    max_force: float | None = None  # N, None when the profile gives none
    radius: float | None = None  # m, the profile's fingertip radius when given


@dataclass(frozen=True)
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


def hand_mapping(doc: "Document", profile: HandProfile) -> Mapping:
    """Task finger -> hand finger for a checked document, or the unmet requirements and
    what would make the hand fit (`primdsl.analysis.hand_mapping`)."""
    from primdsl.analysis.matching import hand_mapping as analyse

    res = analyse(doc, profile)
    diags = list(res.diagnostics or ())
    unmet = list(res.unmet) + [d.message for d in diags if d.is_error]
    mapping = dict(res.mapping) if res.mapping and not diags else None
    suggestions = list(res.feasibility.suggestions) if res.feasibility is not None else []
    return Mapping(res.hand or profile.name, res.profile or profile, mapping, unmet, suggestions)


def finger_axes(finger: Finger) -> tuple[Axis, ...]:
    """The task-frame axes a profile finger moves along (hand frame = task frame)."""
    if not finger.moves or finger.motion == "fixed":
        return ()
    if finger.motion == "line":
        return (finger.axis,) if finger.axis else ()
    return _PLANE_AXES[finger.motion][: finger.dof]


def _mapped(task: str, finger: Finger) -> MappedFinger:
    return MappedFinger(task, finger.name, finger_axes(finger), finger.force_sensing, finger.max_force,
                        finger.radius / 1000.0 if finger.radius else None)


def hand_spec(profile: HandProfile, mapping: dict[str, str], task_fingers: tuple[str, ...] | list[str]) -> HandSpec:
    """The `HandSpec` of `profile` under `mapping`, task fingers in `task_fingers` order.

    Raises ValueError when a task finger is not mapped or two share a hand finger."""
    missing = [f for f in task_fingers if f not in mapping]
    if missing:
        raise ValueError(f"task fingers {missing} are not mapped onto {profile.name}")
    used = [mapping[f] for f in task_fingers]
    if len(set(used)) != len(used):
        raise ValueError(f"two task fingers share a hand finger of {profile.name}: {mapping}")
    fingers = tuple(_mapped(f, profile.finger(mapping[f])) for f in task_fingers)
    unused = tuple(_mapped(hf.name, hf) for hf in profile.fingers if hf.name not in used)
    arm: tuple[Axis, ...] = ("x", "y", "z") if profile.arm is not None else ()
    return HandSpec(profile.name, fingers, unused, arm, profile.friction)
