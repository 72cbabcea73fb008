"""`primdsl.passes.order` (iterative walks) and `primdsl.passes.choice` (which `or`
alternative the analysis and the lowering use)."""
from __future__ import annotations

from primdsl.passes.choice import choose_alternative
from primdsl.passes.order import components, is_cycle

from passes_helpers import scoped


def test_components_come_dependencies_first_and_cycles_are_found() -> None:
    succ = {"a": ["b"], "b": ["c"], "c": ["b"], "d": []}.__getitem__
    comps = components(["a", "d"], succ)
    assert comps.index(["b", "c"]) < comps.index(["a"])
    assert [is_cycle(c, succ) for c in comps if c != ["d"]] == [True, False]


def test_a_chain_deeper_than_the_stack_is_walked() -> None:
    n = 20_000
    comps = components(["0"], lambda k: [str(int(k) + 1)] if int(k) < n else [])
    assert len(comps) == n + 1 and comps[0] == [str(n)]


def test_the_explicit_finger_action_form_is_chosen_unless_use_says_otherwise() -> None:
    both = "Grasp12(f1, env)/Search3(f2) or Press1(f1), Support2(env)/Search3(f2)"
    scope, _ = scoped(f"state c {{\n    {both}\n}}\nstate d {{\n    {both}\n    use 1\n}}\n")
    assert choose_alternative(scope.states["c"])[0] == 1
    assert choose_alternative(scope.states["d"]) == (0, "the file says 'use 1'")
