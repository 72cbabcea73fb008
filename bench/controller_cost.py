"""The controller's own cost per tick, without the physics and nearly without noise.

    python bench/controller_cost.py [cap|towel|sheet|pinch|peg ...] [--seed 0] [--reps 20] [--profile OUT.txt]

Records one episode of the compiled task (childproof_cap on utah_mit, towel_picking on
fig6_minimal by default; the data scenes' tasks of bench/scenes.py by name), keeping
after every mj_step call what the controller can read of the state
(time, sensordata, geom_xpos, qpos, qvel); then runs `run_program` again `reps` times
with mj_step replaced by copying the recorded state in and the scene's per-step hooks
left out, so the episode takes the same path tick by tick while the physics costs only
the copy. It times the copy alone the same way and prints, per tick (us): the run, the
copy, and their difference (the interpreter and the backend's Python), best of `reps`,
in CPU time of the thread (`time.thread_time`: other processes' time on the core is not
counted, though their effect on caches is).
An episode lasts about 0.1 s of wall time this way, so the best of a few repeats is
stable on a loaded machine where a full run/replay pair (`bench/replay.py`) is not.

``--profile`` writes a cProfile of one such episode per task (sorted by own time).

For numbers that do not move with the machine's load, count instructions instead of
time: ``--states DIR`` keeps the recorded states (recorded once, read back after) and
``--only N`` runs just N episodes on them and prints nothing else, so that

    valgrind --tool=cachegrind --cache-sim=no python bench/controller_cost.py towel --states S --only 1
    valgrind --tool=cachegrind --cache-sim=no python bench/controller_cost.py towel --states S --only 3

differ by the instructions of two episodes (``I refs``; divide by 2 and the ticks; run
with PYTHONHASHSEED=0; runs of the same code still differ by a few per cent: take the
mean of several). ``--only N --copy`` counts the copy alone the same way.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import os
import pickle
import pstats
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

import replay  # noqa: E402

TASKS = {"cap": ("childproof_cap", "utah_mit"), "towel": ("towel_picking", "fig6_minimal"),
         # the data scenes (bench/scenes.py): 0.25 ms physics steps, four a control period
         "sheet": ("sheet", "fig6_minimal"), "pinch": ("pinch_lift", "yaskawa_4f"), "peg": ("peg_in_hole", "yaskawa_4f")}
DEFAULT = ("cap", "towel")


def record(p, seed: int):
    """Run the episode once with the real physics; the state after every step."""
    import mujoco

    from primdsl.runtime.interpreter import run_program

    be = replay.backend(p, seed)
    d = be.data
    rows: list = []
    orig_after = be.scene.after_step

    def after(m, dd) -> None:
        orig_after(m, dd)
        rows.append((dd.time, dd.sensordata.copy(), dd.geom_xpos.copy(), dd.qpos.copy(), dd.qvel.copy()))

    be.scene.after_step = after  # type: ignore[method-assign]
    r = run_program(p.program, be, wall_limit=120.0)
    del mujoco, d
    return r, rows


class _Fake:
    """mj_step replaced: the next recorded state copied into the data."""

    def __init__(self, rows: list) -> None:
        self.rows, self.i = rows, 0

    def __call__(self, m, d, nstep: int = 1) -> None:  # the state after the call's steps
        t, s, g, q, v = self.rows[self.i]
        self.i += 1
        d.time = t
        d.sensordata[:] = s
        d.geom_xpos[:] = g
        d.qpos[:] = q
        d.qvel[:] = v


def _fake_backend(p, seed: int, rows: list):
    be = replay.backend(p, seed)
    be.scene.before_step = be.scene.after_step = lambda m, d: None  # type: ignore[method-assign]
    return be


def controller(p, seed: int, rows: list, ticks: int, profile: cProfile.Profile | None = None) -> float:
    """CPU seconds of this thread in one run_program on the fake physics."""
    import mujoco

    from primdsl.runtime.interpreter import run_program

    be = _fake_backend(p, seed, rows)
    real = mujoco.mj_step
    mujoco.mj_step = _Fake(rows)
    try:
        if profile is not None:
            profile.enable()
        t0 = time.thread_time()
        r = run_program(p.program, be, wall_limit=120.0)
        cpu = time.thread_time() - t0
        if profile is not None:
            profile.disable()
    finally:
        mujoco.mj_step = real
    if r.ticks != ticks:
        raise SystemExit(f"the fake episode took {r.ticks} ticks, the real one {ticks}: not the same path")
    return cpu


def copy_only(p, seed: int, rows: list) -> float:
    """CPU seconds of the copies alone, as the fake step does them."""
    be = _fake_backend(p, seed, rows)
    m, d = be.model, be.data
    fake = _Fake(rows)
    t0 = time.thread_time()
    for _ in range(len(rows)):
        fake(m, d)
    return time.thread_time() - t0


def recorded(which: str, seed: int, states: Path | None):
    """The plan, the recorded episode's ticks and success, and its states (from `states`
    if recorded there before, else recorded now and kept there)."""
    from primdsl.sim.run import plan

    task, hand = TASKS[which]
    p = plan(ROOT / "tasks" / f"{task}.prim", ROOT / "hand_profiles" / f"{hand}.toml")
    path = None if states is None else states / f"{which}.seed{seed}.pkl"
    if path is not None and path.exists():
        ticks, success, rows = pickle.loads(path.read_bytes())
        return p, ticks, success, rows
    r, rows = record(p, seed)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(pickle.dumps((r.ticks, r.success, rows)))
    return p, r.ticks, r.success, rows


def only(which: str, seed: int, n: int, states: Path | None, copy: bool) -> None:
    """`n` episodes on the recorded states (or `n` copies alone), after one not counted."""
    p, ticks, _, rows = recorded(which, seed, states)
    controller(p, seed, rows, ticks)  # imports, compiled guards: not what a tick costs
    for _ in range(n):
        if copy:
            copy_only(p, seed, rows)
        else:
            controller(p, seed, rows, ticks)


def measure(which: str, seed: int, reps: int, profile_out: io.StringIO | None = None,
            states: Path | None = None) -> dict:
    task, hand = TASKS[which]
    p, ticks, success, rows = recorded(which, seed, states)
    runs, copies = [], []
    for _ in range(reps):
        runs.append(controller(p, seed, rows, ticks))
        copies.append(copy_only(p, seed, rows))
    if profile_out is not None:
        pr = cProfile.Profile()
        controller(p, seed, rows, ticks, pr)
        st = pstats.Stats(pr, stream=profile_out)
        st.strip_dirs().sort_stats("tottime").print_stats(30)
    n = ticks
    run, copy = min(runs), min(copies)
    return {"task": task, "hand": hand, "seed": seed, "ticks": n, "success": success,
            "run_us": run / n * 1e6, "copy_us": copy / n * 1e6, "controller_us": (run - copy) / n * 1e6}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("which", nargs="*", help="cap, towel, sheet, pinch, peg (default: cap and towel)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--profile", type=Path, help="write a cProfile of one episode of each task here")
    ap.add_argument("--states", type=Path, help="keep the recorded states in this directory (read back when there)")
    ap.add_argument("--only", type=int, metavar="N", help="run N episodes on the recorded states, print nothing "
                    "(for counting instructions)")
    ap.add_argument("--copy", action="store_true", help="with --only: the copies alone")
    a = ap.parse_args(argv)
    unknown = [w for w in a.which if w not in TASKS]
    if unknown:
        ap.error(f"unknown task {unknown[0]!r}: one of {', '.join(TASKS)}")
    if a.only is not None:
        for w in a.which or DEFAULT:
            only(w, a.seed, a.only, a.states, a.copy)
        return 0
    prof = io.StringIO() if a.profile else None
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for w in a.which or DEFAULT:
        if prof is not None:
            prof.write(f"## {w}: {TASKS[w][0]} on {TASKS[w][1]}, seed {a.seed}\n")
        m = measure(w, a.seed, a.reps, prof, a.states)
        print(f"{m['task']} on {m['hand']}, seed {m['seed']}, {m['ticks']} ticks: controller {m['controller_us']:.2f} us "
              f"per tick (run on recorded states {m['run_us']:.2f}, the copy alone {m['copy_us']:.2f}), best of {a.reps}")
    print(f"load average {os.getloadavg()[0]:.1f}")
    if a.profile:
        a.profile.write_text(prof.getvalue().replace(str(ROOT) + "/", ""), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
