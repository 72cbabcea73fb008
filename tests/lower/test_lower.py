"""Lowering: primitive actions -> per-finger, per-axis hybrid programs, and the checks.

The child-proof cap lowers to exactly Michelman & Allen's Fig. 6; the towel task lowers
with the paper's impedance parameters on the Search stroke; conflicting claims and each
static check fail (and pass) as documented.
"""
from __future__ import annotations

import json

import pytest

from conftest import GOLDEN, TASKS, golden
from primdsl import api
from primdsl.lower import program as P

HEAD = '''task t
finger F0
finger F1
face 1 "left" normal (0, -1, 0)
face 2 "right" normal (0, 1, 0)
face 3 "top" normal (0, 0, 1)
'''


def lowered(text: str):
    doc = api.loads(text)
    assert not doc.errors, doc.render()
    program, diags = api.lower_document(doc)
    assert program is not None, api.render(diags, doc.sources)
    return program, diags


def modes(program, state: str) -> dict[str, str]:
    st = program.state(state)
    return {f: "".join(st.fingers[f][a].mode for a in "xyz") for f in program.fingers}


def test_the_cap_lowers_to_michelmans_fig_6():
    program, _ = api.lower_document(api.load(TASKS / "childproof_cap.prim"))
    fig6 = {
        "grasp": {"F0": "ppp", "F1": "pfp"},
        "lift": {"F0": "ppp", "F1": "pfp"},
        "press_turn": {"F0": "ppf", "F1": "pff"},
        "pull_turn": {"F0": "ppf", "F1": "pff"},
    }
    for state, want in fig6.items():
        assert modes(program, state) == want, state
    data = json.loads(api.program_json(program))
    states = {s["name"]: s for s in data["states"]}
    press, pull = states["press_turn"]["fingers"], states["pull_turn"]["fingers"]
    # signs: F1 grasps along -y; both press down (-f_z) and pull up (+f_z)
    assert press["F1"]["y"]["force"]["value"] < 0
    assert press["F0"]["z"]["force"]["value"] < 0 and press["F1"]["z"]["force"]["value"] < 0
    assert pull["F0"]["z"]["force"]["value"] > 0 and pull["F1"]["z"]["force"]["value"] > 0
    assert press["F0"]["x"]["mode"] == "p" and press["F0"]["x"]["relative"]
    # log-rolling: opposite directions along x (by r*theta for a pad; the roll's own tests)
    line = [press[f]["x"]["target"]["args"][0] for f in ("F0", "F1")]  # the pad's stroke, r*theta
    assert line[0]["op"] == "*" and line[1]["op"] == "neg" and line[1]["args"][0] == line[0]
    # F0's y (the fixed surface) is the roll's: p, relative (zero for a pad, the arc for a round tip)
    assert press["F0"]["y"]["mode"] == "p" and press["F0"]["y"]["relative"]


def test_the_towel_search_has_the_papers_impedance():
    program, _ = api.lower_document(api.load(TASKS / "towel_picking.prim"))
    c = program.state("C").fingers["f2"]
    assert [c[a].mode for a in "xyz"] == ["i", "i", "i"]
    assert c["x"].stiffness == pytest.approx(20.0) and c["y"].stiffness == pytest.approx(200.0)
    assert c["x"].damping == pytest.approx(50.0)
    assert c["x"].force.value == pytest.approx(0.5)  # reference force into face 3 (+x)
    assert c["z"].relative and c["z"].target.value > 0  # the stroke goes up
    assert [a.kind for a in program.state("C").activities] == ["search"]
    # finger 1 keeps pressing (Press1) in C
    assert program.state("C").fingers["f1"]["z"].mode == "f"


@pytest.mark.parametrize("task", ["childproof_cap", "towel_picking"])
def test_golden_tables(task):
    program, _ = api.lower_document(api.load(f"tasks/{task}.prim" if False else TASKS / f"{task}.prim"))
    text = api.program_tables(program).replace(str(TASKS) + "/", "tasks/")
    golden(GOLDEN / "tables" / f"{task}.txt", text + "\n")


def test_conflicting_claims_name_both_actions():
    doc = api.loads(HEAD + 'import "michelman"\nstate A {\n    Press3(F0), Lift3(F0)\n}\n')
    m001 = [d for d in doc.diagnostics if d.code == "M001"]
    assert m001 and "Press3(F0)" in m001[0].message and "Lift3(F0)" in m001[0].message


def test_a_spec_row_overrides_and_is_marked():
    program, _ = lowered(HEAD + "set Grasp {\n    acquire = false\n}\nstate A {\n    Grasp12(F0, F1)\n    spec {\n        F0: z f(-1 N)\n    }\n}\n")
    z = program.state("A").fingers["F0"]["z"]
    assert z.mode == "f" and z.override and z.force.value == -1.0
    assert "f(-1 N)*" in api.program_tables(program)


def test_fixed_surface_two_forces_is_an_error():
    doc = api.loads(HEAD + "set Grasp {\n    acquire = false\n}\nstate A {\n    Grasp12(F0, F1)\n    spec {\n        F0: y f(2 N)\n    }\n}\n")
    assert [d.code for d in doc.errors] == ["K001"]


def test_fixed_surface_no_force_is_a_warning():
    doc = api.loads(HEAD + "set Grasp {\n    acquire = false\n}\nstate A {\n    Grasp12(F0, F1)\n    spec {\n        F1: y p\n    }\n}\n")
    assert not doc.errors and [d.code for d in doc.warnings] == ["K002"]


def test_fixed_surface_clean():
    doc = api.loads(HEAD + "set Grasp {\n    acquire = false\n}\nstate A {\n    Grasp12(F0, F1)\n}\n")
    assert doc.ok and not doc.diagnostics, doc.render()


def test_coulomb_friction_check():
    base = HEAD + 'import "michelman"\nparam mu = 0.5\nset Grasp {\n    acquire = false\n    force = 2 N\n}\nstate A {\n    Grasp12(F0, F1), Pull3(F0, F1)\n    set Pull3 {\n        force = FORCE\n    }\n}\n'
    bad = api.loads(base.replace("FORCE", "1.5 N"))
    assert any(d.code == "K006" for d in bad.errors), bad.render()
    good = api.loads(base.replace("FORCE", "0.5 N"))
    assert not any(d.code == "K006" for d in good.diagnostics), good.render()


def test_guard_that_can_never_fire():
    base = HEAD + "set Press {\n    force = 1 N\n}\nstate A {\n    Press3(F0)\n    until force(F0, 3) > LIMIT\n}\n"
    assert any(d.code == "K007" for d in api.loads(base.replace("LIMIT", "5 N")).warnings)
    assert not any(d.code == "K007" for d in api.loads(base.replace("LIMIT", "0.5 N")).diagnostics)


def test_open_ended_move_without_timeout_warns():
    base = HEAD + "state A {\n    Press3(F0)\n    step go {\n        move F1 along +x speed 5 mm/s\n        until contact(F1)\nTIMEOUT    }\n}\n"
    assert any(d.code == "K008" for d in api.loads(base.replace("TIMEOUT", "")).warnings)
    assert not any(d.code == "K008" for d in api.loads(base.replace("TIMEOUT", "        timeout 3 s\n")).diagnostics)


def test_hand_checks_force_sensing_and_limits(tmp_path):
    doc = api.load(TASKS / "childproof_cap.prim")
    ok, diags = api.lower_document(doc, hand="utah_mit")
    assert ok is not None, api.render(diags)
    none, diags = api.lower_document(doc, hand="allegro_v4")
    assert none is None and any(d.code == "H002" for d in diags)


def test_every_axis_has_one_mode_and_every_state_a_timeout_or_a_derived_one():
    for name in ("towel_picking", "childproof_cap", "lighter", "cell_phone"):
        program, _ = api.lower_document(api.load(TASKS / f"{name}.prim"))
        for st in program.states:
            for f in program.fingers:
                assert set(st.fingers[f]) == {"x", "y", "z"}
                assert all(ax.mode in ("p", "f", "i") for ax in st.fingers[f].values())
            assert st.timeout is None or st.timeout > 0
            assert st.timeout_target in {x.name for x in program.failures} | program.names.keys()


def test_program_json_round_trip_and_schema():
    program, _ = api.lower_document(api.load(TASKS / "towel_picking.prim"))
    text = P.to_json(program)
    assert P.to_json(P.from_json(text)) == text
    schema = api.schema("program")
    assert "PState" in json.dumps(schema)


def test_steps_hold_what_earlier_steps_moved():
    program, _ = lowered(HEAD + '''set Grasp {
    acquire = false
}
state s1 {
    Grasp12(F0, F1)
}
transition s1 -> s2 {
    step release {
        move F1 by (0 mm, 4 mm, 0 mm)
    }
    step back {
        move F1 to (0 mm, _, _)
    }
}
state s2 {
    Grasp12(F0, F1)
}
''')
    back = program.state("s1->s2.back").fingers["F1"]
    assert back["y"].mode == "p" and back["y"].target is None  # holds where 'release' left it
    assert program.state("s1->s2.release").fingers["F1"]["y"].relative


SENSED = HEAD + '''state A "touch" {
    Support3(env)
    step down {
        touch F0 on 3 speed 10 mm/s until force(F0, 3) > 0.1 N
        sense z0 = position(F0).z
        timeout 5 s -> lost
    }
}

transition A -> B

state B "use what was sensed" {
    BODY
    timeout 5 s -> lost
}

failure lost
'''


@pytest.mark.parametrize("body, where", [
    ("Press3(F0)\n    spec {\n        F0: z i(stiffness = 1 N / z0, force = 0.5 N)\n    }", "1 N / z0"),
    ("Press3(F0)\n    set Press3 {\n        settle = z0 / (1 mm/s)\n    }", "z0 / (1 mm/s)"),
    ("Search3(F0)\n    set Search3 {\n        damping = (1, 1, 1) N*s / z0\n        direction = +x\n    }", "(1, 1, 1) N*s / z0"),
])
def test_values_the_compiler_needs_as_numbers_cannot_be_sensed(body, where):
    """M010, at the value: a setting or an impedance written in terms of a sensed value
    (no silent default, no crash)."""
    text = SENSED.replace("BODY", body)
    doc = api.loads(text)
    m010 = [d for d in doc.diagnostics if d.code == "M010"]
    assert len(m010) == 1, doc.render()
    line = text.split("\n")[m010[0].span.line - 1]
    assert line[m010[0].span.col - 1:].startswith(where)


def test_an_insert_setting_may_read_the_hands_tip_radius():
    """`lift_force = 1.5 N + 300 N/m * (radius(f2) - r2)`: no M010; the program keeps the
    expression for the interpreter (`Activity.settings`), the numbers stay `params`, and a
    retry's threshold and back-off read settings the same way."""
    text = (TASKS / "towel_picking.prim").read_text(encoding="utf-8")
    program, _ = lowered(text)
    (ins,) = [a for a in program.state("D").activities if a.kind == "insert"]
    assert set(ins.settings) == {"lift_force"} and "lift_force" not in ins.params
    assert ins.params["push_limit"] == pytest.approx(3.0) and ins.params["amplitude"] == pytest.approx(0.0015)
    sensed = text.replace("lift_force = 1.5 N + k_insert * (radius(f2) - r2)", "lift_force = 1.5 N + x0 * 1 N/m")
    doc = api.loads(sensed)
    assert [d.code for d in doc.diagnostics if d.severity == "error"] == ["M010"], doc.render()


def test_a_search_impedance_parameter_needs_three_items():
    """U005 where the parameter is used (found by the fuzzer: an IndexError before)."""
    text = SENSED.replace("failure lost\n", "failure lost\nparam m2 = (0.002, 0.002) g\n").replace(
        "BODY", "Search3(F0)\n    set Search3 {\n        mass = m2\n        direction = +x\n    }")
    doc = api.loads(text)
    u005 = [d for d in doc.diagnostics if d.code == "U005"]
    assert len(u005) == 1 and "'mass'" in u005[0].message, doc.render()
    assert text.split("\n")[u005[0].span.line - 1].strip() == "mass = m2"
