"""`load` + `compile` lower a task once: the document keeps its program."""
from __future__ import annotations

import primdsl
from primdsl.lower import assemble as build

from conftest import TASKS


def test_load_and_compile_lower_once(monkeypatch) -> None:
    calls = []
    real = build.lower_task

    def counting(*a, **kw):
        calls.append(1)
        return real(*a, **kw)

    monkeypatch.setattr("primdsl.lower.lower_task", counting)
    doc = primdsl.load(TASKS / "towel_picking.prim")
    assert doc.ok and len(calls) == 1
    program, diags = primdsl.compile(doc)
    assert program is doc.program and not [d for d in diags if d.is_error]
    program_on_hand, diags = primdsl.compile(doc, hand="fig6_minimal")
    assert program_on_hand is doc.program and not [d for d in diags if d.is_error]
    assert len(calls) == 1


def test_the_loader_alone_does_not_lower(monkeypatch) -> None:
    from primdsl.loader import load_file

    monkeypatch.setattr("primdsl.lower.lower_task", lambda *a, **kw: (_ for _ in ()).throw(AssertionError("lowered")))
    doc = load_file(TASKS / "childproof_cap.prim")
    assert doc.ok and doc.program is None and not doc.lowered


def test_the_lowerings_diagnostics_are_the_documents() -> None:
    # M001 is found by the lowering, not by a check pass: `load` reports it, as `check` does
    from conftest import GOLDEN

    path = GOLDEN / "diagnostics" / "33_grasp_conflict.prim"
    assert primdsl.loader.load_file(path).ok
    doc = primdsl.load(path)
    assert not doc.ok and [d.code for d in doc.errors] == ["M001"] and doc.program is None
