"""Trial sweeps: ``--jobs K`` gives the same results as one job, nothing ends a sweep
early (a hung worker is killed, a dead one replaced, a blow-up is the trial's failure),
``--out DIR`` writes per-trial JSON lines, the summary and plots, the progress bar is drawn
on a terminal only, and recording a trial does not change it. On the cap task."""
from __future__ import annotations

import json
import re
import sys
import textwrap
from pathlib import Path

import pytest

from primdsl.cli import main
from primdsl.sim.faults import get_profile
from primdsl.sim.run import plan, run_trial
from primdsl.sim.scenes.cap import sample_cap_params
from primdsl.sim.sweep import run_trials

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "tasks" / "childproof_cap.prim"
UTAH = str(ROOT / "hand_profiles" / "utah_mit.toml")
TIMING = {"wall_s", "physics_s", "run_s"}


def same(r) -> dict:
    """A trial's result without its wall times."""
    return {k: v for k, v in r.to_dict().items() if k not in TIMING}


@pytest.fixture(scope="module")
def cap_plan():
    p = plan(TASK, UTAH)
    assert p.problem is None, p.message
    return p


@pytest.fixture()
def bound1(tmp_path) -> Path:
    """The cap task with its regrasp loop bounded at 1: a trial fails fast at the 2nd test."""
    p = tmp_path / "cap_bound1.prim"
    p.write_text(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 1"), encoding="utf-8")
    return p


def test_two_jobs_give_the_same_results_as_one(cap_plan):
    faults = get_profile("default")
    s0 = min(range(100), key=lambda s: sample_cap_params(s).turns_to_free + sample_cap_params(s + 1).turns_to_free)
    one = run_trials(cap_plan, s0, 2, faults=faults)
    seen = []
    two = run_trials(cap_plan, s0, 2, faults=faults, jobs=2, on_trial=lambda i, r: seen.append(i))
    assert two.jobs == 2 and one.jobs == 1 and sorted(seen) == [0, 1]
    assert [r.seed for r in two.results] == [s0, s0 + 1]
    assert all(r.success for r in one.results)
    assert [same(r) for r in one.results] == [same(r) for r in two.results]
    assert one.to_dict(trials=False)["successes"] == two.to_dict(trials=False)["successes"]


def test_recording_a_trial_does_not_change_it(cap_plan):
    a, b = run_trial(cap_plan, 1), run_trial(cap_plan, 1, record=True)
    assert same(a) == same(b) and b.series is not None and a.series is None
    assert len(b.series["t"]) == len(b.series["force"]["F0"]) > 1000


HOOK = '''
import os, time
from primdsl.backend import BackendFault
from primdsl.sim.backend import MujocoBackend

def install():
    init, step = MujocoBackend.__init__, MujocoBackend.step

    def new_init(self, scene, hand, seed, *a, **kw):
        init(self, scene, hand, seed, *a, **kw)
        self.test_seed = seed

    def new_step(self):
        if self._steps >= 30:
            if self.test_seed == 0:
                os._exit(3)  # the worker dies (as in a crash in C)
            if self.test_seed == 1:
                time.sleep(3600)  # the worker hangs
            if self.test_seed == 2:
                raise BackendFault("qacc is NaN (injected)", kind="simulation_unstable")
        step(self)

    MujocoBackend.__init__, MujocoBackend.step = new_init, new_step
'''


def test_nothing_ends_the_sweep(bound1, tmp_path):
    """Seed 0's worker dies, seed 1's hangs (killed at the hard limit), seed 2 blows up,
    seed 3 runs: four classified results, in seed order."""
    (tmp_path / "sweep_hooks.py").write_text(textwrap.dedent(HOOK), encoding="utf-8")
    sys.path.insert(0, str(tmp_path))
    try:
        p = plan(bound1, UTAH)
        out = run_trials(p, 0, 4, jobs=2, init="sweep_hooks:install", hard_limit=4.0, wall_limit=30.0).results
    finally:
        sys.path.remove(str(tmp_path))
    assert [r.seed for r in out] == [0, 1, 2, 3]
    assert out[0].failure == "harness_error" and "died (exit code 3)" in out[0].detail
    assert out[1].failure == "wall_limit" and "killed" in out[1].detail
    assert out[2].failure == "simulation_unstable" and out[2].state == "grasp.close"
    assert out[3].failure == "loop_bound_exceeded" and out[3].where.startswith(str(bound1))


def test_cli_jobs_out_dir_and_table(bound1, tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["run", str(bound1), "--hand", UTAH, "--seed", "4", "--trials", "2", "--jobs", "2",
                 "--out", str(out), "-q"])
    text, err = capsys.readouterr()
    assert code == 1
    assert "2 jobs" in text and "throughput: 2 trials in" in text
    assert re.search(r"outcome\s+trials\s+share\s+seeds\s+where", text)
    assert re.search(r"loop_bound_exceeded\s+2\s+100.0 %\s+4, 5\s+test_free \(.*cap_bound1.prim:\d+:1\)", text)
    assert "\r[" not in err  # stderr is not a terminal here: no progress bar
    rows = [json.loads(x) for x in (out / "trials.jsonl").read_text(encoding="utf-8").splitlines()]
    assert [r["seed"] for r in rows] == [4, 5] and all(r["failure"] == "loop_bound_exceeded" for r in rows)
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["trials"] == 2 and summary["jobs"] == 2 and "results" not in summary
    assert "outcome" in (out / "summary.txt").read_text(encoding="utf-8")
    pytest.importorskip("matplotlib")
    assert (out / "childproof_bottle.png").stat().st_size > 10_000 and (out / "sweep.png").stat().st_size > 10_000


def test_unknown_fault_profile_is_a_usage_error(capsys):
    assert main(["run", str(TASK), "--hand", UTAH, "--faults", "gentle"]) == 2
    assert "unknown fault profile 'gentle'" in capsys.readouterr().err


def test_every_state_of_both_programs_can_time_out():
    """No state waits forever: each has a timeout target (a failure state), and a state
    without its own timeout gets the interpreter's (twice its longest move + 2 s, or
    DEFAULT_TIMEOUT)."""
    from primdsl.runtime.interpreter import DEFAULT_TIMEOUT

    assert 0 < DEFAULT_TIMEOUT < 60
    for task, hand in (("childproof_cap", "utah_mit"), ("towel_picking", "fig6_minimal")):
        p = plan(ROOT / "tasks" / f"{task}.prim", ROOT / "hand_profiles" / f"{hand}.toml")
        failures = {f.name for f in p.program.failures}
        for st in p.program.states:
            assert st.timeout_target in failures, (task, st.name, st.timeout_target)
            assert st.timeout is None or 0 < st.timeout < 60
