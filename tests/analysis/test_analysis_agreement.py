"""report, compile and run agree, over every shipped task and every test task, on every shipped
profile and every small MJCF model: report feasible <=> `compile --hand` has no error <=>
`run` does not refuse; every feasible pair with a scene starts in simulation with every axis
the program drives present in the rig, and changes state."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import pytest

from primdsl import api
from primdsl.analysis import report, requirements
from primdsl.analysis.matching import resolve_hand
from primdsl.analysis.needs import hand_moves
from primdsl.hands import ProfileError, import_mjcf, load_profiles

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"
TASKS = sorted((REPO / "tasks").glob("*.prim")) + [
    DATA / "tasks" / name for name in ("peg_raster.prim", "towel_stroke_y.prim", "pinch.prim")]
MODELS = sorted((DATA / "mjcf").glob("*.xml")) + sorted((REPO / "tests" / "hands" / "fixtures").glob("*.xml"))


def _hands() -> list[str]:
    names = list(load_profiles())
    for model in MODELS:
        try:
            import_mjcf(model)
        except ProfileError:  # not a hand (the importer's own tests say which)
            continue
        if "defaults" not in model.name:
            names.append(str(model))
    return names


HANDS = _hands()
PROFILES = {hand: resolve_hand(hand) for hand in HANDS}  # imported once; `run` is given the names


@lru_cache(maxsize=None)
def _doc(task: Path):
    doc = api.load(task)
    assert doc.ok, doc.render()
    return doc


@pytest.mark.parametrize("task", TASKS, ids=lambda p: p.stem)
def test_report_compile_and_run_agree(task: Path) -> None:
    from primdsl.sim.run import plan

    doc = _doc(task)
    answers = report(doc, list(PROFILES.values())).feasibility
    assert len(answers) == len(HANDS)
    for hand, answer in zip(HANDS, answers):
        program, diags = api.compile(doc, hand=PROFILES[hand])
        errors = [d for d in diags if d.is_error]
        assert answer.feasible == (not errors), (hand, answer.unmet, [d.message for d in errors])
        if not answer.feasible:
            assert program is None and [d.code for d in errors] == ["H002"]
        refused = plan(doc, hand).problem
        assert (refused not in ("infeasible", "program")) == answer.feasible, (hand, refused)


def _feasible_with_a_scene() -> list[tuple[Path, str]]:
    pairs = []
    for task in TASKS:
        doc = _doc(task)
        if doc.task.scene is None:
            continue
        pairs += [(task, f.hand if f.hand in load_profiles() else hand)
                  for hand, f in zip(HANDS, report(doc, list(PROFILES.values())).feasibility) if f.feasible]
    return pairs


PAIRS = _feasible_with_a_scene()


def test_the_pairs_include_the_papers_hands_and_the_model_with_a_one_dof_finger() -> None:
    got = {(t.stem, Path(h).stem) for t, h in PAIRS}
    assert {("towel_picking", "fig6_minimal"), ("towel_picking", "yaskawa_4f"), ("childproof_cap", "utah_mit"),
            ("towel_picking", "one_dof_finger_thumb"), ("towel_stroke_y", "yaskawa_4f")} <= got


@pytest.mark.parametrize(("task", "hand"), PAIRS, ids=[f"{t.stem}-{Path(h).stem}" for t, h in PAIRS])
def test_a_feasible_pair_runs_with_every_driven_axis_in_the_rig(task: Path, hand: str) -> None:
    from primdsl.backend import HAND
    from primdsl.sim.backend import MujocoBackend
    from primdsl.sim.run import plan, run_trial
    from primdsl.sim.scenes import kit

    doc = _doc(task)
    p = plan(doc, hand, rig=True)  # the rig: what the mapping promised (an MJCF hand would run articulated)
    assert p.problem is None, p.message
    need = requirements(doc)
    k = kit(p.scene.name)
    backend = MujocoBackend(k.make_scene(0), k.make_hand(p.spec), 0)
    offered = {info.name: set(info.axes) for info in backend.fingers()}
    for finger in p.program.fingers:
        driven = set(p.mapping.requirements.fingers[finger].driven or ())
        assert driven <= offered[finger], (finger, driven, offered[finger])
    moved = {axis for _, axis, _ in hand_moves(p.program)}
    assert need.arm == bool(moved)
    assert moved <= offered.get(HAND, set())
    trial = run_trial(p, 0, max_time=2.0)
    assert trial.failure != "harness_error", trial.detail
    assert trial.failure not in ("stack_not_found", "touch_failed"), (trial.failure, trial.state)
    assert len(trial.entered) >= 3, trial.entered
