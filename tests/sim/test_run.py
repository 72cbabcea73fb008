"""The trial runner on the child-proof cap: `tasks/childproof_cap.prim` compiled and run on
`hand_profiles/utah_mit.toml` in MuJoCo. Verdicts are asserted from the physics."""
from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from primdsl import api
from primdsl.backend import BackendFault
from primdsl.lower import program as P
from primdsl.runtime.interpreter import run_program
from primdsl.sim.run import plan, run_trial, wilson
from primdsl.sim.sweep import run_trials
from primdsl.sim.scenes import cap_kit
from primdsl.sim.scenes.cap import LIFT_SUCCESS, CapParams, CapScene, CapStage, sample_cap_params

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "tasks" / "childproof_cap.prim"
UTAH = ROOT / "hand_profiles" / "utah_mit.toml"


def short_seeds(k: int) -> list[int]:
    """The k seeds of 0..59 with the fewest turns to free (the shortest trials)."""
    return sorted(range(60), key=lambda s: sample_cap_params(s).turns_to_free)[:k]


def line_of(pattern: str) -> int:
    lines = TASK.read_text(encoding="utf-8").splitlines()
    return next(i for i, x in enumerate(lines, 1) if re.match(pattern, x))


@pytest.fixture(scope="module")
def cap_plan():
    p = plan(TASK, UTAH)
    assert p.problem is None, p.message
    return p


def test_plan_maps_thumb_and_index(cap_plan):
    assert cap_plan.mapping.mapping == {"F0": "thumb", "F1": "index"}
    assert cap_plan.scene.name == "childproof_bottle"
    assert [f.axes for f in cap_plan.spec.fingers] == [("x", "y", "z")] * 2
    assert all(f.force_sensing for f in cap_plan.spec.fingers)  # joint torque sensing
    assert cap_plan.spec.arm_axes == ()  # the Utah/MIT hand had no arm


def test_a_shipped_hand_is_taken_by_name(cap_plan):
    by_name = plan(TASK, "utah_mit")
    assert by_name.problem is None, by_name.message
    assert by_name.mapping.mapping == cap_plan.mapping.mapping and by_name.spec == cap_plan.spec
    assert plan(TASK, "no_such_hand").problem == "hand"


def test_seeded_trials_succeed_physically(cap_plan):
    seeds = short_seeds(2)
    for seed in seeds:
        r = run_trial(cap_plan, seed)
        assert r.success, (seed, r.failure, r.where, r.detail)
        assert r.physics is None and r.program_failure is None
        assert r.measures["cap_height"] >= LIFT_SUCCESS
        assert r.measures["touching_bodies"] >= 2
        # every lift test before the last said "threaded" on a threaded cap; the last
        # said "free" on a free cap
        *before, last = r.lift_tests
        assert last["free"] and last["stage"] == "free"
        assert all(not e["free"] and e["stage"] == "threaded" for e in before)
        assert r.sim_s > 1.0 and r.wall_s > 0 and r.physics_s > 0


def _lift_test_only(program: P.Program) -> P.Program:
    """The program with the lift test's exits sent to two end states, so a run ends at the
    first lift test with what it decided."""
    tests = cap_kit.lift_tests(program)
    assert list(tests) == ["test_free"]
    states = []
    for st in program.states:
        if st.name in tests:
            guards = tuple(dataclasses.replace(g, target="said_free" if g.target in tests[st.name] else "said_threaded",
                                               bound=None, on_exceed=None)
                           if g.kind == "exit" else g for g in st.guards)
            st = dataclasses.replace(st, guards=guards)
        states.append(st)
    extra = (P.PFailure(name="said_free"), P.PFailure(name="said_threaded"))
    return dataclasses.replace(program, states=tuple(states), failures=program.failures + extra)


@pytest.mark.parametrize("turns, said, stage", [(2.0, "said_threaded", CapStage.THREADED),
                                               (0.2, "said_free", CapStage.FREE)])
def test_lift_test_of_the_compiled_program(cap_plan, turns, said, stage):
    """Grasp, press-turn, regrasp, pull-turn, then the program's own lift test decides:
    threaded on a cap with 2 turns to go, free on one that came free in the pull-turn."""
    prog = _lift_test_only(cap_plan.program)
    scene = CapScene(CapParams(turns_to_free=turns, radius=0.016, force_noise=0.02))
    from primdsl.sim.backend import MujocoBackend

    be = MujocoBackend(scene, cap_kit.make_hand(cap_plan.spec), seed=7)
    assert [i.tip_flat for i in be.fingers() if i.name in ("F0", "F1")] == [("x",)] * 2  # pads along x: a straight roll
    r = run_program(prog, be, wall_limit=30.0)
    assert r.failure == said, (r.failure, r.state, r.message)
    assert scene.stage is stage  # ground truth at the decision (no step after it)
    f_free = cap_plan.program.params["f_free"]
    if stage is CapStage.THREADED:
        assert r.values["f_rise"] >= f_free + 0.5
    else:
        assert r.values["f_rise"] < f_free - 0.5
    assert r.values["radius"] == pytest.approx(0.016, abs=0.001)  # width(F0, F1) / 2


def test_loop_bound_too_small_is_classified():
    text = TASK.read_text(encoding="utf-8")
    assert "at most 16" in text
    doc = api.loads(text.replace("at most 16", "at most 1"), str(TASK))
    p = plan(doc, UTAH)
    assert p.problem is None, p.message
    r = run_trial(p, short_seeds(1)[0])
    assert not r.success and r.failure == "loop_bound_exceeded"
    assert r.state == "test_free"
    assert r.where == f"{TASK}:{line_of(r'state test_free ')}:1"
    assert len(r.lift_tests) == 1  # the second threaded test exceeded the bound


def test_infeasible_hands_get_a_report_not_a_run():
    for name in ("robotiq_2f85", "franka_hand"):
        p = plan(TASK, ROOT / "hand_profiles" / f"{name}.toml")
        assert p.problem == "infeasible" and p.program is None and p.spec is None
        assert p.mapping is not None and not p.mapping.feasible
        assert any("force sensor" in u for u in p.mapping.unmet)
        with pytest.raises(ValueError):
            run_trial(p, 0)


def test_a_blow_up_ends_the_trial_not_the_sweep(cap_plan, monkeypatch):
    from primdsl.sim.backend import MujocoBackend

    step = MujocoBackend.step

    def faulty(self):
        if self._steps >= 40:
            raise BackendFault("qacc is NaN (injected)", kind="simulation_unstable")
        step(self)

    monkeypatch.setattr(MujocoBackend, "step", faulty)
    s = run_trials(cap_plan, 3, 2, wall_limit=10.0)
    assert [r.failure for r in s.results] == ["simulation_unstable"] * 2
    assert [r.seed for r in s.results] == [3, 4]
    assert s.results[0].state == "grasp.close" and s.results[0].where.startswith(str(TASK))
    assert s.failures == {"simulation_unstable": 2}


def test_a_harness_error_is_a_classified_failure(cap_plan, monkeypatch):
    def broken(seed):
        raise RuntimeError("no bottle today")

    monkeypatch.setattr(cap_kit, "make_scene", broken)
    r = run_trial(cap_plan, 0)
    assert r.failure == "harness_error" and "no bottle today" in r.detail


def test_wilson():
    assert wilson(0, 0) == (0.0, 1.0)
    lo, hi = wilson(200, 200)
    assert lo == pytest.approx(0.98116, abs=1e-4) and hi == 1.0
    lo, hi = wilson(199, 200)
    assert lo == pytest.approx(0.97224, abs=1e-4) and hi == pytest.approx(0.99912, abs=1e-4)
    lo, hi = wilson(98, 100)
    assert lo < 0.98 < hi
