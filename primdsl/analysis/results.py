"""Result types of the hand analysis that go into JSON: requirements and feasibility.

These are pydantic models so that reports serialise to the stable JSON of
`primdsl report --format json`; the functions that compute them live beside this module
(`derivation.py`, `matching.py`). Table I and the constraint states are light
records (`table.py`), since they are built on every report.

Stable JSON (extra keys may be added, these stay):
``FingerRequirement`` -> ``{"fixed", "dof", "plane", "force_sensor", "reasons"}`` and
``Feasibility`` -> ``{"hand", "feasible", "mapping", "unmet"}``.
"""
from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict

Plane = Literal["xy", "xz", "yz"]
MotionNeed = Literal["none", "line", "plane", "space"]

#: what a `Reason` is a reason for
Requirement = Literal["alternative", "independent", "fixed", "moving", "dof", "force_sensor", "fixed_set", "force", "arm"]


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class Reason(_Model):
    """Why a requirement holds: the action state and primitive action that made it necessary.

    `text` explains it without naming the state (so reports can say "Press1(f1) in B, C, D:
    ..."); `state` and `primitive` say where.
    """

    state: str | None  # action state name, None for a task-wide reason
    primitive: str | None  # primitive action as written, e.g. "Search3(f2)"
    text: str  # one sentence for people
    requirement: Requirement | None = None


class FingerRequirement(_Model):
    fixed: bool  # the finger may be fixed to the palm (0 DOF)
    dof: int  # DOF the finger needs (0 when fixed)
    plane: Plane | None  # the plane its motion must span, None when not planar / not needed
    force_sensor: bool
    reasons: list[Reason]
    motion: MotionNeed = "none"  # the most demanding motion its primitives need (none when fixed)
    # the task axes the finger itself must move along (from the program; None: derived from
    # Table I alone, for states checked without a program)
    axes: tuple[str, ...] | None = None
    max_force: float | None = None  # N, the largest constant force the program commands on it
    # every task axis the program drives the finger along, by the finger or by the arm (a
    # fixed finger's motions ride on the arm); None without a program
    driven: tuple[str, ...] | None = None
    # of a fixed finger: the axes the arm must carry it along when the hand holds it rigid
    # (`driven` less a grasp acquisition's closing, which is then one-sided); None without a program
    carried: tuple[str, ...] | None = None


class HandRequirements(_Model):
    independent_fingers: int
    fingers: dict[str, FingerRequirement]
    # pairs of task fingers that must move independently of each other (they sit in
    # different isolation groups of some action state)
    independent_pairs: list[tuple[str, str]]
    reasons: list[Reason]
    arm: bool = False  # the program moves the hand itself (`move hand`): the hand needs an arm


class Feasibility(_Model):
    """Whether a hand can realise the requirements.

    `mapping` (task finger -> hand finger) is set exactly when `feasible`; otherwise
    `near_miss` is the assignment that comes closest (None only when the task has more
    fingers than the hand) and `unmet` / `suggestions` refer to it. `fixed` lists the task
    fingers taken as fixed to the palm for this hand (see `feasibility_all`).
    """

    hand: str  # profile name
    feasible: bool
    mapping: dict[str, str] | None  # task finger -> hand finger, when feasible
    unmet: list[str]  # unmet requirements, in words
    suggestions: list[str]  # what would make it feasible
    near_miss: dict[str, str] | None = None  # the closest assignment, when not feasible
    fixed: list[str] = []  # task fingers fixed to the palm in this answer
    notes: list[str] = []  # e.g. that another set of fixed fingers was used for this hand
