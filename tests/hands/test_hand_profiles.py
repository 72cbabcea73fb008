"""Hand profiles: the shipped TOML files, file:line validation errors, dump/load round trip."""
from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from primdsl.hands import (
    Finger,
    HandProfile,
    ProfileError,
    default_profiles_dir,
    dump_toml,
    load_profile,
    load_profiles,
    profile_from_text,
)
from primdsl.hands.load import key_lines

FIXTURES = Path(__file__).parent / "fixtures"
REQUIRED = {
    "yaskawa_4f", "fig6_minimal", "utah_mit", "shadow_dexterous", "allegro_v4", "leap",
    "barrett_bh8_282", "robotiq_2f85", "franka_hand", "schunk_sdh2", "robotiq_3f",
}


@pytest.fixture(scope="module")
def profiles() -> dict[str, HandProfile]:
    return load_profiles()


def test_every_shipped_profile_loads_under_its_file_name(profiles: dict[str, HandProfile]) -> None:
    stems = {path.stem for path in default_profiles_dir().glob("*.toml")}
    assert REQUIRED <= set(profiles)
    assert set(profiles) == stems
    for name, profile in profiles.items():
        assert load_profile(default_profiles_dir() / f"{name}.toml") == profile


def test_every_figure_has_a_source(profiles: dict[str, HandProfile]) -> None:
    for profile in profiles.values():
        assert len(profile.source) > 40, profile.name
        assert all(finger.source for finger in profile.fingers)
        if profile.arm is not None:
            assert profile.arm.source


def _actuated(profile: HandProfile) -> int:
    """Actuators of the hand's fingers: DOF per finger, a DOF shared by a coupled group once."""
    return sum(f.dof for f in profile.fingers) - sum(len(group) - 1 for group in profile.coupled)


@pytest.mark.parametrize(
    ("name", "dofs", "joints", "actuated", "sensing", "groups"),
    [
        ("yaskawa_4f", [3, 3, 3, 3], 12, 12, {"ft6"}, 4),
        ("fig6_minimal", [0, 2], 2, 2, {"ft6"}, 2),
        ("utah_mit", [4, 4, 4, 4], 16, 16, {"joint_torque"}, 4),
        ("shadow_dexterous", [3, 3, 3, 4, 5], 22, 18, {"tactile"}, 5),
        ("allegro_v4", [4, 4, 4, 4], 16, 16, {"motor_current"}, 4),
        ("leap", [4, 4, 4, 4], 16, 16, {"motor_current"}, 4),
        ("barrett_bh8_282", [2, 2, 1], 8, 4, {"joint_torque"}, 2),
        ("robotiq_2f85", [1, 1], 8, 1, {"motor_current"}, 1),
        ("franka_hand", [1, 1], 2, 1, {"none"}, 1),
        ("schunk_sdh2", [3, 3, 2], 8, 7, {"tactile"}, 2),
        ("robotiq_3f", [1, 2, 2], 11, 4, {"motor_current"}, 2),
    ],
)
def test_shipped_profile_figures(profiles: dict[str, HandProfile], name: str, dofs: list[int], joints: int,
                                 actuated: int, sensing: set[str], groups: int) -> None:
    profile = profiles[name]
    assert [f.dof for f in profile.fingers] == dofs
    assert sum(len(f.joints) for f in profile.fingers) == joints
    assert _actuated(profile) == actuated
    assert {f.sensing for f in profile.fingers} == sensing
    assert len(profile.finger_groups()) == groups


def test_paper_hands(profiles: dict[str, HandProfile]) -> None:
    fig6 = profiles["fig6_minimal"]
    assert [(f.motion, f.dof) for f in fig6.fingers] == [("fixed", 0), ("xz", 2)]
    assert fig6.arm is not None and profiles["yaskawa_4f"].arm is not None
    assert profiles["utah_mit"].arm is None  # Michelman & Allen: "not connected to a robot arm"
    shadow = profiles["shadow_dexterous"]
    assert [c for f in shadow.fingers for c in f.couplings] == [
        ("FFJ2", "FFJ1"), ("MFJ2", "MFJ1"), ("RFJ2", "RFJ1"), ("LFJ2", "LFJ1"),
    ]


@pytest.mark.parametrize("case", ["bad_types", "bad_rules", "bad_syntax"])
def test_bad_profiles_report_every_problem_at_its_line(case: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(FIXTURES)
    with pytest.raises(ProfileError) as caught:
        load_profile(f"{case}.toml")
    expected = (FIXTURES / f"{case}.expected").read_text(encoding="utf-8").splitlines()
    assert caught.value.messages == expected


def test_unreadable_and_non_utf8_files(tmp_path: Path) -> None:
    with pytest.raises(ProfileError, match=r"missing\.toml: cannot read"):
        load_profile(tmp_path / "missing.toml")
    (tmp_path / "latin1.toml").write_bytes(b'name = "caf\xe9"\n')
    with pytest.raises(ProfileError, match=r"latin1\.toml:1: not UTF-8 text"):
        load_profile(tmp_path / "latin1.toml")


def test_load_profiles_gathers_all_files_and_refuses_duplicate_names(tmp_path: Path) -> None:
    good = (default_profiles_dir() / "franka_hand.toml").read_text(encoding="utf-8")
    (tmp_path / "a.toml").write_text(good, encoding="utf-8")
    (tmp_path / "b.toml").write_text(good, encoding="utf-8")
    (tmp_path / "c.toml").write_text("name = \n", encoding="utf-8")
    with pytest.raises(ProfileError) as caught:
        load_profiles(tmp_path)
    assert caught.value.messages == [
        f"{tmp_path / 'b.toml'}:3: hand name 'franka_hand' is already used by {tmp_path / 'a.toml'}",
        f"{tmp_path / 'c.toml'}:1:8: TOML syntax error: Invalid value",
    ]
    with pytest.raises(ProfileError, match="no \\*.toml hand profiles"):
        load_profiles(tmp_path / "a.toml")


def test_plural_fingers_key_is_rejected() -> None:
    with pytest.raises(ProfileError, match=r"^x\.toml:2: unknown key 'fingers'"):
        profile_from_text('name = "h"\n[[fingers]]\nname = "a"\n', "x.toml")


def test_rules_hold_for_direct_construction() -> None:
    finger = Finger(name="a", joints=("j",), dof=1, motion="3d", sensing="none", source="s")
    with pytest.raises(ProfileError, match=r"coupled\[0\]: unknown finger 'b'"):
        HandProfile(name="h", title="t", kind="gripper", source="s", coupled=[["a", "b"]], finger=[finger])
    with pytest.raises(ProfileError, match=r"finger\[0\]\.dof: 2 DOF but"):
        HandProfile(name="h", title="t", kind="gripper", source="s",
                    finger=[finger.model_copy(update={"dof": 2})])


def test_key_lines_follow_tables_arrays_and_strings() -> None:
    text = (
        'name = "h"\n'
        "coupled = [\n"
        '  ["a = 1", "b"],\n'
        "]\n"
        "[arm]\n"
        "control = 'x'\n"
        "[[finger]]\n"
        'source = """\n'
        "dof = 3\n"
        '"""\n'
        "[[finger]]\n"
        "dof = 2\n"
    )
    assert key_lines(text) == {
        ("name",): 1, ("coupled",): 2, ("arm",): 5, ("arm", "control"): 6,
        ("finger",): 7, ("finger", 0): 7, ("finger", 0, "source"): 8, ("finger", 1): 11, ("finger", 1, "dof"): 12,
    }


def test_shipped_profiles_round_trip(profiles: dict[str, HandProfile]) -> None:
    for profile in profiles.values():
        assert profile_from_text(dump_toml(profile)) == profile


# --- a round-trip property over generated profiles ------------------------------------------

_names = st.from_regex(r"[A-Za-z_][A-Za-z0-9_.\-]{0,8}", fullmatch=True)
_text = st.text(st.characters(exclude_categories=("Cs",)), min_size=1, max_size=30)
_reals = st.floats(min_value=1e-6, max_value=1e6, allow_nan=False, allow_infinity=False)


@st.composite
def _fingers(draw: st.DrawFn, name: str, joint_prefix: str) -> Finger:
    joints = [f"{joint_prefix}{i}" for i in range(draw(st.integers(0, 5)))]
    couplings: list[tuple[str, ...]] = []
    rest = list(joints)
    while len(rest) >= 2 and draw(st.booleans()):
        size = draw(st.integers(2, len(rest)))
        couplings.append(tuple(rest[:size]))
        rest = rest[size:]
    free = len(joints) - sum(len(c) - 1 for c in couplings)
    dof = draw(st.integers(0, free))
    motion = "fixed" if dof == 0 else draw(st.sampled_from(["3d", "xy", "xz", "yz", "line"]))
    return Finger(
        name=name,
        joints=tuple(joints),
        dof=dof,
        couplings=tuple(couplings),
        motion=motion,
        axis=draw(st.sampled_from(["x", "y", "z"])) if motion == "line" else None,
        sensing=draw(st.sampled_from(["ft6", "tactile", "joint_torque", "motor_current", "none"])),
        max_force=draw(st.none() | _reals),
        radius=draw(st.none() | _reals),
        source=draw(_text),
    )


@st.composite
def _profiles(draw: st.DrawFn) -> HandProfile:
    names = draw(st.lists(_names, min_size=1, max_size=5, unique=True))
    fingers = [draw(_fingers(name, f"j{index}_")) for index, name in enumerate(names)]
    moving = [f.name for f in fingers if f.dof > 0]
    coupled = [tuple(moving[:2])] if len(moving) >= 2 and draw(st.booleans()) else []
    arm = draw(st.none() | st.builds(dict, name=_text, control=st.sampled_from(["position", "force"]), source=_text))
    return HandProfile(
        name=draw(_names), title=draw(_text), kind=draw(st.sampled_from(["anthropomorphic", "gripper"])),
        source=draw(_text), arm=arm, friction=draw(st.none() | _reals), coupled=coupled, finger=fingers,
    )


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_profiles())
def test_dump_then_load_gives_the_same_profile(profile: HandProfile) -> None:
    assert profile_from_text(dump_toml(profile), "generated.toml") == profile


def test_the_profiles_ship_inside_the_wheel() -> None:
    import tomllib

    root = Path(__file__).resolve().parents[2]
    config = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    assert "primdsl.hand_profiles" in config["packages"]
    assert config["package-dir"]["primdsl.hand_profiles"] == "hand_profiles"
    assert config["package-data"]["primdsl.hand_profiles"][0] == "*.toml"  # then the MJCF models, their licences
    assert (root / "hand_profiles" / "__init__.py").is_file()  # the editable finder needs a package
