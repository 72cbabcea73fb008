"""The trial runner on the towel stack: `tasks/towel_picking.prim` compiled and run on the
paper's four-fingered hand and on Fig. 6's minimal hand. Outcomes are asserted from the
physics (the top towel's rise, the fingers holding it, the lower towels' displacement);
the program's sensed values are checked against the scene's ground truth."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from primdsl.sim.run import plan, run_trial
from primdsl.sim.sweep import run_trials
from primdsl.sim.scenes import towel_kit
from primdsl.sim.scenes.towel import LIFT_SUCCESS, LOWER_TOLERANCE, TOWEL_TIPS

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "tasks" / "towel_picking.prim"
HANDS = {"fig6_minimal": ROOT / "hand_profiles" / "fig6_minimal.toml",
         "yaskawa_4f": ROOT / "hand_profiles" / "yaskawa_4f.toml"}
#: short stacks (3 or 4 towels) that between them cover thin and thick towels, the stack
#: near both ends of its x range and a high stack
SEEDS = {"fig6_minimal": (11, 34), "yaskawa_4f": (9, 27)}


def line_of(pattern: str) -> int:
    lines = TASK.read_text(encoding="utf-8").splitlines()
    return next(i for i, x in enumerate(lines, 1) if re.search(pattern, x))


@pytest.fixture(scope="module", params=sorted(HANDS))
def towel_plan(request):
    p = plan(TASK, HANDS[request.param])
    assert p.problem is None, p.message
    return p


def test_plan_maps_the_fingers(towel_plan):
    axes = {f.task: f.axes for f in towel_plan.spec.fingers}
    assert towel_plan.scene.name == "towel_stack"
    if towel_plan.hand == "fig6_minimal":  # Fig. 6: f1 fixed to the palm, f2 2 DOF in x-z
        assert axes == {"f1": (), "f2": ("x", "z")}
    else:
        assert axes == {"f1": ("x", "y", "z"), "f2": ("x", "y", "z")}
    assert all(f.force_sensing for f in towel_plan.spec.fingers)
    assert towel_plan.spec.arm_axes == ("x", "y", "z")


def test_seeded_trials_pick_the_top_towel(towel_plan):
    for seed in SEEDS[towel_plan.hand]:
        r = run_trial(towel_plan, seed)
        assert r.success, (towel_plan.hand, seed, r.failure, r.state, r.where, r.detail)
        assert r.program_failure is None and r.physics is None
        m = r.measures
        assert m["top_rise"] >= LIFT_SUCCESS and m["held"] == 1.0
        assert m["lower_moved_max"] < LOWER_TOLERANCE
        # the program went through the action states of Fig. 3 in order
        seen = [s for s in dict.fromkeys(mk.state.split(".")[0].split("->")[0] for mk in r.marks)]
        assert seen == ["A", "B", "C", "D", "E", "F"], seen
        # what it sensed is what is there (ground truth from the harness's marks)
        t = r.marks[0].truth
        assert r.values["z0"] - TOWEL_TIPS["f1"][0] == pytest.approx(t["top_z"], abs=1.5e-3)
        assert r.values["x0"] == pytest.approx(t["back_x"], abs=4e-3)  # wherever f2 met a fold
        assert r.values["gap_z"] == pytest.approx(t["top_gap_z"], abs=1.5e-3)


def test_a_stack_out_of_reach_is_a_classified_failure(towel_plan, monkeypatch):
    """The stack 40 cm further than the task believes: the probe never meets it."""
    monkeypatch.setattr(towel_kit, "PARAM_OVERRIDES", {"dx": 0.40})
    r = run_trial(towel_plan, 11)
    assert not r.success and r.failure == "stack_not_found"
    assert r.program_failure == "stack_not_found" and r.state == "A.probe"
    assert r.where.endswith(f"towel_picking.prim:{line_of(r'step probe')}:5"), r.where
    assert r.physics == "not_lifted" and r.measures["lower_moved_max"] < 1e-3


@pytest.fixture
def weak_grasp(tmp_path):
    """The task with a grasping force too small for the towel's weight."""
    text = TASK.read_text(encoding="utf-8")
    assert "param f_grasp = 3 N" in text
    path = tmp_path / "towel_picking.prim"
    path.write_text(text.replace("param f_grasp = 3 N", "param f_grasp = 0.6 N"), encoding="utf-8")
    return path


def test_a_towel_lost_on_the_lift_points_at_the_state(towel_plan, weak_grasp):
    """A weak pinch loses the towel during the lift: the physics says slipped_on_lift
    (whatever the program did next) and names the state it happened in."""
    p = plan(weak_grasp, HANDS[towel_plan.hand])
    r = run_trial(p, SEEDS[towel_plan.hand][0])
    assert not r.success and r.failure == "slipped_on_lift" and r.physics == "slipped_on_lift"
    assert r.measures["held"] == 0.0 and r.measures["top_rise"] < LIFT_SUCCESS
    m = re.search(r"(the towel was lost|the lift began) in (\S+) \((.*):(\d+):\d+\)", r.detail)
    assert m, r.detail
    assert m.group(2) in ("E->F", "F", "F.carry") and m.group(3).endswith("towel_picking.prim")


def test_fig4_plot(tmp_path):
    pytest.importorskip("matplotlib")
    from primdsl.sim.plot import save_plot
    from primdsl.sim.scenes.towel_kit import search_stroke

    p = plan(TASK, HANDS["fig6_minimal"])
    s = run_trials(p, SEEDS["fig6_minimal"][0], 1, record="first")
    stroke = search_stroke(s.results[0], p.program)
    assert stroke is not None and stroke["gaps"]
    assert stroke["gaps"][-1] == pytest.approx(s.results[0].values["gap_z"], abs=1e-9)
    out = save_plot(tmp_path / "fig4.png", s)
    assert out.exists() and out.stat().st_size > 10_000
