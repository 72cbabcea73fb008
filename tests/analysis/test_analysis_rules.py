"""Each rule of the analysis alone, on small tasks (Table I, constraint states, rules 1-5)."""
from __future__ import annotations

import pytest

from analysis_helpers import small, task_text
from primdsl import api
from primdsl.analysis import (constraint_states, derive, feasibility_all, fixed_sets, requirements, table_one)
from primdsl.diagnostics import CheckError
from primdsl.hands import Finger, HandProfile


def finger(name: str, dof: int = 2, motion: str = "3d", sensing: str = "ft6", **extra) -> Finger:
    return Finger(name=name, joints=tuple(f"{name}_j{i}" for i in range(dof)), dof=dof, motion=motion,
                  sensing=sensing, source="test", **extra)


def hand(*fingers: Finger, coupled=()) -> HandProfile:
    return HandProfile(name="h", title="test", kind="multi_fingered", source="test", finger=list(fingers),
                       coupled=[list(c) for c in coupled])


# ------------------------------------------------------------------ Table I


def test_a_primitive_with_several_fingers_is_listed_under_each() -> None:
    doc = small("Grasp12(f1, f2), Press3(f1, f2)", fingers=("f1", "f2"))
    assert table_one(doc).as_dict() == {"A": {"f1": ["Grasp12", "Press3"], "f2": ["Grasp12", "Press3"]}}


def test_a_state_without_an_isolation_form_has_an_empty_row() -> None:
    text = task_text("Grasp12(f1, f2)", "Support2(env)").replace(
        "state B {\n    Support2(env)\n}", "state B {\n    hold f1 until elapsed >= 1 s\n}")
    doc = api.loads(text)
    assert doc.ok, doc.render()
    row = table_one(doc).row("B")
    assert row.alternative is None and row.cells == {"f1": (), "f2": ()} and row.constraint is None
    assert constraint_states(doc) == {"A": "C", "B": None}


def test_use_picks_the_alternative() -> None:
    doc = small("Grasp12(f1, env) or Press1(f1), Support2(env)\n    use 1")
    row = table_one(doc).row("A")
    assert row.alternative == 0 and row.why == "the file says 'use 1'"
    assert row.cells["f1"] == ("Grasp12",)


def test_without_use_the_finger_action_form_is_used() -> None:
    row = table_one(small("Grasp12(f1, env) or Press1(f1), Support2(env)")).row("A")
    assert row.alternative == 1 and row.cells["f1"] == ("Press1",)


def test_states_given_on_the_command_line() -> None:
    doc = api.check_states(["C: Press1(f1), Support2(env)/Search3(f2)"])
    assert table_one(doc).as_dict() == {"C": {"f1": ["Press1"], "f2": ["Search3"]}}
    assert requirements(doc).independent_fingers == 2


def test_a_document_with_errors_is_refused() -> None:
    doc = api.loads(task_text("Serch3(f2)"))
    assert not doc.ok
    with pytest.raises(CheckError):
        table_one(doc)


# ------------------------------------------------------------------ constraint states (Sec. III.A)


@pytest.mark.parametrize(("form", "state"), [
    ("Support2(env)", "A"),
    ("Grasp2(env)", "A"),
    ("Press1(f1), Support2(env)", "B"),
    ("Grasp12(f1, f2)/Support2(env)", "B"),
    ("Grasp12(f1, f2)", "C"),
    ("Press1(f1)/Search3(f2)", "C"),
])
def test_constraint_state(form: str, state: str) -> None:
    assert constraint_states(small(form)) == {"A": state}


# ------------------------------------------------------------------ 1. independent fingers


def test_independent_fingers_is_the_most_groups_with_fingers() -> None:
    doc = small("Press1(f1), Support2(env)/Search3(f2)/Support3(f3)", "Grasp123(f1, f2, f3)",
                fingers=("f1", "f2", "f3"))
    req = requirements(doc)
    assert req.independent_fingers == 3
    assert req.independent_pairs == [("f1", "f2"), ("f1", "f3"), ("f2", "f3")]


def test_groups_of_the_environment_alone_do_not_count() -> None:
    req = requirements(small("Grasp12(f1, f2)/Support2(env)"))
    assert req.independent_fingers == 1 and req.independent_pairs == []


# ------------------------------------------------------------------ 2. force sensing


def test_force_sensing_follows_the_program() -> None:
    req = requirements(small("Press1(f1), Support2(env)/Search3(f2)", "Grasp12(f1, f2)"))
    assert req.fingers["f1"].force_sensor and req.fingers["f2"].force_sensor
    # a grasp lowers to force control on the closing finger, and its acquisition reads both contacts
    req = requirements(small("Grasp12(f1, f2)", "Support3(f1)/Support2(f2)"))
    assert req.fingers["f1"].force_sensor and req.fingers["f2"].force_sensor
    f2 = {(r.state, r.primitive, r.text) for r in req.fingers["f2"].reasons if r.requirement == "force_sensor"}
    assert ("A", "Grasp12(f1, f2)", "z is force-controlled") in f2
    req = requirements(small("Support3(f1)/Support2(f2)"))
    assert not req.fingers["f1"].force_sensor and not req.fingers["f2"].force_sensor


def test_a_declared_primitive_that_needs_force() -> None:
    extra = 'primitive Tap "tap" {\n    force = true\n    dof = 1\n    motion = line\n    lowers = press\n}\n'
    req = requirements(small("Tap1(f1)/Support2(f2)", extra=extra))
    assert req.fingers["f1"].force_sensor
    assert [(r.primitive, r.text) for r in req.fingers["f1"].reasons if r.requirement == "force_sensor"] == [
        ("Tap1(f1)", "z is force-controlled"), (None, "a condition of the state reads the force of f1")]
    assert req.fingers["f1"].max_force == 1.0


# ------------------------------------------------------------------ 3. fixed fingers


def test_press_where_the_environment_holds_the_target_is_arm_motion() -> None:
    req = requirements(small("Press1(f1), Support2(env)/Search3(f2)"))
    assert req.fingers["f1"].fixed and req.fingers["f1"].dof == 0
    assert not req.fingers["f2"].fixed


def test_press_where_only_fingers_hold_the_target_needs_the_finger() -> None:
    req = requirements(small("Grasp12(f1, f2), Press3(f1, f2)"))
    assert not req.fingers["f1"].fixed and not req.fingers["f2"].fixed
    why = next(r for r in req.fingers["f1"].reasons if r.requirement == "moving")
    assert "moving the arm moves the target with the hand" in why.text


def test_a_one_way_grasp_fixes_one_side_the_earliest_on_a_tie() -> None:
    req = requirements(small("Grasp12(f1, f2)"))
    assert req.fingers["f1"].fixed and not req.fingers["f2"].fixed
    # the program closes f2 along the grasp line (the faces' normal) only
    assert (req.fingers["f2"].dof, req.fingers["f2"].axes, req.fingers["f2"].motion) == (1, ("z",), "line")


def test_the_named_fixed_side_is_the_only_one_that_can_be_fixed() -> None:
    req = requirements(small("Grasp12(f1, f2)\n    set Grasp12 {\n        fixed = f2\n    }"))
    assert not req.fingers["f1"].fixed and req.fingers["f2"].fixed
    assert any("the task names f2 the fixed side" in r.text for r in req.fingers["f1"].reasons)


def test_two_groups_cannot_both_rely_on_the_arm() -> None:
    doc = small("Press1(f1), Support2(env)/Press3(f2)")
    table = table_one(doc)
    assert fixed_sets(table) == [frozenset({"f1"}), frozenset({"f2"}), frozenset()]
    req = requirements(doc)
    assert req.fingers["f1"].fixed and not req.fingers["f2"].fixed
    why = next(r for r in req.fingers["f2"].reasons if r.requirement == "moving")
    assert why.state == "A" and "2 groups of the state" in why.text and "rely on the arm" in why.text


def test_the_largest_set_is_chosen() -> None:
    req = requirements(small("Grasp123(f1, f2, f3)", fingers=("f1", "f2", "f3")))
    assert [f for f, need in req.fingers.items() if need.fixed] == ["f1", "f2"]
    assert req.fingers["f3"].dof == 2


def test_a_finger_that_does_nothing_may_be_fixed() -> None:
    req = requirements(small("Search3(f2)", fingers=("f1", "f2")))
    assert req.fingers["f1"].fixed and not req.fingers["f1"].force_sensor
    assert req.fingers["f1"].reasons[0].text == "f1 takes part in no primitive action"


def test_search_and_insert_cannot_be_fixed() -> None:
    req = requirements(small("Search3(f1)", "Insert2(f2)\n    set Insert2 {\n        direction = +x\n    }"))
    assert not req.fingers["f1"].fixed and not req.fingers["f2"].fixed


# ------------------------------------------------------------------ 4. DOF and plane


def test_dof_is_the_most_any_primitive_needs() -> None:
    req = requirements(small("Press1(f1)/Search3(f2)", "Grasp12(f1, f2)"))
    f2 = req.fingers["f2"]
    assert (f2.dof, f2.plane, f2.motion) == (2, "xz", "plane")


def test_actions_at_once_add_up() -> None:
    req = requirements(small("Grasp12(f1, f2), Lift3(f1, f2)",
                             extra='primitive Lift "lift" {\n    dof = 1\n    motion = line\n    arm = true\n'
                                   '    lowers = translate\n}\n'))
    for need in req.fingers.values():
        assert (need.fixed, need.dof, need.motion, need.axes) == (False, 2, "plane", ("x", "z"))
    assert "f1 needs 2 DOF in the x-z plane, the axes the program drives it along" in [
        r.text for r in req.fingers["f1"].reasons]


def test_without_a_task_plane_the_plane_is_that_of_the_driven_axes() -> None:
    req = requirements(small("Search3(f1)", fingers=("f1",), plane=None))
    assert (req.fingers["f1"].dof, req.fingers["f1"].plane, req.fingers["f1"].motion) == (2, "xz", "plane")
    req = requirements(small("Search3(f1)\n    set Search3 {\n        direction = +y\n    }", fingers=("f1",), plane=None))
    assert (req.fingers["f1"].dof, req.fingers["f1"].plane) == (2, "xy")  # face 3's normal x, the stroke y


def test_a_finger_that_cannot_be_fixed_needs_at_least_one_dof() -> None:
    extra = 'primitive Hook "hook" {\n    dof = 0\n    arm = false\n    lowers = translate\n}\n'
    req = requirements(small("Hook1(f1)", fingers=("f1",), extra=extra))
    need = req.fingers["f1"]
    assert (need.fixed, need.dof, need.axes) == (False, 1, ("z",))
    extra = 'primitive Tap "tap" {\n    force = true\n    dof = 1\n    motion = line\n    lowers = press\n}\n'
    need = requirements(small("Tap1(f1)/Support2(f2)", extra=extra)).fingers["f2"]
    assert (need.fixed, need.dof, need.axes) == (False, 1, ())
    assert any(r.text.startswith("f2 cannot be fixed, so it moves: at least 1 DOF") for r in need.reasons)


def test_derive_with_another_fixed_set() -> None:
    table = table_one(small("Grasp12(f1, f2)"))
    none_fixed = derive(table, frozenset())
    assert [n.dof for n in none_fixed.fingers.values()] == [1, 1]
    assert "another valid set" in next(r.text for r in none_fixed.reasons if r.requirement == "fixed_set")


# ------------------------------------------------------------------ feasibility of a task


def test_a_gripper_with_a_fixed_jaw_grasps_against_it() -> None:
    jaws = hand(finger("fixed", 0, "fixed"), finger("b", 1, "line", axis="z"))
    (answer,) = feasibility_all(small("Grasp12(f1, f2)"), [jaws])
    assert answer.feasible and answer.fixed == ["f1"] and answer.mapping == {"f1": "fixed", "f2": "b"}
    sideways = hand(finger("fixed", 0, "fixed"), finger("b", 1, "line", axis="x"))
    (answer,) = feasibility_all(small("Grasp12(f1, f2)"), [sideways])
    assert not answer.feasible
    assert answer.unmet == ["f2 needs 1 DOF along z; finger b of h moves only along x"]


def test_the_palm_serves_a_fixed_finger_without_sensing() -> None:
    doc = small("Grasp123(f1, f2, f3)\n    set Grasp {\n        fixed = f3\n    }", fingers=("f1", "f2", "f3"))
    two = hand(finger("a", 2, "xz"), finger("b", 2, "xz"))
    (answer,) = feasibility_all(doc, [two])
    assert answer.feasible and answer.mapping == {"f1": "a", "f2": "b", "f3": "palm"}


def test_the_palm_does_not_serve_a_finger_that_needs_a_sensor() -> None:
    doc = small("Press1(f1), Support2(env)/Search3(f2)")
    (answer,) = feasibility_all(doc, [hand(finger("a", 2, "xz"))])
    assert not answer.feasible
