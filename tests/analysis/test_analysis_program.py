"""Requirements from the compiled program: the axes it drives, force sensing, the declared plane."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from analysis_helpers import task_text
from primdsl import api
from primdsl.analysis import feasibility_all, requirements
from primdsl.analysis.needs import program_needs
from primdsl.hands import load_profiles

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data" / "tasks"


def reasons(need, requirement: str = "dof") -> set[tuple[str | None, str | None, str]]:
    return {(r.state, r.primitive, r.text) for r in need.reasons if r.requirement == requirement}


def test_the_peg_raster_moves_the_peg_in_space() -> None:
    doc = api.load(DATA / "peg_raster.prim")
    assert doc.ok, doc.render()
    f1 = requirements(doc).fingers["f1"]
    assert (f1.fixed, f1.dof, f1.axes, f1.motion, f1.plane) == (False, 3, ("x", "y", "z"), "space", None)
    why = reasons(f1)
    assert ("stroke", "Search1(f1)", "moves f1 along x") in why
    assert ("stroke->stroke", "move f1 by (-40 mm, row, 0 mm) speed 20 mm/s", "moves f1 along y") in why
    assert ("stroke", "Search1(f1)", "controls f1 along z by impedance with a reference force") in why


def test_a_declared_plane_the_program_leaves_is_an_error_at_the_motion() -> None:
    path = DATA / "peg_raster_plane_xy.prim"
    doc = api.load(path)
    h010 = [d for d in doc.diagnostics if d.code == "H010"]
    assert [(d.span.line, d.message) for d in h010] == [
        (18, "'approach.down': f1 moves along z (touch f1 on 1 speed 10 mm/s until force(f1, 1) > 0.2 N), "
             "outside the task plane x-y the task declares"),
        (26, "'stroke': f1 is impedance-controlled along z (Search1(f1)), outside the task plane x-y the task "
             "declares")]
    done = subprocess.run([sys.executable, "-m", "primdsl", "check", str(path)], capture_output=True, text=True)
    assert done.returncode == 1
    assert f"{path}:18:9: error[H010]:" in done.stdout + done.stderr


def test_the_towel_keeps_its_plane_and_a_stroke_along_y_leaves_it() -> None:
    assert not [d for d in api.load(REPO / "tasks" / "towel_picking.prim").diagnostics if d.code == "H010"]
    doc = api.load(DATA / "towel_stroke_y_plane_xz.prim")
    lines = {d.span.line for d in doc.diagnostics if d.code == "H010"}
    assert 111 in lines  # the search stroke of state C
    doc = api.load(DATA / "towel_stroke_y.prim")
    f2 = requirements(doc).fingers["f2"]
    assert (f2.dof, f2.motion, f2.axes) == (3, "space", ("x", "y", "z"))
    assert ("C", "Search3(f2)", "moves f2 along y") in reasons(f2)
    profiles = load_profiles()
    fig6, yaskawa = feasibility_all(doc, [profiles["fig6_minimal"], profiles["yaskawa_4f"]])
    assert fig6.unmet == ["f2 needs 3 DOF in space; finger f2 of fig6_minimal has 2 DOF, in the x-z plane"]
    assert yaskawa.feasible


def test_an_axis_set_to_one_constant_is_a_placement_two_constants_a_motion() -> None:
    once = api.loads(task_text("Support3(f1)/Support2(f2)", plane=None).replace(
        "state A {", "state A {\n    step one {\n        move f1 to (0 mm, 5 mm, 0 mm) speed 10 mm/s\n    }"))
    assert once.ok, once.render()
    assert program_needs(once.program)["f1"].driven == ()  # each axis only ever one position: placed once
    twice = api.loads(task_text("Support3(f1)/Support2(f2)", plane=None).replace(
        "state A {", "state A {\n    step one {\n        move f1 to (0 mm, 5 mm, 0 mm) speed 10 mm/s\n    }\n"
                     "    step two {\n        move f1 to (0 mm, 8 mm, 0 mm) speed 10 mm/s\n    }"))
    assert twice.ok, twice.render()
    assert program_needs(twice.program)["f1"].driven == ("y",)  # y to 5 mm, then to 8 mm


def test_a_moving_finger_follows_the_arm_that_carries_a_fixed_one() -> None:
    doc = api.load(REPO / "tasks" / "towel_picking.prim")
    f2 = requirements(doc).fingers["f2"]
    assert ("A.find_z", None, "f2 keeps its place along z while the arm carries f1") in reasons(f2)
    assert requirements(doc).arm  # move hand: the towel needs an arm


def test_force_sensing_and_force_follow_the_program() -> None:
    doc = api.load(DATA / "pinch.prim")
    req = requirements(doc)
    assert req.fingers["f1"].force_sensor and req.fingers["f2"].force_sensor
    assert req.fingers["f2"].max_force == 2.0
    profiles = load_profiles()
    for name in ("franka_hand", "robotiq_2f85", "allegro_v4", "leap"):
        (answer,) = feasibility_all(doc, [profiles[name]])
        assert not answer.feasible and any("needs a fingertip force sensor" in u for u in answer.unmet)
        _, diags = api.compile(doc, hand=name)
        assert [d.code for d in diags if d.is_error] == ["H002"]


def test_a_hand_too_weak_for_the_commanded_force_is_not_feasible() -> None:
    doc = api.load(REPO / "tasks" / "childproof_cap.prim")
    utah = load_profiles()["utah_mit"]
    weak = utah.model_copy(update={"fingers": tuple(f.model_copy(update={"max_force": 4.0}) for f in utah.fingers)})
    (answer,) = feasibility_all(doc, [weak])
    assert not answer.feasible
    assert "F1 needs a fingertip force of 6 N; finger index of utah_mit exerts at most 4 N" in answer.unmet
    _, diags = api.compile(doc, hand=weak)
    assert [d.code for d in diags if d.is_error] == ["H002"]


def _acquisition(program) -> dict[str, set[str]]:
    """Acquisition state -> the fingers it closes (a velocity on some axis)."""
    return {s.name: {f for f, row in s.fingers.items() if any(ap.velocity is not None for ap in row.values())}
            for s in program.states if s.role == "acquire"}


def test_the_fixed_finger_the_task_names_never_moves_in_acquisition() -> None:
    text = (DATA / "pinch.prim").read_text().replace("force = 2 N", "force = 2 N\n    fixed = f1")
    doc = api.loads(text)
    assert doc.ok, doc.render()
    assert _acquisition(doc.program) == {"hold.close": {"f2"}}
    assert not requirements(doc).fingers["f1"].driven  # so nothing drives f1 at all
    # Michelman's two-sided closing stays the default where neither side is fixed
    assert _acquisition(api.load(DATA / "pinch.prim").program) == {
        "hold.close": {"f1", "f2"}, "hold.close.f2": {"f2"}, "hold.close.f1": {"f1"}}
    assert _acquisition(api.load(REPO / "tasks" / "childproof_cap.prim").program)["grasp.close"] == {"F0", "F1"}


def test_a_finger_mapped_to_a_fixed_jaw_never_moves_in_acquisition() -> None:
    from primdsl.hands import Finger, HandProfile

    jaws = HandProfile(name="jaws", title="t", kind="gripper", source="t", finger=[
        Finger(name="fixed", dof=0, motion="fixed", sensing="tactile", source="t"),
        Finger(name="moving", joints=("j",), dof=1, motion="line", axis="y", sensing="tactile", source="t")])
    doc = api.load(DATA / "pinch.prim")
    (answer,) = feasibility_all(doc, [jaws])
    assert answer.mapping == {"f1": "fixed", "f2": "moving"}  # no arm needed: f1 is never carried
    program, diags = api.compile(doc, hand=jaws)
    assert not [d for d in diags if d.is_error], diags
    assert _acquisition(program) == {"hold.close": {"f2"}}
    assert _acquisition(doc.program)["hold.close"] == {"f1", "f2"}  # the hand-free program is unchanged
