"""The towel task of Nagata & Yamanobe gives the paper's Table I, constraint states and Fig. 6."""
from __future__ import annotations

import pytest

from conftest import TASKS
from primdsl import api
from primdsl.analysis import (constraint_states, feasibility_all, hand_mapping, report, requirements, table_one)
from primdsl.hands import load_profiles


@pytest.fixture(scope="module")
def towel():
    doc = api.load(TASKS / "towel_picking.prim")
    assert doc.ok, doc.render()
    return doc


def test_table_one_is_the_papers(towel) -> None:
    assert table_one(towel).as_dict() == {
        "A": {"f1": [], "f2": []},
        "B": {"f1": ["Press1"], "f2": []},
        "C": {"f1": ["Press1"], "f2": ["Search3"]},
        "D": {"f1": ["Press1"], "f2": ["Insert2"]},
        "E": {"f1": ["Grasp12"], "f2": ["Grasp12"]},
        "F": {"f1": ["Grasp12"], "f2": ["Grasp12"]},
    }


def test_table_one_says_which_alternative_and_why(towel) -> None:
    rows = {r.state: r for r in table_one(towel).rows}
    assert rows["A"].alternative == 0 and "first" in rows["A"].why
    for state in "BCD":
        assert rows[state].alternative == 1 and rows[state].alternatives == 2
        assert "finger actions only" in rows[state].why and "Grasp12(f1, env)" in rows[state].why
    assert rows["C"].form == "Press1(f1), Support2(env)/Search3(f2)"
    assert rows["E"].alternatives == 1


def test_constraint_states_are_the_papers(towel) -> None:
    assert constraint_states(towel) == {"A": "A", "B": "B", "C": "B", "D": "B", "E": "B", "F": "C"}


def test_requirements_are_fig6(towel) -> None:
    req = requirements(towel)
    assert req.independent_fingers == 2
    assert req.independent_pairs == [("f1", "f2")]
    f1, f2 = req.fingers["f1"], req.fingers["f2"]
    assert (f1.fixed, f1.dof, f1.plane, f1.force_sensor) == (True, 0, None, True)
    assert (f2.fixed, f2.dof, f2.plane, f2.force_sensor) == (False, 2, "xz", True)


def test_every_requirement_has_its_reasons(towel) -> None:
    req = requirements(towel)
    why = {(r.requirement, r.state, r.primitive) for r in req.fingers["f1"].reasons}
    assert {("fixed", s, "Press1(f1)") for s in "BCD"} <= why
    assert {("fixed", s, "Grasp12(f1, f2)") for s in "EF"} <= why
    assert {("force_sensor", s, "Press1(f1)") for s in "BCD"} <= why
    # the program's motions of f1 ride on the arm, and each names its state and axis
    arm = {(r.state, r.text) for r in req.fingers["f1"].reasons if r.requirement == "fixed" and r.state}
    assert ("A.find_z", "moves f1 along z: the arm does it") in arm
    assert ("B", "force-controls f1 along z: the arm does it") in arm
    why2 = {(r.requirement, r.state, r.primitive, r.text) for r in req.fingers["f2"].reasons}
    assert {("dof", "C", "Search3(f2)", "moves f2 along z"),
            ("dof", "C", "Search3(f2)", "controls f2 along x by impedance with a reference force"),
            ("dof", "D", "Insert2(f2)", "moves f2 along x"),
            ("force_sensor", "C", "Search3(f2)", "x is impedance-controlled"),
            ("force_sensor", "E", "Grasp12(f1, f2)", "z is force-controlled")} <= why2
    assert ("moving", "C", "Search3(f2)") in {(r.requirement, r.state, r.primitive) for r in req.fingers["f2"].reasons}
    # y is only ever set to 0 mm: a placement, not a DOF
    assert not any("along y" in r.text for r in req.fingers["f2"].reasons)
    independent = [r for r in req.reasons if r.requirement == "independent"]
    assert [r.state for r in independent] == ["C", "D"]
    assert {r.state for r in req.reasons if r.requirement == "alternative"} == {"A", "B", "C", "D"}


@pytest.mark.parametrize(("hand", "feasible"), [
    ("yaskawa_4f", True), ("fig6_minimal", True),
    ("robotiq_2f85", False), ("franka_hand", False), ("allegro_v4", False),
])
def test_feasibility_on_the_issues_hands(towel, hand: str, feasible: bool) -> None:
    profiles = load_profiles()
    (answer,) = feasibility_all(towel, [profiles[hand]])
    assert answer.feasible is feasible and answer.hand == hand
    assert (answer.mapping is not None) is feasible and (answer.near_miss is None) is feasible
    assert answer.fixed == ["f1"]


def test_fig6_hand_maps_the_fixed_finger_onto_its_fixed_finger(towel) -> None:
    (answer,) = feasibility_all(towel, [load_profiles()["fig6_minimal"]])
    assert answer.mapping == {"f1": "f1", "f2": "f2"}


def test_unmet_requirements_and_suggestions_are_words(towel) -> None:
    profiles = load_profiles()
    franka, allegro = feasibility_all(towel, [profiles["franka_hand"], profiles["allegro_v4"]])
    assert any("f2 needs 2 DOF in the x-z plane" in u and "coupled" in u for u in franka.unmet)
    assert "add fingertip force sensors (6-axis F/T, tactile or joint torque) to fingers ff and mf of allegro_v4" \
        in allegro.suggestions


def test_hand_mapping_by_name_path_or_profile(towel) -> None:
    by_name = hand_mapping(towel, "fig6_minimal")
    assert by_name.mapping == {"f1": "f1", "f2": "f2"} and by_name.profile_finger("f2").force_sensing
    from primdsl.hands import default_profiles_dir

    by_path = hand_mapping(towel, str(default_profiles_dir() / "franka_hand.toml"))
    assert by_path.mapping is None and by_path.unmet and not by_path.diagnostics
    missing = hand_mapping(towel, "no_such_hand")
    assert missing.profile is None and missing.diagnostics[0].code == "H003"


def test_the_cap_task_needs_spatial_fingers_with_force_sensing() -> None:
    doc = api.load(TASKS / "childproof_cap.prim")
    req = requirements(doc)
    assert req.independent_fingers == 1 and req.independent_pairs == []
    for finger in ("F0", "F1"):
        need = req.fingers[finger]
        assert (need.fixed, need.dof, need.motion, need.force_sensor) == (False, 3, "space", True)
    answers = {a.hand: a.feasible for a in feasibility_all(doc, load_profiles())}
    assert answers["utah_mit"] is True  # the hand of Michelman & Allen
    assert answers["franka_hand"] is False and answers["fig6_minimal"] is False


def test_report_puts_it_together(towel) -> None:
    rep = report(towel, [load_profiles()["fig6_minimal"]])
    data = rep.to_dict()
    assert data["task"] == "towel_picking"
    assert data["table"] == table_one(towel).as_dict()
    assert data["constraint_states"] == constraint_states(towel)
    assert data["requirements"]["independent_fingers"] == 2
    assert data["requirements"]["fingers"]["f1"]["fixed"] is True
    assert data["feasibility"][0]["feasible"] is True and data["feasibility"][0]["mapping"] == {"f1": "f1", "f2": "f2"}
