"""The lowerings: how a primitive action becomes claims on finger axes, one module each.

`LOWERINGS` is the one table, name -> `Lowering` (its doc, its parameters with units and
SI defaults, its results, its function getting a `LowerContext`; see `base`). A primitive
names its lowering (``lowers = press``); the passes check a task's parameters against the
table and `primdsl.lower` calls the function. A package adds one with
`register_lowering(Lowering(...))` or through the entry-point group ``primdsl.lowerings``.
The interface, and an example: docs/architecture.md, "Adding a primitive and its lowering".
"""
from __future__ import annotations

from .base import (
    AXES, AXIS_INDEX, BOOL, DIRECTION, INT, LOWERINGS, NAME, VECTOR, GraspInfo, LowerContext, Lowering, ParamSpec,
    axis_of, direction_axis, find_lowering, quantity, register_lowering,
)
# the built-in lowerings, in the order `LOWERINGS` lists them
from . import hold, press, pull, grasp, search, insert, roll, translate, none  # noqa: E401,F401  isort:skip

__all__ = [
    "LOWERINGS", "Lowering", "LowerContext", "ParamSpec", "register_lowering", "find_lowering", "quantity", "GraspInfo",
    "AXES", "AXIS_INDEX", "BOOL", "DIRECTION", "INT", "NAME", "VECTOR", "axis_of", "direction_axis",
]
