"""A grasp of other than two fingers lowers without its acquisition, and every entry of
the program names a state that exists (a three-finger grasp once entered `grip.close`)."""
from __future__ import annotations

import pytest

from primdsl import api
from primdsl.runtime import ScriptedBackend, default_story, run_program

HEAD = '''task t
finger a
finger b
finger c
face 1 normal (1, 0, 0)
face 2 normal (-1, 0, 0)
'''


@pytest.mark.parametrize("action", ["Grasp112(a, b, c)", "Grasp121(a, b, c)"])
@pytest.mark.parametrize("initial", [True, False])
def test_a_three_finger_grasp_has_no_acquisition_and_runs(action, initial):
    before = "" if initial else 'state start {\n    Press1(a)\n}\ntransition start -> grip {\n}\n'
    text = HEAD + before + f"state grip {{\n    {action}\n}}\n"
    doc = api.loads(text)
    assert doc.ok, doc.render()
    program, diags = api.lower_document(doc)
    assert program is not None, api.render(diags, doc.sources)
    names = {s.name for s in program.states} | {f.name for f in program.failures}
    assert program.initial in names
    assert not any(s.role == "acquire" for s in program.states)
    w011 = [d for d in [*doc.diagnostics, *diags] if d.code == "W011"]
    assert len(w011) == 1 and w011[0].span.line == text.count("\n") - 1  # on the action's line
    result = run_program(program, ScriptedBackend(program.fingers, default_story(program)), max_time=10.0)
    assert result.success, result
    assert "grip" in [t.target for t in result.transitions] or program.initial == "grip"


def test_a_two_finger_grasp_keeps_its_acquisition():
    doc = api.loads(HEAD + "state grip {\n    Grasp12(b, c)\n}\n")
    program, diags = api.lower_document(doc)
    assert program is not None and program.initial == "grip.close"
    assert not [d for d in [*doc.diagnostics, *diags] if d.code == "W011"]
