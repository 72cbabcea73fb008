"""The hand profile schema: what a robot hand offers to the primitive actions of a task.

A `HandProfile` lists the hand's fingers (`Finger`: joints, actuated DOF, couplings,
motion in the hand frame, force sensing and limit), the fingers coupled to each other and
an optional `Arm`; every figure carries a `source`. The models are frozen pydantic models
with ``extra="forbid"``; a constructed profile satisfies every rule of `profile_problems`,
else `ProfileError` lists all of them with their key paths (`primdsl.hands.load` turns
them into ``file:line:`` messages). Only the standard library and pydantic are imported
here. The keys and rules: docs/hands.md, "The profile schema".
"""
from __future__ import annotations

import re
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

Motion = Literal["3d", "xy", "xz", "yz", "line", "fixed"]
Axis = Literal["x", "y", "z"]
Sensing = Literal["ft6", "tactile", "joint_torque", "motor_current", "none"]
Kind = Literal["anthropomorphic", "multi_fingered", "gripper", "task_specific"]
ArmControl = Literal["position", "force"]

#: Sensing kinds that give the contact-force information that Press, Search, Insert and
#: Grasp need (Nagata & Yamanobe, Sec. V). Motor current is left out on purpose: it mixes
#: the contact force with friction, gearing and the finger's own dynamics, and the hands
#: that offer only it (Allegro, LEAP, Robotiq) are sold as having no force sensing.
FORCE_SENSING: frozenset[str] = frozenset({"ft6", "tactile", "joint_torque"})

SENSING_WORDS: dict[str, str] = {
    "ft6": "a 6-axis force/torque sensor",
    "tactile": "tactile sensing",
    "joint_torque": "joint torque sensing",
    "motor_current": "motor current only",
    "none": "no force sensing",
}

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.\-]*$")

KeyPath = tuple[str | int, ...]  # a key path into the profile, e.g. ("finger", 1, "dof")


class ProfileError(Exception):
    """One or more problems with a hand profile or hand model, each a line for people.

    Messages are ``file:line: message`` when they come from a file, else ``key: message``.
    """

    def __init__(self, messages: list[str]) -> None:
        super().__init__("\n".join(messages))
        self.messages = list(messages)


class RuleViolations(ProfileError):
    """Cross-field rule failures of a profile, with the key path of each (see `profile_problems`)."""

    def __init__(self, problems: list[tuple[KeyPath, str]]) -> None:
        super().__init__([f"{format_path(path)}: {text}" for path, text in problems])
        self.problems = problems


def format_path(path: KeyPath) -> str:
    """("finger", 1, "dof") -> "finger[1].dof"."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out or "profile"


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True)


class Arm(_Model):
    """The arm that carries the hand and aligns the hand frame with the task frame."""

    name: str = Field(min_length=1)
    control: ArmControl  # "force": the arm can also be force/impedance controlled
    source: str = Field(min_length=1)


class Finger(_Model):
    """One finger: its joints, actuated DOF, joint couplings, motion, sensing and limits."""

    name: str
    joints: tuple[str, ...] = ()
    dof: int = Field(ge=0)  # actuated DOF that move this finger (shared ones included)
    couplings: tuple[tuple[str, ...], ...] = ()  # joints driven together by one actuator
    motion: Motion  # the finger's motion in the hand frame
    axis: Axis | None = None  # the direction of a "line" finger
    sensing: Sensing
    max_force: float | None = Field(default=None, gt=0, allow_inf_nan=False)  # N, fingertip
    radius: float | None = Field(default=None, gt=0, allow_inf_nan=False)  # mm, fingertip
    source: str = Field(min_length=1)

    @field_validator("name")
    @classmethod
    def _name_is_identifier(cls, value: str) -> str:
        if not _NAME.match(value):
            raise ValueError(f"finger name {value!r} must be letters, digits, '_', '-' or '.'")
        return value

    @field_validator("dof", mode="before")
    @classmethod
    def _dof_is_not_a_bool(cls, value: object) -> object:
        if isinstance(value, bool):  # pydantic takes true for 1
            raise ValueError(f"a DOF count is a whole number, not {str(value).lower()}")
        return value

    @property
    def moves(self) -> bool:
        return self.dof > 0

    @property
    def force_sensing(self) -> bool:
        return self.sensing in FORCE_SENSING

    def spans(self, plane: str) -> bool:
        """Whether this finger's motion spans `plane`: a 3d finger spans all, a planar one its own."""
        return self.motion == "3d" or self.motion == plane


class HandProfile(_Model):
    """A robot hand as primdsl sees it. See docs/hands.md for every key."""

    name: str
    title: str = Field(min_length=1)
    kind: Kind
    source: str = Field(min_length=1)
    arm: Arm | None = None
    friction: float | None = Field(default=None, ge=0, allow_inf_nan=False)
    coupled: tuple[tuple[str, ...], ...] = ()  # groups of fingers sharing an actuator
    fingers: tuple[Finger, ...] = Field(alias="finger", min_length=1)

    @field_validator("name")
    @classmethod
    def _name_is_identifier(cls, value: str) -> str:
        if not _NAME.match(value):
            raise ValueError(f"hand name {value!r} must be letters, digits, '_', '-' or '.'")
        return value

    @model_validator(mode="after")
    def _check_rules(self) -> HandProfile:
        problems = profile_problems(self)
        if problems:
            raise RuleViolations(problems)
        return self

    def finger(self, name: str) -> Finger:
        for finger in self.fingers:
            if finger.name == name:
                return finger
        raise KeyError(name)

    def finger_groups(self) -> list[tuple[str, ...]]:
        """The groups of fingers that move independently of each other, in profile order.

        A coupled group is one group; every finger not in a coupled group is a group alone.
        """
        groups: list[tuple[str, ...]] = []
        for finger in self.fingers:
            group = self.group_of(finger.name)
            if group not in groups:
                groups.append(group)
        return groups

    def group_of(self, name: str) -> tuple[str, ...]:
        for group in self.coupled:
            if name in group:
                return group
        return (name,)

    def are_coupled(self, a: str, b: str) -> bool:
        return a != b and self.group_of(a) == self.group_of(b)


def profile_problems(profile: HandProfile) -> list[tuple[KeyPath, str]]:
    """Every cross-field rule the profile breaks, with the key path each concerns."""
    problems: list[tuple[KeyPath, str]] = []
    seen_fingers: dict[str, int] = {}
    seen_joints: dict[str, str] = {}
    for index, finger in enumerate(profile.fingers):
        here: KeyPath = ("finger", index)
        if finger.name in seen_fingers:
            problems.append(
                (here + ("name",), f"finger {finger.name!r} is already finger[{seen_fingers[finger.name]}]")
            )
        seen_fingers.setdefault(finger.name, index)
        for joint in finger.joints:
            if joint in seen_joints:
                problems.append(
                    (here + ("joints",), f"joint {joint!r} is listed twice (also in finger {seen_joints[joint]!r})")
                )
            seen_joints.setdefault(joint, finger.name)
        problems.extend(_finger_problems(finger, here))
    names = {finger.name: finger for finger in profile.fingers}
    placed: set[str] = set()
    for index, group in enumerate(profile.coupled):
        here = ("coupled", index)
        if len(group) < 2:
            problems.append((here, f"a coupled group needs two or more fingers, got {list(group)}"))
        for name in group:
            if name not in names:
                problems.append((here, f"unknown finger {name!r} (fingers: {', '.join(names)})"))
            elif not names[name].moves:
                problems.append((here, f"finger {name!r} is fixed (0 DOF) and cannot be coupled"))
            if name in placed:
                problems.append((here, f"finger {name!r} is in more than one coupled group"))
            placed.add(name)
    return problems


def _finger_problems(finger: Finger, here: KeyPath) -> list[tuple[KeyPath, str]]:
    problems: list[tuple[KeyPath, str]] = []
    joints = set(finger.joints)
    coupled: set[str] = set()
    for index, group in enumerate(finger.couplings):
        if len(group) < 2:
            problems.append((here + ("couplings", index), f"a coupling needs two or more joints, got {list(group)}"))
        for joint in group:
            if joint not in joints:
                problems.append((here + ("couplings", index), f"joint {joint!r} is not one of the finger's joints"))
            if joint in coupled:
                problems.append((here + ("couplings", index), f"joint {joint!r} is in more than one coupling"))
            coupled.add(joint)
    free = len(finger.joints) - sum(max(len(group) - 1, 0) for group in finger.couplings)
    if finger.dof > free:
        problems.append(
            (here + ("dof",), f"{finger.dof} DOF but the finger's {len(finger.joints)} joints and couplings allow at most {free}")
        )
    if (finger.motion == "fixed") != (finger.dof == 0):
        text = "a fixed finger has 0 DOF" if finger.motion == "fixed" else 'a finger with 0 DOF has motion = "fixed"'
        problems.append((here + ("motion",), f"{text} (dof = {finger.dof}, motion = {finger.motion!r})"))
    if finger.motion == "line" and finger.axis is None:
        problems.append((here + ("motion",), 'motion = "line" needs axis = "x", "y" or "z"'))
    if finger.motion != "line" and finger.axis is not None:
        problems.append((here + ("axis",), f'axis is only for motion = "line" (motion is {finger.motion!r})'))
    return problems
