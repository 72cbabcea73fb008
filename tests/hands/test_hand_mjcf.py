"""MJCF import: synthetic models (tests/data/mjcf, tests/hands/fixtures), bad files, the CLI body;
the four Menagerie hands of ../shared/hands are extra cases where that folder is present
(their tests are defined only then, so a plain clone skips nothing)."""
from __future__ import annotations

import io
from pathlib import Path

import pytest

from primdsl.hands import (
    HandProfile,
    ProfileError,
    dump_toml,
    hand_import_main,
    import_mjcf,
    load_profile,
    load_profiles,
    profile_from_text,
)

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared" / "hands"
FIXTURES = Path(__file__).parent / "fixtures"
MODELS = {
    "allegro": "wonik_allegro/right_hand.xml",
    "robotiq": "robotiq_2f85/2f85.xml",
    "franka": "franka_hand/hand.xml",
    "shadow": "shadow_hand/right_hand.xml",
}
MATCHING_PROFILE = {"allegro": "allegro_v4", "robotiq": "robotiq_2f85", "franka": "franka_hand",
                    "shadow": "shadow_dexterous"}


PRESENT = all((SHARED / path).is_file() for path in MODELS.values())


@pytest.fixture(scope="module")
def shared() -> dict[str, HandProfile]:
    return {key: import_mjcf(SHARED / path) for key, path in MODELS.items()}


if PRESENT:  # extra cases: the Menagerie copies
    def test_allegro_four_independent_fingers_of_four_dof(shared: dict[str, HandProfile]) -> None:
        allegro = shared["allegro"]
        assert [f.name for f in allegro.fingers] == ["ff", "mf", "rf", "th"]
        assert [f.dof for f in allegro.fingers] == [4, 4, 4, 4]
        assert all(len(f.joints) == 4 and not f.couplings for f in allegro.fingers)
        assert allegro.coupled == () and len(allegro.finger_groups()) == 4
        assert {f.sensing for f in allegro.fingers} == {"none"}
        assert {f.motion for f in allegro.fingers} == {"3d"}
        assert allegro.fingers[0].radius == 12.0


    @pytest.mark.parametrize("key", ["robotiq", "franka"])
    def test_parallel_grippers_two_fingers_one_dof_between_them(shared: dict[str, HandProfile], key: str) -> None:
        gripper = shared[key]
        assert len(gripper.fingers) == 2
        assert [f.dof for f in gripper.fingers] == [1, 1]
        assert len(gripper.finger_groups()) == 1
        a, b = (f.name for f in gripper.fingers)
        assert gripper.are_coupled(a, b)
        assert gripper.kind == "gripper"
        assert {f.sensing for f in gripper.fingers} == {"none"}


    def test_robotiq_four_bar_linkages_are_one_finger_each(shared: dict[str, HandProfile]) -> None:
        robotiq = shared["robotiq"]
        assert [f.name for f in robotiq.fingers] == ["right", "left"]
        right = robotiq.finger("right")
        assert right.joints == ("right_driver_joint", "right_coupler_joint", "right_spring_link_joint",
                                "right_follower_joint")
        assert right.motion == "yz"


    def test_franka_fingers_slide_along_one_line(shared: dict[str, HandProfile]) -> None:
        assert [(f.name, f.motion, f.axis) for f in shared["franka"].fingers] == [
            ("left", "line", "y"), ("right", "line", "y"),
        ]


    def test_shadow_five_fingers_j1_j2_coupled_wrist_excluded(shared: dict[str, HandProfile]) -> None:
        shadow = shared["shadow"]
        assert [f.name for f in shadow.fingers] == ["ff", "mf", "rf", "lf", "th"]
        assert [f.dof for f in shadow.fingers] == [3, 3, 3, 4, 5]
        joints = [j for f in shadow.fingers for j in f.joints]
        assert len(joints) == 22  # 24 joints of the model, less the two wrist joints
        assert not any(j.startswith("rh_WRJ") for j in joints)
        assert [c for f in shadow.fingers for c in f.couplings] == [
            ("rh_FFJ2", "rh_FFJ1"), ("rh_MFJ2", "rh_MFJ1"), ("rh_RFJ2", "rh_RFJ1"), ("rh_LFJ2", "rh_LFJ1"),
        ]
        assert shadow.coupled == () and shadow.kind == "anthropomorphic"
        # 20 actuators: 18 on the fingers (one per DOF), 2 on the wrist
        assert sum(f.dof for f in shadow.fingers) + 2 == 20


    @pytest.mark.parametrize("key", list(MODELS))
    def test_import_agrees_with_the_hand_written_profile(shared: dict[str, HandProfile], key: str) -> None:
        imported, written = shared[key], load_profiles()[MATCHING_PROFILE[key]]
        assert [f.dof for f in imported.fingers] == [f.dof for f in written.fingers]
        assert [len(f.joints) for f in imported.fingers] == [len(f.joints) for f in written.fingers]
        assert [len(f.couplings) for f in imported.fingers] == [len(f.couplings) for f in written.fingers]
        assert [(f.motion, f.axis) for f in imported.fingers] == [(f.motion, f.axis) for f in written.fingers]
        assert len(imported.finger_groups()) == len(written.finger_groups())


    @pytest.mark.parametrize("key", list(MODELS))
    def test_imported_profiles_round_trip(shared: dict[str, HandProfile], key: str) -> None:
        assert profile_from_text(dump_toml(shared[key])) == shared[key]


# --- synthetic hands ---------------------------------------------------------------------------


def test_three_fingers_with_tendon_couplings_and_defaults_from_an_include() -> None:
    hand = import_mjcf(FIXTURES / "three_finger_tendon.xml")
    assert [f.name for f in hand.fingers] == ["f1", "f2", "f3"]
    for finger in hand.fingers:
        n = finger.name
        assert finger.joints == (f"{n}_spread", f"{n}_flex1", f"{n}_flex2")  # no wrist_flex
        assert finger.dof == 2
        assert finger.couplings == ((f"{n}_flex1", f"{n}_flex2"),)
        assert finger.motion == "3d"  # spread about z, flexion about y (axes from the included classes)
        assert finger.radius == 7.0
    assert hand.coupled == () and hand.kind == "multi_fingered"


def test_gripper_coupled_by_a_joint_equality() -> None:
    hand = import_mjcf(FIXTURES / "equality_gripper.xml")
    assert [(f.name, f.dof, f.motion, f.axis) for f in hand.fingers] == [("a", 1, "line", "x"), ("b", 1, "line", "x")]
    assert hand.coupled == (("a", "b"),)  # one motor; jaw b follows through the equality
    assert hand.kind == "gripper"  # and the jointless camera mount is not a finger


def test_fig6_hand_with_touch_and_force_sensors_on_an_arm() -> None:
    hand = import_mjcf(FIXTURES / "fig6_touch.xml")
    f1, f2 = hand.fingers
    assert (f1.name, f1.dof, f1.motion, f1.joints, f1.sensing) == ("finger1", 0, "fixed", (), "tactile")
    assert (f2.name, f2.dof, f2.motion, f2.joints, f2.sensing) == ("finger2", 2, "xz", ("f2_j1", "f2_j2"), "ft6")
    assert f2.radius == 4.0
    assert hand.coupled == ()


# --- bad files -------------------------------------------------------------------------------------

BAD = {
    "not_xml": ("not xml <<", "{path}:1:1: not well-formed XML: syntax error"),
    "empty": ("", "{path}:1:1: not well-formed XML: no element found"),
    "urdf": ('<robot name="r">\n  <link name="a"/>\n</robot>\n',
             "{path}:1: not an MJCF model: the root element is <robot>, not <mujoco> (a URDF robot; compile it to "
             "MJCF first)"),
    "schema": ('<mujoco>\n  <worldbody>\n    <body>\n      <joint wobble="1"/>\n      <geom size="1"/>\n'
               "    </body>\n  </worldbody>\n</mujoco>\n",
               "{path}:4: MuJoCo cannot load the model: XML Error: Schema violation: unrecognized attribute: "
               "'wobble' Element 'joint', line 4"),
    "no_actuators": ('<mujoco>\n  <worldbody>\n    <body name="b">\n      <joint/>\n      <geom size="1"/>\n'
                     "    </body>\n  </worldbody>\n</mujoco>\n",
                     "{path}:1: the model has no actuators, so no finger can move: not a hand"),
    "one_chain": ('<mujoco>\n  <worldbody>\n    <body name="link1">\n      <joint name="j1"/>\n'
                  '      <geom size="0.1"/>\n      <body name="link2">\n        <joint name="j2"/>\n'
                  '        <geom size="0.1"/>\n      </body>\n    </body>\n  </worldbody>\n'
                  '  <actuator>\n    <motor joint="j1"/>\n    <motor joint="j2"/>\n  </actuator>\n</mujoco>\n',
                  "{path}:2: no palm: below 'link2' the kinematic tree does not branch into two or more fingers, "
                  "and no moving finger closes towards a fixed jaw"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_models_give_one_clear_message(tmp_path: Path, case: str) -> None:
    text, expected = BAD[case]
    path = tmp_path / f"{case}.xml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ProfileError) as caught:
        import_mjcf(path)
    assert caught.value.messages == [expected.format(path=path)]
    stdout, stderr = io.StringIO(), io.StringIO()
    assert hand_import_main(path, stdout=stdout, stderr=stderr) == 1
    assert stdout.getvalue() == "" and stderr.getvalue() == expected.format(path=path) + "\n"


def test_missing_model_file(tmp_path: Path) -> None:
    with pytest.raises(ProfileError, match=r"nowhere\.xml: cannot read"):
        import_mjcf(tmp_path / "nowhere.xml")


def test_hand_import_main_writes_stdout_or_a_file(tmp_path: Path) -> None:
    model = FIXTURES / "equality_gripper.xml"
    stdout = io.StringIO()
    assert hand_import_main(model, stdout=stdout, stderr=io.StringIO()) == 0
    assert profile_from_text(stdout.getvalue()) == import_mjcf(model)
    out = tmp_path / "gripper.toml"
    assert hand_import_main(model, out, stdout=io.StringIO(), stderr=io.StringIO()) == 0
    assert load_profile(out) == import_mjcf(model)
    assert [p.name for p in tmp_path.iterdir()] == ["gripper.toml"]  # no temporary file left
    stderr = io.StringIO()
    assert hand_import_main(model, tmp_path / "no_dir" / "x.toml", stdout=io.StringIO(), stderr=stderr) == 1
    assert "cannot write" in stderr.getvalue()


def test_sim_rig_hand_with_a_fixed_tip_on_the_palm() -> None:
    hand = import_mjcf(FIXTURES / "sim_rig_fig6.xml")
    assert [(f.name, f.dof, f.motion, f.sensing, f.joints) for f in hand.fingers] == [
        ("f1", 0, "fixed", "ft6", ()),
        ("f2", 2, "xz", "ft6", ("tip_f2_x", "tip_f2_z")),  # a position and a motor actuator per slide: 1 DOF each
    ]
    assert all(not j.startswith("palm_") for f in hand.fingers for j in f.joints)
