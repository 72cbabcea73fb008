"""Nothing finished is lost: ``run --out DIR`` journals each trial as it finishes, Ctrl-C
keeps what finished (exit 130), ``--resume`` after a SIGKILL of the whole process group
runs every seed exactly once with the outcomes of an uninterrupted run, and an ``--out``
of another run is refused. On the cap task with its regrasp loop bounded at 1 (fast)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from primdsl.cli import main
from primdsl.sim.faults import get_profile
from primdsl.sim.run import plan
from primdsl.sim.sweep import JOURNAL, Journal, identity, run_trials

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "tasks" / "childproof_cap.prim"
UTAH = str(ROOT / "hand_profiles" / "utah_mit.toml")
TIMING = {"wall_s", "physics_s", "run_s"}
N = 8


def same(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in TIMING}


@pytest.fixture(scope="module")
def bound1(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("task") / "cap_bound1.prim"
    p.write_text(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 1"), encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def baseline(bound1) -> list[dict]:
    """The uninterrupted run, in this process."""
    s = run_trials(plan(bound1, UTAH), 0, N, faults=get_profile("default"))
    return [r.to_dict() for r in s.results]


def _start(bound1: Path, out: Path) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "primdsl", "run", str(bound1), "--hand", UTAH, "--trials", str(N), "--jobs", "2",
           "--faults", "default", "--out", str(out), "-q"]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            cwd=ROOT)


def _wait_rows(path: Path, k: int, proc: subprocess.Popen, limit: float = 90.0) -> int:
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        if path.exists():
            n = path.read_text(encoding="utf-8").count("\n")
            if n >= k:
                return n
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError(f"no {k} trials journalled in {limit} s")


def _rows(out: Path) -> list[dict]:
    return [json.loads(x) for x in (out / JOURNAL).read_text(encoding="utf-8").splitlines()]


def test_sigkill_of_the_process_group_then_resume(bound1, baseline, tmp_path, capsys):
    out = tmp_path / "out"
    proc = _start(bound1, out)
    try:
        got = _wait_rows(out / JOURNAL, 2, proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(10)
    assert 2 <= got < N  # killed mid-run, with finished trials on disk
    before = _rows(out)
    assert len({r["seed"] for r in before}) == len(before)
    code = main(["run", str(bound1), "--hand", UTAH, "--trials", str(N), "--jobs", "2", "--faults", "default",
                 "--out", str(out), "--resume", "-q"])
    text = capsys.readouterr().out
    assert code == 1  # every trial fails its bounded loop
    assert f"resumed: {len(before)} trials read back from the journal, {N - len(before)} run now" in text
    rows = _rows(out)
    assert [r["seed"] for r in rows] == list(range(N))  # every seed exactly once, in seed order
    assert [same(r) for r in rows] == [same(r) for r in baseline]
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["trials"] == N and summary["resumed"] == len(before) and not summary["interrupted"]


def test_ctrl_c_writes_what_finished(bound1, baseline, tmp_path):
    out = tmp_path / "out"
    proc = _start(bound1, out)
    try:
        _wait_rows(out / JOURNAL, 2, proc)
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C sends
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and f"trials finished; continue with --resume --out {out}" in stderr
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    rows = _rows(out)
    assert summary["interrupted"] and summary["trials"] == len(rows) >= 2
    assert f"interrupted: {len(rows)} of {N} trials finished" in stdout
    by_seed = {r["seed"]: r for r in baseline}
    assert all(same(r) == same(by_seed[r["seed"]]) for r in rows)


def test_a_cut_line_is_dropped_and_another_run_refused(bound1, tmp_path, capsys):
    p = plan(bound1, UTAH)
    out = tmp_path / "out"
    ident = identity(p, None, {"wall_limit": 60.0}, kind="run")
    j = Journal(out, ident, resume=False)
    j.close()
    (out / JOURNAL).write_text('{"seed": 0, "success": false, "failure": "x", "sim_s": 1.0, "wall_s": 1.0}\n{"seed": 1, "succ',
                               encoding="utf-8")
    again = Journal(out, ident, resume=True)
    again.close()
    assert [r["seed"] for r in again.rows] == [0] and (out / JOURNAL).read_text(encoding="utf-8").endswith("}\n")
    # without --resume, with other faults, with another --set: refused before any trial
    for extra, words in (([], "give --resume"), (["--resume", "--faults", "default"], "differs in the fault profile"),
                         (["--resume", "--set", "f_grasp=7 N"], "differs in the --set values")):
        code = main(["run", str(bound1), "--hand", UTAH, "--trials", "2", "--out", str(out), *extra])
        err = capsys.readouterr().err
        assert code == 2 and words in err and len(err.strip().splitlines()) == 1, err
    assert (out / JOURNAL).read_text(encoding="utf-8").count("\n") == 1


def test_resuming_fewer_seeds_keeps_the_others(bound1, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(bound1), "--hand", UTAH, "--trials", "3", "--out", str(out), "-q"]) == 1
    assert main(["run", str(bound1), "--hand", UTAH, "--trials", "2", "--out", str(out), "-q", "--resume"]) == 1
    assert "resumed: 2 trials read back from the journal, 0 run now" in capsys.readouterr().out
    assert [r["seed"] for r in _rows(out)] == [0, 1, 2]
