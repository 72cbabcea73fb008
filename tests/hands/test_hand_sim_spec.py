"""The simulated hand builds what the mapping promised (primdsl.sim.hands, no mujoco)."""
from __future__ import annotations

from pathlib import Path

from primdsl import api
from primdsl.analysis import hand_mapping
from primdsl.hands import Finger, HandProfile, load_profiles
from primdsl.hands.profile import Arm
from primdsl.sim.hands import finger_axes, hand_spec

REPO = Path(__file__).resolve().parents[2]
TOWEL = REPO / "tasks" / "towel_picking.prim"
ARM = Arm(name="arm", control="position", source="test")


def profile(*fingers: Finger, arm: bool = True) -> HandProfile:
    return HandProfile(name="h", title="t", kind="multi_fingered", source="t", finger=list(fingers),
                       arm=ARM if arm else None)


def finger(name: str, dof: int, motion: str, sensing: str = "tactile", **extra) -> Finger:
    return Finger(name=name, joints=tuple(f"{name}{i}" for i in range(dof)), dof=dof, motion=motion,
                  sensing=sensing, source="t", **extra)


def spec_of(task: Path, hand: HandProfile):
    doc = api.load(task)
    answer = hand_mapping(doc, hand)
    assert answer.mapping is not None, answer.unmet
    return answer, hand_spec(hand, answer.mapping, list(doc.program.fingers), answer.requirements)


def test_a_fixed_finger_on_a_one_dof_finger_rides_on_the_arm() -> None:
    hand = profile(finger("index", 1, "yz"), finger("thumb", 3, "3d"))
    answer, spec = spec_of(TOWEL, hand)
    assert answer.mapping == {"f1": "index", "f2": "thumb"}
    assert [(f.task, f.axes) for f in spec.fingers] == [("f1", ()), ("f2", ("x", "y", "z"))]
    assert spec.arm_axes == ("x", "y", "z")
    # the profile gives the index finger a DOF, but the program drives f1 along x and z
    assert finger_axes(hand.finger("index")) == ("y",)
    assert set(answer.requirements.fingers["f1"].driven) == {"x", "z"}


def test_without_an_arm_that_hand_is_not_feasible_for_the_towel() -> None:
    hand = profile(finger("index", 1, "yz"), finger("thumb", 3, "3d"), arm=False)
    answer = hand_mapping(api.load(TOWEL), hand)
    assert answer.mapping is None
    assert answer.unmet[0].startswith("the task moves the hand (in A.approach, A.probe, A.climb, ...); h has no arm")


def test_a_one_dof_planar_finger_gets_the_axis_the_program_drives() -> None:
    assert finger_axes(finger("a", 1, "yz"), ("z",)) == ("z",)
    assert finger_axes(finger("a", 1, "yz"), ()) == ("y",)
    assert finger_axes(finger("a", 2, "3d"), ("x", "z")) == ("x", "z")
    assert finger_axes(finger("a", 0, "fixed"), ("x",)) == ()


def test_a_fixed_task_finger_on_a_finger_that_can_follow_keeps_its_axes() -> None:
    yaskawa = load_profiles()["yaskawa_4f"]
    _, spec = spec_of(TOWEL, yaskawa)
    assert [(f.task, f.hand_finger, f.axes) for f in spec.fingers] == [
        ("f1", "f1", ("x", "y", "z")), ("f2", "f2", ("x", "y", "z"))]
    _, spec = spec_of(TOWEL, load_profiles()["fig6_minimal"])
    assert [f.axes for f in spec.fingers] == [(), ("x", "z")]
