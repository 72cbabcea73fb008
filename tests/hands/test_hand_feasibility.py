"""Feasibility: the towel requirements on the paper's and commercial hands, and each rule alone."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from primdsl.analysis.matching import feasibility
from primdsl.analysis.results import FingerRequirement, HandRequirements, Reason
from primdsl.hands import Finger, HandProfile, import_mjcf, load_profiles

WHY = [Reason(state=None, primitive=None, text="test")]


def need(dof: int = 0, plane: str | None = None, force: bool = False, fixed: bool = False) -> FingerRequirement:
    return FingerRequirement(fixed=fixed, dof=dof, plane=plane, force_sensor=force, reasons=WHY)


def task(fingers: dict[str, FingerRequirement], independent: int = 1,
         pairs: list[tuple[str, str]] | None = None) -> HandRequirements:
    return HandRequirements(independent_fingers=independent, fingers=fingers, independent_pairs=pairs or [],
                            reasons=WHY)


def finger(name: str, dof: int = 2, motion: str = "3d", sensing: str = "ft6", **extra: Any) -> Finger:
    joints = tuple(f"{name}_j{i}" for i in range(dof))
    return Finger(name=name, joints=joints, dof=dof, motion=motion, sensing=sensing, source="test", **extra)


def hand(*fingers: Finger, coupled: list[list[str]] | None = None, arm: bool = False) -> HandProfile:
    return HandProfile(name="h", title="test hand", kind="multi_fingered", source="test", finger=list(fingers),
                       coupled=coupled or [], arm={"name": "a", "control": "position", "source": "t"} if arm else None)


# The towel requirements of Nagata & Yamanobe, Sec. V: two independent fingers; finger 1 may be
# fixed and needs a force sensor; finger 2 needs 2 DOF in the x-z plane and a force sensor.
TOWEL = task(
    {"f1": need(fixed=True, force=True), "f2": need(dof=2, plane="xz", force=True)},
    independent=2,
    pairs=[("f1", "f2")],
)


@pytest.fixture(scope="module")
def profiles() -> dict[str, HandProfile]:
    return load_profiles()


@pytest.mark.parametrize(("name", "mapping"), [
    ("yaskawa_4f", {"f1": "f1", "f2": "f2"}),
    ("fig6_minimal", {"f1": "f1", "f2": "f2"}),
])
def test_towel_is_feasible_on_the_papers_hands(profiles: dict[str, HandProfile], name: str,
                                               mapping: dict[str, str]) -> None:
    result = feasibility(TOWEL, profiles[name], None)
    assert result.feasible and result.unmet == [] and result.suggestions == []
    assert result.mapping == mapping and result.hand == name


@pytest.mark.parametrize("name", ["robotiq_2f85", "franka_hand"])
def test_towel_fails_on_parallel_grippers_for_coupling(profiles: dict[str, HandProfile], name: str) -> None:
    result = feasibility(TOWEL, profiles[name], None)
    assert not result.feasible
    a, b = (f.name for f in profiles[name].fingers)
    assert result.unmet[0] == (f"the task needs 2 independently moving fingers; {name} has 1 "
                               f"({a} and {b} are coupled, none moves on its own)")
    assert any(u.startswith("f2 needs 2 DOF in the x-z plane; ") and "has 1 DOF" in u for u in result.unmet)
    assert any(u.startswith("f1 and f2 must move independently; ") and "none moves on its own" in u
               for u in result.unmet)
    assert f"decouple fingers {a} and {b} of {name} (an actuator for each)" in result.suggestions


def test_towel_fails_on_allegro_for_force_sensing(profiles: dict[str, HandProfile]) -> None:
    result = feasibility(TOWEL, profiles["allegro_v4"], None)
    assert not result.feasible
    assert result.mapping is None and result.near_miss == {"f1": "ff", "f2": "mf"}  # in profile order
    assert result.unmet == [
        "f1 needs a fingertip force sensor; no finger of allegro_v4 has force sensing (motor current only)",
        "f2 needs a fingertip force sensor; no finger of allegro_v4 has force sensing (motor current only)",
    ]
    assert result.suggestions == [
        "add fingertip force sensors (6-axis F/T, tactile or joint torque) to fingers ff and mf of allegro_v4",
    ]


# --- each rule alone ---------------------------------------------------------------------------------


def test_a_finger_that_may_be_fixed_prefers_a_fixed_finger() -> None:
    profile = hand(finger("mover", 3), finger("post", 0, "fixed"))
    result = feasibility(task({"f1": need(fixed=True)}), profile)
    assert result.feasible and result.mapping == {"f1": "post"}


def test_a_moving_requirement_cannot_use_a_fixed_finger() -> None:
    result = feasibility(task({"f1": need(dof=1)}), hand(finger("post", 0, "fixed")))
    assert result.unmet == ["f1 needs 1 DOF; finger post of h is fixed to the palm (0 DOF)"]
    assert result.suggestions == ["give finger post of h 1 DOF"]


def test_too_few_dof() -> None:
    result = feasibility(task({"f1": need(dof=3)}), hand(finger("a", 2, "xz")))
    assert result.unmet == ["f1 needs 3 DOF; finger a of h has 2 DOF, in the x-z plane"]


@pytest.mark.parametrize(("motion", "ok"), [("3d", True), ("xz", True), ("yz", False), ("xy", False),
                                             ("line", False)])
def test_a_plane_is_spanned_by_3d_or_that_plane_only(motion: str, ok: bool) -> None:
    extra = {"axis": "x"} if motion == "line" else {}
    result = feasibility(task({"f1": need(dof=2, plane="xz")}), hand(finger("a", 2, motion, **extra)))
    assert result.feasible is ok
    if not ok:
        assert result.unmet[0].startswith("f1 needs 2 DOF in the x-z plane; finger a of h moves only ")


def test_task_plane_names_the_hand_plane_the_arm_turns_to_the_task() -> None:
    profile = hand(finger("a", 2, "yz"), arm=True)
    requirements = task({"f1": need(dof=2, plane="xz")})
    result = feasibility(requirements, profile, None)
    assert result.suggestions == ["give finger a of h 2 DOF in the x-z plane, or turn the hand with its arm so "
                                  "that the finger's y-z plane carries the task's motion (task_plane='yz')"]
    assert feasibility(requirements, profile, "yz").feasible
    with pytest.raises(ValueError, match="task_plane"):
        feasibility(requirements, profile, "zz")


@pytest.mark.parametrize(("sensing", "ok"), [("ft6", True), ("tactile", True), ("joint_torque", True),
                                              ("motor_current", False), ("none", False)])
def test_force_information_comes_from_ft6_tactile_or_joint_torque(sensing: str, ok: bool) -> None:
    result = feasibility(task({"f1": need(force=True)}), hand(finger("a", 1, sensing=sensing)))
    assert result.feasible is ok


def test_missing_sensor_names_the_finger_when_others_have_one() -> None:
    profile = hand(finger("a", 1, sensing="none"), finger("b", 1, sensing="ft6"))
    result = feasibility(task({"f1": need(dof=1, force=True), "f2": need(dof=1, force=True)}), profile)
    assert result.near_miss == {"f1": "a", "f2": "b"}
    assert result.unmet == ["f1 needs a fingertip force sensor; finger a of h has no force sensing"]
    assert result.suggestions == ["add fingertip force sensors (6-axis F/T, tactile or joint torque) to finger a of h"]


def test_independent_pairs_avoid_coupled_fingers() -> None:
    profile = hand(finger("a"), finger("b"), finger("c"), coupled=[["a", "b"]])
    result = feasibility(task({"f1": need(dof=1), "f2": need(dof=1)}, pairs=[("f1", "f2")]), profile)
    assert result.feasible and result.mapping == {"f1": "a", "f2": "c"}
    only_coupled = hand(finger("a"), finger("b"), coupled=[["a", "b"]])
    result = feasibility(task({"f1": need(dof=1), "f2": need(dof=1)}, pairs=[("f1", "f2")]), only_coupled)
    assert result.unmet == ["f1 and f2 must move independently; fingers a and b of h are coupled "
                            "(they share an actuator), none moves on its own"]


def test_independent_fingers_counts_groups() -> None:
    profile = hand(finger("a"), finger("b"), finger("c"), coupled=[["a", "b"]])
    assert feasibility(task({}, independent=2), profile).feasible
    result = feasibility(task({}, independent=3), profile)
    assert result.unmet == ["the task needs 3 independently moving fingers; h has 2 (a and b are coupled)"]
    assert result.suggestions == ["use a hand with at least 3 independently moving fingers"]


def test_more_task_fingers_than_hand_fingers() -> None:
    result = feasibility(task({"f1": need(), "f2": need(), "f3": need()}), hand(finger("a"), finger("b")))
    assert not result.feasible and result.mapping is None and result.near_miss is None
    assert result.unmet == ["the task uses 3 fingers (f1, f2, f3); h has 2"]
    assert result.suggestions == ["use a hand with at least 3 fingers"]


def test_fewest_surplus_dof_then_profile_order() -> None:
    profile = hand(finger("big", 4), finger("small", 2), finger("small2", 2))
    result = feasibility(task({"f1": need(dof=2)}), profile)
    assert result.mapping == {"f1": "small"}
    result = feasibility(task({"f1": need(dof=2), "f2": need(dof=1)}), profile)
    assert result.mapping == {"f1": "small", "f2": "small2"}


def test_near_miss_has_the_fewest_unmet_requirements() -> None:
    profile = hand(finger("weak", 1, sensing="none"), finger("strong", 2, "xz", sensing="tactile"))
    # f1 on weak misses DOF and sensing (2 unmet); f1 on strong leaves f2 short of one DOF (1 unmet)
    result = feasibility(task({"f1": need(dof=2, plane="xz", force=True), "f2": need(dof=2)}), profile)
    assert result.mapping is None and result.near_miss == {"f1": "strong", "f2": "weak"}
    assert result.unmet == ["f2 needs 2 DOF; finger weak of h has 1 DOF, in 3-D"]


def test_pairs_must_name_task_fingers() -> None:
    with pytest.raises(ValueError, match="'f9', which is not a task finger"):
        feasibility(task({"f1": need()}, pairs=[("f1", "f9")]), hand(finger("a")))


def test_towel_is_feasible_on_an_imported_fig6_hand() -> None:
    fixtures = Path(__file__).parent / "fixtures"
    for model, mapping in (("sim_rig_fig6.xml", {"f1": "f1", "f2": "f2"}),
                           ("fig6_touch.xml", {"f1": "finger1", "f2": "finger2"})):
        result = feasibility(TOWEL, import_mjcf(fixtures / model))
        assert result.feasible and result.mapping == mapping
    gripper = feasibility(TOWEL, import_mjcf(fixtures / "equality_gripper.xml"))
    assert not gripper.feasible and "coupled" in gripper.unmet[0]
