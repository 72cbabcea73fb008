"""`pull`: force along the face's outward normal; the tangential axes hold position.
Done after `settle`."""
from __future__ import annotations

from .. import units as U
from .base import LowerContext, Lowering, quantity, register_lowering
from .press import SETTLE, push


def lower(ctx: LowerContext) -> None:
    push(ctx, outward=True)


LOWERING = register_lowering(Lowering(
    "pull",
    "force along the face's outward normal; tangential axes hold position",
    (quantity("force", U.FORCE, 1.0, "pulling force"), SETTLE),
    {"done": "bool"},
    lower,
))
