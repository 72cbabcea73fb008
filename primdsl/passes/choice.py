"""Which alternative description of an action state the analysis and the lowering use.

An action state may be described several ways (`or`): the paper writes AS. B as
`Grasp12(f1, env)` or, "explicitly by finger actions", `Press1(f1), Support2(env)`.
The rule, in order:
1. `use N` in the state picks alternative N;
2. otherwise the alternative with the fewest primitive actions in which the environment
   acts together with a finger (the explicit finger-action form);
3. otherwise the first.
"""
from __future__ import annotations

from .. import ir

from ..names import ENV


def mixed_actions(alt: ir.Alternative) -> list[ir.PrimitiveAction]:
    """Primitive actions whose actors are the environment and a finger together."""
    return [a for a in alt.actions if ENV in a.actors and any(x != ENV for x in a.actors)]


def choose_alternative(state: ir.State) -> tuple[int, str]:
    """(0-based index of the alternative used, why) for a state with an isolation form."""
    iso = state.isolation
    if iso is None or len(iso.alternatives) == 1:
        return 0, "the state has one description"
    if state.use is not None and 1 <= state.use <= len(iso.alternatives):
        return state.use - 1, f"the file says 'use {state.use}'"
    scores = [len(mixed_actions(a)) for a in iso.alternatives]
    best = min(range(len(scores)), key=lambda i: (scores[i], i))
    if scores[best] == scores[0] and best == 0 and len(set(scores)) == 1:
        return 0, "the alternatives describe the fingers alike; the first is used"
    others = [i for i in range(len(scores)) if scores[i] > scores[best]]
    mixed = ", ".join(str(a) for i in others for a in mixed_actions(iso.alternatives[i]))
    return best, (
        f"alternative {best + 1} describes the state by finger actions only"
        if scores[best] == 0 else f"alternative {best + 1} has the fewest actions shared by the environment and a finger"
    ) + (f" ({mixed} lets the environment act with a finger)" if mixed else "")
