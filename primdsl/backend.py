"""The backend protocol: what a compiled program needs from a hand.

`Backend` is the set of methods a hand offers the interpreter
(`primdsl.runtime.interpreter`, its only caller); `AxisCommand` is the setpoint it sends
for one finger axis, `FingerInfo` a finger as the backend offers it, `BackendFault` what a
backend raises when it cannot go on, and `ramp` the one definition of a ramp's setpoint.
The conventions every backend keeps (units, frame, force sign, the palm as `HAND`,
`follows_ramps`, the optional hooks) are in docs/api.md, "Write a backend for a real hand".
"""
from __future__ import annotations

import math
from typing import Literal, Protocol, Sequence, runtime_checkable

from .records import record
from .names import AXES, HAND, Axis

Mode = Literal["p", "f", "i"]
Vec3 = tuple[float, float, float]


def ramp(start: float, rate: float, times: float, goal: float | None) -> float:
    """Where a ramp's setpoint is: ``start + rate * times`` (how far it has gone: velocity
    times period times periods), held at `goal` once it gets there; `rate` (not 0) has the
    sign of the velocity. The one definition (`AxisCommand.setpoint`, the interpreter,
    `MujocoBackend`); each caller groups the product as it has it at hand (``velocity *
    period``, ``k``, or ``velocity * k``, ``period``), so its results stay bit for bit."""
    x = start + rate * times
    if goal is not None and (x - goal) * rate >= 0:
        return goal
    return x


@record(frozen=False, kw_only=False, slots=True)
class AxisCommand:
    """The setpoint of one finger axis for the coming control periods (made anew for each
    command and never changed after; the interpreter makes one for every command it
    sends, so it is not frozen and has its own `__init__`: a fifth of the shared one's cost).

    mode ``"p"``: track `position` (with `velocity` as feed-forward).
    mode ``"f"``: apply `force` along the axis.
    mode ``"i"``: impedance, ``mass*a + damping*v + stiffness*(x - position) = force - f_contact``:
    the finger complies around `position` while pushing with the reference force `force`.

    In p and i mode, a backend that `follows_ramps` moves the setpoint itself: in the k-th
    control period after the one the command is sent in it is ``position + k * period *
    velocity``, until it reaches `goal` (if not None), where it stays with velocity 0;
    without a goal it moves until the next command on the axis. `velocity` is the
    setpoint's, so it is also the feed-forward while the setpoint moves. Such a backend
    also adds ``dither * sin(dither_phase + 2 pi * dither_frequency * k * period)`` to
    the setpoint in the k-th period (an insertion's up-and-down motion); the interpreter
    sends the others no dither, it adds the offset to `position` itself.
    """

    mode: Mode
    position: float = 0.0
    velocity: float = 0.0
    force: float = 0.0
    stiffness: float = 0.0
    damping: float = 0.0
    mass: float = 0.0
    goal: float | None = None
    dither: float = 0.0  # m, amplitude
    dither_frequency: float = 0.0  # Hz
    dither_phase: float = 0.0  # rad, in the period the command is sent in

    def __init__(self, mode: Mode, position: float = 0.0, velocity: float = 0.0, force: float = 0.0,
                 stiffness: float = 0.0, damping: float = 0.0, mass: float = 0.0, goal: float | None = None,
                 dither: float = 0.0, dither_frequency: float = 0.0, dither_phase: float = 0.0) -> None:
        self.mode, self.position, self.velocity, self.force = mode, position, velocity, force
        self.stiffness, self.damping, self.mass, self.goal = stiffness, damping, mass, goal
        self.dither, self.dither_frequency, self.dither_phase = dither, dither_frequency, dither_phase

    def at(self, position: float) -> "AxisCommand":
        """This command with `position` in place of its position: what a backend's
        `resend` means (see `resend_command`)."""
        return AxisCommand(self.mode, position, self.velocity, self.force, self.stiffness, self.damping, self.mass,
                           self.goal, self.dither, self.dither_frequency, self.dither_phase)

    def setpoint(self, k: int, period: float) -> float:
        """The p/i target in the k-th period after the command (0: the one it is sent in),
        for a backend that `follows_ramps`: what the class docstring says, as code."""
        x = self.position
        if self.velocity:
            x = ramp(x, self.velocity * period, k, self.goal)
        if self.dither:
            x += self.dither * math.sin(self.dither_phase + 2 * math.pi * self.dither_frequency * k * period)
        return x


@record(kw_only=False, slots=True)
class FingerInfo:
    """A finger as the backend offers it, under the task's name for it."""

    name: str
    axes: tuple[Axis, ...] = AXES
    force_sensing: bool = True
    max_force: float | None = None  # N, None when unknown
    tip_radius: float = 0.0  # m: position() is the tip's centre; contact is this far out
    #: task axes along which the tip's contact surface is straight (a pad); along the
    #: others it is round of `tip_radius`. A backend that says nothing: flat pads
    tip_flat: tuple[Axis, ...] = AXES


def resend_command(backend: "Backend", last: AxisCommand, finger: str, axis: Axis, position: float) -> None:
    """The one definition of the optional `resend(finger, axis, position)` of a backend that
    `follows_ramps`: the axis' last command again, sent now, with `position` in place of its
    position (`AxisCommand.at`). The interpreter calls it, where the backend has it, for a
    p or i axis without a dither whose velocity and goal are those of its last command: a
    ramp an activity holds back for a period (a paused push) goes on from where it stands.
    A backend may do it faster than a new command, with the same result."""
    backend.command(finger, axis, last.at(position))


class BackendFault(RuntimeError):
    """Raised by a backend when it cannot go on (numerical blow-up, lost connection).

    The interpreter ends the run as a failure of class ``kind`` instead of crashing.
    """

    def __init__(self, message: str, kind: str = "backend_fault") -> None:
        super().__init__(message)
        self.kind = kind


@runtime_checkable
class Backend(Protocol):
    """What the interpreter needs from a hand. See the module docstring for conventions."""

    #: seconds between two calls of `step`
    control_period: float

    def fingers(self) -> Sequence[FingerInfo]:
        """The task fingers this backend drives (HAND included when the palm can move)."""
        ...

    def start(self) -> None:
        """Bring the hand to its start posture; called once before the first step."""
        ...

    def command(self, finger: str, axis: Axis, cmd: AxisCommand) -> None:
        """Set the setpoint of one axis of one finger (or of HAND)."""
        ...

    def step(self) -> None:
        """Advance one control period."""
        ...

    def time(self) -> float:
        """Seconds since `start`."""
        ...

    def force(self, finger: str) -> Vec3:
        """Force the fingertip applies, task frame, N (see conventions)."""
        ...

    def position(self, finger: str) -> Vec3:
        """Fingertip position, task frame, m."""
        ...
