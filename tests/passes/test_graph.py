"""`primdsl.passes.graph`: reachability (G001), ways out (G002), bounded loops (G003)."""
from __future__ import annotations

from primdsl.passes import graph

from passes_helpers import codes, scoped

A = "state a {\n    Press1(f1)\n}\n"
B = "state b {\n    Press2(f2)\n}\n"


def run(body: str):
    scope, sink = scoped(body)
    graph.run(scope, sink)
    return sink


def test_a_chain_to_the_goal_is_clean() -> None:
    assert run(A + B + "transition a -> b\n").items == []


def test_a_state_no_transition_reaches_is_a_g001_warning() -> None:
    sink = run(A + "state c {\n    Press3(f1)\n}\n" + B + "transition a -> b\ntransition c -> b\n")
    assert codes(sink) == [("G001", 10)] and not sink.items[0].is_error


def test_a_state_but_the_goal_without_a_way_out_is_g002() -> None:
    sink = run(A + B + "state c {\n    Press3(f1)\n}\ntransition a -> c\n")  # c, the last, is the goal
    assert ("G002", 10) in codes(sink)


def test_a_loop_needs_a_bound() -> None:
    loop = A + B + "transition a -> b\ntransition b -> a\n"
    assert "G003" in [d.code for d in run(loop).items]
    assert "G003" not in [d.code for d in run(loop.replace("b -> a", "b -> a at most 3")).items]
