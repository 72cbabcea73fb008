"""Lowering: checked tasks -> hybrid position/force programs (state machines with guards).

The names below load on first use, so the passes can read the table of lowerings
(`primdsl.lower.lowerings`) without loading the lowering of whole tasks.
"""
from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

_WHERE = {
    "lower_task": "build", "FingerCaps": "checks", "check_program": "checks", "Program": "program", "PState": "program",
    "from_json": "program", "json_schema": "program", "to_json": "program", "listing": "render", "tables": "render",
}
__all__ = ["lower_task", "FingerCaps", "check_program", "Program", "PState", "from_json", "json_schema", "to_json", "listing", "tables"]

if TYPE_CHECKING:  # pragma: no cover
    from .build import lower_task
    from .checks import FingerCaps, check_program
    from .program import Program, PState, from_json, json_schema, to_json
    from .render import listing, tables


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'primdsl.lower' has no attribute {name!r}")
    value = getattr(import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value
