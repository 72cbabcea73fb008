"""Golden diagnostics: every bad input in tests/golden/diagnostics gives exactly its .txt.

Each case is what `primdsl check` prints for it (carets included); review a changed
golden file like code.
"""
from __future__ import annotations

import pytest

from conftest import GOLDEN, ROOT, golden
from primdsl import api

CASES = sorted((GOLDEN / "diagnostics").glob("*.prim"))


def test_there_are_at_least_twenty_cases():
    assert len(CASES) >= 20


@pytest.mark.parametrize("case", CASES, ids=lambda p: p.stem)
def test_golden_diagnostics(case, in_root):
    rel = case.relative_to(ROOT).as_posix()
    doc = api.load(rel)
    text = doc.render() + "\n"
    assert doc.diagnostics, f"{case.name} is meant to be bad but gives no diagnostic"
    assert all(d.span is not None or d.code.startswith("F") for d in doc.diagnostics), "every diagnostic has a location"
    golden(case.with_suffix(".txt"), text)


def test_a_very_long_source_line_is_cut_around_the_caret():
    from primdsl import api

    terms = " + ".join(["1 N"] * 200)
    text = f'task t\nfinger f1\nface 1 "top" normal (0, 0, 1)\nparam p = {terms} + 2 nope + {terms}\n'
    doc = api.loads(text, "long.prim")
    out = doc.render()
    line, caret = [ln for ln in out.splitlines() if ln.startswith((" 4 |", "   |"))][:2]
    assert line.startswith(" 4 | ...") and line.endswith("...") and len(line) < 140
    shown = line[len(" 4 | "):]
    col = caret.index("^") - len("   | ")
    assert shown[col:].startswith("nope")  # the caret is under the bad unit
