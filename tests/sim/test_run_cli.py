"""`primdsl run`: JSON shape, text output, trace and plot files, the feasibility report,
and the scene registry. Short trials: the cap task with a loop bound of 1 fails fast."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from primdsl.cli import main
from primdsl.sim import scenes
from primdsl.sim.hands import finger_axes, hand_spec, load_hand
from primdsl.sim.run import plan, wilson

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "tasks" / "childproof_cap.prim"
UTAH = str(ROOT / "hand_profiles" / "utah_mit.toml")


@pytest.fixture()
def bound1(tmp_path) -> Path:
    """The cap task with its regrasp loop bounded at 1: every trial fails at the 2nd test."""
    p = tmp_path / "cap_bound1.prim"
    p.write_text(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 1"), encoding="utf-8")
    return p


def test_json_shape(bound1, capsys):
    code = main(["run", str(bound1), "--hand", UTAH, "--seed", "3", "--trials", "2", "--format", "json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 1
    stable = ["task", "hand", "trials", "successes", "success_rate", "ci95", "failures",
              "wall_s_per_trial", "sim_s_per_trial", "results"]
    assert all(k in out for k in stable)
    assert out["task"] == "childproof_cap" and out["hand"] == "utah_mit" and out["scene"] == "childproof_bottle"
    assert out["trials"] == 2 and out["successes"] == 0 and out["success_rate"] == 0.0
    assert out["ci95"] == [round(x, 6) for x in wilson(0, 2)]
    assert out["failures"] == {"loop_bound_exceeded": 2}
    assert [r["seed"] for r in out["results"]] == [3, 4]  # trial i uses seed S+i
    import mujoco

    assert out["simulator"] == f"mujoco {mujoco.__version__}"  # results are quoted with their physics
    for r in out["results"]:
        assert {"seed", "success", "failure", "sim_s", "wall_s"} <= set(r)
        assert r["success"] is False and r["failure"] == "loop_bound_exceeded"
        assert r["state"] == "test_free" and r["where"].startswith(str(bound1) + ":")
        assert isinstance(r["sim_s"], float) and r["sim_s"] > 0 and r["wall_s"] > 0
    assert out["sim_s_per_trial"] > 0 and out["wall_s_per_trial"] > 0


def test_text_trace_and_plot(bound1, tmp_path, capsys):
    trace, fig = tmp_path / "t.jsonl", tmp_path / "fig.png"
    code = main(["run", str(bound1), "--hand", UTAH, "--seed", "5", "--trace", str(trace), "--plot", str(fig)])
    text = capsys.readouterr().out
    assert code == 1
    assert "FAILED" in text and "loop_bound_exceeded at test_free" in text
    assert "successes 0/1" in text and "failures: loop_bound_exceeded 1 (seed 5)" in text
    rows = [json.loads(x) for x in trace.read_text(encoding="utf-8").splitlines()]
    assert len(rows) > 1000 and rows[0]["seed"] == 5
    assert {"t", "state", "F0", "F1"} <= set(rows[0]) and set(rows[0]["F0"]) == {"p", "f", "m"}
    assert [r["t"] for r in rows[:3]] == pytest.approx([0.001, 0.002, 0.003])
    assert fig.stat().st_size > 10_000


def test_infeasible_hand_report(capsys):
    code = main(["run", str(TASK), "--hand", str(ROOT / "hand_profiles" / "robotiq_2f85.toml")])
    out = capsys.readouterr().out
    assert code == 1
    assert "not feasible on robotiq_2f85" in out and "no simulation was run" in out
    assert "F0 needs a fingertip force sensor" in out


def test_infeasible_report_imports_no_physics():
    code = ("import sys; from primdsl.cli import main; "
            f"rc = main(['run', {str(TASK)!r}, '--hand', {str(ROOT / 'hand_profiles' / 'franka_hand.toml')!r}, "
            "'--format', 'json']); "
            "assert rc == 1; assert not {'mujoco', 'numpy', 'matplotlib'} & set(sys.modules), sys.modules.keys()")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, cwd=ROOT)


def test_unknown_scene_is_a_usage_error(capsys):
    assert main(["run", str(TASK), "--hand", UTAH, "--scene", "kitchen_sink"]) == 2
    assert "unknown scene 'kitchen_sink'" in capsys.readouterr().err


def test_scene_registry_names():
    assert scenes.find("childproof_bottle").name == "childproof_bottle"
    assert scenes.find("childproof_cap").name == "childproof_bottle"  # the task's name
    assert scenes.find("Towel_Stack").name == "towel_stack"
    assert scenes.find("towel").name == "towel_stack"  # TowelScene.name
    assert scenes.find("nowhere") is None
    assert scenes.names()[:2] == ["childproof_bottle", "towel_stack"]  # then the shipped scene files
    assert {"sheet_on_table", "box_pinch_lift", "peg_in_hole"} <= set(scenes.names())
    for name in scenes.names():
        k = scenes.kit(name)
        assert k.NAME == name and callable(k.make_scene) and callable(k.judge)


def test_hand_specs_follow_the_profile():
    fig6 = load_hand(ROOT / "hand_profiles" / "fig6_minimal.toml")
    spec = hand_spec(fig6, {"f1": "f1", "f2": "f2"}, ["f1", "f2"])
    assert [f.axes for f in spec.fingers] == [(), ("x", "z")]  # fixed on the palm; x-z plane
    assert spec.arm_axes == ("x", "y", "z") and spec.unused == ()
    utah = load_hand(UTAH)
    spec = hand_spec(utah, {"F0": "thumb", "F1": "index"}, ["F0", "F1"])
    assert [u.hand_finger for u in spec.unused] == ["middle", "ring"]
    assert finger_axes(utah.finger("thumb")) == ("x", "y", "z")
    with pytest.raises(ValueError):
        hand_spec(utah, {"F0": "thumb", "F1": "thumb"}, ["F0", "F1"])


def test_towel_plan_and_hand_build():
    """The towel task plugs into the same runner (its kit is provisional)."""
    p = plan(ROOT / "tasks" / "towel_picking.prim", ROOT / "hand_profiles" / "fig6_minimal.toml")
    assert p.problem is None, p.message
    assert p.scene.name == "towel_stack"
    hand = scenes.kit("towel_stack").make_hand(p.spec)
    assert [f.axes for f in hand.fingers] == [(), ("x", "z")]
