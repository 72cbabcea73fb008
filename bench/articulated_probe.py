"""One trial of a task on an articulated hand, logged for diagnosis: what the sensors said
next to what the physics did.

    python bench/articulated_probe.py TASK.prim MODEL.xml [--seed S] [--every SEC]
                                      [--map F0=th,F1=ff] [--out LOG.txt]

Every ``--every`` seconds of simulated time (default 0.05) and at every state entry, one
line: the time, the program state, the scene kit's ground truth (`truth`: the cap's stage,
height and turns; the towel's), per mapped finger its control point (mm, task frame), its
tip axis (world) and the force its sensor reads (N, with the sensor's noise), the palm's
follow offset (mm), and every contact between a hand body and anything else with its
normal force (N) and its position (mm, task frame), tip sensors' and links' alike. Then
the program's result, the scene's verdict, the articulated hand's failure cause and its
unseen contacts. ``--map`` replaces the analysis' mapping of task fingers onto hand
fingers (an experiment: `primdsl run` never does this); ``--tip-sensors`` is always on.

The log reads ground truth: it is a bench tool, never a controller's input.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import IO, Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _contacts(be: Any) -> list[str]:
    import mujoco
    import numpy as np

    m, d = be.model, be.data
    out, f6 = [], np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        b1, b2 = (m.body(int(m.geom_bodyid[g])).name for g in (c.geom1, c.geom2))
        h1, h2 = b1.startswith("hand/"), b2.startswith("hand/")
        if not (h1 or h2) or (h1 and h2):
            continue
        mujoco.mj_contactForce(m, d, i, f6)
        hand, other = (b1, b2) if h1 else (b2, b1)
        at = np.round(1000 * (np.asarray(c.pos) - be.origin)).astype(int).tolist()
        out.append(f"{hand[5:]}-{other}:{f6[0]:.1f}@{at}")
    return out


def probe(task: str, hand: str, seed: int = 0, every: float = 0.05, mapping: dict[str, str] | None = None,
          out: IO[str] = sys.stdout) -> dict[str, Any]:
    import numpy as np

    from primdsl.runtime.interpreter import run_program
    from primdsl.sim.articulated.backend import ArticulatedBackend
    from primdsl.sim.hands import hand_spec
    from primdsl.sim.run import plan

    p = plan(task, hand, tip_sensors=True)
    if p.problem is not None:
        raise SystemExit(f"{task} on {hand}: {p.message}")
    if not p.options.get("articulated"):
        raise SystemExit(f"{hand} is not simulated as an articulated model")
    if mapping:
        p.mapping = dataclasses.replace(p.mapping, mapping={**(p.mapping.mapping or {}), **mapping})
        p.spec = hand_spec(p.mapping.profile, p.mapping.mapping, list(p.program.fingers), p.mapping.requirements)
    k = p.scene.kit()
    scene = k.make_scene(seed)
    joints = {f.name: f.joints for f in p.mapping.profile.fingers}
    be = ArticulatedBackend(scene, k.make_hand(p.spec), p.hand_path, joints, seed, tip_sensors=True,
                            plane=p.program.plane)
    fingers = list(p.program.fingers)
    axes = {f.task: (be.model.body(f.tip_body).id, np.asarray(f.axis, float)) for f in be.layout.fingers}
    print(f"mapping {p.mapping.mapping}; mount quat {np.round(be.layout.mount_quat, 3).tolist()}; "
          f"scene {getattr(scene, 'params', '')}", file=out)
    last: list[Any] = [-1.0, None]

    def tick(it: Any) -> None:
        if it.cur.name == last[1] and it.t - last[0] < every:
            return
        last[0], last[1] = it.t, it.cur.name
        truth = {key: (round(v, 3) if isinstance(v, float) else v) for key, v in k.truth(scene, be).items()}
        parts = [f"{it.t:7.3f} {it.cur.name:28s} {truth}"]
        for f in fingers:
            pos = tuple(round(1000 * v, 1) for v in be.position(f))
            force = tuple(round(v, 2) for v in be.force(f))
            b, ax = axes[f]
            tip_ax = np.round(be.data.xmat[b].reshape(3, 3) @ ax, 2).tolist()
            parts.append(f"{f}: p={pos} axis={tip_ax} f={force}")
        parts.append(f"follow={np.round(1000 * np.asarray(be.follow), 1).tolist()}")
        print(" ".join(parts + _contacts(be)), file=out)

    res = run_program(p.program, be, on_tick=tick, wall_limit=120.0, max_time=60.0)
    verdict = k.judge(scene, be, p.program, res, [])
    summary = {"success": res.success, "failure": res.failure, "state": res.state, "time": round(res.time, 3),
               "values": res.values, "verdict": verdict.failure or "success", "verdict_detail": verdict.detail,
               "cause": be.failure_cause(), "unseen": be.unseen_contacts()}
    for key, value in summary.items():
        print(f"{key}: {value}", file=out)
    return summary


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("task")
    ap.add_argument("hand")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--every", type=float, default=0.05, help="seconds of simulated time between lines")
    ap.add_argument("--map", default="", help="task finger=hand finger, comma-separated (an experiment)")
    ap.add_argument("--out", type=Path, help="write the log here instead of standard output")
    a = ap.parse_args(argv)
    mapping = dict(item.split("=", 1) for item in a.map.split(",") if "=" in item)
    if a.out is not None:
        with a.out.open("w", encoding="utf-8") as fh:
            probe(a.task, a.hand, a.seed, a.every, mapping, fh)
    else:
        probe(a.task, a.hand, a.seed, a.every, mapping)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
