"""The fixed names of the language, defined once: the task-frame axes, the environment as
an actor, and the hand (the palm carried by an arm) as a pseudo-finger."""
from __future__ import annotations

from typing import Literal

Axis = Literal["x", "y", "z"]
#: the task-frame axes, in order
AXES: tuple[Axis, Axis, Axis] = ("x", "y", "z")
#: axis name -> index into a 3-vector
AXIS_INDEX: dict[str, int] = {"x": 0, "y": 1, "z": 2}
#: the environment as an actor (`Support2(env)`): a fixed surface, never moved
ENV = "env"
#: the palm / arm as a pseudo-finger (`move hand ...`)
HAND = "hand"
