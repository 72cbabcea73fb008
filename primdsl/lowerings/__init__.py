"""The lowerings: how a primitive action becomes claims on finger axes, one module each.

`LOWERINGS` is the one table, name -> `Lowering` (its doc, its parameters with units and
SI defaults, its results, its function). A primitive names its lowering (``lowers =
press``); the passes check a task's parameters against the table, and `primdsl.lower`
calls the function with a `LowerContext` (see `base`), which claims axes (`ctx.claim`),
says when the action is done (`ctx.done`) and may add run-time activities
(`ctx.activities`, run by `primdsl.runtime.activities`). A lowering module imports
nothing of `primdsl.lower` (the context hands over the program's nodes), so the table
sits beside the primitive library, below the passes.

A package adds one with `register_lowering(Lowering(...))`, or by naming a `Lowering` in
the entry-point group ``primdsl.lowerings`` (loaded when its name is first looked up).
docs/architecture.md has an example.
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
