"""The data scenes' bench: success over trials, controller overhead, and what stills and
video cost per trial.

    python bench/scenes.py [--quick] [--trials N] [--jobs K]

Measures, in one run on this machine:

* ``success``: per shipped data scene, its task on a hand the report calls feasible, with
  no faults and with the ``default`` fault profile: successes, rate and the 95 % Wilson
  interval, failure classes (the full run: 200 trials per cell);
* ``overhead``: the interpreted episode's wall over a bare mj_step replay of its recorded
  controls with the scene's hooks (`bench/replay.py`, as `bench/run.py` measures the cap
  and the towel), summed over a few seeds per scene;
* ``frames``: the wall of trial 0 with ``--stills`` and with ``--video`` (640x480, 30 fps)
  over the same trial without, best of three, and the seconds they add per trial.

The full run writes bench/scenes.json and the section between ``<!-- scenes -->`` markers
of bench/results.md (appended when absent; bench/run.py keeps the section when it rewrites
the file); ``--quick`` (20 trials a cell, one seed) writes nothing committed: it prints
the Markdown.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from primdsl.sim.pictures import RenderError, prepare_gl  # noqa: E402

try:  # offscreen OpenGL for the pictures, chosen before mujoco is imported
    prepare_gl()
except RenderError:
    pass
from primdsl.sim.run import plan, run_trial, simulator_version, wilson  # noqa: E402
from primdsl.sim.sweep import run_trials  # noqa: E402

#: scene -> (task file, hand)
CELLS = {
    "sheet_on_table": (ROOT / "tasks" / "sheet.prim", "fig6_minimal"),
    "box_pinch_lift": (ROOT / "tasks" / "pinch_lift.prim", "yaskawa_4f"),
    "peg_in_hole": (ROOT / "tasks" / "peg_in_hole.prim", "yaskawa_4f"),
}
PROFILES = ("none", "default")


def success(scene: str, profile: str, trials: int, jobs: int) -> dict[str, Any]:
    from primdsl.sim.faults import get_profile

    task, hand = CELLS[scene]
    p = plan(task, ROOT / "hand_profiles" / f"{hand}.toml")
    assert p.problem is None, p.message
    s = run_trials(p, 0, trials, jobs=jobs, faults=get_profile(profile))
    n, k = s.trials, s.successes
    lo, hi = wilson(k, n)
    return {"trials": n, "successes": k, "rate": round(k / n, 4), "ci95": [round(lo, 4), round(hi, 4)],
            "failures": s.failures, "unclassified": len(s.unclassified()),
            "wall_s_per_trial": round(s.mean("wall_s"), 3), "sim_s_per_trial": round(s.mean("sim_s"), 3)}


def overhead(scene: str, seeds: list[int]) -> dict[str, Any]:
    from replay import overhead as one

    task, hand = CELLS[scene]
    p = plan(task, ROOT / "hand_profiles" / f"{hand}.toml")
    rows = [one(p, s) for s in seeds]
    run, rep = sum(r["run_wall"] for r in rows), sum(r["replay_wall"] for r in rows)
    return {"ratio": round(run / rep, 3), "seeds": seeds, "run_wall": round(run, 3), "replay_wall": round(rep, 3),
            "tick_us": round(sum(r["tick_us"] * r["ticks"] for r in rows) / sum(r["ticks"] for r in rows), 2)}


def frames(scene: str, reps: int = 3) -> dict[str, Any]:
    """Trial 0 bare, with stills, with video (interleaved, best of `reps`)."""
    from primdsl.sim.pictures import Capture

    task, hand = CELLS[scene]
    p = plan(task, ROOT / "hand_profiles" / f"{hand}.toml")
    walls: dict[str, list[float]] = {"bare": [], "stills": [], "video": []}
    n_stills = n_frames = 0
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(reps):
            for kind in walls:
                cap = None
                if kind == "stills":
                    cap = Capture(stills=Path(tmp) / "stills")
                elif kind == "video":
                    cap = Capture(video=Path(tmp) / "trial.mp4")
                t0 = time.perf_counter()
                r = run_trial(p, 0, capture=cap)
                walls[kind].append(time.perf_counter() - t0)
                assert r.success, r.detail
                if cap is not None:
                    n_stills = max(n_stills, len(cap.stills))
                    n_frames = max(n_frames, cap.frames)
    best = {k: min(v) for k, v in walls.items()}
    return {"bare_s": round(best["bare"], 3), "stills_s": round(best["stills"], 3), "video_s": round(best["video"], 3),
            "stills_ratio": round(best["stills"] / best["bare"], 2), "video_ratio": round(best["video"] / best["bare"], 2),
            "stills_added_s": round(best["stills"] - best["bare"], 3), "video_added_s": round(best["video"] - best["bare"], 3),
            "stills": n_stills, "video_frames": n_frames, "size": "640x480", "fps": 30}


def markdown(m: dict[str, Any]) -> str:
    lines = [f"### Data scenes (`python bench/scenes.py`{' --quick' if m['quick'] else ''}, {m['date']}, "
             f"load {m['load']}, {m.get('simulator', 'mujoco')})", "",
             "| scene | task | hand | faults | successes | rate | 95 % Wilson | failures |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for scene, cells in m["success"].items():
        task, hand = CELLS[scene]
        for prof, c in cells.items():
            fails = ", ".join(f"{k} {v}" for k, v in c["failures"].items()) or "none"
            lines.append(f"| {scene} | {task.name} | {hand} | {prof} | {c['successes']}/{c['trials']} | "
                         f"{100 * c['rate']:.1f} % | {100 * c['ci95'][0]:.1f}-{100 * c['ci95'][1]:.1f} % | {fails} |")
    lines += ["", "| scene | controller overhead (episode / bare mj_step replay) | seeds | per tick |",
              "| --- | --- | --- | --- |"]
    for scene, o in m["overhead"].items():
        lines.append(f"| {scene} | {o['ratio']:.2f} | {len(o['seeds'])} | {o['tick_us']:.1f} us |")
    f = m["frames"]
    lines += ["", f"Pictures of trial 0 of {m['frames_scene']} ({f['size']}, best of 3): bare {f['bare_s']:.2f} s; "
              f"`--stills` ({f['stills']} PNGs) {f['stills_s']:.2f} s (x{f['stills_ratio']:.2f}, "
              f"+{f['stills_added_s']:.2f} s per trial); `--video` ({f['video_frames']} frames at {f['fps']} fps) "
              f"{f['video_s']:.2f} s (x{f['video_ratio']:.2f}, +{f['video_added_s']:.2f} s per trial). Only the "
              "first trial of a run records."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="20 trials a cell, one overhead seed; writes nothing")
    ap.add_argument("--trials", type=int, help="trials per success cell (default 200; --quick 20)")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args(argv)
    n = a.trials or (20 if a.quick else 200)
    seeds = [0] if a.quick else [0, 1, 2]
    m: dict[str, Any] = {"quick": a.quick, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                         "load": [round(x, 2) for x in os.getloadavg()], "simulator": simulator_version(),
                         "success": {}, "overhead": {}}
    for scene in CELLS:
        m["success"][scene] = {}
        for prof in PROFILES:
            c = m["success"][scene][prof] = success(scene, prof, n, a.jobs)
            print(f"{scene} {prof}: {c['successes']}/{c['trials']} {c['failures']}", file=sys.stderr, flush=True)
        m["overhead"][scene] = overhead(scene, seeds)
        print(f"{scene} overhead {m['overhead'][scene]['ratio']}", file=sys.stderr, flush=True)
    m["frames_scene"] = "box_pinch_lift"
    m["frames"] = frames("box_pinch_lift")
    text = markdown(m)
    if a.quick:
        print(text)
        return 0
    (ROOT / "bench" / "scenes.json").write_text(json.dumps(m, indent=2) + "\n", encoding="utf-8")
    res = ROOT / "bench" / "results.md"
    old = res.read_text(encoding="utf-8") if res.exists() else ""
    block = f"<!-- scenes -->\n{text}<!-- /scenes -->\n"
    new = re.sub(r"<!-- scenes -->.*?<!-- /scenes -->\n", lambda _: block, old, flags=re.S) if "<!-- scenes -->" in old \
        else old.rstrip("\n") + "\n\n" + block
    res.write_text(new, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
