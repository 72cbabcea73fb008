"""`primdsl.passes.exprs.Typer`: names and units inside expressions."""
from __future__ import annotations

from primdsl.passes.exprs import Typer

from passes_helpers import scoped


def typed(body: str, name: str):
    scope, sink = scoped(body)
    typer = Typer(scope, sink)
    return typer.expr(scope.params[name].value), sink


def test_a_quantity_has_its_dimension() -> None:
    t, sink = typed("param v = 10 mm/s\nparam w = v * 2\n", "w")
    assert sink.items == [] and t == typed("param v = 10 mm/s\n", "v")[0]


def test_an_unknown_name_is_n005_with_a_suggestion() -> None:
    _, sink = typed("param speed_fast = 10 mm/s\nparam w = speed_fats * 2\n", "w")
    assert [d.code for d in sink.items] == ["N005"]
    assert "speed_fast" in (sink.items[0].help or "") + " ".join(n.message for n in sink.items[0].notes) + \
        sink.items[0].message


def test_adding_a_force_to_a_length_is_u001_once() -> None:
    _, sink = typed("param a = 1 N + 2 mm\n", "a")
    assert [d.code for d in sink.items] == ["U001"]
