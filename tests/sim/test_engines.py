"""Engines: the same seeds give the same per-trial outcomes on the local engine and on a
local Ray of 2 CPUs; a missing extra (ray, optuna) is a one-line install hint and exit 2;
without rich the tables are plain lines and there is no bar; the trial runner does not
import the engines or the sweep back."""
from __future__ import annotations

import ast
import builtins
import io
import json
import sys
from pathlib import Path

import pytest

from primdsl.cli import main
from primdsl.sim.run import plan

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "tasks" / "childproof_cap.prim"
UTAH = str(ROOT / "hand_profiles" / "utah_mit.toml")
TIMING = {"wall_s", "physics_s", "run_s"}


def same(r) -> dict:
    return {k: v for k, v in r.to_dict().items() if k not in TIMING}


def _hooked(engine, tmp_path, hard_limit: float) -> dict:
    """Seeds 0-5 of the cap task (its loop bounded at 2) on `engine` with 2 workers, the
    hooks of `test_sweep.HOOK` installed in each: seed 0's worker dies, seed 1's hangs,
    seed 2 blows up. The worker that runs seed 0 holds a second job waiting behind it."""
    import textwrap

    from primdsl import api
    from primdsl.sim.engines import Job, open_engine, spec_of
    from test_sweep import HOOK

    p = plan(api.loads(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 2"), str(TASK)), UTAH)
    (tmp_path / "sweep_hooks.py").write_text(textwrap.dedent(HOOK), encoding="utf-8")
    sys.path.insert(0, str(tmp_path))
    got: dict = {}
    try:
        spec = spec_of(p, None, init="sweep_hooks:install", wall_limit=30.0)
        with open_engine(engine, 2, hard_limit=hard_limit) as eng:
            eng.run([Job(s, spec, s) for s in range(6)], lambda job, r: got.__setitem__(job.seed, r))
            requeued = eng.requeued
    finally:
        sys.path.remove(str(tmp_path))
    assert sorted(got) == list(range(6))  # every seed exactly once
    assert requeued >= 1  # the job behind seed 0 ran again on another worker
    return got


def _assert_hooked(got: dict, died: str) -> None:
    assert got[0].failure == "harness_error" and died in got[0].detail
    assert got[1].failure == "wall_limit" and "killed" in got[1].detail
    assert got[2].failure == "simulation_unstable"
    assert all(got[s].failure == "loop_bound_exceeded" for s in (3, 4, 5))


def test_a_job_waiting_behind_a_dead_or_killed_worker_runs_again(tmp_path):
    """Local engine: a worker holds a second job while there are more jobs than workers;
    when its trial kills it (or it hangs and is killed), that job runs on another."""
    _assert_hooked(_hooked("local", tmp_path, 4.0), "died (exit code 3)")


def test_ray_gives_the_local_engines_outcomes_and_nothing_ends_its_sweep(tmp_path):
    """On one local Ray of 2 CPUs: the local engine's outcomes seed by seed; then a dead
    actor, a hung one (killed at the hard limit) and a blow-up are each their trial's
    classified failure, the job waiting behind them runs again, and the other trials run."""
    ray = pytest.importorskip("ray")
    from primdsl import api
    from primdsl.sim.faults import get_profile
    from primdsl.sim.sweep import run_trials

    p = plan(api.loads(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 2"), str(TASK)), UTAH)
    faults = get_profile("default")
    local = run_trials(p, 5, 4, faults=faults, jobs=2)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    try:
        on_ray = run_trials(p, 5, 4, faults=faults, jobs=2, engine="ray")
        assert on_ray.engine == "ray" and on_ray.jobs == 2
        assert [r.seed for r in on_ray.results] == [5, 6, 7, 8]
        assert [same(r) for r in on_ray.results] == [same(r) for r in local.results]
        assert len({r.sim_s for r in local.results}) > 1  # the seeds do differ
        got = _hooked("ray", tmp_path, 6.0)
    finally:
        ray.shutdown()
    _assert_hooked(got, "actor died")


def _without(monkeypatch, *names: str) -> None:
    real = builtins.__import__

    def fake(name, *a, **kw):
        if name.split(".")[0] in names:
            raise ImportError(f"No module named {name!r}")
        return real(name, *a, **kw)

    monkeypatch.setattr(builtins, "__import__", fake)


@pytest.mark.parametrize("argv,hint", [
    (["run", str(TASK), "--hand", UTAH, "--engine", "ray"], "pip install 'primdsl[ray]'"),
    (["sweep", str(TASK), "--hand", UTAH, "--engine", "ray", "--param", "f_grasp=2 N..3 N:2"], "pip install 'primdsl[ray]'"),
    (["tune", str(TASK), "--hand", UTAH, "--param", "f_grasp=2 N..3 N", "--budget", "2", "--trials", "1"],
     "pip install 'primdsl[tune]'"),
])
def test_a_missing_extra_is_a_one_line_hint(argv, hint, monkeypatch, capsys):
    _without(monkeypatch, "ray", "optuna")
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert hint in err and len(err.strip().splitlines()) == 1, err


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_tables_and_the_bar_with_and_without_rich(monkeypatch):
    from primdsl.cli import term

    rows = [("success", "3", "75.0 %"), ("timeout", "1", "25.0 %")]
    pytest.importorskip("rich")
    fancy = term.table(("outcome", "trials", "share"), rows, right=(1, 2))
    assert fancy.splitlines()[0].split() == ["outcome", "trials", "share"]
    assert fancy.splitlines()[-1].split() == ["timeout", "1", "25.0", "%"]
    err = _Tty()
    monkeypatch.setattr(sys, "stderr", err)
    with term.Bar(4, enabled=True) as bar:
        assert bar.drawn
        bar.advance(True)
        bar.advance(False)
    assert bar.failed == 1
    assert "2/4" in err.getvalue() or "failed" in err.getvalue()
    with term.Bar(4, enabled=False) as bar:
        assert not bar.drawn
    _without(monkeypatch, "rich")
    assert term.table(("outcome", "trials", "share"), rows) == (
        "  outcome  trials  share\n  success  3  75.0 %\n  timeout  1  25.0 %")
    with term.Bar(4, enabled=True) as bar:
        assert not bar.drawn  # a terminal, but no rich: plain lines


def test_run_without_rich_is_plain(monkeypatch, tmp_path, capsys):
    _without(monkeypatch, "rich")
    task = tmp_path / "cap_bound1.prim"
    task.write_text(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 1"), encoding="utf-8")
    assert main(["run", str(task), "--hand", UTAH, "--trials", "1", "-q"]) == 1
    out = capsys.readouterr()
    assert "  outcome  trials  share  seeds  where (most often)" in out.out and "Traceback" not in out.err


def _imports(path: Path) -> set[str]:
    """Every module a file imports (function-level imports included)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                pkg = path.relative_to(ROOT).with_suffix("").parts[:-node.level]
                base = ".".join((*pkg, base)) if base else ".".join(pkg)
            found.add(base)
            found |= {f"{base}.{a.name}" for a in node.names}
    return found


def test_the_trial_runner_does_not_import_engines_or_sweeps():
    sim = ROOT / "primdsl" / "sim"
    run = _imports(sim / "run.py")
    assert not any(m.startswith(("primdsl.sim.engines", "primdsl.sim.sweep", "primdsl.cli")) for m in run), run
    for f in (sim / "engines").glob("*.py"):
        assert not any(m.startswith(("primdsl.sim.sweep", "primdsl.cli")) for m in _imports(f)), f


def test_run_json_names_its_engine(tmp_path, capsys):
    task = tmp_path / "cap_bound1.prim"
    task.write_text(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 1"), encoding="utf-8")
    assert main(["run", str(task), "--hand", UTAH, "--set", "f_grasp=7 N", "--format", "json"]) == 1
    d = json.loads(capsys.readouterr().out)
    assert d["engine"] == "local" and d["set"] == ["f_grasp=7 N"] and d["results"][0]["failure"]
