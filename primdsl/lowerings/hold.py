"""`hold`: hold position on every axis (Support)."""
from __future__ import annotations

from .base import LowerContext, Lowering, register_lowering


def lower(ctx: LowerContext) -> None:
    for _, f in ctx.fingers:
        ctx.hold_rest(f, set())


LOWERING = register_lowering(Lowering("hold", "hold position on every axis (Support)", lower=lower))
