"""The notation parses to the structure the paper means (Nagata & Yamanobe, Sec. III.D).

'or' binds loosest, then '/', then ','. Faces written together are separate faces
(Grasp12 acts on faces 1 and 2); the bracket form names faces above 9 or by name.
"""
from __future__ import annotations

import pytest

from primdsl import api, ir


def shape(expr: str):
    """[[ [ 'Grasp12(f1, env)', ... ] per group ] per alternative]"""
    doc = api.check_states([f"S: {expr}"])
    assert not doc.errors, doc.render()
    iso = doc.task.states[0].isolation
    return [[[str(a) for a in g.actions] for g in alt.groups] for alt in iso.alternatives]


PAPER = {
    "Grasp2(env) or Support2(env)": [[["Grasp2(env)"]], [["Support2(env)"]]],
    "Grasp12(f1, env)": [[["Grasp12(f1, env)"]]],
    "Press1(f1), Support2(env)": [[["Press1(f1)", "Support2(env)"]]],
    "Grasp12(f1, env)/Search3(f2) or Press1(f1), Support2(env)/Search3(f2)": [
        [["Grasp12(f1, env)"], ["Search3(f2)"]],
        [["Press1(f1)", "Support2(env)"], ["Search3(f2)"]],
    ],
    "Press1(f1), Support2(env)/Insert2(f2)": [[["Press1(f1)", "Support2(env)"], ["Insert2(f2)"]]],
    "Grasp12(f1, f2)/Support2(env)": [[["Grasp12(f1, f2)"], ["Support2(env)"]]],
    "Grasp12(f1, f2)": [[["Grasp12(f1, f2)"]]],
}


@pytest.mark.parametrize("expr", PAPER)
def test_section_iii_d_expressions(expr):
    assert shape(expr) == PAPER[expr]


def test_faces_written_together_are_separate_faces():
    doc = api.check_states(["E: Grasp12(f1, f2)"])
    a = doc.task.states[0].isolation.alternatives[0].actions[0]
    assert a.primitive == "Grasp" and a.faces == ("1", "2") and a.actors == ("f1", "f2")


def test_bracket_form_for_named_faces_and_faces_above_nine():
    doc = api.check_states(["X: Grasp[lid, 12](F0, F1)/Press[3](F2)"])
    acts = doc.task.states[0].isolation.alternatives[0].actions
    assert acts[0].faces == ("lid", "12") and acts[0].label == "Grasp[lid, 12]"
    assert acts[1].faces == ("3",) and acts[1].label == "Press3"


def test_alternatives_may_be_set_on_their_own_lines_as_in_the_paper():
    text = '''task t
finger f1
finger f2
face 1 "a" normal (0, 0, 1)
face 2 "b" normal (0, 0, -1)
face 3 "c" normal (-1, 0, 0)
state C {
    Grasp12(f1, env)/Search3(f2)
    or Press1(f1), Support2(env)/Search3(f2)
}
'''
    doc = api.loads(text)
    assert not doc.errors, doc.render()
    assert len(doc.task.states[0].isolation.alternatives) == 2


def test_comments_and_semicolons():
    doc = api.loads('task t # a task\nfinger f1; face 1 "top" normal (0, 0, 1)  # the top\nstate A { Press1(f1) }\n')
    assert not doc.errors, doc.render()
    assert [f.name for f in doc.task.fingers] == ["f1"] and doc.task.faces[0].id == "1"


def test_quantities_keep_their_units():
    doc = api.loads('task t\nparam k = (0.02, 0.2, 0.2) N/mm\nparam d = (0.05, 0.05, 0.05) N/(mm/s)\nparam f = -0.5 N\n')
    k, d, f = (p.value for p in doc.task.params)
    assert k.unit == "N/mm" and [x.value for x in k.items] == [0.02, 0.2, 0.2]
    assert d.unit == "N/(mm/s)"
    assert isinstance(f, ir.Number) and f.value == -0.5 and f.unit == "N"


def test_precedence_of_arithmetic():
    doc = api.loads("task t\nparam a = 1 mm + 2 mm * 3\n")
    v = doc.task.params[0].value
    assert v.op == "+" and v.right.op == "*"


def test_every_paper_expression_is_clean_under_check():
    for expr in PAPER:
        doc = api.check_states([f"S: {expr}"])
        assert doc.ok, doc.render()


def _chain(n: int) -> str:
    terms = " + ".join(["1 N"] * n)
    return f'''task deep
finger f1
face 1 "top" normal (0, 0, 1)
param p = {terms}
state A {{
    Press1(f1)
    when force(f1).z > {terms} -> B
}}
state B {{
    Pres1(f1)
}}
'''


def test_an_expression_nested_too_deeply_is_p012_and_the_rest_of_the_file_is_checked():
    """A chain of 3,000 additions used to end the check in a RecursionError; now each deep
    expression is one error at its start, and the file's other errors are still found."""
    doc = api.loads(_chain(3000), "deep.prim")
    found = sorted((d.code, d.span.line, d.span.col) for d in doc.diagnostics if d.is_error)
    assert found == [("N001", 10, 5), ("P012", 4, 11), ("P012", 7, 24)]


def test_an_expression_just_under_the_depth_limit_goes_through_every_pass():
    from primdsl.formatter import format_task
    from primdsl.syntax import MAX_DEPTH

    text = _chain(MAX_DEPTH - 8).replace("Pres1(f1)", "Press1(f1)")
    doc = api.loads(text, "deep.prim")
    assert not [d for d in doc.diagnostics if d.code == "P012"]
    program, diags = api.lower_document(doc)
    assert program is not None, api.render(diags)
    again = api.loads(format_task(doc.task), "deep.prim")
    assert again.task == doc.task or format_task(again.task) == format_task(doc.task)
