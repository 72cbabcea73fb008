"""The lowerings: how a primitive action becomes claims on finger axes, one module each.

`LOWERINGS` is the one table, name -> `Lowering` (its doc, its parameters with units
and SI defaults, its results, its function). A primitive names its lowering
(``lowers = press``); the passes check parameters against the table and the lowering
calls the function with a `LowerContext` (see `base`). The function claims axes
(`ctx.claim`), says when the action is done (`ctx.done`), and may add run-time
activities (`ctx.activities`, run by `primdsl.runtime.activities`).

A package adds one with `register_lowering(Lowering(...))`, or by naming a `Lowering`
(or a module that registers one) in the entry-point group ``primdsl.lowerings``, read
the first time a name is not found. docs/architecture.md has an example.
"""
from __future__ import annotations

from .base import (
    AXES, AXIS_INDEX, BOOL, DIRECTION, INT, LOWERINGS, NAME, VECTOR, Claim, GraspInfo, LowerContext, Lowered, Lowering,
    ParamSpec, axis_of, direction_axis, hold_program, quantity, register_lowering, scaled,
)
# the built-in lowerings, in the order `LOWERINGS` lists them
from . import hold as _hold, press, pull, grasp, search, insert, roll, translate, none  # noqa: E401,F401  isort:skip

__all__ = [
    "LOWERINGS", "Lowering", "LowerContext", "ParamSpec", "register_lowering", "quantity", "Claim", "Lowered", "GraspInfo",
    "AXES", "AXIS_INDEX", "BOOL", "DIRECTION", "INT", "NAME", "VECTOR", "axis_of", "direction_axis", "hold_program", "scaled",
]
