"""What the MuJoCo backend needs from a scene and from a hand description.

A *scene* (`Scene`) adds the world a task happens in to an `mujoco.MjSpec`, may run scene
logic between physics steps (or once a control period, for a scene whose
`per_step_hooks` is False), and judges the outcome from the physics alone (`verdict`);
it defines the *nominal task frame*, the one the controller believes in, from which the
true object is offset by the scene's randomisation. A *sim hand* (`SimHand`) is the hand a
profile and a task-finger mapping describe, reduced to what the simulation builds: a palm
carried by a Cartesian arm, and fingertips with the profile's DOF. The protocol in
lifecycle order: docs/scenes.md, "Python scenes and the entry point group".
"""
from __future__ import annotations

from dataclasses import field
from typing import TYPE_CHECKING, Literal, Protocol

from ..records import record

if TYPE_CHECKING:  # pragma: no cover
    import mujoco
    import numpy as np

Axis = Literal["x", "y", "z"]


@record(kw_only=False)
class SimFinger:
    """One fingertip of the simulated hand.

    `axes` are the task-frame axes the finger moves along on its own (relative to the
    palm); an empty tuple is a finger fixed to the palm, moved only by the arm.
    `home` is the fingertip's offset from the palm origin in the task frame, metres.
    """

    name: str  # task finger name (f1, F0, ...)
    hand_finger: str  # the profile's finger name it is mapped to
    axes: tuple[Axis, ...]
    home: tuple[float, float, float]
    force_sensing: bool = True
    tip: Literal["sphere", "capsule"] = "sphere"
    tip_size: tuple[float, ...] = (0.006,)  # sphere: (radius,); capsule: (radius, half-length)
    tip_axis: Axis = "x"  # capsule axis
    friction: float = 1.0
    max_force: float | None = None  # N
    travel: float = 0.15  # joint range either side of home, metres
    used: bool = True  # False: a finger of the hand the task does not use; parked


@record(kw_only=False)
class SimHand:
    name: str  # profile name
    fingers: tuple[SimFinger, ...]
    arm_axes: tuple[Axis, ...] = ("x", "y", "z")
    palm_home: tuple[float, float, float] = (0.0, 0.0, 0.0)  # task frame, metres


@record(frozen=False, kw_only=False)
class Verdict:
    """The outcome of a trial, judged from the physics (never from the controller)."""

    success: bool
    failure: str | None = None  # a failure class when not success
    measures: dict[str, float] = field(default_factory=dict)  # what was measured, SI
    detail: str = ""


class Scene(Protocol):
    name: str
    #: seconds of one physics step the scene is tuned for
    timestep: float

    def build(self, spec: "mujoco.MjSpec") -> None: ...

    def nominal_frame(self) -> "np.ndarray":
        """World position of the nominal task-frame origin (task axes = world axes)."""
        ...

    def palm_home(self) -> tuple[float, float, float]:
        """Where the palm waits at start, in the nominal task frame, metres."""
        ...

    #: finger name -> the name of its tip geom in the compiled model (the rig's
    #: ``tip_<finger>``, an articulated hand's own fingertip); set by the backend before
    #: it calls `bind`, for a scene that measures fingers
    finger_tip_geoms: dict[str, str]

    def bind(self, model: "mujoco.MjModel", data: "mujoco.MjData") -> None: ...

    def before_step(self, model: "mujoco.MjModel", data: "mujoco.MjData") -> None: ...

    def after_step(self, model: "mujoco.MjModel", data: "mujoco.MjData") -> None: ...

    def verdict(self, model: "mujoco.MjModel", data: "mujoco.MjData") -> Verdict: ...
