"""MJCF import of what is and what is not a hand: small mesh-free models in tests/data/mjcf."""
from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

from primdsl.hands import ProfileError, hand_import_main, import_mjcf, load_profile

DATA = Path(__file__).resolve().parents[1] / "data" / "mjcf"


def test_a_four_bar_gripper_is_two_coupled_one_dof_fingers() -> None:
    hand = import_mjcf(DATA / "four_bar_gripper.xml")
    assert [f.name for f in hand.fingers] == ["right", "left"]
    right = hand.finger("right")
    # the spring link closes the loop through a connect equality: one finger with four joints
    assert right.joints == ("right_driver_joint", "right_coupler_joint", "right_follower_joint",
                            "right_spring_link_joint")
    assert [(f.dof, f.motion) for f in hand.fingers] == [(1, "yz"), (1, "yz")]
    assert hand.coupled == (("right", "left"),) and hand.kind == "gripper"
    assert hand.arm is None


def test_a_fixed_jaw_made_of_geometry_on_the_palm_is_a_fixed_finger() -> None:
    hand = import_mjcf(DATA / "fixed_jaw_gripper.xml")
    assert [(f.name, f.dof, f.motion) for f in hand.fingers] == [("fixed_jaw_pad", 0, "fixed"),
                                                               ("Moving_Jaw", 1, "yz")]
    assert "palm 'Fixed_Jaw'" in hand.source and hand.kind == "gripper"
    assert "geom fixed_jaw_pad on the palm, the fixed jaw" in hand.finger("fixed_jaw_pad").source
    # the five arm joints above the gripper are not finger joints: they are its arm
    assert hand.arm is not None and "5 actuated joints" in hand.arm.name
    assert all(not j.startswith(("shoulder", "elbow", "wrist")) for f in hand.fingers for j in f.joints)


@pytest.mark.parametrize(("model", "candidates"), [
    ("biped_two_grippers.xml", "'left_gripper', 'right_gripper'"),
    ("two_arm_robot.xml", "'left_gripper_link', 'right_gripper_link'"),
])
def test_robots_whose_chains_are_not_fingers_are_refused_with_the_candidate_palms(model: str, candidates: str) -> None:
    with pytest.raises(ProfileError) as caught:
        import_mjcf(DATA / model)
    (message,) = caught.value.messages
    assert message.startswith(f"{DATA / model}:")
    assert "not a hand" in message and "the chains are not fingers" in message
    assert message.endswith(f"import one hand with --root BODY, one of: {candidates}")


def test_root_imports_one_hand_of_a_robot() -> None:
    biped = import_mjcf(DATA / "biped_two_grippers.xml", root="left_gripper")
    assert [(f.name, f.dof, f.motion, f.axis) for f in biped.fingers] == [("a", 1, "line", "y"), ("b", 1, "line", "y")]
    assert not any("hip" in j or "knee" in j for f in biped.fingers for j in f.joints)
    assert biped.arm is not None and "left_elbow" in biped.arm.name
    aloha = import_mjcf(DATA / "two_arm_robot.xml", root="right_gripper_link")
    assert [f.name for f in aloha.fingers] == ["left", "right"]
    assert aloha.coupled == (("left", "right"),) and aloha.kind == "gripper"
    assert all(j.startswith("right_") for f in aloha.fingers for j in f.joints)


def test_an_unknown_root_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(ProfileError) as caught:
        import_mjcf(DATA / "two_arm_robot.xml", root="nowhere")
    (message,) = caught.value.messages
    assert "no body named 'nowhere' to take as the root (bodies: table_base, left_waist_link" in message


def test_a_one_dof_finger_and_a_three_dof_thumb_with_touch_sensors() -> None:
    hand = import_mjcf(DATA / "one_dof_finger_thumb.xml")
    index, thumb = hand.fingers
    assert (index.name, index.dof, index.motion, index.sensing) == ("index", 1, "yz", "tactile")
    assert index.couplings == (("index_mcp", "index_pip", "index_dip"),)
    assert (thumb.name, thumb.dof, thumb.motion, thumb.sensing) == ("thumb", 3, "3d", "tactile")
    assert hand.arm is not None  # the three mount slides above the palm


def test_the_thumb_is_found_by_its_opposition_not_its_name(tmp_path: Path) -> None:
    hand = import_mjcf(DATA / "five_fingers_thumb_t.xml")
    assert [f.name for f in hand.fingers] == ["i", "m", "r", "l", "t"]
    assert hand.kind == "anthropomorphic"
    # the same five fingers with the thumb turned to point along the others: no thumb
    text = (DATA / "five_fingers_thumb_t.xml").read_text().replace('pos="0.05 -0.02 0" euler="0 0 -60"',
                                                                   'pos="0.05 0.03 0" euler="0 0 90"')
    flat = tmp_path / "five_flat.xml"
    flat.write_text(text)
    assert import_mjcf(flat).kind == "multi_fingered"


def test_the_palm_is_named_by_its_body_and_the_profile_by_its_file(tmp_path: Path) -> None:
    text = (DATA / "four_bar_gripper.xml").read_text()
    unnamed = tmp_path / "scene.xml"
    unnamed.write_text(text.replace('<body name="base">', "<body>").replace('model="four bar gripper"', 'model="scene"'))
    hand = import_mjcf(unnamed)
    assert "palm 'body 1 (unnamed, a child of world)'" in hand.source
    assert hand.name == "scene"  # neither name says more: the file's
    named = tmp_path / "aloha.xml"
    named.write_text(text.replace('model="four bar gripper"', 'model="dual_wrist_camera"'))
    assert import_mjcf(named).name == "aloha"
    generic = tmp_path / "hand.xml"
    generic.write_text(text.replace('model="four bar gripper"', 'model="panda hand"'))
    assert import_mjcf(generic).name == "panda_hand"  # the file's name is generic: the model's


def test_output_to_a_directory_and_no_temporary_file_on_failure(tmp_path: Path) -> None:
    model = DATA / "four_bar_gripper.xml"
    assert hand_import_main(model, tmp_path, stdout=io.StringIO(), stderr=io.StringIO()) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["four_bar_gripper.toml"]
    assert load_profile(tmp_path / "four_bar_gripper.toml") == import_mjcf(model)
    target = tmp_path / "taken"
    target.mkdir()
    (target / "four_bar_gripper.toml").mkdir()  # the file to write is a directory: os.replace fails
    stderr = io.StringIO()
    assert hand_import_main(model, target, stdout=io.StringIO(), stderr=stderr) == 1
    assert "cannot write" in stderr.getvalue()
    assert sorted(p.name for p in target.iterdir()) == ["four_bar_gripper.toml"]  # no .tmp left


def test_the_cli_refuses_a_robot_in_one_line_and_imports_with_root(tmp_path: Path) -> None:
    run = [sys.executable, "-m", "primdsl", "hand", "import", str(DATA / "two_arm_robot.xml")]
    refused = subprocess.run(run, capture_output=True, text=True)
    assert refused.returncode == 1 and refused.stdout == ""
    assert len(refused.stderr.splitlines()) == 1 and "--root BODY" in refused.stderr
    done = subprocess.run(run + ["--root", "left_gripper_link", "-o", str(tmp_path / "left.toml")],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert load_profile(tmp_path / "left.toml").kind == "gripper"
