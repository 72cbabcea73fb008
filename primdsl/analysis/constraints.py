"""Object constraint states (Nagata & Yamanobe, Sec. III.A) of the action states.

- State A: the target object is constrained by the environment only;
- State B: by the environment and the fingers;
- State C: by the fingers only.

Rule: in the alternative the analysis uses (`choose_alternative`), the environment
constrains the target when `env` is an actor of some primitive action, and the fingers do
when some finger is. Every primitive action acts on task faces, and task faces are faces of
the target ("any objects not the target object are considered to be the environment",
Sec. III.C), so an actor of a primitive action touches the target. A state without an
isolation form has no constraint state (None). `table.constraint_states(doc)` gives them
for a whole document.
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
