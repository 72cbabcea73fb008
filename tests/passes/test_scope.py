"""`primdsl.passes.scope`: the symbol tables, and the duplicates they find (D001)."""
from __future__ import annotations

from passes_helpers import codes, scoped


def test_every_name_is_in_its_table() -> None:
    scope, sink = scoped("param k = 2 N\nfailure lost\nstate a {\n    Press1(f1)\n    sense x0 = position(f1).z\n}\n")
    assert sink.items == []
    assert list(scope.fingers) == ["f1", "f2"] and list(scope.faces) == ["1", "2", "3"]
    assert list(scope.params) == ["k"] and list(scope.failures) == ["lost"] and list(scope.states) == ["a"]
    assert "x0" in scope.sensed and "Press" in scope.primitives  # a built-in primitive


def test_a_name_declared_twice_is_d001_at_the_second() -> None:
    scope, sink = scoped("finger f1\nparam k = 1 N\nparam k = 2 N\n")
    assert codes(sink) == [("D001", 7), ("D001", 9)]
    assert scope.params["k"].span.line == 8  # the first declaration stays
