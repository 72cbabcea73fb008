"""Laws of the front end, as hypothesis properties.

* parse(format(task)) == task for every task the language can write (spans excluded;
  transitions in the canonical order, after the state they leave);
* format is idempotent;
* the compiler never raises on any text: arbitrary text and mutations of the task files
  give diagnostics with locations, each in well under a second;
* every task that checks clean lowers without an exception.
"""
from __future__ import annotations

import time

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import strategies as S
from conftest import TASKS
from primdsl import api, ir
from primdsl.formatter import canonical_order, format_task
from primdsl.loader import load_text

def first_difference(a, b, path: str = "task") -> str | None:
    """Where two IRs first differ (spans ignored), for readable failures."""
    if type(a) is not type(b):
        return f"{path}: {a!r} != {b!r}"
    if isinstance(a, tuple):
        if len(a) != len(b):
            return f"{path}: {len(a)} items != {len(b)} items"
        return next((d for i, (x, y) in enumerate(zip(a, b)) if (d := first_difference(x, y, f"{path}[{i}]"))), None)
    if hasattr(a, "__dataclass_fields__"):
        return next((d for f in a.__dataclass_fields__ if f != "span" and (d := first_difference(getattr(a, f), getattr(b, f), f"{path}.{f}"))), None)
    return None if a == b else f"{path}: {a!r} != {b!r}"


FILES = {p.name: p.read_text(encoding="utf-8") for p in sorted(TASKS.glob("*.prim"))}
SLOW = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])


@SLOW
@given(S.tasks())
def test_format_then_parse_gives_the_same_ir(task):
    text = format_task(task)
    doc = load_text(text, "<generated>", check=False)
    assert doc.parsed, doc.render() + "\n---\n" + text
    expected = canonical_order(task)
    assert doc.task == expected, f"{first_difference(expected, doc.task)}\n---\n{text}"


@SLOW
@given(S.tasks())
def test_format_is_idempotent(task):
    once = format_task(task)
    doc = load_text(once, "<generated>", check=False)
    assert doc.parsed, doc.render() + "\n---\n" + once
    assert format_task(doc.task, doc.comments, doc.blank_lines) == once


@SLOW
@given(S.tasks())
def test_json_round_trip_is_exact(task):
    j = ir.to_json(task)
    back = ir.from_json(j)
    assert back == task and ir.to_json(back) == j


def _never_raises(text: str) -> None:
    t0 = time.perf_counter()
    doc = load_text(text, "<fuzz>")
    for d in doc.diagnostics:
        assert d.span is not None, d
    if doc.parsed and doc.task is not None:
        format_task(doc.task, doc.comments, doc.blank_lines)
    assert time.perf_counter() - t0 < 1.0


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=300))
def test_arbitrary_text_gives_diagnostics_not_exceptions(text):
    _never_raises(text)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(FILES)).flatmap(lambda name: S.mutations(FILES[name])))
def test_mutated_task_files_give_diagnostics_not_exceptions(text):
    _never_raises(text)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(FILES)).flatmap(lambda name: S.mutations(FILES[name])))
def test_every_task_that_checks_clean_lowers(text):
    doc = load_text(text, "<mutant>")
    if doc.ok:
        program, diags = api.lower_document(doc)
        assert program is not None or any(d.is_error for d in diags)
