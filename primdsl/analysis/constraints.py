"""Object constraint states (Nagata & Yamanobe, Sec. III.A) of the action states.

`constraint_of(alternative)` says whether the target is constrained by the environment
only (State A), by the environment and the fingers (B) or by the fingers only (C), from
which actors the alternative the analysis uses names; `table.constraint_states(doc)` gives
them for a whole document. The rule and why it holds: docs/analysis.md, "Object
constraint states".
"""
from __future__ import annotations

from typing import Literal

from .. import ir
from ..names import ENV

ConstraintState = Literal["A", "B", "C"]

WORDS: dict[str, str] = {
    "A": "constrained by the environment",
    "B": "constrained by the environment and the fingers",
    "C": "constrained by the fingers",
}


def constraint_of(alt: ir.Alternative) -> tuple[ConstraintState, str]:
    """The constraint state of one alternative, and why."""
    env = [a for a in alt.actions if ENV in a.actors]
    fingers = [a for a in alt.actions if any(x != ENV for x in a.actors)]
    if env and fingers:
        return "B", f"{_list(env)} by the environment and {_list(fingers)} by fingers"
    if fingers:
        return "C", f"only fingers act on the target ({_list(fingers)})"
    return "A", f"only the environment acts on the target ({_list(env)})"


def _list(actions: list[ir.PrimitiveAction]) -> str:
    return ", ".join(map(str, actions))
