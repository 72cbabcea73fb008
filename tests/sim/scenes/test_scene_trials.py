"""Trials in the shipped data scenes (one each), and verdicts that read the physics: the
same task fails when the scene makes it impossible, whatever the program believes."""
from __future__ import annotations

from pathlib import Path

import pytest

from primdsl.sim import scenes
from primdsl.sim.run import plan, run_trial

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[3]
TASKS = ROOT / "tasks"
HANDS = ROOT / "hand_profiles"


@pytest.mark.parametrize("task,hand,scene", [("sheet.prim", "fig6_minimal", "sheet_on_table"),
                                             ("pinch_lift.prim", "yaskawa_4f", "box_pinch_lift"),
                                             ("peg_in_hole.prim", "yaskawa_4f", "peg_in_hole")])
def test_one_trial_in_each_shipped_scene_succeeds(task, hand, scene):
    p = plan(TASKS / task, HANDS / f"{hand}.toml")
    assert p.problem is None and p.scene.name == scene
    r = run_trial(p, 0)
    assert r.success, (r.failure, r.detail)
    assert r.physics is None and r.measures


def _variant(tmp_path: Path, scene: str, old: str, new: str) -> Path:
    text = (scenes.DATA_DIR / f"{scene}.toml").read_text(encoding="utf-8")
    assert old in text
    out = tmp_path / f"{scene}_variant.toml"
    out.write_text(text.replace(old, new), encoding="utf-8")
    return out


def test_a_box_fixed_to_the_table_is_not_lifted(tmp_path):
    glued = _variant(tmp_path, "box_pinch_lift", "free = true\n", "")
    p = plan(TASKS / "pinch_lift.prim", HANDS / "yaskawa_4f.toml", str(glued))
    assert p.problem is None, p.message
    r = run_trial(p, 0)
    assert not r.success and r.failure in ("not_lifted", "slipped")
    assert r.measures["rise(box)"] == pytest.approx(0.0, abs=1e-6)


def test_no_gap_under_the_sheet_no_finger_under_it(tmp_path):
    # the pad runs out past the sheet's near edge: nothing to slide under
    no_gap = _variant(tmp_path, "sheet_on_table", 'size = "150, 140, 4.8 mm"\npos = "100, 0, -0.9 mm"',
                      'size = "200, 140, 4.8 mm"\npos = "75, 0, -0.9 mm"')
    p = plan(TASKS / "sheet.prim", HANDS / "fig6_minimal.toml", str(no_gap))
    assert p.problem is None, p.message
    r = run_trial(p, 0)
    assert not r.success
    assert r.measures["position(f2).z"] > 0.0015  # on the pad, not under the sheet


def test_the_scene_is_the_same_for_the_same_seed_and_changes_with_it():
    k = scenes.kit("box_pinch_lift")
    a, b, c = k.make_scene(3), k.make_scene(3), k.make_scene(4)
    assert a.bodies["box"]["size"] == b.bodies["box"]["size"] != c.bodies["box"]["size"]
    lo, hi = 0.03, 0.045
    assert all(lo <= v <= hi for v in a.bodies["box"]["size"][:2])


def test_trials_of_a_scene_file_in_worker_processes_are_the_same(tmp_path):
    from primdsl.sim.sweep import run_trials

    copy = tmp_path / "box.toml"  # a file scene, not a registered one: the workers read it too
    copy.write_text((scenes.DATA_DIR / "box_pinch_lift.toml").read_text(encoding="utf-8"), encoding="utf-8")
    p = plan(TASKS / "pinch_lift.prim", HANDS / "yaskawa_4f.toml", str(copy))
    assert p.problem is None, p.message
    one = run_trials(p, 5, 2, jobs=1)
    two = run_trials(p, 5, 2, jobs=2)
    assert two.jobs == 2
    assert [(r.seed, r.success, r.sim_s, r.measures) for r in one.results] == \
        [(r.seed, r.success, r.sim_s, r.measures) for r in two.results]


def test_a_data_scene_s_hooks_run_once_a_period_with_the_same_outcome_as_every_step(monkeypatch):
    """`per_step_hooks = False`: one hook call a control period around one mj_step call of
    its four physics steps; the predicates that remember (``for``, ``ever``) are advanced
    at the same physics steps as when the hooks see every step, so the trial is the same."""
    from primdsl.sim.scenes.data import DataScene

    p = plan(TASKS / "pinch_lift.prim", HANDS / "yaskawa_4f.toml")
    calls, updates = [], []
    after, update = DataScene.after_step, DataScene._update

    def counting(self, model, data):
        calls.append(data.time)
        after(self, model, data)

    def noting(self, n, t):
        updates.append(t)
        update(self, n, t)

    monkeypatch.setattr(DataScene, "after_step", counting)
    monkeypatch.setattr(DataScene, "_update", noting)
    once = run_trial(p, 0)
    per_period, once_updates = len(calls), list(updates)
    calls.clear()
    updates.clear()
    monkeypatch.setattr(DataScene, "per_step_hooks", True)
    every = run_trial(p, 0)
    assert len(calls) == 4 * per_period  # 0.25 ms steps, 1 ms periods
    assert once_updates == updates and len(updates) > 100  # every 5 ms of simulated time, at the same steps
    assert once.success and (once.success, once.failure, once.measures, once.values, once.sim_s) == \
        (every.success, every.failure, every.measures, every.values, every.sim_s)
